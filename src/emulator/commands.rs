//! The five gripper primitives and settling, as the emulator's module doc describes them.

use nalgebra::{Point3, Translation3, Unit, UnitQuaternion, Vector3};

use super::motion::{approach_up, Movers, Ride, TurnStop};
use super::{Emulator, Fall, Outcome};
use crate::solid::{gripper_parts, GripperPart, Holes, Jaws, Obstacle};
use crate::world::{Command, PieceId, Pose, Primitive};

/// Below this (radians), a rotation does not tilt anything.
const NO_TILT: f64 = 1e-9;
/// Closing lines tried across and along a pad (plus one), to find where a finger stops.
const GRASP_LINES_ACROSS: usize = 8;
const GRASP_LINES_ALONG: usize = 10;
/// Most contact-tolerance steps a finger backs off to clear a curved face between the lines.
const GRASP_BACKOFF_STEPS: usize = 200;
/// Step of the pad contact samples along and across a finger (mm).
const PAD_STEP: f64 = 1.0;

fn finite_pose(p: &Pose) -> bool {
    p.translation.vector.iter().chain(p.rotation.coords.iter()).all(|x| x.is_finite())
}

fn finite_dir(d: &Unit<Vector3<f64>>) -> bool {
    d.iter().all(|x| x.is_finite()) && (d.norm() - 1.0).abs() < 1e-6
}

fn refused(reason: impl Into<String>) -> Outcome {
    Outcome::Refused { reason: reason.into() }
}

/// Whether a rotation turns world +Z (tilts what rests on something).
fn tilts(r: &UnitQuaternion<f64>) -> bool {
    (r * Vector3::z() - Vector3::z()).norm() > NO_TILT
}

/// What one command did: its outcome, the pieces carried along (besides the held one) and
/// the pieces that fell within it.
pub(super) struct Done {
    pub outcome: Outcome,
    pub carried: Vec<PieceId>,
    pub fallen: Vec<Fall>,
}

impl From<Outcome> for Done {
    fn from(outcome: Outcome) -> Done {
        Done { outcome, carried: Vec::new(), fallen: Vec::new() }
    }
}

impl Emulator {
    pub(super) fn execute(&mut self, cmd: &Command) -> Done {
        match cmd {
            Command::Open => self.open(),
            Command::Close => self.close().into(),
            Command::MoveTo(target) => self.move_to(target),
            Command::Translate { dir, distance } => self.translate(dir, *distance),
            Command::Rotate { axis, degrees } => self.rotate(axis, *degrees),
        }
    }

    /// The swept boxes of the fingers moving from `from` to `to` (hotspot frame).
    fn finger_sweep(&self, from: Jaws, to: Jaws) -> Vec<GripperPart> {
        let a = gripper_parts(&self.gripper, from);
        let b = gripper_parts(&self.gripper, to);
        a.into_iter()
            .zip(b)
            .filter(|(p, _)| p.finger)
            .map(|(p, q)| {
                let (Primitive::Block { size }, Primitive::Block { .. }) = (&p.shape, &q.shape) else { return p };
                let (xa, xb) = (p.pose.translation.x, q.pose.translation.x);
                let (lo, hi) = (xa.min(xb) - size.x / 2.0, xa.max(xb) + size.x / 2.0);
                let mut t = p.pose;
                t.translation.x = (lo + hi) / 2.0;
                GripperPart { shape: Primitive::Block { size: Vector3::new(hi - lo, size.y, size.z) }, pose: t, ..p }
            })
            .collect()
    }

    /// The first piece other than `except` that the fingers moving from `from` to `to` would hit.
    fn fingers_hit(&self, from: Jaws, to: Jaws, except: Option<PieceId>) -> Option<super::Hit> {
        let mv = Movers { parts: self.finger_sweep(from, to), carried: except.map(|p| vec![(p, Ride::Held)]).unwrap_or_default() };
        self.end_hit(&mv, &Pose::identity(), Holes::Honoured)
    }

    /// The jaws of a grasp of `p`: each finger stops at the piece's first (or last) point
    /// under its pad, found on closing lines across the pad (a grid over its width and length,
    /// the line through the hotspot among them), backed off by half the contact tolerance and
    /// then outward until the finger no longer cuts into the piece. With the world points
    /// where each pad touches (for the contact normals).
    pub(super) fn grasp_jaws(&self, p: PieceId) -> Option<Jaws> {
        self.grasp_contacts(p).map(|g| g.0)
    }

