//! Which operator makes which kind of fluent true: the dispatch from a subgoal's fluents to an operator application, the fluents that hold in an emulator state, and every operator application a state allows (the exhaustive planner's moves).
//!
//! The kinds, as the facts language writes them: `facing(p, f, up)` is made true by turning
//! the feature up; `clear(q)` by moving aside what rests on q; `on(c, a)` with `coaxial(c, h,
//! a, g)` by stacking c on a with the two features aligned; `inserted(p, s, q, h, d)` (one or
//! more, along one axis) by inserting p's shaft through the holes, the top-most first. Which
//! fluents to make true, and in which order, is the schema's (data); this file is the only
//! place in the planning code that names a fluent.

use super::{Operators, PlanFailure};
use crate::emulator::Emulator;
use crate::lang::ast::Term;
use crate::lang::term::match_term;
use crate::solid::Model;
use crate::vocab::relations::{COAXIAL, FACING, INSERTED, ON};
use crate::vocab::untimed_term;
use crate::world::{Command, PieceId, World};
use std::collections::HashMap;

/// The derived fluent `clear(p)`: nothing rests on p.
const CLEAR: &str = "clear";

/// The emulator's current fluents, untimed, with the derived `clear(p)`.
pub fn fluents(emu: &Emulator, world: &World) -> Vec<Term> {
    let facts = emu.state_facts(0);
    let mut out: Vec<Term> = facts.iter().map(untimed_term).collect();
    for id in world.piece_ids() {
        let name = world.name(id);
        let covered = facts.iter().any(|a| a.pred == ON && a.args.get(2).is_some_and(|s| s.to_string() == name));
        if !covered {
            out.push(Term::app(CLEAR, vec![Term::sym(name)]));
        }
    }
    out
}

/// Does a fluent (free variables match anything) hold now?
pub fn holds(emu: &Emulator, world: &World, f: &Term) -> bool {
    fluents(emu, world).iter().any(|g| match_term(f, g, &mut HashMap::new()))
}

/// The operator application that makes a subgoal's fluents true.
#[derive(Clone, Debug, PartialEq)]
pub enum Achiever {
    /// Turn `feature` of the piece up.
    OrientUp(PieceId, String),
    /// Move these pieces aside (they rest on one that must be clear).
    MoveAside(Vec<String>),
    /// Stack the first piece on the second with their features aligned.
    StackAligned(PieceId, String, PieceId, String),
    /// Insert the piece's shaft through these holes, the top-most first.
    InsertThrough(PieceId, String, Vec<(PieceId, String)>),
}

impl Achiever {
    /// The operator that makes `fluents` (of one kind; `how` names the schema's way, for the
    /// refusal) true in the emulator's state.
    pub fn of(fluents: &[Term], how: &Term, emu: &Emulator, world: &World) -> Result<Achiever, String> {
        let id = |t: &Term| world.find(&t.to_string()).ok_or_else(|| format!("{t} is not a piece"));
        let first = fluents.first().ok_or("no fluent")?;
        let Term::Compound(kind, args, _) = first else { return Err(format!("cannot make {first} true")) };
        match (kind.as_str(), args.as_slice()) {
            (FACING, [p, f, Term::Sym(up, _)]) if up == "up" => Ok(Achiever::OrientUp(id(p)?, f.to_string())),
            (CLEAR, [q]) => {
                let q = q.to_string();
                let on_it = fluents_on(emu, world, &q);
                Ok(Achiever::MoveAside(on_it))
            }
            (ON, _) | (COAXIAL, _) => {
                // on(c, a) with coaxial(c, h, a, g): stack aligned
                let co = fluents.iter().find_map(|f| match f {
                    Term::Compound(k, a, _) if k == COAXIAL && a.len() == 4 => Some(a.clone()),
                    _ => None,
                });
                match co {
                    Some(a) => Ok(Achiever::StackAligned(id(&a[0])?, a[1].to_string(), id(&a[2])?, a[3].to_string())),
                    None => Err(format!("no operator makes {first} true without an alignment (how: {how})")),
                }
            }
            (INSERTED, [p, s, ..]) => {
                let peg = id(p)?;
                let mut holes: Vec<(PieceId, String)> = Vec::new();
                for f in fluents {
                    if let Term::Compound(k, a, _) = f {
                        if k == INSERTED && a.len() == 5 {
                            holes.push((id(&a[2])?, a[3].to_string()));
                        }
                    }
                }
                // top-most piece first along the axis
                holes.sort_by(|x, y| {
                    let z = |id: PieceId| emu.pose(id).map(|p| p.translation.vector.z).unwrap_or(0.0);
                    z(y.0).partial_cmp(&z(x.0)).unwrap_or(std::cmp::Ordering::Equal)
                });
                Ok(Achiever::InsertThrough(peg, s.to_string(), holes))
            }
            _ => Err(format!("no operator makes {first} true (how: {how})")),
        }
    }

