//! Semi-naive bottom-up evaluation, stratum by stratum, and its incremental continuation from a delta of new facts.
//!
//! The join walks a plan's steps depth-first. Premise slot `s` of a rule reads a row range of
//! its relation: for the variant whose delta slot is `d`,
//!   slots before `d` read the old rows (`0..mark`), slot `d` the delta (`mark..hi`) and slots
//!   after `d` the full relation (`0..hi`),
//! so each new derivation is found by exactly one variant. `hi` is the length at the start of
//! the round; rows inserted during a round become the next round's delta.
//!
//! Incremental evaluation reuses the same rounds: the marks are the relation lengths at the end
//! of the previous evaluation, so the first round of every stratum joins only against what is
//! new. That is sound for monotone strata, and for a stratum whose negated relations gained
//! only tuples no old derivation relied on being absent ([`invalidates`] looks for such a
//! derivation with one join per negated literal, the literal made positive over the new rows:
//! for time-indexed programs, where step t's facts only negate step t's conclusions, it finds
//! none, so each step costs its own facts). Otherwise the stratum is recomputed: its relations
//! and those of every later stratum drop their derived rows and are evaluated from scratch
//! (from that stratum upward), because new facts there can retract conclusions.

use super::builtin::Builtins;
use super::program::{node_args, NegCheck, Pat, Plan, Rule, Step};
use super::relation::{Db, Inserted, Origin, Relation, NO_ROW};
use super::strata::Stratum;
use super::value::{arith, Interner, Node, ValueId};
use super::{RelId, RuleId};
use crate::lang::ast::CmpOp;

/// What one join may read and write.
pub(crate) struct Ctx<'a> {
    pub(crate) rels: &'a [Relation],
    pub(crate) interner: &'a mut Interner,
    pub(crate) builtins: &'a Builtins,
}

/// Rows `lo..hi` of a premise slot's relation; `direct` scans them without the index.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Range {
    pub(crate) lo: u32,
    pub(crate) hi: u32,
    pub(crate) direct: bool,
}

impl Range {
    pub(crate) fn full(rel: &Relation) -> Range {
        Range { lo: 0, hi: rel.len() as u32, direct: false }
    }
}

/// Receives the complete bindings of a join.
pub(crate) trait Sink {
    /// A full binding with the row matched by each premise slot; `false` stops the join.
    fn emit(&mut self, cx: &mut Ctx<'_>, binding: &[ValueId], rows: &[u32]) -> bool;
    /// Entering step `depth` under `binding`; `false` stops the join.
    #[inline]
    fn enter(&mut self, _depth: usize, _binding: &[ValueId]) -> bool {
        true
    }
}

struct State<'p> {
    steps: &'p [Step],
    ranges: &'p [Range],
    binding: Vec<ValueId>,
    trail: Vec<u32>,
    rows: Vec<u32>,
    scratch: Vec<ValueId>,
}

/// Runs `plan` from `binding` (unbound slots are `ValueId::NONE`).
pub(crate) fn run<S: Sink>(
    cx: &mut Ctx<'_>,
    plan: &Plan,
    ranges: &[Range],
    binding: Vec<ValueId>,
    sink: &mut S,
) -> bool {
    let mut st = State {
        steps: &plan.steps,
        ranges,
        binding,
        trail: Vec::new(),
        rows: vec![NO_ROW; ranges.len()],
        scratch: Vec::new(),
    };
    go(cx, &mut st, 0, sink)
}

fn undo(st: &mut State<'_>, mark: usize) {
    while st.trail.len() > mark {
        if let Some(v) = st.trail.pop() {
            st.binding[v as usize] = ValueId::NONE;
        }
    }
}

