//! PDDL export: the library's task schemata that a `by(..)` generator carries out, abstracted into a PDDL domain (one action per schema, costs in gripper commands), and a world's start state and goal as a PDDL problem.
//!
//! Everything is read from the library and the relation table (`vocab::relations`); only the
//! frame of a move (what picking a piece up and putting it elsewhere undoes) is a rule here:
//! - **Predicates**: the fluents that the schemata's `pre`, `pre_not`, `needs`, `effect` and
//!   `when` name, and the goal's, with their piece, support, feature and word arguments.
//!   Numbers are dropped, and so is a position that some schema's effect leaves open (an
//!   insertion's depth, a travel's stop kinds). `clear(p)` (no piece is on p, robbie's derived
//!   fluent) is kept by the actions: the support a piece leaves becomes clear, the piece it
//!   goes onto does not (so the abstraction has at most one piece on another's top; a derived
//!   predicate would be exact, but Fast Downward's LAMA spends seconds on its landmarks).
//!   The room over a hole, `room(q, h, p, g)` and `in_way(x, q, h, p, g)` (derived from the
//!   geometry in causality.robbie), starts as robbie measures it and is kept likewise: a
//!   moved piece is in nobody's way where it was (each such room becomes true), and a piece
//!   stacked with its hole on the axis of q's hole h is in the way of every other piece over
//!   h (not over q's other holes, nor is a piece stacked on another's top in any hole's way:
//!   the abstraction has no distances).
//! - **Actions**: one per schema with `by(G(..))`, named after it (`StackAligned` ->
//!   `stack-aligned`). Its parameters are the variables of its `by`, `when`, `needs`, `pre`
//!   and `pre_not`. The precondition is its needs and pre, the negated pre_not, its `when`
//!   (static facts), each feature argument of G a feature of the piece before it
//!   (`feature-of`), and distinct piece parameters bound to distinct pieces. The effect is
//!   the schema's effects plus the frame of moving the piece G picks (its first argument):
//!   every fluent relating it to another piece becomes false (its support, alignments,
//!   insertions); a fluent of its own (where a feature faces) changes only when the effects
//!   set that relation for it; and it rests on the support its effects name (`on`), else the
//!   one its last step puts it on, else the first piece its effects relate it to (an
//!   insertion), else the table (the generator picks a spot there; the table is taken to have
//!   room).
//! - **Costs**: the generator's gripper commands ([`crate::plan::command_count`]) for the
//!   moved piece and turned feature as they lie at the start (a piece keeps its orientation
//!   until an action turns it): a constant when every grounding costs the same, else a
//!   static function with a value for each.
//! - **Problem**: pieces, features and words as objects; the start's fluents (the emulator's
//!   state facts) and the static facts the preconditions use; the goal, for each binding of
//!   each schema retrieved for it, that schema's `pre` and effects (what holds once its steps
//!   are done), `or` over several.
//!
//! Not abstracted: the table's room, where on the table a piece goes, effects a generator
//! brings about that its schema does not declare (a wheel stacked aligned faces its bore up).

use crate::emulator::Emulator;
use crate::lang::ast::{Atom, Term};
use crate::lang::term::{substitute, vars_of};
use crate::plan::{command_count, count_args, Arg as GenArg, Fluents, GENERATORS};
use crate::planner::bindings;
use crate::schema::Schema;
use crate::solid::Model;
use crate::vocab::relations::{relation, Arg, RelKind, COAXIAL, ON};
use crate::vocab::{static_facts, Library};
use crate::world::World;
use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::fmt::Write;

/// A domain and a problem, with what they hold.
#[derive(Clone, Debug, PartialEq)]
pub struct Pddl {
    pub domain: String,
    pub problem: String,
    /// The actions: the schemata they abstract, and their PDDL names.
    pub actions: Vec<(String, String)>,
    /// Objects of the problem (pieces, features, words).
    pub objects: usize,
    /// Facts of the problem's init (fluents, static facts and cost values).
    pub init: usize,
    /// The goal's conjunctions, one per binding, in the facts language.
    pub goals: Vec<Vec<String>>,
}

/// Why a world or a library has no PDDL form.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PddlError {
    #[error("{0}")]
    Model(String),
    #[error("no schema in the library achieves {0}; learn one from an episode that builds it (robbie learn)")]
    NoSchema(String),
    #[error("no binding: {0}")]
    NoBinding(String),
    #[error("no schema of the library names a generator with by(..): there is nothing to export")]
    NoActions,
    #[error("schema {schema}: {what}")]
    Schema { schema: String, what: String },
    #[error("{name} is not a PDDL name (a letter, then letters, digits, - or _)")]
    Name { name: String },
    #[error("{a} and {b} are one name in PDDL, which ignores case")]
    Clash { a: String, b: String },
    #[error("the goal's {fluent} keeps the open variable(s) {vars} in the abstraction")]
    OpenGoal { fluent: String, vars: String },
    #[error("{0}")]
    Count(String),
}

