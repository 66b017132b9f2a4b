//! Proof trees of derived facts (text, JSON, DOT), query answers, and why-not reports for facts that do not hold.
//!
//! Every derived row records the rule and premise rows of the lowest-height derivation the
//! evaluator found (height = 1 + the greatest premise height, base facts 0), as Soufflé's
//! provenance does: semi-naive evaluation enumerates every derivation once, when its last
//! premise arrives, and a derivation lower than the recorded one replaces it (a premise whose
//! height drops later does not propagate upward, as in Soufflé). A proof is rebuilt by
//! following those records down to base facts; heights strictly decrease along it. The
//! conditions a rule checked besides its premises (comparisons, negations, built-ins) are
//! shown instantiated under the binding recovered from the head and the premises.

use std::fmt::Write as _;

use crate::lang::ast::{Atom, ClauseKind, Literal, Term};

use super::eval::{match_pat, Ctx, Range, Sink};
use super::program::{Pat, Step};
use super::relation::{Db, BASE};
use super::value::{arith, write_quoted, Interner, Value, ValueId};
use super::{Engine, FactId, RuleId, RulesError};

/// One answer of a query: its variables' values (facts-language text) in order of first
/// appearance, and the tuples its positive atoms matched.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Answer {
    pub bindings: Vec<(String, String)>,
    /// The same values as syntax-tree terms.
    #[serde(skip)]
    pub values: std::collections::HashMap<String, Term>,
    pub premises: Vec<FactId>,
}

impl Answer {
    /// `?x = a, ?y = 1`, or `yes` for a query without variables.
    pub fn to_text(&self) -> String {
        if self.bindings.is_empty() {
            return "yes".into();
        }
        self.bindings.iter().map(|(n, v)| format!("{} = {v}", var_text(n))).collect::<Vec<_>>().join(", ")
    }
}

/// A fact as the engine holds it: a relation and ground values.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Fact {
    pub pred: String,
    pub args: Vec<Value>,
}

impl Fact {
    /// The fact as a syntax-tree atom (empty spans).
    pub fn to_atom(&self) -> Atom {
        Atom::new(self.pred.clone(), self.args.iter().map(Value::to_term).collect())
    }
    /// Its arguments as syntax-tree terms.
    pub fn arg_terms(&self) -> Vec<Term> {
        self.args.iter().map(Value::to_term).collect()
    }
}

impl std::fmt::Display for Fact {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&atom_text(&self.pred, &self.args))
    }
}

/// A proof tree: a fact, the rule that derived it (none for a base fact), the instantiated
/// conditions the rule checked, and the proofs of its premises. The fact and the rule are
/// held as the engine's own terms (`head`, `clause`) and, for printing, as text.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Proof {
    /// The fact's text, `p(a, 1)`.
    pub fact: String,
    /// The fact itself.
    #[serde(skip)]
    pub head: Fact,
    pub rule: Option<RuleId>,
    pub rule_text: Option<String>,
    /// The rule as written (its variables as in the program).
    #[serde(skip)]
    pub clause: Option<crate::lang::ast::Clause>,
    pub height: u32,
    pub conditions: Vec<String>,
    /// The same conditions as syntax-tree literals.
    #[serde(skip)]
    pub condition_literals: Vec<Literal>,
    pub premises: Vec<Proof>,
    /// For each premise, the index (in the rule body as written) of the literal it matched.
    pub premise_literals: Vec<usize>,
    /// The node budget ran out (or provenance was off): premises are missing.
    pub truncated: bool,
}

