//! The hierarchical planner over the library: a task schema written only in a fixture, a subgoal naming no schema, the generators on their own, clutter at any depth (stacking aside when the table is full).

use crate::support::*;
use robbie::{Budget, Doc, Library, Plan, StopReason};

/// The plan's commands replay in a fresh emulator and the goal holds at the end.
fn replays(ep: &robbie::Episode, lib: &Library, plan: &Plan) {
    let cmds: Vec<robbie::Command> = plan.commands.iter().map(|c| c.command.clone()).collect();
    let trace = robbie::simulate(&ep.world, &cmds).unwrap();
    for (i, s) in trace.steps.iter().enumerate() {
        assert!(!matches!(s.report.outcome, robbie::Outcome::Refused { .. } | robbie::Outcome::ClosedOnNothing { .. }), "command {} {}", i + 1, s.report);
    }
    let model = robbie::Model::build(&ep.world).unwrap();
    let last = trace.steps.last().map(|s| s.facts.clone()).unwrap_or(trace.initial.clone());
    assert!(robbie::goal_holds(&robbie::goal_rules(lib), &ep.world, &model, &last, ep.goal.as_ref().unwrap()).unwrap());
}

/// Plan an episode's goal with the library's schemata that achieve its concept.
fn plan_with(lib: &Library, ep: &robbie::Episode, budget: Budget) -> Plan {
    let goal = ep.goal.clone().unwrap();
    let schemata: Vec<&robbie::Schema> = lib.schemata().iter().filter(|s| s.goal_concept().as_deref() == Some(goal.pred.as_str())).collect();
    robbie::plan(&ep.world, &goal, lib, &schemata, budget)
}

#[test]
fn a_task_schema_written_only_in_a_fixture_is_retrieved_and_planned() {
    let kb = memory_store(&["tests/fixtures/tower.robbie"]);
    let lib = library(&kb);
    assert!(lib.schema("BuildTower").is_some());
    let ep = kb.episode("towerworld").unwrap().unwrap();
    let p = plan_with(&lib, &ep, Budget::default());
    assert_eq!(p.stop, StopReason::Verified, "{p:#?}");
    replays(&ep, &lib, &p);
    // the top block comes off the bottom one before the middle one goes there
    assert!(p.commands[0].reason.contains("MoveAside(Top, Bottom"), "{:#?}", p.commands);
    // the oracle knows no BuildTower: it stacks with the library's generators alone
    assert_eq!(p.commands.len(), crate::plan::optimum(&ep, &lib, robbie::Merge::Exact, 300), "{p:#?}");
}

/// The schema learned from the paper's training episode, as text.
fn learned_text() -> (robbie::Kb, String) {
    let kb = memory_store(&["facts/paper/fig4.robbie", "facts/paper/fig6.robbie"]);
    let lib = library(&kb);
    let ep = kb.episode("fig4").unwrap().unwrap();
    let x = robbie::explain(&ep, &lib, robbie::ExplainConfig::default()).unwrap();
    (kb, robbie::generalize(&x, &ep, &lib).unwrap().text)
}

#[test]
fn a_subgoal_naming_a_schema_that_does_not_exist_is_an_error_naming_it() {
    let (kb, text) = learned_text();
    assert!(text.contains("OrientFeatureUp(?a, ?f3)"), "{text}");
    let edited = text.replace("OrientFeatureUp(?a, ?f3)", "Nonsense(?a)");
    let doc = Doc::parse("edited.robbie", &edited).unwrap();
    let base = library(&kb);
    let mut schemata: Vec<robbie::Schema> = base.schemata().to_vec();
    let s = robbie::Library::from_docs(&[&doc]).unwrap().schemata()[0].clone();
    schemata.push(s.clone());
    let lib = Library::new(schemata, base.clauses().to_vec());
    let ep = kb.episode("fig6").unwrap().unwrap();
    let p = robbie::plan(&ep.world, ep.goal.as_ref().unwrap(), &lib, &[&s], Budget::default());
    let StopReason::Refused(why) = &p.stop else { panic!("{p:#?}") };
    assert!(why.contains("Nonsense") && why.contains("not in the library"), "{why}");
    assert!(p.commands.is_empty());
}

