//! The schema library: schemata and knowledge clauses, indexed by what suggests each schema.

use crate::knowledge::Doc;
use crate::lang::ast::{Clause, Term};
use crate::lang::LangError;
use crate::rules::EvalBudget;
use crate::schema::{read_schemata, Schema};
use std::collections::{BTreeSet, HashMap};

/// Schemata (built-in and learned alike) and the top-level knowledge clauses.
#[derive(Clone, Debug)]
pub struct Library {
    schemata: Vec<Schema>,
    by_name: HashMap<String, usize>,
    /// suggested_by key (command kind or schema name) -> schemata it suggests.
    by_trigger: HashMap<String, Vec<usize>>,
    /// Depth of each schema in the depends-on order (primitives 0).
    levels: Vec<u32>,
    /// The top-level knowledge clauses, then the schemata's concept definitions.
    clauses: Vec<Clause>,
    /// The clauses as the rule engine runs them: concept definitions over time-indexed
    /// relations take the time as their first argument ([`Library::rules`]).
    rules: Vec<Clause>,
    /// Time-indexed predicates: the joint schemata and the concepts defined over them.
    timed: BTreeSet<String>,
    /// How many of `clauses` are top-level (the rest are the schemata's concepts).
    top_level: usize,
    resources: Vec<Term>,
    /// The budgets of every rule evaluation over this library (explain, the goal test, query).
    budget: EvalBudget,
}

impl Library {
    /// Every schema block and top-level clause of `docs`.
    pub fn from_docs(docs: &[&Doc]) -> Result<Library, LangError> {
        let schemata = read_schemata(docs)?;
        let clauses = docs.iter().flat_map(|d| d.clauses().cloned().collect::<Vec<_>>()).collect();
        Ok(Library::new(schemata, clauses))
    }

    /// The library of `schemata` and the top-level knowledge `clauses`; the schemata's object
    /// concepts join the knowledge, ordinary definitions for every engine that reads it.
    pub fn new(schemata: Vec<Schema>, mut clauses: Vec<Clause>) -> Library {
        let top_level = clauses.len();
        clauses.extend(schemata.iter().flat_map(|s| s.concepts.iter().cloned()));
        let by_name: HashMap<String, usize> = schemata.iter().enumerate().map(|(i, s)| (s.id.0.clone(), i)).collect();
        let mut by_trigger: HashMap<String, Vec<usize>> = HashMap::new();
        for (i, s) in schemata.iter().enumerate() {
            for t in &s.suggested_by {
                by_trigger.entry(t.clone()).or_default().push(i);
            }
        }
        let resources = clauses
            .iter()
            .filter(|c| c.head.pred == "resource" && c.head.args.len() == 1 && c.body.is_empty())
            .map(|c| c.head.args[0].clone())
            .collect();
        let (rules, timed) = timed_rules(&schemata, &clauses);
        let mut lib = Library { levels: vec![u32::MAX; schemata.len()], schemata, by_name, by_trigger, clauses, rules, timed, top_level, resources, budget: EvalBudget::default() };
        for i in 0..lib.schemata.len() {
            lib.level_of(i, &mut BTreeSet::new());
        }
        lib
    }

    fn level_of(&mut self, i: usize, visiting: &mut BTreeSet<usize>) -> u32 {
        if self.levels[i] != u32::MAX {
            return self.levels[i];
        }
        if !visiting.insert(i) {
            return 0;
        }
        let deps: Vec<usize> = self.schemata[i].depends_on().iter().filter_map(|d| self.by_name.get(d).copied()).filter(|&d| d != i).collect();
        let mut level = 0;
        for d in deps {
            level = level.max(self.level_of(d, visiting) + 1);
        }
        visiting.remove(&i);
        self.levels[i] = level;
        level
    }

    /// The same library without the learned schemata that achieve `concept` (to learn a goal
    /// afresh rather than from what was learned of it before).
    pub fn without_learned_for(&self, concept: &str) -> Library {
        let keep: Vec<Schema> = self.schemata.iter().filter(|s| s.goal_concept().as_deref() != Some(concept)).cloned().collect();
        Library::new(keep, self.clauses[..self.top_level].to_vec()).with_budget(self.budget)
    }

