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
    // InsertThrough's effect from the shaft's length and the two holes' depths), and the shaft
    // turning in the wheel's bore (its circumscribed radius under the bore's inscribed one)
    for c in ["shaft_fit(?p1, ?f1, ?c, ?f2, loose)", "shaft_fit(?p1, ?f1, ?a, ?f3, snug)", "?n1 >= ?n2 + ?n3", "shaft_radius(?p1, ?f1, ?n4)", "hole_radius(?c, ?f2, ?n5)", "?n4 < ?n5", "shaft_stop(?p1, ?f1, ?n6)", "?n6 > ?n5", "graspable(?p1)", "revolute_max_travel(?n7)", "(?n1 - ?n2) - ?n3 <= ?n7"] {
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
    // every command up to the insertion is needed; the open after it is not
    assert_eq!((x.goal_first_held, x.not_needed.clone()), (Some(14), vec![15]));
    assert!(x.network.instances.iter().any(|i| i.text == "OrientFeatureUp(1, 6, Base, socket)"), "{}", x.to_text());
    let l = learn_file("facts/examples/rotate.robbie");
    assert_eq!(l.schema.id.0, "MakeSpinner");
    assert!(l.steps.iter().any(|s| s.contains("OrientFeatureUp(?a, ?f3)")), "{:#?}", l.steps);
    assert!(l.steps.last().unwrap().contains("InsertMove (translate)"));
}

/// Number (BAGGER's generalization to N, as the paper's library builds on learned units): a
/// demonstration that builds two wheel-and-peg assemblies is explained with the schema learned
/// from the paper's episode twice, and teaches a schema whose two steps are that unit with
/// distinct roles; that schema plans a fresh two-assembly world of other names and sizes, the
/// plan replays to the goal, and it is no longer than the two assemblies planned one after
/// the other with the unit.
#[test]
fn a_two_assembly_demonstration_teaches_a_schema_of_learned_units_that_plans_a_fresh_world() {
    use robbie::lang::ast::Atom;
    let kb = memory_store(&["facts/paper/fig4.robbie", "facts/examples/twin-rotors.robbie", "facts/worlds/twin-fresh.robbie"]);
    let lib = library(&kb);
    let x = robbie::explain(&kb.episode("fig4").unwrap().unwrap(), &lib, robbie::ExplainConfig::default()).unwrap();
    let unit = generalize(&x, &lib).unwrap();
    kb.store_learned(&unit).unwrap();
    let lib = library(&kb);
    let demo = kb.episode("twin_rotors").unwrap().unwrap();
    let x = robbie::explain(&demo, &lib, robbie::ExplainConfig::default()).unwrap();
    assert!(x.achieved, "{}", x.to_text());
    let units = x.network.instances.iter().filter(|i| i.schema.0 == unit.schema.id.0).count();
    assert_eq!(units, 2, "{}", x.to_text());
    let twin = generalize(&x, &lib).unwrap();
    assert_eq!(twin.schema.id.0, "MakeTwinRotors");
    // two steps, both the learned unit, with no role in common
    assert_eq!(twin.schema.steps.len(), 2, "{}", twin.text);
    assert!(twin.schema.steps.iter().all(|s| s.pred == unit.schema.id.0), "{}", twin.text);
    let roles_of = |a: &Atom| -> std::collections::BTreeSet<String> { a.args.iter().map(|t| t.to_string()).collect() };
    assert!(roles_of(&twin.schema.steps[0]).is_disjoint(&roles_of(&twin.schema.steps[1])), "{}", twin.text);
    // the two pegs are said to be distinct, and each unit's travel bound is kept, once
    let peg = |k: usize| twin.schema.steps[k].args[2].to_string();
    assert!(twin.constraints.iter().any(|c| *c == format!("{} != {}", peg(0), peg(1)) || *c == format!("{} != {}", peg(1), peg(0))), "{:#?}", twin.constraints);
    assert_eq!(twin.constraints.iter().filter(|c| c.starts_with("revolute_max_travel(")).count(), 2, "{:#?}", twin.constraints);
    assert_eq!(twin.constraints.iter().filter(|c| c.starts_with("shaft_length(")).count(), 2, "one per peg: {:#?}", twin.constraints);
    kb.store_learned(&twin).unwrap();
    let lib = library(&kb);
    // a fresh world: the goal index gives the new schema
    let ep = kb.episode("twin_fresh").unwrap().unwrap();
    let goal = ep.goal.clone().unwrap();
    assert_eq!(kb.schemata_for_goal(&goal.pred).unwrap(), vec!["MakeTwinRotors"]);
    let p = robbie::plan(&ep.world, &goal, &lib, &[lib.schema("MakeTwinRotors").unwrap()], robbie::Budget::default());
    assert_eq!(p.stop, robbie::StopReason::Verified, "{p:#?}");
    assert_eq!(p.schema.as_deref(), Some("MakeTwinRotors"));
    let cmds: Vec<robbie::Command> = p.commands.iter().map(|c| c.command.clone()).collect();
    let trace = robbie::simulate(&ep.world, &cmds).unwrap();
    let model = robbie::Model::build(&ep.world).unwrap();
    let last = trace.steps.last().map(|s| s.facts.clone()).unwrap();
    assert!(robbie::goal_holds(&robbie::goal_rules(&lib), &ep.world, &model, &last, &goal).unwrap());
    // no longer than each assembly planned with the unit from the start, one after the other
    let alone: usize = [(0, 1), (2, 3)]
        .iter()
        .map(|&(a, c)| {
            let g = Atom::new("WheelAndPegAssembly", vec![goal.args[a].clone(), goal.args[c].clone()]);
            let q = robbie::plan(&ep.world, &g, &lib, &[lib.schema(&unit.schema.id.0).unwrap()], robbie::Budget::default());
            assert_eq!(q.stop, robbie::StopReason::Verified, "{g}: {q:#?}");
            q.commands.len()
        })
        .sum();
    assert!(p.commands.len() <= alone, "{} commands against {alone} one after the other", p.commands.len());
}
