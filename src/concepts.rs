//! Object concepts (the paper's physical object schemata): what a learned schema's proof requires of each of its piece roles, written as concept definitions in the facts language.
//!
//! The conditions come from the schema's `applicable` rule, nothing else. Each variable of
//! the rule belongs to the piece it describes: a piece argument of a static relation is its
//! own, and a feature or number argument belongs to the piece argument before it
//! (`shaft_fit(?p, ?s, ?q, ?h, loose)`: `?s` is `?p`'s, `?h` is `?q`'s; `shaft_length(?p, ?s,
//! ?l)`: `?l` is `?p`'s). Variables of domain facts (`revolute_max_travel(?m)`) belong to
//! nobody. For a role R:
//!
//! - the **absolute** concept keeps the conditions that mention R's variables and no other
//!   piece's (`Peg(?p1, ?f1) := graspable(?p1), shaft(?p1, ?f1), shaft_stop(?p1, ?f1, ?n4), ...`):
//!   what the piece must be alone;
//! - the **relational** concept calls the absolute one and adds the conditions that tie R to
//!   the other roles (fits, depths against lengths, a stop wider than another piece's hole,
//!   distinctness), with whatever atoms bind the other roles' numbers
//!   (`PegForAssembly(?p1, ?f1, ?a, ?c, ?f2, ?f3) := Peg(?p1, ?f1), shaft_fit(..), ...`).
//!
//! A concept is named after the shape of the piece that played the role in training
//! (`piece(D, peg)`: `Peg`; `base_block`: `BaseBlock`), else after the role (`P1`); a name the
//! library already uses gets a number. The relational concept is that name, `For`, and the goal
//! concept. They are stored in the schema block, declared by `concept(?ROLE, ABSOLUTE,
//! RELATIONAL)`, so the user renames them by editing the block (`schemas show`, then `load
//! --replace`), and the library hands them to every engine as ordinary definitions.

use crate::explain::Explanation;
use crate::knowledge::{Doc, Episode};
use crate::lang::ast::{Atom, Block, Clause, ClauseKind, CmpOp, Item, Literal, Module, Span, Term};
use crate::lang::term::{arith_value as eval, literal_vars, var};
use crate::learn::{LearnError, Learned};
use crate::schema::Schema;
use crate::vocab::relations::{self, Arg};
use crate::vocab::Library;
use std::collections::{BTreeSet, HashMap};

/// `learned` with its roles' object concepts added to the schema block.
pub fn with_concepts(learned: Learned, x: &Explanation, ep: &Episode, lib: &Library) -> Result<Learned, LearnError> {
    let training = training_pieces(&learned.schema, x, ep, lib);
    let items = derive(&learned.schema, &training, &ep.shapes, lib);
    if items.is_empty() {
        return Ok(learned);
    }
    let mut block: Block = learned.schema.block.clone();
    block.items.extend(items);
    let text = crate::lang::print(&Module { items: vec![Item::Block(block)] });
    let name = learned.schema.id.0.clone();
    let doc = Doc::parse(&format!("learned:{name}"), &text).map_err(|e| LearnError::Invalid(e.to_string()))?;
    let b = doc.schema_blocks().next().cloned().ok_or_else(|| LearnError::Invalid("no schema block".into()))?;
    let schema = Schema::read(&doc, &b).map_err(|e| LearnError::Invalid(e.to_string()))?;
    Ok(Learned { schema, text, ..learned })
}

/// The concept declarations and definitions of `schema`'s piece roles: for each, `concept(?R,
/// ABS, REL)`, then `ABS(..) := ..` and `REL(..) := ..`. `training` maps a role to the piece
/// that played it, `shapes` a piece to its shape's name.
pub fn derive(schema: &Schema, training: &HashMap<String, String>, shapes: &[(String, String)], lib: &Library) -> Vec<Item> {
    let Some(rule) = schema.applicable.first() else { return Vec::new() };
    let body = &rule.body;
    let owner = owners(body);
    let goal = schema.goal_concept().unwrap_or_else(|| schema.id.0.clone());
    let mut taken: BTreeSet<String> = lib.clauses().iter().map(|c| c.head.pred.clone()).collect();
    taken.extend(lib.schemata().iter().map(|s| s.id.0.clone()));
    taken.extend(relations::RELATIONS.iter().map(|r| r.name.to_string()));
    taken.insert(goal.clone());
    taken.insert("applicable".into());
    let mut items = Vec::new();
    for r in schema.roles.iter().filter(|r| owner.get(*r) == Some(*r)) {
        let base = training.get(r).and_then(|p| shapes.iter().find(|(q, _)| q == p)).map(|(_, s)| camel(s)).unwrap_or_else(|| camel(r));
        let abs_name = fresh_name(&base, &mut taken);
        let (abs, rel) = concepts_of(schema, body, &owner, r, &abs_name);
        let rel = rel.map(|mut c| {
            c.head.pred = fresh_name(&format!("{base}For{goal}"), &mut taken);
            c
        });
        let mut decl = vec![var(r), Term::sym(abs_name.clone())];
        decl.extend(rel.iter().map(|c| Term::sym(c.head.pred.clone())));
        items.push(Item::Clause(Clause::fact(Atom::new("concept", decl))));
        items.push(Item::Clause(abs));
        items.extend(rel.map(Item::Clause));
    }
    items
}

