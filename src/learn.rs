//! The generalizer (section 4.5): explanation-based generalization of an explanation's proof into a learned task schema, written in the facts language.
//!
//! Goal regression over the proof: starting from the goal concept's definition with fresh
//! variables, every rule application of the proof is renamed apart and unified with the
//! literal it proves, so only the bindings the rules force survive; constants the proof did
//! not depend on (piece names, positions, where a blocker was put) become variables. A fluent
//! that an instance used and another instance made true is a causal link: the achiever is
//! regressed through the schema effect that matches the fluent, so only the variables the
//! link shares are tied (the piece moved aside to clear the wheel stays a free variable).
//! Operational conditions (static facts of the pieces and the comparisons on them) become the
//! schema's `applicable` rule; anything about time (command numbers, steps) is dropped.
//!
//! The achievers that make the goal's joints true are the schema's steps; the others become
//! ordered subgoals (`subgoal(K, FLUENT, HOW)`), to be achieved at planning time only if the
//! fluent does not already hold. Fluents the steps needed that were simply true from the start
//! of the training episode become subgoals too (`subgoal(K, FLUENT, any)`: whatever makes
//! such a fluent true), since another world may not offer them.
//!
//! The generalizer uses the explanation's redundancy ([`Explanation::redundant`]): a run of
//! training commands that one `move_to` (or nothing) replaces is not part of what the schema
//! learned. Each such run becomes a `replaced(STEP, PART, COMMANDS, BY, "why")` declaration
//! of the block (the step or subgoal achiever it was inside, the innermost schema whose
//! commands they were, `move_to` or `nothing`), and the steps in words name the replacement.
//! The claim is checked before it is written: the training episode as the schema does it (the
//! needed commands, each redundant run replaced) is replayed in a fresh emulator, and only
//! when every command is carried out and the goal holds at its end are the replacements
//! declared ([`Reduced`]). The declarations are provenance, like `learned_from`: the same
//! goal learned from an episode with other redundant runs is the same schema.

use crate::emulator::{pose_term, simulate, Outcome};
use crate::explain::{Explanation, InstanceId, Source};
use crate::knowledge::Episode;
use crate::solid::Model;
use crate::lang::ast::{ArithOp, Atom, Block, Clause, ClauseKind, CmpOp, Item, Literal, Module, Span, Term};
use crate::lang::term::{atom_term, literal_vars, match_term, rename, rename_apart, rename_literal, term_atom, var, vars_of, Unifier};
use crate::rules::Proof;
use crate::schema::{Schema, SchemaKind};
use crate::vocab::relations::{self, Arg, RelKind};
use crate::vocab::Library;
use std::collections::{BTreeSet, HashMap};

/// Why nothing could be learned.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum LearnError {
    /// A command of the training episode the emulator refused: what the episode shows is not
    /// what its commands say, so nothing is learned from it.
    #[error("cannot learn from episode {episode}: command {command} ({text}) could not be executed: {reason}; fix or remove it (robbie simulate shows each step)")]
    Unexecuted { episode: String, command: u32, text: String, reason: String },
    #[error("the goal {goal} of episode {episode} is not reached ({unmet}); there is nothing to learn")]
    NotAchieved { episode: String, goal: String, unmet: String },
    #[error("the goal {goal} of episode {episode} holds from the start: no command builds it, so there is nothing to learn")]
    HeldAtStart { episode: String, goal: String },
    #[error("the explanation of {episode} has no proof to generalize")]
    NoProof { episode: String },
    #[error("the generalized schema does not read back: {0}")]
    Invalid(String),
    /// The training episode could not be replayed to check the replacements.
    #[error("the training episode {episode} cannot be replayed: {detail}")]
    Replay { episode: String, detail: String },
}

/// A learned schema and its parts as text.
#[derive(Clone, Debug, PartialEq)]
pub struct Learned {
    pub schema: Schema,
    /// The schema block as facts-language text.
    pub text: String,
    /// The goal it achieves, generalized: `Concept(?a, ?c)`.
    pub goal: String,
    pub roles: Vec<String>,
    pub constraints: Vec<String>,
    pub steps: Vec<String>,
    /// The training runs the schema does without, each replaced by one command or none.
    pub replaced: Vec<Replaced>,
    /// The training episode as the schema does it, replayed.
    pub reduced: Reduced,
}

/// A run of training commands inside a schema step that one cheaper command (or none)
/// replaced: the explanation's [`crate::explain::Redundant`], placed in the learned schema.
#[derive(Clone, Debug, PartialEq)]
pub struct Replaced {
    /// The schema's step or subgoal achiever the run was part of (`MoveAside(?x1, ?c, ?x2)`).
    pub step: String,
    /// The innermost schema whose commands they were (`Carry`).
    pub part: String,
    pub commands: Vec<u32>,
    /// The commands as written in training.
    pub was: Vec<String>,
    /// The replacing command as training would run it (`move_to(pose(..))`), or `None`.
    pub replacement: Option<String>,
    pub why: String,
}

/// The training episode as the learned schema does it: its needed commands, each replaced
/// run as its replacement, replayed in a fresh emulator.
#[derive(Clone, Debug, PartialEq)]
pub struct Reduced {
    /// The commands, as text.
    pub commands: Vec<String>,
    /// How many commands the training episode had.
    pub observed: usize,
    /// Every command went as in the episode and the goal holds after the last.
    pub reaches_goal: bool,
    /// When not: what went wrong (the command the emulator did not carry out, or carried out
    /// otherwise than in the episode, or the goal).
    pub failure: Option<String>,
}

struct Achiever {
    id: InstanceId,
    start: u32,
    /// The instance head, generalized (time arguments included).
    head: Term,
    /// Role variable -> generalized variable, for unifying further effects.
    roles: HashMap<String, Term>,
    provides: Vec<Term>,
    /// Some fluent it provides is used by a joint.
    for_joint: bool,
    /// Its rule's variable -> the variable it was renamed apart to when it was regressed.
    clause_vars: HashMap<String, Term>,
}

