//! The state facts after each command, as `ast::Atom`s with the step t (0 = initial) first,
//! and the pose <-> term conversion `pose([x, y, z], rot([ax, ay, az], deg))`.

use nalgebra::{Translation3, Unit, UnitQuaternion, Vector3};

use super::Emulator;
use crate::lang::ast::{Atom, Span, Term};
use crate::solid::{coaxial_axis_axis, facing_frame, fit_shaft_hole, Facing, Obstacle};
use crate::world::{PieceId, Pose};

/// The state relations; `crate::vocab::relations` has each one's signature.
pub use crate::vocab::relations::{COAXIAL, EMPTY, FACING, FIT, GRIPPER, HOLDING, HOTSPOT, INSERTED, ON, POSE, TRAVEL, UPRIGHT};

use crate::lang::term::round6;

fn num(x: f64) -> Term {
    Term::num(round6(x))
}

fn triple(v: &Vector3<f64>) -> Term {
    Term::list(vec![num(v.x), num(v.y), num(v.z)])
}

/// The term of a pose: `pose([x, y, z], rot([ax, ay, az], deg))`, axis-angle with a unit axis
/// and deg in (0, 180] (the axis's first non-zero component positive at 180), the rot
/// omitted for the identity; numbers rounded to 1e-6.
pub fn pose_term(pose: &Pose) -> Term {
    let pos = triple(&pose.translation.vector);
    let rot = pose.rotation.axis_angle().and_then(|(axis, angle)| {
        let deg = round6(angle.to_degrees());
        if deg == 0.0 {
            return None;
        }
        let mut a = axis.into_inner();
        if deg >= 180.0 {
            if let Some(first) = a.iter().copied().find(|c| c.abs() > 1e-9) {
                if first < 0.0 {
                    a = -a;
                }
            }
        }
        Some(Term::app("rot", vec![triple(&a), Term::num(deg)]))
    });
    match rot {
        Some(r) => Term::app("pose", vec![pos, r]),
        None => Term::app("pose", vec![pos]),
    }
}

/// Why a term is not a pose.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("expected {expected}, found {found}")]
pub struct PoseTermError {
    pub expected: &'static str,
    pub found: &'static str,
    pub span: Span,
}

fn expect(expected: &'static str, t: &Term) -> PoseTermError {
    PoseTermError { expected, found: t.describe(), span: t.span() }
}

fn vec3(t: &Term) -> Result<Vector3<f64>, PoseTermError> {
    match t {
        Term::List(items, _) => match items.as_slice() {
            [Term::Num(x, _), Term::Num(y, _), Term::Num(z, _)] => Ok(Vector3::new(*x, *y, *z)),
            _ => Err(expect("a list of three numbers", t)),
        },
        _ => Err(expect("a list of three numbers", t)),
    }
}

/// The pose a term `pose([x, y, z])` or `pose([x, y, z], rot([ax, ay, az], deg))` denotes.
pub fn pose_from_term(t: &Term) -> Result<Pose, PoseTermError> {
    let Term::Compound(f, args, _) = t else { return Err(expect("pose(..)", t)) };
    if f != "pose" {
        return Err(expect("pose(..)", t));
    }
    let (pos, rot) = match args.as_slice() {
        [p] => (vec3(p)?, UnitQuaternion::identity()),
        [p, r @ Term::Compound(g, rargs, _)] if g == "rot" => match rargs.as_slice() {
            [axis, Term::Num(deg, _)] => {
                let a = vec3(axis)?;
                if a.norm().is_nan() || a.norm() <= 0.0 {
                    return Err(expect("a non-zero rotation axis", axis));
                }
                (vec3(p)?, UnitQuaternion::from_axis_angle(&Unit::new_normalize(a), deg.to_radians()))
            }
            _ => return Err(expect("rot([ax, ay, az], deg)", r)),
        },
        _ => return Err(expect("pose([x, y, z]) or pose([x, y, z], rot(..))", t)),
    };
    Ok(Pose::from_parts(Translation3::from(pos), rot))
}

fn facing_sym(f: Facing) -> Option<&'static str> {
    match f {
        Facing::Up => Some("up"),
        Facing::Down => Some("down"),
        Facing::Side => None,
    }
}

/// An axis of a feature in the world, with the piece and feature names.
struct Axis<'a> {
    piece: usize,
    feature: &'a str,
    world: Pose,
}

