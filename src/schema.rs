//! Schemata as data: reads `schema NAME { ... }` blocks into [`Schema`] values and compiles each into its recognition rules.
//!
//! A task schema's instance is the atom `NAME(start, end, roles...)`: the commands
//! `start..=end` it covers, and its role bindings. A joint schema's instance is
//! `NAME(t, roles...)`: the joint holds after command t (0: in the initial state). A schema gives its recognition rule either
//! directly (a rule whose head is `NAME(..)`) or declaratively, by `steps`, `pre`, `pre_not`,
//! `effect` and `when`, which [`Schema::recognition_rules`] compiles:
//!
//! ```text
//! NAME(?s0, ?e_n, roles) :- S1(?s0, ?e1, ..), S2(?s2, ?e2, ..), ?s2 = ?e1 + 1, ...,
//!                          ?b = ?s0 - 1, fl(?b, PRE)..., not fl(?b, PRE_NOT)...,
//!                          fl(?e_n, EFFECT)..., WHEN...
//! ```

use crate::knowledge::Doc;
use crate::lang::ast::{ArithOp, Atom, Block, Clause, ClauseKind, CmpOp, Item, Literal, Span, Term};
use crate::lang::term::term_atom;
use crate::lang::LangError;
use std::collections::BTreeSet;

/// Typed handle of a schema: its name.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
pub struct SchemaId(pub String);

impl std::fmt::Display for SchemaId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// Task schemata cover commands; joint schemata hold after a command.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum SchemaKind {
    Task,
    Joint,
}

/// One schema of the library.
#[derive(Clone, Debug, PartialEq)]
pub struct Schema {
    pub id: SchemaId,
    pub kind: SchemaKind,
    pub doc: String,
    /// Role variable names, in order.
    pub roles: Vec<String>,
    /// Command kinds or schema names whose instances suggest this schema.
    pub suggested_by: Vec<String>,
    pub steps: Vec<Atom>,
    pub pre: Vec<Term>,
    pub pre_not: Vec<Term>,
    pub effects: Vec<Term>,
    pub when: Vec<Atom>,
    /// Joint schemata: `transform(from(?a, ?f), to(?b, ?g), given(F, ...))`: the hooks, found
    /// by matching the fluents `F` against what the instance (and its parts) used.
    pub transform: Option<(Term, Term, Vec<Term>)>,
    /// Joint schemata: `offset(tz, ...)`: variables fixed at their observed value (the others
    /// that are not free must be zero).
    pub offsets: Vec<String>,
    /// Joint schemata: `bounds(VAR, travel(?q, ?h, ?p, ?s, ?lo, ?lk, ?hi, ?hk))`: a free
    /// variable's range from a travel fluent.
    pub bounds: Vec<(String, Term)>,
    /// Rules given directly in the block (heads named after the schema).
    pub rules: Vec<Clause>,
    /// `applicable(roles) :- constraints.`: the conditions on the pieces under which the
    /// schema is causally correct (learned schemata); part of its recognition.
    pub applicable: Vec<Clause>,
    /// `learned_from(EPISODE)`: the episode a learned schema was generalized from.
    pub learned_from: Option<String>,
    /// `replaced(STEP, PART, [COMMANDS], BY, "why")`: training commands of a learned schema's
    /// step that it does without, `BY` one `move_to` or `nothing` (provenance, as
    /// `learned_from`; `src/learn.rs` checks them by replaying the training before it writes them).
    pub replaced: Vec<Replacement>,
    /// `achieves(GOAL)`: the goal concept a learned schema builds, as a term.
    pub achieves: Option<Term>,
    /// `subgoal(K, FLUENT, HOW)`: the K-th fluent to make true before the steps, if it does not
    /// hold, and the schema instance that achieved it when learned.
    pub subgoals: Vec<(u32, Term, Term)>,
    /// `by(GEN(?a, ..))`: the geometric generator that carries the schema out when the
    /// planner expands it (planning only; the explanation recognises it by its steps).
    pub by: Option<Term>,
    /// `needs(F)`: fluents the generator needs before it runs, made true first as subgoals
    /// (planning only).
    pub needs: Vec<Term>,
    /// `concept(?role, ABSOLUTE, RELATIONAL)` (or `concept(?role, ABSOLUTE)`): the object
    /// concepts a learned schema gives a role, each defined in the block (`src/concepts.rs`).
    pub concept_roles: Vec<ConceptRole>,
    /// The concept definitions of the block (`Name(?r, ..) := ...`), knowledge like any other.
    pub concepts: Vec<Clause>,
    /// The block as written.
    pub block: Block,
}

