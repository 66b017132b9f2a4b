//! Unit tests of the renderer: visibility of edge pieces (whole, hidden, split at the exact
//! silhouette, seen through a socket or a bore), silhouettes and rims of cylinders, byte
//! stability and the gripper.

use nalgebra::Vector3;

use super::body::{self, Cell};
use super::camera::{Camera, View};
use super::edges::{self, Curve, Edge};
use super::visibility::{self, Tolerance};
use super::*;
use crate::solid::tests::{at, block, cyl, minus, named, pos, rot_pose, world_of};
use crate::world::Primitive;

/// An edge and its drawn runs.
type EdgeRuns = (Edge, Vec<(f64, f64)>);

/// Every edge of the world's cells at their placements, with its drawn runs.
fn runs_of(world: &World, view: View) -> (Vec<Cell>, Vec<EdgeRuns>) {
    let cam = Camera::new(view);
    let tol = Tolerance::of(world);
    let cells = body::cells(world, &world.placements);
    let out = edges::edges(&cells, &cam)
        .into_iter()
        .map(|e| {
            let r = visibility::visible_runs(&cells, &e, &cam, &tol);
            (e, r)
        })
        .collect();
    (cells, out)
}

fn drawn_fraction(runs: &[(f64, f64)]) -> f64 {
    runs.iter().map(|(a, b)| b - a).sum()
}

#[test]
fn a_lone_blocks_visible_edges_are_whole_and_its_back_edges_hidden() {
    let w = world_of(vec![("box", block(20.0, 20.0, 20.0), pos(0.0, 0.0, 10.0))]);
    let (_, edges) = runs_of(&w, View::Iso);
    let whole = edges.iter().filter(|(_, r)| r.len() == 1 && (r[0].0 - 0.0).abs() < 1e-12 && (r[0].1 - 1.0).abs() < 1e-12).count();
    let none = edges.iter().filter(|(_, r)| r.is_empty()).count();
    assert_eq!((whole, none), (9, 3), "{edges:?}");
    // the hidden ones meet at the corner away from the viewer (-x, +y, bottom)
    for (e, r) in &edges {
        if r.is_empty() {
            let Curve::Segment(a, b) = &e.curve else { panic!() };
            let far = nalgebra::Point3::new(-10.0, 10.0, 0.0);
            assert!((a - far).norm() < 1e-9 || (b - far).norm() < 1e-9, "{a} {b}");
        }
    }
}

#[test]
fn a_face_seen_edge_on_hides_the_edges_behind_it() {
    // front view: only the four edges of the front face are drawn
    let w = world_of(vec![("box", block(20.0, 20.0, 20.0), pos(0.0, 0.0, 10.0))]);
    let (_, edges) = runs_of(&w, View::Front);
    let drawn: Vec<_> = edges.iter().filter(|(_, r)| !r.is_empty()).collect();
    assert_eq!(drawn.len(), 4, "only the front face's edges: {drawn:?}");
    for (e, _) in drawn {
        let Curve::Segment(a, b) = &e.curve else { panic!() };
        assert!(a.y == -10.0 || b.y == -10.0, "{a} {b}");
    }
}

#[test]
fn a_small_block_behind_a_big_one_has_no_drawn_edge() {
    let w = world_of(vec![
        ("big", block(60.0, 20.0, 40.0), pos(0.0, 0.0, 20.0)),
        ("small", block(20.0, 20.0, 20.0), pos(5.0, 40.0, 10.0)),
    ]);
    let (cells, edges) = runs_of(&w, View::Front);
    for (e, r) in &edges {
        if cells[e.cell].piece == Some(crate::world::PieceId(1)) {
            assert!(r.is_empty(), "{e:?} drawn at {r:?}");
        }
    }
}

#[test]
fn an_edge_half_behind_a_block_is_split_at_the_blocks_silhouette() {
    // the back block's top-front edge runs x = 0..40 at z = 10; the front block covers x <= 10
    let w = world_of(vec![
        ("front", block(20.0, 20.0, 20.0), pos(0.0, 0.0, 10.0)),
        ("back", block(40.0, 10.0, 10.0), pos(20.0, 30.0, 5.0)),
    ]);
    let cam = Camera::new(View::Front);
    let tol = Tolerance::of(&w);
    let cells = body::cells(&w, &w.placements);
    let edge = Edge {
        cell: 1,
        curve: Curve::Segment(nalgebra::Point3::new(0.0, 25.0, 10.0), nalgebra::Point3::new(40.0, 25.0, 10.0)),
        feature: false,
    };
    let r = visibility::visible_runs(&cells, &edge, &cam, &tol);
    assert_eq!(r.len(), 1, "{r:?}");
    // x = 10 plus the contact shell of the front block
    let t = (10.0 + tol.shell) / 40.0;
    assert!((r[0].0 - t).abs() < 1e-9 && r[0].1 == 1.0, "{r:?}");
}

/// A 40 mm cube with a socket of radius 8 and depth 8 on its local +Z face.
fn socket_block() -> crate::world::Solid {
    minus(block(40.0, 40.0, 40.0), vec![named("socket", at(cyl(8.0, 12.0), 0.0, 0.0, 18.0))])
}

