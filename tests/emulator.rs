//! The emulator through `robbie simulate --json`: the paper's episode step by step, a second assembly, negative physics.

use crate::support::*;
use serde_json::Value;

/// Simulate `file` (relative to the repo, or absolute) on a fresh store; the JSON and exit code.
fn simulate(file: &str) -> (Value, i32, String) {
    let dir = scratch();
    let run = robbie_at(&dir.path().join("store"), &["simulate", file, "--json"]);
    let json = serde_json::from_str(&run.stdout).unwrap_or(Value::Null);
    (json, run.code, run.stderr)
}

/// After command `step`, the state holds every fact of `present` and none of `absent`
/// (facts written without their time argument).
fn check(json: &Value, step: usize, present: &[&str], absent: &[&str]) {
    let s = &json["steps"][step - 1];
    assert_eq!(s["index"], step);
    let facts: Vec<String> = s["facts"].as_array().unwrap().iter().map(|f| f.as_str().unwrap().to_string()).collect();
    let untimed: Vec<String> = facts
        .iter()
        .map(|f| {
            let (pred, rest) = f.split_once('(').unwrap();
            match rest.split_once(", ") {
                Some((_, tail)) => format!("{pred}({tail}"),
                None => pred.to_string(),
            }
        })
        .collect();
    for p in present {
        assert!(untimed.iter().any(|f| f == p), "after {step}: {p} missing; state: {untimed:#?}");
    }
    for a in absent {
        assert!(!untimed.iter().any(|f| f == a), "after {step}: {a} should not hold");
    }
}

fn outcome(json: &Value, step: usize) -> String {
    json["steps"][step - 1]["outcome"].as_str().unwrap().to_string()
}

#[test]
fn the_papers_episode_step_by_step() {
    let (j, code, err) = simulate("facts/paper/fig4.robbie");
    assert_eq!(code, 0, "{err}");
    assert_eq!(j["steps"].as_array().unwrap().len(), 19);
    for i in 1..=19 {
        assert_eq!(outcome(&j, i), if i == 10 { "done; D fell 20.000 mm onto piece B" } else { "done" }, "command {i}");
    }
    check(&j, 2, &["holding(A)"], &["empty"]);
    check(&j, 4, &["on(A, table)", "facing(A, socket, up)", "upright(A)", "empty"], &["holding(A)"]);
    check(&j, 6, &["holding(D)"], &["on(D, C)"]);
    check(&j, 10, &["on(D, B)", "empty"], &[]);
    check(&j, 14, &["on(C, A)", "coaxial(C, bore, A, socket)", "coaxial(A, socket, C, bore)"], &[]);
    check(&j, 17, &["coaxial(D, shaft, A, socket)", "coaxial(D, shaft, C, bore)"], &["inserted(D, shaft, A, socket, 20)"]);
    check(
        &j,
        19,
        &[
            "inserted(D, shaft, A, socket, 20)",
            "inserted(D, shaft, C, bore, 20)",
            "on(C, A)",
            "on(A, table)",
            "empty",
            "gripper(open)",
            "travel(C, bore, D, shaft, 0, hard, 5, hard)",
            "fit(D, shaft, A, socket, snug)",
            "fit(D, shaft, C, bore, loose)",
        ],
        &["holding(D)"],
    );
    assert_eq!(j["steps"][18]["holding"], Value::Null);
    assert_eq!(j["steps"][15]["holding"], "D");
}

#[test]
fn a_second_assembly_with_other_names_and_sizes() {
    let (j, code, err) = simulate("facts/examples/axle.robbie");
    assert_eq!(code, 0, "{err}");
    check(&j, 4, &["on(Pulley, Plate)", "coaxial(Pulley, hub, Plate, pocket)"], &[]);
    check(&j, 7, &["coaxial(Pin, stem, Pulley, hub)"], &["inserted(Pin, stem, Pulley, hub, 12)"]);
    check(
        &j,
        9,
        &[
            "inserted(Pin, stem, Plate, pocket, 15)",
            "inserted(Pin, stem, Pulley, hub, 12)",
            "travel(Pulley, hub, Pin, stem, 0, hard, 3, hard)",
            "on(Pulley, Plate)",
            "empty",
        ],
        &[],
    );
}

