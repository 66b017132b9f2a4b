//! The arm is physically honest: every episode and every plan in `facts/`, and plans for
//! random worlds, replayed with a brute-force check after each command and along each
//! Translate and Rotate: no gripper part nor piece in the table or in another piece (the
//! fingers may touch the piece they hold), and the approach never from below.

use crate::plan::{plan_world, setup};
use crate::support::*;
use nalgebra::{Translation3, UnitQuaternion};
use robbie::{approach_up, gripper_parts, Command, Emulator, Holes, Jaws, Pose, PieceId, World};

/// Samples of each Translate and Rotate checked between its start and end.
const SWEEP_SAMPLES: usize = 24;

/// What is wrong with a state: every pair tested, no broad phase, no carried set.
fn violation(emu: &Emulator, hotspot: &Pose, jaws: Jaws, poses: &[Pose]) -> Option<String> {
    let model = emu.model();
    if approach_up(hotspot) {
        return Some(String::from("the approach points up"));
    }
    let held = emu.holding();
    for part in gripper_parts(emu.gripper(), jaws) {
        let w = hotspot * part.pose;
        if model.interpenetrate_prim_table(&part.shape, &w) {
            return Some(format!("the {} is in the table", part.name));
        }
        for (i, pose) in poses.iter().enumerate() {
            let q = PieceId(i as u32);
            if part.finger && Some(q) == held {
                continue;
            }
            if model.interpenetrate_prim_piece(&part.shape, &w, q, pose) {
                return Some(format!("the {} is in piece {}", part.name, emu.name(q)));
            }
        }
    }
    for (i, pose) in poses.iter().enumerate() {
        let p = PieceId(i as u32);
        if model.interpenetrate_piece_table(p, pose) {
            return Some(format!("piece {} is in the table", emu.name(p)));
        }
        for (j, qpose) in poses.iter().enumerate().skip(i + 1) {
            let q = PieceId(j as u32);
            if model.interpenetrate_piece_piece(p, pose, q, qpose, Holes::Honoured) {
                return Some(format!("pieces {} and {} interpenetrate", emu.name(p), emu.name(q)));
            }
        }
    }
    None
}

/// Replay `commands` from the world's start; the first violation, naming the command.
pub fn physical(world: &World, commands: &[Command]) -> Result<(), String> {
    let mut emu = Emulator::new(world).map_err(|e| e.to_string())?;
    if let Some(v) = violation(&emu, emu.hotspot(), emu.jaws(), emu.poses()) {
        return Err(format!("at the start: {v}"));
    }
    for (i, c) in commands.iter().enumerate() {
        let (h0, p0, jaws) = (*emu.hotspot(), emu.poses().to_vec(), emu.jaws());
        emu.step(c);
        let (h1, p1) = (*emu.hotspot(), emu.poses().to_vec());
        let at = |what: String| format!("command {} ({}): {what}", i + 1, robbie::command_text(c));
        if let Some(v) = violation(&emu, &h1, emu.jaws(), &p1) {
            return Err(at(v));
        }
        // Along a Translate or Rotate, the moved pieces go with the hotspot (what fell after
        // it is not moved by the arm: it is left where the motion ended).
        if matches!(c, Command::Translate { .. } | Command::Rotate { .. }) {
            let m = h1 * h0.inverse();
            let rides: Vec<bool> = p0.iter().zip(&p1).map(|(a, b)| (m * a).translation.vector.metric_distance(&b.translation.vector) < 1e-6 && a != b).collect();
            for k in 1..SWEEP_SAMPLES {
                let t = k as f64 / SWEEP_SAMPLES as f64;
                let q = UnitQuaternion::identity().slerp(&m.rotation, t);
                let o = h0.translation.vector;
                let shift = (h1.translation.vector - o) * t;
                let mt = Translation3::from(o + shift) * q * Translation3::from(-o);
                let mt = Pose::from_parts(Translation3::from(mt.translation.vector), mt.rotation);
                let poses: Vec<Pose> = p0.iter().zip(&rides).map(|(p, r)| if *r { mt * p } else { *p }).collect();
                if let Some(v) = violation(&emu, &(mt * h0), jaws, &poses) {
                    return Err(at(format!("{:.0}% of the way: {v}", t * 100.0)));
                }
            }
        }
    }
    Ok(())
}

