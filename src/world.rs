//! The domain model read from facts: pieces (CSG-lite solids), placements, gripper, commands, tolerances.
//!
//! These are plain typed values; `lang::interpret` builds them from parsed facts (with span
//! errors), the solid model and the emulator consume them. Lengths are millimetres, angles
//! degrees in text and radians nowhere outside `nalgebra` calls.

use nalgebra::{Isometry3, Unit, Vector3};

pub type Pose = Isometry3<f64>;

/// Typed handle of a piece: its index in [`World::pieces`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
pub struct PieceId(pub u32);

impl PieceId {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// Index of an observed or planned command, counted from 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
pub struct CommandIndex(pub u32);

impl std::fmt::Display for CommandIndex {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.0)
    }
}

/// A primitive solid in its own frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Primitive {
    /// `block(dx, dy, dz)`: a box with these side lengths, centred at the origin.
    Block { size: Vector3<f64> },
    /// `cylinder(r, h)`: radius r, height h, axis = local Z, centred at the origin
    /// (z from -h/2 to h/2).
    Cylinder { radius: f64, height: f64 },
    /// `prism(n, r, h)`: a regular n-sided prism (n from 3 to [`MAX_PRISM_SIDES`]) with its
    /// corners on a circle of radius r, height h, axis = local Z, centred at the origin; one
    /// side faces local +X (the sides' outward normals point at 0, 360/n, 2 * 360/n, ...
    /// degrees about Z, its corners halfway between).
    Prism { sides: u32, radius: f64, height: f64 },
}

/// The most sides a `prism(n, r, h)` may have (an input sanity bound; more is a cylinder).
pub const MAX_PRISM_SIDES: u32 = 64;

/// A CSG-lite solid tree, as written in facts.
#[derive(Clone, Debug, PartialEq)]
pub enum Solid {
    /// A primitive, optionally named (`named(shaft, cylinder(10, 45))`); names become
    /// feature and surface names.
    Primitive { prim: Primitive, name: Option<String> },
    /// `at(solid, pose)`: the solid moved by `pose` (pose of the child in the parent frame).
    Placed { solid: Box<Solid>, pose: Pose },
    /// `union(s1, ..., sn)`
    Union(Vec<Solid>),
    /// `difference(s, h1, ..., hn)`: s minus each h. Every `h` must be a primitive or a union of
    /// (placed) primitives.
    Difference { base: Box<Solid>, minus: Vec<Solid> },
}

/// A piece of the workspace: its name (a symbol of the facts language) and solid.
#[derive(Clone, Debug, PartialEq)]
pub struct PieceDef {
    pub name: String,
    pub solid: Solid,
}

/// The gripper of section 4.1: a parallel-jaw gripper whose hotspot frame sits between the
/// fingers, Z = approach direction (wrist to fingertips), X = closing direction, Y = Z x X.
/// Its body is a solid built from these sizes (`solid::gripper_parts`): two finger boxes
/// (thickness along X, width along Y, length along Z) whose inner faces are `opening / 2`
/// from the hotspot, a palm box behind them spanning the widest opening, and a wrist
/// cylinder behind the palm.
#[derive(Clone, Debug, PartialEq)]
pub struct GripperSpec {
    /// Widest piece (along the closing axis) the fingers can take.
    pub max_opening: f64,
    /// `gripper_finger(length, width, thickness)`.
    pub finger: FingerSpec,
    /// `gripper_tcp(d)`: the hotspot lies d mm from the palm along the fingers (d <= length;
    /// the fingertips reach `length - d` past it).
    pub tcp: f64,
    /// `gripper_palm(width, thickness)`: palm size along Y and along Z (along X it spans the
    /// widest opening and both fingers).
    pub palm_width: f64,
    pub palm_thickness: f64,
    /// `gripper_wrist(radius, length)`: the wrist (flange) cylinder behind the palm.
    pub wrist_radius: f64,
    pub wrist_length: f64,
    /// `gripper_friction(mu)`: Coulomb friction of the finger pads; a grasp holds when the
    /// closing line lies within atan(mu) of both contact normals.
    pub friction: f64,
    /// `gripper_min_contact(d)`: each pad must touch the piece over at least d mm, along or
    /// across the finger.
    pub min_contact: f64,
    /// `gripper_reach(r)`: the hotspot stays within r mm of the arm's base (the world origin,
    /// 0 mm above the table), if given.
    pub reach: Option<f64>,
}

/// A finger of the parallel-jaw gripper (mm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FingerSpec {
    pub length: f64,
    pub width: f64,
    pub thickness: f64,
}

/// The gripper's state at the start of an episode.
#[derive(Clone, Debug, PartialEq)]
pub struct GripperStart {
    pub hotspot: Pose,
    pub open: bool,
    /// `start_holding(PIECE)`: the gripper holds this piece at the start, on purpose (the
    /// start is then closed on it and the piece is exempt from the support checks).
    pub holding: Option<PieceId>,
}

/// One of the five gripper primitives. Directions are unit vectors in the world frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    /// `open`
    Open,
    /// `close`
    Close,
    /// `rotate([ax, ay, az], degrees)`: turn about the axis through the hotspot with this
    /// world direction (right-hand rule).
    Rotate { axis: Unit<Vector3<f64>>, degrees: f64 },
    /// `translate([dx, dy, dz], distance)`: a straight guarded motion of the hotspot.
    Translate { dir: Unit<Vector3<f64>>, distance: f64 },
    /// `move_to(pose)`: the hotspot goes to `pose` along an unspecified path.
    MoveTo(Pose),
}

/// Domain parameters read from facts (never constants in code).
#[derive(Clone, Debug, PartialEq)]
pub struct Tolerances {
    /// `contact_tolerance(d)`: overlaps up to d mm count as touching, not interpenetrating.
    pub contact: f64,
    /// `snug_clearance(c)`: hole radius minus shaft radius in [0, c] is a snug (friction) fit.
    pub snug_clearance: f64,
    /// `loose_clearance(c)`: a clearance of at least c turns freely (loose fit).
    pub loose_clearance: f64,
    /// `align_tolerance(offset_mm, angle_deg)`: two axes within these are coaxial.
    pub align_offset: f64,
    pub align_angle_deg: f64,
}

/// The table: the plane z = 0, usable area `x_min..x_max`, `y_min..y_max`
/// (`table(x_min, x_max, y_min, y_max)`).
#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    pub x_min: f64,
    pub x_max: f64,
    pub y_min: f64,
    pub y_max: f64,
}

/// A workspace: pieces with their placements, the gripper and the domain parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct World {
    pub pieces: Vec<PieceDef>,
    /// Initial pose of each piece, indexed by [`PieceId`].
    pub placements: Vec<Pose>,
    pub gripper: GripperSpec,
    pub start: GripperStart,
    pub tolerances: Tolerances,
    pub table: Table,
}

impl World {
    pub fn piece_ids(&self) -> impl Iterator<Item = PieceId> + '_ {
        (0..self.pieces.len() as u32).map(PieceId)
    }
    pub fn piece(&self, id: PieceId) -> &PieceDef {
        &self.pieces[id.index()]
    }
    pub fn name(&self, id: PieceId) -> &str {
        &self.pieces[id.index()].name
    }
    pub fn find(&self, name: &str) -> Option<PieceId> {
        self.pieces.iter().position(|p| p.name == name).map(|i| PieceId(i as u32))
    }
}
