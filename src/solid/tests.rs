//! Tests of the solid model: normalisation errors, features, and each query on the paper's
//! pieces and on an assembly of our own (plinth, ring, pin), plus shared world fixtures.

use nalgebra::{Point3, Translation3, Unit, UnitQuaternion, Vector3};

use super::*;
use crate::world::{GripperSpec, GripperStart, PieceDef, Primitive, Solid, Table};

// ---- fixture builders -------------------------------------------------------------------

pub(crate) fn block(x: f64, y: f64, z: f64) -> Solid {
    Solid::Primitive { prim: Primitive::Block { size: Vector3::new(x, y, z) }, name: None }
}
pub(crate) fn cyl(r: f64, h: f64) -> Solid {
    Solid::Primitive { prim: Primitive::Cylinder { radius: r, height: h }, name: None }
}
pub(crate) fn named(name: &str, s: Solid) -> Solid {
    match s {
        Solid::Primitive { prim, .. } => Solid::Primitive { prim, name: Some(name.to_string()) },
        other => other,
    }
}
pub(crate) fn at(s: Solid, x: f64, y: f64, z: f64) -> Solid {
    Solid::Placed { solid: Box::new(s), pose: pos(x, y, z) }
}
pub(crate) fn minus(base: Solid, holes: Vec<Solid>) -> Solid {
    Solid::Difference { base: Box::new(base), minus: holes }
}
pub(crate) fn pos(x: f64, y: f64, z: f64) -> Pose {
    Pose::translation(x, y, z)
}
/// A pose at (x, y, z) rotated by `deg` about the world axis `axis`.
pub(crate) fn rot_pose(x: f64, y: f64, z: f64, axis: Vector3<f64>, deg: f64) -> Pose {
    Pose::from_parts(
        Translation3::new(x, y, z),
        UnitQuaternion::from_axis_angle(&Unit::new_normalize(axis), deg.to_radians()),
    )
}
/// The hotspot approaching straight down (180 deg about X) at (x, y, z).
pub(crate) fn down(x: f64, y: f64, z: f64) -> Pose {
    rot_pose(x, y, z, Vector3::x(), 180.0)
}

pub(crate) fn tolerances() -> Tolerances {
    Tolerances {
        contact: 0.05,
        snug_clearance: 0.5,
        loose_clearance: 1.0,
        align_offset: 0.5,
        align_angle_deg: 2.0,
    }
}

pub(crate) fn world_of(pieces: Vec<(&str, Solid, Pose)>) -> World {
    World {
        placements: pieces.iter().map(|p| p.2).collect(),
        pieces: pieces.into_iter().map(|(n, s, _)| PieceDef { name: n.to_string(), solid: s }).collect(),
        gripper: GripperSpec {
            max_opening: 100.0,
            finger: crate::world::FingerSpec { length: 50.0, width: 20.0, thickness: 10.0 },
            tcp: 45.0,
            palm_width: 30.0,
            palm_thickness: 20.0,
            wrist_radius: 15.0,
            wrist_length: 60.0,
            friction: 0.5,
            min_contact: 5.0,
            reach: None,
        },
        start: GripperStart { hotspot: down(0.0, 0.0, 400.0), open: true, holding: None },
        tolerances: tolerances(),
        table: Table { x_min: -300.0, x_max: 300.0, y_min: -300.0, y_max: 300.0 },
    }
}

pub(crate) fn paper_a() -> Solid {
    minus(block(60.0, 60.0, 40.0), vec![at(cyl(10.0, 20.0), 0.0, 0.0, 10.0)])
}
pub(crate) fn paper_c() -> Solid {
    minus(cyl(40.0, 20.0), vec![cyl(12.0, 20.0)])
}
pub(crate) fn paper_d() -> Solid {
    Solid::Union(vec![
        at(named("shaft", cyl(10.0, 45.0)), 0.0, 0.0, 22.5),
        at(named("head", cyl(18.0, 10.0)), 0.0, 0.0, 50.0),
    ])
}

/// The paper's four pieces at their initial placements (paper-example.md).
pub(crate) fn paper_world() -> World {
    world_of(vec![
        ("A", paper_a(), rot_pose(-150.0, 0.0, 30.0, Vector3::x(), -90.0)),
        ("B", block(80.0, 80.0, 40.0), pos(-125.0, 250.0, 20.0)),
        ("C", paper_c(), pos(0.0, 150.0, 10.0)),
        ("D", paper_d(), pos(25.0, 150.0, 20.0)),
    ])
}

/// The paper's pieces assembled: A upright at the origin, C on A, D through C into A.
pub(crate) fn paper_assembled() -> World {
    world_of(vec![
        ("A", paper_a(), pos(0.0, 0.0, 20.0)),
        ("B", block(80.0, 80.0, 40.0), pos(150.0, 150.0, 20.0)),
        ("C", paper_c(), pos(0.0, 0.0, 50.0)),
        ("D", paper_d(), pos(0.0, 0.0, 20.0)),
    ])
}

/// Our own assembly. plinth: 90 x 70 x 24 block with a blind `well` (r 6, depth 15) on its
/// top face at x = +20; ring: cylinder r 25, h 12 with a through `hub` (r 8); pin: a `stem`
/// (r 5.8, z 0..40) under a square `cap` block (20 x 20 x 6, z 40..46); dowel: a plain
/// cylinder r 9, h 30 (too thick for the hub); slab: a 50 x 50 x 10 block.
pub(crate) fn plinth() -> Solid {
    minus(block(90.0, 70.0, 24.0), vec![at(named("well", cyl(6.0, 15.0)), 20.0, 0.0, 4.5)])
}
pub(crate) fn ring() -> Solid {
    minus(cyl(25.0, 12.0), vec![named("hub", cyl(8.0, 14.0))])
}
pub(crate) fn pin() -> Solid {
    Solid::Union(vec![
        at(named("stem", cyl(5.8, 40.0)), 0.0, 0.0, 20.0),
        at(named("cap", block(20.0, 20.0, 6.0)), 0.0, 0.0, 43.0),
    ])
}

/// Our own pieces scattered: plinth upright at (100, -50), ring flat at (-80, -120), pin
/// standing at (-60, 80), dowel lying on its side at (150, 120), slab at (-150, 150).
pub(crate) fn own_world() -> World {
    world_of(vec![
        ("plinth", plinth(), pos(100.0, -50.0, 12.0)),
        ("ring", ring(), pos(-80.0, -120.0, 6.0)),
        ("pin", pin(), pos(-60.0, 80.0, 0.0)),
        ("dowel", cyl(9.0, 30.0), rot_pose(150.0, 120.0, 9.0, Vector3::y(), 90.0)),
        ("slab", block(50.0, 50.0, 10.0), pos(-150.0, 150.0, 5.0)),
    ])
}

