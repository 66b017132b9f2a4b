//! The planner: builds a goal from any initial placement with a learned schema, achieving its subgoals with the geometric operators and proving the plan in the emulator.
//!
//! [`plan`] takes the schemata retrieved for the goal (by the library's goal index), binds
//! their roles (`bind.rs`: the goal's pieces, then every binding of the other roles that
//! satisfies the schema's `applicable` conditions, or the reason there is none), and for each
//! binding walks the schema: each subgoal in order is skipped when its fluents already hold
//! (serendipity) and otherwise achieved by the operator that makes that kind of fluent true
//! (the operators' layer says which: `plan::Achiever`); an operator blocked because a piece
//! is covered first clears it. No fluent or schema is named here: which fluents, in which
//! order, is the schema's. The schema's steps come last.
//! Every command is run in the emulator as it is emitted, and the plan is reported verified
//! only if the goal holds at the end by the explanation's own joint rules (`goal.rs`). The
//! shortest plan over the bindings wins. The planner never edits the world; it asks the
//! emulator. `exhaustive.rs` is the reference planner the tests compare it with.

mod bind;
mod exhaustive;
mod goal;

pub use bind::{bindings, Binding};
pub use exhaustive::{exhaustive_plan, ExhaustiveResult};
pub use goal::{goal_holds, goal_rules};

use crate::emulator::Emulator;
use crate::lang::term::substitute;
use crate::vocab::Library;
use crate::lang::ast::{Atom, Clause, Term};
use crate::plan::{command_text, holds, run_commands, step_effects, Achiever, Operators, PlanFailure};
use crate::schema::Schema;
use crate::solid::Model;
use crate::world::{Command, World};
use std::collections::HashMap;

/// Limits of a planning run.
#[derive(Clone, Copy, Debug)]
pub struct Budget {
    /// Role bindings (and, for the exhaustive planner, search nodes) at most.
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
    /// Bindings tried.
    pub nodes: usize,
    /// Subgoals found already true and skipped.
    pub skipped: Vec<String>,
}

/// Plan `goal` in `world` with `schemata` (those the library's goal index gave for it).
pub fn plan(world: &World, goal: &Atom, lib: &Library, schemata: &[&Schema], budget: Budget) -> Plan {
    let started = std::time::Instant::now();
    let refuse = |why: String, nodes: usize| Plan {
        goal: goal.to_string(),
        schema: None,
        bindings: Vec::new(),
        commands: Vec::new(),
        verified: false,
        stop: StopReason::Refused(why),
        nodes,
        skipped: Vec::new(),
    };
    let model = match Model::build(world) {
        Ok(m) => m,
        Err(e) => return refuse(e.to_string(), 0),
    };
    if schemata.is_empty() {
        return refuse(format!("no schema in the library achieves {}; learn one from an episode that builds it (robbie learn)", goal.pred), 0);
    }
    let rules = goal_rules(lib);
    let ops = Operators::new(world);
    let mut best: Option<Plan> = None;
    let mut reasons: Vec<String> = Vec::new();
    let mut nodes = 0;
    for s in schemata {
        let bs = match bindings(s, goal, world, &model) {
            Ok(bs) => bs,
            Err(why) => {
                reasons.push(why);
                continue;
            }
        };
        for b in bs {
            nodes += 1;
            if nodes > budget.nodes || started.elapsed() > budget.time {
                let mut p = best.unwrap_or_else(|| refuse(String::new(), nodes));
                p.stop = StopReason::OutOfBudget { nodes, elapsed_ms: started.elapsed().as_millis() };
                p.nodes = nodes;
                return p;
            }
            match plan_binding(world, &model, &ops, &rules, s, &b, goal) {
                Ok((commands, skipped, verified)) => {
                    let better = best.as_ref().is_none_or(|p| (!p.verified && verified) || (p.verified == verified && commands.len() < p.commands.len()));
                    if better {
                        best = Some(Plan {
                            goal: goal.to_string(),
                            schema: Some(s.id.0.clone()),
                            bindings: b.clone(),
                            commands,
                            verified,
                            stop: if verified { StopReason::Verified } else { StopReason::Refused("the goal does not hold at the end of the plan".into()) },
                            nodes,
                            skipped,
                        });
                    }
                }
                Err(why) => reasons.push(format!("with {}: {why}", binding_text(&b))),
            }
        }
    }
    match best {
        Some(mut p) => {
            p.nodes = nodes;
            p
        }
        None => refuse(reasons.join("; "), nodes),
    }
}

fn binding_text(b: &Binding) -> String {
    b.iter().map(|(r, v)| format!("?{r} = {v}")).collect::<Vec<_>>().join(", ")
}

