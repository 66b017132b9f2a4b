//! Builds an episode's solid model at load time and checks its start state, turning a solid
//! or start error into a located facts error.

use crate::knowledge::{Doc, Episode};
use crate::lang::ast::{Item, Term};
use crate::lang::LangError;
use crate::solid::Model;

/// Build the solids of `ep` (read from `doc`) and check its start state
/// ([`crate::check_start`]); an error points at the first named piece's `piece(..)` or
/// `place(..)` fact.
pub fn check_solids(ep: &Episode, doc: &Doc) -> Result<(), LangError> {
    let e = match Model::build(&ep.world) {
        Ok(_) => match crate::emulator::check_start(&ep.world) {
            Ok(()) => return Ok(()),
            Err(e) => {
                let first = e.pieces().first().map(|s| s.to_string()).unwrap_or_default();
                let span = fact_span(ep, doc, "place", &first);
                return Err(doc.error(span, format!("the start state is not physical: {e}")));
            }
        },
        Err(e) => e,
    };
    let span = fact_span(ep, doc, "piece", &e.piece);
    Err(doc.error(span, format!("the solid of piece `{}` is not valid: {}", e.piece, e.kind)))
}

/// The span of the episode's `pred(piece, ..)` fact, or the default span.
fn fact_span(ep: &Episode, doc: &Doc, pred: &str, piece: &str) -> crate::lang::ast::Span {
    doc
        .module
        .items
        .iter()
        .filter_map(|i| match i {
            Item::Block(b) if b.kind == "episode" && b.name == ep.name => Some(b),
            _ => None,
        })
        .flat_map(|b| b.items.iter())
        .filter_map(|i| match i {
            Item::Clause(c) if c.head.pred == pred => Some(c),
            _ => None,
        })
        .find(|c| matches!(c.head.args.first(), Some(Term::Sym(n, _)) if *n == piece))
        .map(|c| c.span)
        .unwrap_or_default()
}

/// The rules of the knowledge as it will be stored must make one valid program (safe,
/// stratifiable), as `query` and `explain` will build it; an error points at the incoming
/// clause it concerns (a negation on the cycle, when the program cannot be stratified).
pub fn check_rules(knowledge: &Doc, incoming: &[&Doc]) -> Result<(), LangError> {
    // Facts cannot make a program unsafe or unstratifiable; one fact of each predicate and
    // arity still shows an arity clash. So the engine is built from the rules and those.
    let mut seen = std::collections::HashSet::new();
    let items = knowledge
        .module
        .items
        .iter()
        .filter(|i| match i {
            Item::Clause(c) if c.body.is_empty() => seen.insert((c.head.pred.as_str(), c.head.args.len())),
            _ => true,
        })
        .cloned()
        .collect();
    let program = Doc { file: knowledge.file.clone(), text: knowledge.text.clone(), module: crate::lang::ast::Module { items } };
    let lib = crate::vocab::Library::from_docs(&[&program])?;
    let Err(e) = crate::explain::episode_engine(None, &lib) else { return Ok(()) };
    let full = e.to_string();
    let text = full.strip_prefix("the schema library's rules are not valid: ").unwrap_or(&full).to_string();
    // the incoming clause to blame: a negation whose predicate and head both name the cycle
    let cycle: Vec<&str> = text
        .split(['(', ')', ' ', '>', '-'])
        .filter(|w| !w.is_empty() && *w != "not")
        .collect();
    for d in incoming {
        for c in d.clauses() {
            for l in &c.body {
                if let crate::lang::ast::Literal::Neg(a) = l {
                    if text.contains("stratified") && cycle.contains(&a.pred.as_str()) && cycle.contains(&c.head.pred.as_str()) {
                        return Err(d.error(a.span, format!("refused: {text}")));
                    }
                }
            }
        }
    }
    let at = incoming.first();
    Err(match at {
        Some(d) => d.error(Default::default(), format!("refused: the rules as they would be stored are not a valid program: {text}")),
        None => LangError::meaning(Default::default(), text),
    })
}