/// Our own assembly built: ring on the plinth around the well, pin through the hub on the
/// well's floor (plinth top z = 24, floor z = 9, ring z 24..36, cap z 49..55).
pub(crate) fn own_assembled() -> World {
    let mut w = own_world();
    w.placements[1] = pos(120.0, -50.0, 30.0);
    w.placements[2] = pos(120.0, -50.0, 9.0);
    w
}

fn id(w: &World, name: &str) -> PieceId {
    w.find(name).expect("fixture piece")
}

// ---- normalisation and features ---------------------------------------------------------

fn check_build_error(solid: Solid, expected: SolidErrorKind) {
    let w = world_of(vec![("X1", solid, pos(0.0, 0.0, 0.0))]);
    let err = Model::build(&w).expect_err("should not build");
    assert_eq!(err.piece, "X1");
    assert_eq!(err.kind, expected);
}

#[test]
fn build_rejects_bad_solids() {
    check_build_error(block(10.0, 0.0, 10.0), SolidErrorKind::BadDimension);
    check_build_error(cyl(f64::NAN, 3.0), SolidErrorKind::BadDimension);
    check_build_error(cyl(-1.0, 3.0), SolidErrorKind::BadDimension);
    check_build_error(
        minus(block(10.0, 10.0, 10.0), vec![minus(cyl(2.0, 20.0), vec![cyl(1.0, 30.0)])]),
        SolidErrorKind::NotSubtractable,
    );
    check_build_error(minus(cyl(2.0, 4.0), vec![block(10.0, 10.0, 10.0)]), SolidErrorKind::EmptyDifference);
    check_build_error(Solid::Union(vec![]), SolidErrorKind::NoCells);
    check_build_error(
        Solid::Placed { solid: Box::new(block(1.0, 1.0, 1.0)), pose: pos(f64::INFINITY, 0.0, 0.0) },
        SolidErrorKind::BadPose,
    );
    let mut deep = block(1.0, 1.0, 1.0);
    for _ in 0..500 {
        deep = Solid::Union(vec![deep]);
    }
    check_build_error(deep, SolidErrorKind::TooDeep(200));
    let mut w = paper_world();
    w.placements.pop();
    assert!(matches!(
        Model::build(&w).map_err(|e| e.kind),
        Err(SolidErrorKind::PlacementCount { pieces: 4, placements: 3 })
    ));
}

#[test]
fn difference_of_union_distributes() {
    let s = minus(
        Solid::Union(vec![at(block(10.0, 10.0, 10.0), -5.0, 0.0, 0.0), at(block(10.0, 10.0, 10.0), 5.0, 0.0, 0.0)]),
        vec![cyl(2.0, 10.0)],
    );
    let m = Model::build(&world_of(vec![("bar", s, pos(0.0, 0.0, 5.0))])).expect("builds");
    let pm = m.piece(PieceId(0)).expect("piece");
    assert_eq!(pm.cell_count(), 2);
    assert!(pm.cells.iter().all(|c| c.holes.len() == 1));
    assert_eq!(pm.surfaces().iter().filter(|s| s.name.starts_with("p1_")).count(), 6);
    // The bore runs through both halves: one feature, through.
    assert_eq!(pm.holes().len(), 1);
    assert_eq!(pm.holes().first().map(|h| h.kind), Some(HoleKind::Bore));
}

/// (piece, hole name, kind, radius, depth, axis origin, axis Z) in the piece frame.
fn check_hole(solid: Solid, name: &str, kind: HoleKind, radius: f64, depth: f64, origin: [f64; 3], z: [f64; 3]) {
    let m = Model::build(&world_of(vec![("X1", solid, pos(0.0, 0.0, 0.0))])).expect("builds");
    let pm = m.piece(PieceId(0)).expect("piece");
    let h = pm.hole(name).unwrap_or_else(|| panic!("no hole {name}: {:?}", pm.holes()));
    assert_eq!(h.kind, kind);
    assert!((h.radius - radius).abs() < 1e-9);
    assert!((h.depth - depth).abs() < 1e-6, "depth {}", h.depth);
    assert!((h.axis.translation.vector - Vector3::from(origin)).norm() < 1e-6, "{:?}", h.axis);
    assert!((h.axis.rotation * Vector3::z() - Vector3::from(z)).norm() < 1e-6);
}

#[test]
fn holes_are_found() {
    check_hole(paper_a(), "socket", HoleKind::Socket, 10.0, 20.0, [0.0, 0.0, 20.0], [0.0, 0.0, 1.0]);
    check_hole(paper_c(), "bore", HoleKind::Bore, 12.0, 20.0, [0.0, 0.0, 10.0], [0.0, 0.0, 1.0]);
    check_hole(plinth(), "well", HoleKind::Socket, 6.0, 15.0, [20.0, 0.0, 12.0], [0.0, 0.0, 1.0]);
    check_hole(ring(), "hub", HoleKind::Bore, 8.0, 12.0, [0.0, 0.0, 6.0], [0.0, 0.0, 1.0]);
    // A socket drilled up from the bottom face opens downward.
    let under = minus(block(30.0, 30.0, 30.0), vec![at(cyl(4.0, 10.0), 0.0, 0.0, -10.0)]);
    check_hole(under, "socket", HoleKind::Socket, 4.0, 10.0, [0.0, 0.0, -15.0], [0.0, 0.0, -1.0]);
    // Two unnamed sockets are numbered.
    let two = minus(
        block(60.0, 30.0, 30.0),
        vec![at(cyl(4.0, 10.0), -15.0, 0.0, 10.0), at(cyl(3.0, 10.0), 15.0, 0.0, 10.0)],
    );
    check_hole(two, "socket2", HoleKind::Socket, 3.0, 10.0, [15.0, 0.0, 15.0], [0.0, 0.0, 1.0]);
}

#[test]
fn cavities_and_side_cuts_are_not_features() {
    let cavity = minus(block(30.0, 30.0, 30.0), vec![cyl(4.0, 10.0)]);
    let side_cut = minus(block(30.0, 30.0, 30.0), vec![at(cyl(6.0, 40.0), 15.0, 0.0, 0.0)]);
    for s in [cavity, side_cut] {
        let m = Model::build(&world_of(vec![("X1", s, pos(0.0, 0.0, 15.0))])).expect("builds");
        assert!(m.piece(PieceId(0)).expect("piece").holes().is_empty());
    }
}

