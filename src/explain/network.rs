//! Builds the explanation network from the goal's proof: schema instances, the parts each is made of, the fluents each uses, and who achieved them.
//!
//! The proof tree of the goal fact (from the rule engine's provenance) gives the instances the
//! goal rests on and, inside each, the fluents its recognition used (`fl(t, F)` and
//! `became(t, F)` premises). Each such use is then traced in time with `since(t, F, t0)`:
//! made true inside the instance itself (internal), true from the start (given), the gripper's
//! own state (a resource), or made true at `t0` by a task instance covering `t0` whose schema
//! lists a matching effect (its achiever: one already in the explanation if any, else the
//! outermost), whose own proof is then explained the same way.

use crate::lang::ast::{Literal, Term};
use crate::lang::term::{has_var, match_term, substitute};
use crate::rules::{Engine, Proof};
use crate::schema::{Schema, SchemaId, SchemaKind};
use crate::vocab::{relations, Library};
use std::collections::{BTreeMap, HashMap};

/// Typed handle of an instance in a [`Network`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
pub struct InstanceId(pub u32);

/// Where a used fluent came from.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Source {
    /// Made true inside the using instance's own commands.
    Internal,
    /// True in the initial state.
    Initial,
    /// The gripper's own state, handed back by every task.
    Resource,
    /// Made true by this instance.
    By(InstanceId),
    /// Made true by this command, which no schema accounts for.
    Unexplained(u32),
}

fn no_term() -> Term {
    Term::sym("")
}

/// A fluent an instance's recognition relied on.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FluentUse {
    /// The fluent, as text (`on(C, A)`).
    pub fluent: String,
    /// The fluent itself.
    #[serde(skip, default = "no_term")]
    pub term: Term,
    /// The step at which it was checked.
    pub at: u32,
    /// The step since which it had held.
    pub since: u32,
    pub source: Source,
    /// What the schema's generator needs first (`needs`) rather than its recognition: it is
    /// explained like the others (its achiever is needed) but is no precondition the
    /// generalizer carries into a learned schema (the planner makes it true for the generator).
    #[serde(default)]
    pub need: bool,
}

/// One schema instance of the explanation.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Instance {
    pub id: InstanceId,
    pub schema: SchemaId,
    pub joint: bool,
    /// Commands covered, `start..=end` (tasks); none for joints and definitions.
    pub interval: Option<(u32, u32)>,
    /// Role name (without `?`) and value.
    pub bindings: Vec<(String, String)>,
    /// The instance fact, `Stack(11, 14, C, A)`.
    pub text: String,
    /// Sub-instances its recognition used, in proof order.
    pub parts: Vec<InstanceId>,
    pub uses: Vec<FluentUse>,
    /// Static conditions it checked (features, fits, comparisons), instantiated.
    pub conditions: Vec<String>,
    /// The same conditions as syntax-tree literals.
    #[serde(skip)]
    pub condition_literals: Vec<Literal>,
    /// Its proof (kept for the generalizer).
    #[serde(skip)]
    pub proof: Option<Proof>,
}

impl Instance {
    /// Record a condition it checked (once).
    fn add_condition(&mut self, text: &str, literal: &Literal) {
        if !self.conditions.iter().any(|c| c == text) {
            self.conditions.push(text.to_string());
            self.condition_literals.push(literal.clone());
        }
    }
}

/// The explanation network.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Network {
    pub instances: Vec<Instance>,
    /// Instances the goal's definition rests on directly.
    pub roots: Vec<InstanceId>,
}

impl Network {
    pub fn get(&self, id: InstanceId) -> &Instance {
        &self.instances[id.0 as usize]
    }
    /// Instances whose parts include `id`.
    pub fn parents(&self, id: InstanceId) -> Vec<InstanceId> {
        self.instances.iter().filter(|i| i.parts.contains(&id)).map(|i| i.id).collect()
    }
    /// Instances that use a fluent achieved by `id`, with the fluent.
    pub fn consumers(&self, id: InstanceId) -> Vec<(InstanceId, String)> {
        let mut out = Vec::new();
        for i in &self.instances {
            for u in &i.uses {
                if u.source == Source::By(id) {
                    out.push((i.id, u.fluent.clone()));
                }
            }
        }
        out
    }
}