/// A `replaced(..)` declaration of a learned schema.
#[derive(Clone, Debug, PartialEq)]
pub struct Replacement {
    /// The step or subgoal achiever (`MoveAside(?x1, ?c, ?x2)`).
    pub step: Term,
    /// The schema whose training commands they were (`Carry`).
    pub part: String,
    /// The training command numbers.
    pub commands: Vec<u32>,
    /// `move_to` or `nothing`.
    pub by: String,
    pub why: String,
}

/// A role's object concepts: what it must be alone, and relative to the other roles.
#[derive(Clone, Debug, PartialEq)]
pub struct ConceptRole {
    /// The role variable (without `?`).
    pub role: String,
    pub absolute: String,
    pub relational: Option<String>,
}

const DECLS: &[&str] = &[
    "doc", "kind", "roles", "suggested_by", "steps", "pre", "pre_not", "effect", "when", "transform", "offset", "bounds", "learned_from",
    "replaced", "achieves", "subgoal", "by", "needs", "concept",
];

impl Schema {
    /// Read a `schema NAME { ... }` block of `doc`.
    pub fn read(doc: &Doc, b: &Block) -> Result<Schema, LangError> {
        let err = |span: Span, msg: String| doc.error(span, msg);
        let mut s = Schema {
            id: SchemaId(b.name.clone()),
            kind: SchemaKind::Task,
            doc: String::new(),
            roles: Vec::new(),
            suggested_by: Vec::new(),
            steps: Vec::new(),
            pre: Vec::new(),
            pre_not: Vec::new(),
            effects: Vec::new(),
            when: Vec::new(),
            transform: None,
            offsets: Vec::new(),
            bounds: Vec::new(),
            rules: Vec::new(),
            applicable: Vec::new(),
            learned_from: None,
            replaced: Vec::new(),
            achieves: None,
            subgoals: Vec::new(),
            by: None,
            needs: Vec::new(),
            concept_roles: Vec::new(),
            concepts: Vec::new(),
            block: b.clone(),
        };
        for item in &b.items {
            let c = match item {
                Item::Clause(c) => c,
                Item::Query(q) => return Err(err(q.span, "a query does not belong in a schema".into())),
                Item::Block(inner) => return Err(err(inner.span, "blocks do not nest inside a schema".into())),
            };
            if c.kind == ClauseKind::Definition {
                s.concepts.push(c.clone());
                continue;
            }
            if c.kind != ClauseKind::Fact {
                if c.head.pred == "applicable" {
                    s.applicable.push(c.clone());
                    continue;
                }
                if c.head.pred != b.name {
                    return Err(err(c.head.span, format!("a rule in schema {} must define `{}(..)`, not `{}`", b.name, b.name, c.head.pred)));
                }
                s.rules.push(c.clone());
                continue;
            }
            s.declare(doc, c)?;
        }
        let saw_roles = b.items.iter().any(|i| matches!(i, Item::Clause(c) if c.kind == ClauseKind::Fact && c.head.pred == "roles"));
        if !saw_roles {
            return Err(err(b.span, format!("schema {} declares no roles(..)", b.name)));
        }
        if s.suggested_by.is_empty() {
            return Err(err(b.span, format!("schema {} has no suggested_by(..): nothing would ever suggest it", b.name)));
        }
        if s.rules.is_empty() && s.steps.is_empty() {
            return Err(err(b.span, format!("schema {} has neither steps(..) nor a recognition rule", b.name)));
        }
        s.check_concepts(doc)?;
        if s.kind == SchemaKind::Joint && !s.steps.is_empty() {
            return Err(err(b.span, format!("joint schema {} is recognised by a rule, not by steps", b.name)));
        }
        Ok(s)
    }

