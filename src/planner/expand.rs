//! Hierarchical expansion over the schema library: a fluent retrieves the schemata whose effects unify with it, their conditions become subgoals, and at the bottom a schema's declared generator emits gripper commands.
//!
//! Ordered task decomposition (as SHOP): every node holds one emulator state, commands are
//! run as they are emitted, and a refusal prunes the branch with its reason.
//! - `achieve(f)`: skipped when f holds (serendipity); otherwise every schema with an effect
//!   unifying with f (or the one a subgoal's `how` names) is tried, with each completion of
//!   its roles (static `when` conditions against the world's features, `pre` conditions with
//!   open variables against the current state), and the shortest success kept; when f still
//!   does not hold afterwards (two pieces were on the one to clear) it is achieved again.
//! - `carry_out(s)`: its conditions in order (a learned schema's subgoals, or `pre` then
//!   `needs`), each achieved recursively, so what a generator needs is made true before it
//!   runs: the order comes from the dependencies, not from the demonstration. Conditions a
//!   later one clobbered are re-achieved (bounded rounds). Then the schema's generator
//!   (`by`) runs, or its steps expand into their schemata.
//!
//! No fluent, schema or generator is named here: all of them come from the library.

use super::{Budget, PlannedCommand};
use crate::emulator::Emulator;
use crate::lang::ast::Term;
use crate::lang::term::{match_term, substitute};
use crate::plan::{command_text, fluents, generate_run, Operators};
use crate::schema::Schema;
use crate::vocab::Library;
use crate::world::{Command, World};
use std::collections::HashMap;

/// Variable name -> value.
pub type Env = HashMap<String, Term>;

/// Rounds of re-achieving conditions that a later condition's plan undid.
const REPAIR_ROUNDS: usize = 2;
/// Completions of a schema's open roles tried per candidate.
const COMPLETIONS: usize = 64;

/// How an expansion failed.
#[derive(Clone, Debug, PartialEq)]
pub enum Fail {
    /// This branch cannot work, and why.
    Refused(String),
    /// The node budget ran out.
    Budget,
    /// The library is wrong (a `how` naming no schema): reported as is, not searched around.
    Invalid(String),
}

/// A node: the emulator after the commands so far.
#[derive(Clone)]
pub struct State {
    pub emu: Emulator,
    pub out: Vec<PlannedCommand>,
    pub skipped: Vec<String>,
    /// The fluents of `emu`, computed once per state (reset when commands run).
    pub fluents: std::cell::OnceCell<Vec<Term>>,
}

impl State {
    pub fn new(emu: Emulator) -> State {
        State { emu, out: Vec::new(), skipped: Vec::new(), fluents: std::cell::OnceCell::new() }
    }
}

/// What the expansion reads: the world, the library, the generators' limits, the budget.
pub struct Ctx<'a> {
    pub world: &'a World,
    pub lib: &'a Library,
    pub ops: &'a Operators<'a>,
    /// The world's static facts as terms (`piece(A)`, `hole(A, socket)`, ..).
    pub statics: Vec<Term>,
    pub budget: Budget,
    pub started: std::time::Instant,
    pub nodes: std::cell::Cell<usize>,
}

