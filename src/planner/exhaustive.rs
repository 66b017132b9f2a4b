//! The reference planner: uniform-cost search over every application of the library's generators (no goal-directed expansion), the oracle the hierarchical planner's plans are checked against on small problems.
//!
//! A node is an emulator state and the commands that led to it. Its moves are the library's
//! schemata that name a generator (`by(..)`, the declarations the hierarchical planner
//! expands to), with every binding of the generator call that the schema's conditions allow:
//! `when` conditions against the world's static facts, `pre` and `needs` against the state's
//! fluents (they must hold: the hierarchical planner makes them true before it runs the
//! generator), `pre_not` ones must not; an argument the conditions leave open takes, by the
//! generator's argument kinds (`plan::GENERATORS`), every piece (distinct from the call's
//! other pieces) or every feature of the piece before it (InsertThrough's peg and shaft;
//! PDDL's grounding does the same, `pddl.rs`). A call whose schema's effects all hold already
//! is not made (the hierarchical planner only achieves what does not hold). So every
//! generator call the hierarchical planner makes is a move here, and the oracle's optimum is
//! never longer than its plans (within the budget). A child is kept when the generator
//! (`plan::generate_samples`: each sample of the call is a child, the first being
//! `plan::generate_run`'s, the one the hierarchical planner takes first) succeeds. The cost is the
//! number of commands, so the first state popped where the goal holds ends a shortest plan.
//! A call is made lazily, when it is first in the queue at its parent's cost plus its
//! commands as counted beforehand (`plan::command_count`, tested equal to the generators'):
//! the calls that would end past the optimum are never made.
//!
//! What the optimum is over ([`Merge`]): with [`Merge::Exact`] a state is the emulator's
//! whole state (every fluent with the pieces' and the hotspot's poses, numbers at 1e-6), so
//! only equal states merge and the result is the exact shortest sequence of generator
//! applications (a generator is a function of the state; Dijkstra over that graph); it is
//! close to a tree search, so it runs only on worlds of a few pieces. [`Merge::Fluents`]
//! (the default) tells states apart by their fluents but the poses, so two orders of
//! independent moves that reach the same relations count as one: the same optimum unless
//! two states with equal fluents differ in cost to go by where a piece stands (checked equal
//! to the exact one in tests/plan.rs on the worlds where both run). Raw command sequences
//! are not enumerated: a `MoveTo` takes any pose, so the optimum is over the generators'
//! choices of grasp and spot. No fluent, schema or generator is named here.

use super::{Budget, StopReason};
use crate::emulator::Emulator;
use crate::lang::ast::{Atom, Term};
use crate::lang::term::{has_var, match_term, substitute};
use crate::plan::{command_count, generate_samples, state_key, Arg as GenArg, Fluents, Operators, GENERATORS};
use crate::solid::Model;
use crate::vocab::goal::{goal_holds, goal_rules};
use crate::vocab::relations::{relation, Arg as RelArg};
use crate::vocab::Library;
use crate::world::{Command, World};
use std::collections::{BinaryHeap, HashMap, HashSet};
use std::rc::Rc;

/// Which states the search takes for one (what its optimum is over).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Merge {
    /// Equal fluents but the poses: fast, the optimum unless a pose changes the cost to go.
    #[default]
    Fluents,
    /// Equal emulator states only (the poses and the hotspot too): the exact optimum over
    /// generator applications.
    Exact,
}

/// How the exhaustive planner runs.
#[derive(Clone, Copy, Debug, Default)]
pub struct ExhaustiveConfig {
    pub budget: Budget,
    pub merge: Merge,
}

/// What the exhaustive search found.
#[derive(Clone, Debug, PartialEq)]
pub struct ExhaustiveResult {
    /// A shortest command sequence, if one was found within the budget.
    pub commands: Option<Vec<Command>>,
    /// The generator calls of that sequence, in order (`insert(D, shaft, C, bore)`).
    pub calls: Vec<String>,
    /// Nodes expanded (states whose moves were generated).
    pub nodes: usize,
    /// Generator calls made (each runs its commands in an emulator), failed ones included.
    pub generated: usize,
    /// Calls whose commands were fewer than counted beforehand (`plan::command_count`, the
    /// order of the search): 0 when the result is the optimum the module doc says.
    pub overcounted: usize,
    pub stop: StopReason,
}

