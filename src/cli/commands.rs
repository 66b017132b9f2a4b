//! What each subcommand does: open the store, read files, call the library, print.

use super::{Cli, CliError, Cmd};
use anyhow::{anyhow, Context};
use robbie::{Doc, Episode, Kb};
use std::path::Path;
pub use super::store::open_reader;

pub fn dispatch(cli: Cli) -> Result<(), CliError> {
    super::store::set_wait(cli.wait);
    match cli.command {
        Cmd::Load { files, replace } => {
            let kb = open_kb(&cli.store)?;
            let docs = files.iter().map(|f| read_doc(f)).collect::<Result<Vec<_>, _>>()?;
            let report = load_checked(&kb, &docs, replace)?;
            println!(
                "loaded {} file(s) into {}: {} new knowledge clause(s) ({} already stored); episodes added: [{}], replaced: [{}], unchanged: [{}]; schemata added: [{}], replaced: [{}], unchanged: [{}]",
                docs.len(),
                cli.store.display(),
                report.knowledge_added,
                report.knowledge_unchanged,
                report.episodes_added.join(", "),
                report.episodes_replaced.join(", "),
                report.episodes_unchanged.join(", "),
                report.schemata_added.join(", "),
                report.schemata_replaced.join(", "),
                report.schemata_unchanged.join(", ")
            );
            kb.flush()?;
            Ok(())
        }
        Cmd::Facts { episode } => {
            let kb = open_reader(&cli.store)?;
            match episode {
                Some(name) => {
                    let rec = kb.episode_record(&name)?.ok_or_else(|| {
                        anyhow!("no episode `{name}` in the store; stored: {}", kb.episode_names().unwrap_or_default().join(", "))
                    })?;
                    println!("# episode {name}, loaded from {}", rec.file);
                    print!("{}", rec.text);
                }
                None => {
                    let k = kb.knowledge()?;
                    let clauses: Vec<_> = k.clauses().collect();
                    // schema blocks are listed by name below
                    println!("# knowledge: {} clause(s)", clauses.len());
                    for c in clauses {
                        println!("{c}");
                    }
                    let schemata = kb.schema_records()?;
                    println!("# schemata: {}", schemata.len());
                    for r in &schemata {
                        println!("{} (from {})", r.name, r.file);
                    }
                    let names = kb.episode_names()?;
                    println!("# episodes: {}", names.len());
                    for n in names {
                        if let Some(ep) = kb.episode(&n)? {
                            let rec = kb.episode_record(&n)?.map(|r| r.file).unwrap_or_default();
                            println!(
                                "{n}: {} piece(s) [{}], {} command(s), goal {} (from {rec})",
                                ep.world.pieces.len(),
                                ep.world.pieces.iter().map(|p| p.name.as_str()).collect::<Vec<_>>().join(", "),
                                ep.commands.len(),
                                ep.goal.as_ref().map(|g| g.to_string()).unwrap_or_else(|| "none".into())
                            );
                        }
                    }
                }
            }
            kb.flush()?;
            Ok(())
        }
        Cmd::Simulate { target, episode, json, full } => {
            let kb = open_reader(&cli.store)?;
            let (ep, _) = resolve_episode(&kb, &target, episode.as_deref())?;
            kb.flush()?;
            super::simulate::run(&ep, json, full)
        }
        Cmd::Render { target, episode, step, view, storyboard, out } => {
            let kb = open_reader(&cli.store)?;
            let (ep, file) = resolve_episode(&kb, &target, episode.as_deref())?;
            let done = super::render::run(&kb, &ep, file.as_ref(), &super::render::Request { step, view, storyboard, out });
            kb.flush()?;
            done
        }
        Cmd::Explain { target, episode, json, dot, svg } => super::explain::run_explain(&cli.store, &target, episode.as_deref(), json, dot, svg.as_deref()),
        Cmd::Why { target, command, piece, episode, json } => {
            super::explain::run_why(&cli.store, &target, episode.as_deref(), command, piece.as_deref(), json)
        }
        Cmd::Query { file, episode, why, json, dot } => super::query::run(&cli.store, &file, episode.as_deref(), why, json, dot),
        Cmd::Learn { target, episode, json } => super::learn::run_learn(&cli.store, &target, episode.as_deref(), json),
        Cmd::Schemas { action, json } => {
            let show = match &action {
                Some(super::SchemasCmd::Show { name }) => Some(name.as_str()),
                None => None,
            };
            super::learn::run_schemas(&cli.store, show, json)
        }
        Cmd::Plan { target, episode, goal, json, save, nodes } => super::plan::run(
            &cli.store,
            super::plan::PlanArgs { target: &target, episode: episode.as_deref(), goal: goal.as_deref(), json, save: save.as_deref(), nodes },
        ),
        Cmd::Store { action } => super::store::run(&cli.store, &action),
        Cmd::Demo { out } => {
            let kb = open_kb(&cli.store)?;
            super::demo::run(&kb, &cli.store, &out)
        }
    }
}

