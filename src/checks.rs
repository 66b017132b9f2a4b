//! Builds an episode's solid model at load time and turns a solid error into a located facts error.

use crate::knowledge::{Doc, Episode};
use crate::lang::ast::{Item, Term};
use crate::lang::LangError;
use crate::solid::Model;

/// Build the solids of `ep` (read from `doc`); an error points at the piece's `piece(..)` fact.
pub fn check_solids(ep: &Episode, doc: &Doc) -> Result<(), LangError> {
    let Err(e) = Model::build(&ep.world) else { return Ok(()) };
    let span = doc
        .module
        .items
        .iter()
        .filter_map(|i| match i {
            Item::Block(b) if b.kind == "episode" && b.name == ep.name => Some(b),
            _ => None,
        })
        .flat_map(|b| b.items.iter())
        .filter_map(|i| match i {
            Item::Clause(c) if c.head.pred == "piece" => Some(c),
            _ => None,
        })
        .find(|c| matches!(c.head.args.first(), Some(Term::Sym(n, _)) if *n == e.piece))
        .map(|c| c.span)
        .unwrap_or_default();
    Err(doc.error(span, format!("the solid of piece `{}` is not valid: {}", e.piece, e.kind)))
}
