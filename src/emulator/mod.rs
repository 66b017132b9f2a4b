//! The arm emulator of section 4.1: a parallel-jaw gripper driven by the five primitives
//! (`Open`, `Close`, `Rotate`, `Translate`, `MoveTo`), moving the pieces of a [`World`] and
//! reporting each step's outcome, its events and the state facts after it.
//!
//! Physics, as implemented. The gripper is a solid ([`crate::solid::gripper_parts`], sizes
//! from the gripper facts): two fingers, a palm and a wrist. The *carried set* of a motion is
//! the held piece, every piece fixed to a carried piece by a snug fit (a shaft inserted in a
//! hole with a snug clearance, either way round) and every unheld piece resting on a carried
//! piece, transitively; it moves with the hotspot as one rigid body, and is reported as
//! carried along. Collisions are never checked between the gripper and its carried set.
//! - **MoveTo** ignores the path (as the paper's MoveTo does) but its end pose must be
//!   possible: refused (state unchanged) if the approach would point up (the hotspot
//!   approaching from below), if the hotspot would leave the reach, if a gripper part would
//!   end in the table or in a piece not carried, or if a carried piece would end in the table
//!   or interpenetrating another piece with holes *filled* (so it never ends inserted).
//! - **Translate(dir, d)** is a guarded straight move of the gripper and the carried set: it
//!   stops, touching, at the first contact of any of them (holes honoured for pieces) with
//!   the table or a piece not carried, and names what touched what. A shaft therefore passes
//!   through a bore or into a socket only when aligned and fitting.
//! - **Rotate(axis, deg)** turns the gripper and the carried set about the axis through the
//!   hotspot; it is checked along the whole turn (steps of at most 1 mm of travel for the
//!   farthest point, then the end): refused if anything would hit, if the approach would
//!   point up at any step, or if the turn tilts a carried piece that rests loose on another.
//! - **Close** holds a piece only on a real grasp: the piece whose filled solid holds the
//!   hotspot. Each finger closes along X until its pad meets the piece (closing lines across
//!   the pad, then backed off until the finger's box clears the piece). The grasp holds when
//!   that width is within the opening, the contact normals lie within the friction angle
//!   atan(mu) of the closing line (antipodal: parallel faces of a block, the two sides of a
//!   cylinder; where a pad first meets an edge, the normals where the closing line through
//!   the hotspot meets the faces), each pad touches the piece (holes honoured) over at least
//!   `min_contact` along or across the finger, and the closing fingers hit no other piece.
//!   Otherwise the gripper closes on nothing (an outcome, with the reason). The grasp offset
//!   is then fixed. Closing a closed gripper is refused.
//! - **Open** releases the held piece; the fingers open to the widest opening (refused if they
//!   would hit a piece on the way). The released piece settles; if it or anything else would
//!   not be stable where it lands, the Open is refused and the state left unchanged.
//! - **Settling** ends every command: each unheld, uncarried piece that rests on nothing
//!   ([`Model::support_piece_pieces`]) falls straight down onto the table or the highest
//!   surface under it, lowest first; the report lists who fell and how far (events).
//! - **Stability**: a piece at rest is stable when its centre of mass lies over the convex
//!   hull of its contacts with what supports it, within the contact tolerance
//!   ([`Emulator::stability`]); contacts are the hull points of both bodies and a grid of
//!   vertical probes over their overlap in plan view.
//! - **Start states** are checked by [`check_start`]: no two pieces interpenetrate, none is
//!   below the table, every piece not held at the start (`start_holding`) rests on something
//!   and is stable, and the gripper itself hits nothing.
//! - Non-finite or negative command arguments are refused with a reason.

mod commands;
pub mod facts;
mod motion;
mod stability;
#[cfg(test)]
mod tests;

use std::fmt;

use crate::lang::ast::Atom;
use crate::solid::{Jaws, Model, Obstacle, SolidError};
use crate::world::{Command, GripperSpec, PieceId, Pose, World};