    /// The commands of the operator (not for [`Achiever::MoveAside`], which is one move per
    /// piece).
    pub fn commands(&self, ops: &Operators, emu: &Emulator) -> Result<Vec<Command>, PlanFailure> {
        match self {
            Achiever::OrientUp(p, f) => ops.orient_feature_up(emu, *p, f),
            Achiever::StackAligned(c, h, q, g) => ops.stack_aligned(emu, *c, h, *q, g),
            Achiever::InsertThrough(peg, shaft, holes) => {
                let hs: Vec<(PieceId, &str)> = holes.iter().map(|(i, h)| (*i, h.as_str())).collect();
                ops.insert_through(emu, *peg, shaft, &hs)
            }
            Achiever::MoveAside(_) => Ok(Vec::new()),
        }
    }
}

/// The pieces resting on `q` now.
fn fluents_on(emu: &Emulator, world: &World, q: &str) -> Vec<String> {
    fluents(emu, world)
        .iter()
        .filter_map(|g| match g {
            Term::Compound(f, a, _) if f == ON && a.len() == 2 && a[1].to_string() == q => Some(a[0].to_string()),
            _ => None,
        })
        .collect()
}

/// The effects of a schema's steps that an operator makes true (the insertions).
pub fn step_effects(effects: Vec<Term>) -> Vec<Term> {
    effects.into_iter().filter(|e| matches!(e, Term::Compound(k, _, _) if k == INSERTED)).collect()
}

/// Every operator application that succeeds in this state: move a piece resting on another
/// aside, turn a hole up, stack a piece on another with two holes aligned (unless it is so
/// already), insert a shaft into a hole or through two stacked coaxial holes.
pub fn applications(ops: &Operators, emu: &Emulator, world: &World, model: &Model) -> Vec<Vec<Command>> {
    let mut out = Vec::new();
    let ids: Vec<PieceId> = world.piece_ids().collect();
    let name = |p: PieceId| Term::sym(world.name(p));
    let holes = |p: PieceId| -> Vec<String> { model.piece(p).map(|m| m.holes().iter().map(|h| h.name.clone()).collect()).unwrap_or_default() };
    let shafts = |p: PieceId| -> Vec<String> { model.piece(p).map(|m| m.shafts().iter().map(|s| s.name.clone()).collect()).unwrap_or_default() };
    let stacked = |c: PieceId, hc: &str, a: PieceId, ha: &str| {
        holds(emu, world, &Term::app(ON, vec![name(c), name(a)]))
            && holds(emu, world, &Term::app(COAXIAL, vec![name(c), Term::sym(hc), name(a), Term::sym(ha)]))
    };
    for &x in &ids {
        let rests_on_piece = ids.iter().any(|&y| y != x && holds(emu, world, &Term::app(ON, vec![name(x), name(y)])));
        if rests_on_piece {
            if let Ok(c) = ops.move_aside(emu, x) {
                out.push(c);
            }
        }
        for h in holes(x) {
            if !holds(emu, world, &Term::app(FACING, vec![name(x), Term::sym(&h), Term::sym("up")])) {
                if let Ok(c) = ops.orient_feature_up(emu, x, &h) {
                    out.push(c);
                }
            }
        }
    }
    for &c in &ids {
        for &a in ids.iter().filter(|&&a| a != c) {
            for hc in holes(c) {
                for ha in holes(a) {
                    if !stacked(c, &hc, a, &ha) {
                        if let Ok(cmds) = ops.stack_aligned(emu, c, &hc, a, &ha) {
                            out.push(cmds);
                        }
                    }
                }
            }
        }
    }
    for &p in &ids {
        for s in shafts(p) {
            for &q in ids.iter().filter(|&&q| q != p) {
                for h in holes(q) {
                    if let Ok(c) = ops.insert(emu, p, &s, q, &h) {
                        out.push(c);
                    }
                    for &r in ids.iter().filter(|&&r| r != p && r != q) {
                        for g in holes(r) {
                            if stacked(q, &h, r, &g) {
                                if let Ok(c) = ops.insert_through(emu, p, &s, &[(q, h.as_str()), (r, g.as_str())]) {
                                    out.push(c);
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    out
}