impl Ctx<'_> {
    fn tick(&self) -> Result<(), Fail> {
        let n = self.nodes.get() + 1;
        self.nodes.set(n);
        if n > self.budget.nodes || self.started.elapsed() > self.budget.time {
            return Err(Fail::Budget);
        }
        Ok(())
    }

    fn holds(&self, st: &State, f: &Term) -> bool {
        st.fluents.get_or_init(|| fluents(&st.emu, self.world)).iter().any(|g| match_term(f, g, &mut HashMap::new()))
    }

    /// Make `f` true from `st` (`how`: the schema a learned subgoal names, or `any`).
    pub fn achieve(&self, st: &mut State, f: &Term, how: Option<&Term>, reason: &str, goals: &mut Vec<String>) -> Result<(), Fail> {
        if self.holds(st, f) {
            return Ok(());
        }
        let key = f.to_string();
        if goals.contains(&key) {
            return Err(Fail::Refused(format!("making {f} true needs {f} first")));
        }
        goals.push(key);
        let r = self.achieve_open(st, f, how, reason, goals);
        goals.pop();
        r
    }

    fn achieve_open(&self, st: &mut State, f: &Term, how: Option<&Term>, reason: &str, goals: &mut Vec<String>) -> Result<(), Fail> {
        let candidates = self.candidates(f, how)?;
        if candidates.is_empty() {
            return Err(Fail::Refused(format!("no schema in the library has an effect {f}")));
        }
        let mut best: Option<State> = None;
        let mut why: Vec<String> = Vec::new();
        for (s, env) in candidates {
            let completions = self.complete(s, env, st);
            if completions.is_empty() {
                why.push(format!("{}: no binding of its roles", s.id));
            }
            for env in completions {
                self.tick()?;
                let mut trial = st.clone();
                let inst = instance(s, &env);
                let r = self.carry_out(&mut trial, s, &env, &format!("{inst} for {f}, in: {reason}"), goals).and_then(|_| {
                    if self.holds(&trial, f) {
                        Ok(())
                    } else {
                        // one application was not enough (another piece rests there): again
                        self.achieve(&mut trial, f, how, reason, goals)
                    }
                });
                match r {
                    Ok(()) => {
                        if best.as_ref().is_none_or(|b| trial.out.len() < b.out.len()) {
                            best = Some(trial);
                        }
                    }
                    Err(Fail::Refused(w)) => why.push(format!("{inst}: {w}")),
                    Err(e) => return Err(e),
                }
            }
            // the first schema that works is taken (the library's order); bindings compete
            if best.is_some() {
                break;
            }
        }
        match best {
            Some(b) => {
                *st = b;
                Ok(())
            }
            None => Err(Fail::Refused(format!("cannot make {f} true: {}", why.join("; ")))),
        }
    }

    /// The schemata that could make `f` true, each with the bindings the match gives.
    fn candidates(&self, f: &Term, how: Option<&Term>) -> Result<Vec<(&Schema, Env)>, Fail> {
        if let Some(h @ Term::Compound(name, args, _)) = how {
            let s = self.lib.schema(name).ok_or_else(|| Fail::Invalid(format!("the subgoal {f} names schema {name} ({h}), which is not in the library")))?;
            return Ok(vec![(s, role_env(s, args))]);
        }
        let mut out = Vec::new();
        for s in self.lib.schemata().iter().filter(|s| plannable(self.lib, s, 0)) {
            for e in &s.effects {
                let mut env = Env::new();
                if match_term(e, f, &mut env) {
                    // bind only to values, never a variable to a variable
                    env.retain(|_, v| !matches!(v, Term::Var(..)));
                    out.push((s, env));
                    break;
                }
            }
        }
        Ok(out)
    }

    /// Every completion of `env` over the schema's open variables: `when` conditions against
    /// the static facts, then open `pre` conditions against the current state.
    fn complete(&self, s: &Schema, env: Env, st: &State) -> Vec<Env> {
        let mut conds: Vec<(Term, bool)> = s.when.iter().map(|a| (Term::app(a.pred.clone(), a.args.clone()), true)).collect();
        conds.extend(s.pre.iter().map(|p| (p.clone(), false)));
        let now = st.fluents.get_or_init(|| fluents(&st.emu, self.world)).clone();
        let mut out = vec![env];
        for (c, is_static) in conds {
            let mut next = Vec::new();
            for env in &out {
                let c = substitute(&c, env);
                if !has_var(&c) {
                    next.push(env.clone());
                    continue;
                }
                let pool = if is_static { &self.statics } else { &now };
                let mut any = false;
                for g in pool {
                    let mut e = env.clone();
                    if match_term(&c, g, &mut e) {
                        any = true;
                        next.push(e);
                    }
                }
                if !any && !is_static {
                    // an open state condition nothing matches yet: left to be achieved
                    next.push(env.clone());
                }
            }
            next.truncate(COMPLETIONS);
            out = next;
        }
        out
    }

    /// Carry out schema `s` under `env`: its conditions, then its generator or its steps.
    pub fn carry_out(&self, st: &mut State, s: &Schema, env: &Env, reason: &str, goals: &mut Vec<String>) -> Result<(), Fail> {
        // groups of fluents made true together (a learned subgoal's), with the schema to use
        let mut groups: Vec<(Vec<Term>, Option<Term>, bool)> = Vec::new();
        if s.subgoals.is_empty() {
            groups.extend(s.pre.iter().chain(&s.needs).map(|f| (vec![substitute(f, env)], None, false)));
        } else {
            let mut ks: Vec<u32> = s.subgoals.iter().map(|(k, _, _)| *k).collect();
            ks.dedup();
            for k in ks {
                let g: Vec<&(u32, Term, Term)> = s.subgoals.iter().filter(|(j, _, _)| *j == k).collect();
                let how = substitute(&g[0].2, env);
                let how = matches!(how, Term::Compound(..)).then_some(how);
                groups.push((g.iter().map(|(_, f, _)| substitute(f, env)).collect(), how, true));
            }
            groups.extend(s.needs.iter().map(|f| (vec![substitute(f, env)], None, false)));
        }
        let text = |fs: &[Term]| fs.iter().map(|f| f.to_string()).collect::<Vec<_>>().join(" and ");
        for (k, (fs, how, record)) in groups.iter().enumerate() {
            if fs.iter().all(|f| self.holds(st, f)) {
                if *record {
                    st.skipped.push(text(fs));
                }
                continue;
            }
            let why = if *record { format!("subgoal {}: make {} true, in: {reason}", k + 1, text(fs)) } else { reason.to_string() };
            for f in fs {
                self.achieve(st, f, how.as_ref(), &why, goals)?;
            }
        }
        // re-achieve what a later condition undid, of what the steps need: the conditions, and
        // the subgoals that held from the start in training (`any`); a subgoal made true by a
        // named schema only as a means to a later one (the base cleared to be turned over,
        // then the wheel stacked on it) may be undone by that later one
        let pre: Vec<Term> = s.pre.iter().chain(&s.needs).map(|f| substitute(f, env)).collect();
        let groups: Vec<(Vec<Term>, Option<Term>, bool)> =
            groups.into_iter().filter(|(fs, how, record)| !*record || how.is_none() || fs.iter().any(|f| pre.contains(f))).collect();
        for _ in 0..REPAIR_ROUNDS {
            let undone: Vec<&(Vec<Term>, Option<Term>, bool)> = groups.iter().filter(|(fs, _, _)| !fs.iter().all(|f| self.holds(st, f))).collect();
            if undone.is_empty() {
                break;
            }
            for (fs, how, _) in undone {
                for f in fs {
                    self.achieve(st, f, how.as_ref(), &format!("again, undone: {reason}"), goals)?;
                }
            }
        }
        let undone: Vec<String> = groups.iter().filter(|(fs, _, _)| !fs.iter().all(|f| self.holds(st, f))).map(|(fs, _, _)| text(fs)).collect();
        if !undone.is_empty() {
            return Err(Fail::Refused(format!("{} undone again by later subgoals", undone.join(", "))));
        }
        if let Some(by) = &s.by {
            let call = substitute(by, env);
            let (cmds, end) = generate_run(self.ops, &st.emu, self.world, &call).map_err(|e| Fail::Refused(e.to_string()))?;
            emit(st, cmds, end, reason);
            return Ok(());
        }
        if s.steps.is_empty() {
            return Err(Fail::Refused(format!("schema {} has no generator (by) and no steps to expand", s.id)));
        }
        for step in &s.steps {
            let sub = self.lib.schema(&step.pred).ok_or_else(|| Fail::Invalid(format!("schema {} has a step {}, which is not in the library", s.id, step.pred)))?;
            let args: Vec<Term> = step.args.iter().map(|a| substitute(a, env)).collect();
            let senv = role_env(sub, &args);
            let inst = instance(sub, &senv);
            let completions = self.complete(sub, senv, st);
            let mut done = Err(Fail::Refused(format!("{inst}: no binding of its roles")));
            for c in completions {
                self.tick()?;
                let mut trial = st.clone();
                match self.carry_out(&mut trial, sub, &c, &format!("step {inst}, in: {reason}"), goals) {
                    Ok(()) => {
                        *st = trial;
                        done = Ok(());
                        break;
                    }
                    Err(Fail::Refused(w)) => done = Err(Fail::Refused(w)),
                    Err(e) => return Err(e),
                }
            }
            done?;
        }
        Ok(())
    }
}