struct Ebg<'a> {
    x: &'a Explanation,
    lib: &'a Library,
    /// The commands of the achiever being regressed: links inside them are its own.
    scope: Vec<(u32, u32)>,
    subst: Unifier,
    fresh: u32,
    time: BTreeSet<String>,
    constraints: Vec<Literal>,
    achievers: Vec<Achiever>,
    /// The achiever being regressed (innermost last).
    current: Vec<usize>,
    /// Fluents an achiever needed that were true from the start: (achiever, fluent).
    given: Vec<(InstanceId, Term)>,
    /// Generalized variable -> the constant it stood for in training (goal and achiever roles).
    training: Vec<(Term, String)>,
    /// Values an achiever's effect computes from its own conditions (a travel of
    /// `?l - ?dq - ?dr`): the consumer's variable and the expression, substituted into the
    /// operational conditions (the fluent patterns keep the variable).
    values: Vec<(Term, Term)>,
}

/// Generalize the explanation `x` of episode `ep` into a learned schema named `Make<Concept>`.
pub fn generalize(x: &Explanation, ep: &Episode, lib: &Library) -> Result<Learned, LearnError> {
    if let Some(r) = x.refused.first() {
        return Err(LearnError::Unexecuted { episode: x.episode.clone(), command: r.command, text: r.text.clone(), reason: r.reason.clone() });
    }
    if !x.achieved {
        return Err(LearnError::NotAchieved { episode: x.episode.clone(), goal: x.goal.clone(), unmet: x.unmet.clone().unwrap_or_default() });
    }
    if x.goal_first_held == Some(0) {
        return Err(LearnError::HeldAtStart { episode: x.episode.clone(), goal: x.goal.clone() });
    }
    let proof = x.goal_proof.as_ref().ok_or_else(|| LearnError::NoProof { episode: x.episode.clone() })?;
    let concept = proof.head.pred.clone();
    // a time-indexed concept's proof holds after a command: its first argument is the time
    let timed = usize::from(lib.is_timed(&concept));
    let args = &proof.head.args[timed.min(proof.head.args.len())..];
    let mut g = Ebg {
        x,
        lib,
        scope: Vec::new(),
        subst: Unifier::default(),
        fresh: 0,
        time: BTreeSet::new(),
        constraints: Vec::new(),
        achievers: Vec::new(),
        current: Vec::new(),
        given: Vec::new(),
        training: Vec::new(),
        values: Vec::new(),
    };
    let goal_vars: Vec<Term> = args.iter().map(|_| g.var("goal")).collect();
    for (v, a) in goal_vars.iter().zip(args.iter()) {
        g.training.push((v.clone(), a.to_string()));
    }
    let goal = Term::app(concept.clone(), goal_vars.clone());
    let mut at_time = goal_vars.clone();
    if timed == 1 {
        let t = g.var("t");
        if let Term::Var(v, _) = &t {
            g.time.insert(v.clone());
        }
        at_time.insert(0, t);
    }
    g.node(proof, &Term::app(concept.clone(), at_time), true);
    let reduced = reduce(x, ep, lib)?;
    g.finish(&concept, &goal, reduced)
}

/// The training episode without the commands it did not need and with each redundant run
/// replaced (`move_to` the hotspot's pose after the run, or nothing), replayed from the
/// world's start: each command must go as the training command it repeats went (a replacing
/// move_to must be done; see [`replay_divergence`]), and the goal is tested after the last.
fn reduce(x: &Explanation, ep: &Episode, lib: &Library) -> Result<Reduced, LearnError> {
    let replay_err = |detail: String| LearnError::Replay { episode: ep.name.clone(), detail };
    let trace = match &x.trace {
        Some(t) => t.clone(),
        None => simulate(&ep.world, &ep.commands).map_err(|e| replay_err(e.to_string()))?,
    };
    let n = ep.commands.len() as u32;
    let mut commands = Vec::new();
    let mut texts = Vec::new();
    // the training command each replayed one is (None: a move_to replacing a run)
    let mut origin: Vec<Option<u32>> = Vec::new();
    for t in 1..=n {
        let run = x.redundant.iter().find(|r| r.commands.contains(&t));
        match run {
            Some(r) if r.replacement.is_none() => continue,
            Some(r) => {
                // one move_to, where the run ends: to the hotspot's pose after it
                if r.commands.last() == Some(&t) {
                    let Some(step) = trace.steps.get(t as usize - 1) else { continue };
                    let m = crate::world::Command::MoveTo(step.gripper.hotspot);
                    texts.push(format!("move_to({})", pose_term(&step.gripper.hotspot)));
                    commands.push(m);
                    origin.push(None);
                }
            }
            None if x.needed.contains(&t) => {
                commands.push(ep.commands[t as usize - 1].clone());
                texts.push(x.commands.get(t as usize - 1).cloned().unwrap_or_default());
                origin.push(Some(t));
            }
            None => {}
        }
    }
    let replay = simulate(&ep.world, &commands).map_err(|e| replay_err(e.to_string()))?;
    let mut failure = replay.steps.iter().enumerate().find_map(|(i, s)| {
        let trained = origin[i].and_then(|t| trace.steps.get(t as usize - 1)).map(|st| &st.report.outcome);
        replay_divergence(trained, &s.report.outcome).map(|why| format!("its command {} ({}) {why}", i + 1, texts[i]))
    });
    if failure.is_none() {
        let goal = ep.goal.as_ref().ok_or_else(|| replay_err("it has no goal".into()))?;
        let model = Model::build(&ep.world).map_err(|e| replay_err(e.to_string()))?;
        let last = replay.steps.last().map_or(&replay.initial, |s| &s.facts);
        let rules = crate::vocab::goal::goal_rules(lib);
        if !crate::vocab::goal::goal_holds(&rules, &ep.world, &model, last, goal).map_err(|e| replay_err(e.to_string()))? {
            failure = Some(format!("the goal {goal} does not hold after its last command"));
        }
    }
    Ok(Reduced { commands: texts, observed: ep.commands.len(), reaches_goal: failure.is_none(), failure })
}

/// How a replayed command's outcome departs from the training's, or `None` when it is
/// faithful: done as the training's was (a move_to replacing a run, `trained` `None`, must be
/// done), or the same kind of outcome as the training command it repeats, so a guarded move
/// that stopped at contact in the episode may stop at contact with the same piece again (that
/// is what it is for). A refused command was not carried out.
fn replay_divergence(trained: Option<&Outcome>, replayed: &Outcome) -> Option<String> {
    let same = match (trained.unwrap_or(&Outcome::Done), replayed) {
        (Outcome::Done, Outcome::Done) => true,
        (Outcome::StoppedAtContact { blocker: a, body: x, .. }, Outcome::StoppedAtContact { blocker: b, body: y, .. }) => a == b && x == y,
        (Outcome::ClosedOnNothing { .. }, Outcome::ClosedOnNothing { .. }) => true,
        _ => false,
    };
    match (same, replayed, trained) {
        (true, ..) => None,
        (false, Outcome::Refused { .. }, _) => Some(format!("was not carried out: {replayed}")),
        (false, _, Some(t)) => Some(format!("went otherwise than in the episode: {replayed} (in the episode: {t})")),
        (false, _, None) => Some(format!("did not do what the run it replaces did: {replayed}")),
    }
}

