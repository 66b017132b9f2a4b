//! Motions of the gripper and its carried set: who rides along, what a moved body would hit
//! (a broad phase on world boxes, then the solid model's exact tests), the guarded sweep of
//! a Translate and the stepped check of a Rotate.

use nalgebra::{Point3, Translation3, Unit, UnitQuaternion, Vector3};

use super::{Emulator, Hit};
use crate::solid::{first_contact, SWEEP_MAX_STEPS, SWEEP_STEP, aabb_prim, fit_shaft_hole, gripper_parts, hull_points_prim, overlap_aabb_aabb, Aabb, Fit, GripperPart, Holes, Obstacle};
use crate::world::{PieceId, Pose};


/// Below this rise (the approach's Z component, about radians), an approach is horizontal. A
/// pose is written with numbers rounded to 1e-6, so a horizontal approach read back from a
/// saved plan (axis-angle rounded) may rise by a few 1e-7; it must not read as from below.
const LEVEL_APPROACH: f64 = 1e-5;

/// Whether the hotspot's approach (its Z axis) points up: the gripper would come from below.
pub fn approach_up(hotspot: &Pose) -> bool {
    (hotspot.rotation * Vector3::z()).z > LEVEL_APPROACH
}

/// How a piece came to be carried.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Ride {
    /// The held piece.
    Held,
    /// Fixed to a carried piece by a snug fit.
    Fixed,
    /// Resting loose on a carried piece.
    Loose,
}

/// A moving body: a gripper part (index into the parts) or a carried piece.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Body {
    Part(usize),
    Piece(PieceId),
}

/// The gripper parts and the carried pieces of one motion.
pub(super) struct Movers {
    pub parts: Vec<GripperPart>,
    pub carried: Vec<(PieceId, Ride)>,
}

impl Movers {
    pub fn bodies(&self) -> Vec<Body> {
        (0..self.parts.len()).map(Body::Part).chain(self.carried.iter().map(|c| Body::Piece(c.0))).collect()
    }
    pub fn carries(&self, p: PieceId) -> bool {
        self.carried.iter().any(|c| c.0 == p)
    }
}

impl Emulator {
    /// Whether unheld piece `p` rests on piece `q`: lowered by twice the contact tolerance it
    /// would interpenetrate `q` (holes honoured), and it does not already.
    pub(super) fn rests_on(&self, p: PieceId, q: PieceId, boxes: &[Aabb]) -> bool {
        let tol = self.model.tolerances().contact.max(0.0);
        let (Some(bp), Some(bq)) = (boxes.get(p.index()), boxes.get(q.index())) else { return false };
        if !overlap_aabb_aabb(bp, bq, 3.0 * tol + 1e-6) {
            return false;
        }
        let (Some(pp), Some(pq)) = (self.poses.get(p.index()), self.poses.get(q.index())) else { return false };
        let lowered = Translation3::new(0.0, 0.0, -2.0 * tol.max(1e-6)) * pp;
        self.model.interpenetrate_piece_piece(p, &lowered, q, pq, Holes::Honoured)
            && !self.model.interpenetrate_piece_piece(p, pp, q, pq, Holes::Honoured)
    }

    /// Whether a shaft of one of `p`, `q` sits in a hole of the other with a snug fit.
    pub(super) fn snug_pair(&self, p: PieceId, q: PieceId) -> bool {
        let model = &self.model;
        let tol = model.tolerances();
        let (Some(mp), Some(mq)) = (model.piece(p), model.piece(q)) else { return false };
        let (Some(pp), Some(pq)) = (self.poses.get(p.index()), self.poses.get(q.index())) else { return false };
        let one = |ms: &crate::solid::PieceModel, ps: &Pose, mh: &crate::solid::PieceModel, ph: &Pose| {
            ms.shafts().iter().any(|s| {
                mh.holes().iter().any(|h| fit_shaft_hole(s, h, tol) == Fit::Snug && model.inserted_shaft_hole(s, ps, h, ph).is_some())
            })
        };
        one(mp, pp, mq, pq) || one(mq, pq, mp, pp)
    }

    /// The world boxes of every piece at its current pose.
    pub(super) fn boxes(&self) -> Vec<Aabb> {
        self.poses
            .iter()
            .enumerate()
            .map(|(i, pose)| self.model.aabb_piece(PieceId(i as u32), pose).unwrap_or((Point3::origin(), Point3::origin())))
            .collect()
    }

