//! `robbie demo`: the whole story on the default store: load the paper's example, simulate and explain the training episode, learn a schema, plan figures 5 and 6 with it, draw it all.

use super::commands::load_checked;
use super::simulate::{diff, untimed};
use super::CliError;
use robbie::{Doc, Kb, Outcome};

pub fn run(kb: &Kb, dir: &std::path::Path, out: &std::path::Path) -> Result<(), CliError> {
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
    let lib = super::explain::library(kb, None)?;
    let x = robbie::explain(&ep, &lib, robbie::ExplainConfig::default()).map_err(|e| anyhow::anyhow!("cannot explain {}: {e}", ep.name))?;
    kb.put_explanation(&x)?;
    kb.flush()?;
    println!("Explaining why the commands were there (the justification analyzer):");
    if !x.achieved {
        println!("  the goal {} is not reached: {}", x.goal, x.unmet.clone().unwrap_or_default());
        return Ok(());
    }
    let net = &x.network;
    let mut tasks: Vec<&robbie::Instance> = net.instances.iter().filter(|i| !i.joint && net.parents(i.id).is_empty()).collect();
    tasks.sort_by_key(|i| i.interval.map(|(a, _)| a).unwrap_or(0));
    for t in tasks {
        let (a, e) = t.interval.unwrap_or((0, 0));
        let made: Vec<String> = net.consumers(t.id).into_iter().map(|(_, f)| f).collect::<std::collections::BTreeSet<_>>().into_iter().collect();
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
    println!();
    println!("Learning a schema from it (the generalizer):");
    let concept = x.goal.split('(').next().unwrap_or_default().to_string();
    let fresh = lib.without_learned_for(&concept);
    let x = robbie::explain(&ep, &fresh, robbie::ExplainConfig::default()).map_err(|e| anyhow::anyhow!("cannot explain {}: {e}", ep.name))?;
    let learned = robbie::generalize(&x, &fresh).map_err(|e| anyhow::anyhow!("{e}"))?;
    let stored = kb.store_learned(&learned)?;
    kb.flush()?;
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

    // plan the other worlds with the learned schema only
    let lib = super::explain::library(kb, None)?;
    let mut pictures: Vec<(String, robbie::Episode, Vec<Option<String>>)> = Vec::new();
    let reasons_of = |x: &robbie::Explanation| -> Vec<Option<String>> {
        (1..=x.commands.len() as u32).map(|t| x.why_command(t).and_then(|w| w.chain.first().map(|s| s.text.clone()))).collect()
    };
    pictures.push((ep.name.clone(), ep.clone(), reasons_of(&x)));
    for name in names.iter().skip(1) {
        let Some(world) = kb.episode(name)? else { continue };
        let Some(goal) = world.goal.clone() else { continue };
        let schemata: Vec<&robbie::Schema> = kb.schemata_for_goal(&goal.pred)?.iter().filter_map(|n| lib.schema(n)).collect();
        let plan = robbie::plan(&world.world, &goal, &lib, &schemata, robbie::Budget::default());
        println!();
        super::plan::print_plan(name, &plan);
        if plan.verified {
            let planned = robbie::Episode {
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

    // pictures: a storyboard of each episode and plan, and its final state
    std::fs::create_dir_all(out).map_err(|e| anyhow::anyhow!("cannot create {}: {e}", out.display()))?;
    let font = super::render::find_font().ok();
    let mut written = Vec::new();
    for (name, episode, reasons) in &pictures {
        let html = robbie::storyboard(episode, reasons, robbie::View::Iso).map_err(|e| anyhow::anyhow!("{e}"))?;
        let path = out.join(format!("{name}.html"));
        std::fs::write(&path, html).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?;
        written.push(path);
        let last = robbie::state_at(episode, episode.commands.len()).map_err(|e| anyhow::anyhow!("{e}"))?;
        let drawing = robbie::draw(&episode.world, &last, robbie::View::Iso);
        let cfg = robbie::SvgConfig::default();
        let svg_path = out.join(format!("{name}-final.svg"));
        std::fs::write(&svg_path, robbie::svg(&drawing, &cfg)).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", svg_path.display()))?;
        written.push(svg_path);
        if let Some(font) = &font {
            let png_path = out.join(format!("{name}-final.png"));
            let bytes = robbie::png(&drawing, &cfg, font).map_err(|e| anyhow::anyhow!("{e}"))?;
            std::fs::write(&png_path, bytes).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", png_path.display()))?;
            written.push(png_path);
        }
    }
    let graph = out.join(format!("{}-explanation.svg", ep.name));
    std::fs::write(&graph, robbie::explanation_svg(&x)).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", graph.display()))?;
    written.push(graph);
    println!();
    println!("Pictures in {}/: {}", out.display(), written.iter().filter_map(|p| p.file_name()).map(|f| f.to_string_lossy().into_owned()).collect::<Vec<_>>().join(", "));
    if font.is_none() {
        println!("  (no PNGs: no font for their labels; install DejaVu Sans or set ROBBIE_FONT)");
    }
    println!();
    println!(
        "Next: `robbie explain {0}`, `robbie why {0} N`, `robbie schemas show {1}`, `robbie plan facts/paper/fig6.robbie`, `robbie query queries/resting.robbie`.",
        ep.name, stored.name
    );
    Ok(())
}
