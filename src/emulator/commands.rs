//! The five gripper primitives and settling, as the emulator's module doc describes them.

use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};

use super::{Emulator, Fall, Outcome};
use crate::solid::{Holes, Obstacle};
use crate::world::{Command, PieceId, Pose};

fn finite_pose(p: &Pose) -> bool {
    p.translation.vector.iter().chain(p.rotation.coords.iter()).all(|x| x.is_finite())
}

fn finite_dir(d: &Unit<Vector3<f64>>) -> bool {
    d.iter().all(|x| x.is_finite()) && (d.norm() - 1.0).abs() < 1e-6
}

fn refused(reason: impl Into<String>) -> Outcome {
    Outcome::Refused { reason: reason.into() }
}

impl Emulator {
    pub(super) fn execute(&mut self, cmd: &Command) -> Outcome {
        match cmd {
            Command::Open => {
                self.open = true;
                self.held = None;
                Outcome::Done
            }
            Command::Close => self.close(),
            Command::MoveTo(target) => self.move_to(target),
            Command::Translate { dir, distance } => self.translate(dir, *distance),
            Command::Rotate { axis, degrees } => self.rotate(axis, *degrees),
        }
    }

    fn close(&mut self) -> Outcome {
        if !self.open {
            return refused("the gripper is already closed");
        }
        self.open = false;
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
        let Some((p, _)) = best else {
            return Outcome::ClosedOnNothing {
                reason: format!(
                    "no piece at the hotspot ({:.3}, {:.3}, {:.3})",
                    at.x, at.y, at.z
                ),
            };
        };
        let Some(pose) = self.poses.get(p.index()).copied() else {
            return Outcome::ClosedOnNothing { reason: String::from("unknown piece") };
        };
        let closing = Unit::new_normalize(self.hotspot.rotation * Vector3::x());
        let width = self.model.width_piece_line(p, &pose, &at, &closing);
        match width {
            Some(w) if w <= self.max_opening => {
                self.held = Some((p, self.hotspot.inv_mul(&pose)));
                Outcome::Done
            }
            Some(w) => Outcome::ClosedOnNothing {
                reason: format!(
                    "piece {} is {w:.3} mm wide along the closing axis, more than the {:.3} mm opening",
                    self.name(p),
                    self.max_opening
                ),
            },
            None => Outcome::ClosedOnNothing {
                reason: format!("the closing axis misses piece {}", self.name(p)),
            },
        }
    }

    fn move_to(&mut self, target: &Pose) -> Outcome {
        if !finite_pose(target) {
            return refused("the target pose is not finite");
        }
        if let Some((p, offset)) = self.held {
            let new = target * offset;
            if let Some(why) = self.collision(p, &new, Holes::Filled) {
                return refused(format!("{} would end {why}", self.name(p)));
            }
            self.set_pose(p, new);
        }
        self.hotspot = *target;
        Outcome::Done
    }

    fn translate(&mut self, dir: &Unit<Vector3<f64>>, distance: f64) -> Outcome {
        if !finite_dir(dir) || !distance.is_finite() {
            return refused("the direction or distance is not finite");
        }
        if distance < 0.0 {
            return refused("the distance is negative");
        }
        let Some((p, _)) = self.held else {
            self.hotspot = Translation3::from(dir.into_inner() * distance) * self.hotspot;
            return Outcome::Done;
        };
        let sweep = self.model.sweep_piece_pieces(p, &self.poses, dir, distance);
        let step = Translation3::from(dir.into_inner() * sweep.travelled);
        self.hotspot = step * self.hotspot;
        if let Some(pose) = self.poses.get(p.index()).copied() {
            self.set_pose(p, step * pose);
        }
        match sweep.blocker {
            None => Outcome::Done,
            Some(o) => Outcome::StoppedAtContact {
                travelled: sweep.travelled,
                requested: distance,
                blocker: self.blocker(o),
            },
        }
    }

    fn rotate(&mut self, axis: &Unit<Vector3<f64>>, degrees: f64) -> Outcome {
        if !finite_dir(axis) || !degrees.is_finite() {
            return refused("the axis or angle is not finite");
        }
        let turn = Isometry3::rotation_wrt_point(
            UnitQuaternion::from_axis_angle(axis, degrees.to_radians()),
            Point3::from(self.hotspot.translation.vector),
        );
        if let Some((p, _)) = self.held {
            let Some(pose) = self.poses.get(p.index()).copied() else { return refused("unknown piece") };
            let new = turn * pose;
            if let Some(why) = self.collision(p, &new, Holes::Honoured) {
                return refused(format!("{} would end {why}", self.name(p)));
            }
            self.set_pose(p, new);
        }
        self.hotspot = turn * self.hotspot;
        Outcome::Done
    }

    /// Why piece `p` at `pose` would be in collision, if it would.
    fn collision(&self, p: PieceId, pose: &Pose, holes: Holes) -> Option<String> {
        if self.model.interpenetrate_piece_table(p, pose) {
            return Some(String::from("below the table"));
        }
        let hole_note = match holes {
            Holes::Filled => " (holes filled)",
            Holes::Honoured => "",
        };
        self.poses.iter().enumerate().find_map(|(i, qpose)| {
            let q = PieceId(i as u32);
            (q != p && self.model.interpenetrate_piece_piece(p, pose, q, qpose, holes))
                .then(|| format!("interpenetrating {}{hole_note}", self.name(q)))
        })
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
        for (p, _) in order {
            if !self.model.support_piece_pieces(p, &self.poses).is_empty() {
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
            let onto = self.blocker(sweep.blocker.unwrap_or(Obstacle::Table));
            fallen.push(Fall {
                piece: p,
                name: self.name(p).to_string(),
                distance: sweep.travelled,
                onto,
            });
        }
        fallen
    }
}
