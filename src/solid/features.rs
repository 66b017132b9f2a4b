//! Precomputed surfaces (faces of positive primitives) and features (sockets, bores, shafts)
//! of a normalised piece, all in the piece frame.

use nalgebra::{Point3, Translation3, UnitQuaternion, Vector3};

use super::csg::Normal;
use super::prim::{self, Prim};
use super::{Hole, HoleKind, Profile, Shaft, SolidErrorKind, Surface};
use crate::world::{Pose, Primitive};

/// How far beyond an end cap we look for another primitive covering it (mm).
const COVER_PROBE: f64 = 1e-3;
/// Slack of the geometric comparisons of feature detection (mm).
const EPS: f64 = 1e-6;

/// Surfaces, holes and shafts of a normalised piece. A feature's name is its identity in
/// every fact (`facing(A, socket, up)`), so the names are unique: an unnamed hole or shaft
/// gets the first numbered name (`socket`, `socket2`, ..) no other feature has, and a name
/// two features share (two `named(..)` alike, or a hole named like a face: `left`) is an
/// error naming it and what bears it.
pub(crate) fn derive(n: &Normal) -> Result<(Vec<Surface>, Vec<Hole>, Vec<Shaft>), SolidErrorKind> {
    let surfaces = surfaces(n);
    let mut taken: Vec<String> = surfaces.iter().map(|s| s.name.clone()).collect();
    taken.extend(n.negs.iter().chain(&n.prims).filter_map(|p| p.name.clone()));
    let holes = holes(n, &taken);
    let shafts = shafts(n, &taken);
    let kinds = surfaces
        .iter()
        .map(|s| (s.name.as_str(), "face"))
        .chain(holes.iter().map(|h| (h.name.as_str(), "hole")))
        .chain(shafts.iter().map(|s| (s.name.as_str(), "shaft")));
    let mut seen: Vec<(&str, &str)> = Vec::new();
    for (name, kind) in kinds {
        if let Some((_, first)) = seen.iter().find(|(n, _)| *n == name) {
            let what = if *first == kind { format!("two {kind}s") } else { format!("a {first} and a {kind}") };
            return Err(SolidErrorKind::DuplicateFeature { name: name.to_string(), what });
        }
        seen.push((name, kind));
    }
    Ok((surfaces, holes, shafts))
}

fn rot(axis: Vector3<f64>, deg: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(axis), deg.to_radians())
}

fn frame(t: Vector3<f64>, r: UnitQuaternion<f64>) -> Pose {
    Pose::from_parts(Translation3::from(t), r)
}

/// The local faces of a primitive: name, frame in the primitive frame, flat.
fn faces(shape: &Primitive) -> Vec<(String, Pose, bool)> {
    let x = Vector3::x();
    let y = Vector3::y();
    match shape {
        Primitive::Block { size } => {
            let h = size / 2.0;
            vec![
                ("top", frame(Vector3::new(0.0, 0.0, h.z), UnitQuaternion::identity()), true),
                ("bottom", frame(Vector3::new(0.0, 0.0, -h.z), rot(x, 180.0)), true),
                ("right", frame(Vector3::new(h.x, 0.0, 0.0), rot(y, 90.0)), true),
                ("left", frame(Vector3::new(-h.x, 0.0, 0.0), rot(y, -90.0)), true),
                ("back", frame(Vector3::new(0.0, h.y, 0.0), rot(x, -90.0)), true),
                ("front", frame(Vector3::new(0.0, -h.y, 0.0), rot(x, 90.0)), true),
            ]
            .into_iter()
            .map(|(n, f, flat)| (n.to_string(), f, flat))
            .collect()
        }
        Primitive::Cylinder { radius, height } => vec![
            ("top".to_string(), frame(Vector3::new(0.0, 0.0, height / 2.0), UnitQuaternion::identity()), true),
            ("bottom".to_string(), frame(Vector3::new(0.0, 0.0, -height / 2.0), rot(x, 180.0)), true),
            // Z = local +X (outward), X = local +Z (the primary axis).
            (
                "side".to_string(),
                frame(
                    Vector3::new(*radius, 0.0, 0.0),
                    UnitQuaternion::from_basis_unchecked(&[Vector3::z(), -Vector3::y(), Vector3::x()]),
                ),
                false,
            ),
        ],
        Primitive::Prism { sides, radius, height } => {
            let a = radius * (std::f64::consts::PI / f64::from(*sides)).cos();
            let mut out = vec![
                ("top".to_string(), frame(Vector3::new(0.0, 0.0, height / 2.0), UnitQuaternion::identity()), true),
                ("bottom".to_string(), frame(Vector3::new(0.0, 0.0, -height / 2.0), rot(x, 180.0)), true),
            ];
            // side k + 1 faces 360 k / n degrees about Z: its frame is the +X side's turned so
            for k in 0..*sides as usize {
                let t = std::f64::consts::TAU * k as f64 / f64::from(*sides);
                let turn = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), t);
                out.push((format!("side{}", k + 1), frame(Vector3::new(a * t.cos(), a * t.sin(), 0.0), turn * rot(y, 90.0)), true));
            }
            out
        }
    }
}

