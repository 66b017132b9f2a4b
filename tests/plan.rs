//! The planner: the paper's figures 5 and 6 with only the learned schema, the exhaustive oracle, worlds of our own, refusals, the CLI.

use crate::support::*;
use robbie::{exhaustive_plan, exhaustive_plan_with, Budget, Doc, ExhaustiveConfig, ExhaustiveResult, Kb, Library, Merge, Plan, StopReason};

/// A store in memory holding the built-in library, the schema learned from the paper's
/// training episode, and the facts file `rel`; returns the world's episode and the library.
pub fn setup(rel: &str) -> (Kb, robbie::Episode, Library) {
    setup_from("facts/paper/fig4.robbie", rel)
}

/// [`setup`] with the schema learned from the training file `lesson` (its one episode).
pub fn setup_from(lesson: &str, rel: &str) -> (Kb, robbie::Episode, Library) {
    let kb = memory_store(&[lesson]);
    let lib = library(&kb);
    let train = kb.episode(&kb.episode_names().unwrap()[0]).unwrap().unwrap();
    let x = robbie::explain(&train, &lib, robbie::ExplainConfig::default()).unwrap();
    kb.store_learned(&robbie::generalize(&x, &train, &lib).unwrap()).unwrap();
    let text = std::fs::read_to_string(root().join(rel)).unwrap();
    kb.load(&[Doc::parse(rel, &text).unwrap()], false).unwrap();
    let ep = kb.episode(&episode_name(rel)).unwrap().unwrap();
    let lib = library(&kb);
    (kb, ep, lib)
}

/// Plan the world's goal with the schemata the goal index gives.
pub fn plan_world(kb: &Kb, ep: &robbie::Episode, lib: &Library) -> Plan {
    let goal = ep.goal.clone().unwrap();
    let names = kb.schemata_for_goal(&goal.pred).unwrap();
    let schemata: Vec<&robbie::Schema> = names.iter().filter_map(|n| lib.schema(n)).collect();
    robbie::plan(&ep.world, &goal, lib, &schemata, Budget::default())
}

/// Every plan replays in a fresh emulator: all commands execute (the insertion may stop at
/// contact), the brute-force physical check passes ([`crate::physics::physical`]) and the
/// goal holds at the end.
fn replays(ep: &robbie::Episode, lib: &Library, plan: &Plan) {
    let cmds: Vec<robbie::Command> = plan.commands.iter().map(|c| c.command.clone()).collect();
    let trace = robbie::simulate(&ep.world, &cmds).unwrap();
    for (i, s) in trace.steps.iter().enumerate() {
        assert!(!matches!(s.report.outcome, robbie::Outcome::Refused { .. } | robbie::Outcome::ClosedOnNothing { .. }), "command {} {}", i + 1, s.report);
    }
    crate::physics::physical(&ep.world, &cmds).unwrap_or_else(|e| panic!("{e}"));
    let model = robbie::Model::build(&ep.world).unwrap();
    let last = trace.steps.last().map(|s| s.facts.clone()).unwrap_or(trace.initial.clone());
    assert!(robbie::goal_holds(&robbie::goal_rules(lib), &ep.world, &model, &last, ep.goal.as_ref().unwrap()).unwrap());
}

#[test]
fn figure_5_takes_five_commands_and_no_fewer() {
    let (kb, ep, lib) = setup("facts/paper/fig5.robbie");
    let p = plan_world(&kb, &ep, &lib);
    assert_eq!(p.stop, StopReason::Verified, "{p:#?}");
    assert!(p.commands.len() <= 6);
    assert_eq!(p.skipped.len(), 5, "{:?}", p.skipped);
    assert!(p.skipped.iter().any(|s| s == "on(C, A) and coaxial(C, bore, A, socket)"), "{:?}", p.skipped);
    replays(&ep, &lib, &p);
    assert_eq!(p.commands.len(), optimum(&ep, &lib, Merge::Exact, 200), "{p:#?}");
}

/// The exhaustive oracle's shortest plan for the world's goal (merging states as `merge`
/// says, within `nodes`): its length, after checking that it replays and reaches the goal.
pub fn optimum(ep: &robbie::Episode, lib: &Library, merge: Merge, nodes: usize) -> usize {
    let o: ExhaustiveResult = exhaustive_plan_with(&ep.world, ep.goal.as_ref().unwrap(), lib, ExhaustiveConfig { budget: Budget { nodes, ..Budget::default() }, merge });
    assert_eq!(o.stop, StopReason::Verified, "{}: oracle ({merge:?}) after {} nodes", ep.name, o.nodes);
    // the search's order was the commands' (every call's count was its commands)
    assert_eq!(o.overcounted, 0, "{}: calls with fewer commands than counted", ep.name);
    let cmds = o.commands.unwrap();
    let trace = robbie::simulate(&ep.world, &cmds).unwrap();
    let model = robbie::Model::build(&ep.world).unwrap();
    let last = trace.steps.last().map(|s| s.facts.clone()).unwrap_or(trace.initial.clone());
    assert!(robbie::goal_holds(&robbie::goal_rules(lib), &ep.world, &model, &last, ep.goal.as_ref().unwrap()).unwrap(), "{}: the oracle's plan {:?}", ep.name, o.calls);
    cmds.len()
}

/// Figure 6 under the physical arm: the paper's 22 commands (and the point gripper's 21)
/// turned A over by approaching from below; the side grasp, lift and rotate that replace it
/// cost two more commands. The oracle, with the same generators and no state merged but
/// equal ones, decides the length.
#[test]
fn figure_6_takes_as_many_commands_as_the_exact_oracle() {
    let (kb, ep, lib) = setup("facts/paper/fig6.robbie");
    let p = plan_world(&kb, &ep, &lib);
    assert_eq!(p.stop, StopReason::Verified, "{p:#?}");
    replays(&ep, &lib, &p);
    assert_eq!(p.commands.len(), optimum(&ep, &lib, Merge::Exact, 2_000), "{p:#?}");
}

