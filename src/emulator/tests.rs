//! Tests of the arm emulator: the paper's 19-command episode to the end, the negative
//! physics (thick or misaligned pegs stop at the rim, MoveTo never inserts, releases land on
//! the highest support), the same on an assembly of our own, and the pose terms.

use nalgebra::{Unit, UnitQuaternion, Vector3};

use super::*;
use crate::lang::ast::Term;
use crate::solid::tests::{
    block, cyl, down, minus, named, own_world, paper_a, paper_c, paper_world, pos, rot_pose, world_of, at,
};
use crate::world::Solid;

// ---- helpers ----------------------------------------------------------------------------

fn fmt_term(t: &Term) -> String {
    match t {
        Term::Num(x, _) => format!("{x}"),
        Term::Sym(s, _) | Term::Var(s, _) => s.clone(),
        Term::Str(s, _) => format!("{s:?}"),
        Term::Compound(f, args, _) => format!("{f}({})", args.iter().map(fmt_term).collect::<Vec<_>>().join(", ")),
        Term::List(items, _) => format!("[{}]", items.iter().map(fmt_term).collect::<Vec<_>>().join(", ")),
        Term::Arith(..) => String::from("<arith>"),
    }
}

fn fmt_atom(a: &Atom) -> String {
    if a.args.is_empty() {
        a.pred.clone()
    } else {
        format!("{}({})", a.pred, a.args.iter().map(fmt_term).collect::<Vec<_>>().join(", "))
    }
}

/// The facts hold `present` and none of `absent` (facts written as text).
fn check_facts(facts: &[Atom], present: &[&str], absent: &[&str]) {
    let text: Vec<String> = facts.iter().map(fmt_atom).collect();
    for p in present {
        assert!(text.iter().any(|t| t == p), "missing {p} in\n{}", text.join("\n"));
    }
    for a in absent {
        assert!(!text.iter().any(|t| t == a), "unexpected {a} in\n{}", text.join("\n"));
    }
}

fn x() -> Unit<Vector3<f64>> {
    Vector3::x_axis()
}
fn y() -> Unit<Vector3<f64>> {
    Vector3::y_axis()
}
fn z() -> Unit<Vector3<f64>> {
    Vector3::z_axis()
}
fn neg(v: Unit<Vector3<f64>>) -> Unit<Vector3<f64>> {
    -v
}
fn tr(dir: Unit<Vector3<f64>>, distance: f64) -> Command {
    Command::Translate { dir, distance }
}
fn mv(p: Pose) -> Command {
    Command::MoveTo(p)
}

/// The hotspot pose that puts the held piece at `piece_pose`.
fn hotspot_for(emu: &Emulator, piece_pose: &Pose) -> Pose {
    let p = emu.holding().expect("holding");
    let offset = emu.hotspot().inv_mul(emu.pose(p).expect("pose"));
    piece_pose * offset.inverse()
}

fn run(emu: &mut Emulator, cmds: &[Command]) -> Vec<StepReport> {
    cmds.iter().map(|c| emu.step(c)).collect()
}

fn z_of(emu: &Emulator, name: &str) -> f64 {
    let p = emu.find(name).expect("piece");
    emu.pose(p).expect("pose").translation.vector.z
}

fn assert_done(r: &StepReport) {
    assert_eq!(r.outcome, Outcome::Done, "{r}");
}

fn assert_stopped(r: &StepReport, travelled: f64, blocker: &str) {
    match &r.outcome {
        Outcome::StoppedAtContact { travelled: t, blocker: b, .. } => {
            assert!((t - travelled).abs() < 1e-6, "{r}");
            assert_eq!(b.to_string(), blocker, "{r}");
        }
        _ => panic!("expected a stop at contact, got {r}"),
    }
}

// ---- the paper's episode ----------------------------------------------------------------

