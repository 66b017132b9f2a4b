//! The planner: builds a goal from any initial placement by expanding a schema over the library (hierarchical, from data), its geometry from the generators the schemata name, and proves the plan in the emulator.
//!
//! [`plan`] takes the schemata retrieved for the goal (by the library's goal index), binds
//! their roles (`bind.rs`: the goal's pieces, then every binding of the other roles that
//! satisfies the schema's `applicable` conditions, or the reason there is none), and searches
//! best-first from every binding at once (`expand.rs`): each subgoal in order is skipped when
//! its fluents hold (serendipity), otherwise each schema whose effects unify with it is a
//! branch carrying it out, its `pre` and `needs` recursively first; at the bottom a schema's
//! `by(..)` generator emits the gripper commands. A conjunction ([`plan_all`]) is one search
//! from every combination of its conjuncts' bindings on distinct pieces, their units
//! interleaving; [`plan_sequential`] plans them one after the other. No fluent, schema or
//! generator is named here. A generator runs its commands on a copy of the node's emulator
//! and the node takes that copy (nothing is simulated twice); the chosen plan is then replayed
//! whole from the world's start in a fresh emulator, and reported verified only if the goal
//! holds at its end by the explanation's own joint rules (`vocab/goal.rs`). The first complete
//! plan the queue yields whose goal holds is the shortest over these choices. `exhaustive.rs` is the
//! reference planner the tests compare it with.

mod bind;
mod exhaustive;
mod expand;

pub use bind::{bindings, bindings_with, goal_binding, static_holds, tie, Binding, Tie};
pub use exhaustive::{exhaustive_plan, exhaustive_plan_with, ExhaustiveConfig, ExhaustiveResult, Merge};
pub use crate::vocab::goal::{goal_holds, goal_rules, unfold};

use crate::emulator::Emulator;
use crate::vocab::Library;
use crate::lang::ast::{Atom, Term};
use crate::plan::Operators;
use expand::{Ctx, Env, Found, Root, State};
use std::collections::BTreeSet;
use crate::schema::Schema;
use crate::solid::Model;
use crate::world::{Command, World};

/// Limits of a planning run.
#[derive(Clone, Copy, Debug)]
pub struct Budget {
    /// Expansion nodes at most: search nodes taken from the queue and progressed (for the
    /// exhaustive planner, states expanded).
    pub nodes: usize,
    pub time: std::time::Duration,
}

impl Default for Budget {
    fn default() -> Budget {
        Budget { nodes: 10_000, time: std::time::Duration::from_secs(60) }
    }
}

/// How a planning run ended.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub enum StopReason {
    /// A plan was found and the goal holds at its end in the emulator.
    Verified,
    /// No plan: why (no schema, no binding, an operator that cannot act).
    Refused(String),
    /// The budget ran out after this many nodes.
    OutOfBudget { nodes: usize, elapsed_ms: u128 },
}

/// One planned command and why it is there.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PlannedCommand {
    #[serde(skip)]
    pub command: Command,
    /// In the facts language, as an episode would write it.
    pub text: String,
    pub reason: String,
}

/// The result of planning.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Plan {
    pub goal: String,
    pub schema: Option<String>,
    pub bindings: Binding,
    pub commands: Vec<PlannedCommand>,
    pub verified: bool,
    pub stop: StopReason,
    /// Expansion nodes: search nodes taken from the queue and progressed (what the budget's
    /// `nodes` counts).
    pub nodes: usize,
    /// Roots of the search: role bindings of the goal's schemata (for a conjunction,
    /// combinations of one per conjunct).
    pub bindings_tried: usize,
    /// Subgoals found already true and skipped.
    pub skipped: Vec<String>,
}

/// Plan `goal` in `world` with `schemata` (those the library's goal index gave for it).
pub fn plan(world: &World, goal: &Atom, lib: &Library, schemata: &[&Schema], budget: Budget) -> Plan {
    plan_from(world, None, &BTreeSet::new(), &[(goal.clone(), schemata.to_vec())], &[Vec::new()], lib, budget).0
}

