//! The generalizer and the schema library: what the paper's episode teaches, noise, a second assembly, a hand-edited schema, the CLI.

use crate::explain::explain_file;
use crate::support::*;
use robbie::{generalize, Doc, Kb};

/// Learn from the facts file `rel` with the built-in library (in memory).
fn learn_file(rel: &str) -> robbie::Learned {
    let x = explain_file(rel);
    generalize(&x, &library(&memory_store(&[rel]))).expect("learns")
}

/// The schema text without the lines that name its origin.
fn essence(text: &str) -> String {
    text.lines().filter(|l| !l.trim_start().starts_with("doc(") && !l.trim_start().starts_with("learned_from(")).collect::<Vec<_>>().join("\n")
}

#[test]
fn the_papers_episode_teaches_a_wheel_and_peg_schema() {
    let l = learn_file("facts/paper/fig4.robbie");
    assert_eq!(l.schema.id.0, "MakeWheelAndPegAssembly");
    assert_eq!(l.goal, "WheelAndPegAssembly(?a, ?c)");
    // no piece of the episode survives as a constant
    for piece in ["A", "B", "C", "D"] {
        assert!(!l.text.contains(&format!("({piece},")) && !l.text.contains(&format!(", {piece})")) && !l.text.contains(&format!(", {piece},")), "{piece} in\n{}", l.text);
    }
    // one move to clear the wheel's top; the insertion's translate kept
    assert_eq!(l.steps.iter().filter(|s| s.contains("MoveAside")).count(), 1, "{:#?}", l.steps);
    assert!(l.steps.iter().any(|s| s.starts_with("2. if clear(?c) does not hold: MoveAside(?x1, ?c, ?x2)")), "{:#?}", l.steps);
    assert!(l.steps.last().unwrap().contains("InsertMove (translate)"), "{:#?}", l.steps);
    // the constraints the proof relied on, the travel bound included (predicted by
    // InsertThrough's effect from the shaft's length and the two holes' depths)
    for c in ["shaft_fit(?p1, ?f1, ?c, ?f2, loose)", "shaft_fit(?p1, ?f1, ?a, ?f3, snug)", "?n1 >= ?n2 + ?n3", "shaft_stop(?p1, ?f1, ?n4)", "?n4 > ?n5", "graspable(?p1)", "revolute_max_travel(?n6)", "(?n1 - ?n2) - ?n3 <= ?n6"] {
        assert!(l.constraints.iter().any(|x| x == c), "{c} missing from {:#?}", l.constraints);
    }
    // the roles that stood for different pieces in training are said to be distinct, once each
    for pair in [["?a", "?c"], ["?a", "?p1"], ["?c", "?p1"]] {
        let n = l.constraints.iter().filter(|x| **x == format!("{} != {}", pair[0], pair[1]) || **x == format!("{} != {}", pair[1], pair[0])).count();
        assert_eq!(n, 1, "{pair:?} in {:#?}", l.constraints);
    }
    insta::assert_snapshot!("fig4_learned_schema", l.text);
}

#[test]
fn the_learned_schema_round_trips_through_its_text() {
    let l = learn_file("facts/paper/fig4.robbie");
    let doc = Doc::parse("learned.robbie", &l.text).unwrap();
    assert_eq!(robbie::lang::print(&doc.module), l.text);
    let again = robbie::read_schemata(&[&doc]).unwrap();
    assert_eq!(again.len(), 1);
    assert_eq!(again[0].block, l.schema.block);
    assert_eq!(again[0].recognition_rules(), l.schema.recognition_rules());
}

#[test]
fn noise_teaches_the_same_schema() {
    let clean = learn_file("facts/paper/fig4.robbie");
    let noisy = learn_file("facts/paper/fig4-noisy.robbie");
    assert_eq!(essence(&noisy.text), essence(&clean.text));
}

