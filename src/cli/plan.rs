//! `robbie plan`: retrieve a schema by the goal, bind it, plan, prove the plan in the emulator, print or save it.

use super::input::{open_reader, resolve_episode};
use super::CliError;
use robbie::lang::ast::{Atom, Term};
use robbie::{Budget, Plan, StopReason};
use std::path::Path;

/// Options of `robbie plan`.
pub struct PlanArgs<'a> {
    pub target: &'a str,
    pub episode: Option<&'a str>,
    pub goal: Option<&'a str>,
    pub json: bool,
    pub save: Option<&'a Path>,
    pub nodes: usize,
}

pub fn run(store: &Path, a: PlanArgs) -> Result<(), CliError> {
    let robbie = open_reader(store)?;
    let (ep, file) = resolve_episode(&robbie, a.target, a.episode)?;
    let lib = robbie.library(file.as_ref())?;
    let goal: Atom = match a.goal {
        Some(text) => match robbie::lang::parse_term(text, "--goal")? {
            Term::Compound(f, args, sp) => Atom { pred: f, args, span: sp },
            Term::Sym(f, sp) => Atom { pred: f, args: Vec::new(), span: sp },
            other => return Err(anyhow::anyhow!("--goal: expected a goal such as Concept(A, C), found {}", other.describe()).into()),
        },
        None => ep.goal.clone().ok_or_else(|| anyhow::anyhow!("{} has no goal(..) fact; give one with --goal", a.target))?,
    };
    // retrieval by goal: the library's goal index
    let plan = robbie.plan(&ep, &goal, &lib, Budget { nodes: a.nodes, ..Budget::default() })?;
    if let Some(path) = a.save {
        std::fs::write(path, episode_text(&ep, &plan, file.as_ref())).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?;
        eprintln!("wrote {}", path.display());
    }
    if a.json {
        let out = serde_json::json!({
            "goal": plan.goal,
            "schema": plan.schema,
            "bindings": plan.bindings.iter().map(|(r, v)| (r.clone(), serde_json::Value::String(v.clone()))).collect::<serde_json::Map<_, _>>(),
            "commands": plan.commands.iter().map(|c| c.text.clone()).collect::<Vec<_>>(),
            "verified": plan.verified,
            "reasons": plan.commands.iter().map(|c| c.reason.clone()).collect::<Vec<_>>(),
            "skipped": plan.skipped,
            "stop": plan.stop,
            "nodes": plan.nodes,
        });
        println!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
    } else {
        print_plan(&ep.name, &plan);
    }
    match &plan.stop {
        StopReason::Verified => Ok(()),
        StopReason::Refused(why) => Err(CliError::Refused(format!("no verified plan for {}: {why}", plan.goal))),
        StopReason::OutOfBudget { nodes, elapsed_ms } => {
            Err(CliError::Refused(format!("planning ran out of budget after {nodes} node(s), {elapsed_ms} ms")))
        }
    }
}

pub fn print_plan(world: &str, plan: &Plan) {
    println!(
        "plan for {} in {world}: {} command(s), schema {}, {}",
        plan.goal,
        plan.commands.len(),
        plan.schema.clone().unwrap_or_else(|| "none".into()),
        if plan.verified { "verified in the emulator" } else { "NOT verified" }
    );
    if !plan.bindings.is_empty() {
        println!("  bindings: {}", plan.bindings.iter().map(|(r, v)| format!("?{r} = {v}")).collect::<Vec<_>>().join(", "));
    }
    for s in &plan.skipped {
        println!("  already true, skipped: {s}");
    }
    for (i, c) in plan.commands.iter().enumerate() {
        println!("  {:>2}. {:<60}  # {}", i + 1, c.text, c.reason);
    }
}

/// The plan as an episode: the world's facts and the planned commands, so that it can be
/// loaded, simulated, explained and rendered like an observed one.
fn episode_text(ep: &robbie::Episode, plan: &Plan, file: Option<&robbie::Doc>) -> String {
    let mut s = format!("# A plan robbie made for {} (schema {}).\n", plan.goal, plan.schema.clone().unwrap_or_default());
    if let Some(d) = file {
        for c in d.clauses() {
            s.push_str(&format!("{c}\n"));
        }
    }
    s.push_str(&format!("episode {}_plan {{\n", ep.name));
    if let Some(d) = file {
        for b in d.episodes().filter(|b| b.name == ep.name) {
            for item in &b.items {
                if let robbie::lang::ast::Item::Clause(c) = item {
                    if c.head.pred != "command" && c.head.pred != "goal" {
                        s.push_str(&format!("    {c}\n"));
                    }
                }
            }
        }
    }
    s.push_str(&format!("    goal({}).\n", plan.goal));
    for (i, c) in plan.commands.iter().enumerate() {
        s.push_str(&format!("    command({}, {}).   # {}\n", i + 1, c.text, c.reason));
    }
    s.push_str("}\n");
    s
}