/// Plan a conjunction of goals, each with the schemata retrieved for it (N assemblies: the
/// same unit schema once per conjunct), the conjuncts' units interleaved where that is
/// shorter: one search over every binding of every conjunct and every interleaving of their
/// subgoals, so never longer than [`plan_sequential`]'s one after the other. A role the goal
/// does not fix never takes a piece another conjunct's binding or goal took (distinct roles
/// bind distinct pieces), and every conjunct must hold at the end.
pub fn plan_all(world: &World, goals: &[(Atom, Vec<&Schema>)], lib: &Library, budget: Budget) -> Plan {
    plan_constrained(world, goals, &[], lib, budget)
}

/// [`plan_all`] with conditions on pieces among the conjuncts (`constraints`: object concepts
/// or static relations, which no plan makes true). A constraint that is an object concept of a
/// goal's schema (`Peg(Pin, ?s)`) binds that schema's roles: it goes to the first goal one of
/// whose schemata declares it (and whose pieces do not contradict it), fixing the roles to its
/// constants, its concept holding with the `applicable` conditions; a schema of that goal
/// without the concept is not used. Any other constraint must hold of some of the world's
/// pieces. With no goal left, the plan is empty and verified when every constraint holds.
pub fn plan_constrained(world: &World, goals: &[(Atom, Vec<&Schema>)], constraints: &[Atom], lib: &Library, budget: Budget) -> Plan {
    let text = goals.iter().map(|(g, _)| g.to_string()).chain(constraints.iter().map(|c| c.to_string())).collect::<Vec<_>>().join(", ");
    let mut out = Plan { goal: text.clone(), schema: None, bindings: Vec::new(), commands: Vec::new(), verified: false, stop: StopReason::Refused("no goal".into()), nodes: 0, bindings_tried: 0, skipped: Vec::new() };
    // each constraint's goal: the first whose schemata declare its concept, its pieces agreeing
    let mut mine: Vec<Vec<Atom>> = vec![Vec::new(); goals.len()];
    let mut free: Vec<&Atom> = Vec::new();
    for c in constraints {
        let target = goals.iter().position(|(g, ss)| {
            ss.iter().any(|s| {
                let (t, used) = tie(s, std::slice::from_ref(c));
                let fixed = goal_binding(s, g).unwrap_or_default();
                !used.is_empty() && t.fixed.iter().all(|(r, v)| fixed.get(r).is_none_or(|old| old.to_string() == v.to_string()))
            })
        });
        match target {
            Some(i) => mine[i].push(c.clone()),
            None => free.push(c),
        }
    }
    if !free.is_empty() {
        let model = match Model::build(world) {
            Ok(m) => m,
            Err(e) => {
                out.stop = StopReason::Refused(e.to_string());
                return out;
            }
        };
        for c in free {
            if let Err(why) = static_holds(c, world, &model, lib) {
                out.stop = StopReason::Refused(why);
                return out;
            }
        }
        if goals.is_empty() {
            out.verified = true;
            out.stop = StopReason::Verified;
            return out;
        }
    }
    let mut p = plan_from(world, None, &BTreeSet::new(), goals, &mine, lib, budget).0;
    if !constraints.is_empty() {
        p.goal = text;
    }
    p
}

