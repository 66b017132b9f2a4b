//! Where pieces are and where they can go: a posed piece's extent along a direction, its
//! footprint in plan view, the pose at which it would rest when lowered, and the search for
//! a free spot on the table.

use nalgebra::{Translation3, Unit, UnitQuaternion, Vector3};

use super::{Operators, PlanFailure, Run};
use crate::emulator::Emulator;
use crate::solid::Model;
use crate::world::{Command, PieceId, Pose};

/// How many free spots a placement tries before it gives up.
const SPOTS_TRIED: usize = 24;
/// Least distance (mm) between two spots tried for one placement.
const SPOT_SPREAD: f64 = 25.0;

/// A vector shorter than this (of unit-vector arithmetic) has no usable direction.
const DEGENERATE: f64 = 1e-6;

/// A rectangle of the table in plan view (world x, y).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Footprint {
    pub x_min: f64,
    pub x_max: f64,
    pub y_min: f64,
    pub y_max: f64,
}

impl Footprint {
    /// The rectangle grown by `m` on every side.
    pub fn grown(&self, m: f64) -> Footprint {
        Footprint { x_min: self.x_min - m, x_max: self.x_max + m, y_min: self.y_min - m, y_max: self.y_max + m }
    }
    /// Whether the two rectangles share interior points.
    pub fn overlaps(&self, o: &Footprint) -> bool {
        self.x_min < o.x_max && o.x_min < self.x_max && self.y_min < o.y_max && o.y_min < self.y_max
    }
    fn shifted(&self, dx: f64, dy: f64) -> Footprint {
        Footprint { x_min: self.x_min + dx, x_max: self.x_max + dx, y_min: self.y_min + dy, y_max: self.y_max + dy }
    }
    pub(crate) fn centre(&self) -> (f64, f64) {
        ((self.x_min + self.x_max) / 2.0, (self.y_min + self.y_max) / 2.0)
    }
}

/// The shortest rotation taking unit vector `from` onto `to`; when they are opposite, the half
/// turn about `fallback` made perpendicular to `from` (or about any perpendicular).
pub(crate) fn turn_between(from: &Vector3<f64>, to: &Vector3<f64>, fallback: &Unit<Vector3<f64>>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(from, to).unwrap_or_else(|| {
        let f = from.normalize();
        let axis = [fallback.into_inner(), Vector3::x(), Vector3::y()]
            .into_iter()
            .map(|v| v - f * v.dot(&f))
            .find(|v| v.norm() > DEGENERATE)
            .unwrap_or_else(Vector3::z);
        UnitQuaternion::from_axis_angle(&Unit::new_normalize(axis), std::f64::consts::PI)
    })
}

/// max over piece `p`'s filled solid at `pose` of x . dir: the world rotated so that `dir`
/// points down, then minus its lowest point (exact for blocks and cylinders).
pub(crate) fn extent_piece_dir(model: &Model, p: PieceId, pose: &Pose, dir: &Vector3<f64>) -> Option<f64> {
    let down = -Vector3::z();
    let r = turn_between(&dir.normalize(), &down, &Vector3::x_axis());
    model.lowest_point_piece(p, &(r * pose)).map(|z| -z)
}

/// The plan-view bounding rectangle of piece `p` at `pose`.
pub(crate) fn footprint_piece(model: &Model, p: PieceId, pose: &Pose) -> Option<Footprint> {
    let e = |d: Vector3<f64>| extent_piece_dir(model, p, pose, &d);
    Some(Footprint {
        x_min: -e(-Vector3::x())?,
        x_max: e(Vector3::x())?,
        y_min: -e(-Vector3::y())?,
        y_max: e(Vector3::y())?,
    })
}

/// The highest world z of piece `p` at `pose`.
pub(crate) fn top_piece(model: &Model, p: PieceId, pose: &Pose) -> Option<f64> {
    extent_piece_dir(model, p, pose, &Vector3::z())
}