#[test]
fn a_second_assembly_is_learned_under_its_own_goal() {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["learn", "facts/paper/fig4.robbie"]).code, 0);
    let run = robbie_at(&store, &["learn", "facts/examples/axle.robbie", "--json"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let j: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    assert_eq!(j["schema"], "MakePulleyOnPin");
    assert_eq!(j["goal"], "PulleyOnPin(?base, ?wheel)");
    assert!(j["roles"].as_array().unwrap().iter().any(|r| r == "base"));
    assert!(!j["constraints"].as_array().unwrap().is_empty());
    assert!(j["steps"].as_array().unwrap().len() >= 2);
    let kb = Kb::open(&store).unwrap();
    assert_eq!(kb.schemata_for_goal("PulleyOnPin").unwrap(), vec!["MakePulleyOnPin"]);
    assert_eq!(kb.schemata_for_goal("WheelAndPegAssembly").unwrap(), vec!["MakeWheelAndPegAssembly"]);
    drop(kb);
    let list = robbie_at(&store, &["schemas", "--json"]);
    let l: serde_json::Value = serde_json::from_str(&list.stdout).unwrap();
    let rows = l["schemas"].as_array().unwrap();
    let row = rows.iter().find(|r| r["name"] == "MakePulleyOnPin").unwrap().clone();
    assert_eq!(row["learned_from"], "axle");
    assert!(rows.iter().any(|r| r["name"] == "PickUp" && r["learned_from"].is_null() && r["goal"].is_null()), "a built-in task schema has no goal and no episode: null, not \"-\"");
}

#[test]
fn learning_again_or_from_noise_does_not_duplicate() {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["learn", "facts/paper/fig4.robbie"]).code, 0);
    let before = store_dump(&store);
    for f in ["facts/paper/fig4.robbie", "facts/paper/fig4-noisy.robbie"] {
        let run = robbie_at(&store, &["learn", f]);
        assert_eq!(run.code, 0, "{}", run.stderr);
        assert!(run.stdout.contains("is already stored as MakeWheelAndPegAssembly (not duplicated)"), "{}", run.stdout);
    }
    let after = store_dump(&store);
    assert_eq!(after.matches("MakeWheelAndPegAssembly (from").count(), 1, "{after}");
    assert_eq!(before.lines().filter(|l| l.starts_with("Make")).count(), after.lines().filter(|l| l.starts_with("Make")).count());
}

#[test]
fn a_learned_schema_helps_explain_a_later_episode_and_a_hand_edit_is_used() {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["learn", "facts/paper/fig4.robbie"]).code, 0);
    let uses = |store: &std::path::Path| -> bool {
        let run = robbie_at(store, &["explain", "facts/examples/axle.robbie", "--json"]);
        assert_eq!(run.code, 0, "{}", run.stderr);
        let j: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
        assert_eq!(j["achieved"], true);
        j["schemata"].as_array().unwrap().iter().any(|s| s["name"] == "MakeWheelAndPegAssembly")
    };
    assert!(uses(&store), "the schema learned from the paper's episode explains the pulley's insertion");
    // save, edit by hand (demand 100 mm more shaft than the holes need), load back
    let shown = robbie_at(&store, &["schemas", "show", "MakeWheelAndPegAssembly"]);
    assert!(shown.stdout.contains("?n1 >= ?n2 + ?n3"), "{}", shown.stdout);
    let edited = shown.stdout.replace("?n1 >= ?n2 + ?n3", "?n1 >= ?n2 + ?n3 + 100");
    let f = dir.path().join("edited.robbie");
    std::fs::write(&f, &edited).unwrap();
    let f = f.display().to_string();
    assert_eq!(robbie_at(&store, &["load", &f]).code, 3, "replacing needs --replace");
    let run = robbie_at(&store, &["load", "--replace", &f]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert!(robbie_at(&store, &["schemas", "show", "MakeWheelAndPegAssembly"]).stdout.contains("+ 100"));
    assert!(!uses(&store), "the edited constraint rules the pulley's pin out");
}

#[test]
fn an_episode_that_misses_its_goal_teaches_nothing() {
    let dir = scratch();
    let run = robbie_at(&dir.path().join("store"), &["learn", "facts/examples/headless.robbie"]);
    assert_eq!(run.code, 1);
    assert!(run.stderr.contains("is not reached") && run.stderr.contains("nothing to learn"), "{}", run.stderr);
}

#[test]
fn a_demonstration_with_rotate_and_translates_is_explained_and_learned_alike() {
    let x = explain_file("facts/examples/rotate.robbie");
    assert!(x.achieved, "{}", x.to_text());
    assert_eq!(x.not_needed, Vec::<u32>::new());
    assert!(x.network.instances.iter().any(|i| i.text == "OrientFeatureUp(1, 6, Base, socket)"), "{}", x.to_text());
    let l = learn_file("facts/examples/rotate.robbie");
    assert_eq!(l.schema.id.0, "MakeSpinner");
    assert!(l.steps.iter().any(|s| s.contains("OrientFeatureUp(?a, ?f3)")), "{:#?}", l.steps);
    assert!(l.steps.last().unwrap().contains("InsertMove (translate)"));
}