#[test]
fn every_episode_in_facts_is_physical() {
    let mut files = Vec::new();
    for dir in ["facts/paper", "facts/examples", "facts/worlds"] {
        for e in std::fs::read_dir(root().join(dir)).unwrap() {
            files.push(format!("{dir}/{}", e.unwrap().file_name().to_string_lossy()));
        }
    }
    files.sort();
    let mut n = 0;
    for f in &files {
        let kb = memory_store(&[f.as_str()]);
        for name in kb.episode_names().unwrap() {
            let ep = kb.episode(&name).unwrap().unwrap();
            physical(&ep.world, &ep.commands).unwrap_or_else(|e| panic!("{f}, episode {name}: {e}"));
            n += 1;
        }
    }
    assert!(n >= 12, "{n} episodes");
}

#[test]
fn every_plan_for_the_figures_and_the_worlds_is_physical() {
    for rel in [
        "facts/paper/fig5.robbie",
        "facts/paper/fig6.robbie",
        "facts/worlds/buried.robbie",
        "facts/worlds/decoy.robbie",
        "facts/worlds/lying.robbie",
        "facts/worlds/square-peg.robbie",
    ] {
        let (kb, ep, lib) = setup(rel);
        let p = plan_world(&kb, &ep, &lib);
        assert_eq!(p.stop, robbie::StopReason::Verified, "{rel}");
        let cmds: Vec<Command> = p.commands.iter().map(|c| c.command.clone()).collect();
        physical(&ep.world, &cmds).unwrap_or_else(|e| panic!("{rel}: {e}"));
    }
}

/// The checker is not blind: a pose with the palm in a piece, and a turn that would carry a
/// finger through the table, are caught (here run on an emulator state built by hand).
#[test]
fn the_checker_finds_a_gripper_in_a_piece() {
    let kb = memory_store(&["facts/paper/fig6.robbie"]);
    let ep = kb.episode("fig6").unwrap().unwrap();
    let emu = Emulator::new(&ep.world).unwrap();
    let inside = Pose::from_parts(Translation3::new(0.0, 0.0, 20.0), UnitQuaternion::from_axis_angle(&nalgebra::Vector3::x_axis(), std::f64::consts::PI));
    let v = violation(&emu, &inside, Jaws::open(emu.gripper()), emu.poses());
    assert_eq!(v.as_deref(), Some("the palm is in piece D"));
    let below = Pose::from_parts(Translation3::new(200.0, 0.0, 10.0), UnitQuaternion::identity());
    assert_eq!(violation(&emu, &below, Jaws::open(emu.gripper()), emu.poses()).as_deref(), Some("the approach points up"));
}

/// The checker is honest for prismatic shapes: the square shaft of `facts/worlds/square-peg.robbie`
/// set down to the floor of the square socket is in the clear when its sides line up with the
/// socket's (in any of the four quarter turns) and caught in the base when turned between them.
#[test]
fn the_checker_finds_a_square_shaft_turned_in_a_square_socket() {
    let kb = memory_store(&["facts/worlds/square-peg.robbie"]);
    let ep = kb.episode("square_peg").unwrap().unwrap();
    let emu = Emulator::new(&ep.world).unwrap();
    let (plinth, key) = (ep.world.find("Plinth").unwrap(), ep.world.find("Key").unwrap());
    let base = emu.poses()[plinth.index()];
    let home = Pose::from_parts(Translation3::new(300.0, 300.0, 300.0), UnitQuaternion::from_axis_angle(&nalgebra::Vector3::x_axis(), std::f64::consts::PI));
    for (turn, caught) in [(0.0, false), (90.0, false), (270.0, false), (10.0, true), (45.0, true), (-20.0, true)] {
        let mut poses = emu.poses().to_vec();
        poses[key.index()] = base * UnitQuaternion::from_axis_angle(&nalgebra::Vector3::z_axis(), f64::to_radians(turn));
        let v = violation(&emu, &home, Jaws::open(emu.gripper()), &poses);
        assert_eq!(v.is_some(), caught, "turned {turn} degrees: {v:?}");
        if caught {
            assert_eq!(v.as_deref(), Some("pieces Plinth and Key interpenetrate"));
        }
    }
}

mod random_worlds {
    use super::*;
    use proptest::prelude::*;

