//! Hidden-line removal: which parts of an edge the viewer sees.
//!
//! A point of an edge of cell `i` is *drawn* when it exists (it is not strictly inside one of
//! the cell's holes, nor strictly inside another cell of the same piece) and is *visible*: the
//! ray from it toward the viewer passes through no material. Material along the ray is, for
//! the edge's own cell, its primitive grown by a tenth of a hair with its holes grown by a hair
//! (an edge is not hidden by the faces it bounds, which the ray leaves at once, but a face
//! seen edge-on hides the edges behind it); for every other cell, its primitive grown by
//! twice the contact tolerance with its holes shrunk as much (so a ray grazing a face the
//! point rests on is hidden, since pieces at rest touch only within the tolerance). Material
//! that starts ahead of the point hides it; material around the point itself (the point lies
//! on that cell's boundary or in its contact shell) hides it only when the ray stays inside
//! for more than `reach`, that is when it runs along the face rather than leaving it. Holes are honoured, so one sees
//! into a socket and through a bore.
//!
//! An edge is sampled every half millimetre; each change between drawn and hidden is refined
//! by bisection to far below the output's 0.01 mm, so the runs are exact for the drawing.

use nalgebra::{Point3, Vector3};

use super::body::{depth_prim_point, inside_cell_point, material_cell_line, Cell};
use super::camera::Camera;
use super::edges::{Curve, Edge};
use super::{Bounds, PieceDrawing, Point2, Stroke};
use crate::world::PieceId;
use crate::world::World;

/// The tolerances of the visibility test.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Tolerance {
    /// How far a cell's own holes are pushed out, and the depth that counts as strictly inside (mm).
    pub own: f64,
    /// How far other cells are grown, and their holes shrunk (mm).
    pub shell: f64,
    /// Material must reach this far along the ray to hide a point (mm).
    pub reach: f64,
}

impl Tolerance {
    pub fn of(world: &World) -> Tolerance {
        let shell = 2.0 * world.tolerances.contact.max(0.0) + 1e-6;
        Tolerance { own: 1e-6, shell, reach: (10.0 * shell).max(0.05) }
    }
}

/// Sampling step along an edge (mm) and the bounds on the number of samples.
const STEP: f64 = 0.5;
const MIN_SAMPLES: usize = 32;
const MAX_SAMPLES: usize = 8000;
/// Bisection steps when refining a change of visibility.
const REFINE: usize = 40;
/// Runs shorter than this (mm) are dropped.
const MIN_RUN: f64 = 0.01;

/// The drawn runs `[t0, t1]` of `edge` among `cells`.
pub(crate) fn visible_runs(cells: &[Cell], edge: &Edge, cam: &Camera, tol: &Tolerance) -> Vec<(f64, f64)> {
    runs(&edge.curve, |p| exists(cells, edge, &p, tol) && visible(cells, Some(edge.cell), &p, cam, tol))
}

/// Whether a point on the table's border is seen: no cell's material lies toward the viewer.
pub(crate) fn visible_from_outside(cells: &[Cell], p: Point3<f64>, cam: &Camera, tol: &Tolerance) -> bool {
    visible(cells, None, &p, cam, tol)
}

/// Whether an edge point lies on the boundary of its piece's material.
pub(crate) fn exists(cells: &[Cell], edge: &Edge, p: &Point3<f64>, tol: &Tolerance) -> bool {
    let own = &cells[edge.cell];
    if edge.feature {
        // a hole's edge lies in or on its base, and in no other hole of the cell
        if depth_prim_point(&own.base, p) < -tol.shell {
            return false;
        }
        if own.holes.iter().any(|h| depth_prim_point(h, p) > tol.own) {
            return false;
        }
    } else if own.holes.iter().any(|h| depth_prim_point(h, p) > tol.own) {
        return false;
    }
    !cells
        .iter()
        .enumerate()
        .any(|(j, c)| j != edge.cell && c.piece.is_some() && c.piece == own.piece && inside_cell_point(c, p, tol.own))
}

/// Whether the ray from `p` toward the viewer passes through no material; `owner` is the
/// cell whose edge `p` lies on.
pub(crate) fn visible(cells: &[Cell], owner: Option<usize>, p: &Point3<f64>, cam: &Camera, tol: &Tolerance) -> bool {
    cells.iter().enumerate().all(|(j, c)| {
        // own faces a hair grown, so a face seen edge-on hides the edges behind it
        let (grow, hole_grow, reach) =
            if Some(j) == owner { (1e-3 * tol.own, tol.own, OWN_REACH) } else { (tol.shell, -tol.shell, tol.reach) };
        material_cell_line(c, p, &cam.toward, grow, hole_grow).iter().all(|&(s0, s1)| {
            if s0 > 0.0 {
                // material ahead of the point hides it
                s1 - s0 <= 1e-9
            } else {
                // the point is on (or within the contact shell of) this cell's boundary
                s1 <= reach
            }
        })
    })
}

/// How far a ray from an edge point may run inside its own cell's hair-grown faces (a
/// tangent ray to a cylinder's silhouette runs about sqrt(2 r 1e-9) inside).
const OWN_REACH: f64 = 1e-3;