/// A small world of our own: a base with a socket, a ring with a bore on it, and a peg.
fn world(peg_radius: f64, peg_x: f64, commands: &str) -> String {
    format!(
        "shape(base2, difference(block(50, 50, 20), named(well, at(cylinder(5, 14), pose([0, 0, 7]))))).\n\
         shape(ring2, difference(cylinder(20, 10), named(eye, cylinder(6, 14)))).\n\
         episode neg {{\n\
             piece(Base, base2).\n\
             piece(Ring, ring2).\n\
             piece(Peg, union(named(rod, at(cylinder({peg_radius}, 25), pose([0, 0, 12.5]))), named(knob, at(cylinder(9, 5), pose([0, 0, 27.5]))))).\n\
             place(Base, pose([0, 0, 10])).\n\
             place(Ring, pose([0, 0, 25])).\n\
             place(Peg, pose([120, 0, 0])).\n\
             command(1, move_to(pose([120, 0, 27.5], rot(x, 180)))).\n\
             command(2, close).\n\
             command(3, move_to(pose([{peg_x}, 0, 62.5], rot(x, 180)))).\n\
             {commands}\n\
         }}\n"
    )
}

fn simulate_text(text: &str) -> (Value, i32, String) {
    let dir = scratch();
    let f = dir.path().join("neg.robbie");
    std::fs::write(&f, text).unwrap();
    let run = robbie_at(&dir.path().join("store"), &["simulate", &f.display().to_string(), "--json"]);
    (serde_json::from_str(&run.stdout).unwrap_or(Value::Null), run.code, run.stderr)
}

#[test]
fn a_fitting_peg_goes_in_by_translate() {
    // peg bottom at 35 (ring top 30): 25 down puts it on the well floor (z 10)
    let (j, code, err) = simulate_text(&world(5.0, 0.0, "command(4, translate([0, 0, -1], 25)).\ncommand(5, open)."));
    assert_eq!(code, 0, "{err}");
    assert_eq!(outcome(&j, 4), "done");
    check(&j, 5, &["inserted(Peg, rod, Base, well, 10)", "inserted(Peg, rod, Ring, eye, 10)", "on(Peg, Base)"], &[]);
}

#[test]
fn a_peg_too_thick_for_the_bore_stops_on_the_rim() {
    let (j, code, err) = simulate_text(&world(6.5, 0.0, "command(4, translate([0, 0, -1], 25))."));
    assert_eq!(code, 0, "{err}");
    assert!(outcome(&j, 4).starts_with("stopped at contact with piece Ring after 5.000 of 25"), "{}", outcome(&j, 4));
    check(&j, 4, &["holding(Peg)"], &["inserted(Peg, rod, Ring, eye, 10)"]);
}

#[test]
fn a_misaligned_insertion_is_stopped() {
    let (j, code, err) = simulate_text(&world(5.0, 3.0, "command(4, translate([0, 0, -1], 25))."));
    assert_eq!(code, 0, "{err}");
    assert!(outcome(&j, 4).starts_with("stopped at contact with piece Ring"), "{}", outcome(&j, 4));
    assert!(!outcome(&j, 4).contains("after 25"));
}

#[test]
fn move_to_cannot_end_in_an_inserted_pose() {
    let (j, code, err) = simulate_text(&world(5.0, 0.0, "command(4, move_to(pose([0, 0, 37.5], rot(x, 180))))."));
    assert_eq!(code, 5, "a refused command exits 5");
    assert!(err.contains("command 4 (move_to(pose([0, 0, 37.5], rot(x, 180)))) could not be executed"), "{err}");
    assert!(outcome(&j, 4).starts_with("refused"), "{}", outcome(&j, 4));
    check(&j, 4, &["holding(Peg)"], &["inserted(Peg, rod, Base, well, 10)"]);
}

#[test]
fn a_released_piece_lands_on_the_highest_support_below_it() {
    // released high above the ring, off the bore: it lands on the ring, not the base or table
    let text = world(5.0, 10.0, "command(4, open).").replace("pose([10, 0, 62.5]", "pose([12, 0, 120]");
    let (j, code, err) = simulate_text(&text);
    assert_eq!(code, 0, "{err}");
    check(&j, 4, &["on(Peg, Ring)", "empty"], &["on(Peg, Base)", "on(Peg, table)"]);
    assert!(outcome(&j, 4).contains("Peg fell"), "{}", outcome(&j, 4));
}

