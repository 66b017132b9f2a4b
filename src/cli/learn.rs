//! `robbie learn` and `robbie schemas`: generalize an explained episode into a stored schema; list and show the library.

use super::input::{open, open_reader, read_doc, resolve_episode};
use super::CliError;
use std::path::Path;

pub fn run_learn(store: &Path, target: &str, which: Option<&str>, json: bool) -> Result<(), CliError> {
    let robbie = open(store)?;
    // a file is loaded first: its goal's definition (and its pieces' shapes) must outlive it
    if Path::new(target).exists() {
        let doc = read_doc(Path::new(target))?;
        robbie.load(&[doc], false)?;
    }
    let (ep, file) = resolve_episode(&robbie, target, which)?;
    // learn the goal afresh: explain without what was learned of this goal before
    let lib = robbie.library(file.as_ref())?;
    let (x, learned, stored) = robbie.learn(&ep, &lib)?;
    if json {
        let out = serde_json::json!({
            "schema": stored.name,
            "new": stored.new,
            "goal": learned.goal,
            "roles": learned.roles,
            "constraints": learned.constraints,
            "steps": learned.steps,
            "text": learned.text,
        });
        println!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
    } else {
        if stored.new {
            println!("# learned {} from episode {}, stored under goal {}", stored.name, x.episode, learned.goal);
        } else {
            println!("# the schema learned from {} is already stored as {} (not duplicated)", x.episode, stored.name);
        }
        print!("{}", learned.text);
        println!("# steps:");
        for s in &learned.steps {
            println!("#   {s}");
        }
    }
    Ok(())
}

pub fn run_schemas(store: &Path, show: Option<&str>, json: bool) -> Result<(), CliError> {
    let robbie = open_reader(store)?;
    let kb = robbie.kb();
    let recs = kb.schema_records()?;
    kb.flush()?;
    if let Some(name) = show {
        let rec = recs.iter().find(|r| r.name == name).ok_or_else(|| {
            anyhow::anyhow!("no schema `{name}` in the store; stored: {}", recs.iter().map(|r| r.name.as_str()).collect::<Vec<_>>().join(", "))
        })?;
        print!("{}", rec.text);
        return Ok(());
    }
    let k = kb.knowledge()?;
    let schemata = robbie::read_schemata(&[&k])?;
    let rows: Vec<(String, String, String)> = recs
        .iter()
        .map(|r| {
            let s = schemata.iter().find(|s| s.id.0 == r.name);
            let goal = s.and_then(|s| s.achieves.as_ref()).map(|g| g.to_string()).unwrap_or_else(|| "-".into());
            let origin = match s.and_then(|s| s.learned_from.clone()) {
                Some(e) => format!("learned from {e}"),
                None => format!("built-in ({})", r.file),
            };
            (r.name.clone(), goal, origin)
        })
        .collect();
    if json {
        let out: Vec<serde_json::Value> = rows.iter().map(|(n, g, o)| serde_json::json!({ "name": n, "goal": g, "origin": o })).collect();
        println!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
    } else {
        for (n, g, o) in rows {
            println!("{n:<28} {g:<40} {o}");
        }
    }
    Ok(())
}
