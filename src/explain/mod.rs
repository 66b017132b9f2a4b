//! The justification analyzer (section 4.4): explains how an observed episode's commands reach its goal, as a network of schema instances.
//!
//! [`explain`] runs the episode in the emulator, gives the rule engine the episode's base
//! facts (`base.rs` documents each relation) and, command by command, the state after it.
//! Each command suggests the schemata indexed by its kind, and each activated schema those
//! indexed by its name ([`Library::suggestion_closure`]); only suggested schemata become
//! rules, so the work for a command does not grow with the schemata it does not suggest.
//! Joints, and the goal concept defined over them, are time-indexed (`J(t, roles..)`: holds
//! after command t), so each is recognised with the command that makes it true. After the last
//! command the goal is looked up after each command from the end back: reached, the proof
//! after the command from which it held through the end becomes the explanation [`Network`]
//! (`network.rs`), and a later command is needed only when the goal would not hold at the end
//! without it (it keeps the goal); not reached: the closest unmet condition is found by
//! descending the rule engine's why-not reports.

mod joints;
mod network;
mod query;
mod redundancy;
mod stored;
mod suggest;
mod report;
mod svg;

pub use network::{FluentUse, Instance, InstanceId, Network, Source};
pub use query::{episode_engine, episode_engine_for};
pub use redundancy::{Crucial, Redundant};
pub use suggest::Event;
pub use stored::{answers, digest, digest_by, from_answers, Build};
pub use report::{list as command_list, Why, WhyStep};
pub use svg::to_svg;

use crate::emulator::{simulate, Trace};
use crate::knowledge::Episode;
use crate::lang::ast::{Atom, Literal, Term};
use crate::lang::term::{match_term, substitute_atom};
use crate::rules::{Config, Engine, RulesError};
use crate::vocab::{base, command_kind, Library};
use crate::solid::{Model, SolidError};
use std::collections::BTreeSet;

/// Why an episode could not be explained at all.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum ExplainError {
    #[error("episode {episode} has no goal(..) fact: there is nothing to explain")]
    NoGoal { episode: String },
    #[error(transparent)]
    Solid(#[from] SolidError),
    #[error("the schema library's rules are not valid: {0}")]
    Rules(RulesError),
    /// A rule evaluation ran out of its budget ([`RulesError::Budget`], naming the rule).
    #[error("{0}")]
    Stopped(RulesError),
}

impl From<RulesError> for ExplainError {
    fn from(e: RulesError) -> ExplainError {
        match e {
            RulesError::Budget { .. } => ExplainError::Stopped(e),
            other => ExplainError::Rules(other),
        }
    }
}

/// What happened when command t was observed (the timeline's events at t, as text).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Observation {
    pub command: u32,
    /// Schemata suggested by this command or by the instances it completed, with bindings.
    pub suggested: Vec<String>,
    /// Instances activated by this command (recognised with it as their last command).
    pub activated: Vec<String>,
    /// Suggestions removed from the working set: no instance can activate them any more.
    pub cancelled: Vec<String>,
}

fn observation(t: u32, events: &[Event]) -> Observation {
    let pick = |kind: &str| -> Vec<String> {
        events.iter().filter(|e| e.event == kind).map(|e| {
            let b: Vec<String> = e.bindings.iter().map(|(k, v)| format!("?{k} = {v}")).collect();
            let b = if b.is_empty() { String::new() } else { format!(" {{{}}}", b.join(", ")) };
            match kind {
                "activated" => e.instance.clone().unwrap_or_default(),
                _ => format!("{}{b} (suggested by {})", e.schema, e.by),
            }
        }).collect()
    };
    Observation { command: t, suggested: pick("suggested"), activated: pick("activated"), cancelled: pick("cancelled") }
}