/// A recognised task instance (any, not only those in the network).
#[derive(Clone, Debug)]
struct Candidate {
    schema: usize,
    start: u32,
    end: u32,
    args: Vec<Term>,
    text: String,
}

fn as_u32(t: &Term) -> Option<u32> {
    match t {
        Term::Num(x, _) if *x >= 0.0 && x.fract() == 0.0 => Some(*x as u32),
        _ => None,
    }
}

struct Builder<'a> {
    engine: &'a Engine,
    lib: &'a Library,
    net: Network,
    by_text: HashMap<String, InstanceId>,
    candidates: Vec<Candidate>,
    /// Instances whose uses still need resolving.
    pending: Vec<InstanceId>,
}

/// Build the network for the goal fact's proof. `selected` are the schemata in the program.
pub fn build(engine: &Engine, lib: &Library, goal: &Proof, selected: &[usize]) -> Network {
    let mut candidates = Vec::new();
    for &i in selected {
        let s = &lib.schemata()[i];
        if s.kind != SchemaKind::Task {
            continue;
        }
        for row in engine.facts(&s.id.0) {
            let terms: Vec<Term> = row.iter().map(|v| v.to_term()).collect();
            if let (Some(a), Some(e)) = (terms.first().and_then(as_u32), terms.get(1).and_then(as_u32)) {
                let text = format!("{}({})", s.id.0, row.iter().map(|v| v.to_string()).collect::<Vec<_>>().join(", "));
                candidates.push(Candidate { schema: i, start: a, end: e, args: terms[2..].to_vec(), text });
            }
        }
    }
    let mut b = Builder { engine, lib, net: Network::default(), by_text: HashMap::new(), candidates, pending: Vec::new() };
    let mut roots = Vec::new();
    b.walk(goal, None, &mut roots);
    b.net.roots = roots;
    while let Some(id) = b.pending.pop() {
        b.resolve(id);
    }
    b.net
}

impl<'a> Builder<'a> {
    /// Walk a proof node; instances found directly below `current` are pushed to `found`.
    fn walk(&mut self, p: &Proof, current: Option<InstanceId>, found: &mut Vec<InstanceId>) {
        let (pred, args) = (&p.head.pred, p.head.arg_terms());
        if let Some(schema) = self.lib.schema(pred) {
            self.instance(p, schema, &args, current, found);
            return;
        }
        if pred == relations::FL || pred == relations::BECAME {
            if let (Some(cur), [t, f]) = (current, args.as_slice()) {
                if let Some(t) = as_u32(t) {
                    let fluent = f.to_string();
                    let since = if pred == relations::BECAME { t } else { self.since(t, f) };
                    let inst = &mut self.net.instances[cur.0 as usize];
                    if !inst.uses.iter().any(|u| u.fluent == fluent && u.at == t) {
                        inst.uses.push(FluentUse { fluent, term: f.clone(), at: t, since, source: Source::Internal, need: false });
                    }
                }
            }
            return;
        }
        let is_static = relations::is_static(pred) || self.lib.is_knowledge_fact(pred);
        if p.premises.is_empty() && is_static {
            if let Some(cur) = current {
                self.net.instances[cur.0 as usize].add_condition(&p.fact, &Literal::Pos(p.head.to_atom()));
            }
            return;
        }
        for q in &p.premises {
            self.walk(q, current, found);
        }
    }

    /// The step since which `fluent`, holding at `t`, has held: the `since(t, F, t0)` fact,
    /// found by asking for `since(t, F, t')` from `t' = t` back (each a lookup of one ground
    /// fact, so the cost is the fluent's age, not the episode's length).
    fn since(&self, t: u32, fluent: &Term) -> u32 {
        let ask = |t0: u32| {
            let atom = crate::lang::ast::Atom::new(
                relations::SINCE,
                vec![Term::num(t as f64), fluent.clone(), Term::num(t0 as f64)],
            );
            self.engine.lookup(&atom).is_some()
        };
        (0..=t).rev().find(|&t0| ask(t0)).unwrap_or(t)
    }

