//! Lowering of syntax-tree clauses into checked rules: interned patterns, resolved relations and built-ins, safety, and join plans.
//!
//! A plan is the body in evaluation order. The planner places a literal once it can run:
//! tests (comparisons, negations, fully bound built-ins) as soon as their variables are bound,
//! then the preferred atom (the delta atom of a semi-naive variant), then the positive atom
//! joined on the most bound variables (ties: the most bound columns, then the fewest free
//! ones), then generating built-ins. An equation `k = ?x + c` with `k` and `c` bound binds
//! `?x` (and is checked as written). A literal that can never run makes
//! the rule unsafe (or violates a built-in's mode), reported with the variable's span.

use crate::lang::ast::{self, ArithOp, CmpOp, Literal, Span, Term};

use super::builtin::{ArgMode, BuiltinId, Builtins};
use super::relation::Db;
use super::value::{Node, ValueId};
use super::{RelId, RuleId, RulesError};

/// A term pattern over the rule's variables.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Pat {
    Var(u32),
    Const(ValueId),
    /// Functor (a symbol id) and arguments, at least one not constant.
    Compound(ValueId, Box<[Pat]>),
    List(Box<[Pat]>),
    Arith(ArithOp, Box<Pat>, Box<Pat>),
}

impl Pat {
    pub(crate) fn vars(&self, out: &mut Vec<u32>) {
        match self {
            Pat::Var(v) => out.push(*v),
            Pat::Const(_) => {}
            Pat::Compound(_, xs) | Pat::List(xs) => xs.iter().for_each(|x| x.vars(out)),
            Pat::Arith(_, a, b) => {
                a.vars(out);
                b.vars(out);
            }
        }
    }

    /// Variables inside arithmetic (they can be read but never bound by matching).
    fn arith_vars(&self, inside: bool, out: &mut Vec<u32>) {
        match self {
            Pat::Var(v) if inside => out.push(*v),
            Pat::Var(_) | Pat::Const(_) => {}
            Pat::Compound(_, xs) | Pat::List(xs) => xs.iter().for_each(|x| x.arith_vars(inside, out)),
            Pat::Arith(_, a, b) => {
                a.arith_vars(true, out);
                b.arith_vars(true, out);
            }
        }
    }
}

/// A lowered body literal.
#[derive(Clone, Debug)]
pub(crate) enum Lit {
    Atom { rel: RelId, args: Vec<Pat>, negated: bool },
    Builtin { id: BuiltinId, args: Vec<Pat>, negated: bool },
    Cmp { op: CmpOp, left: Pat, right: Pat },
}

/// One step of a plan.
#[derive(Clone, Debug)]
pub(crate) enum Step {
    /// Match a positive atom; `key` are the columns bound on entry (probed through index
    /// slot `index` of the relation, or scanned when `key` is empty); the matched row is
    /// premise `slot`.
    Atom {
        rel: RelId,
        args: Box<[Pat]>,
        key: Box<[usize]>,
        index: usize,
        slot: usize,
    },
    /// The fully bound tuple is absent.
    Neg {
        rel: RelId,
        args: Box<[Pat]>,
    },
    Builtin {
        id: BuiltinId,
        args: Box<[Pat]>,
        negated: bool,
    },
    /// Both sides bound.
    Test {
        op: CmpOp,
        left: Pat,
        right: Pat,
    },
    /// `target = expr` with `expr` bound: evaluate it and match `target` against it.
    Bind {
        target: Pat,
        expr: Pat,
    },
}

/// A body in evaluation order.
#[derive(Clone, Debug, Default)]
pub(crate) struct Plan {
    pub(crate) steps: Vec<Step>,
    /// The body literal of each step.
    pub(crate) lits: Vec<usize>,
}