/// A world of our own: a verified plan that replays, and (when `oracle` gives a merge and a
/// node budget) as long as the exhaustive planner's optimum.
fn check(rel: &str, max_len: usize, oracle: Option<(Merge, usize)>) -> Plan {
    let (kb, ep, lib) = setup(rel);
    let p = plan_world(&kb, &ep, &lib);
    assert_eq!(p.stop, StopReason::Verified, "{rel}: {p:#?}");
    assert!(p.commands.len() <= max_len, "{rel}: {} commands", p.commands.len());
    replays(&ep, &lib, &p);
    if let Some((merge, nodes)) = oracle {
        assert_eq!(p.commands.len(), optimum(&ep, &lib, merge, nodes), "{rel}: not the oracle's optimum: {p:#?}");
    }
    p
}

#[test]
fn other_names_and_sizes_with_the_wheel_buried_under_two_crates() {
    let p = check("facts/worlds/buried.robbie", 17, Some((Merge::Fluents, 600)));
    // the crates come off the disc top first, the upper one first
    let first: Vec<&str> = p.commands.iter().map(|c| c.reason.as_str()).take(8).collect();
    assert!(first[0].contains("Crate2") && first[4].contains("Crate1"), "{first:#?}");
}

#[test]
fn of_two_candidate_pegs_the_one_that_fits_is_chosen() {
    let p = check("facts/worlds/decoy.robbie", 9, Some((Merge::Fluents, 400)));
    assert!(p.bindings.contains(&("p1".to_string(), "Thin".to_string())), "{:?}", p.bindings);
}

/// The washer is 9 mm thick: grasped at its middle, the fingertips (5 mm past the hotspot)
/// would end in the table; it is grasped higher, the tips just above the table.
#[test]
fn a_washer_thinner_than_the_fingertips_reach_is_grasped_above_its_middle() {
    let p = check("facts/worlds/thin-washer.robbie", 9, Some((Merge::Exact, 300)));
    let (_, ep, _) = setup("facts/worlds/thin-washer.robbie");
    let washer = ep.world.placements[1].translation.vector;
    let grasp = p.commands.iter().find_map(|c| match &c.command {
        robbie::Command::MoveTo(h) if (h.translation.vector.xy() - washer.xy()).norm() < 1e-6 => Some(h.translation.z),
        _ => None,
    });
    assert!(grasp.is_some_and(|z| z > washer.z && z < 5.1), "the washer (centre at {}) grasped at {grasp:?}", washer.z);
}

/// The bolt stands on a crown lower than the fingers are wide: held from the side for the
/// half turn, the fingers would grip its shank (and stop on the sheave) or reach into the
/// table; it is turned over onto the table, then picked by its crown from above and inserted.
/// Regression: refused, "the insertion of Bolt's shank stopped at piece Sheave".
#[test]
fn a_bolt_standing_on_a_low_head_is_turned_over_before_the_insertion() {
    let p = check("facts/worlds/bolt-on-its-head.robbie", 15, Some((Merge::Fluents, 3_000)));
    let grasps: Vec<&robbie::Pose> = p.commands.windows(2).filter_map(|w| match (&w[0].command, &w[1].command) {
        (robbie::Command::MoveTo(h), robbie::Command::Close) => Some(h),
        _ => None,
    }).collect();
    // the last grasp, for the insertion, is from above (approach straight down) and in the crown (z 40-47 upright)
    let last = grasps.last().expect("grasps");
    assert!((last.rotation * nalgebra::Vector3::z()).z < -0.999, "not from above: {last:?}");
    assert!(last.translation.z > 40.0 && last.translation.z < 47.0, "not in the crown: {last:?}");
}

#[test]
fn a_peg_and_a_base_lying_on_their_sides() {
    check("facts/worlds/lying.robbie", 13, Some((Merge::Fluents, 300)));
}

#[test]
fn a_world_whose_only_peg_does_not_fit_is_refused_with_the_reason() {
    let (kb, ep, lib) = setup("facts/worlds/fat-only.robbie");
    let p = plan_world(&kb, &ep, &lib);
    let StopReason::Refused(why) = &p.stop else { panic!("{p:#?}") };
    assert!(why.contains("no piece can be ?p1") && why.contains("Fat fails shaft_fit(Fat, shaft, Wheel, bore, loose)") && why.contains("too_big"), "{why}");
    assert!(p.commands.is_empty());
}

/// Differing shape, same function: the schema learned from the paper's round peg plans a world
/// whose peg has a square shaft and whose base a square socket (each turned about Z, by
/// different angles), as long as the exact oracle's optimum (a stack and one insertion through
/// both holes: a single-hole insert lines the square shaft up with the round bore only and
/// stops on the square socket). The insertion turns the shaft to line its
/// sides up with the socket's; the result's joints follow from the shapes: the square shaft
/// is rigid in the square socket (rz fixed, at a multiple of the square's quarter turn) and
/// the wheel still turns on it (its round bore clears the shaft's diagonal).
#[test]
fn a_square_peg_in_a_square_socket_is_planned_with_the_round_peg_schema() {
    let rel = "facts/worlds/square-peg.robbie";
    let p = check(rel, 9, Some((Merge::Exact, 300)));
    assert!(p.bindings.contains(&("p1".to_string(), "Key".to_string())), "{:?}", p.bindings);
    let (_, ep, lib) = setup(rel);
    let commands: Vec<robbie::Command> = p.commands.iter().map(|c| c.command.clone()).collect();
    let planned = robbie::Episode {
        name: String::from("square_plan"),
        command_text: commands.iter().map(robbie::command_text).collect(),
        commands,
        ..ep.clone()
    };
    let x = robbie::explain(&planned, &lib, robbie::ExplainConfig::default()).unwrap();
    assert!(x.achieved, "{}", x.to_text());
    let joint = |kind: &str| x.joints.iter().find(|j| j.kind == kind).unwrap_or_else(|| panic!("no {kind}: {:#?}", x.joints));
    let free = |kind: &str| joint(kind).free.iter().map(|(v, _)| v.name()).collect::<Vec<_>>();
    assert_eq!(free("RigidJoint"), Vec::<&str>::new());
    let rz = joint("RigidJoint").values.iter().find(|(v, _)| v.name() == "rz").map(|(_, x)| *x).unwrap();
    assert!((rz / 90.0 - (rz / 90.0).round()).abs() < 1e-3, "the square shaft sits turned by {rz} degrees in the square socket");
    assert_eq!(free("CylindricalJoint"), ["tz", "rz"]);
    assert_eq!(free("RevoluteJoint"), ["rz"]);
    assert!(x.joints.iter().all(|j| j.holds.is_ok()), "{:#?}", x.joints);
}

