//! The base facts the justification analyzer gives the rules: the episode's timeline, its pieces' features and its emulated states.

use crate::lang::ast::{Atom, Term};
use crate::solid::{HoleKind, Model};
use crate::world::{Command, World};

/// step(t): t is 0 (the initial state) or the index of a command.
pub const STEP: &str = "step";
/// next(t, t2): t2 = t + 1, both steps.
pub const NEXT: &str = "next";
/// last(n): n is the episode's last step.
pub const LAST: &str = "last";
/// command(t, kind): command t is of kind open, close, move_to, translate or rotate.
pub const COMMAND: &str = "command";
/// piece(p): p is a piece of the episode.
pub const PIECE: &str = "piece";
/// hole(p, h): p has a hole (socket or bore) named h.
pub const HOLE: &str = "hole";
/// hole_kind(p, h, socket|bore)
pub const HOLE_KIND: &str = "hole_kind";
/// shaft(p, s): p has a cylinder s that can serve as a shaft.
pub const SHAFT: &str = "shaft";
/// holds(t, F): the emulator reports F after command t (F is a state fact without its t).
pub const HOLDS: &str = "holds";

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
            for s in pm.shafts() {
                out.push(Atom::new(SHAFT, vec![name.clone(), Term::sym(&s.name)]));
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
