//! Wells side by side in one fixture (issue 16, N assemblies): a wheel needs room over its own well, not the whole of the fixture's top, so a jig takes a wheel in each of its wells; plans checked in the emulator, against its brute-force physics and the exhaustive oracle.

use robbie::lang::ast::{Atom, Term};
use robbie::{Budget, ExhaustiveConfig, Library, Merge, Plan, StopReason};

/// The world of `rel` with the schema learned from the paper's episode, and the conjunction
/// `WheelAndPegAssembly(base, c)` for each of `wheels` planned with that unit schema.
fn plan_wells(rel: &str, base: &str, wheels: &[&str]) -> (Plan, robbie::Episode, Library, Vec<Atom>) {
    let (_kb, ep, lib) = crate::plan::setup(rel);
    let goals: Vec<Atom> = wheels.iter().map(|c| Atom::new("WheelAndPegAssembly", vec![Term::sym(base), Term::sym(*c)])).collect();
    let p = {
        let unit: Vec<&robbie::Schema> = lib.schemata().iter().filter(|s| s.learned_from.is_some()).collect();
        assert_eq!(unit.len(), 1);
        let conj: Vec<(Atom, Vec<&robbie::Schema>)> = goals.iter().map(|g| (g.clone(), unit.clone())).collect();
        robbie::plan_all(&ep.world, &conj, &lib, Budget::default())
    };
    (p, ep, lib, goals)
}

/// The plan replays in a fresh emulator (nothing refused, no close on nothing), passes the
/// brute-force physical check, and every conjunct and the world's own goal hold at its end.
fn replays(ep: &robbie::Episode, lib: &Library, p: &Plan, goals: &[Atom]) -> Vec<robbie::lang::ast::Atom> {
    assert_eq!(p.stop, StopReason::Verified, "{:?}", p.stop);
    let cmds: Vec<robbie::Command> = p.commands.iter().map(|c| c.command.clone()).collect();
    let trace = robbie::simulate(&ep.world, &cmds).unwrap();
    for (i, s) in trace.steps.iter().enumerate() {
        assert!(!matches!(s.report.outcome, robbie::Outcome::Refused { .. } | robbie::Outcome::ClosedOnNothing { .. }), "command {} {}", i + 1, s.report);
    }
    crate::physics::physical(&ep.world, &cmds).unwrap_or_else(|e| panic!("{e}"));
    let model = robbie::Model::build(&ep.world).unwrap();
    let last = trace.steps.last().map(|s| s.facts.clone()).unwrap();
    let rules = robbie::goal_rules(lib);
    for g in goals.iter().chain(ep.goal.as_ref()) {
        assert!(robbie::goal_holds(&rules, &ep.world, &model, &last, g).unwrap(), "{g} does not hold at the end");
    }
    last
}

/// The exhaustive oracle's shortest plan for the world's own goal (all the wheels at once).
fn optimum(ep: &robbie::Episode, lib: &Library, nodes: usize) -> usize {
    let o = robbie::exhaustive_plan_with(&ep.world, ep.goal.as_ref().unwrap(), lib, ExhaustiveConfig { budget: Budget { nodes, ..Budget::default() }, merge: Merge::Fluents });
    assert_eq!(o.stop, StopReason::Verified, "{:?}", o.stop);
    assert_eq!(o.overcounted, 0);
    o.commands.unwrap().len()
}

/// The fluents after the first `n` commands of `p`.
fn fluents_after(ep: &robbie::Episode, lib: &Library, p: &Plan, n: usize) -> Vec<String> {
    let mut emu = robbie::Emulator::new(&ep.world).unwrap();
    for c in &p.commands[..n] {
        emu.step(&c.command);
    }
    let model = robbie::Model::build(&ep.world).unwrap();
    robbie::Fluents::new(lib, &ep.world, &model).of(&emu).iter().map(|f| f.to_string()).collect()
}

fn moved_aside(p: &Plan) -> Vec<&str> {
    p.commands.iter().filter(|c| c.reason.starts_with("MakeRoom(") || c.reason.starts_with("MoveAside(")).map(|c| c.reason.as_str()).collect()
}