fn go<S: Sink>(cx: &mut Ctx<'_>, st: &mut State<'_>, i: usize, sink: &mut S) -> bool {
    if !sink.enter(i, &st.binding) {
        return false;
    }
    let steps = st.steps;
    let Some(step) = steps.get(i) else {
        return sink.emit(cx, &st.binding, &st.rows);
    };
    let rels = cx.rels;
    match step {
        Step::Atom { rel, args, key, index, slot } => {
            let r = &rels[rel.index()];
            let Some(&range) = st.ranges.get(*slot) else { return true };
            if range.lo >= range.hi {
                return true;
            }
            let mut try_row = |cx: &mut Ctx<'_>, st: &mut State<'_>, row: u32| -> bool {
                let t = r.row(row);
                let mark = st.trail.len();
                let ok = args.iter().zip(t).all(|(p, &v)| match_pat(p, v, &mut st.binding, &mut st.trail, cx.interner));
                if ok {
                    st.rows[*slot] = row;
                    if !go(cx, st, i + 1, sink) {
                        undo(st, mark);
                        return false;
                    }
                }
                undo(st, mark);
                true
            };
            if !key.is_empty() && !range.direct && key.len() == args.len() {
                // every column bound: the relation's row set finds the one row, no index needed
                st.scratch.clear();
                for p in args.iter() {
                    match build(p, &st.binding, cx.interner) {
                        Some(v) => st.scratch.push(v),
                        None => return true,
                    }
                }
                if let Some(row) = r.find(&st.scratch) {
                    if row >= range.lo && row < range.hi {
                        return try_row(cx, st, row);
                    }
                }
            } else if key.is_empty() || range.direct || *index == usize::MAX {
                for row in range.lo..range.hi.min(r.len() as u32) {
                    if !try_row(cx, st, row) {
                        return false;
                    }
                }
            } else {
                st.scratch.clear();
                for &c in key.iter() {
                    match build(&args[c], &st.binding, cx.interner) {
                        Some(v) => st.scratch.push(v),
                        None => return true,
                    }
                }
                let mut row = r.first_in(*index, &st.scratch);
                while row != NO_ROW {
                    if row < range.lo {
                        break;
                    }
                    if row < range.hi && !try_row(cx, st, row) {
                        return false;
                    }
                    row = r.next_in(*index, row);
                }
            }
            true
        }
        Step::Neg { rel, args } => {
            st.scratch.clear();
            for p in args.iter() {
                match build(p, &st.binding, cx.interner) {
                    Some(v) => st.scratch.push(v),
                    None => return true,
                }
            }
            if rels[rel.index()].find(&st.scratch).is_some() {
                return true;
            }
            go(cx, st, i + 1, sink)
        }
        Step::Builtin { id, args, negated } => {
            let Some(b) = cx.builtins.get(*id) else { return true };
            let f = b.f.clone();
            let mut call = Vec::with_capacity(args.len());
            let mut bound_ids = Vec::with_capacity(args.len());
            for p in args.iter() {
                let v = build(p, &st.binding, cx.interner);
                bound_ids.push(v);
                call.push(v.map(|v| cx.interner.get(v)));
            }
            let results = f(&call);
            let mut ids = Vec::with_capacity(args.len());
            if *negated {
                let Some(want) = bound_ids.into_iter().collect::<Option<Vec<_>>>() else { return true };
                for t in &results {
                    ids.clear();
                    ids.extend(t.iter().map(|v| cx.interner.value(v).unwrap_or(ValueId::NONE)));
                    if ids == want {
                        return true;
                    }
                }
                return go(cx, st, i + 1, sink);
            }
            for t in &results {
                if t.len() != args.len() {
                    continue;
                }
                ids.clear();
                ids.extend(t.iter().map(|v| cx.interner.value(v).unwrap_or(ValueId::NONE)));
                if ids.contains(&ValueId::NONE) {
                    continue;
                }
                let mark = st.trail.len();
                let ok =
                    args.iter().zip(&ids).all(|(p, &v)| match_pat(p, v, &mut st.binding, &mut st.trail, cx.interner));
                if ok && !go(cx, st, i + 1, sink) {
                    undo(st, mark);
                    return false;
                }
                undo(st, mark);
            }
            true
        }
        Step::Test { op, left, right } => {
            let (Some(a), Some(b)) = (build(left, &st.binding, cx.interner), build(right, &st.binding, cx.interner))
            else {
                return true;
            };
            if !compare(cx.interner, *op, a, b) {
                return true;
            }
            go(cx, st, i + 1, sink)
        }
        Step::Bind { target, expr } => {
            let Some(v) = build(expr, &st.binding, cx.interner) else { return true };
            let mark = st.trail.len();
            if match_pat(target, v, &mut st.binding, &mut st.trail, cx.interner) && !go(cx, st, i + 1, sink) {
                undo(st, mark);
                return false;
            }
            undo(st, mark);
            true
        }
    }
}

/// `a op b` under the value order (numbers numerically).
pub(crate) fn compare(interner: &Interner, op: CmpOp, a: ValueId, b: ValueId) -> bool {
    use std::cmp::Ordering::*;
    let o = interner.compare(a, b);
    match op {
        CmpOp::Eq => o == Equal,
        CmpOp::Ne => o != Equal,
        CmpOp::Lt => o == Less,
        CmpOp::Le => o != Greater,
        CmpOp::Gt => o == Greater,
        CmpOp::Ge => o != Less,
    }
}

