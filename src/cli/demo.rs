//! `robbie demo`: the whole story on the default store: load the paper's example, simulate and explain the training episode, learn a schema, plan figures 5 and 6 with it, draw it all.

use super::simulate::{diff, untimed};
use super::CliError;
use robbie::lang::ast::{Atom, Term};
use robbie::{Doc, Episode, Explanation, Outcome, Robbie, Trace};
use std::collections::BTreeSet;
use std::sync::atomic::{AtomicBool, Ordering};
use std::path::{Path, PathBuf};

/// With `--json` the story goes to stderr and stdout has only the JSON.
static TO_STDERR: AtomicBool = AtomicBool::new(false);

macro_rules! say {
    ($($t:tt)*) => {
        if TO_STDERR.load(Ordering::Relaxed) { eprintln!($($t)*) } else { println!($($t)*) }
    };
}

/// An episode or plan to draw, with each command's reason.
type Picture = (String, Episode, Vec<Option<String>>);

pub fn run(store: &Path, out: &Path, json: bool) -> Result<(), CliError> {
    TO_STDERR.store(json, Ordering::Relaxed);
    // a new store is made only when the demo succeeds
    super::input::with_writer(store, |robbie| demo_in(robbie, store, out, json))
}

fn demo_in(robbie: &Robbie, store: &Path, out: &Path, json: bool) -> Result<(), CliError> {
    let names = load_paper(&robbie, store)?;
    let training = names.first().ok_or_else(|| anyhow::anyhow!("the embedded example holds no episode"))?;
    let ep = robbie.episode(training)?.ok_or_else(|| anyhow::anyhow!("episode {training} is not in the store"))?;
    say!();
    say!(
        "Training episode {}: pieces {}; goal {}.",
        ep.name,
        ep.world.pieces.iter().map(|p| p.name.as_str()).collect::<Vec<_>>().join(", "),
        ep.goal.as_ref().map(|g| g.to_string()).unwrap_or_else(|| "none".into())
    );
    let trace = robbie::simulate(&ep.world, &ep.commands).map_err(|e| anyhow::anyhow!("{e}"))?;
    tell_run(&ep, &trace)?;
    let refused = trace.steps.iter().filter(|s| matches!(s.report.outcome, Outcome::Refused { .. })).count();
    if refused > 0 {
        return Err(CliError::Unexecuted(format!("{refused} command(s) of {} could not be executed", ep.name)));
    }
    say!();
    let lib = robbie.library(None)?;
    let x = super::progress::during(format!("explaining {}", ep.name), || robbie.explain(&ep, &lib))?;
    robbie.record(&x)?;
    say!("Explaining why the commands were there (the justification analyzer):");
    if !x.achieved {
        say!("  the goal {} is not reached: {}", x.goal, x.unmet.clone().unwrap_or_default());
        if json {
            super::json::print(serde_json::json!({ "store": store.display().to_string(), "episodes": names, "training": training_json(&x), "learned": null, "plans": [], "pictures": [] }));
        }
        return Ok(());
    }
    tell_explanation(&x);
    say!();
    say!("Learning a schema from it (the generalizer):");
    let (x, learned, stored) = super::progress::during(format!("learning from {}", ep.name), || robbie.learn(&ep, &lib))?;
    say!(
        "  {} {} for the goal {}, with roles {}:",
        if stored.new { "stored" } else { "already had" },
        stored.name,
        learned.goal,
        learned.roles.join(", ")
    );
    for s in &learned.steps {
        say!("    {s}");
    }
    say!("  applicable when: {}", learned.constraints.join(", "));

    let mut pictures: Vec<Picture> = vec![(ep.name.clone(), ep.clone(), reasons_of(&x))];
    let (planned, plans) = plan_worlds(&robbie, names.iter().skip(1))?;
    pictures.extend(planned);
    let (written, font) = draw_pictures(out, &pictures, &x)?;
    say!();
    say!("Pictures in {}/: {}", out.display(), written.iter().filter_map(|p| p.file_name()).map(|f| f.to_string_lossy().into_owned()).collect::<Vec<_>>().join(", "));
    if !font {
        say!("  (no PNGs: no font for their labels; install DejaVu Sans or set ROBBIE_FONT)");
    }
    say!();
    say!(
        "Next: `robbie explain {0}`, `robbie why {0} N`, `robbie schemas show {1}`, `robbie plan facts/paper/fig6.robbie`, `robbie query queries/resting.robbie`.",
        ep.name, stored.name
    );
    if json {
        super::json::print(serde_json::json!({
            "store": store.display().to_string(),
            "episodes": names,
            "training": training_json(&x),
            "learned": {
                "schema": stored.name,
                "new": stored.new,
                "goal": learned.goal,
                "roles": learned.roles.iter().map(|r| super::json::role(r)).collect::<Vec<_>>(),
            },
            "plans": plans,
            "pictures": written.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
        }));
    }
    Ok(())
}