/// Six sides: the round-peg schema plans a world of our own whose peg has a hexagonal shaft
/// (started turned 83 degrees) and whose base a hexagonal socket (turned 17), no longer than
/// the exhaustive oracle's plan: the insertion
/// turns the shaft by the smallest turn that lines it up with the socket, at a multiple of
/// the hexagon's 60 degrees against it; the shaft is rigid in the socket and the wheel turns
/// on it (its round bore clears the shaft's corners).
#[test]
fn a_hexagonal_peg_in_a_hexagonal_socket_is_planned_with_the_round_peg_schema() {
    let rel = "facts/worlds/hex-peg.robbie";
    let p = check(rel, 9, Some((Merge::Exact, 300)));
    assert!(p.bindings.contains(&("p1".to_string(), "Nut".to_string())), "{:?}", p.bindings);
    let (_, ep, lib) = setup(rel);
    let commands: Vec<robbie::Command> = p.commands.iter().map(|c| c.command.clone()).collect();
    let planned = robbie::Episode { name: String::from("hex_plan"), command_text: commands.iter().map(robbie::command_text).collect(), commands, ..ep.clone() };
    let x = robbie::explain(&planned, &lib, robbie::ExplainConfig::default()).unwrap();
    assert!(x.achieved, "{}", x.to_text());
    let joint = |kind: &str| x.joints.iter().find(|j| j.kind == kind).unwrap_or_else(|| panic!("no {kind}: {:#?}", x.joints));
    let free = |kind: &str| joint(kind).free.iter().map(|(v, _)| v.name()).collect::<Vec<_>>();
    assert_eq!(free("RigidJoint"), Vec::<&str>::new());
    assert_eq!(free("RevoluteJoint"), ["rz"]);
    assert!(x.joints.iter().all(|j| j.holds.is_ok()), "{:#?}", x.joints);
    // the peg ends turned against the stand by a multiple of 60 degrees about the axis
    let rz = joint("RigidJoint").values.iter().find(|(v, _)| v.name() == "rz").map(|(_, x)| *x).unwrap();
    assert!((rz / 60.0 - (rz / 60.0).round()).abs() < 1e-3, "the hexagonal shaft sits turned by {rz} degrees in the socket");
}

/// The same schema refuses a square peg whose shaft fits the square socket but whose diagonal
/// is wider than the wheel's round bore, naming the fit it lacks.
#[test]
fn a_square_peg_too_big_for_the_round_bore_is_refused_by_name() {
    let (kb, ep, lib) = setup("facts/worlds/square-too-big.robbie");
    let p = plan_world(&kb, &ep, &lib);
    let StopReason::Refused(why) = &p.stop else { panic!("{p:#?}") };
    assert!(why.contains("no piece can be ?p1") && why.contains("Block fails shaft_fit(Block, shaft, Disc, bore, loose)") && why.contains("too_big"), "{why}");
    assert!(p.commands.is_empty());
}