    /// Take in one declaration (a fact of the block: `roles(..)`, `steps(..)`, ...).
    fn declare(&mut self, doc: &Doc, c: &Clause) -> Result<(), LangError> {
        let err = |span: Span, msg: String| doc.error(span, msg);
        let s = self;
        let name = &s.id.0;
        let args = &c.head.args;
        match c.head.pred.as_str() {
            "doc" => match args.as_slice() {
                [Term::Str(text, _)] => s.doc = text.clone(),
                _ => return Err(err(c.head.span, "expected doc(\"text\")".into())),
            },
            "kind" => match args.as_slice() {
                [Term::Sym(k, _)] if k == "task" => s.kind = SchemaKind::Task,
                [Term::Sym(k, _)] if k == "joint" => s.kind = SchemaKind::Joint,
                _ => return Err(err(c.head.span, "expected kind(task) or kind(joint)".into())),
            },
            "roles" => {
                                for a in args {
                    match a {
                        Term::Var(v, _) => s.roles.push(v.clone()),
                        other => return Err(err(other.span(), format!("expected a role variable such as ?p, found {}", other.describe()))),
                    }
                }
            }
            "suggested_by" => {
                for a in args {
                    match a {
                        Term::Sym(k, _) => s.suggested_by.push(k.clone()),
                        other => return Err(err(other.span(), format!("expected a command kind or schema name, found {}", other.describe()))),
                    }
                }
            }
            "steps" => {
                for a in args {
                    s.steps.push(term_atom(a).ok_or_else(|| err(a.span(), format!("expected a step such as PickUp(?p), found {}", a.describe())))?);
                }
            }
            "pre" => s.pre.extend(args.iter().cloned()),
            "concept" => match args.as_slice() {
                [Term::Var(r, _), Term::Sym(a, _)] => s.concept_roles.push(ConceptRole { role: r.clone(), absolute: a.clone(), relational: None }),
                [Term::Var(r, _), Term::Sym(a, _), Term::Sym(rel, _)] => {
                    s.concept_roles.push(ConceptRole { role: r.clone(), absolute: a.clone(), relational: Some(rel.clone()) })
                }
                _ => return Err(err(c.head.span, "expected concept(?ROLE, ABSOLUTE) or concept(?ROLE, ABSOLUTE, RELATIONAL)".into())),
            },
            "needs" => s.needs.extend(args.iter().cloned()),
            "by" => match args.as_slice() {
                [g @ Term::Compound(..)] | [g @ Term::Sym(..)] => s.by = Some(g.clone()),
                _ => return Err(err(c.head.span, "expected by(GENERATOR(?a, ...))".into())),
            },
            "pre_not" => s.pre_not.extend(args.iter().cloned()),
            "effect" => s.effects.extend(args.iter().cloned()),
            "when" => {
                for a in args {
                    s.when.push(term_atom(a).ok_or_else(|| err(a.span(), format!("expected a condition such as hole(?p, ?h), found {}", a.describe())))?);
                }
            }
            "learned_from" => match args.as_slice() {
                [Term::Sym(e, _)] => s.learned_from = Some(e.clone()),
                _ => return Err(err(c.head.span, "expected learned_from(EPISODE)".into())),
            },
            "achieves" => match args.as_slice() {
                [g @ Term::Compound(..)] | [g @ Term::Sym(..)] => s.achieves = Some(g.clone()),
                _ => return Err(err(c.head.span, "expected achieves(Concept(?a, ...))".into())),
            },
            "subgoal" => match args.as_slice() {
                [Term::Num(k, _), f, how] if *k >= 1.0 && k.fract() == 0.0 => s.subgoals.push((*k as u32, f.clone(), how.clone())),
                _ => return Err(err(c.head.span, "expected subgoal(N, FLUENT, SCHEMA(..))".into())),
            },
            "transform" => match args.as_slice() {
                [from @ Term::Compound(f, fa, _), to @ Term::Compound(t, ta, _), Term::Compound(g, given, _)]
                    if f == "from" && t == "to" && g == "given" && fa.len() == 2 && ta.len() == 2 =>
                {
                    s.transform = Some((from.clone(), to.clone(), given.clone()))
                }
                _ => return Err(err(c.head.span, "expected transform(from(?piece, ?feature), to(?piece, ?feature), given(FLUENT, ...))".into())),
            },
            "offset" => {
                for a in args {
                    match a {
                        Term::Sym(v, _) if ["tx", "ty", "tz", "rx", "ry", "rz"].contains(&v.as_str()) => s.offsets.push(v.clone()),
                        other => return Err(err(other.span(), format!("expected a joint variable tx, ty, tz, rx, ry or rz, found `{other}`"))),
                    }
                }
            }
            "replaced" => match args.as_slice() {
                [step, Term::Sym(part, _), Term::List(cs, _), Term::Sym(by, _), Term::Str(why, _)]
                    if matches!(step, Term::Compound(..) | Term::Sym(..))
                        && (by == "move_to" || by == "nothing") && cs.iter().all(|c| matches!(c, Term::Num(x, _) if *x >= 1.0 && x.fract() == 0.0)) =>
                {
                    let commands = cs.iter().filter_map(|c| if let Term::Num(x, _) = c { Some(*x as u32) } else { None }).collect();
                    s.replaced.push(Replacement { step: step.clone(), part: part.clone(), commands, by: by.clone(), why: why.clone() })
                }
                _ => return Err(err(c.head.span, "expected replaced(STEP(..), PART, [COMMAND, ..], move_to or nothing, \"why\")".into())),
            },
            "bounds" => match args.as_slice() {
                [Term::Sym(v, _), pat @ Term::Compound(f, fa, _)] if f == "travel" && fa.len() == 8 => s.bounds.push((v.clone(), pat.clone())),
                _ => return Err(err(c.head.span, "expected bounds(VARIABLE, travel(?q, ?h, ?p, ?s, ?lo, ?lo_kind, ?hi, ?hi_kind))".into())),
            },
            other => {
                return Err(err(
                    c.head.span,
                    format!("unknown schema declaration `{other}`; expected one of {}, or a rule defining {}(..)", DECLS.join(", "), name),
                ))
            }
        }
        Ok(())
    }

