//! Suggestion, activation and cancellation (section 4.4 of the paper): the working set of suggested schemata, each with its bindings, command by command.
//!
//! After command t has been evaluated:
//! - **Suggested**: each schema indexed by t's command kind, and each schema indexed by the
//!   schema of an instance recognised with t (`suggested_by`). A suggestion carries its
//!   bindings: for a command, the roles of the schema that its `holding(?x)` precondition or
//!   effect names, bound to the piece held before or after t (from the emulator's states); for
//!   an instance, the roles the suggested schema shares with it through the step (or the body
//!   atom of its rule) that the instance fills.
//! - **Activated**: a live suggestion is activated by a recognised instance of its schema
//!   whose role values agree with its bindings (one activation for each such instance that
//!   ends latest: two insertions of one move, not the empty carry beside the carry).
//! - **Cancelled**: a suggestion is removed from the working set once no instance can still
//!   activate it. A task instance covers consecutive commands and must contain its trigger, so
//!   when the trigger fills step k of n steps, the instance can only be completed while a chain
//!   of recognised instances for steps k..n-2, from the trigger on, ends at the current command
//!   (the next step may start after it); a schema recognised by its own rule, or triggered by
//!   its last step, ends with its trigger. A joint can still become true until the episode
//!   ends.

use crate::lang::ast::Term;
use crate::lang::term::match_term;
use crate::schema::{Schema, SchemaKind};
use crate::vocab::{relations, Library};
use std::collections::{BTreeMap, HashMap};

/// One event of the timeline.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Event {
    pub command: u32,
    /// `suggested`, `activated` or `cancelled`.
    pub event: String,
    pub schema: String,
    /// What suggested it: `command 4 (open)` or an instance.
    pub by: String,
    /// Role (without `?`) and value.
    pub bindings: Vec<(String, String)>,
    /// The activating instance.
    pub instance: Option<String>,
    /// Why it was cancelled.
    pub why: Option<String>,
}

impl std::fmt::Display for Event {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let b: Vec<String> = self.bindings.iter().map(|(k, v)| format!("?{k} = {v}")).collect();
        let b = if b.is_empty() { String::new() } else { format!(" {{{}}}", b.join(", ")) };
        match self.event.as_str() {
            "activated" => {
                write!(f, "{:>4}: activated {}{b} as {} (suggested by {})", self.command, self.schema, self.instance.as_deref().unwrap_or("?"), self.by)
            }
            "cancelled" => {
                write!(f, "{:>4}: cancelled {}{b} (suggested by {}): {}", self.command, self.schema, self.by, self.why.as_deref().unwrap_or(""))
            }
            _ => write!(f, "{:>4}: suggested {}{b} by {}", self.command, self.schema, self.by),
        }
    }
}

/// A recognised instance, parsed.
#[derive(Clone, Debug)]
pub(crate) struct Seen {
    pub(crate) schema: String,
    pub(crate) text: String,
    /// `start, end` for tasks.
    pub(crate) interval: Option<(u32, u32)>,
    pub(crate) roles: Vec<Term>,
}

struct Live {
    schema: usize,
    by: String,
    bindings: Vec<(String, Term)>,
    /// The trigger's last command and the step it fills (`None`: a command, or no step).
    trigger_end: u32,
    step: Option<usize>,
}

/// The working set of suggestions and the timeline so far.
pub(crate) struct Tracker<'l> {
    lib: &'l Library,
    live: Vec<Live>,
    /// Task instance ends by (schema, start).
    ends: HashMap<(String, u32), Vec<u32>>,
    pub(crate) events: Vec<Event>,
}

fn as_u32(t: &Term) -> Option<u32> {
    match t {
        Term::Num(x, _) if *x >= 0.0 && x.fract() == 0.0 => Some(*x as u32),
        _ => None,
    }
}