/// A hexagonal peg whose sides would clear the wheel's round bore but whose corners do not
/// (circumscribed radius 11 against the bore's 10.5) is refused, naming the fit and both
/// radii; `robbie classify` gives the same two numbers.
#[test]
fn a_hexagonal_peg_too_big_for_the_round_bore_is_refused_with_both_radii() {
    let (kb, ep, lib) = setup("facts/worlds/hex-too-big.robbie");
    let p = plan_world(&kb, &ep, &lib);
    let StopReason::Refused(why) = &p.stop else { panic!("{p:#?}") };
    assert!(
        why.contains("Bolt fails shaft_fit(Bolt, shaft, Rotor, bore, loose) (holds instead: shaft_fit(Bolt, shaft, Rotor, bore, too_big)) (measured: shaft_radius(Bolt, shaft, 11), hole_radius(Rotor, bore, 10.5))"),
        "{why}"
    );
    assert!(p.commands.is_empty());
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["learn", "facts/paper/fig4.robbie"]).code, 0);
    let run = robbie_at(&store, &["classify", "facts/worlds/hex-too-big.robbie"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let bolt = run.stdout.lines().find(|l| l.trim_start().starts_with("Bolt") && l.contains("shaft_fit")).unwrap_or_else(|| panic!("{}", run.stdout));
    assert!(bolt.contains("(radius 11)") && bolt.contains("(radius 10.5)") && bolt.contains("too_big"), "{bolt}");
}

/// Stacked holes that must be lined up: the schema learned from a keyed hub whose pieces all
/// start square to the world (facts/examples/keyed.robbie) plans a world of other sizes whose
/// block, gear and spline start turned 25, 62 and 11 degrees about Z. The gear's square bore
/// and the block's square socket are both too tight for the square spline to turn in, so the
/// stack turns the gear to line its bore up with the socket (refused before: "holes
/// Gear.bore, Block.socket are not on one axis", as no turn of the spline entered both) and
/// the insertion turns the spline to both; as long as the exact oracle's plan. The joints
/// follow from the shapes: the gear slides on the spline without turning (prismatic, rz fixed
/// at a multiple of 90 degrees), the spline is rigid in the block.
#[test]
fn stacked_square_holes_are_lined_up_before_the_key_goes_through_both() {
    let rel = "facts/worlds/keyed-hub.robbie";
    let (kb, ep, lib) = setup_from("facts/examples/keyed.robbie", rel);
    let p = plan_world(&kb, &ep, &lib);
    assert_eq!(p.stop, StopReason::Verified, "{p:#?}");
    assert!(p.bindings.contains(&("p1".to_string(), "Spline".to_string())), "{:?}", p.bindings);
    replays(&ep, &lib, &p);
    assert_eq!(p.commands.len(), optimum(&ep, &lib, Merge::Exact, 300), "{p:#?}");
    let commands: Vec<robbie::Command> = p.commands.iter().map(|c| c.command.clone()).collect();
    let planned = robbie::Episode { name: String::from("keyed_plan"), command_text: commands.iter().map(robbie::command_text).collect(), commands, ..ep.clone() };
    let x = robbie::explain(&planned, &lib, robbie::ExplainConfig::default()).unwrap();
    assert!(x.achieved, "{}", x.to_text());
    let joint = |kind: &str| x.joints.iter().find(|j| j.kind == kind).unwrap_or_else(|| panic!("no {kind}: {:#?}", x.joints));
    let free = |kind: &str| joint(kind).free.iter().map(|(v, _)| v.name()).collect::<Vec<_>>();
    assert_eq!(free("PrismaticJoint"), ["tz"]);
    assert_eq!(free("RigidJoint"), Vec::<&str>::new());
    assert!(x.joints.iter().all(|j| j.kind != "RevoluteJoint" && j.kind != "CylindricalJoint"), "{:#?}", x.joints);
    assert!(x.joints.iter().all(|j| j.holds.is_ok()), "{:#?}", x.joints);
    for kind in ["PrismaticJoint", "RigidJoint"] {
        let rz = joint(kind).values.iter().find(|(v, _)| v.name() == "rz").map(|(_, x)| *x).unwrap();
        assert!((rz / 90.0 - (rz / 90.0).round()).abs() < 1e-3, "{kind}: the spline sits turned by {rz} degrees in its hole");
    }
}

/// The same schema refuses a gear whose bore is round and clears the spline's half-diagonal
/// (the gear would turn, not slide keyed), naming the condition and both numbers; classify
/// says the same of the collar role.
#[test]
fn a_round_bored_gear_is_no_collar_for_the_keyed_hub() {
    let (kb, ep, lib) = setup_from("facts/examples/keyed.robbie", "facts/worlds/keyed-round-gear.robbie");
    let p = plan_world(&kb, &ep, &lib);
    let StopReason::Refused(why) = &p.stop else { panic!("{p:#?}") };
    assert!(why.contains("Spline fails 8.485281 >= 9.5 (from shaft_radius(Spline, shaft, 8.485281), hole_radius(Gear, bore, 9.5))"), "{why}");
    assert!(p.commands.is_empty());
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["learn", "facts/examples/keyed.robbie"]).code, 0);
    let run = robbie_at(&store, &["classify", "facts/worlds/keyed-round-gear.robbie"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert!(run.stdout.contains("SquareCollarForKeyedHub: no piece"), "{}", run.stdout);
    let gear = run.stdout.lines().find(|l| l.trim_start().starts_with("Gear") && l.contains(">=")).unwrap_or_else(|| panic!("{}", run.stdout));
    // the numbers named: what each radius is, and what it means for a round hole or shaft
    assert!(
        gear.contains("the square key Spline's shaft circumscribed radius 8.485281 (the smallest round hole it enters) is not >= its bore inscribed radius 9.5 (the largest round shaft that enters)"),
        "{gear}"
    );
}

/// The learned rule says the peg is neither the base nor the wheel (they were different pieces
/// in training): a world whose only fitting shaft is a stud on the base itself is refused
/// naming that distinctness condition, for the base and the wheel alike.
#[test]
fn a_piece_bound_to_one_role_is_never_tried_for_another() {
    let (kb, ep, lib) = setup("facts/worlds/self-peg.robbie");
    let p = plan_world(&kb, &ep, &lib);
    let StopReason::Refused(why) = &p.stop else { panic!("{p:#?}") };
    assert!(why.contains("no piece can be ?p1") && why.contains("Plinth fails Plinth != Plinth"), "{why}");
    assert!(p.commands.is_empty());
}

/// The learned rule carries the revolute joint's travel bound, predicted from the pieces
/// (the shaft's length less the two holes' depths, at most `revolute_max_travel`): a pin too
/// long for the disc's travel is refused at binding, naming that condition with its values
/// and the sizes they came from, never planned and failed at the goal check.
#[test]
fn a_peg_too_long_for_the_travel_is_refused_naming_the_travel_condition() {
    let (kb, ep, lib) = setup("facts/worlds/long-pin.robbie");
    let p = plan_world(&kb, &ep, &lib);
    let StopReason::Refused(why) = &p.stop else { panic!("{p:#?}") };
    // 52 mm of stem, the disc's 14 mm eye and the anvil's 16 mm pit: 22 mm of travel
    assert!(why.contains("no piece can be ?p1") && why.contains("Spike fails (52 - 14) - 16 <= 10 (from shaft_length(Spike, stem, 52), hole_depth(Disc, eye, 14), hole_depth(Anvil, pit, 16), revolute_max_travel(10))"), "{why}");
    assert!(p.commands.is_empty() && p.nodes == 0, "{p:#?}");
    // with a stub that fits as well, the stub is the only binding tried, and it verifies
    let p = check("facts/worlds/long-and-stub.robbie", 9, Some((Merge::Fluents, 300)));
    assert!(p.bindings.contains(&("p1".to_string(), "Stub".to_string())), "{:?}", p.bindings);
    assert_eq!(p.bindings_tried, 1, "the long pin is not even tried");
    // the travel the emulator measures at the end is the one InsertThrough's effect predicts
    let (_, ep, _) = setup("facts/worlds/long-and-stub.robbie");
    let cmds: Vec<robbie::Command> = p.commands.iter().map(|c| c.command.clone()).collect();
    let trace = robbie::simulate(&ep.world, &cmds).unwrap();
    let last = &trace.steps.last().unwrap().facts;
    let travel = last.iter().find(|a| a.pred == "travel" && a.args[1].to_string() == "Disc" && a.args[3].to_string() == "Stub").unwrap_or_else(|| panic!("{last:?}"));
    let num = |i: usize| match &travel.args[i] {
        robbie::lang::ast::Term::Num(x, _) => *x,
        t => panic!("{t}"),
    };
    assert!(num(5).abs() < 0.1 && (num(7) - (36.0 - 16.0 - 14.0)).abs() < 0.1, "{travel}");
}

#[test]
fn without_a_learned_schema_the_planner_refuses() {
    let (_, ep, lib) = setup("facts/paper/fig5.robbie");
    let p = robbie::plan(&ep.world, ep.goal.as_ref().unwrap(), &lib, &[], Budget::default());
    assert!(matches!(&p.stop, StopReason::Refused(w) if w.contains("no schema in the library achieves WheelAndPegAssembly")), "{:?}", p.stop);
}

#[test]
fn a_saved_plan_for_goals_together_loads_simulates_and_is_explained() {
    // an episode has one goal, so `--goal "X, Y" --save` writes the conjunction as one
    // concept over the pieces it names; the saved plan must load and reach it
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["learn", "facts/paper/fig4.robbie"]).code, 0);
    let saved = dir.path().join("wells-plan.robbie");
    let s = saved.display().to_string();
    let run = robbie_at(&store, &["plan", "tests/fixtures/wells/two-wells.robbie", "--goal", "Spins(Jig, Rim1), Spins(Jig, Rim2)", "--json", "--save", &s]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let j: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    let n = j["commands"].as_array().unwrap().len();
    let text = std::fs::read_to_string(&saved).unwrap();
    assert_eq!(text.lines().filter(|l| l.trim_start().starts_with("command(")).count(), n);
    let goals: Vec<&str> = text.lines().filter(|l| l.trim_start().starts_with("goal(")).collect();
    assert_eq!(goals, ["    goal(GoalTwoWellsPlan(Jig, Rim1, Rim2))."], "{text}");
    assert!(text.contains("GoalTwoWellsPlan(?p1, ?p2, ?p3) := Spins(?p1, ?p2), Spins(?p1, ?p3)."), "{text}");
    let sim = robbie_at(&store, &["simulate", &s]);
    assert_eq!(sim.code, 0, "{}", sim.stderr);
    let x = robbie_at(&store, &["explain", &s, "--json"]);
    assert_eq!(x.code, 0, "{}", x.stderr);
    let xj: serde_json::Value = serde_json::from_str(&x.stdout).unwrap();
    assert_eq!(xj["achieved"], true, "{}", x.stdout);
}