/// The absolute concept of role `r` (named `abs_name`) and its relational one (named later),
/// when some condition ties `r` to another role.
fn concepts_of(schema: &Schema, body: &[Literal], owner: &HashMap<String, String>, r: &str, abs_name: &str) -> (Clause, Option<Clause>) {
    let whose = |v: &String| owner.get(v).cloned();
    let mentions_r = |l: &Literal| literal_vars(l).iter().any(|v| whose(v).as_deref() == Some(r));
    let others = |l: &Literal| literal_vars(l).iter().any(|v| whose(v).is_some_and(|o| o != r));
    let alone: Vec<usize> = (0..body.len()).filter(|&i| mentions_r(&body[i]) && !others(&body[i])).collect();
    let alone = close(body, alone, &BTreeSet::new());
    let own_roles: Vec<String> = schema.roles.iter().filter(|v| whose(v).as_deref() == Some(r)).cloned().collect();
    let in_body = |idx: &[usize], v: &String| idx.iter().any(|&i| literal_vars(&body[i]).contains(v));
    let mut abs_args: Vec<String> = vec![r.to_string()];
    abs_args.extend(own_roles.iter().filter(|v| *v != r && in_body(&alone, v)).cloned());
    let mut abs_body: Vec<Literal> = safe_order(alone.iter().map(|&i| body[i].clone()).collect(), &BTreeSet::new());
    if abs_body.is_empty() {
        abs_body.push(Literal::Pos(Atom::new(relations::PIECE, vec![var(r)])));
    }
    let abs = definition(abs_name, &abs_args, abs_body);
    let tied: Vec<usize> = (0..body.len()).filter(|&i| mentions_r(&body[i]) && others(&body[i])).collect();
    if tied.is_empty() {
        return (abs, None);
    }
    let given: BTreeSet<String> = abs_args.iter().cloned().collect();
    let mut tied = close(body, tied, &given);
    let mut rel_args = abs_args.clone();
    let more: Vec<String> = schema.roles.iter().filter(|v| !rel_args.contains(v) && in_body(&tied, v)).cloned().collect();
    rel_args.extend(more);
    // the other roles' pieces told apart as the schema tells them (`?c != ?p1` in the base's
    // concept), so the concept never takes one piece for two of its roles
    let apart = |l: &Literal| matches!(l, Literal::Cmp { op: CmpOp::Ne, left: Term::Var(x, _), right: Term::Var(y, _), .. } if rel_args.contains(x) && rel_args.contains(y));
    let distinct: Vec<usize> = (0..body.len()).filter(|i| !tied.contains(i) && apart(&body[*i])).collect();
    tied.extend(distinct);
    tied.sort_unstable();
    let mut rel_body = vec![Literal::Pos(Atom::new(abs_name, abs_args.iter().map(|v| var(v)).collect()))];
    rel_body.extend(safe_order(tied.iter().map(|&i| body[i].clone()).collect(), &given));
    (abs, Some(definition("", &rel_args, rel_body)))
}

/// `lits` with each comparison and negation moved to just after the atoms that bind its
/// variables (`given` are bound before), atoms in their order: every prefix is a query that
/// can be asked, so the first failing condition is a real one.
pub fn safe_order(lits: Vec<Literal>, given: &BTreeSet<String>) -> Vec<Literal> {
    let mut bound = given.clone();
    let mut out: Vec<Literal> = Vec::new();
    let mut waiting: Vec<Literal> = Vec::new();
    let ready = |l: &Literal, bound: &BTreeSet<String>| literal_vars(l).iter().all(|v| bound.contains(v));
    for l in lits {
        if let Literal::Pos(_) = l {
            bound.extend(literal_vars(&l));
            out.push(l);
            let (now, later): (Vec<Literal>, Vec<Literal>) = waiting.drain(..).partition(|w| ready(w, &bound));
            out.extend(now);
            waiting = later;
        } else if ready(&l, &bound) {
            out.push(l);
        } else {
            waiting.push(l);
        }
    }
    out.extend(waiting);
    out
}

fn definition(name: &str, args: &[String], body: Vec<Literal>) -> Clause {
    Clause { kind: ClauseKind::Definition, head: Atom::new(name, args.iter().map(|v| var(v)).collect()), body, span: Span::default() }
}

/// `picked` (indices into `body`) with, for every variable they use that neither `given` nor a
/// positive atom among them binds, the first positive atom of `body` that binds it; in
/// `body`'s order.
fn close(body: &[Literal], mut picked: Vec<usize>, given: &BTreeSet<String>) -> Vec<usize> {
    loop {
        let bound: BTreeSet<String> = given
            .iter()
            .cloned()
            .chain(picked.iter().filter(|&&i| matches!(body[i], Literal::Pos(_))).flat_map(|&i| literal_vars(&body[i])))
            .collect();
        let unbound: Vec<String> = picked.iter().flat_map(|&i| literal_vars(&body[i])).filter(|v| !bound.contains(v)).collect();
        let add: Vec<usize> = unbound
            .iter()
            .filter_map(|v| (0..body.len()).find(|&j| matches!(&body[j], Literal::Pos(_)) && literal_vars(&body[j]).contains(v)))
            .filter(|j| !picked.contains(j))
            .collect();
        if add.is_empty() {
            picked.sort_unstable();
            picked.dedup();
            return picked;
        }
        picked.extend(add);
    }
}