/// The explanation of an episode.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Explanation {
    pub episode: String,
    pub goal: String,
    pub achieved: bool,
    /// When not achieved: the closest unmet condition.
    pub unmet: Option<String>,
    /// When not achieved: the command whose emulator event explains the miss, if any.
    pub failure: Option<Failure>,
    /// When not achieved: the unmet state conditions in words (from the relations' table).
    pub unmet_in_words: Vec<String>,
    /// The commands the emulator refused (reached goal or not): each changed nothing.
    pub refused: Vec<Refusal>,
    pub network: Network,
    /// Command texts, index 0 = command 1.
    pub commands: Vec<String>,
    pub needed: Vec<u32>,
    pub not_needed: Vec<u32>,
    /// Pieces that are part of the result (in the goal's joints).
    pub pieces: Vec<String>,
    pub observations: Vec<Observation>,
    /// The command from which the goal held through the end of the episode, by the joint
    /// rules on each state (0: from the start); `None` when it does not hold at the end.
    pub goal_first_held: Option<u32>,
    /// Commands after the goal first held that keep it: without one of them, it would not
    /// hold at the end (the only commands after `goal_first_held` that are needed).
    pub keeps_goal: Vec<u32>,
    /// Every suggestion, activation and cancellation, in order.
    pub timeline: Vec<Event>,
    /// Runs of commands inside the explanation's instances that one cheaper command (or
    /// none) replaces, by the emulator.
    pub redundant: Vec<Redundant>,
    /// Motions inside the explanation's instances that no MoveTo to the same pose replaces.
    pub crucial: Vec<Crucial>,
    /// Motions needed because a needed relative motion (`translate`, `rotate`) moves on from
    /// the pose they reached, though no instance covers them.
    pub supports: Vec<Support>,
    /// The emulator's state facts after each step, untimed (index 0 = initial).
    #[serde(skip)]
    pub trace: Option<Trace>,
    /// What each command did, in words (index 0: command 1), when read back from the store
    /// without a trace; empty otherwise (the trace says it).
    #[serde(skip)]
    pub effects: Vec<String>,
    /// The digest of the episode and library it was computed from ([`digest`]).
    #[serde(skip)]
    pub digest: String,
    /// Schemata that became rules for this episode.
    pub suggested_schemata: Vec<String>,
    /// The result's joints as mechanism schemata (hooks, variables, bounds), checked.
    pub joints: Vec<crate::mechanism::Joint>,
    /// The goal fact's proof (for the generalizer).
    #[serde(skip)]
    pub goal_proof: Option<crate::rules::Proof>,
}

/// Settings of the analyzer.
#[derive(Clone, Copy, Debug)]
pub struct ExplainConfig {
    /// Evaluate command by command (incremental) rather than once at the end.
    pub incremental: bool,
}

impl Default for ExplainConfig {
    fn default() -> ExplainConfig {
        ExplainConfig { incremental: true }
    }
}

