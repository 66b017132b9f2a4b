//! The reference planner: uniform-cost search over every application of the library's generators (no goal-directed expansion), the oracle the hierarchical planner's plans are checked against on small problems.
//!
//! A node is an emulator state and the commands that led to it. Its moves are the library's
//! schemata that name a generator (`by(..)`, the declarations the hierarchical planner
//! expands to), with every binding of their roles the state allows: `when` conditions against
//! the world's static facts, `pre` conditions against the state's fluents (they must hold),
//! `pre_not` ones must not; a generator call the conditions leave an argument of open is not
//! made (Stack's `place_on(?p, ?q)` binds only `?q`: it would stack anything on anything, and
//! the search would drown in equal-cost towers). A move whose effects all hold already is not tried; a child is kept only when
//! the generator (`plan::generate_run`, the one the hierarchical planner calls) succeeds and
//! one of the schema's effects that did not hold before holds after it. The cost is the
//! number of commands, so the first state where the goal holds gives a shortest plan over
//! these generators. States are told apart by their fluents but the poses (where a piece stands on the table
//! is not a state of its own). No fluent,
//! schema or generator is named here.

use super::{Budget, StopReason};
use crate::emulator::Emulator;
use crate::lang::ast::{Atom, Term};
use crate::lang::term::{match_term, substitute};
use crate::plan::{fluents, generate_run, Operators};
use crate::solid::Model;
use crate::vocab::goal::{goal_holds, goal_rules};
use crate::vocab::relations::{relation, Arg as RelArg};
use crate::vocab::Library;
use crate::world::{Command, World};
use std::collections::{BinaryHeap, HashMap, HashSet};

/// What the exhaustive search found.
#[derive(Clone, Debug, PartialEq)]
pub struct ExhaustiveResult {
    /// A shortest command sequence, if one was found within the budget.
    pub commands: Option<Vec<Command>>,
    /// Nodes expanded.
    pub nodes: usize,
    pub stop: StopReason,
}

struct Node {
    cost: usize,
    order: usize,
    emu: Emulator,
    commands: Vec<Command>,
}

impl PartialEq for Node {
    fn eq(&self, o: &Node) -> bool {
        (self.cost, self.order) == (o.cost, o.order)
    }
}
impl Eq for Node {}
impl PartialOrd for Node {
    fn partial_cmp(&self, o: &Node) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Node {
    fn cmp(&self, o: &Node) -> std::cmp::Ordering {
        (o.cost, o.order).cmp(&(self.cost, self.order))
    }
}

/// A state's key: its fluents but those of a pose (sorted, numbers as printed), so that two
/// orders of independent moves that reach the same relations count as one state.
fn key(now: &[Term]) -> String {
    let mut fs: Vec<String> = now
        .iter()
        .filter(|f| !matches!(f, Term::Compound(p, _, _) if relation(p).is_some_and(|r| r.args.contains(&RelArg::Pose))))
        .map(|f| f.to_string())
        .collect();
    fs.sort();
    fs.join(";")
}

type Env = HashMap<String, Term>;

/// One application of a generator: the call and the effects its schema(ta) claim for it.
struct Move {
    call: Term,
    effects: Vec<Term>,
}

fn has_var(t: &Term) -> bool {
    match t {
        Term::Var(..) => true,
        Term::Compound(_, a, _) => a.iter().any(has_var),
        _ => false,
    }
}

fn holds(f: &Term, now: &[Term]) -> bool {
    now.iter().any(|g| match_term(f, g, &mut Env::new()))
}

/// Every binding of `conds` in turn against `pool` (each must match a fact there).
fn extend(envs: Vec<Env>, conds: &[Term], pool: &[Term]) -> Vec<Env> {
    let mut envs = envs;
    for c in conds {
        let mut next = Vec::new();
        for env in &envs {
            let c = substitute(c, env);
            for g in pool {
                let mut e = env.clone();
                if match_term(&c, g, &mut e) {
                    next.push(e);
                }
            }
        }
        envs = next;
    }
    envs
}

/// The generator applications the library's schemata allow in the state whose fluents are
/// `now`, one per distinct call (their effects merged), in the library's order.
fn moves(lib: &Library, statics: &[Term], now: &[Term]) -> Vec<Move> {
    let mut out: Vec<Move> = Vec::new();
    for s in lib.schemata() {
        let Some(by) = &s.by else { continue };
        let when: Vec<Term> = s.when.iter().map(|a| Term::app(a.pred.clone(), a.args.clone())).collect();
        let envs = extend(extend(vec![Env::new()], &when, statics), &s.pre, now);
        for env in envs {
            if s.pre_not.iter().any(|f| holds(&substitute(f, &env), now)) {
                continue;
            }
            let effects: Vec<Term> = s.effects.iter().map(|f| substitute(f, &env)).collect();
            if effects.iter().all(|f| holds(f, now)) {
                continue;
            }
            let call = substitute(by, &env);
            if has_var(&call) {
                // the schema's conditions leave an argument open: not applied blindly
                continue;
            }
            match out.iter_mut().find(|m| m.call == call) {
                Some(m) => m.effects.extend(effects),
                None => out.push(Move { call, effects }),
            }
        }
    }
    out
}

/// A shortest plan for `goal` over all applications of the library's generators, within `budget` nodes.
pub fn exhaustive_plan(world: &World, goal: &Atom, lib: &Library, budget: Budget) -> ExhaustiveResult {
    let started = std::time::Instant::now();
    let (Ok(model), Ok(start)) = (Model::build(world), Emulator::new(world)) else {
        return ExhaustiveResult { commands: None, nodes: 0, stop: StopReason::Refused("the world's solids are not valid".into()) };
    };
    let rules = goal_rules(lib);
    let ops = Operators::new(world);
    let statics: Vec<Term> = crate::vocab::static_facts(world, &model).iter().map(|a| Term::app(a.pred.clone(), a.args.clone())).collect();
    let mut heap = BinaryHeap::new();
    let mut seen = HashSet::new();
    let mut order = 0;
    heap.push(Node { cost: 0, order, emu: start, commands: Vec::new() });
    let mut nodes = 0;
    while let Some(n) = heap.pop() {
        let now = fluents(&n.emu, world);
        if !seen.insert(key(&now)) {
            continue;
        }
        let state = n.emu.state_facts(0);
        if goal_holds(&rules, world, &model, &state, goal).unwrap_or(false) {
            return ExhaustiveResult { commands: Some(n.commands), nodes, stop: StopReason::Verified };
        }
        nodes += 1;
        if nodes > budget.nodes || started.elapsed() > budget.time {
            return ExhaustiveResult { commands: None, nodes, stop: StopReason::OutOfBudget { nodes, elapsed_ms: started.elapsed().as_millis() } };
        }
        for m in moves(lib, &statics, &now) {
            let Ok((cmds, emu)) = generate_run(&ops, &n.emu, world, &m.call) else { continue };
            let after = fluents(&emu, world);
            if !m.effects.iter().any(|f| !holds(f, &now) && holds(f, &after)) {
                continue;
            }
            order += 1;
            let mut commands = n.commands.clone();
            commands.extend(cmds);
            heap.push(Node { cost: commands.len(), order, emu, commands });
        }
    }
    ExhaustiveResult { commands: None, nodes, stop: StopReason::Refused("no sequence of generator applications reaches the goal".into()) }
}