/// Variable -> the piece variable it describes (a piece variable describes itself), from the
/// argument kinds of the static relations.
pub fn owners(body: &[Literal]) -> HashMap<String, String> {
    let mut owner: HashMap<String, String> = HashMap::new();
    for l in body {
        let (Literal::Pos(a) | Literal::Neg(a)) = l else { continue };
        let Some(rel) = relations::relation(&a.pred).filter(|r| r.kind == relations::RelKind::Static) else { continue };
        let mut piece: Option<String> = None;
        for (t, kind) in a.args.iter().zip(rel.args) {
            let Term::Var(v, _) = t else {
                if *kind == Arg::Piece {
                    piece = None;
                }
                continue;
            };
            match kind {
                Arg::Piece => {
                    owner.entry(v.clone()).or_insert_with(|| v.clone());
                    piece = Some(v.clone());
                }
                Arg::Feature | Arg::Number => {
                    if let Some(p) = &piece {
                        owner.entry(v.clone()).or_insert_with(|| p.clone());
                    }
                }
                _ => {}
            }
        }
    }
    owner
}

/// The pieces that played the schema's roles in training: the goal's, and those of the
/// instance of a main step the explanation found (else the first binding of the roles in the
/// training world).
fn training_pieces(schema: &Schema, x: &Explanation, ep: &Episode, lib: &Library) -> HashMap<String, String> {
    let mut out: HashMap<String, String> = HashMap::new();
    if let (Some(Term::Compound(_, vars, _)), Some(goal)) = (&schema.achieves, &ep.goal) {
        for (v, a) in vars.iter().zip(&goal.args) {
            if let (Term::Var(v, _), Term::Sym(p, _)) = (v, a) {
                out.insert(v.clone(), p.clone());
            }
        }
    }
    for step in &schema.steps {
        let Some(s) = lib.schema(&step.pred) else { continue };
        for inst in x.network.instances.iter().filter(|i| i.schema.0 == step.pred) {
            let value = |role: &str| inst.bindings.iter().find(|(r, _)| r == role).map(|(_, v)| v.clone());
            let pairs: Vec<(String, String)> = step
                .args
                .iter()
                .zip(&s.roles)
                .filter_map(|(a, role)| match a {
                    Term::Var(v, _) => value(role).map(|p| (v.clone(), p)),
                    _ => None,
                })
                .collect();
            if pairs.iter().all(|(v, p)| out.get(v).is_none_or(|q| q == p)) {
                out.extend(pairs);
                break;
            }
        }
    }
    if schema.roles.iter().any(|r| !out.contains_key(r)) {
        if let (Some(goal), Ok(model)) = (&ep.goal, crate::solid::Model::build(&ep.world)) {
            if let Ok(bs) = crate::planner::bindings(schema, goal, &ep.world, &model, lib) {
                for (r, p) in bs.into_iter().next().unwrap_or_default() {
                    out.entry(r).or_insert(p);
                }
            }
        }
    }
    out
}

/// `base_block` -> `BaseBlock`, `p1` -> `P1`.
fn camel(s: &str) -> String {
    let mut out = String::new();
    for part in s.split(|c: char| !c.is_alphanumeric()).filter(|p| !p.is_empty()) {
        let mut cs = part.chars();
        if let Some(c) = cs.next() {
            out.extend(c.to_uppercase());
            out.push_str(cs.as_str());
        }
    }
    if !out.starts_with(|c: char| c.is_alphabetic()) {
        out.insert_str(0, "Role");
    }
    out
}

/// `base`, or `base2`, `base3`, ... : the first that is not taken (and take it).
fn fresh_name(base: &str, taken: &mut BTreeSet<String>) -> String {
    let mut name = base.to_string();
    let mut k = 1;
    while taken.contains(&name) {
        k += 1;
        name = format!("{base}{k}");
    }
    taken.insert(name.clone());
    name
}

/// One object concept of the library, as `robbie concepts` lists it.
#[derive(Clone, Debug, PartialEq)]
pub struct Concept {
    pub name: String,
    /// The schema whose role it describes.
    pub schema: String,
    /// The role (without `?`).
    pub role: String,
    /// `Some(absolute concept)` for a relational concept, `None` for an absolute one.
    pub of: Option<String>,
    /// The head's variables (without `?`).
    pub args: Vec<String>,
    pub definition: Clause,
}