/// The 19 observed commands of paper-example.md.
fn paper_commands() -> Vec<Command> {
    // Closing along X, the axis A is turned about (as facts/paper/fig4.robbie says why).
    let grasp_a = down(-150.0, 0.0, 30.0);
    let turn = UnitQuaternion::from_axis_angle(&x(), 90f64.to_radians());
    let place_a = Pose::from_parts(nalgebra::Translation3::new(-100.0, -100.0, 20.0), turn * grasp_a.rotation);
    vec![
        mv(grasp_a),
        Command::Close,
        mv(place_a),
        Command::Open,
        mv(down(25.0, 150.0, 70.0)),
        Command::Close,
        tr(neg(x()), 150.0),
        tr(z(), 40.0),
        tr(y(), 100.0),
        Command::Open,
        mv(down(0.0, 150.0, 10.0)),
        Command::Close,
        mv(down(-100.0, -100.0, 50.0)),
        Command::Open,
        mv(down(-125.0, 250.0, 90.0)),
        Command::Close,
        mv(down(-100.0, -100.0, 120.0)),
        tr(neg(z()), 50.0),
        Command::Open,
    ]
}

#[test]
fn paper_episode_runs_to_the_assembly() {
    let trace = simulate(&paper_world(), &paper_commands()).expect("simulates");
    assert_eq!(trace.steps.len(), 19);
    check_facts(&trace.initial, &["on(0, D, C)", "on(0, A, table)", "empty(0)", "gripper(0, open)",
        "facing(0, D, shaft, down)", "pose(0, A, pose([-150, 0, 30], rot([-1, 0, 0], 90)))",
        "hotspot(0, pose([0, 0, 400], rot([1, 0, 0], 180)))"], &["facing(0, A, socket, up)"]);
    for (i, s) in trace.steps.iter().enumerate() {
        assert!(matches!(s.report.outcome, Outcome::Done), "command {}: {}", i + 1, s.report);
    }
    let facts = |t: usize| &trace.steps[t - 1].facts;
    check_facts(facts(2), &["holding(2, A)", "gripper(2, closed)"], &["on(2, A, table)"]);
    check_facts(facts(4), &["on(4, A, table)", "facing(4, A, socket, up)", "upright(4, A)", "empty(4)",
        "pose(4, A, pose([-100, -100, 20]))"], &[]);
    check_facts(facts(6), &["holding(6, D)"], &[]);
    check_facts(facts(10), &["on(10, D, B)", "pose(10, D, pose([-125, 250, 40]))"], &["on(10, D, table)"]);
    let fallen = &trace.steps[9].report.fallen;
    assert_eq!(fallen.len(), 1, "{}", trace.steps[9].report);
    assert!(fallen.first().is_some_and(|f| f.name == "D" && (f.distance - 20.0).abs() < 1e-6));
    check_facts(facts(14), &["on(14, C, A)", "coaxial(14, C, bore, A, socket)", "coaxial(14, A, socket, C, bore)",
        "facing(14, C, bore, up)", "facing(14, C, bore, down)"], &[]);
    check_facts(facts(18), &["holding(18, D)", "inserted(18, D, shaft, A, socket, 20)"], &[]);
    check_facts(facts(19), &[
        "on(19, D, A)", "on(19, C, A)", "on(19, A, table)", "empty(19)", "gripper(19, open)",
        "pose(19, D, pose([-100, -100, 20]))",
        "inserted(19, D, shaft, A, socket, 20)", "inserted(19, D, shaft, C, bore, 20)",
        "fit(19, D, shaft, A, socket, snug)", "fit(19, D, shaft, C, bore, loose)",
        "fit(19, C, cylinder, A, socket, too_big)",
        "coaxial(19, D, shaft, A, socket)", "coaxial(19, D, shaft, C, bore)",
        "travel(19, C, bore, D, shaft, 0, hard, 5, hard)",
        "travel(19, A, socket, D, shaft, 0, hard, 0, hard)",
    ], &["on(19, D, C)", "on(19, C, D)", "on(19, D, table)"]);
}