/// A checked rule (or a query, with the query's variables as its head).
#[derive(Clone, Debug)]
pub(crate) struct Rule {
    /// Set when the rule joins the program.
    pub(crate) id: RuleId,
    /// `None` for a query.
    pub(crate) head_rel: Option<RelId>,
    pub(crate) head: Vec<Pat>,
    pub(crate) body: Vec<Lit>,
    pub(crate) var_names: Vec<String>,
    /// The relation of each premise slot (positive relational atoms in body order).
    pub(crate) slot_rels: Vec<RelId>,
    /// The body literal of each premise slot.
    pub(crate) slot_lits: Vec<usize>,
    /// All atoms over full relations.
    pub(crate) plan: Plan,
    /// `delta_plans[s]` starts from premise slot `s` when it can.
    pub(crate) delta_plans: Vec<Plan>,
    /// One per negated relational literal: the join that finds the derivations which relied
    /// on the absence of a tuple that has since been added (`None`: no such plan, so any
    /// addition to the negated relation forces recomputation).
    pub(crate) neg_checks: Vec<Option<NegCheck>>,
    /// The body in its written order (each literal as soon as it can run): why-not reports
    /// the first literal of this order that fails, so the report follows the text.
    pub(crate) why_plan: Plan,
    pub(crate) clause: ast::Clause,
}

/// The body of a rule with one negated atom made positive (and read over the negated
/// relation's new rows) and its other negated atoms dropped: a match is a derivation over the
/// old rows that the new tuple may invalidate. Dropping the other negations only
/// over-approximates, which is safe (it forces a recomputation that was not needed).
#[derive(Clone, Debug)]
pub(crate) struct NegCheck {
    pub(crate) plan: Plan,
    /// The relation of each premise slot of `plan`.
    pub(crate) slot_rels: Vec<RelId>,
    /// The slot of the formerly negated atom.
    pub(crate) delta_slot: usize,
}

struct Lowerer<'a> {
    db: &'a mut Db,
    builtins: &'a Builtins,
    vars: Vec<String>,
}

impl Lowerer<'_> {
    fn var(&mut self, name: &str) -> u32 {
        if let Some(i) = self.vars.iter().position(|v| v == name) {
            return i as u32;
        }
        self.vars.push(name.to_string());
        (self.vars.len() - 1) as u32
    }

    fn pat(&mut self, t: &Term) -> Pat {
        if let Some(v) = self.db.interner.ground_term(t) {
            return Pat::Const(v);
        }
        match t {
            Term::Var(name, _) => Pat::Var(self.var(name)),
            Term::Compound(f, args, _) if !args.is_empty() => {
                let f = self.db.interner.sym(f);
                Pat::Compound(f, args.iter().map(|a| self.pat(a)).collect())
            }
            Term::List(items, _) => Pat::List(items.iter().map(|a| self.pat(a)).collect()),
            Term::Arith(op, a, b, _) => Pat::Arith(*op, Box::new(self.pat(a)), Box::new(self.pat(b))),
            // Ground terms whose arithmetic fails (1 / 0): a pattern that never matches.
            _ => Pat::Arith(
                ArithOp::Div,
                Box::new(Pat::Const(self.db.interner.num(1.0))),
                Box::new(Pat::Const(self.db.interner.num(0.0))),
            ),
        }
    }

    fn lit(&mut self, l: &Literal) -> Result<Lit, RulesError> {
        Ok(match l {
            Literal::Pos(a) | Literal::Neg(a) => {
                let negated = matches!(l, Literal::Neg(_));
                let args: Vec<Pat> = a.args.iter().map(|t| self.pat(t)).collect();
                if let Some((id, b)) = self.builtins.lookup(&a.pred) {
                    if b.modes.len() != a.args.len() {
                        return Err(RulesError::BuiltinArity {
                            name: a.pred.clone(),
                            expected: b.modes.len(),
                            found: a.args.len(),
                            span: a.span.into(),
                        });
                    }
                    Lit::Builtin { id, args, negated }
                } else {
                    Lit::Atom { rel: self.db.resolve(&a.pred, a.args.len(), a.span)?, args, negated }
                }
            }
            Literal::Cmp { op, left, right, .. } => Lit::Cmp { op: *op, left: self.pat(left), right: self.pat(right) },
        })
    }
}

