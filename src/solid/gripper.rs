//! The gripper's body as convex primitives in the hotspot frame (from the gripper facts), and
//! the queries that put it, or any posed primitive, against pieces and the table.
//!
//! Frame: Z is the approach (wrist to fingertips), X the closing direction, Y = Z x X. The
//! hotspot lies between the fingers, `tcp` out from the palm; each finger is a box of its
//! thickness along X, width along Y and length along Z whose inner face is at `x0` (first
//! finger, X <= 0 side) or `x1` (second finger); the palm is a box behind the finger roots
//! spanning the widest opening and both fingers; the wrist a cylinder behind the palm.

use nalgebra::{Point3, Translation3, Vector3};

use super::prim;
use super::{Model, PieceModel};
use crate::world::{GripperSpec, PieceId, Pose, Primitive};

/// One solid part of the gripper, posed in the hotspot frame.
#[derive(Clone, Debug, PartialEq)]
pub struct GripperPart {
    /// `first finger`, `second finger`, `palm` or `wrist`.
    pub name: &'static str,
    pub shape: Primitive,
    /// Pose in the hotspot frame.
    pub pose: Pose,
    /// A finger (which may touch the piece it grasps).
    pub finger: bool,
}

/// The inner faces of the two fingers along the closing axis (hotspot frame, mm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jaws {
    pub x0: f64,
    pub x1: f64,
}

impl Jaws {
    /// Wide open, centred on the hotspot.
    pub fn open(spec: &GripperSpec) -> Jaws {
        Jaws { x0: -spec.max_opening / 2.0, x1: spec.max_opening / 2.0 }
    }
    /// Closed on nothing: the pads meet at the hotspot.
    pub fn shut() -> Jaws {
        Jaws { x0: 0.0, x1: 0.0 }
    }
    /// The distance between the pads.
    pub fn opening(&self) -> f64 {
        self.x1 - self.x0
    }
}

/// The gripper's parts with the fingers' inner faces at `jaws`.
pub fn gripper_parts(spec: &GripperSpec, jaws: Jaws) -> Vec<GripperPart> {
    let f = spec.finger;
    let at = |x: f64, y: f64, z: f64| Pose::from_parts(Translation3::new(x, y, z), Default::default());
    let finger_z = f.length / 2.0 - spec.tcp;
    let palm_z = -spec.tcp - spec.palm_thickness / 2.0;
    let wrist_z = -spec.tcp - spec.palm_thickness - spec.wrist_length / 2.0;
    let block = |x, y, z| Primitive::Block { size: Vector3::new(x, y, z) };
    vec![
        GripperPart {
            name: "first finger",
            shape: block(f.thickness, f.width, f.length),
            pose: at(jaws.x0 - f.thickness / 2.0, 0.0, finger_z),
            finger: true,
        },
        GripperPart {
            name: "second finger",
            shape: block(f.thickness, f.width, f.length),
            pose: at(jaws.x1 + f.thickness / 2.0, 0.0, finger_z),
            finger: true,
        },
        GripperPart {
            name: "palm",
            shape: block(spec.max_opening + 2.0 * f.thickness, spec.palm_width, spec.palm_thickness),
            pose: at(0.0, 0.0, palm_z),
            finger: false,
        },
        GripperPart {
            name: "wrist",
            shape: Primitive::Cylinder { radius: spec.wrist_radius, height: spec.wrist_length },
            pose: at(0.0, 0.0, wrist_z),
            finger: false,
        },
    ]
}

/// A world axis-aligned box.
pub type Aabb = (Point3<f64>, Point3<f64>);

/// Whether two boxes, each grown by `m`, overlap.
pub fn overlap_aabb_aabb(a: &Aabb, b: &Aabb, m: f64) -> bool {
    (0..3).all(|i| a.0[i] - m <= b.1[i] && b.0[i] - m <= a.1[i])
}

/// The world box of a primitive at `world`.
pub fn aabb_prim(shape: &Primitive, world: &Pose) -> Aabb {
    prim::aabb(shape, world)
}