#[test]
fn shafts_and_surfaces() {
    let m = Model::build(&paper_world()).expect("builds");
    let d = m.piece(PieceId(3)).expect("D");
    let shaft = d.shaft("shaft").expect("shaft");
    assert!(shaft.axis.translation.vector.norm() < 1e-9, "tip at the frame origin");
    assert!((shaft.axis.rotation * Vector3::z() + Vector3::z()).norm() < 1e-9, "tip points down");
    assert!(!shaft.two_ended && (shaft.length - 45.0).abs() < 1e-9);
    let head = d.shaft("head").expect("head");
    assert!((head.axis.translation.vector.z - 55.0).abs() < 1e-9);
    assert!(d.surfaces().iter().any(|s| s.name == "head_bottom"));
    let c = m.piece(PieceId(2)).expect("C");
    assert!(c.shaft("cylinder").is_some_and(|s| s.two_ended));
    let b = m.piece(PieceId(1)).expect("B");
    let names: Vec<&str> = b.surfaces().iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["top", "bottom", "right", "left", "back", "front"]);
    for (s, n) in b.surfaces().iter().zip([[0., 0., 1.], [0., 0., -1.], [1., 0., 0.], [-1., 0., 0.], [0., 1., 0.], [0., -1., 0.]]) {
        let normal = s.frame.rotation * Vector3::z();
        assert!((normal - Vector3::from(n)).norm() < 1e-9, "{}", s.name);
        assert!((s.frame.translation.vector.normalize() - normal).norm() < 1e-9, "{} centred", s.name);
    }
    let own = Model::build(&own_world()).expect("builds");
    let p = own.piece(PieceId(2)).expect("pin");
    assert!(p.shaft("stem").is_some_and(|s| !s.two_ended && s.axis.translation.vector.norm() < 1e-9));
    assert!(p.shaft("cap").is_none(), "a block is no shaft");
}

// ---- queries ----------------------------------------------------------------------------

/// Interpenetration of named pieces at given poses, holes honoured and filled.
fn check_pen(w: &World, p: &str, pp: Pose, q: &str, qp: Pose, honoured: bool, filled: bool) {
    let m = Model::build(w).expect("builds");
    let (a, b) = (id(w, p), id(w, q));
    assert_eq!(m.interpenetrate_piece_piece(a, &pp, b, &qp, Holes::Honoured), honoured, "{p} vs {q} honoured");
    assert_eq!(m.interpenetrate_piece_piece(b, &qp, a, &pp, Holes::Honoured), honoured, "{q} vs {p} honoured");
    assert_eq!(m.interpenetrate_piece_piece(a, &pp, b, &qp, Holes::Filled), filled, "{p} vs {q} filled");
}

#[test]
fn interpenetration_honours_holes() {
    let w = paper_world();
    let a = pos(0.0, 0.0, 20.0);
    // D snug in A's socket, bottom on the floor: not a collision; with holes filled it is.
    check_pen(&w, "D", pos(0.0, 0.0, 20.0), "A", a, false, true);
    // Pushed 1 mm (and 0.2 mm) past the floor: a collision.
    check_pen(&w, "D", pos(0.0, 0.0, 19.0), "A", a, true, true);
    check_pen(&w, "D", pos(0.0, 0.0, 19.8), "A", a, true, true);
    // Within the contact tolerance: touching.
    check_pen(&w, "D", pos(0.0, 0.0, 19.97), "A", a, false, true);
    // D through C's bore: fine; 4 mm off the axis it cuts C.
    check_pen(&w, "D", pos(0.0, 0.0, 0.0), "C", pos(0.0, 0.0, 30.0), false, true);
    check_pen(&w, "D", pos(4.0, 0.0, 0.0), "C", pos(0.0, 0.0, 30.0), true, true);
    // D's head sitting on C's top: touching; 1 mm into it: collision.
    check_pen(&w, "D", pos(0.0, 0.0, -5.0), "C", pos(0.0, 0.0, 30.0), false, true);
    check_pen(&w, "D", pos(0.0, 0.0, -6.0), "C", pos(0.0, 0.0, 30.0), true, true);
    // Blocks: stacked (touching), 1 mm overlap, far apart, tilted corner.
    check_pen(&w, "A", a, "B", pos(0.0, 0.0, 60.0), false, false);
    check_pen(&w, "A", a, "B", pos(0.0, 0.0, 59.0), true, true);
    check_pen(&w, "A", a, "B", pos(200.0, 0.0, 20.0), false, false);
    check_pen(&w, "A", a, "B", rot_pose(0.0, 0.0, 60.0 + 40.0 * 2f64.sqrt() / 2.0 * 0.98 + 20.0 - 40.0 * 2f64.sqrt() / 2.0, Vector3::y(), 45.0), true, true);

    let own = own_world();
    let pl = pos(100.0, -50.0, 12.0);
    check_pen(&own, "pin", pos(120.0, -50.0, 9.0), "plinth", pl, false, true);
    check_pen(&own, "pin", pos(120.0, -50.0, 8.0), "plinth", pl, true, true);
    check_pen(&own, "pin", pos(121.0, -50.0, 9.0), "plinth", pl, true, true);
    check_pen(&own, "pin", pos(120.0, -50.0, 0.0), "ring", pos(120.0, -50.0, 30.0), false, true);
    check_pen(&own, "dowel", pos(120.0, -50.0, 30.0), "ring", pos(120.0, -50.0, 30.0), true, true);
    let m = Model::build(&own).expect("builds");
    assert!(m.interpenetrate_piece_table(id(&own, "slab"), &pos(0.0, 0.0, 4.0)));
    assert!(!m.interpenetrate_piece_table(id(&own, "slab"), &pos(0.0, 0.0, 4.97)));
}

fn check_support(w: &World, piece: &str, expected: &[&str]) {
    let m = Model::build(w).expect("builds");
    let got: Vec<String> = m
        .support_piece_pieces(id(w, piece), &w.placements)
        .into_iter()
        .map(|o| match o {
            Obstacle::Table => "table".to_string(),
            Obstacle::Piece(q) => w.name(q).to_string(),
        })
        .collect();
    assert_eq!(got, expected, "support of {piece}");
}

#[test]
fn supports() {
    let w = paper_assembled();
    check_support(&w, "A", &["table"]);
    check_support(&w, "C", &["A"]);
    check_support(&w, "D", &["A"]);
    check_support(&paper_world(), "D", &["C"]);
    check_support(&paper_world(), "A", &["table"]);
    let own = own_assembled();
    check_support(&own, "ring", &["plinth"]);
    check_support(&own, "pin", &["plinth"]);
    check_support(&own, "dowel", &["table"]);
    let mut floating = own_world();
    floating.placements[4] = pos(0.0, 0.0, 50.0);
    check_support(&floating, "slab", &[]);
}