/// Open the store; a new, empty store is seeded with the built-in domain knowledge and
/// schema library.
pub fn open_kb(dir: &Path) -> Result<Kb, CliError> {
    let kb = Kb::open_wait(dir, super::store::wait())?;
    if kb.knowledge()?.module.items.is_empty() && kb.episode_names()?.is_empty() {
        let mut docs = vec![Doc::parse(robbie::embedded::DOMAIN.0, robbie::embedded::DOMAIN.1)?];
        for (file, text) in robbie::embedded::SCHEMATA {
            docs.push(Doc::parse(file, text)?);
        }
        kb.load(&docs, false)?;
        eprintln!(
            "note: new store at {}, seeded with the built-in domain knowledge and schema library (facts/domain.robbie, facts/schemata/)",
            dir.display()
        );
    }
    Ok(kb)
}

pub fn read_doc(path: &Path) -> Result<Doc, CliError> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    Ok(Doc::parse(&path.display().to_string(), &text)?)
}

/// Validate (facts and solid models) and write atomically.
pub fn load_checked(kb: &Kb, docs: &[Doc], replace: bool) -> Result<robbie::LoadReport, CliError> {
    let prepared = kb.prepare_load(docs, replace)?;
    for (ep, doc) in &prepared.episodes {
        robbie::check_solids(ep, doc)?;
    }
    Ok(kb.commit(prepared)?)
}

/// A facts file (its one episode, or `--episode`), or else a stored episode's name; with
/// the file's document when it came from a file (its own knowledge counts too).
pub fn resolve_episode(kb: &Kb, target: &str, which: Option<&str>) -> Result<(Episode, Option<Doc>), CliError> {
    let path = Path::new(target);
    if path.exists() {
        let doc = read_doc(path)?;
        robbie::check_doc(&doc)?;
        let names: Vec<String> = doc.episodes().map(|b| b.name.clone()).collect();
        let name = match (which, names.as_slice()) {
            (Some(w), _) => w.to_string(),
            (None, [one]) => one.clone(),
            (None, []) => return Err(anyhow!("{target} holds no `episode NAME {{ ... }}` block").into()),
            (None, _) => return Err(anyhow!("{target} holds several episodes ({}); choose one with --episode", names.join(", ")).into()),
        };
        let stored = kb.knowledge()?;
        let globals = robbie::knowledge_srcs(&[&stored]);
        let ep = robbie::episode_of(&doc, &globals, &name)?;
        robbie::check_solids(&ep, &doc)?;
        return Ok((ep, Some(doc)));
    }
    match kb.episode(target)? {
        Some(ep) => Ok((ep, None)),
        None => Err(anyhow!(
            "`{target}` is neither a file nor a stored episode (stored: {})",
            kb.episode_names()?.join(", ")
        )
        .into()),
    }
}