impl Operators<'_> {
    /// A pose on the table for piece `p`, at its current orientation or `rotation`: it rests
    /// on z = 0, its footprint lies inside the table and keeps `spot_margin` from every other
    /// piece's footprint and from each rectangle of `avoid`. Candidates are the points of a
    /// grid of step `spot_step` anchored at the piece's current plan-view centre, tried
    /// nearest first (ties by angle from +X, counter-clockwise), so the answer is the
    /// nearest free grid point and deterministic.
    pub fn free_spot(
        &self,
        emu: &Emulator,
        p: PieceId,
        rotation: Option<UnitQuaternion<f64>>,
        avoid: &[Footprint],
    ) -> Result<Pose, PlanFailure> {
        self.free_spots(emu, p, rotation, avoid, 1, 0.0)?.into_iter().next().ok_or_else(|| PlanFailure::NoFreeSpot { piece: emu.name(p).to_string() })
    }

    /// Put the held piece `p`, at `rotation`, down at the first of the free spots
    /// ([`Operators::free_spot`], nearest first) where the emulator lets the gripper do it
    /// (its body must fit beside the other pieces): [`Operators::place_at`] tried at up to
    /// `SPOTS_TRIED` spots.
    pub fn place_somewhere(&self, emu: &Emulator, p: PieceId, rotation: UnitQuaternion<f64>, avoid: &[Footprint]) -> Result<Vec<Command>, PlanFailure> {
        self.place_somewhere_run(emu, p, rotation, avoid).map(|r| r.0)
    }

    /// [`Operators::place_somewhere`], with the emulator after its commands.
    pub(crate) fn place_somewhere_run(&self, emu: &Emulator, p: PieceId, rotation: UnitQuaternion<f64>, avoid: &[Footprint]) -> Result<Run, PlanFailure> {
        let mut first_err = None;
        // nearest first, but each tried spot at least `SPOT_SPREAD` from the ones tried before,
        // so that a gripper blocked near a tall neighbour soon tries farther away
        for spot in self.free_spots(emu, p, Some(rotation), avoid, SPOTS_TRIED, SPOT_SPREAD)? {
            match self.place_at_run(emu, p, &spot) {
                Ok(c) => return Ok(c),
                Err(e) => {
                    first_err.get_or_insert(e);
                }
            }
        }
        Err(first_err.unwrap_or(PlanFailure::NoFreeSpot { piece: emu.name(p).to_string() }))
    }

    /// The spots [`Operators::place_somewhere`] tries, in its order.
    pub(crate) fn table_spots(&self, emu: &Emulator, p: PieceId, rotation: UnitQuaternion<f64>, avoid: &[Footprint]) -> Result<Vec<Pose>, PlanFailure> {
        self.free_spots(emu, p, Some(rotation), avoid, SPOTS_TRIED, SPOT_SPREAD)
    }

    /// The first `n` free spots of [`Operators::free_spot`], nearest first, each at least
    /// `spread` from the ones before it (of the first `64 n` free spots).
    pub fn free_spots(
        &self,
        emu: &Emulator,
        p: PieceId,
        rotation: Option<UnitQuaternion<f64>>,
        avoid: &[Footprint],
        n: usize,
        spread: f64,
    ) -> Result<Vec<Pose>, PlanFailure> {
        let name = self.name(emu, p)?;
        let model = emu.model();
        let current = *emu.pose(p).ok_or(PlanFailure::UnknownPiece(p))?;
        let no_spot = || PlanFailure::NoFreeSpot { piece: name.clone() };
        let at_origin = Pose::from_parts(Translation3::identity(), rotation.unwrap_or(current.rotation));
        let fp0 = footprint_piece(model, p, &at_origin).ok_or_else(no_spot)?;
        let lowest = model.lowest_point_piece(p, &at_origin).ok_or_else(no_spot)?;
        let (cx, cy) = footprint_piece(model, p, &current).ok_or_else(no_spot)?.centre();
        let (ox, oy) = fp0.centre();
        let margin = self.config.spot_margin;
        let mut blocked: Vec<Footprint> = avoid.iter().map(|f| f.grown(margin)).collect();
        for (i, pose) in emu.poses().iter().enumerate() {
            let q = PieceId(i as u32);
            if q != p {
                if let Some(f) = footprint_piece(model, q, pose) {
                    blocked.push(f.grown(margin));
                }
            }
        }
        let t = &self.world.table;
        let step = self.config.spot_step;
        if !(step > 0.0 && step.is_finite()) {
            return Err(no_spot());
        }
        let reach = ((t.x_max - t.x_min).max(t.y_max - t.y_min) / step).ceil() as i64 + 1;
        let mut out: Vec<Pose> = Vec::new();
        let mut free = 0;
        for &(i, j) in self.grid_offsets(reach).iter() {
            let (x, y) = (cx + i as f64 * step, cy + j as f64 * step);
            let fp = fp0.shifted(x - ox, y - oy);
            let inside = fp.x_min >= t.x_min && fp.x_max <= t.x_max && fp.y_min >= t.y_min && fp.y_max <= t.y_max;
            if inside && !blocked.iter().any(|b| b.overlaps(&fp)) {
                free += 1;
                let spot = Pose::from_parts(Translation3::new(x - ox, y - oy, -lowest), at_origin.rotation);
                if !out.iter().any(|t| (t.translation.vector - spot.translation.vector).norm() < spread) {
                    out.push(spot);
                }
                if out.len() >= n || free >= 64 * n {
                    break;
                }
            }
        }
        if out.is_empty() {
            return Err(no_spot());
        }
        Ok(out)
    }

    /// The grid offsets `(i, j)` within `reach` steps, nearest first (ties by angle from +X,
    /// counter-clockwise): made once per reach.
    fn grid_offsets(&self, reach: i64) -> std::rc::Rc<[(i64, i64)]> {
        if let Some((r, g)) = self.grid.borrow().as_ref() {
            if *r == reach {
                return g.clone();
            }
        }
        let mut grid: Vec<(i64, f64, i64, i64)> = Vec::new();
        for i in -reach..=reach {
            for j in -reach..=reach {
                let angle = (j as f64).atan2(i as f64).rem_euclid(std::f64::consts::TAU);
                grid.push((i * i + j * j, angle, i, j));
            }
        }
        grid.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)));
        let g: std::rc::Rc<[(i64, i64)]> = grid.into_iter().map(|(_, _, i, j)| (i, j)).collect();
        *self.grid.borrow_mut() = Some((reach, g.clone()));
        g
    }

    /// The pose piece `p` would rest at if held at `pose` and lowered straight down onto the
    /// highest piece below it or the table, as the emulator settles a released piece (it is
    /// first lifted above every other piece). `None` for an unknown piece.
    pub(crate) fn rest_pose(&self, emu: &Emulator, p: PieceId, pose: &Pose) -> Option<Pose> {
        let model = emu.model();
        let mut poses = emu.poses().to_vec();
        let highest = poses
            .iter()
            .enumerate()
            .filter_map(|(i, q)| top_piece(model, PieceId(i as u32), q))
            .fold(0.0_f64, f64::max);
        let lift = highest - model.lowest_point_piece(p, pose)? + self.config.drop;
        let start = Translation3::new(0.0, 0.0, lift) * pose;
        *poses.get_mut(p.index())? = start;
        let down = Unit::new_unchecked(-Vector3::z());
        let sweep = model.sweep_piece_pieces(p, &poses, &down, lift + highest + self.config.drop);
        Some(Translation3::new(0.0, 0.0, -sweep.travelled) * start)
    }
}