impl Concept {
    /// Each condition of the definition with its relation's documentation, when it has one
    /// (`shaft_fit(?p1, ?f1, ?c, ?f2, loose): how shaft s of p fits hole h of q`).
    pub fn conditions(&self) -> Vec<String> {
        self.definition
            .body
            .iter()
            .map(|l| {
                let doc = match l {
                    Literal::Pos(a) | Literal::Neg(a) => relations::relation(&a.pred).and_then(|r| r.doc.split_once("): ")).and_then(|(sig, d)| {
                        let params: Vec<&str> = sig.split_once('(')?.1.split(", ").collect();
                        (params.len() == a.args.len()).then(|| doc_with(d, &params, &a.args, true))
                    }),
                    _ => None,
                };
                match doc {
                    Some(d) => format!("{l}   # {d}"),
                    None => l.to_string(),
                }
            })
            .collect()
    }
}

/// Every object concept of the library's schemata, schema by schema, in each schema's role order.
pub fn concepts(lib: &Library) -> Vec<Concept> {
    lib.schemata().iter().flat_map(schema_concepts).collect()
}

/// The object concepts of one schema, in its role order: each role's absolute concept, then
/// its relational one.
pub fn schema_concepts(s: &Schema) -> Vec<Concept> {
    let mut out = Vec::new();
    for cr in &s.concept_roles {
        let names = std::iter::once((&cr.absolute, None)).chain(cr.relational.iter().map(|r| (r, Some(cr.absolute.clone()))));
        for (name, of) in names {
            let Some(d) = s.concepts.iter().find(|d| d.head.pred == *name) else { continue };
            let args = d.head.args.iter().filter_map(|a| if let Term::Var(v, _) = a { Some(v.clone()) } else { None }).collect();
            out.push(Concept { name: name.clone(), schema: s.id.0.clone(), role: cr.role.clone(), of, args, definition: d.clone() });
        }
    }
    out
}

/// Why a world cannot be classified.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
#[non_exhaustive]
pub enum ClassifyError {
    #[error("schema {0} has no object concepts (learn it again, or declare them with concept(?ROLE, ..))")]
    NoConcepts(String),
    #[error("the rules over the world's pieces do not run: {0}")]
    Rules(String),
}

/// The world's pieces sorted by the roles of one schema.
#[derive(Clone, Debug, PartialEq)]
pub struct Classification {
    pub schema: String,
    /// Roles the world's goal fixes (role, piece), held fixed for the other roles.
    pub fixed: Vec<(String, String)>,
    pub roles: Vec<RoleClass>,
}

/// One role: its concept (the relational one when there is one) and every piece's verdict.
#[derive(Clone, Debug, PartialEq)]
pub struct RoleClass {
    pub role: String,
    pub concept: String,
    pub pieces: Vec<Verdict>,
}

/// Whether a piece satisfies a role's concept: with which features and other pieces, or the
/// first condition it fails.
#[derive(Clone, Debug, PartialEq)]
pub struct Verdict {
    pub piece: String,
    /// The other roles of the concept, as the first answer binds them (features included).
    pub with: Vec<(String, String)>,
    pub fails: Option<Failing>,
}

/// The first condition of a concept a piece fails, instantiated, and in words with the numbers.
#[derive(Clone, Debug, PartialEq)]
pub struct Failing {
    pub condition: String,
    pub words: String,
}

/// Sort `world`'s pieces by the roles of `schema`: for each role with concepts, every piece,
/// and whether it satisfies the role's concept (the roles `goal` names held at its pieces).
pub fn classify(schema: &Schema, lib: &Library, world: &crate::world::World, model: &crate::solid::Model, goal: Option<&Atom>) -> Result<Classification, ClassifyError> {
    if schema.concept_roles.is_empty() {
        return Err(ClassifyError::NoConcepts(schema.id.0.clone()));
    }
    let config = crate::rules::Config { provenance: false, ..crate::rules::Config::default() }.with_budget(lib.budget());
    let mut engine = crate::rules::Engine::new(config);
    // the rules the roles' conditions call (and the top-level knowledge): the concepts
    // themselves are asked condition by condition, never enumerated whole
    let mut roots: Vec<String> = lib.top_level_heads().collect();
    for cr in &schema.concept_roles {
        roots.extend(conditions_of(schema, cr).iter().filter_map(|l| match l {
            Literal::Pos(a) | Literal::Neg(a) => Some(a.pred.clone()),
            _ => None,
        }));
    }
    let rules: Vec<&Clause> = lib.rules_for(roots);
    engine.add_clauses(&rules).map_err(|e| ClassifyError::Rules(e.to_string()))?;
    engine.add_facts(&crate::vocab::static_facts(world, model)).map_err(|e| ClassifyError::Rules(e.to_string()))?;
    engine.evaluate();
    engine.check_budget().map_err(|e| ClassifyError::Rules(e.to_string()))?;
    let fixed: Vec<(String, String)> = goal
        .and_then(|g| schema_goal(schema, g, lib))
        .and_then(|g| crate::planner::goal_binding(schema, &g))
        .map(|b| schema.roles.iter().filter_map(|r| b.get(r).map(|t| (r.clone(), t.to_string()))).collect())
        .unwrap_or_default();
    let mut roles = Vec::new();
    for cr in &schema.concept_roles {
        let name = cr.relational.clone().unwrap_or_else(|| cr.absolute.clone());
        let mut given: BTreeSet<String> = fixed.iter().map(|(r, _)| r.clone()).collect();
        given.insert(cr.role.clone());
        let conditions = safe_order(conditions_of(schema, cr), &given);
        let names: HashMap<String, String> = schema.concept_roles.iter().map(|c| (c.role.clone(), c.absolute.clone())).collect();
        let mut pieces = Vec::new();
        for id in world.piece_ids() {
            let p = world.name(id).to_string();
            let mut b: HashMap<String, Term> = fixed.iter().filter(|(r, _)| *r != cr.role).map(|(r, v)| (r.clone(), Term::sym(v.clone()))).collect();
            b.insert(cr.role.clone(), Term::sym(p.clone()));
            let lits: Vec<Literal> = conditions.iter().map(|l| crate::lang::term::substitute_literal(l, &b)).collect();
            let ctx = Words { role: &cr.role, names: &names, lits: &conditions, bound: &b };
            pieces.push(verdict(&mut engine, &p, &lits, schema, &ctx));
        }
        roles.push(RoleClass { role: cr.role.clone(), concept: name, pieces });
    }
    Ok(Classification { schema: schema.id.0.clone(), fixed, roles })
}