pub use motion::approach_up;
pub use facts::{pose_from_term, pose_term, PoseTermError};
pub use stability::{check_start, StartError, Unstable};

/// The emulated arm and workspace.
#[derive(Clone, Debug)]
pub struct Emulator {
    /// Shared by every clone: the solid model and the names never change.
    model: std::sync::Arc<Model>,
    names: std::sync::Arc<[String]>,
    poses: Vec<Pose>,
    hotspot: Pose,
    open: bool,
    gripper: GripperSpec,
    /// The fingers' inner faces along the closing axis.
    jaws: Jaws,
    /// The held piece and its pose in the hotspot frame.
    held: Option<(PieceId, Pose)>,
    /// The table's area: a piece rests on the table only within it.
    table: crate::world::Table,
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
    /// A guarded translate stopped early, touching `blocker`: the held piece, or `body` (a
    /// gripper part or another carried piece) when it was that which touched.
    StoppedAtContact { travelled: f64, requested: f64, blocker: Blocker, body: Option<String> },
    /// The command was not carried out; nothing changed.
    Refused { reason: String },
    /// The gripper closed but holds nothing.
    ClosedOnNothing { reason: String },
}

impl fmt::Display for Outcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Outcome::Done => f.write_str("done"),
            Outcome::StoppedAtContact { travelled, requested, blocker, body: None } => write!(
                f,
                "stopped at contact with {blocker} after {travelled:.3} of {requested:.3} mm"
            ),
            Outcome::StoppedAtContact { travelled, requested, blocker, body: Some(body) } => write!(
                f,
                "stopped at contact of {body} with {blocker} after {travelled:.3} of {requested:.3} mm"
            ),
            Outcome::Refused { reason } => write!(f, "refused: {reason}"),
            Outcome::ClosedOnNothing { reason } => write!(f, "closed on nothing: {reason}"),
        }
    }
}

/// What a motion hit: the moving body (a gripper part or a carried piece) and the obstacle.
#[derive(Clone, Debug, PartialEq)]
pub struct Hit {
    /// `first finger`, `second finger`, `palm`, `wrist`, or a carried piece's name.
    pub body: String,
    pub blocker: Blocker,
}

impl fmt::Display for Hit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} would hit {}", self.body, self.blocker)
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

/// The outcome of one command, the pieces carried along with the held one, and the pieces
/// that fell after it.
#[derive(Clone, Debug, PartialEq)]
pub struct StepReport {
    pub outcome: Outcome,
    /// Pieces other than the held one that moved with it (riders and snug-fixed pieces).
    pub carried: Vec<String>,
    pub fallen: Vec<Fall>,
}

impl fmt::Display for StepReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.outcome)?;
        if !self.carried.is_empty() {
            write!(f, "; {} carried along", self.carried.join(", "))?;
        }
        for fall in &self.fallen {
            write!(f, "; {fall}")?;
        }
        Ok(())
    }
}

/// One command of a simulated episode: the command, its report, the gripper and the state
/// facts after it.
#[derive(Clone, Debug, PartialEq)]
pub struct TraceStep {
    pub command: Command,
    pub report: StepReport,
    pub gripper: GripperState,
    pub facts: Vec<Atom>,
}

/// The gripper after a command: the hotspot pose, the distance between the pads and the
/// held piece's name.
#[derive(Clone, Debug, PartialEq)]
pub struct GripperState {
    pub hotspot: Pose,
    pub opening: f64,
    pub holding: Option<String>,
}

