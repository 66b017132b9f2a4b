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
use crate::lang::ast::{Atom, Clause, Literal, Term};
use crate::rules::{Config, Engine};
use crate::solid::Model;
use crate::vocab::relations::{relation, Arg as RelArg, RelKind, FL, GAP, HOLDS};
use crate::vocab::base::{gap_facts_at, holed_on_pairs};
use crate::vocab::{static_facts, untimed_term, Library};
use crate::world::{Command, PieceId, World};
use std::collections::BTreeSet;

/// The fluents that hold in an emulator state: its state facts, untimed, and every fluent the
/// library's rules derive from them (`fl(t, F)`, in `facts/schemata/causality.robbie`:
/// `clear(p)`, the room over a hole, ...), given the state's geometry (`gap`) and the world's
/// static facts. The rules are data; Rust only measures the state.
#[derive(Clone)]
pub struct Fluents<'w> {
    world: &'w World,
    /// The rules that derive fluents and the static facts they read, not yet evaluated.
    engine: Engine,
    /// The state relations the rules read through `holds` (`None`: all of them).
    reads: Option<BTreeSet<String>>,
    /// Whether the rules read the state's geometry.
    geometry: bool,
}

impl<'w> Fluents<'w> {
    /// The derivation of `lib`'s fluents in `world`: the clauses defining `fl` (but the one
    /// that copies every state fact, which the state facts themselves stand for) and those
    /// they depend on.
    pub fn new(lib: &Library, world: &'w World, model: &Model) -> Fluents<'w> {
        let rules = lib.rules();
        let copies = |c: &Clause| matches!(c.body.as_slice(), [Literal::Pos(b)] if b.pred == HOLDS && b.args == c.head.args);
        // the clauses of fl and of every predicate their bodies reach
        let mut wanted: BTreeSet<String> = BTreeSet::from([FL.to_string()]);
        let mut chosen: Vec<&Clause>;
        loop {
            let before = wanted.len();
            chosen = rules.iter().filter(|c| wanted.contains(&c.head.pred) && !(c.head.pred == FL && copies(c))).collect();
            for c in &chosen {
                for l in &c.body {
                    if let Literal::Pos(a) | Literal::Neg(a) = l {
                        wanted.insert(a.pred.clone());
                    }
                }
            }
            if wanted.len() == before {
                break;
            }
        }
        let mut reads = Some(BTreeSet::new());
        for c in &chosen {
            for l in &c.body {
                if let Literal::Pos(a) | Literal::Neg(a) = l {
                    if a.pred == HOLDS {
                        match (a.args.get(1), reads.as_mut()) {
                            (Some(Term::Compound(f, _, _) | Term::Sym(f, _)), Some(r)) => {
                                r.insert(f.clone());
                            }
                            _ => reads = None,
                        }
                    }
                }
            }
        }
        // one evaluation per state, nothing asked of it but its fluents: no proofs, no indexes
        // built for later insertions
        let config = Config { provenance: false, warm_indexes: false, ..Config::default() }.with_budget(lib.budget());
        let mut engine = Engine::new(config);
        let statics: Vec<Atom> = static_facts(world, model).into_iter().filter(|a| wanted.contains(&a.pred)).collect();
        // a library whose rules the engine refuses derives nothing (its loading reports them)
        if engine.add_clauses(&chosen).is_err() || engine.add_facts(&statics).is_err() {
            engine = Engine::new(config);
        }
        // compiled and evaluated once on the static facts: a state's facts are then an
        // incremental insertion (the strata they invalidate are recomputed)
        engine.evaluate();
        Fluents { world, engine, reads, geometry: wanted.contains(GAP) }
    }

    /// The fluents of `emu`'s current state (the rules evaluated on it as step 0). A
    /// derivation the engine stops (its budget) adds nothing to the state facts: the planners
    /// ask [`Fluents::try_of`] of their start state first, and refuse with its error.
    pub fn of(&self, emu: &Emulator) -> Vec<Term> {
        self.try_of(emu).unwrap_or_else(|_| emu.state_facts(0).iter().map(untimed_term).collect())
    }

    /// [`Fluents::of`], or the error of an evaluation the engine stopped (its budget, naming
    /// the rule that kept growing).
    pub fn try_of(&self, emu: &Emulator) -> Result<Vec<Term>, crate::rules::RulesError> {
        let facts = emu.state_facts(0);
        let mut out: Vec<Term> = facts.iter().map(untimed_term).collect();
        let t = Term::num(0.0);
        let mut given: Vec<Atom> = facts
            .iter()
            .filter(|a| self.reads.as_ref().is_none_or(|r| r.contains(&a.pred)))
            .map(|a| Atom::new(HOLDS, vec![t.clone(), untimed_term(a)]))
            .collect();
        if self.geometry {
            // the pairs from the state facts, the poses from the emulator (not read back)
            let on = holed_on_pairs(self.world, emu.model(), &facts);
            given.extend(gap_facts_at(0, self.world, emu.model(), &on, |p| emu.pose(p).copied()));
        }
        let mut engine = self.engine.clone();
        engine.add_facts(&given)?;
        engine.check_budget()?;
        for tuple in engine.facts(FL) {
            let Some(f) = tuple.get(1).map(|v| v.to_term()) else { continue };
            // a state relation's fluent is among the state facts already
            let state = matches!(&f, Term::Compound(n, _, _) | Term::Sym(n, _) if relation(n).is_some_and(|r| r.kind == RelKind::State));
            if !state {
                out.push(f);
            }
        }
        Ok(out)
    }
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
        // the state facts decide it (the derived fluents follow from them)
        let now: Vec<Term> = run.1.state_facts(0).iter().map(untimed_term).collect();
        let k = state_key(&now, false);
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