/// A paper world where A is upright with C on it, and D (or `peg`) stands on the table.
fn stacked_with(extra: Vec<(&str, Solid, Pose)>) -> Emulator {
    let mut pieces = vec![
        ("A", paper_a(), pos(0.0, 0.0, 20.0)),
        ("C", paper_c(), pos(0.0, 0.0, 50.0)),
        ("D", crate::solid::tests::paper_d(), pos(150.0, 0.0, 0.0)),
    ];
    pieces.extend(extra);
    Emulator::new(&world_of(pieces)).expect("builds")
}

#[test]
fn paper_pieces_negative_physics() {
    // A peg too thick for the bore (r 14 > 12) stops on C's rim.
    let thick = Solid::Union(vec![
        at(named("shaft", cyl(14.0, 45.0)), 0.0, 0.0, 22.5),
        at(named("head", cyl(18.0, 10.0)), 0.0, 0.0, 50.0),
    ]);
    let mut emu = stacked_with(vec![("E", thick, pos(-150.0, 0.0, 0.0))]);
    let r = run(&mut emu, &[mv(down(-150.0, 0.0, 50.0)), Command::Close, mv(down(0.0, 0.0, 120.0)), tr(neg(z()), 50.0)]);
    assert_done(&r[1]);
    assert_stopped(&r[3], 10.0, "piece C");
    assert!((z_of(&emu, "E") - 60.0).abs() < 1e-6);

    // D 4 mm off the bore's axis stops on C's rim; on the axis it goes in to the floor.
    let mut emu = stacked_with(vec![]);
    let r = run(&mut emu, &[mv(down(150.0, 0.0, 50.0)), Command::Close, mv(down(4.0, 0.0, 120.0)), tr(neg(z()), 50.0)]);
    assert_stopped(&r[3], 10.0, "piece C");
    // Back up, align, go down past the floor: stops on the socket's floor.
    let r = run(&mut emu, &[tr(z(), 5.0), tr(neg(x()), 4.0), tr(neg(z()), 80.0)]);
    assert_done(&r[0]);
    assert_done(&r[1]);
    assert_stopped(&r[2], 45.0, "piece A");
    check_facts(&emu.state_facts(9), &["inserted(9, D, shaft, A, socket, 20)"], &[]);

    // MoveTo cannot end in an inserted pose: refused, nothing moves.
    let mut emu = stacked_with(vec![]);
    run(&mut emu, &[mv(down(150.0, 0.0, 50.0)), Command::Close]);
    let before = emu.clone();
    let r = emu.step(&mv(down(0.0, 0.0, 70.0)));
    assert!(matches!(&r.outcome, Outcome::Refused { reason } if reason.contains("interpenetrating")), "{r}");
    assert_eq!(emu.poses(), before.poses());
    assert_eq!(emu.hotspot(), before.hotspot());
    // Nor below the table.
    let r = emu.step(&mv(down(150.0, 100.0, 40.0)));
    assert!(matches!(&r.outcome, Outcome::Refused { reason } if reason.contains("below the table")), "{r}");

    // Rotating D while its shaft is in C's bore is refused; in free air it turns about the hotspot.
    let r = run(&mut emu, &[mv(down(0.0, 0.0, 120.0)), tr(neg(z()), 45.0)]);
    assert_done(&r[1]);
    let r = emu.step(&Command::Rotate { axis: x(), degrees: 30.0 });
    assert!(matches!(r.outcome, Outcome::Refused { .. }), "{r}");
    let r = run(&mut emu, &[tr(z(), 100.0), Command::Rotate { axis: y(), degrees: 90.0 }]);
    assert_done(&r[1]);
    let d = emu.find("D").expect("D");
    let hs = emu.hotspot().translation.vector;
    let dp = emu.pose(d).expect("pose").translation.vector;
    assert!((dp - (hs + Vector3::new(-50.0, 0.0, 0.0))).norm() < 1e-6, "{dp:?} vs {hs:?}");
    // Opened over C, D (now lying along X, head over the bore) would drop onto the bore's
    // rim, touching it at points only: it would not stay, so the Open is refused.
    let mut over_c = emu.clone();
    let before = over_c.clone();
    let r = over_c.step(&Command::Open);
    assert!(matches!(&r.outcome, Outcome::Refused { reason } if reason.starts_with("D would not stay on C")), "{r}");
    assert_eq!(over_c.poses(), before.poses());
    assert_eq!(over_c.holding(), before.holding());
    // Opened clear of the stack it would lie on its head alone, its centre of mass (34.01 mm
    // from the shaft's tip: shaft 14137 mm^3 at 22.5, head 10179 mm^3 at 50) 10.99 mm short of
    // the head's contact line (45 to 55 mm from the tip): refused too.
    let r = run(&mut emu, &[tr(x(), 200.0), Command::Open]);
    let Outcome::Refused { reason } = &r[1].outcome else { panic!("{}", r[1]) };
    assert!(reason.starts_with("D would not stay on the table: its centre is 10.9"), "{reason}");
    assert_eq!(emu.holding(), emu.find("D"));
}