/// What a parameter or relation position holds, in PDDL types.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Ty {
    /// A piece with a feature the schemata's static conditions name (a hole, a shaft).
    Part,
    Piece,
    Support,
    Feature,
    Word,
}

impl Ty {
    fn of(a: Arg) -> Option<Ty> {
        match a {
            Arg::Piece => Some(Ty::Piece),
            Arg::Support => Some(Ty::Support),
            Arg::Feature => Some(Ty::Feature),
            Arg::Word => Some(Ty::Word),
            _ => None,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Ty::Part => "part",
            Ty::Piece => "piece",
            Ty::Support => "support",
            Ty::Feature => "feature",
            Ty::Word => "word",
        }
    }

    fn is_place(self) -> bool {
        matches!(self, Ty::Part | Ty::Piece | Ty::Support)
    }
}

/// The derived fluent `clear(p)` (nothing rests on p), which the actions keep (see the module
/// doc): its definition is `facts/schemata/causality.robbie`'s, its frame this export's.
const CLEAR: &str = "clear";
/// The derived fluents of the room over a hole (`room(q, h, p, g)`: nothing but p is in the
/// way of p put down on q's hole h by its hole g; `in_way(x, q, h, p, g)`), defined in
/// causality.robbie from the geometry; the export keeps them by the frame below.
const ROOM: &str = "room";
const IN_WAY: &str = "in_way";

/// The static predicate a generator's feature argument needs with its piece.
const FEATURE_OF: &str = "feature-of";
/// Where a piece goes when the generator picks the spot.
const TABLE: &str = "table";

/// A relation's arguments without the step (`None` for a name the table does not have).
fn signature(name: &str) -> Option<(Vec<Arg>, bool)> {
    if name == CLEAR {
        return Some((vec![Arg::Piece], false));
    }
    if name == ROOM {
        return Some((vec![Arg::Piece, Arg::Feature, Arg::Piece, Arg::Feature], false));
    }
    if name == IN_WAY {
        return Some((vec![Arg::Piece, Arg::Piece, Arg::Feature, Arg::Piece, Arg::Feature], false));
    }
    let r = relation(name)?;
    match r.kind {
        RelKind::State => Some((r.args[1..].to_vec(), false)),
        RelKind::Static => Some((r.args.to_vec(), true)),
        _ => None,
    }
}

/// One predicate of the abstraction: the kept positions of a relation and their types.
#[derive(Clone, Debug)]
struct Pred {
    keep: Vec<usize>,
    types: Vec<Ty>,
    is_static: bool,
}

/// A term's functor and arguments.
fn parts(t: &Term) -> Option<(&str, &[Term])> {
    match t {
        Term::Compound(f, a, _) => Some((f.as_str(), a.as_slice())),
        Term::Sym(f, _) => Some((f.as_str(), &[])),
        _ => None,
    }
}

fn atom_term(a: &Atom) -> Term {
    Term::app(a.pred.clone(), a.args.clone())
}

/// `StackAligned` -> `stack-aligned`.
fn kebab(name: &str) -> String {
    let mut out = String::new();
    for (i, c) in name.chars().enumerate() {
        if c.is_uppercase() && i > 0 {
            out.push('-');
        }
        if c == '_' {
            out.push('-');
        } else {
            out.extend(c.to_lowercase());
        }
    }
    out
}

/// A term as a PDDL argument: `?x` stays, a symbol is checked.
fn arg_text(t: &Term) -> Result<String, PddlError> {
    match t {
        Term::Var(v, _) => Ok(format!("?{v}")),
        Term::Sym(s, _) => {
            check_name(s)?;
            Ok(s.clone())
        }
        other => Err(PddlError::Name { name: other.to_string() }),
    }
}

fn check_name(s: &str) -> Result<(), PddlError> {
    let mut cs = s.chars();
    let ok = cs.next().is_some_and(|c| c.is_ascii_alphabetic()) && cs.all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    if ok {
        Ok(())
    } else {
        Err(PddlError::Name { name: s.to_string() })
    }
}

