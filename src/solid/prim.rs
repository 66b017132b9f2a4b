//! One convex primitive placed in a frame: signed depth of a point, world AABB, line clipping,
//! and the parry shape used for convex-convex penetration.

use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use parry3d::shape::{ConvexPolyhedron, Cuboid, Cylinder, Shape};

use crate::world::{Pose, Primitive};

/// A primitive with its pose in the piece frame and its optional `named(..)` name.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Prim {
    pub shape: Primitive,
    pub pose: Pose,
    pub name: Option<String>,
}

/// Half extents of a primitive's bounding box in its own frame.
pub(crate) fn half_extents(shape: &Primitive) -> Vector3<f64> {
    match shape {
        Primitive::Block { size } => size / 2.0,
        Primitive::Cylinder { radius, height } | Primitive::Prism { radius, height, .. } => Vector3::new(*radius, *radius, height / 2.0),
    }
}

/// A prism's side normals (unit, in its XY plane) and its sides' distance from the axis.
pub(crate) fn prism_sides(sides: u32, radius: f64) -> (Vec<Vector3<f64>>, f64) {
    let n = f64::from(sides);
    let normals = (0..sides)
        .map(|k| {
            let t = std::f64::consts::TAU * f64::from(k) / n;
            Vector3::new(t.cos(), t.sin(), 0.0)
        })
        .collect();
    (normals, radius * (std::f64::consts::PI / n).cos())
}

/// A prism's corners (counter-clockwise, halfway between its side normals) at height `z`.
pub(crate) fn prism_corners(sides: u32, radius: f64, z: f64) -> Vec<Point3<f64>> {
    (0..sides)
        .map(|k| {
            let a = std::f64::consts::PI * f64::from(2 * k + 1) / f64::from(sides);
            Point3::new(radius * a.cos(), radius * a.sin(), z)
        })
        .collect()
}

/// Signed depth of a point given in the primitive's own frame: positive inside (the distance
/// to the nearest face), negative outside (minus the largest face violation).
pub(crate) fn depth_local(shape: &Primitive, x: &Point3<f64>) -> f64 {
    match shape {
        Primitive::Block { size } => {
            let h = size / 2.0;
            (h.x - x.x.abs()).min(h.y - x.y.abs()).min(h.z - x.z.abs())
        }
        Primitive::Cylinder { radius, height } => {
            (radius - (x.x * x.x + x.y * x.y).sqrt()).min(height / 2.0 - x.z.abs())
        }
        Primitive::Prism { sides, radius, height } => {
            let (normals, a) = prism_sides(*sides, *radius);
            normals.iter().map(|n| a - n.dot(&x.coords)).fold(height / 2.0 - x.z.abs(), f64::min)
        }
    }
}

/// Signed depth of a world point in a primitive whose world pose is `world`.
pub(crate) fn depth_at(shape: &Primitive, world: &Pose, x: &Point3<f64>) -> f64 {
    depth_local(shape, &world.inverse_transform_point(x))
}

/// World-frame axis-aligned bounding box `(min, max)` of a primitive at `world`.
pub(crate) fn aabb(shape: &Primitive, world: &Pose) -> (Point3<f64>, Point3<f64>) {
    let r = world.rotation.to_rotation_matrix();
    let m = r.matrix();
    let c = Point3::from(world.translation.vector);
    let ext = match shape {
        Primitive::Block { size } => {
            let h = size / 2.0;
            m.abs() * h
        }
        Primitive::Cylinder { radius, height } => {
            let a = m.column(2);
            Vector3::from_fn(|i, _| {
                let ai = a[i];
                ai.abs() * height / 2.0 + radius * (1.0 - ai * ai).max(0.0).sqrt()
            })
        }
        Primitive::Prism { .. } => {
            let pts = hull_points(shape, world);
            let lo = pts.iter().fold(Vector3::repeat(f64::INFINITY), |m, p| m.inf(&p.coords));
            let hi = pts.iter().fold(Vector3::repeat(f64::NEG_INFINITY), |m, p| m.sup(&p.coords));
            return (Point3::from(lo), Point3::from(hi));
        }
    };
    (c - ext, c + ext)
}