#[test]
fn released_piece_lands_on_highest_support() {
    // B held over both A (top z = 40) and the taller C-on-A stack (top z = 60): lands on C.
    let mut emu = stacked_with(vec![("B", block(80.0, 80.0, 40.0), pos(-150.0, -150.0, 20.0))]);
    let r = run(&mut emu, &[mv(down(-150.0, -150.0, 20.0)), Command::Close, mv(down(30.0, 0.0, 150.0)), Command::Open]);
    assert_done(&r[2]);
    let fall = r[3].fallen.first().expect("B fell");
    assert_eq!(fall.onto.to_string(), "piece C");
    assert!((fall.distance - 70.0).abs() < 1e-6, "{}", r[3]);
    check_facts(&emu.state_facts(4), &["on(4, B, C)"], &["on(4, B, A)", "on(4, B, table)"]);
}

#[test]
fn closing_on_nothing() {
    let mut emu = Emulator::new(&world_of(vec![("beam", block(150.0, 20.0, 20.0), pos(0.0, 0.0, 10.0))])).expect("builds");
    let r = emu.step(&Command::Close);
    assert!(matches!(&r.outcome, Outcome::ClosedOnNothing { reason } if reason.contains("no piece")), "{r}");
    // Open across the beam's length, the fingers would end inside it: the MoveTo is refused.
    let r = run(&mut emu, &[Command::Open, mv(down(0.0, 0.0, 10.0))]);
    assert!(matches!(&r[1].outcome, Outcome::Refused { reason } if reason.contains("finger would end in piece beam")), "{}", r[1]);
    assert_eq!(emu.hotspot(), &down(0.0, 0.0, 400.0));
    assert!(matches!(emu.step(&Command::Close).outcome, Outcome::ClosedOnNothing { .. }));
    assert_eq!(emu.holding(), None);
    assert!(matches!(emu.step(&Command::Close).outcome, Outcome::Refused { .. }));
    // Turned 90 deg about Z the fingers close across the beam (20 mm): grasped.
    let r = run(&mut emu, &[Command::Open, mv(rot_pose(0.0, 0.0, 10.0, Vector3::z(), 90.0) * down(0.0, 0.0, 0.0)), Command::Close]);
    assert_done(&r[2]);
    assert_eq!(emu.holding(), emu.find("beam"));
    let bad = emu.step(&tr(x(), f64::NAN));
    assert!(matches!(bad.outcome, Outcome::Refused { .. }));
    assert!(matches!(emu.step(&tr(x(), -3.0)).outcome, Outcome::Refused { .. }));
}

// ---- our own assembly --------------------------------------------------------------------

