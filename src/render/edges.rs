//! The 3D edges of cells for one view: the twelve edges of a block, a cylinder's two rims as
//! exact circles and its two silhouette lines (where the side turns away from the viewer),
//! and each hole's rims and wall silhouettes; and the projection of visible runs to strokes.

use std::f64::consts::TAU;

use nalgebra::{Point3, Vector3};

use super::body::{clip_prim_line, Cell, Prim};
use super::camera::Camera;
use super::{Bounds, Stroke};
use crate::world::Primitive;

/// A curve in the world, parametrised by t in [0, 1] (a circle is periodic in t).
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Curve {
    Segment(Point3<f64>, Point3<f64>),
    /// `center + radius (cos 2πt u + sin 2πt w)`, u and w orthonormal.
    Circle { center: Point3<f64>, u: Vector3<f64>, w: Vector3<f64>, radius: f64 },
}

impl Curve {
    pub fn point(&self, t: f64) -> Point3<f64> {
        match self {
            Curve::Segment(a, b) => a + (b - a) * t,
            Curve::Circle { center, u, w, radius } => {
                let th = TAU * t;
                center + (u * th.cos() + w * th.sin()) * *radius
            }
        }
    }

    /// Length in the world.
    pub fn length(&self) -> f64 {
        match self {
            Curve::Segment(a, b) => (b - a).norm(),
            Curve::Circle { radius, .. } => TAU * radius,
        }
    }

    pub fn periodic(&self) -> bool {
        matches!(self, Curve::Circle { .. })
    }

    /// Adds the curve's projection to `b`.
    pub fn extend_bounds(&self, cam: &Camera, b: &mut Bounds) {
        let n = if self.periodic() { 64 } else { 1 };
        for i in 0..=n {
            b.add(cam.project(&self.point(i as f64 / n as f64)));
        }
    }
}

/// An edge of cell `cell`; `feature` when it bounds one of the cell's holes.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Edge {
    pub cell: usize,
    pub curve: Curve,
    pub feature: bool,
}

/// Every edge of every cell, in cell order: the primitive's edges, then each hole's.
pub(crate) fn edges(cells: &[Cell], cam: &Camera) -> Vec<Edge> {
    let mut out = Vec::new();
    for (i, c) in cells.iter().enumerate() {
        for curve in prim_edges(&c.base, cam) {
            out.push(Edge { cell: i, curve, feature: false });
        }
        for h in &c.holes {
            for curve in hole_edges(&c.base, h, cam) {
                out.push(Edge { cell: i, curve, feature: true });
            }
        }
    }
    out
}

/// A block's twelve edges, a cylinder's rims and silhouettes over its whole height, a prism's
/// outlines and side edges.
fn prim_edges(p: &Prim, cam: &Camera) -> Vec<Curve> {
    match &p.shape {
        Primitive::Block { size } => block_edges(p, size),
        Primitive::Cylinder { radius, height } => cylinder_edges(p, *radius, -height / 2.0, height / 2.0, cam),
        Primitive::Prism { sides, radius, height } => prism_edges(p, *sides, *radius, -height / 2.0, height / 2.0),
    }
}

/// A prism's outline at local z0 and z1 and its n edges along Z between them.
fn prism_edges(p: &Prim, sides: u32, radius: f64, z0: f64, z1: f64) -> Vec<Curve> {
    let (lo, hi) = (crate::solid::prism_corners(sides, radius, z0), crate::solid::prism_corners(sides, radius, z1));
    let at = |c: &Point3<f64>| p.pose * c;
    let mut out = Vec::with_capacity(3 * sides as usize);
    for ring in [&lo, &hi] {
        for (a, b) in ring.iter().zip(ring.iter().cycle().skip(1)) {
            out.push(Curve::Segment(at(a), at(b)));
        }
    }
    for (a, b) in lo.iter().zip(&hi) {
        out.push(Curve::Segment(at(a), at(b)));
    }
    out
}

fn block_edges(p: &Prim, size: &Vector3<f64>) -> Vec<Curve> {
    let h = size / 2.0;
    let corner = |sx: f64, sy: f64, sz: f64| p.pose * Point3::new(sx * h.x, sy * h.y, sz * h.z);
    let mut out = Vec::with_capacity(12);
    for a in [-1.0, 1.0] {
        for b in [-1.0, 1.0] {
            out.push(Curve::Segment(corner(-1.0, a, b), corner(1.0, a, b)));
            out.push(Curve::Segment(corner(a, -1.0, b), corner(a, 1.0, b)));
            out.push(Curve::Segment(corner(a, b, -1.0), corner(a, b, 1.0)));
        }
    }
    out
}