    /// Every `concept(..)` names a role of the schema and concepts the block defines with that
    /// role as their first argument; every definition in the block is some role's concept.
    fn check_concepts(&self, doc: &Doc) -> Result<(), LangError> {
        let span_of = |name: &str| {
            self.block.items.iter().find_map(|i| match i {
                Item::Clause(c) if c.head.pred == "concept" && c.head.args.iter().any(|a| matches!(a, Term::Sym(n, _) if n == name)) => Some(c.head.span),
                _ => None,
            })
        };
        for cr in &self.concept_roles {
            let span = span_of(&cr.absolute).unwrap_or(self.block.span);
            if !self.roles.contains(&cr.role) {
                return Err(doc.error(span, format!("concept(?{}, ..) in schema {}: ?{} is not one of its roles", cr.role, self.id, cr.role)));
            }
            for name in std::iter::once(&cr.absolute).chain(cr.relational.iter()) {
                let def = self.concepts.iter().find(|d| d.head.pred == *name);
                match def.and_then(|d| d.head.args.first()) {
                    Some(Term::Var(v, _)) if *v == cr.role => {}
                    Some(_) => return Err(doc.error(span, format!("concept {name} of schema {} must have the role ?{} as its first argument", self.id, cr.role))),
                    None => return Err(doc.error(span, format!("concept(?{}, ..) in schema {} names {name}, which the block does not define (`{name}(?{}, ..) := ...`)", cr.role, self.id, cr.role))),
                }
            }
        }
        for d in &self.concepts {
            let named = self.concept_roles.iter().any(|cr| cr.absolute == d.head.pred || cr.relational.as_deref() == Some(d.head.pred.as_str()));
            if !named {
                return Err(doc.error(d.head.span, format!("definition {} in schema {} is no role's concept: declare it with concept(?ROLE, {}, ..)", d.head.pred, self.id, d.head.pred)));
            }
        }
        Ok(())
    }

    /// The concepts of `role` (without `?`), if the schema has any.
    pub fn concept_of(&self, role: &str) -> Option<&ConceptRole> {
        self.concept_roles.iter().find(|c| c.role == role)
    }

    /// The goal concept a learned schema achieves (`Concept`).
    pub fn goal_concept(&self) -> Option<String> {
        match self.achieves.as_ref()? {
            Term::Compound(f, _, _) | Term::Sym(f, _) => Some(f.clone()),
            _ => None,
        }
    }

    /// The instance atom's arity: start and end for tasks, the time for joints, then the roles.
    pub fn arity(&self) -> usize {
        self.roles.len() + self.time_args()
    }

    /// How many time arguments open an instance: start and end (tasks), the time (joints).
    pub fn time_args(&self) -> usize {
        match self.kind {
            SchemaKind::Task => 2,
            SchemaKind::Joint => 1,
        }
    }