#[test]
fn own_assembly_episode() {
    let mut emu = Emulator::new(&own_world()).expect("builds");
    let r = run(&mut emu, &[
        mv(down(-80.0, -120.0, 6.0)),
        Command::Close,
        mv(down(120.0, -50.0, 30.0)),
        Command::Open,
        mv(down(-60.0, 80.0, 43.0)),
        Command::Close,
        mv(down(120.0, -50.0, 84.0)),
        tr(neg(z()), 40.0),
        Command::Open,
    ]);
    for (i, rep) in r.iter().enumerate().filter(|(i, _)| *i != 7) {
        assert_done(rep);
        assert!(rep.fallen.is_empty(), "command {}: {rep}", i + 1);
    }
    assert_stopped(&r[7], 32.0, "piece plinth");
    check_facts(&emu.state_facts(9), &[
        "on(9, ring, plinth)", "on(9, pin, plinth)", "empty(9)",
        "pose(9, pin, pose([120, -50, 9]))",
        "inserted(9, pin, stem, plinth, well, 15)", "inserted(9, pin, stem, ring, hub, 12)",
        "fit(9, pin, stem, plinth, well, snug)", "fit(9, pin, stem, ring, hub, loose)",
        "fit(9, dowel, cylinder, ring, hub, too_big)",
        "travel(9, ring, hub, pin, stem, 0, hard, 13, hard)",
        "facing(9, pin, stem, down)", "facing(9, plinth, well, up)", "facing(9, pin, cap_top, up)",
    ], &["on(9, pin, ring)"]);
}

#[test]
fn own_assembly_negative_physics() {
    // The ring on the plinth around the well.
    let mut w = own_world();
    w.placements[1] = pos(120.0, -50.0, 30.0);
    // The dowel (r 9) is too thick for the hub (r 8): grasped across its diameter (the turn's
    // axis) and stood up over the hub, it stops on the ring.
    let mut emu = Emulator::new(&w).expect("builds");
    run(&mut emu, &[mv(rot_pose(150.0, 120.0, 9.0, Vector3::z(), 90.0) * down(0.0, 0.0, 0.0)), Command::Close]);
    assert_eq!(emu.holding(), emu.find("dowel"));
    let target = hotspot_for(&emu, &pos(120.0, -50.0, 60.0));
    let r = run(&mut emu, &[mv(target), tr(neg(z()), 30.0)]);
    assert_done(&r[0]);
    assert_stopped(&r[1], 9.0, "piece ring");
    assert!((z_of(&emu, "dowel") - 51.0).abs() < 1e-6);

    // The pin 3 mm off the hub's axis stops on the ring's top.
    let mut emu = Emulator::new(&w).expect("builds");
    let r = run(&mut emu, &[mv(down(-60.0, 80.0, 43.0)), Command::Close, mv(down(120.0, -47.0, 84.0)), tr(neg(z()), 40.0)]);
    assert_stopped(&r[3], 5.0, "piece ring");
    // MoveTo straight into the inserted pose is refused.
    let r = emu.step(&mv(down(120.0, -50.0, 52.0)));
    assert!(matches!(r.outcome, Outcome::Refused { .. }), "{r}");
    // Released over the slab, the pin stands on it (stem bottom 100 mm up, slab top 10).
    let r = run(&mut emu, &[mv(down(-150.0, 150.0, 143.0)), Command::Open]);
    let fall = r[1].fallen.first().expect("pin fell");
    assert_eq!(fall.onto.to_string(), "piece slab");
    assert!((fall.distance - 90.0).abs() < 1e-6, "{}", r[1]);
    check_facts(&emu.state_facts(2), &["on(2, pin, slab)", "on(2, slab, table)"], &[]);

    // The slab released over both the plinth (top 24) and the ring on it (top 36) lands on
    // the ring, the highest support under it.
    let mut emu = Emulator::new(&w).expect("builds");
    let r = run(&mut emu, &[mv(down(-150.0, 150.0, 5.0)), Command::Close, mv(down(100.0, -50.0, 100.0)), Command::Open]);
    assert_done(&r[2]);
    let fall = r[3].fallen.first().expect("slab fell");
    assert_eq!(fall.onto.to_string(), "piece ring");
    assert!((fall.distance - 59.0).abs() < 1e-6, "{}", r[3]);
    check_facts(&emu.state_facts(4), &["on(4, slab, ring)", "on(4, ring, plinth)"], &["on(4, slab, plinth)"]);
}

