//! The base facts the rules are given about an episode: its timeline, its pieces' features and its emulated states (`relations.rs` has each relation's signature).

use crate::lang::ast::{Atom, Term};
use crate::lang::term::round6;
use crate::solid::{fit_shaft_hole, HoleKind, Model, Shaft};
use crate::world::{Command, PieceId, Pose, Primitive, Solid, World};
use nalgebra::{Point3, Vector3};

use super::relations::{COMMAND, GAP, GRASPABLE, ON, POSE, REACH, HOLDS, HOLE, HOLE_DEPTH, HOLE_KIND, HOLE_RADIUS, HOLE_SHAPE, LAST, NEXT, PIECE, SHAFT, SHAFT_FIT, SHAFT_LENGTH, SHAFT_RADIUS, SHAFT_SHAPE, SHAFT_STOP, STEP};

/// `last(n)`, for the analyzer's final step.
pub fn last_fact(n: u32) -> Atom {
    Atom::new(LAST, vec![Term::num(n as f64)])
}

/// The kinds of command, as `command/2` names them.
pub const COMMAND_KINDS: &[&str] = &["open", "close", "move_to", "translate", "rotate"];

/// The kind of a command, as `command/2` names it.
pub fn command_kind(c: &Command) -> &'static str {
    match c {
        Command::Open => "open",
        Command::Close => "close",
        Command::MoveTo(_) => "move_to",
        Command::Translate { .. } => "translate",
        Command::Rotate { .. } => "rotate",
    }
}

/// Facts that do not change: pieces, features, step 0.
pub fn static_facts(world: &World, model: &Model) -> Vec<Atom> {
    let mut out = vec![Atom::new(STEP, vec![Term::num(0.0)])];
    for id in world.piece_ids() {
        let name = Term::sym(world.name(id));
        out.push(Atom::new(PIECE, vec![name.clone()]));
        if let Some(pm) = model.piece(id) {
            for h in pm.holes() {
                out.push(Atom::new(HOLE, vec![name.clone(), Term::sym(&h.name)]));
                let kind = match h.kind {
                    HoleKind::Socket => "socket",
                    HoleKind::Bore => "bore",
                };
                out.push(Atom::new(HOLE_KIND, vec![name.clone(), Term::sym(&h.name), Term::sym(kind)]));
            }
            for h in pm.holes() {
                if let Some(r) = model.plan_reach_piece_axis(id, &h.axis) {
                    out.push(Atom::new(REACH, vec![name.clone(), Term::sym(&h.name), num(r)]));
                }
                out.push(Atom::new(HOLE_DEPTH, vec![name.clone(), Term::sym(&h.name), num(h.depth)]));
                out.push(Atom::new(HOLE_RADIUS, vec![name.clone(), Term::sym(&h.name), num(h.radius)]));
                out.push(Atom::new(HOLE_SHAPE, vec![name.clone(), Term::sym(&h.name), Term::sym(h.profile.symbol())]));
            }
            for s in pm.shafts() {
                out.push(Atom::new(SHAFT, vec![name.clone(), Term::sym(&s.name)]));
                out.push(Atom::new(SHAFT_LENGTH, vec![name.clone(), Term::sym(&s.name), num(s.length)]));
                out.push(Atom::new(SHAFT_RADIUS, vec![name.clone(), Term::sym(&s.name), num(s.radius)]));
                out.push(Atom::new(SHAFT_SHAPE, vec![name.clone(), Term::sym(&s.name), Term::sym(s.profile.symbol())]));
                if let Some(r) = stop_radius(s, pm.shafts()) {
                    out.push(Atom::new(SHAFT_STOP, vec![name.clone(), Term::sym(&s.name), num(r)]));
                }
                for q in world.piece_ids().filter(|&q| q != id) {
                    for h in model.piece(q).map(|m| m.holes()).unwrap_or(&[]) {
                        let fit = fit_shaft_hole(s, h, &world.tolerances).symbol();
                        out.push(Atom::new(
                            SHAFT_FIT,
                            vec![name.clone(), Term::sym(&s.name), Term::sym(world.name(q)), Term::sym(&h.name), Term::sym(fit)],
                        ));
                    }
                }
            }
        }
        if let Some((dx, dy)) = footprint(&world.piece(id).solid) {
            if dx.min(dy) <= world.gripper.max_opening {
                out.push(Atom::new(GRASPABLE, vec![name.clone()]));
            }
        }
    }
    out
}

fn num(x: f64) -> Term {
    Term::num(round6(x))
}