/// `goal` as `schema` achieves it: itself when it names the schema's goal concept, else the
/// goal concept over the same arguments when both unfold to the same joints (the retrieval
/// `plan` does: `RollerOnBracket(B, R) := RevoluteJoint(B, R)` is the goal of a schema
/// learned for `PulleyOnPin(?base, ?wheel) := RevoluteJoint(?base, ?wheel)`).
pub fn schema_goal(schema: &Schema, goal: &Atom, lib: &Library) -> Option<Atom> {
    let concept = schema.goal_concept()?;
    if concept == goal.pred {
        return Some(goal.clone());
    }
    let other = Atom::new(concept, goal.args.clone());
    (crate::planner::unfold(&other, lib.clauses()) == crate::planner::unfold(goal, lib.clauses())).then_some(other)
}

/// A role's conditions in order: its absolute concept's (expanded), then the rest of its
/// relational concept's.
fn conditions_of(schema: &Schema, cr: &crate::schema::ConceptRole) -> Vec<Literal> {
    let def = |n: &str| schema.concepts.iter().find(|d| d.head.pred == n);
    let Some(abs) = def(&cr.absolute) else { return Vec::new() };
    let Some(rel) = cr.relational.as_deref().and_then(def) else { return abs.body.clone() };
    let mut out = Vec::new();
    for l in &rel.body {
        match l {
            Literal::Pos(a) if a.pred == cr.absolute && a.args.len() == abs.head.args.len() => {
                // the call, unfolded: head variables to the call's arguments, the rest apart
                let mut env: HashMap<String, Term> = HashMap::new();
                for (h, t) in abs.head.args.iter().zip(&a.args) {
                    if let Term::Var(v, _) = h {
                        env.insert(v.clone(), t.clone());
                    }
                }
                // a variable of the relational body's own conditions is kept apart
                let theirs: BTreeSet<String> = rel.body.iter().filter(|l| matches!(l, Literal::Pos(_)) && !abs.body.contains(l)).flat_map(literal_vars).collect();
                for al in &abs.body {
                    out.push(crate::lang::term::rename_literal(al, &mut |v| {
                        env.get(v).cloned().unwrap_or_else(|| if theirs.contains(v) { var(&format!("{v}__{}", cr.absolute)) } else { var(v) })
                    }));
                }
            }
            other => out.push(other.clone()),
        }
    }
    out
}

/// `piece`'s verdict for the role `ctx` describes: `lits` are the role's conditions with the
/// piece and the fixed roles put in.
fn verdict(engine: &mut crate::rules::Engine, piece: &str, lits: &[Literal], schema: &Schema, ctx: &Words) -> Verdict {
    let role = ctx.role;
    use crate::lang::ast::Query;
    let ask = |engine: &mut crate::rules::Engine, k: usize| engine.query(&Query { body: lits[..k].to_vec(), span: Span::default() }).unwrap_or_default();
    for k in 1..=lits.len() {
        if ask(engine, k).is_empty() {
            let before = if k > 1 { closest(ask(engine, k - 1).into_iter().map(|a| a.values), &lits[k - 1]) } else { HashMap::new() };
            let l = crate::lang::term::substitute_literal(&lits[k - 1], &before);
            let words = ctx.failing(engine, &ctx.lits[k - 1], &before);
            return Verdict { piece: piece.to_string(), with: Vec::new(), fails: Some(Failing { condition: l.to_string(), words }) };
        }
    }
    let first = ask(engine, lits.len()).into_iter().next().map(|a| a.values).unwrap_or_default();
    let with = schema
        .roles
        .iter()
        .filter(|r| *r != role)
        .filter_map(|r| ctx.bound.get(r).cloned().or_else(|| first.get(r).cloned()).map(|t| (r.clone(), t.to_string())))
        .filter(|(r, _)| lits.iter().any(|l| literal_vars(l).contains(r)) || ctx.bound.contains_key(r))
        .collect();
    Verdict { piece: piece.to_string(), with, fails: None }
}

