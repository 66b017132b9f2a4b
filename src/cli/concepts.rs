//! `robbie concepts` and `robbie classify`: the object concepts learned with the schemata, and a world's pieces sorted by them.

use super::input::{did_you_mean, open_reader, resolve_episode};
use super::CliError;
use robbie::{Classification, Concept};
use serde_json::json;
use std::path::Path;

pub fn run_concepts(store: &Path, show: Option<&str>, json: bool) -> Result<(), CliError> {
    let robbie = open_reader(store)?;
    let lib = robbie.library(None)?;
    let all = robbie::concepts(&lib);
    if let Some(name) = show {
        let c = all.iter().find(|c| c.name == name).ok_or_else(|| {
            let names: Vec<&str> = all.iter().map(|c| c.name.as_str()).collect();
            let stored = if names.is_empty() { "none (learn a schema first)".to_string() } else { names.join(", ") };
            CliError::Usage(format!("no concept `{name}` in the store{}; stored: {stored}", did_you_mean(name, names.iter().copied())))
        })?;
        if json {
            super::json::print(concept_json(c));
        } else {
            print!("{}", show_text(c));
        }
        return Ok(());
    }
    if json {
        super::json::print(json!({ "concepts": all.iter().map(concept_json).collect::<Vec<_>>() }));
        return Ok(());
    }
    if all.is_empty() {
        println!("no object concepts stored (`robbie learn EPISODE` learns a schema and its roles' concepts)");
    }
    let mut last: Option<(&str, &str)> = None;
    for c in &all {
        if last != Some((c.schema.as_str(), c.role.as_str())) {
            println!("# role ?{} of {}", c.role, c.schema);
            last = Some((c.schema.as_str(), c.role.as_str()));
        }
        println!("{}", c.definition);
    }
    Ok(())
}

/// A concept as `concepts show` prints it: a comment saying whose it is, then the definition
/// one condition per line, each with its relation's meaning (still a loadable definition).
fn show_text(c: &Concept) -> String {
    let what = match &c.of {
        None => "what the piece must be alone".to_string(),
        Some(abs) => format!("what the piece must be with the other roles' pieces ({abs}, then the conditions that tie it to them)"),
    };
    let mut s = format!("# {}: role ?{} of {}, {what}\n", c.name, c.role, c.schema);
    let head = robbie::lang::ast::Atom::new(c.definition.head.pred.clone(), c.definition.head.args.clone());
    s.push_str(&format!("{head} :=\n"));
    let conds = c.conditions();
    for (i, l) in conds.iter().enumerate() {
        let (cond, note) = match l.split_once("   # ") {
            Some((a, b)) => (a.to_string(), format!("   # {b}")),
            None => (l.clone(), String::new()),
        };
        let end = if i + 1 == conds.len() { "." } else { "," };
        s.push_str(&format!("    {cond}{end}{note}\n"));
    }
    s
}

pub fn concept_json(c: &Concept) -> serde_json::Value {
    json!({
        "name": c.name,
        "schema": c.schema,
        "role": c.role,
        "kind": if c.of.is_some() { "relational" } else { "absolute" },
        "of": c.of,
        "args": c.args,
        "definition": c.definition.to_string(),
        "conditions": c.definition.body.iter().map(|l| l.to_string()).collect::<Vec<_>>(),
    })
}

pub fn run_classify(store: &Path, target: &str, which: Option<&str>, schema: Option<&str>, json: bool) -> Result<(), CliError> {
    let robbie = open_reader(store)?;
    let (ep, file) = resolve_episode(&robbie, target, which)?;
    let lib = robbie.library(file.as_ref())?;
    let with_concepts: Vec<&robbie::Schema> = lib.schemata().iter().filter(|s| !s.concept_roles.is_empty()).collect();
    let names = || with_concepts.iter().map(|s| s.id.0.clone()).collect::<Vec<_>>().join(", ");
    let chosen = match schema {
        Some(n) => lib.schema(n).ok_or_else(|| {
            let all: Vec<&str> = lib.schemata().iter().map(|s| s.id.0.as_str()).collect();
            CliError::Usage(format!("no schema `{n}` in the store{}; schemata with concepts: {}", did_you_mean(n, all.iter().copied()), names()))
        })?,
        None => {
            let by_goal = ep.goal.as_ref().and_then(|g| with_concepts.iter().find(|s| robbie::schema_goal(s, g, &lib).is_some()));
            match (by_goal, with_concepts.as_slice()) {
                (Some(s), _) => s,
                (None, [one]) => one,
                (None, []) => return Err(anyhow::anyhow!("no schema in the store has object concepts: `robbie learn EPISODE` learns one").into()),
                (None, _) => return Err(CliError::Usage(format!("several schemata have concepts ({}); choose one with --schema", names()))),
            }
        }
    };
    let model = robbie::Model::build(&ep.world).map_err(|e| anyhow::anyhow!("{e}"))?;
    let c = robbie::classify(chosen, &lib, &ep.world, &model, ep.goal.as_ref()).map_err(|e| anyhow::anyhow!("{e}"))?;
    if json {
        super::json::print(classify_json(&ep.name, &c));
    } else {
        print!("{}", classify_text(&ep.name, &c));
    }
    Ok(())
}

/// The classification as `robbie classify` prints it.
pub fn classify_text(world: &str, c: &Classification) -> String {
    let mut s = format!("pieces of {world} by the roles of {}", c.schema);
    if !c.fixed.is_empty() {
        s.push_str(&format!(" (the goal fixes {})", c.fixed.iter().map(|(r, v)| format!("?{r} = {v}")).collect::<Vec<_>>().join(", ")));
    }
    s.push('\n');
    for r in &c.roles {
        let fits: Vec<&str> = r.pieces.iter().filter(|v| v.fails.is_none()).map(|v| v.piece.as_str()).collect();
        s.push_str(&format!("?{} {}: {}\n", r.role, r.concept, if fits.is_empty() { "no piece".to_string() } else { fits.join(", ") }));
        for v in &r.pieces {
            match &v.fails {
                None => s.push_str(&format!("  {:<12} yes, with {}\n", v.piece, v.with.iter().map(|(r, p)| format!("?{r} = {p}")).collect::<Vec<_>>().join(", "))),
                Some(f) => s.push_str(&format!("  {:<12} no: {}   # fails {}\n", v.piece, f.words, f.condition)),
            }
        }
    }
    s
}

fn classify_json(world: &str, c: &Classification) -> serde_json::Value {
    json!({
        "world": world,
        "schema": c.schema,
        "fixed": super::json::bindings(c.fixed.iter().map(|(r, v)| (r, v))),
        "roles": c.roles.iter().map(|r| json!({
            "role": r.role,
            "concept": r.concept,
            "pieces": r.pieces.iter().map(|v| json!({
                "piece": v.piece,
                "fits": v.fails.is_none(),
                "bindings": super::json::bindings(v.with.iter().map(|(r, p)| (r, p))),
                "fails": v.fails.as_ref().map(|f| json!({ "condition": f.condition, "words": f.words })),
            })).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
    })
}
