//! Tests of the geometric operators: the paper's figure 5 in one insertion, figure 6 as five
//! operators in sequence, the training episode's A on its side turned socket-up, a world of
//! other names and sizes (the pulley, pin and plate), and the failures (too wide, covered,
//! a peg too thick for the bore, holes facing away).

use super::*;
use crate::kb::{episode_of, knowledge_srcs};
use crate::knowledge::{Doc, Episode};

// ---- helpers ----------------------------------------------------------------------------

/// The one episode of facts text `text`, with the built-in domain knowledge.
fn episode(file: &str, text: &str) -> Episode {
    let (df, dt) = crate::embedded_files::DOMAIN;
    let domain = Doc::parse(df, dt).expect("domain parses");
    let doc = Doc::parse(file, text).expect("fixture parses");
    let name = doc.episodes().next().expect("an episode").name.clone();
    episode_of(&doc, &knowledge_srcs(&[&domain]), &name).expect("episode reads")
}

fn id(emu: &Emulator, name: &str) -> PieceId {
    emu.find(name).unwrap_or_else(|| panic!("no piece {name}"))
}

/// The state facts of `emu` as text without the step: `on(C, A)`, `inserted(D, shaft, A, socket, 20)`.
fn facts_text(emu: &Emulator) -> Vec<String> {
    emu.state_facts(0)
        .iter()
        .map(|a| match &a.args[1..] {
            [] => a.pred.clone(),
            args => format!("{}({})", a.pred, args.iter().map(|t| t.to_string()).collect::<Vec<_>>().join(", ")),
        })
        .collect()
}

/// Check one operator's plan: it succeeded, has at most `max_len` commands, replays on `emu`
/// (which moves on) with every outcome `Done` or a stop at contact, and every fact of
/// `holds` is true afterwards. Returns the commands.
fn check(emu: &mut Emulator, plan: Result<Vec<Command>, PlanFailure>, max_len: usize, holds: &[&str]) -> Vec<Command> {
    let cmds = plan.unwrap_or_else(|e| panic!("operator failed: {e}"));
    assert!(cmds.len() <= max_len, "{} commands:\n{}", cmds.len(), plan_text(&cmds));
    for c in &cmds {
        let r = emu.step(c);
        assert!(
            matches!(r.outcome, Outcome::Done | Outcome::StoppedAtContact { .. }),
            "{} -> {r}\n{}",
            command_text(c),
            plan_text(&cmds)
        );
    }
    let facts = facts_text(emu);
    for h in holds {
        assert!(facts.iter().any(|f| f == h), "{h} does not hold after\n{}\nfacts:\n{}", plan_text(&cmds), facts.join("\n"));
    }
    cmds
}

/// The paper's figure 6 solved by five operators in sequence; the emulator at the end and
/// the commands.
fn solve_fig6() -> (Emulator, Vec<Command>) {
    let ep = episode("fig6.robbie", include_str!("../../facts/paper/fig6.robbie"));
    let ops = Operators::new(&ep.world);
    let mut emu = Emulator::new(&ep.world).unwrap();
    let (a, c, d) = (id(&emu, "A"), id(&emu, "C"), id(&emu, "D"));
    let mut all = Vec::new();
    let plan = ops.move_aside(&emu, d);
    all.extend(check(&mut emu, plan, 4, &["on(D, table)"]));
    let plan = ops.move_aside(&emu, c);
    all.extend(check(&mut emu, plan, 4, &["on(C, table)"]));
    let plan = ops.orient_feature_up(&emu, a, "socket");
    all.extend(check(&mut emu, plan, 6, &["facing(A, socket, up)", "upright(A)", "on(A, table)"]));
    let plan = ops.stack_aligned(&emu, c, "bore", a, "socket");
    all.extend(check(&mut emu, plan, 4, &["on(C, A)", "coaxial(C, bore, A, socket)"]));
    let plan = ops.insert_through(&emu, d, "shaft", &[(c, "bore"), (a, "socket")]);
    all.extend(check(&mut emu, plan, 5, &["inserted(D, shaft, A, socket, 20)", "inserted(D, shaft, C, bore, 20)"]));
    (emu, all)
}

// ---- the paper's planning problems --------------------------------------------------------

