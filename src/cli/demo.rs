//! `robbie demo`: the whole story on the default store: load the paper's example, simulate and explain the training episode, learn a schema, plan figures 5 and 6 with it, draw it all.

use super::input::open;
use super::simulate::{diff, untimed};
use super::CliError;
use robbie::lang::ast::{Atom, Term};
use robbie::{Doc, Episode, Explanation, Outcome, Robbie, Trace};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// An episode or plan to draw, with each command's reason.
type Picture = (String, Episode, Vec<Option<String>>);

pub fn run(store: &Path, out: &Path) -> Result<(), CliError> {
    let robbie = open(store)?;
    let names = load_paper(&robbie, store)?;
    let training = names.first().ok_or_else(|| anyhow::anyhow!("the embedded example holds no episode"))?;
    let ep = robbie.episode(training)?.ok_or_else(|| anyhow::anyhow!("episode {training} is not in the store"))?;
    println!();
    println!(
        "Training episode {}: pieces {}; goal {}.",
        ep.name,
        ep.world.pieces.iter().map(|p| p.name.as_str()).collect::<Vec<_>>().join(", "),
        ep.goal.as_ref().map(|g| g.to_string()).unwrap_or_else(|| "none".into())
    );
    let trace = robbie::simulate(&ep.world, &ep.commands).map_err(|e| anyhow::anyhow!("{e}"))?;
    tell_run(&ep, &trace)?;
    let refused = trace.steps.iter().filter(|s| matches!(s.report.outcome, Outcome::Refused { .. })).count();
    if refused > 0 {
        return Err(CliError::Refused(format!("{refused} command(s) of {} could not be executed", ep.name)));
    }
    println!();
    let lib = robbie.library(None)?;
    let x = robbie.explain(&ep, &lib)?;
    robbie.record(&x)?;
    println!("Explaining why the commands were there (the justification analyzer):");
    if !x.achieved {
        println!("  the goal {} is not reached: {}", x.goal, x.unmet.clone().unwrap_or_default());
        return Ok(());
    }
    tell_explanation(&x);
    println!();
    println!("Learning a schema from it (the generalizer):");
    let (x, learned, stored) = robbie.learn(&ep, &lib)?;
    println!(
        "  {} {} for the goal {}, with roles {}:",
        if stored.new { "stored" } else { "already had" },
        stored.name,
        learned.goal,
        learned.roles.join(", ")
    );
    for s in &learned.steps {
        println!("    {s}");
    }
    println!("  applicable when: {}", learned.constraints.join(", "));

    let mut pictures: Vec<Picture> = vec![(ep.name.clone(), ep.clone(), reasons_of(&x))];
    pictures.extend(plan_worlds(&robbie, names.iter().skip(1))?);
    let (written, font) = draw_pictures(out, &pictures, &x)?;
    println!();
    println!("Pictures in {}/: {}", out.display(), written.iter().filter_map(|p| p.file_name()).map(|f| f.to_string_lossy().into_owned()).collect::<Vec<_>>().join(", "));
    if !font {
        println!("  (no PNGs: no font for their labels; install DejaVu Sans or set ROBBIE_FONT)");
    }
    println!();
    println!(
        "Next: `robbie explain {0}`, `robbie why {0} N`, `robbie schemas show {1}`, `robbie plan facts/paper/fig6.robbie`, `robbie query queries/resting.robbie`.",
        ep.name, stored.name
    );
    Ok(())
}

/// Load the paper's example; the names of its episodes (the training episode first).
fn load_paper(robbie: &Robbie, store: &Path) -> Result<Vec<String>, CliError> {
    let docs = robbie::embedded::PAPER.iter().map(|(f, t)| Doc::parse(f, t)).collect::<Result<Vec<_>, _>>()?;
    let report = robbie.load(&docs, false)?;
    let names: Vec<String> = docs.iter().flat_map(|d| d.episodes().map(|b| b.name.clone()).collect::<Vec<_>>()).collect();
    println!(
        "Loaded the paper's example into {} ({} new, {} already there): episodes {}.",
        store.display(),
        report.episodes_added.len(),
        report.episodes_unchanged.len(),
        names.join(", ")
    );
    Ok(names)
}

