//! `robbie demo`: loads the paper's example into the store, simulates the training episode and tells what happened.

use super::commands::load_checked;
use super::simulate::{diff, untimed};
use super::CliError;
use robbie::{Doc, Kb, Outcome};

pub fn run(kb: &Kb, dir: &std::path::Path) -> Result<(), CliError> {
    let docs = robbie::embedded::PAPER.iter().map(|(f, t)| Doc::parse(f, t)).collect::<Result<Vec<_>, _>>()?;
    let report = load_checked(kb, &docs, false)?;
    kb.flush()?;
    let names: Vec<String> = docs.iter().flat_map(|d| d.episodes().map(|b| b.name.clone()).collect::<Vec<_>>()).collect();
    println!(
        "Loaded the paper's example into {} ({} new, {} already there): episodes {}.",
        dir.display(),
        report.episodes_added.len(),
        report.episodes_unchanged.len(),
        names.join(", ")
    );
    let training = names.first().ok_or_else(|| anyhow::anyhow!("the embedded example holds no episode"))?;
    let ep = kb.episode(training)?.ok_or_else(|| anyhow::anyhow!("episode {training} is not in the store"))?;
    println!();
    println!(
        "Training episode {}: pieces {}; goal {}.",
        ep.name,
        ep.world.pieces.iter().map(|p| p.name.as_str()).collect::<Vec<_>>().join(", "),
        ep.goal.as_ref().map(|g| g.to_string()).unwrap_or_else(|| "none".into())
    );
    let trace = robbie::simulate(&ep.world, &ep.commands).map_err(|e| anyhow::anyhow!("{e}"))?;
    let model = robbie::Model::build(&ep.world).map_err(|e| anyhow::anyhow!("{e}"))?;
    let is_hole = |piece: &robbie::lang::ast::Term, feature: &robbie::lang::ast::Term| {
        ep.world
            .find(&piece.to_string())
            .and_then(|id| model.piece(id))
            .is_some_and(|pm| pm.hole(&feature.to_string()).is_some())
    };
    // coaxial(t, p, f, q, g) once per pair (p before q), and only where a hole is involved
    let worth_telling_coaxial = |a: &robbie::lang::ast::Atom| {
        a.args.len() == 5
            && a.args[1].to_string() < a.args[3].to_string()
            && (is_hole(&a.args[1], &a.args[2]) || is_hole(&a.args[3], &a.args[4]))
    };
    println!("Running its {} commands in the arm emulator:", ep.commands.len());
    let mut prev = &trace.initial;
    // The relations a person wants to follow; poses and the hotspot are in `robbie simulate`.
    let telling = ["holding", "on", "coaxial", "inserted", "travel"];
    for (i, step) in trace.steps.iter().enumerate() {
        let (added, removed) = diff(prev, &step.facts);
        let mut notes: Vec<String> = Vec::new();
        let coaxial_ok: std::collections::BTreeSet<String> =
            step.facts.iter().filter(|a| a.pred == "coaxial" && worth_telling_coaxial(a)).map(untimed).collect();
        for f in &added {
            let wanted = if f.starts_with("coaxial(") {
                coaxial_ok.contains(f)
            } else {
                telling.iter().any(|r| f.starts_with(&format!("{r}("))) || (f.starts_with("facing(") && f.ends_with(", up)") && !f.contains("top"))
            };
            if wanted {
                notes.push(f.clone());
            }
        }
        for f in &removed {
            if f.starts_with("on(") || f.starts_with("holding(") {
                notes.push(format!("no longer {f}"));
            }
        }
        let outcome = match &step.report.outcome {
            Outcome::Done if step.report.fallen.is_empty() => String::new(),
            _ => format!(" [{}]", step.report),
        };
        println!("  {:>2}. {}{}", i + 1, ep.command_text[i], outcome);
        if !notes.is_empty() {
            println!("      {}", notes.join("; "));
        }
        prev = &step.facts;
    }
    println!();
    println!("At the end:");
    for f in prev.iter().filter(|f| ["on", "inserted", "travel", "holding", "empty"].contains(&f.pred.as_str())) {
        println!("  {}", untimed(f));
    }
    let refused = trace.steps.iter().filter(|s| matches!(s.report.outcome, Outcome::Refused { .. })).count();
    if refused > 0 {
        return Err(CliError::Refused(format!("{refused} command(s) of {} could not be executed", ep.name)));
    }
    println!();
    println!("Next: `robbie simulate {} --json` for every state fact, `robbie facts` for the store.", ep.name);
    Ok(())
}