    /// Figure 5's pieces at random places, the base upright or upside down, the peg on the
    /// table or on the wheel.
    fn world_text(a: (i32, i32, i32), flipped: bool, c: (i32, i32), d: (i32, i32)) -> String {
        let (az, arot) = if flipped { (20, ", rot(x, 180)") } else { (20, "") };
        format!(
            "episode random {{\n piece(A, base_block).\n piece(C, wheel).\n piece(D, peg).\n place(A, pose([{}, {}, {az}], rot(z, {}){arot})).\n place(C, pose([{}, {}, 10])).\n place(D, pose([{}, {}, 0])).\n goal(WheelAndPegAssembly(A, C)).\n}}\n",
            a.0, a.1, a.2, c.0, c.1, d.0, d.1
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]
        #[test]
        fn plans_for_random_worlds_are_physical(
            ax in -200i32..-100, ay in -200i32..200, turn in 0i32..90, flipped in any::<bool>(),
            cx in -40i32..40, cy in 100i32..200, dx in 120i32..220, dy in -200i32..0
        ) {
            let (kb, _, lib) = setup("facts/paper/fig5.robbie");
            let text = world_text((ax, ay, turn), flipped, (cx, cy), (dx, dy));
            kb.load(&[robbie::Doc::parse("random.robbie", &text).unwrap()], true).unwrap();
            let ep = kb.episode("random").unwrap().unwrap();
            // A start with pieces in each other is no world: `load` refuses it (checks.rs).
            prop_assume!(robbie::check_start(&ep.world).is_ok());
            let p = plan_world(&kb, &ep, &lib);
            prop_assert_eq!(&p.stop, &robbie::StopReason::Verified, "{}", text);
            let cmds: Vec<Command> = p.commands.iter().map(|c| c.command.clone()).collect();
            let r = physical(&ep.world, &cmds);
            prop_assert!(r.is_ok(), "{}\n{:?}", text, r);
        }
    }
}

mod random_commands {
    use super::*;
    use nalgebra::{Unit, Vector3};
    use proptest::prelude::*;

    /// A command from a small vocabulary: MoveTo from above to a grasp point or a spot, Close,
    /// Open, axis-aligned Translates and turns about Z or X.
    fn command() -> impl Strategy<Value = Command> {
        let down = |x: f64, y: f64, z: f64, yaw: f64| {
            Pose::from_parts(
                Translation3::new(x, y, z),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw.to_radians())
                    * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
            )
        };
        prop_oneof![
            // the middle of C, D's head, the middle of A (under C), from above
            (0usize..3, 0i32..4).prop_map(move |(k, yaw)| {
                let (x, y, z) = [(0.0, 0.0, 50.0), (150.0, 0.0, 50.0), (0.0, 0.0, 20.0)][k];
                Command::MoveTo(down(x, y, z, 45.0 * yaw as f64))
            }),
            (-60i32..200, -60i32..60, 0i32..130, 0i32..4).prop_map(move |(x, y, z, k)| Command::MoveTo(down(x as f64, y as f64, z as f64, 45.0 * k as f64))),
            Just(Command::Close),
            Just(Command::Open),
            (0usize..6, 1i32..60).prop_map(|(k, d)| {
                let v = [Vector3::x(), -Vector3::x(), Vector3::y(), -Vector3::y(), Vector3::z(), -Vector3::z()][k];
                Command::Translate { dir: Unit::new_normalize(v), distance: d as f64 }
            }),
            (any::<bool>(), -90i32..90).prop_map(|(about_z, deg)| Command::Rotate {
                axis: if about_z { Vector3::z_axis() } else { Vector3::x_axis() },
                degrees: deg as f64,
            }),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]
        /// On figure 5's stack, any command sequence keeps every state physical, a refused
        /// command changes nothing, and a replay gives the same trace.
        #[test]
        fn random_commands_keep_the_world_physical(cmds in proptest::collection::vec(command(), 1..10)) {
            let kb = memory_store(&["facts/paper/fig5.robbie"]);
            let ep = kb.episode("fig5").unwrap().unwrap();
            let r = physical(&ep.world, &cmds);
            prop_assert!(r.is_ok(), "{:?}\n{}", r, robbie::plan_text(&cmds));
            let mut emu = Emulator::new(&ep.world).unwrap();
            for c in &cmds {
                let before = emu.clone();
                let report = emu.step(c);
                if matches!(report.outcome, robbie::Outcome::Refused { .. }) {
                    prop_assert_eq!(emu.poses(), before.poses());
                    prop_assert_eq!(emu.hotspot(), before.hotspot());
                    prop_assert_eq!(emu.holding(), before.holding());
                    prop_assert_eq!(emu.jaws(), before.jaws());
                }
            }
            prop_assert_eq!(robbie::simulate(&ep.world, &cmds).unwrap(), robbie::simulate(&ep.world, &cmds).unwrap());
        }
    }
}