impl<'a> Ebg<'a> {
    fn var(&mut self, hint: &str) -> Term {
        self.fresh += 1;
        var(&format!("{hint}__{}", self.fresh))
    }

    fn resolve(&self, t: &Term) -> Term {
        self.subst.resolve(t)
    }

    fn unify(&mut self, a: &Term, b: &Term) -> bool {
        self.subst.unify(a, b)
    }

    /// The clause of a proof node, its variables renamed apart, and the suffix they got.
    fn clause_of(&mut self, p: &Proof) -> Option<(Clause, String)> {
        let c = p.clause.as_ref()?;
        self.fresh += 1;
        let suffix = format!("r{}", self.fresh);
        Some((rename_apart(c, &suffix), suffix))
    }

    fn mark_time(&mut self, a: &Atom) {
        let n = if relations::rule_step_args(&a.pred) > 0 {
            relations::rule_step_args(&a.pred)
        } else if let Some(s) = self.lib.schema(&a.pred) {
            s.time_args()
        } else {
            usize::from(self.lib.is_timed(&a.pred))
        };
        for t in a.args.iter().take(n) {
            if let Term::Var(v, _) = t {
                self.time.insert(v.clone());
            }
        }
    }

    fn is_static(&self, pred: &str) -> bool {
        relations::is_static(pred) || self.lib.is_knowledge_fact(pred)
    }

    /// Regress proof node `p`, which proves `target` (generalized); the suffix its rule's
    /// variables were renamed apart with.
    fn node(&mut self, p: &Proof, target: &Term, under_joint: bool) -> Option<String> {
        let pred = p.head.pred.clone();
        if p.rule.is_none() {
            if self.is_static(&pred) {
                if let Some(a) = term_atom(target) {
                    self.constraints.push(Literal::Pos(a));
                }
            }
            return None;
        }
        let (clause, suffix) = self.clause_of(p)?;
        if !self.unify(&atom_term(&clause.head), target) {
            return None;
        }
        self.mark_time(&clause.head);
        let joint_here = under_joint || self.lib.schema(&pred).is_some_and(|s| s.kind == SchemaKind::Joint);
        for l in &clause.body {
            if let Literal::Pos(a) = l {
                self.mark_time(a);
            }
        }
        for (j, prem) in p.premises.iter().enumerate() {
            let Some(&li) = p.premise_literals.get(j) else { continue };
            let Some(Literal::Pos(a)) = clause.body.get(li) else { continue };
            if (a.pred == relations::FL || a.pred == relations::BECAME) && a.args.len() == 2 {
                let gargs = prem.head.arg_terms();
                if let (Some(t), Some(ground)) = (gargs.first(), gargs.get(1)) {
                    self.fluent(&a.args[1], ground, t, joint_here && self.lib.schema(&pred).is_some_and(|s| s.kind == SchemaKind::Joint));
                }
                continue;
            }
            self.node(prem, &atom_term(a), joint_here);
        }
        for (i, l) in clause.body.iter().enumerate() {
            if !p.premise_literals.contains(&i) {
                self.constraints.push(l.clone());
            }
        }
        Some(suffix)
    }

    /// A fluent use: if another instance made it true, regress that achiever.
    fn fluent(&mut self, pattern: &Term, ground: &Term, at: &Term, by_joint: bool) {
        let fluent = ground.to_string();
        let at = match at {
            Term::Num(x, _) => *x as u32,
            _ => return,
        };
        let source = self
            .x
            .network
            .instances
            .iter()
            .flat_map(|i| i.uses.iter())
            .find(|u| u.fluent == fluent && u.at == at && matches!(u.source, Source::By(_) | Source::Initial))
            .map(|u| u.source.clone());
        if source == Some(Source::Initial) {
            // true from the start in training: elsewhere it may have to be made true
            if let Some(&k) = self.current.last() {
                let id = self.achievers[k].id;
                self.given.push((id, pattern.clone()));
            }
            return;
        }
        let Some(Source::By(id)) = source else { return };
        let inst = self.x.network.get(id).clone();
        // an achiever inside the commands of the one being regressed is one of its own parts
        if let (Some((a, e)), Some(&(s, t))) = (inst.interval, self.scope.last()) {
            if s <= a && e <= t {
                return;
            }
        }
        let Some(schema) = self.lib.schema(&inst.schema.0).cloned() else { return };
        let known = self.achievers.iter().position(|a| a.id == id);
        let k = match known {
            Some(k) => k,
            None => {
                let roles: HashMap<String, Term> = schema.roles.iter().map(|r| (r.clone(), self.var(r))).collect();
                for (r, v) in &inst.bindings {
                    if let Some(t) = roles.get(r) {
                        self.training.push((t.clone(), v.clone()));
                    }
                }
                let (t0, t1) = (self.var("t"), self.var("t"));
                let mut head_args = if schema.kind == SchemaKind::Task { vec![t0.clone(), t1.clone()] } else { Vec::new() };
                head_args.extend(schema.roles.iter().map(|r| roles[r].clone()));
                for t in [&t0, &t1] {
                    if let Term::Var(v, _) = t {
                        self.time.insert(v.clone());
                    }
                }
                let head = Term::app(schema.id.0.clone(), head_args);
                self.achievers.push(Achiever {
                    id,
                    start: inst.interval.map(|(s, _)| s).unwrap_or(0),
                    head: head.clone(),
                    roles,
                    provides: Vec::new(),
                    for_joint: false,
                    clause_vars: HashMap::new(),
                });
                let k = self.achievers.len() - 1;
                if let Some(p) = inst.proof.clone() {
                    self.scope.push(inst.interval.unwrap_or((0, u32::MAX)));
                    self.current.push(k);
                    if let (Some(suffix), Some(c)) = (self.node(&p, &head, false), p.clause.as_ref()) {
                        let mut vs = Vec::new();
                        vars_of(&atom_term(&c.head), &mut vs);
                        vs.extend(c.body.iter().flat_map(literal_vars));
                        self.achievers[k].clause_vars = vs.into_iter().map(|v| (v.clone(), var(&format!("{v}__{suffix}")))).collect();
                    }
                    self.current.pop();
                    self.scope.pop();
                }
                k
            }
        };
        // tie the consumer's pattern to the achiever through the effect that matches
        let values: HashMap<String, Term> = schema.roles.iter().cloned().zip(inst.bindings.iter().map(|(_, v)| Term::sym(v.clone()))).collect();
        let effect = schema.effects.iter().find(|e| {
            let mut b = values.clone();
            match_term(e, ground, &mut b)
        });
        if let Some(e) = effect.cloned() {
            let (roles, clause) = (self.achievers[k].roles.clone(), self.achievers[k].clause_vars.clone());
            self.fresh += 1;
            let n = self.fresh;
            // the achiever's rule variables stay its own (a value computed from its
            // conditions refers to them); the effect's other variables are fresh
            let renamed = rename(&e, &mut |v| roles.get(v).or_else(|| clause.get(v)).cloned().unwrap_or_else(|| var(&format!("{v}__e{n}"))));
            let renamed = self.computed_values(&renamed);
            self.unify(&renamed, pattern);
        }
        self.achievers[k].provides.push(pattern.clone());
        self.achievers[k].for_joint |= by_joint;
    }