/// The schema's variables in its `by`, `when`, `needs`, `pre` and `pre_not`, in that order.
fn parameters(s: &Schema) -> Vec<String> {
    let mut vs = Vec::new();
    if let Some(b) = &s.by {
        vars_of(b, &mut vs);
    }
    for w in &s.when {
        vars_of(&atom_term(w), &mut vs);
    }
    for t in s.needs.iter().chain(&s.pre).chain(&s.pre_not) {
        vars_of(t, &mut vs);
    }
    let mut seen = BTreeSet::new();
    vs.retain(|v| seen.insert(v.clone()));
    vs
}

/// The abstraction's vocabulary: predicates by relation name.
struct Vocab {
    preds: BTreeMap<String, Pred>,
}

impl Vocab {
    /// Predicates for every relation the task schemata and the goal fluents use.
    fn new(tasks: &[&Schema], goal_fluents: &[Term]) -> Result<Vocab, PddlError> {
        let mut preds: BTreeMap<String, Pred> = BTreeMap::new();
        let mut add = |name: &str| -> Result<(), PddlError> {
            if preds.contains_key(name) {
                return Ok(());
            }
            let (args, is_static) = signature(name).ok_or_else(|| PddlError::Schema { schema: String::from("-"), what: format!("{name} is not a state or static relation") })?;
            let keep: Vec<usize> = (0..args.len()).filter(|&i| Ty::of(args[i]).is_some()).collect();
            // a piece whose feature the next position names is a part
            let types = keep
                .iter()
                .map(|&i| match Ty::of(args[i]) {
                    Some(Ty::Piece) if args.get(i + 1).copied() == Some(Arg::Feature) => Ty::Part,
                    t => t.unwrap_or(Ty::Word),
                })
                .collect();
            preds.insert(name.to_string(), Pred { keep, types, is_static });
            Ok(())
        };
        add(ON)?;
        add(CLEAR)?;
        for s in tasks {
            let used = s.needs.iter().chain(&s.pre).chain(&s.pre_not).chain(&s.effects).cloned().chain(s.when.iter().map(atom_term));
            for t in used {
                if let Some((f, _)) = parts(&t) {
                    add(f).map_err(|e| match e {
                        PddlError::Schema { what, .. } => PddlError::Schema { schema: s.id.0.clone(), what },
                        other => other,
                    })?;
                }
            }
        }
        for t in goal_fluents {
            if let Some((f, _)) = parts(t) {
                add(f)?;
            }
        }
        // a position an effect leaves open (a variable that is no parameter) is dropped
        for s in tasks {
            let params = parameters(s);
            for e in &s.effects {
                let Some((f, args)) = parts(e) else { continue };
                let Some(p) = preds.get_mut(f) else { continue };
                let open: Vec<usize> = args.iter().enumerate().filter(|(_, a)| matches!(a, Term::Var(v, _) if !params.contains(v))).map(|(i, _)| i).collect();
                let (keep, types): (Vec<usize>, Vec<Ty>) = p.keep.iter().zip(&p.types).filter(|(i, _)| !open.contains(i)).map(|(i, t)| (*i, *t)).unzip();
                p.keep = keep;
                p.types = types;
            }
        }
        Ok(Vocab { preds })
    }

    /// A fluent's kept arguments, or `None` when its relation is not in the abstraction.
    fn project<'t>(&self, t: &'t Term) -> Option<(&'t str, Vec<&'t Term>)> {
        let (f, args) = parts(t)?;
        let p = self.preds.get(f)?;
        Some((f, p.keep.iter().filter_map(|&i| args.get(i)).collect()))
    }

    fn text(&self, t: &Term) -> Result<Option<String>, PddlError> {
        let Some((f, args)) = self.project(t) else { return Ok(None) };
        let mut s = format!("({}", kebab(f));
        for a in args {
            s.push(' ');
            s.push_str(&arg_text(a)?);
        }
        s.push(')');
        Ok(Some(s))
    }
}

/// One action, with the static cost values it needs.
struct Action {
    name: String,
    text: String,
    /// Constants the action names, with their types.
    constants: BTreeMap<String, Ty>,
    /// `(name, types)` of its cost function, with a value per grounding.
    cost_fn: Option<(String, Vec<Ty>, Vec<(Vec<String>, usize)>)>,
}

