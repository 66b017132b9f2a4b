//! `robbie query FILE`: runs a file's rules and queries against the store's knowledge and one stored episode's facts.

use super::input::{library, open_reader, read_doc};
use super::{CliError, Missing};
use robbie::lang::ast::{Clause, ClauseKind, Item, Literal, Term};
use std::collections::HashMap;
use robbie::{Doc, LangError};
use std::path::Path;

/// A rules error in FILE, located by its span.
fn located(doc: &Doc, e: robbie::RulesError) -> CliError {
    use miette::Diagnostic;
    let span = e.labels().and_then(|mut l| l.next()).map(|l| robbie::lang::ast::Span::new(l.offset(), l.offset() + l.len())).unwrap_or_default();
    CliError::Facts(LangError::meaning(span, e.to_string()).in_file(&doc.file, &doc.text))
}

/// `(why, why_not)`: print the answers' proofs; explain a query without answers.
pub fn run(store: &Path, file: &Path, episode: Option<&str>, (why, why_not): (bool, bool), json: bool, dot: bool) -> Result<(), CliError> {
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
        Some(n) => Some(kb.episode(n)?.ok_or_else(|| {
            let names = kb.episode_names().unwrap_or_default();
            CliError::not_found(Missing::Episode, n, format!("no episode `{n}` in the store{} (stored: {})", super::input::did_you_mean(n, names.iter().map(String::as_str)), names.join(", ")))
        })?),
        None => None,
    };
    kb.flush()?;
    let lib = library(&robbie, None)?;
    let own: Vec<&Clause> = doc.clauses().filter(|c| c.head.pred != "episode").collect();
    // the library's rules that the file's queries and rules call (a learned concept nobody
    // asks for is not enumerated)
    let mut roots: Vec<String> = Vec::new();
    let atoms = |body: &[robbie::lang::ast::Literal]| -> Vec<String> {
        body.iter()
            .filter_map(|l| match l {
                robbie::lang::ast::Literal::Pos(a) | robbie::lang::ast::Literal::Neg(a) => Some(a.pred.clone()),
                _ => None,
            })
            .collect()
    };
    for c in &own {
        roots.push(c.head.pred.clone());
        roots.extend(atoms(&c.body));
    }
    for i in &doc.module.items {
        if let Item::Query(q) = i {
            roots.extend(atoms(&q.body));
        }
    }
    let mut engine = robbie::episode_engine_for(ep.as_ref(), &lib, Some(&roots)).map_err(|e| anyhow::anyhow!("{e}"))?;
    // the rules a why-not may descend into: the file's, the library's, the schemata's
    let mut all_rules: Vec<Clause> = own.iter().map(|c| (*c).clone()).collect();
    all_rules.extend(lib.rules().iter().cloned());
    for sc in lib.schemata() {
        all_rules.extend(sc.recognition_rules());
    }
    engine.add_clauses(&own).map_err(|e| located(&doc, e))?;
    let queries: Vec<&robbie::lang::ast::Query> = doc.module.items.iter().filter_map(|i| if let Item::Query(q) = i { Some(q) } else { None }).collect();
    if queries.is_empty() {
        return Err(CliError::Facts(LangError::meaning(Default::default(), "expected at least one query `?- ...` in the file").in_file(&doc.file, &doc.text)));
    }
    // a predicate nothing defines answers nothing: say so, with the closest that exists
    let mut warnings: Vec<String> = Vec::new();
    for q in &queries {
        for l in &q.body {
            let (robbie::lang::ast::Literal::Pos(a) | robbie::lang::ast::Literal::Neg(a)) = l else { continue };
            if !engine.defines(&a.pred) {
                // what the library defines, loaded into the engine or not
                let mut names = engine.relation_names();
                names.extend(lib.rules().iter().map(|c| c.head.pred.clone()));
                names.extend(lib.schemata().iter().map(|s| s.id.0.clone()));
                // a relation of an episode's pieces or states, with no episode named
                let hint = if ep.is_none() && robbie::relation(&a.pred).is_some() {
                    format!(": `{}` is a fact of an episode, and none is named (--episode NAME, or an `episode(NAME).` fact in the file)", a.pred)
                } else {
                    super::input::did_you_mean(&a.pred, names.iter().map(String::as_str))
                };
                let w = format!("nothing defines `{}/{}` (in `?- {}`){hint}", a.pred, a.args.len(), q.body.iter().map(|l| l.to_string()).collect::<Vec<_>>().join(", "));
                if !warnings.contains(&w) {
                    eprintln!("warning: {w}");
                    warnings.push(w);
                }
            }
        }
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
                    let proofs = why.then(|| engine.answer_proofs(a).iter().map(|p| serde_json::to_value(p).unwrap_or_default()).collect::<Vec<_>>());
                    serde_json::json!({ "bindings": super::json::bindings(a.bindings.iter().map(|(k, v)| (k, v))), "proofs": proofs })
                })
                .collect();
            let wn = (why_not && answers.is_empty()).then(|| explain_why_not(&mut engine, &all_rules, q)).flatten();
            out.push(serde_json::json!({ "query": q.to_string(), "answers": rows, "why_not": wn }));
        } else {
            println!("{q}  # {} answer(s){}", answers.len(), name.as_ref().map(|n| format!(" on episode {n}")).unwrap_or_default());
            if why_not && answers.is_empty() {
                if let Some(w) = explain_why_not(&mut engine, &all_rules, q) {
                    for line in why_not_lines(&w, q) {
                        println!("  {line}");
                    }
                }
            }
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
        super::json::print(serde_json::json!({ "episode": name, "queries": out, "warnings": warnings }));
    }
    Ok(())
}