/// Matches `p` against `v`, binding free variables (recorded on `trail`).
#[inline]
pub(crate) fn match_pat(
    p: &Pat,
    v: ValueId,
    binding: &mut [ValueId],
    trail: &mut Vec<u32>,
    interner: &Interner,
) -> bool {
    match p {
        Pat::Var(x) => {
            let Some(b) = binding.get_mut(*x as usize) else { return false };
            if *b == ValueId::NONE {
                *b = v;
                trail.push(*x);
                true
            } else {
                *b == v
            }
        }
        Pat::Const(c) => *c == v,
        Pat::Compound(f, xs) => match node_args(interner.node(v), *f, xs.len()) {
            Some(args) => xs.iter().zip(args).all(|(x, &a)| match_pat(x, a, binding, trail, interner)),
            None => false,
        },
        Pat::List(xs) => match interner.node(v) {
            Some(Node::List(items)) if items.len() == xs.len() => {
                xs.iter().zip(items.iter()).all(|(x, &a)| match_pat(x, a, binding, trail, interner))
            }
            _ => false,
        },
        Pat::Arith(..) => match (eval_num(p, binding, interner), interner.as_num(v)) {
            (Some(a), Some(b)) => a == b,
            _ => false,
        },
    }
}

fn eval_num(p: &Pat, binding: &[ValueId], interner: &Interner) -> Option<f64> {
    match p {
        Pat::Var(x) => interner.as_num(*binding.get(*x as usize)?),
        Pat::Const(c) => interner.as_num(*c),
        Pat::Arith(op, a, b) => arith(*op, eval_num(a, binding, interner)?, eval_num(b, binding, interner)?),
        _ => None,
    }
}

/// The value of a pattern whose variables are bound; `None` if one is not or arithmetic fails.
#[inline]
pub(crate) fn build(p: &Pat, binding: &[ValueId], interner: &mut Interner) -> Option<ValueId> {
    match p {
        Pat::Var(x) => binding.get(*x as usize).copied().filter(|v| *v != ValueId::NONE),
        Pat::Const(c) => Some(*c),
        Pat::Compound(f, xs) => interner.intern_with(Some(*f), xs, |i, x| build(x, binding, i)),
        Pat::List(xs) => interner.intern_with(None, xs, |i, x| build(x, binding, i)),
        Pat::Arith(..) => {
            let x = eval_num(p, binding, interner)?;
            Some(interner.num(x))
        }
    }
}

/// Collects head tuples with their proof heights and premise rows.
struct Derive<'r> {
    head: &'r [Pat],
    slot_rels: &'r [RelId],
    /// Tuples this join may still emit.
    room: usize,
    /// A head value came out deeper than `lang::MAX_DEPTH`.
    too_deep: bool,
    provenance: bool,
    out: Vec<ValueId>,
    heights: Vec<u32>,
    premises: Vec<u32>,
}

impl Sink for Derive<'_> {
    #[inline]
    fn emit(&mut self, cx: &mut Ctx<'_>, binding: &[ValueId], rows: &[u32]) -> bool {
        let start = self.out.len();
        for p in self.head {
            match build(p, binding, cx.interner) {
                Some(v) => self.out.push(v),
                None => {
                    self.out.truncate(start);
                    return true;
                }
            }
        }
        // a value deeper than the language allows could not be printed or read back
        if self.out[start..].iter().any(|v| cx.interner.depth(*v) > crate::lang::MAX_DEPTH) {
            self.out.truncate(start);
            self.too_deep = true;
            return false;
        }
        if self.provenance {
            let mut h = 0;
            for (s, &row) in rows.iter().enumerate() {
                let rel = &cx.rels[self.slot_rels[s].index()];
                h = h.max(rel.origins.get(row as usize).map_or(0, |o| o.height));
            }
            self.heights.push(h.saturating_add(1));
            self.premises.extend_from_slice(rows);
        } else {
            self.heights.push(1);
        }
        self.heights.len() < self.room
    }
}

/// Builds the indexes `plan` will probe (given each slot's range) if they are not maintained yet.
pub(crate) fn activate_indexes(db: &mut Db, plan: &Plan, ranges: &[Range]) {
    for s in &plan.steps {
        if let Step::Atom { rel, index, slot, .. } = s {
            let live = ranges.get(*slot).is_some_and(|r| r.lo < r.hi && !r.direct);
            if *index != usize::MAX && live {
                db.rel_mut(*rel).activate(*index);
            }
        }
    }
}

