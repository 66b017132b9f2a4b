//! The transfer operators (place at a pose, move aside, orient a feature up, stack with holes
//! aligned) and the insertion of a shaft through holes, each verified by its fluent.

use nalgebra::{Point3, Translation3, Unit, UnitQuaternion, Vector3};

use super::space::{extent_piece_dir, footprint_piece};
use super::{require, run_commands, run_rest, Operators, PlanFailure, Run};
use crate::emulator::{Blocker, Emulator, Outcome};
use crate::solid::{clearance_shaft_hole, coaxial_axis_axis, enter_shaft_hole, lineup_profile_profile, turn_shaft_hole, Hole, HoleKind, Obstacle, Profile, Shaft};
use crate::world::{Command, PieceId, Pose};

/// The turn about the insertion axis `u` that the shaft (held at rotation `rot`, its tip to go
/// down `u`) needs to enter every hole of `frames` whose shape locks it (a polygonal shaft in
/// a polygonal hole it fits but cannot turn in): the smallest turn to any of the shaft's best
/// lineups with the first such hole ([`lineup_profile_profile`], repeated by both shapes'
/// symmetries: every 60 degrees for a hexagon, 120 for a triangle, 90 for a square) that
/// enters them all. The identity when no hole needs it; `None` when no turn enters them all.
fn align_about_axis(s: &Shaft, rot: &UnitQuaternion<f64>, frames: &[(PieceId, Hole, Pose)], u: &Vector3<f64>) -> Option<UnitQuaternion<f64>> {
    let locking: Vec<&(PieceId, Hole, Pose)> =
        frames.iter().filter(|(_, h, _)| clearance_shaft_hole(s, h) >= 0.0 && !turn_shaft_hole(s, h)).collect();
    let Some(first) = locking.first() else { return Some(UnitQuaternion::identity()) };
    let axis = Unit::new_normalize(*u);
    lineup_turns(&s.profile, &(rot * s.axis.rotation), &first.1.profile, &first.2.rotation, u)
        .into_iter()
        .map(|d| UnitQuaternion::from_axis_angle(&axis, d))
        .find(|turn| {
            locking.iter().all(|(_, h, f)| {
                let tip = Pose::from_parts(f.translation, turn * rot * s.axis.rotation);
                enter_shaft_hole(s, &tip, h, f, 0.0)
            })
        })
}

/// The turns about `u` (radians, smallest first) that line profile `a` (in a frame at world
/// rotation `ra`) up with profile `b` (at `rb`), both across `u`: the best lineup of `a` in
/// `b` ([`lineup_profile_profile`]) repeated by both shapes' symmetries.
fn lineup_turns(a: &Profile, ra: &UnitQuaternion<f64>, b: &Profile, rb: &UnitQuaternion<f64>, u: &Vector3<f64>) -> Vec<f64> {
    use std::f64::consts::{PI, TAU};
    let flat = |v: Vector3<f64>| v - *u * v.dot(u);
    let ax = flat(ra * Vector3::x());
    let bx = flat(rb * Vector3::x());
    // where a's X stands about the axis against b's X
    let theta = bx.cross(&ax).dot(u).atan2(bx.dot(&ax));
    let (best, _) = lineup_profile_profile(a, b);
    let repeats = |p: Option<f64>| p.map_or(1, |p| (TAU / p).round().max(1.0) as u32);
    let (pa, pb) = (a.symmetry().unwrap_or(TAU), b.symmetry().unwrap_or(TAU));
    let mut turns: Vec<f64> = Vec::new();
    for k in 0..repeats(a.symmetry()) {
        for m in 0..repeats(b.symmetry()) {
            let d = best + f64::from(k) * pa + f64::from(m) * pb - theta;
            let d = (d + PI).rem_euclid(TAU) - PI;
            if !turns.iter().any(|t| (t - d).abs() < 1e-9) {
                turns.push(d);
            }
        }
    }
    turns.sort_by(|a, b| a.abs().total_cmp(&b.abs()).then(a.total_cmp(b)));
    turns
}

/// The world frame of a hole's opening that faces up most (a bore has two), Z out of the solid.
fn up_opening(hole: &Hole, pose: &Pose) -> Pose {
    let f = pose * hole.axis;
    if hole.kind == HoleKind::Bore && (f.rotation * Vector3::z()).z < 0.0 {
        other_opening(&f, hole)
    } else {
        f
    }
}

