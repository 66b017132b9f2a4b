//! Recursive-descent parser from tokens to the syntax tree (`ast::Module`).
//!
//! ```text
//! module  := item* EOF
//! item    := NAME NAME '{' item* '}'          (a block, e.g. `episode first_try { ... }`)
//!          | '?-' body '.'                     (a query)
//!          | atom ( '.' | ':-' body '.' | ':=' body '.' )
//! body    := literal (',' literal)*
//! literal := 'not' atom | expr CMP expr | atom
//! atom    := NAME | NAME '(' expr (',' expr)* ')'
//! expr    := mul (('+' | '-') mul)*
//! mul     := unary (('*' | '/') unary)*
//! unary   := '-' NUMBER | primary
//! primary := NUMBER | STRING | VAR | NAME | NAME '(' args ')' | '[' args? ']' | '(' expr ')'
//! ```

use super::ast::*;
use super::error::{Expected, LangError};
use super::lexer::{Lexer, Tok};
use std::collections::VecDeque;

/// Parse a whole source text. Errors are not yet located in a file (see `lang::parse`).
pub fn parse_module(src: &str) -> Result<Module, LangError> {
    let mut items = Vec::new();
    parse_items(src, |i| items.push(i))?;
    Ok(Module { items })
}

/// Parse a whole source text, handing each top-level item to `f` as soon as it is parsed, so
/// a caller that keeps few of them never holds the whole tree. The errors are
/// [`parse_module`]'s.
pub fn parse_items(src: &str, mut f: impl FnMut(Item)) -> Result<(), LangError> {
    let mut p = Parser::new(src)?;
    while !p.at(&Tok::Eof) {
        f(p.item()?);
    }
    Ok(())
}

/// Parse a single term (used for command-line arguments such as `--goal`).
pub fn parse_term(src: &str) -> Result<Term, LangError> {
    let mut p = Parser::new(src)?;
    let t = p.expr()?;
    p.expect(&Tok::Eof, "the end of the term")?;
    Ok(t)
}

/// Tokens come from the lexer as the parser moves on; it keeps a window of a few (back to
/// three before `pos`, up to one after), so parsing a large file never holds all its tokens.
struct Parser<'a> {
    lexer: Lexer<'a>,
    /// Tokens `base..base + toks.len()`; the last is `Eof` once the lexer reached the end.
    toks: VecDeque<(Tok, Span)>,
    base: usize,
    pos: usize,
    /// Nesting of terms being parsed; bounded so that no input can overflow the stack.
    depth: usize,
}

/// The deepest nesting a file may have: of terms (as trees, so a chain `1 - 1 - ... - 1` of
/// n operators is n deep however it is parenthesized), and of blocks. Everything that walks a
/// syntax tree (the printer, the rule engine, the store's re-read) may rely on it.
pub const MAX_DEPTH: usize = 200;

/// The height of a term's tree (a leaf is 1). Callers only ask of terms the parser built,
/// whose height is at most [`MAX_DEPTH`], so the recursion is bounded.
pub fn term_height(t: &Term) -> usize {
    match t {
        Term::Compound(_, args, _) | Term::List(args, _) => 1 + args.iter().map(term_height).max().unwrap_or(0),
        Term::Arith(_, l, r, _) => 1 + term_height(l).max(term_height(r)),
        _ => 1,
    }
}

