//! The planner's geometric operators: gripper command sequences that achieve one subgoal of
//! a task schema (pick, free spot, place, move aside, orient a feature up, stack aligned,
//! insert through holes) from the current emulator state, each verified in the emulator.
//!
//! An operator is a method of [`Operators`] (the world's limits and a [`PlanConfig`]) over an
//! [`Emulator`] state that it never changes: it computes its poses from the solid model
//! (`space.rs` the extents, footprints and free spots, `grasp.rs` the grasps from above and
//! from the side and the turns, `ops.rs` the transfers and the insertion), runs the commands on a clone of the emulator,
//! checks that every outcome is `Done` (the insertion's guarded translate may stop at
//! contact with the bottom hole's floor) and that the intended fluent holds in the state
//! facts afterwards, and returns the commands; an operator that cannot says why ([`PlanFailure`]).
//!
//! Conventions: a grasp from above has the hotspot approaching straight down
//! (`rot(z, yaw) * rot(x, 180)`), so its closing axis is horizontal at angle `yaw`; closing
//! axes and free spots are tried in order until the emulator, whose gripper is a solid,
//! accepts the grasp or the release (the fingers must fit beside the other pieces and the
//! grasp must hold). A turn of the held piece by at most a quarter turn about a horizontal
//! axis is folded into the transfer's `MoveTo`, about the closing axis of a grasp from above
//! (the approach ends at worst horizontal); a larger turn (a feature facing down) is a side
//! grasp approaching along the turn axis, a lift that clears the table for all the turn
//! sweeps, and a `Rotate` about the approach. No operator ever approaches from below.

mod achieve;
mod count;
mod grasp;
mod ops;
mod space;
#[cfg(test)]
mod tests;

use std::fmt;

use nalgebra::{Unit, Vector3};

use crate::emulator::{Emulator, Outcome};
use crate::lang::term::round6;
use crate::lang::ast::Term;
use crate::world::{Command, PieceId, World};

pub use achieve::{generate, generate_run, generate_samples, samples, state_key, Arg, Fluents, GenError, GENERATORS, SAMPLES};
pub use count::{command_count, command_floor, count_args};
pub use space::Footprint;

/// Numeric margins of the operators (mm, degrees). They are clearances that make a motion
/// safe, not domain knowledge: tolerances and gripper limits come from the world's facts.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanConfig {
    /// Height above its resting pose at which a placed piece is released (it then settles).
    pub drop: f64,
    /// Gap between a shaft's tip and the top-most piece along the hole axis before inserting.
    pub approach: f64,
    /// Gap kept, in plan view, between a free spot's footprint and every other piece's.
    pub spot_margin: f64,
    /// Grid step of the free-spot search.
    pub spot_step: f64,
    /// Step of the closing angles tried for a grasp from above (degrees, in [0, 180)).
    pub yaw_step_deg: f64,
    /// Step of the vertical search for a grasp point inside the top-most part.
    pub grasp_step: f64,
}

impl Default for PlanConfig {
    fn default() -> PlanConfig {
        PlanConfig { drop: 1.0, approach: 10.0, spot_margin: 10.0, spot_step: 10.0, yaw_step_deg: 15.0, grasp_step: 0.5 }
    }
}

/// Why an operator cannot achieve its subgoal.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlanFailure {
    #[error("no piece {0:?} in the world")]
    UnknownPiece(PieceId),
    #[error("piece {piece} has no hole, surface or shaft named {feature}")]
    UnknownFeature { piece: String, feature: String },
    #[error("piece {piece} is covered: {} rest(s) on it", by.join(", "))]
    Covered { piece: String, by: Vec<String> },
    #[error("piece {piece} is {narrowest:.3} mm wide in every horizontal direction through its grasp point, more than the {max_opening:.3} mm opening")]
    TooWide { piece: String, narrowest: f64, max_opening: f64 },
    #[error("no grasp point inside piece {piece}")]
    NoGraspPoint { piece: String },
    #[error("the gripper holds {held}, not {wanted}")]
    HoldingOther { held: String, wanted: String },
    #[error("the gripper does not hold {piece}")]
    NotHeld { piece: String },
    #[error("no free spot on the table for piece {piece}")]
    NoFreeSpot { piece: String },
    #[error("holes {} are not on one axis", holes.join(", "))]
    NotAligned { holes: Vec<String> },
    #[error("the precondition {fluent} does not hold")]
    Unmet { fluent: String },
    /// The emulator did not carry out command `index` (from 1, of the operator's commands) as
    /// planned: refused, closed on nothing, or stopped at contact where no stop was expected.
    #[error("command {index} ({command}) {outcome}")]
    Failed { index: usize, command: String, outcome: String },
    /// The guarded insertion stopped short of the last hole's floor; `clearance` is hole
    /// radius - shaft radius when the blocker is a piece with one of the holes.
    #[error("the insertion of {peg}'s {shaft} stopped at {blocker} after {travelled:.3} of {needed:.3} mm{}", clearance.map(|c| format!(" (clearance {c:.3} mm)")).unwrap_or_default())]
    InsertionStopped { peg: String, shaft: String, blocker: String, travelled: f64, needed: f64, clearance: Option<f64> },
    /// The commands ran but the operator's fluent is not among the state facts after them.
    #[error("after the commands, {fluent} does not hold")]
    NotAchieved { fluent: String },
}