    /// The same library, its rules evaluated within `budget`.
    pub fn with_budget(mut self, budget: EvalBudget) -> Library {
        self.budget = budget;
        self
    }

    /// The budgets of every rule evaluation over this library.
    pub fn budget(&self) -> EvalBudget {
        self.budget
    }

    pub fn schemata(&self) -> &[Schema] {
        &self.schemata
    }
    pub fn schema(&self, name: &str) -> Option<&Schema> {
        self.by_name.get(name).map(|&i| &self.schemata[i])
    }
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.by_name.get(name).copied()
    }
    pub fn level(&self, name: &str) -> u32 {
        self.by_name.get(name).map_or(0, |&i| self.levels[i])
    }
    /// The knowledge clauses as written (concept definitions untimed: `C(?a, ?c) := J(?a, ?c)`).
    pub fn clauses(&self) -> &[Clause] {
        &self.clauses
    }
    /// The knowledge clauses as the rule engine runs them: a concept definition over
    /// time-indexed relations (the joint schemata, whose instances are `J(t, roles..)`: the
    /// joint holds after command t) takes the time as its first argument and passes it to
    /// each of them, `C(?__t, ?a, ?c) :- J(?__t, ?a, ?c)`: the concept holds after command t.
    pub fn rules(&self) -> &[Clause] {
        &self.rules
    }
    /// [`Library::rules`] that the predicates `roots` depend on
    /// ([`crate::rules::relevant_clauses`]).
    pub fn rules_for(&self, roots: impl IntoIterator<Item = String>) -> Vec<&Clause> {
        crate::rules::relevant_clauses(&self.rules.iter().collect::<Vec<_>>(), roots)
    }
    /// The heads of the top-level knowledge's clauses (causality, the user's rules and
    /// definitions, domain facts), not the schemata's object concepts.
    pub fn top_level_heads(&self) -> impl Iterator<Item = String> + '_ {
        self.rules[..self.top_level].iter().map(|c| c.head.pred.clone())
    }
    /// Whether instances of `pred` (a joint schema, or a concept defined over one) carry the
    /// time after which they hold as their first argument.
    pub fn is_timed(&self, pred: &str) -> bool {
        self.timed.contains(pred)
    }
    /// `goal` as the engine asks it after command `t`: with the time first when its concept is
    /// time-indexed, as written otherwise.
    pub fn at_time(&self, goal: &crate::lang::ast::Atom, t: u32) -> crate::lang::ast::Atom {
        if !self.is_timed(&goal.pred) {
            return goal.clone();
        }
        let mut args = vec![Term::num(t as f64)];
        args.extend(goal.args.iter().cloned());
        crate::lang::ast::Atom::new(goal.pred.clone(), args)
    }
    /// Whether `pred` holds of the pieces alone, whatever their state: a static relation
    /// (`shaft(p, s)`), a domain parameter, or a definition whose every atom is one of these
    /// (an object concept, `Peg(?p, ?s)`). A goal conjunct of this kind is a condition on the
    /// pieces, never a fluent a plan makes true.
    pub fn is_static_concept(&self, pred: &str) -> bool {
        // memo: `false` while a definition is being looked at (a cycle is no static concept)
        fn go(lib: &Library, pred: &str, memo: &mut HashMap<String, bool>) -> bool {
            if crate::vocab::relations::is_static(pred) || lib.is_knowledge_fact(pred) {
                return true;
            }
            if lib.is_timed(pred) {
                return false;
            }
            if let Some(&known) = memo.get(pred) {
                return known;
            }
            memo.insert(pred.to_string(), false);
            let defs: Vec<&Clause> = lib.clauses.iter().filter(|c| c.head.pred == pred && c.kind == crate::lang::ast::ClauseKind::Definition).collect();
            let yes = !defs.is_empty()
                && defs.iter().all(|d| {
                    d.body.iter().all(|l| match l {
                        crate::lang::ast::Literal::Pos(a) | crate::lang::ast::Literal::Neg(a) => go(lib, &a.pred, memo),
                        _ => true,
                    })
                });
            memo.insert(pred.to_string(), yes);
            yes
        }
        go(self, pred, &mut HashMap::new())
    }
    /// Whether `pred` is a relation given by facts of the knowledge (a domain parameter such
    /// as `revolute_max_travel`), not derived by a rule.
    pub fn is_knowledge_fact(&self, pred: &str) -> bool {
        pred != "motion" && pred != "resource" && self.clauses.iter().any(|c| c.head.pred == pred && c.body.is_empty())
            && !self.clauses.iter().any(|c| c.head.pred == pred && !c.body.is_empty())
    }

    /// Fluents that are the gripper's own state (`resource(F)` facts).
    pub fn resources(&self) -> &[Term] {
        &self.resources
    }
    /// The schemata suggested directly by `trigger` (a command kind or a schema name).
    pub fn suggested_by(&self, trigger: &str) -> &[usize] {
        self.by_trigger.get(trigger).map(Vec::as_slice).unwrap_or(&[])
    }

    /// The schemata reachable from `triggers` through suggestions, plus the schemata their
    /// recognition depends on. Costs time in the number of schemata reached, not in the size
    /// of the library.
    pub fn suggestion_closure(&self, triggers: &BTreeSet<String>) -> BTreeSet<usize> {
        let mut selected = BTreeSet::new();
        let mut work: Vec<String> = triggers.iter().cloned().collect();
        while let Some(t) = work.pop() {
            let mut reached: Vec<usize> = self.suggested_by(&t).to_vec();
            if let Some(&i) = self.by_name.get(&t) {
                reached.push(i);
            }
            for i in reached {
                if selected.insert(i) {
                    work.push(self.schemata[i].id.0.clone());
                    for d in self.schemata[i].depends_on() {
                        if self.by_name.contains_key(&d) {
                            work.push(d);
                        }
                    }
                }
            }
        }
        selected
    }
}