/// Each generator on its own: run from a fixture world, its commands replay, and the effects
/// of the schema that names it (bound to the call's arguments) hold afterwards.
#[test]
fn every_generator_certifies_the_effects_of_the_schemata_naming_it() {
    let kb = memory_store(&["facts/paper/fig6.robbie", "tests/fixtures/tower.robbie"]);
    let lib = library(&kb);
    // (world, schema, role values)
    let cases: &[(&str, &str, &[&str])] = &[
        ("towerworld", "MoveAside", &["Top", "Bottom", "table"]),
        ("towerworld", "Stack", &["Middle", "Top"]),
        ("fig6", "MoveAside", &["D", "C", "table"]),
    ];
    let mut named = std::collections::BTreeSet::new();
    for (w, sname, vals) in cases {
        let ep = kb.episode(w).unwrap().unwrap();
        let s = lib.schema(sname).unwrap();
        let by = s.by.clone().unwrap_or_else(|| panic!("{sname} names no generator"));
        let env: std::collections::HashMap<String, robbie::lang::ast::Term> = s.roles.iter().zip(vals.iter()).map(|(r, v)| (r.clone(), robbie::lang::ast::Term::sym(*v))).collect();
        let call = robbie::lang::term::substitute(&by, &env);
        named.insert(call.to_string().split('(').next().unwrap().to_string());
        let mut emu = robbie::Emulator::new(&ep.world).unwrap();
        let ops = robbie::Operators::new(&ep.world);
        let cmds = robbie::generate(&ops, &emu, &ep.world, &call).unwrap_or_else(|e| panic!("{call}: {e}"));
        let stop = cmds.iter().position(|c| matches!(c, robbie::Command::Translate { .. }));
        robbie::run_commands(&mut emu, &cmds, stop).unwrap();
        let model = robbie::Model::build(&ep.world).unwrap();
        let facts: Vec<String> = robbie::Fluents::new(&lib, &ep.world, &model).of(&emu).iter().map(|f| f.to_string()).collect();
        for e in &s.effects {
            let f = robbie::lang::term::substitute(e, &env).to_string();
            assert!(facts.contains(&f), "{call}: {f} does not hold; {facts:?}");
        }
    }
    assert!(named.len() >= 2);
    // an unknown generator and a wrong arity are refused naming them
    let ep = kb.episode("fig6").unwrap().unwrap();
    let emu = robbie::Emulator::new(&ep.world).unwrap();
    let ops = robbie::Operators::new(&ep.world);
    let bad = robbie::lang::ast::Term::app("levitate", vec![robbie::lang::ast::Term::sym("A")]);
    assert!(matches!(robbie::generate(&ops, &emu, &ep.world, &bad), Err(robbie::GenError::Unknown(n)) if n == "levitate"));
    let short = robbie::lang::ast::Term::app("move_aside", vec![]);
    assert!(matches!(robbie::generate(&ops, &emu, &ep.world, &short), Err(robbie::GenError::Arity { .. })));
    // every by(..) of the built-in library names a known generator with the right arity
    for s in lib.schemata() {
        if let Some(robbie::lang::ast::Term::Compound(g, a, _)) = &s.by {
            let known = robbie::GENERATORS.iter().find(|k| k.0 == g).unwrap_or_else(|| panic!("{} names {g}", s.id));
            assert_eq!(known.1.len(), a.len(), "{}", s.id);
        }
    }
}