    fn grasp_contacts(&self, p: PieceId) -> Option<(Jaws, Point3<f64>, Point3<f64>)> {
        let pose = self.poses.get(p.index())?;
        let g = &self.gripper;
        let closing = Unit::new_normalize(self.hotspot.rotation * Vector3::x());
        let (z0, z1) = (-g.tcp, g.finger.length - g.tcp);
        let half_w = g.finger.width / 2.0;
        let mut lines = vec![(0.0, 0.0)];
        for i in 0..=GRASP_LINES_ACROSS {
            for j in 0..=GRASP_LINES_ALONG {
                let y = -half_w + g.finger.width * i as f64 / GRASP_LINES_ACROSS as f64;
                let z = z0 + (z1 - z0) * j as f64 / GRASP_LINES_ALONG as f64;
                lines.push((y, z));
            }
        }
        let tol = self.model.tolerances().contact.max(0.0);
        let mut lo: Option<(f64, Point3<f64>)> = None;
        let mut hi: Option<(f64, Point3<f64>)> = None;
        for (y, z) in lines {
            let o = self.hotspot * Point3::new(0.0, y, z);
            let Some((s0, s1)) = self.model.span_piece_line(p, pose, &o, &closing) else { continue };
            // A line replaces the best so far (the hotspot's first) only when clearly wider,
            // so that a face's contact is not taken at its edge.
            if lo.is_none_or(|l| s0 < l.0 - tol / 2.0) {
                lo = Some((s0, o + closing.into_inner() * s0));
            }
            if hi.is_none_or(|h| s1 > h.0 + tol / 2.0) {
                hi = Some((s1, o + closing.into_inner() * s1));
            }
        }
        let ((s0, c0), (s1, c1)) = (lo?, hi?);
        let mut jaws = Jaws { x0: s0 - tol / 2.0, x1: s1 + tol / 2.0 };
        // Between the lines a curved face may bulge past them: back the fingers off to clear.
        for first in [true, false] {
            for _ in 0..GRASP_BACKOFF_STEPS {
                let parts = gripper_parts(g, jaws);
                let Some(f) = parts.iter().filter(|q| q.finger).nth(if first { 0 } else { 1 }) else { break };
                if !self.model.interpenetrate_prim_piece(&f.shape, &(self.hotspot * f.pose), p, pose) {
                    break;
                }
                if first {
                    jaws.x0 -= tol;
                } else {
                    jaws.x1 += tol;
                }
            }
        }
        Some((jaws, c0, c1))
    }

    /// How far pad `x` (hotspot frame, its inner face; `inward` +1 or -1 toward the piece)
    /// touches piece `p`'s material: the larger extent of the touching samples along the
    /// finger and across it (mm; a flat face gives an area, a cylinder's side or an edge a
    /// line). A sample touches when there is material within half the sampling step of the
    /// pad's face, so that an edge between two samples is found.
    fn pad_contact(&self, p: PieceId, x: f64, inward: f64) -> f64 {
        let Some(pose) = self.poses.get(p.index()) else { return 0.0 };
        let g = &self.gripper;
        let tol = self.model.tolerances().contact.max(1e-6);
        let (z0, z1) = (-g.tcp, g.finger.length - g.tcp);
        let (y0, y1) = (-g.finger.width / 2.0, g.finger.width / 2.0);
        let rows = ((z1 - z0) / PAD_STEP).floor() as usize;
        let cols = ((y1 - y0) / PAD_STEP).floor() as usize;
        let (mut zr, mut yr): (Option<(f64, f64)>, Option<(f64, f64)>) = (None, None);
        let grow = |r: &mut Option<(f64, f64)>, v: f64| {
            *r = Some(match *r {
                None => (v, v),
                Some((a, b)) => (a.min(v), b.max(v)),
            })
        };
        for i in 0..=rows {
            let z = z0 + i as f64 * PAD_STEP;
            for j in 0..=cols {
                let y = y0 + j as f64 * PAD_STEP;
                let w = self.hotspot * Point3::new(x + inward * tol.max(PAD_STEP / 2.0), y, z);
                if self.model.material_depth_piece_point(p, pose, &w).is_some_and(|d| d >= 0.0) {
                    grow(&mut zr, z);
                    grow(&mut yr, y);
                }
            }
        }
        let ext = |r: Option<(f64, f64)>| r.map(|(a, b)| b - a + PAD_STEP).unwrap_or(0.0);
        ext(zr).max(ext(yr))
    }

