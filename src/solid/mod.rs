//! The solid model of section 3.1: each piece's CSG tree normalised into convex cells, its
//! precomputed surfaces and features (sockets, bores, shafts), and the geometric queries the
//! emulator and the fact extractor ask.
//!
//! A piece's tree ([`crate::world::Solid`]) is normalised into *cells*: one positive convex
//! primitive (block, cylinder or regular prism, posed in the piece frame) minus a list of negative
//! primitives. `difference(union(a, b), c)` gives `a - c` and `b - c`; a subtrahend must be a
//! primitive or a union of (placed) primitives.
//!
//! Naming rule: a geometric query is named `operation_shape_shape` after parry's convention
//! (`interpenetrate_piece_piece`, `support_piece_pieces`, `fit_shaft_hole`, `width_piece_line`);
//! the shapes say what the arguments are, in order.
//!
//! Contact: two solids *touch* when they overlap by at most `tolerances.contact` and
//! *interpenetrate* when they overlap by more. For each pair of cells the overlap of the two
//! positive primitives is first measured as a penetration depth: exactly for two blocks or
//! prisms (separating axes), for parallel cylinders and for a cylinder parallel to a block's
//! edge or a prism's axis, otherwise by parry's contact query (f32 GJK/EPA; a prism as the
//! convex hull of its corners). When a hole of one cell meets the other
//! cell's shaft (a cylinder, block or prism), which lies radially inside it on a parallel axis (a shaft in a bore or a
//! socket), the answer is exact: the shaft's parts beyond the hole's two ends are measured
//! against the cell's primitive (`interpenetrate_shaft_hole`). Otherwise, when a hole of
//! either cell meets the other cell's primitive, the answer is decided by sampling: is there a point at
//! least half the tolerance inside both positives and at least half the tolerance outside
//! every hole? Samples: a 13^3 grid over the intersection of the two bounding boxes (shrunk
//! by half the tolerance) and a 25^2 grid on each of its faces, the hole's grown wall and
//! caps, and circles along its rims. Holes are thus honoured: a shaft in a bore, or snug in
//! a socket, does not collide; one pushed past a socket's floor does. Sampling is exact
//! enough for axis-aligned contacts; an oblique contact at a hole's rim may be found only
//! once about twice the tolerance deep.
//!
//! Holes *filled* ([`Holes::Filled`]) ignore the negative primitives altogether.

mod csg;
mod features;
mod gripper;
mod prim;
mod query;
#[cfg(test)]
pub(crate) mod tests;

use crate::world::{PieceId, Pose, Tolerances, World};

pub use gripper::{gripper_parts, hull_points_prim, aabb_prim, overlap_aabb_aabb, Aabb, GripperPart, Jaws};
pub use query::{clearance_profile_profile, clearance_shaft_hole, coaxial_axis_axis, enter_shaft_hole, facing_frame, fit_shaft_hole, lineup_profile_profile, turn_shaft_hole};
pub(crate) use prim::{clip_line, depth_local, prism_corners};
pub(crate) use query::{first_contact, SWEEP_MAX_STEPS, SWEEP_STEP};

/// An error in a piece's solid: the piece and what is wrong with it.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("piece {piece}: {kind}")]
pub struct SolidError {
    pub piece: String,
    pub kind: SolidErrorKind,
}

/// What is wrong with a solid.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SolidErrorKind {
    #[error("a primitive has a non-positive or non-finite dimension")]
    BadDimension,
    #[error("a pose (placement or `at`) has a non-finite component")]
    BadPose,
    #[error("a subtrahend of a difference is not a primitive or a union of primitives")]
    NotSubtractable,
    #[error("a difference leaves nothing: a base primitive lies entirely inside a subtrahend")]
    EmptyDifference,
    #[error("the solid has no positive primitive")]
    NoCells,
    #[error("the solid is nested more than {0} levels deep")]
    TooDeep(usize),
    #[error("the world has {pieces} pieces but {placements} placements")]
    PlacementCount { pieces: usize, placements: usize },
    #[error("`{name}` names {what} of the piece: each hole and shaft needs a name no other feature of the piece has (the faces are top, bottom, left, right, front, back and side, or PRIM_top, .. in a solid of several primitives)")]
    DuplicateFeature { name: String, what: String },
}