/// Each command of the run and what a person would want to follow of its effect, then the
/// final state's contacts.
fn tell_run(ep: &Episode, trace: &Trace) -> Result<(), CliError> {
    let model = robbie::Model::build(&ep.world).map_err(|e| anyhow::anyhow!("{e}"))?;
    let is_hole = |piece: &Term, feature: &Term| {
        ep.world.find(&piece.to_string()).and_then(|id| model.piece(id)).is_some_and(|pm| pm.hole(&feature.to_string()).is_some())
    };
    // coaxial(t, p, f, q, g) once per pair (p before q), and only where a hole is involved
    let worth_telling_coaxial = |a: &Atom| {
        a.args.len() == 5 && a.args[1].to_string() < a.args[3].to_string() && (is_hole(&a.args[1], &a.args[2]) || is_hole(&a.args[3], &a.args[4]))
    };
    println!("Running its {} commands in the arm emulator:", ep.commands.len());
    let mut prev = &trace.initial;
    // The relations a person wants to follow; poses and the hotspot are in `robbie simulate`.
    let telling = ["holding", "on", "coaxial", "inserted", "travel"];
    for (i, step) in trace.steps.iter().enumerate() {
        let (added, removed) = diff(prev, &step.facts);
        let mut notes: Vec<String> = Vec::new();
        let coaxial_ok: BTreeSet<String> = step.facts.iter().filter(|a| a.pred == "coaxial" && worth_telling_coaxial(a)).map(untimed).collect();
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
    Ok(())
}

/// The top-level tasks in order with what each made true, the joints, and why the last but
/// one command was needed.
fn tell_explanation(x: &Explanation) {
    let net = &x.network;
    let mut tasks: Vec<&robbie::Instance> = net.instances.iter().filter(|i| !i.joint && net.parents(i.id).is_empty()).collect();
    tasks.sort_by_key(|i| i.interval.map(|(a, _)| a).unwrap_or(0));
    for t in tasks {
        let (a, e) = t.interval.unwrap_or((0, 0));
        let made: Vec<String> = net.consumers(t.id).into_iter().map(|(_, f)| f).collect::<BTreeSet<_>>().into_iter().collect();
        println!("  commands {a:>2}-{e:<2} {}: makes {}", t.text, made.join(", "));
    }
    for j in &x.joints {
        println!("  {j}");
    }
    println!("  the goal {} holds; needed commands: {} of {}; pieces of the result: {}", x.goal, x.needed.len(), x.commands.len(), x.pieces.join(", "));
    if let Some(w) = x.why_command(x.commands.len().saturating_sub(1) as u32) {
        println!();
        println!("Why was {} needed?", w.subject);
        for s in &w.chain {
            println!("  {}", s.text);
        }
    }
}

/// Each command's first reason in the explanation.
fn reasons_of(x: &Explanation) -> Vec<Option<String>> {
    (1..=x.commands.len() as u32).map(|t| x.why_command(t).and_then(|w| w.chain.first().map(|s| s.text.clone()))).collect()
}

/// Plan the other worlds with the learned schema only; the verified plans, to draw.
fn plan_worlds<'a>(robbie: &Robbie, names: impl Iterator<Item = &'a String>) -> Result<Vec<Picture>, CliError> {
    let lib = robbie.library(None)?;
    let mut pictures = Vec::new();
    for name in names {
        let Some(world) = robbie.episode(name)? else { continue };
        let Some(goal) = world.goal.clone() else { continue };
        let plan = robbie.plan(&world, &goal, &lib, robbie::Budget::default())?;
        println!();
        super::plan::print_plan(name, &plan);
        if plan.verified {
            let planned = Episode {
                name: format!("{name}_plan"),
                world: world.world.clone(),
                commands: plan.commands.iter().map(|c| c.command.clone()).collect(),
                command_text: plan.commands.iter().map(|c| c.text.clone()).collect(),
                goal: Some(goal.clone()),
            };
            let reasons = plan.commands.iter().map(|c| Some(c.reason.clone())).collect();
            pictures.push((planned.name.clone(), planned, reasons));
        }
    }
    Ok(pictures)
}

/// A storyboard of each episode and plan and its final state (SVG, and PNG when a font is
/// found), and the explanation graph; the files written, and whether there was a font.
fn draw_pictures(out: &Path, pictures: &[Picture], x: &Explanation) -> Result<(Vec<PathBuf>, bool), CliError> {
    std::fs::create_dir_all(out).map_err(|e| anyhow::anyhow!("cannot create {}: {e}", out.display()))?;
    let font = super::render::find_font().ok();
    let mut written = Vec::new();
    let write = |path: PathBuf, bytes: &[u8], written: &mut Vec<PathBuf>| -> Result<(), CliError> {
        std::fs::write(&path, bytes).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?;
        written.push(path);
        Ok(())
    };
    for (name, episode, reasons) in pictures {
        let html = robbie::storyboard(episode, reasons, robbie::View::Iso).map_err(|e| anyhow::anyhow!("{e}"))?;
        write(out.join(format!("{name}.html")), html.as_bytes(), &mut written)?;
        let last = robbie::state_at(episode, episode.commands.len()).map_err(|e| anyhow::anyhow!("{e}"))?;
        let drawing = robbie::draw(&episode.world, &last, robbie::View::Iso);
        let cfg = robbie::SvgConfig::default();
        write(out.join(format!("{name}-final.svg")), robbie::svg(&drawing, &cfg).as_bytes(), &mut written)?;
        if let Some(font) = &font {
            let bytes = robbie::png(&drawing, &cfg, font).map_err(|e| anyhow::anyhow!("{e}"))?;
            write(out.join(format!("{name}-final.png")), &bytes, &mut written)?;
        }
    }
    write(out.join(format!("{}-explanation.svg", x.episode)), robbie::explanation_svg(x).as_bytes(), &mut written)?;
    Ok((written, font.is_some()))
}