/// The geometric operators over one world's limits (gripper opening, table, tolerances).
#[derive(Clone, Debug)]
pub struct Operators<'w> {
    pub world: &'w World,
    pub config: PlanConfig,
    /// The free-spot search's grid offsets in the order tried, for the reach they were made
    /// for (they depend only on the table and the grid step).
    grid: std::cell::RefCell<Option<(i64, std::rc::Rc<[(i64, i64)]>)>>,
}

impl<'w> Operators<'w> {
    pub fn new(world: &'w World) -> Operators<'w> {
        Operators { world, config: PlanConfig::default(), grid: Default::default() }
    }

    pub(crate) fn name(&self, emu: &Emulator, p: PieceId) -> Result<String, PlanFailure> {
        if emu.pose(p).is_none() {
            return Err(PlanFailure::UnknownPiece(p));
        }
        Ok(emu.name(p).to_string())
    }
}

/// Run `commands` on `emu`; every outcome must be `Done`, except that command `stop_ok` (an
/// index into `commands`) may stop at contact. Returns the outcome of each command.
pub fn run_commands(emu: &mut Emulator, commands: &[Command], stop_ok: Option<usize>) -> Result<Vec<Outcome>, PlanFailure> {
    let mut out = Vec::with_capacity(commands.len());
    for (i, c) in commands.iter().enumerate() {
        let report = emu.step(c);
        let ok = match &report.outcome {
            Outcome::Done => true,
            Outcome::StoppedAtContact { .. } => stop_ok == Some(i),
            _ => false,
        };
        if !ok {
            return Err(PlanFailure::Failed { index: i + 1, command: command_text(c), outcome: report.to_string() });
        }
        out.push(report.outcome);
    }
    Ok(out)
}

/// An operator's commands with the emulator after them (run from the state it was given).
pub(crate) type Run = (Vec<Command>, Emulator);

/// `sim`, the emulator after `commands[..from]`, after the rest of `commands` (each `Done`,
/// except `stop_ok`, an index into `commands`, which may stop at contact); a failure is
/// numbered as in `commands`.
pub(crate) fn run_rest(mut sim: Emulator, commands: &[Command], from: usize, stop_ok: Option<usize>) -> Result<Emulator, PlanFailure> {
    let rest = commands.get(from..).unwrap_or_default();
    match run_commands(&mut sim, rest, stop_ok.and_then(|i| i.checked_sub(from))) {
        Ok(_) => Ok(sim),
        Err(PlanFailure::Failed { index, command, outcome }) => Err(PlanFailure::Failed { index: index + from, command, outcome }),
        Err(e) => Err(e),
    }
}

/// A command as the facts language writes it, numbers rounded to 1e-6:
/// `move_to(pose([x, y, z], rot([ax, ay, az], deg)))`, `translate([dx, dy, dz], d)`, ...
pub fn command_text(c: &Command) -> String {
    let v = |d: &Unit<Vector3<f64>>| Term::list(d.iter().map(|x| Term::num(round6(*x))).collect());
    match c {
        Command::Open => String::from("open"),
        Command::Close => String::from("close"),
        Command::MoveTo(p) => format!("move_to({})", crate::emulator::pose_term(p)),
        Command::Translate { dir, distance } => format!("translate({}, {})", v(dir), Term::num(round6(*distance))),
        Command::Rotate { axis, degrees } => format!("rotate({}, {})", v(axis), Term::num(round6(*degrees))),
    }
}

/// One line per command, numbered from 1.
pub fn plan_text(commands: &[Command]) -> String {
    commands.iter().enumerate().map(|(i, c)| format!("{}. {}\n", i + 1, command_text(c))).collect()
}

/// `NotAchieved` for the first fluent `pred(syms..)` of `fluents` that is not among the state
/// facts of `emu` (each fact `pred(t, syms.., rest..)` with these leading symbols counts).
pub(crate) fn require(emu: &Emulator, fluents: &[(&str, &[&str])]) -> Result<(), PlanFailure> {
    let facts = emu.state_facts(0);
    for (pred, syms) in fluents {
        let holds = facts.iter().any(|a| {
            a.pred == *pred
                && a.args.len() > syms.len()
                && syms.iter().zip(&a.args[1..]).all(|(s, t)| matches!(t, Term::Sym(x, _) if x == s))
        });
        if !holds {
            return Err(PlanFailure::NotAchieved { fluent: Fluent(pred, syms).to_string() });
        }
    }
    Ok(())
}

struct Fluent<'a>(&'a str, &'a [&'a str]);

impl fmt::Display for Fluent<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}({})", self.0, self.1.join(", "))
    }
}
