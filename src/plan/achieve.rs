//! The geometric generators the schemata's `by(..)` name (the only geometry the planner gets from Rust), and the fluents that hold in an emulator state.
//!
//! A generator is named in facts (`by(orient_feature_up(?p, ?f))` in a task schema, with the
//! schema's `needs(..)` made true first) and certifies that schema's effects: it turns a
//! feature up, moves a piece aside (onto the table, or onto another piece when the table is
//! full), places a piece on another, stacks a piece on another with two holes aligned, or
//! inserts a shaft into one hole or through two stacked ones. Which generator serves which
//! fluent, and in which order subgoals come, is the schemata's (data).

use super::{Operators, PlanFailure};
use crate::emulator::Emulator;
use crate::lang::ast::Term;
use crate::vocab::relations::ON;
use crate::vocab::untimed_term;
use crate::world::{Command, PieceId, World};

/// The derived fluent `clear(p)`: nothing rests on p.
pub const CLEAR: &str = "clear";

/// The emulator's current fluents, untimed, with the derived `clear(p)`.
pub fn fluents(emu: &Emulator, world: &World) -> Vec<Term> {
    let facts = emu.state_facts(0);
    let mut out: Vec<Term> = facts.iter().map(untimed_term).collect();
    let covered: std::collections::HashSet<String> =
        facts.iter().filter(|a| a.pred == ON).filter_map(|a| a.args.get(2).map(|s| s.to_string())).collect();
    for id in world.piece_ids() {
        let name = world.name(id);
        if !covered.contains(name) {
            out.push(Term::app(CLEAR, vec![Term::sym(name)]));
        }
    }
    out
}

/// The geometric generators a schema's `by(..)` may name, with what each argument is: a
/// piece or one of its features. Each certifies the effects of the schemata that name it
/// (tested per generator in `tests.rs`); the planner knows them only by these names.
pub const GENERATORS: &[(&str, &[Arg])] = &[
    ("orient_feature_up", &[Arg::Piece, Arg::Feature]),
    ("move_aside", &[Arg::Piece]),
    ("place_on", &[Arg::Piece, Arg::Piece]),
    ("stack_aligned", &[Arg::Piece, Arg::Feature, Arg::Piece, Arg::Feature]),
    ("insert", &[Arg::Piece, Arg::Feature, Arg::Piece, Arg::Feature]),
    ("insert_through", &[Arg::Piece, Arg::Feature, Arg::Piece, Arg::Feature, Arg::Piece, Arg::Feature]),
];

/// What a generator's argument stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Arg {
    Piece,
    Feature,
}

/// Why a generator call produced no commands.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GenError {
    #[error("no generator {0} (known: {known})", known = GENERATORS.iter().map(|g| g.0).collect::<Vec<_>>().join(", "))]
    Unknown(String),
    #[error("generator {name} takes {expected} argument(s), given {found}")]
    Arity { name: String, expected: usize, found: usize },
    #[error("generator {name}: argument {index} ({arg}) is not bound to a piece or feature")]
    Unbound { name: String, index: usize, arg: String },
    #[error("generator {name}: {arg} is not a piece")]
    NotAPiece { name: String, arg: String },
    #[error("{0}")]
    Failed(#[from] PlanFailure),
}

/// Run the generator `call` (`name(arg, ..)`, every argument bound) from the emulator's state:
/// the commands that make its certified fluents true, verified on a copy of the emulator.
pub fn generate(ops: &Operators, emu: &Emulator, world: &World, call: &Term) -> Result<Vec<Command>, GenError> {
    generate_run(ops, emu, world, call).map(|r| r.0)
}

/// [`generate`], with the emulator after the commands (the copy they were verified on), so
/// that a caller need not run them again.
pub fn generate_run(ops: &Operators, emu: &Emulator, world: &World, call: &Term) -> Result<(Vec<Command>, Emulator), GenError> {
    let (name, args): (&str, &[Term]) = match call {
        Term::Compound(f, a, _) => (f.as_str(), a.as_slice()),
        Term::Sym(f, _) => (f.as_str(), &[]),
        other => return Err(GenError::Unknown(other.to_string())),
    };
    let (_, kinds) = GENERATORS.iter().find(|g| g.0 == name).ok_or_else(|| GenError::Unknown(name.to_string()))?;
    if kinds.len() != args.len() {
        return Err(GenError::Arity { name: name.into(), expected: kinds.len(), found: args.len() });
    }
    let mut pieces = Vec::new();
    let mut feats = Vec::new();
    for (i, (a, k)) in args.iter().zip(kinds.iter()).enumerate() {
        let Term::Sym(v, _) = a else { return Err(GenError::Unbound { name: name.into(), index: i + 1, arg: a.to_string() }) };
        match k {
            Arg::Piece => pieces.push(world.find(v).ok_or_else(|| GenError::NotAPiece { name: name.into(), arg: v.clone() })?),
            Arg::Feature => feats.push(v.as_str()),
        }
    }
    let run = match name {
        "orient_feature_up" => ops.orient_feature_up_run(emu, pieces[0], feats[0])?,
        "move_aside" => ops.move_aside_run(emu, pieces[0])?,
        "place_on" => ops.place_on_run(emu, pieces[0], pieces[1])?,
        "stack_aligned" => ops.stack_aligned_run(emu, pieces[0], feats[0], pieces[1], feats[1])?,
        "insert" => ops.insert_through_run(emu, pieces[0], feats[0], &[(pieces[1], feats[1])])?,
        "insert_through" => {
            // the top-most piece first along the axis
            let mut holes = vec![(pieces[1], feats[1]), (pieces[2], feats[2])];
            let z = |id: PieceId| emu.pose(id).map(|p| p.translation.vector.z).unwrap_or(0.0);
            holes.sort_by(|x, y| z(y.0).total_cmp(&z(x.0)));
            ops.insert_through_run(emu, pieces[0], feats[0], &holes)?
        }
        _ => return Err(GenError::Unknown(name.to_string())),
    };
    Ok(run)
}
