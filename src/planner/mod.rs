//! The planner: builds a goal from any initial placement by expanding a schema over the library (hierarchical, from data), its geometry from the generators the schemata name, and proves the plan in the emulator.
//!
//! [`plan`] takes the schemata retrieved for the goal (by the library's goal index), binds
//! their roles (`bind.rs`: the goal's pieces, then every binding of the other roles that
//! satisfies the schema's `applicable` conditions, or the reason there is none), and for each
//! binding carries the schema out (`expand.rs`): each subgoal in order is skipped when its
//! fluents hold (serendipity), otherwise the schemata whose effects unify with it are
//! retrieved and carried out in turn, their `pre` and `needs` recursively first; at the
//! bottom a schema's `by(..)` generator emits the gripper commands. No fluent, schema or
//! generator is named here. A generator runs its commands on a copy of the node's emulator
//! and the node takes that copy (nothing is simulated twice); the chosen plan is then replayed
//! whole from the world's start in a fresh emulator, and reported verified only if the goal
//! holds at its end by the explanation's own joint rules (`vocab/goal.rs`). The shortest plan over the bindings wins. `exhaustive.rs` is the
//! reference planner the tests compare it with.

mod bind;
mod exhaustive;
mod expand;

pub use bind::{bindings, goal_binding, Binding};
pub use exhaustive::{exhaustive_plan, exhaustive_plan_with, ExhaustiveConfig, ExhaustiveResult, Merge};
pub use crate::vocab::goal::{goal_holds, goal_rules, unfold};

use crate::emulator::Emulator;
use crate::vocab::Library;
use crate::lang::ast::{Atom, Term};
use crate::plan::Operators;
use expand::{Ctx, Env, Fail, State};
use std::collections::BTreeSet;
use crate::schema::Schema;
use crate::solid::Model;
use crate::world::{Command, World};

/// Limits of a planning run.
#[derive(Clone, Copy, Debug)]
pub struct Budget {
    /// Expansion nodes at most: role bindings tried and schema instances carried out (for
    /// the exhaustive planner, states expanded).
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
    /// Expansion nodes: role bindings tried and schema instances carried out (what the
    /// budget's `nodes` counts).
    pub nodes: usize,
    /// Role bindings of the goal's schemata tried.
    pub bindings_tried: usize,
    /// Subgoals found already true and skipped.
    pub skipped: Vec<String>,
}

/// Plan `goal` in `world` with `schemata` (those the library's goal index gave for it).
pub fn plan(world: &World, goal: &Atom, lib: &Library, schemata: &[&Schema], budget: Budget) -> Plan {
    plan_from(world, None, &BTreeSet::new(), goal, lib, schemata, budget).0
}