/// Whether holes count as empty space ([`Holes::Honoured`]) or as solid ([`Holes::Filled`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Holes {
    Honoured,
    Filled,
}

/// A precomputed surface: a face of a positive primitive.
#[derive(Clone, Debug, PartialEq)]
pub struct Surface {
    /// `top`, `side`, ... alone when the piece has one positive primitive, else
    /// `<primname>_<face>` (primname = the `named` name or `p0`, `p1`, ...).
    pub name: String,
    /// Frame in the piece frame, centred on the face, Z = outward normal. For a cylinder's
    /// `side` the frame sits at the local +X point of the side, Z = local +X, X = local Z.
    pub frame: Pose,
    /// Whether the face is flat (block faces, cylinder caps) so its normal means something.
    pub flat: bool,
}

/// Whether a hole is blind or goes through.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum HoleKind {
    /// A blind hole: one end opens to the outside.
    Socket,
    /// A through hole: both ends open.
    Bore,
}

/// The cross-section of a hole or a shaft across its axis, in its frame's XY plane: round (a
/// cylinder) or prismatic (a block, cut or built along its own Z axis: a rectangle, a square
/// when both sides are equal; or a regular prism: a regular polygon).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Profile {
    /// A circle of this radius.
    Round { radius: f64 },
    /// A rectangle of these half-widths along the feature frame's X and Y.
    Rect { half_x: f64, half_y: f64 },
    /// A regular polygon of `sides` sides with its corners on a circle of `radius`, one side
    /// facing the frame's +X (the sides' outward normals at multiples of 360/n degrees).
    Regular { sides: u32, radius: f64 },
}

impl Profile {
    /// The cross-section of a primitive across its own Z axis, and its length along it.
    pub(crate) fn of(shape: &crate::world::Primitive) -> (Profile, f64) {
        use crate::world::Primitive;
        match *shape {
            Primitive::Cylinder { radius, height } => (Profile::Round { radius }, height),
            Primitive::Block { size } => (Profile::Rect { half_x: size.x / 2.0, half_y: size.y / 2.0 }, size.z),
            Primitive::Prism { sides, radius, height } => (Profile::Regular { sides, radius }, height),
        }
    }

    /// The radius of the largest circle inside it (a hole's: the largest round shaft that enters).
    pub fn inscribed(&self) -> f64 {
        match *self {
            Profile::Round { radius } => radius,
            Profile::Rect { half_x, half_y } => half_x.min(half_y),
            Profile::Regular { sides, radius } => radius * (std::f64::consts::PI / f64::from(sides)).cos(),
        }
    }

    /// The radius of the smallest circle around it centred on the axis (a shaft's: the
    /// smallest round hole it enters).
    pub fn circumscribed(&self) -> f64 {
        match *self {
            Profile::Round { radius } => radius,
            Profile::Rect { half_x, half_y } => half_x.hypot(half_y),
            Profile::Regular { radius, .. } => radius,
        }
    }

    /// The smallest turn about the axis (radians) that maps it onto itself: `None` for a
    /// circle (every turn), a quarter turn for a square, a half turn for a rectangle, 360/n
    /// degrees for a regular n-gon.
    pub fn symmetry(&self) -> Option<f64> {
        match *self {
            Profile::Round { .. } => None,
            Profile::Rect { half_x, half_y } if (half_x - half_y).abs() <= 1e-9 => Some(std::f64::consts::FRAC_PI_2),
            Profile::Rect { .. } => Some(std::f64::consts::PI),
            Profile::Regular { sides, .. } => Some(std::f64::consts::TAU / f64::from(sides)),
        }
    }

    /// The corners of a polygonal profile in its frame (counter-clockwise); none for a circle.
    pub fn corners(&self) -> Vec<nalgebra::Vector2<f64>> {
        use nalgebra::Vector2;
        match *self {
            Profile::Round { .. } => Vec::new(),
            Profile::Rect { half_x, half_y } => {
                vec![Vector2::new(half_x, half_y), Vector2::new(-half_x, half_y), Vector2::new(-half_x, -half_y), Vector2::new(half_x, -half_y)]
            }
            Profile::Regular { sides, radius } => (0..sides)
                .map(|k| {
                    let a = std::f64::consts::PI * f64::from(2 * k + 1) / f64::from(sides);
                    Vector2::new(radius * a.cos(), radius * a.sin())
                })
                .collect(),
        }
    }

