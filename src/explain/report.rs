//! Printing an explanation (indented tree, JSON, DOT) and answering why a command or piece was needed.

use super::network::{InstanceId, Network, Source};
use super::Explanation;
use std::collections::{BTreeSet, HashMap, VecDeque};
use std::fmt::Write as _;

/// One step of a why-chain.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct WhyStep {
    pub text: String,
}

/// Why a command (or a piece) was needed, or what it did when it was not.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Why {
    pub subject: String,
    pub needed: bool,
    pub chain: Vec<WhyStep>,
}

fn span_text(iv: Option<(u32, u32)>) -> String {
    match iv {
        Some((s, e)) if e < s => format!(" (no command, after {})", e),
        Some((s, e)) if s == e => format!("  [command {s}]"),
        Some((s, e)) => format!("  [commands {s}-{e}]"),
        None => String::new(),
    }
}

fn source_text(net: &Network, s: &Source) -> String {
    match s {
        Source::Internal => "made true within".into(),
        Source::Initial => "given: true from the start".into(),
        Source::Resource => "the gripper's own state".into(),
        Source::By(id) => format!("made true by {}", net.get(*id).text),
        Source::Unexplained(t) => format!("made true by command {t}, which no schema accounts for"),
    }
}

impl Explanation {
    /// The explanation as an indented tree.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "episode {}: goal {} {}", self.episode, self.goal, if self.achieved { "is reached" } else { "is NOT reached" });
        for r in &self.refused {
            let _ = writeln!(s, "refused command: {} {}: {} (the emulator did not execute it; it changed nothing)", r.command, r.text, r.reason);
        }
        if let Some(u) = &self.unmet {
            if let Some(f) = &self.failure {
                let _ = writeln!(s, "failing command: {} {}: {}", f.command, f.text, f.event);
            }
            let _ = writeln!(s, "closest unmet condition: {u}");
            for w in &self.unmet_in_words {
                let _ = writeln!(s, "  in words: {w}");
            }
            return s;
        }
        let net = &self.network;
        let _ = writeln!(s, "{} :=", self.goal);
        let mut printed = BTreeSet::new();
        for r in &net.roots {
            write_instance(&mut s, net, *r, 1, &mut printed);
        }
        // achievers not yet shown, in time order
        let mut rest: Vec<&super::Instance> = net.instances.iter().filter(|i| !printed.contains(&i.id) && net.parents(i.id).is_empty()).collect();
        rest.sort_by_key(|i| i.interval.map(|(a, _)| a).unwrap_or(0));
        if !rest.is_empty() {
            let _ = writeln!(s, "which rest on:");
        }
        for i in rest {
            write_instance(&mut s, net, i.id, 1, &mut printed);
        }
        match self.goal_first_held {
            Some(0) => {
                let _ = writeln!(s, "the goal held from the start (and through the end)");
            }
            Some(t) => {
                let _ = writeln!(s, "the goal first held after command {t} (and through the end)");
            }
            None => {}
        }
        if !self.keeps_goal.is_empty() {
            let _ = writeln!(s, "kept by: {} (without one of them the goal would not hold at the end)", list(&self.keeps_goal));
        }
        let _ = writeln!(s, "needed commands: {}", if self.needed.is_empty() { "none".into() } else { list(&self.needed) });
        for r in &self.redundant {
            let by = r.replacement.clone().unwrap_or_else(|| "nothing".into());
            let _ = writeln!(s, "redundant: {}, replaced by {by}: {}", list(&r.commands), r.why);
        }
        for c in &self.crucial {
            let _ = writeln!(s, "crucial: {}. {}: {}", c.command, self.commands.get(c.command as usize - 1).map_or("", |x| x.as_str()), c.why);
        }
        for u in &self.supports {
            let _ = writeln!(s, "needed as a start: {}, the pose command {} moves on from", u.command, u.for_command);
        }
        let _ = writeln!(s, "not needed: {}", if self.not_needed.is_empty() { "none".into() } else { list(&self.not_needed) });
        let _ = writeln!(s, "pieces of the result: {}", self.pieces.join(", "));
        if !self.joints.is_empty() {
            let _ = writeln!(s, "joints (T = Trans(tx, ty, tz) * Rot(z, rz) * Rot(y, ry) * Rot(x, rx), mm and degrees):");
            for j in &self.joints {
                let _ = writeln!(s, "  {j}");
            }
        }
        s
    }

    /// The timeline of suggestions, activations and cancellations, one line each.
    pub fn trace_text(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "episode {}: suggestions, activations and cancellations", self.episode);
        for e in &self.timeline {
            let _ = writeln!(s, "{e}");
        }
        s
    }

    /// JSON with `goal`, `achieved`, `needed`, `not_needed`, `pieces`, `schemata` and more.
    pub fn to_json(&self) -> serde_json::Value {
        let schemata: Vec<serde_json::Value> = self
            .network
            .instances
            .iter()
            .map(|i| {
                let bindings: serde_json::Map<String, serde_json::Value> =
                    i.bindings.iter().map(|(k, v)| (k.clone(), serde_json::Value::String(v.clone()))).collect();
                let commands: Vec<u32> = match i.interval {
                    Some((a, e)) if a <= e => (a..=e).collect(),
                    _ => Vec::new(),
                };
                serde_json::json!({ "name": i.schema.0, "instance": i.text, "bindings": bindings, "commands": commands, "joint": i.joint })
            })
            .collect();
        serde_json::json!({
            "episode": self.episode,
            "goal": self.goal,
            "achieved": self.achieved,
            "unmet": self.unmet,
            "failure": self.failure,
            "refused": self.refused,
            "unmet_in_words": self.unmet_in_words,
            "needed": self.needed,
            "not_needed": self.not_needed,
            "pieces": self.pieces,
            "schemata": schemata,
            "observations": self.observations,
            "goal_first_held": self.goal_first_held,
            "keeps_goal": self.keeps_goal,
            "timeline": self.timeline,
            "redundant": self.redundant,
            "crucial": self.crucial,
            "supports": self.supports,
            "joints": self.joints.iter().map(|j| j.to_string()).collect::<Vec<_>>(),
            "network": self.network,
        })
    }

    /// The network as a Graphviz digraph: instances, commands (needed ones filled), the goal.
    pub fn to_dot(&self) -> String {
        let q = |t: &str| format!("\"{}\"", t.replace('\\', "\\\\").replace('"', "\\\""));
        let mut s = String::from("digraph explanation {\n  rankdir=BT;\n  node [shape=box, fontname=\"Helvetica\"];\n");
        let _ = writeln!(s, "  goal [label={}, shape=doubleoctagon];", q(&self.goal));
        for i in &self.network.instances {
            let _ = writeln!(s, "  i{} [label={}{}];", i.id.0, q(&i.text), if i.joint { ", style=rounded" } else { "" });
        }
        for (k, text) in self.commands.iter().enumerate() {
            let t = k as u32 + 1;
            let fill = if self.needed.contains(&t) { ", style=filled, fillcolor=\"#cfe8cf\"" } else { ", style=dashed" };
            let _ = writeln!(s, "  c{t} [shape=ellipse, label={}{fill}];", q(&format!("{t}. {text}")));
        }
        for r in &self.network.roots {
            let _ = writeln!(s, "  i{} -> goal;", r.0);
        }
        for i in &self.network.instances {
            for p in &i.parts {
                let _ = writeln!(s, "  i{} -> i{} [style=dashed, label=\"part of\"];", p.0, i.id.0);
            }
            for u in &i.uses {
                if let Source::By(a) = u.source {
                    let _ = writeln!(s, "  i{} -> i{} [label={}];", a.0, i.id.0, q(&u.fluent));
                }
            }
            if i.parts.is_empty() {
                if let Some((a, e)) = i.interval {
                    for t in a..=e {
                        let _ = writeln!(s, "  c{t} -> i{};", i.id.0);
                    }
                }
            }
        }
        s.push_str("}\n");
        s
    }

    /// Why command `t` was needed (the chain up to the goal), or what it did if it was not.
    pub fn why_command(&self, t: u32) -> Option<Why> {
        let text = self.commands.get(t.checked_sub(1)? as usize)?.clone();
        let subject = format!("command {t}: {text}");
        let net = &self.network;
        // a refused command did nothing: its refusal, in the words `explain` lists it with
        if let Some(r) = self.refused.iter().find(|r| r.command == t) {
            let chain = vec![
                WhyStep { text: format!("refused command: {} {}: {}", r.command, r.text, r.reason) },
                WhyStep { text: "the emulator did not execute it, so it changed nothing and does not matter for the goal".into() },
            ];
            return Some(Why { subject, needed: false, chain });
        }
        if !self.achieved {
            return Some(Why {
                subject,
                needed: false,
                chain: vec![WhyStep { text: format!("the goal {} is not reached, so no command is needed for it", self.goal) }],
            });
        }
        // one answer: the explanation's needed set decides, and the chain says why
        if !self.needed.contains(&t) {
            let mut chain = vec![WhyStep { text: format!("it did: {}", self.effect_of(t)) }];
            if let Some(g) = self.goal_first_held.filter(|&g| t > g) {
                chain.push(WhyStep {
                    text: format!("it came after the goal {} first held (after command {g}), and without it the goal still holds at the end, so it does not matter for the goal", self.goal),
                });
            } else if let Some(r) = self.redundant.iter().find(|r| r.replacement.is_none() && r.commands.contains(&t)) {
                chain.push(WhyStep { text: format!("commands {} are redundant, replaced by nothing: {}", list(&r.commands), r.why) });
            } else {
                chain.push(WhyStep {
                    text: format!("no schema instance of the explanation of {} covers it, and none of what it made true is used, so it does not matter for the goal", self.goal),
                });
            }
            return Some(Why { subject, needed: false, chain });
        }
        if let Some(g) = self.goal_first_held.filter(|&g| t > g) {
            let chain = vec![
                WhyStep { text: format!("it did: {}", self.effect_of(t)) },
                WhyStep { text: format!("the goal {} first held after command {g}, but without this command it would not hold at the end: it keeps the goal", self.goal) },
            ];
            return Some(Why { subject, needed: true, chain });
        }
        // a motion a needed relative motion moves on from
        if let Some(u) = self.supports.iter().find(|u| u.command == t) {
            let next = self.commands.get(u.for_command as usize - 1).cloned().unwrap_or_default();
            let mut chain = vec![
                WhyStep { text: format!("it did: {}", self.effect_of(t)) },
                WhyStep { text: format!("command {} ({next}) moves on from the pose it reached, so without it command {} would start elsewhere", u.for_command, u.for_command) },
            ];
            if let Some(w) = self.why_command(u.for_command) {
                chain.extend(w.chain);
            }
            return Some(Why { subject, needed: true, chain });
        }
        // the innermost instance covering t
        let inner = net
            .instances
            .iter()
            .filter(|i| i.interval.is_some_and(|(a, e)| a <= t && t <= e))
            .min_by_key(|i| i.interval.map(|(a, e)| e - a).unwrap_or(u32::MAX));
        let Some(inner) = inner else {
            let mut chain = vec![WhyStep { text: format!("it did: {}", self.effect_of(t)) }];
            chain.push(WhyStep {
                text: format!("no schema instance of the explanation of {} covers it, and none of what it made true is used, so it does not matter for the goal", self.goal),
            });
            return Some(Why { subject, needed: false, chain });
        };
        let mut chain = vec![WhyStep { text: format!("it is {}{}", inner.text, span_text(inner.interval)) }];
        let path = path_to_goal(net, inner.id);
        // Up to the last task instance; then every joint it feeds, then the joints' own chain.
        let first_joint = path.iter().position(|(n, _)| net.get(*n).joint);
        match first_joint {
            Some(k) => {
                for (_, label) in &path[..k] {
                    chain.push(WhyStep { text: label.clone() });
                }
                let last_task = if k == 0 { inner.id } else { path[k - 1].0 };
                let mut joints: Vec<(InstanceId, String)> = net.consumers(last_task).into_iter().filter(|(c, _)| net.get(*c).joint).collect();
                joints.sort_by(|a, b| a.1.cmp(&b.1));
                joints.dedup();
                let mut reached: Vec<InstanceId> = Vec::new();
                for (j, f) in &joints {
                    chain.push(WhyStep { text: format!("which made {f} true, used by {}", net.get(*j).text) });
                    reached.push(*j);
                }
                // joints composing into joints, up to the goal's
                let mut frontier = reached.clone();
                while let Some(j) = frontier.pop() {
                    for p in net.parents(j) {
                        if !reached.contains(&p) {
                            let kids: Vec<String> = net.get(p).parts.iter().filter(|c| reached.contains(c)).map(|c| net.get(*c).text.clone()).collect();
                            chain.push(WhyStep { text: format!("{} compose into {}", kids.join(" and "), net.get(p).text) });
                            reached.push(p);
                            frontier.push(p);
                        }
                    }
                }
            }
            None => {
                for (_, label) in path {
                    chain.push(WhyStep { text: label });
                }
            }
        }
        chain.push(WhyStep { text: format!("which the goal {} is defined by", self.goal) });
        for r in self.redundant.iter().filter(|r| r.commands.contains(&t)) {
            let by = r.replacement.clone().unwrap_or_else(|| "nothing".into());
            chain.push(WhyStep { text: format!("but commands {} are redundant, replaced by {by}: {}", list(&r.commands), r.why) });
        }
        for c in self.crucial.iter().filter(|c| c.command == t) {
            chain.push(WhyStep { text: format!("and it is crucial: {}", c.why) });
        }
        Some(Why { subject, needed: true, chain })
    }

    /// Why piece `p` is part of the result, or what part it played if it is not.
    pub fn why_piece(&self, p: &str) -> Why {
        let net = &self.network;
        let involved: Vec<&super::Instance> = net.instances.iter().filter(|i| i.bindings.iter().any(|(_, v)| v == p)).collect();
        if self.pieces.iter().any(|x| x == p) {
            let joint = involved.iter().find(|i| i.joint).or(involved.first());
            let mut chain = Vec::new();
            if let Some(j) = joint {
                chain.push(WhyStep { text: format!("{p} is a link of {}", j.text) });
                for (_, s) in path_to_goal(net, j.id) {
                    chain.push(WhyStep { text: s });
                }
            }
            chain.push(WhyStep { text: format!("which the goal {} is defined by", self.goal) });
            return Why { subject: format!("piece {p}"), needed: true, chain };
        }
        let mut chain = Vec::new();
        if involved.is_empty() {
            chain.push(WhyStep { text: format!("{p} appears in no schema instance of the explanation") });
        } else {
            for i in involved {
                chain.push(WhyStep { text: format!("{p} takes part in {}{}", i.text, span_text(i.interval)) });
            }
            chain.push(WhyStep { text: format!("but no joint of the result involves {p}: it is not part of {}", self.goal) });
        }
        Why { subject: format!("piece {p}"), needed: false, chain }
    }

    /// What command t changed, from the emulator's states.
    pub(crate) fn effect_of(&self, t: u32) -> String {
        if let Some(e) = t.checked_sub(1).and_then(|i| self.effects.get(i as usize)) {
            return e.clone();
        }
        let Some(trace) = &self.trace else { return "(no trace)".into() };
        let before: &[crate::lang::ast::Atom] = if t == 1 { &trace.initial } else { &trace.steps[t as usize - 2].facts };
        let Some(step) = trace.steps.get(t as usize - 1) else { return "(no such step)".into() };
        let b: BTreeSet<String> = before.iter().map(|a| crate::vocab::untimed_term(a).to_string()).collect();
        let a: BTreeSet<String> = step.facts.iter().map(|a| crate::vocab::untimed_term(a).to_string()).collect();
        let added: Vec<&String> = a.difference(&b).filter(|f| !f.starts_with("hotspot(")).collect();
        let moved_hotspot = a.iter().any(|f| f.starts_with("hotspot(")) && a.difference(&b).any(|f| f.starts_with("hotspot("));
        let mut parts = vec![step.report.to_string()];
        if moved_hotspot {
            parts.push("moved the gripper".into());
        }
        if !added.is_empty() {
            parts.push(format!("made true {}", added.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", ")));
        }
        parts.join("; ")
    }
}