#[test]
fn the_cli_plans_saves_and_the_saved_plan_is_explained_like_an_observed_episode() {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["learn", "facts/paper/fig4.robbie"]).code, 0);
    let saved = dir.path().join("fig6-plan.robbie");
    let s = saved.display().to_string();
    let run = robbie_at(&store, &["plan", "facts/paper/fig6.robbie", "--json", "--save", &s]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let j: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    assert_eq!(j["goal"], "WheelAndPegAssembly(A, C)");
    assert_eq!(j["schema"], "MakeWheelAndPegAssembly");
    assert_eq!(j["bindings"]["p1"], "D");
    assert_eq!(j["verified"], true);
    let n = j["commands"].as_array().unwrap().len();
    let (kb, ep, lib) = setup("facts/paper/fig6.robbie");
    assert_eq!(n, plan_world(&kb, &ep, &lib).commands.len(), "the CLI plans as the library does");
    assert!(j["commands"].as_array().unwrap().iter().enumerate().all(|(i, c)| c["index"] == i + 1 && c["reason"].as_str().is_some_and(|r| !r.is_empty())));
    assert_eq!(j["stop"]["status"], "verified");
    // the saved plan is an episode: explain it and ask why its insertion was needed
    let x = robbie_at(&store, &["explain", &s, "--json"]);
    assert_eq!(x.code, 0, "{}", x.stderr);
    let xj: serde_json::Value = serde_json::from_str(&x.stdout).unwrap();
    assert_eq!(xj["achieved"], true);
    // a minimal plan needs every command up to the one after which the goal holds; the
    // release after it, which hands the gripper back, is not needed for the goal
    let held = xj["goal_first_held"].as_u64().unwrap();
    let not: Vec<u64> = xj["not_needed"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap()).collect();
    assert_eq!(not, ((held + 1)..=n as u64).collect::<Vec<_>>(), "a minimal plan has no command it does not need before the goal holds");
    let why = robbie_at(&store, &["why", &s, &format!("{}", n - 1)]);
    assert!(why.stdout.contains("InsertMove"), "{}", why.stdout);
    let refused = robbie_at(&store, &["plan", "facts/worlds/fat-only.robbie"]);
    assert_eq!(refused.code, 6, "a refused plan has its own exit code");
    assert!(refused.stderr.contains("too_big"), "{}", refused.stderr);
}

/// A refusal shows a failing comparison under the binding that comes closest to it: the stud's
/// 28 mm stem, 1 mm short of the disc's eye and the base's seat, not its 5 mm cap (a cylinder
/// too, and the first binding found; regression: "Stud fails 5 >= 10 + 19 (from
/// shaft_length(Stud, cap, 5), ..)", while classify named the stem).
#[test]
fn a_refusal_names_the_shaft_that_comes_closest() {
    let (kb, ep, lib) = setup("tests/fixtures/short-stud.robbie");
    let p = plan_world(&kb, &ep, &lib);
    let StopReason::Refused(why) = &p.stop else { panic!("{p:#?}") };
    assert!(why.contains("Stud fails 28 >= 10 + 19 (from shaft_length(Stud, stem, 28), hole_depth(Disc, eye, 10), hole_depth(Base, seat, 19))"), "{why}");
    assert!(!why.contains("cap"), "{why}");
}

/// A goal that holds from the start takes no command, as the oracle says (regression: the
/// planner ran the schema's insertion anyway, 5 commands pulling the stud out with the stand
/// and pushing it back).
#[test]
fn a_goal_that_holds_already_takes_no_command() {
    let (kb, ep, lib) = setup("tests/fixtures/assembled.robbie");
    let p = plan_world(&kb, &ep, &lib);
    assert_eq!(p.stop, StopReason::Verified, "{p:#?}");
    assert!(p.commands.is_empty(), "{p:#?}");
    assert_eq!(p.skipped, ["WheelAndPegAssembly(Stand, Rim)"]);
    replays(&ep, &lib, &p);
    assert_eq!(optimum(&ep, &lib, Merge::Exact, 50), 0);
}