#[test]
fn a_jig_with_two_wells_takes_a_rim_in_each() {
    let (p, ep, lib, goals) = plan_wells("tests/fixtures/wells/two-wells.robbie", "Jig", &["Rim1", "Rim2"]);
    replays(&ep, &lib, &p, &goals);
    // a stack and an insertion each (4 + 5), nothing moved aside
    assert_eq!(p.commands.len(), 18, "{:#?}", p.commands);
    assert!(moved_aside(&p).is_empty(), "{:#?}", moved_aside(&p));
    // (the exhaustive oracle does not finish here: 864 states in its 60 s with five pieces
    // and two assemblies; it is checked on one assembly beside a built one below)
    // after the first assembly the jig's top is not clear, but the other well has room
    let wells: Vec<&str> = ["fore", "aft"].into_iter().filter(|w| p.bindings.iter().any(|(r, v)| r.starts_with("f3") && v == w)).collect();
    assert_eq!(wells.len(), 2, "one rim in each well: {:?}", p.bindings);
    let first_well = &p.bindings.iter().find(|(r, _)| r == "f3#1").unwrap().1;
    let other_well = wells.iter().find(|w| **w != first_well).unwrap();
    let (first_rim, other_rim) = (&p.bindings.iter().find(|(r, _)| r == "c#1").unwrap().1, &p.bindings.iter().find(|(r, _)| r == "c#2").unwrap().1);
    let fl = fluents_after(&ep, &lib, &p, 9);
    assert!(!fl.contains(&"clear(Jig)".to_string()), "{fl:?}");
    assert!(fl.contains(&format!("room(Jig, {other_well}, {other_rim}, bore)")), "{fl:?}");
    assert!(!fl.contains(&format!("room(Jig, {first_well}, {other_rim}, bore)")), "{fl:?}");
    assert!(fl.contains(&format!("in_way({first_rim}, Jig, {first_well}, {other_rim}, bore)")), "{fl:?}");
    // never longer than one after the other
    let unit: Vec<&robbie::Schema> = lib.schemata().iter().filter(|s| s.learned_from.is_some()).collect();
    let conj: Vec<(Atom, Vec<&robbie::Schema>)> = goals.iter().map(|g| (g.clone(), unit.clone())).collect();
    let seq = robbie::plan_sequential(&ep.world, &conj, &lib, Budget::default());
    assert_eq!(seq.stop, StopReason::Verified, "{:?}", seq.stop);
    assert!(p.commands.len() <= seq.commands.len());
}

#[test]
fn only_the_block_where_a_rim_would_stand_is_moved_aside() {
    let (kb, ep, lib) = crate::plan::setup("tests/fixtures/wells/crowded-jig.robbie");
    let p = crate::plan::plan_world(&kb, &ep, &lib);
    let goal = ep.goal.clone().unwrap();
    let last = replays(&ep, &lib, &p, std::slice::from_ref(&goal));
    // Tab (beside the aft well's mouth, inside a rim's reach) goes; Chip (at the far end) and
    // the rim built into the fore well stay
    let aside = moved_aside(&p);
    assert_eq!(aside.len(), 4, "{aside:#?}");
    assert!(aside.iter().all(|r| r.starts_with("MakeRoom(Tab, Jig, aft, Rim2, bore, ")), "{aside:#?}");
    let pose = |facts: &[Atom], piece: &str| facts.iter().find(|a| a.pred == "pose" && a.args[1].to_string() == piece).map(|a| a.args[2].to_string());
    let start = robbie::simulate(&ep.world, &[]).unwrap().initial;
    for piece in ["Chip", "Rim1", "Pin1"] {
        assert_eq!(pose(&last, piece), pose(&start, piece), "{piece} moved");
    }
    assert_eq!(p.commands.len(), 4 + 9, "{:#?}", p.commands);
    assert_eq!(p.commands.len(), optimum(&ep, &lib, 20_000));
}

#[test]
fn three_wells_of_three_sizes_each_take_the_pin_that_fits() {
    let (p, ep, lib, goals) = plan_wells("tests/fixtures/wells/three-wells.robbie", "Rack", &["Dl", "Ds", "Dm"]);
    replays(&ep, &lib, &p, &goals);
    assert_eq!(p.commands.len(), 27, "{:#?}", p.commands);
    assert!(moved_aside(&p).is_empty());
    // the only way the sizes allow: the small disc on the small pin in the small well, ...
    let b = |r: &str| p.bindings.iter().find(|(k, _)| k == r).map(|(_, v)| v.clone()).unwrap();
    let mut got: Vec<(String, String, String)> = (1..=3).map(|i| (b(&format!("c#{i}")), b(&format!("p1#{i}")), b(&format!("f3#{i}")))).collect();
    got.sort();
    let want = [("Dl", "Pl", "large"), ("Dm", "Pm", "middle"), ("Ds", "Ps", "small")].map(|(a, b, c)| (a.to_string(), b.to_string(), c.to_string()));
    assert_eq!(got, want.to_vec());
}

/// A single goal beside an assembly built from the start: the rim goes into the free well at
/// the optimum (Fast Downward's optimum on the export is the same: tests/pddl.rs).
#[test]
fn with_one_well_taken_the_rim_goes_into_the_other() {
    let (kb, ep, lib) = crate::plan::setup("tests/fixtures/wells/one-well-taken.robbie");
    let p = crate::plan::plan_world(&kb, &ep, &lib);
    let goal = ep.goal.clone().unwrap();
    replays(&ep, &lib, &p, std::slice::from_ref(&goal));
    assert_eq!(p.commands.len(), 9, "{:#?}", p.commands);
    assert!(p.bindings.iter().any(|(r, v)| r == "f3" && v == "aft"), "{:?}", p.bindings);
    assert_eq!(p.commands.len(), optimum(&ep, &lib, 20_000));
}
