//! Role binding: the pieces (and features) a learned schema's roles can take in a world, or why none can.

use crate::lang::ast::{Atom, Clause, Literal, Query, Span, Term};
use crate::lang::term::{arith_value as value, literal_vars, substitute, substitute_literal};
use crate::vocab::{base, relations, Library};
use crate::rules::{Config, Engine};
use crate::schema::Schema;
use crate::solid::Model;
use crate::world::World;
use std::collections::HashMap;

/// Role (without `?`) -> value, in the schema's role order.
pub type Binding = Vec<(String, String)>;

/// An engine holding the world's static facts and the domain parameters `body` names
/// (`revolute_max_travel(10)`), and the library's rules when `body` calls a definition (an
/// object concept); an error names the fact the engine refused.
fn static_engine(world: &World, model: &Model, lib: &Library, body: &[Literal]) -> Result<Engine, String> {
    let derived = body.iter().any(|l| match l {
        Literal::Pos(a) | Literal::Neg(a) => lib.clauses().iter().any(|c| c.head.pred == a.pred && !c.body.is_empty()),
        _ => false,
    });
    let mut e = Engine::new(Config { provenance: false, ..Config::default() }.with_budget(lib.budget()));
    if derived {
        let called = body.iter().filter_map(|l| match l {
            Literal::Pos(a) | Literal::Neg(a) => Some(a.pred.clone()),
            _ => None,
        });
        let rules: Vec<&Clause> = lib.rules_for(called);
        e.add_clauses(&rules).map_err(|err| format!("the library's rules do not load: {err}"))?;
    }
    let mut facts = base::static_facts(world, model);
    for l in body {
        if let Literal::Pos(a) = l {
            if lib.is_knowledge_fact(&a.pred) {
                facts.extend(lib.clauses().iter().filter(|c| c.head.pred == a.pred && c.body.is_empty()).map(|c| c.head.clone()));
            }
        }
    }
    e.add_facts(&facts).map_err(|err| format!("the world's static facts do not load into the rules: {err}"))?;
    e.evaluate();
    Ok(e)
}

/// The goal's arguments bound to the schema's `achieves(..)` variables.
pub fn goal_binding(schema: &Schema, goal: &Atom) -> Option<HashMap<String, Term>> {
    let Some(Term::Compound(f, vars, _)) = &schema.achieves else { return None };
    if *f != goal.pred || vars.len() != goal.args.len() {
        return None;
    }
    let mut b = HashMap::new();
    for (v, a) in vars.iter().zip(&goal.args) {
        if let Term::Var(n, _) = v {
            b.insert(n.clone(), a.clone());
        }
    }
    Some(b)
}

/// What a goal's concept conjuncts ask of one schema's roles (`Peg(Pin, ?s)` beside
/// `PulleyOnPin(Plate, Pulley)`): roles fixed to the conjuncts' pieces and features, and the
/// concepts over the roles, which must hold with the schema's `applicable` conditions.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Tie {
    /// Role (without `?`) -> the constant a conjunct puts there.
    pub fixed: Vec<(String, Term)>,
    /// The concepts, over the role variables (`Peg(?p1, ?f1)`), and `?r1 = ?r2` where one
    /// variable of the goal stands in two roles.
    pub lits: Vec<Literal>,
}

/// `conjuncts` that are object concepts of `schema` (declared by its `concept(..)`s), as a
/// [`Tie`] on its roles, and the indices of the conjuncts it took. A concept's arguments are
/// its definition's head variables, which are the schema's roles.
pub fn tie(schema: &Schema, conjuncts: &[Atom]) -> (Tie, Vec<usize>) {
    let mut out = Tie::default();
    let mut used = Vec::new();
    // a variable of the goal -> the role it first stood in
    let mut seen: HashMap<String, String> = HashMap::new();
    for (i, c) in conjuncts.iter().enumerate() {
        let Some(d) = schema.concepts.iter().find(|d| d.head.pred == c.pred && d.head.args.len() == c.args.len()) else { continue };
        out.lits.push(Literal::Pos(Atom::new(d.head.pred.clone(), d.head.args.clone())));
        for (h, t) in d.head.args.iter().zip(&c.args) {
            let Term::Var(role, _) = h else { continue };
            match t {
                Term::Var(u, _) => match seen.get(u) {
                    Some(first) if first != role => out.lits.push(Literal::Cmp { op: crate::lang::ast::CmpOp::Eq, left: Term::Var(first.clone(), Span::default()), right: h.clone(), span: Span::default() }),
                    Some(_) => {}
                    None => {
                        seen.insert(u.clone(), role.clone());
                    }
                },
                other => out.fixed.push((role.clone(), other.clone())),
            }
        }
        used.push(i);
    }
    (out, used)
}

