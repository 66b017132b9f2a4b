//! Object concepts: what learning the paper's example says each role's piece must be (`robbie concepts`), and a world's pieces sorted by them with the reason each misfit fails (`robbie classify`).

use crate::support::*;
use serde_json::Value;
use std::path::Path;

/// A scratch store that has learned the paper's example.
fn learned_store() -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = scratch();
    let store = dir.path().join("store");
    let run = robbie_at(&store, &["learn", "facts/paper/fig4.robbie"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    (dir, store)
}

fn concepts_json(store: &Path) -> Vec<Value> {
    let run = robbie_at(store, &["concepts", "--json"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let j: Value = serde_json::from_str(&run.stdout).unwrap();
    j["concepts"].as_array().unwrap().clone()
}

fn conditions(c: &Value) -> Vec<String> {
    c["conditions"].as_array().unwrap().iter().map(|x| x.as_str().unwrap().to_string()).collect()
}

#[test]
fn learning_the_papers_example_gives_the_peg_role_its_concepts() {
    let (_dir, store) = learned_store();
    let all = concepts_json(&store);
    // named after the training pieces' shapes (peg, wheel, base_block), one pair per piece role
    let names: Vec<&str> = all.iter().map(|c| c["name"].as_str().unwrap()).collect();
    for n in ["Peg", "PegForWheelAndPegAssembly", "Wheel", "WheelForWheelAndPegAssembly", "BaseBlock", "BaseBlockForWheelAndPegAssembly"] {
        assert!(names.contains(&n), "{n} missing from {names:?}");
    }
    let get = |n: &str| all.iter().find(|c| c["name"] == n).unwrap().clone();
    let peg = get("Peg");
    let role = peg["role"].as_str().unwrap().to_string();
    assert_eq!(peg["kind"], "absolute");
    // alone: a graspable piece with a shaft and a stop (wider than the shaft, by shaft_stop's meaning)
    let alone = conditions(&peg);
    for c in [format!("graspable(?{role})"), format!("shaft(?{role}, ?f1)"), format!("shaft_stop(?{role}, ?f1, ?")] {
        assert!(alone.iter().any(|a| a.starts_with(&c)), "{c} missing from {alone:?}");
    }
    // and nothing about another piece
    for other in ["?a", "?c", "?f2", "?f3"] {
        assert!(alone.iter().all(|c| !c.contains(&format!("{other},")) && !c.contains(&format!("{other})"))), "{other} in {alone:?}");
    }
    let rel = get("PegForWheelAndPegAssembly");
    assert_eq!(rel["kind"], "relational");
    assert_eq!(rel["of"], "Peg");
    assert_eq!(rel["args"][0], role.as_str());
    let tied = conditions(&rel);
    assert_eq!(tied[0], format!("Peg(?{role}, ?f1)"));
    // snug in the base's socket, loose in the wheel's bore, long enough for both depths, a stop
    // wider than the wheel's hole
    for c in [
        "shaft_fit(?p1, ?f1, ?c, ?f2, loose)",
        "shaft_fit(?p1, ?f1, ?a, ?f3, snug)",
        "?n1 >= ?n2 + ?n3",
        "hole_radius(?c, ?f2, ?n5)",
        // the shaft turns in the wheel's bore (circumscribed under inscribed), the stop does not pass it
        "shaft_radius(?p1, ?f1, ?n4)",
        "?n4 < ?n5",
        "?n6 > ?n5",
    ] {
        assert!(tied.iter().any(|x| x == c), "{c} missing from {tied:?}");
    }
    // the wheel's concept does not ask how the peg fits the base
    let wheel = conditions(&get("WheelForWheelAndPegAssembly"));
    assert!(!wheel.iter().any(|c| c.contains("snug")), "{wheel:?}");
    // the text listing prints each definition
    let text = robbie_at(&store, &["concepts"]).stdout;
    assert!(text.lines().any(|l| l.starts_with("Peg(?p1, ?f1) := ") && l.ends_with('.')), "{text}");
    let shown = robbie_at(&store, &["concepts", "show", "Peg"]);
    assert_eq!(shown.code, 0, "{}", shown.stderr);
    assert!(shown.stdout.contains("shaft_stop(?p1, ?f1, ?n6).   # shaft ?f1 of ?p1 ends"), "{}", shown.stdout);
    let missing = robbie_at(&store, &["concepts", "show", "Pge"]);
    assert_eq!(missing.code, 2);
    assert!(missing.stderr.contains("did you mean `Peg`"), "{}", missing.stderr);
}

#[test]
fn another_demonstration_names_its_concepts_after_its_own_pieces() {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["learn", "facts/examples/axle.robbie"]).code, 0);
    let names: Vec<String> = concepts_json(&store).iter().map(|c| c["name"].as_str().unwrap().to_string()).collect();
    for n in ["Pin", "Pulley", "Plate", "PinForPulleyOnPin"] {
        assert!(names.iter().any(|x| x == n), "{n} missing from {names:?}");
    }
}

/// What `robbie classify` must say of a piece for a role: that it fits, or words its failure
/// contains (each fragment).
enum Expect {
    Fits,
    Fails(&'static [&'static str]),
}

