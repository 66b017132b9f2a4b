//! The emulator as it was before the gripper became a solid (commit 8053d01's
//! `src/emulator/commands.rs`, trimmed to what a command costs): a point hotspot, no gripper
//! body, no carried set, no stability, settling by `support_piece_pieces` of every piece
//! after every command. Kept here, over the solid model's public queries, only to time the
//! new emulator against it in one run.

use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};
use robbie::{Command, Holes, Model, PieceId, Pose, World};

#[derive(Clone)]
pub struct OldEmulator {
    model: Model,
    poses: Vec<Pose>,
    hotspot: Pose,
    open: bool,
    max_opening: f64,
    held: Option<(PieceId, Pose)>,
}

/// Whether the command did what it asked (a guarded stop counts).
pub type Ok = bool;

impl OldEmulator {
    pub fn new(world: &World) -> OldEmulator {
        OldEmulator {
            model: Model::build(world).unwrap(),
            poses: world.placements.clone(),
            hotspot: world.start.hotspot,
            open: world.start.open,
            max_opening: world.gripper.max_opening,
            held: None,
        }
    }

    pub fn step(&mut self, cmd: &Command) -> Ok {
        let ok = match cmd {
            Command::Open => {
                self.open = true;
                self.held = None;
                true
            }
            Command::Close => self.close(),
            Command::MoveTo(t) => self.move_to(t),
            Command::Translate { dir, distance } => self.translate(dir, *distance),
            Command::Rotate { axis, degrees } => self.rotate(axis, *degrees),
        };
        self.settle();
        ok
    }

    fn close(&mut self) -> Ok {
        if !self.open {
            return false;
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
        let Some((p, _)) = best else { return true };
        let pose = self.poses[p.index()];
        let closing = Unit::new_normalize(self.hotspot.rotation * Vector3::x());
        if self.model.width_piece_line(p, &pose, &at, &closing).is_some_and(|w| w <= self.max_opening) {
            self.held = Some((p, self.hotspot.inv_mul(&pose)));
        }
        true
    }

    fn collides(&self, p: PieceId, pose: &Pose, holes: Holes) -> bool {
        self.model.interpenetrate_piece_table(p, pose)
            || self.poses.iter().enumerate().any(|(i, q)| i != p.index() && self.model.interpenetrate_piece_piece(p, pose, PieceId(i as u32), q, holes))
    }

    fn move_to(&mut self, target: &Pose) -> Ok {
        if let Some((p, offset)) = self.held {
            let new = target * offset;
            if self.collides(p, &new, Holes::Filled) {
                return false;
            }
            self.poses[p.index()] = new;
        }
        self.hotspot = *target;
        true
    }

    fn translate(&mut self, dir: &Unit<Vector3<f64>>, distance: f64) -> Ok {
        let Some((p, _)) = self.held else {
            self.hotspot = Translation3::from(dir.into_inner() * distance) * self.hotspot;
            return true;
        };
        let sweep = self.model.sweep_piece_pieces(p, &self.poses, dir, distance);
        let step = Translation3::from(dir.into_inner() * sweep.travelled);
        self.hotspot = step * self.hotspot;
        self.poses[p.index()] = step * self.poses[p.index()];
        true
    }

    fn rotate(&mut self, axis: &Unit<Vector3<f64>>, degrees: f64) -> Ok {
        let turn = Isometry3::rotation_wrt_point(UnitQuaternion::from_axis_angle(axis, degrees.to_radians()), Point3::from(self.hotspot.translation.vector));
        if let Some((p, _)) = self.held {
            let new = turn * self.poses[p.index()];
            if self.collides(p, &new, Holes::Honoured) {
                return false;
            }
            self.poses[p.index()] = new;
        }
        self.hotspot = turn * self.hotspot;
        true
    }

    fn settle(&mut self) {
        let held = self.held.map(|h| h.0);
        let mut order: Vec<(PieceId, f64)> = (0..self.poses.len())
            .map(|i| PieceId(i as u32))
            .filter(|p| Some(*p) != held)
            .filter_map(|p| Some((p, self.model.lowest_point_piece(p, &self.poses[p.index()])?)))
            .collect();
        order.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        for (p, _) in order {
            if !self.model.support_piece_pieces(p, &self.poses).is_empty() {
                continue;
            }
            let pose = self.poses[p.index()];
            let Some(height) = self.model.lowest_point_piece(p, &pose) else { continue };
            if height <= 0.0 {
                continue;
            }
            let down = Unit::new_unchecked(-Vector3::z());
            let sweep = self.model.sweep_piece_pieces(p, &self.poses, &down, height);
            self.poses[p.index()] = Translation3::new(0.0, 0.0, -sweep.travelled) * pose;
        }
    }
}