/// The circumscribed radius of a wider coaxial shaft (a cylinder, or a prismatic shaft) that
/// `s`'s root end rests against, if any.
fn stop_radius(s: &Shaft, all: &[Shaft]) -> Option<f64> {
    let z = s.axis.rotation * Vector3::z();
    let root = s.axis * Point3::new(0.0, 0.0, -s.length);
    all.iter()
        .filter(|o| o.name != s.name && o.radius > s.radius)
        .filter(|o| {
            let oz = o.axis.rotation * Vector3::z();
            let tip = o.axis.translation.vector;
            let other_end = tip - oz * o.length;
            // parallel axes on one line, one end of o at s's root, o lying beyond the root
            let on_line = |p: &Vector3<f64>| (p - root.coords - z * z.dot(&(p - root.coords))).norm() < 1e-6;
            oz.cross(&z).norm() < 1e-6
                && on_line(&tip)
                && [tip, other_end].iter().any(|e| (e - root.coords).norm() < 1e-6)
                && [tip, other_end].iter().all(|e| z.dot(&(e - root.coords)) <= 1e-6)
        })
        .map(|o| o.radius)
        .fold(None, |m: Option<f64>, r| Some(m.map_or(r, |m| m.max(r))))
}

/// Extent of a solid along its own X and Y axes (bounding box of its positive primitives).
fn footprint(s: &Solid) -> Option<(f64, f64)> {
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    bounds(s, &crate::world::Pose::identity(), &mut lo, &mut hi);
    (lo.x.is_finite() && hi.x.is_finite()).then(|| (hi.x - lo.x, hi.y - lo.y))
}

fn bounds(s: &Solid, at: &crate::world::Pose, lo: &mut Vector3<f64>, hi: &mut Vector3<f64>) {
    match s {
        Solid::Primitive { prim, .. } => {
            let h = match prim {
                Primitive::Block { size } => size / 2.0,
                Primitive::Cylinder { radius, height } | Primitive::Prism { radius, height, .. } => Vector3::new(*radius, *radius, height / 2.0),
            };
            for corner in 0..8 {
                let c = Vector3::new(
                    if corner & 1 == 0 { -h.x } else { h.x },
                    if corner & 2 == 0 { -h.y } else { h.y },
                    if corner & 4 == 0 { -h.z } else { h.z },
                );
                let w = at * Point3::from(c);
                *lo = lo.inf(&w.coords);
                *hi = hi.sup(&w.coords);
            }
        }
        Solid::Placed { solid, pose } => bounds(solid, &(at * pose), lo, hi),
        Solid::Union(parts) => parts.iter().for_each(|p| bounds(p, at, lo, hi)),
        Solid::Difference { base, .. } => bounds(base, at, lo, hi),
    }
}

/// `gap(t, x, q, h, d)` for each piece x that rests on a piece q with holes (`on` of `state`,
/// the emulator's facts after command t, at the poses its `pose` facts give): how far x is in
/// plan view from the axis of each hole h of q, through its opening that faces up most.
pub fn gap_facts(t: u32, world: &World, model: &Model, state: &[Atom]) -> Vec<Atom> {
    let id = |a: &Term| match a {
        Term::Sym(n, _) => world.find(n),
        _ => None,
    };
    // the pairs first, so that only their pieces' poses are read
    let on = holed_on_pairs(world, model, state);
    if on.is_empty() {
        return Vec::new();
    }
    let wanted: Vec<PieceId> = on.iter().flat_map(|&(x, q)| [x, q]).collect();
    let mut poses: Vec<Option<Pose>> = vec![None; world.piece_ids().count()];
    for a in state.iter().filter(|a| a.pred == POSE) {
        if let [_, x, pose] = a.args.as_slice() {
            if let Some(x) = id(x).filter(|x| wanted.contains(x)) {
                if let (Some(slot), Ok(pose)) = (poses.get_mut(x.0 as usize), crate::emulator::pose_from_term(pose)) {
                    *slot = Some(pose);
                }
            }
        }
    }
    gap_facts_at(t, world, model, &on, |p| poses.get(p.0 as usize).copied().flatten())
}

/// The pairs (x, q) of the state's `on(t, x, q)` facts whose q has holes: the pairs
/// [`gap_facts_at`] measures.
pub fn holed_on_pairs(world: &World, model: &Model, state: &[Atom]) -> Vec<(PieceId, PieceId)> {
    let id = |a: &Term| match a {
        Term::Sym(n, _) => world.find(n),
        _ => None,
    };
    state
        .iter()
        .filter(|a| a.pred == ON)
        .filter_map(|a| match a.args.as_slice() {
            [_, x, q] => Some((id(x)?, id(q)?)),
            _ => None,
        })
        .filter(|&(_, q)| model.piece(q).is_some_and(|m| !m.holes().is_empty()))
        .collect()
}