#[test]
fn facing_coaxial_and_fit() {
    let tol = tolerances();
    let w = paper_world();
    let m = Model::build(&w).expect("builds");
    let a = m.piece(id(&w, "A")).expect("A");
    let socket = a.hole("socket").expect("socket");
    assert_eq!(facing_frame(&(w.placements[0] * socket.axis), &tol), Facing::Side);
    assert_eq!(facing_frame(&(pos(0.0, 0.0, 20.0) * socket.axis), &tol), Facing::Up);
    assert_eq!(facing_frame(&(rot_pose(0.0, 0.0, 20.0, Vector3::x(), 180.0) * socket.axis), &tol), Facing::Down);
    assert_eq!(facing_frame(&(rot_pose(0.0, 0.0, 20.0, Vector3::x(), 1.5) * socket.axis), &tol), Facing::Up);
    assert_eq!(facing_frame(&(rot_pose(0.0, 0.0, 20.0, Vector3::x(), 3.0) * socket.axis), &tol), Facing::Side);

    let d = m.piece(id(&w, "D")).expect("D");
    let c = m.piece(id(&w, "C")).expect("C");
    let (shaft, bore) = (d.shaft("shaft").expect("shaft"), c.hole("bore").expect("bore"));
    let check_coax = |dp: Pose, cp: Pose, expected: bool| {
        assert_eq!(coaxial_axis_axis(&(dp * shaft.axis), &(cp * bore.axis), &tol), expected, "{dp:?}");
    };
    check_coax(pos(0.0, 0.0, 70.0), pos(0.0, 0.0, 10.0), true);
    check_coax(pos(0.4, 0.0, 70.0), pos(0.0, 0.0, 10.0), true);
    check_coax(pos(0.6, 0.0, 70.0), pos(0.0, 0.0, 10.0), false);
    check_coax(rot_pose(0.0, 0.0, 70.0, Vector3::y(), 5.0), pos(0.0, 0.0, 10.0), false);

    assert_eq!(fit_shaft_hole(shaft, socket, &tol), Fit::Snug);
    assert_eq!(fit_shaft_hole(shaft, bore, &tol), Fit::Loose);
    let c_shaft = c.shaft("cylinder").expect("C shaft");
    assert_eq!(fit_shaft_hole(c_shaft, socket, &tol), Fit::TooBig);
    let own = own_world();
    let om = Model::build(&own).expect("builds");
    let stem = om.piece(id(&own, "pin")).and_then(|p| p.shaft("stem")).expect("stem");
    let well = om.piece(id(&own, "plinth")).and_then(|p| p.hole("well")).expect("well");
    let hub = om.piece(id(&own, "ring")).and_then(|p| p.hole("hub")).expect("hub");
    let dowel = om.piece(id(&own, "dowel")).and_then(|p| p.shaft("cylinder")).expect("dowel");
    assert_eq!(fit_shaft_hole(stem, well, &tol), Fit::Snug);
    assert_eq!(fit_shaft_hole(stem, hub, &tol), Fit::Loose);
    assert_eq!(fit_shaft_hole(dowel, hub, &tol), Fit::TooBig);
    let wide = Tolerances { snug_clearance: 0.1, ..tol.clone() };
    assert_eq!(fit_shaft_hole(stem, well, &wide), Fit::Uncertain);
}

fn check_travel(w: &World, p: &str, hole: &str, q: &str, shaft: &str, expected: Option<(f64, BoundKind, f64, BoundKind)>) {
    let m = Model::build(w).expect("builds");
    let (pi, qi) = (id(w, p), id(w, q));
    let h = m.piece(pi).and_then(|x| x.hole(hole)).expect("hole");
    let s = m.piece(qi).and_then(|x| x.shaft(shaft)).expect("shaft");
    let got = m.travel_hole_shaft(pi, h, qi, s, &w.placements);
    match (got, expected) {
        (None, None) => {}
        (Some(t), Some((lo, lk, hi, hk))) => {
            assert!((t.lo - lo).abs() < 1e-3 && (t.hi - hi).abs() < 1e-3, "{t:?}");
            assert_eq!((t.lo_kind, t.hi_kind), (lk, hk), "{t:?}");
        }
        (g, e) => panic!("travel of {p}: got {g:?}, expected {e:?}"),
    }
}

#[test]
fn travel_along_shafts() {
    use BoundKind::{Hard, Soft};
    check_travel(&paper_assembled(), "C", "bore", "D", "shaft", Some((0.0, Hard, 5.0, Hard)));
    check_travel(&paper_assembled(), "A", "socket", "D", "shaft", Some((0.0, Hard, 0.0, Hard)));
    check_travel(&paper_world(), "C", "bore", "D", "shaft", None);
    check_travel(&own_assembled(), "ring", "hub", "pin", "stem", Some((0.0, Hard, 13.0, Hard)));
    // A ring threaded on a pin standing on the table: the cap stops it 14 mm up, the table
    // 14 mm down (both hard).
    let mut w = own_world();
    w.placements[2] = pos(0.0, 0.0, 0.0);
    w.placements[1] = pos(0.0, 0.0, 20.0);
    check_travel(&w, "ring", "hub", "pin", "stem", Some((-14.0, Hard, 14.0, Hard)));
    // The dowel is too thick for the hub: no travel.
    let mut w = own_world();
    w.placements[3] = pos(0.0, 0.0, 100.0);
    w.placements[1] = pos(0.0, 0.0, 100.0);
    check_travel(&w, "ring", "hub", "dowel", "cylinder", None);
    // A washer on a plain spindle held in the air slides off either end (soft bounds).
    let mut w = world_of(vec![
        ("spindle", cyl(5.0, 60.0), pos(0.0, 0.0, 100.0)),
        ("washer", minus(cyl(15.0, 4.0), vec![cyl(6.0, 4.0)]), pos(0.0, 0.0, 110.0)),
    ]);
    check_travel(&w, "washer", "bore", "spindle", "cylinder", Some((-22.0, Soft, 42.0, Soft)));
    w.placements[1] = pos(0.0, 0.0, 200.0);
    check_travel(&w, "washer", "bore", "spindle", "cylinder", None);
}

#[test]
fn width_and_containment() {
    let w = paper_world();
    let m = Model::build(&w).expect("builds");
    let (a, d) = (id(&w, "A"), id(&w, "D"));
    let centre = Point3::new(-150.0, 0.0, 30.0);
    assert!(m.contains_piece_point(a, &w.placements[0], &centre), "the socket floor counts (filled)");
    let y = Unit::new_normalize(Vector3::y());
    let x = Unit::new_normalize(Vector3::x());
    let width = |p, pose: &Pose, at: Point3<f64>, dir| m.width_piece_line(p, pose, &at, dir);
    assert!(width(a, &w.placements[0], centre, &y).is_some_and(|v| (v - 40.0).abs() < 1e-9));
    assert!(width(a, &w.placements[0], centre, &x).is_some_and(|v| (v - 60.0).abs() < 1e-9));
    assert!(width(d, &w.placements[3], Point3::new(25.0, 150.0, 70.0), &x).is_some_and(|v| (v - 36.0).abs() < 1e-9));
    assert!(width(d, &w.placements[3], Point3::new(25.0, 150.0, 200.0), &x).is_none());
    assert!(!m.contains_piece_point(d, &w.placements[3], &Point3::new(25.0, 150.0, 90.0)));
    let own = own_world();
    let om = Model::build(&own).expect("builds");
    let pin = id(&own, "pin");
    let diag = Unit::new_normalize(Vector3::new(1.0, 1.0, 0.0));
    assert!(om.width_piece_line(pin, &own.placements[2], &Point3::new(-60.0, 80.0, 43.0), &diag)
        .is_some_and(|v| (v - 20.0 * 2f64.sqrt()).abs() < 1e-9));
}

