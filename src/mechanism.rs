//! Mechanism schemata (section 3.2): joint types as transforms between two hooks, their variables' bounds, and the check of an observed relative pose.
//!
//! A joint relates a hook (a frame fixed to one piece) to a hook on another by
//! `T = Trans(tx, ty, tz) * Rot(z, rz) * Rot(y, ry) * Rot(x, rx)`. The joint type (read from
//! `joint_type(NAME, [VARS])` facts) says which variables are free; the others are fixed, at
//! zero when the type requires it (a cylindrical joint's axis offsets) or at their observed
//! value (the depth at which a shaft sits). Hooks here are feature frames: a hole's frame at
//! its opening (Z out of the hole) and a shaft's tip frame turned to point along the hole's Z.

use crate::lang::ast::{Clause, Term};
use crate::solid::Model;
use crate::world::{Pose, Tolerances, World};
use nalgebra::{UnitQuaternion, Vector3};
use std::fmt;

/// One of the six variables of a joint transform.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Var {
    Tx,
    Ty,
    Tz,
    Rx,
    Ry,
    Rz,
}

impl Var {
    pub const ALL: [Var; 6] = [Var::Tx, Var::Ty, Var::Tz, Var::Rx, Var::Ry, Var::Rz];
    pub fn name(self) -> &'static str {
        match self {
            Var::Tx => "tx",
            Var::Ty => "ty",
            Var::Tz => "tz",
            Var::Rx => "rx",
            Var::Ry => "ry",
            Var::Rz => "rz",
        }
    }
    fn parse(s: &str) -> Option<Var> {
        Var::ALL.into_iter().find(|v| v.name() == s)
    }
    fn is_rotation(self) -> bool {
        matches!(self, Var::Rx | Var::Ry | Var::Rz)
    }
}

/// `joint_type(NAME, [free variables])`.
#[derive(Clone, Debug, PartialEq)]
pub struct JointType {
    pub name: String,
    pub free: Vec<Var>,
}

/// Read the joint types from knowledge clauses.
pub fn joint_types(clauses: &[Clause]) -> Vec<JointType> {
    clauses
        .iter()
        .filter(|c| c.head.pred == "joint_type" && c.body.is_empty())
        .filter_map(|c| match c.head.args.as_slice() {
            [Term::Sym(n, _), Term::List(vs, _)] => Some(JointType {
                name: n.clone(),
                free: vs.iter().filter_map(|v| if let Term::Sym(s, _) = v { Var::parse(s) } else { None }).collect(),
            }),
            _ => None,
        })
        .collect()
}

/// One end of a variable's range.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct End {
    pub value: f64,
    /// `true` hard (a solid is in the way), `false` soft (past it the mechanism comes apart).
    pub hard: bool,
}

/// A free variable's range; `None` ends are unbounded.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Range {
    pub lo: Option<End>,
    pub hi: Option<End>,
}

/// A hook: a frame fixed to a piece, named by the feature it sits on.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Hook {
    pub piece: String,
    pub feature: String,
    #[serde(skip)]
    pub frame: Pose,
}

/// A joint between two pieces, with its transform's variables.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Joint {
    pub kind: String,
    pub from: Hook,
    pub to: Hook,
    /// The observed value of each variable (mm, degrees).
    pub values: Vec<(Var, f64)>,
    /// Free variables with their ranges.
    pub free: Vec<(Var, Range)>,
    /// Whether the observed relative pose is one the joint's transform allows.
    pub holds: Result<(), String>,
}

/// The relative pose of `to` in `from`'s frame, as the six variables (rotations in degrees,
/// by `Rot(z) * Rot(y) * Rot(x)`).
pub fn variables(from: &Pose, to: &Pose) -> [f64; 6] {
    let rel = from.inverse() * to;
    let t = rel.translation.vector;
    let (rx, ry, rz) = rel.rotation.euler_angles();
    [t.x, t.y, t.z, rx.to_degrees(), ry.to_degrees(), rz.to_degrees()]
}

/// A hook on a shaft: its tip frame turned so that Z points along `along` (world).
pub fn shaft_hook(tip_world: &Pose, along: &Vector3<f64>) -> Pose {
    let z = tip_world.rotation * Vector3::z();
    if z.dot(along) >= 0.0 {
        *tip_world
    } else {
        tip_world * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
    }
}