/// The frame of a bore's far opening, given the world frame `f` of its first: `depth` down
/// the axis, Z reversed (still out of the solid).
/// The point on `peg`'s shaft axis `past` mm beyond the shaft's root (from its tip), where
/// the piece still is: where a grasp keeps fingers reaching `past` from the hotspot off the
/// holes when the shaft is home.
fn past_root(emu: &Emulator, peg: PieceId, s: &Shaft, past: f64) -> Option<Point3<f64>> {
    let ppose = emu.pose(peg)?;
    let tip_frame = ppose * s.axis;
    let tip_dir = tip_frame.rotation * Vector3::z();
    let tip0 = Point3::from(tip_frame.translation.vector);
    let far = extent_piece_dir(emu.model(), peg, ppose, &-tip_dir)? - tip0.coords.dot(&-tip_dir);
    let d = s.length + past;
    (d < far).then(|| tip0 - tip_dir * d)
}

/// Whether the insertion of `peg`'s shaft `s` along `down` (the tip's way into the holes)
/// first turns the peg over onto the table: the tip must turn by more than a quarter turn,
/// which a side grasp does ([`super::grasp::needs_side_turn`]), and no side grasp holds the
/// peg past the shaft's root by half the fingers' width with the fingers clear of the table
/// (a peg standing on a head lower than the fingers' width). Shared with the command count.
pub(crate) fn insertion_turns_over(emu: &Emulator, peg: PieceId, s: &Shaft, down: &Vector3<f64>, drop: f64) -> bool {
    let Some(ppose) = emu.pose(peg) else { return false };
    let tip_dir = (ppose * s.axis).rotation * Vector3::z();
    if !super::grasp::needs_side_turn(&tip_dir, down) {
        return false;
    }
    let half = emu.gripper().finger.width / 2.0;
    let clear = half + 2.0 * emu.model().tolerances().contact.max(0.0);
    !past_root(emu, peg, s, half + drop / 2.0).is_some_and(|at| at.z >= clear)
}

fn other_opening(f: &Pose, hole: &Hole) -> Pose {
    f * Translation3::new(0.0, 0.0, -hole.depth) * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
}