#[test]
fn sweeps_stop_at_contact() {
    let w = paper_assembled();
    let m = Model::build(&w).expect("builds");
    let d = id(&w, "D");
    let mut poses = w.placements.clone();
    poses[d.index()] = pos(0.0, 0.0, 70.0);
    let down = Unit::new_normalize(-Vector3::z());
    let s = m.sweep_piece_pieces(d, &poses, &down, 100.0);
    assert!((s.travelled - 50.0).abs() < 1e-6, "{s:?}");
    assert_eq!(s.blocker, Some(Obstacle::Piece(id(&w, "A"))));
    // Without C and D, B falls on the table the whole way.
    poses[id(&w, "B").index()] = pos(150.0, 150.0, 70.0);
    let s = m.sweep_piece_pieces(id(&w, "B"), &poses, &down, 50.0);
    assert_eq!(s, Sweep { travelled: 50.0, blocker: None });
}

// ---- prismatic features ---------------------------------------------------------------

/// A block with a square (or rectangular) socket `sx` x `sy` cut 20 deep into its top.
fn square_socket(sx: f64, sy: f64) -> Solid {
    minus(block(60.0, 60.0, 40.0), vec![at(named("socket", block(sx, sy, 24.0)), 0.0, 0.0, 12.0)])
}
/// A peg whose shaft is a `sx` x `sy` block, 45 long, under a round head.
fn square_peg(sx: f64, sy: f64) -> Solid {
    Solid::Union(vec![at(named("shaft", block(sx, sy, 45.0)), 0.0, 0.0, 22.5), at(named("head", cyl(18.0, 10.0)), 0.0, 0.0, 50.0)])
}

fn features_of(solid: Solid) -> PieceModel {
    let m = Model::build(&world_of(vec![("X1", solid, pos(0.0, 0.0, 0.0))])).expect("builds");
    m.piece(PieceId(0)).expect("piece").clone()
}

#[test]
fn blocks_cut_and_built_are_prismatic_holes_and_shafts() {
    let h = features_of(square_socket(20.0, 20.0)).hole("socket").cloned().expect("a square socket");
    assert_eq!((h.kind, h.profile, h.radius, h.depth), (HoleKind::Socket, Profile::Rect { half_x: 10.0, half_y: 10.0 }, 10.0, 20.0));
    assert_eq!(h.profile.symbol(), "square");
    let bore = features_of(minus(cyl(30.0, 10.0), vec![named("slot", block(20.0, 8.0, 14.0))])).hole("slot").cloned().expect("a bore");
    assert_eq!((bore.kind, bore.radius, bore.profile.symbol()), (HoleKind::Bore, 4.0, "rectangle"));
    let peg = features_of(square_peg(16.0, 16.0));
    let s = peg.shaft("shaft").expect("a square shaft");
    assert!((s.radius - 8.0 * 2f64.sqrt()).abs() < 1e-12 && s.length == 45.0 && !s.two_ended);
    assert!((s.axis.translation.vector - Vector3::zeros()).norm() < 1e-9 && (s.axis.rotation * Vector3::z()).z < -0.99, "tip at the bottom, pointing down");
    // a lone box and a flat cap on a stem are no shafts
    assert!(features_of(block(20.0, 20.0, 60.0)).shafts().is_empty());
    assert_eq!(features_of(pin()).shafts().iter().map(|s| s.name.as_str()).collect::<Vec<_>>(), ["stem"]);
}

/// (shaft profile, hole profile, clearance, fit, turns) for round and prismatic pairs.
#[test]
fn fits_and_turns_follow_from_inscribed_and_circumscribed_sizes() {
    let round = |r: f64| Profile::Round { radius: r };
    let rect = |x: f64, y: f64| Profile::Rect { half_x: x, half_y: y };
    let shaft = |p: Profile| Shaft { name: "s".into(), axis: Pose::identity(), radius: p.circumscribed(), profile: p, length: 40.0, two_ended: false };
    let hole = |p: Profile| Hole { name: "h".into(), kind: HoleKind::Socket, axis: Pose::identity(), radius: p.inscribed(), profile: p, depth: 20.0 };
    let s2 = 2f64.sqrt();
    let cases = [
        (round(10.0), round(10.2), 0.2, Fit::Snug, true),
        (round(10.0), round(12.0), 2.0, Fit::Loose, true),
        (rect(8.0, 8.0), round(13.0), 13.0 - 8.0 * s2, Fit::Loose, true),
        (rect(10.0, 10.0), round(13.0), 13.0 - 10.0 * s2, Fit::TooBig, false),
        (rect(8.0, 8.0), rect(8.2, 8.2), 0.2, Fit::Snug, false),
        (rect(8.0, 8.0), rect(9.0, 9.0), 1.0, Fit::Loose, false),
        (rect(8.0, 8.0), rect(12.0, 12.0), 4.0, Fit::Loose, true),
        (rect(4.0, 10.0), rect(10.2, 4.2), 0.2, Fit::Snug, false),
        // turned 45 degrees its corners (4, 10) reach 14 / sqrt 2 toward each side: more room than lined up (0.2)
        (rect(4.0, 10.0), rect(10.2, 10.2), 10.2 - 7.0 * s2, Fit::Snug, false),
        (rect(4.0, 10.0), rect(9.0, 9.0), 9.0 - 7.0 * s2, Fit::TooBig, false),
        (round(6.0), rect(6.3, 9.0), 0.3, Fit::Snug, true),
    ];
    let tol = tolerances();
    for (sp, hp, clearance, fit, turns) in cases {
        let (s, h) = (shaft(sp), hole(hp));
        assert!((clearance_shaft_hole(&s, &h) - clearance).abs() < 1e-12, "{sp:?} in {hp:?}: {}", clearance_shaft_hole(&s, &h));
        assert_eq!(fit_shaft_hole(&s, &h, &tol), fit, "{sp:?} in {hp:?}");
        assert_eq!(turn_shaft_hole(&s, &h), turns, "{sp:?} in {hp:?}");
    }
}

