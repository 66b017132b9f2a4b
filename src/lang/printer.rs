//! Prints syntax trees back as facts-language text that parses to the same tree.

use super::ast::*;
use std::fmt::{self, Display, Write};

/// The text of a whole module, one item per line, blocks indented.
pub fn print_module(m: &Module) -> String {
    let mut out = String::new();
    for item in &m.items {
        print_item(&mut out, item, 0);
    }
    out
}

fn print_item(out: &mut String, item: &Item, depth: usize) {
    let pad = "    ".repeat(depth);
    match item {
        Item::Clause(c) => {
            let _ = writeln!(out, "{pad}{c}");
        }
        Item::Query(q) => {
            let _ = writeln!(out, "{pad}{q}");
        }
        Item::Block(b) => {
            let _ = writeln!(out, "{pad}{} {} {{", b.kind, b.name);
            for it in &b.items {
                print_item(out, it, depth + 1);
            }
            let _ = writeln!(out, "{pad}}}");
        }
    }
}

impl Display for Clause {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.head)?;
        let sep = match self.kind {
            ClauseKind::Fact => return f.write_str("."),
            ClauseKind::Rule => ":-",
            ClauseKind::Definition => ":=",
        };
        write!(f, " {sep} ")?;
        write_body(f, &self.body)?;
        f.write_str(".")
    }
}

impl Display for Query {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("?- ")?;
        write_body(f, &self.body)?;
        f.write_str(".")
    }
}

fn write_body(f: &mut fmt::Formatter<'_>, body: &[Literal]) -> fmt::Result {
    for (i, l) in body.iter().enumerate() {
        if i > 0 {
            f.write_str(", ")?;
        }
        write!(f, "{l}")?;
    }
    Ok(())
}

impl Display for Literal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Literal::Pos(a) => write!(f, "{a}"),
            Literal::Neg(a) => write!(f, "not {a}"),
            Literal::Cmp { op, left, right, .. } => write!(f, "{left} {op} {right}"),
        }
    }
}

impl Display for Atom {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.pred)?;
        if !self.args.is_empty() {
            f.write_str("(")?;
            write_list(f, &self.args)?;
            f.write_str(")")?;
        }
        Ok(())
    }
}

fn write_list(f: &mut fmt::Formatter<'_>, ts: &[Term]) -> fmt::Result {
    for (i, t) in ts.iter().enumerate() {
        if i > 0 {
            f.write_str(", ")?;
        }
        write!(f, "{t}")?;
    }
    Ok(())
}

/// A string as the language writes it: in double quotes, with `\"`, `\\` and `\n` escaped.
pub fn write_quoted(f: &mut impl Write, s: &str) -> fmt::Result {
    f.write_char('"')?;
    for c in s.chars() {
        match c {
            '"' => f.write_str("\\\"")?,
            '\\' => f.write_str("\\\\")?,
            '\n' => f.write_str("\\n")?,
            c => f.write_char(c)?,
        }
    }
    f.write_char('"')
}

/// A number as the language writes it: Rust's shortest round-trip form, `-0` as `0`.
pub fn fmt_num(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else {
        format!("{x}")
    }
}

impl Display for Term {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Term::Num(x, _) => f.write_str(&fmt_num(*x)),
            Term::Sym(s, _) => f.write_str(s),
            Term::Str(s, _) => write_quoted(f, s),
            Term::Var(v, _) => write!(f, "?{v}"),
            Term::Compound(name, args, _) => {
                write!(f, "{name}(")?;
                write_list(f, args)?;
                f.write_str(")")
            }
            Term::List(items, _) => {
                f.write_str("[")?;
                write_list(f, items)?;
                f.write_str("]")
            }
            Term::Arith(op, l, r, _) => {
                write_operand(f, l)?;
                write!(f, " {op} ")?;
                write_operand(f, r)
            }
        }
    }
}

fn write_operand(f: &mut fmt::Formatter<'_>, t: &Term) -> fmt::Result {
    match t {
        Term::Arith(..) => write!(f, "({t})"),
        _ => write!(f, "{t}"),
    }
}