/// Record a generator's commands and take the emulator they were verified on, `end` (the
/// node's emulator after them: the generator ran them from it).
fn emit(st: &mut State, cmds: Vec<Command>, end: Emulator, reason: &str) {
    st.fluents = std::cell::OnceCell::new();
    st.emu = end;
    for c in cmds {
        st.out.push(PlannedCommand { text: command_text(&c), command: c, reason: reason.to_string() });
    }
}

/// The schema's roles bound positionally to `args` (arguments still variables stay open).
pub fn role_env(s: &Schema, args: &[Term]) -> Env {
    s.roles.iter().zip(args).filter(|(_, a)| !has_var(a)).map(|(r, a)| (r.clone(), a.clone())).collect()
}

/// `Name(v1, ..)` with the roles bound so far (`?r` for the open ones).
pub fn instance(s: &Schema, env: &Env) -> String {
    let args: Vec<String> = s.roles.iter().map(|r| env.get(r).map(|t| t.to_string()).unwrap_or_else(|| format!("?{r}"))).collect();
    format!("{}({})", s.id, args.join(", "))
}

/// Whether the schema bottoms out in generators: it has one, or all its steps do.
fn plannable(lib: &Library, s: &Schema, depth: usize) -> bool {
    s.by.is_some() || (depth < 16 && !s.steps.is_empty() && s.steps.iter().all(|st| lib.schema(&st.pred).is_some_and(|t| plannable(lib, t, depth + 1))))
}

fn has_var(t: &Term) -> bool {
    match t {
        Term::Var(..) => true,
        Term::Compound(_, a, _) => a.iter().any(has_var),
        _ => false,
    }
}