/// Of the bindings that reach a failing condition, the one to explain it with: for a
/// comparison, the one it misses by least (the peg's long shaft, not its short head), else the
/// first.
fn closest(answers: impl Iterator<Item = HashMap<String, Term>>, l: &Literal) -> HashMap<String, Term> {
    let Literal::Cmp { op, left, right, .. } = l else { return answers.into_iter().next().unwrap_or_default() };
    let miss = |b: &HashMap<String, Term>| {
        let side = |t: &Term| eval(&crate::lang::term::substitute(t, b));
        let (Some(x), Some(y)) = (side(left), side(right)) else { return f64::INFINITY };
        match op {
            CmpOp::Ge | CmpOp::Gt => y - x,
            CmpOp::Le | CmpOp::Lt => x - y,
            CmpOp::Eq => (x - y).abs(),
            CmpOp::Ne => 0.0,
        }
    };
    let mut best: Option<(f64, HashMap<String, Term>)> = None;
    for b in answers {
        let m = miss(&b);
        if best.as_ref().is_none_or(|(bm, _)| m < *bm) {
            best = Some((m, b));
        }
    }
    best.map(|(_, b)| b).unwrap_or_default()
}

/// What the failing-condition words need: the role classified, the piece tried, each role's
/// concept name, the role's conditions (unsubstituted) and the roles held fixed.
struct Words<'a> {
    role: &'a str,
    names: &'a HashMap<String, String>,
    lits: &'a [Literal],
    bound: &'a HashMap<String, Term>,
}