/// Plan a conjunction one conjunct after the other, each planned (best-first) from the state
/// the previous left, no open role taking a piece an earlier conjunct's binding took; every
/// conjunct must hold at the end. The reference [`plan_all`] is never longer than.
pub fn plan_sequential(world: &World, goals: &[(Atom, Vec<&Schema>)], lib: &Library, budget: Budget) -> Plan {
    let text = goals.iter().map(|(g, _)| g.to_string()).collect::<Vec<_>>().join(", ");
    let mut out = Plan { goal: text, schema: None, bindings: Vec::new(), commands: Vec::new(), verified: false, stop: StopReason::Refused("no goal".into()), nodes: 0, bindings_tried: 0, skipped: Vec::new() };
    let mut used: BTreeSet<String> = BTreeSet::new();
    let mut state: Option<State> = None;
    let mut names: Vec<String> = Vec::new();
    for (i, conjunct) in goals.iter().enumerate() {
        let (p, st) = plan_from(world, state.take(), &used, std::slice::from_ref(conjunct), &[Vec::new()], lib, budget);
        out.nodes += p.nodes;
        out.bindings_tried += p.bindings_tried;
        if p.stop != StopReason::Verified {
            out.stop = match p.stop {
                StopReason::Refused(why) => StopReason::Refused(format!("conjunct {} ({}): {why}", i + 1, conjunct.0)),
                other => other,
            };
            out.commands = p.commands;
            return out;
        }
        for (r, v) in &p.bindings {
            if world.find(v).is_some() {
                used.insert(v.clone());
            }
            let role = if goals.len() > 1 { format!("{r}#{}", i + 1) } else { r.clone() };
            out.bindings.push((role, v.clone()));
        }
        names.extend(p.schema);
        out.skipped.extend(p.skipped);
        out.commands = p.commands;
        state = st;
    }
    out.schema = Some(names.join(", "));
    // every conjunct at the end, replayed from the world's start
    let Ok(model) = Model::build(world) else { return out };
    let rules = goal_rules(lib);
    let all: Vec<Atom> = goals.iter().map(|(g, _)| g.clone()).collect();
    if let Err(why) = replay(world, &model, &rules, &out.commands, &all) {
        out.stop = StopReason::Refused(why);
        return out;
    }
    out.verified = true;
    out.stop = StopReason::Verified;
    out
}

/// Role bindings of more than one conjunct combined at most (the search's roots).
const COMBINATIONS: usize = 256;

