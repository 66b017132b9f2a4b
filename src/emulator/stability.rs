//! Quasi-static stability (the centre of mass over the hull of a piece's support contacts)
//! and the check of a world's start state (no overlaps, nothing below the table, nothing
//! floating or unstable, the gripper clear).

use std::fmt;

use nalgebra::{Point2, Point3};

use super::motion::{Movers, Ride};
use super::Emulator;
use crate::solid::{gripper_parts, overlap_aabb_aabb, Holes, Obstacle};
use crate::lang::fmt_num;
use crate::world::{PieceId, World};

/// Grid of vertical probes over the plan-view overlap of a piece and its support.
const PROBES: usize = 12;

/// A piece whose centre of mass is not over its support.
#[derive(Clone, Debug, PartialEq)]
pub struct Unstable {
    pub piece: String,
    /// What it rests on (`table` or piece names).
    pub supports: Vec<String>,
    /// How far (mm, in plan view) its centre of mass lies outside the hull of its contacts;
    /// `None` when no contact area was found (an edge or point contact).
    pub outside: Option<f64>,
    /// The table's area (`x_min, x_max, y_min, y_max`) when the piece rests on the table's
    /// plane past its edge (the table holds it only within its area).
    pub past_edge: Option<[f64; 4]>,
}

impl fmt::Display for Unstable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let on = if self.supports.is_empty() { String::from("anything") } else { self.supports.join(" and ") };
        match (self.outside, self.past_edge) {
            (Some(d), _) => write!(f, "{} would not stay on {on}: its centre is {d:.3} mm outside its contact with {on}", self.piece)?,
            (None, Some(_)) => write!(f, "{} would not stay on {on}: it is past the table's edge", self.piece)?,
            (None, None) => write!(f, "{} would not stay on {on}: it touches {on} only at an edge or a point", self.piece)?,
        }
        if let Some([x0, x1, y0, y1]) = self.past_edge {
            write!(f, " (the table is x {} to {}, y {} to {} mm: table(..) in the domain facts)", fmt_num(x0), fmt_num(x1), fmt_num(y0), fmt_num(y1))?;
        }
        Ok(())
    }
}

/// What is wrong with a world's start state, naming the pieces.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum StartError {
    #[error("pieces {0} and {1} interpenetrate at the start")]
    Interpenetrating(String, String),
    #[error("piece {0} reaches below the table at the start")]
    BelowTable(String),
    #[error("piece {0} rests on nothing at the start: it would fall {2:.3} mm onto {1} (say start_holding({0}) if the gripper holds it)")]
    Floating(String, String, f64),
    #[error("at the start, {0}")]
    Unstable(Unstable),
    #[error("at the start, the gripper's {part} is in {what}")]
    Gripper { part: String, what: String },
}

impl StartError {
    /// The pieces the error names.
    pub fn pieces(&self) -> Vec<&str> {
        match self {
            StartError::Interpenetrating(a, b) => vec![a, b],
            StartError::BelowTable(a) => vec![a],
            StartError::Floating(a, b, _) => {
                let below = b.strip_prefix("piece ").unwrap_or(b);
                if below == b { vec![a] } else { vec![a, below] }
            }
            StartError::Unstable(u) => std::iter::once(u.piece.as_str()).chain(u.supports.iter().map(String::as_str)).collect(),
            StartError::Gripper { what, .. } => vec![what],
        }
    }
}