impl GripperState {
    /// `{"pose": {"p": [x, y, z], "axis": [ax, ay, az], "deg": d}, "opening": mm, "holding":
    /// name or null}`; the axis-angle as in pose terms (deg in [0, 180], axis [0, 0, 1] at 0),
    /// numbers rounded to 1e-6.
    pub fn to_json(&self) -> serde_json::Value {
        let r6 = |x: f64| {
            let y = (x * 1e6).round() / 1e6;
            if y == 0.0 || !y.is_finite() { 0.0 } else { y }
        };
        let t = self.hotspot.translation.vector;
        let (axis, deg) = match self.hotspot.rotation.axis_angle() {
            Some((a, ang)) if r6(ang.to_degrees()) != 0.0 => {
                let mut a = a.into_inner();
                if r6(ang.to_degrees()) >= 180.0 && a.iter().copied().find(|c| c.abs() > 1e-9).is_some_and(|c| c < 0.0) {
                    a = -a;
                }
                ([r6(a.x), r6(a.y), r6(a.z)], r6(ang.to_degrees()))
            }
            _ => ([0.0, 0.0, 1.0], 0.0),
        };
        serde_json::json!({
            "pose": { "p": [r6(t.x), r6(t.y), r6(t.z)], "axis": axis, "deg": deg },
            "opening": r6(self.opening),
            "holding": self.holding,
        })
    }
}

impl StepReport {
    /// The step's events as JSON objects: `{"event": "stopped", "body", "blocker",
    /// "travelled", "requested"}` for a guarded move stopped at contact (body: the held
    /// piece or a gripper part), `{"event": "carried", "piece"}` for each piece carried along
    /// with the held one, `{"event": "fell", "piece", "distance", "onto"}` for each fall.
    pub fn events_json(&self, holding: Option<&str>) -> Vec<serde_json::Value> {
        let r6 = |x: f64| (x * 1e6).round() / 1e6;
        let mut out = Vec::new();
        if let Outcome::StoppedAtContact { travelled, requested, blocker, body } = &self.outcome {
            out.push(serde_json::json!({
                "event": "stopped",
                "body": body.clone().or_else(|| holding.map(str::to_string)),
                "blocker": blocker.to_string(),
                "travelled": r6(*travelled),
                "requested": r6(*requested),
            }));
        }
        for c in &self.carried {
            out.push(serde_json::json!({ "event": "carried", "piece": c }));
        }
        for f in &self.fallen {
            out.push(serde_json::json!({ "event": "fell", "piece": f.name, "distance": r6(f.distance), "onto": f.onto.to_string() }));
        }
        out
    }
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
        let gripper = GripperState {
            hotspot: emu.hotspot,
            opening: emu.jaws.opening(),
            holding: emu.holding().map(|p| emu.name(p).to_string()),
        };
        steps.push(TraceStep { command: cmd.clone(), report, gripper, facts: emu.state_facts(t) });
    }
    Ok(Trace { initial, steps })
}

impl Emulator {
    /// An emulator in the world's initial state (pieces as placed, gripper as started, empty).
    pub fn new(world: &World) -> Result<Emulator, SolidError> {
        let model = Model::build(world)?;
        let mut emu = Emulator {
            model: std::sync::Arc::new(model),
            names: world.pieces.iter().map(|p| p.name.clone()).collect(),
            poses: world.placements.clone(),
            hotspot: world.start.hotspot,
            open: world.start.open,
            gripper: world.gripper.clone(),
            jaws: if world.start.open { Jaws::open(&world.gripper) } else { Jaws::shut() },
            held: None,
            table: world.table.clone(),
        };
        if let Some(p) = world.start.holding {
            if let Some(pose) = emu.poses.get(p.index()).copied() {
                emu.held = Some((p, emu.hotspot.inv_mul(&pose)));
                if let Some(j) = emu.grasp_jaws(p) {
                    emu.jaws = j;
                }
            }
        }
        Ok(emu)
    }

    /// Carry out one command, then let unsupported pieces settle.
    pub fn step(&mut self, cmd: &Command) -> StepReport {
        let done = self.execute(cmd);
        let mut fallen = done.fallen;
        fallen.extend(self.settle());
        let carried = done.carried.into_iter().map(|p| self.name(p).to_string()).collect();
        StepReport { outcome: done.outcome, carried, fallen }
    }

    /// The gripper's facts (sizes, opening, friction).
    pub fn gripper(&self) -> &GripperSpec {
        &self.gripper
    }
    /// The fingers' inner faces along the closing axis (hotspot frame).
    pub fn jaws(&self) -> Jaws {
        self.jaws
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