/// The exact decision for a shaft standing in a hole (its parts beyond the hole's ends against
/// the base) agrees with sampling, for square, hexagonal and round shafts in square, hexagonal and round holes, at
/// random places along the axis and turns about it that keep the cross-section inside.
#[test]
fn prismatic_shaft_in_hole_exact_agrees_with_sampling() {
    use super::prim::Prim;
    let base = Prim { shape: Primitive::Block { size: Vector3::new(60.0, 60.0, 40.0) }, pose: Pose::identity(), name: None };
    let holes = [
        Prim { shape: Primitive::Block { size: Vector3::new(20.4, 20.4, 24.0) }, pose: pos(0.0, 0.0, 12.0), name: None },
        Prim { shape: Primitive::Cylinder { radius: 15.0, height: 24.0 }, pose: pos(0.0, 0.0, 12.0), name: None },
        Prim { shape: Primitive::Prism { sides: 6, radius: 9.5, height: 24.0 }, pose: pos(0.0, 0.0, 12.0), name: None },
    ];
    let shafts = [
        Primitive::Block { size: Vector3::new(20.0, 20.0, 30.0) },
        Primitive::Cylinder { radius: 9.9, height: 30.0 },
        Primitive::Prism { sides: 6, radius: 9.2, height: 30.0 },
    ];
    let mut seed: u64 = 0x9e37_79b9_7f4a_7c15;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let tol = 0.05;
    let mut exact_cases = 0;
    for hole in &holes {
        for shape in &shafts {
            for _ in 0..40 {
                // the shaft's bottom between 6 mm above the floor and 6 mm below it, avoiding
                // the last half millimetre either side of it; a small turn about the axis
                let mut bottom = 6.0 - 12.0 * next();
                if bottom.abs() < 0.5 {
                    bottom = bottom.signum() * (bottom.abs() + 0.5);
                }
                let polygon = |p: &Primitive| !matches!(p, Primitive::Cylinder { .. });
                let turn = if polygon(shape) && polygon(&hole.shape) { 0.4 * next() - 0.2 } else { 90.0 * next() };
                let ws = rot_pose(0.1 * next(), 0.1 * next(), bottom + 15.0, Vector3::z(), turn);
                let shaft = Prim { shape: shape.clone(), pose: Pose::identity(), name: None };
                let Some(exact) = super::query::interpenetrate_shaft_hole(&shaft, &ws, &base, &base.pose, hole, &hole.pose, tol) else { continue };
                exact_cases += 1;
                let sampled = super::query::sample_overlap(&shaft, &ws, &base, &base.pose, &[], &[(hole, hole.pose)], tol / 2.0);
                assert_eq!(exact, sampled, "{shape:?} in {:?} with its bottom at {bottom:.3} (floor 0), turned {turn:.3}", hole.shape);
                assert_eq!(exact, bottom < 0.0, "{shape:?} at {bottom:.3}");
            }
        }
    }
    assert!(exact_cases >= 240, "{exact_cases} cases decided exactly");
}

// ---- regular polygons: prisms, their profiles, fits, turns and lineups --------------------

fn prism(n: u32, r: f64, h: f64) -> Solid {
    Solid::Primitive { prim: Primitive::Prism { sides: n, radius: r, height: h }, name: None }
}

/// A regular polygon's sizes: its corners on the circle of its radius, its sides at the
/// inscribed radius R cos(pi / n), its symmetry 360 / n degrees and its name.
#[test]
fn regular_profiles_have_their_sizes_symmetry_and_names() {
    let cases = [(3, 10.0, 5.0, 120.0, "triangle"), (4, 10.0, 10.0 / 2f64.sqrt(), 90.0, "square"), (6, 10.0, 5.0 * 3f64.sqrt(), 60.0, "hexagon"), (13, 1.0, (std::f64::consts::PI / 13.0).cos(), 360.0 / 13.0, "polygon")];
    for (n, r, inscribed, sym, name) in cases {
        let p = Profile::Regular { sides: n, radius: r };
        assert!((p.inscribed() - inscribed).abs() < 1e-12, "{p:?}: {}", p.inscribed());
        assert_eq!(p.circumscribed(), r);
        assert!((p.symmetry().unwrap().to_degrees() - sym).abs() < 1e-9, "{p:?}");
        assert_eq!(p.symbol(), name);
        assert_eq!(p.corners().len(), n as usize);
        assert!(p.corners().iter().all(|c| (c.norm() - r).abs() < 1e-12));
        assert!(p.sides().iter().all(|(_, a)| (a - inscribed).abs() < 1e-12));
    }
    assert_eq!(Profile::Rect { half_x: 3.0, half_y: 3.0 }.symbol(), "square");
    assert_eq!(Profile::Rect { half_x: 3.0, half_y: 4.0 }.symbol(), "rectangle");
}

/// Fits and turns by the shapes' sizes: a hexagonal shaft in a hexagonal socket fits by the
/// gap between their sides, lined up, and cannot turn (its corners reach past the socket's
/// sides); in a round bore wider than its corners it turns; one that clears the bore only by
/// its inscribed radius (its sides, not its corners) does not go in. A triangle in a hexagon
/// is lined up corner to corner.
#[test]
fn polygonal_fits_and_turns_follow_from_the_shapes() {
    let reg = |n: u32, r: f64| Profile::Regular { sides: n, radius: r };
    let round = |r: f64| Profile::Round { radius: r };
    let shaft = |p: Profile| Shaft { name: "s".into(), axis: Pose::identity(), radius: p.circumscribed(), profile: p, length: 40.0, two_ended: false };
    let hole = |p: Profile| Hole { name: "h".into(), kind: HoleKind::Socket, axis: Pose::identity(), radius: p.inscribed(), profile: p, depth: 20.0 };
    let c6 = (std::f64::consts::PI / 6.0).cos();
    let cases = [
        // hexagon in a hexagon 0.2 mm wider across its sides
        (reg(6, 9.0), reg(6, 9.0 + 0.2 / c6), 0.2, Fit::Snug, false),
        (reg(6, 9.0), reg(6, 9.0 + 1.0 / c6), 1.0, Fit::Loose, false),
        // wider still, its sides (9.79) clear the shaft's corners (9): it turns
        (reg(6, 9.0), reg(6, 9.0 + 2.0 / c6), 2.0, Fit::Loose, true),
        (reg(6, 9.0), round(10.5), 1.5, Fit::Loose, true),
        (reg(6, 9.0), round(9.3), 0.3, Fit::Snug, true),
        // clears the bore by its sides (7.79 mm) but not by its corners (9 mm)
        (reg(6, 9.0), round(8.5), -0.5, Fit::TooBig, false),
        (round(7.5), reg(6, 9.0), 9.0 * c6 - 7.5, Fit::Snug, true),
        // a triangle's corners go into a hexagon's corners: 10 - 9 = 1 along the corner line,
        // which puts each corner's side 0.866 from the hexagon's sides
        (reg(3, 9.0), reg(6, 10.0), 10.0 * c6 - 9.0 * c6, Fit::Uncertain, false),
        (reg(4, 8.0 * 2f64.sqrt()), Profile::Rect { half_x: 8.2, half_y: 8.2 }, 0.2, Fit::Snug, false),
    ];
    let tol = tolerances();
    for (sp, hp, clearance, fit, turns) in cases {
        let (s, h) = (shaft(sp), hole(hp));
        assert!((clearance_shaft_hole(&s, &h) - clearance).abs() < 1e-9, "{sp:?} in {hp:?}: {}", clearance_shaft_hole(&s, &h));
        assert_eq!(fit_shaft_hole(&s, &h, &tol), fit, "{sp:?} in {hp:?}");
        assert_eq!(turn_shaft_hole(&s, &h), turns, "{sp:?} in {hp:?}");
    }
    // the hexagons line up at a multiple of 60 degrees, the triangle at 30 (mod 120) in the hexagon
    let (t, _) = lineup_profile_profile(&reg(6, 9.0), &reg(6, 9.3));
    assert!((t.to_degrees() / 60.0 - (t.to_degrees() / 60.0).round()).abs() < 1e-9, "{}", t.to_degrees());
    let (t, _) = lineup_profile_profile(&reg(3, 9.0), &reg(6, 10.0));
    assert!(((t.to_degrees() - 30.0) / 60.0 - ((t.to_degrees() - 30.0) / 60.0).round()).abs() < 1e-9, "{}", t.to_degrees());
}