/// A world of the paper's shapes with `n` extra blocks: `deep` on the base, `deep` on the
/// wheel, the rest in towers of `h` over a grid of the table.
fn clutter_world(n: usize, deep: usize, h: usize) -> String {
    let mut t = String::from(
        "shape(base_block, difference(block(60, 60, 40), named(socket, at(cylinder(10, 24), pose([0, 0, 12]))))).\n\
         shape(wheel, difference(cylinder(40, 20), named(bore, cylinder(12, 24)))).\n\
         shape(peg, union(named(shaft, at(cylinder(10, 45), pose([0, 0, 22.5]))), named(head, at(cylinder(18, 10), pose([0, 0, 50]))))).\n\
         WheelAndPegAssembly(?a, ?c) := RevoluteJoint(?a, ?c).\n\
         episode clutter {\n  piece(Base, base_block).\n  piece(Wheel, wheel).\n  piece(Peg, peg).\n\
         place(Base, pose([-200, -200, 20])).\n  place(Wheel, pose([200, -200, 10])).\n  place(Peg, pose([0, -200, 0])).\n",
    );
    let mut k = 0;
    let mut block = |t: &mut String, x: f64, y: f64, z: f64| {
        k += 1;
        t.push_str(&format!("  piece(X{k}, block(40, 40, 20)).\n  place(X{k}, pose([{x}, {y}, {z}])).\n"));
    };
    for i in 0..deep.min(n) {
        block(&mut t, -200.0, -200.0, 50.0 + 20.0 * i as f64);
    }
    for i in 0..deep.min(n.saturating_sub(deep)) {
        block(&mut t, 200.0, -200.0, 30.0 + 20.0 * i as f64);
    }
    let mut left = n.saturating_sub(2 * deep);
    'grid: for gy in 0..5 {
        for gx in 0..6 {
            let (x, y) = (-250.0 + 100.0 * gx as f64, 250.0 - 100.0 * gy as f64);
            if y < -100.0 {
                continue;
            }
            for j in 0..h {
                if left == 0 {
                    break 'grid;
                }
                block(&mut t, x, y, 10.0 + 20.0 * j as f64);
                left -= 1;
            }
        }
    }
    assert_eq!(left, 0, "the grid holds too few towers");
    t.push_str("  goal(WheelAndPegAssembly(Base, Wheel)).\n}\n");
    t
}

pub(crate) fn clutter_plan(n: usize, deep: usize, h: usize) -> (Plan, robbie::Episode, Library) {
    let kb = memory_store(&["facts/paper/fig4.robbie"]);
    let lib = library(&kb);
    let ep = kb.episode("fig4").unwrap().unwrap();
    let x = robbie::explain(&ep, &lib, robbie::ExplainConfig::default()).unwrap();
    kb.store_learned(&robbie::generalize(&x, &ep, &lib).unwrap()).unwrap();
    kb.load(&[Doc::parse("clutter.robbie", &clutter_world(n, deep, h)).unwrap()], false).unwrap();
    let ep = kb.episode("clutter").unwrap().unwrap();
    let lib = library(&kb);
    let p = plan_with(&lib, &ep, Budget { nodes: 100_000, ..Budget::default() });
    (p, ep, lib)
}

#[test]
fn a_needed_piece_under_more_than_seven_others_is_dug_out() {
    let (p, ep, lib) = clutter_plan(20, 9, 2);
    assert_eq!(p.stop, StopReason::Verified, "{:?}", p.stop);
    replays(&ep, &lib, &p);
    // each of the 18 blocks over the base and the wheel is moved once (pick and place: 4
    // commands), then one stack and one insertion
    assert!(p.commands.len() <= 18 * 4 + 4 + 5, "{} commands", p.commands.len());
}

#[test]
fn fifty_extra_blocks_plan_and_verify() {
    let (p, ep, lib) = clutter_plan(50, 5, 2);
    assert_eq!(p.stop, StopReason::Verified, "{:?}", p.stop);
    replays(&ep, &lib, &p);
    assert!(p.commands.len() <= 10 * 4 + 4 + 5, "{} commands", p.commands.len());
}

/// `n` wheel-and-peg assemblies of other names and sizes, spread over the table; `only`
/// keeps just assembly `only` (to plan it alone).
fn assemblies_world(n: usize, only: Option<usize>) -> String {
    let mut t = String::from(
        "shape(hub, difference(block(56, 56, 36), named(socket, at(cylinder(9, 22), pose([0, 0, 11]))))).\n\
         shape(disc, difference(cylinder(34, 16), named(bore, cylinder(11, 22)))).\n\
         shape(pin, union(named(shaft, at(cylinder(9, 40), pose([0, 0, 20]))), named(head, at(cylinder(16, 8), pose([0, 0, 44]))))).\n\
         Spins(?a, ?c) := RevoluteJoint(?a, ?c).\n\
         episode many {\n",
    );
    let mut goals = Vec::new();
    for i in 0..n {
        if only.is_some_and(|o| o != i) {
            continue;
        }
        let y = -220.0 + 150.0 * i as f64;
        t.push_str(&format!(
            "  piece(Hub{i}, hub).\n  piece(Disc{i}, disc).\n  piece(Pin{i}, pin).\n\
             place(Hub{i}, pose([-180, {y}, 18])).\n  place(Disc{i}, pose([0, {y}, 8])).\n  place(Pin{i}, pose([180, {y}, 0])).\n"
        ));
        goals.push(format!("Spins(Hub{i}, Disc{i})"));
    }
    t.push_str(&format!("  goal({}).\n}}\n", goals[0]));
    t
}

