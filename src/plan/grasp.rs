//! The grasp from above: a hotspot point inside the piece's solid (the centre of a one-cell
//! piece, else the middle of its top-most part) and a horizontal closing axis along which the
//! piece fits the opening; `pick` = (Open,) MoveTo(grasp), Close, verified.

use nalgebra::{Point3, Translation3, Unit, UnitQuaternion, Vector3};

use super::space::turn_between;

use super::space::{footprint_piece, top_piece};
use super::{run_commands, run_rest, Operators, PlanFailure, Run};
use crate::emulator::Emulator;
use crate::solid::{facing_frame, Facing, Obstacle};
use crate::world::{Command, PieceId, Pose};

/// Widths within this of the narrowest count as equally narrow (mm), so that float noise
/// between symmetric directions does not pick an odd angle.
const WIDTH_TIE: f64 = 1e-6;

/// The hotspot pose approaching straight down at `g` with the closing axis at `yaw` (radians)
/// from world +X: `rot(z, yaw) * rot(x, 180)`.
pub(crate) fn grasp_from_above(g: &Point3<f64>, yaw: f64) -> Pose {
    let r = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw)
        * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    Pose::from_parts(Translation3::from(g.coords), r)
}

/// Whether turning direction `from` onto `to` takes more than a quarter turn: a side grasp, a
/// lift and a `Rotate` about the approach (a smaller turn rides on a transfer's `MoveTo`).
pub(crate) fn needs_side_turn(from: &Vector3<f64>, to: &Vector3<f64>) -> bool {
    from.angle(to) > std::f64::consts::FRAC_PI_2 + 1e-9
}

