//! How many gripper commands a generator takes from a state, counted without running it: the PDDL export's action costs (`tests.rs` checks the count against the generators' own commands).
//!
//! Every generator picks one piece (its first argument) and puts it somewhere. The pick is a
//! `MoveTo` and a `Close` (an `Open` first when the fingers are closed); when the generator
//! turns one of the piece's features by more than a quarter turn, the pick is a side grasp,
//! a lift (`Translate`) and a `Rotate` (a smaller turn rides on the transfer's `MoveTo`). The
//! put is a `MoveTo` and an `Open`; an insertion's is a `MoveTo`, the guarded `Translate` and
//! an `Open`. An insertion whose peg must turn over but cannot be held past its shaft's root
//! from the side (a peg standing on a low head) turns it over onto the table first (that
//! transfer, then a pick from above). Turning up a feature that faces up already takes nothing. The count depends only on the moved piece and the turned feature
//! ([`count_args`]), and on how they lie in the state.

use nalgebra::Vector3;

use super::achieve::{GenError, GENERATORS};
use super::PlanFailure;
use crate::emulator::Emulator;
use crate::solid::HoleKind;
use crate::vocab::relations::FACING;

/// What a generator does, for counting its commands: which feature argument it turns, onto
/// which direction, and how many commands its put takes.
struct Shape {
    /// The argument (a feature of the moved piece) the generator turns, if any.
    turned: Option<usize>,
    target: Target,
    put: usize,
}

/// Where the turned feature must end.
#[derive(Clone, Copy)]
enum Target {
    /// Nothing is turned.
    None,
    /// The feature's opening (either opening of a bore or two-ended shaft) faces up.
    Up,
    /// The feature's axis is vertical, keeping its sense.
    Vertical,
    /// The shaft's tip points down (into a hole facing up, as the insertion's schemata need).
    Down,
}

fn shape(name: &str) -> Result<Shape, GenError> {
    let s = match name {
        "orient_feature_up" => Shape { turned: Some(1), target: Target::Up, put: 2 },
        "move_aside" | "place_on" => Shape { turned: None, target: Target::None, put: 2 },
        "stack_aligned" => Shape { turned: Some(1), target: Target::Vertical, put: 2 },
        "insert" | "insert_through" => Shape { turned: Some(1), target: Target::Down, put: 3 },
        _ => return Err(GenError::Unknown(name.to_string())),
    };
    Ok(s)
}

/// The argument positions of generator `name` that its command count depends on: the moved
/// piece, and the feature it turns when it turns one.
pub fn count_args(name: &str) -> Result<Vec<usize>, GenError> {
    let s = shape(name)?;
    Ok(std::iter::once(0).chain(s.turned).collect())
}

/// The fewest gripper commands generator `name` takes from any state in which the gripper
/// holds nothing (every generator ends by letting go): a pick with the fingers open and the
/// put, or nothing for turning up a feature that may face up already. The planner's
/// admissible estimate of the commands a generator still to run will add.
pub fn command_floor(name: &str) -> Result<usize, GenError> {
    let s = shape(name)?;
    Ok(if matches!(s.target, Target::Up) { 0 } else { 2 + s.put })
}

/// The number of gripper commands generator `name` takes from `emu`'s state to move the
/// piece `args[0]` (the other arguments as [`super::generate`] takes them; only those
/// [`count_args`] names are read).
pub fn command_count(emu: &Emulator, name: &str, args: &[&str]) -> Result<usize, GenError> {
    let s = shape(name)?;
    let (_, kinds) = GENERATORS.iter().find(|g| g.0 == name).ok_or_else(|| GenError::Unknown(name.to_string()))?;
    if kinds.len() != args.len() {
        return Err(GenError::Arity { name: name.into(), expected: kinds.len(), found: args.len() });
    }
    let p = emu.find(args[0]).ok_or_else(|| GenError::NotAPiece { name: name.into(), arg: args[0].to_string() })?;
    let mut pick = if emu.is_open() { 2 } else { 3 };
    if let Some(i) = s.turned {
        let feature = args[i];
        // a feature that faces up already needs nothing
        if matches!(s.target, Target::Up) && emu.holding() != Some(p) && super::require(emu, &[(FACING, &[args[0], feature, "up"])]).is_ok() {
            return Ok(0);
        }
        let pose = emu.pose(p).ok_or(PlanFailure::UnknownPiece(p))?;
        let unknown = || PlanFailure::UnknownFeature { piece: args[0].to_string(), feature: feature.to_string() };
        let pm = emu.model().piece(p).ok_or_else(unknown)?;
        let (frame, both) = if let Some(h) = pm.hole(feature) {
            (pose * h.axis, h.kind == HoleKind::Bore)
        } else if let Some(sh) = pm.shaft(feature) {
            (pose * sh.axis, sh.two_ended)
        } else if let Some(sf) = pm.surfaces().iter().find(|x| x.name == feature) {
            (pose * sf.frame, false)
        } else {
            return Err(unknown().into());
        };
        let mut dir = frame.rotation * Vector3::z();
        let to = match s.target {
            Target::None => dir,
            Target::Up => {
                if both && dir.z < 0.0 {
                    dir = -dir;
                }
                Vector3::z()
            }
            Target::Vertical => Vector3::z() * if dir.z >= 0.0 { 1.0 } else { -1.0 },
            Target::Down => -Vector3::z(),
        };
        if super::grasp::needs_side_turn(&dir, &to) {
            // a side grasp, a lift clear of the table, and a Rotate about the approach
            pick += 2;
            if matches!(s.target, Target::Down) {
                if pm.shaft(feature).is_some_and(|sh| super::ops::insertion_turns_over(emu, p, sh, &to, super::PlanConfig::default().drop)) {
                    // turned over onto the table (the put: MoveTo, Open), then picked from above
                    pick += 2 + 2;
                }
            }
        }
    }
    Ok(pick + s.put)
}
