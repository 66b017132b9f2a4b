//! `robbie load` and `robbie facts`: load facts files into the store, all or nothing; list what is stored.

use super::input::{did_you_mean, open_reader, read_load_doc, with_writer};
use super::{CliError, Missing};
use std::path::{Path, PathBuf};

pub fn run_load(store: &Path, files: &[PathBuf], replace: bool, json: bool) -> Result<(), CliError> {
    // read every file before the store is opened (or made): a bad file leaves no store behind
    let files = files.iter().map(|f| read_load_doc(f)).collect::<Result<Vec<_>, _>>()?;
    if let Some(empty) = files.iter().find(|f| f.is_empty()) {
        return Err(robbie::LangError::meaning(Default::default(), "nothing to load: the file holds no facts, rules or blocks").in_file(&empty.doc.file, &empty.doc.text).into());
    }
    // a new store is made only when the load succeeds
    let report = with_writer(store, |robbie| {
        let report = super::progress::during(format!("loading {} file(s)", files.len()), || robbie.load_files(&files, replace))?;
        robbie.kb().flush()?;
        Ok(report)
    })?;
    let docs: Vec<&robbie::Doc> = files.iter().map(|f| &f.doc).collect();
    if json {
        super::json::print(serde_json::json!({
            "store": store.display().to_string(),
            "files": docs.iter().map(|d| d.file.clone()).collect::<Vec<_>>(),
            "knowledge": { "added": report.knowledge_added, "unchanged": report.knowledge_unchanged },
            "episodes": { "added": report.episodes_added, "replaced": report.episodes_replaced, "unchanged": report.episodes_unchanged },
            "schemata": { "added": report.schemata_added, "replaced": report.schemata_replaced, "unchanged": report.schemata_unchanged },
        }));
        return Ok(());
    }
    println!(
        "loaded {} file(s) into {}: {} new knowledge clause(s) ({} already stored); episodes added: [{}], replaced: [{}], unchanged: [{}]; schemata added: [{}], replaced: [{}], unchanged: [{}]",
        docs.len(),
        store.display(),
        report.knowledge_added,
        report.knowledge_unchanged,
        report.episodes_added.join(", "),
        report.episodes_replaced.join(", "),
        report.episodes_unchanged.join(", "),
        report.schemata_added.join(", "),
        report.schemata_replaced.join(", "),
        report.schemata_unchanged.join(", ")
    );
    Ok(())
}

pub fn run_facts(store: &Path, episode: Option<&str>, json: bool) -> Result<(), CliError> {
    let robbie = open_reader(store)?;
    let kb = robbie.kb();
    match episode {
        Some(name) => {
            let rec = kb.episode_record(name)?.ok_or_else(|| {
                let names = kb.episode_names().unwrap_or_default();
                CliError::not_found(Missing::Episode, name, format!("no episode `{name}` in the store{}; stored: {}", did_you_mean(name, names.iter().map(String::as_str)), names.join(", ")))
            })?;
            if json {
                super::json::print(serde_json::json!({ "episode": name, "file": rec.file, "text": rec.text }));
            } else {
                println!("# episode {name}, loaded from {}", rec.file);
                print!("{}", rec.text);
            }
        }
        None if json => super::json::print(store_json(kb)?),
        None => print_store(kb)?,
    }
    kb.flush()?;
    Ok(())
}

/// One stored episode in a line's worth: name, pieces, commands, goal, file.
struct EpisodeRow {
    name: String,
    pieces: Vec<String>,
    commands: usize,
    goal: Option<String>,
    file: String,
}

fn episode_rows(kb: &robbie::Kb) -> Result<Vec<EpisodeRow>, CliError> {
    let mut rows = Vec::new();
    for n in kb.episode_names()? {
        if let Some(ep) = kb.episode(&n)? {
            rows.push(EpisodeRow {
                file: kb.episode_record(&n)?.map(|r| r.file).unwrap_or_default(),
                pieces: ep.world.pieces.iter().map(|p| p.name.clone()).collect(),
                commands: ep.commands.len(),
                goal: ep.goal.as_ref().map(|g| g.to_string()),
                name: n,
            });
        }
    }
    Ok(rows)
}

fn store_json(kb: &robbie::Kb) -> Result<serde_json::Value, CliError> {
    let k = kb.knowledge()?;
    let schemata = kb.schema_records()?;
    Ok(serde_json::json!({
        "knowledge": k.clauses().map(|c| c.to_string()).collect::<Vec<_>>(),
        "schemata": schemata.iter().map(|r| serde_json::json!({ "name": r.name, "file": r.file })).collect::<Vec<_>>(),
        "episodes": episode_rows(kb)?.iter().map(|e| serde_json::json!({ "name": e.name, "pieces": e.pieces, "commands": e.commands, "goal": e.goal, "file": e.file })).collect::<Vec<_>>(),
    }))
}

/// The knowledge clause by clause, the schemata by name, the episodes in a line each.
fn print_store(kb: &robbie::Kb) -> Result<(), CliError> {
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
    let rows = episode_rows(kb)?;
    println!("# episodes: {}", rows.len());
    for e in rows {
        println!(
            "{}: {} piece(s) [{}], {} command(s), goal {} (from {})",
            e.name,
            e.pieces.len(),
            e.pieces.join(", "),
            e.commands,
            e.goal.as_deref().unwrap_or("none"),
            e.file
        );
    }
    Ok(())
}