/// The shortest chain from `from` to a root of the network: "part of X", "which made F true, used by Y".
fn path_to_goal(net: &Network, from: InstanceId) -> Vec<(InstanceId, String)> {
    let roots: BTreeSet<InstanceId> = net.roots.iter().copied().collect();
    let mut prev: HashMap<InstanceId, (InstanceId, String)> = HashMap::new();
    let mut queue = VecDeque::from([from]);
    let mut seen = BTreeSet::from([from]);
    let mut end = None;
    while let Some(x) = queue.pop_front() {
        if roots.contains(&x) {
            end = Some(x);
            break;
        }
        let mut next: Vec<(InstanceId, String)> = net.parents(x).into_iter().map(|p| (p, format!("part of {}{}", net.get(p).text, span_text(net.get(p).interval)))).collect();
        for (c, f) in net.consumers(x) {
            next.push((c, format!("which made {f} true, used by {}{}", net.get(c).text, span_text(net.get(c).interval))));
        }
        for (n, label) in next {
            if seen.insert(n) {
                prev.insert(n, (x, label));
                queue.push_back(n);
            }
        }
    }
    let mut steps = Vec::new();
    let mut cur = match end {
        Some(e) => e,
        None => return steps,
    };
    while cur != from {
        let Some((p, label)) = prev.get(&cur) else { break };
        steps.push((cur, label.clone()));
        cur = *p;
    }
    steps.reverse();
    steps
}