/// The parameter interval `[s0, s1]` where the line `p + s d` (in the primitive's frame at
/// `world`, both given in the outer frame) lies inside the primitive, if any.
pub(crate) fn clip_line(
    shape: &Primitive,
    world: &Pose,
    p: &Point3<f64>,
    d: &Vector3<f64>,
) -> Option<(f64, f64)> {
    let pl = world.inverse_transform_point(p);
    let dl = world.inverse_transform_vector(d);
    let h = half_extents(shape);
    let mut lo = f64::NEG_INFINITY;
    let mut hi = f64::INFINITY;
    let slab = |i: usize, lo: &mut f64, hi: &mut f64| -> bool {
        if dl[i].abs() < 1e-12 {
            pl[i].abs() <= h[i]
        } else {
            let a = (-h[i] - pl[i]) / dl[i];
            let b = (h[i] - pl[i]) / dl[i];
            *lo = lo.max(a.min(b));
            *hi = hi.min(a.max(b));
            true
        }
    };
    match shape {
        Primitive::Block { .. } => {
            for i in 0..3 {
                if !slab(i, &mut lo, &mut hi) {
                    return None;
                }
            }
        }
        Primitive::Cylinder { radius, .. } => {
            if !slab(2, &mut lo, &mut hi) {
                return None;
            }
            let a = dl.x * dl.x + dl.y * dl.y;
            let b = 2.0 * (pl.x * dl.x + pl.y * dl.y);
            let c = pl.x * pl.x + pl.y * pl.y - radius * radius;
            if a < 1e-12 {
                if c > 0.0 {
                    return None;
                }
            } else {
                let disc = b * b - 4.0 * a * c;
                if disc < 0.0 {
                    return None;
                }
                let sq = disc.sqrt();
                lo = lo.max((-b - sq) / (2.0 * a));
                hi = hi.min((-b + sq) / (2.0 * a));
            }
        }
        Primitive::Prism { sides, radius, .. } => {
            if !slab(2, &mut lo, &mut hi) {
                return None;
            }
            // each side a half-plane n . x <= a
            let (normals, a) = prism_sides(*sides, *radius);
            for n in &normals {
                let (q, r) = (n.dot(&pl.coords), n.dot(&dl));
                if r.abs() < 1e-12 {
                    if q > a {
                        return None;
                    }
                } else if r > 0.0 {
                    hi = hi.min((a - q) / r);
                } else {
                    lo = lo.max((a - q) / r);
                }
            }
        }
    }
    (lo <= hi && lo.is_finite() && hi.is_finite()).then_some((lo, hi))
}

/// Points on the boundary of a primitive (box corners, cylinder rim circles), in the outer frame.
pub(crate) fn hull_points(shape: &Primitive, pose: &Pose) -> Vec<Point3<f64>> {
    let mut out = Vec::new();
    match shape {
        Primitive::Block { size } => {
            let h = size / 2.0;
            for sx in [-1.0, 1.0] {
                for sy in [-1.0, 1.0] {
                    for sz in [-1.0, 1.0] {
                        out.push(pose * Point3::new(sx * h.x, sy * h.y, sz * h.z));
                    }
                }
            }
        }
        Primitive::Cylinder { radius, height } => {
            for sz in [-1.0, 1.0] {
                for k in 0..16 {
                    let a = k as f64 * std::f64::consts::PI / 8.0;
                    out.push(pose * Point3::new(radius * a.cos(), radius * a.sin(), sz * height / 2.0));
                }
            }
        }
        Primitive::Prism { sides, radius, height } => {
            for sz in [-1.0, 1.0] {
                out.extend(prism_corners(*sides, *radius, sz * height / 2.0).iter().map(|c| pose * c));
            }
        }
    }
    out
}

/// The parry shape of a primitive and the offset from the primitive frame to the shape frame
/// (parry's cylinders stand on Y, ours on Z).
fn parry_shape(shape: &Primitive) -> (Box<dyn Shape>, Isometry3<f64>) {
    match shape {
        Primitive::Block { size } => {
            let h = (size / 2.0).cast::<f32>();
            (Box::new(Cuboid::new(h)), Isometry3::identity())
        }
        Primitive::Cylinder { radius, height } => (
            Box::new(Cylinder::new((height / 2.0) as f32, *radius as f32)),
            Isometry3::from_parts(
                nalgebra::Translation3::identity(),
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
            ),
        ),
        Primitive::Prism { .. } => {
            let pts: Vec<parry3d::math::Point<f32>> = hull_points(shape, &Pose::identity()).iter().map(|p| p.cast::<f32>()).collect();
            match ConvexPolyhedron::from_convex_hull(&pts) {
                Some(hull) => (Box::new(hull), Isometry3::identity()),
                // a prism's corners always span a hull; its bounding cylinder otherwise
                None => parry_shape(&Primitive::Cylinder { radius: half_extents(shape).x, height: half_extents(shape).z * 2.0 }),
            }
        }
    }
}