/// Explain `ep` with the schemata and knowledge of `lib`.
pub fn explain(ep: &Episode, lib: &Library, config: ExplainConfig) -> Result<Explanation, ExplainError> {
    let goal = ep.goal.clone().ok_or_else(|| ExplainError::NoGoal { episode: ep.name.clone() })?;
    let model = Model::build(&ep.world)?;
    let trace = simulate(&ep.world, &ep.commands)?;

    // Suggestion: command kinds, then schemata through their `suggested_by` index.
    let mut kinds: BTreeSet<String> = ep.commands.iter().map(|c| command_kind(c).to_string()).collect();
    // the start state suggests the joints it may already hold (an assembly given built)
    kinds.extend(start_joints(lib, &trace));
    let selected: Vec<usize> = lib.suggestion_closure(&kinds).into_iter().collect();
    let (mut engine, observations, timeline) = recognise(ep, lib, &selected, &model, &trace, config)?;

    let n = ep.commands.len() as u32;
    let mut x = Explanation {
        episode: ep.name.clone(),
        goal: goal.to_string(),
        achieved: false,
        unmet: None,
        failure: None,
        unmet_in_words: Vec::new(),
        refused: refusals(ep, &trace),
        network: Network::default(),
        commands: ep.command_text.clone(),
        needed: Vec::new(),
        not_needed: (1..=n).collect(),
        pieces: Vec::new(),
        observations,
        goal_first_held: None,
        keeps_goal: Vec::new(),
        timeline,
        redundant: Vec::new(),
        crucial: Vec::new(),
        supports: Vec::new(),
        trace: None,
        effects: Vec::new(),
        digest: stored::digest(ep, lib),
        suggested_schemata: selected.iter().map(|&i| lib.schemata()[i].id.0.clone()).collect(),
        joints: Vec::new(),
        goal_proof: None,
    };
    // The goal's proof is taken after the command from which it held through the end.
    let goal_first_held = first_held(&engine, lib, &goal, n);
    let Some(proof) = goal_first_held.and_then(|g| engine.lookup(&lib.at_time(&goal, g))).and_then(|id| engine.proof(id)) else {
        let at_end = lib.at_time(&goal, n);
        let unmet = closest_unmet(&mut engine, &at_end, 0, &mut x.unmet_in_words);
        x.failure = failing_command(ep, &trace, &goal, &unmet);
        x.unmet = Some(unmet);
        x.trace = Some(trace);
        return Ok(x);
    };
    let network = network::build(&engine, lib, &proof, &selected);
    let g = goal_first_held.unwrap_or(n);
    x.joints = joints::joints(&network, lib, &ep.world, &model, &trace, g);
    x.goal_first_held = goal_first_held;
    let needed_map = network::needed_commands(&network);
    let (redundant, crucial) = redundancy::find(&ep.world, &ep.commands, &trace, &network)?;
    // a stretch that changes nothing (replaced by no command) is not needed
    let idle: BTreeSet<u32> =
        redundant.iter().filter(|r| r.replacement.is_none()).flat_map(|r| r.commands.iter().copied()).collect();
    // after the goal first held, only a command without which it would not hold at the end
    x.keeps_goal = keepers(lib, ep, &model, &trace, &goal, g, &idle)?;
    x.needed = needed_map.keys().copied().filter(|&t| t >= 1 && t <= g && !idle.contains(&t)).chain(x.keeps_goal.iter().copied()).collect();
    x.needed.sort_unstable();
    x.needed.dedup();
    x.supports = supports(&ep.commands, &x.needed, &idle, &redundant);
    x.needed.extend(x.supports.iter().map(|s| s.command));
    x.needed.sort_unstable();
    x.needed.dedup();
    x.not_needed = (1..=n).filter(|t| !x.needed.contains(t)).collect();
    x.redundant = redundant;
    x.crucial = crucial;
    x.pieces = result_pieces(&network, ep, &goal);
    x.network = network;
    x.achieved = true;
    x.trace = Some(trace);
    x.goal_proof = Some(proof);
    Ok(x)
}

/// A motion a needed relative motion moves on from.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Support {
    /// The motion (its command number).
    pub command: u32,
    /// The needed `translate` or `rotate` that starts from the pose it reached.
    pub for_command: u32,
}

/// The motions the needed relative motions move on from: a `translate` or `rotate` starts from
/// the pose the motion before it reached (an `open` or `close` between them moves nothing, a
/// stretch that changes nothing is skipped), so that motion is needed too, and, when it is
/// relative itself, the one before it, back to a `move_to`. A run one `move_to` replaces
/// starts from nowhere: its commands need nothing before them.
fn supports(commands: &[crate::world::Command], needed: &[u32], idle: &BTreeSet<u32>, redundant: &[Redundant]) -> Vec<Support> {
    use crate::world::Command;
    let relative = |t: u32| matches!(commands.get(t as usize - 1), Some(Command::Translate { .. } | Command::Rotate { .. }));
    let motion = |t: u32| matches!(commands.get(t as usize - 1), Some(Command::MoveTo(_) | Command::Translate { .. } | Command::Rotate { .. }));
    let replaced: BTreeSet<u32> = redundant.iter().filter(|r| r.replacement.is_some()).flat_map(|r| r.commands.iter().copied()).collect();
    let mut have: BTreeSet<u32> = needed.iter().copied().collect();
    let mut out = Vec::new();
    let mut work: Vec<u32> = needed.to_vec();
    while let Some(t) = work.pop() {
        if !relative(t) || replaced.contains(&t) {
            continue;
        }
        let Some(s) = (1..t).rev().find(|&s| !idle.contains(&s) && motion(s)) else { continue };
        if have.insert(s) {
            out.push(Support { command: s, for_command: t });
            work.push(s);
        }
    }
    out.sort_by_key(|s| s.command);
    out
}