fn write_instance(s: &mut String, net: &Network, id: InstanceId, depth: usize, printed: &mut BTreeSet<InstanceId>) {
    let pad = "  ".repeat(depth);
    let i = net.get(id);
    if !printed.insert(id) {
        let _ = writeln!(s, "{pad}{} (see above)", i.text);
        return;
    }
    let _ = writeln!(s, "{pad}{}{}", i.text, span_text(i.interval));
    for c in &i.conditions {
        if !c.contains("?") && !c.contains(" = ") {
            let _ = writeln!(s, "{pad}  if {c}");
        }
    }
    let mut shown: Vec<(&str, &Source)> = Vec::new();
    for u in &i.uses {
        if u.source == Source::Internal || shown.contains(&(u.fluent.as_str(), &u.source)) {
            continue;
        }
        shown.push((u.fluent.as_str(), &u.source));
        let _ = writeln!(s, "{pad}  needs {} (at {}): {}", u.fluent, u.at, source_text(net, &u.source));
    }
    for p in &i.parts {
        write_instance(s, net, *p, depth + 1, printed);
    }
}

/// Command numbers in words, runs compressed: `1-4, 7, 9-11`.
pub fn list(xs: &[u32]) -> String {
    let mut out: Vec<String> = Vec::new();
    let mut i = 0;
    while i < xs.len() {
        let mut j = i;
        while j + 1 < xs.len() && xs[j + 1] == xs[j] + 1 {
            j += 1;
        }
        out.push(if i == j { xs[i].to_string() } else { format!("{}-{}", xs[i], xs[j]) });
        i = j + 1;
    }
    out.join(", ")
}