/// Plan a conjunction of goals, each with the schemata retrieved for it (N assemblies: the
/// same unit schema once per conjunct), one after the other from the state the previous left.
/// A role the goal does not fix never takes a piece an earlier conjunct's binding took
/// (distinct roles bind distinct pieces), and every conjunct must hold at the end.
pub fn plan_all(world: &World, goals: &[(Atom, Vec<&Schema>)], lib: &Library, budget: Budget) -> Plan {
    let text = goals.iter().map(|(g, _)| g.to_string()).collect::<Vec<_>>().join(", ");
    let mut out = Plan { goal: text, schema: None, bindings: Vec::new(), commands: Vec::new(), verified: false, stop: StopReason::Refused("no goal".into()), nodes: 0, bindings_tried: 0, skipped: Vec::new() };
    let mut used: BTreeSet<String> = BTreeSet::new();
    let mut state: Option<State> = None;
    let mut names: Vec<String> = Vec::new();
    for (i, (goal, schemata)) in goals.iter().enumerate() {
        let (p, st) = plan_from(world, state.take(), &used, goal, lib, schemata, budget);
        out.nodes += p.nodes;
        out.bindings_tried += p.bindings_tried;
        if p.stop != StopReason::Verified {
            out.stop = match p.stop {
                StopReason::Refused(why) => StopReason::Refused(format!("conjunct {} ({goal}): {why}", i + 1)),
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
        out.skipped = p.skipped;
        out.commands = p.commands;
        state = st;
    }
    out.schema = Some(names.join(", "));
    // every conjunct at the end, by the joint rules
    let (Ok(model), Some(st)) = (Model::build(world), state.as_ref()) else { return out };
    let rules = goal_rules(lib);
    let facts = st.emu.state_facts(st.out.len() as u32);
    for (goal, _) in goals {
        if !goal_holds(&rules, world, &model, &facts, goal).unwrap_or(false) {
            out.stop = StopReason::Refused(format!("{goal} no longer holds at the end of the plan"));
            return out;
        }
    }
    out.verified = true;
    out.stop = StopReason::Verified;
    out
}

/// Plan `goal` from `start` (the world's placement when `None`), no open role taking a piece
/// of `used`; the plan's commands include the start's. Returns the final state as well.
fn plan_from(world: &World, start: Option<State>, used: &BTreeSet<String>, goal: &Atom, lib: &Library, schemata: &[&Schema], budget: Budget) -> (Plan, Option<State>) {
    let started = std::time::Instant::now();
    let refuse = |why: String, nodes: usize| Plan {
        goal: goal.to_string(),
        schema: None,
        bindings: Vec::new(),
        commands: Vec::new(),
        verified: false,
        stop: StopReason::Refused(why),
        nodes,
        bindings_tried: nodes,
        skipped: Vec::new(),
    };
    let model = match Model::build(world) {
        Ok(m) => m,
        Err(e) => return (refuse(e.to_string(), 0), None),
    };
    if schemata.is_empty() {
        return (refuse(format!("no schema in the library achieves {}; learn one from an episode that builds it (robbie learn)", goal.pred), 0), None);
    }
    let rules = goal_rules(lib);
    let ops = Operators::new(world);
    let statics: Vec<Term> = crate::vocab::static_facts(world, &model).iter().map(|a| Term::app(a.pred.clone(), a.args.clone())).collect();
    let ctx = Ctx { world, lib, ops: &ops, statics, budget, started, nodes: std::cell::Cell::new(0) };
    let mut best: Option<(Plan, State)> = None;
    let mut reasons: Vec<String> = Vec::new();
    let mut nodes = 0;
    for s in schemata {
        if let Err(why) = check_hows(s, lib) {
            return (refuse(why, nodes), None);
        }
        let bs = match bindings(s, goal, world, &model, lib) {
            Ok(bs) => bs,
            Err(why) => {
                reasons.push(why);
                continue;
            }
        };
        let fixed: BTreeSet<String> = goal.args.iter().map(|a| a.to_string()).collect();
        for b in bs {
            if b.iter().any(|(_, v)| used.contains(v) && !fixed.contains(v)) {
                continue;
            }
            nodes += 1;
            ctx.nodes.set(ctx.nodes.get() + 1);
            if ctx.nodes.get() > budget.nodes || started.elapsed() > budget.time {
                let (mut p, st) = best.map(|(p, st)| (p, Some(st))).unwrap_or_else(|| (refuse(String::new(), nodes), None));
                p.stop = StopReason::OutOfBudget { nodes: ctx.nodes.get(), elapsed_ms: started.elapsed().as_millis() };
                p.nodes = ctx.nodes.get();
                p.bindings_tried = nodes;
                return (p, st);
            }
            match plan_binding(&ctx, &model, &rules, start.clone(), s, &b, goal) {
                Ok((commands, skipped, verified, st)) => {
                    let better = best.as_ref().is_none_or(|(p, _)| (!p.verified && verified) || (p.verified == verified && commands.len() < p.commands.len()));
                    if better {
                        best = Some((Plan {
                            goal: goal.to_string(),
                            schema: Some(s.id.0.clone()),
                            bindings: b.clone(),
                            commands,
                            verified,
                            stop: if verified { StopReason::Verified } else { StopReason::Refused("the goal does not hold at the end of the plan".into()) },
                            nodes,
                            bindings_tried: nodes,
                            skipped,
                        }, st));
                    }
                }
                Err(Fail::Refused(why)) => reasons.push(format!("with {}: {why}", binding_text(&b))),
                Err(Fail::Invalid(why)) => return (refuse(why, ctx.nodes.get()), None),
                Err(Fail::Budget) => {
                    let (mut p, st) = best.map(|(p, st)| (p, Some(st))).unwrap_or_else(|| (refuse(String::new(), nodes), None));
                    p.stop = StopReason::OutOfBudget { nodes: ctx.nodes.get(), elapsed_ms: started.elapsed().as_millis() };
                    p.nodes = ctx.nodes.get();
                    p.bindings_tried = nodes;
                    return (p, st);
                }
            }
        }
    }
    match best {
        Some((mut p, st)) => {
            p.nodes = ctx.nodes.get();
            p.bindings_tried = nodes;
            if p.verified {
                // the proof: the whole plan replayed from the world's start
                if let Err(why) = replay(world, &model, &rules, &p.commands, goal) {
                    p.verified = false;
                    p.stop = StopReason::Refused(why);
                }
            }
            (p, Some(st))
        }
        None => {
            let mut p = refuse(reasons.join("; "), nodes);
            p.nodes = ctx.nodes.get();
            (p, None)
        }
    }
}

/// Replay `commands` from the world's start in a fresh emulator: none refused or closing on
/// nothing (a guarded move may stop at contact), and `goal` holds at the end by the joint rules.
fn replay(world: &World, model: &Model, rules: &crate::vocab::GoalRules, commands: &[PlannedCommand], goal: &Atom) -> Result<(), String> {
    let mut emu = Emulator::new(world).map_err(|e| e.to_string())?;
    for (i, c) in commands.iter().enumerate() {
        let report = emu.step(&c.command);
        if matches!(report.outcome, crate::emulator::Outcome::Refused { .. } | crate::emulator::Outcome::ClosedOnNothing { .. }) {
            return Err(format!("the plan does not replay: command {} ({}) {report}", i + 1, c.text));
        }
    }
    let facts = emu.state_facts(commands.len() as u32);
    match goal_holds(rules, world, model, &facts, goal) {
        Ok(true) => Ok(()),
        Ok(false) => Err(format!("{goal} does not hold when the plan is replayed")),
        Err(e) => Err(e.to_string()),
    }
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

/// Plan with one schema and one binding by expanding it over the library; returns the
/// commands, the skipped subgoals and whether the goal holds at the end.
#[allow(clippy::type_complexity)]
fn plan_binding(ctx: &Ctx, model: &Model, rules: &crate::vocab::GoalRules, start: Option<State>, s: &Schema, b: &Binding, goal: &Atom) -> Result<(Vec<PlannedCommand>, Vec<String>, bool, State), Fail> {
    let env: Env = b.iter().map(|(r, v)| (r.clone(), Term::sym(v.clone()))).collect();
    let mut st = match start {
        Some(st) => st,
        None => State::new(Emulator::new(ctx.world).map_err(|e| Fail::Refused(e.to_string()))?),
    };
    ctx.carry_out(&mut st, s, &env, &format!("{}", expand::instance(s, &env)), &mut Vec::new())?;
    let state = st.emu.state_facts(st.out.len() as u32);
    let verified = goal_holds(rules, ctx.world, model, &state, goal).map_err(|e| Fail::Refused(e.to_string()))?;
    Ok((st.out.clone(), st.skipped.clone(), verified, st))
}