    fn close(&mut self) -> Outcome {
        if !self.open {
            return refused("the gripper is already closed");
        }
        let at = Point3::from(self.hotspot.translation.vector);
        let tol = self.model.tolerances().contact.max(0.0);
        let mut best: Option<(PieceId, f64)> = None;
        for (i, pose) in self.poses.iter().enumerate() {
            let p = PieceId(i as u32);
            if let Some(d) = self.model.depth_piece_point(p, pose, &at) {
                if d >= -tol && best.is_none_or(|(_, bd)| d > bd) {
                    best = Some((p, d));
                }
            }
        }
        let open = self.jaws;
        let Some((p, _)) = best else {
            if let Some(hit) = self.fingers_hit(open, Jaws::shut(), None) {
                return refused(format!("closing, the {hit}"));
            }
            self.open = false;
            self.jaws = Jaws::shut();
            return Outcome::ClosedOnNothing {
                reason: format!("no piece at the hotspot ({:.3}, {:.3}, {:.3})", at.x, at.y, at.z),
            };
        };
        let name = self.name(p).to_string();
        let Some((jaws, c0, c1)) = self.grasp_contacts(p) else {
            self.open = false;
            self.jaws = Jaws::shut();
            return Outcome::ClosedOnNothing { reason: format!("the closing axis misses piece {name}") };
        };
        let max = self.gripper.max_opening;
        if jaws.opening() > max + tol {
            self.open = false;
            return Outcome::ClosedOnNothing {
                reason: format!("piece {name} is {:.3} mm wide along the closing axis, more than the {max:.3} mm opening", jaws.opening()),
            };
        }
        if let Some(hit) = self.fingers_hit(open, jaws, Some(p)) {
            return refused(format!("closing on {name}, the {hit}"));
        }
        self.open = false;
        self.jaws = jaws;
        let Some(pose) = self.poses.get(p.index()).copied() else { return refused("unknown piece") };
        // Antipodal: the closing line within the friction cone of both contact normals.
        let x = self.hotspot.rotation * Vector3::x();
        let cone = self.gripper.friction.atan().cos();
        let inset = 1e-3;
        // The normals where the pads first touch; when one of those contacts is at an edge
        // or corner (its normal is then ill-defined, the pad's own face holds it), the
        // normals where the closing line through the hotspot meets the piece's faces.
        let at_line = self.model.span_piece_line(p, &pose, &at, &Unit::new_normalize(x)).map(|(a, b)| (at + x * a, at + x * b));
        let mut worst = f64::INFINITY;
        let mut holds = false;
        for (p0, p1) in std::iter::once((c0, c1)).chain(at_line) {
            let n0 = self.model.normal_piece_point(p, &pose, &(p0 + x * inset));
            let n1 = self.model.normal_piece_point(p, &pose, &(p1 - x * inset));
            let (Some(n0), Some(n1)) = (n0, n1) else { continue };
            let (k0, k1) = ((-n0).dot(&x), n1.dot(&x));
            worst = worst.min(k0.min(k1).clamp(-1.0, 1.0).acos().to_degrees());
            if k0 >= cone && k1 >= cone {
                holds = true;
                break;
            }
        }
        if !holds {
            // The piece is not held: the fingers stay where they met it, backed off by the
            // contact tolerance, so that a later motion sees the piece as an obstacle rather
            // than as a contact it may already be in.
            self.jaws = Jaws { x0: jaws.x0 - tol, x1: jaws.x1 + tol };
            if !worst.is_finite() {
                return Outcome::ClosedOnNothing { reason: format!("the fingers find no contact faces on piece {name}") };
            }
            return Outcome::ClosedOnNothing {
                reason: format!(
                    "piece {name} would slip: a contact face is {worst:.1} degrees off the closing line, more than the friction angle {:.1}",
                    self.gripper.friction.atan().to_degrees()
                ),
            };
        }
        let need = self.gripper.min_contact;
        let (a0, a1) = (self.pad_contact(p, jaws.x0, 1.0), self.pad_contact(p, jaws.x1, -1.0));
        if a0.min(a1) < need {
            self.jaws = Jaws { x0: jaws.x0 - tol, x1: jaws.x1 + tol };
            return Outcome::ClosedOnNothing {
                reason: format!("the pads touch piece {name} over only {:.1} mm, less than {need:.1} mm", a0.min(a1)),
            };
        }
        self.held = Some((p, self.hotspot.inv_mul(&pose)));
        Outcome::Done
    }