/// Check a world's start state (see the module doc). A world whose solids do not build is
/// left to the solid model's own error.
pub fn check_start(world: &World) -> Result<(), StartError> {
    let Ok(emu) = Emulator::new(world) else { return Ok(()) };
    let n = emu.poses.len();
    let boxes = emu.boxes();
    for i in 0..n {
        let p = PieceId(i as u32);
        if emu.model.interpenetrate_piece_table(p, &emu.poses[i]) {
            return Err(StartError::BelowTable(emu.name(p).to_string()));
        }
    }
    for i in 0..n {
        for j in i + 1..n {
            let (p, q) = (PieceId(i as u32), PieceId(j as u32));
            if overlap_aabb_aabb(&boxes[i], &boxes[j], 0.0)
                && emu.model.interpenetrate_piece_piece(p, &emu.poses[i], q, &emu.poses[j], Holes::Honoured)
            {
                return Err(StartError::Interpenetrating(emu.name(p).to_string(), emu.name(q).to_string()));
            }
        }
    }
    let held = emu.carried_set();
    for i in 0..n {
        let p = PieceId(i as u32);
        if held.iter().any(|c| c.0 == p && c.1 != Ride::Loose) {
            continue;
        }
        if !emu.supported(p) {
            let pose = emu.poses[i];
            let height = emu.model.lowest_point_piece(p, &pose).unwrap_or(0.0);
            let down = nalgebra::Unit::new_unchecked(-nalgebra::Vector3::z());
            let fall = emu.model.sweep_piece_pieces(p, &emu.poses, &down, height.max(0.0));
            let onto = emu.blocker(fall.blocker.unwrap_or(Obstacle::Table)).to_string();
            return Err(StartError::Floating(emu.name(p).to_string(), onto, fall.travelled));
        }
        emu.stability(p).map_err(StartError::Unstable)?;
    }
    let mv = Movers { parts: gripper_parts(&emu.gripper, emu.jaws), carried: held };
    if let Some(hit) = emu.end_hit(&mv, &nalgebra::Isometry3::identity(), Holes::Honoured) {
        if mv.parts.iter().any(|p| p.name == hit.body) {
            return Err(StartError::Gripper { part: hit.body, what: hit.blocker.to_string() });
        }
    }
    Ok(())
}

/// 2-D cross product of (b - a) and (c - a).
fn cross(a: &Point2<f64>, b: &Point2<f64>, c: &Point2<f64>) -> f64 {
    (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x)
}

