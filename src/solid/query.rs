//! Geometric queries on posed pieces: interpenetration (holes honoured or filled), support,
//! guarded sweeps, facing, coaxiality, fits, insertion depth, travel, width and containment.

use nalgebra::{Point3, Translation3, Unit, Vector3};

use super::csg::Cell;
use super::prim::{self, Prim};
use super::{Aabb, BoundKind, Facing, Fit, Hole, Holes, Model, Obstacle, PieceModel, Profile, Shaft, Sweep, Travel};
use crate::world::{PieceId, Pose, Primitive, Tolerances};

/// Interior sampling grid: (N + 1)^3 points.
const GRID_INTERIOR: usize = 12;
/// Face sampling grid: (M + 1)^2 points on each of six faces.
const GRID_FACE: usize = 24;
/// Slack of the sampled depth comparisons (mm).
const EPS: f64 = 1e-9;
/// Coarse step of guarded sweeps (mm), before bisection.
pub(crate) const SWEEP_STEP: f64 = 1.0;
/// Most coarse steps of one sweep (longer sweeps take longer steps).
pub(crate) const SWEEP_MAX_STEPS: f64 = 4096.0;
/// Fewest coarse steps of one sweep: a short move that grazes an edge (a finger resting
/// against a piece's rim, lifted by a millimetre) is looked at along the way, not only at
/// its end.
const SWEEP_MIN_STEPS: f64 = 24.0;
/// Bisection stops at this resolution (mm) or after `BISECT_MAX` halvings.
const BISECT_RES: f64 = 1e-9;
const BISECT_MAX: usize = 64;
/// Horizontal directions of the plan-view gap and reach (a full turn).
pub const PLAN_DIRECTIONS: usize = 64;

/// The first contact of a guarded straight move of up to `distance`: coarse steps of
/// `SWEEP_STEP` (shorter when fewer than `SWEEP_MIN_STEPS` would be taken, longer when more
/// than `SWEEP_MAX_STEPS` would be needed), then bisection of
/// the first step at which `hit(s)` names a blocker. Returns the last free distance and the
/// blocker, or `None` when the whole move is free. Shared by the solid model's sweep of one
/// piece and the emulator's sweep of the gripper with its load.
pub(crate) fn first_contact<T>(distance: f64, hit: impl Fn(f64) -> Option<T>) -> Option<(f64, T)> {
    let step = SWEEP_STEP.min(distance / SWEEP_MIN_STEPS).max(distance / SWEEP_MAX_STEPS);
    let mut lo = 0.0;
    while lo < distance {
        let s = (lo + step).min(distance);
        if let Some(mut blocker) = hit(s) {
            let mut hi = s;
            for _ in 0..BISECT_MAX {
                if hi - lo <= BISECT_RES {
                    break;
                }
                let mid = (lo + hi) / 2.0;
                match hit(mid) {
                    Some(b) => {
                        hi = mid;
                        blocker = b;
                    }
                    None => lo = mid,
                }
            }
            return Some((lo, blocker));
        }
        lo = s;
    }
    None
}

/// Whether a frame's Z axis faces up, down or sideways (within `align_angle_deg` of world ±Z).
pub fn facing_frame(frame: &Pose, tol: &Tolerances) -> Facing {
    let z = frame.rotation * Vector3::z();
    let c = tol.align_angle_deg.to_radians().cos();
    if z.z >= c {
        Facing::Up
    } else if z.z <= -c {
        Facing::Down
    } else {
        Facing::Side
    }
}

/// Whether two world axis frames (Z = axis direction) are coaxial: directions parallel or
/// anti-parallel within `align_angle_deg`, and each origin within `align_offset` of the
/// other's axis line.
pub fn coaxial_axis_axis(a: &Pose, b: &Pose, tol: &Tolerances) -> bool {
    let za = a.rotation * Vector3::z();
    let zb = b.rotation * Vector3::z();
    if za.dot(&zb).abs() < tol.align_angle_deg.to_radians().cos() {
        return false;
    }
    let off = |o: &Vector3<f64>, p: &Vector3<f64>, z: &Vector3<f64>| {
        let d = p - o;
        (d - z * d.dot(z)).norm()
    };
    let (oa, ob) = (a.translation.vector, b.translation.vector);
    off(&oa, &ob, &za).max(off(&ob, &oa, &zb)) <= tol.align_offset
}