#[test]
fn the_open_fingers_cannot_reach_around_a_piece_wider_than_the_opening() {
    // The fingers open to 100 mm; across the slab's 150 mm they would end inside it.
    let text = "episode wide {\n piece(Slab, block(150, 40, 10)).\n place(Slab, pose([0, 0, 5])).\n command(1, move_to(pose([0, 0, 5], rot(x, 180)))).\n command(2, close).\n}\n";
    let (j, code, err) = simulate_text(text);
    assert_eq!(code, 5, "{err}");
    assert!(err.contains("command 1 (move_to(pose([0, 0, 5], rot(x, 180)))) could not be executed: the first finger would end in piece Slab"), "{err}");
    assert!(outcome(&j, 2).starts_with("closed on nothing"), "{}", outcome(&j, 2));
    check(&j, 2, &["empty", "gripper(closed)", "on(Slab, table)"], &["holding(Slab)"]);
}

#[test]
fn json_steps_carry_the_gripper_and_the_events() {
    let (j, code, err) = simulate("facts/paper/fig4.robbie");
    assert_eq!(code, 0, "{err}");
    let step = |i: usize| &j["steps"][i - 1];
    // Closed across A's two faces normal to X (60 mm apart) at A's centre, approaching down.
    let g = &step(2)["gripper"];
    assert_eq!(g["holding"], "A");
    assert!((g["opening"].as_f64().unwrap() - 60.0).abs() < 0.02, "{g}");
    assert_eq!(g["pose"]["p"], serde_json::json!([-150.0, 0.0, 30.0]));
    assert_eq!(g["pose"]["axis"], serde_json::json!([1.0, 0.0, 0.0]));
    assert_eq!(g["pose"]["deg"], 180.0);
    // Released, D falls onto B: an event; the fingers open wide.
    assert_eq!(step(10)["gripper"]["opening"], 100.0);
    assert_eq!(step(10)["gripper"]["holding"], serde_json::Value::Null);
    let fell = &step(10)["events"][0];
    assert_eq!((fell["event"].as_str(), fell["piece"].as_str(), fell["onto"].as_str()), (Some("fell"), Some("D"), Some("piece B")));
    assert!((fell["distance"].as_f64().unwrap() - 20.0).abs() < 1e-6);
    assert!(step(1)["events"].as_array().unwrap().is_empty());
    // The headless peg is pushed until a fingertip touches the wheel, 5 mm short: the event
    // names the finger.
    let (j, code, err) = simulate("facts/examples/headless.robbie");
    assert_eq!(code, 0, "{err}");
    let stop = &j["steps"][17]["events"][0];
    assert_eq!((stop["event"].as_str(), stop["body"].as_str(), stop["blocker"].as_str()), (Some("stopped"), Some("the first finger"), Some("piece C")));
    assert!((stop["travelled"].as_f64().unwrap() - 45.0).abs() < 1e-6, "{stop}");
}

#[test]
fn a_piece_held_at_the_start_on_purpose_is_not_floating() {
    let world = |extra: &str| {
        format!(
            "episode held {{\n piece(Cube, block(30, 30, 30)).\n place(Cube, pose([0, 0, 100])).\n {extra}\n command(1, translate([0, 0, -1], 200)).\n command(2, open).\n}}\n"
        )
    };
    let (_, code, err) = simulate_text(&world(""));
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("piece Cube rests on nothing at the start: it would fall 85.000 mm onto the table"), "{err}");
    let (j, code, err) = simulate_text(&world("gripper_start(pose([0, 0, 100], rot(x, 180)), closed).\n start_holding(Cube)."));
    assert_eq!(code, 0, "{err}");
    // Lowered until the cube touches the table (85 mm), then released where it stands.
    assert!(outcome(&j, 1).starts_with("stopped at contact with the table after 85.000"), "{}", outcome(&j, 1));
    check(&j, 2, &["on(Cube, table)", "empty"], &[]);
}