/// Registers the indexes the plans of `rules` probe, storing their slots in the steps (none
/// for a step that binds every column: the relation's row set answers it).
pub(crate) fn attach_indexes(db: &mut Db, plan: &mut Plan) {
    for s in &mut plan.steps {
        if let Step::Atom { rel, key, index, args, .. } = s {
            // a key of every column is answered by the relation's row set
            if !key.is_empty() && key.len() < args.len() {
                *index = db.rel_mut(*rel).ensure_index(key);
            }
        }
    }
}

/// Stops a join at its first complete binding.
struct Found(bool);

impl Sink for Found {
    fn emit(&mut self, _cx: &mut Ctx<'_>, _binding: &[ValueId], _rows: &[u32]) -> bool {
        self.0 = true;
        false
    }
}

/// Whether some derivation over the rows before `marks` relied on the absence of a tuple
/// that the negated relation of `check` gained since (rows at or after its mark).
pub(crate) fn invalidates(db: &mut Db, builtins: &Builtins, check: &NegCheck, marks: &[u32]) -> bool {
    let mark = |r: RelId| marks.get(r.index()).copied().unwrap_or(0);
    let ranges: Vec<Range> = check
        .slot_rels
        .iter()
        .enumerate()
        .map(|(j, &r)| {
            if j == check.delta_slot {
                Range { lo: mark(r), hi: db.rel(r).len() as u32, direct: false }
            } else {
                Range { lo: 0, hi: mark(r).min(db.rel(r).len() as u32), direct: false }
            }
        })
        .collect();
    if ranges.iter().any(|r| r.lo >= r.hi) {
        return false;
    }
    activate_indexes(db, &check.plan, &ranges);
    let mut sink = Found(false);
    let Db { interner, rels, .. } = db;
    let mut cx = Ctx { rels, interner, builtins };
    let n_vars = check.plan.steps.iter().fold(0, |n, s| n.max(step_max_var(s)));
    run(&mut cx, &check.plan, &ranges, vec![ValueId::NONE; n_vars], &mut sink);
    sink.0
}

fn step_max_var(s: &Step) -> usize {
    let mut vs = Vec::new();
    match s {
        Step::Atom { args, .. } | Step::Neg { args, .. } | Step::Builtin { args, .. } => {
            args.iter().for_each(|p| p.vars(&mut vs))
        }
        Step::Test { left, right, .. } => {
            left.vars(&mut vs);
            right.vars(&mut vs);
        }
        Step::Bind { target, expr } => {
            target.vars(&mut vs);
            expr.vars(&mut vs);
        }
    }
    vs.into_iter().map(|v| v as usize + 1).max().unwrap_or(0)
}

/// Counters of one evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct EvalStats {
    /// Tuples added by rules.
    pub derived: usize,
    /// Semi-naive rounds over all strata.
    pub rounds: usize,
    /// The first stratum recomputed from scratch (incremental evaluation through negation).
    pub recomputed_from: Option<usize>,
    /// The evaluation ran out of budget (the model is incomplete).
    pub stopped: Option<super::Stopped>,
}

/// The budgets of one evaluation.
pub(crate) struct Budget {
    max_derived: usize,
    max_millis: u64,
    /// None when `max_millis` reaches past what the clock can represent (no time limit).
    deadline: Option<std::time::Instant>,
}

impl Budget {
    pub(crate) fn new(c: &super::Config) -> Budget {
        Budget {
            max_derived: c.max_derived,
            max_millis: c.max_millis,
            deadline: std::time::Instant::now().checked_add(std::time::Duration::from_millis(c.max_millis)),
        }
    }
}

/// Where a stratum's evaluation starts.
pub(crate) enum Start<'m> {
    /// Every row is new, and rules without relational premises run too.
    Scratch,
    /// Rows at or after `marks[r]` are new (the delta since the last evaluation).
    From(&'m [u32]),
}