    /// The sides of a polygonal profile as half-planes `n . x <= a` (outward unit normal,
    /// offset); none for a circle.
    pub fn sides(&self) -> Vec<(nalgebra::Vector2<f64>, f64)> {
        use nalgebra::Vector2;
        match *self {
            Profile::Round { .. } => Vec::new(),
            Profile::Rect { half_x, half_y } => vec![
                (Vector2::new(1.0, 0.0), half_x),
                (Vector2::new(0.0, 1.0), half_y),
                (Vector2::new(-1.0, 0.0), half_x),
                (Vector2::new(0.0, -1.0), half_y),
            ],
            Profile::Regular { sides, .. } => {
                let a = self.inscribed();
                (0..sides)
                    .map(|k| {
                        let t = std::f64::consts::TAU * f64::from(k) / f64::from(sides);
                        (Vector2::new(t.cos(), t.sin()), a)
                    })
                    .collect()
            }
        }
    }

    /// How far it reaches from its centre along the unit direction `d` (its support function).
    pub fn reach(&self, d: &nalgebra::Vector2<f64>) -> f64 {
        match *self {
            Profile::Round { radius } => radius,
            _ => self.corners().iter().map(|c| c.dot(d)).fold(f64::NEG_INFINITY, f64::max),
        }
    }

    /// The word facts use: `round`, `square`, `rectangle`, or a regular polygon's name
    /// (`triangle`, `pentagon`, `hexagon`, ... `dodecagon`; `polygon` beyond twelve sides).
    pub fn symbol(&self) -> &'static str {
        const NAMES: [&str; 10] = ["triangle", "square", "pentagon", "hexagon", "heptagon", "octagon", "nonagon", "decagon", "hendecagon", "dodecagon"];
        match *self {
            Profile::Round { .. } => "round",
            Profile::Rect { .. } if self.symmetry() == Some(std::f64::consts::PI) => "rectangle",
            Profile::Rect { .. } => "square",
            Profile::Regular { sides, .. } => sides.checked_sub(3).and_then(|k| NAMES.get(k as usize)).copied().unwrap_or("polygon"),
        }
    }
}

/// A hole feature, from a negative cylinder or block of a difference (a block's hole runs
/// along the block's own Z axis).
#[derive(Clone, Debug, PartialEq)]
pub struct Hole {
    pub name: String,
    pub kind: HoleKind,
    /// Frame at the opening's centre (for a bore, the opening at the hole primitive's +Z end),
    /// Z pointing out of the solid along the axis; X and Y along a prismatic hole's sides.
    pub axis: Pose,
    /// The inscribed radius of the profile (a round hole's radius).
    pub radius: f64,
    pub profile: Profile,
    /// Length of the hole inside the solid, along the axis.
    pub depth: f64,
}

/// A shaft candidate: a positive cylinder primitive, or a block that stands out of another
/// positive primitive of its piece along its own Z axis (one end cap covered, the other free)
/// and is at least as long along Z as it is wide.
#[derive(Clone, Debug, PartialEq)]
pub struct Shaft {
    pub name: String,
    /// Frame at the centre of the shaft's tip (its end cap not covered by another positive
    /// primitive of the piece; the +Z cap when both or neither are free), Z pointing out of
    /// the tip along the axis; X and Y along a prismatic shaft's sides.
    pub axis: Pose,
    /// The circumscribed radius of the profile (a round shaft's radius).
    pub radius: f64,
    pub profile: Profile,
    pub length: f64,
    /// Both end caps are free (a plain cylinder): the shaft points both ways.
    pub two_ended: bool,
}

/// How a shaft fits a hole, by its clearance ([`clearance_shaft_hole`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Fit {
    /// clearance in [0, snug_clearance]: friction fit.
    Snug,
    /// clearance >= loose_clearance: turns freely.
    Loose,
    /// between the two.
    Uncertain,
    /// clearance < 0: the shaft does not go in.
    TooBig,
}

impl Fit {
    /// The symbol used in facts: `snug`, `loose`, `uncertain`, `too_big`.
    pub fn symbol(self) -> &'static str {
        match self {
            Fit::Snug => "snug",
            Fit::Loose => "loose",
            Fit::Uncertain => "uncertain",
            Fit::TooBig => "too_big",
        }
    }
}