#[test]
fn fig5_is_one_insertion_through_the_aligned_holes() {
    let ep = episode("fig5.robbie", include_str!("../../facts/paper/fig5.robbie"));
    let ops = Operators::new(&ep.world);
    let mut emu = Emulator::new(&ep.world).unwrap();
    let (a, c, d) = (id(&emu, "A"), id(&emu, "C"), id(&emu, "D"));
    let plan = ops.insert_through(&emu, d, "shaft", &[(c, "bore"), (a, "socket")]);
    let cmds = check(&mut emu, plan, 5, &["inserted(D, shaft, A, socket, 20)", "inserted(D, shaft, C, bore, 20)", "on(C, A)"]);
    assert_eq!(
        plan_text(&cmds),
        "1. move_to(pose([150, 0, 50], rot([1, 0, 0], 180)))\n\
         2. close\n\
         3. move_to(pose([0, 0, 120], rot([1, 0, 0], 180)))\n\
         4. translate([0, 0, -1], 50)\n\
         5. open\n"
    );
}

#[test]
fn fig6_is_solved_by_five_verified_operators() {
    let (emu, cmds) = solve_fig6();
    assert_eq!(
        plan_text(&cmds),
        "1. move_to(pose([25, 0, 110], rot([1, 0, 0], 180)))\n\
         2. close\n\
         3. move_to(pose([25, 70, 51], rot([1, 0, 0], 180)))\n\
         4. open\n\
         5. move_to(pose([0, 0, 50], rot([1, 0, 0], 180)))\n\
         6. close\n\
         7. move_to(pose([90, 0, 11], rot([1, 0, 0], 180)))\n\
         8. open\n\
         9. move_to(pose([0, 0, 20], rot([-0.57735, 0.57735, -0.57735], 120)))\n\
         10. close\n\
         11. translate([0, 0, 1], 42.846584)\n\
         12. rotate([1, 0, 0], 180)\n\
         13. move_to(pose([0, 0, 21], rot([0.57735, 0.57735, 0.57735], 120)))\n\
         14. open\n\
         15. move_to(pose([90, 0, 10], rot([1, 0, 0], 180)))\n\
         16. close\n\
         17. move_to(pose([0, 0, 51], rot([1, 0, 0], 180)))\n\
         18. open\n\
         19. move_to(pose([25, 70, 50], rot([1, 0, 0], 180)))\n\
         20. close\n\
         21. move_to(pose([0, 0, 120], rot([1, 0, 0], 180)))\n\
         22. translate([0, 0, -1], 50)\n\
         23. open\n"
    );
    // D cannot be put down beside C at (75, 0): the opening fingers would hit C, so the next
    // free spot is taken. A is turned over by a side grasp (approach along -Y, closing along
    // X), a lift that clears the table for everything the half turn sweeps and a rotate
    // about the approach: upright now, where it was; the approach never points up.
    for c in &cmds {
        if let Command::MoveTo(p) = c {
            assert!(!crate::emulator::approach_up(p), "{}", plan_text(&cmds));
        }
    }
    let a = emu.pose(id(&emu, "A")).unwrap();
    assert!((a.translation.vector - nalgebra::Vector3::new(0.0, 0.0, 20.0)).norm() < 0.05, "{a}");
    let facts = facts_text(&emu);
    assert!(facts.iter().any(|f| f.starts_with("travel(C, bore, D, shaft")), "{}", facts.join("\n"));
}

#[test]
fn plans_are_deterministic() {
    let (_, first) = solve_fig6();
    let (_, second) = solve_fig6();
    assert_eq!(plan_text(&first), plan_text(&second));
}

#[test]
fn a_on_its_side_is_turned_socket_up_about_the_closing_axis() {
    let ep = episode("fig4.robbie", include_str!("../../facts/paper/fig4.robbie"));
    let ops = Operators::new(&ep.world);
    let mut emu = Emulator::new(&ep.world).unwrap();
    let a = id(&emu, "A");
    let plan = ops.orient_feature_up(&emu, a, "socket");
    let cmds = check(&mut emu, plan, 4, &["facing(A, socket, up)", "upright(A)", "on(A, table)", "empty"]);
    // Turned in place by +90 degrees about world X, as the paper's command 3 turns it.
    assert_eq!(
        plan_text(&cmds),
        "1. move_to(pose([-150, 0, 30], rot([1, 0, 0], 180)))\n\
         2. close\n\
         3. move_to(pose([-150, 0, 21], rot([-1, 0, 0], 90)))\n\
         4. open\n"
    );
    // The grasp closes along world X, the turn's axis, so the fingers stay on A's faces.
    let Command::MoveTo(grasp) = &cmds[0] else { panic!("{}", plan_text(&cmds)) };
    let closing = grasp.rotation * nalgebra::Vector3::x();
    assert!(closing.x.abs() > 1.0 - 1e-9, "{closing}");
    // Already socket-up: nothing to do.
    assert_eq!(ops.orient_feature_up(&emu, a, "socket"), Ok(vec![]));
}