/// The training episode's explanation in brief.
fn training_json(x: &Explanation) -> serde_json::Value {
    serde_json::json!({ "episode": x.episode, "goal": x.goal, "achieved": x.achieved, "commands": x.commands.len(), "needed": x.needed, "not_needed": x.not_needed })
}

/// Load the paper's example; the names of its episodes (the training episode first).
fn load_paper(robbie: &Robbie, store: &Path) -> Result<Vec<String>, CliError> {
    let docs = robbie::embedded::PAPER.iter().map(|(f, t)| Doc::parse(f, t)).collect::<Result<Vec<_>, _>>()?;
    let report = super::progress::during("loading the paper's example", || robbie.load(&docs, false))?;
    let names: Vec<String> = docs.iter().flat_map(|d| d.episodes().map(|b| b.name.clone()).collect::<Vec<_>>()).collect();
    say!(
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
    say!("Running its {} commands in the arm emulator:", ep.commands.len());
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
        say!("  {:>2}. {}{}", i + 1, ep.command_text[i], outcome);
        if !notes.is_empty() {
            say!("      {}", notes.join("; "));
        }
        prev = &step.facts;
    }
    say!();
    say!("At the end:");
    for f in prev.iter().filter(|f| ["on", "inserted", "travel", "holding", "empty"].contains(&f.pred.as_str())) {
        say!("  {}", untimed(f));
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
        say!("  commands {a:>2}-{e:<2} {}: makes {}", t.text, made.join(", "));
    }
    for j in &x.joints {
        say!("  {j}");
    }
    say!("  the goal {} holds; needed commands: {} of {}; pieces of the result: {}", x.goal, x.needed.len(), x.commands.len(), x.pieces.join(", "));
    if let Some(w) = x.why_command(x.commands.len().saturating_sub(1) as u32) {
        say!();
        say!("Why was {} needed?", w.subject);
        for s in &w.chain {
            say!("  {}", s.text);
        }
    }
}

/// Each command's first reason in the explanation.
fn reasons_of(x: &Explanation) -> Vec<Option<String>> {
    (1..=x.commands.len() as u32).map(|t| x.why_command(t).and_then(|w| w.chain.first().map(|s| s.text.clone()))).collect()
}

/// Plan the other worlds with the learned schema only; the verified plans, to draw, and
/// every plan as JSON.
fn plan_worlds<'a>(robbie: &Robbie, names: impl Iterator<Item = &'a String>) -> Result<(Vec<Picture>, Vec<serde_json::Value>), CliError> {
    let lib = robbie.library(None)?;
    let mut pictures = Vec::new();
    let mut plans = Vec::new();
    for name in names {
        let Some(world) = robbie.episode(name)? else { continue };
        let Some(goal) = world.goal.clone() else { continue };
        let plan = super::progress::during(format!("planning {name}"), || robbie.plan(&world, &goal, &lib, robbie::Budget::default()))?;
        say!();
        say!("{}", super::plan::plan_text(name, &plan).trim_end());
        plans.push(super::plan::plan_json(name, &plan));
        if plan.verified {
            let planned = Episode {
                name: format!("{name}_plan"),
                world: world.world.clone(),
                commands: plan.commands.iter().map(|c| c.command.clone()).collect(),
                command_text: plan.commands.iter().map(|c| c.text.clone()).collect(),
                goal: Some(goal.clone()),
                shapes: world.shapes.clone(),
            };
            let reasons = plan.commands.iter().map(|c| Some(c.reason.clone())).collect();
            pictures.push((planned.name.clone(), planned, reasons));
        }
    }
    Ok((pictures, plans))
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
        let html = super::progress::during(format!("drawing the storyboard of {name}"), || robbie::storyboard(episode, reasons, robbie::View::Iso)).map_err(|e| anyhow::anyhow!("{e}"))?;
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