    /// `effect` with each number and arithmetic expression among its arguments replaced by a
    /// fresh variable, remembered with its value: the fluent pattern stays general, and the
    /// value becomes a condition where the consumer compares it.
    fn computed_values(&mut self, effect: &Term) -> Term {
        let Term::Compound(f, args, sp) = effect else { return effect.clone() };
        let args = args
            .iter()
            .map(|a| match a {
                Term::Num(..) | Term::Arith(..) => {
                    let v = self.var("value");
                    self.values.push((v.clone(), a.clone()));
                    v
                }
                other => other.clone(),
            })
            .collect();
        Term::Compound(f.clone(), args, *sp)
    }

    /// The learned schema: roles, operational conditions, canonical names, then the block.
    fn finish(mut self, concept: &str, goal: &Term, reduced: Reduced) -> Result<Learned, LearnError> {
        self.achievers.sort_by_key(|a| a.start);
        let goal = self.resolve(goal);
        let mains: Vec<usize> = (0..self.achievers.len()).filter(|&i| self.achievers[i].for_joint).collect();
        let time = self.time_vars();
        let roles = self.roles(&goal, &mains, &time);
        self.merge_sizes();
        let mut kept = self.operational(&roles, &time);
        self.distinct(&roles, &mut kept);
        let names = self.canonical_names(concept, &goal, &roles, &kept);
        let named = Named { names: &names, ebg: &self };
        let role_names: Vec<String> = roles.iter().map(|v| names.get(v).cloned().unwrap_or_else(|| v.clone())).collect();
        let name = format!("Make{concept}");
        let goal_t = named.term(&goal);
        let main_heads: Vec<Term> = mains.iter().map(|&m| named.term(&self.untimed_head(&self.achievers[m].head))).collect();
        let constraints: Vec<Literal> = kept.iter().map(|l| named.literal(l)).collect();
        let (mut items, hows, subgoals) = self.schema_items(&named, &mains, &main_heads, &goal_t, &role_names, &constraints);
        // the runs the schema does without, declared only when the reduced training reaches
        // the goal
        let placed = if reduced.reaches_goal { self.replaced(&named) } else { Vec::new() };
        for (step, r) in &placed {
            let by = if r.replacement.is_some() { "move_to" } else { "nothing" };
            items.push(Item::Clause(Clause::fact(Atom::new(
                "replaced",
                vec![step.clone(), Term::sym(r.part.clone()), Term::list(r.commands.iter().map(|&c| Term::num(c as f64)).collect()), Term::sym(by), Term::Str(r.why.clone(), Span::default())],
            ))));
        }
        let replaced: Vec<Replaced> = placed.into_iter().map(|(_, r)| r).collect();
        let block = Block { kind: "schema".into(), name: name.clone(), items, span: Span::default() };
        let text = crate::lang::print(&Module { items: vec![Item::Block(block.clone())] });
        let doc = crate::knowledge::Doc::parse(&format!("learned:{name}"), &text).map_err(|e| LearnError::Invalid(e.to_string()))?;
        let b = doc.schema_blocks().next().cloned().ok_or_else(|| LearnError::Invalid("no schema block".into()))?;
        let schema = Schema::read(&doc, &b).map_err(|e| LearnError::Invalid(e.to_string()))?;
        let steps = self.step_lines(&hows, &subgoals, &main_heads, &replaced);
        Ok(Learned {
            schema,
            text,
            goal: goal_t.to_string(),
            roles: role_names.iter().map(|r| format!("?{r}")).collect(),
            constraints: constraints.iter().map(|l| l.to_string()).collect(),
            steps,
            replaced,
            reduced,
        })
    }

    /// The explanation's redundant runs, each placed in the achiever (a step or a subgoal's
    /// achiever of the schema) whose commands hold it, the innermost one if several do, with
    /// the innermost instance whose commands they were.
    fn replaced(&self, named: &Named) -> Vec<(Term, Replaced)> {
        let net = &self.x.network;
        let covers = |iv: Option<(u32, u32)>, cmds: &[u32]| iv.is_some_and(|(a, e)| cmds.iter().all(|c| (a..=e).contains(c)));
        let width = |iv: Option<(u32, u32)>| iv.map_or(u32::MAX, |(a, e)| e.saturating_sub(a));
        let mut out = Vec::new();
        for r in &self.x.redundant {
            let Some(a) = self
                .achievers
                .iter()
                .filter(|a| covers(net.get(a.id).interval, &r.commands))
                .min_by_key(|a| width(net.get(a.id).interval))
            else {
                continue;
            };
            let part = net
                .instances
                .iter()
                .filter(|i| !i.joint && i.parts.is_empty() && covers(i.interval, &r.commands))
                .min_by_key(|i| width(i.interval))
                .map_or_else(|| net.get(a.id).schema.0.clone(), |i| i.schema.0.clone());
            let step = named.term(&self.untimed_head(&a.head));
            out.push((step.clone(), Replaced {
                step: step.to_string(),
                part,
                commands: r.commands.clone(),
                was: r.commands.iter().map(|&c| self.x.commands.get(c as usize - 1).cloned().unwrap_or_default()).collect(),
                replacement: r.replacement.clone(),
                why: r.why.clone(),
            }));
        }
        out
    }

