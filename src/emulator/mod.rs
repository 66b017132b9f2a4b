//! The arm emulator of section 4.1: a parallel-jaw gripper driven by the five primitives
//! (`Open`, `Close`, `Rotate`, `Translate`, `MoveTo`), moving the pieces of a [`World`] and
//! reporting each step's outcome and the state facts after it.
//!
//! Physics, as implemented (the gripper's own body and fingers are not solids; only the held
//! piece and the other pieces collide):
//! - **Close** grasps the piece whose filled solid contains the hotspot (within the contact
//!   tolerance; the deepest if several) when its width along the hotspot's X (closing) axis
//!   through the hotspot is at most `max_opening`; otherwise the gripper closes on nothing
//!   (an outcome, not an error). The grasp offset (hotspot to piece) is fixed at Close and the
//!   held piece then moves rigidly with the hotspot. Closing a closed gripper is refused.
//! - **Open** releases the held piece (opening an open gripper does nothing).
//! - **MoveTo** ignores collisions along its path but is refused (state unchanged) if the
//!   held piece would end interpenetrating another piece with holes *filled*, or below the
//!   table; so it can never end in an inserted pose. Without a held piece it always succeeds.
//! - **Translate(dir, d)** is a guarded straight move ([`Model::sweep_piece_pieces`]): the
//!   held piece moves along dir until it would interpenetrate (holes honoured) another piece
//!   or the table, and stops there touching; the hotspot moves with it. A shaft therefore
//!   passes through a bore or into a socket only when aligned and fitting. Without a held
//!   piece the hotspot moves the whole distance.
//! - **Rotate(axis, deg)** turns the hotspot (and the held piece) about the axis through the
//!   hotspot; refused if the held piece would end interpenetrating (holes honoured) another
//!   piece or the table.
//! - **Settling**: after every command, each unheld piece that rests on nothing
//!   ([`Model::support_piece_pieces`]) falls straight down by a guarded move along -Z onto the
//!   table or the highest surface under it, lowest pieces first; the report lists who fell
//!   and how far. A piece resting on the held piece stays where it is.
//! - Non-finite or negative command arguments are refused with a reason.

mod commands;
pub mod facts;
#[cfg(test)]
mod tests;

use std::fmt;

use crate::lang::ast::Atom;
use crate::solid::{Model, Obstacle, SolidError};
use crate::world::{Command, PieceId, Pose, World};

pub use facts::{pose_from_term, pose_term, PoseTermError};

/// The emulated arm and workspace.
#[derive(Clone, Debug)]
pub struct Emulator {
    model: Model,
    names: Vec<String>,
    poses: Vec<Pose>,
    hotspot: Pose,
    open: bool,
    max_opening: f64,
    /// The held piece and its pose in the hotspot frame.
    held: Option<(PieceId, Pose)>,
}

/// What stopped a motion, by name (for reports).
#[derive(Clone, Debug, PartialEq)]
pub enum Blocker {
    Table,
    Piece { id: PieceId, name: String },
}

impl fmt::Display for Blocker {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Blocker::Table => f.write_str("the table"),
            Blocker::Piece { name, .. } => write!(f, "piece {name}"),
        }
    }
}

/// How one command went.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Outcome {
    /// The command did what it asked.
    Done,
    /// A guarded translate stopped early, touching `blocker`.
    StoppedAtContact { travelled: f64, requested: f64, blocker: Blocker },
    /// The command was not carried out; nothing changed.
    Refused { reason: String },
    /// The gripper closed but holds nothing.
    ClosedOnNothing { reason: String },
}

impl fmt::Display for Outcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Outcome::Done => f.write_str("done"),
            Outcome::StoppedAtContact { travelled, requested, blocker } => write!(
                f,
                "stopped at contact with {blocker} after {travelled:.3} of {requested:.3} mm"
            ),
            Outcome::Refused { reason } => write!(f, "refused: {reason}"),
            Outcome::ClosedOnNothing { reason } => write!(f, "closed on nothing: {reason}"),
        }
    }
}

