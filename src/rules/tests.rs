//! Tests of the rule engine: golden programs with their answers and errors, proofs, why-not, incremental evaluation, and property tests against the naive oracle.

use std::collections::{BTreeMap, BTreeSet};

use proptest::prelude::*;

use super::*;
use crate::lang::ast::{Item, Module};

/// An engine with the test built-ins: `add(+a, +b, -c)` (c = a + b), `range(+n, -x)`
/// (0 <= x < n, integers) and `near(+a, +b)` (|a - b| <= 1).
fn engine() -> Engine {
    let mut e = Engine::new(Config::default());
    let num = |v: &Option<Value>| match v {
        Some(Value::Num(x)) => Some(*x),
        _ => None,
    };
    e.register_builtin("add", 3, &[ArgMode::In, ArgMode::In, ArgMode::Out], move |args| {
        match (num(&args[0]), num(&args[1])) {
            (Some(a), Some(b)) => vec![vec![Value::Num(a), Value::Num(b), Value::Num(a + b)]],
            _ => vec![],
        }
    })
    .unwrap();
    e.register_builtin("range", 2, &[ArgMode::In, ArgMode::Out], move |args| match num(&args[0]) {
        Some(n) if n <= 1000.0 => (0..n as i64).map(|i| vec![Value::Num(n), Value::Num(i as f64)]).collect(),
        _ => vec![],
    })
    .unwrap();
    e.register_builtin("near", 2, &[ArgMode::In, ArgMode::In], move |args| match (num(&args[0]), num(&args[1])) {
        (Some(a), Some(b)) if (a - b).abs() <= 1.0 => vec![vec![Value::Num(a), Value::Num(b)]],
        _ => vec![],
    })
    .unwrap();
    e
}

fn parse(src: &str) -> Module {
    crate::lang::parse(src, "test.robbie").unwrap_or_else(|e| panic!("parse error: {e:?}"))
}

fn render_error(err: &RulesError, src: &str) -> String {
    use miette::Diagnostic;
    let code = err.code().map(|c| c.to_string()).unwrap_or_default();
    let labels: Vec<String> = err
        .labels()
        .into_iter()
        .flatten()
        .map(|l| format!("`{}`", src.get(l.offset()..l.offset() + l.len()).unwrap_or("?")))
        .collect();
    format!("error[{code}]: {err} at {}", labels.join(", "))
}

/// Loads and evaluates `src`, then prints each query and its answers (or the error).
fn run(src: &str) -> String {
    let module = parse(src);
    let mut e = engine();
    if let Err(err) = e.load(&module) {
        return render_error(&err, src);
    }
    e.evaluate();
    let mut out = String::new();
    for item in &module.items {
        if let Item::Query(q) = item {
            let body: Vec<String> = q.body.iter().map(|l| provenance::literal_text(l, &|_| None)).collect();
            out.push_str(&format!("?- {}.\n", body.join(", ")));
            match e.query(q) {
                Ok(answers) if answers.is_empty() => out.push_str("  no\n"),
                Ok(answers) => answers.iter().for_each(|a| out.push_str(&format!("  {}\n", a.to_text()))),
                Err(err) => out.push_str(&format!("  {}\n", render_error(&err, src))),
            }
        }
    }
    out
}

fn check(src: &str, expected: &str) {
    let actual = run(src);
    let norm = |s: &str| s.lines().map(str::trim).filter(|l| !l.is_empty()).collect::<Vec<_>>().join("\n");
    assert_eq!(norm(&actual), norm(expected), "actual output:\n{actual}");
}

#[test]
fn transitive_closure() {
    check(
        "edge(a, b). edge(b, c). edge(c, d). edge(d, b).
         path(?x, ?y) :- edge(?x, ?y).
         path(?x, ?z) :- path(?x, ?y), edge(?y, ?z).
         ?- path(a, ?x).
         ?- path(?x, a).
         ?- path(c, c).",
        "?- path(a, ?x).
           ?x = b
           ?x = c
           ?x = d
         ?- path(?x, a).
           no
         ?- path(c, c).
           yes",
    );
}

#[test]
fn same_generation() {
    check(
        "parent(a, b). parent(a, c). parent(b, d). parent(c, e). parent(d, f).
         sg(?x, ?y) :- parent(?p, ?x), parent(?p, ?y), ?x != ?y.
         sg(?x, ?y) :- parent(?px, ?x), sg(?px, ?py), parent(?py, ?y).
         ?- sg(?x, ?y).
         ?- sg(f, ?y).",
        "?- sg(?x, ?y).
           ?x = b, ?y = c
           ?x = c, ?y = b
           ?x = d, ?y = e
           ?x = e, ?y = d
         ?- sg(f, ?y).
           no",
    );
}