/// Plan the conjunction `goals` from `start` (the world's placement when `None`), no open
/// role taking a piece of `used`, each goal's roles tied by its object concepts
/// (`constraints[i]` for `goals[i]`: a schema without them is not used); the plan's commands
/// include the start's. Returns the final state as well.
fn plan_from(world: &World, start: Option<State>, used: &BTreeSet<String>, goals: &[(Atom, Vec<&Schema>)], constraints: &[Vec<Atom>], lib: &Library, budget: Budget) -> (Plan, Option<State>) {
    let started = std::time::Instant::now();
    let text = goals.iter().map(|(g, _)| g.to_string()).collect::<Vec<_>>().join(", ");
    let refuse = |why: String, nodes: usize| Plan {
        goal: text.clone(),
        schema: None,
        bindings: Vec::new(),
        commands: Vec::new(),
        verified: false,
        stop: StopReason::Refused(why),
        nodes,
        bindings_tried: 0,
        skipped: Vec::new(),
    };
    let model = match Model::build(world) {
        Ok(m) => m,
        Err(e) => return (refuse(e.to_string(), 0), None),
    };
    // every conjunct's (schema, binding) options, or why it has none
    let mut options: Vec<Vec<(&Schema, Binding)>> = Vec::new();
    for (i, (goal, schemata)) in goals.iter().enumerate() {
        let tied_by: &[Atom] = constraints.get(i).map_or(&[], |c| c.as_slice());
        if schemata.is_empty() {
            return (refuse(format!("no schema in the library achieves {}; learn one from an episode that builds it (robbie learn)", goal.pred), 0), None);
        }
        let mut reasons: Vec<String> = Vec::new();
        let mut opts = Vec::new();
        let fixed: BTreeSet<String> = goal.args.iter().map(|a| a.to_string()).collect();
        // pieces another conjunct's goal names are that conjunct's
        let others: BTreeSet<String> = goals.iter().filter(|(g, _)| g != goal).flat_map(|(g, _)| g.args.iter().map(|a| a.to_string())).collect();
        for s in schemata {
            if let Err(why) = check_hows(s, lib) {
                return (refuse(why, 0), None);
            }
            let (tied, took) = tie(s, tied_by);
            if took.len() < tied_by.len() {
                let missing: Vec<String> = tied_by.iter().enumerate().filter(|(k, _)| !took.contains(k)).map(|(_, c)| c.pred.clone()).collect();
                reasons.push(format!("schema {} has no object concept {}", s.id, missing.join(", ")));
                continue;
            }
            match bindings_with(s, goal, &tied, world, &model, lib) {
                Ok(bs) => opts.extend(
                    bs.into_iter()
                        .filter(|b| !b.iter().any(|(_, v)| !fixed.contains(v) && (used.contains(v) || others.contains(v))))
                        .map(|b| (*s, b)),
                ),
                Err(why) => reasons.push(why),
            }
        }
        if opts.is_empty() {
            let why = if reasons.is_empty() { "every binding takes a piece another goal needs".to_string() } else { reasons.join("; ") };
            let why = if goals.len() > 1 { format!("conjunct {goal}: {why}") } else { why };
            return (refuse(why, 0), None);
        }
        options.push(opts);
    }
    // the roots: one binding per conjunct, open roles on distinct pieces
    let mut combos: Vec<Vec<usize>> = Vec::new();
    let mut pick: Vec<usize> = Vec::new();
    combine(world, goals, &options, &mut pick, &mut combos);
    if combos.is_empty() {
        return (refuse("no binding of the conjuncts' roles keeps their pieces distinct".into(), 0), None);
    }
    let roots: Vec<Root> = combos
        .iter()
        .map(|c| {
            let units: Vec<(&Schema, Env)> = c.iter().enumerate().map(|(i, &k)| (options[i][k].0, options[i][k].1.iter().map(|(r, v)| (r.clone(), Term::sym(v.clone()))).collect())).collect();
            let label = c.iter().enumerate().map(|(i, &k)| binding_text(&options[i][k].1)).collect::<Vec<_>>().join("; ");
            Root { units, label }
        })
        .collect();
    let rules = goal_rules(lib);
    let ops = Operators::new(world);
    let statics: Vec<Term> = crate::vocab::static_facts(world, &model).iter().map(|a| Term::app(a.pred.clone(), a.args.clone())).collect();
    let ctx = Ctx { world, lib, ops: &ops, fluents: crate::plan::Fluents::new(lib, world, &model), statics, budget, started, nodes: std::cell::Cell::new(0), floors: Default::default() };
    let start = match start {
        Some(st) => st,
        None => match Emulator::new(world) {
            Ok(emu) => State::new(emu),
            Err(e) => return (refuse(e.to_string(), 0), None),
        },
    };
    // the library's fluent rules must evaluate (within their budget) on a state
    if let Err(e) = ctx.fluents.try_of(&start.emu) {
        return (refuse(e.to_string(), 0), None);
    }
    let all: Vec<Atom> = goals.iter().map(|(g, _)| g.clone()).collect();
    let reached = |st: &State| -> Result<bool, String> {
        let facts = st.emu.state_facts(st.out.len() as u32);
        for g in &all {
            if !goal_holds(&rules, world, &model, &facts, g).map_err(|e| e.to_string())? {
                return Ok(false);
            }
        }
        Ok(true)
    };
    // a goal that holds from the start takes no command (not a schema's steps redone)
    if reached(&start) == Ok(true) {
        let mut p = refuse(String::new(), 0);
        p.verified = true;
        p.stop = StopReason::Verified;
        p.skipped = vec![text.clone()];
        return (p, Some(start));
    }
    let found = ctx.search(&start, &roots, &reached);
    let nodes = ctx.nodes.get();
    let plan_of = |root: usize, st: &State, verified: bool, stop: StopReason| {
        let c = &combos[root];
        let mut bindings = Vec::new();
        for (i, &k) in c.iter().enumerate() {
            for (r, v) in &options[i][k].1 {
                bindings.push((if goals.len() > 1 { format!("{r}#{}", i + 1) } else { r.clone() }, v.clone()));
            }
        }
        Plan {
            goal: text.clone(),
            schema: Some(c.iter().enumerate().map(|(i, &k)| options[i][k].0.id.0.clone()).collect::<Vec<_>>().join(", ")),
            bindings,
            commands: st.out.clone(),
            verified,
            stop,
            nodes,
            bindings_tried: roots.len(),
            skipped: st.skipped.clone(),
        }
    };
    match found {
        Found::Plan { state, root } => {
            let mut p = plan_of(root, &state, true, StopReason::Verified);
            // the proof: the whole plan replayed from the world's start
            if let Err(why) = replay(world, &model, &rules, &p.commands, &all) {
                p.verified = false;
                p.stop = StopReason::Refused(why);
            }
            (p, Some(state))
        }
        Found::NotReached { state, root } => {
            let p = plan_of(root, &state, false, StopReason::Refused("the goal does not hold at the end of the plan".into()));
            (p, Some(state))
        }
        Found::Refused(per_root) => {
            let why: Vec<String> = per_root.iter().filter(|(_, w)| !w.is_empty()).map(|(l, w)| format!("with {l}: {}", w.join("; "))).collect();
            (refuse(why.join("; "), nodes), None)
        }
        Found::Invalid(why) => (refuse(why, nodes), None),
        Found::OutOfBudget => {
            let mut p = refuse(String::new(), nodes);
            p.stop = StopReason::OutOfBudget { nodes, elapsed_ms: started.elapsed().as_millis() };
            (p, None)
        }
    }
}

