//! The joints of an explanation as mechanism schemata: hooks, transform variables and bounds, checked against the poses after the command from which the goal held.

use super::network::{InstanceId, Network};
use crate::emulator::{pose_from_term, Trace};
use crate::lang::ast::Term;
use crate::lang::term::match_all;
use crate::vocab::{untimed_term, Library};
use crate::mechanism::{feature_frame, joint_types, shaft_hook, End, Hook, Joint, Range, Var};
use crate::solid::Model;
use crate::world::{Pose, World};
use nalgebra::Vector3;
use std::collections::HashMap;

/// Every fluent the instance and its parts used.
fn used_fluents(net: &Network, id: InstanceId, out: &mut Vec<Term>) {
    let i = net.get(id);
    for u in &i.uses {
        if !out.contains(&u.term) {
            out.push(u.term.clone());
        }
    }
    for p in &i.parts {
        used_fluents(net, *p, out);
    }
}

fn hook_parts(t: &Term, b: &HashMap<String, Term>) -> Option<(String, String)> {
    let Term::Compound(_, args, _) = t else { return None };
    let resolve = |x: &Term| match x {
        Term::Var(v, _) => b.get(v).map(|t| t.to_string()),
        other => Some(other.to_string()),
    };
    Some((resolve(args.first()?)?, resolve(args.get(1)?)?))
}

/// The joints of the network's joint instances, with their transforms checked.
///
/// A joint instance becomes a [`Joint`] only when everything its mechanism needs is there;
/// otherwise it is skipped, on purpose, and stays in the network as a recognised joint
/// without a checked transform:
/// - its schema writes no `transform(..)` or names no `joint_type` (a joint that is not a
///   mechanism, such as a plain resting contact);
/// - the transform's `given` patterns match none of the fluents the instance used, or its
///   hooks name a piece with no final pose or a feature the solid model does not have (the
///   schema and the world disagree; the recognition itself stands).
///
/// A bound whose variable is not a transform variable, or whose pattern matches no final
/// state fact (no travel to measure), is left open (the range is unbounded there).
/// The poses are those after command `at`, the step at which the joints were proved.
pub fn joints(net: &Network, lib: &Library, world: &World, model: &Model, trace: &Trace, at: u32) -> Vec<Joint> {
    let types = joint_types(lib.clauses());
    let last = if at == 0 { &trace.initial } else { trace.steps.get(at as usize - 1).map_or(&trace.initial, |s| &s.facts) };
    let poses: HashMap<String, Pose> = last
        .iter()
        .filter(|a| a.pred == crate::emulator::facts::POSE && a.args.len() == 3)
        .filter_map(|a| Some((a.args[1].to_string(), pose_from_term(&a.args[2]).ok()?)))
        .collect();
    let state: Vec<Term> = last.iter().map(untimed_term).collect();
    let mut out = Vec::new();
    for inst in net.instances.iter().filter(|i| i.joint) {
        let Some(schema) = lib.schema(&inst.schema.0) else { continue };
        let Some((from, to, given)) = &schema.transform else { continue };
        let Some(ty) = types.iter().find(|t| t.name == schema.id.0) else { continue };
        let roles: HashMap<String, Term> = inst.bindings.iter().map(|(r, v)| (r.clone(), Term::sym(v.clone()))).collect();
        let mut used = Vec::new();
        used_fluents(net, inst.id, &mut used);
        let Some(b) = match_all(given, &used, &roles) else { continue };
        let (Some((fp, ff)), Some((tp, tf))) = (hook_parts(from, &b), hook_parts(to, &b)) else { continue };
        let (Some(fpose), Some(tpose)) = (poses.get(&fp), poses.get(&tp)) else { continue };
        let (Some((fframe, _)), Some((tframe, _))) = (feature_frame(world, model, &fp, &ff, fpose), feature_frame(world, model, &tp, &tf, tpose)) else {
            continue;
        };
        let along = fframe.rotation * Vector3::z();
        let tframe = shaft_hook(&tframe, &along);
        let offsets: Vec<Var> = schema.offsets.iter().filter_map(|o| Var::ALL.into_iter().find(|v| v.name() == o)).collect();
        let zero: Vec<Var> = Var::ALL.into_iter().filter(|v| !offsets.contains(v)).collect();
        let observed = crate::mechanism::variables(&fframe, &tframe);
        let mut ranges = Vec::new();
        for (var, pat) in &schema.bounds {
            let Some(v) = Var::ALL.into_iter().find(|x| x.name() == var) else { continue };
            let Some(tb) = match_all(std::slice::from_ref(pat), &state, &b) else { continue };
            let num = |n: &str| match tb.get(n) {
                Some(Term::Num(x, _)) => Some(*x),
                _ => None,
            };
            let hard = |n: &str| matches!(tb.get(n), Some(Term::Sym(k, _)) if k == "hard");
            let Term::Compound(_, pa, _) = pat else { continue };
            let names: Vec<String> = pa.iter().map(|t| if let Term::Var(n, _) = t { n.clone() } else { String::new() }).collect();
            let (Some(lo), Some(hi)) = (num(&names[4]), num(&names[6])) else { continue };
            let x0 = observed[Var::ALL.iter().position(|k| *k == v).unwrap_or(0)];
            // the hole slides d in [lo, hi] toward the shaft's root, which moves the shaft's
            // hook by -d along the hole hook's Z
            ranges.push((v, Range { lo: Some(End { value: x0 - hi, hard: hard(&names[7]) }), hi: Some(End { value: x0 - lo, hard: hard(&names[5]) }) }));
        }
        let joint = Joint::new(
            ty,
            Hook { piece: fp, feature: ff, frame: fframe },
            Hook { piece: tp, feature: tf, frame: tframe },
            &zero,
            &ranges,
            &world.tolerances,
        );
        out.push(joint);
    }
    out
}