impl Proof {
    /// An indented tree, one fact per line.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        self.write_text(0, &mut s);
        s
    }

    fn write_text(&self, depth: usize, s: &mut String) {
        let pad = "  ".repeat(depth);
        match (&self.rule, &self.rule_text) {
            (Some(r), Some(t)) => {
                let _ = writeln!(s, "{pad}{}  [rule {}: {t}]", self.fact, r.0);
            }
            _ => {
                let _ = writeln!(s, "{pad}{}  [fact]", self.fact);
            }
        }
        for c in &self.conditions {
            let _ = writeln!(s, "{pad}  where {c}");
        }
        for p in &self.premises {
            p.write_text(depth + 1, s);
        }
        if self.truncated {
            let _ = writeln!(s, "{pad}  ...");
        }
    }

    /// The tree as JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// The tree as a Graphviz digraph, premises pointing to what they prove.
    pub fn to_dot(&self) -> String {
        let mut s = String::from("digraph proof {\n  node [shape=box];\n");
        let mut next = 0;
        self.write_dot(&mut s, &mut next);
        s.push_str("}\n");
        s
    }

    fn write_dot(&self, s: &mut String, next: &mut usize) -> usize {
        let me = *next;
        *next += 1;
        let _ = writeln!(s, "  n{me} [label={}];", dot_quote(&self.fact));
        for c in &self.conditions {
            let id = *next;
            *next += 1;
            let _ = writeln!(s, "  n{id} [shape=ellipse, label={}];", dot_quote(c));
            let _ = writeln!(s, "  n{id} -> n{me};");
        }
        for p in &self.premises {
            let child = p.write_dot(s, next);
            let label = self.rule.map(|r| format!(" [label=\"rule {}\"]", r.0)).unwrap_or_default();
            let _ = writeln!(s, "  n{child} -> n{me}{label};");
        }
        me
    }

    /// The base facts the proof rests on, left to right.
    pub fn leaves(&self) -> Vec<&str> {
        if self.premises.is_empty() && self.rule.is_none() {
            return vec![&self.fact];
        }
        self.premises.iter().flat_map(|p| p.leaves()).collect()
    }
}

fn dot_quote(s: &str) -> String {
    let mut q = String::new();
    let _ = write_quoted(&mut q, s);
    q
}

/// Why a fact does not hold: each rule whose head unifies with it and the first body literal
/// that fails under the best partial binding found.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct WhyNot {
    pub fact: String,
    /// The fact holds after all (see its proof).
    pub holds: bool,
    pub candidates: Vec<Candidate>,
}

/// A rule that could derive the fact.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Candidate {
    pub rule: RuleId,
    pub rule_text: String,
    /// Index (in the rule body as written) of the literal that fails, if any.
    pub failed_literal: Option<usize>,
    /// That literal under the best partial binding.
    pub literal_text: Option<String>,
    /// That literal under the best partial binding, as a syntax-tree literal (unbound
    /// variables kept).
    #[serde(skip)]
    pub literal: Option<Literal>,
    /// The best partial binding (variables bound so far).
    pub binding: Vec<(String, String)>,
    /// The same binding as terms.
    #[serde(skip)]
    pub values: std::collections::HashMap<String, Term>,
    /// The search budget ran out before every binding was tried.
    pub exhausted: bool,
}

impl WhyNot {
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        if self.holds {
            let _ = writeln!(s, "{} holds", self.fact);
            return s;
        }
        let _ = writeln!(s, "why not {}?", self.fact);
        if self.candidates.is_empty() {
            let _ = writeln!(s, "  it is not a fact and no rule head unifies with it");
        }
        for c in &self.candidates {
            let _ = writeln!(s, "  rule {}: {}", c.rule.0, c.rule_text);
            let binding =
                c.binding.iter().map(|(n, v)| format!("{} = {v}", var_text(n))).collect::<Vec<_>>().join(", ");
            match (&c.failed_literal, &c.literal_text) {
                (Some(i), Some(t)) => {
                    let _ = writeln!(s, "    fails at literal {}: {t}  (with {binding})", i + 1);
                }
                _ => {
                    let _ = writeln!(s, "    no literal fails (with {binding})");
                }
            }
            if c.exhausted {
                let _ = writeln!(s, "    (search budget exhausted)");
            }
        }
        s
    }
}

impl Engine {
    /// The proof of a tuple: its lowest-height recorded derivation, down to base facts.
    pub fn proof(&self, id: FactId) -> Option<Proof> {
        let mut budget = self.config.max_proof_nodes.max(1);
        self.proof_node(id, &mut budget)
    }

    fn proof_node(&self, id: FactId, budget: &mut usize) -> Option<Proof> {
        let rel = self.db.rels.get(id.rel.index())?;
        let origin = *rel.origins.get(id.row as usize)?;
        let (pred, args) = self.fact(id)?;
        let head = Fact { pred, args };
        let mut node = Proof {
            fact: head.to_string(),
            head,
            rule: None,
            rule_text: None,
            clause: None,
            height: origin.height,
            conditions: Vec::new(),
            condition_literals: Vec::new(),
            premises: Vec::new(),
            premise_literals: Vec::new(),
            truncated: false,
        };
        if origin.rule == BASE {
            return Some(node);
        }
        let rule = self.rules.get(origin.rule as usize)?;
        node.rule = Some(rule.id);
        node.rule_text = Some(clause_text(&rule.clause));
        node.clause = Some(rule.clause.clone());
        let k = rule.slot_rels.len();
        let start = origin.premises as usize;
        let rows = match rel.premises.get(start..start + k) {
            Some(rows) if self.config.provenance => rows,
            _ => {
                node.truncated = true;
                return Some(node);
            }
        };
        if *budget == 0 {
            node.truncated = true;
            return Some(node);
        }
        *budget -= 1;
        (node.conditions, node.condition_literals) = self.conditions(rule, rel.row(id.row), rows).into_iter().unzip();
        for (s, &row) in rows.iter().enumerate() {
            let pid = FactId { rel: rule.slot_rels[s], row };
            if let Some(p) = self.proof_node(pid, budget) {
                node.premises.push(p);
                node.premise_literals.push(rule.slot_lits.get(s).copied().unwrap_or(usize::MAX));
            }
        }
        Some(node)
    }