/// The rule engine over the suggested schemata, given the episode's facts command by command
/// (or all at once), what each evaluation activated, and the timeline of suggestions.
fn recognise(ep: &Episode, lib: &Library, selected: &[usize], model: &Model, trace: &Trace, config: ExplainConfig) -> Result<(Engine, Vec<Observation>, Vec<Event>), ExplainError> {
    let mut engine = Engine::new(Config::default().with_budget(lib.budget()));
    let mut clauses: Vec<crate::lang::ast::Clause> = lib.rules().to_vec();
    for &i in selected {
        clauses.extend(lib.schemata()[i].recognition_rules());
    }
    // the top-level knowledge, the suggested schemata and the goal, and what they depend on:
    // the schemata's object concepts only when one of these calls them (a learned schema of
    // three assemblies has concepts of sixteen roles, too many bindings to enumerate)
    let mut roots: Vec<String> = lib.top_level_heads().collect();
    roots.extend(selected.iter().map(|&i| lib.schemata()[i].id.0.clone()));
    roots.extend(ep.goal.iter().map(|g| g.pred.clone()));
    let refs = crate::rules::relevant_clauses(&clauses.iter().collect::<Vec<_>>(), roots);
    engine.add_clauses(&refs)?;

    let mut first = base::static_facts(&ep.world, model);
    first.extend(base::holds_facts(0, &trace.initial));
    first.extend(base::gap_facts(0, &ep.world, model, &trace.initial));
    engine.add_facts(&first)?;
    engine.evaluate();
    engine.check_budget()?;

    // The instances recognised so far, and how many rows of each schema's relation they are:
    // after an evaluation that recomputed nothing, only the rows past those are new.
    let names: Vec<&str> = selected.iter().map(|&i| lib.schemata()[i].id.0.as_str()).collect();
    let instance_text = |name: &str, row: &[crate::rules::Value]| {
        format!("{name}({})", row.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(", "))
    };
    let mut seen: BTreeSet<String> = BTreeSet::new();
    let mut lens = vec![0usize; names.len()];
    let mut observations = Vec::new();
    let n = ep.commands.len() as u32;
    let mut pending: Vec<Atom> = Vec::new();
    let mut recomputed = true;
    let mut tracker = suggest::Tracker::new(lib);
    // A joint instance `J(t, roles..)` is one per step while the joint holds: it is new (activated)
    // only after a command after which it did not hold; the step it last held after, by roles.
    let mut joint_held: std::collections::HashMap<String, u32> = std::collections::HashMap::new();
    let mut new_instances = |engine: &Engine, recomputed: bool| -> Vec<suggest::Seen> {
        let mut fresh = Vec::new();
        for (k, name) in names.iter().enumerate() {
            let start = if recomputed { 0 } else { lens[k] };
            let schema = &lib.schemata()[selected[k]];
            let mut rows = engine.facts_from(name, start);
            let joint = schema.kind == crate::schema::SchemaKind::Joint;
            let time = |row: &[crate::rules::Value]| row.first().and_then(|v| match v.to_term() {
                Term::Num(x, _) if x >= 0.0 => Some(x as u32),
                _ => None,
            });
            if joint {
                rows.sort_by_key(|r| time(r));
            }
            for row in rows {
                let text = instance_text(name, &row);
                if seen.insert(text.clone()) {
                    if joint {
                        let (Some(t), roles) = (time(&row), instance_text(name, &row[1..])) else { continue };
                        let before = joint_held.insert(roles, t);
                        if t > 0 && before == Some(t - 1) {
                            continue;
                        }
                    }
                    fresh.push(suggest::parse(schema, text, row.iter().map(|v| v.to_term()).collect()));
                }
            }
            lens[k] = engine.relation(name).map_or(0, |r| engine.len(r));
        }
        fresh.sort_by(|a, b| a.text.cmp(&b.text));
        fresh
    };
    new_instances(&engine, recomputed);
    let held = |facts: &[Atom]| -> Option<String> {
        facts.iter().find(|a| a.pred == crate::vocab::relations::HOLDING).and_then(|a| a.args.last()).map(|p| p.to_string())
    };
    for (i, step) in trace.steps.iter().enumerate() {
        let t = i as u32 + 1;
        pending.extend(base::command_facts(t, &step.command));
        pending.extend(base::holds_facts(t, &step.facts));
        pending.extend(base::gap_facts(t, &ep.world, model, &step.facts));
        if t == n {
            pending.push(base::last_fact(n));
        }
        if config.incremental || t == n {
            let stats = engine.add_facts(&pending)?;
            engine.check_budget()?;
            pending.clear();
            recomputed = stats.recomputed_from.is_some() || !config.incremental;
            let activated = new_instances(&engine, recomputed);
            let before = held(if i == 0 { &trace.initial } else { &trace.steps[i - 1].facts });
            let after = held(&step.facts);
            let from = tracker.events.len();
            tracker.observe(t, command_kind(&step.command), (before.as_deref(), after.as_deref()), &activated, t == n);
            observations.push(observation(t, &tracker.events[from..]));
        }
    }
    if n == 0 {
        engine.add_facts(&[base::last_fact(0)])?;
        engine.evaluate();
        engine.check_budget()?;
    }
    Ok((engine, observations, tracker.events))
}