/// Lowers a rule `head :- body` (or a query, `head == None`) and plans it.
pub(crate) fn lower_rule(
    db: &mut Db,
    builtins: &Builtins,
    head: Option<&ast::Atom>,
    body: &[Literal],
    clause: ast::Clause,
) -> Result<Rule, RulesError> {
    let rels_before = db.rels.len();
    let result = lower_rule_inner(db, builtins, head, body, clause);
    if result.is_err() {
        db.truncate_rels(rels_before);
    }
    result
}

fn lower_rule_inner(
    db: &mut Db,
    builtins: &Builtins,
    head: Option<&ast::Atom>,
    body: &[Literal],
    clause: ast::Clause,
) -> Result<Rule, RulesError> {
    let mut lw = Lowerer { db, builtins, vars: Vec::new() };
    let (head_rel, head_pats) = match head {
        Some(h) => {
            if builtins.lookup(&h.pred).is_some() {
                return Err(RulesError::DefinesBuiltin { name: h.pred.clone(), span: h.span.into() });
            }
            let rel = lw.db.resolve(&h.pred, h.args.len(), h.span)?;
            (Some(rel), h.args.iter().map(|t| lw.pat(t)).collect())
        }
        None => (None, Vec::new()),
    };
    let lits = body.iter().map(|l| lw.lit(l)).collect::<Result<Vec<_>, _>>()?;
    let var_names = lw.vars;
    let head_pats = if head.is_none() { (0..var_names.len() as u32).map(Pat::Var).collect() } else { head_pats };
    let mut slot_rels = Vec::new();
    let mut slot_lits = Vec::new();
    for (i, l) in lits.iter().enumerate() {
        if let Lit::Atom { rel, negated: false, .. } = l {
            slot_rels.push(*rel);
            slot_lits.push(i);
        }
    }
    let n_vars = var_names.len();
    let plan = plan_body(&lits, body, &var_names, None, builtins, &slot_lits)?;
    let why_plan = plan_written(&lits, body, &var_names, builtins, &slot_lits)?;
    check_head(head, &head_pats, &plan, n_vars, &var_names)?;
    let delta_plans = slot_lits
        .iter()
        .map(|&i| plan_body(&lits, body, &var_names, Some(i), builtins, &slot_lits))
        .collect::<Result<Vec<_>, _>>()?;
    let neg_checks = lits
        .iter()
        .enumerate()
        .filter(|(_, l)| matches!(l, Lit::Atom { negated: true, .. }))
        .map(|(i, _)| neg_check(&lits, body, &var_names, i, builtins))
        .collect();
    Ok(Rule {
        id: RuleId(u32::MAX),
        head_rel,
        head: head_pats,
        body: lits,
        var_names,
        slot_rels,
        slot_lits,
        plan,
        delta_plans,
        neg_checks,
        why_plan,
        clause,
    })
}

/// The [`NegCheck`] of negated literal `i`.
fn neg_check(lits: &[Lit], src: &[Literal], names: &[String], i: usize, builtins: &Builtins) -> Option<NegCheck> {
    let Lit::Atom { rel, args, negated: true } = &lits[i] else { return None };
    let mut lits2 = Vec::new();
    let mut src2 = Vec::new();
    let mut at = 0;
    for (j, l) in lits.iter().enumerate() {
        if j == i {
            at = lits2.len();
            lits2.push(Lit::Atom { rel: *rel, args: args.clone(), negated: false });
        } else if matches!(l, Lit::Atom { negated: true, .. }) {
            continue;
        } else {
            lits2.push(l.clone());
        }
        src2.push(src[j].clone());
    }
    let slot_lits: Vec<usize> =
        (0..lits2.len()).filter(|&j| matches!(lits2[j], Lit::Atom { negated: false, .. })).collect();
    let slot_rels = slot_lits
        .iter()
        .map(|&j| match &lits2[j] {
            Lit::Atom { rel, .. } => *rel,
            _ => *rel,
        })
        .collect();
    let delta_slot = slot_lits.iter().position(|&j| j == at)?;
    let plan = plan_body(&lits2, &src2, names, Some(at), builtins, &slot_lits).ok()?;
    Some(NegCheck { plan, slot_rels, delta_slot })
}