    /// The rule's non-premise literals under the binding recovered from head and premises.
    fn conditions(&self, rule: &super::program::Rule, head: &[ValueId], rows: &[u32]) -> Vec<(String, Literal)> {
        let interner = &self.db.interner;
        let mut binding = vec![ValueId::NONE; rule.var_names.len()];
        let mut trail = Vec::new();
        for (p, &v) in rule.head.iter().zip(head) {
            match_pat(p, v, &mut binding, &mut trail, interner);
        }
        for (s, &row) in rows.iter().enumerate() {
            let (Some(&rel), Some(&li)) = (rule.slot_rels.get(s), rule.slot_lits.get(s)) else { continue };
            if let Some(super::program::Lit::Atom { args, .. }) = rule.body.get(li) {
                let t = self.db.rel(rel).row(row);
                for (p, &v) in args.iter().zip(t) {
                    match_pat(p, v, &mut binding, &mut trail, interner);
                }
            }
        }
        let mut values: Vec<Option<Value>> =
            binding.iter().map(|&v| (v != ValueId::NONE).then(|| interner.get(v))).collect();
        // Variables bound by `=` or by built-in outputs.
        for step in &rule.plan.steps {
            match step {
                Step::Bind { target: Pat::Var(v), expr } if values.get(*v as usize).is_some_and(Option::is_none) => {
                    values[*v as usize] = owned(expr, &values, interner);
                }
                Step::Builtin { id, args, negated: false } => {
                    let Some(b) = self.builtins.get(*id) else { continue };
                    let call: Vec<Option<Value>> = args.iter().map(|p| owned(p, &values, interner)).collect();
                    if call.iter().all(Option::is_some) {
                        continue;
                    }
                    let results = (b.f)(&call);
                    let fits = |t: &Vec<Value>| {
                        t.len() == call.len() && t.iter().zip(&call).all(|(x, c)| c.as_ref().is_none_or(|c| c == x))
                    };
                    if let Some(t) = results.iter().find(|t| fits(t)) {
                        for (p, x) in args.iter().zip(t) {
                            if let Pat::Var(v) = p {
                                if let Some(slot @ None) = values.get_mut(*v as usize) {
                                    *slot = Some(x.clone());
                                }
                            }
                        }
                    }
                }
                _ => {}
            }
        }
        let sub = |name: &str| -> Option<String> {
            let i = rule.var_names.iter().position(|n| n == name)?;
            values.get(i)?.as_ref().map(|v| v.to_string())
        };
        let terms: std::collections::HashMap<String, Term> = rule
            .var_names
            .iter()
            .zip(&values)
            .filter_map(|(n, v)| Some((n.clone(), v.as_ref()?.to_term())))
            .collect();
        rule.clause
            .body
            .iter()
            .enumerate()
            .filter(|(i, _)| !rule.slot_lits.contains(i))
            .map(|(_, l)| (literal_text(l, &sub), crate::lang::term::substitute_literal(l, &terms)))
            .collect()
    }

