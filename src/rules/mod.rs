//! The rule engine: runtime Datalog over facts-language terms, with stratified negation, host built-ins, incremental evaluation and provenance.
//!
//! An [`Engine`] takes syntax-tree clauses it has never seen at compile time (`lang::ast`),
//! lowers them to checked rules over interned values, evaluates them bottom-up (semi-naive,
//! stratum by stratum) and records, for every derived tuple, the rule and premises of its
//! lowest-height derivation found, so any fact can produce its proof tree.
//!
//! ```text
//! let mut engine = Engine::new(Config::default());
//! engine.register_builtin("touching", 2, &[ArgMode::In, ArgMode::In], |args| ...)?;
//! engine.load(&module)?;            // facts, rules and definitions; queries are ignored
//! engine.evaluate();                // from scratch the first time
//! engine.add_facts(&new_atoms)?;    // incremental: only the consequences of the new facts
//! for answer in engine.query(&query)? {
//!     for proof in engine.answer_proofs(&answer) { println!("{}", proof.to_text()); }
//! }
//! ```
//!
//! Code map: `value` interns terms; `relation` stores tuples, indexes and origins;
//! `program` lowers clauses and plans bodies; `strata` orders the strata; `eval` is the
//! semi-naive and incremental evaluator; `naive` the from-scratch oracle; `provenance` builds
//! proofs and why-not reports; `builtin` holds host predicates.
//!
//! Architecture invariant: the engine knows nothing of geometry, of the store or of files;
//! built-ins are the only way host knowledge enters, as functions on values.
//!
//! Semantics worth knowing: arithmetic is on numbers only; a literal whose arithmetic fails
//! (a non-number, division by zero) is false. Comparisons order numbers numerically and
//! other values by a fixed total order (numbers < symbols < strings < compounds < lists).
//! A [`FactId`] of a derived tuple stays valid until an incremental evaluation recomputes its
//! stratum (see [`Engine::add_facts`]); base facts keep their ids.

mod builtin;
mod eval;
mod naive;
mod program;
mod provenance;
mod relation;
mod strata;
mod value;

#[cfg(test)]
mod tests;

use std::collections::{BTreeMap, BTreeSet, HashSet};
use std::sync::Arc;

use crate::lang::ast::{self, ClauseKind, Item};

pub use builtin::{ArgMode, BuiltinFn, BuiltinId};
pub use eval::EvalStats;

pub use provenance::{Answer, Candidate, Fact, Proof, WhyNot};
pub use value::Value;

use eval::{Ctx, Range, Sink, Start};
use program::{lower_fact, lower_rule, Rule};
use relation::{Db, Inserted, Origin, BASE};
use strata::Stratum;
use value::ValueId;

/// A relation (predicate name with its fixed arity).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
pub struct RelId(pub(crate) u32);

impl RelId {
    pub(crate) fn index(self) -> usize {
        self.0 as usize
    }
}

/// A rule of the program, in the order it was loaded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
pub struct RuleId(pub(crate) u32);

impl RuleId {
    pub(crate) fn index(self) -> usize {
        self.0 as usize
    }
}

/// A tuple of a relation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
pub struct FactId {
    rel: RelId,
    row: u32,
}

impl FactId {
    pub fn rel(self) -> RelId {
        self.rel
    }
}

/// Engine settings.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Config {
    /// Record each derived tuple's rule and premises (needed for proofs).
    pub provenance: bool,
    /// Largest proof tree built; deeper parts are cut off and marked `truncated`.
    pub max_proof_nodes: usize,
    /// Join steps a why-not search may take per candidate rule.
    pub why_not_budget: usize,
    /// Build every index the rules can probe at the end of an evaluation, so that the first
    /// incremental insertion does not pay for the indexes only delta joins use.
    pub warm_indexes: bool,
    /// Budget: tuples the rules may derive in one evaluation before it stops.
    pub max_derived: usize,
    /// Budget: milliseconds one evaluation may take before it stops.
    pub max_millis: u64,
}

/// The evaluation budgets a command gives every engine it builds ([`Config::max_derived`],
/// [`Config::max_millis`]); the defaults are [`MAX_DERIVED`] and [`MAX_MILLIS`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EvalBudget {
    pub max_derived: usize,
    pub max_millis: u64,
}

