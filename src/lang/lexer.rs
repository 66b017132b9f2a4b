//! Splits facts-language source into tokens with byte spans.

use super::ast::Span;
use super::error::{LangError, Expected};

#[derive(Clone, Debug, PartialEq)]
pub enum Tok {
    Ident(String),
    Var(String),
    Num(f64),
    Str(String),
    LParen,
    RParen,
    LBrack,
    RBrack,
    LBrace,
    RBrace,
    Comma,
    Dot,
    /// `:-`
    If,
    /// `:=`
    Defines,
    /// `?-`
    Ask,
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
    Plus,
    Minus,
    Star,
    Slash,
    Eof,
}

impl Tok {
    pub fn describe(&self) -> String {
        match self {
            Tok::Ident(s) => format!("name `{s}`"),
            Tok::Var(s) => format!("variable `?{s}`"),
            Tok::Num(x) => format!("number `{x}`"),
            Tok::Str(_) => "a string".into(),
            Tok::Eof => "end of file".into(),
            other => format!("`{}`", other.text()),
        }
    }
    fn text(&self) -> &'static str {
        match self {
            Tok::LParen => "(",
            Tok::RParen => ")",
            Tok::LBrack => "[",
            Tok::RBrack => "]",
            Tok::LBrace => "{",
            Tok::RBrace => "}",
            Tok::Comma => ",",
            Tok::Dot => ".",
            Tok::If => ":-",
            Tok::Defines => ":=",
            Tok::Ask => "?-",
            Tok::Lt => "<",
            Tok::Le => "<=",
            Tok::Gt => ">",
            Tok::Ge => ">=",
            Tok::Eq => "=",
            Tok::Ne => "!=",
            Tok::Plus => "+",
            Tok::Minus => "-",
            Tok::Star => "*",
            Tok::Slash => "/",
            _ => "",
        }
    }
}

/// The first lexical error of `src` (lines end at LF, CRLF or a lone CR; a byte-order mark at
/// the start is skipped), without keeping the tokens.
pub fn check(src: &str) -> Result<(), LangError> {
    let mut lexer = Lexer::new(src);
    while lexer.next_tok()?.0 != Tok::Eof {}
    Ok(())
}

/// Tokens of a source text one at a time (the parser keeps only a few), `Eof` at the end
/// and after it.
pub struct Lexer<'a> {
    src: &'a str,
    i: usize,
}