fn check_head(
    head: Option<&ast::Atom>,
    pats: &[Pat],
    plan: &Plan,
    n_vars: usize,
    names: &[String],
) -> Result<(), RulesError> {
    let Some(head) = head else { return Ok(()) };
    let mut bound = vec![false; n_vars];
    for s in &plan.steps {
        bind_step(s, &mut bound);
    }
    let mut vs = Vec::new();
    pats.iter().for_each(|p| p.vars(&mut vs));
    if let Some(&v) = vs.iter().find(|&&v| !bound[v as usize]) {
        let name = &names[v as usize];
        return Err(RulesError::Unsafe {
            var: name.clone(),
            reason: "it appears in the head but no positive body atom or `=` binds it",
            span: var_span_atom(head, name).unwrap_or(head.span).into(),
        });
    }
    Ok(())
}

fn bind_step(s: &Step, bound: &mut [bool]) {
    let mut vs = Vec::new();
    match s {
        Step::Atom { args, .. } | Step::Builtin { args, negated: false, .. } => {
            args.iter().for_each(|p| p.vars(&mut vs))
        }
        Step::Bind { target, .. } => target.vars(&mut vs),
        _ => {}
    }
    for v in vs {
        bound[v as usize] = true;
    }
}

fn all_bound(p: &Pat, bound: &[bool]) -> bool {
    let mut vs = Vec::new();
    p.vars(&mut vs);
    vs.iter().all(|&v| bound[v as usize])
}

fn arith_bound(p: &Pat, bound: &[bool]) -> bool {
    let mut vs = Vec::new();
    p.arith_vars(false, &mut vs);
    vs.iter().all(|&v| bound[v as usize])
}

/// How good a positive atom is as the next step of a plan (greater is better).
type Score = (usize, usize, std::cmp::Reverse<usize>);

fn has_var(p: &Pat) -> bool {
    let mut vs = Vec::new();
    p.vars(&mut vs);
    !vs.is_empty()
}

/// Orders the body into a plan; `prefer` is a body index to place as early as possible.
fn plan_body(
    lits: &[Lit],
    src: &[Literal],
    names: &[String],
    prefer: Option<usize>,
    builtins: &Builtins,
    slot_lits: &[usize],
) -> Result<Plan, RulesError> {
    plan_ordered(lits, src, names, prefer, false, builtins, slot_lits)
}

/// The body in written order: at each step the first literal that can run.
fn plan_written(
    lits: &[Lit],
    src: &[Literal],
    names: &[String],
    builtins: &Builtins,
    slot_lits: &[usize],
) -> Result<Plan, RulesError> {
    plan_ordered(lits, src, names, None, true, builtins, slot_lits)
}