/// The clearance of a shaft in a hole, turned about the axis as best it can be
/// ([`lineup_profile_profile`]): a round hole against what the shaft sweeps as it turns (hole
/// radius - the shaft's circumscribed radius), a polygonal hole against a round shaft by its
/// inscribed radius, and a polygonal shaft in a polygonal hole lined up (the smallest gap
/// between the hole's sides and the shaft, at the best turn). Negative: the shaft does not go in.
pub fn clearance_shaft_hole(shaft: &Shaft, hole: &Hole) -> f64 {
    lineup_profile_profile(&shaft.profile, &hole.profile).1
}

/// The clearance of shaft profile `s`, centred in hole profile `h` and turned by `theta`
/// (radians, about the axis, the shaft's frame against the hole's): the least, over the
/// hole's sides, of the side's offset less how far the shaft reaches toward it; against a
/// round hole, its radius less the shaft's circumscribed one (any turn).
pub fn clearance_profile_profile(s: &Profile, h: &Profile, theta: f64) -> f64 {
    if let Profile::Round { radius } = *h {
        return radius - s.circumscribed();
    }
    let (sin, cos) = theta.sin_cos();
    h.sides()
        .iter()
        .map(|(n, a)| {
            // the side's normal in the shaft's frame
            let d = nalgebra::Vector2::new(cos * n.x + sin * n.y, -sin * n.x + cos * n.y);
            a - s.reach(&d)
        })
        .fold(f64::INFINITY, f64::min)
}