/// Export the library's task schemata and `world`'s start and `goal` (as the schemata
/// retrieved for it, `schemata`, achieve it) as a PDDL domain and problem.
pub fn export(world: &World, name: &str, goal: &Atom, lib: &Library, schemata: &[&Schema]) -> Result<Pddl, PddlError> {
    let model = Model::build(world).map_err(|e| PddlError::Model(e.to_string()))?;
    let emu = Emulator::new(world).map_err(|e| PddlError::Model(e.to_string()))?;
    if schemata.is_empty() {
        return Err(PddlError::NoSchema(goal.pred.clone()));
    }
    // the goal: each binding's pre and effects
    let mut goal_sets: Vec<Vec<Term>> = Vec::new();
    let mut refusals = Vec::new();
    for s in schemata {
        match bindings(s, goal, world, &model, lib) {
            Ok(bs) => {
                for b in bs {
                    let env: HashMap<String, Term> = b.iter().map(|(r, v)| (r.clone(), Term::sym(v.clone()))).collect();
                    let set: Vec<Term> = s.pre.iter().chain(&s.effects).map(|t| substitute(t, &env)).collect();
                    if !goal_sets.contains(&set) {
                        goal_sets.push(set);
                    }
                }
            }
            Err(why) => refusals.push(why),
        }
    }
    if goal_sets.is_empty() {
        return Err(PddlError::NoBinding(refusals.join("; ")));
    }
    let tasks: Vec<&Schema> = lib.schemata().iter().filter(|s| s.by.is_some()).collect();
    if tasks.is_empty() {
        return Err(PddlError::NoActions);
    }
    let all_goal: Vec<Term> = goal_sets.iter().flatten().cloned().collect();
    let vocab = Vocab::new(&tasks, &all_goal)?;

    // the features the schemata's static conditions and the goal name, by piece
    let statics: Vec<Term> = static_facts(world, &model).iter().map(atom_term).collect();
    let when_rels: BTreeSet<&str> = tasks.iter().flat_map(|s| s.when.iter().map(|w| w.pred.as_str())).collect();
    let mut features_of: BTreeMap<String, Vec<String>> = world.piece_ids().map(|id| (world.name(id).to_string(), Vec::new())).collect();
    let named = statics.iter().filter(|t| parts(t).is_some_and(|(f, _)| when_rels.contains(f))).chain(all_goal.iter());
    for t in named {
        let Some((f, args)) = vocab.project(t) else { continue };
        let Some(p) = vocab.preds.get(f) else { continue };
        for j in 1..p.types.len() {
            if let (Ty::Feature, Ty::Part, Some(Term::Sym(piece, _)), Some(Term::Sym(feat, _))) = (p.types[j], p.types[j - 1], args.get(j - 1), args.get(j)) {
                if let Some(fs) = features_of.get_mut(piece) {
                    if !fs.contains(feat) {
                        fs.push(feat.clone());
                    }
                }
            }
        }
    }
    let feature_names: BTreeSet<String> = features_of.values().flatten().cloned().collect();

    let actions: Vec<Action> = tasks.iter().map(|s| action(s, lib, &vocab, &emu, &features_of)).collect::<Result<_, _>>()?;

    // ---- the domain ----
    let mut constants: BTreeMap<String, Ty> = BTreeMap::new();
    for a in &actions {
        constants.extend(a.constants.iter().map(|(k, v)| (k.clone(), *v)));
    }
    let mut d = String::new();
    let _ = writeln!(d, "; The task schemata of robbie's library that a generator carries out (by(..)), as written by `robbie export pddl`.");
    let _ = writeln!(d, "; Action costs are gripper commands (MoveTo, Close, Open, Translate, Rotate).");
    let _ = writeln!(d, "(define (domain robbie)");
    let _ = writeln!(d, "  (:requirements :typing :negative-preconditions :disjunctive-preconditions :equality :existential-preconditions :universal-preconditions :conditional-effects :action-costs)");
    let _ = writeln!(d, "  (:types part - piece piece - support support feature word - object)");
    if !constants.is_empty() {
        let _ = writeln!(d, "  (:constants {})", typed_list(constants.iter().map(|(k, t)| (k.clone(), *t))));
    }
    let _ = writeln!(d, "  (:predicates");
    for (name, p) in &vocab.preds {
        let args: Vec<String> = p.types.iter().enumerate().map(|(i, t)| format!("?x{} - {}", i + 1, t.name())).collect();
        let _ = writeln!(d, "    ({}{}{})", kebab(name), if args.is_empty() { "" } else { " " }, args.join(" "));
    }
    let _ = writeln!(d, "    ({FEATURE_OF} ?p - piece ?f - feature))");
    let _ = writeln!(d, "  (:functions (total-cost) - number");
    for a in &actions {
        if let Some((f, tys, _)) = &a.cost_fn {
            let args: Vec<String> = tys.iter().enumerate().map(|(i, t)| format!("?x{} - {}", i + 1, t.name())).collect();
            let _ = writeln!(d, "    ({f} {}) - number", args.join(" "));
        }
    }
    let _ = writeln!(d, "  )");
    for a in &actions {
        d.push('\n');
        d.push_str(&a.text);
    }
    let _ = writeln!(d, ")");

    // ---- the problem ----
    let start: Vec<Term> = Fluents::new(lib, world, &model).of(&emu);
    let mut objects: BTreeMap<String, Ty> = BTreeMap::new();
    for (piece, fs) in &features_of {
        objects.insert(piece.clone(), if fs.is_empty() { Ty::Piece } else { Ty::Part });
    }
    for fs in features_of.values() {
        for f in fs {
            objects.entry(f.clone()).or_insert(Ty::Feature);
        }
    }
    let mut init: BTreeSet<String> = BTreeSet::new();
    for t in start.iter().chain(statics.iter()) {
        let Some((f, args)) = parts(t) else { continue };
        let Some(p) = vocab.preds.get(f) else { continue };
        let (_, kept) = vocab.project(t).unwrap_or((f, Vec::new()));
        if kept.len() != p.keep.len() || args.len() < p.keep.len() {
            continue;
        }
        // a fact about a feature no condition names, or a part position holding a plain piece
        let outside = kept.iter().zip(&p.types).any(|(a, ty)| match (a, ty) {
            (Term::Sym(x, _), Ty::Feature) => !feature_names.contains(x),
            (Term::Sym(x, _), Ty::Part) => features_of.get(x).is_none_or(|fs| fs.is_empty()),
            _ => false,
        });
        if outside {
            continue;
        }
        for (a, ty) in kept.iter().zip(&p.types) {
            if let Term::Sym(s, _) = a {
                objects.entry(s.clone()).or_insert(*ty);
            }
        }
        if let Some(text) = vocab.text(t)? {
            init.insert(text);
        }
    }
    for (p, fs) in &features_of {
        for f in fs {
            init.insert(format!("({FEATURE_OF} {p} {f})"));
        }
    }
    for a in &actions {
        if let Some((f, _, values)) = &a.cost_fn {
            for (args, v) in values {
                init.insert(format!("(= ({f} {}) {v})", args.join(" ")));
            }
        }
    }
    for c in constants.keys() {
        objects.remove(c);
    }
    let mut names: BTreeMap<String, String> = BTreeMap::new();
    for n in objects.keys().chain(constants.keys()) {
        check_name(n)?;
        if let Some(prev) = names.insert(n.to_lowercase(), n.clone()) {
            return Err(PddlError::Clash { a: prev, b: n.clone() });
        }
    }
    let mut goals_text: Vec<Vec<String>> = Vec::new();
    let mut conj: Vec<String> = Vec::new();
    for set in &goal_sets {
        let mut parts_text = Vec::new();
        let mut facts = Vec::new();
        for t in set {
            let Some((_, kept)) = vocab.project(t) else { continue };
            let mut open = Vec::new();
            for k in kept {
                vars_of(k, &mut open);
            }
            if !open.is_empty() {
                return Err(PddlError::OpenGoal { fluent: t.to_string(), vars: open.join(", ") });
            }
            if let Some(text) = vocab.text(t)? {
                if !parts_text.contains(&text) {
                    parts_text.push(text);
                    facts.push(t.to_string());
                }
            }
        }
        conj.push(format!("(and {})", parts_text.join(" ")));
        goals_text.push(facts);
    }
    let goal_text = if conj.len() == 1 { conj.remove(0) } else { format!("(or {})", conj.join(" ")) };
    let mut p = String::new();
    let _ = writeln!(p, "; {name}'s start and goal {goal}, as written by `robbie export pddl`.");
    let pname = {
        let mut s: String = name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '-' }).collect();
        if !s.starts_with(|c: char| c.is_ascii_alphabetic()) {
            s.insert(0, 'w');
        }
        s
    };
    let _ = writeln!(p, "(define (problem {pname}) (:domain robbie)");
    let _ = writeln!(p, "  (:objects {})", typed_list(objects.iter().map(|(k, t)| (k.clone(), *t))));
    let _ = writeln!(p, "  (:init");
    for i in &init {
        let _ = writeln!(p, "    {i}");
    }
    let _ = writeln!(p, "    (= (total-cost) 0))");
    let _ = writeln!(p, "  (:goal {goal_text})");
    let _ = writeln!(p, "  (:metric minimize (total-cost)))");
    Ok(Pddl {
        domain: d,
        problem: p,
        actions: actions.iter().zip(&tasks).map(|(a, s)| (s.id.0.clone(), a.name.clone())).collect(),
        objects: objects.len(),
        init: init.len() + 1,
        goals: goals_text,
    })
}