impl Default for EvalBudget {
    fn default() -> EvalBudget {
        EvalBudget { max_derived: MAX_DERIVED, max_millis: MAX_MILLIS }
    }
}

impl Config {
    /// These settings with `budget`'s limits.
    pub fn with_budget(self, budget: EvalBudget) -> Config {
        Config { max_derived: budget.max_derived, max_millis: budget.max_millis, ..self }
    }
}

/// Default [`Config::max_derived`]: far beyond any episode's model (thousands of tuples).
pub const MAX_DERIVED: usize = 1_000_000;
/// Default [`Config::max_millis`].
pub const MAX_MILLIS: u64 = 10_000;

impl Default for Config {
    fn default() -> Config {
        Config { provenance: true, max_proof_nodes: 2000, why_not_budget: 100_000, warm_indexes: true, max_derived: MAX_DERIVED, max_millis: MAX_MILLIS }
    }
}

/// Why an evaluation stopped before its fixpoint: the budget it ran out of, and the rule that
/// derived the most in the stratum it was evaluating (the one that keeps growing).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Stopped {
    pub limit: Limit,
    pub rule: RuleId,
}

/// A budget of [`Config`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Limit {
    /// More than this many derived tuples.
    Derived(usize),
    /// More than this many milliseconds.
    Millis(u64),
    /// A value nested deeper than this (the facts language's limit).
    Depth(usize),
}

impl std::fmt::Display for Limit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Limit::Derived(n) => write!(f, "derived more than {n} facts (the budget; raise it with --max-facts)"),
            Limit::Millis(ms) => write!(f, "ran for more than {:.1} s (the budget; raise it with --max-seconds)", *ms as f64 / 1000.0),
            Limit::Depth(n) => write!(f, "built a term nested more than {n} deep (the facts language's limit)"),
        }
    }
}

/// Errors of loading rules, facts, queries and built-ins.
#[derive(Debug, Clone, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum RulesError {
    #[error("unsafe variable ?{var}: {reason}")]
    #[diagnostic(
        code(rules::unsafe_variable),
        help("bind it in a positive body atom, or with `?{var} = expression`, before this use")
    )]
    Unsafe {
        var: String,
        reason: &'static str,
        #[label("?{var} is not bound here")]
        span: miette::SourceSpan,
    },
    #[error("rule evaluation stopped: it {limit}; the rule that keeps growing: {rule}")]
    #[diagnostic(code(rules::budget), help("a rule that makes new values from old ones (`?y = ?x + 1`, `f(?x)`) derives without end"))]
    Budget {
        limit: Limit,
        rule: String,
        #[label("this rule keeps deriving")]
        span: miette::SourceSpan,
    },
    #[error("the program cannot be stratified: negation through recursion ({cycle})")]
    #[diagnostic(code(rules::unstratifiable), help("a relation must not depend on its own negation"))]
    Unstratifiable {
        cycle: String,
        #[label("this negation is on the cycle")]
        span: miette::SourceSpan,
    },
    #[error("`{pred}` is used with {found} arguments but has {expected}")]
    #[diagnostic(code(rules::arity_clash))]
    ArityClash {
        pred: String,
        expected: usize,
        found: usize,
        #[label("{found} arguments here")]
        span: miette::SourceSpan,
        #[label("first used with {expected} here")]
        first: Option<miette::SourceSpan>,
    },
    #[error("built-in `{name}` takes {expected} arguments, found {found}")]
    #[diagnostic(code(rules::builtin_arity))]
    BuiltinArity {
        name: String,
        expected: usize,
        found: usize,
        #[label("{found} arguments here")]
        span: miette::SourceSpan,
    },
    #[error("built-in `{name}` needs argument {position} bound when it is called, and nothing binds it")]
    #[diagnostic(code(rules::builtin_mode), help("bind the argument in a positive body atom or with `=`"))]
    BuiltinMode {
        name: String,
        position: usize,
        #[label("unbound input of `{name}`")]
        span: miette::SourceSpan,
    },
    #[error("`{name}` is a built-in and cannot be defined by a fact or rule")]
    #[diagnostic(code(rules::defines_builtin))]
    DefinesBuiltin {
        name: String,
        #[label("defined here")]
        span: miette::SourceSpan,
    },
    #[error("`{name}` is already a built-in or a relation")]
    #[diagnostic(code(rules::builtin_clash), help("register built-ins before loading rules and facts"))]
    BuiltinClash { name: String },
    #[error("built-in `{name}`: {modes} argument modes given for arity {arity}")]
    #[diagnostic(code(rules::builtin_modes))]
    BadMode { name: String, arity: usize, modes: usize },
    #[error("this arithmetic cannot be evaluated (division by zero or not a number)")]
    #[diagnostic(code(rules::bad_arithmetic))]
    BadArithmetic {
        #[label("here")]
        span: miette::SourceSpan,
    },
}