    /// The variables that stand for steps (command numbers), resolved.
    fn time_vars(&self) -> BTreeSet<String> {
        self.time
            .iter()
            .flat_map(|v| {
                let mut out = Vec::new();
                vars_of(&self.resolve(&var(v)), &mut out);
                out
            })
            .collect()
    }

    /// A task instance's head without its two step arguments (`Stack(p, q)` for `Stack(s, e, p, q)`).
    fn untimed_head(&self, t: &Term) -> Term {
        match self.resolve(t) {
            Term::Compound(f, a, sp) if self.lib.schema(&f).is_some_and(|x| x.kind == SchemaKind::Task) && a.len() >= 2 => {
                if a.len() == 2 {
                    Term::Sym(f, sp)
                } else {
                    Term::Compound(f, a[2..].to_vec(), sp)
                }
            }
            other => other,
        }
    }

    /// The roles: the goal's variables, then the main steps', none of them a step.
    fn roles(&self, goal: &Term, mains: &[usize], time: &BTreeSet<String>) -> Vec<String> {
        let mut roles: Vec<String> = Vec::new();
        vars_of(goal, &mut roles);
        for &m in mains {
            vars_of(&self.untimed_head(&self.achievers[m].head), &mut roles);
        }
        roles.retain(|v| !time.contains(v));
        roles
    }

    /// A feature has one size: two conditions giving the same feature's size (`shaft_length(?p,
    /// ?s, ?n1)` from a learned unit's rule and `shaft_length(?p, ?s, ?n4)` from the
    /// insertion's) name one number, so the comparisons on it are one condition, not two.
    fn merge_sizes(&mut self) {
        let sized = |a: &Atom| {
            relations::relation(&a.pred).is_some_and(|r| {
                r.kind == RelKind::Static && r.args.last() == Some(&Arg::Number) && r.args[..r.args.len() - 1].iter().all(|k| matches!(k, Arg::Piece | Arg::Feature))
            })
        };
        let atoms: Vec<Atom> = self
            .constraints
            .iter()
            .filter_map(|l| match l {
                Literal::Pos(a) if sized(a) => Some(Atom::new(a.pred.clone(), a.args.iter().map(|t| self.resolve(t)).collect())),
                _ => None,
            })
            .collect();
        for (i, a) in atoms.iter().enumerate() {
            for b in &atoms[i + 1..] {
                let n = a.args.len();
                if a.pred == b.pred && n == b.args.len() && a.args[..n - 1] == b.args[..n - 1] {
                    let (x, y) = (self.resolve(&a.args[n - 1]), self.resolve(&b.args[n - 1]));
                    if matches!((&x, &y), (Term::Var(..), Term::Var(..))) {
                        self.unify(&y, &x);
                    }
                }
            }
        }
    }

    /// The operational conditions: static facts and comparisons over the roles (and the numbers
    /// the static facts give them), nothing about time.
    fn operational(&self, roles: &[String], time: &BTreeSet<String>) -> Vec<Literal> {
        let mut allowed: BTreeSet<String> = roles.iter().cloned().collect();
        // the values effects computed, in the consumers' variables
        let values: HashMap<String, Term> = self
            .values
            .iter()
            .filter_map(|(v, e)| match self.resolve(v) {
                Term::Var(name, _) => Some((name, self.resolve(e))),
                _ => None,
            })
            .collect();
        let lits: Vec<Literal> = self
            .constraints
            .iter()
            .map(|l| simplify_literal(&rename_literal(l, &mut |v| match self.resolve(&var(v)) {
                Term::Var(name, _) => values.get(&name).cloned().unwrap_or_else(|| var(&name)),
                other => other,
            })))
            .collect();
        loop {
            let before = allowed.len();
            for l in &lits {
                if let Literal::Pos(a) = l {
                    // a domain parameter (`revolute_max_travel(?m)`) brings in its values
                    if self.lib.is_knowledge_fact(&a.pred) && a.args.iter().all(|t| matches!(t, Term::Var(..) | Term::Num(..))) {
                        allowed.extend(literal_vars(l));
                        continue;
                    }
                    if self.is_static(&a.pred) {
                        let vs = literal_vars(l);
                        // a static fact whose first argument is allowed brings in its values
                        if vs.first().is_some_and(|v| allowed.contains(v)) || vs.iter().take(2).all(|v| allowed.contains(v)) {
                            if let Some(Term::Var(first, _)) = a.args.first() {
                                if allowed.contains(first) {
                                    allowed.extend(vs);
                                }
                            }
                        }
                    }
                }
            }
            if allowed.len() == before {
                break;
            }
        }
        let mut kept: Vec<Literal> = Vec::new();
        for l in lits {
            let vs = literal_vars(&l);
            let ok = !vs.is_empty() && vs.iter().all(|v| allowed.contains(v) && !time.contains(v));
            let useful = match &l {
                Literal::Pos(a) => self.is_static(&a.pred),
                Literal::Neg(_) => false,
                Literal::Cmp { .. } => true,
            };
            if ok && useful && !kept.contains(&l) {
                kept.push(l);
            }
        }
        // a domain parameter only where a condition compares with it, just before the first
        let is_param = |l: &Literal| matches!(l, Literal::Pos(a) if self.lib.is_knowledge_fact(&a.pred));
        let all = kept.clone();
        kept.retain(|l| !is_param(l) || literal_vars(l).iter().any(|v| all.iter().any(|o| !is_param(o) && literal_vars(o).contains(v))));
        let params: Vec<usize> = (0..kept.len()).filter(|&i| matches!(&kept[i], Literal::Pos(a) if self.lib.is_knowledge_fact(&a.pred))).collect();
        for i in params.into_iter().rev() {
            let vs = literal_vars(&kept[i]);
            if let Some(j) = (i + 1..kept.len()).find(|&j| literal_vars(&kept[j]).iter().any(|v| vs.contains(v))) {
                let l = kept.remove(i);
                kept.insert(j - 1, l);
            }
        }
        kept
    }