fn plan_assemblies(n: usize, only: Option<usize>) -> (Plan, robbie::Episode, Library, Vec<robbie::lang::ast::Atom>) {
    let kb = memory_store(&["facts/paper/fig4.robbie"]);
    let lib = library(&kb);
    let ep = kb.episode("fig4").unwrap().unwrap();
    let x = robbie::explain(&ep, &lib, robbie::ExplainConfig::default()).unwrap();
    kb.store_learned(&robbie::generalize(&x, &ep, &lib).unwrap()).unwrap();
    kb.load(&[Doc::parse("many.robbie", &assemblies_world(n, only)).unwrap()], false).unwrap();
    let ep = kb.episode("many").unwrap().unwrap();
    let lib = library(&kb);
    // the unit schema: the one learned from the paper's single assembly
    let unit: Vec<&robbie::Schema> = lib.schemata().iter().filter(|s| s.learned_from.is_some()).collect();
    assert_eq!(unit.len(), 1);
    let goals: Vec<robbie::lang::ast::Atom> = (0..n)
        .filter(|i| only.is_none_or(|o| o == *i))
        .map(|i| robbie::lang::ast::Atom::new("Spins", vec![robbie::lang::ast::Term::sym(format!("Hub{i}")), robbie::lang::ast::Term::sym(format!("Disc{i}"))]))
        .collect();
    // the learned schema achieves WheelAndPegAssembly(?a, ?c); Spins has the same definition:
    // each conjunct is planned as that goal, and Spins is checked after a replay
    let as_unit: Vec<(robbie::lang::ast::Atom, Vec<&robbie::Schema>)> =
        goals.iter().map(|g| (robbie::lang::ast::Atom::new("WheelAndPegAssembly", g.args.clone()), unit.clone())).collect();
    let p = robbie::plan_all(&ep.world, &as_unit, &lib, Budget::default());
    (p, ep, lib, goals)
}

fn check_assemblies(n: usize) {
    let (p, ep, lib, goals) = plan_assemblies(n, None);
    assert_eq!(p.stop, StopReason::Verified, "{:?}", p.stop);
    // every conjunct holds after a replay in a fresh emulator
    let cmds: Vec<robbie::Command> = p.commands.iter().map(|c| c.command.clone()).collect();
    let trace = robbie::simulate(&ep.world, &cmds).unwrap();
    let model = robbie::Model::build(&ep.world).unwrap();
    let last = trace.steps.last().map(|s| s.facts.clone()).unwrap();
    for g in &goals {
        assert!(robbie::goal_holds(&robbie::goal_rules(&lib), &ep.world, &model, &last, g).unwrap(), "{g}");
    }
    // distinct pieces for the pegs
    let pegs: std::collections::BTreeSet<&str> = p.bindings.iter().filter(|(r, _)| r.starts_with("p1")).map(|(_, v)| v.as_str()).collect();
    assert_eq!(pegs.len(), n, "{:?}", p.bindings);
    // never longer than doing them one after the other, each alone
    let alone: usize = (0..n).map(|i| plan_assemblies(n, Some(i)).0.commands.len()).sum();
    assert!(p.commands.len() <= alone, "{} against {alone} one after the other", p.commands.len());
    // nor than one after the other from the state each leaves
    let seq = plan_one_after_the_other(&ep, &lib, n);
    assert_eq!(seq.stop, StopReason::Verified, "{:?}", seq.stop);
    assert!(p.commands.len() <= seq.commands.len(), "{} against {} one after the other", p.commands.len(), seq.commands.len());
}