/// A Datalog engine over one program and its facts.
#[derive(Clone, Debug)]
pub struct Engine {
    config: Config,
    builtins: builtin::Builtins,
    db: Db,
    rules: Vec<Rule>,
    strata: Vec<Stratum>,
    /// Indexes are attached and strata current for `rules`.
    compiled: bool,
    /// The model was computed for the current rules (later facts are a pending delta).
    evaluated: bool,
    /// Relation lengths at the end of the last evaluation.
    marks: Vec<u32>,
    /// The last evaluation ran out of budget: the model is incomplete.
    stopped: Option<Stopped>,
}

impl Default for Engine {
    fn default() -> Engine {
        Engine::new(Config::default())
    }
}

impl Engine {
    pub fn new(config: Config) -> Engine {
        Engine {
            config,
            builtins: Default::default(),
            db: Db::default(),
            rules: Vec::new(),
            strata: Vec::new(),
            compiled: true,
            evaluated: false,
            marks: Vec::new(),
            stopped: None,
        }
    }

    /// Registers a built-in predicate `name/arity`. `mode[i]` says whether argument `i` must
    /// be bound when it is called; `f` gets each argument (`None` when free) and returns the
    /// matching full tuples. Register built-ins before loading rules that use them.
    pub fn register_builtin(
        &mut self,
        name: &str,
        arity: usize,
        mode: &[ArgMode],
        f: impl Fn(&[Option<Value>]) -> Vec<Vec<Value>> + Send + Sync + 'static,
    ) -> Result<BuiltinId, RulesError> {
        if mode.len() != arity {
            return Err(RulesError::BadMode { name: name.to_string(), arity, modes: mode.len() });
        }
        if self.builtins.lookup(name).is_some() || self.db.by_name.contains_key(name) {
            return Err(RulesError::BuiltinClash { name: name.to_string() });
        }
        Ok(self.builtins.add(name, mode.to_vec(), Arc::new(f)))
    }

    /// Adds the facts, rules and definitions of `module` (blocks included; queries are
    /// ignored). All or nothing: on an error nothing is added.
    pub fn load(&mut self, module: &ast::Module) -> Result<(), RulesError> {
        let mut clauses = Vec::new();
        collect_clauses(&module.items, &mut clauses);
        self.add_clauses(&clauses)
    }

    /// Adds clauses (all or nothing).
    pub fn add_clauses(&mut self, clauses: &[&ast::Clause]) -> Result<(), RulesError> {
        let rels_before = self.db.rels.len();
        let result = self.add_clauses_inner(clauses);
        if result.is_err() {
            self.db.truncate_rels(rels_before);
        }
        result
    }

    fn add_clauses_inner(&mut self, clauses: &[&ast::Clause]) -> Result<(), RulesError> {
        let mut facts = Vec::new();
        let mut new_rules = Vec::new();
        for c in clauses {
            if c.kind == ClauseKind::Fact && c.body.is_empty() {
                facts.push(lower_fact(&mut self.db, &self.builtins, &c.head)?);
            } else {
                let mut r = lower_rule(&mut self.db, &self.builtins, Some(&c.head), &c.body, (*c).clone())?;
                r.id = RuleId((self.rules.len() + new_rules.len()) as u32);
                new_rules.push(r);
            }
        }
        if !new_rules.is_empty() {
            let all: Vec<Rule> = self.rules.iter().chain(&new_rules).cloned().collect();
            strata::stratify(&all, self.db.rels.len())?;
            self.rules.extend(new_rules);
            self.compiled = false;
            self.evaluated = false;
        }
        for (rel, t) in facts {
            self.insert_base(rel, &t);
        }
        Ok(())
    }

