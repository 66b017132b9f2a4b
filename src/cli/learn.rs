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
    // what is stored under the name: the schema just learned, or the one already there (whose
    // concepts the user may have renamed)
    let text = robbie.kb().schema_records()?.into_iter().find(|r| r.name == stored.name).map(|r| r.text).unwrap_or_else(|| learned.text.clone());
    let now = super::input::library(robbie, None)?;
    let concepts = now.schema(&stored.name).map(robbie::schema_concepts).unwrap_or_default();
    if json {
        super::json::print(serde_json::json!({
            "episode": x.episode,
            "schema": stored.name,
            "new": stored.new,
            "goal": learned.goal,
            "roles": learned.roles.iter().map(|r| super::json::role(r)).collect::<Vec<_>>(),
            "constraints": learned.constraints,
            "steps": learned.steps,
            "replaced": learned.replaced.iter().map(|r| serde_json::json!({
                "step": r.step,
                "part": r.part,
                "commands": r.commands,
                "was": r.was,
                "replacement": r.replacement,
                "why": r.why,
            })).collect::<Vec<_>>(),
            "reduced": {
                "commands": learned.reduced.commands,
                "observed": learned.reduced.observed,
                "reaches_goal": learned.reduced.reaches_goal,
                "failure": learned.reduced.failure,
            },
            "concepts": concepts.iter().map(super::concepts::concept_json).collect::<Vec<_>>(),
            "text": text,
        }));
    } else {
        if stored.new {
            println!("# learned {} from episode {}, stored under goal {}", stored.name, x.episode, learned.goal);
        } else {
            println!("# the schema learned from {} is already stored as {} (not duplicated)", x.episode, stored.name);
        }
        print!("{text}");
        println!("# steps:");
        for s in &learned.steps {
            println!("#   {s}");
        }
        print!("{}", replaced_text(&x.episode, &learned));
        if !concepts.is_empty() {
            println!("# object concepts (robbie concepts show NAME):");
            let mut roles: Vec<&str> = concepts.iter().map(|c| c.role.as_str()).collect();
            roles.dedup();
            for r in roles {
                let names: Vec<&str> = concepts.iter().filter(|c| c.role == r).map(|c| c.name.as_str()).collect();
                println!("#   ?{r}: {}", names.join(", "));
            }
        }
    }
    Ok(())
}

/// What the schema does without, in comment lines: each replaced training run, and the
/// replay of the training as the schema does it.
fn replaced_text(episode: &str, learned: &robbie::Learned) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let r = &learned.reduced;
    if !learned.replaced.is_empty() {
        let _ = writeln!(s, "# replaced (in {episode}, by the explanation's redundancy):");
        for x in &learned.replaced {
            let by = x.replacement.as_deref().map_or_else(|| "nothing".to_string(), |m| format!("one {m}"));
            let _ = writeln!(s, "#   {} in {}'s {}: {} -> {by}: {}", list(&x.commands), x.step, x.part, x.was.join(", "), x.why);
        }
    }
    if r.reaches_goal {
        let _ = writeln!(
            s,
            "# checked: {episode} as the schema does it ({} of its {} commands: the needed ones, each redundant run replaced) replayed in the emulator reaches the goal",
            r.commands.len(),
            r.observed
        );
    } else {
        let _ = writeln!(
            s,
            "# not replaced: {episode} as the schema would do it ({} of its {} commands) does not reach the goal in the emulator: {}",
            r.commands.len(),
            r.observed,
            r.failure.as_deref().unwrap_or("")
        );
    }
    s
}

fn list(xs: &[u32]) -> String {
    robbie::explanation_command_list(xs)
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
