//! `robbie query`: the example queries on the stored paper episode, proofs, JSON, and errors located in the query file.

use crate::support::*;

/// Run `robbie query ARGS` on a store holding the paper's episode; expect `expected` lines in order.
fn check(args: &[&str], expected: &[&str]) {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["load", "facts/paper/fig4.robbie"]).code, 0);
    let mut all = vec!["query"];
    all.extend_from_slice(args);
    let run = robbie_at(&store, &all);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let lines: Vec<&str> = run.stdout.lines().collect();
    let mut at = 0;
    for e in expected {
        match lines[at..].iter().position(|l| l.trim() == *e) {
            Some(i) => at += i + 1,
            None => panic!("`{e}` not found (in order) in\n{}", run.stdout),
        }
    }
}

#[test]
fn which_piece_rests_on_which_after_command_10() {
    check(
        &["queries/resting.robbie"],
        &[
            "?- on(10, ?piece, ?support).  # 4 answer(s) on episode fig4",
            "?piece = A, ?support = table",
            "?piece = B, ?support = table",
            "?piece = C, ?support = table",
            "?piece = D, ?support = B",
            "?n = 19, ?p = D",
        ],
    );
}

#[test]
fn upright_pieces_with_their_proofs() {
    check(
        &["queries/upright.robbie", "--why"],
        &["?p = A", "upright_at_end(A)  [rule 0: upright_at_end(?p) :- last(?n), upright(?n, ?p).]", "upright(19, A)  [fact]", "?- upright_at_start(?p).  # 3 answer(s) on episode fig4"],
    );
}

#[test]
fn builtins_and_causality_answer_through_the_same_engine() {
    check(&["queries/fits.robbie"], &["?p = D, ?s = shaft, ?q = A, ?h = socket, ?c = 0", "?p = D, ?s = shaft, ?q = C, ?h = bore, ?c = 2"]);
    check(&["queries/changes.robbie"], &["?p = C, ?s = A, ?t0 = 14", "?p = D, ?s = A, ?t0 = 19", "?t = 6"]);
    check(&["queries/schemata.robbie"], &["?start = 11, ?end = 14, ?p = C, ?hp = bore, ?q = A, ?hq = socket"]);
}