// ---- a world of our own ---------------------------------------------------------------------

#[test]
fn the_pulley_goes_on_the_plate_and_the_pin_through_both() {
    let ep = episode("axle.robbie", include_str!("../../facts/examples/axle.robbie"));
    let ops = Operators::new(&ep.world);
    let mut emu = Emulator::new(&ep.world).unwrap();
    let (plate, pulley, pin) = (id(&emu, "Plate"), id(&emu, "Pulley"), id(&emu, "Pin"));
    let plan = ops.stack_aligned(&emu, pulley, "hub", plate, "pocket");
    check(&mut emu, plan, 4, &["on(Pulley, Plate)", "coaxial(Pulley, hub, Plate, pocket)"]);
    let plan = ops.insert_through(&emu, pin, "stem", &[(pulley, "hub"), (plate, "pocket")]);
    check(&mut emu, plan, 5, &["inserted(Pin, stem, Plate, pocket, 15)", "inserted(Pin, stem, Pulley, hub, 12)"]);
}

/// The axle's pieces with the plate upside down and the pin lying on its side.
const AXLE_UPSET: &str = "
shape(plate, difference(block(100, 50, 30), named(pocket, at(cylinder(6, 18), pose([0, 0, 9]))))).
shape(pulley, difference(cylinder(25, 12), named(hub, cylinder(8, 16)))).
shape(pin, union(named(stem, at(cylinder(6, 30), pose([0, 0, 15]))), named(cap, at(cylinder(12, 6), pose([0, 0, 33]))))).
episode upset {
    piece(Plate, plate).
    piece(Pulley, pulley).
    piece(Pin, pin).
    place(Plate, pose([100, -50, 15], rot(x, 180))).
    place(Pulley, pose([-80, 80, 6])).
    place(Pin, pose([150, 150, 12], rot(y, -90))).
}
";

#[test]
fn an_upset_plate_and_a_lying_pin_are_turned_by_the_operators() {
    let ep = episode("upset.robbie", AXLE_UPSET);
    let ops = Operators::new(&ep.world);
    let mut emu = Emulator::new(&ep.world).unwrap();
    let (plate, pulley, pin) = (id(&emu, "Plate"), id(&emu, "Pulley"), id(&emu, "Pin"));
    let plan = ops.stack_aligned(&emu, pulley, "hub", plate, "pocket");
    assert_eq!(plan, Err(PlanFailure::Unmet { fluent: String::from("facing(Plate, pocket, up)") }));
    // A half turn: a side grasp, a lift and a rotate about the horizontal approach.
    let plan = ops.orient_feature_up(&emu, plate, "pocket");
    let cmds = check(&mut emu, plan, 6, &["facing(Plate, pocket, up)", "on(Plate, table)"]);
    assert!(cmds.iter().any(|c| matches!(c, Command::Rotate { axis, .. } if axis.z.abs() < 1e-9)), "{}", plan_text(&cmds));
    let plan = ops.stack_aligned(&emu, pulley, "hub", plate, "pocket");
    check(&mut emu, plan, 4, &["on(Pulley, Plate)", "coaxial(Pulley, hub, Plate, pocket)"]);
    // The pin is turned from lying to hanging stem down within the transfer's MoveTo (a
    // quarter turn about the closing axis of a grasp from above).
    let plan = ops.insert_through(&emu, pin, "stem", &[(pulley, "hub"), (plate, "pocket")]);
    check(&mut emu, plan, 5, &["inserted(Pin, stem, Plate, pocket, 15)", "inserted(Pin, stem, Pulley, hub, 12)"]);
}