/// The time variable a timed concept definition passes to its body.
const TIME_VAR: &str = "__t";

/// The clauses with the concept definitions over time-indexed relations timed, and the set of
/// time-indexed predicates (the joint schemata, then every concept defined over one).
fn timed_rules(schemata: &[Schema], clauses: &[Clause]) -> (Vec<Clause>, BTreeSet<String>) {
    use crate::lang::ast::{ClauseKind, Literal};
    let mut timed: BTreeSet<String> = schemata.iter().filter(|s| s.kind == crate::schema::SchemaKind::Joint).map(|s| s.id.0.clone()).collect();
    let mentions = |c: &Clause, timed: &BTreeSet<String>| {
        c.body.iter().any(|l| matches!(l, Literal::Pos(a) | Literal::Neg(a) if timed.contains(&a.pred)))
    };
    loop {
        let before = timed.len();
        for c in clauses.iter().filter(|c| c.kind == ClauseKind::Definition) {
            if mentions(c, &timed) {
                timed.insert(c.head.pred.clone());
            }
        }
        if timed.len() == before {
            break;
        }
    }
    let t = Term::Var(TIME_VAR.into(), Default::default());
    let with_time = |a: &crate::lang::ast::Atom| {
        let mut b = a.clone();
        b.args.insert(0, t.clone());
        b
    };
    let rules = clauses
        .iter()
        .map(|c| {
            if c.kind != ClauseKind::Definition || !timed.contains(&c.head.pred) {
                return c.clone();
            }
            let mut d = c.clone();
            d.head = with_time(&c.head);
            d.body = c
                .body
                .iter()
                .map(|l| match l {
                    Literal::Pos(a) if timed.contains(&a.pred) => Literal::Pos(with_time(a)),
                    Literal::Neg(a) if timed.contains(&a.pred) => Literal::Neg(with_time(a)),
                    other => other.clone(),
                })
                .collect();
            if !mentions(c, &timed) {
                // a definition of a timed concept over untimed relations holds at every step
                d.body.push(Literal::Pos(crate::lang::ast::Atom::new(super::relations::STEP, vec![t.clone()])));
            }
            d
        })
        .collect();
    (rules, timed)
}