    fn insert_base(&mut self, rel: RelId, t: &[ValueId]) {
        let r = self.db.rel_mut(rel);
        if let Inserted::Present(row) = r.insert(t, Origin::FACT, &[]) {
            r.set_origin(row, Origin::FACT, &[]);
        }
    }

    fn compile(&mut self) {
        if self.compiled {
            return;
        }
        // Validated when the rules were added.
        self.strata = strata::stratify(&self.rules, self.db.rels.len()).unwrap_or_default();
        for r in &mut self.rules {
            eval::attach_indexes(&mut self.db, &mut r.plan);
            for p in &mut r.delta_plans {
                eval::attach_indexes(&mut self.db, p);
            }
            eval::attach_indexes(&mut self.db, &mut r.why_plan);
            for c in r.neg_checks.iter_mut().flatten() {
                eval::attach_indexes(&mut self.db, &mut c.plan);
            }
        }
        self.compiled = true;
    }

    /// Brings the model up to date: from scratch after rules changed, else incrementally
    /// from the facts added since the last evaluation.
    pub fn evaluate(&mut self) -> EvalStats {
        if !self.compiled || !self.evaluated {
            return self.evaluate_from_scratch();
        }
        self.evaluate_incremental()
    }

    /// Drops every derived tuple and evaluates the program from its base facts.
    pub fn evaluate_from_scratch(&mut self) -> EvalStats {
        self.compile();
        for s in &self.strata {
            for r in &s.rels {
                self.db.rel_mut(*r).keep_base_only();
            }
        }
        let mut stats = EvalStats::default();
        let budget = eval::Budget::new(&self.config);
        for s in &self.strata {
            eval::eval_stratum(&mut self.db, &self.builtins, &self.rules, s, Start::Scratch, self.config.provenance, &mut stats, &budget);
            if stats.stopped.is_some() {
                break;
            }
        }
        self.stopped = stats.stopped;
        self.finish();
        stats
    }

    /// Semi-naive continuation from the rows added since the last evaluation. A stratum that
    /// negates a relation which gained tuples continues semi-naively too when no derivation
    /// over the old rows relied on the absence of one of them (each rule's [`NegCheck`] join
    /// finds such a derivation): its old conclusions all still hold, so only new ones can
    /// follow, and the work is proportional to the new facts. Otherwise it is recomputed from
    /// scratch together with all later strata.
    fn evaluate_incremental(&mut self) -> EvalStats {
        let mut stats = EvalStats::default();
        let budget = eval::Budget::new(&self.config);
        let n = self.db.rels.len();
        let marks: Vec<u32> = (0..n).map(|i| self.marks.get(i).copied().unwrap_or(0)).collect();
        let mut recompute = false;
        let strata = std::mem::take(&mut self.strata);
        for (si, s) in strata.iter().enumerate() {
            if !recompute && self.invalidated(s, &marks) {
                recompute = true;
                stats.recomputed_from = Some(si);
                for later in &strata[si..] {
                    for r in &later.rels {
                        self.db.rel_mut(*r).keep_base_only();
                    }
                }
            }
            let start = if recompute { Start::Scratch } else { Start::From(&marks) };
            eval::eval_stratum(&mut self.db, &self.builtins, &self.rules, s, start, self.config.provenance, &mut stats, &budget);
            if stats.stopped.is_some() {
                break;
            }
        }
        if stats.stopped.is_some() {
            self.stopped = stats.stopped;
        }
        self.strata = strata;
        self.finish();
        stats
    }

