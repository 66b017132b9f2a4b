//! `robbie query FILE`: runs a file's rules and queries against the store's knowledge and one stored episode's facts.

use super::input::{open_reader, read_doc};
use super::CliError;
use robbie::lang::ast::{Clause, Item, Term};
use robbie::{Doc, LangError};
use std::path::Path;

/// A rules error in FILE, located by its span.
fn located(doc: &Doc, e: robbie::RulesError) -> CliError {
    use miette::Diagnostic;
    let span = e.labels().and_then(|mut l| l.next()).map(|l| robbie::lang::ast::Span::new(l.offset(), l.offset() + l.len())).unwrap_or_default();
    CliError::Facts(LangError::meaning(span, e.to_string()).in_file(&doc.file, &doc.text))
}

/// `budget`: derived facts and milliseconds the rules may take.
pub fn run(store: &Path, file: &Path, episode: Option<&str>, why: bool, json: bool, dot: bool, budget: (usize, u64)) -> Result<(), CliError> {
    let robbie = open_reader(store)?;
    let kb = robbie.kb();
    let doc = read_doc(file)?;
    // the episode: --episode, else an `episode(NAME)` fact of the file
    let named = doc.clauses().find(|c| c.head.pred == "episode" && c.body.is_empty()).and_then(|c| match c.head.args.as_slice() {
        [Term::Sym(n, _)] => Some(n.clone()),
        _ => None,
    });
    let name = episode.map(str::to_string).or(named);
    let ep = match &name {
        Some(n) => Some(kb.episode(n)?.ok_or_else(|| anyhow::anyhow!("no episode `{n}` in the store (stored: {})", kb.episode_names().unwrap_or_default().join(", ")))?),
        None => None,
    };
    kb.flush()?;
    let lib = robbie.library(None)?;
    let mut engine = robbie::episode_engine(ep.as_ref(), &lib).map_err(|e| anyhow::anyhow!("{e}"))?;
    engine.set_budget(budget.0, budget.1);
    let own: Vec<&Clause> = doc.clauses().filter(|c| c.head.pred != "episode").collect();
    engine.add_clauses(&own).map_err(|e| located(&doc, e))?;
    let queries: Vec<&robbie::lang::ast::Query> = doc.module.items.iter().filter_map(|i| if let Item::Query(q) = i { Some(q) } else { None }).collect();
    if queries.is_empty() {
        return Err(CliError::Facts(LangError::meaning(Default::default(), "expected at least one query `?- ...` in the file").in_file(&doc.file, &doc.text)));
    }
    let mut out = Vec::new();
    for q in queries {
        let answers = engine.query(q).map_err(|e| located(&doc, e))?;
        if dot {
            for a in &answers {
                for p in engine.answer_proofs(a) {
                    print!("{}", p.to_dot());
                }
            }
        } else if json {
            let rows: Vec<serde_json::Value> = answers
                .iter()
                .map(|a| {
                    let b: serde_json::Map<String, serde_json::Value> = a.bindings.iter().map(|(k, v)| (k.clone(), serde_json::Value::String(v.clone()))).collect();
                    let mut row = serde_json::json!({ "bindings": b });
                    if why {
                        row["proofs"] = serde_json::Value::Array(engine.answer_proofs(a).iter().map(|p| serde_json::to_value(p).unwrap_or_default()).collect());
                    }
                    row
                })
                .collect();
            out.push(serde_json::json!({ "query": q.to_string(), "answers": rows }));
        } else {
            println!("{q}  # {} answer(s){}", answers.len(), name.as_ref().map(|n| format!(" on episode {n}")).unwrap_or_default());
            for a in &answers {
                println!("  {}", a.to_text());
                if why {
                    for p in engine.answer_proofs(a) {
                        for line in p.to_text().lines() {
                            println!("      {line}");
                        }
                    }
                }
            }
        }
    }
    if json {
        println!("{}", serde_json::to_string_pretty(&serde_json::Value::Array(out)).unwrap_or_default());
    }
    Ok(())
}