impl<'a> Lexer<'a> {
    pub fn new(src: &'a str) -> Lexer<'a> {
        Lexer { src, i: if src.starts_with('\u{feff}') { '\u{feff}'.len_utf8() } else { 0 } }
    }

    pub fn next_tok(&mut self) -> Result<(Tok, Span), LangError> {
        let (src, bytes) = (self.src, self.src.as_bytes());
        let mut i = self.i;
        let r = next_token(src, bytes, &mut i);
        self.i = i;
        r
    }
}

/// The token at or after `*i` (skipping blanks and comments), `*i` moved past it.
fn next_token(src: &str, bytes: &[u8], pos: &mut usize) -> Result<(Tok, Span), LangError> {
    let mut i = *pos;
    while i < bytes.len() {
        let c = bytes[i];
        let start = i;
        let (tok, end) = match c {
            b' ' | b'\t' | b'\r' | b'\n' => {
                i += 1;
                continue;
            }
            b'#' => {
                while i < bytes.len() && bytes[i] != b'\n' && bytes[i] != b'\r' {
                    i += 1;
                }
                continue;
            }
            b'(' | b')' | b'[' | b']' | b'{' | b'}' | b',' | b'.' | b'+' | b'*' | b'/' | b'-' => (punctuation(c), start + 1),
            b':' | b'<' | b'>' | b'=' | b'!' => operator(bytes, start)?,
            b'?' => question(src, start)?,
            b'"' => string(src, start)?,
            b'0'..=b'9' => number(src, start)?,
            _ if is_ident_start(c) => {
                let end = ident_end(bytes, start);
                (Tok::Ident(src[start..end].to_string()), end)
            }
            _ => {
                let ch = src[i..].chars().next().unwrap_or('\u{fffd}');
                return Err(LangError::syntax(
                    Span::new(start, start + ch.len_utf8()),
                    Expected::Text("a name, number, variable, string or punctuation".into()),
                    format!("character {ch:?}"),
                ));
            }
        };
        *pos = end;
        return Ok((tok, Span::new(start, end)));
    }
    *pos = i;
    Ok((Tok::Eof, Span::new(src.len(), src.len())))
}

/// The one-character token `c`.
fn punctuation(c: u8) -> Tok {
    match c {
        b'(' => Tok::LParen,
        b')' => Tok::RParen,
        b'[' => Tok::LBrack,
        b']' => Tok::RBrack,
        b'{' => Tok::LBrace,
        b'}' => Tok::RBrace,
        b',' => Tok::Comma,
        b'.' => Tok::Dot,
        b'+' => Tok::Plus,
        b'-' => Tok::Minus,
        b'*' => Tok::Star,
        _ => Tok::Slash,
    }
}

/// Where the name starting at `start` ends.
fn ident_end(bytes: &[u8], start: usize) -> usize {
    let mut i = start;
    while i < bytes.len() && is_ident_char(bytes[i]) {
        i += 1;
    }
    i
}

/// `:-`, `:=`, and the comparisons `<`, `<=`, `>`, `>=`, `=` (`==` too), `!=`; with their end.
fn operator(bytes: &[u8], start: usize) -> Result<(Tok, usize), LangError> {
    let c = bytes[start];
    if c == b':' {
        let t = match bytes.get(start + 1) {
            Some(b'-') => Tok::If,
            Some(b'=') => Tok::Defines,
            _ => return Err(LangError::syntax(Span::new(start, start + 1), Expected::Text("`:-` or `:=`".into()), "`:`".into())),
        };
        return Ok((t, start + 2));
    }
    let next_eq = bytes.get(start + 1) == Some(&b'=');
    let t = match (c, next_eq) {
        (b'<', true) => Tok::Le,
        (b'<', false) => Tok::Lt,
        (b'>', true) => Tok::Ge,
        (b'>', false) => Tok::Gt,
        (b'=', true) => Tok::Eq, // `==` is accepted as `=`
        (b'=', false) => Tok::Eq,
        (b'!', true) => Tok::Ne,
        _ => return Err(LangError::syntax(Span::new(start, start + 1), Expected::Text("`!=`".into()), "`!`".into())),
    };
    Ok((t, start + if next_eq { 2 } else { 1 }))
}

/// `?-` (a query) or a variable `?name`; with its end.
fn question(src: &str, start: usize) -> Result<(Tok, usize), LangError> {
    let bytes = src.as_bytes();
    if bytes.get(start + 1) == Some(&b'-') {
        return Ok((Tok::Ask, start + 2));
    }
    let s = start + 1;
    let i = ident_end(bytes, s);
    if s == i || !is_ident_start(bytes[s]) {
        return Err(LangError::syntax(
            Span::new(start, i.max(start + 1)),
            Expected::Text("a variable name after `?` (as in `?piece`)".into()),
            "`?`".into(),
        ));
    }
    Ok((Tok::Var(src[s..i].to_string()), i))
}

/// A string `"..."` on one line, with the escapes `\"`, `\\` and `\n`; with its end.
fn string(src: &str, start: usize) -> Result<(Tok, usize), LangError> {
    let bytes = src.as_bytes();
    let mut i = start + 1;
    let mut text = String::new();
    loop {
        match bytes.get(i) {
            None | Some(b'\n') | Some(b'\r') => {
                return Err(LangError::syntax(
                    Span::new(start, i),
                    Expected::Text("a closing `\"` on the same line".into()),
                    "an unterminated string".into(),
                ))
            }
            Some(b'"') => return Ok((Tok::Str(text), i + 1)),
            Some(b'\\') => {
                match bytes.get(i + 1) {
                    Some(b'"') => text.push('"'),
                    Some(b'\\') => text.push('\\'),
                    Some(b'n') => text.push('\n'),
                    _ => {
                        return Err(LangError::syntax(
                            Span::new(i, i + 2),
                            Expected::Text("an escape `\\\"`, `\\\\` or `\\n`".into()),
                            "an unknown escape".into(),
                        ))
                    }
                }
                i += 2;
            }
            Some(_) => {
                let ch = src[i..].chars().next().unwrap_or('\u{fffd}');
                text.push(ch);
                i += ch.len_utf8();
            }
        }
    }
}

/// A number: digits, a fraction only when a digit follows the dot (so `p(1).` ends with a
/// dot), an exponent; finite, and not run into a name. With its end.
fn number(src: &str, start: usize) -> Result<(Tok, usize), LangError> {
    let bytes = src.as_bytes();
    let digits = |mut i: usize| {
        while i < bytes.len() && bytes[i].is_ascii_digit() {
            i += 1;
        }
        i
    };
    let mut i = digits(start);
    if i + 1 < bytes.len() && bytes[i] == b'.' && bytes[i + 1].is_ascii_digit() {
        i = digits(i + 1);
    }
    if i < bytes.len() && (bytes[i] == b'e' || bytes[i] == b'E') {
        let mut j = i + 1;
        if j < bytes.len() && (bytes[j] == b'+' || bytes[j] == b'-') {
            j += 1;
        }
        if j < bytes.len() && bytes[j].is_ascii_digit() {
            i = digits(j);
        }
    }
    if i < bytes.len() && is_ident_start(bytes[i]) {
        let j = ident_end(bytes, i);
        return Err(LangError::syntax(
            Span::new(start, j),
            Expected::Text("a number or a name (names start with a letter or `_`)".into()),
            format!("`{}`", &src[start..j]),
        ));
    }
    let text = &src[start..i];
    let x: f64 = text.parse().map_err(|_| LangError::syntax(Span::new(start, i), Expected::Text("a number".into()), format!("`{text}`")))?;
    if !x.is_finite() {
        return Err(LangError::syntax(Span::new(start, i), Expected::Text("a finite number".into()), format!("`{text}`, which overflows")));
    }
    Ok((Tok::Num(x), i))
}

fn is_ident_start(c: u8) -> bool {
    c.is_ascii_alphabetic() || c == b'_'
}

fn is_ident_char(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}