    /// Whether the tuples the negated relations of `s` gained since `marks` may retract one of
    /// its conclusions.
    fn invalidated(&mut self, s: &Stratum, marks: &[u32]) -> bool {
        let grew = |db: &Db, r: RelId| db.rel(r).len() as u32 > marks[r.index()];
        if !s.negated.iter().any(|r| grew(&self.db, *r)) {
            return false;
        }
        for rid in &s.rules {
            let Some(rule) = self.rules.get(rid.index()) else { continue };
            let negs = rule.body.iter().filter_map(|l| match l {
                program::Lit::Atom { rel, negated: true, .. } => Some(*rel),
                _ => None,
            });
            for (rel, check) in negs.zip(&rule.neg_checks) {
                if !grew(&self.db, rel) {
                    continue;
                }
                match check {
                    None => return true,
                    Some(c) => {
                        if eval::invalidates(&mut self.db, &self.builtins, c, marks) {
                            return true;
                        }
                    }
                }
            }
        }
        false
    }

    fn finish(&mut self) {
        if self.config.warm_indexes {
            for r in &mut self.db.rels {
                for slot in 0..r.indexes.len() {
                    r.activate(slot);
                }
            }
        }
        self.marks = self.db.rels.iter().map(|r| r.len() as u32).collect();
        self.evaluated = true;
    }

    /// Adds ground facts and, if the model was evaluated, derives only their consequences
    /// (see [`Engine::evaluate`]). All or nothing: a bad fact adds none of the batch.
    pub fn add_facts(&mut self, batch: &[ast::Atom]) -> Result<EvalStats, RulesError> {
        let rels_before = self.db.rels.len();
        let mut lowered = Vec::with_capacity(batch.len());
        for a in batch {
            match lower_fact(&mut self.db, &self.builtins, a) {
                Ok(f) => lowered.push(f),
                Err(e) => {
                    self.db.truncate_rels(rels_before);
                    return Err(e);
                }
            }
        }
        for (rel, t) in lowered {
            self.insert_base(rel, &t);
        }
        if self.evaluated && self.compiled {
            Ok(self.evaluate_incremental())
        } else {
            Ok(EvalStats::default())
        }
    }

    /// The answers of a query, each a binding of its variables in order of appearance,
    /// sorted by value; evaluates first if needed.
    pub fn query(&mut self, q: &ast::Query) -> Result<Vec<Answer>, RulesError> {
        if !self.evaluated || !self.compiled {
            self.evaluate();
        }
        self.check_budget()?;
        let clause = ast::Clause {
            kind: ClauseKind::Rule,
            head: ast::Atom::new("?-", vec![]),
            body: q.body.clone(),
            span: q.span,
        };
        let rels_before = self.db.rels.len();
        let mut rule = match lower_rule(&mut self.db, &self.builtins, None, &q.body, clause) {
            Ok(r) => r,
            Err(e) => {
                self.db.truncate_rels(rels_before);
                return Err(e);
            }
        };
        eval::attach_indexes(&mut self.db, &mut rule.plan);
        let ranges: Vec<Range> = rule.slot_rels.iter().map(|r| Range::full(self.db.rel(*r))).collect();
        eval::activate_indexes(&mut self.db, &rule.plan, &ranges);
        let mut sink = QuerySink { seen: HashSet::new(), found: Vec::new() };
        {
            let Db { interner, rels, .. } = &mut self.db;
            let mut cx = Ctx { rels, interner, builtins: &self.builtins };
            eval::run(&mut cx, &rule.plan, &ranges, vec![ValueId::NONE; rule.var_names.len()], &mut sink);
        }
        // Relations first named by this query are empty; forget them again.
        self.db.truncate_rels(rels_before);
        self.marks.truncate(self.db.rels.len());
        let interner = &self.db.interner;
        sink.found.sort_by(|a, b| {
            a.0.iter()
                .zip(&b.0)
                .map(|(x, y)| interner.compare(*x, *y))
                .find(|o| o.is_ne())
                .unwrap_or(std::cmp::Ordering::Equal)
        });
        Ok(sink
            .found
            .into_iter()
            .map(|(vals, rows)| Answer {
                bindings: rule
                    .var_names
                    .iter()
                    .zip(&vals)
                    .map(|(n, v)| (n.clone(), interner.get(*v).to_string()))
                    .collect(),
                values: rule.var_names.iter().zip(&vals).map(|(n, v)| (n.clone(), interner.get(*v).to_term())).collect(),
                premises: rule.slot_rels.iter().zip(rows).map(|(&rel, row)| FactId { rel, row }).collect(),
            })
            .collect())
    }