impl Joint {
    /// A joint of type `ty` between hooks at these world frames; `fixed_zero` lists the
    /// variables the type requires to be zero; `ranges` gives the free variables' bounds.
    pub fn new(ty: &JointType, from: Hook, to: Hook, fixed_zero: &[Var], ranges: &[(Var, Range)], tol: &Tolerances) -> Joint {
        let v = variables(&from.frame, &to.frame);
        let values: Vec<(Var, f64)> = Var::ALL.iter().copied().zip(v).map(|(k, x)| (k, clean(x))).collect();
        let free: Vec<(Var, Range)> =
            ty.free.iter().map(|f| (*f, ranges.iter().find(|(k, _)| k == f).map(|(_, r)| *r).unwrap_or(Range { lo: None, hi: None }))).collect();
        let mut holds = Ok(());
        for (k, x) in &values {
            if fixed_zero.contains(k) && !ty.free.contains(k) {
                let limit = if k.is_rotation() { tol.align_angle_deg } else { tol.align_offset };
                if x.abs() > limit + 1e-9 {
                    holds = Err(format!("{} = {} but {} requires it to be 0", k.name(), crate::lang::fmt_num(*x), ty.name));
                    break;
                }
            }
        }
        if holds.is_ok() {
            for (k, r) in &free {
                let x = values.iter().find(|(j, _)| j == k).map(|(_, x)| *x).unwrap_or(0.0);
                let eps = tol.contact.max(1e-6) * 2.0;
                if r.lo.is_some_and(|e| x < e.value - eps) || r.hi.is_some_and(|e| x > e.value + eps) {
                    holds = Err(format!("{} = {} is outside its bounds", k.name(), crate::lang::fmt_num(x)));
                }
            }
        }
        Joint { kind: ty.name.clone(), from, to, values, free, holds }
    }
}

fn clean(x: f64) -> f64 {
    let y = (x * 1e3).round() / 1e3;
    if y == 0.0 {
        0.0
    } else {
        y
    }
}

impl fmt::Display for Joint {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: hooks {}.{} -> {}.{}; ", self.kind, self.from.piece, self.from.feature, self.to.piece, self.to.feature)?;
        let free: Vec<String> = self
            .free
            .iter()
            .map(|(k, r)| {
                let end = |e: Option<End>, inf: &str| match e {
                    Some(e) => format!("{} {}", crate::lang::fmt_num(e.value), if e.hard { "hard" } else { "soft" }),
                    None => inf.to_string(),
                };
                if r.lo.is_none() && r.hi.is_none() {
                    format!("{} free, unbounded", k.name())
                } else {
                    format!("{} free in [{}, {}]", k.name(), end(r.lo, "-inf"), end(r.hi, "inf"))
                }
            })
            .collect();
        let fixed: Vec<String> = self
            .values
            .iter()
            .filter(|(k, _)| !self.free.iter().any(|(j, _)| j == k))
            .map(|(k, x)| format!("{} = {}", k.name(), crate::lang::fmt_num(*x)))
            .collect();
        if free.is_empty() {
            write!(f, "no free variable")?;
        } else {
            write!(f, "{}", free.join(", "))?;
        }
        write!(f, "; fixed {}", fixed.join(", "))?;
        match &self.holds {
            Ok(()) => write!(f, "; the observed pose fits this transform"),
            Err(e) => write!(f, "; the observed pose does NOT fit: {e}"),
        }
    }
}