/// A condition on the goal's own pieces that fails whatever the other roles take is named
/// as such: the rim the goal names is wider than the gripper opens (regression: "no piece can
/// be ?p1: ... Stud fails graspable(Rim)", as if the stud were at fault).
#[test]
fn a_refusal_names_the_goals_own_piece_when_it_is_at_fault() {
    let (kb, ep, lib) = setup("tests/fixtures/wide-rim.robbie");
    let p = plan_world(&kb, &ep, &lib);
    let StopReason::Refused(why) = &p.stop else { panic!("{p:#?}") };
    assert!(why.ends_with("cannot be used with ?a = Stand, ?c = Rim: graspable(Rim) does not hold"), "{why}");
    assert!(!why.contains("no piece can be"), "{why}");
}

#[test]
fn running_out_of_budget_is_an_outcome_not_a_crash() {
    let (kb, ep, lib) = setup("facts/paper/fig6.robbie");
    let goal = ep.goal.clone().unwrap();
    let names = kb.schemata_for_goal(&goal.pred).unwrap();
    let schemata: Vec<&robbie::Schema> = names.iter().filter_map(|n| lib.schema(n)).collect();
    let p = robbie::plan(&ep.world, &goal, &lib, &schemata, Budget { nodes: 0, ..Budget::default() });
    assert!(matches!(p.stop, StopReason::OutOfBudget { nodes: 1, .. }), "{:?}", p.stop);
    let o = exhaustive_plan(&ep.world, &goal, &lib, Budget { nodes: 3, ..Budget::default() });
    assert!(matches!(o.stop, StopReason::OutOfBudget { .. }) && o.commands.is_none(), "{:?}", o.stop);
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["learn", "facts/paper/fig4.robbie"]).code, 0);
    let run = robbie_at(&store, &["plan", "facts/paper/fig6.robbie", "--nodes", "0"]);
    assert_eq!(run.code, 7, "running out of budget has its own exit code");
    assert!(run.stderr.contains("ran out of budget after 1 node(s)"), "{}", run.stderr);
}

mod random_placements {
    use super::*;
    use proptest::prelude::*;

    /// Figure 5's pieces at random places on the table (apart from each other).
    fn world_text(a: (i32, i32), c: (i32, i32), d: (i32, i32), turn: i32) -> String {
        format!(
            "episode random {{\n piece(A, base_block).\n piece(C, wheel).\n piece(D, peg).\n place(A, pose([{}, {}, 20], rot(z, {turn}))).\n place(C, pose([{}, {}, 10])).\n place(D, pose([{}, {}, 0])).\n goal(WheelAndPegAssembly(A, C)).\n}}\n",
            a.0, a.1, c.0, c.1, d.0, d.1
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]
        #[test]
        fn every_plan_replays_in_the_emulator_and_reaches_the_goal(
            ax in -200i32..-100, ay in -200i32..200, cx in -40i32..40, cy in 100i32..200, dx in 120i32..220, dy in -200i32..0, turn in 0i32..90
        ) {
            let (kb, _, lib) = setup("facts/paper/fig5.robbie");
            let text = world_text((ax, ay), (cx, cy), (dx, dy), turn);
            let doc = Doc::parse("random.robbie", &text).unwrap();
            // a start the load refuses (the base and the wheel interpenetrating, when they are
            // drawn close) is no world to plan
            prop_assume!(robbie::load_checked(&kb, &[doc], true).is_ok(), "not a physical start: {}", text);
            let ep = kb.episode("random").unwrap().unwrap();
            let p = plan_world(&kb, &ep, &lib);
            prop_assert_eq!(&p.stop, &StopReason::Verified, "{}", text);
            replays(&ep, &lib, &p);
        }
    }
}

#[test]
fn a_schema_learned_from_a_five_command_demonstration_plans_an_upside_down_world() {
    // learned from facts/examples/dowel.robbie, where the holder stood upright from the start;
    // here it is upside down under a lid, so the learned "holds from the start" subgoals must be
    // achieved: the lid moved aside, the holder turned over
    let kb = memory_store(&["facts/examples/dowel.robbie"]);
    let lib = library(&kb);
    let ep = kb.episode("pegdemo").unwrap().unwrap();
    let x = robbie::explain(&ep, &lib, robbie::ExplainConfig::default()).unwrap();
    let learned = robbie::generalize(&x, &ep, &lib).unwrap();
    assert!(learned.text.contains("subgoal(2, facing(?b, ?f2, up), any)."), "{}", learned.text);
    kb.store_learned(&learned).unwrap();
    let text = std::fs::read_to_string(root().join("facts/worlds/dowel-flipped.robbie")).unwrap();
    kb.load(&[Doc::parse("facts/worlds/dowel-flipped.robbie", &text).unwrap()], false).unwrap();
    let ep = kb.episode("pegworld").unwrap().unwrap();
    let lib = library(&kb);
    let p = plan_world(&kb, &ep, &lib);
    assert_eq!(p.stop, StopReason::Verified, "{p:#?}");
    assert!(p.commands.iter().any(|c| c.reason.contains("MoveAside(Lid, ")), "{p:#?}");
    replays(&ep, &lib, &p);
    assert_eq!(p.commands.len(), optimum(&ep, &lib, Merge::Fluents, 300), "{p:#?}");
}

/// The pinned plate: the holder starts upside down, so its socket is turned up (the
/// learned subgoal that merely held in training) before the plate is stacked on it; as long
/// as the exact optimum over the same generators.
#[test]
fn a_pinned_plate_whose_holder_starts_upside_down_is_planned() {
    let (kb, ep, lib) = setup("facts/worlds/pinned-plate.robbie");
    let p = plan_world(&kb, &ep, &lib);
    assert_eq!(p.stop, StopReason::Verified, "{p:#?}");
    replays(&ep, &lib, &p);
    let turn = p.commands.iter().position(|c| c.reason.contains("OrientFeatureUp(Holder, socket)")).unwrap_or_else(|| panic!("{p:#?}"));
    let stack = p.commands.iter().position(|c| c.reason.contains("StackAligned(Plate, bore, Holder, socket)")).unwrap_or_else(|| panic!("{p:#?}"));
    assert!(turn < stack, "{p:#?}");
    assert_eq!(p.commands.len(), optimum(&ep, &lib, Merge::Exact, 600), "{p:#?}");
}