    /// A proof node of a schema instance: merged into the current instance (a recursive step
    /// of the same schema), passed over (an anchor outside its commands), or a new instance
    /// whose premises are walked for its parts.
    fn instance(&mut self, p: &Proof, schema: &Schema, args: &[Term], current: Option<InstanceId>, found: &mut Vec<InstanceId>) {
        let joint = schema.kind == SchemaKind::Joint;
        let (interval, values) = if joint {
            // `J(t, roles..)`: the joint holds after command t
            (None, args.get(1..).unwrap_or_default().to_vec())
        } else if args.len() >= 2 {
            (as_u32(&args[0]).zip(as_u32(&args[1])), args[2..].to_vec())
        } else {
            (None, args.to_vec())
        };
        if let Some(cur) = current {
            let outer = &self.net.instances[cur.0 as usize];
            // A recursive step of the same schema (Carry(7, 9) from Carry(7, 8)) is the
            // same instance growing: merge it.
            if outer.schema == schema.id {
                for (c, l) in p.conditions.iter().zip(&p.condition_literals) {
                    self.net.instances[cur.0 as usize].add_condition(c, l);
                }
                for q in &p.premises {
                    self.walk(q, current, found);
                }
                return;
            }
            // An instance outside the current one's commands is an anchor (the grasp a
            // carry starts from), not a part.
            if let (Some((a, e)), Some((s, t))) = (outer.interval, interval) {
                if s < a || t > e.max(a) {
                    return;
                }
            }
        }
        if let Some(&id) = self.by_text.get(&p.fact) {
            found.push(id);
            return;
        }
        let bindings = schema.roles.iter().cloned().zip(values.iter().map(|v| v.to_string())).collect();
        let id = InstanceId(self.net.instances.len() as u32);
        self.net.instances.push(Instance {
            id,
            schema: schema.id.clone(),
            joint,
            interval,
            bindings,
            text: p.fact.clone(),
            parts: Vec::new(),
            uses: Vec::new(),
            conditions: p.conditions.clone(),
            condition_literals: p.condition_literals.clone(),
            proof: Some(p.clone()),
        });
        self.by_text.insert(p.fact.clone(), id);
        self.pending.push(id);
        found.push(id);
        let mut parts = Vec::new();
        for q in &p.premises {
            self.walk(q, Some(id), &mut parts);
        }
        parts.dedup();
        self.net.instances[id.0 as usize].parts = parts;
        self.needs(id, schema, &values);
    }

    /// What the schema's generator needs first (`needs`), when it held before the instance's
    /// first command and an earlier command made it true, is used like a condition of its
    /// recognition (which does not ask for it: a stack's base may carry other pieces
    /// elsewhere), unless the instance or a part already uses it: so a piece taken off the
    /// base before a stack onto it is explained, not "not needed".
    fn needs(&mut self, id: InstanceId, schema: &Schema, values: &[Term]) {
        let Some((start, _)) = self.net.instances[id.0 as usize].interval else { return };
        if schema.kind != SchemaKind::Task || start == 0 || schema.needs.is_empty() {
            return;
        }
        let roles: HashMap<String, Term> = schema.roles.iter().cloned().zip(values.iter().cloned()).collect();
        let at = start - 1;
        for n in &schema.needs {
            let f = substitute(n, &roles);
            if has_var(&f) {
                continue;
            }
            let holds = self.engine.lookup(&crate::lang::ast::Atom::new(relations::FL, vec![Term::num(at as f64), f.clone()])).is_some();
            if !holds {
                continue;
            }
            let since = self.since(at, &f);
            let fluent = f.to_string();
            if since == 0 || self.uses_within(id, &fluent) {
                continue;
            }
            self.net.instances[id.0 as usize].uses.push(FluentUse { fluent, term: f, at, since, source: Source::Internal, need: true });
        }
    }

    /// Whether instance `id` or one of its parts (at any depth) uses `fluent`.
    fn uses_within(&self, id: InstanceId, fluent: &str) -> bool {
        let mut stack = vec![id];
        let mut seen = std::collections::BTreeSet::new();
        while let Some(i) = stack.pop() {
            if !seen.insert(i) {
                continue;
            }
            let inst = &self.net.instances[i.0 as usize];
            if inst.uses.iter().any(|u| u.fluent == fluent) {
                return true;
            }
            stack.extend(inst.parts.iter().copied());
        }
        false
    }

