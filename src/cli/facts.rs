//! `robbie load` and `robbie facts`: load facts files into the store, all or nothing; list what is stored.

use super::input::{open, open_reader, read_doc};
use super::CliError;
use anyhow::anyhow;
use std::path::{Path, PathBuf};

pub fn run_load(store: &Path, files: &[PathBuf], replace: bool) -> Result<(), CliError> {
    let robbie = open(store)?;
    let docs = files.iter().map(|f| read_doc(f)).collect::<Result<Vec<_>, _>>()?;
    if let Some(empty) = docs.iter().find(|d| d.module.items.is_empty()) {
        return Err(robbie::LangError::meaning(Default::default(), "nothing to load: the file holds no facts, rules or blocks").in_file(&empty.file, &empty.text).into());
    }
    let report = robbie.load(&docs, replace)?;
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
    robbie.kb().flush()?;
    Ok(())
}

pub fn run_facts(store: &Path, episode: Option<&str>) -> Result<(), CliError> {
    let robbie = open_reader(store)?;
    let kb = robbie.kb();
    match episode {
        Some(name) => {
            let rec = kb
                .episode_record(name)?
                .ok_or_else(|| anyhow!("no episode `{name}` in the store; stored: {}", kb.episode_names().unwrap_or_default().join(", ")))?;
            println!("# episode {name}, loaded from {}", rec.file);
            print!("{}", rec.text);
        }
        None => print_store(kb)?,
    }
    kb.flush()?;
    Ok(())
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
    Ok(())
}
