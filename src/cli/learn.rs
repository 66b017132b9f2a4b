//! `robbie learn` and `robbie schemas`: generalize an explained episode into a stored schema; list and show the library.

use super::input::{open_reader, read_doc, resolve_episode, with_writer};
use robbie::Robbie;
use super::{CliError, Missing};
use std::path::Path;

pub fn run_learn(store: &Path, target: &str, which: Option<&str>, json: bool) -> Result<(), CliError> {
    // a new store is made only when learning succeeds
    with_writer(store, |robbie| learn_in(robbie, target, which, json))
}

fn learn_in(robbie: &Robbie, target: &str, which: Option<&str>, json: bool) -> Result<(), CliError> {
    // a file is loaded first: its goal's definition (and its pieces' shapes) must outlive it
    if Path::new(target).exists() || target == "-" {
        let doc = read_doc(Path::new(target))?;
        robbie.load(&[doc], false)?;
    }
    let (ep, file) = resolve_episode(&robbie, target, which)?;
    // learn the goal afresh: explain without what was learned of this goal before
    let lib = super::input::library(&robbie, file.as_ref())?;
    let (x, learned, stored) = super::progress::during(format!("learning from {}", ep.name), || robbie.learn(&ep, &lib))?;
    if json {
        super::json::print(serde_json::json!({
            "episode": x.episode,
            "schema": stored.name,
            "new": stored.new,
            "goal": learned.goal,
            "roles": learned.roles.iter().map(|r| super::json::role(r)).collect::<Vec<_>>(),
            "constraints": learned.constraints,
            "steps": learned.steps,
            "text": learned.text,
        }));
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
    let k = kb.knowledge()?;
    let schemata = robbie::read_schemata(&[&k])?;
    // (name, goal, learned from, file, text)
    let rows: Vec<(String, Option<String>, Option<String>, String, String)> = recs
        .iter()
        .map(|r| {
            let s = schemata.iter().find(|s| s.id.0 == r.name);
            let goal = s.and_then(|s| s.achieves.as_ref()).map(|g| g.to_string());
            (r.name.clone(), goal, s.and_then(|s| s.learned_from.clone()), r.file.clone(), r.text.clone())
        })
        .collect();
    let row_json = |(n, g, l, f, _): &(String, Option<String>, Option<String>, String, String)| serde_json::json!({ "name": n, "goal": g, "learned_from": l, "file": f });
    if let Some(name) = show {
        let row = rows.iter().find(|r| r.0 == name).ok_or_else(|| {
            let names: Vec<&str> = rows.iter().map(|r| r.0.as_str()).collect();
            CliError::not_found(Missing::Schema, name, format!("no schema `{name}` in the store{}; stored: {}", super::input::did_you_mean(name, names.iter().copied()), names.join(", ")))
        })?;
        if json {
            let mut v = row_json(row);
            v["text"] = serde_json::Value::String(row.4.clone());
            super::json::print(v);
        } else {
            print!("{}", row.4);
        }
        return Ok(());
    }
    if json {
        super::json::print(serde_json::json!({ "schemas": rows.iter().map(row_json).collect::<Vec<_>>() }));
    } else {
        for (n, g, l, f, _) in &rows {
            let origin = match l {
                Some(e) => format!("learned from {e}"),
                None => format!("built-in ({f})"),
            };
            println!("{n:<28} {:<40} {origin}", g.as_deref().unwrap_or("-"));
        }
    }
    Ok(())
}