#[test]
fn negation_across_strata() {
    check(
        "node(a). node(b). node(c). node(d).
         edge(a, b). edge(b, c).
         reach(?x) :- edge(a, ?x).
         reach(?y) :- reach(?x), edge(?x, ?y).
         unreached(?x) :- node(?x), not reach(?x), ?x != a.
         some_unreached :- unreached(?x).
         all_reached :- not some_unreached.
         ?- unreached(?x).
         ?- all_reached.
         ?- some_unreached.",
        "?- unreached(?x).
           ?x = d
         ?- all_reached.
           no
         ?- some_unreached.
           yes",
    );
}

#[test]
fn definitions_are_rules() {
    check(
        "joint(w, p). joint(p, base).
         fixed(?a, ?b) := joint(?a, ?b).
         fixed(?a, ?c) := fixed(?a, ?b), joint(?b, ?c).
         ?- fixed(w, ?x).",
        "?- fixed(w, ?x).
           ?x = base
           ?x = p",
    );
}

#[test]
fn builtins() {
    check(
        "n(1). n(2). n(5).
         sum(?x, ?y, ?z) :- n(?x), n(?y), add(?x, ?y, ?z), ?x < ?y.
         sum2(?z) :- add(?x, ?y, ?z), n(?x), n(?y).
         close(?x, ?y) :- n(?x), n(?y), near(?x, ?y), ?x != ?y.
         far(?x) :- n(?x), not near(?x, 2).
         small(?x) :- range(3, ?x).
         ?- sum(?x, ?y, ?z).
         ?- sum2(10).
         ?- close(?x, ?y).
         ?- far(?x).
         ?- small(?x).
         ?- add(2, 3, ?s).",
        "?- sum(?x, ?y, ?z).
           ?x = 1, ?y = 2, ?z = 3
           ?x = 1, ?y = 5, ?z = 6
           ?x = 2, ?y = 5, ?z = 7
         ?- sum2(10).
           yes
         ?- close(?x, ?y).
           ?x = 1, ?y = 2
           ?x = 2, ?y = 1
         ?- far(?x).
           ?x = 5
         ?- small(?x).
           ?x = 0
           ?x = 1
           ?x = 2
         ?- add(2, 3, ?s).
           ?s = 5",
    );
}