    /// Change the evaluation budgets (see [`Config::max_derived`], [`Config::max_millis`]).
    pub fn set_budget(&mut self, max_derived: usize, max_millis: u64) {
        self.config.max_derived = max_derived;
        self.config.max_millis = max_millis;
    }

    /// Why the last evaluation stopped before its fixpoint, if it did.
    pub fn stopped(&self) -> Option<&Stopped> {
        self.stopped.as_ref()
    }

    /// An error when the model is incomplete because an evaluation ran out of budget.
    pub fn check_budget(&self) -> Result<(), RulesError> {
        let Some(st) = &self.stopped else { return Ok(()) };
        let clause = self.rules.get(st.rule.index()).map(|r| &r.clause);
        Err(RulesError::Budget {
            limit: st.limit,
            rule: clause.map(|c| c.to_string()).unwrap_or_default(),
            span: clause.map(|c| c.span).unwrap_or_default().into(),
        })
    }

    /// The proofs of an answer's premises.
    pub fn answer_proofs(&self, answer: &Answer) -> Vec<Proof> {
        answer.premises.iter().filter_map(|f| self.proof(*f)).collect()
    }

    /// The id of a ground fact if it holds (in the current model).
    pub fn lookup(&self, atom: &ast::Atom) -> Option<FactId> {
        let rel = *self.db.by_name.get(&atom.pred)?;
        let t: Vec<ValueId> = atom.args.iter().map(|a| self.db.interner.find_term(a)).collect::<Option<_>>()?;
        let row = self.db.rel(rel).find(&t)?;
        Some(FactId { rel, row })
    }

    /// The predicate and values of a tuple.
    pub fn fact(&self, id: FactId) -> Option<(String, Vec<Value>)> {
        let r = self.db.rels.get(id.rel.index())?;
        if id.row as usize >= r.len() {
            return None;
        }
        Some((r.name.clone(), r.row(id.row).iter().map(|v| self.db.interner.get(*v)).collect()))
    }

    /// A tuple in facts-language syntax, `p(a, 1)`.
    pub fn fact_text(&self, id: FactId) -> String {
        self.fact(id).map(|(p, vs)| provenance::atom_text(&p, &vs)).unwrap_or_else(|| "?".into())
    }

    /// Whether a tuple is a base fact (not derived).
    pub fn is_base(&self, id: FactId) -> bool {
        self.db.rels.get(id.rel.index()).and_then(|r| r.origins.get(id.row as usize)).is_some_and(|o| o.rule == BASE)
    }

    /// Every tuple of a relation, in insertion order.
    pub fn facts(&self, pred: &str) -> Vec<Vec<Value>> {
        self.facts_from(pred, 0)
    }

    /// The tuples of a relation from position `start` on, in insertion order: after an
    /// incremental evaluation that recomputed nothing (`EvalStats::recomputed_from` is
    /// `None`), the tuples past the relation's earlier length are exactly the new ones.
    pub fn facts_from(&self, pred: &str, start: usize) -> Vec<Vec<Value>> {
        let Some(&rel) = self.db.by_name.get(pred) else { return Vec::new() };
        let r = self.db.rel(rel);
        (start.min(r.len()) as u32..r.len() as u32)
            .map(|row| r.row(row).iter().map(|v| self.db.interner.get(*v)).collect())
            .collect()
    }

    /// The relation named `pred`, if used.
    pub fn relation(&self, pred: &str) -> Option<RelId> {
        self.db.by_name.get(pred).copied()
    }

    /// Whether anything defines `pred`: a fact, a rule, a mention, or a built-in.
    pub fn defines(&self, pred: &str) -> bool {
        self.db.by_name.contains_key(pred) || self.builtins.lookup(pred).is_some()
    }

    /// The names of every relation, sorted.
    pub fn relation_names(&self) -> Vec<String> {
        let mut v: Vec<String> = self.db.by_name.keys().cloned().collect();
        v.sort();
        v
    }

    /// Number of tuples in a relation.
    pub fn len(&self, rel: RelId) -> usize {
        self.db.rels.get(rel.index()).map_or(0, |r| r.len())
    }