/// Why a query has no answers: the first literal, in the written order, after which no
/// binding is left (`index` counts from 1); for a positive atom there, each rule that could
/// derive it with its closest failing condition (`fails_at`, null when the rule's body holds).
#[derive(serde::Serialize)]
struct WhyNot {
    index: usize,
    literal: String,
    /// Whether literals came before it (they had bindings; none survives this one).
    after_earlier: bool,
    /// `None` for a negated literal or a comparison (no rule is asked); otherwise every rule
    /// that could derive it.
    rules: Option<Vec<WhyNotRule>>,
}

#[derive(serde::Serialize)]
struct WhyNotRule {
    rule: String,
    fails_at: Option<String>,
}

fn explain_why_not(engine: &mut robbie::Engine, rules: &[Clause], q: &robbie::lang::ast::Query) -> Option<WhyNot> {
    for k in 1..=q.body.len() {
        let prefix = robbie::lang::ast::Query { body: q.body[..k].to_vec(), span: q.span };
        if engine.query(&prefix).map(|a| !a.is_empty()).unwrap_or(false) {
            continue;
        }
        let lit = &q.body[k - 1];
        let rules = match lit {
            // a ground fact: the engine's own why-not, rule by rule
            robbie::lang::ast::Literal::Pos(a) if robbie::lang::term::literal_vars(lit).is_empty() => engine
                .why_not(a)
                .ok()
                .map(|w| w.candidates.iter().map(|c| WhyNotRule { rule: c.rule_text.clone(), fails_at: c.literal_text.clone() }).collect()),
            robbie::lang::ast::Literal::Pos(a) => Some(why_not_open(engine, rules, &q.body[..k - 1], a, q.span)),
            _ => None,
        };
        return Some(WhyNot { index: k, literal: lit.to_string(), after_earlier: k > 1, rules });
    }
    None
}

/// Why a literal with variables has no binding: for each rule whose head unifies with it, the
/// first literal of its body, in the written order, after which no binding is left, asked as
/// queries (the query's literals before it, then the rule's body up to that literal). The
/// failing literal is shown with the values every binding before it agrees on.
fn why_not_open(engine: &mut robbie::Engine, rules: &[Clause], earlier: &[Literal], a: &robbie::lang::ast::Atom, span: robbie::lang::ast::Span) -> Vec<WhyNotRule> {
    use robbie::lang::term::{rename_apart, rename_literal, substitute_literal, var, Unifier};
    let mut out = Vec::new();
    let candidates = rules.iter().filter(|c| c.kind != ClauseKind::Fact && c.head.pred == a.pred && c.head.args.len() == a.args.len());
    for (k, c) in candidates.enumerate() {
        let suffix = format!("w{k}");
        let r = rename_apart(c, &suffix);
        let mut u = Unifier::default();
        if !r.head.args.iter().zip(&a.args).all(|(x, y)| u.unify(x, y)) {
            continue;
        }
        let body: Vec<Literal> = r.body.iter().map(|l| rename_literal(l, &mut |v| u.resolve(&var(v)))).collect();
        // the rule's own variable names, for the reader
        let plain = |l: &Literal| rename_literal(l, &mut |v| var(v.strip_suffix(&format!("__{suffix}")).unwrap_or(v)));
        let mut agreed: HashMap<String, Term> = HashMap::new();
        let mut fails_at = None;
        for j in 0..body.len() {
            let mut lits = earlier.to_vec();
            lits.extend(body[..=j].iter().cloned());
            let answers = engine.query(&robbie::lang::ast::Query { body: lits, span }).unwrap_or_default();
            if answers.is_empty() {
                fails_at = Some(plain(&substitute_literal(&body[j], &agreed)).to_string());
                break;
            }
            agreed = answers[0].values.iter().filter(|(v, t)| answers.iter().all(|b| b.values.get(*v) == Some(t))).map(|(v, t)| (v.clone(), t.clone())).collect();
        }
        out.push(WhyNotRule { rule: c.to_string(), fails_at });
    }
    out
}

/// The text form of [`WhyNot`].
fn why_not_lines(w: &WhyNot, q: &robbie::lang::ast::Query) -> Vec<String> {
    let mut out = vec![format!("why not: no binding satisfies `{}`{}", w.literal, if w.after_earlier { " after the literals before it" } else { "" })];
    if let Some(rules) = &w.rules {
        for r in rules {
            match &r.fails_at {
                Some(l) => out.push(format!("  by `{}`: fails at `{l}`", r.rule)),
                None => out.push(format!("  by `{}`: holds", r.rule)),
            }
        }
        if rules.is_empty() {
            if let Some(robbie::lang::ast::Literal::Pos(a)) = q.body.get(w.index - 1) {
                out.push(format!("  no rule derives `{}`, and no `{}` fact matches it", a.pred, a.pred));
            }
        }
    }
    out
}