/// Whether the condition on pieces `c` (a static relation or an object concept, its
/// variables free) holds of some pieces of `world`; else the reason: its first condition
/// that fails, as tried.
pub fn static_holds(c: &Atom, world: &World, model: &Model, lib: &Library) -> Result<(), String> {
    let goal = [Literal::Pos(c.clone())];
    let mut engine = static_engine(world, model, lib, &goal)?;
    if !engine.query(&Query { body: goal.to_vec(), span: Span::default() }).map_err(|e| e.to_string())?.is_empty() {
        return Ok(());
    }
    // the definition's body under the conjunct's arguments
    let why = lib
        .clauses()
        .iter()
        .find(|d| d.kind == crate::lang::ast::ClauseKind::Definition && d.head.pred == c.pred && d.head.args.len() == c.args.len())
        .and_then(|d| {
            let env: HashMap<String, Term> = d.head.args.iter().zip(&c.args).filter_map(|(h, t)| if let Term::Var(v, _) = h { Some((v.clone(), t.clone())) } else { None }).collect();
            let body: Vec<Literal> = d.body.iter().map(|l| substitute_literal(l, &env)).collect();
            first_failing(&body, &mut engine).map(|(k, l, at)| format!(": {l} does not hold{}", sources(&body, k, &at)))
        })
        .unwrap_or_default();
    Err(format!("{c} does not hold of this world's pieces{why}"))
}

/// Every binding of the schema's roles under which its `applicable` conditions hold, the
/// goal's pieces fixed; or the reason there is none.
pub fn bindings(schema: &Schema, goal: &Atom, world: &World, model: &Model, lib: &Library) -> Result<Vec<Binding>, String> {
    bindings_with(schema, goal, &Tie::default(), world, model, lib)
}

/// [`bindings`] with the goal's concept conjuncts tied to the roles: their constants fixed,
/// their concepts holding with the `applicable` conditions.
pub fn bindings_with(schema: &Schema, goal: &Atom, tie: &Tie, world: &World, model: &Model, lib: &Library) -> Result<Vec<Binding>, String> {
    let Some(mut fixed) = goal_binding(schema, goal) else {
        return Err(format!("schema {} does not achieve {goal}", schema.id));
    };
    for a in &goal.args {
        if let Term::Sym(p, _) = a {
            if world.find(p).is_none() {
                return Err(format!("the goal names {p}, which is not a piece of this world"));
            }
        }
    }
    for (r, t) in &tie.fixed {
        match fixed.get(r) {
            Some(old) if old.to_string() != t.to_string() => return Err(format!("the goal gives schema {}'s role ?{r} {old}, and a concept conjunct gives it {t}", schema.id)),
            _ => {
                fixed.insert(r.clone(), t.clone());
            }
        }
    }
    let mut body: Vec<Literal> = schema.applicable.first().map(|c: &Clause| c.body.clone()).unwrap_or_default();
    body.extend(tie.lits.iter().cloned());
    let body: Vec<Literal> = body.iter().map(|l| substitute_literal(l, &fixed)).collect();
    let mut engine = static_engine(world, model, lib, &body)?;
    let roles: Vec<Term> = schema.roles.iter().map(|r| fixed.get(r).cloned().unwrap_or_else(|| Term::Var(r.clone(), Span::default()))).collect();
    let q = Query { body: body.clone(), span: Span::default() };
    let answers = if body.is_empty() { Vec::new() } else { engine.query(&q).map_err(|e| e.to_string())? };
    let mut out: Vec<Binding> = Vec::new();
    for a in &answers {
        let map: HashMap<&str, &str> = a.bindings.iter().map(|(k, v)| (k.as_str(), v.as_str())).collect();
        let b: Binding = schema
            .roles
            .iter()
            .zip(&roles)
            .map(|(r, t)| match t {
                Term::Var(v, _) => (r.clone(), map.get(v.as_str()).map(|s| s.to_string()).unwrap_or_default()),
                other => (r.clone(), other.to_string()),
            })
            .collect();
        if !out.contains(&b) {
            out.push(b);
        }
    }
    if body.is_empty() {
        // no conditions: the goal's roles are all there is
        out.push(schema.roles.iter().zip(&roles).map(|(r, t)| (r.clone(), t.to_string())).collect());
    }
    if out.is_empty() {
        return Err(refusal(schema, &body, &fixed, world, &mut engine));
    }
    Ok(out)
}