/// The conjunction `Spins(Hub{i}, Disc{i})` for i < n, each planned as the unit schema's goal
/// and one conjunct after the other (`plan_sequential`).
fn plan_one_after_the_other(ep: &robbie::Episode, lib: &Library, n: usize) -> Plan {
    let unit: Vec<&robbie::Schema> = lib.schemata().iter().filter(|s| s.learned_from.is_some()).collect();
    let conj: Vec<(robbie::lang::ast::Atom, Vec<&robbie::Schema>)> = (0..n)
        .map(|i| (robbie::lang::ast::Atom::new("WheelAndPegAssembly", vec![robbie::lang::ast::Term::sym(format!("Hub{i}")), robbie::lang::ast::Term::sym(format!("Disc{i}"))]), unit.clone()))
        .collect();
    robbie::plan_sequential(&ep.world, &conj, lib, Budget::default())
}

/// `n` assemblies in a chain across the table: disc i+1 lies on hub i, so done in the goal's
/// order every hub but the last is first cleared by moving a disc aside (4 commands more each);
/// stacking the last disc first uncovers the hub before it, and so on down the chain. Other
/// names' order: the conjunction asks for assembly 0 first.
fn chain_world(n: usize) -> String {
    let mut t = String::from(
        "shape(hub, difference(block(64, 64, 36), named(socket, at(cylinder(9, 22), pose([0, 0, 11]))))).\n\
         shape(disc, difference(cylinder(30, 16), named(bore, cylinder(11, 22)))).\n\
         shape(pin, union(named(shaft, at(cylinder(9, 40), pose([0, 0, 20]))), named(head, at(cylinder(16, 8), pose([0, 0, 44]))))).\n\
         episode chain {\n",
    );
    for i in 0..n {
        let x = -200.0 + 170.0 * i as f64;
        t.push_str(&format!("  piece(Hub{i}, hub).\n  piece(Disc{i}, disc).\n  piece(Pin{i}, pin).\n  place(Hub{i}, pose([{x}, -120, 18])).\n  place(Pin{i}, pose([{x}, 150, 0])).\n"));
        if i == 0 {
            t.push_str("  place(Disc0, pose([-200, 20, 8])).\n");
        } else {
            // on the hub before it
            t.push_str(&format!("  place(Disc{i}, pose([{}, -120, 44])).\n", x - 170.0));
        }
    }
    t.push_str("  goal(WheelAndPegAssembly(Hub0, Disc0)).\n}\n");
    t
}

fn check_chain(n: usize) {
    let kb = memory_store(&["facts/paper/fig4.robbie"]);
    let lib = library(&kb);
    let train = kb.episode("fig4").unwrap().unwrap();
    let x = robbie::explain(&train, &lib, robbie::ExplainConfig::default()).unwrap();
    kb.store_learned(&robbie::generalize(&x, &train, &lib).unwrap()).unwrap();
    kb.load(&[Doc::parse("chain.robbie", &chain_world(n)).unwrap()], false).unwrap();
    let ep = kb.episode("chain").unwrap().unwrap();
    let lib = library(&kb);
    let unit: Vec<&robbie::Schema> = lib.schemata().iter().filter(|s| s.learned_from.is_some()).collect();
    let goals: Vec<robbie::lang::ast::Atom> =
        (0..n).map(|i| robbie::lang::ast::Atom::new("WheelAndPegAssembly", vec![robbie::lang::ast::Term::sym(format!("Hub{i}")), robbie::lang::ast::Term::sym(format!("Disc{i}"))])).collect();
    let conj: Vec<(robbie::lang::ast::Atom, Vec<&robbie::Schema>)> = goals.iter().map(|g| (g.clone(), unit.clone())).collect();
    let p = robbie::plan_all(&ep.world, &conj, &lib, Budget::default());
    assert_eq!(p.stop, StopReason::Verified, "{:?}", p.stop);
    let seq = robbie::plan_sequential(&ep.world, &conj, &lib, Budget::default());
    assert_eq!(seq.stop, StopReason::Verified, "{:?}", seq.stop);
    // every conjunct holds after a replay in a fresh emulator
    let cmds: Vec<robbie::Command> = p.commands.iter().map(|c| c.command.clone()).collect();
    let trace = robbie::simulate(&ep.world, &cmds).unwrap();
    for s in &trace.steps {
        assert!(!matches!(s.report.outcome, robbie::Outcome::Refused { .. } | robbie::Outcome::ClosedOnNothing { .. }), "{}", s.report);
    }
    let model = robbie::Model::build(&ep.world).unwrap();
    let last = trace.steps.last().map(|s| s.facts.clone()).unwrap();
    for g in &goals {
        assert!(robbie::goal_holds(&robbie::goal_rules(&lib), &ep.world, &model, &last, g).unwrap(), "{g}");
    }
    // one after the other moves n - 1 discs aside; the interleaved plan none
    // (a disc on a hub is moved aside to make room over its socket: MakeRoom)
    let aside = |p: &Plan| p.commands.iter().filter(|c| c.reason.starts_with("MoveAside(") || c.reason.starts_with("MakeRoom(")).count();
    assert!(aside(&seq) > 0, "{:#?}", seq.commands);
    assert_eq!(aside(&p), 0, "{:#?}", p.commands);
    assert!(p.commands.len() < seq.commands.len(), "{} interleaved against {} one after the other", p.commands.len(), seq.commands.len());
}