#[test]
fn json_answers_carry_bindings_and_proofs() {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["load", "facts/paper/fig4.robbie"]).code, 0);
    let run = robbie_at(&store, &["query", "queries/resting.robbie", "--json", "--why"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let j: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    let first = &j["queries"][0];
    assert_eq!(first["query"], "?- on(10, ?piece, ?support).");
    assert_eq!(first["answers"][3]["bindings"]["piece"], "D");
    assert_eq!(first["answers"][3]["proofs"][0]["fact"], "on(10, D, B)");
}

/// `--why-not --json` says the same as the text: the failing literal and, for a ground atom,
/// each rule's closest failing condition; a query with answers has no `why_not`.
#[test]
fn why_not_in_json_names_the_literal_and_each_rules_failing_condition() {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["load", "facts/paper/fig4.robbie"]).code, 0);
    let f = dir.path().join("q.robbie");
    std::fs::write(&f, "episode(fig4).\nstacked(?p, ?q) :- on(19, ?p, ?q), piece(?q).\n?- stacked(B, A).\n?- piece(?p), stacked(?p, B).\n?- stacked(D, A).\n?- on(?t, C, D).\n").unwrap();
    let run = robbie_at(&store, &["query", &f.display().to_string(), "--why-not", "--json"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let j: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    let q = &j["queries"];
    assert_eq!(q[0]["why_not"]["literal"], "stacked(B, A)");
    assert_eq!(q[0]["why_not"]["index"], 1);
    assert_eq!(q[0]["why_not"]["rules"][0]["fails_at"], "on(19, B, A)");
    assert_eq!(q[0]["why_not"]["rules"][0]["rule"], "stacked(?p, ?q) :- on(19, ?p, ?q), piece(?q).");
    assert_eq!(q[1]["why_not"]["index"], 2);
    assert_eq!(q[1]["why_not"]["after_earlier"], true);
    // a literal with variables: the rule's body asked literal by literal after the query's
    // earlier ones; ?p stays open (every piece was tried), 19 is what every binding agrees on
    assert_eq!(q[1]["why_not"]["rules"][0]["fails_at"], "on(19, ?p, B)", "{}", q[1]);
    assert_eq!(q[2]["answers"].as_array().map(|a| a.len()), Some(1));
    assert!(q[2]["why_not"].is_null());
    // a base relation: no rule, and no fact matches
    assert_eq!(q[3]["why_not"]["rules"], serde_json::json!([]), "{}", q[3]);
    let text = robbie_at(&store, &["query", &f.display().to_string(), "--why-not"]);
    assert!(text.stdout.contains("by `stacked(?p, ?q) :- on(19, ?p, ?q), piece(?q).`: fails at `on(19, ?p, B)`"), "{}", text.stdout);
    assert!(text.stdout.contains("no rule derives `on`, and no `on` fact matches it"), "{}", text.stdout);
}

#[test]
fn an_unsafe_rule_in_a_query_file_is_located() {
    let dir = scratch();
    let store = dir.path().join("store");
    let f = dir.path().join("bad.robbie");
    std::fs::write(&f, "# bad\nhigh(?p, ?z) :- piece(?p).\n?- high(?p, ?z).\n").unwrap();
    let run = robbie_at(&store, &["query", &f.display().to_string()]);
    assert_eq!(run.code, 3, "{}", run.stderr);
    assert!(run.stderr.contains("bad.robbie:2:10: unsafe variable ?z"), "{}", run.stderr);
}

/// Run `robbie query` on a rules file written to a scratch store.
fn query_file(text: &str, extra: &[&str]) -> Run {
    let dir = scratch();
    let file = dir.path().join("q.robbie");
    std::fs::write(&file, text).unwrap();
    let f = file.display().to_string();
    let mut args = vec!["query"];
    args.extend_from_slice(extra);
    args.push(&f);
    let run = robbie_at(&dir.path().join("store"), &args);
    drop(dir);
    run
}

#[test]
fn a_rule_that_counts_forever_stops_at_the_fact_budget_naming_the_rule() {
    let started = std::time::Instant::now();
    let run = query_file("nat(0).\nnat(?y) :- nat(?x), ?y = ?x + 1.\n?- nat(5).\n", &["--max-facts", "20000"]);
    assert_eq!(run.code, 3, "{}", run.stderr);
    assert!(run.stderr.contains("rule evaluation stopped: it derived more than 20000 facts"), "{}", run.stderr);
    assert!(run.stderr.contains("the rule that keeps growing: nat(?y) :- nat(?x), ?y = ?x + 1."), "{}", run.stderr);
    assert!(started.elapsed() < std::time::Duration::from_secs(10));
}

#[test]
fn a_rule_that_counts_forever_stops_at_the_time_budget() {
    let started = std::time::Instant::now();
    let run = query_file("nat(0).\nnat(?y) :- nat(?x), ?y = ?x + 1.\n?- nat(5).\n", &["--max-facts", "1000000000", "--max-seconds", "0.5"]);
    assert_eq!(run.code, 3, "{}", run.stderr);
    assert!(run.stderr.contains("ran for more than 0.5 s"), "{}", run.stderr);
    assert!(started.elapsed() < std::time::Duration::from_secs(10));
}

#[test]
fn a_rule_that_builds_ever_deeper_terms_stops_at_the_nesting_limit() {
    let run = query_file("d(0, a).\nd(?m, f(?t)) :- d(?n, ?t), ?n < 100000, ?m = ?n + 1.\n?- d(100000, ?t).\n", &[]);
    assert_eq!(run.code, 3, "{}", run.stderr);
    assert!(run.stderr.contains("built a term nested more than 200 deep"), "{}", run.stderr);
    assert!(run.stderr.contains("d(?m, f(?t)) :- d(?n, ?t)"), "{}", run.stderr);
}

#[test]
fn a_terminating_count_within_the_budget_answers() {
    let run = query_file("n(0).\nn(?y) :- n(?x), ?x < 1000, ?y = ?x + 1.\n?- n(1000).\n", &[]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert!(run.stdout.contains("?- n(1000).  # 1 answer(s)"), "{}", run.stdout);
}

#[test]
fn a_query_without_answers_says_why_not_in_the_written_order() {
    let dir = scratch();
    let file = dir.path().join("why_not.robbie");
    std::fs::write(
        &file,
        "episode(fig4).\nstacked(?p, ?q) :- on(19, ?p, ?q), piece(?q).\n?- stacked(B, A).\n?- piece(?p), stacked(?p, B).\n",
    )
    .unwrap();
    let f = file.display().to_string();
    check(
        &[&f, "--why-not"],
        &[
            "?- stacked(B, A).  # 0 answer(s) on episode fig4",
            "why not: no binding satisfies `stacked(B, A)`",
            "by `stacked(?p, ?q) :- on(19, ?p, ?q), piece(?q).`: fails at `on(19, B, A)`",
            "?- piece(?p), stacked(?p, B).  # 0 answer(s) on episode fig4",
            "why not: no binding satisfies `stacked(?p, B)` after the literals before it",
        ],
    );
}

#[test]
fn a_stored_rule_that_counts_forever_stops_explain_learn_and_plan_at_their_budget_naming_the_rule() {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["load", "facts/paper/fig4.robbie"]).code, 0);
    assert_eq!(robbie_at(&store, &["learn", "fig4"]).code, 0);
    let nat = dir.path().join("nat.robbie");
    std::fs::write(&nat, "nat(0).\nnat(?y) :- nat(?x), ?y = ?x + 1.\n").unwrap();
    assert_eq!(robbie_at(&store, &["load", &nat.display().to_string()]).code, 0);
    let rule = "the rule that keeps growing: nat(?y) :- nat(?x), ?y = ?x + 1.";
    for args in [&["explain", "fig4", "--max-facts", "5000"][..], &["--max-facts", "5000", "learn", "fig4"], &["explain", "fig4", "--max-seconds", "0.3", "--max-facts", "1000000000"]] {
        let started = std::time::Instant::now();
        let run = robbie_at(&store, args);
        assert_eq!(run.code, 3, "{args:?}: {}", run.stderr);
        assert!(run.stderr.contains("rule evaluation stopped: it"), "{args:?}: {}", run.stderr);
        assert!(run.stderr.contains(rule), "{args:?}: {}", run.stderr);
        assert!(started.elapsed() < std::time::Duration::from_secs(10), "{args:?} took {:?}", started.elapsed());
    }
    // the planner's goal test runs the rules its goal depends on, which `nat` is not: the
    // plan is verified within the same budget
    let run = robbie_at(&store, &["plan", "facts/paper/fig6.robbie", "--max-facts", "5000"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    // once the goal depends on it (through the fluents its joints read), the evaluation of
    // the fluents (the planner's, on the start state, or the goal test's) stops there, and the
    // planner refuses, saying why: the counting rule or the fluent rule that reads it
    let counted = dir.path().join("counted.robbie");
    std::fs::write(&counted, "fl(?t, counted(?n)) :- step(?t), nat(?n).\n").unwrap();
    assert_eq!(robbie_at(&store, &["load", &counted.display().to_string()]).code, 0);
    let run = robbie_at(&store, &["plan", "facts/paper/fig6.robbie", "--max-facts", "5000"]);
    assert_eq!(run.code, 6, "{}", run.stderr);
    assert!(run.stderr.contains("derived more than 5000 facts"), "{}", run.stderr);
    assert!(run.stderr.contains(rule) || run.stderr.contains("the rule that keeps growing: fl(?t, counted(?n)) :- step(?t), nat(?n)."), "{}", run.stderr);
}