/// `a b - piece c - feature`, grouped by type in the order given.
fn typed_list(items: impl Iterator<Item = (String, Ty)>) -> String {
    let mut by: BTreeMap<Ty, Vec<String>> = BTreeMap::new();
    for (k, t) in items {
        by.entry(t).or_default().push(k);
    }
    by.iter().map(|(t, ks)| format!("{} - {}", ks.join(" "), t.name())).collect::<Vec<_>>().join(" ")
}

/// The PDDL action of task schema `s` (which has a `by(..)`).
fn action(s: &Schema, lib: &Library, vocab: &Vocab, emu: &Emulator, features_of: &BTreeMap<String, Vec<String>>) -> Result<Action, PddlError> {
    let err = |what: String| PddlError::Schema { schema: s.id.0.clone(), what };
    let by = s.by.as_ref().ok_or_else(|| err("no by(..)".into()))?;
    let (gen, gargs) = parts(by).ok_or_else(|| err(format!("by({by}) is not a generator call")))?;
    let (_, kinds) = GENERATORS.iter().find(|g| g.0 == gen).ok_or_else(|| err(format!("no generator {gen}")))?;
    if kinds.len() != gargs.len() {
        return Err(err(format!("{gen} takes {} argument(s), given {}", kinds.len(), gargs.len())));
    }
    let params = parameters(s);
    let var = |t: &Term| match t {
        Term::Var(v, _) => Some(v.clone()),
        _ => None,
    };
    // parameter types, from every use
    let mut uses: BTreeMap<String, BTreeSet<Ty>> = BTreeMap::new();
    for (a, k) in gargs.iter().zip(kinds.iter()) {
        if let Some(v) = var(a) {
            uses.entry(v).or_default().insert(if *k == GenArg::Piece { Ty::Piece } else { Ty::Feature });
        }
    }
    let conds: Vec<Term> = s.needs.iter().chain(&s.pre).chain(&s.pre_not).chain(&s.effects).cloned().chain(s.when.iter().map(atom_term)).collect();
    for t in &conds {
        let Some((f, args)) = parts(t) else { continue };
        let Some(p) = vocab.preds.get(f) else { continue };
        for (&i, ty) in p.keep.iter().zip(&p.types) {
            if let Some(v) = args.get(i).and_then(var) {
                uses.entry(v).or_default().insert(*ty);
            }
        }
    }
    let mut types: BTreeMap<String, Ty> = BTreeMap::new();
    for v in &params {
        let u = uses.get(v).cloned().unwrap_or_default();
        let ty = if u.contains(&Ty::Feature) || u.contains(&Ty::Word) {
            if u.iter().any(|t| t.is_place()) || (u.contains(&Ty::Feature) && u.contains(&Ty::Word)) {
                return Err(err(format!("?{v} is used both as {}", u.iter().map(|t| t.name()).collect::<Vec<_>>().join(" and "))));
            }
            if u.contains(&Ty::Feature) {
                Ty::Feature
            } else {
                Ty::Word
            }
        } else if u.contains(&Ty::Part) {
            Ty::Part
        } else if u.contains(&Ty::Piece) {
            Ty::Piece
        } else {
            Ty::Support
        };
        types.insert(v.clone(), ty);
    }
    let mut constants: BTreeMap<String, Ty> = BTreeMap::new();
    let mut note_constants = |t: &Term| {
        if let Some((f, args)) = parts(t) {
            if let Some(p) = vocab.preds.get(f) {
                for (&i, ty) in p.keep.iter().zip(&p.types) {
                    if let Some(Term::Sym(c, _)) = args.get(i) {
                        constants.insert(c.clone(), *ty);
                    }
                }
            }
        }
    };
    // precondition
    let mut pre: Vec<String> = Vec::new();
    for t in s.when.iter().map(atom_term).chain(s.needs.iter().cloned()).chain(s.pre.iter().cloned()) {
        note_constants(&t);
        if let Some(x) = vocab.text(&t)? {
            if !pre.contains(&x) {
                pre.push(x);
            }
        }
    }
    for t in &s.pre_not {
        note_constants(t);
        if let Some(x) = vocab.text(t)? {
            pre.push(format!("(not {x})"));
        }
    }
    let mut piece_arg: Option<&Term> = None;
    for (a, k) in gargs.iter().zip(kinds.iter()) {
        match k {
            GenArg::Piece => piece_arg = Some(a),
            GenArg::Feature => {
                if let Some(p) = piece_arg {
                    pre.push(format!("({FEATURE_OF} {} {})", arg_text(p)?, arg_text(a)?));
                }
            }
        }
    }
    let pieces: Vec<&String> = params.iter().filter(|v| types.get(*v).is_some_and(|t| t.is_place())).collect();
    for (i, a) in pieces.iter().enumerate() {
        for b in &pieces[i + 1..] {
            pre.push(format!("(not (= ?{a} ?{b}))"));
        }
    }
    // effect
    let mut eff: Vec<String> = Vec::new();
    let moved = match (kinds.first(), gargs.first().and_then(var)) {
        (Some(GenArg::Piece), Some(m)) => Some(m),
        _ => None,
    };
    let derived = [CLEAR, ROOM, IN_WAY];
    let effects: Vec<&Term> = s.effects.iter().filter(|t| parts(t).is_some_and(|(f, _)| !derived.contains(&f))).collect();
    if let Some(m) = &moved {
        for (name, p) in &vocab.preds {
            if p.is_static || derived.contains(&name.as_str()) {
                continue;
            }
            let places: Vec<usize> = (0..p.types.len()).filter(|&j| p.types[j].is_place()).collect();
            let sets_own = effects.iter().any(|t| parts(t).is_some_and(|(f, a)| f == name && places.iter().any(|&j| p.keep.get(j).and_then(|&i| a.get(i)).and_then(var).as_deref() == Some(m.as_str()))));
            if places.len() == 1 && !sets_own {
                continue;
            }
            for &j in &places {
                // nothing rests on a piece the action needs clear
                if name == ON && j > 0 && pre.contains(&format!("({} ?{m})", kebab(CLEAR))) {
                    continue;
                }
                let mut vs = Vec::new();
                let mut args = Vec::new();
                for (k, ty) in p.types.iter().enumerate() {
                    if k == j {
                        args.push(format!("?{m}"));
                    } else {
                        let v = format!("?o{}", k + 1);
                        vs.push(format!("{v} - {}", ty.name()));
                        args.push(v);
                    }
                }
                let atom = format!("({} {})", kebab(name), args.join(" "));
                if vs.is_empty() {
                    eff.push(format!("(not {atom})"));
                } else {
                    eff.push(format!("(forall ({}) (not {atom}))", vs.join(" ")));
                }
            }
        }
    }
    for t in &effects {
        note_constants(t);
        if let Some(x) = vocab.text(t)? {
            if !eff.contains(&x) {
                eff.push(x);
            }
        }
    }
    if let Some(m) = &moved {
        // clear(p) holds when no piece is on p: the piece it leaves, unless it stays there
        let (on, clear) = (kebab(ON), kebab(CLEAR));
        eff.push(format!("(forall (?o - piece) (when ({on} ?{m} ?o) ({clear} ?o)))"));
        let given = effects.iter().find_map(|t| match parts(t) {
            Some((f, [Term::Var(x, _), to])) if f == ON && x == m => Some(to.clone()),
            _ => None,
        });
        let support = match given {
            Some(t) => t,
            None => {
                let t = support_of(s, lib, m, &params, vocab, &effects, &types);
                if let Term::Sym(c, _) = &t {
                    constants.insert(c.clone(), Ty::Support);
                }
                eff.push(format!("({on} ?{m} {})", arg_text(&t)?));
                t
            }
        };
        // and the piece it goes onto is not clear
        if let Term::Var(q, _) = &support {
            if types.get(q).is_some_and(|t| t.is_place() && *t != Ty::Support) {
                eff.push(format!("(not ({clear} ?{q}))"));
            }
        }
        // the room over a hole: where the piece was it is in nobody's way any more (taken, as
        // for clear, to have been the only piece in the way there); put down with a hole on
        // the axis of a hole of the piece below (its effects' coaxial), it is in the way of
        // every other piece over that hole. Whether it is also in the way over the other
        // holes of that piece is geometry the abstraction does not have: taken not to be (it
        // is not where the holes are a wheel's width apart), nor is a piece put down on
        // another's top (Stack) taken to be in any hole's way.
        if vocab.preds.contains_key(ROOM) && vocab.preds.contains_key(IN_WAY) {
            let (room, way) = (kebab(ROOM), kebab(IN_WAY));
            eff.push(format!(
                "(forall (?o1 - part ?o2 - feature ?o3 - part ?o4 - feature) (when ({way} ?{m} ?o1 ?o2 ?o3 ?o4) (and (not ({way} ?{m} ?o1 ?o2 ?o3 ?o4)) ({room} ?o1 ?o2 ?o3 ?o4))))"
            ));
            let over = effects.iter().find_map(|t| match parts(t) {
                Some((f, [Term::Var(x, _), _, Term::Var(q, _), Term::Var(h, _)])) if f == COAXIAL && x == m && matches!(&support, Term::Var(sq, _) if sq == q) => Some((q.clone(), h.clone())),
                _ => None,
            });
            if let Some((q, h)) = over {
                eff.push(format!("(forall (?o3 - part ?o4 - feature) (when (not (= ?o3 ?{m})) (and (not ({room} ?{q} ?{h} ?o3 ?o4)) ({way} ?{m} ?{q} ?{h} ?o3 ?o4))))"));
            }
        }
    }
    // cost
    let counted = count_args(gen).map_err(|e| err(e.to_string()))?;
    let cargs: Vec<&Term> = counted.iter().filter_map(|&i| gargs.get(i)).collect();
    let mut values: Vec<(Vec<String>, usize)> = Vec::new();
    let mut groundings: Vec<Vec<String>> = vec![Vec::new()];
    for &i in &counted {
        let mut next = Vec::new();
        for g in &groundings {
            if kinds[i] == GenArg::Piece {
                next.extend(features_of.keys().map(|p| [g.clone(), vec![p.clone()]].concat()));
            } else {
                let owner = g.first().cloned().unwrap_or_default();
                next.extend(features_of.get(&owner).into_iter().flatten().map(|f| [g.clone(), vec![f.clone()]].concat()));
            }
        }
        groundings = next;
    }
    for g in groundings {
        let mut full: Vec<&str> = vec![""; gargs.len()];
        for (&i, v) in counted.iter().zip(&g) {
            full[i] = v.as_str();
        }
        let n = command_count(emu, gen, &full).map_err(|e| PddlError::Count(format!("{}: {e}", s.id)))?;
        values.push((g, n));
    }
    let name = kebab(&s.id.0);
    let distinct: BTreeSet<usize> = values.iter().map(|v| v.1).collect();
    let mut cost_fn = None;
    let cost = if distinct.len() <= 1 {
        format!("(increase (total-cost) {})", distinct.iter().next().copied().unwrap_or(0))
    } else {
        let f = format!("cost-{name}");
        let args: Vec<String> = cargs.iter().map(|a| arg_text(a)).collect::<Result<_, _>>()?;
        let tys: Vec<Ty> = counted.iter().map(|&i| if kinds[i] == GenArg::Piece { Ty::Piece } else { Ty::Feature }).collect();
        let text = format!("(increase (total-cost) ({f} {}))", args.join(" "));
        cost_fn = Some((f, tys, values));
        text
    };
    eff.push(cost);
    let mut text = String::new();
    let _ = writeln!(text, "  ; {}: {} (generator {gen})", s.id, s.doc);
    let _ = writeln!(text, "  (:action {name}");
    let _ = writeln!(text, "    :parameters ({})", params.iter().map(|v| format!("?{v} - {}", types[v].name())).collect::<Vec<_>>().join(" "));
    let _ = writeln!(text, "    :precondition (and {})", pre.join(" "));
    let _ = writeln!(text, "    :effect (and {}))", eff.join(" "));
    Ok(Action { name, text, constants, cost_fn })
}