/// An entry of the search's queue: a state reached (`call` None), or a generator call from
/// the state `emu` not yet made, at the cost its commands are counted to reach.
struct Node {
    cost: usize,
    order: usize,
    emu: Rc<Emulator>,
    call: Option<Term>,
    commands: Vec<Command>,
    calls: Vec<String>,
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

/// A state's key (sorted, numbers as printed): its fluents, without those of a pose unless
/// `merge` is exact, so that two orders of independent moves that reach the same relations
/// count as one state.
fn key(now: &[Term], merge: Merge) -> String {
    state_key(now, merge == Merge::Exact)
}

type Env = HashMap<String, Term>;

/// One application of a generator: the call, every argument bound.
struct Move {
    call: Term,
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

/// The world's pieces and the features of each, from the static facts: a relation whose
/// signature has a feature right after a piece (`hole(p, f)`, `shaft(p, s)`).
struct Domain {
    pieces: Vec<Term>,
    features: HashMap<String, Vec<Term>>,
}

impl Domain {
    fn new(world: &World, statics: &[Term]) -> Domain {
        let pieces: Vec<Term> = world.piece_ids().map(|id| Term::sym(world.name(id))).collect();
        let mut features: HashMap<String, Vec<Term>> = HashMap::new();
        for f in statics {
            let Term::Compound(name, args, _) = f else { continue };
            let Some(r) = relation(name) else { continue };
            for j in 1..r.args.len().min(args.len()) {
                if let (RelArg::Piece, RelArg::Feature, Term::Sym(p, _), feat @ Term::Sym(..)) = (r.args[j - 1], r.args[j], &args[j - 1], &args[j]) {
                    let fs = features.entry(p.clone()).or_default();
                    if !fs.contains(feat) {
                        fs.push(feat.clone());
                    }
                }
            }
        }
        Domain { pieces, features }
    }