    /// Distinctness: `?x != ?y` for every two piece roles that stood for different pieces in
    /// training (unless the conditions already say so), so no piece is tried for two roles;
    /// each placed right after the first condition that binds both.
    fn distinct(&self, roles: &[String], kept: &mut Vec<Literal>) {
        let kinds = var_kinds(kept);
        let value = |r: &str| -> Option<&str> {
            self.training.iter().find(|(t, _)| matches!(self.resolve(t), Term::Var(v, _) if v == r)).map(|(_, c)| c.as_str())
        };
        let pieces: Vec<&String> = roles.iter().filter(|r| kinds.get(*r) == Some(&'p')).collect();
        for (i, x) in pieces.iter().enumerate() {
            for y in &pieces[i + 1..] {
                let (Some(vx), Some(vy)) = (value(x), value(y)) else { continue };
                if vx == vy {
                    continue;
                }
                let said = kept.iter().any(|l| match l {
                    Literal::Cmp { op: CmpOp::Ne, left: Term::Var(a, _), right: Term::Var(b, _), .. } => (a == *x && b == *y) || (a == *y && b == *x),
                    _ => false,
                });
                if !said {
                    // right after the first condition that binds both, so a refusal names it first
                    let bound = |v: &str| kept.iter().position(|l| literal_vars(l).iter().any(|u| u == v));
                    let at = match (bound(x), bound(y)) {
                        (Some(i), Some(j)) => i.max(j) + 1,
                        _ => kept.len(),
                    };
                    kept.insert(at, Literal::Cmp { op: CmpOp::Ne, left: var(x), right: var(y), span: Span::default() });
                }
            }
        }
    }

    /// Canonical variable names: the goal definition's own, then `p1`, `f1`, `n1`, `x1`, ... by
    /// kind in order of first appearance.
    fn canonical_names(&self, concept: &str, goal: &Term, roles: &[String], kept: &[Literal]) -> HashMap<String, String> {
        let mut names: HashMap<String, String> = HashMap::new();
        if let Term::Compound(_, gargs, _) = goal {
            let def_vars = self.definition_vars(concept);
            for (i, a) in gargs.iter().enumerate() {
                if let Term::Var(v, _) = a {
                    let n = def_vars.get(i).cloned().unwrap_or_else(|| format!("g{}", i + 1));
                    names.entry(v.clone()).or_insert(n);
                }
            }
        }
        let mut kinds = var_kinds(kept);
        // a domain parameter's values are numbers
        for l in kept {
            if let Literal::Pos(a) = l {
                if self.lib.is_knowledge_fact(&a.pred) {
                    for v in literal_vars(l) {
                        kinds.entry(v).or_insert('n');
                    }
                }
            }
        }
        let mut counters: HashMap<char, u32> = HashMap::new();
        let mut order: Vec<String> = roles.to_vec();
        for a in &self.achievers {
            vars_of(&self.untimed_head(&a.head), &mut order);
            for p in &a.provides {
                vars_of(&self.resolve(p), &mut order);
            }
        }
        for l in kept {
            order.extend(literal_vars(l));
        }
        for v in &order {
            if names.contains_key(v) {
                continue;
            }
            let c = kinds.get(v).copied().unwrap_or(if roles.contains(v) { 'p' } else { 'x' });
            let k = counters.entry(c).or_insert(0);
            *k += 1;
            let mut name = format!("{c}{k}");
            while names.values().any(|n| *n == name) {
                *k += 1;
                name = format!("{c}{k}");
            }
            names.insert(v.clone(), name);
        }
        names
    }

    /// The schema block's items; the achievers the subgoals name (`hows`) and the subgoals.
    fn schema_items(
        &self,
        named: &Named,
        mains: &[usize],
        main_heads: &[Term],
        goal_t: &Term,
        role_names: &[String],
        constraints: &[Literal],
    ) -> (Vec<Item>, Vec<Term>, Vec<(Term, Term)>) {
        let fact = |pred: &str, args: Vec<Term>| Item::Clause(Clause::fact(Atom::new(pred, args)));
        let mut items = vec![
            fact("doc", vec![Term::Str(format!("learned from episode {}: builds {goal_t}", self.x.episode), Span::default())]),
            fact("learned_from", vec![Term::sym(self.x.episode.clone())]),
            fact("achieves", vec![goal_t.clone()]),
            fact("roles", role_names.iter().map(|r| var(r)).collect()),
        ];
        let main_names: BTreeSet<String> = main_heads.iter().filter_map(|h| term_atom(h).map(|a| a.pred)).collect();
        items.push(fact("suggested_by", main_names.iter().map(|n| Term::sym(n.clone())).collect()));
        items.push(fact("steps", main_heads.to_vec()));
        let (pres, mut subgoals, effects) = self.links(named, mains);
        for p in &pres {
            items.push(fact("pre", vec![p.clone()]));
        }
        let role_set: BTreeSet<String> = role_names.iter().cloned().collect();
        for e in dedupe_effects(&effects, &role_set) {
            items.push(fact("effect", vec![e]));
        }
        self.given_subgoals(named, mains, role_names, &effects, &mut subgoals);
        // one number per achiever: the fluents it makes true together
        let mut hows: Vec<Term> = Vec::new();
        for (f, how) in &subgoals {
            let k = if *how == Term::sym("any") {
                hows.push(Term::app("any", vec![f.clone()]));
                hows.len()
            } else {
                if !hows.contains(how) {
                    hows.push(how.clone());
                }
                hows.iter().position(|h| h == how).unwrap_or(0) + 1
            };
            items.push(fact("subgoal", vec![Term::num(k as f64), f.clone(), how.clone()]));
        }
        if !constraints.is_empty() {
            items.push(Item::Clause(Clause {
                kind: ClauseKind::Rule,
                head: Atom::new("applicable", role_names.iter().map(|r| var(r)).collect()),
                body: constraints.to_vec(),
                span: Span::default(),
            }));
        }
        (items, hows, subgoals)
    }

    /// What the achievers make true: the main steps' effects, the other achievers' fluents as
    /// subgoals (with the achiever as how), and the subgoals a main step consumes as its
    /// preconditions.
    fn links(&self, named: &Named, mains: &[usize]) -> (Vec<Term>, Vec<(Term, Term)>, Vec<Term>) {
        let mut pres: Vec<Term> = Vec::new();
        let mut subgoals: Vec<(Term, Term)> = Vec::new();
        let mut effects: Vec<Term> = Vec::new();
        for (i, a) in self.achievers.iter().enumerate() {
            let how = named.term(&self.untimed_head(&a.head));
            for p in &a.provides {
                let f = named.term(p);
                if mains.contains(&i) {
                    if !effects.contains(&f) {
                        effects.push(f);
                    }
                } else {
                    if !subgoals.iter().any(|(g, h)| *g == f && *h == how) {
                        subgoals.push((f.clone(), how.clone()));
                    }
                    // a fluent a main step consumes is its precondition
                    if !pres.contains(&f) && self.main_consumes(mains, p) {
                        pres.push(f);
                    }
                }
            }
        }
        (pres, subgoals, effects)
    }