/// A hexagonal socket cut by a prism and a hexagonal shaft built from one, under a head: the
/// features carry their profiles (the hole's radius the inscribed one, the shaft's the
/// circumscribed one), and the prism's faces are named `top`, `bottom`, `side1`.. `side6`
/// with outward frames.
#[test]
fn prisms_make_hexagonal_sockets_shafts_and_faces() {
    let base = minus(block(60.0, 60.0, 30.0), vec![at(named("socket", prism(6, 9.5, 20.0)), 0.0, 0.0, 10.0)]);
    let peg = Solid::Union(vec![at(named("shaft", prism(6, 9.0, 38.0)), 0.0, 0.0, 19.0), at(named("head", cyl(15.0, 8.0)), 0.0, 0.0, 42.0)]);
    let nut = prism(6, 12.0, 10.0);
    let w = world_of(vec![("B", base, pos(0.0, 0.0, 15.0)), ("P", peg, pos(100.0, 0.0, 0.0)), ("N", nut, pos(-100.0, 0.0, 5.0))]);
    let m = Model::build(&w).unwrap();
    let socket = m.piece(PieceId(0)).unwrap().hole("socket").unwrap();
    assert_eq!((socket.kind, socket.profile.symbol()), (HoleKind::Socket, "hexagon"));
    assert!((socket.radius - 9.5 * (std::f64::consts::PI / 6.0).cos()).abs() < 1e-12 && (socket.depth - 15.0).abs() < 1e-9, "{socket:?}");
    let shaft = m.piece(PieceId(1)).unwrap().shaft("shaft").unwrap();
    assert_eq!((shaft.radius, shaft.profile.symbol(), shaft.length), (9.0, "hexagon", 38.0));
    assert!((shaft.axis.translation.vector - Vector3::zeros()).norm() < 1e-9 && (shaft.axis.rotation * Vector3::z()).z < -0.999, "tip at the bottom: {:?}", shaft.axis);
    // a lone squat prism is no shaft; its faces point outward from its centre
    let n = m.piece(PieceId(2)).unwrap();
    assert!(n.shafts().is_empty());
    let names: Vec<&str> = n.surfaces().iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["top", "bottom", "side1", "side2", "side3", "side4", "side5", "side6"]);
    for s in n.surfaces() {
        let out = s.frame.rotation * Vector3::z();
        let c = s.frame.translation.vector;
        assert!((out - c.normalize()).norm() < 1e-9, "{}: normal {out:?} at {c:?}", s.name);
        // just outside the face is outside the prism, just inside inside
        let prim = Primitive::Prism { sides: 6, radius: 12.0, height: 10.0 };
        assert!(super::prim::depth_local(&prim, &Point3::from(c + out * 0.01)) < 0.0 && super::prim::depth_local(&prim, &Point3::from(c - out * 0.01)) > 0.0, "{}", s.name);
    }
}

/// The exact separating-axis distance of prisms and blocks, and of a prism and a cylinder
/// parallel to it, agree with parry's (f32) contact query, at random poses.
#[test]
fn prism_distances_agree_with_parry() {
    use super::prim::{parry_signed_distance, signed_distance};
    let shapes = [
        Primitive::Prism { sides: 6, radius: 10.0, height: 20.0 },
        Primitive::Prism { sides: 3, radius: 8.0, height: 30.0 },
        Primitive::Block { size: Vector3::new(12.0, 18.0, 9.0) },
        Primitive::Cylinder { radius: 6.0, height: 14.0 },
    ];
    let mut seed: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut compared = 0;
    for a in &shapes[..2] {
        for b in &shapes {
            for _ in 0..60 {
                let parallel = matches!(b, Primitive::Cylinder { .. });
                let axis = if parallel { Vector3::z() } else { Vector3::new(next() - 0.5, next() - 0.5, next() - 0.5) };
                let wb = rot_pose(30.0 * next() - 15.0, 30.0 * next() - 15.0, 30.0 * next() - 15.0, axis, 360.0 * next());
                let exact = signed_distance(a, &Pose::identity(), b, &wb).unwrap();
                let Some(p) = parry_signed_distance(a, &Pose::identity(), b, &wb) else { continue };
                // both agree on overlap; the depth of an overlap to parry's f32 precision
                if exact < -0.01 || p < -0.01 {
                    assert!((exact - p).abs() < 2e-3, "{a:?} and {b:?} at {wb:?}: exact {exact}, parry {p}");
                } else {
                    assert!(exact > -0.02 && p > -0.02, "{a:?} and {b:?} at {wb:?}: exact {exact}, parry {p}");
                }
                compared += 1;
            }
        }
    }
    assert!(compared >= 400, "{compared}");
}