impl Words<'_> {
    /// `?v`'s piece in words: "it" for the piece tried, "the wheel C" for another role's.
    fn piece_words(&self, v: &str, value: &Term, possessive: bool) -> String {
        if v == self.role {
            return if possessive { "its".into() } else { "it".into() };
        }
        let noun = self.names.get(v).map(|n| format!("the {} {value}", spaced(n))).unwrap_or_else(|| value.to_string());
        if possessive {
            format!("{noun}'s")
        } else {
            noun
        }
    }

    /// A number variable in words, by the condition that measures it: "its shaft length 45",
    /// "the wheel C's bore depth 20", "revolute_max_travel 30".
    fn number_words(&self, v: &str, values: &HashMap<String, Term>) -> String {
        let value = values.get(v).map(|t| t.to_string()).unwrap_or_else(|| format!("?{v}"));
        for l in self.lits {
            let Literal::Pos(a) = l else { continue };
            let Some(k) = a.args.iter().position(|t| matches!(t, Term::Var(x, _) if x == v)) else { continue };
            let (measure, note) = measure_words(&a.pred, k).unwrap_or_else(|| (a.pred.split_once('_').map(|(_, m)| m.replace('_', " ")).unwrap_or_else(|| a.pred.clone()), None));
            let note = note.map(|n| format!(" ({n})")).unwrap_or_default();
            let rel = relations::relation(&a.pred).filter(|r| r.kind == relations::RelKind::Static);
            return match (rel.map(|r| r.args), &a.args[..k]) {
                (Some([Arg::Piece, Arg::Feature, ..]), [Term::Var(p, _), f]) => {
                    let pv = values.get(p).cloned().unwrap_or_else(|| var(p));
                    let fv = match f {
                        Term::Var(x, _) => values.get(x).cloned().unwrap_or_else(|| f.clone()),
                        t => t.clone(),
                    };
                    format!("{} {fv} {measure} {value}{note}", self.piece_words(p, &pv, true))
                }
                _ => format!("{} {value}", a.pred),
            };
        }
        value
    }

    /// The failing condition `l` (unsubstituted) under `values` in words.
    fn failing(&self, engine: &mut crate::rules::Engine, l: &Literal, values: &HashMap<String, Term>) -> String {
        let mut values = values.clone();
        for (k, v) in self.bound {
            values.entry(k.clone()).or_insert_with(|| v.clone());
        }
        let ground = crate::lang::term::substitute_literal(l, &values);
        match (l, &ground) {
            (Literal::Cmp { op, left, right, .. }, Literal::Cmp { left: gl, right: gr, .. }) => {
                let side = |t: &Term, g: &Term| {
                    let words = self.expr_words(t, &values);
                    match (t, eval(g)) {
                        (Term::Arith(..), Some(x)) => format!("{words} (= {})", Term::num(x)),
                        _ => words,
                    }
                };
                if *op == crate::lang::ast::CmpOp::Ne {
                    let (l, r) = (side(left, gl), side(right, gr));
                    return match (l.as_str(), r.as_str()) {
                        ("it", other) | (other, "it") => format!("it is {other} already: one piece cannot play two roles"),
                        _ => format!("{l} and {r} are one piece"),
                    };
                }
                format!("{} is not {op} {}", side(left, gl), side(right, gr))
            }
            (Literal::Pos(a), Literal::Pos(g)) if a.pred == relations::SHAFT_FIT && g.args.len() == 5 => self.fit_words(engine, a, g, &values),
            (Literal::Pos(a), Literal::Pos(g)) if is_measure(&g.pred) && matches!(a.args.first(), Some(Term::Var(..))) => {
                let Some(Term::Var(p, _)) = a.args.first() else { return String::new() };
                let (kind, measure) = g.pred.split_once('_').map(|(k, m)| (k.to_string(), m.replace('_', " "))).unwrap_or_default();
                // "its shaft axle", "its shaft" (a feature named after its kind), "its shaft"
                let f = match g.args.get(1) {
                    Some(Term::Var(..)) | None => kind,
                    Some(t) if t.to_string() == kind => kind,
                    Some(t) => format!("{kind} {t}"),
                };
                format!("{} {f} has no {measure}", self.piece_words(p, &g.args[0], true))
            }
            // a piece without the feature at all: "it has no hole (socket or bore)"
            (Literal::Pos(a), Literal::Pos(g)) if has_feature_relation(&g.pred) && matches!((a.args.first(), g.args.get(1)), (Some(Term::Var(..)), Some(Term::Var(..)))) => {
                let Some(Term::Var(p, _)) = a.args.first() else { return String::new() };
                let what = relations::relation(&g.pred)
                    .and_then(|r| r.doc.split_once(&format!(" a {} (", g.pred)))
                    .and_then(|(_, rest)| rest.split_once(')'))
                    .map(|(paren, _)| format!(" ({paren})"))
                    .unwrap_or_default();
                format!("{} has no {}{what}", self.piece_words(p, &g.args[0], false), g.pred.replace('_', " "))
            }
            // a property of the piece alone: "it is not graspable: Big is wider than ..."
            (Literal::Pos(a), Literal::Pos(g)) if g.args.len() == 1 && matches!(a.args.first(), Some(Term::Var(..))) && relation_words(g).is_some() => {
                let Some(Term::Var(p, _)) = a.args.first() else { return String::new() };
                let who = self.piece_words(p, &g.args[0], false);
                match relation_negation(g) {
                    Some(n) => format!("{who} is not {}: {n}", g.pred.replace('_', " ")),
                    None => format!("{who} is not {} ({})", g.pred.replace('_', " "), relation_words(g).unwrap_or_default()),
                }
            }
            (_, Literal::Pos(g)) => match relation_negation(g).or_else(|| relation_words(g)) {
                Some(w) => w,
                None => format!("{g} does not hold"),
            },
            (_, other) => format!("{other} does not hold"),
        }
    }

    /// `shaft_fit(P, S, Q, H, W)` failing: the two features with their radii, the fit wanted
    /// and the one found.
    fn fit_words(&self, engine: &mut crate::rules::Engine, a: &Atom, g: &Atom, values: &HashMap<String, Term>) -> String {
        let arg_var = |i: usize| match &a.args[i] {
            Term::Var(v, _) => v.clone(),
            _ => String::new(),
        };
        let feature = |engine: &mut crate::rules::Engine, i: usize, kind: &str| {
            let (p, f) = (&g.args[i], &g.args[i + 1]);
            let radius = measures(engine, p, f, kind);
            let whose = self.piece_words(&arg_var(i), p, true);
            let name = if matches!(f, Term::Var(..)) { format!("{kind}s") } else { f.to_string() };
            if radius.is_empty() {
                format!("{whose} {name}")
            } else {
                format!("{whose} {name} ({})", radius.join(", "))
            }
        };
        let shaft = feature(engine, 0, "shaft");
        let hole = feature(engine, 2, "hole");
        let wanted = g.args[4].to_string();
        let mut probe = g.clone();
        probe.args[4] = var("__fit");
        let found: Vec<String> = engine
            .query(&crate::lang::ast::Query { body: vec![Literal::Pos(probe)], span: Span::default() })
            .unwrap_or_default()
            .iter()
            .filter_map(|x| x.values.get("__fit").map(|t| t.to_string()))
            .collect();
        let _ = values;
        let how = if wanted.ends_with('e') || wanted.ends_with('g') { format!("{wanted}ly") } else { wanted.clone() };
        let found = if found.is_empty() { String::new() } else { format!(": the fit is {}", found.join(", ")) };
        format!("{shaft} does not fit {how} in {hole}{found}")
    }

    /// An arithmetic side in words, each number variable by what it measures.
    fn expr_words(&self, t: &Term, values: &HashMap<String, Term>) -> String {
        match t {
            Term::Var(v, _) if self.names.contains_key(v) || v == self.role => self.piece_words(v, values.get(v).unwrap_or(t), false),
            Term::Var(v, _) => self.number_words(v, values),
            Term::Arith(op, x, y, _) => format!("{} {op} {}", self.expr_words(x, values), self.expr_words(y, values)),
            other => crate::lang::term::substitute(other, values).to_string(),
        }
    }
}