/// Why no binding exists: the first condition that fails, and for each piece that could take
/// the first open role, the condition it fails and what holds instead.
fn refusal(schema: &Schema, body: &[Literal], fixed: &HashMap<String, Term>, world: &World, engine: &mut Engine) -> String {
    // in the schema's role order, never the map's
    let fixed_text: Vec<String> = schema.roles.iter().filter_map(|r| fixed.get(r).map(|v| format!("?{r} = {v}"))).collect();
    let mut msg = format!("schema {} cannot be used with {}", schema.id, fixed_text.join(", "));
    let open = schema.roles.iter().find(|r| !fixed.contains_key(*r) && role_is_piece(schema, r));
    let Some(open) = open else {
        if let Some((k, l, at)) = first_failing(body, engine) {
            msg.push_str(&format!(": {l} does not hold{}", sources(body, k, &at)));
        }
        return msg;
    };
    // a condition on the goal's own pieces alone fails whatever the open roles take: say that
    // (`body` has the goal's roles substituted already)
    if let Some((k, l, at)) = first_failing(body, engine) {
        if literal_vars(&body[k]).is_empty() {
            msg.push_str(&format!(": {l} does not hold{}{}", instead(&l, engine), sources(body, k, &at)));
            return msg;
        }
    }
    msg.push_str(&format!("; no piece can be ?{open}:"));
    for id in world.piece_ids() {
        let p = world.name(id);
        // a piece the goal already binds is listed too: the distinctness condition names why
        let mut b = fixed.clone();
        b.insert(open.clone(), Term::sym(p));
        let lits: Vec<Literal> = body.iter().map(|l| substitute_literal(l, &b)).collect();
        if let Some((k, l, at)) = first_failing(&lits, engine) {
            msg.push_str(&format!(" {p} fails {l}{}{}{};", instead(&l, engine), measured(&l, engine), sources(&lits, k, &at)));
        }
    }
    msg.trim_end_matches(';').to_string()
}

/// Whether a role stands for a piece (it is the first argument of some condition on pieces).
fn role_is_piece(schema: &Schema, role: &str) -> bool {
    schema.applicable.iter().flat_map(|c| c.body.iter()).any(|l| match l {
        Literal::Pos(a) if relations::is_static(&a.pred) => {
            matches!(a.args.first(), Some(Term::Var(v, _)) if v == role)
        }
        _ => false,
    })
}

/// The first literal whose prefix has no answer: its index, and the literal under the best
/// binding of the prefix before it (that binding too).
fn first_failing(body: &[Literal], engine: &mut Engine) -> Option<(usize, Literal, HashMap<String, Term>)> {
    for k in 1..=body.len() {
        let q = Query { body: body[..k].to_vec(), span: Span::default() };
        if engine.query(&q).map(|a| a.is_empty()).unwrap_or(true) {
            // show it under the best binding of the prefix before it: for a comparison, the
            // one that comes closest to it (the shaft 1 mm short, not the peg's head), else
            // the first
            let before = Query { body: body[..k - 1].to_vec(), span: Span::default() };
            let gap = |b: &HashMap<String, Term>| match substitute_literal(&body[k - 1], b) {
                Literal::Cmp { left, right, .. } => match (value(&left), value(&right)) {
                    (Some(l), Some(r)) => (l - r).abs(),
                    _ => f64::INFINITY,
                },
                _ => 0.0,
            };
            let b: HashMap<String, Term> = if k > 1 {
                engine
                    .query(&before)
                    .ok()
                    .unwrap_or_default()
                    .into_iter()
                    .map(|a| a.values)
                    .min_by(|x, y| gap(x).total_cmp(&gap(y)))
                    .unwrap_or_default()
            } else {
                HashMap::new()
            };
            return Some((k - 1, substitute_literal(&body[k - 1], &b), b));
        }
    }
    None
}

