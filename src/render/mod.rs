//! Line drawings of emulator states: hidden-line-removed orthographic views of the workspace
//! (table outline, every piece, features, the gripper, labels) as SVG or PNG, and storyboards.
//!
//! Pipeline, one direction: an [`ArmState`] (piece poses, hotspot, gripper) -> cells at world
//! poses (`body.rs`: a convex primitive minus its holes) -> 3D edges (`edges.rs`: block edges,
//! cylinder rims as exact circles, cylinder silhouette lines for the view, hole rims) ->
//! visible runs (`visibility.rs`) -> a [`Drawing`] in screen millimetres -> `svg.rs` /
//! `png.rs` / `storyboard.rs`.
//!
//! Hidden lines are removed, not drawn faint: an edge is sampled finely, every sample tested
//! (does a ray toward the viewer pass through material of any cell, honouring holes?) and
//! each change of visibility refined by bisection, so only the visible runs are emitted. The
//! gripper is drawn on top (occluded only by itself). Output is byte-stable: coordinates are
//! rounded to 0.01 mm and everything is emitted in piece, cell and edge order.
//!
//! The renderer never changes the world: it replays an episode in the [`Emulator`] and draws
//! the states the emulator reports. It does no IO; the caller passes the font for PNG labels.

mod body;
mod camera;
mod edges;
mod png;
mod storyboard;
mod svg;
#[cfg(test)]
mod tests;
mod visibility;

use nalgebra::Point3;

use crate::emulator::{Emulator, StepReport};
use crate::knowledge::Episode;
use crate::solid::SolidError;
use crate::world::{PieceId, Pose, World};

pub use camera::View;
pub use png::png;
pub use storyboard::{storyboard, StoryFrame};
pub use svg::{svg, SvgConfig};

/// Why a picture could not be made.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RenderError {
    #[error("step {step} is beyond the episode's {commands} command(s) (steps run from 0, the start, to {commands})")]
    StepBeyond { step: usize, commands: usize },
    #[error(transparent)]
    Solid(#[from] SolidError),
    #[error("the font for the labels cannot be read: {0}")]
    Font(String),
    #[error("the picture cannot be rasterized: {0}")]
    Raster(String),
    #[error("{reasons} reason(s) given for an episode of {commands} command(s)")]
    Reasons { reasons: usize, commands: usize },
}

/// What the renderer draws of one moment: where every piece is and what the gripper does.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmState {
    /// Pose of each piece, indexed by [`PieceId`].
    pub poses: Vec<Pose>,
    pub hotspot: Pose,
    pub open: bool,
    pub holding: Option<PieceId>,
    /// The fingers' inner faces along the closing axis (where they touch a held piece).
    pub jaws: crate::solid::Jaws,
    /// The pieces the command that led to this state moved (drawn highlighted); none at the start.
    pub moved: Vec<PieceId>,
}

/// A piece moved when its pose changed by more than the drawings show: 0.01 mm (the
/// precision of their coordinates) or a ten-thousandth of a radian.
fn moved(before: &Pose, after: &Pose) -> bool {
    (after.translation.vector - before.translation.vector).norm() > 0.01 || after.rotation.angle_to(&before.rotation) > 1e-4
}

impl ArmState {
    /// The emulator's current state.
    pub fn of(emu: &Emulator) -> ArmState {
        ArmState { poses: emu.poses().to_vec(), hotspot: *emu.hotspot(), open: emu.is_open(), holding: emu.holding(), jaws: emu.jaws(), moved: Vec::new() }
    }

    /// The emulator's state after a command, `before` the state the command started from.
    pub fn after(before: &ArmState, emu: &Emulator) -> ArmState {
        let mut s = ArmState::of(emu);
        s.moved = (0..s.poses.len()).filter(|&k| before.poses.get(k).is_some_and(|b| moved(b, &s.poses[k]))).map(|k| PieceId(k as u32)).collect();
        s
    }
}

/// The states of an episode: the start, then the state and report after every command.
pub fn replay(ep: &Episode) -> Result<(ArmState, Vec<(ArmState, StepReport)>), SolidError> {
    let mut emu = Emulator::new(&ep.world)?;
    let start = ArmState::of(&emu);
    let mut steps: Vec<(ArmState, StepReport)> = Vec::with_capacity(ep.commands.len());
    for cmd in &ep.commands {
        let report = emu.step(cmd);
        let state = ArmState::after(steps.last().map_or(&start, |s| &s.0), &emu);
        steps.push((state, report));
    }
    Ok((start, steps))
}