/// A piece that fell while settling.
#[derive(Clone, Debug, PartialEq)]
pub struct Fall {
    pub piece: PieceId,
    pub name: String,
    pub distance: f64,
    /// What it landed on.
    pub onto: Blocker,
}

impl fmt::Display for Fall {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} fell {:.3} mm onto {}", self.name, self.distance, self.onto)
    }
}

/// The outcome of one command and the pieces that fell after it.
#[derive(Clone, Debug, PartialEq)]
pub struct StepReport {
    pub outcome: Outcome,
    pub fallen: Vec<Fall>,
}

impl fmt::Display for StepReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.outcome)?;
        for fall in &self.fallen {
            write!(f, "; {fall}")?;
        }
        Ok(())
    }
}

/// One command of a simulated episode: the command, its report and the state facts after it.
#[derive(Clone, Debug, PartialEq)]
pub struct TraceStep {
    pub command: Command,
    pub report: StepReport,
    pub facts: Vec<Atom>,
}

/// A simulated episode: the initial state facts (t = 0) and one step per command (t = 1..n).
#[derive(Clone, Debug, PartialEq)]
pub struct Trace {
    pub initial: Vec<Atom>,
    pub steps: Vec<TraceStep>,
}

/// Run `commands` from the world's initial state.
pub fn simulate(world: &World, commands: &[Command]) -> Result<Trace, SolidError> {
    let mut emu = Emulator::new(world)?;
    let initial = emu.state_facts(0);
    let mut steps = Vec::with_capacity(commands.len());
    for (i, cmd) in commands.iter().enumerate() {
        let report = emu.step(cmd);
        let t = u32::try_from(i + 1).unwrap_or(u32::MAX);
        steps.push(TraceStep { command: cmd.clone(), report, facts: emu.state_facts(t) });
    }
    Ok(Trace { initial, steps })
}

impl Emulator {
    /// An emulator in the world's initial state (pieces as placed, gripper as started, empty).
    pub fn new(world: &World) -> Result<Emulator, SolidError> {
        let model = Model::build(world)?;
        Ok(Emulator {
            model,
            names: world.pieces.iter().map(|p| p.name.clone()).collect(),
            poses: world.placements.clone(),
            hotspot: world.start.hotspot,
            open: world.start.open,
            max_opening: world.gripper.max_opening,
            held: None,
        })
    }

    /// Carry out one command, then let unsupported pieces settle.
    pub fn step(&mut self, cmd: &Command) -> StepReport {
        let outcome = self.execute(cmd);
        let fallen = self.settle();
        StepReport { outcome, fallen }
    }

    /// The state facts after command `t` (the relations are listed in [`facts`]).
    pub fn state_facts(&self, t: u32) -> Vec<Atom> {
        facts::state_facts(self, t)
    }

    pub fn model(&self) -> &Model {
        &self.model
    }
    pub fn pose(&self, p: PieceId) -> Option<&Pose> {
        self.poses.get(p.index())
    }
    pub fn poses(&self) -> &[Pose] {
        &self.poses
    }
    pub fn hotspot(&self) -> &Pose {
        &self.hotspot
    }
    pub fn holding(&self) -> Option<PieceId> {
        self.held.map(|(p, _)| p)
    }
    pub fn is_open(&self) -> bool {
        self.open
    }
    pub fn name(&self, p: PieceId) -> &str {
        self.names.get(p.index()).map(String::as_str).unwrap_or("?")
    }
    pub fn find(&self, name: &str) -> Option<PieceId> {
        self.names.iter().position(|n| n == name).map(|i| PieceId(i as u32))
    }

    fn blocker(&self, o: Obstacle) -> Blocker {
        match o {
            Obstacle::Table => Blocker::Table,
            Obstacle::Piece(id) => Blocker::Piece { id, name: self.name(id).to_string() },
        }
    }
}