    /// Fluents the main steps needed that held from the start in training become subgoals
    /// made true by whatever makes such a fluent true (`any`): elsewhere they may not hold.
    fn given_subgoals(&self, named: &Named, mains: &[usize], role_names: &[String], effects: &[Term], subgoals: &mut Vec<(Term, Term)>) {
        // fluents the steps needed that held from the start in training: elsewhere they may
        // have to be made true, by whatever makes such a fluent true (`any`)
        let resources: Vec<Term> = self.lib.resources().to_vec();
        let main_ids: Vec<InstanceId> = mains.iter().map(|&m| self.achievers[m].id).collect();
        for (k, p) in &self.given {
            if !main_ids.contains(k) {
                continue;
            }
            let f = named.term(p);
            let mut fv = Vec::new();
            vars_of(&f, &mut fv);
            let bound = fv.iter().all(|v| role_names.contains(v));
            if bound && !resources.contains(&f) && !subgoals.iter().any(|(g, _)| *g == f) && !effects.contains(&f) {
                subgoals.push((f, Term::sym("any")));
            }
        }
    }

    /// The steps in words: each subgoal's achiever (or `make it true`), then the main steps.
    fn step_lines(&self, hows: &[Term], subgoals: &[(Term, Term)], main_heads: &[Term], replaced: &[Replaced]) -> Vec<String> {
        let mut steps: Vec<String> = Vec::new();
        for how in hows {
            if let Term::Compound(a, f, _) = how {
                if a == "any" && f.len() == 1 {
                    steps.push(format!("{}. if {} does not hold: make it true", steps.len() + 1, f[0]));
                    continue;
                }
            }
            let fl: Vec<String> = subgoals.iter().filter(|(_, h)| h == how).map(|(f, _)| f.to_string()).collect();
            let verb = if fl.len() > 1 { "do not hold" } else { "does not hold" };
            steps.push(format!("{}. if {} {verb}: {}", steps.len() + 1, fl.join(" and "), self.describe_step(how, replaced)));
        }
        for h in main_heads {
            steps.push(format!("{}. {}", steps.len() + 1, self.describe_step(h, replaced)));
        }
        steps
    }

    fn main_consumes(&self, mains: &[usize], fluent: &Term) -> bool {
        let f = self.resolve(fluent);
        mains.iter().any(|&m| {
            let id = self.achievers[m].id;
            let inst = self.x.network.get(id);
            let mut all = inst.uses.clone();
            let mut stack = inst.parts.clone();
            while let Some(p) = stack.pop() {
                let pi = self.x.network.get(p);
                all.extend(pi.uses.iter().cloned());
                stack.extend(pi.parts.iter().copied());
            }
            // what a generator needs is the planner's to make true, no precondition of the step
            all.iter().any(|u| !u.need && matches!(u.source, Source::By(_)) && {
                let mut b = HashMap::new();
                // same shape as the generalized fluent
                match_term(&f, &u.term, &mut b)
            })
        })
    }

    /// A main step with the primitive skeleton of its schema (steps, or the parts it had), a
    /// part whose training commands were replaced saying by what.
    fn describe_step(&self, h: &Term, replaced: &[Replaced]) -> String {
        let Some(a) = term_atom(h) else { return h.to_string() };
        let Some(s) = self.lib.schema(&a.pred) else { return h.to_string() };
        fn expand(lib: &Library, name: &str, depth: usize, out: &mut Vec<String>) {
            match lib.schema(name) {
                Some(s) if !s.steps.is_empty() && depth < 8 => s.steps.iter().for_each(|x| expand(lib, &x.pred, depth + 1, out)),
                _ => out.push(name.to_string()),
            }
        }
        let skeleton: Vec<String> = if !s.steps.is_empty() {
            let mut out = Vec::new();
            expand(self.lib, &a.pred, 0, &mut out);
            out
        } else {
            // the schema is rule-based: name the parts its training instance had
            let inst = self.achievers.iter().find(|x| term_atom(&x.head).is_some_and(|y| y.pred == a.pred)).map(|x| self.x.network.get(x.id));
            let mut out = Vec::new();
            let mut stack: Vec<InstanceId> = inst.map(|i| i.parts.clone()).unwrap_or_default();
            stack.reverse();
            while let Some(p) = stack.pop() {
                let pi = self.x.network.get(p);
                if pi.parts.is_empty() {
                    if !out.contains(&pi.schema.0) {
                        out.push(pi.schema.0.clone());
                    }
                } else {
                    let mut kids = pi.parts.clone();
                    kids.reverse();
                    stack.extend(kids);
                }
            }
            out
        };
        // name the primitive command a part stands for, when one suggests it
        let kinds = crate::vocab::base::COMMAND_KINDS;
        let shown: Vec<String> = skeleton
            .iter()
            .map(|n| {
                let mut notes: Vec<String> = self.lib.schema(n).and_then(|s| s.suggested_by.iter().find(|k| kinds.contains(&k.as_str()))).map(|k| k.to_string()).into_iter().collect();
                let here: Vec<&Replaced> = replaced.iter().filter(|r| r.part == *n && r.step == h.to_string()).collect();
                for r in &here {
                    notes.push(describe_replaced(r));
                }
                if notes.is_empty() {
                    n.clone()
                } else {
                    format!("{n} ({})", notes.join("; "))
                }
            })
            .collect();
        if shown.is_empty() {
            return h.to_string();
        }
        // runs replaced inside parts the skeleton does not show (a learned unit's own steps)
        let deeper: Vec<String> = replaced
            .iter()
            .filter(|r| r.step == h.to_string() && !skeleton.contains(&r.part))
            .map(|r| format!("in its {}: {}", r.part, describe_replaced(r)))
            .collect();
        if deeper.is_empty() {
            format!("{h}: {}", shown.join(", then "))
        } else {
            format!("{h}: {} ({})", shown.join(", then "), deeper.join("; "))
        }
    }