/// [`gap_facts`] for the pairs `on` (x resting on q), the poses given by `pose`.
pub fn gap_facts_at(t: u32, world: &World, model: &Model, on: &[(PieceId, PieceId)], pose: impl Fn(PieceId) -> Option<Pose>) -> Vec<Atom> {
    let mut out = Vec::new();
    for &(x, q) in on {
        let (Some(px), Some(pq), Some(m)) = (pose(x), pose(q), model.piece(q)) else { continue };
        for h in m.holes() {
            let mut f = pq * h.axis;
            if h.kind == HoleKind::Bore && (f.rotation * Vector3::z()).z < 0.0 {
                f = f * nalgebra::Translation3::new(0.0, 0.0, -h.depth);
            }
            let c = f.translation.vector;
            if let Some(d) = model.plan_gap_piece_point(x, &px, c.x, c.y) {
                let n = |p: PieceId| Term::sym(world.name(p));
                out.push(Atom::new(GAP, vec![Term::num(t as f64), n(x), n(q), Term::sym(&h.name), num(d)]));
            }
        }
    }
    out
}

/// `holds(t, F)` for each state fact `rel(t, args...)`.
pub fn holds_facts(t: u32, state: &[Atom]) -> Vec<Atom> {
    state.iter().map(|a| Atom::new(HOLDS, vec![Term::num(t as f64), untimed_term(a)])).collect()
}

/// The state fact without its time argument, as a term: `on(D, B)` for `on(10, D, B)`.
pub fn untimed_term(a: &Atom) -> Term {
    Term::app(a.pred.clone(), a.args.iter().skip(1).cloned().collect())
}

/// The facts of command t: its step, its link to t - 1, its kind.
pub fn command_facts(t: u32, c: &Command) -> Vec<Atom> {
    let n = |x: u32| Term::num(x as f64);
    vec![
        Atom::new(STEP, vec![n(t)]),
        Atom::new(NEXT, vec![n(t - 1), n(t)]),
        Atom::new(COMMAND, vec![n(t), Term::sym(command_kind(c))]),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vocab::relations::{relation, RelKind};

    /// Every fact the analyzer gives the rules, and every state fact the emulator reports, is
    /// of a relation in the table, with the table's arity and kind.
    #[test]
    fn the_facts_use_only_relations_of_the_table() {
        let robbie = crate::api::Robbie::in_memory().unwrap();
        let docs: Vec<crate::knowledge::Doc> =
            crate::embedded_files::PAPER.iter().map(|(f, t)| crate::knowledge::Doc::parse(f, t).unwrap()).collect();
        robbie.load(&docs, false).unwrap();
        let name = docs[0].episodes().next().unwrap().name.clone();
        let ep = robbie.episode(&name).unwrap().unwrap();
        let model = Model::build(&ep.world).unwrap();
        let trace = crate::emulator::simulate(&ep.world, &ep.commands).unwrap();
        let check = |a: &Atom, kinds: &[RelKind]| {
            let r = relation(&a.pred).unwrap_or_else(|| panic!("{a}: not in the relation table"));
            assert_eq!(r.args.len(), a.args.len(), "{a}: arity of {}", r.doc);
            assert!(kinds.contains(&r.kind), "{a}: a {:?} relation", r.kind);
        };
        let mut given = static_facts(&ep.world, &model);
        given.extend(holds_facts(0, &trace.initial));
        given.extend(gap_facts(0, &ep.world, &model, &trace.initial));
        for (i, step) in trace.steps.iter().enumerate() {
            given.extend(command_facts(i as u32 + 1, &step.command));
            given.extend(holds_facts(i as u32 + 1, &step.facts));
            given.extend(gap_facts(i as u32 + 1, &ep.world, &model, &step.facts));
            step.facts.iter().for_each(|a| check(a, &[RelKind::State]));
        }
        given.push(last_fact(trace.steps.len() as u32));
        assert!(given.len() > 50);
        assert!(given.iter().any(|a| a.pred == GAP), "no gap fact: the paper's wheel starts under its peg");
        for a in &given {
            check(a, &[RelKind::Timeline, RelKind::Static, RelKind::Causal, RelKind::Geometry]);
        }
        let kinds: std::collections::BTreeSet<&str> = trace.steps.iter().map(|s| command_kind(&s.command)).collect();
        assert!(kinds.iter().all(|k| COMMAND_KINDS.contains(k)), "{kinds:?}");
    }
}