    /// The carried set: the held piece, then what is snug-fixed to or rests on a carried
    /// piece, transitively (in the order found).
    pub(super) fn carried_set(&self) -> Vec<(PieceId, Ride)> {
        let Some((h, _)) = self.held else { return Vec::new() };
        let boxes = self.boxes();
        let mut out = vec![(h, Ride::Held)];
        let mut k = 0;
        while k < out.len() {
            let c = out[k].0;
            for i in 0..self.poses.len() {
                let q = PieceId(i as u32);
                if out.iter().any(|o| o.0 == q) {
                    continue;
                }
                let near = match (boxes.get(q.index()), boxes.get(c.index())) {
                    (Some(a), Some(b)) => overlap_aabb_aabb(a, b, 1e-3),
                    _ => false,
                };
                if !near {
                    continue;
                }
                if self.snug_pair(q, c) {
                    out.push((q, Ride::Fixed));
                } else if self.rests_on(q, c, &boxes) {
                    out.push((q, Ride::Loose));
                }
            }
            k += 1;
        }
        out
    }

    /// The movers of a motion starting now.
    pub(super) fn movers(&self) -> Movers {
        Movers { parts: gripper_parts(&self.gripper, self.jaws), carried: self.carried_set() }
    }

    /// The world pose of a body after the world motion `m`.
    fn body_pose(&self, mv: &Movers, b: Body, m: &Pose) -> Option<Pose> {
        match b {
            Body::Part(i) => mv.parts.get(i).map(|p| m * self.hotspot * p.pose),
            Body::Piece(p) => self.poses.get(p.index()).map(|pose| m * pose),
        }
    }

    fn body_box(&self, mv: &Movers, b: Body, m: &Pose) -> Option<Aabb> {
        let w = self.body_pose(mv, b, m)?;
        match b {
            Body::Part(i) => mv.parts.get(i).map(|p| aabb_prim(&p.shape, &w)),
            Body::Piece(p) => self.model.aabb_piece(p, &w),
        }
    }

    /// The farthest point of a body from `pivot` (its hull points).
    fn body_reach(&self, mv: &Movers, b: Body, pivot: &Point3<f64>) -> f64 {
        let Some(w) = self.body_pose(mv, b, &Pose::identity()) else { return 0.0 };
        let pts = match b {
            Body::Part(i) => mv.parts.get(i).map(|p| hull_points_prim(&p.shape, &w)).unwrap_or_default(),
            Body::Piece(p) => self.model.hull_points_piece(p, &w),
        };
        pts.iter().map(|x| (x - pivot).norm()).fold(0.0, f64::max)
    }

    pub(super) fn body_name(&self, mv: &Movers, b: Body) -> String {
        match b {
            Body::Part(i) => mv.parts.get(i).map(|p| p.name.to_string()).unwrap_or_default(),
            Body::Piece(p) => self.name(p).to_string(),
        }
    }

    /// Whether body `b` moved by `m` interpenetrates obstacle `o` (unmoved).
    fn hits(&self, mv: &Movers, b: Body, o: Obstacle, m: &Pose, holes: Holes) -> bool {
        let Some(w) = self.body_pose(mv, b, m) else { return false };
        match (b, o) {
            (Body::Part(i), Obstacle::Table) => mv.parts.get(i).is_some_and(|p| self.model.interpenetrate_prim_table(&p.shape, &w)),
            (Body::Part(i), Obstacle::Piece(q)) => match (mv.parts.get(i), self.poses.get(q.index())) {
                (Some(p), Some(qp)) => self.model.interpenetrate_prim_piece(&p.shape, &w, q, qp),
                _ => false,
            },
            (Body::Piece(p), Obstacle::Table) => self.model.interpenetrate_piece_table(p, &w),
            (Body::Piece(p), Obstacle::Piece(q)) => {
                self.poses.get(q.index()).is_some_and(|qp| self.model.interpenetrate_piece_piece(p, &w, q, qp, holes))
            }
        }
    }

    /// Pairs (body, obstacle) whose boxes meet within `bound` (a box per body covering the
    /// whole motion): the broad phase.
    fn candidates(&self, mv: &Movers, bounds: &[(Body, Aabb)]) -> Vec<(Body, Obstacle)> {
        let tol = self.model.tolerances().contact.max(0.0);
        let boxes = self.boxes();
        let mut out = Vec::new();
        for (b, bb) in bounds {
            if bb.0.z < tol {
                out.push((*b, Obstacle::Table));
            }
            for (i, qb) in boxes.iter().enumerate() {
                let q = PieceId(i as u32);
                if !mv.carries(q) && overlap_aabb_aabb(bb, qb, tol) {
                    out.push((*b, Obstacle::Piece(q)));
                }
            }
        }
        out
    }

    fn hit_of(&self, mv: &Movers, b: Body, o: Obstacle) -> Hit {
        Hit { body: self.body_name(mv, b), blocker: self.blocker(o) }
    }