/// Regression: figure 6 "assembled" in 9 commands by turning A over in place under C and D
/// (the point gripper inside A, the stack left in the air). Neither a grasp of A from above
/// (the gripper's body would end in the stack) nor from the side (C rests loose on A and would slide off
/// the turn) is allowed now.
#[test]
fn the_nine_command_in_place_flip_of_figure_6_is_refused() {
    let fig6 = std::fs::read_to_string(root().join("facts/paper/fig6.robbie")).unwrap();
    let with = |grasp: &str| {
        let cmds = format!(
            "    command(1, move_to({grasp})).\n    command(2, close).\n    command(3, rotate([1, 0, 0], 180)).\n    command(4, open).\n\
             command(5, move_to(pose([25, 0, 110], rot(x, 180)))).\n    command(6, close).\n\
             command(7, move_to(pose([0, 0, 120], rot(x, 180)))).\n    command(8, translate([0, 0, -1], 50)).\n    command(9, open).\n}}\n"
        );
        let end = fig6.rfind('}').unwrap();
        format!("{}{}", &fig6[..end], cmds.replace("}}", "}"))
    };
    let (j, code, err) = simulate_text(&with("pose([0, 0, 20], rot(x, 180))"));
    assert_eq!(code, 5, "{err}");
    // From above, the open fingers clear C (radius 40) but the palm, 45 mm up, meets D.
    assert_eq!(outcome(&j, 1), "refused: the palm would end in piece D");
    let side = "pose([0, 0, 20], rot(x, 90), rot(z, 90))";
    let (j, code, err) = simulate_text(&with(side));
    assert_eq!(code, 5, "{err}");
    assert_eq!(outcome(&j, 2), "done");
    assert!(outcome(&j, 3).starts_with("refused: C rests loose"), "{}", outcome(&j, 3));
    check(&j, 9, &["on(A, table)", "on(C, A)"], &["facing(A, socket, up)", "inserted(D, shaft, A, socket, 20)"]);
}

/// A square shaft goes into a square socket only with its sides lined up: the key of a world of
/// our own, carried over the socket turned by each angle and lowered, is inserted down to the
/// floor at a multiple of the square's quarter turn and stopped on the base's top otherwise.
#[test]
fn a_square_shaft_enters_a_square_socket_only_lined_up() {
    let world = |turn: i32| {
        format!(
            "shape(square_socket_block, difference(block(70, 50, 36), named(socket, at(block(16.4, 16.4, 22), pose([0, 0, 11]))))).\n\
             shape(square_peg, union(named(shaft, at(block(16, 16, 40), pose([0, 0, 20]))), named(head, at(cylinder(17, 10), pose([0, 0, 45]))))).\n\
             episode sq {{\n\
                 piece(Plinth, square_socket_block).\n\
                 piece(Key, square_peg).\n\
                 place(Plinth, pose([0, 0, 18])).\n\
                 place(Key, pose([120, 0, 0])).\n\
                 command(1, move_to(pose([120, 0, 45], rot(x, 180)))).\n\
                 command(2, close).\n\
                 command(3, move_to(pose([0, 0, 91], rot(x, 180), rot(z, {turn})))).\n\
                 command(4, translate([0, 0, -1], 28)).\n\
             }}\n"
        )
    };
    for (turn, lined_up) in [(0, true), (90, true), (-180, true), (30, false), (45, false), (-8, false)] {
        let (j, code, err) = simulate_text(&world(turn));
        assert_eq!(code, 0, "{err}");
        if lined_up {
            assert_eq!(outcome(&j, 4), "done", "turned {turn}");
            check(&j, 4, &["inserted(Key, shaft, Plinth, socket, 18)", "fit(Key, shaft, Plinth, socket, snug)"], &[]);
        } else {
            // the tip, 10 mm above the top, stops on it
            assert!(outcome(&j, 4).starts_with("stopped at contact with piece Plinth after 10.000 of 28"), "turned {turn}: {}", outcome(&j, 4));
            check(&j, 4, &["holding(Key)", "coaxial(Key, shaft, Plinth, socket)"], &["inserted(Key, shaft, Plinth, socket, 18)"]);
        }
    }
}

/// The table holds a piece only within its area (`table(..)` in the domain facts): a crate let
/// go overhanging the edge, its centre over the table, stays; one whose centre is past the
/// edge would fall off, and the open is refused with the table's extent (regression: the
/// table's plane held it anywhere, and a start placed past the edge loaded:
/// tests/bad/start_past_table_edge.robbie).
#[test]
fn the_table_holds_a_piece_only_within_its_area() {
    let (j, code, err) = simulate("tests/fixtures/past-table-edge.robbie");
    assert_eq!(code, 5, "{err}");
    assert_eq!(outcome(&j, 4), "done; Crate fell 1.000 mm onto the table");
    check(&j, 4, &["on(Crate, table)", "empty"], &[]);
    assert!(
        err.contains("command 8 (open) could not be executed: Crate would not stay on the table: its centre is 15.000 mm outside its contact with the table (the table is x -300 to 300, y -300 to 300 mm"),
        "{err}"
    );
    check(&j, 8, &["holding(Crate)"], &["on(Crate, table)"]);
}