/// A lid on the plate, room on the table: moving the lid aside has the table as its first
/// sample (the generator's one result), then the tops of the clear pieces, like on like
/// (the pulley, nearer the lid's size than the pin's cap). Each sample replays, clears the
/// plate and ends in fluents of its own.
#[test]
fn moving_aside_samples_the_table_then_the_tops_like_on_like() {
    let text = "
shape(plate, difference(block(100, 50, 30), named(pocket, at(cylinder(6, 18), pose([0, 0, 9]))))).
shape(pulley, difference(cylinder(25, 12), named(hub, cylinder(8, 16)))).
shape(pin, union(named(stem, at(cylinder(6, 30), pose([0, 0, 15]))), named(cap, at(cylinder(12, 6), pose([0, 0, 33]))))).
episode lidded {
    piece(Plate, plate).
    piece(Pulley, pulley).
    piece(Pin, pin).
    piece(Lid, block(44, 44, 10)).
    place(Plate, pose([100, -50, 15])).
    place(Lid, pose([100, -50, 35])).
    place(Pulley, pose([-80, 80, 6])).
    place(Pin, pose([150, 150, 0])).
}
";
    let ep = episode("lidded.robbie", text);
    let ops = Operators::new(&ep.world);
    let emu = Emulator::new(&ep.world).unwrap();
    let call = Term::app("move_aside", vec![Term::sym("Lid")]);
    let runs = generate_samples(&ops, &emu, &ep.world, &call).unwrap();
    assert!(runs.len() >= 2 && runs.len() <= SAMPLES, "{} samples", runs.len());
    assert_eq!(generate(&ops, &emu, &ep.world, &call).unwrap(), runs[0].0);
    let mut keys = Vec::new();
    for (i, (cmds, end)) in runs.iter().enumerate() {
        let mut replay = emu.clone();
        let on = if i == 0 { "on(Lid, table)" } else if i == 1 { "on(Lid, Pulley)" } else { "on(Lid, Pin)" };
        check(&mut replay, Ok(cmds.clone()), 4, &[on, "empty"]);
        assert_eq!(facts_text(&replay), facts_text(end), "sample {i} ends on the copy it was verified on");
        let docs: Vec<Doc> = crate::embedded_files::SCHEMATA.iter().map(|(f, t)| Doc::parse(f, t).unwrap()).collect();
        let lib = crate::vocab::Library::from_docs(&docs.iter().collect::<Vec<_>>()).unwrap();
        let now: Vec<Term> = crate::plan::Fluents::new(&lib, &ep.world, end.model()).of(end);
        assert!(now.iter().any(|f| f.to_string() == "clear(Plate)"), "sample {i}");
        keys.push(state_key(&now, false));
    }
    keys.dedup();
    assert_eq!(keys.len(), runs.len(), "each sample its own fluents");
}

// ---- failures ---------------------------------------------------------------------------------

#[test]
fn a_covered_piece_is_not_picked() {
    let ep = episode("fig6.robbie", include_str!("../../facts/paper/fig6.robbie"));
    let ops = Operators::new(&ep.world);
    let emu = Emulator::new(&ep.world).unwrap();
    let (a, c) = (id(&emu, "A"), id(&emu, "C"));
    assert_eq!(ops.pick(&emu, a), Err(PlanFailure::Covered { piece: "A".into(), by: vec!["C".into()] }));
    assert_eq!(ops.pick(&emu, c), Err(PlanFailure::Covered { piece: "C".into(), by: vec!["D".into()] }));
    assert_eq!(
        ops.orient_feature_up(&emu, a, "socket"),
        Err(PlanFailure::Covered { piece: "A".into(), by: vec!["C".into()] })
    );
}

#[test]
fn a_piece_wider_than_the_opening_every_way_is_not_picked() {
    let ep = episode(
        "wide.robbie",
        "shape(slab, block(150, 120, 20)).\nshape(bar, block(150, 40, 20)).\n\
         episode wide { piece(S, slab). piece(B, bar). place(S, pose([0, 0, 10])). place(B, pose([0, 200, 10], rot(z, 30))). }",
    );
    let ops = Operators::new(&ep.world);
    let mut emu = Emulator::new(&ep.world).unwrap();
    match ops.pick(&emu, id(&emu, "S")) {
        Err(PlanFailure::TooWide { piece, narrowest, max_opening }) => {
            assert_eq!((piece.as_str(), max_opening), ("S", 100.0));
            assert!((narrowest - 120.0).abs() < 1e-6, "{narrowest}");
        }
        other => panic!("{other:?}"),
    }
    // A long bar turned 30 degrees is taken across its 40 mm width.
    let plan = ops.pick(&emu, id(&emu, "B"));
    let cmds = check(&mut emu, plan, 2, &["holding(B)"]);
    assert_eq!(command_text(&cmds[0]), "move_to(pose([0, 200, 10], rot([0.5, 0.866025, 0], 180)))");
}

