//! `robbie simulate`: runs an episode in the emulator and prints each step's outcome and state.

use super::input::{open_reader, resolve_episode};
use super::CliError;
use robbie::lang::ast::{Atom, Term};
use robbie::{Episode, Outcome, Trace};
use std::collections::BTreeSet;
use std::path::Path;

/// A state fact without its time argument, as text (`on(D, B)` for `on(10, D, B)`).
pub fn untimed(a: &Atom) -> String {
    let rest: Vec<Term> = a.args.iter().skip(1).cloned().collect();
    Atom::new(a.pred.clone(), rest).to_string()
}

/// The facts that appeared and disappeared between two states (untimed).
pub fn diff(before: &[Atom], after: &[Atom]) -> (Vec<String>, Vec<String>) {
    let b: BTreeSet<String> = before.iter().map(untimed).collect();
    let a: BTreeSet<String> = after.iter().map(untimed).collect();
    (a.difference(&b).cloned().collect(), b.difference(&a).cloned().collect())
}

/// The held piece's name after a step, from its facts.
pub fn holding(facts: &[Atom]) -> Option<String> {
    facts.iter().find(|a| a.pred == robbie::state::HOLDING).and_then(|a| a.args.get(1)).map(|t| t.to_string())
}

pub fn run(store: &Path, target: &str, which: Option<&str>, json: bool, full: bool) -> Result<(), CliError> {
    let robbie = open_reader(store)?;
    let (ep, _) = resolve_episode(&robbie, target, which)?;
    robbie.kb().flush()?;
    let ep = &ep;
    let trace = robbie::simulate(&ep.world, &ep.commands).map_err(|e| anyhow::anyhow!("episode {}: {e}", ep.name))?;
    if json {
        print_json(ep, &trace);
    } else {
        print_text(ep, &trace, full);
    }
    let refused: Vec<String> = trace
        .steps
        .iter()
        .enumerate()
        .filter_map(|(i, s)| match &s.report.outcome {
            Outcome::Refused { reason } => Some(format!("command {} ({}) could not be executed: {reason}", i + 1, ep.command_text[i])),
            _ => None,
        })
        .collect();
    if refused.is_empty() {
        Ok(())
    } else {
        Err(CliError::Unexecuted(refused.join("\n       ")))
    }
}

fn print_text(ep: &Episode, trace: &Trace, full: bool) {
    println!("episode {}: {} piece(s), {} command(s)", ep.name, ep.world.pieces.len(), ep.commands.len());
    println!("0. initial state");
    for f in &trace.initial {
        println!("     {f}");
    }
    let mut prev = &trace.initial;
    for (i, step) in trace.steps.iter().enumerate() {
        println!("{}. {}: {}", i + 1, ep.command_text[i], step.report);
        if full {
            for f in &step.facts {
                println!("     {f}");
            }
        } else {
            let (added, removed) = diff(prev, &step.facts);
            for f in added {
                println!("     + {f}");
            }
            for f in removed {
                println!("     - {f}");
            }
        }
        prev = &step.facts;
    }
}

fn print_json(ep: &Episode, trace: &Trace) {
    let steps: Vec<serde_json::Value> = trace
        .steps
        .iter()
        .enumerate()
        .map(|(i, s)| {
            serde_json::json!({
                "index": i + 1,
                "command": ep.command_text[i],
                "outcome": s.report.to_string(),
                "refused": match &s.report.outcome {
                    Outcome::Refused { reason } => Some(reason.clone()),
                    _ => None,
                },
                "holding": holding(&s.facts),
                "gripper": s.gripper.to_json(),
                "events": s.report.events_json(s.gripper.holding.as_deref()),
                "facts": s.facts.iter().map(|f| f.to_string()).collect::<Vec<_>>(),
            })
        })
        .collect();
    let out = serde_json::json!({
        "episode": ep.name,
        "initial": trace.initial.iter().map(|f| f.to_string()).collect::<Vec<_>>(),
        "steps": steps,
    });
    super::json::print(out);
}
