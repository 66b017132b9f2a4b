//! The grasp from above: a hotspot point inside the piece's solid (the centre of a one-cell
//! piece, else the middle of its top-most part) and a horizontal closing axis along which the
//! piece fits the opening; `pick` = (Open,) MoveTo(grasp), Close, verified.

use nalgebra::{Point3, Translation3, Unit, UnitQuaternion, Vector3};

use super::space::{footprint_piece, top_piece};
use super::{run_commands, Operators, PlanFailure};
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

impl Operators<'_> {
    /// Grasp piece `p` from above: `MoveTo(grasp pose), Close`, with an `Open` first when the
    /// gripper is closed and empty (nothing when it already holds `p`). The closing axis is
    /// the narrowest horizontal direction through the grasp point (first of the tried angles
    /// on ties). Fails when something rests on `p`, when it is wider than the opening in every
    /// tried direction, or when the gripper holds another piece.
    pub fn pick(&self, emu: &Emulator, p: PieceId) -> Result<Vec<Command>, PlanFailure> {
        self.pick_closing(emu, p, None)
    }

    /// [`Operators::pick`] preferring the horizontal closing axis `prefer` (a turn axis), when
    /// the piece fits the opening along it.
    pub(crate) fn pick_closing(
        &self,
        emu: &Emulator,
        p: PieceId,
        prefer: Option<&Vector3<f64>>,
    ) -> Result<Vec<Command>, PlanFailure> {
        let name = self.name(emu, p)?;
        match emu.holding() {
            Some(h) if h == p => return Ok(Vec::new()),
            Some(h) => return Err(PlanFailure::HoldingOther { held: emu.name(h).to_string(), wanted: name }),
            None => {}
        }
        let by = self.resting_on(emu, p);
        if !by.is_empty() {
            return Err(PlanFailure::Covered { piece: name, by });
        }
        let g = self.grasp_point(emu, p).ok_or_else(|| PlanFailure::NoGraspPoint { piece: name.clone() })?;
        let yaw = self.closing_yaw(emu, p, &g, prefer)?;
        let mut cmds = Vec::new();
        if !emu.is_open() {
            cmds.push(Command::Open);
        }
        cmds.push(Command::MoveTo(grasp_from_above(&g, yaw)));
        cmds.push(Command::Close);
        let mut sim = emu.clone();
        run_commands(&mut sim, &cmds, None)?;
        if sim.holding() != Some(p) {
            return Err(PlanFailure::NotAchieved { fluent: format!("holding({name})") });
        }
        Ok(cmds)
    }

    /// The names of the unheld pieces resting on `p`.
    pub(crate) fn resting_on(&self, emu: &Emulator, p: PieceId) -> Vec<String> {
        let model = emu.model();
        (0..emu.poses().len() as u32)
            .map(PieceId)
            .filter(|&q| q != p && Some(q) != emu.holding())
            .filter(|&q| model.support_piece_pieces(q, emu.poses()).contains(&Obstacle::Piece(p)))
            .map(|q| emu.name(q).to_string())
            .collect()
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

    /// The closing angle (radians from world +X): `prefer` when the piece fits along it, else
    /// the narrowest of the angles 0, step, 2 step, ... below 180 degrees.
    fn closing_yaw(&self, emu: &Emulator, p: PieceId, g: &Point3<f64>, prefer: Option<&Vector3<f64>>) -> Result<f64, PlanFailure> {
        let model = emu.model();
        let pose = emu.pose(p).ok_or(PlanFailure::UnknownPiece(p))?;
        let max = self.world.gripper.max_opening;
        let width = |yaw: f64| {
            let d = Unit::new_normalize(Vector3::new(yaw.cos(), yaw.sin(), 0.0));
            model.width_piece_line(p, pose, g, &d).unwrap_or(f64::INFINITY)
        };
        if let Some(v) = prefer {
            if v.x.hypot(v.y) > WIDTH_TIE {
                let yaw = v.y.atan2(v.x).rem_euclid(std::f64::consts::PI);
                if width(yaw) <= max {
                    return Ok(yaw);
                }
            }
        }
        let step = self.config.yaw_step_deg;
        let n = if step > 0.0 && step.is_finite() { (180.0 / step).ceil() as usize } else { 1 };
        let widths: Vec<(f64, f64)> = (0..n).map(|k| (k as f64 * step).to_radians()).map(|y| (y, width(y))).collect();
        let narrowest = widths.iter().map(|w| w.1).fold(f64::INFINITY, f64::min);
        if narrowest > max {
            return Err(PlanFailure::TooWide { piece: emu.name(p).to_string(), narrowest, max_opening: max });
        }
        Ok(widths.iter().find(|w| w.1 <= narrowest + WIDTH_TIE).map(|w| w.0).unwrap_or(0.0))
    }
}