impl Model {
    /// The world box of piece `p`'s filled solid at `pose`.
    pub fn aabb_piece(&self, p: PieceId, pose: &Pose) -> Option<Aabb> {
        let a = self.piece(p)?;
        let mut it = a.prims.iter().map(|pr| prim::aabb(&pr.shape, &(pose * pr.pose)));
        let first = it.next()?;
        Some(it.fold(first, |(lo, hi), (l, h)| (lo.inf(&l), hi.sup(&h))))
    }

    /// Whether a primitive at `world` overlaps piece `q` at `pose_q` (holes honoured) by
    /// more than the contact tolerance.
    pub fn interpenetrate_prim_piece(&self, shape: &Primitive, world: &Pose, q: PieceId, pose_q: &Pose) -> bool {
        let Some(b) = self.piece(q) else { return false };
        let single = PieceModel {
            name: String::new(),
            prims: vec![prim::Prim { shape: shape.clone(), pose: Pose::identity(), name: None }],
            negs: Vec::new(),
            cells: vec![super::csg::Cell { prim: 0, holes: Vec::new() }],
            surfaces: Vec::new(),
            holes: Vec::new(),
            shafts: Vec::new(),
            centre: Point3::origin(),
        };
        let ca = &single.cells[0];
        b.cells.iter().any(|cb| self.interpenetrate_cell_cell(&single, world, ca, b, pose_q, cb, super::Holes::Honoured))
    }

    /// Whether a primitive at `world` reaches below the table top by more than the contact tolerance.
    pub fn interpenetrate_prim_table(&self, shape: &Primitive, world: &Pose) -> bool {
        prim::aabb(shape, world).0.z < -self.tol.contact.max(0.0)
    }

    /// Signed depth of a world point in piece `p` at `pose` with holes honoured (positive
    /// inside the material).
    pub fn material_depth_piece_point(&self, p: PieceId, pose: &Pose, x: &Point3<f64>) -> Option<f64> {
        let a = self.piece(p)?;
        a.cells
            .iter()
            .filter_map(|c| {
                let pr = a.prims.get(c.prim)?;
                let d = prim::depth_at(&pr.shape, &(pose * pr.pose), x);
                Some(c.holes.iter().filter_map(|&i| a.negs.get(i)).fold(d, |d, h| d.min(-prim::depth_at(&h.shape, &(pose * h.pose), x))))
            })
            .reduce(f64::max)
    }

    /// The outward normal of piece `p`'s filled solid at (or near) the world point `x`: minus
    /// the gradient of the depth, by central differences.
    pub fn normal_piece_point(&self, p: PieceId, pose: &Pose, x: &Point3<f64>) -> Option<Vector3<f64>> {
        let h = 1e-4;
        let mut g = Vector3::zeros();
        for i in 0..3 {
            let mut e = Vector3::zeros();
            e[i] = h;
            g[i] = self.depth_piece_point(p, pose, &(x + e))? - self.depth_piece_point(p, pose, &(x - e))?;
        }
        let n = -g;
        (n.norm() > 1e-12).then(|| n.normalize())
    }

    /// The first entry and last exit (parameters along `dir` from `x`) of the world line
    /// through `x` in piece `p`'s filled solid at `pose`; `None` when the line misses.
    pub fn span_piece_line(&self, p: PieceId, pose: &Pose, x: &Point3<f64>, dir: &nalgebra::Unit<Vector3<f64>>) -> Option<(f64, f64)> {
        let a = self.piece(p)?;
        a.prims
            .iter()
            .filter_map(|pr| prim::clip_line(&pr.shape, &(pose * pr.pose), x, dir))
            .reduce(|(a0, a1), (b0, b1)| (a0.min(b0), a1.max(b1)))
    }

    /// The lowest and highest z of piece `p`'s filled solid on the vertical through (x, y).
    pub fn column_piece(&self, p: PieceId, pose: &Pose, x: f64, y: f64) -> Option<(f64, f64)> {
        self.span_piece_line(p, pose, &Point3::new(x, y, 0.0), &Vector3::z_axis())
    }