#[test]
fn two_assemblies_in_a_chain_interleave_shorter_than_one_after_the_other() {
    check_chain(2);
}

#[test]
fn three_assemblies_in_a_chain_interleave_shorter_than_one_after_the_other() {
    check_chain(3);
}

#[test]
fn two_assemblies_with_the_single_assembly_schema_applied_twice() {
    check_assemblies(2);
}

#[test]
fn three_assemblies_with_the_single_assembly_schema_applied_three_times() {
    check_assemblies(3);
}

#[test]
fn a_hundred_extra_blocks_plan_and_verify() {
    // ten over the base, ten over the wheel, eighty in towers of four over the table
    let (p, ep, lib) = clutter_plan(100, 10, 4);
    assert_eq!(p.stop, StopReason::Verified, "{:?}", p.stop);
    replays(&ep, &lib, &p);
    assert!(p.commands.len() <= 20 * 4 + 4 + 5, "{} commands", p.commands.len());
}

/// Fifty blocks over the base and fifty over the wheel, nothing else: the table fills before
/// the towers are gone, and the rest are stacked on blocks already put aside, never on the
/// base or the wheel once cleared (each block moved once).
#[test]
fn a_hundred_blocks_fifty_deep_over_each_needed_piece_plan_and_verify() {
    let (p, ep, lib) = clutter_plan(100, 50, 0);
    assert_eq!(p.stop, StopReason::Verified, "{:?}", p.stop);
    replays(&ep, &lib, &p);
    assert_eq!(p.commands.len(), 100 * 4 + 4 + 5, "{} commands", p.commands.len());
}

/// Where the exhaustive planner can still run (it stacks any clear piece on any other, so its
/// states grow fast with the blocks: three extra blocks take it about 1,500 nodes, four more
/// than 10,000): blocks over the base, and over both the base and the wheel, cost the
/// oracle's optimum.
#[test]
fn with_blocks_stacked_over_the_needed_pieces_the_plan_is_the_exhaustive_optimum() {
    for (n, deep) in [(2, 2), (2, 1), (3, 2)] {
        let (p, ep, lib) = clutter_plan(n, deep, 0);
        assert_eq!(p.stop, StopReason::Verified, "{:?}", p.stop);
        assert_eq!(p.commands.len(), crate::plan::optimum(&ep, &lib, robbie::Merge::Fluents, 3_000), "{n} blocks, {deep} deep: {p:#?}");
    }
}

/// A table with no room left for the cap (a block of `cap` mm square) that covers the socle:
/// the cap can only go on top of a clear piece, and the generator's first choice is the clear
/// piece nearest its size (like on like), later ones the next nearest.
fn crowded_table_world(cap: u32, x_max: u32) -> String {
    format!(
        "shape(socle, difference(block(56, 56, 36), named(socket, at(cylinder(9, 22), pose([0, 0, 11]))))).\n\
         shape(ring, difference(cylinder(34, 16), named(bore, cylinder(11, 22)))).\n\
         shape(spike, union(named(shaft, at(cylinder(9, 40), pose([0, 0, 20]))), named(head, at(cylinder(16, 8), pose([0, 0, 44]))))).\n\
         Turns(?a, ?c) := RevoluteJoint(?a, ?c).\n\
         episode crowded {{\n  table(-150, {x_max}, -45, 45).\n\
           piece(Socle, socle).\n  piece(Ring, ring).\n  piece(Spike, spike).\n\
           piece(Cap, block({cap}, {cap}, 16)).\n  piece(Tray, block(50, 50, 20)).\n\
           place(Socle, pose([-115, 0, 18])).\n  place(Cap, pose([-115, 0, 44])).\n  place(Spike, pose([-60, 0, 0])).\n\
           place(Tray, pose([-5, 0, 10])).\n  place(Ring, pose([65, 0, 8])).\n\
           goal(Turns(Socle, Ring)).\n}}\n"
    )
}

