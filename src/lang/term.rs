//! Term operations over the syntax tree, in one place: match, substitute, unify, rename apart, and the 1e-6 rounding every printed number goes through.
//!
//! A variable is `Term::Var(name)`; every other term is ground or built of ground parts.
//! [`match_term`] is one-way (the pattern's variables bind to parts of a ground term),
//! [`Unifier`] is two-way (variables on either side, a substitution resolved to a fixpoint),
//! [`substitute`] replaces bound variables everywhere (arithmetic included) and [`rename`]
//! maps every variable of a term or literal through a function (renaming apart is
//! `rename(t, |v| var(&format!("{v}__{k}")))`).

use super::ast::{Atom, Clause, Literal, Span, Term};
use std::collections::HashMap;

/// The value of a ground arithmetic term (`12`, `10 + 2 * 3`); `None` for anything else.
pub fn arith_value(t: &Term) -> Option<f64> {
    use super::ast::ArithOp;
    match t {
        Term::Num(x, _) => Some(*x),
        Term::Arith(op, a, b, _) => {
            let (a, b) = (arith_value(a)?, arith_value(b)?);
            Some(match op {
                ArithOp::Add => a + b,
                ArithOp::Sub => a - b,
                ArithOp::Mul => a * b,
                ArithOp::Div => a / b,
            })
        }
        _ => None,
    }
}

/// A variable with an empty span.
pub fn var(name: &str) -> Term {
    Term::Var(name.to_string(), Span::default())
}

/// `x` rounded to 1e-6, with -0 (and anything not finite) as 0: the precision every number
/// robbie computes is printed and compared at.
pub fn round6(x: f64) -> f64 {
    let y = (x * 1e6).round() / 1e6;
    if y == 0.0 || !y.is_finite() {
        0.0
    } else {
        y
    }
}

/// The atom as a term: `p(a, b)` (or the symbol `p` for arity 0).
pub fn atom_term(a: &Atom) -> Term {
    Term::app(a.pred.clone(), a.args.clone())
}

/// The term as an atom (with the term's span), if it is a compound or a symbol.
pub fn term_atom(t: &Term) -> Option<Atom> {
    match t {
        Term::Compound(f, args, sp) => Some(Atom { pred: f.clone(), args: args.clone(), span: *sp }),
        Term::Sym(f, sp) => Some(Atom { pred: f.clone(), args: Vec::new(), span: *sp }),
        _ => None,
    }
}

/// Does ground `g` match `pattern` (variables bind consistently, extending `b`)? An
/// arithmetic expression in the pattern (a schema effect's value computed from its
/// conditions, such as a travel of `?l - ?dq - ?dr`) matches any number: its variables are
/// not the pattern's to bind.
pub fn match_term(pattern: &Term, g: &Term, b: &mut HashMap<String, Term>) -> bool {
    match (pattern, g) {
        (Term::Arith(..), Term::Num(..)) => true,
        (Term::Var(v, _), _) => match b.get(v) {
            Some(bound) => bound == g,
            None => {
                b.insert(v.clone(), g.clone());
                true
            }
        },
        (Term::Num(a, _), Term::Num(c, _)) => a == c,
        (Term::Sym(a, _), Term::Sym(c, _)) | (Term::Str(a, _), Term::Str(c, _)) => a == c,
        (Term::Compound(f, xs, _), Term::Compound(h, ys, _)) => {
            f == h && xs.len() == ys.len() && xs.iter().zip(ys).all(|(x, y)| match_term(x, y, b))
        }
        (Term::List(xs, _), Term::List(ys, _)) => xs.len() == ys.len() && xs.iter().zip(ys).all(|(x, y)| match_term(x, y, b)),
        _ => false,
    }
}

/// The first way to match every pattern against one of `facts`, extending `b`.
pub fn match_all(patterns: &[Term], facts: &[Term], b: &HashMap<String, Term>) -> Option<HashMap<String, Term>> {
    let Some((first, rest)) = patterns.split_first() else { return Some(b.clone()) };
    for f in facts {
        let mut b2 = b.clone();
        if match_term(first, f, &mut b2) {
            if let Some(done) = match_all(rest, facts, &b2) {
                return Some(done);
            }
        }
    }
    None
}