    /// The material intervals (holes honoured) of piece `p` at `pose` along the vertical
    /// through (x, y), as z ranges.
    pub fn material_column_piece(&self, p: PieceId, pose: &Pose, x: f64, y: f64) -> Vec<(f64, f64)> {
        let Some(a) = self.piece(p) else { return Vec::new() };
        let o = Point3::new(x, y, 0.0);
        let up = Vector3::z();
        let mut out = Vec::new();
        for c in &a.cells {
            let Some(pr) = a.prims.get(c.prim) else { continue };
            let Some(span) = prim::clip_line(&pr.shape, &(pose * pr.pose), &o, &up) else { continue };
            let mut parts = vec![span];
            for h in c.holes.iter().filter_map(|&i| a.negs.get(i)) {
                let Some((h0, h1)) = prim::clip_line(&h.shape, &(pose * h.pose), &o, &up) else { continue };
                parts = parts
                    .into_iter()
                    .flat_map(|(a0, a1)| {
                        let mut v = Vec::new();
                        if h0 > a0 {
                            v.push((a0, h0.min(a1)));
                        }
                        if h1 < a1 {
                            v.push((h1.max(a0), a1));
                        }
                        v.into_iter().filter(|(l, u)| u > l)
                    })
                    .collect();
            }
            out.extend(parts);
        }
        out
    }

    /// Piece `p`'s centre of mass in its own frame (uniform density; see [`PieceModel::centre`]).
    pub fn centre_piece(&self, p: PieceId) -> Option<Point3<f64>> {
        self.piece(p).map(|m| m.centre)
    }

    /// The points of piece `p`'s primitives' hulls (box corners, cylinder rims) in the world.
    pub fn hull_points_piece(&self, p: PieceId, pose: &Pose) -> Vec<Point3<f64>> {
        let Some(a) = self.piece(p) else { return Vec::new() };
        a.prims.iter().flat_map(|pr| prim::hull_points(&pr.shape, &(pose * pr.pose))).collect()
    }
}

/// Hull points of a primitive at `world` (box corners, cylinder rims).
pub fn hull_points_prim(shape: &Primitive, world: &Pose) -> Vec<Point3<f64>> {
    prim::hull_points(shape, world)
}

/// The centre of mass of a normalised solid: each cell's primitive volume and centroid, less
/// each hole's volume inside the primitive (the hole cylinder or block clipped along its axis by the
/// primitive), at the clipped hole's centroid. Cells are taken not to overlap.
pub(crate) fn centre_of_mass(prims: &[prim::Prim], negs: &[prim::Prim], cells: &[super::csg::Cell]) -> Point3<f64> {
    let mut m = 0.0;
    let mut s = Vector3::zeros();
    for c in cells {
        let Some(p) = prims.get(c.prim) else { continue };
        let v = volume(&p.shape);
        m += v;
        s += p.pose.translation.vector * v;
        for h in c.holes.iter().filter_map(|&i| negs.get(i)) {
            // the hole's cross-section area (a cylinder's or a block's along its own Z)
            let area = match h.shape {
                Primitive::Cylinder { radius, .. } => std::f64::consts::PI * radius * radius,
                Primitive::Block { size } => size.x * size.y,
                Primitive::Prism { sides, radius, .. } => prism_area(sides, radius),
            };
            let o = h.pose * Point3::origin();
            let axis = h.pose * Vector3::z();
            let Some((a0, a1)) = prim::clip_line(&p.shape, &p.pose, &o, &axis) else { continue };
            let Some((b0, b1)) = prim::clip_line(&h.shape, &h.pose, &o, &axis) else { continue };
            let (lo, hi) = (a0.max(b0), a1.min(b1));
            if hi <= lo {
                continue;
            }
            let hv = area * (hi - lo);
            m -= hv;
            s -= (o + axis * ((lo + hi) / 2.0)).coords * hv;
        }
    }
    if m > 0.0 {
        Point3::from(s / m)
    } else {
        Point3::origin()
    }
}

fn volume(shape: &Primitive) -> f64 {
    match shape {
        Primitive::Block { size } => size.x * size.y * size.z,
        Primitive::Cylinder { radius, height } => std::f64::consts::PI * radius * radius * height,
        Primitive::Prism { sides, radius, height } => prism_area(*sides, *radius) * height,
    }
}

/// The area of a regular n-gon with its corners on a circle of radius r.
fn prism_area(sides: u32, radius: f64) -> f64 {
    let n = f64::from(sides);
    n / 2.0 * radius * radius * (std::f64::consts::TAU / n).sin()
}