/// World frame of a hole `h` of piece `p` at `pose`, or of a shaft's tip.
pub fn feature_frame(world: &World, model: &Model, piece: &str, feature: &str, pose: &Pose) -> Option<(Pose, bool)> {
    let id = world.find(piece)?;
    let pm = model.piece(id)?;
    if let Some(h) = pm.hole(feature) {
        return Some((pose * h.axis, true));
    }
    pm.shaft(feature).map(|s| (pose * s.axis, false))
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};

    fn tol() -> Tolerances {
        Tolerances { contact: 0.01, snug_clearance: 0.5, loose_clearance: 1.0, align_offset: 0.1, align_angle_deg: 0.5 }
    }

    fn pose(x: f64, y: f64, z: f64, rz_deg: f64, rx_deg: f64) -> Pose {
        Pose::from_parts(
            Translation3::new(x, y, z),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), rz_deg.to_radians()) * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), rx_deg.to_radians()),
        )
    }

    fn hook(p: &str, frame: Pose) -> Hook {
        Hook { piece: p.into(), feature: "f".into(), frame }
    }

    /// Build a joint of `name` with `free` variables between `from` and `to`; `offsets` fixed
    /// at their observed value; expect it to hold or not.
    fn check(free: &[Var], offsets: &[Var], ranges: &[(Var, Range)], from: Pose, to: Pose, holds: bool) {
        let ty = JointType { name: "TestJoint".into(), free: free.to_vec() };
        let zero: Vec<Var> = Var::ALL.into_iter().filter(|v| !offsets.contains(v)).collect();
        let j = Joint::new(&ty, hook("P", from), hook("Q", to), &zero, ranges, &tol());
        assert_eq!(j.holds.is_ok(), holds, "{j}");
    }

    #[test]
    fn a_cylindrical_joint_allows_sliding_and_turning_only() {
        let cyl = [Var::Tz, Var::Rz];
        let base = pose(10.0, 20.0, 30.0, 0.0, 0.0);
        check(&cyl, &[], &[], base, base * pose(0.0, 0.0, -12.0, 73.0, 0.0), true);
        check(&cyl, &[], &[], base, base * pose(0.5, 0.0, -12.0, 0.0, 0.0), false); // off the axis
        check(&cyl, &[], &[], base, base * pose(0.0, 0.0, -12.0, 0.0, 3.0), false); // tilted
    }

    #[test]
    fn bounds_are_checked_with_their_kinds_printed() {
        let r = Range { lo: Some(End { value: -10.0, hard: true }), hi: Some(End { value: -5.0, hard: false }) };
        let base = pose(0.0, 0.0, 0.0, 0.0, 0.0);
        check(&[Var::Tz, Var::Rz], &[], &[(Var::Tz, r)], base, pose(0.0, 0.0, -7.0, 0.0, 0.0), true);
        check(&[Var::Tz, Var::Rz], &[], &[(Var::Tz, r)], base, pose(0.0, 0.0, -2.0, 0.0, 0.0), false);
        let ty = JointType { name: "CylindricalJoint".into(), free: vec![Var::Tz, Var::Rz] };
        let j = Joint::new(&ty, hook("P", base), hook("Q", pose(0.0, 0.0, -7.0, 0.0, 0.0)), &[Var::Tx, Var::Ty, Var::Rx, Var::Ry], &[(Var::Tz, r)], &tol());
        assert_eq!(
            j.to_string(),
            "CylindricalJoint: hooks P.f -> Q.f; tz free in [-10 hard, -5 soft], rz free, unbounded; fixed tx = 0, ty = 0, rx = 0, ry = 0; the observed pose fits this transform"
        );
    }

    #[test]
    fn a_rigid_joint_keeps_its_observed_offsets() {
        let base = pose(0.0, 0.0, 0.0, 0.0, 0.0);
        check(&[], &[Var::Tz, Var::Rz], &[], base, pose(0.0, 0.0, -20.0, 40.0, 0.0), true);
        check(&[], &[Var::Tz, Var::Rz], &[], base, pose(2.0, 0.0, -20.0, 40.0, 0.0), false);
    }

    #[test]
    fn the_eight_joint_types_are_read_from_facts() {
        let text = include_str!("../facts/schemata/joints.robbie");
        let m = crate::lang::parse(text, "joints.robbie").unwrap();
        let clauses: Vec<Clause> = m.items.iter().filter_map(|i| if let crate::lang::ast::Item::Clause(c) = i { Some(c.clone()) } else { None }).collect();
        let types = joint_types(&clauses);
        let names: Vec<&str> = types.iter().map(|t| t.name.as_str()).collect();
        assert_eq!(names, ["RigidJoint", "PrismaticJoint", "RevoluteJoint", "CylindricalJoint", "ScrewJoint", "UniversalJoint", "SphericalJoint", "NullJoint"]);
        let dof: Vec<usize> = types.iter().map(|t| t.free.len()).collect();
        assert_eq!(dof, [0, 1, 1, 2, 2, 2, 3, 6]);
    }
}