/// A generator's later sample is a branch of the search, taken when a later step needs what
/// the first sample undid. A 64 mm cap first goes onto the ring (nearest its size), which is
/// stacked next: with that sample only the planner refuses ("clear(Ring) undone again by
/// later subgoals"). A 34 mm cap first goes onto the spike, which is inserted last: with that
/// sample only the plan moves the cap twice (17 commands). Either way the planner goes back
/// and puts the cap on the tray, moving it once, and the plan is the exhaustive optimum
/// (which branches on the same samples), exact or with the states merged by their fluents.
#[test]
fn a_later_sample_of_a_generator_is_taken_when_the_first_is_in_the_way() {
    for (cap, x_max, first) in [(64, 150, ["on(Cap, Ring)", "on(Cap, Tray)", "on(Cap, Spike)"]), (34, 110, ["on(Cap, Spike)", "on(Cap, Tray)", "on(Cap, Ring)"])] {
        let kb = memory_store(&["facts/paper/fig4.robbie"]);
        let lib = library(&kb);
        let ep = kb.episode("fig4").unwrap().unwrap();
        let x = robbie::explain(&ep, &lib, robbie::ExplainConfig::default()).unwrap();
        kb.store_learned(&robbie::generalize(&x, &ep, &lib).unwrap()).unwrap();
        kb.load(&[Doc::parse("crowded.robbie", &crowded_table_world(cap, x_max)).unwrap()], false).unwrap();
        let ep = kb.episode("crowded").unwrap().unwrap();
        let lib = library(&kb);
        // the generator's samples from the start: no free spot on the table, so tops
        let ops = robbie::Operators::new(&ep.world);
        let emu = robbie::Emulator::new(&ep.world).unwrap();
        let call = robbie::lang::ast::Term::app("move_aside", vec![robbie::lang::ast::Term::sym("Cap")]);
        let runs = robbie::generate_samples(&ops, &emu, &ep.world, &call).unwrap();
        let model = robbie::Model::build(&ep.world).unwrap();
        let derive = robbie::Fluents::new(&lib, &ep.world, &model);
        let on: Vec<String> = runs.iter().flat_map(|(_, end)| derive.of(end).iter().map(|f| f.to_string()).filter(|f| f.starts_with("on(Cap,")).collect::<Vec<_>>()).collect();
        assert_eq!(on, first, "cap {cap}");
        assert_eq!(robbie::generate(&ops, &emu, &ep.world, &call).unwrap(), runs[0].0, "the first sample is the generator's");
        let goal = robbie::lang::ast::Atom::new("WheelAndPegAssembly", ep.goal.as_ref().unwrap().args.clone());
        let schemata: Vec<&robbie::Schema> = lib.schemata().iter().filter(|s| s.learned_from.is_some()).collect();
        let p = robbie::plan(&ep.world, &goal, &lib, &schemata, Budget::default());
        assert_eq!(p.stop, StopReason::Verified, "cap {cap}: {:?}", p.stop);
        replays(&ep, &lib, &p);
        // the cap moved once, onto the tray (4), the ring stacked (4), the spike inserted (5)
        let cmds: Vec<robbie::Command> = p.commands.iter().map(|c| c.command.clone()).collect();
        let mut emu = robbie::Emulator::new(&ep.world).unwrap();
        robbie::run_commands(&mut emu, &cmds[..4], None).unwrap();
        assert!(derive.of(&emu).iter().any(|f| f.to_string() == "on(Cap, Tray)"), "cap {cap}: {:#?}", p.commands);
        assert_eq!(p.commands.len(), 4 + 4 + 5, "cap {cap}: {:#?}", p.commands);
        assert_eq!(p.commands.len(), crate::plan::optimum(&ep, &lib, robbie::Merge::Fluents, 3_000), "cap {cap}");
        assert_eq!(p.commands.len(), crate::plan::optimum(&ep, &lib, robbie::Merge::Exact, 3_000), "cap {cap}");
    }
}