// ---- pose terms --------------------------------------------------------------------------

fn check_pose_term(p: Pose, expected: &str) {
    let t = pose_term(&p);
    assert_eq!(fmt_term(&t), expected);
    let back = pose_from_term(&t).expect("parses");
    assert!((back.translation.vector - p.translation.vector).norm() < 1e-5);
    assert!(back.rotation.angle_to(&p.rotation) < 1e-6);
}

#[test]
fn pose_terms() {
    check_pose_term(pos(1.0, -2.5, 3.0), "pose([1, -2.5, 3])");
    check_pose_term(pos(-0.0, 1e-9, 0.1234567), "pose([0, 0, 0.123457])");
    check_pose_term(down(0.0, 0.0, 400.0), "pose([0, 0, 400], rot([1, 0, 0], 180))");
    check_pose_term(rot_pose(0.0, 0.0, 0.0, -Vector3::x(), 180.0), "pose([0, 0, 0], rot([1, 0, 0], 180))");
    check_pose_term(rot_pose(5.0, 0.0, 0.0, Vector3::z(), -90.0), "pose([5, 0, 0], rot([0, 0, -1], 90))");
    check_pose_term(rot_pose(0.0, 0.0, 0.0, Vector3::z(), 1e-9), "pose([0, 0, 0])");
    let bad = Term::app("pose", vec![Term::list(vec![Term::num(1.0)])]);
    assert!(pose_from_term(&bad).is_err());
    assert!(pose_from_term(&Term::sym("here")).is_err());
    let _ = minus;
}

#[test]
fn odd_inputs_are_outcomes_not_panics() {
    let mut emu = stacked_with(vec![]);
    let nan_pose = pos(f64::NAN, 0.0, 0.0);
    let zero_axis = Unit::new_unchecked(Vector3::zeros());
    let r = run(&mut emu, &[
        mv(nan_pose),
        Command::Rotate { axis: zero_axis, degrees: 10.0 },
        Command::Rotate { axis: z(), degrees: f64::INFINITY },
        tr(zero_axis, 5.0),
        tr(z(), 1e9),
        mv(down(150.0, 0.0, 50.0)),
        Command::Close,
        tr(z(), 1e9),
        Command::Open,
    ]);
    for i in [0, 1, 2, 3] {
        assert!(matches!(r[i].outcome, Outcome::Refused { .. }), "{}: {}", i + 1, r[i]);
    }
    assert_done(&r[7]);
    assert_eq!(r[8].fallen.len(), 1, "{}", r[8]);
    check_facts(&emu.state_facts(9), &["on(9, D, table)"], &[]);
    // An empty world emulates too.
    let trace = simulate(&world_of(vec![]), &[Command::Close, Command::Open]).expect("simulates");
    check_facts(&trace.steps[1].facts, &["empty(2)", "gripper(2, open)"], &[]);
}

// ---- loads, stability ------------------------------------------------------------------

/// The hotspot pose of a side grasp approaching along +X at `(x, y, z)`: closing along -Y,
/// the fingers' width vertical.
fn side_along_x(x: f64, y: f64, z: f64) -> Pose {
    Pose::from_parts(
        nalgebra::Translation3::new(x, y, z),
        UnitQuaternion::from_basis_unchecked(&[-Vector3::y(), -Vector3::z(), Vector3::x()]),
    )
}

