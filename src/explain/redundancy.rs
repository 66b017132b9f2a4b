//! Redundant and crucial motions inside the explanation's instances, found by asking the emulator: a run of motions one MoveTo (or nothing) replaces, and a motion no MoveTo can replace.
//!
//! For every innermost task instance of the network (one with no parts), its commands are cut
//! into maximal runs of consecutive motions (`move_to`, `translate`, `rotate`). From the state
//! before a stretch of a run, the emulator tries a cheaper replacement:
//! - nothing, when the state after the stretch equals the state before it (there and back);
//! - one `move_to` to the hotspot's pose after the stretch, when it ends in the same state
//!   as the stretch did (same state facts, untimed): the path did not matter.
//!
//! First every stretch after which the state is the one before it (a wiggle there and back)
//! is reported, replaced by nothing: those commands are not needed. Then, from each remaining
//! start, the longest stretch of two or more commands (the idle ones aside) that one
//! `move_to` replaces is reported redundant: needed as a motion, but not as these commands. A single `translate` or `rotate` that no `move_to` to its end pose reproduces is
//! crucial: the emulator's own outcome for the `move_to` says why (a `move_to` may not end
//! with the held piece overlapping another, so it cannot insert). Nothing here reads command
//! numbers or piece names: only the network's intervals and the emulator's states.

use super::network::Network;
use crate::emulator::{pose_term, Emulator, Outcome, Trace};
use crate::lang::ast::Atom;
use crate::solid::SolidError;
use crate::vocab::untimed_term;
use crate::world::{Command, World};
use std::collections::BTreeSet;

/// A run of commands inside a needed instance that a cheaper one replaces.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Redundant {
    /// The commands of the run, in order.
    pub commands: Vec<u32>,
    /// The replacing command (`move_to(pose(..))`), or `None` when nothing is needed.
    pub replacement: Option<String>,
    pub why: String,
}

/// A motion that a `move_to` to the same pose cannot replace.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Crucial {
    pub command: u32,
    pub why: String,
}

fn is_motion(c: &Command) -> bool {
    matches!(c, Command::MoveTo(_) | Command::Translate { .. } | Command::Rotate { .. })
}

fn state_set(facts: &[Atom]) -> BTreeSet<String> {
    facts.iter().map(|a| untimed_term(a).to_string()).collect()
}

/// The redundant runs and crucial motions of the network's innermost task instances.
pub fn find(world: &World, commands: &[Command], trace: &Trace, net: &Network) -> Result<(Vec<Redundant>, Vec<Crucial>), SolidError> {
    // Runs of motions, each inside one innermost instance.
    let mut runs: BTreeSet<(u32, u32)> = BTreeSet::new();
    for i in net.instances.iter().filter(|i| !i.joint && i.parts.is_empty()) {
        let Some((a, e)) = i.interval else { continue };
        let mut t = a;
        while t <= e {
            if commands.get(t as usize - 1).is_some_and(is_motion) {
                let s = t;
                while t < e && commands.get(t as usize).is_some_and(is_motion) {
                    t += 1;
                }
                runs.insert((s, t));
            }
            t += 1;
        }
    }
    let mut redundant = Vec::new();
    let mut crucial = Vec::new();
    let mut emu = Emulator::new(world)?;
    let mut done = 0u32; // commands the emulator has executed
    let state_after = |t: u32| -> BTreeSet<String> {
        if t == 0 {
            state_set(&trace.initial)
        } else {
            trace.steps.get(t as usize - 1).map(|s| state_set(&s.facts)).unwrap_or_default()
        }
    };
    for &(s, e) in &runs {
        // there and back: a stretch after which the state is the one before it
        let mut idle: BTreeSet<u32> = BTreeSet::new();
        let mut i = s;
        while i <= e {
            let before = state_after(i - 1);
            match (i..=e).find(|&j| state_after(j) == before) {
                Some(j) => {
                    redundant.push(Redundant {
                        commands: (i..=j).collect(),
                        replacement: None,
                        why: "the state after them is the state before them: they change nothing".into(),
                    });
                    idle.extend(i..=j);
                    i = j + 1;
                }
                None => i += 1,
            }
        }
        // the rest: the longest stretch one move_to replaces, from each start
        let mut i = s;
        while i <= e {
            if idle.contains(&i) {
                i += 1;
                continue;
            }
            while done + 1 < i {
                if let Some(c) = commands.get(done as usize) {
                    emu.step(c);
                }
                done += 1;
            }
            let mut taken = None;
            for j in (i + 1..=e).rev() {
                let kept: Vec<u32> = (i..=j).filter(|t| !idle.contains(t)).collect();
                if kept.len() < 2 {
                    break;
                }
                let Some(hot) = hotspot_after(commands, j, &emu, i) else { continue };
                let mut alt = emu.clone();
                let report = alt.step(&Command::MoveTo(hot));
                if report.outcome == Outcome::Done && state_set(&alt.state_facts(j)) == state_after(j) {
                    taken = Some((j, kept, format!("move_to({})", pose_term(&hot))));
                    break;
                }
            }
            match taken {
                Some((j, kept, m)) => {
                    redundant.push(Redundant {
                        commands: kept,
                        replacement: Some(m),
                        why: "one move_to to their end pose ends in the same state: the path did not matter".into(),
                    });
                    i = j + 1;
                }
                None => {
                    if commands.get(i as usize - 1).is_some_and(|c| !matches!(c, Command::MoveTo(_))) {
                        if let Some(hot) = hotspot_after(commands, i, &emu, i) {
                            let mut alt = emu.clone();
                            let report = alt.step(&Command::MoveTo(hot));
                            if report.outcome != Outcome::Done || state_set(&alt.state_facts(i)) != state_after(i) {
                                let why = if report.outcome != Outcome::Done {
                                    format!("a move_to to the same pose cannot do it: {}", report.outcome)
                                } else {
                                    "a move_to to the same pose ends in another state".to_string()
                                };
                                crucial.push(Crucial { command: i, why });
                            }
                        }
                    }
                    i += 1;
                }
            }
        }
    }
    redundant.sort_by_key(|r| r.commands.first().copied());
    Ok((redundant, crucial))
}

/// The hotspot's pose after command `j`, by running the emulator on from the state before
/// command `from` (`emu`).
fn hotspot_after(commands: &[Command], j: u32, emu: &Emulator, from: u32) -> Option<crate::world::Pose> {
    let mut e = emu.clone();
    for t in from..=j {
        e.step(commands.get(t as usize - 1)?);
    }
    Some(*e.hotspot())
}