/// What argument `k` of the measure `pred` is, by its documentation's "has WHAT r mm (..;
/// NOTE)", and the note: "circumscribed radius" and "the smallest round hole it enters" for
/// `shaft_radius`, "inscribed radius" and "the largest round shaft that enters" for
/// `hole_radius`; `None` when the documentation does not say it so (`shaft s of p is l mm long`).
fn measure_words(pred: &str, k: usize) -> Option<(String, Option<String>)> {
    let (sig, text) = relations::relation(pred)?.doc.split_once("): ")?;
    let param = *sig.split_once('(')?.1.split(", ").collect::<Vec<_>>().get(k)?;
    let (before, after) = text.split_once(&format!(" {param} mm"))?;
    let what = before.rsplit_once(" has ")?.1;
    let note = after.trim_start().strip_prefix('(').and_then(|n| n.split_once(')')).map(|(n, _)| n.rsplit("; ").next().unwrap_or(n).trim());
    Some((what.to_string(), note.filter(|n| !n.is_empty()).map(str::to_string)))
}

/// `piece p, feature f`'s measures of kind `kind` (`shaft_radius`, ...) other than lengths
/// and depths: "radius 12".
fn measures(engine: &mut crate::rules::Engine, p: &Term, f: &Term, kind: &str) -> Vec<String> {
    let mut out = Vec::new();
    for r in relations::RELATIONS.iter().filter(|r| r.kind == relations::RelKind::Static && r.args == [Arg::Piece, Arg::Feature, Arg::Number]) {
        let Some(m) = r.name.strip_prefix(kind).and_then(|m| m.strip_prefix('_')) else { continue };
        if ["length", "depth", "stop"].contains(&m) {
            continue;
        }
        let q = crate::lang::ast::Query { body: vec![Literal::Pos(Atom::new(r.name, vec![p.clone(), f.clone(), var("__m")]))], span: Span::default() };
        for a in engine.query(&q).unwrap_or_default() {
            if let Some(x) = a.values.get("__m") {
                out.push(format!("{} {x}", m.replace('_', " ")));
            }
        }
    }
    out
}

/// A ground static condition that does not hold, in the words of its relation's negation
/// (`relations::NEGATIONS`: "Big is wider than the gripper's opening across every horizontal
/// axis ..."), when it has one.
fn relation_negation(g: &Atom) -> Option<String> {
    let text = relations::negation(&g.pred)?;
    let rel = relations::relation(&g.pred)?;
    let params: Vec<&str> = rel.doc.split_once("): ")?.0.split_once('(')?.1.split(", ").collect();
    (params.len() == g.args.len() && !g.args.iter().any(|a| matches!(a, Term::Var(..)))).then(|| doc_with(text, &params, &g.args, false))
}

/// A static condition that does not hold, in the words of its relation's documentation:
/// "for no s: Bar has a cylinder s that can serve as a shaft", "not so: X is no wider ...".
fn relation_words(g: &Atom) -> Option<String> {
    let rel = relations::relation(&g.pred).filter(|r| r.kind == relations::RelKind::Static)?;
    let (sig, text) = rel.doc.split_once("): ")?;
    let params: Vec<&str> = sig.split_once('(')?.1.split(", ").collect();
    if params.len() != g.args.len() {
        return None;
    }
    let said = doc_with(text, &params, &g.args, false);
    let mut free = Vec::new();
    for (k, a) in g.args.iter().enumerate() {
        if matches!(a, Term::Var(..)) {
            free.push(params[k]);
        }
    }
    Some(if free.is_empty() { format!("not so: {said}") } else { format!("for no {}: {said}", free.join(", ")) })
}

/// A relation's documentation `text` with its parameters `params` replaced by `args` (the
/// variables too when `vars`); the `s` of a possessive `s's` is the parameter, not the suffix.
fn doc_with(text: &str, params: &[&str], args: &[Term], vars: bool) -> String {
    let mut after_apostrophe = false;
    text.split_inclusive(|c: char| !(c.is_alphanumeric() || c == '_' || c == '|'))
        .map(|piece| {
            let cut = piece.find(|c: char| !(c.is_alphanumeric() || c == '_' || c == '|')).unwrap_or(piece.len());
            let (word, rest) = piece.split_at(cut);
            let out = match params.iter().position(|p| *p == word) {
                Some(k) if !after_apostrophe && (vars || !matches!(args[k], Term::Var(..))) => format!("{}{rest}", args[k]),
                _ => piece.to_string(),
            };
            after_apostrophe = rest.ends_with('\'');
            out
        })
        .collect()
}

/// Whether `pred` is a static relation saying a piece has a feature (`hole(p, h)`, `shaft(p, s)`).
fn has_feature_relation(pred: &str) -> bool {
    relations::relation(pred).is_some_and(|r| r.kind == relations::RelKind::Static && r.args == [Arg::Piece, Arg::Feature])
}

/// Whether `pred` is a static measure of a feature (`shaft_stop(p, s, r)`, `hole_depth(..)`).
fn is_measure(pred: &str) -> bool {
    relations::relation(pred).is_some_and(|r| r.kind == relations::RelKind::Static && r.args == [Arg::Piece, Arg::Feature, Arg::Number])
}

/// `BaseBlock` -> `base block`.
fn spaced(name: &str) -> String {
    let mut out = String::new();
    for (i, c) in name.chars().enumerate() {
        if c.is_uppercase() && i > 0 {
            out.push(' ');
        }
        out.extend(c.to_lowercase());
    }
    out
}