    /// Why `atom` does not hold: for each rule whose head unifies with it, the first body
    /// literal that fails under the best partial binding, the body taken in its written order
    /// (so the closest failing condition is the one a reader of the rule meets first).
    pub fn why_not(&mut self, atom: &Atom) -> Result<WhyNot, RulesError> {
        if !self.evaluated || !self.compiled {
            self.evaluate();
        }
        let fact = {
            let mut s = String::new();
            atom_term_text(atom, &|_| None, &mut s);
            s
        };
        let Some(&rel) = self.db.by_name.get(&atom.pred) else {
            return Ok(WhyNot { fact, holds: false, candidates: Vec::new() });
        };
        if self.db.rel(rel).arity != atom.args.len() {
            return Err(RulesError::ArityClash {
                pred: atom.pred.clone(),
                expected: self.db.rel(rel).arity,
                found: atom.args.len(),
                span: atom.span.into(),
                first: self.db.first_use.get(rel.index()).map(|s| (*s).into()),
            });
        }
        let Some(goal) = atom.args.iter().map(|t| self.db.interner.ground_term(t)).collect::<Option<Vec<_>>>() else {
            return Err(RulesError::Unsafe {
                var: first_var(atom).unwrap_or_default(),
                reason: "why-not needs a ground fact",
                span: atom.span.into(),
            });
        };
        if self.db.rel(rel).find(&goal).is_some() {
            return Ok(WhyNot { fact, holds: true, candidates: Vec::new() });
        }
        let mut candidates = Vec::new();
        let budget = self.config.why_not_budget;
        for rule in &self.rules {
            if rule.head_rel != Some(rel) {
                continue;
            }
            let mut binding = vec![ValueId::NONE; rule.var_names.len()];
            let mut trail = Vec::new();
            let unifies =
                rule.head.iter().zip(&goal).all(|(p, &v)| match_pat(p, v, &mut binding, &mut trail, &self.db.interner));
            if !unifies {
                continue;
            }
            let ranges: Vec<Range> = rule.slot_rels.iter().map(|r| Range::full(self.db.rel(*r))).collect();
            super::eval::activate_indexes(&mut self.db, &rule.why_plan, &ranges);
            let mut sink = Deepest { budget, deepest: 0, best: binding.clone(), found: false, exhausted: false };
            {
                let Db { interner, rels, .. } = &mut self.db;
                let mut cx = Ctx { rels, interner, builtins: &self.builtins };
                super::eval::run(&mut cx, &rule.why_plan, &ranges, binding, &mut sink);
            }
            let interner = &self.db.interner;
            let best: Vec<(String, Value)> = rule
                .var_names
                .iter()
                .zip(&sink.best)
                .filter(|(_, v)| **v != ValueId::NONE)
                .map(|(n, v)| (n.clone(), interner.get(*v)))
                .collect();
            let bound: Vec<(String, String)> = best.iter().map(|(n, v)| (n.clone(), v.to_string())).collect();
            let values: std::collections::HashMap<String, Term> = best.iter().map(|(n, v)| (n.clone(), v.to_term())).collect();
            let (failed_literal, literal_text, literal) = if sink.found {
                (None, None, None)
            } else {
                let li = rule.why_plan.lits.get(sink.deepest).copied();
                let lit = li.and_then(|i| rule.clause.body.get(i));
                let text = lit.map(|l| {
                    let sub = |name: &str| bound.iter().find(|(n, _)| n == name).map(|(_, v)| v.clone());
                    literal_text(l, &sub)
                });
                (li, text, lit.map(|l| crate::lang::term::substitute_literal(l, &values)))
            };
            candidates.push(Candidate {
                rule: rule.id,
                rule_text: clause_text(&rule.clause),
                failed_literal,
                literal_text,
                literal,
                binding: bound,
                values,
                exhausted: sink.exhausted,
            });
        }
        Ok(WhyNot { fact, holds: false, candidates })
    }
}

/// Tracks the deepest step a join reaches and the binding on first reaching it.
struct Deepest {
    budget: usize,
    deepest: usize,
    best: Vec<ValueId>,
    found: bool,
    exhausted: bool,
}

impl Sink for Deepest {
    fn emit(&mut self, _cx: &mut Ctx<'_>, _binding: &[ValueId], _rows: &[u32]) -> bool {
        self.found = true;
        false
    }
    fn enter(&mut self, depth: usize, binding: &[ValueId]) -> bool {
        if self.budget == 0 {
            self.exhausted = true;
            return false;
        }
        self.budget -= 1;
        if depth > self.deepest {
            self.deepest = depth;
            self.best = binding.to_vec();
        }
        true
    }
}

/// The owned value of a pattern under owned bindings.
fn owned(p: &Pat, values: &[Option<Value>], interner: &Interner) -> Option<Value> {
    match p {
        Pat::Var(v) => values.get(*v as usize)?.clone(),
        Pat::Const(c) => Some(interner.get(*c)),
        Pat::Compound(f, xs) => {
            let name = match interner.get(*f) {
                Value::Sym(s) => s,
                other => other.to_string(),
            };
            Some(Value::Compound(name, xs.iter().map(|x| owned(x, values, interner)).collect::<Option<_>>()?))
        }
        Pat::List(xs) => Some(Value::List(xs.iter().map(|x| owned(x, values, interner)).collect::<Option<_>>()?)),
        Pat::Arith(op, a, b) => match (owned(a, values, interner)?, owned(b, values, interner)?) {
            (Value::Num(x), Value::Num(y)) => arith(*op, x, y).map(Value::Num),
            _ => None,
        },
    }
}