/// The pieces of the result: those bound in the goal's joints, and the goal's own.
fn result_pieces(network: &Network, ep: &Episode, goal: &Atom) -> Vec<String> {
    let mut pieces: BTreeSet<String> = BTreeSet::new();
    for i in network.instances.iter().filter(|i| i.joint) {
        for (_, v) in &i.bindings {
            if ep.world.find(v).is_some() {
                pieces.insert(v.clone());
            }
        }
    }
    for a in &goal.args {
        if let Term::Sym(p, _) = a {
            if ep.world.find(p).is_some() {
                pieces.insert(p.clone());
            }
        }
    }
    pieces.into_iter().collect()
}

/// The first command of the last stretch of states after which the goal holds, by the
/// time-indexed joint rules the analyzer evaluated (asked from the end back, one lookup per
/// step of that stretch); `None` when it does not hold at the end.
fn first_held(engine: &Engine, lib: &Library, goal: &Atom, n: u32) -> Option<u32> {
    let mut first = None;
    for t in (0..=n).rev() {
        if engine.lookup(&lib.at_time(goal, t)).is_none() {
            break;
        }
        first = Some(t);
    }
    first
}

/// The commands after `g` (the goal first held) without which, by the emulator and the
/// shared goal test, the goal would not hold at the end: each is left out of the episode in
/// turn (a stretch that changes nothing is passed over). Without the last command the end is
/// the trace's state before it; for an earlier one the emulator runs to `g` once and each
/// replay is of the commands after it, so the cost is `g + (n - g)^2` steps.
fn keepers(lib: &Library, ep: &Episode, model: &Model, trace: &Trace, goal: &Atom, g: u32, idle: &BTreeSet<u32>) -> Result<Vec<u32>, ExplainError> {
    let n = ep.commands.len() as u32;
    if g >= n {
        return Ok(Vec::new());
    }
    let rules = crate::vocab::goal::goal_rules(lib);
    let mut at_g: Option<crate::emulator::Emulator> = None;
    let mut out = Vec::new();
    for c in (g + 1..=n).filter(|c| !idle.contains(c)) {
        let end = if c == n {
            if n == 1 { trace.initial.clone() } else { trace.steps[n as usize - 2].facts.clone() }
        } else {
            if at_g.is_none() {
                let mut emu = crate::emulator::Emulator::new(&ep.world)?;
                for k in &ep.commands[..g as usize] {
                    emu.step(k);
                }
                at_g = Some(emu);
            }
            let mut emu = at_g.clone().expect("the emulator after g");
            for (i, k) in ep.commands.iter().enumerate().skip(g as usize) {
                if i as u32 + 1 != c {
                    emu.step(k);
                }
            }
            emu.state_facts(n - 1)
        };
        if !crate::vocab::goal::goal_holds(&rules, &ep.world, model, &end, goal)? {
            out.push(c);
        }
    }
    Ok(out)
}

