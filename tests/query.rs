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
        &["?p = A", "upright_at_end(A)  [rule 22: upright_at_end(?p) :- last(?n), upright(?n, ?p).]", "upright(19, A)  [fact]", "?- upright_at_start(?p).  # 3 answer(s) on episode fig4"],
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
    let first = &j[0];
    assert_eq!(first["query"], "?- on(10, ?piece, ?support).");
    assert_eq!(first["answers"][3]["bindings"]["piece"], "D");
    assert_eq!(first["answers"][3]["proofs"][0]["fact"], "on(10, D, B)");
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