/// Every variable of `t` mapped through `f` (arithmetic included).
pub fn rename(t: &Term, f: &mut impl FnMut(&str) -> Term) -> Term {
    match t {
        Term::Var(v, _) => f(v),
        Term::Compound(n, a, s) => Term::Compound(n.clone(), a.iter().map(|x| rename(x, f)).collect(), *s),
        Term::List(a, s) => Term::List(a.iter().map(|x| rename(x, f)).collect(), *s),
        Term::Arith(op, l, r, s) => Term::Arith(*op, Box::new(rename(l, f)), Box::new(rename(r, f)), *s),
        other => other.clone(),
    }
}

/// The atom with every variable mapped through `f`.
pub fn rename_atom(a: &Atom, f: &mut impl FnMut(&str) -> Term) -> Atom {
    Atom::new(a.pred.clone(), a.args.iter().map(|t| rename(t, f)).collect())
}

/// The literal with every variable mapped through `f`.
pub fn rename_literal(l: &Literal, f: &mut impl FnMut(&str) -> Term) -> Literal {
    match l {
        Literal::Pos(a) => Literal::Pos(rename_atom(a, f)),
        Literal::Neg(a) => Literal::Neg(rename_atom(a, f)),
        Literal::Cmp { op, left, right, span } => Literal::Cmp { op: *op, left: rename(left, f), right: rename(right, f), span: *span },
    }
}

/// The clause with its variables renamed apart: `v` becomes `v__<suffix>` (empty spans).
pub fn rename_apart(c: &Clause, suffix: &str) -> Clause {
    let mut f = |v: &str| var(&format!("{v}__{suffix}"));
    Clause { kind: c.kind, head: rename_atom(&c.head, &mut f), body: c.body.iter().map(|l| rename_literal(l, &mut f)).collect(), span: Span::default() }
}

/// `t` with the variables `b` binds replaced by their values (others kept).
pub fn substitute(t: &Term, b: &HashMap<String, Term>) -> Term {
    rename(t, &mut |v| b.get(v).cloned().unwrap_or_else(|| var(v)))
}

/// The atom with the variables `b` binds replaced.
pub fn substitute_atom(a: &Atom, b: &HashMap<String, Term>) -> Atom {
    Atom::new(a.pred.clone(), a.args.iter().map(|t| substitute(t, b)).collect())
}

/// The literal with the variables `b` binds replaced.
pub fn substitute_literal(l: &Literal, b: &HashMap<String, Term>) -> Literal {
    rename_literal(l, &mut |v| b.get(v).cloned().unwrap_or_else(|| var(v)))
}

/// The variables of `t`, in order of first appearance, appended to `out` (no repeats).
pub fn vars_of(t: &Term, out: &mut Vec<String>) {
    match t {
        Term::Var(v, _) => {
            if !out.contains(v) {
                out.push(v.clone())
            }
        }
        Term::Compound(_, a, _) | Term::List(a, _) => a.iter().for_each(|x| vars_of(x, out)),
        Term::Arith(_, l, r, _) => {
            vars_of(l, out);
            vars_of(r, out);
        }
        _ => {}
    }
}

/// Whether `t` has a variable anywhere: in a compound's arguments, a list's items or either
/// side of an arithmetic expression (what [`vars_of`] would find, without collecting them).
pub fn has_var(t: &Term) -> bool {
    match t {
        Term::Var(..) => true,
        Term::Compound(_, a, _) | Term::List(a, _) => a.iter().any(has_var),
        Term::Arith(_, l, r, _) => has_var(l) || has_var(r),
        Term::Num(..) | Term::Sym(..) | Term::Str(..) => false,
    }
}

/// The variables of a literal, in order of first appearance.
pub fn literal_vars(l: &Literal) -> Vec<String> {
    let mut v = Vec::new();
    match l {
        Literal::Pos(a) | Literal::Neg(a) => a.args.iter().for_each(|t| vars_of(t, &mut v)),
        Literal::Cmp { left, right, .. } => {
            vars_of(left, &mut v);
            vars_of(right, &mut v);
        }
    }
    v
}

/// A substitution built by unification (variables on both sides), resolved on demand.
#[derive(Clone, Debug, Default)]
pub struct Unifier {
    subst: HashMap<String, Term>,
}

/// How long a chain of variable-to-variable bindings [`Unifier::resolve`] follows.
const CHAIN_LIMIT: usize = 10_000;