/// The state at the start (`step` 0) or after command `step` of an episode.
pub fn state_at(ep: &Episode, step: usize) -> Result<ArmState, RenderError> {
    if step > ep.commands.len() {
        return Err(RenderError::StepBeyond { step, commands: ep.commands.len() });
    }
    let mut emu = Emulator::new(&ep.world)?;
    let mut state = ArmState::of(&emu);
    for cmd in ep.commands.iter().take(step) {
        emu.step(cmd);
        state = ArmState::after(&state, &emu);
    }
    Ok(state)
}

/// A point of the drawing plane, in millimetres: x to the right, y down (SVG's convention).
pub type Point2 = [f64; 2];

/// A visible piece of an edge, projected.
#[derive(Clone, Debug, PartialEq)]
pub enum Stroke {
    Line(Point2, Point2),
    /// A cubic Bezier (a projected circular arc of at most 90 degrees).
    Cubic(Point2, Point2, Point2, Point2),
}

impl Stroke {
    pub fn start(&self) -> Point2 {
        match self {
            Stroke::Line(a, _) | Stroke::Cubic(a, ..) => *a,
        }
    }
    pub fn end(&self) -> Point2 {
        match self {
            Stroke::Line(_, b) | Stroke::Cubic(_, _, _, b) => *b,
        }
    }
}

/// The visible strokes of one piece and where its label goes.
#[derive(Clone, Debug, PartialEq)]
pub struct PieceDrawing {
    pub id: PieceId,
    pub name: String,
    /// Visible runs of the solid's own edges (block edges, cylinder rims and silhouettes).
    pub edges: Vec<Stroke>,
    /// Visible runs of its features' edges (rims and walls of sockets and bores).
    pub features: Vec<Stroke>,
    /// A visible point of the piece for its name, if any of it is visible.
    pub label: Option<Point2>,
    /// The gripper holds it (drawn in orange).
    pub held: bool,
    /// The command that led to this state moved it (drawn with a heavier line; green when not held).
    pub moved: bool,
}

/// An axis-aligned rectangle of the drawing plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    pub min: Point2,
    pub max: Point2,
}

impl Bounds {
    pub fn empty() -> Bounds {
        Bounds { min: [f64::INFINITY; 2], max: [f64::NEG_INFINITY; 2] }
    }
    pub fn add(&mut self, p: Point2) {
        self.min = [self.min[0].min(p[0]), self.min[1].min(p[1])];
        self.max = [self.max[0].max(p[0]), self.max[1].max(p[1])];
    }
    pub fn union(&self, o: &Bounds) -> Bounds {
        let mut b = *self;
        b.add(o.min);
        b.add(o.max);
        b
    }
    pub fn is_empty(&self) -> bool {
        !(self.min[0] <= self.max[0] && self.min[1] <= self.max[1])
    }
    pub fn width(&self) -> f64 {
        self.max[0] - self.min[0]
    }
    pub fn height(&self) -> f64 {
        self.max[1] - self.min[1]
    }
}

/// A finished line drawing of one state from one view.
#[derive(Clone, Debug, PartialEq)]
pub struct Drawing {
    pub view: View,
    /// The table's outline (the visible runs of its border at z = 0).
    pub table: Vec<Stroke>,
    pub pieces: Vec<PieceDrawing>,
    /// The gripper (fingers, palm, wrist), drawn on top of everything.
    pub gripper: Vec<Stroke>,
    /// Everything the state occupies on the drawing plane (the table too), hidden parts included.
    pub bounds: Bounds,
    /// What the pieces and the gripper occupy: the default framing ([`Fit::Subject`]).
    pub subject: Bounds,
}

/// What a picture is framed on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Framing {
    /// The pieces and the gripper, so that the assembly fills the picture.
    #[default]
    Subject,
    /// The whole table (and whatever stands out of it).
    Table,
}

impl Framing {
    pub fn from_name(s: &str) -> Option<Framing> {
        match s {
            "pieces" | "subject" => Some(Framing::Subject),
            "table" => Some(Framing::Table),
            _ => None,
        }
    }
}

impl Drawing {
    /// The region `fit` frames, before the margin.
    pub fn framed(&self, fit: Framing) -> Bounds {
        match fit {
            Framing::Subject if !self.subject.is_empty() => self.subject,
            _ => self.bounds,
        }
    }
}