    /// The source clause of a rule.
    pub fn rule(&self, id: RuleId) -> Option<&ast::Clause> {
        self.rules.get(id.index()).map(|r| &r.clause)
    }

    /// The whole model as text, relation name -> rendered tuples.
    pub fn model(&self) -> BTreeMap<String, BTreeSet<String>> {
        let mut out = BTreeMap::new();
        for r in &self.db.rels {
            let set: BTreeSet<String> = (0..r.len() as u32).map(|row| self.tuple_text(r.row(row))).collect();
            out.insert(r.name.clone(), set);
        }
        out
    }

    /// The model computed by the naive from-scratch oracle from the current base facts.
    pub fn naive_model(&self) -> BTreeMap<String, BTreeSet<String>> {
        let mut interner = self.db.interner.clone();
        let base: Vec<BTreeSet<Vec<ValueId>>> =
            self.db.rels.iter().map(|r| r.base_rows().map(|t| t.to_vec()).collect()).collect();
        let strata = strata::stratify(&self.rules, self.db.rels.len()).unwrap_or_default();
        let model = naive::evaluate(&self.rules, &strata, base, &mut interner, &self.builtins);
        let mut out = BTreeMap::new();
        for (r, set) in self.db.rels.iter().zip(model) {
            let texts = set.iter().map(|t| {
                let vs: Vec<Value> = t.iter().map(|v| interner.get(*v)).collect();
                provenance::tuple_text(&vs)
            });
            out.insert(r.name.clone(), texts.collect());
        }
        out
    }

    fn tuple_text(&self, t: &[ValueId]) -> String {
        let vs: Vec<Value> = t.iter().map(|v| self.db.interner.get(*v)).collect();
        provenance::tuple_text(&vs)
    }
}

fn collect_clauses<'a>(items: &'a [Item], out: &mut Vec<&'a ast::Clause>) {
    for it in items {
        match it {
            Item::Clause(c) => out.push(c),
            Item::Block(b) => collect_clauses(&b.items, out),
            Item::Query(_) => {}
        }
    }
}

/// Distinct query bindings with the rows of their first derivation.
struct QuerySink {
    seen: HashSet<Vec<ValueId>>,
    found: Vec<(Vec<ValueId>, Vec<u32>)>,
}

impl Sink for QuerySink {
    fn emit(&mut self, _cx: &mut Ctx<'_>, binding: &[ValueId], rows: &[u32]) -> bool {
        if self.seen.insert(binding.to_vec()) {
            self.found.push((binding.to_vec(), rows.to_vec()));
        }
        true
    }
}

/// The clauses that the predicates `roots` depend on, in their order: those whose head is a
/// root and, recursively, those defining a predicate that the body of a taken clause calls
/// (positively or negated). A program of these derives the same facts of the roots as all of
/// `clauses` does, without evaluating the rest: a definition nothing asked for depends on
/// (a learned schema's object concepts, when only a goal is tested) is never enumerated.
pub fn relevant_clauses<'a>(clauses: &[&'a ast::Clause], roots: impl IntoIterator<Item = String>) -> Vec<&'a ast::Clause> {
    let mut by_head: std::collections::HashMap<&str, Vec<usize>> = std::collections::HashMap::new();
    for (i, c) in clauses.iter().enumerate() {
        by_head.entry(c.head.pred.as_str()).or_default().push(i);
    }
    let mut wanted: HashSet<String> = HashSet::new();
    let mut work: Vec<String> = roots.into_iter().collect();
    let mut taken = vec![false; clauses.len()];
    while let Some(p) = work.pop() {
        if !wanted.insert(p.clone()) {
            continue;
        }
        for &i in by_head.get(p.as_str()).into_iter().flatten() {
            taken[i] = true;
            for l in &clauses[i].body {
                if let ast::Literal::Pos(a) | ast::Literal::Neg(a) = l {
                    if !wanted.contains(&a.pred) {
                        work.push(a.pred.clone());
                    }
                }
            }
        }
    }
    clauses.iter().zip(taken).filter(|(_, t)| *t).map(|(c, _)| *c).collect()
}