/// The turn about the axis (radians, the shaft's frame against the hole's, in
/// `[-P/2, P/2)` for the shaft's symmetry P) at which shaft profile `s` has the most
/// clearance in hole profile `h`, and that clearance ([`clearance_profile_profile`]). The
/// turn is 0 when either is round (every turn is as good). Found among the turns that line a
/// side or a corner of the shaft up with one of the hole's (exact), and a search over one
/// period of the shaft's symmetry (360 samples, then golden-section refinement of the best);
/// the first of these that is best to 1e-9 mm wins. Both profiles are mirror-symmetric about
/// their X axis, so a shaft pointing into the hole (its frame's Z reversed) has the same
/// clearance as one pointing out.
pub fn lineup_profile_profile(s: &Profile, h: &Profile) -> (f64, f64) {
    let (Some(period), Some(_)) = (s.symmetry(), h.symmetry()) else {
        return (0.0, clearance_profile_profile(s, h, 0.0));
    };
    let reduce = |t: f64| (t + period / 2.0).rem_euclid(period) - period / 2.0;
    let angle = |v: &nalgebra::Vector2<f64>| v.y.atan2(v.x);
    let mut turns: Vec<f64> = Vec::new();
    let side_pairs = s.sides().into_iter().flat_map(|x| h.sides().into_iter().map(move |y| (angle(&y.0), angle(&x.0))));
    let corner_pairs = s.corners().into_iter().flat_map(|x| h.corners().into_iter().map(move |y| (angle(&y), angle(&x))));
    for (a, b) in side_pairs.chain(corner_pairs) {
        let t = reduce(a - b);
        if !turns.iter().any(|u| reduce(u - t).abs() < 1e-12) {
            turns.push(t);
        }
    }
    let f = |t: f64| clearance_profile_profile(s, h, t);
    const SAMPLES: usize = 360;
    let step = period / SAMPLES as f64;
    let (mut at, mut best) = (0.0, f64::NEG_INFINITY);
    for k in 0..SAMPLES {
        let t = -period / 2.0 + step * k as f64;
        let c = f(t);
        if c > best {
            (at, best) = (t, c);
        }
    }
    // golden-section refinement within a step either side of the best sample
    let (mut lo, mut hi) = (at - step, at + step);
    let g = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..60 {
        let (x1, x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if f(x1) < f(x2) {
            lo = x1;
        } else {
            hi = x2;
        }
    }
    turns.push(reduce((lo + hi) / 2.0));
    let scored: Vec<(f64, f64)> = turns.iter().map(|&t| (t, f(t))).collect();
    let top = scored.iter().map(|x| x.1).fold(f64::NEG_INFINITY, f64::max);
    scored.into_iter().find(|x| x.1 >= top - 1e-9).unwrap_or((0.0, top))
}

/// Whether a shaft that goes in a hole can also turn in it about the axis: its circumscribed
/// radius is less than the hole's inscribed one (a round shaft in a round hole it clears, a
/// square shaft in a round bore wider than its diagonal); otherwise the shapes lock the turn
/// (a square shaft in a square socket) or the shaft does not go in.
pub fn turn_shaft_hole(shaft: &Shaft, hole: &Hole) -> bool {
    shaft.profile.circumscribed() < hole.profile.inscribed()
}

/// How a shaft fits a hole by its clearance ([`clearance_shaft_hole`]): < 0 too big,
/// <= snug_clearance snug, >= loose_clearance loose, otherwise uncertain.
pub fn fit_shaft_hole(shaft: &Shaft, hole: &Hole, tol: &Tolerances) -> Fit {
    let c = clearance_shaft_hole(shaft, hole);
    if c < 0.0 {
        Fit::TooBig
    } else if c <= tol.snug_clearance {
        Fit::Snug
    } else if c >= tol.loose_clearance {
        Fit::Loose
    } else {
        Fit::Uncertain
    }
}

fn shift(pose: &Pose, v: Vector3<f64>) -> Pose {
    Translation3::from(v) * pose
}

impl Model {
    fn tol_contact(&self) -> f64 {
        self.tol.contact.max(0.0)
    }

    /// Whether pieces `p` at `pose_p` and `q` at `pose_q` overlap by more than the contact
    /// tolerance, with holes honoured or filled.
    pub fn interpenetrate_piece_piece(
        &self,
        p: PieceId,
        pose_p: &Pose,
        q: PieceId,
        pose_q: &Pose,
        holes: Holes,
    ) -> bool {
        let (Some(a), Some(b)) = (self.piece(p), self.piece(q)) else { return false };
        a.cells.iter().any(|ca| {
            b.cells.iter().any(|cb| self.interpenetrate_cell_cell(a, pose_p, ca, b, pose_q, cb, holes))
        })
    }

    /// Whether piece `p` at `pose` reaches below the table top by more than the contact tolerance.
    pub fn interpenetrate_piece_table(&self, p: PieceId, pose: &Pose) -> bool {
        self.lowest_point_piece(p, pose).is_some_and(|z| z < -self.tol_contact())
    }

    /// How far piece `p` at `pose` reaches along the horizontal direction at angle `theta`
    /// from world +X: the largest `x cos(theta) + y sin(theta)` over its solid (holes filled),
    /// exact for blocks, cylinders and prisms (their posed boxes in a frame turned by -theta).
    fn plan_support(&self, p: PieceId, pose: &Pose, theta: f64) -> Option<f64> {
        let a = self.piece(p)?;
        let turn = nalgebra::UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -theta);
        a.prims.iter().map(|pr| prim::aabb(&pr.shape, &(turn * pose * pr.pose)).1.x).reduce(f64::max)
    }

    /// The plan-view distance from the vertical line through world `(x, y)` to piece `p` at
    /// `pose` (0 when the line meets the piece's plan-view hull): the largest
    /// `c . d - support(d)` over [`PLAN_DIRECTIONS`] horizontal directions, never more than
    /// the true distance to the hull.
    pub fn plan_gap_piece_point(&self, p: PieceId, pose: &Pose, x: f64, y: f64) -> Option<f64> {
        let mut gap = 0.0f64;
        for k in 0..PLAN_DIRECTIONS {
            let theta = std::f64::consts::TAU * k as f64 / PLAN_DIRECTIONS as f64;
            let h = self.plan_support(p, pose, theta)?;
            gap = gap.max(x * theta.cos() + y * theta.sin() - h);
        }
        Some(gap)
    }

    /// The largest plan-view distance from the axis of `axis` (a frame in piece `p`'s own
    /// coordinates, a hole's) to the piece, once that axis stands vertical: the radius the
    /// piece takes about the axis when it is put down on it. Sampled over
    /// [`PLAN_DIRECTIONS`] directions and divided by the cosine of half their step, so never
    /// less than the true radius.
    pub fn plan_reach_piece_axis(&self, p: PieceId, axis: &Pose) -> Option<f64> {
        let pose = axis.inverse();
        let mut reach = 0.0f64;
        for k in 0..PLAN_DIRECTIONS {
            let theta = std::f64::consts::TAU * k as f64 / PLAN_DIRECTIONS as f64;
            reach = reach.max(self.plan_support(p, &pose, theta)?);
        }
        Some(reach / (std::f64::consts::PI / PLAN_DIRECTIONS as f64).cos())
    }

    /// The lowest world z of piece `p` at `pose` (holes filled).
    pub fn lowest_point_piece(&self, p: PieceId, pose: &Pose) -> Option<f64> {
        let a = self.piece(p)?;
        a.prims.iter().map(|pr| prim::aabb(&pr.shape, &(pose * pr.pose)).0.z).reduce(f64::min)
    }

    #[allow(clippy::too_many_arguments)]
    pub(super) fn interpenetrate_cell_cell(
        &self,
        a: &PieceModel,
        wa: &Pose,
        ca: &Cell,
        b: &PieceModel,
        wb: &Pose,
        cb: &Cell,
        holes: Holes,
    ) -> bool {
        let tol = self.tol_contact();
        let (Some(pa), Some(pb)) = (a.prims.get(ca.prim), b.prims.get(cb.prim)) else { return false };
        let (wpa, wpb) = (wa * pa.pose, wb * pb.pose);
        // broad phase: primitives whose world boxes are apart do not meet at all
        let (ba, bb) = (prim::aabb(&pa.shape, &wpa), prim::aabb(&pb.shape, &wpb));
        if (0..3).any(|i| ba.1[i] < bb.0[i] || bb.1[i] < ba.0[i]) {
            return false;
        }
        let dist = prim::signed_distance(&pa.shape, &wpa, &pb.shape, &wpb);
        if dist.is_some_and(|d| d >= -tol) {
            return false;
        }
        let mut ha: Vec<(&Prim, Pose)> = Vec::new();
        let mut hb: Vec<(&Prim, Pose)> = Vec::new();
        if holes == Holes::Honoured {
            for h in ca.holes.iter().filter_map(|&i| a.negs.get(i)) {
                let wh = wa * h.pose;
                if prim::intersects(&h.shape, &wh, &pb.shape, &wpb) {
                    ha.push((h, wh));
                }
            }
            for h in cb.holes.iter().filter_map(|&i| b.negs.get(i)) {
                let wh = wb * h.pose;
                if prim::intersects(&h.shape, &wh, &pa.shape, &wpa) {
                    hb.push((h, wh));
                }
            }
        }
        if dist.is_some() && ha.is_empty() && hb.is_empty() {
            return true;
        }
        // A shaft in one hole, coaxially: exact (what of the shaft lies outside the hole's
        // length, against the other primitive).
        let exact = match (ha.as_slice(), hb.as_slice()) {
            ([], [(h, wh)]) => interpenetrate_shaft_hole(pa, &wpa, pb, &wpb, h, wh, tol),
            ([(h, wh)], []) => interpenetrate_shaft_hole(pb, &wpb, pa, &wpa, h, wh, tol),
            _ => None,
        };
        if let Some(answer) = exact {
            return answer;
        }
        sample_overlap(pa, &wpa, pb, &wpb, &ha, &hb, tol / 2.0)
    }

    /// What piece `p` rests on, given every piece's pose: the table when its lowest point is
    /// within the contact tolerance of z = 0, and each other piece it would interpenetrate
    /// (holes honoured) if lowered by twice the contact tolerance (and does not already).
    pub fn support_piece_pieces(&self, p: PieceId, poses: &[Pose]) -> Vec<Obstacle> {
        self.support_piece_pieces_boxed(p, poses, &self.aabb_pieces(poses))
    }

    /// The world box of every piece at `poses` (a point box for a piece with no model).
    pub fn aabb_pieces(&self, poses: &[Pose]) -> Vec<Aabb> {
        poses
            .iter()
            .enumerate()
            .map(|(i, pose)| self.aabb_piece(PieceId(i as u32), pose).unwrap_or((Point3::origin(), Point3::origin())))
            .collect()
    }

    /// [`Model::support_piece_pieces`] given every piece's world box (`aabb_pieces(poses)`):
    /// a piece whose box is apart from p's, lowered, is not looked at further.
    pub fn support_piece_pieces_boxed(&self, p: PieceId, poses: &[Pose], boxes: &[Aabb]) -> Vec<Obstacle> {
        let mut out = Vec::new();
        let Some(pose) = poses.get(p.index()) else { return out };
        let tol = self.tol_contact();
        if self.lowest_point_piece(p, pose).is_some_and(|z| z <= tol) {
            out.push(Obstacle::Table);
        }
        let lowered = shift(pose, Vector3::new(0.0, 0.0, -2.0 * tol.max(1e-6)));
        let near = |q: PieceId| match (boxes.get(p.index()), boxes.get(q.index())) {
            (Some(a), Some(b)) => (0..3).all(|k| a.0[k] - 2.0 * tol.max(1e-6) <= b.1[k] + 1e-9 && b.0[k] <= a.1[k] + 1e-9),
            _ => true,
        };
        for (i, qpose) in poses.iter().enumerate() {
            let q = PieceId(i as u32);
            if q == p || !near(q) {
                continue;
            }
            if self.interpenetrate_piece_piece(p, &lowered, q, qpose, Holes::Honoured)
                && !self.interpenetrate_piece_piece(p, pose, q, qpose, Holes::Honoured)
            {
                out.push(Obstacle::Piece(q));
            }
        }
        out
    }

    /// A guarded straight move of piece `p` from `poses[p]` along `dir` for up to `distance`:
    /// coarse steps of 1 mm (longer when more than 4096 would be needed), then bisection to
    /// 1e-9 mm of the first step that makes `p` interpenetrate (holes honoured) another piece
    /// or the table; the piece is then backed off by the contact tolerance along the move
    /// (never behind its start) so that it ends touching. Obstacles that `p` already
    /// interpenetrates at the start are ignored.
    pub fn sweep_piece_pieces(
        &self,
        p: PieceId,
        poses: &[Pose],
        dir: &Unit<Vector3<f64>>,
        distance: f64,
    ) -> Sweep {
        let free = Sweep { travelled: 0.0, blocker: None };
        let Some(start) = poses.get(p.index()) else { return free };
        if !(distance.is_finite() && distance > 0.0 && dir.iter().all(|x| x.is_finite())) {
            return free;
        }
        let mut obstacles = Vec::new();
        if !self.interpenetrate_piece_table(p, start) {
            obstacles.push(Obstacle::Table);
        }
        for (i, qpose) in poses.iter().enumerate() {
            let q = PieceId(i as u32);
            if q != p && !self.interpenetrate_piece_piece(p, start, q, qpose, Holes::Honoured) {
                obstacles.push(Obstacle::Piece(q));
            }
        }
        let hit = |s: f64| -> Option<Obstacle> {
            let pose = shift(start, dir.into_inner() * s);
            obstacles.iter().copied().find(|o| match o {
                Obstacle::Table => self.interpenetrate_piece_table(p, &pose),
                Obstacle::Piece(q) => poses
                    .get(q.index())
                    .is_some_and(|qp| self.interpenetrate_piece_piece(p, &pose, *q, qp, Holes::Honoured)),
            })
        };
        match first_contact(distance, hit) {
            Some((free, blocker)) => Sweep { travelled: (free - self.tol_contact()).max(0.0), blocker: Some(blocker) },
            None => Sweep { travelled: distance, blocker: None },
        }
    }

    /// Which way each flat surface and each feature of piece `p` at `pose` faces: a surface by
    /// its outward normal, a hole by its opening (a bore also by its other opening, so it is
    /// listed twice), a shaft by its tip (a two-ended shaft also by its other end).
    pub fn facing_piece(&self, p: PieceId, pose: &Pose) -> Vec<(&str, Facing)> {
        let mut out = Vec::new();
        let Some(a) = self.piece(p) else { return out };
        let flip = |f: Facing| match f {
            Facing::Up => Facing::Down,
            Facing::Down => Facing::Up,
            Facing::Side => Facing::Side,
        };
        for s in a.surfaces.iter().filter(|s| s.flat) {
            out.push((s.name.as_str(), facing_frame(&(pose * s.frame), &self.tol)));
        }
        let features = a
            .holes
            .iter()
            .map(|h| (h.name.as_str(), &h.axis, h.kind == super::HoleKind::Bore))
            .chain(a.shafts.iter().map(|s| (s.name.as_str(), &s.axis, s.two_ended)));
        for (name, axis, both) in features {
            let f = facing_frame(&(pose * axis), &self.tol);
            out.push((name, f));
            if both {
                out.push((name, flip(f)));
            }
        }
        out
    }

    /// Depth of a world point inside piece `p`'s filled solid at `pose` (positive inside;
    /// the best over its positive primitives). `None` for an unknown piece.
    pub fn depth_piece_point(&self, p: PieceId, pose: &Pose, x: &Point3<f64>) -> Option<f64> {
        let a = self.piece(p)?;
        a.prims.iter().map(|pr| prim::depth_at(&pr.shape, &(pose * pr.pose), x)).reduce(f64::max)
    }

    /// Whether a world point lies inside piece `p`'s filled solid (within the contact tolerance).
    pub fn contains_piece_point(&self, p: PieceId, pose: &Pose, x: &Point3<f64>) -> bool {
        self.depth_piece_point(p, pose, x).is_some_and(|d| d >= -self.tol_contact())
    }

    /// Width of piece `p`'s filled solid along the world line through `x` with direction
    /// `dir`: the extent from the first entry to the last exit. `None` when the line misses.
    pub fn width_piece_line(
        &self,
        p: PieceId,
        pose: &Pose,
        x: &Point3<f64>,
        dir: &Unit<Vector3<f64>>,
    ) -> Option<f64> {
        let a = self.piece(p)?;
        let mut span: Option<(f64, f64)> = None;
        for pr in &a.prims {
            if let Some((s0, s1)) = prim::clip_line(&pr.shape, &(pose * pr.pose), x, dir) {
                span = Some(match span {
                    None => (s0, s1),
                    Some((a0, a1)) => (a0.min(s0), a1.max(s1)),
                });
            }
        }
        span.map(|(s0, s1)| s1 - s0)
    }

    /// How deep shaft `shaft` of the piece at `pose_p` sits in hole `hole` of the piece at
    /// `pose_q`: when the axes are coaxial and the shaft's cross-section lies inside the
    /// hole's (a round shaft in a round hole: not too big; otherwise where the shaft stands,
    /// turned as it is about the axis, within the contact tolerance), the length of the
    /// overlap of the shaft's and the hole's axial segments, if more than the contact tolerance.
    pub fn inserted_shaft_hole(
        &self,
        shaft: &Shaft,
        pose_p: &Pose,
        hole: &Hole,
        pose_q: &Pose,
    ) -> Option<f64> {
        let (sa, ha) = (pose_p * shaft.axis, pose_q * hole.axis);
        if !coaxial_axis_axis(&sa, &ha, &self.tol) || !section_inside(&shaft.profile, &sa, &hole.profile, &ha, self.tol_contact()) {
            return None;
        }
        let (h0, h1) = hole_interval(&sa, hole, &ha);
        let overlap = h1.min(shaft.length) - h0.max(0.0);
        (overlap > self.tol_contact()).then_some(overlap)
    }

    /// How far piece `p`, whose hole `hole` surrounds shaft `shaft` of piece `q` (coaxial,
    /// shaft not too big, overlapping axially), can slide along the shaft's axis each way.
    /// Coordinates run from the shaft's tip toward its root. Each bound is the nearer of the
    /// hard stop (a guarded sweep of `p` against every other piece and the table) and the
    /// soft one (the hole coming off the shaft's end).
    pub fn travel_hole_shaft(
        &self,
        p: PieceId,
        hole: &Hole,
        q: PieceId,
        shaft: &Shaft,
        poses: &[Pose],
    ) -> Option<Travel> {
        let (pose_p, pose_q) = (poses.get(p.index())?, poses.get(q.index())?);
        if p == q {
            return None;
        }
        self.inserted_shaft_hole(shaft, pose_q, hole, pose_p)?;
        let (sa, ha) = (pose_q * shaft.axis, pose_p * hole.axis);
        let (h0, h1) = hole_interval(&sa, hole, &ha);
        let toward_root = Unit::new_normalize(-(sa.rotation * Vector3::z()));
        let toward_tip = -toward_root;
        let soft_hi = (shaft.length - h0).max(0.0);
        let soft_lo = h1.max(0.0);
        let bound = |dir: &Unit<Vector3<f64>>, soft: f64| {
            let s = self.sweep_piece_pieces(p, poses, dir, soft);
            if s.blocker.is_some() {
                (s.travelled, BoundKind::Hard)
            } else {
                (soft, BoundKind::Soft)
            }
        };
        let (hi, hi_kind) = bound(&toward_root, soft_hi);
        let (lo, lo_kind) = bound(&toward_tip, soft_lo);
        Some(Travel { lo: -lo, lo_kind, hi, hi_kind })
    }
}