/// Signed distance between two primitives at world poses: negative is the penetration depth
/// (the shortest translation that separates them); positive a lower bound of the gap.
/// Exact for block-block (separating axes), for parallel cylinders and for a cylinder whose
/// axis is parallel to a block's edge; otherwise parry's contact query (f32, GJK/EPA), run
/// in the first shape's frame. `None` when parry cannot answer.
pub(crate) fn signed_distance(a: &Primitive, wa: &Pose, b: &Primitive, wb: &Pose) -> Option<f64> {
    if let Some(d) = exact_signed_distance(a, wa, b, wb) {
        return Some(d);
    }
    parry_signed_distance(a, wa, b, wb)
}

/// [`signed_distance`] by parry's contact query alone (f32, GJK/EPA), run in the first
/// shape's frame; `None` when parry cannot answer.
pub(crate) fn parry_signed_distance(a: &Primitive, wa: &Pose, b: &Primitive, wb: &Pose) -> Option<f64> {
    let (sa, oa) = parry_shape(a);
    let (sb, ob) = parry_shape(b);
    let rel = (wa * oa).inv_mul(&(wb * ob)).cast::<f32>();
    match parry3d::query::contact(&Isometry3::identity(), sa.as_ref(), &rel, sb.as_ref(), 0.0) {
        Ok(Some(c)) => Some(c.dist as f64),
        Ok(None) => Some(f64::INFINITY),
        Err(_) => None,
    }
}

/// Whether two primitives at world poses touch or overlap.
pub(crate) fn intersects(a: &Primitive, wa: &Pose, b: &Primitive, wb: &Pose) -> bool {
    signed_distance(a, wa, b, wb).is_none_or(|d| d <= 1e-9)
}

/// Cosine above which two axes count as parallel for the exact cases.
const PARALLEL: f64 = 1.0 - 1e-12;

/// Combine per-direction overlaps (positive = overlapping) into a signed distance.
fn from_overlaps(overlaps: &[f64]) -> f64 {
    let min = overlaps.iter().copied().fold(f64::INFINITY, f64::min);
    -min
}

fn exact_signed_distance(a: &Primitive, wa: &Pose, b: &Primitive, wb: &Pose) -> Option<f64> {
    let rel = wa.inv_mul(wb);
    match (a, b) {
        (Primitive::Cylinder { radius: ra, height: ha }, Primitive::Cylinder { radius: rb, height: hb }) => {
            let zb = rel.rotation * Vector3::z();
            if zb.z.abs() < PARALLEL {
                return None;
            }
            let c = rel.translation.vector;
            let axial = ha / 2.0 + hb / 2.0 - c.z.abs();
            let radial = ra + rb - (c.x * c.x + c.y * c.y).sqrt();
            Some(from_overlaps(&[axial, radial]))
        }
        (Primitive::Block { size }, Primitive::Cylinder { radius, height }) => {
            cyl_box(&(size / 2.0), *radius, *height, &rel)
        }
        (Primitive::Cylinder { radius, height }, Primitive::Block { size }) => {
            cyl_box(&(size / 2.0), *radius, *height, &rel.inverse())
        }
        (Primitive::Prism { sides, radius: rp, height: hp }, Primitive::Cylinder { radius, height }) => cyl_prism(*sides, *rp, *hp, *radius, *height, &rel),
        (Primitive::Cylinder { radius, height }, Primitive::Prism { sides, radius: rp, height: hp }) => {
            cyl_prism(*sides, *rp, *hp, *radius, *height, &rel.inverse())
        }
        _ => Some(sat_polytopes(a, b, &rel)),
    }
}

/// A block's or a prism's corners, face normals and edge directions in its own frame
/// (`None` for a cylinder).
fn polytope(shape: &Primitive) -> Option<(Vec<Point3<f64>>, Vec<Vector3<f64>>, Vec<Vector3<f64>>)> {
    match shape {
        Primitive::Cylinder { .. } => None,
        Primitive::Block { .. } => {
            let axes = vec![Vector3::x(), Vector3::y(), Vector3::z()];
            Some((hull_points(shape, &Pose::identity()), axes.clone(), axes))
        }
        Primitive::Prism { sides, radius, .. } => {
            let (mut normals, _) = prism_sides(*sides, *radius);
            // a side's edge runs across its normal; the vertical edges along Z
            let mut edges: Vec<Vector3<f64>> = normals.iter().map(|n| Vector3::new(-n.y, n.x, 0.0)).collect();
            edges.push(Vector3::z());
            normals.push(Vector3::z());
            Some((hull_points(shape, &Pose::identity()), normals, edges))
        }
    }
}

