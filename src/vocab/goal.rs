//! The goal test the analyzer and the planner share: does a state satisfy the goal concept? The explanation's joint rules, evaluated on one emulator state.

use crate::vocab::relations::{HOLDS, LAST};
use crate::vocab::{static_facts, untimed_term, Library};
use crate::lang::ast::{Atom, Clause, Term};
use crate::rules::{Config, Engine, EvalBudget, RulesError};
use crate::schema::SchemaKind;
use crate::solid::Model;
use crate::world::World;

/// The rules a goal test runs, and the budget it runs them within (the library's).
#[derive(Clone, Debug)]
pub struct GoalRules {
    pub clauses: Vec<Clause>,
    pub budget: EvalBudget,
}

/// The rules a goal test needs: the library's top-level knowledge (causality, definitions,
/// as the engine runs them: [`Library::rules`]) and the joint schemata's recognition rules.
pub fn goal_rules(lib: &Library) -> GoalRules {
    let mut clauses: Vec<Clause> = lib.rules().to_vec();
    for s in lib.schemata().iter().filter(|s| s.kind == SchemaKind::Joint) {
        clauses.extend(s.recognition_rules());
    }
    GoalRules { clauses, budget: lib.budget() }
}

/// Whether `goal` holds in `state` (the emulator's facts after some command, any t), by the
/// same joint rules as the explanation's: the state is given as step 0, and a time-indexed
/// goal (a joint, or a concept defined over joints) is asked after step 0; an evaluation
/// stopped by its budget is an error naming the rule that kept growing.
pub fn goal_holds(rules: &GoalRules, world: &World, model: &Model, state: &[Atom], goal: &Atom) -> Result<bool, RulesError> {
    let mut engine = Engine::new(Config { provenance: false, ..Config::default() }.with_budget(rules.budget));
    // only what the goal depends on: a learned concept no goal names is never enumerated
    let refs = crate::rules::relevant_clauses(&rules.clauses.iter().collect::<Vec<_>>(), [goal.pred.clone()]);
    engine.add_clauses(&refs)?;
    let t = Term::num(0.0);
    let mut facts = static_facts(world, model);
    facts.push(Atom::new(LAST, vec![t.clone()]));
    for a in state {
        facts.push(Atom::new(HOLDS, vec![t.clone(), untimed_term(a)]));
    }
    facts.extend(super::gap_facts(0, world, model, state));
    engine.add_facts(&facts)?;
    engine.evaluate();
    engine.check_budget()?;
    let mut timed = vec![t];
    timed.extend(goal.args.iter().cloned());
    Ok(engine.lookup(&Atom::new(goal.pred.clone(), timed)).is_some() || engine.lookup(goal).is_some())
}

/// The goal unfolded through the concept definitions (`Concept(..) := Joint(..), ..`) down to
/// its joints, sorted: two concepts defined the same way unfold alike.
pub fn unfold(goal: &Atom, clauses: &[Clause]) -> Vec<String> {
    fn go(a: &Atom, clauses: &[Clause], depth: usize, out: &mut Vec<String>) {
        let def = clauses.iter().find(|c| c.kind == crate::lang::ast::ClauseKind::Definition && c.head.pred == a.pred && c.head.args.len() == a.args.len());
        match def {
            Some(d) if depth < 16 => {
                let mut env = std::collections::HashMap::new();
                for (v, t) in d.head.args.iter().zip(&a.args) {
                    if let Term::Var(n, _) = v {
                        env.insert(n.clone(), t.clone());
                    }
                }
                for l in &d.body {
                    if let crate::lang::ast::Literal::Pos(b) = l {
                        go(&crate::lang::term::substitute_atom(b, &env), clauses, depth + 1, out);
                    } else {
                        out.push(crate::lang::term::substitute_literal(l, &env).to_string());
                    }
                }
            }
            _ => out.push(a.to_string()),
        }
    }
    let mut out = Vec::new();
    go(goal, clauses, 0, &mut out);
    out.sort();
    out
}