/// The runs of a curve where `drawn` holds: sampled, then refined by bisection. A circle's
/// run across t = 0 comes out as one run `[t0, t1]` with `t1 > 1`.
pub(crate) fn runs(curve: &Curve, drawn: impl Fn(Point3<f64>) -> bool) -> Vec<(f64, f64)> {
    let len = curve.length();
    let n = ((len / STEP).ceil() as usize).clamp(MIN_SAMPLES, MAX_SAMPLES);
    let t = |i: usize| i as f64 / n as f64;
    let vals: Vec<bool> = (0..=n)
        .map(|i| if curve.periodic() && i == n { drawn(curve.point(0.0)) } else { drawn(curve.point(t(i))) })
        .collect();
    let refine = |mut off: f64, mut on: f64| {
        for _ in 0..REFINE {
            let mid = 0.5 * (off + on);
            if drawn(curve.point(mid)) {
                on = mid;
            } else {
                off = mid;
            }
        }
        on
    };
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut i = 0;
    while i <= n {
        if !vals[i] {
            i += 1;
            continue;
        }
        let start = if i == 0 { 0.0 } else { refine(t(i - 1), t(i)) };
        let mut j = i;
        while j < n && vals[j + 1] {
            j += 1;
        }
        let end = if j == n { 1.0 } else { refine(t(j + 1), t(j)) };
        out.push((start, end));
        i = j + 1;
    }
    if curve.periodic() && out.len() >= 2 {
        let first = out[0];
        let last = out[out.len() - 1];
        if first.0 == 0.0 && last.1 == 1.0 {
            out.remove(0);
            if let Some(l) = out.last_mut() {
                l.1 = 1.0 + first.1;
            }
        }
    }
    out.retain(|&(a, b)| (b - a) * len >= MIN_RUN);
    out
}

/// Where a piece's name may go, best first: the points of a grid over the piece's picture
/// where the viewer sees this piece first, nearest to the projection of its centre first;
/// when there are none, its visible stroke points the same way; empty when nothing of it is
/// seen.
pub(crate) fn label_candidates(cells: &[Cell], pd: &PieceDrawing, area: &Bounds, cam: &Camera) -> Vec<Point2> {
    let own: Vec<&Cell> = cells.iter().filter(|c| c.piece == Some(pd.id)).collect();
    if own.is_empty() || area.is_empty() {
        return Vec::new();
    }
    let centre = Point3::from(own.iter().map(|c| c.base.pose.translation.vector).sum::<Vector3<f64>>() / own.len() as f64);
    let c2 = cam.project(&centre);
    const GRID: usize = 24;
    let mut grid = vec![c2];
    for i in 0..=GRID {
        for j in 0..=GRID {
            let (fx, fy) = (i as f64 / GRID as f64, j as f64 / GRID as f64);
            grid.push([area.min[0] + fx * area.width(), area.min[1] + fy * area.height()]);
        }
    }
    let mut out: Vec<Point2> = grid.into_iter().filter(|q| front_piece(cells, q, cam) == Some(pd.id)).collect();
    if out.is_empty() {
        for s in pd.edges.iter().chain(&pd.features) {
            let mid = match s {
                Stroke::Line(a, b) => [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0],
                Stroke::Cubic(a, b, c, d) => {
                    [(a[0] + 3.0 * b[0] + 3.0 * c[0] + d[0]) / 8.0, (a[1] + 3.0 * b[1] + 3.0 * c[1] + d[1]) / 8.0]
                }
            };
            out.extend([s.start(), mid, s.end()]);
        }
    }
    let dist = |q: &Point2| (q[0] - c2[0]).hypot(q[1] - c2[1]);
    // a stable sort keeps grid order among equals
    out.sort_by(|a, b| dist(a).total_cmp(&dist(b)));
    out
}

/// Labels for pieces with `candidates` (best first each): the pieces with the fewest places
/// choose first, each its best place at least `spacing` from the labels placed before (its
/// best place outright when every place is crowded).
pub(crate) fn place_labels(candidates: &[Vec<Point2>], spacing: f64) -> Vec<Option<Point2>> {
    let mut order: Vec<usize> = (0..candidates.len()).collect();
    order.sort_by_key(|&i| (candidates[i].len(), i));
    let mut out = vec![None; candidates.len()];
    let mut placed: Vec<Point2> = Vec::new();
    for i in order {
        let free = |q: &&Point2| placed.iter().all(|p| (p[0] - q[0]).hypot(p[1] - q[1]) >= spacing);
        let pick = candidates[i].iter().find(free).or(candidates[i].first()).copied();
        placed.extend(pick);
        out[i] = pick;
    }
    out
}

/// The piece the viewer sees first at a point of the drawing plane.
fn front_piece(cells: &[Cell], q: &Point2, cam: &Camera) -> Option<PieceId> {
    let origin = Point3::from(cam.right * q[0] - cam.up * q[1]);
    let mut front: Option<(f64, Option<PieceId>)> = None;
    for c in cells {
        for (_, s1) in material_cell_line(c, &origin, &cam.toward, 0.0, 0.0) {
            if front.is_none_or(|(f, _)| s1 > f) {
                front = Some((s1, c.piece));
            }
        }
    }
    front.and_then(|(_, p)| p)
}