/// Separating-axis signed distance of two convex polytopes (blocks or prisms; two blocks
/// too), `rel` = pose of b in a's frame: the least overlap of their projections over the face
/// normals of both and the cross products of their edges (exact penetration depth; a lower
/// bound of the gap).
pub(crate) fn sat_polytopes(a: &Primitive, b: &Primitive, rel: &Pose) -> f64 {
    let (Some((va, na, ea)), Some((vb, nb, eb))) = (polytope(a), polytope(b)) else { return f64::NEG_INFINITY };
    let vb: Vec<Point3<f64>> = vb.iter().map(|p| rel * p).collect();
    let nb: Vec<Vector3<f64>> = nb.iter().map(|n| rel.rotation * n).collect();
    let eb: Vec<Vector3<f64>> = eb.iter().map(|e| rel.rotation * e).collect();
    let mut axes: Vec<Vector3<f64>> = na.into_iter().chain(nb).collect();
    for u in &ea {
        for v in &eb {
            let c = u.cross(v);
            let n = c.norm();
            if n > 1e-9 {
                axes.push(c / n);
            }
        }
    }
    let span = |vs: &[Point3<f64>], l: &Vector3<f64>| {
        vs.iter().map(|p| p.coords.dot(l)).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| (lo.min(x), hi.max(x)))
    };
    let overlaps: Vec<f64> = axes
        .iter()
        .map(|l| {
            let ((a0, a1), (b0, b1)) = (span(&va, l), span(&vb, l));
            (a1 - b0).min(b1 - a0)
        })
        .collect();
    from_overlaps(&overlaps)
}

/// Exact signed distance of a prism (at the origin) and a cylinder at `rel` whose axis is
/// parallel to the prism's; `None` otherwise. Radially: the cylinder's radius less the signed
/// distance of its axis from the polygon.
fn cyl_prism(sides: u32, rp: f64, hp: f64, r: f64, height: f64, rel: &Pose) -> Option<f64> {
    let z = rel.rotation * Vector3::z();
    if z.z.abs() < PARALLEL {
        return None;
    }
    let c = rel.translation.vector;
    let axial = hp / 2.0 + height / 2.0 - c.z.abs();
    let (normals, a) = prism_sides(sides, rp);
    let inside = normals.iter().map(|n| n.dot(&c) - a).fold(f64::NEG_INFINITY, f64::max);
    let sd = if inside <= 0.0 {
        inside
    } else {
        // outside: the distance to the nearest side segment
        let corners = prism_corners(sides, rp, 0.0);
        let p = nalgebra::Vector2::new(c.x, c.y);
        corners
            .iter()
            .zip(corners.iter().cycle().skip(1))
            .map(|(u, v)| {
                let (u, v) = (nalgebra::Vector2::new(u.x, u.y), nalgebra::Vector2::new(v.x, v.y));
                let t = ((p - u).dot(&(v - u)) / (v - u).norm_squared()).clamp(0.0, 1.0);
                (p - (u + (v - u) * t)).norm()
            })
            .fold(f64::INFINITY, f64::min)
    };
    Some(from_overlaps(&[axial, r - sd]))
}

/// Exact signed distance of a box (half extents `h`, at the origin) and a cylinder at `rel`
/// whose axis is parallel to one of the box's axes; `None` otherwise.
fn cyl_box(h: &Vector3<f64>, r: f64, height: f64, rel: &Pose) -> Option<f64> {
    let z = rel.rotation * Vector3::z();
    let k = (0..3).find(|&i| z[i].abs() >= PARALLEL)?;
    let (u, v) = ((k + 1) % 3, (k + 2) % 3);
    let c = rel.translation.vector;
    let axial = h[k] + height / 2.0 - c[k].abs();
    let (qu, qv) = (c[u].abs() - h[u], c[v].abs() - h[v]);
    let outside = (qu.max(0.0).powi(2) + qv.max(0.0).powi(2)).sqrt();
    let sd_rect = outside + qu.max(qv).min(0.0);
    let radial = r - sd_rect;
    Some(from_overlaps(&[axial, radial]))
}