pub(super) fn state_facts(emu: &Emulator, t: u32) -> Vec<Atom> {
    let model = emu.model();
    let tol = model.tolerances();
    let poses = emu.poses();
    let tn = Term::num(f64::from(t));
    let sym = |s: &str| Term::sym(s);
    let mut out = Vec::new();
    let mut fact = |pred: &str, mut args: Vec<Term>| {
        args.insert(0, tn.clone());
        out.push(Atom::new(pred, args));
    };
    for (i, pose) in poses.iter().enumerate() {
        fact(POSE, vec![sym(emu.name(PieceId(i as u32))), pose_term(pose)]);
    }
    fact(HOTSPOT, vec![pose_term(emu.hotspot())]);
    fact(GRIPPER, vec![sym(if emu.is_open() { "open" } else { "closed" })]);
    match emu.holding() {
        Some(p) => fact(HOLDING, vec![sym(emu.name(p))]),
        None => fact(EMPTY, vec![]),
    }
    let boxes = model.aabb_pieces(poses);
    for i in 0..poses.len() {
        let p = PieceId(i as u32);
        if Some(p) == emu.holding() {
            continue;
        }
        for s in model.support_piece_pieces_boxed(p, poses, &boxes) {
            let support = match s {
                Obstacle::Table => "table",
                Obstacle::Piece(q) => emu.name(q),
            };
            fact(ON, vec![sym(emu.name(p)), sym(support)]);
        }
    }
    for (i, pose) in poses.iter().enumerate() {
        if facing_frame(pose, tol) == Facing::Up {
            fact(UPRIGHT, vec![sym(emu.name(PieceId(i as u32)))]);
        }
    }
    for i in 0..poses.len() {
        let p = PieceId(i as u32);
        let Some(pose) = poses.get(i) else { continue };
        for (feature, f) in model.facing_piece(p, pose) {
            if let Some(dir) = facing_sym(f) {
                fact(FACING, vec![sym(emu.name(p)), sym(feature), sym(dir)]);
            }
        }
    }
    let mut axes: Vec<Axis> = Vec::new();
    for (i, (pm, pose)) in model.pieces().iter().zip(poses).enumerate() {
        for h in pm.holes() {
            axes.push(Axis { piece: i, feature: &h.name, world: pose * h.axis });
        }
        for s in pm.shafts() {
            axes.push(Axis { piece: i, feature: &s.name, world: pose * s.axis });
        }
    }
    for a in &axes {
        for b in axes.iter().filter(|b| b.piece != a.piece) {
            if coaxial_axis_axis(&a.world, &b.world, tol) {
                fact(
                    COAXIAL,
                    vec![
                        sym(emu.name(PieceId(a.piece as u32))),
                        sym(a.feature),
                        sym(emu.name(PieceId(b.piece as u32))),
                        sym(b.feature),
                    ],
                );
            }
        }
    }
    // fit(t, p, shaft, q, hole, kind) :- shaft of p, hole of q, p != q.
    // inserted(t, p, shaft, q, hole, depth) and travel(t, q, hole, p, shaft, ..) likewise.
    let mut travels = Vec::new();
    for (i, (pm, ppose)) in model.pieces().iter().zip(poses).enumerate() {
        for (j, (qm, qpose)) in model.pieces().iter().zip(poses).enumerate() {
            if i == j {
                continue;
            }
            let (p, q) = (PieceId(i as u32), PieceId(j as u32));
            for s in pm.shafts() {
                for h in qm.holes() {
                    let (pn, qn) = (emu.name(p), emu.name(q));
                    let fit = fit_shaft_hole(s, h, tol);
                    fact(FIT, vec![sym(pn), sym(&s.name), sym(qn), sym(&h.name), sym(fit.symbol())]);
                    if let Some(depth) = model.inserted_shaft_hole(s, ppose, h, qpose) {
                        fact(INSERTED, vec![sym(pn), sym(&s.name), sym(qn), sym(&h.name), num(depth)]);
                        if let Some(tr) = model.travel_hole_shaft(q, h, p, s, poses) {
                            travels.push(vec![
                                sym(qn),
                                sym(&h.name),
                                sym(pn),
                                sym(&s.name),
                                num(tr.lo),
                                sym(tr.lo_kind.symbol()),
                                num(tr.hi),
                                sym(tr.hi_kind.symbol()),
                            ]);
                        }
                    }
                }
            }
        }
    }
    for args in travels {
        fact(TRAVEL, args);
    }
    out
}