fn surfaces(n: &Normal) -> Vec<Surface> {
    let single = n.prims.len() == 1;
    let mut out = Vec::new();
    for (i, p) in n.prims.iter().enumerate() {
        let pname = p.name.clone().unwrap_or_else(|| format!("p{i}"));
        for (face, f, flat) in faces(&p.shape) {
            let name = if single { face } else { format!("{pname}_{face}") };
            out.push(Surface { name, frame: p.pose * f, flat });
        }
    }
    out
}

/// `base`, `base2`, `base3`, ...
fn numbered(base: &str, k: usize) -> String {
    if k <= 1 {
        base.to_string()
    } else {
        format!("{base}{k}")
    }
}

/// The next numbered name after the `*k`th (counting on) that `taken` does not hold.
fn fresh(base: &str, k: &mut usize, taken: &[String]) -> String {
    loop {
        *k += 1;
        let name = numbered(base, *k);
        if !taken.contains(&name) {
            return name;
        }
    }
}

fn profile_of(shape: &Primitive) -> (Profile, f64) {
    Profile::of(shape)
}

/// Points on a profile's boundary at height `z` of its frame: eight around a circle, the
/// corners and side midpoints of a polygon.
fn wall_points(profile: &Profile, z: f64) -> Vec<Point3<f64>> {
    match *profile {
        Profile::Regular { .. } => {
            let c = profile.corners();
            c.iter()
                .zip(c.iter().cycle().skip(1))
                .flat_map(|(a, b)| [Point3::new(a.x, a.y, z), Point3::new((a.x + b.x) / 2.0, (a.y + b.y) / 2.0, z)])
                .collect()
        }
        Profile::Round { radius } => (0..8)
            .map(|k| {
                let a = k as f64 * std::f64::consts::FRAC_PI_4;
                Point3::new(radius * a.cos(), radius * a.sin(), z)
            })
            .collect(),
        Profile::Rect { half_x, half_y } => [(1.0, 0.0), (1.0, 1.0), (0.0, 1.0), (-1.0, 1.0), (-1.0, 0.0), (-1.0, -1.0), (0.0, -1.0), (1.0, -1.0)]
            .iter()
            .map(|(sx, sy)| Point3::new(sx * half_x, sy * half_y, z))
            .collect(),
    }
}