/// Every choice of one option per conjunct (`pick` the choices so far) whose open roles take
/// pieces no earlier choice took, at most [`COMBINATIONS`].
fn combine(world: &World, goals: &[(Atom, Vec<&Schema>)], options: &[Vec<(&Schema, Binding)>], pick: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
    if out.len() >= COMBINATIONS {
        return;
    }
    let i = pick.len();
    if i == options.len() {
        out.push(pick.clone());
        return;
    }
    let taken: BTreeSet<&str> = pick.iter().enumerate().flat_map(|(j, &k)| options[j][k].1.iter().map(|(_, v)| v.as_str())).filter(|v| world.find(v).is_some()).collect();
    let fixed: BTreeSet<String> = goals[i].0.args.iter().map(|a| a.to_string()).collect();
    for (k, (_, b)) in options[i].iter().enumerate() {
        if b.iter().any(|(_, v)| !fixed.contains(v) && taken.contains(v.as_str())) {
            continue;
        }
        pick.push(k);
        combine(world, goals, options, pick, out);
        pick.pop();
    }
}

/// Replay `commands` from the world's start in a fresh emulator: none refused or closing on
/// nothing (a guarded move may stop at contact), and `goal` holds at the end by the joint rules.
fn replay(world: &World, model: &Model, rules: &crate::vocab::GoalRules, commands: &[PlannedCommand], goals: &[Atom]) -> Result<(), String> {
    let mut emu = Emulator::new(world).map_err(|e| e.to_string())?;
    for (i, c) in commands.iter().enumerate() {
        let report = emu.step(&c.command);
        if matches!(report.outcome, crate::emulator::Outcome::Refused { .. } | crate::emulator::Outcome::ClosedOnNothing { .. }) {
            return Err(format!("the plan does not replay: command {} ({}) {report}", i + 1, c.text));
        }
    }
    let facts = emu.state_facts(commands.len() as u32);
    for goal in goals {
        match goal_holds(rules, world, model, &facts, goal) {
            Ok(true) => {}
            Ok(false) => return Err(format!("{goal} does not hold when the plan is replayed")),
            Err(e) => return Err(e.to_string()),
        }
    }
    Ok(())
}

fn binding_text(b: &Binding) -> String {
    b.iter().map(|(r, v)| format!("?{r} = {v}")).collect::<Vec<_>>().join(", ")
}

/// Every `how` of the schema's subgoals names a schema of the library (or is `any`).
fn check_hows(s: &Schema, lib: &Library) -> Result<(), String> {
    for (k, f, how) in &s.subgoals {
        if let Term::Compound(name, _, _) = how {
            if lib.schema(name).is_none() {
                return Err(format!("schema {}'s subgoal {k} ({f}) names schema {name}, which is not in the library", s.id));
            }
        }
    }
    Ok(())
}