fn plan_ordered(
    lits: &[Lit],
    src: &[Literal],
    names: &[String],
    prefer: Option<usize>,
    written: bool,
    builtins: &Builtins,
    slot_lits: &[usize],
) -> Result<Plan, RulesError> {
    let mut bound = vec![false; names.len()];
    let mut remaining: Vec<usize> = (0..lits.len()).collect();
    let mut steps = Vec::new();
    let mut order = Vec::new();
    while !remaining.is_empty() {
        let ready_test = |i: usize, bound: &[bool]| -> bool {
            match &lits[i] {
                Lit::Atom { negated: true, args, .. } | Lit::Builtin { negated: true, args, .. } => {
                    args.iter().all(|p| all_bound(p, bound))
                }
                Lit::Builtin { id, args, .. } => {
                    builtin_ready(*id, args, bound, builtins) && args.iter().all(|p| all_bound(p, bound))
                }
                Lit::Cmp { op: CmpOp::Eq, left, right } => {
                    (all_bound(left, bound) && arith_bound(right, bound))
                        || (all_bound(right, bound) && arith_bound(left, bound))
                        || (all_bound(left, bound) && invert(left, right, bound).is_some())
                        || (all_bound(right, bound) && invert(right, left, bound).is_some())
                }
                Lit::Cmp { left, right, .. } => all_bound(left, bound) && all_bound(right, bound),
                Lit::Atom { .. } => false,
            }
        };
        // the atom joined on the most bound variables (a probe, not a scan), then with the
        // most bound columns, then with the fewest free ones (the narrower probe)
        let atom_ready = |i: usize, bound: &[bool]| -> Option<Score> {
            match &lits[i] {
                Lit::Atom { negated: false, args, .. } if args.iter().all(|p| arith_bound(p, bound)) => {
                    let b = args.iter().filter(|p| all_bound(p, bound)).count();
                    let joined = args.iter().filter(|p| all_bound(p, bound) && has_var(p)).count();
                    Some((joined, b, std::cmp::Reverse(args.len() - b)))
                }
                _ => None,
            }
        };
        let generates = |i: usize, bound: &[bool]| match &lits[i] {
            Lit::Builtin { id, args, negated: false } => {
                builtin_ready(*id, args, bound, builtins) && args.iter().all(|p| arith_bound(p, bound))
            }
            _ => false,
        };
        let in_order = || {
            remaining
                .iter()
                .position(|&i| ready_test(i, &bound) || atom_ready(i, &bound).is_some() || generates(i, &bound))
        };
        let pick = if written { in_order() } else { None };
        let pick = pick
            .or_else(|| remaining.iter().position(|&i| ready_test(i, &bound)))
            .or_else(|| remaining.iter().position(|&i| Some(i) == prefer && atom_ready(i, &bound).is_some()))
            .or_else(|| {
                let mut best: Option<(usize, Score)> = None;
                for (k, &i) in remaining.iter().enumerate() {
                    if let Some(score) = atom_ready(i, &bound) {
                        if best.is_none_or(|(_, s)| score > s) {
                            best = Some((k, score));
                        }
                    }
                }
                best.map(|(k, _)| k)
            })
            .or_else(|| {
                remaining.iter().position(|&i| match &lits[i] {
                    Lit::Builtin { id, args, negated: false } => {
                        builtin_ready(*id, args, &bound, builtins) && args.iter().all(|p| arith_bound(p, &bound))
                    }
                    _ => false,
                })
            });
        let Some(k) = pick else {
            return Err(stuck_error(&lits[remaining[0]], &src[remaining[0]], &bound, builtins, names));
        };
        let i = remaining.remove(k);
        let step = match &lits[i] {
            Lit::Atom { rel, args, negated: false } => {
                let key: Box<[usize]> = (0..args.len()).filter(|&c| all_bound(&args[c], &bound)).collect();
                let slot = slot_lits.iter().position(|&s| s == i).unwrap_or(0);
                Step::Atom { rel: *rel, args: args.clone().into(), key, index: usize::MAX, slot }
            }
            Lit::Atom { rel, args, negated: true } => Step::Neg { rel: *rel, args: args.clone().into() },
            Lit::Builtin { id, args, negated } => {
                Step::Builtin { id: *id, args: args.clone().into(), negated: *negated }
            }
            Lit::Cmp { op, left, right } => {
                let (lb, rb) = (all_bound(left, &bound), all_bound(right, &bound));
                let inverted = match (op, lb, rb) {
                    (CmpOp::Eq, true, false) if !arith_bound(right, &bound) => invert(left, right, &bound),
                    (CmpOp::Eq, false, true) if !arith_bound(left, &bound) => invert(right, left, &bound),
                    _ => None,
                };
                if let Some((x, expr)) = inverted {
                    // `k = ?x + c`: bind ?x = k - c, then check the equation as written
                    let bind = Step::Bind { target: Pat::Var(x), expr };
                    bind_step(&bind, &mut bound);
                    steps.push(bind);
                    order.push(i);
                    steps.push(Step::Test { op: *op, left: left.clone(), right: right.clone() });
                    order.push(i);
                    continue;
                }
                match (op, lb, rb) {
                    (CmpOp::Eq, true, false) => Step::Bind { target: right.clone(), expr: left.clone() },
                    (CmpOp::Eq, false, true) => Step::Bind { target: left.clone(), expr: right.clone() },
                    _ => Step::Test { op: *op, left: left.clone(), right: right.clone() },
                }
            }
        };
        bind_step(&step, &mut bound);
        steps.push(step);
        order.push(i);
    }
    Ok(Plan { steps, lits: order })
}