/// Evaluates one stratum to its fixpoint.
pub(crate) fn eval_stratum(
    db: &mut Db,
    builtins: &Builtins,
    rules: &[Rule],
    stratum: &Stratum,
    start: Start<'_>,
    provenance: bool,
    stats: &mut EvalStats,
    budget: &Budget,
) {
    let n = db.rels.len();
    // tuples derived by each rule of this stratum, to name the one that keeps growing
    let mut by_rule: Vec<(RuleId, usize)> = stratum.rules.iter().map(|r| (*r, 0)).collect();
    let stop = |stats: &mut EvalStats, by_rule: &[(RuleId, usize)]| -> bool {
        if stats.stopped.is_some() {
            return true;
        }
        let limit = if stats.derived > budget.max_derived {
            super::Limit::Derived(budget.max_derived)
        } else if budget.deadline.is_some_and(|d| std::time::Instant::now() > d) {
            super::Limit::Millis(budget.max_millis)
        } else {
            return false;
        };
        let rule = by_rule.iter().max_by_key(|(_, n)| *n).map(|(r, _)| *r).unwrap_or(RuleId(0));
        stats.stopped = Some(super::Stopped { limit, rule });
        true
    };
    let (marks, fresh): (&[u32], bool) = match start {
        Start::Scratch => (&[], true),
        Start::From(m) => (m, false),
    };
    let mut lo: Vec<u32> = (0..n).map(|i| marks.get(i).copied().unwrap_or(0)).collect();
    let mut hi: Vec<u32> = db.rels.iter().map(|r| r.len() as u32).collect();
    let mut first = true;
    loop {
        stats.rounds += 1;
        for &rid in &stratum.rules {
            let Some(rule) = rules.get(rid.index()) else { continue };
            let before = stats.derived;
            if first && fresh && rule.slot_rels.is_empty() {
                fire(db, builtins, rule, &rule.plan, &[], provenance, stats, budget.max_derived);
            }
            for (s, &rel) in rule.slot_rels.iter().enumerate() {
                if lo[rel.index()] >= hi[rel.index()] {
                    continue;
                }
                let ranges: Vec<Range> = rule
                    .slot_rels
                    .iter()
                    .enumerate()
                    .map(|(j, r)| {
                        let (l, h) = (lo[r.index()], hi[r.index()]);
                        let (a, b) = match j.cmp(&s) {
                            std::cmp::Ordering::Less => (0, l),
                            std::cmp::Ordering::Equal => (l, h),
                            std::cmp::Ordering::Greater => (0, h),
                        };
                        Range { lo: a, hi: b, direct: false }
                    })
                    .collect();
                if ranges.iter().any(|r| r.lo >= r.hi) {
                    continue;
                }
                if let Some(plan) = rule.delta_plans.get(s) {
                    fire(db, builtins, rule, plan, &ranges, provenance, stats, budget.max_derived);
                }
            }
            if let Some(e) = by_rule.iter_mut().find(|(r, _)| *r == rid) {
                e.1 += stats.derived - before;
            }
            if stop(stats, &by_rule) {
                return;
            }
        }
        first = false;
        let mut any = false;
        for i in 0..n {
            lo[i] = hi[i];
            let len = db.rels[i].len() as u32;
            if len > hi[i] {
                any = true;
            }
            hi[i] = len;
        }
        if !any {
            break;
        }
    }
}

/// Runs one plan and inserts what it derives into the rule's head relation.
fn fire(
    db: &mut Db,
    builtins: &Builtins,
    rule: &Rule,
    plan: &Plan,
    ranges: &[Range],
    provenance: bool,
    stats: &mut EvalStats,
    max_derived: usize,
) {
    let Some(head_rel) = rule.head_rel else { return };
    let mut sink = Derive {
        head: &rule.head,
        slot_rels: &rule.slot_rels,
        // one join may not emit more than the whole budget (it is cut, and the caller stops)
        room: max_derived.saturating_sub(stats.derived).saturating_add(1),
        too_deep: false,
        provenance,
        out: Vec::new(),
        heights: Vec::new(),
        premises: Vec::new(),
    };
    activate_indexes(db, plan, ranges);
    {
        let Db { interner, rels, .. } = db;
        let mut cx = Ctx { rels, interner, builtins };
        let binding = vec![ValueId::NONE; rule.var_names.len()];
        run(&mut cx, plan, ranges, binding, &mut sink);
    }
    if sink.too_deep {
        stats.stopped = Some(super::Stopped { limit: super::Limit::Depth(crate::lang::MAX_DEPTH), rule: rule.id });
    }
    let rule_no = rule_index(rule);
    let arity = rule.head.len();
    let k = rule.slot_rels.len();
    let rel = db.rel_mut(head_rel);
    for (i, &height) in sink.heights.iter().enumerate() {
        let tuple = &sink.out[i * arity..(i + 1) * arity];
        let premises = if provenance { &sink.premises[i * k..(i + 1) * k] } else { &[][..] };
        let origin = Origin { rule: rule_no, height, premises: 0 };
        match rel.insert(tuple, origin, premises) {
            Inserted::New => stats.derived += 1,
            Inserted::Present(row) => {
                if provenance {
                    let old = rel.origins[row as usize];
                    if old.rule != super::relation::BASE && height < old.height {
                        rel.set_origin(row, origin, premises);
                    }
                }
            }
        }
    }
}

fn rule_index(rule: &Rule) -> u32 {
    rule.id.0
}