/// Whether shaft `shaft`, its tip frame at world `ws`, would enter hole `hole` whose opening
/// frame is at world `wh`, as it is turned about the axis: its cross-section inside the
/// hole's within `slack` (the axes taken as parallel).
pub fn enter_shaft_hole(shaft: &Shaft, ws: &Pose, hole: &Hole, wh: &Pose, slack: f64) -> bool {
    section_inside(&shaft.profile, ws, &hole.profile, wh, slack)
}

/// Whether the cross-section of a shaft (profile `s` in its frame `ws`) lies inside that of a
/// hole (profile `h` in its frame `wh`) within `slack`, the axes taken as parallel: a round
/// shaft in a round hole by radii alone; otherwise where the shaft stands in the hole's frame,
/// turned as it is (its corners against a round hole's radius; against a polygonal hole's
/// sides, how far the shaft reaches toward each).
pub(super) fn section_inside(s: &Profile, ws: &Pose, h: &Profile, wh: &Pose, slack: f64) -> bool {
    use nalgebra::Vector2;
    let rel = wh.inv_mul(ws);
    let centre = Vector2::new(rel.translation.vector.x, rel.translation.vector.y);
    // the shaft's corners in the hole's frame
    let corners: Vec<Vector2<f64>> = s
        .corners()
        .iter()
        .map(|c| {
            let x = rel * Point3::new(c.x, c.y, 0.0);
            Vector2::new(x.x, x.y)
        })
        .collect();
    match (*s, *h) {
        (Profile::Round { radius: rs }, Profile::Round { radius: rh }) => rs <= rh + slack,
        (Profile::Round { radius }, _) => h.sides().iter().all(|(n, a)| n.dot(&centre) + radius <= a + slack),
        (_, Profile::Round { radius }) => corners.iter().all(|c| c.norm() <= radius + slack),
        _ => h.sides().iter().all(|(n, a)| corners.iter().all(|c| n.dot(c) <= a + slack)),
    }
}