fn first_var(a: &Atom) -> Option<String> {
    fn go(t: &Term) -> Option<String> {
        match t {
            Term::Var(n, _) => Some(n.clone()),
            Term::Compound(_, xs, _) | Term::List(xs, _) => xs.iter().find_map(go),
            Term::Arith(_, a, b, _) => go(a).or_else(|| go(b)),
            _ => None,
        }
    }
    a.args.iter().find_map(go)
}

/// `?name` (names are stored without the `?`; a stored `?` is not doubled).
pub(crate) fn var_text(name: &str) -> String {
    if name.starts_with('?') {
        name.to_string()
    } else {
        format!("?{name}")
    }
}

/// `p(v1, ..., vn)`, or `p` for arity 0.
pub(crate) fn atom_text(pred: &str, values: &[Value]) -> String {
    if values.is_empty() {
        pred.to_string()
    } else {
        format!("{pred}{}", tuple_text(values))
    }
}

/// `(v1, ..., vn)`
pub(crate) fn tuple_text(values: &[Value]) -> String {
    let inner: Vec<String> = values.iter().map(|v| v.to_string()).collect();
    format!("({})", inner.join(", "))
}

type Subst<'a> = &'a dyn Fn(&str) -> Option<String>;

/// A clause in facts-language syntax.
pub(crate) fn clause_text(c: &crate::lang::ast::Clause) -> String {
    let mut s = String::new();
    atom_term_text(&c.head, &|_| None, &mut s);
    if !c.body.is_empty() || c.kind != ClauseKind::Fact {
        s.push_str(if c.kind == ClauseKind::Definition { " := " } else { " :- " });
        let lits: Vec<String> = c.body.iter().map(|l| literal_text(l, &|_| None)).collect();
        s.push_str(&lits.join(", "));
    }
    s.push('.');
    s
}

/// A body literal with variables replaced where `sub` knows them.
pub(crate) fn literal_text(l: &Literal, sub: Subst<'_>) -> String {
    let mut s = String::new();
    match l {
        Literal::Pos(a) => atom_term_text(a, sub, &mut s),
        Literal::Neg(a) => {
            s.push_str("not ");
            atom_term_text(a, sub, &mut s);
        }
        Literal::Cmp { op, left, right, .. } => {
            term_text(left, sub, &mut s);
            let _ = write!(s, " {op} ");
            term_text(right, sub, &mut s);
        }
    }
    s
}

fn atom_term_text(a: &Atom, sub: Subst<'_>, s: &mut String) {
    s.push_str(&a.pred);
    if !a.args.is_empty() {
        s.push('(');
        seq_text(&a.args, sub, s);
        s.push(')');
    }
}

fn seq_text(ts: &[Term], sub: Subst<'_>, s: &mut String) {
    for (i, t) in ts.iter().enumerate() {
        if i > 0 {
            s.push_str(", ");
        }
        term_text(t, sub, s);
    }
}

fn term_text(t: &Term, sub: Subst<'_>, s: &mut String) {
    match t {
        Term::Num(x, _) => {
            let x = if *x == 0.0 { 0.0 } else { *x };
            let _ = write!(s, "{x}");
        }
        Term::Sym(x, _) => s.push_str(x),
        Term::Str(x, _) => {
            let _ = write_quoted(s, x);
        }
        Term::Var(n, _) => match sub(n) {
            Some(v) => s.push_str(&v),
            None => s.push_str(&var_text(n)),
        },
        Term::Compound(f, xs, _) => {
            s.push_str(f);
            s.push('(');
            seq_text(xs, sub, s);
            s.push(')');
        }
        Term::List(xs, _) => {
            s.push('[');
            seq_text(xs, sub, s);
            s.push(']');
        }
        Term::Arith(op, a, b, _) => {
            for (k, x) in [a, b].into_iter().enumerate() {
                if k == 1 {
                    let _ = write!(s, " {op} ");
                }
                if matches!(**x, Term::Arith(..)) {
                    s.push('(');
                    term_text(x, sub, s);
                    s.push(')');
                } else {
                    term_text(x, sub, s);
                }
            }
        }
    }
}