/// `known = ?x + c` (or `?x - c`, `c + ?x`, `c - ?x`) with `known` and `c` bound and `?x`
/// not: `?x` and the expression that computes it from `known`.
fn invert(known: &Pat, arith: &Pat, bound: &[bool]) -> Option<(u32, Pat)> {
    let Pat::Arith(op, a, b) = arith else { return None };
    let free = |p: &Pat| matches!(p, Pat::Var(v) if !bound[*v as usize]);
    let k = Box::new(known.clone());
    match (op, free(a), free(b)) {
        (ArithOp::Add, true, false) if all_bound(b, bound) => {
            Some((var_of(a)?, Pat::Arith(ArithOp::Sub, k, b.clone())))
        }
        (ArithOp::Sub, true, false) if all_bound(b, bound) => {
            Some((var_of(a)?, Pat::Arith(ArithOp::Add, k, b.clone())))
        }
        (ArithOp::Add, false, true) if all_bound(a, bound) => {
            Some((var_of(b)?, Pat::Arith(ArithOp::Sub, k, a.clone())))
        }
        (ArithOp::Sub, false, true) if all_bound(a, bound) => {
            Some((var_of(b)?, Pat::Arith(ArithOp::Sub, a.clone(), k)))
        }
        _ => None,
    }
}

fn var_of(p: &Pat) -> Option<u32> {
    match p {
        Pat::Var(v) => Some(*v),
        _ => None,
    }
}

fn builtin_ready(id: BuiltinId, args: &[Pat], bound: &[bool], builtins: &Builtins) -> bool {
    let Some(b) = builtins.get(id) else { return false };
    args.iter().zip(&b.modes).all(|(p, m)| *m == ArgMode::Out || all_bound(p, bound))
}

/// The error for a literal that can never run.
fn stuck_error(lit: &Lit, src: &Literal, bound: &[bool], builtins: &Builtins, names: &[String]) -> RulesError {
    let unbound_in = |pats: &[&Pat]| -> Option<u32> {
        let mut vs = Vec::new();
        pats.iter().for_each(|p| p.vars(&mut vs));
        vs.into_iter().find(|&v| !bound[v as usize])
    };
    let (pats, reason): (Vec<&Pat>, &'static str) = match lit {
        Lit::Atom { args, negated: true, .. } | Lit::Builtin { args, negated: true, .. } => {
            (args.iter().collect(), "it appears in a negated literal but no positive body atom or `=` binds it")
        }
        Lit::Builtin { id, args, negated: false } => {
            let modes = builtins.get(*id).map(|b| b.modes.clone()).unwrap_or_default();
            for (pos, (p, m)) in args.iter().zip(&modes).enumerate() {
                if *m == ArgMode::In && !all_bound(p, bound) {
                    let span = match src {
                        Literal::Pos(a) | Literal::Neg(a) => a.args.get(pos).map(Term::span).unwrap_or(a.span),
                        Literal::Cmp { span, .. } => *span,
                    };
                    let name = builtins.get(*id).map(|b| b.name.clone()).unwrap_or_default();
                    return RulesError::BuiltinMode { name, position: pos + 1, span: span.into() };
                }
            }
            (args.iter().collect(), "it appears in an arithmetic expression but nothing binds it")
        }
        Lit::Atom { args, .. } => {
            (args.iter().collect(), "it appears in an arithmetic expression but nothing binds it")
        }
        Lit::Cmp { left, right, .. } => {
            (vec![left, right], "it appears in a comparison but no positive body atom or `=` binds it")
        }
    };
    let var = unbound_in(&pats);
    let name = var.and_then(|v| names.get(v as usize).cloned()).unwrap_or_default();
    let span = var_span_lit(src, &name).unwrap_or_else(|| lit_span(src));
    RulesError::Unsafe { var: name, reason, span: span.into() }
}