/// Whether a `shaft` primitive (cylinder, block or prism, at `ws`) overlaps primitive `base` (at
/// `wb`) minus the hole `hole` (cylinder, block or prism, at `wh`) by more than `tol`, exactly, when
/// the shaft runs parallel to the hole's axis with its cross-section inside the hole's: the
/// parts of the shaft beyond the hole's two ends are measured against the base (each
/// overlaps by at most its own length, since it can be pulled back into the hole). `None`
/// when that does not apply (a prismatic shaft turned against a prismatic hole's sides is
/// left to sampling).
pub(super) fn interpenetrate_shaft_hole(shaft: &Prim, ws: &Pose, base: &Prim, wb: &Pose, hole: &Prim, wh: &Pose, tol: f64) -> Option<bool> {
    let ((ps, hs), (ph, hh)) = (Profile::of(&shaft.shape), Profile::of(&hole.shape));
    let zh = wh.rotation * Vector3::z();
    let zs = ws.rotation * Vector3::z();
    if zs.dot(&zh).abs() < 1.0 - 1e-12 {
        return None;
    }
    let d = ws.translation.vector - wh.translation.vector;
    let c = d.dot(&zh);
    let inside = match (ps, ph) {
        (Profile::Round { radius: rs }, Profile::Round { radius: rh }) => (d - zh * c).norm() + rs <= rh + tol / 2.0,
        _ => section_inside(&ps, ws, &ph, wh, tol / 2.0),
    };
    if !inside {
        return None;
    }
    let (s0, s1) = (c - hs / 2.0, c + hs / 2.0);
    let parts = [(s0, s1.min(-hh / 2.0)), (s0.max(hh / 2.0), s1)];
    for (lo, hi) in parts {
        if hi - lo <= 1e-12 {
            continue;
        }
        let centre = ws.translation.vector + zh * ((lo + hi) / 2.0 - c);
        let piece = match shaft.shape {
            Primitive::Cylinder { radius, .. } => Primitive::Cylinder { radius, height: hi - lo },
            Primitive::Block { size } => Primitive::Block { size: Vector3::new(size.x, size.y, hi - lo) },
            Primitive::Prism { sides, radius, .. } => Primitive::Prism { sides, radius, height: hi - lo },
        };
        let at = Pose::from_parts(Translation3::from(centre), ws.rotation);
        // The part ends at the hole: pulled back into it by its length it is free, so its
        // overlap is at most that length.
        match prim::signed_distance(&piece, &at, &base.shape, wb) {
            Some(dist) if (-dist).min(hi - lo) > tol => return Some(true),
            Some(_) => {}
            None => return None,
        }
    }
    Some(false)
}