struct Run<'a> {
    world: &'a World,
    ops: &'a Operators<'a>,
    emu: Emulator,
    out: Vec<PlannedCommand>,
}

impl<'a> Run<'a> {
    fn emit(&mut self, commands: Vec<Command>, reason: &str, stop_ok: Option<usize>) -> Result<(), String> {
        run_commands(&mut self.emu, &commands, stop_ok).map_err(|e| e.to_string())?;
        for c in commands {
            self.out.push(PlannedCommand { text: command_text(&c), command: c, reason: reason.to_string() });
        }
        Ok(())
    }

    /// Run an operator; when it is blocked by pieces resting on one it needs, move those aside
    /// first (a `clear` subgoal) and try again.
    fn act(&mut self, reason: &str, depth: usize, op: &dyn Fn(&Operators, &Emulator) -> Result<Vec<Command>, PlanFailure>) -> Result<(), String> {
        match op(self.ops, &self.emu) {
            Ok(cmds) => {
                let stop_ok = cmds.iter().position(|c| matches!(c, Command::Translate { .. }));
                self.emit(cmds, reason, stop_ok)
            }
            Err(PlanFailure::Covered { piece, by }) if depth < 6 => {
                for b in by {
                    self.clear_by_moving(&b, &format!("clear {piece}, for: {reason}"), depth + 1)?;
                }
                self.act(reason, depth + 1, op)
            }
            Err(e) => Err(e.to_string()),
        }
    }

    fn clear_by_moving(&mut self, piece: &str, reason: &str, depth: usize) -> Result<(), String> {
        let id = self.world.find(piece).ok_or_else(|| format!("{piece} is not a piece"))?;
        let why = format!("MoveAside({piece}) to {reason}");
        self.act(&why, depth, &move |o: &Operators, e: &Emulator| o.move_aside(e, id))
    }

    /// Make the fluents true with the operator for their kind.
    fn achieve(&mut self, fluents: &[Term], how: &Term, reason: &str) -> Result<(), String> {
        match Achiever::of(fluents, how, &self.emu, self.world)? {
            Achiever::MoveAside(on_it) => {
                for x in on_it {
                    self.clear_by_moving(&x, reason, 0)?;
                }
                Ok(())
            }
            a => self.act(reason, 0, &move |o: &Operators, e: &Emulator| a.commands(o, e)),
        }
    }
}

/// Plan with one schema and one binding: subgoals in order (skipped when they hold), then the
/// steps; returns the commands, the skipped subgoals and whether the goal holds at the end.
fn plan_binding(
    world: &World,
    model: &Model,
    ops: &Operators,
    rules: &[Clause],
    s: &Schema,
    b: &Binding,
    goal: &Atom,
) -> Result<(Vec<PlannedCommand>, Vec<String>, bool), String> {
    let env: HashMap<String, Term> = b.iter().map(|(r, v)| (r.clone(), Term::sym(v.clone()))).collect();
    let emu = Emulator::new(world).map_err(|e| e.to_string())?;
    let mut run = Run { world, ops, emu, out: Vec::new() };
    let mut skipped = Vec::new();
    let mut ks: Vec<u32> = s.subgoals.iter().map(|(k, _, _)| *k).collect();
    ks.dedup();
    for k in ks {
        let group: Vec<&(u32, Term, Term)> = s.subgoals.iter().filter(|(j, _, _)| *j == k).collect();
        let fl: Vec<Term> = group.iter().map(|(_, f, _)| substitute(f, &env)).collect();
        let how = substitute(&group[0].2, &env);
        let text: Vec<String> = fl.iter().map(|f| f.to_string()).collect();
        if fl.iter().all(|f| holds(&run.emu, world, f)) {
            skipped.push(text.join(" and "));
            continue;
        }
        let reason = format!("subgoal {k}: make {} true ({how})", text.join(" and "));
        run.achieve(&fl, &how, &reason)?;
    }
    // the steps: the fluents they make true, by the operator for their kind
    let effects: Vec<Term> = step_effects(s.effects.iter().map(|e| substitute(e, &env)).collect());
    for st in &s.steps {
        let how = substitute(&Term::app(st.pred.clone(), st.args.clone()), &env);
        let reason = format!("step: {how}");
        if !effects.is_empty() {
            run.achieve(&effects, &how, &reason)?;
        }
    }
    let state = run.emu.state_facts(run.out.len() as u32);
    let verified = goal_holds(rules, world, model, &state, goal).map_err(|e| e.to_string())?;
    Ok((run.out, skipped, verified))
}