#[test]
fn a_socket_facing_the_viewer_shows_its_rim_and_floor() {
    // socket turned to face -Y, toward the front viewer
    let w = world_of(vec![("s", socket_block(), rot_pose(0.0, 0.0, 20.0, Vector3::x(), 90.0))]);
    let (_, edges) = runs_of(&w, View::Front);
    let circles: Vec<_> = edges.iter().filter(|(e, _)| e.feature && matches!(e.curve, Curve::Circle { .. })).collect();
    assert_eq!(circles.len(), 2);
    for (_, r) in circles {
        assert!((drawn_fraction(r) - 1.0).abs() < 1e-9, "{r:?}");
    }
    // facing away: nothing of the socket is seen
    let w = world_of(vec![("s", socket_block(), rot_pose(0.0, 0.0, 20.0, Vector3::x(), -90.0))]);
    let (_, edges) = runs_of(&w, View::Front);
    assert!(edges.iter().filter(|(e, _)| e.feature).all(|(_, r)| r.is_empty()));
}

#[test]
fn a_socket_seen_from_above_at_an_angle_shows_its_rim_and_part_of_its_floor() {
    let w = world_of(vec![("s", socket_block(), pos(0.0, 0.0, 20.0))]);
    let (_, edges) = runs_of(&w, View::Iso);
    let mut fractions: Vec<f64> = edges
        .iter()
        .filter(|(e, _)| e.feature && matches!(e.curve, Curve::Circle { .. }))
        .map(|(_, r)| drawn_fraction(r))
        .collect();
    fractions.sort_by(f64::total_cmp);
    // the floor (8 deep, radius 8, seen 35 degrees from above) is mostly hidden by the near wall; the rim is whole
    assert!(fractions[0] > 0.0 && fractions[0] < 0.5, "{fractions:?}");
    assert!((fractions[1] - 1.0).abs() < 1e-9, "{fractions:?}");
    // the wall's silhouette lines are inside the block, behind the rim
    assert!(edges.iter().filter(|(e, _)| e.feature && matches!(e.curve, Curve::Segment(..))).all(|(_, r)| r.is_empty()));
}

#[test]
fn a_bore_shows_its_far_rim_through_the_hole() {
    let w = world_of(vec![("w", minus(cyl(30.0, 10.0), vec![named("bore", cyl(6.0, 14.0))]), pos(0.0, 0.0, 5.0))]);
    let (_, edges) = runs_of(&w, View::Top);
    let rims: Vec<_> = edges.iter().filter(|(e, _)| e.feature && matches!(e.curve, Curve::Circle { .. })).collect();
    assert_eq!(rims.len(), 2);
    for (_, r) in rims {
        assert!((drawn_fraction(r) - 1.0).abs() < 1e-9, "{r:?}");
    }
}

#[test]
fn a_standing_cylinder_shows_its_silhouettes_top_rim_and_front_half_of_its_bottom_rim() {
    let w = world_of(vec![("c", cyl(10.0, 30.0), pos(0.0, 0.0, 15.0))]);
    let (_, edges) = runs_of(&w, View::Iso);
    assert_eq!(edges.len(), 4);
    let f: Vec<f64> = edges.iter().map(|(_, r)| drawn_fraction(r)).collect();
    assert!((f[0] - 0.5).abs() < 1e-4, "bottom rim {f:?}");
    assert!((f[1] - 1.0).abs() < 1e-9, "top rim {f:?}");
    assert!((f[2] - 1.0).abs() < 1e-9 && (f[3] - 1.0).abs() < 1e-9, "silhouettes {f:?}");
    // looking along the axis there are no silhouettes, and the bottom rim hides under the top
    let (_, edges) = runs_of(&w, View::Top);
    assert_eq!(edges.len(), 2);
}

#[test]
fn svg_output_is_byte_stable_and_rounded() {
    let w = world_of(vec![("c", minus(cyl(10.0, 30.0), vec![cyl(3.0, 40.0)]), pos(1.0 / 3.0, 0.0, 15.0))]);
    let state = ArmState { poses: w.placements.clone(), hotspot: w.start.hotspot, open: true, holding: None, jaws: crate::solid::Jaws::open(&w.gripper), moved: Vec::new() };
    let a = svg(&draw(&w, &state, View::Iso), &SvgConfig::default());
    let b = svg(&draw(&w, &state, View::Iso), &SvgConfig::default());
    assert_eq!(a, b);
    assert!(!a.contains("-0 ") && !a.contains("-0,"), "negative zero in\n{a}");
    for tok in a.split(|c: char| !(c.is_ascii_digit() || c == '.')) {
        if let Some((_, frac)) = tok.split_once('.') {
            assert!(frac.len() <= 2, "{tok} has more than two decimals");
        }
    }
    assert!(a.contains(r#"<text x="#) && a.contains(">c</text>"));
}

#[test]
fn the_gripper_is_drawn_with_its_fingers_on_the_held_pieces_faces() {
    let hs = rot_pose(0.0, 0.0, 10.0, Vector3::x(), 180.0);
    let w = world_of(vec![("c", block(30.0, 20.0, 20.0), pos(0.0, 0.0, 10.0))]);
    let mut emu = crate::emulator::Emulator::new(&w).expect("builds");
    emu.step(&crate::world::Command::MoveTo(hs));
    emu.step(&crate::world::Command::Close);
    assert_eq!(emu.holding(), Some(crate::world::PieceId(0)));
    let state = ArmState::of(&emu);
    let parts = body::gripper_cells(&state.hotspot, &w.gripper, state.jaws);
    assert_eq!(parts.len(), 4);
    // the fingers' inner faces touch the piece's sides (x = +-15), within the contact tolerance
    let inner = |c: &Cell| {
        let Primitive::Block { size } = &c.base.shape else { panic!() };
        c.base.pose.translation.vector.x.abs() - size.x / 2.0
    };
    let tol = w.tolerances.contact;
    for f in &parts[..2] {
        let gap = inner(f) - 15.0;
        assert!((0.0..=tol).contains(&gap), "a finger {gap} mm off the face");
    }
}