    /// The variable names of the goal concept's definition head.
    fn definition_vars(&self, concept: &str) -> Vec<String> {
        self.lib
            .clauses()
            .iter()
            .find(|c| c.head.pred == concept && c.kind != ClauseKind::Fact)
            .map(|c| c.head.args.iter().filter_map(|a| if let Term::Var(v, _) = a { Some(v.clone()) } else { None }).collect())
            .unwrap_or_default()
    }
}

/// A replaced run in words: `one move_to for training's 3 translates 7-9`.
fn describe_replaced(r: &Replaced) -> String {
    let kinds: BTreeSet<&str> = r.was.iter().map(|c| c.split('(').next().unwrap_or(c)).collect();
    let kind = match kinds.iter().next() {
        Some(k) if kinds.len() == 1 && r.commands.len() == 1 => k.to_string(),
        Some(k) if kinds.len() == 1 => format!("{k}s"),
        _ => "motions".to_string(),
    };
    let run = format!("training's {} {kind} {}", r.commands.len(), crate::explain::command_list(&r.commands));
    match r.replacement {
        Some(_) => format!("one move_to for {run}"),
        None => format!("nothing for {run}, there and back"),
    }
}

/// `l` with `e + 0`, `e - 0` and `0 + e` written `e` (a travel's low end of 0, say).
fn simplify_literal(l: &Literal) -> Literal {
    fn simplify(t: &Term) -> Term {
        match t {
            Term::Arith(op, a, b, sp) => {
                let (a, b) = (simplify(a), simplify(b));
                let zero = |t: &Term| matches!(t, Term::Num(x, _) if *x == 0.0);
                match op {
                    ArithOp::Add | ArithOp::Sub if zero(&b) => a,
                    ArithOp::Add if zero(&a) => b,
                    _ => Term::Arith(*op, Box::new(a), Box::new(b), *sp),
                }
            }
            Term::Compound(f, args, sp) => Term::Compound(f.clone(), args.iter().map(simplify).collect(), *sp),
            other => other.clone(),
        }
    }
    match l {
        Literal::Cmp { op, left, right, span } => Literal::Cmp { op: *op, left: simplify(left), right: simplify(right), span: *span },
        other => other.clone(),
    }
}

/// Variables renamed to their canonical names (terms after resolving the substitution).
struct Named<'n, 'a> {
    names: &'n HashMap<String, String>,
    ebg: &'n Ebg<'a>,
}

impl Named<'_, '_> {
    fn term(&self, t: &Term) -> Term {
        rename(&self.ebg.resolve(t), &mut |v| var(self.names.get(v).map(String::as_str).unwrap_or(v)))
    }
    fn literal(&self, l: &Literal) -> Literal {
        rename_literal(l, &mut |v| var(self.names.get(v).map(String::as_str).unwrap_or(v)))
    }
}

/// 'p' for variables in piece positions of the static relations, 'f' for features, 'n' for
/// numbers, 'x' for the rest (the relation table says which is which).
fn var_kinds(lits: &[Literal]) -> HashMap<String, char> {
    let mut k = HashMap::new();
    for l in lits {
        if let Literal::Pos(a) = l {
            let Some(rel) = relations::relation(&a.pred).filter(|r| r.kind == RelKind::Static) else { continue };
            for (t, arg) in a.args.iter().zip(rel.args) {
                let c = match arg {
                    Arg::Piece => 'p',
                    Arg::Feature => 'f',
                    Arg::Number => 'n',
                    _ => 'x',
                };
                if let Term::Var(v, _) = t {
                    k.entry(v.clone()).or_insert(c);
                }
            }
        }
    }
    k
}

/// Effects without repeats: two that differ only in non-role variables are one, and one that
/// another (more specific) matches is dropped.
fn dedupe_effects(effects: &[Term], roles: &BTreeSet<String>) -> Vec<Term> {
    let shape = |t: &Term| rename(t, &mut |v| if roles.contains(v) { var(v) } else { var("_") }).to_string();
    let mut out: Vec<Term> = Vec::new();
    for e in effects {
        if out.iter().any(|o| shape(o) == shape(e)) {
            continue;
        }
        out.push(e.clone());
    }
    let general = |g: &Term, s: &Term| -> bool {
        // g matches s with its non-role variables as wildcards
        let g2 = rename(g, &mut |v| if roles.contains(v) { Term::sym(format!("__role_{v}")) } else { var(v) });
        let s2 = rename(s, &mut |v| if roles.contains(v) { Term::sym(format!("__role_{v}")) } else { Term::sym(format!("__free_{v}")) });
        let mut b = HashMap::new();
        match_term(&g2, &s2, &mut b)
    };
    let snapshot = out.clone();
    out.retain(|e| !snapshot.iter().any(|o| o != e && general(e, o) && !general(o, e)));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::emulator::Blocker;

    fn contact(name: &str, travelled: f64) -> Outcome {
        Outcome::StoppedAtContact { travelled, requested: 50.0, blocker: Blocker::Piece { id: crate::world::PieceId(0), name: name.into() }, body: None }
    }

    #[test]
    fn a_replay_is_faithful_when_each_command_goes_as_in_the_episode() {
        // a guarded move stopping at contact with the same piece, however far it went
        assert_eq!(replay_divergence(Some(&contact("A", 40.0)), &contact("A", 39.5)), None);
        assert_eq!(replay_divergence(Some(&Outcome::Done), &Outcome::Done), None);
        // a move_to replacing a run must be done
        assert_eq!(replay_divergence(None, &Outcome::Done), None);
        let refused = Outcome::Refused { reason: "the palm would end in piece D".into() };
        assert_eq!(replay_divergence(None, &refused).as_deref(), Some("was not carried out: refused: the palm would end in piece D"));
        // stopping at contact where the episode's command went its whole way, or at another piece
        let w = replay_divergence(Some(&Outcome::Done), &contact("A", 10.0)).unwrap();
        assert!(w.starts_with("went otherwise than in the episode: stopped at contact with piece A after 10.000 of 50.000 mm (in the episode: done)"), "{w}");
        let w = replay_divergence(Some(&contact("A", 40.0)), &contact("B", 40.0)).unwrap();
        assert!(w.contains("with piece B") && w.contains("in the episode: stopped at contact with piece A"), "{w}");
        let w = replay_divergence(Some(&contact("A", 40.0)), &Outcome::Done).unwrap();
        assert!(w.starts_with("went otherwise than in the episode: done"), "{w}");
    }
}