/// The convex hull of plan-view points (Andrew's monotone chain), counter-clockwise.
fn hull(mut pts: Vec<Point2<f64>>) -> Vec<Point2<f64>> {
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    pts.dedup_by(|a, b| (a.x - b.x).abs() < 1e-9 && (a.y - b.y).abs() < 1e-9);
    if pts.len() < 3 {
        return pts;
    }
    let mut lower: Vec<Point2<f64>> = Vec::new();
    for p in &pts {
        while lower.len() >= 2 && cross(&lower[lower.len() - 2], &lower[lower.len() - 1], p) <= 0.0 {
            lower.pop();
        }
        lower.push(*p);
    }
    let mut upper: Vec<Point2<f64>> = Vec::new();
    for p in pts.iter().rev() {
        while upper.len() >= 2 && cross(&upper[upper.len() - 2], &upper[upper.len() - 1], p) <= 0.0 {
            upper.pop();
        }
        upper.push(*p);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

/// Distance from `c` to a segment.
fn seg_dist(c: &Point2<f64>, a: &Point2<f64>, b: &Point2<f64>) -> f64 {
    let ab = b - a;
    let t = if ab.norm_squared() > 0.0 { ((c - a).dot(&ab) / ab.norm_squared()).clamp(0.0, 1.0) } else { 0.0 };
    (c - (a + ab * t)).norm()
}

/// How far `c` lies outside the convex polygon `h` (0 inside; infinite when `h` is empty).
fn outside(c: &Point2<f64>, h: &[Point2<f64>]) -> f64 {
    match h.len() {
        0 => f64::INFINITY,
        1 => (c - h[0]).norm(),
        2 => seg_dist(c, &h[0], &h[1]),
        k => {
            let inside = (0..k).all(|i| cross(&h[i], &h[(i + 1) % k], c) >= 0.0);
            if inside {
                0.0
            } else {
                (0..k).map(|i| seg_dist(c, &h[i], &h[(i + 1) % k])).fold(f64::INFINITY, f64::min)
            }
        }
    }
}

impl Emulator {
    /// What unheld piece `p` rests on: the table and the pieces below it.
    pub(super) fn supports_of(&self, p: PieceId) -> Vec<Obstacle> {
        let tol = self.model.tolerances().contact.max(0.0);
        let mut out = Vec::new();
        let Some(pose) = self.poses.get(p.index()) else { return out };
        if self.model.lowest_point_piece(p, pose).is_some_and(|z| z <= tol) {
            out.push(Obstacle::Table);
        }
        let boxes = self.boxes();
        for i in 0..self.poses.len() {
            let q = PieceId(i as u32);
            if q != p && self.rests_on(p, q, &boxes) {
                out.push(Obstacle::Piece(q));
            }
        }
        out
    }

    /// Whether unheld piece `p` is stable where it is: its centre of mass over the hull of
    /// its contacts with its supports, within the contact tolerance.
    pub fn stability(&self, p: PieceId) -> Result<(), Unstable> {
        let model = &self.model;
        let tol = model.tolerances().contact.max(0.0);
        let near = 2.0 * tol + 1e-6;
        let Some(pose) = self.poses.get(p.index()).copied() else { return Ok(()) };
        let supports = self.supports_of(p);
        let names: Vec<String> = supports.iter().map(|o| match o {
            Obstacle::Table => String::from("the table"),
            Obstacle::Piece(q) => self.name(*q).to_string(),
        }).collect();
        // A shaft inside a hole is held upright by the hole's wall.
        let inserted = (0..self.poses.len()).map(|i| PieceId(i as u32)).filter(|&q| q != p).any(|q| {
            let (Some(mp), Some(mq), Some(qpose)) = (model.piece(p), model.piece(q), self.poses.get(q.index())) else { return false };
            mp.shafts().iter().any(|s| mq.holes().iter().any(|h| model.inserted_shaft_hole(s, &pose, h, qpose).is_some()))
        });
        if inserted {
            return Ok(());
        }
        let bottom = |x: f64, y: f64| {
            model.material_column_piece(p, &pose, x, y).into_iter().map(|c| c.0).reduce(f64::min)
        };
        let mut contacts: Vec<Point2<f64>> = Vec::new();
        let Some(bp) = model.aabb_piece(p, &pose) else { return Ok(()) };
        let own = model.hull_points_piece(p, &pose);
        // the table holds a piece only within its area
        let t = &self.table;
        let on_table = |x: f64, y: f64| x >= t.x_min - near && x <= t.x_max + near && y >= t.y_min - near && y <= t.y_max + near;
        let past_edge = supports.contains(&Obstacle::Table)
            && (bp.0.x < t.x_min - near || bp.1.x > t.x_max + near || bp.0.y < t.y_min - near || bp.1.y > t.y_max + near);
        for s in &supports {
            let top = |x: f64, y: f64| -> Option<f64> {
                match s {
                    Obstacle::Table => on_table(x, y).then_some(0.0),
                    Obstacle::Piece(q) => {
                        let b = bottom(x, y)?;
                        model
                            .material_column_piece(*q, self.poses.get(q.index())?, x, y)
                            .into_iter()
                            .map(|c| c.1)
                            .filter(|t| *t <= b + near)
                            .reduce(f64::max)
                    }
                }
            };
            for pt in &own {
                if top(pt.x, pt.y).is_some_and(|t| (pt.z - t).abs() <= near) {
                    contacts.push(Point2::new(pt.x, pt.y));
                }
            }
            let (lo, hi) = match s {
                Obstacle::Table => {
                    let mut lo = bp.0;
                    let mut hi = bp.1;
                    lo.x = lo.x.max(t.x_min);
                    lo.y = lo.y.max(t.y_min);
                    hi.x = hi.x.min(t.x_max);
                    hi.y = hi.y.min(t.y_max);
                    (lo, hi)
                }
                Obstacle::Piece(q) => {
                    let Some(qpose) = self.poses.get(q.index()) else { continue };
                    for pt in model.hull_points_piece(*q, qpose) {
                        if bottom(pt.x, pt.y).is_some_and(|b| (pt.z - b).abs() <= near) {
                            contacts.push(Point2::new(pt.x, pt.y));
                        }
                    }
                    let Some(bq) = model.aabb_piece(*q, qpose) else { continue };
                    (bp.0.sup(&bq.0), bp.1.inf(&bq.1))
                }
            };
            if lo.x > hi.x || lo.y > hi.y {
                continue;
            }
            for i in 0..=PROBES {
                for j in 0..=PROBES {
                    let x = lo.x + (hi.x - lo.x) * i as f64 / PROBES as f64;
                    let y = lo.y + (hi.y - lo.y) * j as f64 / PROBES as f64;
                    if let (Some(b), Some(t)) = (bottom(x, y), top(x, y)) {
                        if (b - t).abs() <= near {
                            contacts.push(Point2::new(x, y));
                        }
                    }
                }
            }
        }
        let c: Point3<f64> = pose * model.centre_piece(p).unwrap_or_else(Point3::origin);
        let d = outside(&Point2::new(c.x, c.y), &hull(contacts));
        if d <= tol.max(1e-6) {
            Ok(())
        } else {
            Err(Unstable {
                piece: self.name(p).to_string(),
                supports: names,
                outside: d.is_finite().then_some(d),
                past_edge: past_edge.then_some([t.x_min, t.x_max, t.y_min, t.y_max]),
            })
        }
    }
}