    /// What the movers would hit after the world motion `m` (a static check of the end pose;
    /// carried pieces against pieces with `holes`).
    pub(super) fn end_hit(&self, mv: &Movers, m: &Pose, holes: Holes) -> Option<Hit> {
        let bounds: Vec<(Body, Aabb)> = mv.bodies().into_iter().filter_map(|b| Some((b, self.body_box(mv, b, m)?))).collect();
        self.candidates(mv, &bounds)
            .into_iter()
            .find(|(b, o)| self.hits(mv, *b, *o, m, holes))
            .map(|(b, o)| self.hit_of(mv, b, o))
    }

    /// A guarded straight move of the movers along `dir` for up to `distance`: coarse steps
    /// of 1 mm, bisection of the first that hits, then backed off by the contact tolerance.
    /// Pairs already interpenetrating at the start are ignored. The distance moved and what
    /// stopped it.
    pub(super) fn sweep(&self, mv: &Movers, dir: &Unit<Vector3<f64>>, distance: f64) -> (f64, Option<Hit>) {
        let at = |s: f64| -> Pose { Pose::from_parts(Translation3::from(dir.into_inner() * s), UnitQuaternion::identity()) };
        let bounds: Vec<(Body, Aabb)> = mv
            .bodies()
            .into_iter()
            .filter_map(|b| {
                let (a, e) = (self.body_box(mv, b, &at(0.0))?, self.body_box(mv, b, &at(distance))?);
                Some((b, (a.0.inf(&e.0), a.1.sup(&e.1))))
            })
            .collect();
        let id = Pose::identity();
        let pairs: Vec<(Body, Obstacle)> =
            self.candidates(mv, &bounds).into_iter().filter(|(b, o)| !self.hits(mv, *b, *o, &id, Holes::Honoured)).collect();
        let hit = |s: f64| -> Option<(Body, Obstacle)> {
            let m = at(s);
            pairs.iter().copied().find(|(b, o)| self.hits(mv, *b, *o, &m, Holes::Honoured))
        };
        match first_contact(distance, hit) {
            Some((free, first)) => {
                let travelled = (free - self.model.tolerances().contact.max(0.0)).max(0.0);
                (travelled, Some(self.hit_of(mv, first.0, first.1)))
            }
            None => (distance, None),
        }
    }

    /// Check a turn of the movers by `angle` (radians) about `axis` through the hotspot, in
    /// steps that move the farthest point at most 1 mm, and at the end: the first step that
    /// hits, or at which the approach would point up (`Err` with the angle in degrees).
    pub(super) fn turn_check(&self, mv: &Movers, axis: &Unit<Vector3<f64>>, angle: f64) -> Result<(), TurnStop> {
        let pivot = Point3::from(self.hotspot.translation.vector);
        let reach = mv.bodies().into_iter().map(|b| self.body_reach(mv, b, &pivot)).fold(0.0, f64::max);
        let ball = (pivot - Vector3::repeat(reach), pivot + Vector3::repeat(reach));
        let bounds: Vec<(Body, Aabb)> = mv.bodies().into_iter().map(|b| (b, ball)).collect();
        let id = Pose::identity();
        let pairs: Vec<(Body, Obstacle)> =
            self.candidates(mv, &bounds).into_iter().filter(|(b, o)| !self.hits(mv, *b, *o, &id, Holes::Honoured)).collect();
        let n = ((angle.abs() * reach / SWEEP_STEP).ceil()).clamp(1.0, SWEEP_MAX_STEPS) as usize;
        let tol = self.model.tolerances().contact.max(0.0);
        for k in 1..=n {
            let a = angle * k as f64 / n as f64;
            let m = Pose::rotation_wrt_point(UnitQuaternion::from_axis_angle(axis, a), pivot);
            if approach_up(&(m * self.hotspot)) {
                return Err(TurnStop::Up { deg: a.to_degrees() });
            }
            let boxes: Vec<(Body, Aabb)> = mv.bodies().into_iter().filter_map(|b| Some((b, self.body_box(mv, b, &m)?))).collect();
            let found = pairs.iter().copied().find(|(b, o)| {
                let near = match o {
                    Obstacle::Table => boxes.iter().any(|(bb, x)| bb == b && x.0.z < tol),
                    Obstacle::Piece(q) => match self.model.aabb_piece(*q, &self.poses[q.index()]) {
                        Some(qb) => boxes.iter().any(|(bb, x)| bb == b && overlap_aabb_aabb(x, &qb, tol)),
                        None => false,
                    },
                };
                near && self.hits(mv, *b, *o, &m, Holes::Honoured)
            });
            if let Some((b, o)) = found {
                return Err(TurnStop::Hit { hit: self.hit_of(mv, b, o), deg: a.to_degrees() });
            }
        }
        Ok(())
    }
}

/// Why a turn cannot be made.
pub(super) enum TurnStop {
    Hit { hit: Hit, deg: f64 },
    Up { deg: f64 },
}