/// Sample points on the surface of a primitive grown by `grow` (shrunk when negative), in
/// the outer frame: for a cylinder a 73 x 65 grid on its side and 6 rings of 36 points on
/// each cap; for a block a 25 x 25 grid on each face; for a prism a 25 x 25 grid on each side
/// and, on each cap, 6 shrunk copies of its outline with 12 points a side.
pub(crate) fn surface_points(shape: &Primitive, pose: &Pose, grow: f64) -> Vec<Point3<f64>> {
    let mut out = Vec::new();
    match shape {
        Primitive::Cylinder { radius, height } => {
            let (r, hz) = (radius + grow, height / 2.0 + grow);
            let (na, nz) = (72, 64);
            for k in 0..=nz {
                let z = -hz + 2.0 * hz * k as f64 / nz as f64;
                for (c, sn) in unit_circle(na) {
                    out.push(pose * Point3::new(r * c, r * sn, z));
                }
            }
            for z in [-hz, hz] {
                for ring in 0..6 {
                    let rr = r * ring as f64 / 5.0;
                    for (c, sn) in unit_circle(36) {
                        out.push(pose * Point3::new(rr * c, rr * sn, z));
                    }
                }
            }
        }
        Primitive::Block { size } => {
            let h = size / 2.0 + Vector3::repeat(grow);
            let n = 24;
            for axis in 0..3 {
                for side in [-1.0, 1.0] {
                    for u in 0..=n {
                        for v in 0..=n {
                            let mut p = Vector3::zeros();
                            p[axis] = side * h[axis];
                            let (ua, va) = ((axis + 1) % 3, (axis + 2) % 3);
                            p[ua] = -h[ua] + 2.0 * h[ua] * u as f64 / n as f64;
                            p[va] = -h[va] + 2.0 * h[va] * v as f64 / n as f64;
                            out.push(pose * Point3::from(p));
                        }
                    }
                }
            }
        }
        Primitive::Prism { sides, radius, height } => {
            // grown by `grow` on every face: the sides move out by it, the corners by grow / cos(pi / n)
            let (_, a) = prism_sides(*sides, *radius);
            let r = radius * (a + grow) / a;
            let hz = height / 2.0 + grow;
            let corners = prism_corners(*sides, r, 0.0);
            let n = 24;
            for (u, v) in corners.iter().zip(corners.iter().cycle().skip(1)) {
                for i in 0..=n {
                    let along = u + (v - u) * (i as f64 / n as f64);
                    for k in 0..=n {
                        let z = -hz + 2.0 * hz * k as f64 / n as f64;
                        out.push(pose * Point3::new(along.x, along.y, z));
                    }
                }
                for z in [-hz, hz] {
                    for ring in 0..6 {
                        let f = ring as f64 / 5.0;
                        for i in 0..12 {
                            let p = u + (v - u) * (i as f64 / 12.0);
                            out.push(pose * Point3::new(p.x * f, p.y * f, z));
                        }
                    }
                }
            }
        }
    }
    out
}

/// Sample points along the rims of a cylindrical hole (at `hole_pose`) in a base primitive
/// (at `base_pose`): circles of radius r + `t`, 360 points each, at hole-axis heights just
/// inside where the axis leaves the base (`t` plus 0 to 0.4 mm). Empty for a block hole or
/// when the axis misses the base.
pub(crate) fn rim_points(
    hole: &Primitive,
    hole_pose: &Pose,
    base: &Primitive,
    base_pose: &Pose,
    t: f64,
) -> Vec<Point3<f64>> {
    let mut out = Vec::new();
    let Primitive::Cylinder { radius, .. } = hole else { return out };
    let origin = hole_pose * Point3::origin();
    let axis = hole_pose * Vector3::z();
    let Some((b0, b1)) = clip_line(base, base_pose, &origin, &axis) else { return out };
    let r = radius + t;
    for inset in [0.0, 0.01, 0.02, 0.05, 0.1, 0.2, 0.4] {
        for z in [b1 - t - inset, b0 + t + inset] {
            for (c, sn) in unit_circle(360) {
                out.push(hole_pose * Point3::new(r * c, r * sn, z));
            }
        }
    }
    out
}

/// `n` points evenly around the unit circle, `(cos, sin)`, computed once per `n`.
fn unit_circle(n: usize) -> impl Iterator<Item = (f64, f64)> {
    use std::sync::OnceLock;
    static TABLES: OnceLock<std::sync::Mutex<std::collections::HashMap<usize, &'static [(f64, f64)]>>> = OnceLock::new();
    let tables = TABLES.get_or_init(Default::default);
    let table: &'static [(f64, f64)] = {
        let mut t = tables.lock().unwrap_or_else(|e| e.into_inner());
        t.entry(n)
            .or_insert_with(|| {
                let v: Vec<(f64, f64)> = (0..n).map(|j| (j as f64 * std::f64::consts::TAU / n as f64).sin_cos()).map(|(s, c)| (c, s)).collect();
                Box::leak(v.into_boxed_slice())
            })
    };
    table.iter().copied()
}
