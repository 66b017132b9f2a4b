//! A rule engine loaded with one episode's facts, for queries: base facts, emulated states, the library's rules, and geometric built-ins.

use crate::vocab::base;
use super::ExplainError;
use crate::vocab::Library;
use crate::emulator::{pose_from_term, simulate};
use crate::knowledge::Episode;
use crate::lang::ast::Atom;
use crate::lang::term::round6;
use crate::rules::{ArgMode, Config, Engine, Value};
use crate::solid::Model;
use std::collections::HashMap;

/// The engine for queries over `ep` (if any): the library's top-level rules and every
/// schema's recognition rules; the episode's base facts (see `base.rs`); its state facts
/// twice, as the emulator writes them (`on(t, p, q)`) and reified (`holds(t, on(p, q))`);
/// and the built-ins
/// - `clearance(p, shaft, q, hole, c)`: hole radius minus shaft radius, mm (inputs p..hole);
/// - `height(t, p, z)`: the z of piece p's frame after command t (inputs t, p).
pub fn episode_engine(ep: Option<&Episode>, lib: &Library) -> Result<Engine, ExplainError> {
    episode_engine_for(ep, lib, None)
}

/// [`episode_engine`] with only the rules the predicates `roots` depend on
/// ([`crate::rules::relevant_clauses`]), all of them when `None`: a query evaluates what it
/// asks for, not every learned concept of the library.
pub fn episode_engine_for(ep: Option<&Episode>, lib: &Library, roots: Option<&[String]>) -> Result<Engine, ExplainError> {
    let mut engine = Engine::new(Config::default().with_budget(lib.budget()));
    let mut facts: Vec<Atom> = Vec::new();
    if let Some(ep) = ep {
        let model = Model::build(&ep.world)?;
        let trace = simulate(&ep.world, &ep.commands)?;
        let mut radii: HashMap<(String, String), f64> = HashMap::new();
        let mut hole_r: HashMap<(String, String), f64> = HashMap::new();
        for id in ep.world.piece_ids() {
            if let Some(pm) = model.piece(id) {
                for s in pm.shafts() {
                    radii.insert((ep.world.name(id).to_string(), s.name.clone()), s.radius);
                }
                for h in pm.holes() {
                    hole_r.insert((ep.world.name(id).to_string(), h.name.clone()), h.radius);
                }
            }
        }
        let sym = |v: &Option<Value>| match v {
            Some(Value::Sym(s)) => Some(s.clone()),
            _ => None,
        };
        engine.register_builtin("clearance", 5, &[ArgMode::In, ArgMode::In, ArgMode::In, ArgMode::In, ArgMode::Out], move |a| {
            let (Some(p), Some(s), Some(q), Some(h)) = (sym(&a[0]), sym(&a[1]), sym(&a[2]), sym(&a[3])) else { return Vec::new() };
            match (radii.get(&(p.clone(), s.clone())), hole_r.get(&(q.clone(), h.clone()))) {
                (Some(rs), Some(rh)) => {
                    let c = round6(rh - rs);
                    vec![vec![Value::Sym(p), Value::Sym(s), Value::Sym(q), Value::Sym(h), Value::Num(c)]]
                }
                _ => Vec::new(),
            }
        })?;
        let mut heights: HashMap<(u32, String), f64> = HashMap::new();
        let states = std::iter::once(&trace.initial).chain(trace.steps.iter().map(|s| &s.facts));
        for (t, state) in states.enumerate() {
            for a in state.iter().filter(|a| a.pred == crate::emulator::facts::POSE && a.args.len() == 3) {
                if let Ok(p) = pose_from_term(&a.args[2]) {
                    heights.insert((t as u32, a.args[1].to_string()), round6(p.translation.vector.z));
                }
            }
        }
        engine.register_builtin("height", 3, &[ArgMode::In, ArgMode::In, ArgMode::Out], move |a| {
            let (Some(Value::Num(t)), Some(Value::Sym(p))) = (&a[0], &a[1]) else { return Vec::new() };
            match heights.get(&(*t as u32, p.clone())) {
                Some(z) => vec![vec![Value::Num(*t), Value::Sym(p.clone()), Value::Num(*z)]],
                None => Vec::new(),
            }
        })?;
        facts.extend(base::static_facts(&ep.world, &model));
        facts.extend(trace.initial.iter().cloned());
        facts.extend(base::holds_facts(0, &trace.initial));
        facts.extend(base::gap_facts(0, &ep.world, &model, &trace.initial));
        let n = trace.steps.len() as u32;
        for (i, step) in trace.steps.iter().enumerate() {
            let t = i as u32 + 1;
            facts.extend(base::command_facts(t, &step.command));
            facts.extend(step.facts.iter().cloned());
            facts.extend(base::holds_facts(t, &step.facts));
            facts.extend(base::gap_facts(t, &ep.world, &model, &step.facts));
        }
        facts.push(base::last_fact(n));
    }
    let mut clauses: Vec<crate::lang::ast::Clause> = lib.rules().to_vec();
    for s in lib.schemata() {
        clauses.extend(s.recognition_rules());
    }
    let refs: Vec<&crate::lang::ast::Clause> = clauses.iter().collect();
    let refs = match roots {
        Some(r) => crate::rules::relevant_clauses(&refs, r.iter().cloned()),
        None => refs,
    };
    engine.add_clauses(&refs)?;
    engine.add_facts(&facts)?;
    Ok(engine)
}