/// The joint schemata whose recognition reads a fluent the start state has (`inserted` of a
/// shaft given in its hole): the start state suggests them, so that they are recognised at
/// time 0 and not only after a command that suggests them.
fn start_joints(lib: &Library, trace: &Trace) -> Vec<String> {
    let have: BTreeSet<&str> = trace.initial.iter().map(|a| a.pred.as_str()).collect();
    lib.schemata()
        .iter()
        .filter(|s| s.kind == crate::schema::SchemaKind::Joint)
        .filter(|s| {
            s.recognition_rules().iter().any(|r| {
                r.body.iter().any(|l| match l {
                    Literal::Pos(a) if a.pred == crate::vocab::relations::FL => {
                        a.args.get(1).and_then(crate::lang::term::term_atom).is_some_and(|f| have.contains(f.pred.as_str()))
                    }
                    _ => false,
                })
            })
        })
        .map(|s| s.id.0.clone())
        .collect()
}

/// A command the emulator refused to execute: it changed nothing.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Refusal {
    pub command: u32,
    /// The command as written.
    pub text: String,
    /// The emulator's refusal, in words ("the gripper is already closed").
    pub reason: String,
}

/// The commands of `ep` the emulator refused, in order.
pub fn refusals(ep: &Episode, trace: &Trace) -> Vec<Refusal> {
    trace
        .steps
        .iter()
        .enumerate()
        .filter_map(|(i, s)| match &s.report.outcome {
            crate::emulator::Outcome::Refused { reason } => {
                Some(Refusal { command: i as u32 + 1, text: ep.command_text.get(i).cloned().unwrap_or_default(), reason: reason.clone() })
            }
            _ => None,
        })
        .collect()
}

/// The command named as the cause of a missed goal, with the emulator's event for it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Failure {
    pub command: u32,
    /// The command as written.
    pub text: String,
    /// The emulator's event, in words ("stopped at contact with piece C after 12 of 50 mm").
    pub event: String,
    /// The pieces of the goal's unmet condition that the event concerns.
    pub pieces: Vec<String>,
}

/// The last command whose emulator event (a stop at contact, a refusal, a close on nothing, a
/// fall, but not the released piece settling) concerns a piece of the goal's unmet condition (the piece held, the blocker, the
/// fallen piece); failing that, the last command with any such event. `None` when every
/// command did what it asked.
fn failing_command(ep: &Episode, trace: &Trace, goal: &Atom, unmet: &str) -> Option<Failure> {
    let words: BTreeSet<&str> = unmet.split(|c: char| !c.is_alphanumeric() && c != '_').filter(|w| !w.is_empty()).collect();
    let goal_text = goal.to_string();
    let goal_words: BTreeSet<&str> = goal_text.split(|c: char| !c.is_alphanumeric() && c != '_').filter(|w| !w.is_empty()).collect();
    let mut any: Option<Failure> = None;
    for (i, step) in trace.steps.iter().enumerate().rev() {
        let r = &step.report;
        let before = if i == 0 { ep.world.start.holding.map(|p| ep.world.name(p).to_string()) } else { trace.steps[i - 1].gripper.holding.clone() };
        // the piece a command lets go of settling is what letting go does, not a failure
        let released = |name: &str| before.as_deref() == Some(name) && step.gripper.holding.is_none();
        if matches!(r.outcome, crate::emulator::Outcome::Done) && r.fallen.iter().all(|f| released(&f.name)) {
            continue;
        }
        let mut involved: BTreeSet<String> = BTreeSet::new();
        involved.extend(before);
        involved.extend(step.gripper.holding.clone());
        if let crate::emulator::Outcome::StoppedAtContact { blocker: crate::emulator::Blocker::Piece { name, .. }, .. } = &r.outcome {
            involved.insert(name.clone());
        }
        involved.extend(r.fallen.iter().map(|f| f.name.clone()));
        let pieces: Vec<String> = involved.into_iter().filter(|p| words.contains(p.as_str()) || goal_words.contains(p.as_str())).collect();
        let f = Failure {
            command: i as u32 + 1,
            text: ep.command_text.get(i).cloned().unwrap_or_default(),
            event: r.to_string(),
            pieces: pieces.clone(),
        };
        if !pieces.is_empty() {
            return Some(f);
        }
        if any.is_none() {
            any = Some(f);
        }
    }
    any
}