/// For a failing comparison (`body[k]`), the conditions before it that gave its numbers,
/// under the binding `b` it failed with: ` (from shaft_length(Spike, stem, 52), ...)`.
fn sources(body: &[Literal], k: usize, b: &HashMap<String, Term>) -> String {
    if !matches!(body[k], Literal::Cmp { .. }) {
        return String::new();
    }
    let vars = literal_vars(&body[k]);
    let given: Vec<String> = body[..k]
        .iter()
        .filter(|l| matches!(l, Literal::Pos(_)) && literal_vars(l).iter().any(|v| vars.contains(v)))
        .map(|l| substitute_literal(l, b).to_string())
        .collect();
    if given.is_empty() {
        String::new()
    } else {
        format!(" (from {})", given.join(", "))
    }
}

/// What holds in place of a failing condition on pieces: the same fact with its constants after
/// the first two (a fit's class, say) left open.
fn instead(l: &Literal, engine: &mut Engine) -> String {
    let Literal::Pos(a) = l else { return String::new() };
    if a.args.len() < 3 {
        return String::new();
    }
    let open: Vec<Term> = a
        .args
        .iter()
        .enumerate()
        .map(|(i, t)| if i >= 2 && !matches!(t, Term::Var(..)) && i == a.args.len() - 1 { Term::Var(format!("__found{i}"), Span::default()) } else { t.clone() })
        .collect();
    let probe = Atom::new(a.pred.clone(), open.clone());
    let q = Query { body: vec![Literal::Pos(probe.clone())], span: Span::default() };
    match engine.query(&q) {
        Ok(ans) if !ans.is_empty() => {
            let found: Vec<String> = ans
                .iter()
                .map(|x| {
                    let m = &x.values;
                    Atom::new(a.pred.clone(), open.iter().map(|t| substitute(t, m)).collect()).to_string()
                })
                .collect();
            format!(" (holds instead: {})", found.join(", "))
        }
        _ => String::new(),
    }
}

/// The measures a failing condition on a derived relation is decided by
/// ([`relations::decided_by`]), for each piece and feature it names: ` (measured:
/// shaft_radius(Block, shaft, 14.142136), hole_radius(Disc, bore, 13))`.
fn measured(l: &Literal, engine: &mut Engine) -> String {
    let Literal::Pos(a) = l else { return String::new() };
    let Some(rel) = relations::relation(&a.pred) else { return String::new() };
    let pairs: Vec<(&Term, &Term)> = (0..a.args.len().saturating_sub(1))
        .filter(|&i| rel.args.get(i) == Some(&relations::Arg::Piece) && rel.args.get(i + 1) == Some(&relations::Arg::Feature))
        .filter_map(|i| Some((a.args.get(i)?, a.args.get(i + 1)?)))
        .filter(|(p, f)| !matches!(p, Term::Var(..)) && !matches!(f, Term::Var(..)))
        .collect();
    let mut found = Vec::new();
    for m in relations::decided_by(&a.pred) {
        for (p, f) in &pairs {
            let probe = Atom::new(*m, vec![(*p).clone(), (*f).clone(), Term::Var("__measure".into(), Span::default())]);
            let q = Query { body: vec![Literal::Pos(probe.clone())], span: Span::default() };
            for x in engine.query(&q).unwrap_or_default() {
                found.push(Atom::new(*m, probe.args.iter().map(|t| substitute(t, &x.values)).collect()).to_string());
            }
        }
    }
    if found.is_empty() {
        String::new()
    } else {
        format!(" (measured: {})", found.join(", "))
    }
}