/// Where the moved piece `m` rests after schema `s`, when its effects do not say: the support
/// its last step puts it on (a parameter or a constant), else the first piece its effects
/// relate it to, else the table.
fn support_of(s: &Schema, lib: &Library, m: &str, params: &[String], vocab: &Vocab, effects: &[&Term], types: &BTreeMap<String, Ty>) -> Term {
    for step in s.steps.iter().rev() {
        let Some(sub) = lib.schema(&step.pred) else { continue };
        let env: HashMap<String, Term> = sub.roles.iter().cloned().zip(step.args.iter().cloned()).collect();
        let rest = sub.effects.iter().map(|e| substitute(e, &env)).find(|e| parts(e).is_some_and(|(f, a)| f == ON && matches!(a.first(), Some(Term::Var(v, _)) if v == m)));
        if let Some(e) = rest {
            match parts(&e).and_then(|(_, a)| a.get(1).cloned()) {
                Some(Term::Var(v, sp)) if params.contains(&v) => return Term::Var(v, sp),
                Some(t @ Term::Sym(..)) => return t,
                _ => {}
            }
            break;
        }
    }
    for t in effects {
        let Some((f, args)) = vocab.project(t) else { continue };
        let Some(p) = vocab.preds.get(f) else { continue };
        let places: Vec<&Term> = args.iter().zip(&p.types).filter(|(_, ty)| ty.is_place()).map(|(a, _)| *a).collect();
        if places.iter().any(|a| matches!(a, Term::Var(v, _) if v == m)) {
            if let Some(other) = places.iter().find(|a| matches!(a, Term::Var(v, _) if v != m && types.get(v).is_some_and(|t| t.is_place()))) {
                return (*other).clone();
            }
        }
    }
    Term::sym(TABLE)
}