/// Classify the world `file` (after learning the paper's example) and check each (role, piece).
fn check(file: &str, expected: &[(&str, &str, Expect)]) {
    let (_dir, store) = learned_store();
    let run = robbie_at(&store, &["classify", file, "--json"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let j: Value = serde_json::from_str(&run.stdout).unwrap();
    let text = robbie_at(&store, &["classify", file]).stdout;
    for (role, piece, want) in expected {
        let r = j["roles"].as_array().unwrap().iter().find(|r| r["role"] == *role).unwrap_or_else(|| panic!("no role {role} in {j}"));
        let v = r["pieces"].as_array().unwrap().iter().find(|v| v["piece"] == *piece).unwrap_or_else(|| panic!("no {piece} under {role}"));
        match want {
            Expect::Fits => assert_eq!(v["fits"], true, "{piece} as ?{role}: {v}"),
            Expect::Fails(words) => {
                assert_eq!(v["fits"], false, "{piece} as ?{role}: {v}");
                let said = v["fails"]["words"].as_str().unwrap();
                for w in *words {
                    assert!(said.contains(w), "{piece} as ?{role}: {w:?} not in {said:?}");
                }
                assert!(text.contains(said), "the text does not say {said:?}:\n{text}");
            }
        }
    }
}

#[test]
fn classify_says_which_peg_fits_and_why_the_others_do_not() {
    check(
        "tests/fixtures/concepts/pins.robbie",
        &[
            ("p1", "Pin", Expect::Fits),
            ("p1", "Stout", Expect::Fails(&["its shaft (radius 10.4) does not fit loosely in the wheel Disc's bore (radius 10)", "too_big"])),
            ("p1", "Stubby", Expect::Fails(&["its shaft length 20 is not >= the wheel Disc's bore depth 12 + the base block Plinth's socket depth 15 (= 27)"])),
            ("p1", "Bare", Expect::Fails(&["its shaft has no stop"])),
            // the travel bound of the learned `applicable`: the disc would slide 33 mm
            ("p1", "Lanky", Expect::Fails(&["its shaft length 60 - the wheel Disc's bore depth 12 - the base block Plinth's socket depth 15 (= 33) is not <= revolute_max_travel 10"])),
            ("p1", "Plinth", Expect::Fails(&["it has no shaft"])),
            ("a", "Plinth", Expect::Fits),
            ("a", "Disc", Expect::Fails(&["it is the wheel Disc already"])),
            ("c", "Disc", Expect::Fits),
        ],
    );
}

#[test]
fn classify_tells_a_fitting_spindle_from_a_fat_a_long_a_short_and_a_wide_one() {
    // a world of other names and sizes; the goal (another name for the same joint) fixes the
    // bracket and the roller, so every failure is said against them, with the numbers
    check(
        "tests/fixtures/concepts/rollers.robbie",
        &[
            ("p1", "Spindle", Expect::Fits),
            ("p1", "Chunky", Expect::Fails(&["its axle (radius 7.6) does not fit loosely in the wheel Roller's eye (radius 8): the fit is snug"])),
            ("p1", "Pole", Expect::Fails(&["its axle length 45 - the wheel Roller's eye depth 10 - the base block Bracket's recess depth 10 (= 25) is not <= revolute_max_travel 10"])),
            ("p1", "Stub", Expect::Fails(&["its axle length 15 is not >= the wheel Roller's eye depth 10 + the base block Bracket's recess depth 10 (= 20)"])),
            // the negation of "no wider across some axis", not a double negative
            ("p1", "Wide", Expect::Fails(&["it is not graspable: Wide is wider than the gripper's opening across every horizontal axis of its own frame"])),
            ("p1", "Crate", Expect::Fails(&["it has no shaft"])),
            ("p1", "Roller", Expect::Fails(&["its shaft cylinder has no stop"])),
            ("a", "Bracket", Expect::Fits),
            ("a", "Roller", Expect::Fails(&["it is the wheel Roller already: one piece cannot play two roles"])),
            ("a", "Spindle", Expect::Fails(&["it has no hole (socket or bore)"])),
            ("a", "Crate", Expect::Fails(&["does not fit snugly in its recess (radius 7.5)"])),
            ("c", "Roller", Expect::Fits),
            ("c", "Bracket", Expect::Fails(&["it is the base block Bracket already"])),
            ("c", "Ring", Expect::Fails(&["does not fit loosely in its hub (radius 6)"])),
        ],
    );
}

/// A base whose socket is too shallow for the only peg fails on the peg's length, said of the
/// peg and its shaft: the relational concepts keep the other roles' pieces apart (the base's
/// has `?c != ?p1`), and a comparison missed by every binding is said of the one that misses it
/// by least (the stud's 28 mm stem, not its 5 mm cap). Regression: "the peg Disc's cylinder
/// length 10 ..." (the wheel taken as the peg), and for the wheel "the peg Stud's cap length 5".
#[test]
fn a_failure_is_said_of_distinct_pieces_and_the_closest_binding() {
    const SAID: &str = "the peg Stud's stem length 28 is not >= ";
    check(
        "tests/fixtures/short-stud.robbie",
        &[
            ("a", "Base", Expect::Fails(&[SAID, "the wheel Disc's eye depth 10 + its seat depth 19 (= 29)"])),
            ("c", "Disc", Expect::Fails(&[SAID, "its eye depth 10 + the base block Base's seat depth 19 (= 29)"])),
            ("p1", "Stud", Expect::Fails(&["its stem length 28 is not >= "])),
        ],
    );
    // every relational concept tells each pair of its piece roles apart
    let (_dir, store) = learned_store();
    for c in concepts_json(&store).iter().filter(|c| !c["of"].is_null()) {
        let def = c["definition"].as_str().unwrap();
        let args: Vec<&str> = c["args"].as_array().unwrap().iter().map(|a| a.as_str().unwrap()).collect();
        let pieces: Vec<&str> = ["a", "c", "p1"].into_iter().filter(|r| args.contains(r)).collect();
        assert_eq!(pieces.len(), 3, "{def}");
        for (i, x) in pieces.iter().enumerate() {
            for y in &pieces[i + 1..] {
                assert!(def.contains(&format!("?{x} != ?{y}")) || def.contains(&format!("?{y} != ?{x}")), "{} lacks ?{x} != ?{y}: {def}", c["name"]);
            }
        }
    }
}

#[test]
fn learning_says_which_concepts_it_learned_in_text_and_json() {
    let dir = scratch();
    let store = dir.path().join("store");
    let run = robbie_at(&store, &["learn", "facts/paper/fig4.robbie", "--json"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let j: Value = serde_json::from_str(&run.stdout).unwrap();
    let learned: Vec<Value> = j["concepts"].as_array().unwrap().clone();
    // the same concepts, in the same form, as `robbie concepts --json` lists afterwards
    assert_eq!(learned, concepts_json(&store));
    assert_eq!(learned.len(), 6, "{learned:?}");
    let text = robbie_at(&store, &["learn", "facts/paper/fig4.robbie"]).stdout;
    for line in ["#   ?a: BaseBlock, BaseBlockForWheelAndPegAssembly", "#   ?c: Wheel, WheelForWheelAndPegAssembly", "#   ?p1: Peg, PegForWheelAndPegAssembly"] {
        assert!(text.lines().any(|l| l == line), "{line:?} not in:\n{text}");
    }
}

/// Plan `goal` in `file` after learning the paper's example: the exit code, and fragments the
/// output (stdout and stderr) holds.
fn check_goals(file: &str, cases: &[(&str, i32, &[&str])]) {
    let (_dir, store) = learned_store();
    let mut failures = Vec::new();
    for (goal, code, words) in cases {
        let run = robbie_at(&store, &["plan", file, "--goal", goal]);
        let out = format!("{}{}", run.stdout, run.stderr);
        if run.code != *code {
            failures.push(format!("--goal {goal:?}: exit {} (want {code}):\n{out}", run.code));
        }
        for w in *words {
            if !out.contains(w) {
                failures.push(format!("--goal {goal:?}: {w:?} not in:\n{out}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn a_goal_with_a_concept_conjunct_binds_the_role_the_concept_was_learned_for() {
    check_goals(
        "tests/fixtures/concepts/rollers.robbie",
        &[
            // the goal alone: the planner picks the spindle that fits
            ("RollerOnBracket(Bracket, Roller)", 0, &["?p1 = Spindle", "verified"]),
            // a concept of the schema's peg role names the piece that plays it
            ("RollerOnBracket(Bracket, Roller), Peg(Spindle, ?s)", 0, &["?p1 = Spindle, ?f1 = axle", "verified"]),
            ("RollerOnBracket(Bracket, Roller), Peg(Spindle, axle)", 0, &["?p1 = Spindle", "verified"]),
            ("RollerOnBracket(Bracket, Roller), Peg(Pole, ?s)", 6, &["?p1 = Pole: (45 - 10) - 10 <= 10 does not hold (from shaft_length(Pole, axle, 45)"]),
            ("RollerOnBracket(Bracket, Roller), Peg(Chunky, ?s)", 6, &["?p1 = Chunky: shaft_fit(Chunky, axle, Roller, eye, loose) does not hold"]),
            // the relational concept over the goal's own pieces, the peg left open
            ("RollerOnBracket(Bracket, Roller), PegForWheelAndPegAssembly(?p, ?s, Bracket, Roller, ?h, ?g)", 0, &["?p1 = Spindle", "verified"]),
            // a goal concept the user defined with a concept (RollerOnSpindle, in the world's file)
            ("RollerOnSpindle(Bracket, Roller, Spindle)", 0, &["plan for RollerOnSpindle(Bracket, Roller, Spindle)", "?p1 = Spindle", "verified"]),
            ("RollerOnSpindle(Bracket, Roller, Stub)", 6, &["?p1 = Stub: 15 >= 10 + 10 does not hold"]),
            // a concept that ties no role of the goal's schema must hold of the world's pieces
            ("RollerOnBracket(Bracket, Roller), Wheel(Spindle, ?h)", 6, &["Wheel(Spindle, ?h) does not hold of this world's pieces: hole(Spindle, ?h) does not hold"]),
            // a concept alone: nothing to do when it holds, refused naming the condition when not
            ("Peg(Spindle, axle)", 0, &["0 command(s)"]),
            ("Peg(Wide, ?s)", 6, &["Peg(Wide, ?s) does not hold of this world's pieces: graspable(Wide) does not hold"]),
            // a mistyped piece is a usage error
            ("RollerOnBracket(Bracket, Roller), Peg(Spindel, ?s)", 2, &["did you mean `Spindle`"]),
        ],
    );
}

#[test]
fn a_goal_concept_defined_with_an_object_concept_is_explained_and_learned() {
    let (dir, store) = learned_store();
    // the paper's episode, its goal a concept of the user's that asks for a base block too
    let fig4 = std::fs::read_to_string(root().join("facts/paper/fig4.robbie")).unwrap();
    let text = fig4.replace("goal(WheelAndPegAssembly(A, C))", "goal(BlockedWheel(A, C))").replace("episode fig4 {", "episode blocked {")
        + "BlockedWheel(?a, ?c) := WheelAndPegAssembly(?a, ?c), BaseBlock(?a, ?h).\n";
    let file = dir.path().join("blocked.robbie");
    std::fs::write(&file, text).unwrap();
    let f = file.display().to_string();
    let x = robbie_at(&store, &["explain", &f, "--json"]);
    assert_eq!(x.code, 0, "{}", x.stderr);
    let j: Value = serde_json::from_str(&x.stdout).unwrap();
    assert_eq!(j["achieved"], true, "{j}");
    let plain = robbie_at(&store, &["learn", "facts/paper/fig4.robbie", "--json"]);
    let plain: Value = serde_json::from_str(&plain.stdout).unwrap();
    let run = robbie_at(&store, &["learn", &f, "--json"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let l: Value = serde_json::from_str(&run.stdout).unwrap();
    assert_eq!(l["goal"], "BlockedWheel(?a, ?c)");
    // the base block's conditions were regressed through the concept into the new schema
    let n = |v: &Value| v["constraints"].as_array().unwrap().len();
    assert!(n(&l) > n(&plain), "{} vs {}", l["constraints"], plain["constraints"]);
    let c = l["constraints"].as_array().unwrap();
    assert!(c.iter().filter(|x| x.as_str().unwrap().starts_with("hole_depth(?a, ")).count() >= 2, "{c:?}");
}

#[test]
fn renamed_concepts_round_trip_through_schemas_show_and_load_replace() {
    let (dir, store) = learned_store();
    let shown = robbie_at(&store, &["schemas", "show", "MakeWheelAndPegAssembly"]);
    assert_eq!(shown.code, 0);
    assert!(shown.stdout.contains("concept(?p1, Peg, PegForWheelAndPegAssembly)."), "{}", shown.stdout);
    // the user renames the peg concepts
    let renamed = shown.stdout.replace("concept(?p1, Peg,", "concept(?p1, Dowel,").replace("Peg(?p1, ?f1)", "Dowel(?p1, ?f1)").replace("PegForWheelAndPegAssembly", "DowelInAssembly");
    let file = dir.path().join("renamed.robbie");
    std::fs::write(&file, &renamed).unwrap();
    let f = file.display().to_string();
    let load = robbie_at(&store, &["load", "--replace", &f]);
    assert_eq!(load.code, 0, "{}", load.stderr);
    assert_eq!(robbie_at(&store, &["schemas", "show", "MakeWheelAndPegAssembly"]).stdout, renamed);
    let names: Vec<String> = concepts_json(&store).iter().map(|c| c["name"].as_str().unwrap().to_string()).collect();
    assert!(names.contains(&"Dowel".to_string()) && names.contains(&"DowelInAssembly".to_string()) && !names.contains(&"Peg".to_string()), "{names:?}");
    let run = robbie_at(&store, &["classify", "tests/fixtures/concepts/pins.robbie"]);
    assert!(run.stdout.contains("?p1 DowelInAssembly: Pin"), "{}", run.stdout);
    // the renamed concepts serve goals and queries under their new names
    let plan = robbie_at(&store, &["plan", "tests/fixtures/concepts/pins.robbie", "--goal", "WheelAndPegAssembly(Plinth, Disc), Dowel(Pin, ?s)"]);
    assert_eq!(plan.code, 0, "{}", plan.stderr);
    let plan = robbie_at(&store, &["plan", "tests/fixtures/concepts/pins.robbie", "--goal", "WheelAndPegAssembly(Plinth, Disc), Dowel(Stout, ?s)"]);
    assert_eq!(plan.code, 6, "{}", plan.stderr);
    // learning the same example again keeps the user's names: nothing new is stored
    let again = robbie_at(&store, &["learn", "facts/paper/fig4.robbie", "--json"]);
    assert_eq!(again.code, 0, "{}", again.stderr);
    let again: Value = serde_json::from_str(&again.stdout).unwrap();
    assert_eq!(again["new"], false);
    assert_eq!(again["text"].as_str().unwrap(), renamed);
    let names: Vec<&str> = again["concepts"].as_array().unwrap().iter().map(|c| c["name"].as_str().unwrap()).collect();
    assert!(names.contains(&"Dowel") && !names.contains(&"Peg"), "{names:?}");
    assert_eq!(robbie_at(&store, &["schemas", "--json"]).stdout.matches("MakeWheelAndPegAssembly").count(), 1);
    // a concept declared but not defined is refused at load, naming it
    let broken = renamed.replace("Dowel(?p1, ?f1) :=", "Peg(?p1, ?f1) :=");
    std::fs::write(&file, &broken).unwrap();
    let load = robbie_at(&store, &["load", "--replace", &f]);
    assert_eq!(load.code, 3, "{}", load.stderr);
    assert!(load.stderr.contains("Dowel"), "{}", load.stderr);
}

#[test]
fn concepts_are_definitions_queries_and_goal_tests_use() {
    let (dir, store) = learned_store();
    let q = dir.path().join("pegs.robbie");
    std::fs::write(&q, "episode(fig4).\n?- PegForWheelAndPegAssembly(?p, ?s, A, C, ?h, ?g).\n?- Peg(?p, ?s).\n").unwrap();
    let run = robbie_at(&store, &["query", &q.display().to_string(), "--json"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let j: Value = serde_json::from_str(&run.stdout).unwrap();
    let answers = |i: usize| -> Vec<String> { j["queries"][i]["answers"].as_array().unwrap().iter().map(|a| a["bindings"]["p"].to_string()).collect() };
    assert_eq!(answers(0), vec!["\"D\""]);
    assert!(answers(1).contains(&"\"D\"".to_string()));
    // the goal test of the planner and the analyzer sees them as it sees any definition
    let r = robbie::Robbie::open_wait(&store, std::time::Duration::from_secs(10)).unwrap();
    let text = std::fs::read_to_string(root().join("tests/fixtures/concepts/pins.robbie")).unwrap();
    let doc = robbie::Doc::parse("pins.robbie", &text).unwrap();
    let lib = r.library(Some(&doc)).unwrap();
    let ep = r.episode_of(&doc, "pins").unwrap();
    let model = robbie::Model::build(&ep.world).unwrap();
    let rules = robbie::goal_rules(&lib);
    let holds = |goal: &str| {
        let robbie::lang::ast::Term::Compound(pred, args, span) = robbie::lang::parse_term(goal, "goal").unwrap() else { panic!() };
        robbie::goal_holds(&rules, &ep.world, &model, &[], &robbie::lang::ast::Atom { pred, args, span }).unwrap()
    };
    assert!(holds("PegForWheelAndPegAssembly(Pin, shaft, Plinth, Disc, bore, socket)"));
    assert!(!holds("PegForWheelAndPegAssembly(Stout, shaft, Plinth, Disc, bore, socket)"));
}

/// Two demonstrations of one goal in different orders teach two schemata, stored side by side
/// (`MakeRingOnPost`, `MakeRingOnPost_2`): the second's concepts take names the first's do not
/// have, so neither's definitions change (regression: both defined `Anvil`, `Ring`, ..., which
/// merged them, and broke every explanation when their arities differed), and `learn` prints
/// the block under the name it is stored as (it printed `schema MakeRingOnPost`, which a
/// `load --replace` of the printed text would have put in place of the first).
#[test]
fn a_second_schema_for_a_goal_names_its_concepts_apart_and_is_printed_as_stored() {
    let dir = scratch();
    let store = dir.path().join("store");
    let first = robbie_at(&store, &["learn", "tests/fixtures/concepts/anvil-lid-first.robbie"]);
    assert_eq!(first.code, 0, "{}", first.stderr);
    let before = robbie_at(&store, &["schemas", "show", "MakeRingOnPost"]);
    let second = robbie_at(&store, &["learn", "tests/fixtures/concepts/anvil-stood-first.robbie"]);
    assert_eq!(second.code, 0, "{}", second.stderr);
    assert!(second.stdout.starts_with("# learned MakeRingOnPost_2 from episode anvil_stood_first"), "{}", second.stdout);
    assert!(second.stdout.contains("\nschema MakeRingOnPost_2 {"), "{}", second.stdout);
    let shown = robbie_at(&store, &["schemas", "show", "MakeRingOnPost_2"]);
    assert!(second.stdout.contains(shown.stdout.lines().next().unwrap()), "{}", shown.stdout);
    // the first schema and its concepts are as they were
    assert_eq!(robbie_at(&store, &["schemas", "show", "MakeRingOnPost"]).stdout, before.stdout);
    // no concept name is defined by both schemata
    let concepts = concepts_json(&store);
    let by = |schema: &str| -> Vec<String> { concepts.iter().filter(|c| c["schema"] == schema).map(|c| c["name"].as_str().unwrap().to_string()).collect() };
    let (a, b) = (by("MakeRingOnPost"), by("MakeRingOnPost_2"));
    assert_eq!(a.len(), 6, "{concepts:#?}");
    assert_eq!(b.len(), 6, "{concepts:#?}");
    assert!(a.iter().all(|n| !b.contains(n)), "{a:?} and {b:?}");
    // both episodes still explain, and the world plans
    for ep in ["anvil_lid_first", "anvil_stood_first"] {
        let x = robbie_at(&store, &["explain", ep]);
        assert_eq!(x.code, 0, "{ep}: {}", x.stderr);
    }
    let p = robbie_at(&store, &["plan", "tests/fixtures/concepts/anvil-lid-first.robbie", "--episode", "anvil_lid_first"]);
    assert_eq!(p.code, 0, "{}", p.stderr);
}

/// A piece too wide for the gripper is said to be wider across every horizontal axis (the
/// negation of graspable's "no wider ... across some axis"), never "not so: .. no wider ..";
/// for the role the goal fixes it at and for the others alike.
#[test]
fn a_piece_too_wide_to_grasp_is_said_to_be_wider_across_every_axis() {
    let (_dir, store) = learned_store();
    let run = robbie_at(&store, &["classify", "tests/fixtures/wide-rim.robbie"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let rim: Vec<&str> = run.stdout.lines().filter(|l| l.trim_start().starts_with("Rim ")).collect();
    assert_eq!(rim.len(), 3, "{}", run.stdout);
    for l in rim {
        assert!(l.contains("no: it is not graspable: Rim is wider than the gripper's opening across every horizontal axis of its own frame"), "{l}");
        assert!(!l.contains("not so") && !l.contains("no wider"), "{l}");
    }
}
