//! The solids to draw as cells at world poses (a convex primitive minus its holes), and the
//! exact point and line queries on them: signed depth and the material a line passes through.
//!
//! The tree is normalised as the solid model does (`difference(union(a, b), h)` gives the
//! cells `a - h` and `b - h`); the renderer keeps its own copy because it needs the cells'
//! primitives at world poses, and the line clipping with a grown or shrunk primitive.

use nalgebra::{Point3, Translation3, Vector3};

use crate::world::{PieceId, Pose, Primitive, Solid, World};

/// A primitive at its world pose.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Prim {
    pub shape: Primitive,
    pub pose: Pose,
}

/// One positive primitive minus its holes; `piece` is `None` for the gripper's parts.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Cell {
    pub piece: Option<PieceId>,
    pub base: Prim,
    pub holes: Vec<Prim>,
}

/// The cells of every piece of `world` at `poses`, in piece order.
pub(crate) fn cells(world: &World, poses: &[Pose]) -> Vec<Cell> {
    let mut out = Vec::new();
    for (id, pose) in world.piece_ids().zip(poses) {
        let first = out.len();
        walk(&world.piece(id).solid, pose, &mut out);
        for c in &mut out[first..] {
            c.piece = Some(id);
        }
    }
    out
}

/// Adds the cells of `solid` placed at `pose`; returns the range of their indices.
fn walk(solid: &Solid, pose: &Pose, out: &mut Vec<Cell>) -> std::ops::Range<usize> {
    let first = out.len();
    match solid {
        Solid::Primitive { prim, .. } => {
            out.push(Cell { piece: None, base: Prim { shape: prim.clone(), pose: *pose }, holes: Vec::new() });
        }
        Solid::Placed { solid, pose: child } => {
            walk(solid, &(pose * child), out);
        }
        Solid::Union(parts) => {
            for part in parts {
                walk(part, pose, out);
            }
        }
        Solid::Difference { base, minus } => {
            let range = walk(base, pose, out);
            let mut holes = Vec::new();
            for m in minus {
                subtrahend(m, pose, &mut holes);
            }
            for c in &mut out[range] {
                c.holes.extend(holes.iter().cloned());
            }
        }
    }
    first..out.len()
}

/// The primitives of a subtrahend (a primitive or a union of placed primitives).
fn subtrahend(solid: &Solid, pose: &Pose, out: &mut Vec<Prim>) {
    match solid {
        Solid::Primitive { prim, .. } => out.push(Prim { shape: prim.clone(), pose: *pose }),
        Solid::Placed { solid, pose: child } => subtrahend(solid, &(pose * child), out),
        Solid::Union(parts) => parts.iter().for_each(|p| subtrahend(p, pose, out)),
        // rejected by the solid model before anything is drawn
        Solid::Difference { .. } => {}
    }
}

/// Signed depth of a world point in a primitive: positive inside (distance to the nearest
/// face), negative outside.
pub(crate) fn depth_prim_point(p: &Prim, x: &Point3<f64>) -> f64 {
    let l = p.pose.inverse_transform_point(x);
    match &p.shape {
        Primitive::Block { size } => {
            let h = size / 2.0;
            (h.x - l.x.abs()).min(h.y - l.y.abs()).min(h.z - l.z.abs())
        }
        Primitive::Cylinder { radius, height } => (radius - l.x.hypot(l.y)).min(height / 2.0 - l.z.abs()),
        Primitive::Prism { .. } => crate::solid::depth_local(&p.shape, &l),
    }
}

/// The parameter interval where the line `a + s d` lies inside the primitive grown by `grow`
/// on every face (shrunk when negative), if any.
pub(crate) fn clip_prim_line(p: &Prim, a: &Point3<f64>, d: &Vector3<f64>, grow: f64) -> Option<(f64, f64)> {
    // the primitive grown by `grow` on every side, clipped by the solid model's own routine
    let shape = match &p.shape {
        Primitive::Block { size } => Primitive::Block { size: size + Vector3::repeat(2.0 * grow) },
        Primitive::Cylinder { radius, height } => Primitive::Cylinder { radius: radius + grow, height: height + 2.0 * grow },
        // every side out by `grow`: the corners by grow / cos(pi / n)
        Primitive::Prism { sides, radius, height } => Primitive::Prism {
            sides: *sides,
            radius: radius + grow / (std::f64::consts::PI / f64::from(*sides)).cos(),
            height: height + 2.0 * grow,
        },
    };
    let valid = match &shape {
        Primitive::Block { size } => size.x > 0.0 && size.y > 0.0 && size.z > 0.0,
        Primitive::Cylinder { radius, height } | Primitive::Prism { radius, height, .. } => *radius > 0.0 && *height > 0.0,
    };
    if !valid {
        return None;
    }
    crate::solid::clip_line(&shape, &p.pose, a, d)
}

/// The intervals of the line `a + s d` inside a cell's material: its primitive grown by
/// `grow` minus its holes grown by `hole_grow`, in increasing order.
pub(crate) fn material_cell_line(
    c: &Cell,
    a: &Point3<f64>,
    d: &Vector3<f64>,
    grow: f64,
    hole_grow: f64,
) -> Vec<(f64, f64)> {
    let Some(base) = clip_prim_line(&c.base, a, d, grow) else { return Vec::new() };
    let mut cuts: Vec<(f64, f64)> = c.holes.iter().filter_map(|h| clip_prim_line(h, a, d, hole_grow)).collect();
    cuts.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut out = Vec::new();
    let mut from = base.0;
    for (c0, c1) in cuts {
        if c1 <= from {
            continue;
        }
        if c0 >= base.1 {
            break;
        }
        if c0 > from {
            out.push((from, c0));
        }
        from = from.max(c1);
    }
    if from < base.1 {
        out.push((from, base.1));
    }
    out
}

/// Whether a world point is strictly inside a cell's material (deeper than `eps` in its
/// primitive and not within `eps` of any of its holes).
pub(crate) fn inside_cell_point(c: &Cell, x: &Point3<f64>, eps: f64) -> bool {
    depth_prim_point(&c.base, x) > eps && c.holes.iter().all(|h| depth_prim_point(h, x) < -eps)
}

/// The gripper as cells in the world: the emulator's own solid ([`crate::solid::gripper_parts`],
/// from the gripper facts) with the fingers' inner faces at `jaws`. For the drawing only, the
/// fingers and the wrist reach halfway into the palm, so that their ends there lie strictly
/// inside it and are hidden (the silhouette is the same).
pub(crate) fn gripper_cells(hotspot: &Pose, spec: &crate::world::GripperSpec, jaws: crate::solid::Jaws) -> Vec<Cell> {
    let half_palm = spec.palm_thickness / 2.0;
    crate::solid::gripper_parts(spec, jaws)
        .into_iter()
        .map(|part| {
            let (shape, shift) = match (&part.shape, part.name) {
                (Primitive::Block { size }, _) if part.finger => {
                    (Primitive::Block { size: Vector3::new(size.x, size.y, size.z + half_palm) }, -half_palm / 2.0)
                }
                (Primitive::Cylinder { radius, height }, "wrist") => {
                    (Primitive::Cylinder { radius: *radius, height: height + half_palm }, half_palm / 2.0)
                }
                (other, _) => (other.clone(), 0.0),
            };
            let pose = hotspot * part.pose * Pose::from_parts(Translation3::new(0.0, 0.0, shift), Default::default());
            Cell { piece: None, base: Prim { shape, pose }, holes: Vec::new() }
        })
        .collect()
}