/// The base upside down with the spindle standing on it, the gear under a crate on a tray:
/// the plan is the oracle's optimum.
#[test]
fn an_upturned_base_carrying_the_peg_is_planned_at_the_optimum() {
    check("facts/worlds/upturned-rider.robbie", 23, Some((Merge::Fluents, 1_000)));
}

/// Merging states by their fluents, poses aside, loses nothing on these worlds: the exact
/// search (only equal emulator states merged) finds a plan of the same length.
#[test]
fn merging_states_by_fluents_keeps_the_exact_optimum() {
    for (rel, nodes) in [("facts/paper/fig5.robbie", 100), ("facts/paper/fig6.robbie", 2_000), ("facts/worlds/square-peg.robbie", 300), ("facts/worlds/decoy.robbie", 600), ("facts/worlds/lying.robbie", 2_000)] {
        let (_, ep, lib) = setup(rel);
        assert_eq!(optimum(&ep, &lib, Merge::Fluents, nodes), optimum(&ep, &lib, Merge::Exact, nodes), "{rel}");
    }
}

/// Retrieval through concept definitions and conjunctive goals, from the CLI: the joint itself
/// (`RevoluteJoint(A, C)`) finds the schema learned for the concept defined as it, and two
/// assemblies asked for with `--goal "X, Y"` are planned with the single-assembly schema.
#[test]
fn the_cli_retrieves_through_definitions_and_plans_a_conjunction() {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["learn", "facts/paper/fig4.robbie"]).code, 0);
    let run = robbie_at(&store, &["plan", "facts/paper/fig6.robbie", "--goal", "RevoluteJoint(A, C)", "--json"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let j: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    assert_eq!(j["schema"], "MakeWheelAndPegAssembly");
    assert_eq!(j["verified"], true);
    let world = dir.path().join("two.robbie");
    std::fs::write(
        &world,
        "shape(hub, difference(block(56, 56, 36), named(socket, at(cylinder(9, 22), pose([0, 0, 11]))))).\n\
         shape(disc, difference(cylinder(34, 16), named(bore, cylinder(11, 22)))).\n\
         shape(pin, union(named(shaft, at(cylinder(9, 40), pose([0, 0, 20]))), named(head, at(cylinder(16, 8), pose([0, 0, 44]))))).\n\
         episode two {\n piece(H1, hub).\n piece(D1, disc).\n piece(P1, pin).\n piece(H2, hub).\n piece(D2, disc).\n piece(P2, pin).\n\
         place(H1, pose([-180, -100, 18])).\n place(D1, pose([0, -100, 8])).\n place(P1, pose([180, -100, 0])).\n\
         place(H2, pose([-180, 120, 18])).\n place(D2, pose([0, 120, 8])).\n place(P2, pose([180, 120, 0])).\n}\n",
    )
    .unwrap();
    let w = world.display().to_string();
    let run = robbie_at(&store, &["plan", &w, "--goal", "RevoluteJoint(H1, D1), RevoluteJoint(H2, D2)", "--json"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let j: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    assert_eq!(j["verified"], true);
    assert_eq!(j["goal"], "RevoluteJoint(H1, D1), RevoluteJoint(H2, D2)");
    let typo = robbie_at(&store, &["plan", &w, "--goal", "RevoluteJoint(H1, D1), RevoluteJoint(H2, D3)"]);
    assert_eq!(typo.code, 2, "a piece the world does not have is a usage error: {}", typo.stderr);
    assert!(typo.stderr.contains("--goal names `D3`, which is not a piece of two (did you mean `D1`?); its pieces: H1, D1, P1, H2, D2, P2"), "{}", typo.stderr);
    let bad = robbie_at(&store, &["plan", &w, "--goal", "RevoluteJoint(H1, D1), Nothing(H2)"]);
    assert_ne!(bad.code, 0);
    assert!(bad.stderr.contains("Nothing"), "{}", bad.stderr);
}

/// The worlds of `facts/worlds/` written to be refused (each file's header says why; each has
/// its own test of the refusal): no library plans them.
const REFUSED_WORLDS: [&str; 6] =
    ["fat-only.robbie", "hex-too-big.robbie", "keyed-round-gear.robbie", "long-pin.robbie", "self-peg.robbie", "square-too-big.robbie"];

/// A plan is verified on the numbers the planner computed; the user gets it as text, numbers
/// rounded to 1e-6. Every world of `facts/worlds/`, but those written to be refused, plans with
/// one of the libraries below, and its plan, saved with `--save` and read back, runs in the
/// emulator as written (no command refused, `simulate` exits 0) and its explanation reaches the
/// goal; a world that plans with none of them, and is not one of [`REFUSED_WORLDS`], fails the
/// test (it skipped keyed-hub.robbie, whose lesson none of its libraries had). Regression: the
/// half turn that rights an upturned base (`upturned-rider.robbie`) was refused on replay, its
/// rounded level approach read as from below.
#[test]
fn every_saved_plan_replays_as_written() {
    // four libraries: the paper's unit; that unit with the two-assembly schema learned on it
    // (whose example's shapes clash with some worlds' names, as knowledge is shared); the
    // dowel; the keyed hub
    let dir = scratch();
    let lessons: [&[&str]; 4] = [
        &["facts/paper/fig4.robbie"],
        &["facts/paper/fig4.robbie", "facts/examples/twin-rotors.robbie"],
        &["facts/examples/dowel.robbie"],
        &["facts/examples/keyed.robbie"],
    ];
    let stores: Vec<std::path::PathBuf> = (0..lessons.len()).map(|i| dir.path().join(format!("store{i}"))).collect();
    for (store, demos) in stores.iter().zip(lessons) {
        for demo in demos {
            let l = robbie_at(store, &["learn", demo]);
            assert_eq!(l.code, 0, "{demo}: {}", l.stderr);
        }
    }
    let mut worlds: Vec<String> = std::fs::read_dir(root().join("facts/worlds"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".robbie"))
        .collect();
    worlds.sort();
    for w in REFUSED_WORLDS {
        assert!(worlds.iter().any(|x| x == w), "{w} is listed as refused but is not in facts/worlds/");
    }
    let mut planned = Vec::new();
    for w in &worlds {
        let saved = dir.path().join(format!("{w}.plan.robbie"));
        let s = saved.display().to_string();
        let mut codes = Vec::new();
        let store = stores.iter().find(|st| {
            let code = robbie_at(st, &["plan", &format!("facts/worlds/{w}"), "--save", &s]).code;
            codes.push(code);
            code == 0
        });
        let refused = REFUSED_WORLDS.contains(&w.as_str());
        let Some(store) = store else {
            assert!(refused, "{w}: no library plans it (exit codes {codes:?}) and it is not one of the worlds written to be refused");
            assert!(codes.iter().all(|&c| c == 6), "{w}: refused, but not as a plan is (exit 6): {codes:?}");
            continue;
        };
        assert!(!refused, "{w}: written to be refused, but the library of {:?} plans it", lessons[codes.len() - 1]);
        let sim = robbie_at(store, &["simulate", &s]);
        assert_eq!(sim.code, 0, "{w}: the saved plan does not replay: {}", sim.stderr);
        let x = robbie_at(store, &["explain", &s, "--json"]);
        assert_eq!(x.code, 0, "{w}: {}", x.stderr);
        let j: serde_json::Value = serde_json::from_str(&x.stdout).unwrap();
        assert_eq!(j["achieved"], true, "{w}: the saved plan does not reach its goal");
        planned.push(w.as_str());
    }
    assert_eq!(planned.len(), worlds.len() - REFUSED_WORLDS.len(), "planned: {planned:?}");
}

/// A demonstration of our own: robbie's plan for `upturned-rider.robbie`, saved, where the base
/// had to be cleared before it was turned over. The schema learned from it has `clear(?a)` as a
/// subgoal, a means to turning the base; stacking the wheel on the base undoes it, as it must.
/// Regression: every world was refused, "clear(A) undone again by later subgoals".
#[test]
fn a_subgoal_that_is_a_means_to_a_later_one_may_be_undone_by_it() {
    let dir = scratch();
    let teacher = dir.path().join("teacher");
    assert_eq!(robbie_at(&teacher, &["learn", "facts/paper/fig4.robbie"]).code, 0);
    let demo = dir.path().join("demo.robbie").display().to_string();
    let run = robbie_at(&teacher, &["plan", "facts/worlds/upturned-rider.robbie", "--save", &demo]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let store = dir.path().join("store");
    let learned = robbie_at(&store, &["learn", &demo]);
    assert_eq!(learned.code, 0, "{}", learned.stderr);
    assert!(learned.stdout.contains("clear(?a), MoveAside("), "{}", learned.stdout);
    for world in ["facts/paper/fig5.robbie", "facts/paper/fig6.robbie", "facts/worlds/buried.robbie"] {
        let saved = dir.path().join("plan.robbie").display().to_string();
        let run = robbie_at(&store, &["plan", world, "--save", &saved]);
        assert_eq!(run.code, 0, "{world}: {}", run.stderr);
        assert_eq!(robbie_at(&store, &["simulate", &saved]).code, 0, "{world}");
    }
}

/// A schema learned from three assemblies in one demonstration (nine pieces, 33 commands)
/// has object concepts of sixteen roles, more bindings than any budget enumerates: its own
/// training episode is explained again with it in the library, its roles classify a fresh
/// nine-piece world, and that world is planned and replays. Regression: every rule
/// evaluation (the goal test, the explanation, classify) evaluated the whole library and
/// stopped at its budget, "the rule that keeps growing: BracketForThreePulleys(..)".
#[test]
fn a_schema_of_three_assemblies_explains_its_lesson_and_plans_nine_pieces() {
    let (kb, ep, lib) = setup_from("tests/fixtures/three-pulleys.robbie", "tests/fixtures/three-pulleys-world.robbie");
    let train = kb.episode("three_pulleys").unwrap().unwrap();
    let x = robbie::explain(&train, &lib, robbie::ExplainConfig::default()).unwrap();
    assert!(x.achieved, "{}", x.to_text());
    let p = plan_world(&kb, &ep, &lib);
    assert_eq!(p.stop, StopReason::Verified, "{p:#?}");
    replays(&ep, &lib, &p);
    // as a user runs it: learned with its concepts, which classify reads
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["learn", "tests/fixtures/three-pulleys.robbie"]).code, 0);
    for args in [
        vec!["explain", "three_pulleys"],
        vec!["classify", "tests/fixtures/three-pulleys-world.robbie"],
        vec!["plan", "tests/fixtures/three-pulleys-world.robbie"],
    ] {
        let run = robbie_at(&store, &args);
        assert_eq!(run.code, 0, "robbie {}: {}{}", args.join(" "), run.stdout, run.stderr);
    }
}

/// A pulley on its edge, its eye along the long side of a bracket no narrower than the
/// pulley: the quarter turn that lays it flat, folded into the transfer from a grasp from
/// above, would put a finger in the bracket's top; it is grasped from the side along its eye,
/// so that the turn ends approaching from above (the exact oracle's length, same generators).
/// Regression: refused, "the first finger would end in piece H".
#[test]
fn a_pulley_on_its_edge_is_grasped_from_the_side_to_be_laid_flat_on_the_bracket() {
    let (kb, ep, lib) = setup_from("tests/fixtures/crate-on-bracket.robbie", "tests/fixtures/pulley-on-its-edge.robbie");
    let p = plan_world(&kb, &ep, &lib);
    assert_eq!(p.stop, StopReason::Verified, "{p:#?}");
    replays(&ep, &lib, &p);
    // the pulley's grasp approaches horizontally, its put-down from above
    let grasp = p.commands.windows(2).find_map(|w| match (&w[0].command, &w[1].command) {
        (robbie::Command::MoveTo(h), robbie::Command::Close) if w[0].reason.contains("StackAligned") => Some(*h),
        _ => None,
    });
    let grasp = grasp.unwrap_or_else(|| panic!("{p:#?}"));
    assert!((grasp.rotation * nalgebra::Vector3::z()).z.abs() < 1e-6, "not from the side: {grasp:?}");
    assert_eq!(p.commands.len(), optimum(&ep, &lib, Merge::Exact, 400), "{p:#?}");
}