impl Operators<'_> {
    /// Grasp piece `p` from above: `MoveTo(grasp pose), Close`, with an `Open` first when the
    /// gripper is closed and empty (nothing when it already holds `p`). The closing axes are
    /// tried narrowest first (first of the tried angles on ties), each verified in the
    /// emulator (the gripper's body must fit and the grasp must hold); the first that holds
    /// is taken. Fails when something rests on `p`, when it is wider than the opening in
    /// every tried direction, when no grasp holds, or when the gripper holds another piece.
    pub fn pick(&self, emu: &Emulator, p: PieceId) -> Result<Vec<Command>, PlanFailure> {
        self.pick_at(emu, p, None, None).map(|r| r.0)
    }

    /// [`Operators::pick`], with the emulator after its commands.
    pub(crate) fn pick_run(&self, emu: &Emulator, p: PieceId) -> Result<Run, PlanFailure> {
        self.pick_at(emu, p, None, None)
    }

    /// Checks shared by every pick: `Some(empty)` when `p` is already held.
    fn pick_ready(&self, emu: &Emulator, p: PieceId) -> Result<Option<Vec<Command>>, PlanFailure> {
        let name = self.name(emu, p)?;
        match emu.holding() {
            Some(h) if h == p => return Ok(Some(Vec::new())),
            Some(h) => return Err(PlanFailure::HoldingOther { held: emu.name(h).to_string(), wanted: name }),
            None => {}
        }
        let by = self.resting_on(emu, p);
        if !by.is_empty() {
            return Err(PlanFailure::Covered { piece: name, by });
        }
        Ok(None)
    }

    /// Run `[Open,] MoveTo(hotspot), Close`; the commands when the gripper then holds `p`.
    fn try_grasp(&self, emu: &Emulator, p: PieceId, hotspot: Pose) -> Result<Run, PlanFailure> {
        let mut cmds = Vec::new();
        if !emu.is_open() {
            cmds.push(Command::Open);
        }
        cmds.push(Command::MoveTo(hotspot));
        cmds.push(Command::Close);
        let mut sim = emu.clone();
        run_commands(&mut sim, &cmds, None)?;
        if sim.holding() != Some(p) {
            return Err(PlanFailure::NotAchieved { fluent: format!("holding({})", emu.name(p)) });
        }
        Ok((cmds, sim))
    }

    /// [`Operators::pick`] preferring the horizontal closing axis `prefer` (a turn axis, when
    /// the piece fits the opening along it), at the grasp point `at` (default
    /// [`Operators::grasp_point`]); with the emulator after the commands.
    pub(crate) fn pick_at(
        &self,
        emu: &Emulator,
        p: PieceId,
        prefer: Option<&Vector3<f64>>,
        at: Option<Point3<f64>>,
    ) -> Result<Run, PlanFailure> {
        if let Some(done) = self.pick_ready(emu, p)? {
            return Ok((done, emu.clone()));
        }
        let (name, g) = self.named_grasp_point(emu, p, at)?;
        let g = if at.is_none() { self.tips_above_table(emu, p, g) } else { g };
        let mut first_err = None;
        for yaw in self.closing_yaws(emu, p, &g, prefer)? {
            match self.try_grasp(emu, p, grasp_from_above(&g, yaw)) {
                Ok(c) => return Ok(c),
                Err(e) => {
                    first_err.get_or_insert(e);
                }
            }
        }
        Err(first_err.unwrap_or(PlanFailure::NotAchieved { fluent: format!("holding({name})") }))
    }

    /// `g` raised, when the fingertips (reaching `length - tcp` past the hotspot) would end in
    /// the table below it, until they clear it by twice the contact tolerance, if the raised
    /// point is still inside `p`: a piece thinner than the tips' reach is grasped above its
    /// middle (the emulator still checks that each pad touches it enough).
    fn tips_above_table(&self, emu: &Emulator, p: PieceId, g: Point3<f64>) -> Point3<f64> {
        let gr = &self.world.gripper;
        let clear = (gr.finger.length - gr.tcp).max(0.0) + 2.0 * emu.model().tolerances().contact.max(0.0);
        if g.z >= clear {
            return g;
        }
        let up = Point3::new(g.x, g.y, clear);
        match emu.pose(p) {
            Some(pose) if emu.model().contains_piece_point(p, pose, &up) => up,
            _ => g,
        }
    }

    /// The piece's name and where to grasp it: `at`, or [`Operators::grasp_point`].
    fn named_grasp_point(&self, emu: &Emulator, p: PieceId, at: Option<Point3<f64>>) -> Result<(String, Point3<f64>), PlanFailure> {
        let name = self.name(emu, p)?;
        let g = match at {
            Some(g) => g,
            None => self.grasp_point(emu, p).ok_or_else(|| PlanFailure::NoGraspPoint { piece: name.clone() })?,
        };
        Ok((name, g))
    }

    /// Grasp `p` from the side: the approach horizontal along `k` (either way), closing along
    /// the horizontal `k x z`, the hotspot at the grasp point `at` (default
    /// [`Operators::grasp_point`]). Verified like [`Operators::pick`].
    pub(crate) fn pick_side(&self, emu: &Emulator, p: PieceId, k: &Vector3<f64>, at: Option<Point3<f64>>) -> Result<Run, PlanFailure> {
        if let Some(done) = self.pick_ready(emu, p)? {
            return Ok((done, emu.clone()));
        }
        let (name, g) = self.named_grasp_point(emu, p, at)?;
        let k = Vector3::new(k.x, k.y, 0.0);
        if k.norm() < WIDTH_TIE {
            return Err(PlanFailure::NoGraspPoint { piece: name });
        }
        let k = k.normalize();
        let mut first_err = None;
        for a in [k, -k] {
            let c = a.cross(&Vector3::z()).normalize();
            let r = nalgebra::Rotation3::from_basis_unchecked(&[c, a.cross(&c), a]);
            let hotspot = Pose::from_parts(Translation3::from(g.coords), UnitQuaternion::from_rotation_matrix(&r));
            match self.try_grasp(emu, p, hotspot) {
                Ok(cmds) => return Ok(cmds),
                Err(e) => {
                    first_err.get_or_insert(e);
                }
            }
        }
        Err(first_err.unwrap_or(PlanFailure::NotAchieved { fluent: format!("holding({name})") }))
    }

    /// Pick `p` so that it can be turned taking its direction `from` onto `to`: when the turn
    /// is about a horizontal axis by at most a quarter turn, a grasp from above closing along
    /// that axis, the turn left to the transfer's `MoveTo` (returned as pending); otherwise a
    /// side grasp approaching along a horizontal turn axis, a lift that clears the table for
    /// everything the turn sweeps, and a `Rotate` about the approach (nothing pending). The
    /// commands, the emulator after them and the pending turn.
    pub(crate) fn pick_turned(
        &self,
        emu: &Emulator,
        p: PieceId,
        from: &Vector3<f64>,
        to: &Vector3<f64>,
        at: Option<Point3<f64>>,
    ) -> Result<(Vec<Command>, Emulator, UnitQuaternion<f64>), PlanFailure> {
        self.pick_turned_then(emu, p, from, to, at, |cmds, sim, pending| Ok((cmds, sim, pending)))
    }

    /// [`Operators::pick_turned`], each grasp it can make the turn with handed to `then` (what
    /// follows: the put-down) until one goes through. For a quarter turn these are the grasp
    /// from above closing along the turn axis (its approach ends horizontal, the fingers beside
    /// the piece) and then the grasp from the side approaching along the horizontal that the
    /// turn takes straight down (its approach ends from above, the fingers clear of what the
    /// piece is put on: a disc on its edge laid flat on a block wider than it); past a quarter
    /// turn, or when neither can be picked, the side grasp and roll. The first failure when
    /// none goes through.
    pub(crate) fn pick_turned_then<T>(
        &self,
        emu: &Emulator,
        p: PieceId,
        from: &Vector3<f64>,
        to: &Vector3<f64>,
        at: Option<Point3<f64>>,
        mut then: impl FnMut(Vec<Command>, Emulator, UnitQuaternion<f64>) -> Result<T, PlanFailure>,
    ) -> Result<T, PlanFailure> {
        let turn = UnitQuaternion::rotation_between(from, to);
        let angle = turn.map(|t| t.angle()).unwrap_or(std::f64::consts::PI);
        if angle < 1e-9 || emu.holding() == Some(p) {
            let (cmds, sim) = self.pick_at(emu, p, None, at)?;
            let pending = turn_between(from, to, &Unit::new_normalize(sim.hotspot().rotation * Vector3::x()));
            return then(cmds, sim, pending);
        }
        let mut first_err = None;
        if let Some(t) = turn.filter(|_| angle <= std::f64::consts::FRAC_PI_2 + 1e-9) {
            if let Some(axis) = t.axis() {
                // the turn rides on the transfer's MoveTo: about the closing axis, never ending
                // with the approach pointing up
                let folds = |sim: &Emulator| {
                    let x = sim.hotspot().rotation * Vector3::x();
                    x.cross(&axis).norm() < 1e-6 && !crate::emulator::approach_up(&(t * sim.hotspot()))
                };
                let down = t.inverse() * -Vector3::z();
                let mut picked = false;
                for side in [false, true] {
                    let grasp = if side {
                        if down.z.abs() > 1e-6 {
                            continue;
                        }
                        self.pick_side(emu, p, &down, at)
                    } else {
                        self.pick_at(emu, p, Some(&axis.into_inner()), at)
                    };
                    match grasp {
                        Ok((cmds, sim)) if folds(&sim) => {
                            picked = true;
                            match then(cmds, sim, t) {
                                Ok(v) => return Ok(v),
                                Err(e) => {
                                    first_err.get_or_insert(e);
                                }
                            }
                        }
                        Ok(_) => {}
                        Err(e) => {
                            first_err.get_or_insert(e);
                        }
                    }
                }
                if picked {
                    return Err(first_err.unwrap_or(PlanFailure::NoGraspPoint { piece: self.name(emu, p)? }));
                }
            }
        }
        // Side grasp and roll about the approach.
        let axes: Vec<Vector3<f64>> = match turn.and_then(|t| t.axis()) {
            Some(a) => vec![a.into_inner()],
            None => {
                let n = if self.config.yaw_step_deg > 0.0 { (180.0 / self.config.yaw_step_deg).ceil() as usize } else { 1 };
                (0..n).map(|i| (i as f64 * self.config.yaw_step_deg).to_radians()).map(|y| Vector3::new(y.cos(), y.sin(), 0.0)).collect()
            }
        };
        for k in axes {
            let (mut cmds, sim) = match self.pick_side(emu, p, &k, at) {
                Ok(r) => r,
                Err(e) => {
                    first_err.get_or_insert(e);
                    continue;
                }
            };
            let q = UnitQuaternion::rotation_between(from, to)
                .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Unit::new_normalize(k), std::f64::consts::PI));
            let (axis, ang) = q.axis_angle().map(|(a, g)| (a, g)).unwrap_or((Unit::new_normalize(k), 0.0));
            let lift = self.roll_lift(&sim, p, &axis);
            let picked = cmds.len();
            if lift > 0.0 {
                cmds.push(Command::Translate { dir: Vector3::z_axis(), distance: lift });
            }
            cmds.push(Command::Rotate { axis, degrees: ang.to_degrees() });
            match run_rest(sim, &cmds, picked, None).and_then(|sim| then(cmds, sim, UnitQuaternion::identity())) {
                Ok(v) => return Ok(v),
                Err(e) => {
                    first_err.get_or_insert(e);
                }
            }
        }
        Err(first_err.unwrap_or(PlanFailure::NoGraspPoint { piece: self.name(emu, p)? }))
    }

    /// How far to lift before turning about `axis` through the hotspot so that nothing the
    /// turn sweeps (gripper and held piece) comes within `drop` of the table.
    fn roll_lift(&self, sim: &Emulator, p: PieceId, axis: &Unit<Vector3<f64>>) -> f64 {
        let h = sim.hotspot();
        let o = h.translation.vector;
        let mut pts: Vec<Point3<f64>> = Vec::new();
        for part in crate::solid::gripper_parts(sim.gripper(), sim.jaws()) {
            pts.extend(crate::solid::hull_points_prim(&part.shape, &(h * part.pose)));
        }
        if let Some(pose) = sim.pose(p) {
            pts.extend(sim.model().hull_points_piece(p, pose));
        }
        let r = pts
            .iter()
            .map(|x| {
                let d = x.coords - o;
                (d - axis.into_inner() * d.dot(axis)).norm()
            })
            .fold(0.0, f64::max);
        (r + self.config.drop - o.z).max(0.0)
    }

    /// The names of the unheld pieces resting on `p`.
    /// (Every piece's world box is made once for all of them.)
    pub(crate) fn resting_on(&self, emu: &Emulator, p: PieceId) -> Vec<String> {
        let model = emu.model();
        let boxes = model.aabb_pieces(emu.poses());
        (0..emu.poses().len() as u32)
            .map(PieceId)
            .filter(|&q| q != p && Some(q) != emu.holding())
            .filter(|&q| model.support_piece_pieces_boxed(q, emu.poses(), &boxes).contains(&Obstacle::Piece(p)))
            .map(|q| emu.name(q).to_string())
            .collect()
    }

    /// Which pieces (by index) have an unheld piece resting on them: `resting_on(emu, q)` is
    /// empty exactly where this is false, found with every piece's supports looked up once
    /// (not once per piece asked about).
    pub(crate) fn covered(&self, emu: &Emulator) -> Vec<bool> {
        let model = emu.model();
        let poses = emu.poses();
        let boxes = model.aabb_pieces(poses);
        let mut covered = vec![false; poses.len()];
        for r in (0..poses.len() as u32).map(PieceId).filter(|&r| Some(r) != emu.holding()) {
            for o in model.support_piece_pieces_boxed(r, poses, &boxes) {
                if let Obstacle::Piece(q) = o {
                    if let Some(c) = covered.get_mut(q.index()) {
                        *c = true;
                    }
                }
            }
        }
        covered
    }

    /// The grasp point: the centre of the bounding box of a one-cell piece; otherwise, below
    /// the centre of the highest upward-facing flat surface, the first depth maximum going
    /// down (the middle of the top-most part: a peg's head), or failing that the deepest point
    /// on the vertical through the bounding box's centre.
    fn grasp_point(&self, emu: &Emulator, p: PieceId) -> Option<Point3<f64>> {
        let model = emu.model();
        let pose = emu.pose(p)?;
        let fp = footprint_piece(model, p, pose)?;
        let (top, low) = (top_piece(model, p, pose)?, model.lowest_point_piece(p, pose)?);
        let (cx, cy) = ((fp.x_min + fp.x_max) / 2.0, (fp.y_min + fp.y_max) / 2.0);
        let pm = model.piece(p)?;
        if pm.cell_count() == 1 {
            let c = Point3::new(cx, cy, (top + low) / 2.0);
            return model.contains_piece_point(p, pose, &c).then_some(c);
        }
        let upper = pm
            .surfaces()
            .iter()
            .filter(|s| s.flat)
            .map(|s| pose * s.frame)
            .filter(|f| facing_frame(f, model.tolerances()) == Facing::Up)
            .max_by(|a, b| a.translation.z.total_cmp(&b.translation.z));
        if let Some(f) = upper {
            let t = f.translation.vector;
            if let Some(g) = self.descend(emu, p, t.x, t.y, t.z, low, true) {
                return Some(g);
            }
        }
        self.descend(emu, p, cx, cy, top, low, false)
    }

    /// Going down the vertical (x, y) from `top` to `low` in `grasp_step` steps, the middle of
    /// the first (or, unless `first`, the deepest) run of points of greatest depth inside `p`.
    #[allow(clippy::too_many_arguments)]
    fn descend(&self, emu: &Emulator, p: PieceId, x: f64, y: f64, top: f64, low: f64, first: bool) -> Option<Point3<f64>> {
        let pose = emu.pose(p)?;
        let step = self.config.grasp_step;
        if !(step > 0.0 && step.is_finite()) {
            return None;
        }
        let n = ((top - low) / step).floor() as usize;
        let mut best: Option<(f64, f64, f64)> = None; // (depth, first z, last z)
        for k in 0..=n {
            let z = top - k as f64 * step;
            let d = emu.model().depth_piece_point(p, pose, &Point3::new(x, y, z))?;
            match best {
                Some((bd, z0, _)) if (d - bd).abs() <= WIDTH_TIE => best = Some((bd, z0, z)),
                Some((bd, _, _)) if d > bd => best = Some((d, z, z)),
                None if d > 0.0 => best = Some((d, z, z)),
                Some((bd, _, _)) if first && d < bd => break,
                _ => {}
            }
        }
        best.filter(|b| b.0 > 0.0).map(|(_, z0, z1)| Point3::new(x, y, (z0 + z1) / 2.0))
    }

    /// The closing angles (radians from world +X) to try: `prefer` when the piece fits along
    /// it, then the angles 0, step, 2 step, ... below 180 degrees along which it fits, narrowest
    /// first (ties by angle).
    fn closing_yaws(&self, emu: &Emulator, p: PieceId, g: &Point3<f64>, prefer: Option<&Vector3<f64>>) -> Result<Vec<f64>, PlanFailure> {
        let model = emu.model();
        let pose = emu.pose(p).ok_or(PlanFailure::UnknownPiece(p))?;
        let max = self.world.gripper.max_opening;
        let width = |yaw: f64| {
            let d = Unit::new_normalize(Vector3::new(yaw.cos(), yaw.sin(), 0.0));
            model.width_piece_line(p, pose, g, &d).unwrap_or(f64::INFINITY)
        };
        let mut out = Vec::new();
        if let Some(v) = prefer {
            if v.x.hypot(v.y) > WIDTH_TIE {
                let yaw = v.y.atan2(v.x).rem_euclid(std::f64::consts::PI);
                if width(yaw) <= max {
                    out.push(yaw);
                }
            }
        }
        let step = self.config.yaw_step_deg;
        let n = if step > 0.0 && step.is_finite() { (180.0 / step).ceil() as usize } else { 1 };
        let mut widths: Vec<(f64, f64)> = (0..n).map(|k| (k as f64 * step).to_radians()).map(|y| (y, width(y))).collect();
        let narrowest = widths.iter().map(|w| w.1).fold(f64::INFINITY, f64::min);
        if narrowest > max && out.is_empty() {
            return Err(PlanFailure::TooWide { piece: emu.name(p).to_string(), narrowest, max_opening: max });
        }
        widths.retain(|w| w.1 <= max);
        // Narrowest first; widths equal to WIDTH_TIE keep the angle order.
        widths.sort_by(|a, b| (a.1 / WIDTH_TIE).round().total_cmp(&(b.1 / WIDTH_TIE).round()).then(a.0.total_cmp(&b.0)));
        out.extend(widths.into_iter().map(|w| w.0));
        Ok(out)
    }
}