/// Rims at local z0 and z1 and, unless the view is along the axis, the two silhouette lines.
fn cylinder_edges(p: &Prim, radius: f64, z0: f64, z1: f64, cam: &Camera) -> Vec<Curve> {
    let u = p.pose.rotation * Vector3::x();
    let w = p.pose.rotation * Vector3::y();
    let a = p.pose.rotation * Vector3::z();
    let at = |z: f64| p.pose * Point3::new(0.0, 0.0, z);
    let mut out = vec![
        Curve::Circle { center: at(z0), u, w, radius },
        Curve::Circle { center: at(z1), u, w, radius },
    ];
    let s = a.cross(&cam.toward);
    if s.norm() > 1e-9 {
        let s = s.normalize() * radius;
        out.push(Curve::Segment(at(z0) + s, at(z1) + s));
        out.push(Curve::Segment(at(z0) - s, at(z1) - s));
    }
    out
}

/// The edges a hole cuts into a base primitive, over the part of its own Z axis that runs
/// inside the base. A cylindrical hole: the rim circles where its axis leaves the base
/// (openings) or where it ends inside (a socket's floor), and its wall's silhouettes between
/// them. A block- or prism-shaped (prismatic) hole: its rim outlines there and its wall edges
/// between them (the visibility test keeps what lies inside the base).
fn hole_edges(base: &Prim, h: &Prim, cam: &Camera) -> Vec<Curve> {
    let height = match &h.shape {
        Primitive::Block { size } => size.z,
        Primitive::Cylinder { height, .. } | Primitive::Prism { height, .. } => *height,
    };
    let o = h.pose * Point3::origin();
    let a = h.pose.rotation * Vector3::z();
    let Some((lo, hi)) = clip_prim_line(base, &o, &a, 0.0) else { return Vec::new() };
    let z0 = lo.max(-height / 2.0);
    let z1 = hi.min(height / 2.0);
    if z0 >= z1 {
        return Vec::new();
    }
    match &h.shape {
        Primitive::Block { size } => {
            let clipped = Prim { shape: h.shape.clone(), pose: h.pose * nalgebra::Translation3::new(0.0, 0.0, (z0 + z1) / 2.0) };
            block_edges(&clipped, &Vector3::new(size.x, size.y, z1 - z0))
        }
        Primitive::Cylinder { radius, .. } => cylinder_edges(h, *radius, z0, z1, cam),
        Primitive::Prism { sides, radius, .. } => prism_edges(h, *sides, *radius, z0, z1),
    }
}

/// The strokes of the runs `[t0, t1]` of a curve: lines for segments; for circles, cubic
/// Beziers of at most 90 degrees each (an affine image of a circle's arc, so the projected
/// ellipse is drawn as an ellipse).
pub(crate) fn strokes(curve: &Curve, runs: &[(f64, f64)], cam: &Camera) -> Vec<Stroke> {
    let mut out = Vec::new();
    for &(t0, t1) in runs {
        match curve {
            Curve::Segment(..) => {
                let (a, b) = (cam.project(&curve.point(t0)), cam.project(&curve.point(t1)));
                // a segment seen end-on is a point
                if (a[0] - b[0]).hypot(a[1] - b[1]) >= 0.005 {
                    out.push(Stroke::Line(a, b));
                }
            }
            Curve::Circle { center, u, w, radius } => {
                let n = ((t1 - t0) * 4.0 - 1e-9).ceil().max(1.0) as usize;
                let p = |th: f64| center + (u * th.cos() + w * th.sin()) * *radius;
                let tangent = |th: f64| (w * th.cos() - u * th.sin()) * *radius;
                for k in 0..n {
                    let a = TAU * (t0 + (t1 - t0) * k as f64 / n as f64);
                    let b = TAU * (t0 + (t1 - t0) * (k + 1) as f64 / n as f64);
                    let f = 4.0 / 3.0 * ((b - a) / 4.0).tan();
                    let p0 = p(a);
                    let p3 = p(b);
                    let (q0, q3) = (cam.project(&p0), cam.project(&p3));
                    let (q1, q2) = (cam.project(&(p0 + tangent(a) * f)), cam.project(&(p3 - tangent(b) * f)));
                    if [q1, q2, q3].iter().all(|q| (q[0] - q0[0]).hypot(q[1] - q0[1]) < 0.005) {
                        continue;
                    }
                    out.push(Stroke::Cubic(q0, q1, q2, q3));
                }
            }
        }
    }
    out
}
