//! Builds an episode's solid model at load time and checks its start state, turning a solid
//! or start error into a located facts error.

use crate::knowledge::{Doc, Episode};
use crate::lang::ast::{Atom, Clause, Item, Literal, Span, Term};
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

/// The goal of `ep` (read from `doc`) must name something the knowledge as it will be stored
/// (`knowledge`) defines: a definition or rule, a schema (a joint), an object concept, or a
/// relation of the vocabulary. A goal naming nothing can never be reached, explained or
/// planned, so a misspelt concept is refused at its `goal(..)` fact, with the closest name.
pub fn check_goal(ep: &Episode, doc: &Doc, knowledge: &Doc) -> Result<(), LangError> {
    let Some(goal) = &ep.goal else { return Ok(()) };
    if crate::vocab::relations::relation(&goal.pred).is_some() {
        return Ok(());
    }
    let mut known: Vec<&str> = clauses_in(&knowledge.module.items).into_iter().map(|c| c.head.pred.as_str()).collect();
    known.extend(knowledge.schema_blocks().map(|b| b.name.as_str()));
    if known.contains(&goal.pred.as_str()) {
        return Ok(());
    }
    let span = doc
        .episodes()
        .filter(|b| b.name == ep.name)
        .flat_map(|b| clauses_in(&b.items))
        .find(|c| c.head.pred == "goal")
        .and_then(|c| c.head.args.first().map(|t| t.span()))
        .unwrap_or_default();
    let hint = crate::suggest::did_you_mean(&goal.pred, known.iter().copied());
    Err(doc.error(span, format!("the goal names `{}`, which nothing defines{hint}: define it (`{}(..) := ..`, over joints such as RevoluteJoint) in this file or one loaded before", goal.pred, goal.pred)))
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
    // any other error (an unsafe variable, an arity clash, ...) at the incoming clause its
    // labels point into, where in that clause they point
    if let crate::explain::ExplainError::Rules(r) = &e {
        if let Some((d, span)) = locate(r, &program, incoming) {
            return Err(d.error(span, format!("refused: {text}")));
        }
    }
    let at = incoming.first();
    Err(match at {
        Some(d) => d.error(Default::default(), format!("refused: the rules as they would be stored are not a valid program: {text}")),
        None => LangError::meaning(Default::default(), text),
    })
}

/// The incoming file and the span in it that a rules error's labels (spans in the text of
/// `program`, the knowledge as it would be stored) point at: the label's node in the stored
/// clause, found by its place in the clause, in the incoming clause equal to it.
fn locate<'a>(e: &crate::rules::RulesError, program: &Doc, incoming: &[&'a Doc]) -> Option<(&'a Doc, Span)> {
    use miette::Diagnostic;
    for label in e.labels().into_iter().flatten() {
        let (o, len) = (label.offset(), label.len());
        for kc in clauses_in(&program.module.items) {
            if !(kc.span.start <= o && o < kc.span.end.max(kc.span.start + 1)) {
                continue;
            }
            let ks = clause_spans(kc);
            let Some(i) = ks.iter().position(|s| s.start == o && s.end - s.start == len).or_else(|| ks.iter().rposition(|s| s.start <= o && o < s.end)) else { continue };
            for d in incoming {
                if let Some(ic) = clauses_in(&d.module.items).into_iter().find(|ic| *ic == kc) {
                    return Some((d, clause_spans(ic)[i]));
                }
            }
        }
    }
    None
}

/// Every clause of `items`, those in blocks too.
fn clauses_in(items: &[Item]) -> Vec<&Clause> {
    items
        .iter()
        .flat_map(|i| match i {
            Item::Clause(c) => vec![c],
            Item::Block(b) => clauses_in(&b.items),
            Item::Query(_) => Vec::new(),
        })
        .collect()
}

/// The spans of a clause's nodes in pre-order (the clause, its head and its terms, then each
/// body literal and its terms): equal clauses list their nodes in the same order.
fn clause_spans(c: &Clause) -> Vec<Span> {
    fn atom(a: &Atom, out: &mut Vec<Span>) {
        out.push(a.span);
        a.args.iter().for_each(|t| term(t, out));
    }
    fn term(t: &Term, out: &mut Vec<Span>) {
        out.push(t.span());
        match t {
            Term::Compound(_, args, _) | Term::List(args, _) => args.iter().for_each(|t| term(t, out)),
            Term::Arith(_, l, r, _) => {
                term(l, out);
                term(r, out);
            }
            Term::Num(..) | Term::Sym(..) | Term::Str(..) | Term::Var(..) => {}
        }
    }
    let mut out = vec![c.span];
    atom(&c.head, &mut out);
    for l in &c.body {
        match l {
            Literal::Pos(a) | Literal::Neg(a) => atom(a, &mut out),
            Literal::Cmp { left, right, span, .. } => {
                out.push(*span);
                term(left, &mut out);
                term(right, &mut out);
            }
        }
    }
    out
}