/// The box-box separating-axis formula (half extents, `rel` = pose of b in a's frame): each
/// axis's overlap from the boxes' projected radii, the reference [`super::prim::sat_polytopes`]
/// is held to for two blocks (the geometry had it as a copy beside it).
fn sat_box_box(ha: &Vector3<f64>, hb: &Vector3<f64>, rel: &Pose) -> f64 {
    let rb = rel.rotation.to_rotation_matrix();
    let bm = rb.matrix();
    let t = rel.translation.vector;
    let a_axes = [Vector3::x(), Vector3::y(), Vector3::z()];
    let b_axes = [bm.column(0).into_owned(), bm.column(1).into_owned(), bm.column(2).into_owned()];
    let mut axes: Vec<Vector3<f64>> = Vec::with_capacity(15);
    axes.extend(a_axes);
    axes.extend(b_axes);
    for u in &a_axes {
        for v in &b_axes {
            let c = u.cross(v);
            let n = c.norm();
            if n > 1e-9 {
                axes.push(c / n);
            }
        }
    }
    let mut overlaps = Vec::with_capacity(axes.len());
    for l in &axes {
        let ra: f64 = (0..3).map(|i| ha[i] * a_axes[i].dot(l).abs()).sum();
        let rbv: f64 = (0..3).map(|i| hb[i] * b_axes[i].dot(l).abs()).sum();
        overlaps.push(ra + rbv - t.dot(l).abs());
    }
    -overlaps.iter().copied().fold(f64::INFINITY, f64::min)
}

proptest::proptest! {
    /// The separating-axis distance of two polytopes, for two blocks, is the box-box formula's
    /// (the same fifteen axes: both boxes' face normals and their edges' cross products), at
    /// random sizes and poses, apart, touching or overlapping.
    #[test]
    fn polytope_distance_of_two_blocks_is_the_box_formulas(
        a in (1.0f64..80.0, 1.0f64..80.0, 1.0f64..80.0), b in (1.0f64..80.0, 1.0f64..80.0, 1.0f64..80.0),
        t in (-90.0f64..90.0, -90.0f64..90.0, -90.0f64..90.0), axis in (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0),
        deg in proptest::prop_oneof![proptest::strategy::Just(0.0), proptest::strategy::Just(90.0), -360.0f64..360.0],
    ) {
        use super::prim::sat_polytopes;
        let (sa, sb) = (Vector3::new(a.0, a.1, a.2), Vector3::new(b.0, b.1, b.2));
        let axis = if Vector3::new(axis.0, axis.1, axis.2).norm() < 1e-3 { Vector3::z() } else { Vector3::new(axis.0, axis.1, axis.2) };
        let rel = rot_pose(t.0, t.1, t.2, axis, deg);
        let boxes = sat_box_box(&(sa / 2.0), &(sb / 2.0), &rel);
        let polys = sat_polytopes(&Primitive::Block { size: sa }, &Primitive::Block { size: sb }, &rel);
        proptest::prop_assert!((boxes - polys).abs() < 1e-9, "box formula {boxes}, polytopes {polys} for {sa:?} and {sb:?} at {rel:?}");
        // and two blocks' distance is that one, exactly
        let d = super::prim::signed_distance(&Primitive::Block { size: sa }, &Pose::identity(), &Primitive::Block { size: sb }, &rel);
        proptest::prop_assert_eq!(d, Some(polys));
    }

    /// Any regular polygon's inscribed radius is at most its circumscribed one; the clearance
    /// of one in another repeats with either's symmetry; the lineup is at least as good as
    /// every other turn; and at the lineup the shaft's section lies inside the hole's exactly
    /// when the clearance is not negative.
    #[test]
    fn regular_polygon_fits_repeat_with_their_symmetry(
        ns in 3u32..=12, nh in 3u32..=12, rs in 1.0f64..50.0, grow in -0.3f64..0.6, theta in -3.2f64..3.2,
    ) {
        let s = Profile::Regular { sides: ns, radius: rs };
        let h = Profile::Regular { sides: nh, radius: rs * (1.0 + grow) };
        proptest::prop_assert!(s.inscribed() <= s.circumscribed());
        let c = clearance_profile_profile(&s, &h, theta);
        for sym in [s.symmetry().unwrap(), h.symmetry().unwrap()] {
            let d = clearance_profile_profile(&s, &h, theta + sym);
            proptest::prop_assert!((c - d).abs() < 1e-9, "{c} vs {d} after {sym}");
        }
        let (t, best) = lineup_profile_profile(&s, &h);
        proptest::prop_assert!(best >= c - 1e-9, "lineup {best} at {t} worse than {c} at {theta}");
        proptest::prop_assert!((clearance_profile_profile(&s, &h, t) - best).abs() < 1e-12);
        let ws = Pose::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&Vector3::z_axis(), t));
        let inside = super::query::section_inside(&s, &ws, &h, &Pose::identity(), 1e-9);
        proptest::prop_assert_eq!(inside, best >= -1e-9, "clearance {} at {}", best, t);
        // the same shape a little wider lines up side to side: the gap between the sides
        if ns == nh {
            proptest::prop_assert!((best - (h.inscribed() - s.inscribed())).abs() < 1e-9, "{best}");
        }
        // a round hole takes it by its corners at any turn
        let round = Profile::Round { radius: rs * (1.0 + grow) };
        proptest::prop_assert!((clearance_profile_profile(&s, &round, theta) - rs * grow).abs() < 1e-9);
    }
}

/// An unnamed hole takes the first numbered name no other feature has: beside a hole named
/// `socket` it is `socket2`, and an unnamed shaft beside a primitive named `cylinder` is
/// `cylinder2`; every feature name of a piece is its own.
#[test]
fn unnamed_features_skip_the_names_others_have() {
    let s = minus(block(130.0, 50.0, 30.0), vec![at(cyl(7.0, 20.0), -32.0, 0.0, 10.0), at(named("socket", cyl(7.0, 20.0)), 32.0, 0.0, 10.0)]);
    let w = world_of(vec![("Rail", s, pos(0.0, 0.0, 15.0))]);
    let m = Model::build(&w).unwrap();
    let mut names: Vec<(String, i64)> = m.piece(PieceId(0)).unwrap().holes().iter().map(|h| (h.name.clone(), h.axis.translation.x.round() as i64)).collect();
    names.sort();
    assert_eq!(names, [("socket".to_string(), 32), ("socket2".to_string(), -32)]);
    let peg = Solid::Union(vec![at(cyl(6.0, 30.0), 0.0, 0.0, 15.0), at(named("cylinder", cyl(12.0, 6.0)), 0.0, 0.0, 33.0)]);
    let m = Model::build(&world_of(vec![("Pin", peg, pos(0.0, 0.0, 0.0))])).unwrap();
    let mut names: Vec<(String, i64)> = m.piece(PieceId(0)).unwrap().shafts().iter().map(|s| (s.name.clone(), s.radius.round() as i64)).collect();
    names.sort();
    assert_eq!(names, [("cylinder".to_string(), 12), ("cylinder2".to_string(), 6)]);
}