    fn open(&mut self) -> Done {
        let before = self.clone();
        let released = self.holding();
        let wide = Jaws::open(&self.gripper);
        if let Some(hit) = self.fingers_hit(self.jaws, wide, released) {
            return refused(format!("opening, the {hit}")).into();
        }
        self.open = true;
        self.held = None;
        self.jaws = wide;
        let fallen = self.settle();
        let mut check: Vec<PieceId> = fallen.iter().map(|f| f.piece).collect();
        check.extend(released);
        for p in check {
            if let Err(u) = self.stability(p) {
                *self = before;
                return refused(u.to_string()).into();
            }
        }
        Done { outcome: Outcome::Done, carried: Vec::new(), fallen }
    }

    /// Whether the hotspot pose is out of reach; the reason.
    fn out_of_reach(&self, target: &Pose) -> Option<String> {
        let r = self.gripper.reach?;
        let d = target.translation.vector.norm();
        (d > r).then(|| format!("the hotspot would be {d:.3} mm from the arm's base, beyond its {r:.3} mm reach"))
    }

    fn loose_rider(&self, mv: &Movers) -> Option<String> {
        mv.carried.iter().find(|c| c.1 == Ride::Loose).map(|c| {
            format!("{} rests loose on a carried piece and would slide off as it tilts", self.name(c.0))
        })
    }

    fn apply(&mut self, mv: &Movers, m: &Pose) -> Vec<PieceId> {
        for (p, _) in &mv.carried {
            if let Some(slot) = self.poses.get_mut(p.index()) {
                *slot = m * *slot;
            }
        }
        self.hotspot = m * self.hotspot;
        mv.carried.iter().filter(|c| c.1 != Ride::Held).map(|c| c.0).collect()
    }

    fn move_to(&mut self, target: &Pose) -> Done {
        if !finite_pose(target) {
            return refused("the target pose is not finite").into();
        }
        if approach_up(target) {
            return refused("the approach would point up: the gripper would come from below").into();
        }
        if let Some(why) = self.out_of_reach(target) {
            return refused(why).into();
        }
        let mv = self.movers();
        let m = target * self.hotspot.inverse();
        if tilts(&m.rotation) {
            if let Some(why) = self.loose_rider(&mv) {
                return refused(why).into();
            }
        }
        if let Some(hit) = self.end_hit(&mv, &m, Holes::Filled) {
            let what = match hit.blocker {
                super::Blocker::Table => String::from("below the table"),
                super::Blocker::Piece { ref name, .. } => {
                    if mv.parts.iter().any(|p| p.name == hit.body) {
                        format!("in piece {name}")
                    } else {
                        format!("interpenetrating {name} (holes filled)")
                    }
                }
            };
            let body = if mv.parts.iter().any(|p| p.name == hit.body) { format!("the {}", hit.body) } else { hit.body.clone() };
            return refused(format!("{body} would end {what}")).into();
        }
        let carried = self.apply(&mv, &m);
        self.hotspot = *target;
        Done { outcome: Outcome::Done, carried, fallen: Vec::new() }
    }

    fn translate(&mut self, dir: &Unit<Vector3<f64>>, distance: f64) -> Done {
        if !finite_dir(dir) || !distance.is_finite() {
            return refused("the direction or distance is not finite").into();
        }
        if distance < 0.0 {
            return refused("the distance is negative").into();
        }
        let mv = self.movers();
        let (travelled, hit) = self.sweep(&mv, dir, distance);
        let m = Pose::from_parts(Translation3::from(dir.into_inner() * travelled), UnitQuaternion::identity());
        let carried = self.apply(&mv, &m);
        let outcome = match hit {
            None => Outcome::Done,
            Some(h) => {
                let held = self.holding().map(|p| self.name(p).to_string());
                let body = if mv.parts.iter().any(|p| p.name == h.body) {
                    Some(format!("the {}", h.body))
                } else if held.as_deref() == Some(h.body.as_str()) {
                    None
                } else {
                    Some(h.body)
                };
                Outcome::StoppedAtContact { travelled, requested: distance, blocker: h.blocker, body }
            }
        };
        Done { outcome, carried, fallen: Vec::new() }
    }

