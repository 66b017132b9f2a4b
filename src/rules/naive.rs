//! The oracle: naive bottom-up evaluation from scratch over plain sets, with no indexes, no deltas and no incrementality.
//!
//! Every round joins each rule against the whole of every relation and adds what is new, until
//! a round adds nothing; strata run in order. Tests assert the fast evaluator equals it.

use std::collections::BTreeSet;

use super::builtin::Builtins;
use super::eval::{build, compare, match_pat};
use super::program::{Rule, Step};
use super::strata::Stratum;
use super::value::{Interner, ValueId};

/// The model of `rules` over `base` (one set of tuples per relation).
pub(crate) fn evaluate(
    rules: &[Rule],
    strata: &[Stratum],
    mut rels: Vec<BTreeSet<Vec<ValueId>>>,
    interner: &mut Interner,
    builtins: &Builtins,
) -> Vec<BTreeSet<Vec<ValueId>>> {
    for s in strata {
        loop {
            let mut new: Vec<(usize, Vec<ValueId>)> = Vec::new();
            for rid in &s.rules {
                let Some(rule) = rules.get(rid.index()) else { continue };
                let Some(head) = rule.head_rel else { continue };
                let mut binding = vec![ValueId::NONE; rule.var_names.len()];
                let mut found = Vec::new();
                solve(&rule.plan.steps, &rels, interner, builtins, &mut binding, &mut found);
                for b in found {
                    let t: Option<Vec<ValueId>> = rule.head.iter().map(|p| build(p, &b, interner)).collect();
                    if let Some(t) = t {
                        if !rels[head.index()].contains(&t) {
                            new.push((head.index(), t));
                        }
                    }
                }
            }
            if new.is_empty() {
                break;
            }
            for (r, t) in new {
                rels[r].insert(t);
            }
        }
    }
    rels
}

/// All complete bindings of `steps` (nested loops over whole relations).
fn solve(
    steps: &[Step],
    rels: &[BTreeSet<Vec<ValueId>>],
    interner: &mut Interner,
    builtins: &Builtins,
    binding: &mut Vec<ValueId>,
    out: &mut Vec<Vec<ValueId>>,
) {
    let Some((step, rest)) = steps.split_first() else {
        out.push(binding.clone());
        return;
    };
    let saved = binding.clone();
    let mut trail = Vec::new();
    match step {
        Step::Atom { rel, args, .. } => {
            for t in &rels[rel.index()] {
                if args.iter().zip(t).all(|(p, &v)| match_pat(p, v, binding, &mut trail, interner)) {
                    solve(rest, rels, interner, builtins, binding, out);
                }
                binding.clone_from(&saved);
            }
        }
        Step::Neg { rel, args } => {
            let t: Option<Vec<ValueId>> = args.iter().map(|p| build(p, binding, interner)).collect();
            if t.is_some_and(|t| !rels[rel.index()].contains(&t)) {
                solve(rest, rels, interner, builtins, binding, out);
            }
        }
        Step::Builtin { id, args, negated } => {
            let Some(b) = builtins.get(*id) else { return };
            let ids: Vec<Option<ValueId>> = args.iter().map(|p| build(p, binding, interner)).collect();
            let call: Vec<_> = ids.iter().map(|v| v.map(|v| interner.get(v))).collect();
            let results: Vec<Vec<ValueId>> = (b.f)(&call)
                .iter()
                .filter(|t| t.len() == args.len())
                .filter_map(|t| t.iter().map(|v| interner.value(v)).collect())
                .collect();
            if *negated {
                let want: Option<Vec<ValueId>> = ids.into_iter().collect();
                if want.is_some_and(|w| !results.contains(&w)) {
                    solve(rest, rels, interner, builtins, binding, out);
                }
                return;
            }
            for t in results {
                if args.iter().zip(&t).all(|(p, &v)| match_pat(p, v, binding, &mut trail, interner)) {
                    solve(rest, rels, interner, builtins, binding, out);
                }
                binding.clone_from(&saved);
            }
        }
        Step::Test { op, left, right } => {
            if let (Some(a), Some(b)) = (build(left, binding, interner), build(right, binding, interner)) {
                if compare(interner, *op, a, b) {
                    solve(rest, rels, interner, builtins, binding, out);
                }
            }
        }
        Step::Bind { target, expr } => {
            if let Some(v) = build(expr, binding, interner) {
                if match_pat(target, v, binding, &mut trail, interner) {
                    solve(rest, rels, interner, builtins, binding, out);
                }
                binding.clone_from(&saved);
            }
        }
    }
}