/// Parses an instance fact's values of `schema`.
pub(crate) fn parse(schema: &Schema, text: String, values: Vec<Term>) -> Seen {
    if schema.kind == SchemaKind::Joint {
        // `J(t, roles..)`: the joint holds after command t
        return Seen { schema: schema.id.0.clone(), text, interval: None, roles: values.get(1..).unwrap_or_default().to_vec() };
    }
    if values.len() < 2 {
        return Seen { schema: schema.id.0.clone(), text, interval: None, roles: values };
    }
    let interval = as_u32(&values[0]).zip(as_u32(&values[1]));
    Seen { schema: schema.id.0.clone(), text, interval, roles: values[2..].to_vec() }
}

impl<'l> Tracker<'l> {
    pub(crate) fn new(lib: &'l Library) -> Tracker<'l> {
        Tracker { lib, live: Vec::new(), ends: HashMap::new(), events: Vec::new() }
    }

    /// Command t (of kind `kind`, `held_before` / `held_after` the piece the gripper held)
    /// was evaluated and recognised `new` instances.
    pub(crate) fn observe(&mut self, t: u32, kind: &str, held: (Option<&str>, Option<&str>), new: &[Seen], last: bool) {
        for s in new {
            if let Some((a, e)) = s.interval {
                self.ends.entry((s.schema.clone(), a)).or_default().push(e);
            }
        }
        // suggestions
        for &i in self.lib.suggested_by(kind) {
            let sc = &self.lib.schemata()[i];
            let bindings = held_bindings(sc, held);
            self.suggest(t, i, format!("command {t} ({kind})"), bindings, t, None);
        }
        for s in new {
            for &i in self.lib.suggested_by(&s.schema) {
                let sc = &self.lib.schemata()[i];
                let (bindings, step) = shared_bindings(sc, s);
                let end = s.interval.map_or(t, |(_, e)| e);
                self.suggest(t, i, s.text.clone(), bindings, end, step);
            }
        }
        // activation
        let mut keep = Vec::new();
        for l in std::mem::take(&mut self.live) {
            let sc = &self.lib.schemata()[l.schema];
            // the agreeing instances that end latest (the carry as far as it got with command
            // t, not the empty carry right after the grasp), each an activation
            let hits: Vec<&Seen> = new.iter().filter(|s| s.schema == sc.id.0 && agrees(sc, s, &l.bindings)).collect();
            let latest = hits.iter().map(|s| s.interval.map(|i| i.1)).max();
            if let Some(latest) = latest {
                for s in hits.iter().filter(|s| s.interval.map(|i| i.1) == latest) {
                    self.events.push(event(t, "activated", sc, &l, Some(s.text.clone()), None));
                }
                continue;
            }
            match self.still_possible(sc, &l, t, last) {
                Ok(()) => keep.push(l),
                Err(why) => self.events.push(event(t, "cancelled", sc, &l, None, Some(why))),
            }
        }
        self.live = keep;
    }

    fn suggest(&mut self, t: u32, schema: usize, by: String, bindings: Vec<(String, Term)>, trigger_end: u32, step: Option<usize>) {
        let sc = &self.lib.schemata()[schema];
        let dup = self.live.iter().any(|l| l.schema == schema && l.bindings == bindings && l.trigger_end == trigger_end);
        if dup {
            return;
        }
        let l = Live { schema, by, bindings, trigger_end, step };
        self.events.push(event(t, "suggested", sc, &l, None, None));
        self.live.push(l);
    }

    /// `Ok` while an instance of the suggestion can still be recognised after command t.
    fn still_possible(&self, sc: &Schema, l: &Live, t: u32, last: bool) -> Result<(), String> {
        if sc.kind == SchemaKind::Joint {
            return if last { Err("the episode ended without it".into()) } else { Ok(()) };
        }
        if sc.steps.is_empty() {
            // its own rule may read the step after its trigger (`next(e, s)`), whose facts
            // arrive with the following command
            return if t <= l.trigger_end && !last {
                Ok(())
            } else {
                Err(format!("its rule did not recognise it with command {} or the one after", l.trigger_end))
            };
        }
        let Some(k) = l.step.filter(|&k| k + 1 < sc.steps.len()) else {
            return Err(format!("it must end with its trigger (command {}), and was not recognised there", l.trigger_end));
        };
        // ends of chains of instances for steps k+1 .. n-2 after the trigger
        let mut frontier = vec![l.trigger_end];
        let mut all = frontier.clone();
        for st in &sc.steps[k + 1..sc.steps.len() - 1] {
            let mut next = Vec::new();
            for &f in &frontier {
                if let Some(es) = self.ends.get(&(st.pred.clone(), f + 1)) {
                    next.extend(es.iter().copied());
                }
            }
            all.extend(next.iter().copied());
            frontier = next;
        }
        if all.contains(&t) && !last {
            Ok(())
        } else {
            let rest: Vec<&str> = sc.steps[k + 1..].iter().map(|a| a.pred.as_str()).collect();
            Err(format!("its remaining steps ({}) do not follow command {t}", rest.join(", ")))
        }
    }
}

fn event(t: u32, kind: &str, sc: &Schema, l: &Live, instance: Option<String>, why: Option<String>) -> Event {
    Event {
        command: t,
        event: kind.into(),
        schema: sc.id.0.clone(),
        by: l.by.clone(),
        bindings: l.bindings.iter().map(|(k, v)| (k.clone(), v.to_string())).collect(),
        instance,
        why,
    }
}

/// The roles named by `holding(?x)` in the schema's preconditions (bound to the piece held
/// before the command) and effects (after it).
fn held_bindings(sc: &Schema, (before, after): (Option<&str>, Option<&str>)) -> Vec<(String, Term)> {
    let mut out = Vec::new();
    let mut bind = |terms: &[Term], piece: Option<&str>| {
        for f in terms {
            if let (Term::Compound(name, args, _), Some(p)) = (f, piece) {
                if name == relations::HOLDING {
                    if let [Term::Var(v, _)] = args.as_slice() {
                        if sc.roles.contains(v) && !out.iter().any(|(k, _): &(String, Term)| k == v) {
                            out.push((v.clone(), Term::sym(p)));
                        }
                    }
                }
            }
        }
    };
    bind(&sc.pre, before);
    bind(&sc.effects, after);
    out
}

/// The suggested schema's roles bound through the step (or rule body atom) the instance
/// fills, and that step's index.
fn shared_bindings(sc: &Schema, s: &Seen) -> (Vec<(String, Term)>, Option<usize>) {
    let bind = |args: &[Term]| -> Option<BTreeMap<String, Term>> {
        let mut b = HashMap::new();
        let ok = args.len() == s.roles.len() && args.iter().zip(&s.roles).all(|(p, v)| match_term(p, v, &mut b));
        ok.then(|| b.into_iter().filter(|(k, _)| sc.roles.contains(k)).collect())
    };
    if let Some((k, b)) = sc.steps.iter().enumerate().filter(|(_, st)| st.pred == s.schema).find_map(|(k, st)| bind(&st.args).map(|b| (k, b))) {
        return (b.into_iter().collect(), Some(k));
    }
    // the instance may fill any body atom of its schema: keep what they all agree on
    // the body atom's time arguments (a task's start and end, a joint's time) come first
    let skip = |a: &crate::lang::ast::Atom| a.args.len().saturating_sub(s.roles.len());
    let mut common: Option<BTreeMap<String, Term>> = None;
    for c in &sc.rules {
        for l in &c.body {
            if let crate::lang::ast::Literal::Pos(a) = l {
                if a.pred == s.schema {
                    if let Some(b) = bind(&a.args[skip(a)..]) {
                        common = Some(match common {
                            None => b,
                            Some(prev) => prev.into_iter().filter(|(k, v)| b.get(k) == Some(v)).collect(),
                        });
                    }
                }
            }
        }
    }
    (common.unwrap_or_default().into_iter().collect(), None)
}

/// Whether instance `s` agrees with the bindings.
fn agrees(sc: &Schema, s: &Seen, bindings: &[(String, Term)]) -> bool {
    bindings.iter().all(|(k, v)| sc.roles.iter().position(|r| r == k).and_then(|i| s.roles.get(i)).is_none_or(|x| x == v))
}