    /// Every grounding of `call`'s open arguments by the generator's argument kinds: a piece
    /// argument takes every piece, a feature argument every feature of the piece before it;
    /// the pieces of a call are distinct.
    fn ground(&self, call: &Term, env: &Env) -> Vec<Env> {
        let Term::Compound(name, args, _) = call else { return vec![env.clone()] };
        let Some((_, kinds)) = GENERATORS.iter().find(|g| g.0 == name) else { return vec![env.clone()] };
        let mut envs = vec![env.clone()];
        let mut piece_at: Option<usize> = None;
        for (i, (a, k)) in args.iter().zip(kinds.iter()).enumerate() {
            let mut next = Vec::new();
            for e in &envs {
                match substitute(a, e) {
                    Term::Var(v, _) => {
                        let values: &[Term] = match (k, piece_at) {
                            (GenArg::Piece, _) => &self.pieces,
                            (GenArg::Feature, Some(j)) => match substitute(&args[j], e) {
                                Term::Sym(p, _) => self.features.get(&p).map(|v| v.as_slice()).unwrap_or(&[]),
                                _ => &[],
                            },
                            (GenArg::Feature, None) => &[],
                        };
                        for x in values {
                            let mut e = e.clone();
                            e.insert(v.clone(), x.clone());
                            next.push(e);
                        }
                    }
                    _ => next.push(e.clone()),
                }
            }
            envs = next;
            if *k == GenArg::Piece {
                piece_at = Some(i);
            }
        }
        // distinct pieces
        envs.retain(|e| {
            let ps: Vec<Term> = args.iter().zip(kinds.iter()).filter(|(_, k)| **k == GenArg::Piece).map(|(a, _)| substitute(a, e)).collect();
            ps.iter().enumerate().all(|(i, p)| !ps[..i].contains(p))
        });
        envs
    }
}

/// The generator applications the library's schemata allow in the state whose fluents are
/// `now`, one per distinct call, in the library's order.
fn moves(lib: &Library, statics: &[Term], domain: &Domain, now: &[Term]) -> Vec<Move> {
    let mut out: Vec<Move> = Vec::new();
    for s in lib.schemata() {
        let Some(by) = &s.by else { continue };
        let when: Vec<Term> = s.when.iter().map(|a| Term::app(a.pred.clone(), a.args.clone())).collect();
        let state: Vec<Term> = s.pre.iter().chain(&s.needs).cloned().collect();
        let envs = extend(extend(vec![Env::new()], &when, statics), &state, now);
        for env in envs {
            for env in domain.ground(&substitute(by, &env), &env) {
                let call = substitute(by, &env);
                if has_var(&call) {
                    // an argument of a kind no generator has: nothing to bind it to
                    continue;
                }
                if s.pre_not.iter().any(|f| holds(&substitute(f, &env), now)) {
                    continue;
                }
                if s.effects.iter().all(|f| holds(&substitute(f, &env), now)) {
                    continue;
                }
                if !out.iter().any(|m| m.call == call) {
                    out.push(Move { call });
                }
            }
        }
    }
    out
}

/// A shortest plan for `goal` over all applications of the library's generators, within
/// `budget` nodes, states merged by their fluents ([`Merge::Fluents`]).
pub fn exhaustive_plan(world: &World, goal: &Atom, lib: &Library, budget: Budget) -> ExhaustiveResult {
    exhaustive_plan_with(world, goal, lib, ExhaustiveConfig { budget, merge: Merge::Fluents })
}

/// [`exhaustive_plan`] with the states merged as `config.merge` says.
///
/// A generator call is made only when it comes first in the queue, at its parent's cost plus
/// its commands as `plan::command_count` counts them without running it (lazy, as A*'s
/// deferred evaluation: the calls that would end past the optimum are never made); a call
/// whose commands come to more is queued again at its real cost.
pub fn exhaustive_plan_with(world: &World, goal: &Atom, lib: &Library, config: ExhaustiveConfig) -> ExhaustiveResult {
    let started = std::time::Instant::now();
    let budget = config.budget;
    let (Ok(model), Ok(start)) = (Model::build(world), Emulator::new(world)) else {
        return ExhaustiveResult { commands: None, calls: Vec::new(), nodes: 0, generated: 0, overcounted: 0, stop: StopReason::Refused("the world's solids are not valid".into()) };
    };
    let rules = goal_rules(lib);
    let ops = Operators::new(world);
    let statics: Vec<Term> = crate::vocab::static_facts(world, &model).iter().map(|a| Term::app(a.pred.clone(), a.args.clone())).collect();
    let domain = Domain::new(world, &statics);
    let derive = Fluents::new(lib, world, &model);
    if let Err(e) = derive.try_of(&start) {
        return ExhaustiveResult { commands: None, calls: Vec::new(), nodes: 0, generated: 0, overcounted: 0, stop: StopReason::Refused(e.to_string()) };
    }
    let mut heap = BinaryHeap::new();
    let mut seen = HashSet::new();
    let mut order = 0;
    heap.push(Node { cost: 0, order, emu: Rc::new(start), call: None, commands: Vec::new(), calls: Vec::new() });
    let (mut nodes, mut generated, mut overcounted) = (0, 0, 0);
    while let Some(mut n) = heap.pop() {
        if let Some(call) = n.call.take() {
            // make the call now that it is the cheapest entry
            generated += 1;
            let Ok(runs) = generate_samples(&ops, &n.emu, world, &call) else { continue };
            let mut inline = None;
            for (cmds, emu) in runs {
                let real = n.commands.len() + cmds.len();
                order += 1;
                let mut commands = n.commands.clone();
                commands.extend(cmds);
                let mut calls = n.calls.clone();
                calls.push(call.to_string());
                let node = Node { cost: real, order, emu: Rc::new(emu), call: None, commands, calls };
                if real < n.cost {
                    overcounted += 1;
                }
                // the first sample at its counted cost goes on now; the others (the
                // generator's later samples) and a costlier one wait in the queue
                if real > n.cost || inline.is_some() {
                    heap.push(node);
                } else {
                    inline = Some(node);
                }
            }
            let Some(node) = inline else { continue };
            n = node;
        }
        let now = derive.of(&n.emu);
        if !seen.insert(key(&now, config.merge)) {
            continue;
        }
        let state = n.emu.state_facts(0);
        if goal_holds(&rules, world, &model, &state, goal).unwrap_or(false) {
            return ExhaustiveResult { commands: Some(n.commands), calls: n.calls, nodes, generated, overcounted, stop: StopReason::Verified };
        }
        nodes += 1;
        if nodes > budget.nodes || started.elapsed() > budget.time {
            return ExhaustiveResult {
                commands: None,
                calls: Vec::new(),
                nodes,
                generated,
                overcounted,
                stop: StopReason::OutOfBudget { nodes, elapsed_ms: started.elapsed().as_millis() },
            };
        }
        for m in moves(lib, &statics, &domain, &now) {
            let count = match &m.call {
                Term::Compound(name, args, _) => {
                    let args: Vec<String> = args.iter().map(|a| a.to_string()).collect();
                    let args: Vec<&str> = args.iter().map(String::as_str).collect();
                    // a call that cannot be counted is queued at its parent's cost (a lower bound)
                    command_count(&n.emu, name, &args).unwrap_or(0)
                }
                _ => 0,
            };
            order += 1;
            heap.push(Node { cost: n.commands.len() + count, order, emu: Rc::clone(&n.emu), call: Some(m.call), commands: n.commands.clone(), calls: n.calls.clone() });
        }
    }
    ExhaustiveResult { commands: None, calls: Vec::new(), nodes, generated, overcounted, stop: StopReason::Refused("no sequence of generator applications reaches the goal".into()) }
}