/// Which way a frame's Z axis points in the world.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Facing {
    /// Within the align angle of world +Z.
    Up,
    /// Within the align angle of world -Z.
    Down,
    /// Neither.
    Side,
}

/// Something a piece can rest on or be stopped by.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Obstacle {
    /// The table top, z = 0.
    Table,
    Piece(PieceId),
}

/// The result of a guarded straight move ([`Model::sweep_piece_pieces`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sweep {
    /// Distance actually moved.
    pub travelled: f64,
    /// What stopped the move before the requested distance, if anything.
    pub blocker: Option<Obstacle>,
}

/// Whether a travel bound is a physical stop or the hole coming off the shaft.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum BoundKind {
    Hard,
    Soft,
}

impl BoundKind {
    pub fn symbol(self) -> &'static str {
        match self {
            BoundKind::Hard => "hard",
            BoundKind::Soft => "soft",
        }
    }
}

/// How far a piece whose hole surrounds a shaft can slide along the shaft's axis.
/// Coordinates run along the axis from the shaft's tip toward its root; `lo <= 0 <= hi`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Travel {
    pub lo: f64,
    pub lo_kind: BoundKind,
    pub hi: f64,
    pub hi_kind: BoundKind,
}

/// One piece's normalised solid, surfaces and features (all in the piece frame).
#[derive(Clone, Debug, PartialEq)]
pub struct PieceModel {
    name: String,
    prims: Vec<prim::Prim>,
    negs: Vec<prim::Prim>,
    cells: Vec<csg::Cell>,
    surfaces: Vec<Surface>,
    holes: Vec<Hole>,
    shafts: Vec<Shaft>,
    /// Centre of mass in the piece frame (uniform density, holes subtracted).
    centre: nalgebra::Point3<f64>,
}

impl PieceModel {
    pub fn name(&self) -> &str {
        &self.name
    }
    pub fn surfaces(&self) -> &[Surface] {
        &self.surfaces
    }
    pub fn holes(&self) -> &[Hole] {
        &self.holes
    }
    pub fn shafts(&self) -> &[Shaft] {
        &self.shafts
    }
    /// Number of cells (positive primitive minus its holes).
    pub fn cell_count(&self) -> usize {
        self.cells.len()
    }
    pub fn hole(&self, name: &str) -> Option<&Hole> {
        self.holes.iter().find(|h| h.name == name)
    }
    pub fn shaft(&self, name: &str) -> Option<&Shaft> {
        self.shafts.iter().find(|s| s.name == name)
    }
}

/// The solid model of a world: one [`PieceModel`] per piece, indexed by [`PieceId`], and the
/// tolerances every query uses.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    pieces: Vec<PieceModel>,
    tol: Tolerances,
}

impl Model {
    /// Normalise every piece of `world` and precompute its surfaces and features.
    pub fn build(world: &World) -> Result<Model, SolidError> {
        if world.placements.len() != world.pieces.len() {
            return Err(SolidError {
                piece: String::from("(world)"),
                kind: SolidErrorKind::PlacementCount {
                    pieces: world.pieces.len(),
                    placements: world.placements.len(),
                },
            });
        }
        let mut pieces = Vec::with_capacity(world.pieces.len());
        for (def, placement) in world.pieces.iter().zip(&world.placements) {
            let err = |kind| SolidError { piece: def.name.clone(), kind };
            if !csg::pose_is_finite(placement) {
                return Err(err(SolidErrorKind::BadPose));
            }
            let normal = csg::normalize(&def.solid).map_err(err)?;
            let (surfaces, holes, shafts) = features::derive(&normal).map_err(err)?;
            let centre = gripper::centre_of_mass(&normal.prims, &normal.negs, &normal.cells);
            pieces.push(PieceModel {
                centre,
                name: def.name.clone(),
                prims: normal.prims,
                negs: normal.negs,
                cells: normal.cells,
                surfaces,
                holes,
                shafts,
            });
        }
        Ok(Model { pieces, tol: world.tolerances.clone() })
    }

    pub fn piece(&self, id: PieceId) -> Option<&PieceModel> {
        self.pieces.get(id.index())
    }
    pub fn pieces(&self) -> &[PieceModel] {
        &self.pieces
    }
    pub fn tolerances(&self) -> &Tolerances {
        &self.tol
    }
}