/// The hole's axial interval in the shaft's coordinate (0 at the tip, growing toward the root).
fn hole_interval(sa: &Pose, hole: &Hole, ha: &Pose) -> (f64, f64) {
    let tip = sa.translation.vector;
    let u_dir = -(sa.rotation * Vector3::z());
    let u = |x: Vector3<f64>| (x - tip).dot(&u_dir);
    let open = ha.translation.vector;
    let inner = open - (ha.rotation * Vector3::z()) * hole.depth;
    let (a, b) = (u(open), u(inner));
    (a.min(b), a.max(b))
}

/// Sampled decision of whether cells `a` (with holes `ha`) and `b` (with holes `hb`) share a
/// point at least `t` inside both positives and at least `t` outside every hole.
pub(super) fn sample_overlap(
    a: &Prim,
    wa: &Pose,
    b: &Prim,
    wb: &Pose,
    ha: &[(&Prim, Pose)],
    hb: &[(&Prim, Pose)],
    t: f64,
) -> bool {
    let (amin, amax) = prim::aabb(&a.shape, wa);
    let (bmin, bmax) = prim::aabb(&b.shape, wb);
    let lo = Vector3::from_fn(|i, _| amin[i].max(bmin[i]) + t);
    let hi = Vector3::from_fn(|i, _| amax[i].min(bmax[i]) - t);
    if (0..3).any(|i| lo[i] > hi[i]) {
        return false;
    }
    let solid = |x: &Point3<f64>| {
        prim::depth_at(&a.shape, wa, x) >= t - EPS
            && prim::depth_at(&b.shape, wb, x) >= t - EPS
            && ha.iter().chain(hb).all(|(h, wh)| prim::depth_at(&h.shape, wh, x) <= -t + EPS)
    };
    let at = |f: [f64; 3]| Point3::from(Vector3::from_fn(|i, _| lo[i] + (hi[i] - lo[i]) * f[i]));
    let n = GRID_INTERIOR as f64;
    for i in 0..=GRID_INTERIOR {
        for j in 0..=GRID_INTERIOR {
            for k in 0..=GRID_INTERIOR {
                if solid(&at([i as f64 / n, j as f64 / n, k as f64 / n])) {
                    return true;
                }
            }
        }
    }
    let m = GRID_FACE as f64;
    for axis in 0..3 {
        for side in [0.0, 1.0] {
            for u in 0..=GRID_FACE {
                for v in 0..=GRID_FACE {
                    let mut f = [0.0; 3];
                    f[axis] = side;
                    f[(axis + 1) % 3] = u as f64 / m;
                    f[(axis + 2) % 3] = v as f64 / m;
                    if solid(&at(f)) {
                        return true;
                    }
                }
            }
        }
    }
    // Thin slivers left beside a hole lie along its wall, its cap, or its rim (where the
    // wall leaves the cell's base primitive).
    let in_box = |x: &Point3<f64>| (0..3).all(|i| x[i] >= lo[i] - EPS && x[i] <= hi[i] + EPS);
    let with_base = ha.iter().map(|h| (h, a, wa)).chain(hb.iter().map(|h| (h, b, wb)));
    for ((h, wh), base, wbase) in with_base {
        if prim::surface_points(&h.shape, wh, t).iter().any(|x| in_box(x) && solid(x)) {
            return true;
        }
        if prim::rim_points(&h.shape, wh, &base.shape, wbase, t).iter().any(|x| in_box(x) && solid(x)) {
            return true;
        }
    }
    false
}