    /// The rules that recognise instances of this schema.
    pub fn recognition_rules(&self) -> Vec<Clause> {
        let mut out = self.recognition_rules_inner();
        if !self.applicable.is_empty() {
            let pred = self.applicable_pred();
            let head_args: Vec<Term> = self.applicable[0].head.args.clone();
            for r in &mut out {
                r.body.push(Literal::Pos(Atom::new(pred.clone(), head_args.clone())));
            }
            for a in &self.applicable {
                let mut c = a.clone();
                c.head.pred = pred.clone();
                out.push(c);
            }
        }
        out
    }

    /// The relation the `applicable` rules define, `NAME__applicable`.
    pub fn applicable_pred(&self) -> String {
        format!("{}__applicable", self.id.0)
    }

    fn recognition_rules_inner(&self) -> Vec<Clause> {
        if !self.rules.is_empty() {
            return self.rules.clone();
        }
        let var = |n: &str| Term::Var(n.to_string(), Span::default());
        let fl = |t: &str, f: &Term| Atom::new("fl", vec![var(t), f.clone()]);
        let mut body: Vec<Literal> = Vec::new();
        let n = self.steps.len();
        for (i, st) in self.steps.iter().enumerate() {
            let (s, e) = (format!("__s{i}"), format!("__e{i}"));
            let mut args = vec![var(&s), var(&e)];
            args.extend(st.args.iter().cloned());
            body.push(Literal::Pos(Atom::new(st.pred.clone(), args)));
            if i > 0 {
                let prev_end = var(&format!("__e{}", i - 1));
                body.push(Literal::Cmp {
                    op: CmpOp::Eq,
                    left: var(&s),
                    right: Term::Arith(ArithOp::Add, Box::new(prev_end), Box::new(Term::num(1.0)), Span::default()),
                    span: Span::default(),
                });
            }
        }
        let start = "__s0".to_string();
        let end = format!("__e{}", n.saturating_sub(1));
        if !self.pre.is_empty() || !self.pre_not.is_empty() {
            body.push(Literal::Cmp {
                op: CmpOp::Eq,
                left: var("__b"),
                right: Term::Arith(ArithOp::Sub, Box::new(var(&start)), Box::new(Term::num(1.0)), Span::default()),
                span: Span::default(),
            });
        }
        for p in &self.pre {
            body.push(Literal::Pos(fl("__b", p)));
        }
        for e in &self.effects {
            body.push(Literal::Pos(fl(&end, e)));
        }
        for w in &self.when {
            body.push(Literal::Pos(w.clone()));
        }
        // negations last, once their variables are bound
        for p in &self.pre_not {
            body.push(Literal::Neg(fl("__b", p)));
        }
        let mut head = vec![var(&start), var(&end)];
        head.extend(self.roles.iter().map(|r| var(r)));
        vec![Clause { kind: ClauseKind::Rule, head: Atom::new(self.id.0.clone(), head), body, span: self.block.span }]
    }

    /// Names this schema's recognition depends on (its steps' and rules' positive body atoms).
    pub fn depends_on(&self) -> BTreeSet<String> {
        let mut out = BTreeSet::new();
        for c in self.recognition_rules() {
            for l in &c.body {
                if let Literal::Pos(a) = l {
                    out.insert(a.pred.clone());
                }
            }
        }
        out
    }
}

/// Every schema block of `docs`, read; a name defined twice differently is an error.
pub fn read_schemata(docs: &[&Doc]) -> Result<Vec<Schema>, LangError> {
    let mut out: Vec<(Schema, &Doc)> = Vec::new();
    for d in docs {
        for item in &d.module.items {
            if let Item::Block(b) = item {
                if b.kind == "schema" {
                    let s = Schema::read(d, b)?;
                    if let Some((first, fd)) = out.iter().find(|(x, _)| x.id == s.id) {
                        if first.block != s.block {
                            let (l, c) = crate::lang::line_col(&fd.text, first.block.span.start);
                            return Err(d.error(b.span, format!("schema {} is defined twice, differently (first in {} at line {l}, column {c})", s.id, fd.file)));
                        }
                        continue;
                    }
                    out.push((s, d));
                }
            }
        }
    }
    Ok(out.into_iter().map(|(s, _)| s).collect())
}