#[test]
fn a_peg_too_thick_for_the_bore_stops_on_the_wheel() {
    let text = include_str!("../../facts/paper/fig5.robbie").replace(
        "named(shaft, at(cylinder(10, 45)",
        "named(shaft, at(cylinder(13, 45)",
    );
    let ep = episode("thick.robbie", &text);
    let ops = Operators::new(&ep.world);
    let emu = Emulator::new(&ep.world).unwrap();
    let (a, c, d) = (id(&emu, "A"), id(&emu, "C"), id(&emu, "D"));
    match ops.insert_through(&emu, d, "shaft", &[(c, "bore"), (a, "socket")]) {
        Err(PlanFailure::InsertionStopped { peg, shaft, blocker, travelled, needed, clearance }) => {
            assert_eq!((peg.as_str(), shaft.as_str(), blocker.as_str()), ("D", "shaft", "piece C"));
            assert!((travelled - 10.0).abs() < 0.05 && (needed - 50.0).abs() < 1e-9, "{travelled} of {needed}");
            assert_eq!(clearance, Some(-1.0));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn holes_facing_away_or_off_the_axis_are_reported() {
    let ep = episode("fig6.robbie", include_str!("../../facts/paper/fig6.robbie"));
    let ops = Operators::new(&ep.world);
    let mut emu = Emulator::new(&ep.world).unwrap();
    let (a, c, d) = (id(&emu, "A"), id(&emu, "C"), id(&emu, "D"));
    let plan = ops.move_aside(&emu, d);
    check(&mut emu, plan, 4, &["on(D, table)"]);
    // A's socket opens toward the table, away from the shaft coming down through C.
    assert_eq!(
        ops.insert_through(&emu, d, "shaft", &[(c, "bore"), (a, "socket")]),
        Err(PlanFailure::Unmet { fluent: String::from("facing(A, socket, up)") })
    );
    let plan = ops.move_aside(&emu, c);
    check(&mut emu, plan, 4, &["on(C, table)"]);
    assert_eq!(
        ops.insert(&emu, d, "shaft", c, "bore").map(|c| c.len()),
        Ok(5),
        "a single hole: the bore of the wheel on the table"
    );
    assert!(matches!(
        ops.insert_through(&emu, d, "shaft", &[(c, "bore"), (a, "socket")]),
        Err(PlanFailure::NotAligned { .. }) | Err(PlanFailure::Unmet { .. })
    ));
}

#[test]
fn a_free_spot_is_the_nearest_clear_grid_point_on_the_table() {
    let ep = episode("fig6.robbie", include_str!("../../facts/paper/fig6.robbie"));
    let ops = Operators::new(&ep.world);
    let emu = Emulator::new(&ep.world).unwrap();
    let d = id(&emu, "D");
    // D (radius 18) beside C (radius 40) with the 10 mm margin: 25 + 50 along +X.
    let spot = ops.free_spot(&emu, d, None, &[]).unwrap();
    assert_eq!(crate::emulator::pose_term(&spot).to_string(), "pose([75, 0, 0])");
    let everywhere = Footprint { x_min: -1000.0, x_max: 1000.0, y_min: -1000.0, y_max: 1000.0 };
    assert_eq!(ops.free_spot(&emu, d, None, &[everywhere]), Err(PlanFailure::NoFreeSpot { piece: "D".into() }));
}


#[test]
fn the_gripper_state_is_respected() {
    let ep = episode("fig5.robbie", include_str!("../../facts/paper/fig5.robbie"));
    let ops = Operators::new(&ep.world);
    let mut emu = Emulator::new(&ep.world).unwrap();
    let (c, d) = (id(&emu, "C"), id(&emu, "D"));
    let target = *emu.pose(d).unwrap();
    assert_eq!(ops.place_at(&emu, d, &target), Err(PlanFailure::NotHeld { piece: "D".into() }));
    // closed on nothing: the pick opens first
    assert!(matches!(emu.step(&Command::Close).outcome, Outcome::ClosedOnNothing { .. }));
    let plan = ops.pick(&emu, d);
    let cmds = check(&mut emu, plan, 3, &["holding(D)"]);
    assert_eq!(cmds[0], Command::Open);
    assert_eq!(ops.pick(&emu, d), Ok(vec![]), "already held");
    assert_eq!(ops.pick(&emu, c), Err(PlanFailure::HoldingOther { held: "D".into(), wanted: "C".into() }));
    // put back where it was
    let plan = ops.place_at(&emu, d, &target);
    check(&mut emu, plan, 2, &["on(D, table)", "empty"]);
}

// ---- command counts (the PDDL export's costs) ---------------------------------------------

/// Every generator call over the pieces and their features (holes and shafts; surfaces too for
/// the generator that turns any feature up) that succeeds from `emu`: its command count equals
/// the number of commands it generated. Returns (calls checked, counts seen).
fn counts_match_generated(world: &World, emu: &Emulator) -> (usize, std::collections::BTreeSet<usize>) {
    let ops = Operators::new(world);
    let pieces: Vec<String> = world.piece_ids().map(|p| world.name(p).to_string()).collect();
    let feats = |p: &str, gen: &str| -> Vec<String> {
        let id = emu.find(p).unwrap();
        let pm = emu.model().piece(id).unwrap();
        let mut out: Vec<String> = pm.holes().iter().map(|h| h.name.clone()).chain(pm.shafts().iter().map(|s| s.name.clone())).collect();
        if gen == "orient_feature_up" {
            out.extend(pm.surfaces().iter().map(|s| s.name.clone()));
        }
        out
    };
    let (mut checked, mut seen) = (0, std::collections::BTreeSet::new());
    for (gen, kinds) in GENERATORS {
        assert!(count_args(gen).is_ok(), "{gen} has no command count");
        let mut calls: Vec<Vec<String>> = vec![Vec::new()];
        for k in kinds.iter() {
            let mut next = Vec::new();
            for c in &calls {
                match k {
                    Arg::Piece => next.extend(pieces.iter().filter(|p| !c.contains(p)).map(|p| [c.clone(), vec![p.clone()]].concat())),
                    Arg::Feature => next.extend(feats(c.last().unwrap(), gen).into_iter().map(|f| [c.clone(), vec![f]].concat())),
                }
            }
            calls = next;
        }
        for c in calls {
            let call = Term::app(*gen, c.iter().map(Term::sym).collect());
            let Ok(cmds) = generate(&ops, emu, world, &call) else { continue };
            let args: Vec<&str> = c.iter().map(String::as_str).collect();
            let n = command_count(emu, gen, &args).unwrap_or_else(|e| panic!("{call}: {e}"));
            assert_eq!(n, cmds.len(), "{call}: counted {n}, generated\n{}", plan_text(&cmds));
            // the planner's estimate never exceeds what a generator takes from a state where
            // nothing is held
            if emu.holding().is_none() {
                let floor = super::command_floor(gen).unwrap();
                assert!(floor <= cmds.len(), "{call}: floor {floor} over {} commands", cmds.len());
            }
            checked += 1;
            seen.insert(n);
        }
    }
    (checked, seen)
}

#[test]
fn command_counts_equal_the_generated_commands() {
    let worlds = [
        ("fig4.robbie", include_str!("../../facts/paper/fig4.robbie")),
        ("fig5.robbie", include_str!("../../facts/paper/fig5.robbie")),
        ("fig6.robbie", include_str!("../../facts/paper/fig6.robbie")),
        ("lying.robbie", include_str!("../../facts/worlds/lying.robbie")),
        ("dowel-flipped.robbie", include_str!("../../facts/worlds/dowel-flipped.robbie")),
        ("buried.robbie", include_str!("../../facts/worlds/buried.robbie")),
        ("bolt-on-its-head.robbie", include_str!("../../facts/worlds/bolt-on-its-head.robbie")),
    ];
    let (mut checked, mut seen) = (0, std::collections::BTreeSet::new());
    for (file, text) in worlds {
        let ep = episode(file, text);
        let (n, s) = counts_match_generated(&ep.world, &Emulator::new(&ep.world).unwrap());
        checked += n;
        seen.extend(s);
    }
    // and every state on the way through figure 6
    let ep = episode("fig6.robbie", include_str!("../../facts/paper/fig6.robbie"));
    let (_, cmds) = solve_fig6();
    let mut emu = Emulator::new(&ep.world).unwrap();
    for (i, c) in cmds.iter().enumerate() {
        emu.step(c);
        if emu.is_open() && i + 1 < cmds.len() {
            let (n, s) = counts_match_generated(&ep.world, &emu);
            checked += n;
            seen.extend(s);
        }
    }
    assert!(checked >= 40, "only {checked} generator calls succeeded");
    // plain transfers, half turns, insertions, an insertion turning the peg over first
    for n in [4, 5, 6, 11] {
        assert!(seen.contains(&n), "no call took {n} commands: {seen:?}");
    }
}