impl<'a> Parser<'a> {
    /// A parser of `src`; a lexical error anywhere in it is reported first, as before any parse.
    fn new(src: &'a str) -> Result<Parser<'a>, LangError> {
        super::lexer::check(src)?;
        let mut p = Parser { lexer: Lexer::new(src), toks: VecDeque::new(), base: 0, pos: 0, depth: 0 };
        p.fill()?;
        Ok(p)
    }
    /// Keep the window: tokens from `pos - 3` to `pos + 1` (or the end).
    fn fill(&mut self) -> Result<(), LangError> {
        while self.base + self.toks.len() <= self.pos + 1 && self.toks.back().is_none_or(|t| t.0 != Tok::Eof) {
            let t = self.lexer.next_tok()?;
            self.toks.push_back(t);
        }
        while self.base + 3 < self.pos && self.toks.len() > 2 {
            self.toks.pop_front();
            self.base += 1;
        }
        Ok(())
    }
    fn tok(&self, at: usize) -> &(Tok, Span) {
        let i = at.saturating_sub(self.base).min(self.toks.len() - 1);
        &self.toks[i]
    }
    fn peek(&self) -> &Tok {
        &self.tok(self.pos).0
    }
    fn peek2(&self) -> &Tok {
        &self.tok(self.pos + 1).0
    }
    fn span(&self) -> Span {
        self.tok(self.pos).1
    }
    fn prev_span(&self) -> Span {
        self.tok(self.pos.saturating_sub(1)).1
    }
    fn at(&self, t: &Tok) -> bool {
        self.peek() == t
    }
    fn bump(&mut self) -> (Tok, Span) {
        let t = self.tok(self.pos).clone();
        self.pos += 1;
        // the text was lexed whole in `new`, so the lexer cannot fail here
        if self.fill().is_err() {
            self.toks.push_back((Tok::Eof, t.1));
        }
        t
    }
    fn eat(&mut self, t: &Tok) -> bool {
        if self.at(t) {
            self.bump();
            true
        } else {
            false
        }
    }
    fn error(&self, expected: &str) -> LangError {
        LangError::syntax(self.span(), Expected::Text(expected.into()), self.peek().describe())
    }
    fn expect(&mut self, t: &Tok, expected: &str) -> Result<Span, LangError> {
        if self.at(t) {
            Ok(self.bump().1)
        } else {
            Err(self.error(expected))
        }
    }

    fn item(&mut self) -> Result<Item, LangError> {
        match (self.peek().clone(), self.peek2().clone()) {
            (Tok::Ident(kind), Tok::Ident(name)) => {
                let start = self.bump().1;
                self.bump();
                if self.depth >= MAX_DEPTH {
                    return Err(LangError::syntax(start, Expected::Text(format!("blocks nested at most {MAX_DEPTH} deep")), "a deeper nesting".into()));
                }
                self.depth += 1;
                let r = self.block_rest(kind, name, start);
                self.depth -= 1;
                r
            }
            (Tok::Ask, _) => {
                let start = self.bump().1;
                let body = self.body()?;
                let end = self.expect(&Tok::Dot, "`,` or `.` after a query literal")?;
                Ok(Item::Query(Query { body, span: start.to(end) }))
            }
            (Tok::Ident(_), _) => Ok(Item::Clause(self.clause()?)),
            _ => Err(self.error("a fact, a rule, a query `?- ...` or a block `episode NAME { ... }`")),
        }
    }

    fn block_rest(&mut self, kind: String, name: String, start: Span) -> Result<Item, LangError> {
        self.expect(&Tok::LBrace, &format!("`{{` to open the {kind} block `{name}`"))?;
        let mut items = Vec::new();
        while !self.at(&Tok::RBrace) {
            if self.at(&Tok::Eof) {
                return Err(self.error(&format!("`}}` to close the {kind} block `{name}`")));
            }
            items.push(self.item()?);
        }
        let end = self.bump().1;
        Ok(Item::Block(Block { kind, name, items, span: start.to(end) }))
    }

    fn clause(&mut self) -> Result<Clause, LangError> {
        let head = self.atom()?;
        let start = head.span;
        let kind = match self.peek() {
            Tok::Dot => {
                let end = self.bump().1;
                return Ok(Clause { kind: ClauseKind::Fact, head, body: Vec::new(), span: start.to(end) });
            }
            Tok::If => ClauseKind::Rule,
            Tok::Defines => ClauseKind::Definition,
            _ => return Err(self.error("`.` to end the fact, or `:-` / `:=` to start a body")),
        };
        self.bump();
        let body = self.body()?;
        let end = self.expect(&Tok::Dot, "`,` or `.` after a body literal")?;
        Ok(Clause { kind, head, body, span: start.to(end) })
    }

    fn body(&mut self) -> Result<Vec<Literal>, LangError> {
        let mut body = vec![self.literal()?];
        while self.eat(&Tok::Comma) {
            body.push(self.literal()?);
        }
        Ok(body)
    }

    fn literal(&mut self) -> Result<Literal, LangError> {
        if let (Tok::Ident(w), Tok::Ident(_)) = (self.peek(), self.peek2()) {
            if w == "not" {
                self.bump();
                return Ok(Literal::Neg(self.atom()?));
            }
        }
        let left = self.expr()?;
        let op = match self.peek() {
            Tok::Lt => Some(CmpOp::Lt),
            Tok::Le => Some(CmpOp::Le),
            Tok::Gt => Some(CmpOp::Gt),
            Tok::Ge => Some(CmpOp::Ge),
            Tok::Eq => Some(CmpOp::Eq),
            Tok::Ne => Some(CmpOp::Ne),
            _ => None,
        };
        if let Some(op) = op {
            self.bump();
            let right = self.expr()?;
            let span = left.span().to(right.span());
            return Ok(Literal::Cmp { op, left, right, span });
        }
        match left {
            Term::Sym(pred, span) => Ok(Literal::Pos(Atom { pred, args: Vec::new(), span })),
            Term::Compound(pred, args, span) => Ok(Literal::Pos(Atom { pred, args, span })),
            other => Err(LangError::syntax(
                other.span(),
                Expected::Text("an atom `p(...)`, `not p(...)` or a comparison".into()),
                other.describe().into(),
            )),
        }
    }

    fn atom(&mut self) -> Result<Atom, LangError> {
        let (tok, span) = self.bump();
        let Tok::Ident(pred) = tok else {
            self.pos -= 1;
            return Err(self.error("a predicate name"));
        };
        if self.eat(&Tok::LParen) {
            let args = self.args(&Tok::RParen, "`,` or `)`")?;
            Ok(Atom { pred, args, span: span.to(self.prev_span()) })
        } else {
            Ok(Atom { pred, args: Vec::new(), span })
        }
    }

    /// Comma-separated expressions up to and including `close`; at least one.
    fn args(&mut self, close: &Tok, what: &str) -> Result<Vec<Term>, LangError> {
        let mut args = vec![self.expr()?];
        loop {
            if self.eat(close) {
                return Ok(args);
            }
            if !self.eat(&Tok::Comma) {
                return Err(self.error(what));
            }
            args.push(self.expr()?);
        }
    }

    fn too_deep(&self, at: Span) -> LangError {
        LangError::syntax(at, Expected::Text(format!("terms nested at most {MAX_DEPTH} deep")), "a deeper nesting".into())
    }

    /// An expression; its tree (counting the blocks around it) is at most `MAX_DEPTH` deep.
    fn expr(&mut self) -> Result<Term, LangError> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            return Err(self.too_deep(self.span()));
        }
        let r = self.expr_inner();
        self.depth -= 1;
        let t = r?;
        // `self.depth` enclosing expressions, each at least one level above this one
        if term_height(&t) + self.depth > MAX_DEPTH {
            return Err(self.too_deep(t.span()));
        }
        Ok(t)
    }

    /// Left-associated `left OP right`, refused once the chain is deeper than `MAX_DEPTH`.
    fn chain(&self, op: ArithOp, left: Term, left_height: &mut usize, right: Term) -> Result<Term, LangError> {
        let h = (*left_height).max(term_height(&right)) + 1;
        let span = left.span().to(right.span());
        if h + self.depth > MAX_DEPTH {
            return Err(self.too_deep(span));
        }
        *left_height = h;
        Ok(Term::Arith(op, Box::new(left), Box::new(right), span))
    }

    fn expr_inner(&mut self) -> Result<Term, LangError> {
        let mut left = self.mul()?;
        let mut h = term_height(&left);
        loop {
            let op = match self.peek() {
                Tok::Plus => ArithOp::Add,
                Tok::Minus => ArithOp::Sub,
                _ => return Ok(left),
            };
            self.bump();
            let right = self.mul()?;
            left = self.chain(op, left, &mut h, right)?;
        }
    }

    fn mul(&mut self) -> Result<Term, LangError> {
        let mut left = self.unary()?;
        let mut h = term_height(&left);
        loop {
            let op = match self.peek() {
                Tok::Star => ArithOp::Mul,
                Tok::Slash => ArithOp::Div,
                _ => return Ok(left),
            };
            self.bump();
            let right = self.unary()?;
            left = self.chain(op, left, &mut h, right)?;
        }
    }

    fn unary(&mut self) -> Result<Term, LangError> {
        if self.at(&Tok::Minus) {
            let start = self.bump().1;
            return match self.bump() {
                (Tok::Num(x), s) => Ok(Term::Num(-x, start.to(s))),
                _ => {
                    self.pos -= 1;
                    Err(self.error("a number after `-`"))
                }
            };
        }
        self.primary()
    }

    fn primary(&mut self) -> Result<Term, LangError> {
        let (tok, span) = self.bump();
        match tok {
            Tok::Num(x) => Ok(Term::Num(x, span)),
            Tok::Str(s) => Ok(Term::Str(s, span)),
            Tok::Var(v) => Ok(Term::Var(v, span)),
            Tok::Ident(f) => {
                if self.eat(&Tok::LParen) {
                    let args = self.args(&Tok::RParen, "`,` or `)`")?;
                    Ok(Term::Compound(f, args, span.to(self.prev_span())))
                } else {
                    Ok(Term::Sym(f, span))
                }
            }
            Tok::LBrack => {
                if self.eat(&Tok::RBrack) {
                    return Ok(Term::List(Vec::new(), span.to(self.prev_span())));
                }
                let items = self.args(&Tok::RBrack, "`,` or `]`")?;
                Ok(Term::List(items, span.to(self.prev_span())))
            }
            Tok::LParen => {
                let t = self.expr()?;
                self.expect(&Tok::RParen, "`)`")?;
                Ok(t)
            }
            _ => {
                self.pos -= 1;
                Err(self.error("a term (a number, name, variable, string, list or `f(...)`)"))
            }
        }
    }
}
