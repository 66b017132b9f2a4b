//! Stratification: the strongly connected components of the predicate dependency graph, in evaluation order, and the negation-through-recursion check.
//!
//! Each component of derived relations is one stratum; Tarjan's algorithm emits a component
//! after every component it depends on, which is the evaluation order. A negated body atom
//! whose relation lies in its head's component makes the program unstratifiable.

use super::program::{Lit, Rule};
use super::{RelId, RuleId, RulesError};

/// One stratum: relations evaluated together, the rules defining them, and the relations of
/// lower strata their rules negate.
#[derive(Clone, Debug)]
pub(crate) struct Stratum {
    pub(crate) rels: Vec<RelId>,
    pub(crate) rules: Vec<RuleId>,
    pub(crate) negated: Vec<RelId>,
}

/// Strata in evaluation order, or the first negation through recursion.
pub(crate) fn stratify(rules: &[Rule], n_rels: usize) -> Result<Vec<Stratum>, RulesError> {
    // edges[h]: relations that rules for h read.
    let mut edges: Vec<Vec<usize>> = vec![Vec::new(); n_rels];
    let mut defined = vec![false; n_rels];
    for r in rules {
        let Some(h) = r.head_rel else { continue };
        defined[h.index()] = true;
        for l in &r.body {
            if let Lit::Atom { rel, .. } = l {
                edges[h.index()].push(rel.index());
            }
        }
    }
    let comps = tarjan(&edges, &defined);
    let mut comp_of = vec![usize::MAX; n_rels];
    for (c, members) in comps.iter().enumerate() {
        for &m in members {
            comp_of[m] = c;
        }
    }
    let mut strata: Vec<Stratum> = comps
        .iter()
        .map(|m| Stratum { rels: m.iter().map(|&i| RelId(i as u32)).collect(), rules: Vec::new(), negated: Vec::new() })
        .collect();
    for (i, r) in rules.iter().enumerate() {
        let Some(h) = r.head_rel else { continue };
        let c = comp_of[h.index()];
        for (li, l) in r.body.iter().enumerate() {
            if let Lit::Atom { rel, negated: true, .. } = l {
                if comp_of[rel.index()] == c {
                    let cycle = cycle_names(&edges, &comp_of, *rel, h, rules);
                    let span = match r.clause.body.get(li) {
                        Some(crate::lang::ast::Literal::Neg(a)) => a.span,
                        _ => r.clause.span,
                    };
                    return Err(RulesError::Unstratifiable { cycle, span: span.into() });
                }
                if !strata[c].negated.contains(rel) {
                    strata[c].negated.push(*rel);
                }
            }
        }
        strata[c].rules.push(RuleId(i as u32));
    }
    Ok(strata)
}

/// "h -> not q -> ... -> h" through the component.
fn cycle_names(edges: &[Vec<usize>], comp_of: &[usize], neg: RelId, head: RelId, rules: &[Rule]) -> String {
    let name = |i: usize| -> String {
        rules
            .iter()
            .find(|r| r.head_rel.map(RelId::index) == Some(i))
            .map(|r| r.clause.head.pred.clone())
            .unwrap_or_else(|| format!("#{i}"))
    };
    // Breadth-first path from `neg` back to `head` inside the component.
    let c = comp_of[head.index()];
    let mut prev = vec![usize::MAX; edges.len()];
    let mut queue = std::collections::VecDeque::from([neg.index()]);
    prev[neg.index()] = neg.index();
    while let Some(u) = queue.pop_front() {
        if u == head.index() {
            break;
        }
        for &v in &edges[u] {
            if comp_of.get(v) == Some(&c) && prev[v] == usize::MAX {
                prev[v] = u;
                queue.push_back(v);
            }
        }
    }
    let mut path = vec![head.index()];
    let mut u = head.index();
    while u != neg.index() && prev[u] != usize::MAX && path.len() <= edges.len() {
        u = prev[u];
        path.push(u);
    }
    path.reverse();
    // path: neg ... head; print head -> not neg -> ... -> head
    let mut s = format!("{} -> not {}", name(head.index()), name(neg.index()));
    for &p in path.iter().skip(1) {
        s.push_str(" -> ");
        s.push_str(&name(p));
    }
    s
}

/// Components of the defined nodes, dependencies first (iterative Tarjan).
fn tarjan(edges: &[Vec<usize>], defined: &[bool]) -> Vec<Vec<usize>> {
    let n = edges.len();
    let mut index = vec![usize::MAX; n];
    let mut low = vec![0; n];
    let mut on_stack = vec![false; n];
    let mut stack = Vec::new();
    let mut comps = Vec::new();
    let mut counter = 0;
    for root in 0..n {
        if !defined[root] || index[root] != usize::MAX {
            continue;
        }
        let mut call: Vec<(usize, usize)> = vec![(root, 0)];
        index[root] = counter;
        low[root] = counter;
        counter += 1;
        stack.push(root);
        on_stack[root] = true;
        while let Some(&mut (u, ref mut next)) = call.last_mut() {
            if let Some(&v) = edges[u].get(*next) {
                *next += 1;
                if !defined[v] {
                    continue;
                }
                if index[v] == usize::MAX {
                    index[v] = counter;
                    low[v] = counter;
                    counter += 1;
                    stack.push(v);
                    on_stack[v] = true;
                    call.push((v, 0));
                } else if on_stack[v] {
                    low[u] = low[u].min(index[v]);
                }
            } else {
                call.pop();
                if let Some(&(p, _)) = call.last() {
                    low[p] = low[p].min(low[u]);
                }
                if low[u] == index[u] {
                    let mut comp = Vec::new();
                    while let Some(w) = stack.pop() {
                        on_stack[w] = false;
                        comp.push(w);
                        if w == u {
                            break;
                        }
                    }
                    comp.sort_unstable();
                    comps.push(comp);
                }
            }
        }
    }
    comps
}
