//! The facts language: one textual language for pieces, placements, commands, goals and rules.
//!
//! A file is a sequence of clauses (`p(a, 1).`, `h(?x) :- p(?x).`, `c(?a) := j(?a).`),
//! queries (`?- p(?x).`) and blocks (`episode NAME { ... }`). Variables are written `?x`;
//! every other bare word (`A`, `table`, `snug`) is a constant. Comments run from `#` to the
//! end of the line. [`parse`] and [`print`] are inverse: `parse(print(m)) == m`.

pub mod ast;
mod error;
mod lexer;
mod parser;
mod printer;
pub mod term;

pub use error::{line_col, Expected, LangError, LangErrorKind};
pub use parser::{term_height, MAX_DEPTH};
pub use printer::{fmt_num, write_quoted};

/// Parse `src`, the text of the file `file`; errors name the file, line and column.
pub fn parse(src: &str, file: &str) -> Result<ast::Module, LangError> {
    parser::parse_module(src).map_err(|e| e.in_file(file, src))
}

/// [`parse`], item by item: each top-level item goes to `f` as soon as it is parsed (a caller
/// that keeps few of them never holds the whole tree); the errors are `parse`'s.
pub fn parse_each(src: &str, file: &str, f: impl FnMut(ast::Item)) -> Result<(), LangError> {
    parser::parse_items(src, f).map_err(|e| e.in_file(file, src))
}

/// Parse a single term, such as a goal given on the command line.
pub fn parse_term(src: &str, what: &str) -> Result<ast::Term, LangError> {
    parser::parse_term(src).map_err(|e| e.in_file(what, src))
}

/// The text of a module; `parse(&print(m), f) == Ok(m)`.
pub fn print(m: &ast::Module) -> String {
    printer::print_module(m)
}
