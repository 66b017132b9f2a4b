//! The generalizer and the schema library: what the paper's episode teaches, noise, a second assembly, a hand-edited schema, the CLI.

use crate::explain::explain_file;
use crate::support::*;
use robbie::{generalize, Doc, Kb};

/// Learn from the facts file `rel` with the built-in library (in memory).
fn learn_file(rel: &str) -> robbie::Learned {
    let x = explain_file(rel);
    let kb = memory_store(&[rel]);
    let ep = kb.episode(&episode_name(rel)).unwrap().unwrap();
    generalize(&x, &ep, &library(&kb)).expect("learns")
}

/// The schema text without the lines that name its origin.
fn essence(text: &str) -> String {
    text.lines()
        .filter(|l| !["doc(", "learned_from(", "replaced("].iter().any(|p| l.trim_start().starts_with(p)))
        .collect::<Vec<_>>()
        .join("\n")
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
    let kb = Kb::open_wait(&store, std::time::Duration::from_secs(10)).unwrap();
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
    let ep = kb.episode("fig4").unwrap().unwrap();
    let x = robbie::explain(&ep, &lib, robbie::ExplainConfig::default()).unwrap();
    let unit = generalize(&x, &ep, &lib).unwrap();
    kb.store_learned(&unit).unwrap();
    let lib = library(&kb);
    let demo = kb.episode("twin_rotors").unwrap().unwrap();
    let x = robbie::explain(&demo, &lib, robbie::ExplainConfig::default()).unwrap();
    assert!(x.achieved, "{}", x.to_text());
    let units = x.network.instances.iter().filter(|i| i.schema.0 == unit.schema.id.0).count();
    assert_eq!(units, 2, "{}", x.to_text());
    let twin = generalize(&x, &demo, &lib).unwrap();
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

// ---- the generalizer uses the redundancy ----

/// What learning `file` must replace: (step the run was inside, part, commands, by `move_to`
/// or `nothing`), and how many commands the training has as the schema does it.
fn check_replaced(file: &str, expected: &[(&str, &str, &[u32], &str)], reduced_len: usize) {
    let l = learn_file(file);
    let got: Vec<(String, String, Vec<u32>, &str)> =
        l.replaced.iter().map(|r| (r.step.clone(), r.part.clone(), r.commands.clone(), if r.replacement.is_some() { "move_to" } else { "nothing" })).collect();
    let want: Vec<(String, String, Vec<u32>, &str)> = expected.iter().map(|(s, p, c, b)| (s.to_string(), p.to_string(), c.to_vec(), *b)).collect();
    assert_eq!(got, want, "{file}:\n{}", l.text);
    // the block declares each, and reads back with them
    assert_eq!(l.schema.replaced.len(), expected.len(), "{file}");
    for (r, (step, part, cmds, by)) in l.schema.replaced.iter().zip(expected) {
        assert_eq!((r.step.to_string(), r.part.as_str(), r.commands.as_slice(), r.by.as_str()), (step.to_string(), *part, *cmds, *by), "{file}");
    }
    // the replay of the training as the schema does it reaches the goal, with the replacements
    assert!(l.reduced.reaches_goal, "{file}: {:?}", l.reduced);
    assert_eq!(l.reduced.commands.len(), reduced_len, "{file}: {:#?}", l.reduced.commands);
    let moves = expected.iter().filter(|e| e.3 == "move_to").count();
    assert_eq!(l.reduced.commands.iter().filter(|c| c.starts_with("move_to(")).count() >= moves, true);
    // the steps in words name the replacement
    for (step, part, cmds, by) in expected {
        let line = l.steps.iter().find(|s| s.contains(step)).unwrap_or_else(|| panic!("{file}: no step {step} in {:#?}", l.steps));
        let run = robbie::explanation_command_list(cmds);
        let said = if *by == "move_to" { format!("one move_to for training's {} ", cmds.len()) } else { format!("nothing for training's {} ", cmds.len()) };
        assert!(line.contains(&said) && line.contains(&run) && line.contains(part), "{file}: {line}");
    }
}

#[test]
fn the_learned_schema_replaces_what_the_explanation_found_redundant() {
    let aside = "MoveAside(?x1, ?c, ?x2)";
    // the paper's three translates over B, one move_to
    check_replaced("facts/paper/fig4.robbie", &[(aside, "Carry", &[7, 8, 9], "move_to")], 16);
    // the noisy version: the same run, elsewhere; the noise is not needed at all
    check_replaced("facts/paper/fig4-noisy.robbie", &[(aside, "Carry", &[12, 13, 14], "move_to")], 16);
    // a wiggle inside that carry: nothing for it, one move_to for the rest of the carry
    check_replaced("facts/examples/wiggle.robbie", &[(aside, "Carry", &[7, 8, 11], "move_to"), (aside, "Carry", &[9, 10], "nothing")], 16);
    // our own: two translates that one move_to replaces while stacking the roller, and a
    // turn there and back while carrying the spindle to the press (other names and sizes)
    check_replaced(
        "facts/examples/spindle.robbie",
        &[("StackAligned(?roller, ?f2, ?frame, ?f3)", "Carry", &[3, 4], "move_to"), ("InsertThrough(?p1, ?f1, ?roller, ?f2, ?frame, ?f3)", "Carry", &[10, 11], "nothing")],
        9,
    );
    // nothing redundant, nothing replaced
    check_replaced("facts/examples/axle.robbie", &[], 8);
}

/// The paper's episode, its noisy version and the one with a wiggle are one demonstration as
/// the schema does it: the same commands once the redundancy is replaced and the rest dropped.
#[test]
fn the_training_as_the_schema_does_it_is_the_same_for_noise_and_wiggles() {
    let clean = learn_file("facts/paper/fig4.robbie");
    for f in ["facts/paper/fig4-noisy.robbie", "facts/examples/wiggle.robbie"] {
        let other = learn_file(f);
        assert_eq!(other.reduced.commands, clean.reduced.commands, "{f}");
        assert_eq!(essence(&other.text), essence(&clean.text), "{f}");
        assert_ne!(other.schema.replaced, clean.schema.replaced, "{f}: the provenance differs");
    }
}

/// `learn` says what was replaced, by what and why, in its text and JSON; learning the noisy
/// version after the clean one stores nothing new.
#[test]
fn learn_prints_what_was_replaced() {
    let dir = scratch();
    let store = dir.path().join("store");
    let run = robbie_at(&store, &["learn", "facts/paper/fig4.robbie"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert!(run.stdout.contains("replaced(MoveAside(?x1, ?c, ?x2), Carry, [7, 8, 9], move_to, "), "{}", run.stdout);
    assert!(run.stdout.contains("#   7-9 in MoveAside(?x1, ?c, ?x2)'s Carry: translate([-1, 0, 0], 150), translate([0, 0, 1], 40), translate([0, 1, 0], 100) -> one move_to(pose([-125, 250, 110]"), "{}", run.stdout);
    assert!(run.stdout.contains("# checked: fig4 as the schema does it (16 of its 19 commands"), "{}", run.stdout);
    let run = robbie_at(&store, &["learn", "facts/paper/fig4-noisy.robbie", "--json"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let j: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    assert_eq!(j["new"], false, "the same schema: {}", j["text"]);
    let r = &j["replaced"][0];
    assert_eq!((&r["step"], &r["part"], &r["commands"]), (&serde_json::json!("MoveAside(?x1, ?c, ?x2)"), &serde_json::json!("Carry"), &serde_json::json!([12, 13, 14])));
    assert_eq!(r["was"].as_array().unwrap().len(), 3);
    assert!(r["replacement"].as_str().unwrap().starts_with("move_to(pose("));
    assert!(r["why"].as_str().unwrap().contains("the path did not matter"));
    assert_eq!((&j["reduced"]["observed"], &j["reduced"]["reaches_goal"]), (&serde_json::json!(28), &serde_json::json!(true)));
    assert_eq!(j["reduced"]["commands"].as_array().unwrap().len(), 16);
}

/// A hand-written `replaced(..)` that says something other than a move_to or nothing is refused
/// at load with its position.
#[test]
fn a_malformed_replaced_declaration_is_refused() {
    let text = "schema Bad {\n    roles(?p).\n    replaced(Carry(?p), Carry, [7, 8], teleport, \"no\").\n}\n";
    let doc = Doc::parse("bad.robbie", text).unwrap();
    let err = robbie::read_schemata(&[&doc]).unwrap_err().to_string();
    assert!(err.contains("expected replaced(STEP(..), PART, [COMMAND, ..], move_to or nothing"), "{err}");
}

#[test]
fn an_episode_with_a_refused_command_is_not_learned_from() {
    let dir = scratch();
    let store = dir.path().join("store");
    for (rel, command, reason) in crate::explain::REFUSED {
        // in the library: a typed error naming the command and the refusal
        let x = explain_file(rel);
        let kb = memory_store(&[rel]);
        let ep = kb.episode(&episode_name(rel)).unwrap().unwrap();
        match generalize(&x, &ep, &library(&kb)) {
            Err(robbie::LearnError::Unexecuted { command: c, reason: r, .. }) => {
                assert_eq!(c, command, "{rel}");
                assert!(r.contains(reason), "{rel}: {r}");
            }
            other => panic!("{rel}: learned from an episode with a refused command: {:?}", other.map(|l| l.text)),
        }
        // the CLI: exit 5, as simulate exits for the same command, once on stderr, nothing stored
        let run = robbie_at(&store, &["learn", rel]);
        assert_eq!(run.code, 5, "{rel}: {}{}", run.stdout, run.stderr);
        let want = format!("command {command} ({}) could not be executed: ", x.commands[command as usize - 1]);
        assert!(run.stderr.contains(&want) && run.stderr.contains(reason), "{rel}: {}", run.stderr);
        assert_eq!(run.stderr.matches(&want).count(), 1, "{rel}: {}", run.stderr);
        assert!(run.stdout.is_empty(), "{rel}: {}", run.stdout);
        let goal = ep.goal.as_ref().unwrap().pred.clone();
        let schemas = robbie_at(&store, &["schemas"]);
        assert!(!schemas.stdout.contains(&format!("Make{goal}")), "{rel}: stored\n{}", schemas.stdout);
    }
}

/// A guarded move asked to go further than it can stops at contact, in the episode and again
/// in learn's replay of it: the replay is faithful (that is what a guarded move is for), so the
/// check passes; the insertion of fig4 and of the keyed hub, each asked for more than it goes.
#[test]
fn an_over_long_guarded_move_replays_as_it_went() {
    let dir = scratch();
    for (rel, exact, longer, blocker) in [
        ("facts/paper/fig4.robbie", "command(18, translate([0, 0, -1], 50))", "command(18, translate([0, 0, -1], 62))", "piece A"),
        ("facts/examples/keyed.robbie", "command(8, translate([0, 0, -1], 40))", "command(8, translate([0, 0, -1], 47))", "piece Anvil"),
    ] {
        let text = std::fs::read_to_string(repo_file(rel)).unwrap();
        assert!(text.contains(exact), "{rel}: no {exact}");
        let file = dir.path().join(rel.rsplit('/').next().unwrap());
        std::fs::write(&file, text.replace(exact, longer)).unwrap();
        let f = file.display().to_string();
        let store = dir.path().join(format!("store-{}", rel.len()));
        let sim = robbie_at(&store, &["simulate", &f]);
        assert_eq!(sim.code, 0, "{rel}: {}", sim.stderr);
        assert!(sim.stdout.contains(&format!("stopped at contact with {blocker}")), "{rel}: the move is over-long\n{}", sim.stdout);
        let run = robbie_at(&store, &["learn", &f]);
        assert_eq!(run.code, 0, "{rel}: {}", run.stderr);
        assert!(run.stdout.lines().any(|l| l.starts_with("# checked: ")), "{rel}:\n{}", run.stdout);
        assert!(!run.stdout.contains("# not replaced") && !run.stdout.contains("not carried out"), "{rel}:\n{}", run.stdout);
    }
}