impl Unifier {
    /// `t` with every bound variable replaced by its value, to a fixpoint.
    pub fn resolve(&self, t: &Term) -> Term {
        let mut guard = 0;
        rename(t, &mut |v| {
            let mut cur = var(v);
            while let Term::Var(name, _) = &cur {
                guard += 1;
                match self.subst.get(name) {
                    Some(next) if guard < CHAIN_LIMIT => cur = next.clone(),
                    _ => break,
                }
            }
            if matches!(cur, Term::Var(..)) {
                cur
            } else {
                self.resolve(&cur)
            }
        })
    }

    /// Unify `a` and `b` under the substitution so far, extending it; `false` if they clash
    /// (the bindings made before the clash are kept).
    pub fn unify(&mut self, a: &Term, b: &Term) -> bool {
        let (a, b) = (self.resolve(a), self.resolve(b));
        match (&a, &b) {
            (Term::Var(x, _), Term::Var(y, _)) if x == y => true,
            (Term::Var(x, _), _) => {
                self.subst.insert(x.clone(), b.clone());
                true
            }
            (_, Term::Var(y, _)) => {
                self.subst.insert(y.clone(), a.clone());
                true
            }
            (Term::Num(x, _), Term::Num(y, _)) => x == y,
            (Term::Sym(x, _), Term::Sym(y, _)) | (Term::Str(x, _), Term::Str(y, _)) => x == y,
            (Term::Compound(f, xs, _), Term::Compound(g, ys, _)) if f == g && xs.len() == ys.len() => {
                xs.iter().zip(ys).all(|(x, y)| self.unify(x, y))
            }
            (Term::List(xs, _), Term::List(ys, _)) if xs.len() == ys.len() => xs.iter().zip(ys).all(|(x, y)| self.unify(x, y)),
            _ => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t(s: &str) -> Term {
        crate::lang::parse_term(s, "test").unwrap()
    }

    #[test]
    fn match_binds_consistently() {
        let mut b = HashMap::new();
        assert!(match_term(&t("on(?x, ?y)"), &t("on(a, b)"), &mut b));
        assert_eq!(b["x"], t("a"));
        assert!(!match_term(&t("on(?x, ?x)"), &t("on(a, b)"), &mut HashMap::new()));
    }

    #[test]
    fn substitute_reaches_arithmetic() {
        let b: HashMap<String, Term> = [("x".to_string(), t("2"))].into_iter().collect();
        assert_eq!(substitute(&t("f(?x + 1, ?y)"), &b).to_string(), "f(2 + 1, ?y)");
    }

    #[test]
    fn an_arithmetic_pattern_matches_any_number_and_nothing_else() {
        let mut b = HashMap::new();
        assert!(match_term(&t("travel(?q, 0, ?l - ?d)"), &t("travel(C, 0, 5)"), &mut b));
        assert_eq!(b.get("q"), Some(&t("C")));
        assert!(!b.contains_key("l") && !b.contains_key("d"));
        assert!(!match_term(&t("travel(?q, 0, ?l - ?d)"), &t("travel(C, 0, hard)"), &mut HashMap::new()));
        assert!(!match_term(&t("travel(?q, 0, ?l - ?d)"), &t("travel(C, 1, 5)"), &mut HashMap::new()));
    }

    #[test]
    fn has_var_looks_into_lists_and_arithmetic() {
        for (src, open) in [("f(a, [b, ?x])", true), ("?l - 2", true), ("g(1 + ?d)", true), ("[a, [b]]", false), ("3 * 4", false), ("f(a, \"s\")", false)] {
            let term = t(src);
            assert_eq!(has_var(&term), open, "{src}");
            let mut vs = Vec::new();
            vars_of(&term, &mut vs);
            assert_eq!(has_var(&term), !vs.is_empty(), "{src}: has_var and vars_of disagree");
        }
    }

    #[test]
    fn unify_resolves_chains() {
        let mut u = Unifier::default();
        assert!(u.unify(&t("f(?a, ?b)"), &t("f(?b, c)")));
        assert_eq!(u.resolve(&t("?a")), t("c"));
        assert!(!u.unify(&t("?a"), &t("d")));
    }

    #[test]
    fn round6_drops_negative_zero() {
        assert_eq!(round6(-1e-9).to_bits(), 0.0f64.to_bits());
        assert_eq!(round6(1.23456789), 1.234568);
    }
}