fn holes(n: &Normal, taken: &[String]) -> Vec<Hole> {
    let mut out = Vec::new();
    let (mut sockets, mut bores) = (0, 0);
    for (ni, neg) in n.negs.iter().enumerate() {
        let (profile, height) = profile_of(&neg.shape);
        let bases: Vec<&Prim> = n
            .cells
            .iter()
            .filter(|c| c.holes.contains(&ni))
            .filter_map(|c| n.prims.get(c.prim))
            .collect();
        let origin = neg.pose * Point3::origin();
        let axis = neg.pose * Vector3::z();
        // Axial interval (hole-frame z) where the axis runs inside the base primitives.
        let mut span: Option<(f64, f64)> = None;
        for b in &bases {
            if let Some((s0, s1)) = prim::clip_line(&b.shape, &b.pose, &origin, &axis) {
                span = Some(match span {
                    None => (s0, s1),
                    Some((a0, a1)) => (a0.min(s0), a1.max(s1)),
                });
            }
        }
        let Some((b0, b1)) = span else { continue };
        let lo = b0.max(-height / 2.0);
        let hi = b1.min(height / 2.0);
        if hi - lo <= EPS {
            continue;
        }
        // A side cut: the hole's wall is not all inside the solid halfway down.
        let mid = (lo + hi) / 2.0;
        let wall_inside = wall_points(&profile, mid).iter().all(|p| {
            let x = neg.pose * p;
            bases.iter().any(|b| prim::depth_at(&b.shape, &b.pose, &x) > -EPS)
        });
        if !wall_inside {
            continue;
        }
        let open_hi = height / 2.0 >= b1 - EPS;
        let open_lo = -height / 2.0 <= b0 + EPS;
        let (kind, at, outward) = match (open_lo, open_hi) {
            (true, true) => (HoleKind::Bore, hi, false),
            (false, true) => (HoleKind::Socket, hi, false),
            (true, false) => (HoleKind::Socket, lo, true),
            (false, false) => continue,
        };
        let r = if outward { neg.pose.rotation * rot(Vector3::x(), 180.0) } else { neg.pose.rotation };
        let centre = neg.pose * Point3::new(0.0, 0.0, at);
        let name = match (&neg.name, kind) {
            (Some(nm), _) => nm.clone(),
            (None, HoleKind::Socket) => fresh("socket", &mut sockets, taken),
            (None, HoleKind::Bore) => fresh("bore", &mut bores, taken),
        };
        out.push(Hole { name, kind, axis: frame(centre.coords, r), radius: profile.inscribed(), profile, depth: hi - lo });
    }
    out
}

fn shafts(n: &Normal, taken: &[String]) -> Vec<Shaft> {
    let mut out = Vec::new();
    let mut unnamed = 0;
    for (i, p) in n.prims.iter().enumerate() {
        let (profile, height) = profile_of(&p.shape);
        let covered = |z: f64| {
            let x = p.pose * Point3::new(0.0, 0.0, z);
            n.prims
                .iter()
                .enumerate()
                .any(|(j, q)| j != i && prim::depth_at(&q.shape, &q.pose, &x) > 0.0)
        };
        let top_free = !covered(height / 2.0 + COVER_PROBE);
        let bottom_free = !covered(-height / 2.0 - COVER_PROBE);
        let tip_at_bottom = bottom_free && !top_free;
        // A block or a prism is a shaft only where it stands out of another primitive of the
        // piece (one end cap covered, the other free), at least as long along its Z as it is
        // wide: a square or hexagonal peg's shaft under its head, not a lone box nor a flat cap.
        let wide = match p.shape {
            Primitive::Block { size } => Some(size.x.max(size.y)),
            Primitive::Prism { .. } => Some(2.0 * profile.inscribed()),
            Primitive::Cylinder { .. } => None,
        };
        if let Some(w) = wide {
            if top_free == bottom_free || height < w {
                continue;
            }
        }
        let (z, r) = if tip_at_bottom {
            (-height / 2.0, p.pose.rotation * rot(Vector3::x(), 180.0))
        } else {
            (height / 2.0, p.pose.rotation)
        };
        let centre = p.pose * Point3::new(0.0, 0.0, z);
        let name = match &p.name {
            Some(nm) => nm.clone(),
            None => fresh("cylinder", &mut unnamed, taken),
        };
        out.push(Shaft {
            name,
            axis: frame(centre.coords, r),
            radius: profile.circumscribed(),
            profile,
            length: height,
            two_ended: top_free && bottom_free,
        });
    }
    out
}