/// Descend the why-not reports from `atom` to the deepest literal that fails.
fn closest_unmet(engine: &mut Engine, atom: &Atom, depth: usize, words: &mut Vec<String>) -> String {
    let Ok(w) = engine.why_not(atom) else { return format!("{atom} does not hold") };
    if w.holds {
        return format!("{atom} holds");
    }
    let Some(c) = w.candidates.iter().find(|c| c.literal_text.is_some()) else {
        return format!("{atom} does not hold, and no rule can derive it");
    };
    let lit = c.literal_text.clone().unwrap_or_default();
    let held: Vec<String> = engine
        .rule(c.rule)
        .map(|r| {
            r.body
                .iter()
                .take(c.failed_literal.unwrap_or(0))
                .filter_map(|l| match l {
                    Literal::Pos(a) if a.pred.chars().next().is_some_and(|ch| ch.is_uppercase()) => {
                        Some(instantiate(a, &c.binding))
                    }
                    _ => None,
                })
                .collect()
        })
        .unwrap_or_default();
    if depth < 6 {
        if let Some(Literal::Pos(inner)) = c.literal.clone() {
            let pred = inner.pred.clone();
            if pred.chars().next().is_some_and(|ch| ch.is_uppercase()) && inner.args.iter().all(|a| !matches!(a, Term::Var(..))) {
                let deeper = closest_unmet(engine, &inner, depth + 1, words);
                return if held.is_empty() { deeper } else { format!("{} hold, but {deeper}", held.join(" and ")) };
            }
            // every positive literal of the rule that has no match under the binding
            let mut failing: Vec<(String, Atom)> = Vec::new();
            if let Some(rule) = engine.rule(c.rule).cloned() {
                for l in &rule.body {
                    if let Literal::Pos(a) = l {
                        let text = instantiate(a, &c.binding);
                        let probe_atom = substitute_atom(a, &c.values);
                        let probe = crate::lang::ast::Query { body: vec![Literal::Pos(probe_atom.clone())], span: Default::default() };
                        if engine.query(&probe).map(|a| a.is_empty()).unwrap_or(false) {
                            failing.push((text, probe_atom));
                        }
                    }
                }
            }
            if failing.is_empty() {
                failing.push((lit.clone(), inner));
            }
            words.extend(failing.iter().filter_map(|(_, a)| crate::vocab::relations::in_words(a)));
            let texts: Vec<&str> = failing.iter().map(|(t, _)| t.as_str()).collect();
            let mut msg = format!("{atom} needs {}, which {}", texts.join(" and "), if texts.len() > 1 { "do not hold" } else { "does not hold" });
            if !held.is_empty() {
                msg = format!("{} hold, but {msg}", held.join(" and "));
            }
            let nears: Vec<String> = failing.iter().filter_map(|(_, a)| near_miss(engine, a)).collect();
            if !nears.is_empty() {
                msg.push_str(&format!(" (nearest: {})", nears.join("; ")));
            }
            return msg;
        }
    }
    format!("{atom} needs {lit}, which does not hold")
}

fn instantiate(a: &Atom, binding: &[(String, String)]) -> String {
    let mut text = a.to_string();
    for (v, val) in binding {
        let var = if v.starts_with('?') { v.clone() } else { format!("?{v}") };
        text = replace_var(&text, &var, val);
    }
    text
}

fn replace_var(text: &str, var: &str, val: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(i) = rest.find(var) {
        let after = &rest[i + var.len()..];
        let boundary = after.chars().next().is_none_or(|c| !(c.is_alphanumeric() || c == '_'));
        out.push_str(&rest[..i]);
        out.push_str(if boundary { val } else { var });
        rest = after;
    }
    out.push_str(rest);
    out
}