#[test]
fn compound_terms_match_structurally() {
    check(
        "at(A, pose([1, 2, 3], rot([0, 0, 1], 90))).
         at(B, pose([4, 5, 6], rot([1, 0, 0], 0))).
         at(C, place(table)).
         x_of(?p, ?x) :- at(?p, pose([?x, ?y, ?z], ?r)).
         turned(?p) :- at(?p, pose(?pos, rot(?axis, ?deg))), ?deg != 0.
         rec(pose(?pos, ?r)) :- at(?p, pose(?pos, ?r)), x_of(?p, 1).
         label(\"a \\\"quoted\\\" name\", [?p]) :- turned(?p).
         ?- x_of(?p, ?x).
         ?- turned(?p).
         ?- rec(?q).
         ?- at(?p, pose(?pos, ?r)), ?pos = [?a, ?b, ?c], ?c > 4.
         ?- label(?s, [A]).
         ?- at(?p, ?where), ?where = place(?t).",
        "?- x_of(?p, ?x).
           ?p = A, ?x = 1
           ?p = B, ?x = 4
         ?- turned(?p).
           ?p = A
         ?- rec(?q).
           ?q = pose([1, 2, 3], rot([0, 0, 1], 90))
         ?- at(?p, pose(?pos, ?r)), ?pos = [?a, ?b, ?c], ?c > 4.
           ?p = B, ?pos = [4, 5, 6], ?r = rot([1, 0, 0], 0), ?a = 4, ?b = 5, ?c = 6
         ?- label(?s, [A]).
           ?s = \"a \\\"quoted\\\" name\"
         ?- at(?p, ?where), ?where = place(?t).
           ?p = C, ?where = place(table), ?t = table",
    );
}

#[test]
fn arithmetic_and_comparisons() {
    check(
        "len(a, 2). len(b, 3.5). len(c, -1.5).
         double(?x, ?d) :- len(?x, ?l), ?d = ?l * 2.
         pos(?x) :- len(?x, ?l), ?l >= 0.
         seven(?x) :- len(?x, ?l), ?l * 2 = 7.
         next(?x, ?l + 1) :- len(?x, ?l).
         ?- double(?x, ?d).
         ?- pos(?x).
         ?- seven(?x).
         ?- len(?x, ?l), ?l < a.
         ?- len(?x, ?l), ?y = ?l - 1, ?y > 1.
         ?- len(?x, ?l), ?z = ?l / 0.
         ?- next(a, ?n).
         ?- len(?x, ?l), ?l > ?x.
         before(?x, ?p) :- len(?x, ?l), ?l = ?p + 1.
         ?- before(?x, ?p).
         ?- len(?x, ?l), 5 - ?m = ?l.",
        "?- double(?x, ?d).
           ?x = a, ?d = 4
           ?x = b, ?d = 7
           ?x = c, ?d = -3
         ?- pos(?x).
           ?x = a
           ?x = b
         ?- seven(?x).
           ?x = b
         ?- len(?x, ?l), ?l < a.
           ?x = a, ?l = 2
           ?x = b, ?l = 3.5
           ?x = c, ?l = -1.5
         ?- len(?x, ?l), ?y = ?l - 1, ?y > 1.
           ?x = b, ?l = 3.5, ?y = 2.5
         ?- len(?x, ?l), ?z = ?l / 0.
           no
         ?- next(a, ?n).
           ?n = 3
         ?- len(?x, ?l), ?l > ?x.
           no
         ?- before(?x, ?p).
           ?x = a, ?p = 1
           ?x = b, ?p = 2.5
           ?x = c, ?p = -2.5
         ?- len(?x, ?l), 5 - ?m = ?l.
           ?x = a, ?l = 2, ?m = 3
           ?x = b, ?l = 3.5, ?m = 1.5
           ?x = c, ?l = -1.5, ?m = 6.5",
    );
}

#[test]
fn unsafe_head_variable() {
    check(
        "q(1). p(?x, ?y) :- q(?x).",
        "error[rules::unsafe_variable]: unsafe variable ?y: it appears in the head but no positive body atom or `=` binds it at `?y`",
    );
}

#[test]
fn unsafe_negated_variable() {
    check(
        "p(?x) :- q(?x), not r(?x, ?y).",
        "error[rules::unsafe_variable]: unsafe variable ?y: it appears in a negated literal but no positive body atom or `=` binds it at `?y`",
    );
}

#[test]
fn unsafe_comparison_variable() {
    check(
        "p(?x) :- q(?x), ?y > 2.",
        "error[rules::unsafe_variable]: unsafe variable ?y: it appears in a comparison but no positive body atom or `=` binds it at `?y`",
    );
}

#[test]
fn unsafe_fact() {
    check("p(?x).", "error[rules::unsafe_variable]: unsafe variable ?x: a fact must be ground at `?x`");
}

#[test]
fn unstratifiable_self_negation() {
    check(
        "q(1). p(?x) :- q(?x), not p(?x).",
        "error[rules::unstratifiable]: the program cannot be stratified: negation through recursion (p -> not p) at `p(?x)`",
    );
}

#[test]
fn unstratifiable_names_the_cycle() {
    check(
        "c(1). a(?x) :- b(?x). b(?x) :- c(?x), not a(?x).",
        "error[rules::unstratifiable]: the program cannot be stratified: negation through recursion (b -> not a -> b) at `a(?x)`",
    );
}

#[test]
fn arity_clash() {
    check(
        "p(a). q(?x) :- p(?x, ?y).",
        "error[rules::arity_clash]: `p` is used with 2 arguments but has 1 at `p(?x, ?y)`, `p(a)`",
    );
}

#[test]
fn builtin_mode_violation() {
    check(
        "p(?z) :- add(?x, 1, ?z).",
        "error[rules::builtin_mode]: built-in `add` needs argument 1 bound when it is called, and nothing binds it at `?x`",
    );
}

#[test]
fn builtin_arity_and_definition() {
    check(
        "n(1). p(?x) :- n(?x), near(?x).",
        "error[rules::builtin_arity]: built-in `near` takes 2 arguments, found 1 at `near(?x)`",
    );
    check(
        "near(1, 2).",
        "error[rules::defines_builtin]: `near` is a built-in and cannot be defined by a fact or rule at `near(1, 2)`",
    );
}

#[test]
fn query_errors_are_reported() {
    check(
        "p(a). ?- p(?x, ?y). ?- not p(?x).",
        "?- p(?x, ?y).
           error[rules::arity_clash]: `p` is used with 2 arguments but has 1 at `p(?x, ?y)`, `p(a)`
         ?- not p(?x).
           error[rules::unsafe_variable]: unsafe variable ?x: it appears in a negated literal but no positive body atom or `=` binds it at `?x`",
    );
}

#[test]
fn failing_constant_arithmetic_in_a_fact() {
    check("p(1 / 0).", "error[rules::bad_arithmetic]: this arithmetic cannot be evaluated (division by zero or not a number) at `1 / 0`");
}

#[test]
fn engine_is_send_and_sync() {
    fn assert<T: Send + Sync + Clone>() {}
    assert::<Engine>();
}

#[test]
fn builtin_registration_errors() {
    let mut e = engine();
    assert!(matches!(e.register_builtin("add", 3, &[ArgMode::In], |_| vec![]), Err(RulesError::BadMode { .. })));
    assert!(matches!(e.register_builtin("add", 1, &[ArgMode::In], |_| vec![]), Err(RulesError::BuiltinClash { .. })));
    e.load(&parse("p(1).")).unwrap();
    assert!(matches!(e.register_builtin("p", 1, &[ArgMode::In], |_| vec![]), Err(RulesError::BuiltinClash { .. })));
}

#[test]
fn a_query_does_not_declare_relations() {
    let mut e = engine();
    e.load(&parse("p(1).")).unwrap();
    assert!(e.query(&query("?- typo(?x, ?y).")).unwrap().is_empty());
    assert!(e.relation("typo").is_none());
    e.load(&parse("typo(1).")).unwrap();
    assert_eq!(e.query(&query("?- typo(?x).")).unwrap()[0].to_text(), "?x = 1");
}

#[test]
fn failed_load_adds_nothing() {
    let mut e = engine();
    assert!(e.load(&parse("r(1). s(?x) :- r(?x), not t(?y).")).is_err());
    assert!(e.relation("r").is_none() && e.relation("s").is_none() && e.relation("t").is_none());
    e.load(&parse("r(1, 2).")).unwrap();
    assert_eq!(e.facts("r"), vec![vec![Value::Num(1.0), Value::Num(2.0)]]);
}

const CHAIN: &str = "edge(a, b). edge(b, c). edge(c, d).
    path(?x, ?y) :- edge(?x, ?y).
    path(?x, ?z) :- path(?x, ?y), edge(?y, ?z).";

fn atom(src: &str) -> ast::Atom {
    match parse(src).items.into_iter().next() {
        Some(Item::Clause(c)) => c.head,
        other => panic!("not a fact: {other:?}"),
    }
}

#[test]
fn proof_text_of_a_derived_fact() {
    let mut e = engine();
    e.load(&parse(CHAIN)).unwrap();
    e.evaluate();
    let id = e.lookup(&atom("path(a, c).")).unwrap();
    let proof = e.proof(id).unwrap();
    assert_eq!(
        proof.to_text(),
        "path(a, c)  [rule 1: path(?x, ?z) :- path(?x, ?y), edge(?y, ?z).]
  path(a, b)  [rule 0: path(?x, ?y) :- edge(?x, ?y).]
    edge(a, b)  [fact]
  edge(b, c)  [fact]
"
    );
    assert_eq!(proof.height, 2);
    assert_eq!(proof.leaves(), vec!["edge(a, b)", "edge(b, c)"]);
    let json: serde_json::Value = serde_json::from_str(&proof.to_json()).unwrap();
    assert_eq!(json["premises"][1]["fact"], "edge(b, c)");
    let dot = proof.to_dot();
    assert!(dot.contains("n0 [label=\"path(a, c)\"]") && dot.contains("n1 -> n0 [label=\"rule 1\"]"), "{dot}");
}

#[test]
fn proof_shows_checked_conditions() {
    let mut e = engine();
    e.load(&parse("n(1). n(5). far(?x) :- n(?x), not near(?x, 2), ?y = ?x * 2, ?y > 3.")).unwrap();
    let answers = e.query(&query("?- far(?x).")).unwrap();
    assert_eq!(answers.len(), 1);
    let proofs = e.answer_proofs(&answers[0]);
    assert_eq!(
        proofs[0].to_text(),
        "far(5)  [rule 0: far(?x) :- n(?x), not near(?x, 2), ?y = ?x * 2, ?y > 3.]
  where not near(5, 2)
  where 10 = 5 * 2
  where 10 > 3
  n(5)  [fact]
"
    );
}

fn query(src: &str) -> ast::Query {
    match parse(src).items.into_iter().next() {
        Some(Item::Query(q)) => q,
        other => panic!("not a query: {other:?}"),
    }
}

#[test]
fn proof_is_lowest_height_after_a_shortcut_arrives() {
    let mut e = engine();
    e.load(&parse(CHAIN)).unwrap();
    e.evaluate();
    let goal = atom("path(a, d).");
    assert_eq!(e.proof(e.lookup(&goal).unwrap()).unwrap().height, 3);
    let stats = e.add_facts(&[atom("edge(a, d).")]).unwrap();
    assert_eq!(stats.derived, 0);
    let proof = e.proof(e.lookup(&goal).unwrap()).unwrap();
    assert_eq!(proof.height, 1);
    assert_eq!(proof.leaves(), vec!["edge(a, d)"]);
}

#[test]
fn why_not_names_the_failing_literal() {
    let mut e = engine();
    e.load(&parse(CHAIN)).unwrap();
    let w = e.why_not(&atom("path(c, a).")).unwrap();
    assert_eq!(
        w.to_text(),
        "why not path(c, a)?
  rule 0: path(?x, ?y) :- edge(?x, ?y).
    fails at literal 1: edge(c, a)  (with ?x = c, ?y = a)
  rule 1: path(?x, ?z) :- path(?x, ?y), edge(?y, ?z).
    fails at literal 2: edge(d, a)  (with ?x = c, ?z = a, ?y = d)
"
    );
    let w = e.why_not(&atom("path(a, e).")).unwrap();
    let failed = w.candidates[1].literal_text.clone().unwrap_or_default();
    assert!(failed.starts_with("edge(") && failed.ends_with(", e)"), "{failed}");
    assert!(e.why_not(&atom("path(a, b).")).unwrap().holds);
    assert!(e.why_not(&atom("nothing(a).")).unwrap().candidates.is_empty());
}

#[test]
fn incremental_derives_only_the_consequences() {
    let mut e = engine();
    e.load(&parse(CHAIN)).unwrap();
    let full = e.evaluate();
    assert_eq!(full.derived, 6);
    let stats = e.add_facts(&[atom("edge(d, e).")]).unwrap();
    assert_eq!(stats.derived, 4);
    assert_eq!(stats.recomputed_from, None);
    assert_eq!(e.model(), e.naive_model());
}

#[test]
fn incremental_recomputes_from_a_stratum_with_changed_negation() {
    let mut e = engine();
    e.load(&parse(
        "node(a). node(b). node(c). edge(a, b).
         reach(?y) :- edge(a, ?y).
         reach(?y) :- reach(?x), edge(?x, ?y).
         unreached(?x) :- node(?x), not reach(?x).",
    ))
    .unwrap();
    e.evaluate();
    assert_eq!(e.facts("unreached").len(), 2);
    let stats = e.add_facts(&[atom("edge(b, c).")]).unwrap();
    assert!(stats.recomputed_from.is_some());
    assert_eq!(e.facts("unreached"), vec![vec![Value::Sym("a".into())]]);
    assert_eq!(e.model(), e.naive_model());
}

/// Causality over time-indexed facts, as the analyzer's rules have it: each step's new facts
/// negate only tuples of that step, which no earlier conclusion relied on being absent.
const TIMED: &str = "
    fl(?t, ?f) :- holds(?t, ?f).
    fl(?t, clear(?p)) :- step(?t), piece(?p), not covered(?t, ?p).
    covered(?t, ?p) :- holds(?t, on(?x, ?p)).
    became(?t, ?f) :- fl(?t, ?f), next(?tp, ?t), not fl(?tp, ?f).
    since(0, ?f, 0) :- fl(0, ?f).
    since(?t, ?f, ?t) :- became(?t, ?f).
    since(?t, ?f, ?t0) :- since(?tp, ?f, ?t0), next(?tp, ?t), fl(?t, ?f).
    piece(a). piece(b). step(0). holds(0, on(a, b)).";

#[test]
fn incremental_negation_of_new_time_steps_is_not_recomputed() {
    let mut e = engine();
    e.load(&parse(TIMED)).unwrap();
    e.evaluate();
    for t in 1..40u32 {
        let on = if t % 3 == 0 { "on(b, a)" } else { "on(a, b)" };
        let src = format!("step({t}). next({}, {t}). holds({t}, {on}). holds({t}, at(a, {t})).", t - 1);
        let atoms: Vec<ast::Atom> = parse(&src)
            .items
            .into_iter()
            .filter_map(|i| match i {
                Item::Clause(c) => Some(c.head),
                _ => None,
            })
            .collect();
        let stats = e.add_facts(&atoms).unwrap();
        assert_eq!(stats.recomputed_from, None, "step {t}");
        // the work is the new step's, not the history's
        assert!(stats.derived < 20, "step {t} derived {}", stats.derived);
    }
    assert_eq!(e.model(), e.naive_model());
    assert!(e.lookup(&atom("became(3, on(b, a)).")).is_some());
    assert!(e.lookup(&atom("became(4, clear(b)).")).is_none());
    assert!(e.lookup(&atom("became(4, on(a, b)).")).is_some());
}

#[test]
fn values_print_in_facts_syntax() {
    let v = Value::Compound(
        "f".into(),
        vec![Value::Num(3.0), Value::Num(-1.5), Value::Str("x\"y".into()), Value::List(vec![Value::Sym("a".into())])],
    );
    assert_eq!(v.to_string(), "f(3, -1.5, \"x\\\"y\", [a])");
    assert_eq!(provenance::var_text("x"), "?x");
}

#[test]
fn strange_inputs_do_not_panic() {
    let mut e = engine();
    for src in [
        "p :- p.",
        "p(?x) :- p(?x).",
        "z :- not y. y :- not x.",
        "p(1 / 0).",
        "q(?x) :- ?x = ?x.",
        "q(?x) :- r(?x + 1).",
        "q(?x) :- r(?y), ?x + 1 = ?y.",
        "q([?x, ?y]) :- r(?x), ?y = [?x, ?x].",
        "?- r(?x), ?x = f(?x).",
    ] {
        let m = parse(src);
        let _ = e.load(&m);
        e.evaluate();
        for item in &m.items {
            if let Item::Query(q) = item {
                let _ = e.query(q);
            }
        }
    }
    assert_eq!(e.model(), e.naive_model());
}

// ---- property tests: incremental == from scratch == naive --------------------------------

/// Facts arrive in this many batches: the first before the first evaluation, each later one
/// as an incremental addition.
const BATCHES: usize = 6;

/// Relations of random programs: name, arity, stratum level (-1: base only).
const RELS: [(&str, usize, i32); 7] =
    [("e", 2, -1), ("f", 2, -1), ("g", 3, -1), ("p", 2, 0), ("q", 2, 0), ("r", 3, 1), ("s", 2, 2)];
const HEADS: [usize; 4] = [3, 4, 5, 6];
const VARS: [&str; 4] = ["a", "b", "c", "d"];

fn arg_text(a: u8) -> String {
    match a {
        0..=3 => format!("?{}", VARS[a as usize]),
        4 => "0".into(),
        _ => "1".into(),
    }
}

#[derive(Clone, Debug)]
struct RawRule {
    head: usize,
    head_args: Vec<u8>,
    body: Vec<(usize, Vec<u8>)>,
    negs: Vec<(usize, Vec<u8>)>,
    cmp: Option<(u8, u8, u8)>,
}

fn raw_rule() -> impl Strategy<Value = RawRule> {
    let atom = (0..7usize, prop::collection::vec(0..6u8, 3));
    (
        0..4usize,
        prop::collection::vec(0..4u8, 3),
        prop::collection::vec(atom.clone(), 1..=3),
        prop::collection::vec(atom, 0..=2),
        prop::option::weighted(0.5, (0..6u8, 0..4u8, 0..4u8)),
    )
        .prop_map(|(head, head_args, body, negs, cmp)| RawRule { head, head_args, body, negs, cmp })
}

/// The text of a stratified, safe rule made from the raw choices.
fn rule_text(r: &RawRule) -> String {
    let (hname, harity, hlevel) = RELS[HEADS[r.head]];
    let allowed: Vec<usize> = (0..RELS.len()).filter(|&i| RELS[i].2 <= hlevel).collect();
    let lower: Vec<usize> = (0..RELS.len()).filter(|&i| RELS[i].2 < hlevel).collect();
    let mut lits = Vec::new();
    let mut bound: Vec<String> = Vec::new();
    for (p, args) in &r.body {
        let (name, arity, _) = RELS[allowed[p % allowed.len()]];
        let args: Vec<String> = args[..arity].iter().map(|&a| arg_text(a)).collect();
        for a in &args {
            if a.starts_with('?') && !bound.contains(a) {
                bound.push(a.clone());
            }
        }
        lits.push(format!("{name}({})", args.join(", ")));
    }
    let pick = |i: u8, bound: &[String]| -> String {
        if bound.is_empty() {
            "0".into()
        } else {
            bound[i as usize % bound.len()].clone()
        }
    };
    if let Some((kind, i, j)) = r.cmp {
        let (x, y) = (pick(i, &bound), pick(j, &bound));
        lits.push(match kind {
            0 => format!("{x} < {y}"),
            1 => format!("{x} != 1"),
            2 => format!("{x} = {y}"),
            3 => format!("near({x}, {y})"),
            4 => {
                let l = format!("add({x}, 1, ?e), ?e < 3");
                bound.push("?e".into());
                l
            }
            _ => {
                let l = format!("?e = {x} + 1, ?e < 3");
                bound.push("?e".into());
                l
            }
        });
    }
    for (p, args) in &r.negs {
        let (name, arity, _) = RELS[lower[p % lower.len()]];
        let args: Vec<String> =
            args[..arity].iter().map(|&a| if a < 4 { pick(a, &bound) } else { arg_text(a) }).collect();
        lits.push(format!("not {name}({})", args.join(", ")));
    }
    let head: Vec<String> = r.head_args[..harity].iter().map(|&a| pick(a, &bound)).collect();
    format!("{hname}({}) :- {}.", head.join(", "), lits.join(", "))
}

fn raw_fact() -> impl Strategy<Value = (usize, Vec<u8>, usize)> {
    (prop::sample::select(vec![0usize, 1, 2, 3]), prop::collection::vec(0..4u8, 3), 0..BATCHES)
}

fn fact_text((rel, args, _): &(usize, Vec<u8>, usize)) -> String {
    let (name, arity, _) = RELS[*rel];
    let args: Vec<String> = args[..arity].iter().map(|a| a.to_string()).collect();
    format!("{name}({}).", args.join(", "))
}

fn nonempty(m: BTreeMap<String, BTreeSet<String>>) -> BTreeMap<String, BTreeSet<String>> {
    m.into_iter().filter(|(_, s)| !s.is_empty()).collect()
}

/// Every derived tuple has a proof whose leaves are base facts and whose heights decrease.
fn check_proofs(e: &Engine) {
    let base: BTreeSet<String> = (0..e.db.rels.len() as u32)
        .flat_map(|r| (0..e.db.rels[r as usize].len() as u32).map(move |row| FactId { rel: RelId(r), row }))
        .filter(|f| e.is_base(*f))
        .map(|f| e.fact_text(f))
        .collect();
    fn walk(p: &Proof, base: &BTreeSet<String>) {
        assert!(!p.truncated);
        if p.rule.is_none() {
            assert!(base.contains(&p.fact), "leaf {} is not a base fact", p.fact);
        }
        for c in &p.premises {
            assert!(c.height < p.height, "premise {} is not lower than {}", c.fact, p.fact);
            walk(c, base);
        }
    }
    for (r, rel) in e.db.rels.iter().enumerate() {
        for row in 0..rel.len() as u32 {
            let p = e.proof(FactId { rel: RelId(r as u32), row }).expect("every tuple has a proof");
            walk(&p, &base);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn incremental_equals_scratch_equals_naive(
        rules in prop::collection::vec(raw_rule(), 1..6),
        facts in prop::collection::vec(raw_fact(), 0..40),
    ) {
        let rules_text: Vec<String> = rules.iter().map(rule_text).collect();
        let batch = |b: usize| -> String {
            facts.iter().filter(|f| f.2 == b).map(fact_text).collect::<Vec<_>>().join(" ")
        };
        let mut inc = engine();
        inc.load(&parse(&format!("{} {}", rules_text.join("\n"), batch(0)))).unwrap();
        inc.evaluate();
        prop_assert_eq!(inc.model(), inc.naive_model());
        for b in 1..BATCHES {
            let atoms: Vec<ast::Atom> = parse(&batch(b)).items.into_iter().filter_map(|i| match i {
                Item::Clause(c) => Some(c.head),
                _ => None,
            }).collect();
            inc.add_facts(&atoms).unwrap();
            prop_assert_eq!(inc.model(), inc.naive_model());
        }
        check_proofs(&inc);
        let mut scratch = engine();
        let all: Vec<String> = (0..BATCHES).map(batch).collect();
        scratch.load(&parse(&format!("{} {}", rules_text.join("\n"), all.join(" ")))).unwrap();
        scratch.evaluate_from_scratch();
        prop_assert_eq!(nonempty(scratch.model()), nonempty(inc.model()));
        prop_assert_eq!(nonempty(scratch.naive_model()), nonempty(scratch.model()));
    }
}

/// Interned integral numbers (time steps, millimetres) spread over the interner's buckets:
/// the low bits of their hashes, which pick the bucket, take many values. Unmixed Fx hashes
/// of integral f64s share their low bits, so every number probed from one bucket and
/// interning the k-th one cost O(k).
#[test]
fn interned_numbers_spread_over_buckets() {
    let mut low = BTreeSet::new();
    for k in 0..4096u32 {
        low.insert(value::node_hash(value::NodeRef::Num((k as f64).to_bits())) & 4095);
    }
    // uniform hashes fill about 1 - 1/e of 4096 buckets (2589); one bucket is the failure
    assert!(low.len() > 2000, "{} distinct buckets of 4096", low.len());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// A relation's row set and an index (built before or after the rows) answer as a scan of
    /// the rows does: `find` gives a tuple's row, and an index's chain for a key gives exactly
    /// the rows with that key, newest first. The values are ids in one partition of the
    /// tables (0, 63), the next (64) and a far one (4097), and a probe may lead with an id
    /// beyond every partition.
    #[test]
    fn relation_probes_agree_with_a_scan(
        tuples in prop::collection::vec(prop::collection::vec(0usize..4, 3), 0..80),
        cols in prop::sample::subsequence(vec![0usize, 1, 2], 1..=3),
        early in any::<bool>(),
    ) {
        use relation::{Inserted, Origin, Relation, NO_ROW};
        use value::ValueId;
        let ids = [0u32, 63, 64, 4097];
        let id = |v: usize| ValueId(ids.get(v).copied().unwrap_or(1 << 20));
        let mut r = Relation::new("r", 3);
        let slot = r.ensure_index(&cols);
        if early {
            r.activate(slot);
        }
        let mut rows: Vec<Vec<ValueId>> = Vec::new();
        for t in &tuples {
            let t: Vec<ValueId> = t.iter().map(|&v| id(v)).collect();
            let new = matches!(r.insert(&t, Origin::FACT, &[]), Inserted::New);
            prop_assert_eq!(new, !rows.contains(&t));
            if new {
                rows.push(t);
            }
        }
        r.activate(slot);
        prop_assert_eq!(r.len(), rows.len());
        // value 4 is the id beyond every partition
        let all: Vec<Vec<ValueId>> = (0..125usize).map(|i| vec![id(i / 25), id(i / 5 % 5), id(i % 5)]).collect();
        for t in &all {
            prop_assert_eq!(r.find(t), rows.iter().position(|x| x == t).map(|p| p as u32));
            let key: Vec<ValueId> = cols.iter().map(|&c| t[c]).collect();
            let mut chain = Vec::new();
            let mut row = r.first_in(slot, &key);
            while row != NO_ROW {
                chain.push(row);
                row = r.next_in(slot, row);
            }
            let want: Vec<u32> = (0..rows.len() as u32).rev().filter(|&i| cols.iter().all(|&c| rows[i as usize][c] == t[c])).collect();
            prop_assert_eq!(chain, want);
        }
    }
}

#[test]
fn a_time_budget_past_the_clock_is_no_time_limit() {
    // `max_millis: u64::MAX` reaches past what `Instant` can hold; it must mean "no time
    // limit", not a panic when the evaluation starts
    let module = parse("edge(1, 2). edge(2, 3). path(?x, ?y) :- edge(?x, ?y). path(?x, ?z) :- path(?x, ?y), edge(?y, ?z).");
    let mut e = engine();
    e.set_budget(usize::MAX, u64::MAX);
    e.load(&module).unwrap();
    e.evaluate();
    assert!(e.stopped().is_none());
    let q = parse("?- path(1, 3).");
    let Some(Item::Query(q)) = q.items.first() else { panic!("a query") };
    assert_eq!(e.query(q).unwrap().len(), 1);
}