    /// Decide the source of each fluent an instance used, adding achievers to the network.
    fn resolve(&mut self, id: InstanceId) {
        let inst = self.net.instances[id.0 as usize].clone();
        let mut uses = inst.uses.clone();
        for u in &mut uses {
            let fluent = u.term.clone();
            u.source = if self.lib.resources().iter().any(|r| r == &fluent) {
                Source::Resource
            } else if inst.interval.is_some_and(|(s, _)| u.since >= s) {
                Source::Internal
            } else if u.since == 0 {
                Source::Initial
            } else {
                match self.achiever(&fluent, u.since, &inst.text) {
                    Some(c) => Source::By(self.add_candidate(&c)),
                    None => Source::Unexplained(u.since),
                }
            };
        }
        self.net.instances[id.0 as usize].uses = uses;
    }

    /// The outermost recognised task instance covering `t0` whose schema has an effect that
    /// matches `fluent` (ties: the higher schema level).
    fn achiever(&self, fluent: &Term, t0: u32, user: &str) -> Option<Candidate> {
        let mut best: Option<(&Candidate, (u32, u32, u32))> = None;
        for c in &self.candidates {
            if c.start > t0 || t0 > c.end || c.text == user {
                continue;
            }
            let s = &self.lib.schemata()[c.schema];
            let matches = s.effects.iter().any(|e| {
                let mut b: HashMap<String, Term> = s.roles.iter().cloned().zip(c.args.iter().cloned()).collect();
                match_term(e, fluent, &mut b)
            });
            if !matches {
                continue;
            }
            // an instance already in the explanation first, then the outermost, then the
            // higher schema level
            let key = (u32::from(self.by_text.contains_key(&c.text)), c.end - c.start, self.lib.level(&s.id.0));
            if best.as_ref().is_none_or(|(_, k)| key > *k) {
                best = Some((c, key));
            }
        }
        best.map(|(c, _)| c.clone())
    }

    fn add_candidate(&mut self, c: &Candidate) -> InstanceId {
        if let Some(&id) = self.by_text.get(&c.text) {
            return id;
        }
        let atom = crate::lang::ast::Atom::new(self.lib.schemata()[c.schema].id.0.clone(), {
            let mut a = vec![Term::num(c.start as f64), Term::num(c.end as f64)];
            a.extend(c.args.iter().cloned());
            a
        });
        let proof = self.engine.lookup(&atom).and_then(|f| self.engine.proof(f));
        match proof {
            Some(p) => {
                let mut found = Vec::new();
                self.walk(&p, None, &mut found);
                self.by_text.get(&c.text).copied().unwrap_or_else(|| found.first().copied().unwrap_or(InstanceId(0)))
            }
            None => {
                // No proof (provenance off): keep the instance without parts.
                let s = &self.lib.schemata()[c.schema];
                let id = InstanceId(self.net.instances.len() as u32);
                self.net.instances.push(Instance {
                    id,
                    schema: s.id.clone(),
                    joint: false,
                    interval: Some((c.start, c.end)),
                    bindings: s.roles.iter().cloned().zip(c.args.iter().map(|v| v.to_string())).collect(),
                    text: c.text.clone(),
                    parts: Vec::new(),
                    uses: Vec::new(),
                    conditions: Vec::new(),
                    condition_literals: Vec::new(),
                    proof: None,
                });
                self.by_text.insert(c.text.clone(), id);
                id
            }
        }
    }
}

/// Every command covered by an instance of the network, or made a used fluent true.
pub fn needed_commands(net: &Network) -> BTreeMap<u32, Vec<InstanceId>> {
    let mut out: BTreeMap<u32, Vec<InstanceId>> = BTreeMap::new();
    for i in &net.instances {
        if let Some((s, e)) = i.interval {
            for t in s..=e {
                out.entry(t).or_default().push(i.id);
            }
        }
        for u in &i.uses {
            if let Source::Unexplained(t) = u.source {
                out.entry(t).or_default();
            }
        }
    }
    out
}