/// The fact of the same relation that differs from `pattern` in the fewest constant places.
fn near_miss(engine: &Engine, pattern: &Atom) -> Option<String> {
    let mut best: Option<(usize, String)> = None;
    for row in engine.facts(&pattern.pred) {
        if row.len() != pattern.args.len() {
            continue;
        }
        let terms: Vec<Term> = row.iter().map(|v| v.to_term()).collect();
        // a fact of another fluent (a pose for a travel) is no near miss: it says nothing
        if !pattern.args.iter().zip(&terms).all(|(p, g)| same_shape(p, g)) {
            continue;
        }
        let cost: usize = pattern.args.iter().zip(&terms).map(|(p, g)| distance(p, g)).sum();
        let text = format!("{}({})", pattern.pred, row.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(", "));
        if cost > 0 && best.as_ref().is_none_or(|(c, _)| cost < *c) {
            best = Some((cost, text));
        }
    }
    best.map(|(_, t)| t)
}

/// Whether `g` has the functors of `p` wherever `p` has a compound term.
fn same_shape(p: &Term, g: &Term) -> bool {
    match (p, g) {
        (Term::Compound(f, xs, _), Term::Compound(h, ys, _)) => f == h && xs.len() == ys.len() && xs.iter().zip(ys).all(|(x, y)| same_shape(x, y)),
        (Term::Compound(..), _) => false,
        _ => true,
    }
}

fn distance(p: &Term, g: &Term) -> usize {
    match (p, g) {
        (Term::Var(..), _) => 0,
        // an earlier argument (the subject) counts more than a later one (a detail)
        (Term::Compound(f, xs, _), Term::Compound(h, ys, _)) if f == h && xs.len() == ys.len() => {
            xs.iter().zip(ys).enumerate().map(|(i, (x, y))| distance(x, y) * (xs.len() - i)).sum()
        }
        (Term::List(xs, _), Term::List(ys, _)) if xs.len() == ys.len() => xs.iter().zip(ys).map(|(x, y)| distance(x, y)).sum(),
        _ => {
            let mut b = std::collections::HashMap::new();
            if match_term(p, g, &mut b) {
                0
            } else {
                1 + if matches!(p, Term::Compound(..)) { 5 } else { 0 }
            }
        }
    }
}

pub use crate::kb::{ExplanationGraph, GraphEdge, GraphNode};

/// Build the stored graph of an explanation.
pub fn graph(x: &Explanation) -> ExplanationGraph {
    let mut g = ExplanationGraph::default();
    let goal = g.add_node(GraphNode::Goal(x.goal.clone()));
    let cmds: Vec<_> = x
        .commands
        .iter()
        .enumerate()
        .map(|(k, t)| g.add_node(GraphNode::Command { index: k as u32 + 1, text: t.clone(), needed: x.needed.contains(&(k as u32 + 1)) }))
        .collect();
    let nodes: Vec<_> = x
        .network
        .instances
        .iter()
        .map(|i| {
            let commands = match i.interval {
                Some((a, e)) if a <= e => (a..=e).collect(),
                _ => Vec::new(),
            };
            g.add_node(GraphNode::Instance { schema: i.schema.0.clone(), text: i.text.clone(), commands })
        })
        .collect();
    let mut givens: std::collections::BTreeMap<String, petgraph::stable_graph::NodeIndex> = Default::default();
    for i in &x.network.instances {
        let me = nodes[i.id.0 as usize];
        for p in &i.parts {
            g.add_edge(nodes[p.0 as usize], me, GraphEdge::PartOf);
        }
        for u in &i.uses {
            match u.source {
                Source::By(a) => {
                    g.add_edge(nodes[a.0 as usize], me, GraphEdge::Achieves(u.fluent.clone()));
                }
                Source::Initial => {
                    let n = *givens.entry(u.fluent.clone()).or_insert_with(|| g.add_node(GraphNode::Given(u.fluent.clone())));
                    g.add_edge(n, me, GraphEdge::Uses);
                }
                _ => {}
            }
        }
        if i.parts.is_empty() {
            if let Some((a, e)) = i.interval {
                for t in a..=e {
                    if let Some(c) = cmds.get(t as usize - 1) {
                        g.add_edge(*c, me, GraphEdge::Covers);
                    }
                }
            }
        }
    }
    for r in &x.network.roots {
        g.add_edge(nodes[r.0 as usize], goal, GraphEdge::Defines);
    }
    g
}