pub(crate) fn lit_terms(l: &Literal) -> Vec<&Term> {
    match l {
        Literal::Pos(a) | Literal::Neg(a) => a.args.iter().collect(),
        Literal::Cmp { left, right, .. } => vec![left, right],
    }
}

pub(crate) fn lit_span(l: &Literal) -> Span {
    match l {
        Literal::Pos(a) | Literal::Neg(a) => a.span,
        Literal::Cmp { span, .. } => *span,
    }
}

fn term_var_names(t: &Term, out: &mut Vec<String>) {
    match t {
        Term::Var(n, _) => out.push(n.clone()),
        Term::Compound(_, xs, _) | Term::List(xs, _) => xs.iter().for_each(|x| term_var_names(x, out)),
        Term::Arith(_, a, b, _) => {
            term_var_names(a, out);
            term_var_names(b, out);
        }
        _ => {}
    }
}

fn term_var_span(t: &Term, name: &str) -> Option<Span> {
    match t {
        Term::Var(n, s) if n == name => Some(*s),
        Term::Compound(_, xs, _) | Term::List(xs, _) => xs.iter().find_map(|x| term_var_span(x, name)),
        Term::Arith(_, a, b, _) => term_var_span(a, name).or_else(|| term_var_span(b, name)),
        _ => None,
    }
}

fn var_span_atom(a: &ast::Atom, name: &str) -> Option<Span> {
    a.args.iter().find_map(|t| term_var_span(t, name))
}

fn var_span_lit(l: &Literal, name: &str) -> Option<Span> {
    lit_terms(l).into_iter().find_map(|t| term_var_span(t, name))
}

/// Interns a ground fact; a variable makes it unsafe.
pub(crate) fn lower_fact(
    db: &mut Db,
    builtins: &Builtins,
    atom: &ast::Atom,
) -> Result<(RelId, Vec<ValueId>), RulesError> {
    if builtins.lookup(&atom.pred).is_some() {
        return Err(RulesError::DefinesBuiltin { name: atom.pred.clone(), span: atom.span.into() });
    }
    let mut values = Vec::with_capacity(atom.args.len());
    for t in &atom.args {
        match db.interner.ground_term(t) {
            Some(v) => values.push(v),
            None => {
                let mut names = Vec::new();
                term_var_names(t, &mut names);
                return Err(match names.first() {
                    Some(n) => RulesError::Unsafe {
                        var: n.clone(),
                        reason: "a fact must be ground",
                        span: term_var_span(t, n).unwrap_or(atom.span).into(),
                    },
                    None => RulesError::BadArithmetic { span: t.span().into() },
                });
            }
        }
    }
    let rel = db.resolve(&atom.pred, atom.args.len(), atom.span)?;
    Ok((rel, values))
}

/// Whether a compound node has functor `f` and `n` arguments.
pub(crate) fn node_args(node: Option<&Node>, f: ValueId, n: usize) -> Option<&[ValueId]> {
    match node? {
        Node::Compound(g, args) if *g == f && args.len() == n => Some(args),
        _ => None,
    }
}
