//! Normalisation of a CSG-lite tree into cells: one positive primitive minus its holes.

use super::prim::{self, Prim};
use super::SolidErrorKind;
use crate::world::{Pose, Primitive, Solid};

/// Deepest nesting accepted (keeps recursion bounded on any input).
const MAX_DEPTH: usize = 200;

/// A positive primitive (index into `prims`) minus negative ones (indices into `negs`).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Cell {
    pub prim: usize,
    pub holes: Vec<usize>,
}

/// A normalised solid: all primitives in the piece frame, and the cells built from them.
#[derive(Clone, Debug, PartialEq, Default)]
pub(crate) struct Normal {
    pub prims: Vec<Prim>,
    pub negs: Vec<Prim>,
    pub cells: Vec<Cell>,
}

pub(crate) fn pose_is_finite(p: &Pose) -> bool {
    p.translation.vector.iter().all(|x| x.is_finite())
        && p.rotation.coords.iter().all(|x| x.is_finite())
}

fn check_prim(shape: &Primitive) -> Result<(), SolidErrorKind> {
    let ok = match shape {
        Primitive::Block { size } => size.iter().all(|x| x.is_finite() && *x > 0.0),
        Primitive::Cylinder { radius, height } => {
            radius.is_finite() && height.is_finite() && *radius > 0.0 && *height > 0.0
        }
        Primitive::Prism { sides, radius, height } => {
            (3..=crate::world::MAX_PRISM_SIDES).contains(sides) && radius.is_finite() && height.is_finite() && *radius > 0.0 && *height > 0.0
        }
    };
    if ok {
        Ok(())
    } else {
        Err(SolidErrorKind::BadDimension)
    }
}

/// Normalise a tree into cells (see the module doc of `solid`).
pub(crate) fn normalize(solid: &Solid) -> Result<Normal, SolidErrorKind> {
    let mut out = Normal::default();
    walk(solid, &Pose::identity(), 0, &mut out)?;
    if out.cells.is_empty() {
        return Err(SolidErrorKind::NoCells);
    }
    Ok(out)
}

/// Adds the cells of `solid` (placed at `pose`) and returns their indices.
fn walk(solid: &Solid, pose: &Pose, depth: usize, out: &mut Normal) -> Result<Vec<usize>, SolidErrorKind> {
    if depth > MAX_DEPTH {
        return Err(SolidErrorKind::TooDeep(MAX_DEPTH));
    }
    match solid {
        Solid::Primitive { prim, name } => {
            check_prim(prim)?;
            out.prims.push(Prim { shape: prim.clone(), pose: *pose, name: name.clone() });
            out.cells.push(Cell { prim: out.prims.len() - 1, holes: Vec::new() });
            Ok(vec![out.cells.len() - 1])
        }
        Solid::Placed { solid, pose: child } => {
            if !pose_is_finite(child) {
                return Err(SolidErrorKind::BadPose);
            }
            walk(solid, &(pose * child), depth + 1, out)
        }
        Solid::Union(parts) => {
            let mut cells = Vec::new();
            for part in parts {
                cells.extend(walk(part, pose, depth + 1, out)?);
            }
            Ok(cells)
        }
        Solid::Difference { base, minus } => {
            let cells = walk(base, pose, depth + 1, out)?;
            let first_neg = out.negs.len();
            for m in minus {
                flatten_subtrahend(m, pose, depth + 1, &mut out.negs)?;
            }
            for &ci in &cells {
                let Some(cell) = out.cells.get(ci) else { continue };
                let Some(base_prim) = out.prims.get(cell.prim) else { continue };
                let mut holes = Vec::new();
                for ni in first_neg..out.negs.len() {
                    let Some(neg) = out.negs.get(ni) else { continue };
                    let pts = prim::hull_points(&base_prim.shape, &base_prim.pose);
                    if pts.iter().all(|x| prim::depth_at(&neg.shape, &neg.pose, x) >= -1e-9) {
                        return Err(SolidErrorKind::EmptyDifference);
                    }
                    if boxes_overlap(base_prim, neg) {
                        holes.push(ni);
                    }
                }
                if let Some(cell) = out.cells.get_mut(ci) {
                    cell.holes.extend(holes);
                }
            }
            Ok(cells)
        }
    }
}

/// Adds the primitives of a subtrahend (a primitive or a union of placed primitives).
fn flatten_subtrahend(
    solid: &Solid,
    pose: &Pose,
    depth: usize,
    out: &mut Vec<Prim>,
) -> Result<(), SolidErrorKind> {
    if depth > MAX_DEPTH {
        return Err(SolidErrorKind::TooDeep(MAX_DEPTH));
    }
    match solid {
        Solid::Primitive { prim, name } => {
            check_prim(prim)?;
            out.push(Prim { shape: prim.clone(), pose: *pose, name: name.clone() });
            Ok(())
        }
        Solid::Placed { solid, pose: child } => {
            if !pose_is_finite(child) {
                return Err(SolidErrorKind::BadPose);
            }
            flatten_subtrahend(solid, &(pose * child), depth + 1, out)
        }
        Solid::Union(parts) => {
            for part in parts {
                flatten_subtrahend(part, pose, depth + 1, out)?;
            }
            Ok(())
        }
        Solid::Difference { .. } => Err(SolidErrorKind::NotSubtractable),
    }
}

/// Whether the piece-frame bounding boxes of two primitives overlap.
fn boxes_overlap(a: &Prim, b: &Prim) -> bool {
    let (amin, amax) = prim::aabb(&a.shape, &a.pose);
    let (bmin, bmax) = prim::aabb(&b.shape, &b.pose);
    (0..3).all(|i| amin[i] <= bmax[i] && bmin[i] <= amax[i])
}