    fn rotate(&mut self, axis: &Unit<Vector3<f64>>, degrees: f64) -> Done {
        if !finite_dir(axis) || !degrees.is_finite() {
            return refused("the axis or angle is not finite").into();
        }
        let q = UnitQuaternion::from_axis_angle(axis, degrees.to_radians());
        let mv = self.movers();
        if tilts(&q) {
            if let Some(why) = self.loose_rider(&mv) {
                return refused(why).into();
            }
        }
        match self.turn_check(&mv, axis, degrees.to_radians()) {
            Ok(()) => {}
            Err(TurnStop::Hit { hit, deg }) => {
                let body = if mv.parts.iter().any(|p| p.name == hit.body) { format!("the {}", hit.body) } else { hit.body.clone() };
                return refused(format!("turning, {body} would hit {} at {deg:.1} degrees", hit.blocker)).into();
            }
            Err(TurnStop::Up { deg }) => {
                return refused(format!("turning, the approach would point up (from below) at {deg:.1} degrees")).into();
            }
        }
        let m = Pose::rotation_wrt_point(q, Point3::from(self.hotspot.translation.vector));
        let carried = self.apply(&mv, &m);
        Done { outcome: Outcome::Done, carried, fallen: Vec::new() }
    }

    fn set_pose(&mut self, p: PieceId, pose: Pose) {
        if let Some(slot) = self.poses.get_mut(p.index()) {
            *slot = pose;
        }
    }

    /// Let every unheld, unsupported piece fall straight down, lowest first.
    pub(super) fn settle(&mut self) -> Vec<Fall> {
        let held = self.holding();
        let mut order: Vec<(PieceId, f64)> = (0..self.poses.len())
            .map(|i| PieceId(i as u32))
            .filter(|p| Some(*p) != held)
            .filter_map(|p| {
                let pose = self.poses.get(p.index())?;
                Some((p, self.model.lowest_point_piece(p, pose)?))
            })
            .collect();
        order.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        let mut fallen = Vec::new();
        let mut boxes = self.boxes();
        for (p, _) in order {
            if self.supported_with(p, &boxes) {
                continue;
            }
            let Some(pose) = self.poses.get(p.index()).copied() else { continue };
            let Some(height) = self.model.lowest_point_piece(p, &pose) else { continue };
            if height <= 0.0 {
                continue;
            }
            let down = Unit::new_unchecked(-Vector3::z());
            let sweep = self.model.sweep_piece_pieces(p, &self.poses, &down, height);
            if sweep.travelled <= 0.0 {
                continue;
            }
            self.set_pose(p, Translation3::new(0.0, 0.0, -sweep.travelled) * pose);
            if let (Some(slot), Some(b)) = (boxes.get_mut(p.index()), self.poses.get(p.index()).and_then(|q| self.model.aabb_piece(p, q))) {
                *slot = b;
            }
            let onto = self.blocker(sweep.blocker.unwrap_or(Obstacle::Table));
            fallen.push(Fall { piece: p, name: self.name(p).to_string(), distance: sweep.travelled, onto });
        }
        fallen
    }

    /// Whether unheld piece `p` rests on the table or another piece (broad phase first).
    pub(super) fn supported(&self, p: PieceId) -> bool {
        self.supported_with(p, &self.boxes())
    }

    /// [`Emulator::supported`] with every piece's world box given.
    fn supported_with(&self, p: PieceId, boxes: &[crate::solid::Aabb]) -> bool {
        let tol = self.model.tolerances().contact.max(0.0);
        let Some(pose) = self.poses.get(p.index()) else { return true };
        if self.model.lowest_point_piece(p, pose).is_some_and(|z| z <= tol) {
            return true;
        }
        (0..self.poses.len()).map(|i| PieceId(i as u32)).any(|q| q != p && self.rests_on(p, q, boxes))
    }
}