/// Draw `state` of `world` from `view`.
pub fn draw(world: &World, state: &ArmState, view: View) -> Drawing {
    let cam = camera::Camera::new(view);
    let tol = visibility::Tolerance::of(world);
    let cells = body::cells(world, &state.poses);
    let mut bounds = Bounds::empty();
    let mut pieces: Vec<PieceDrawing> = world
        .piece_ids()
        .map(|id| PieceDrawing { id, name: world.name(id).to_string(), edges: Vec::new(), features: Vec::new(), label: None, held: state.holding == Some(id), moved: state.moved.contains(&id) })
        .collect();
    let mut areas = vec![Bounds::empty(); pieces.len()];
    for edge in edges::edges(&cells, &cam) {
        edge.curve.extend_bounds(&cam, &mut bounds);
        if let Some(area) = cells[edge.cell].piece.and_then(|id| areas.get_mut(id.index())) {
            edge.curve.extend_bounds(&cam, area);
        }
        let runs = visibility::visible_runs(&cells, &edge, &cam, &tol);
        let strokes = edges::strokes(&edge.curve, &runs, &cam);
        if let Some(pd) = cells[edge.cell].piece.and_then(|id| pieces.get_mut(id.index())) {
            if edge.feature {
                pd.features.extend(strokes);
            } else {
                pd.edges.extend(strokes);
            }
        }
    }
    let table = table_strokes(world, &cells, &cam, &tol, &mut bounds);
    let pieces_box = areas.iter().fold(Bounds::empty(), |b, a| if a.is_empty() { b } else { b.union(a) });
    let mut gripper_box = Bounds::empty();
    let gripper = gripper_strokes(world, state, &cam, &tol, &mut gripper_box);
    // the gripper is framed with the pieces when it holds one or works near them, not when it
    // waits far above
    let near = {
        let m = 0.5 * pieces_box.width().max(pieces_box.height());
        let grown = Bounds { min: [pieces_box.min[0] - m, pieces_box.min[1] - m], max: [pieces_box.max[0] + m, pieces_box.max[1] + m] };
        !gripper_box.is_empty() && gripper_box.min[0] <= grown.max[0] && gripper_box.max[0] >= grown.min[0] && gripper_box.min[1] <= grown.max[1] && gripper_box.max[1] >= grown.min[1]
    };
    let subject = if pieces_box.is_empty() || state.holding.is_some() || near { pieces_box.union(&gripper_box) } else { pieces_box };
    bounds = bounds.union(&gripper_box);
    // labels keep a label's height apart (the SVG's label size is about 1/36 of the picture)
    let spacing = bounds.width().max(bounds.height()) / 36.0;
    let candidates: Vec<Vec<Point2>> =
        pieces.iter().zip(&areas).map(|(pd, area)| visibility::label_candidates(&cells, pd, area, &cam)).collect();
    for (pd, label) in pieces.iter_mut().zip(visibility::place_labels(&candidates, spacing)) {
        pd.label = label;
    }
    Drawing { view, table, pieces, gripper, bounds, subject }
}

/// The table's border at z = 0, with the parts behind pieces removed.
fn table_strokes(
    world: &World,
    cells: &[body::Cell],
    cam: &camera::Camera,
    tol: &visibility::Tolerance,
    bounds: &mut Bounds,
) -> Vec<Stroke> {
    let t = &world.table;
    let c = [
        Point3::new(t.x_min, t.y_min, 0.0),
        Point3::new(t.x_max, t.y_min, 0.0),
        Point3::new(t.x_max, t.y_max, 0.0),
        Point3::new(t.x_min, t.y_max, 0.0),
    ];
    let mut out = Vec::new();
    for i in 0..4 {
        let curve = edges::Curve::Segment(c[i], c[(i + 1) % 4]);
        curve.extend_bounds(cam, bounds);
        let runs = visibility::runs(&curve, |p| visibility::visible_from_outside(cells, p, cam, tol));
        out.extend(edges::strokes(&curve, &runs, cam));
    }
    out
}

/// The gripper at the hotspot: two fingers, a palm and a wrist, the emulator's solid from the
/// gripper facts, occluded only by themselves.
fn gripper_strokes(
    world: &World,
    state: &ArmState,
    cam: &camera::Camera,
    tol: &visibility::Tolerance,
    bounds: &mut Bounds,
) -> Vec<Stroke> {
    let parts = body::gripper_cells(&state.hotspot, &world.gripper, state.jaws);
    let mut out = Vec::new();
    for edge in edges::edges(&parts, cam) {
        edge.curve.extend_bounds(cam, bounds);
        let runs = visibility::visible_runs(&parts, &edge, cam, tol);
        out.extend(edges::strokes(&edge.curve, &runs, cam));
    }
    out
}