impl Operators<'_> {
    /// Put the held piece `p` at `target` (a piece pose): `MoveTo` the hotspot pose that holds
    /// it `drop` above `target`, then `Open` (it settles onto what is below). Verified: the
    /// piece ends within the align tolerances of `target`.
    pub fn place_at(&self, emu: &Emulator, p: PieceId, target: &Pose) -> Result<Vec<Command>, PlanFailure> {
        self.place_at_run(emu, p, target).map(|r| r.0)
    }

    /// [`Operators::place_at`], with the emulator after its commands.
    pub(crate) fn place_at_run(&self, emu: &Emulator, p: PieceId, target: &Pose) -> Result<Run, PlanFailure> {
        let name = self.name(emu, p)?;
        if emu.holding() != Some(p) {
            return Err(PlanFailure::NotHeld { piece: name });
        }
        let cur = *emu.pose(p).ok_or(PlanFailure::UnknownPiece(p))?;
        let lifted = Translation3::new(0.0, 0.0, self.config.drop) * target;
        let cmds = vec![Command::MoveTo(lifted * cur.inverse() * emu.hotspot()), Command::Open];
        let mut sim = emu.clone();
        run_commands(&mut sim, &cmds, None)?;
        let end = sim.pose(p).ok_or(PlanFailure::UnknownPiece(p))?;
        let tol = &self.world.tolerances;
        let off = (end.translation.vector - target.translation.vector).norm();
        if off > tol.align_offset || end.rotation.angle_to(&target.rotation) > tol.align_angle_deg.to_radians() {
            let t = crate::emulator::pose_term(target);
            return Err(PlanFailure::NotAchieved { fluent: format!("pose({name}, {t})") });
        }
        Ok((cmds, sim))
    }

    /// Pick `p` and put it on the table at the nearest free spot away from where it is, in one
    /// `MoveTo` (the learned schema's MoveAside). Verified: `on(p, table)` and nothing rests on
    /// the pieces `p` rested on.
    pub fn move_aside(&self, emu: &Emulator, p: PieceId) -> Result<Vec<Command>, PlanFailure> {
        self.move_aside_run(emu, p).map(|r| r.0)
    }

    /// [`Operators::move_aside`], with the emulator after its commands.
    pub(crate) fn move_aside_run(&self, emu: &Emulator, p: PieceId) -> Result<Run, PlanFailure> {
        let mut runs = self.move_aside_runs(emu, p, 1)?;
        runs.pop().ok_or_else(|| PlanFailure::NoFreeSpot { piece: emu.name(p).to_string() })
    }

    /// The first `n` verified destinations of moving `p` aside, in the generator's order of
    /// preference: the table (the first free spot that works, nearest first, as
    /// [`Operators::place_somewhere`] tries them), then the tops of the clear pieces `p` does
    /// not rest on, like on like first (the piece whose plan-view size is nearest its own: the
    /// steadiest tower, and pieces of other kinds stay uncovered), ties in the world's order.
    /// A destination counts when the piece ends there and nothing rests on the pieces it rested
    /// on. The first is [`Operators::move_aside`]'s (a full table gives no table destination);
    /// the planners branch on the others (`plan::generate_samples`). The first failure when
    /// none works.
    pub(crate) fn move_aside_runs(&self, emu: &Emulator, p: PieceId, n: usize) -> Result<Vec<Run>, PlanFailure> {
        let name = self.name(emu, p)?;
        let below: Vec<PieceId> = emu
            .model()
            .support_piece_pieces(p, emu.poses())
            .into_iter()
            .filter_map(|o| match o {
                Obstacle::Piece(q) => Some(q),
                Obstacle::Table => None,
            })
            .collect();
        let (cmds, sim) = self.pick_run(emu, p)?;
        let here: Vec<_> = emu.pose(p).and_then(|pose| footprint_piece(emu.model(), p, pose)).into_iter().collect();
        let rot = sim.pose(p).ok_or(PlanFailure::UnknownPiece(p))?.rotation;
        let mut first: Option<PlanFailure> = None;
        let mut out: Vec<Run> = Vec::new();
        // a placement that counts: the piece where it was put, the pieces below it clear
        let counts = |r: Result<Run, PlanFailure>, first: &mut Option<PlanFailure>| -> Option<Run> {
            let (c, end) = r.map_err(|e| first.get_or_insert(e).clone()).ok()?;
            // off what it rested on (another piece may still rest there: the schema's effect,
            // clear or room over a hole, is the planner's to check)
            let now_on = end.model().support_piece_pieces(p, end.poses());
            if let Some(&q) = below.iter().find(|&&q| now_on.contains(&Obstacle::Piece(q))) {
                first.get_or_insert(PlanFailure::NotAchieved { fluent: format!("{name} off {}", end.name(q)) });
                return None;
            }
            let mut all = cmds.clone();
            all.extend(c);
            Some((all, end))
        };
        match self.table_spots(&sim, p, rot, &here) {
            Ok(spots) => {
                for spot in spots {
                    let r = self.place_at_run(&sim, p, &spot).and_then(|(c, end)| {
                        require(&end, &[("on", &[&name, "table"])])?;
                        Ok((c, end))
                    });
                    if let Some(run) = counts(r, &mut first) {
                        out.push(run);
                        break;
                    }
                }
            }
            Err(e) => {
                first.get_or_insert(e);
            }
        }
        if out.len() < n {
            let size = |q: PieceId| sim.pose(q).and_then(|pose| footprint_piece(sim.model(), q, pose)).map(|f| (f.x_max - f.x_min, f.y_max - f.y_min));
            let own = size(p);
            let covered = self.covered(&sim);
            let mut tops: Vec<(f64, PieceId)> = (0..emu.poses().len() as u32)
                .map(PieceId)
                .filter(|&q| q != p && !below.contains(&q) && !covered.get(q.index()).copied().unwrap_or(false))
                .map(|q| {
                    let d = match (own, size(q)) {
                        (Some((w, h)), Some((wq, hq))) => (w - wq).abs() + (h - hq).abs(),
                        _ => f64::INFINITY,
                    };
                    (d, q)
                })
                .collect();
            tops.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1 .0.cmp(&b.1 .0)));
            for (_, q) in tops {
                if out.len() >= n {
                    break;
                }
                if let Some(run) = counts(self.put_on_top(&sim, p, q), &mut first) {
                    out.push(run);
                }
            }
        }
        if out.is_empty() {
            return Err(first.unwrap_or(PlanFailure::NoFreeSpot { piece: name }));
        }
        out.truncate(n);
        Ok(out)
    }

    /// Pick `p` and put it down on the top of `q`, centred over q in plan view, turned as it
    /// is held (the Stack schema). Verified: `on(p, q)`. `Covered` when something rests on q.
    pub fn place_on(&self, emu: &Emulator, p: PieceId, q: PieceId) -> Result<Vec<Command>, PlanFailure> {
        self.place_on_run(emu, p, q).map(|r| r.0)
    }

    /// [`Operators::place_on`], with the emulator after its commands.
    pub(crate) fn place_on_run(&self, emu: &Emulator, p: PieceId, q: PieceId) -> Result<Run, PlanFailure> {
        let qn = self.name(emu, q)?;
        let on_q = self.resting_on(emu, q);
        if !on_q.is_empty() {
            return Err(PlanFailure::Covered { piece: qn, by: on_q });
        }
        let (mut cmds, sim) = self.pick_run(emu, p)?;
        let (c, end) = self.put_on_top(&sim, p, q)?;
        cmds.extend(c);
        Ok((cmds, end))
    }

    /// Put the held piece `p` down on the top of `q`, centred over it: verified `on(p, q)`.
    fn put_on_top(&self, sim: &Emulator, p: PieceId, q: PieceId) -> Result<Run, PlanFailure> {
        let (pn, qn) = (self.name(sim, p)?, self.name(sim, q)?);
        let model = sim.model();
        let ppose = *sim.pose(p).ok_or(PlanFailure::UnknownPiece(p))?;
        let qpose = *sim.pose(q).ok_or(PlanFailure::UnknownPiece(q))?;
        let no_spot = || PlanFailure::NoFreeSpot { piece: pn.clone() };
        let (qx, qy) = footprint_piece(model, q, &qpose).ok_or_else(no_spot)?.centre();
        let (px, py) = footprint_piece(model, p, &ppose).ok_or_else(no_spot)?.centre();
        let above = Translation3::new(qx - px, qy - py, 0.0) * ppose;
        let rest = self.rest_pose(sim, p, &above).ok_or(PlanFailure::UnknownPiece(p))?;
        let (cmds, end) = self.place_at_run(sim, p, &rest)?;
        require(&end, &[("on", &[&pn, &qn])])?;
        Ok((cmds, end))
    }

    /// Pick `p`, turn it so that `feature` (a hole's opening, a flat surface's normal or a
    /// shaft's tip; either end of a bore or two-ended shaft) faces world +Z, and put it on
    /// the table at the nearest free spot (its own place if free) where the gripper fits. The
    /// turn is the shortest one ([`Operators::pick_turned`]): a quarter turn or less is folded
    /// into the transfer's `MoveTo` about the closing axis of a grasp from above; more (a
    /// feature facing down) is a side grasp, a lift and a `Rotate` about the horizontal
    /// approach, so the gripper never comes from below. Nothing to do when it already faces up
    /// on its own. Verified: `facing(p, feature, up)`.
    pub fn orient_feature_up(&self, emu: &Emulator, p: PieceId, feature: &str) -> Result<Vec<Command>, PlanFailure> {
        self.orient_feature_up_run(emu, p, feature).map(|r| r.0)
    }

    /// [`Operators::orient_feature_up`], with the emulator after its commands.
    pub(crate) fn orient_feature_up_run(&self, emu: &Emulator, p: PieceId, feature: &str) -> Result<Run, PlanFailure> {
        let name = self.name(emu, p)?;
        let pose = *emu.pose(p).ok_or(PlanFailure::UnknownPiece(p))?;
        let unknown = || PlanFailure::UnknownFeature { piece: name.clone(), feature: feature.to_string() };
        let pm = emu.model().piece(p).ok_or_else(unknown)?;
        let (frame, both) = if let Some(h) = pm.hole(feature) {
            (pose * h.axis, h.kind == HoleKind::Bore)
        } else if let Some(s) = pm.surfaces().iter().find(|s| s.name == feature) {
            (pose * s.frame, false)
        } else if let Some(s) = pm.shaft(feature) {
            (pose * s.axis, s.two_ended)
        } else {
            return Err(unknown());
        };
        let mut dir = frame.rotation * Vector3::z();
        if both && dir.z < 0.0 {
            dir = -dir;
        }
        if emu.holding() != Some(p) && require(emu, &[("facing", &[&name, feature, "up"])]).is_ok() {
            return Ok((Vec::new(), emu.clone()));
        }
        let up = Vector3::z();
        self.pick_turned_then(emu, p, &dir, &up, None, |mut cmds, sim, pending| {
            let cur = *sim.pose(p).ok_or(PlanFailure::UnknownPiece(p))?;
            let (c, end) = self.place_somewhere_run(&sim, p, pending * cur.rotation, &[])?;
            cmds.extend(c);
            require(&end, &[("facing", &[&name, feature, "up"])])?;
            Ok((cmds, end))
        })
    }

    /// Pick `p` and put it resting on `q` with hole `hp` of `p` on the axis of hole `hq` of
    /// `q` (which must face up): `p` is turned (shortest turn) so that its hole axis is
    /// vertical, turned about it to line its hole's sides up with `hq`'s when both holes are
    /// polygonal (so that a shaft that cannot turn in them passes through both), moved so that
    /// the axis lines coincide, and lowered onto the highest support below. Verified:
    /// `on(p, q)` and `coaxial(p, hp, q, hq)`.
    pub fn stack_aligned(&self, emu: &Emulator, p: PieceId, hp: &str, q: PieceId, hq: &str) -> Result<Vec<Command>, PlanFailure> {
        self.stack_aligned_run(emu, p, hp, q, hq).map(|r| r.0)
    }

    /// [`Operators::stack_aligned`], with the emulator after its commands.
    pub(crate) fn stack_aligned_run(&self, emu: &Emulator, p: PieceId, hp: &str, q: PieceId, hq: &str) -> Result<Run, PlanFailure> {
        let (pn, qn) = (self.name(emu, p)?, self.name(emu, q)?);
        let (ph, qh) = (self.hole(emu, p, hp)?, self.hole(emu, q, hq)?);
        let (ppose, qpose) = (*emu.pose(p).ok_or(PlanFailure::UnknownPiece(p))?, *emu.pose(q).ok_or(PlanFailure::UnknownPiece(q))?);
        if require(emu, &[("facing", &[&qn, hq, "up"])]).is_err() {
            return Err(PlanFailure::Unmet { fluent: format!("facing({qn}, {hq}, up)") });
        }
        let fq = up_opening(&qh, &qpose);
        let in_way = self.in_way(emu, p, hp, q, &qh, &fq);
        if !in_way.is_empty() {
            return Err(PlanFailure::Covered { piece: format!("{qn}'s {hq}"), by: in_way });
        }
        let zp = (ppose * ph.axis).rotation * Vector3::z();
        let vertical = if zp.z >= 0.0 { Vector3::z() } else { -Vector3::z() };
        // the transfer and the release onto q, after a grasp
        let place = |mut cmds: Vec<Command>, sim: Emulator, pending: UnitQuaternion<f64>| -> Result<Run, PlanFailure> {
            let rot = pending * sim.pose(p).ok_or(PlanFailure::UnknownPiece(p))?.rotation;
            // Two polygonal holes are lined up too (the smallest turn about the vertical by both
            // shapes' symmetries), so that a shaft locked in either can pass through both.
            let rot = match (ph.profile.symmetry(), qh.profile.symmetry()) {
                (Some(_), Some(_)) => {
                    let d = lineup_turns(&ph.profile, &(rot * ph.axis.rotation), &qh.profile, &fq.rotation, &Vector3::z()).first().copied().unwrap_or(0.0);
                    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), d) * rot
                }
                _ => rot,
            };
            let ppose = *sim.pose(p).ok_or(PlanFailure::UnknownPiece(p))?;
            let o = rot * ph.axis.translation.vector;
            let t = Vector3::new(fq.translation.x - o.x, fq.translation.y - o.y, ppose.translation.z);
            let above = Pose::from_parts(Translation3::from(t), rot);
            let rest = self.rest_pose(&sim, p, &above).ok_or(PlanFailure::UnknownPiece(p))?;
            let (c, end) = self.place_at_run(&sim, p, &rest)?;
            cmds.extend(c);
            require(&end, &[("on", &[&pn, &qn]), ("coaxial", &[&pn, hp, &qn, hq])])?;
            Ok((cmds, end))
        };
        match self.pick_turned_then(emu, p, &zp, &vertical, None, &place) {
            Ok(run) => Ok(run),
            // Beside another piece the release may be refused (a finger opening into it): a
            // piece that need not turn is grasped closing along another horizontal axis.
            Err(first) if zp.cross(&vertical).norm() < 1e-6 && self.config.yaw_step_deg > 0.0 => {
                let n = (180.0 / self.config.yaw_step_deg).ceil() as usize;
                let pending = UnitQuaternion::rotation_between(&zp, &vertical).unwrap_or_else(UnitQuaternion::identity);
                (1..n)
                    .map(|i| (i as f64 * self.config.yaw_step_deg).to_radians())
                    .find_map(|y| {
                        let (c, sim) = self.pick_at(emu, p, Some(&Vector3::new(y.cos(), y.sin(), 0.0)), None).ok()?;
                        place(c, sim, pending).ok()
                    })
                    .ok_or(first)
            }
            Err(first) => Err(first),
        }
    }

    /// [`Operators::insert_through`] with one hole.
    pub fn insert(&self, emu: &Emulator, peg: PieceId, shaft: &str, q: PieceId, hole: &str) -> Result<Vec<Command>, PlanFailure> {
        self.insert_through(emu, peg, shaft, &[(q, hole)])
    }

    /// [`Operators::insert_through`], with the emulator after its commands.
    pub(crate) fn insert_through_run(&self, emu: &Emulator, peg: PieceId, shaft: &str, holes: &[(PieceId, &str)]) -> Result<Run, PlanFailure> {
        self.insert_through_at(emu, peg, shaft, holes)
    }

    /// Pick `peg` (by its top-most part), turn it so that `shaft`'s tip points down the axis
    /// of the coaxial `holes` (listed from the top), `MoveTo` the tip `approach` above the
    /// top-most of the holes' pieces along the axis, `Translate` along the axis by the
    /// distance from there to the last hole's floor (the guarded move stops at contact), and
    /// `Open`. A polygonal shaft bound for a polygonal hole it cannot turn in is first turned
    /// about the axis to line it up with the hole (the smallest such turn, by the shapes'
    /// symmetries). A
    /// translate stopped short names the blocker and, for a piece with one of the holes, the
    /// clearance ([`clearance_shaft_hole`]). Verified: `inserted(peg, shaft, q, h, _)` for
    /// every hole.
    pub fn insert_through(&self, emu: &Emulator, peg: PieceId, shaft: &str, holes: &[(PieceId, &str)]) -> Result<Vec<Command>, PlanFailure> {
        self.insert_through_at(emu, peg, shaft, holes).map(|r| r.0)
    }

    fn insert_through_at(&self, emu: &Emulator, peg: PieceId, shaft: &str, holes: &[(PieceId, &str)]) -> Result<Run, PlanFailure> {
        let pname = self.name(emu, peg)?;
        let s = emu
            .model()
            .piece(peg)
            .and_then(|m| m.shaft(shaft))
            .cloned()
            .ok_or_else(|| PlanFailure::UnknownFeature { piece: pname.clone(), feature: shaft.to_string() })?;
        let mut frames = Vec::new();
        for &(q, h) in holes {
            let hole = self.hole(emu, q, h)?;
            let pose = *emu.pose(q).ok_or(PlanFailure::UnknownPiece(q))?;
            frames.push((q, hole.clone(), up_opening(&hole, &pose)));
        }
        let labels = || holes.iter().map(|(q, h)| format!("{}.{h}", emu.name(*q))).collect::<Vec<_>>();
        let Some(u) = frames.first().map(|f| f.2.rotation * Vector3::z()) else {
            return Err(PlanFailure::NotAligned { holes: labels() });
        };
        // Each hole must open toward the coming shaft: a bore by its opening that does.
        for (q, hole, f) in frames.iter_mut() {
            if (f.rotation * Vector3::z()).dot(&u) < 0.0 {
                if hole.kind == HoleKind::Bore {
                    *f = other_opening(f, hole);
                } else {
                    return Err(PlanFailure::Unmet { fluent: format!("facing({}, {}, up)", emu.name(*q), hole.name) });
                }
            }
        }
        let Some(first) = frames.first() else {
            return Err(PlanFailure::NotAligned { holes: labels() });
        };
        if frames.iter().any(|f| !coaxial_axis_axis(&first.2, &f.2, &self.world.tolerances)) {
            return Err(PlanFailure::NotAligned { holes: labels() });
        }
        let ppose = *emu.pose(peg).ok_or(PlanFailure::UnknownPiece(peg))?;
        let tip_dir = (ppose * s.axis).rotation * Vector3::z();
        // A peg that must turn over and cannot be held past its shaft's root from the side is
        // turned over onto the table first, then inserted as it then stands.
        if emu.holding() != Some(peg) && insertion_turns_over(emu, peg, &s, &-u, self.config.drop) {
            let (mut cmds, sim) = self.turn_onto_table(emu, peg, &tip_dir, &-u)?;
            let now = (*sim.pose(peg).ok_or(PlanFailure::UnknownPiece(peg))? * s.axis).rotation * Vector3::z();
            if super::grasp::needs_side_turn(&now, &-u) {
                return Err(PlanFailure::NotAchieved { fluent: format!("{pname}'s {shaft} pointing down") });
            }
            let (c, end) = self.insert_through_at(&sim, peg, shaft, holes)?;
            cmds.extend(c);
            return Ok((cmds, end));
        }
        // Grasp points: the default one, then points on the shaft's axis just past its root by
        // the fingers' reach past the hotspot (from above) or half their width (from the
        // side), so that no finger reaches below the shaft's root when it is home.
        let g = &self.world.gripper;
        let mut ats = vec![None];
        for e in [g.finger.length - g.tcp, g.finger.width / 2.0] {
            if let Some(at) = past_root(emu, peg, &s, e + self.config.drop / 2.0) {
                ats.push(Some(at));
            }
        }
        let mut first_err = None;
        for at in ats {
            match self.insert_grasped(emu, peg, shaft, &s, &frames, &tip_dir, &u, at, None, &pname) {
                Ok(c) => return Ok(c),
                Err(e) => {
                    first_err.get_or_insert(e);
                }
            }
        }
        // Beside another piece the release may be refused (a finger opening into it): a peg
        // that need not turn is grasped closing along another horizontal axis.
        if tip_dir.cross(&-u).norm() < 1e-6 && tip_dir.dot(&-u) > 0.0 && self.config.yaw_step_deg > 0.0 {
            let n = (180.0 / self.config.yaw_step_deg).ceil() as usize;
            for i in 1..n {
                let y = (i as f64 * self.config.yaw_step_deg).to_radians();
                let k = Vector3::new(y.cos(), y.sin(), 0.0);
                if let Ok(c) = self.insert_grasped(emu, peg, shaft, &s, &frames, &tip_dir, &u, None, Some(k), &pname) {
                    return Ok(c);
                }
            }
        }
        Err(first_err.unwrap_or(PlanFailure::NoGraspPoint { piece: pname }))
    }

    /// Pick `p`, turn it taking its direction `from` onto `to` ([`Operators::pick_turned`]) and
    /// put it down on the table at the nearest free spot.
    fn turn_onto_table(&self, emu: &Emulator, p: PieceId, from: &Vector3<f64>, to: &Vector3<f64>) -> Result<Run, PlanFailure> {
        self.pick_turned_then(emu, p, from, to, None, |mut cmds, sim, pending| {
            let cur = *sim.pose(p).ok_or(PlanFailure::UnknownPiece(p))?;
            let (c, end) = self.place_somewhere_run(&sim, p, pending * cur.rotation, &[])?;
            cmds.extend(c);
            Ok((cmds, end))
        })
    }

    /// [`Operators::insert_through`] with the peg grasped at `at` (default grasp point),
    /// closing along `prefer` first when given (a peg already pointing down the axis).
    #[allow(clippy::too_many_arguments)]
    fn insert_grasped(
        &self,
        emu: &Emulator,
        peg: PieceId,
        shaft: &str,
        s: &crate::solid::Shaft,
        frames: &[(PieceId, Hole, Pose)],
        tip_dir: &Vector3<f64>,
        u: &Vector3<f64>,
        at: Option<Point3<f64>>,
        prefer: Option<Vector3<f64>>,
        pname: &str,
    ) -> Result<Run, PlanFailure> {
        let (Some(first), Some(last)) = (frames.first(), frames.last()) else {
            return Err(PlanFailure::NoGraspPoint { piece: pname.to_string() });
        };
        let u = *u;
        let (mut cmds, sim, pending) = match prefer {
            // a peg that need not turn, closing along `k` first
            Some(k) => {
                let (c, sim) = self.pick_at(emu, peg, Some(&k), at)?;
                (c, sim, UnitQuaternion::rotation_between(tip_dir, &-u).unwrap_or_else(UnitQuaternion::identity))
            }
            None => self.pick_turned(emu, peg, tip_dir, &-u, at)?,
        };
        let rot = pending * sim.pose(peg).ok_or(PlanFailure::UnknownPiece(peg))?.rotation;
        let rot = align_about_axis(s, &rot, frames, &u).ok_or_else(|| PlanFailure::NotAligned {
            holes: frames.iter().map(|(q, h, _)| format!("{}.{}", emu.name(*q), h.name)).collect(),
        })? * rot;
        let model = emu.model();
        let a0 = first.2.translation.vector;
        let top = frames
            .iter()
            .filter_map(|(q, _, _)| extent_piece_dir(model, *q, emu.pose(*q)?, &u))
            .fold(a0.dot(&u), f64::max);
        let tip = a0 + u * (top - a0.dot(&u) + self.config.approach);
        let target = Pose::from_parts(Translation3::from(tip - rot * s.axis.translation.vector), rot);
        let floor = last.2.translation.vector - u * last.1.depth;
        let needed = (tip - floor).dot(&u);
        let hotspot = target * sim.pose(peg).ok_or(PlanFailure::UnknownPiece(peg))?.inverse() * sim.hotspot();
        let moves = [
            Command::MoveTo(hotspot),
            Command::Translate { dir: Unit::new_normalize(-u), distance: needed },
            Command::Open,
        ];
        let mut run = sim.clone();
        run_commands(&mut run, &moves[..1], None)?;
        let report = run.step(&moves[1]);
        if let Outcome::StoppedAtContact { travelled, blocker, .. } = &report.outcome {
            // The guarded move ends backed off by the contact tolerance from what it touches.
            if needed - travelled > 2.0 * self.world.tolerances.contact {
                let clearance = match blocker {
                    Blocker::Piece { id, .. } => frames.iter().find(|f| f.0 == *id).map(|f| clearance_shaft_hole(s, &f.1)),
                    Blocker::Table => None,
                };
                return Err(PlanFailure::InsertionStopped {
                    peg: pname.to_string(),
                    shaft: shaft.to_string(),
                    blocker: blocker.to_string(),
                    travelled: *travelled,
                    needed,
                    clearance,
                });
            }
        }
        let picked = cmds.len();
        if !matches!(report.outcome, Outcome::Done | Outcome::StoppedAtContact { .. }) {
            return Err(PlanFailure::Failed { index: picked + 2, command: super::command_text(&moves[1]), outcome: report.to_string() });
        }
        cmds.extend(moves);
        // the guarded translate has run on `run`: the open remains
        let end = run_rest(run, &cmds, picked + 2, None)?;
        let names: Vec<[&str; 4]> = frames.iter().map(|(q, h, _)| [pname, shaft, end.name(*q), h.name.as_str()]).collect();
        let fluents: Vec<(&str, &[&str])> = names.iter().map(|n| ("inserted", &n[..])).collect();
        require(&end, &fluents)?;
        Ok((cmds, end))
    }

    /// The pieces but `p` resting on `q` that are in the way of `p` put down with its hole
    /// `hp` on the axis of `q`'s hole `qh` (opening at `fq`): nearer that axis in plan view
    /// than the hole's radius or the radius `p` takes about its own hole's axis (the measures
    /// `gap` and `reach` the fluent `room(q, h, p, g)` of causality.robbie is defined by).
    fn in_way(&self, emu: &Emulator, p: PieceId, hp: &str, q: PieceId, qh: &Hole, fq: &Pose) -> Vec<String> {
        let model = emu.model();
        let reach = model.piece(p).and_then(|m| m.hole(hp)).and_then(|h| model.plan_reach_piece_axis(p, &h.axis)).unwrap_or(0.0);
        let room = reach.max(qh.radius);
        let (x, y) = (fq.translation.x, fq.translation.y);
        (0..emu.poses().len() as u32)
            .map(PieceId)
            .filter(|&o| o != p && o != q && Some(o) != emu.holding())
            .filter(|&o| model.support_piece_pieces(o, emu.poses()).contains(&Obstacle::Piece(q)))
            .filter(|&o| emu.pose(o).and_then(|pose| model.plan_gap_piece_point(o, pose, x, y)).is_some_and(|d| d < room))
            .map(|o| emu.name(o).to_string())
            .collect()
    }

    /// Hole `name` of piece `q`.
    fn hole(&self, emu: &Emulator, q: PieceId, name: &str) -> Result<Hole, PlanFailure> {
        emu.model().piece(q).and_then(|m| m.hole(name)).cloned().ok_or_else(|| PlanFailure::UnknownFeature {
            piece: emu.name(q).to_string(),
            feature: name.to_string(),
        })
    }

}
