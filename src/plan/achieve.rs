//! The geometric generators the schemata's `by(..)` name (the only geometry the planner gets from Rust), and the fluents that hold in an emulator state.
//!
//! A generator is named in facts (`by(orient_feature_up(?p, ?f))` in a task schema, with the
//! schema's `needs(..)` made true first) and certifies that schema's effects: it turns a
//! feature up, moves a piece aside (onto the table, or onto another piece when the table is
//! full), places a piece on another, stacks a piece on another with two holes aligned, or
//! inserts a shaft into one hole or through two stacked ones. Which generator serves which
//! fluent, and in which order subgoals come, is the schemata's (data). A generator gives one
//! result ([`generate`]); moving aside also has later samples ([`generate_samples`]: where
//! else the piece may go), which the planners branch on.

use super::{Operators, PlanFailure};
use crate::emulator::Emulator;
use crate::lang::ast::Term;
use crate::vocab::relations::{relation, Arg as RelArg, ON};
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

/// The generators that yield more than one sample ([`generate_samples`]), in their order of
/// preference: `move_aside`'s destinations (the table, then the tops of clear pieces like on
/// like). Every other generator yields one.
pub const SAMPLED: &[&str] = &["move_aside"];

/// How many destinations a [`SAMPLED`] generator tries for its samples at most: enough to
/// step around a first destination that a later step needs clear, few enough that the
/// oracle's branching stays small.
pub const SAMPLES: usize = 3;

/// How many samples generator `name` yields at most: [`SAMPLES`] for the [`SAMPLED`] ones, 1
/// for the others.
pub fn samples(name: &str) -> usize {
    if SAMPLED.contains(&name) {
        SAMPLES
    } else {
        1
    }
}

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
/// that a caller need not run them again. Its result is the first of [`generate_samples`]'s.
pub fn generate_run(ops: &Operators, emu: &Emulator, world: &World, call: &Term) -> Result<(Vec<Command>, Emulator), GenError> {
    let (name, pieces, feats) = parse(world, call)?;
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

/// Every sample of generator `call`, in its order of preference, each verified on its own
/// copy of the emulator: for a [`SAMPLED`] generator its first [`SAMPLES`] destinations, one
/// per distinct outcome (a sample whose fluents, poses aside, equal an earlier one's is
/// dropped: two free spots on the table are one sample); for the others the one
/// [`generate_run`] gives. The first is always [`generate_run`]'s. Both planners branch on
/// these (`planner::expand` only when a later step needs what the first did not give).
pub fn generate_samples(ops: &Operators, emu: &Emulator, world: &World, call: &Term) -> Result<Vec<(Vec<Command>, Emulator)>, GenError> {
    let (name, pieces, _) = parse(world, call)?;
    if samples(name) <= 1 {
        return Ok(vec![generate_run(ops, emu, world, call)?]);
    }
    let runs = match name {
        "move_aside" => ops.move_aside_runs(emu, pieces[0], SAMPLES)?,
        _ => return Err(GenError::Unknown(name.to_string())),
    };
    let mut keys: Vec<String> = Vec::new();
    let mut out = Vec::new();
    for run in runs {
        let k = state_key(&fluents(&run.1, world), false);
        if !keys.contains(&k) {
            keys.push(k);
            out.push(run);
        }
    }
    Ok(out)
}

/// A state's key (sorted, numbers as printed) from its fluents `now`, without those of a pose
/// unless `poses`: two states with equal keys without poses differ only in where pieces stand.
pub fn state_key(now: &[Term], poses: bool) -> String {
    let mut fs: Vec<String> = now
        .iter()
        .filter(|f| poses || !matches!(f, Term::Compound(p, _, _) if relation(p).is_some_and(|r| r.args.contains(&RelArg::Pose))))
        .map(|f| f.to_string())
        .collect();
    fs.sort();
    fs.join(";")
}

/// The generator's name, pieces and features of a call, checked against [`GENERATORS`].
fn parse<'c>(world: &World, call: &'c Term) -> Result<(&'c str, Vec<PieceId>, Vec<&'c str>), GenError> {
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
    Ok((name, pieces, feats))
}