#[test]
fn lifting_the_base_of_a_finished_assembly_carries_the_wheel_and_the_peg() {
    let mut emu = Emulator::new(&paper_world()).expect("builds");
    for (i, r) in run(&mut emu, &paper_commands()).iter().enumerate() {
        assert!(matches!(r.outcome, Outcome::Done | Outcome::StoppedAtContact { .. }), "command {}: {r}", i + 1);
    }
    let before: Vec<Pose> = emu.poses().to_vec();
    let r = run(&mut emu, &[mv(side_along_x(-100.0, -100.0, 20.0)), Command::Close, tr(z(), 50.0)]);
    assert_done(&r[1]);
    assert_done(&r[2]);
    assert_eq!(emu.holding(), emu.find("A"));
    let mut carried = r[2].carried.clone();
    carried.sort();
    assert_eq!(carried, ["C", "D"], "{}", r[2]);
    assert!(r[2].fallen.is_empty(), "{}", r[2]);
    for name in ["A", "C", "D"] {
        let p = emu.find(name).expect("piece");
        let moved = emu.pose(p).expect("pose").translation.vector - before[p.index()].translation.vector;
        assert!((moved - Vector3::new(0.0, 0.0, 50.0)).norm() < 1e-9, "{name} moved {moved:?}");
    }
    check_facts(&emu.state_facts(1), &["on(1, C, A)", "inserted(1, D, shaft, A, socket, 20)", "holding(1, A)"], &["on(1, A, table)"]);
    // Turning the load over would tip the loose wheel off: refused, nothing moves.
    let held = emu.clone();
    let r = emu.step(&Command::Rotate { axis: x(), degrees: 90.0 });
    assert!(matches!(&r.outcome, Outcome::Refused { reason } if reason.starts_with("C rests loose")), "{r}");
    assert_eq!(emu.poses(), held.poses());
}

#[test]
fn an_open_that_would_leave_a_wheel_hanging_past_an_edge_is_refused() {
    let mut emu = stacked_with(vec![]);
    let r = run(&mut emu, &[mv(down(0.0, 0.0, 50.0)), Command::Close, mv(down(65.0, 0.0, 51.0))]);
    assert_done(&r[1]);
    assert_done(&r[2]);
    let before = emu.clone();
    // C (radius 40) centred 35 mm past A's edge (A's top spans -30..30): it would tip off.
    let r = emu.step(&Command::Open);
    let Outcome::Refused { reason } = &r.outcome else { panic!("{r}") };
    assert_eq!(reason, "C would not stay on A: its centre is 35.000 mm outside its contact with A");
    assert_eq!(emu.poses(), before.poses());
    assert_eq!(emu.holding(), emu.find("C"));
    // Centred 25 mm from A's middle it stays: released, it drops 1 mm onto A.
    let r = run(&mut emu, &[mv(down(25.0, 0.0, 51.0)), Command::Open]);
    assert_done(&r[1]);
    check_facts(&emu.state_facts(2), &["on(2, C, A)", "empty(2)"], &[]);
}

#[test]
fn the_approach_never_points_up() {
    let mut emu = stacked_with(vec![]);
    let up = rot_pose(150.0, 0.0, 100.0, Vector3::x(), 0.0);
    let r = emu.step(&mv(up));
    assert!(matches!(&r.outcome, Outcome::Refused { reason } if reason.contains("from below")), "{r}");
    // From straight down, a turn of 120 degrees about X would carry the approach past horizontal.
    let r = run(&mut emu, &[mv(down(150.0, 0.0, 100.0)), Command::Rotate { axis: x(), degrees: 120.0 }]);
    assert_done(&r[0]);
    assert!(matches!(&r[1].outcome, Outcome::Refused { reason } if reason.contains("point up")), "{}", r[1]);
    assert_eq!(emu.hotspot(), &down(150.0, 0.0, 100.0));
}
