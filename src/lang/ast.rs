//! The syntax tree of the facts language: clauses, blocks, atoms and terms, each with its span.
//!
//! Every node carries a [`Span`] (byte offsets into its source). Spans never take part in
//! equality: `Span::eq` is always true, so `parse(print(x)) == x` compares structure only.

use std::fmt;

/// A byte range `start..end` in one source text. Equal to every other span (see module doc).
#[derive(Clone, Copy, Debug, Default, Eq, serde::Serialize, serde::Deserialize)]
pub struct Span {
    pub start: usize,
    pub end: usize,
}

impl Span {
    pub fn new(start: usize, end: usize) -> Span {
        Span { start, end }
    }
    /// The smallest span covering both.
    pub fn to(self, other: Span) -> Span {
        Span { start: self.start.min(other.start), end: self.end.max(other.end) }
    }
}

impl PartialEq for Span {
    fn eq(&self, _: &Span) -> bool {
        true
    }
}

impl From<Span> for miette::SourceSpan {
    fn from(s: Span) -> miette::SourceSpan {
        (s.start, s.end.saturating_sub(s.start)).into()
    }
}

/// A whole source file: a sequence of items.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Module {
    pub items: Vec<Item>,
}

/// A top-level item: a clause, a query, or a named block of items (`episode first_try { ... }`).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Item {
    Clause(Clause),
    /// `?- l1, ..., ln.`: a query; its answers are the bindings of its variables.
    Query(Query),
    Block(Block),
}

/// `?- l1, ..., ln.`
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Query {
    pub body: Vec<Literal>,
    pub span: Span,
}

/// `KIND NAME { items }`, for example `episode first_try { ... }`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Block {
    pub kind: String,
    pub name: String,
    pub items: Vec<Item>,
    pub span: Span,
}

/// What separates a clause's head from its body.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum ClauseKind {
    /// `head.`
    Fact,
    /// `head :- body.`: a Datalog rule.
    Rule,
    /// `head := body.`: a concept definition (a goal concept defined by a joint).
    Definition,
}

/// `head.`, `head :- l1, ..., ln.` or `head := l1, ..., ln.`
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Clause {
    pub kind: ClauseKind,
    pub head: Atom,
    pub body: Vec<Literal>,
    pub span: Span,
}

/// `name(t1, ..., tn)`; `name` alone is an atom of arity 0.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Atom {
    pub pred: String,
    pub args: Vec<Term>,
    pub span: Span,
}

/// Comparison operators of body literals.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum CmpOp {
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
}

/// Arithmetic operators inside terms of body literals.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum ArithOp {
    Add,
    Sub,
    Mul,
    Div,
}

/// One conjunct of a rule body.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Literal {
    /// `p(..)`
    Pos(Atom),
    /// `not p(..)` (stratified negation)
    Neg(Atom),
    /// `t1 OP t2`; `?x = t` binds `?x` when it is not yet bound.
    Cmp { op: CmpOp, left: Term, right: Term, span: Span },
}

/// A term. Variables are written `?name`; every other bare word is a symbol
/// (so the pieces `A`, `B`, `C` are symbols, not variables).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Term {
    /// A finite number (the language has no NaN or infinity).
    Num(f64, Span),
    /// A bare word: `A`, `snug`, `top`.
    Sym(String, Span),
    /// `"text"`
    Str(String, Span),
    /// `?x`
    Var(String, Span),
    /// `f(t1, ..., tn)` with n >= 1
    Compound(String, Vec<Term>, Span),
    /// `[t1, ..., tn]`
    List(Vec<Term>, Span),
    /// `t1 + t2` and friends; only meaningful in rule bodies.
    Arith(ArithOp, Box<Term>, Box<Term>, Span),
}

impl Term {
    pub fn span(&self) -> Span {
        match self {
            Term::Num(_, s)
            | Term::Sym(_, s)
            | Term::Str(_, s)
            | Term::Var(_, s)
            | Term::Compound(_, _, s)
            | Term::List(_, s)
            | Term::Arith(_, _, _, s) => *s,
        }
    }

    /// A short name of the term's form, for "expected X, found Y" messages.
    pub fn describe(&self) -> &'static str {
        match self {
            Term::Num(..) => "a number",
            Term::Sym(..) => "a name",
            Term::Str(..) => "a string",
            Term::Var(..) => "a variable",
            Term::Compound(..) => "a compound term",
            Term::List(..) => "a list",
            Term::Arith(..) => "an arithmetic expression",
        }
    }

    /// Symbol constructor with an empty span, for terms built by the program.
    pub fn sym(s: impl Into<String>) -> Term {
        Term::Sym(s.into(), Span::default())
    }
    /// Number constructor with an empty span.
    pub fn num(x: f64) -> Term {
        Term::Num(x, Span::default())
    }
    /// Compound (or symbol, when `args` is empty) constructor with an empty span.
    pub fn app(f: impl Into<String>, args: Vec<Term>) -> Term {
        if args.is_empty() {
            Term::Sym(f.into(), Span::default())
        } else {
            Term::Compound(f.into(), args, Span::default())
        }
    }
    /// List constructor with an empty span.
    pub fn list(items: Vec<Term>) -> Term {
        Term::List(items, Span::default())
    }
}

impl Atom {
    /// An atom built by the program (empty span).
    pub fn new(pred: impl Into<String>, args: Vec<Term>) -> Atom {
        Atom { pred: pred.into(), args, span: Span::default() }
    }
}

impl Clause {
    /// A fact clause built by the program (empty span).
    pub fn fact(head: Atom) -> Clause {
        Clause { kind: ClauseKind::Fact, head, body: Vec::new(), span: Span::default() }
    }
}

impl fmt::Display for CmpOp {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            CmpOp::Lt => "<",
            CmpOp::Le => "<=",
            CmpOp::Gt => ">",
            CmpOp::Ge => ">=",
            CmpOp::Eq => "=",
            CmpOp::Ne => "!=",
        })
    }
}

impl fmt::Display for ArithOp {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ArithOp::Add => "+",
            ArithOp::Sub => "-",
            ArithOp::Mul => "*",
            ArithOp::Div => "/",
        })
    }
}
