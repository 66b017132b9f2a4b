//! Draws an explanation network as a layered, byte-stable SVG: commands at the bottom, task instances above them (innermost lowest), joints above those, the goal on top.
//!
//! Rows, bottom to top: the episode's commands (needed ones filled and bold, the others
//! dashed and grey); the task instances by height (a task with no task parts is on the
//! first row, a task on the row above its highest part); the joint instances the same way;
//! the goal. Given facts (fluents true from the start, and the static fits and dimensions an
//! instance's constraints checked) are small ellipses at the left of the box they feed.
//!
//! A task's preferred place is over the middle of its commands; a joint's and the goal's,
//! the mean of what feeds them from below. Each row is ordered by preferred place (then
//! first command, then text) and its boxes pushed apart as little as possible (isotonic
//! regression over the row's order), so the drawing depends on nothing but the input.
//! Edges: command -> the innermost instances covering it; part -> whole (dashed); achiever
//! -> user (a curve labelled with the fluents it made true); given -> user; roots -> goal.
//! Edges meeting one side of a box are spread along it in the order of their other ends.
//! Text widths are estimated per character; every number is rounded to 0.1 px. Written with
//! the one SVG writer, [`crate::markup::Svg`] (apostrophes escaped, as this drawing always has).

use super::network::{InstanceId, Network, Source};
use crate::lang::ast::Literal;
use crate::vocab::relations;
use super::Explanation;
use std::collections::{BTreeMap, BTreeSet};
use crate::markup::{PathData, PathStyle, Quotes, Svg};

/// The explanation network of `x` as a self-contained SVG document.
pub fn to_svg(x: &Explanation) -> String {
    let mut d = Diagram::default();
    d.build(x);
    d.place();
    d.write(x)
}

const FONT: f64 = 11.0;
/// Estimated advance of one character at `FONT` (bold: `CHAR_W_BOLD`).
const CHAR_W: f64 = 6.5;
const CHAR_W_BOLD: f64 = 7.1;
const LINE_H: f64 = 14.0;
const PAD_X: f64 = 8.0;
const PAD_Y: f64 = 6.0;
const MARGIN: f64 = 20.0;
const HEADER: f64 = 44.0;
/// Horizontal gap between boxes of one row, and vertical gap between rows.
const GAP_X: f64 = 16.0;
const GAP_Y: f64 = 84.0;
/// Height of a given-fact ellipse.
const BAND: f64 = 22.0;
/// Space between a given-fact ellipse and the box it feeds.
const GIVEN_GAP: f64 = 14.0;
const WRAP_COMMAND: usize = 28;
const WRAP_INSTANCE: usize = 56;

#[derive(Clone, Debug, PartialEq)]
enum Kind {
    Command { index: u32, needed: bool },
    Task(InstanceId),
    Joint(InstanceId),
    Given,
    Goal,
}

#[derive(Clone, Debug)]
struct Node {
    kind: Kind,
    /// Visible lines; the first is the heading.
    lines: Vec<String>,
    /// Full text (a tooltip).
    title: String,
    row: usize,
    /// Order key within the row after the preferred place.
    key: (u32, String),
    /// Commands covered (tasks).
    span: Option<(u32, u32)>,
    w: f64,
    h: f64,
    /// Centre.
    x: f64,
    y: f64,
}

impl Node {
    fn left(&self) -> f64 {
        self.x - self.w / 2.0
    }
    fn right(&self) -> f64 {
        self.x + self.w / 2.0
    }
    fn top(&self) -> f64 {
        self.y - self.h / 2.0
    }
    fn bottom(&self) -> f64 {
        self.y + self.h / 2.0
    }
}

#[derive(Clone, Debug, PartialEq)]
enum EdgeKind {
    Covers { needed: bool },
    PartOf,
    /// The fluents the source made true for the target.
    Achieves(Vec<String>),
    Unexplained(Vec<String>),
    Uses,
    Defines,
}

#[derive(Clone, Debug)]
struct Edge {
    from: usize,
    to: usize,
    kind: EdgeKind,
}

#[derive(Default)]
struct Diagram {
    nodes: Vec<Node>,
    edges: Vec<Edge>,
    /// Number of rows (commands = 0, goal = last).
    rows: usize,
    /// The given-fact ellipses attached to the left of each user box.
    attached: BTreeMap<usize, Vec<usize>>,
    width: f64,
    height: f64,
}

impl Diagram {
    fn build(&mut self, x: &Explanation) {
        let net = &x.network;
        let needed: BTreeSet<u32> = x.needed.iter().copied().collect();
        let command_node = self.add_commands(x, &needed);
        let (inst_node, instance_rows) = self.add_instances(net);
        self.rows = 1 + instance_rows + 1;
        let goal = self.add_goal(x);
        self.add_covers(net, &command_node, &inst_node, &needed);
        self.add_links(net, &command_node, &inst_node);
        for r in &net.roots {
            self.edges.push(Edge { from: inst_node[r], to: goal, kind: EdgeKind::Defines });
        }
    }

    /// The commands, row 0; their nodes by command number.
    fn add_commands(&mut self, x: &Explanation, needed: &BTreeSet<u32>) -> BTreeMap<u32, usize> {
        let mut command_node = BTreeMap::new();
        for (k, text) in x.commands.iter().enumerate() {
            let index = k as u32 + 1;
            let is_needed = needed.contains(&index);
            let lines = wrap(&format!("{index}. {text}"), WRAP_COMMAND);
            command_node.insert(index, self.nodes.len());
            self.push(Kind::Command { index, needed: is_needed }, lines, format!("command {index}: {text}"), 0, (index, String::new()), is_needed);
        }
        command_node
    }

    /// The instances: tasks by height over their task parts from row 1, joints above them by
    /// height over their other parts; their nodes, and the number of rows they take.
    fn add_instances(&mut self, net: &Network) -> (BTreeMap<InstanceId, usize>, usize) {
        let is_task = |id: InstanceId| is_task(net, id);
        let mut task_h: BTreeMap<InstanceId, usize> = BTreeMap::new();
        let mut joint_h: BTreeMap<InstanceId, usize> = BTreeMap::new();
        for i in &net.instances {
            if is_task(i.id) {
                height_of(i.id, &|p| net.get(p).parts.iter().copied().filter(|&q| is_task(q)).collect(), &mut task_h, 0);
            } else {
                height_of(i.id, &|p| net.get(p).parts.iter().copied().filter(|&q| !is_task(q)).collect(), &mut joint_h, 0);
            }
        }
        let task_rows = task_h.values().max().map_or(0, |m| m + 1);
        let joint_rows = joint_h.values().max().map_or(0, |m| m + 1);
        let mut inst_node = BTreeMap::new();
        for i in &net.instances {
            let (row, kind) = if is_task(i.id) { (1 + task_h[&i.id], Kind::Task(i.id)) } else { (1 + task_rows + joint_h[&i.id], Kind::Joint(i.id)) };
            let heading = format!("{}({})", i.schema.0, i.bindings.iter().map(|(_, v)| v.as_str()).collect::<Vec<_>>().join(", "));
            let mut lines = wrap(&heading, WRAP_INSTANCE);
            match i.interval {
                Some((s, e)) if e < s => lines.push(format!("no command, after {e}")),
                Some((s, e)) if s == e => lines.push(format!("command {s}")),
                Some((s, e)) => lines.push(format!("commands {s}-{e}")),
                None => {}
            }
            let start = i.interval.map_or(0, |(s, _)| s);
            inst_node.insert(i.id, self.nodes.len());
            self.push(kind, lines, i.text.clone(), row, (start, i.text.clone()), false);
            if let Some(n) = self.nodes.last_mut() {
                n.span = i.interval;
            }
        }
        (inst_node, task_rows + joint_rows)
    }

    /// The goal, in the top row.
    fn add_goal(&mut self, x: &Explanation) -> usize {
        let goal_row = self.rows - 1;
        let mut goal_lines = wrap(&x.goal, WRAP_INSTANCE);
        goal_lines.push(if x.achieved { "goal: reached".to_string() } else { "goal: NOT reached".to_string() });
        if let Some(u) = &x.unmet {
            goal_lines.extend(wrap(u, 2 * WRAP_INSTANCE));
        }
        let goal = self.nodes.len();
        self.push(Kind::Goal, goal_lines, format!("goal {}", x.goal), goal_row, (0, String::new()), true);

        goal
    }

    /// Each command to the innermost task instances covering it.
    fn add_covers(&mut self, net: &Network, command_node: &BTreeMap<u32, usize>, inst_node: &BTreeMap<InstanceId, usize>, needed: &BTreeSet<u32>) {
        for (&t, &c) in command_node {
            let covering: Vec<&super::Instance> = net.instances.iter().filter(|i| is_task(net, i.id) && i.interval.is_some_and(|(a, e)| a <= t && t <= e)).collect();
            let Some(span) = covering.iter().filter_map(|i| i.interval.map(|(a, e)| e - a)).min() else { continue };
            for i in covering.iter().filter(|i| i.interval.is_some_and(|(a, e)| e - a == span)) {
                self.edges.push(Edge { from: c, to: inst_node[&i.id], kind: EdgeKind::Covers { needed: needed.contains(&t) } });
            }
        }
    }

    /// Parts, achievers (and commands no schema accounts for), and one ellipse per given
    /// fluent and user, at the user's left.
    fn add_links(&mut self, net: &Network, command_node: &BTreeMap<u32, usize>, inst_node: &BTreeMap<InstanceId, usize>) {
        let mut givens: BTreeMap<usize, BTreeSet<(String, &'static str)>> = BTreeMap::new();
        let mut seen = BTreeSet::new();
        for i in &net.instances {
            let me = inst_node[&i.id];
            for (c, _) in i.conditions.iter().zip(&i.condition_literals).filter(|(_, l)| is_static_constraint(l)) {
                givens.entry(me).or_default().insert((c.clone(), "static"));
            }
            for p in &i.parts {
                if seen.insert((inst_node[p], me, String::new())) {
                    self.edges.push(Edge { from: inst_node[p], to: me, kind: EdgeKind::PartOf });
                }
            }
            for u in &i.uses {
                match u.source {
                    Source::By(a) => self.achieve(inst_node[&a], me, &u.fluent, false),
                    Source::Unexplained(t) => {
                        if let Some(&c) = command_node.get(&t) {
                            self.achieve(c, me, &u.fluent, true);
                        }
                    }
                    Source::Initial => {
                        givens.entry(me).or_default().insert((u.fluent.clone(), "given"));
                    }
                    Source::Internal | Source::Resource => {}
                }
            }
        }
        for (user, fluents) in givens {
            let row = self.nodes[user].row;
            let mut shown = BTreeSet::new();
            for (fluent, what) in fluents {
                if !shown.insert(fluent.clone()) {
                    continue;
                }
                let g = self.nodes.len();
                self.push(Kind::Given, vec![fluent.clone()], format!("{what}: {fluent}"), row, (0, fluent.clone()), false);
                self.attached.entry(user).or_default().push(g);
                self.edges.push(Edge { from: g, to: user, kind: EdgeKind::Uses });
            }
        }
    }

    /// Add `fluent` to the achiever edge `from -> to`, making the edge if there is none.
    fn achieve(&mut self, from: usize, to: usize, fluent: &str, unexplained: bool) {
        for e in self.edges.iter_mut().filter(|e| e.from == from && e.to == to) {
            if let EdgeKind::Achieves(fs) | EdgeKind::Unexplained(fs) = &mut e.kind {
                if !fs.iter().any(|f| f == fluent) {
                    fs.push(fluent.to_string());
                }
                return;
            }
        }
        let fs = vec![fluent.to_string()];
        let kind = if unexplained { EdgeKind::Unexplained(fs) } else { EdgeKind::Achieves(fs) };
        self.edges.push(Edge { from, to, kind });
    }

    fn push(&mut self, kind: Kind, lines: Vec<String>, title: String, row: usize, key: (u32, String), bold: bool) {
        let (w, h) = if kind == Kind::Given {
            (text_w(&lines[0], false) + 2.0 * PAD_X + 6.0, BAND)
        } else {
            let widest = lines.iter().enumerate().map(|(k, l)| text_w(l, bold || k == 0 && !matches!(kind, Kind::Command { .. }))).fold(0.0, f64::max);
            (widest + 2.0 * PAD_X, lines.len() as f64 * LINE_H + 2.0 * PAD_Y)
        };
        self.nodes.push(Node { kind, lines, title, row, key, span: None, w, h, x: 0.0, y: 0.0 });
    }

    /// Give every node its place: rows top-down, then x row by row from the bottom.
    fn place(&mut self) {
        // x: commands left to right
        let mut cursor = MARGIN;
        for n in self.nodes.iter_mut().filter(|n| matches!(n.kind, Kind::Command { .. })) {
            n.x = cursor + n.w / 2.0;
            cursor += n.w + GAP_X;
        }
        let command_x: BTreeMap<u32, f64> = self
            .nodes
            .iter()
            .filter_map(|n| match n.kind {
                Kind::Command { index, .. } => Some((index, n.x)),
                _ => None,
            })
            .collect();
        let middle = if command_x.is_empty() { MARGIN + 100.0 } else { (MARGIN + cursor - GAP_X) / 2.0 };
        for row in 1..self.rows {
            // each box with its column of givens on the left is one cluster
            let members: Vec<usize> = (0..self.nodes.len()).filter(|&k| self.nodes[k].row == row && self.nodes[k].kind != Kind::Given).collect();
            let columns: BTreeMap<usize, f64> =
                members.iter().map(|&k| (k, self.attached.get(&k).map_or(0.0, |gs| gs.iter().map(|&g| self.nodes[g].w).fold(0.0, f64::max) + GIVEN_GAP))).collect();
            let column = |k: usize| columns[&k];
            let mut wanted: Vec<(f64, usize)> = members.iter().map(|&k| (self.preferred(k, &command_x).unwrap_or(middle) - column(k) / 2.0, k)).collect();
            wanted.sort_by(|a, b| a.0.total_cmp(&b.0).then_with(|| self.nodes[a.1].key.cmp(&self.nodes[b.1].key)));
            let widths: Vec<f64> = wanted.iter().map(|&(_, k)| self.nodes[k].w + column(k)).collect();
            let xs = spread(&wanted.iter().map(|w| w.0).collect::<Vec<_>>(), &widths, GAP_X);
            for ((_, k), x) in wanted.iter().zip(xs) {
                let col = column(*k);
                self.nodes[*k].x = x + col / 2.0;
                let left = self.nodes[*k].left();
                for &g in self.attached.get(k).map(Vec::as_slice).unwrap_or(&[]) {
                    self.nodes[g].x = left - col + (col - GIVEN_GAP) / 2.0;
                }
            }
        }
        // shift right so nothing starts left of the margin
        let min_left = self.nodes.iter().map(Node::left).fold(f64::INFINITY, f64::min);
        if min_left.is_finite() {
            let dx = MARGIN - min_left;
            for n in &mut self.nodes {
                n.x += dx;
            }
        }
        let max_right = self.nodes.iter().map(Node::right).fold(0.0, f64::max);
        self.width = (max_right + MARGIN).max(420.0);

        // y: the goal's row at the top; commands hang from a common top line
        let mut y = MARGIN + HEADER;
        for row in (0..self.rows).rev() {
            let mut h: f64 = 0.0;
            for (k, n) in self.nodes.iter().enumerate().filter(|(_, n)| n.row == row && n.kind != Kind::Given) {
                h = h.max(n.h).max(self.attached.get(&k).map_or(0.0, |gs| gs.len() as f64 * (BAND + 4.0) - 4.0));
            }
            for k in 0..self.nodes.len() {
                if self.nodes[k].row != row || self.nodes[k].kind == Kind::Given {
                    continue;
                }
                let cy = if row == 0 { y + self.nodes[k].h / 2.0 } else { y + h / 2.0 };
                self.nodes[k].y = cy;
                let gs = self.attached.get(&k).cloned().unwrap_or_default();
                for (j, g) in gs.iter().enumerate() {
                    self.nodes[*g].y = cy + (j as f64 - (gs.len() as f64 - 1.0) / 2.0) * (BAND + 4.0);
                }
            }
            y += h;
            if row > 0 {
                y += GAP_Y;
            }
        }
        self.height = y + MARGIN;
    }

    /// Where node `k` would like to be: over its commands (tasks), or over what feeds it.
    fn preferred(&self, k: usize, command_x: &BTreeMap<u32, f64>) -> Option<f64> {
        let n = &self.nodes[k];
        if let (Kind::Task(_), Some((a, e))) = (&n.kind, n.span) {
            // over the middle of its commands (after the last one when it has none)
            let xs: Vec<f64> = (a..=e.max(a)).filter_map(|t| command_x.get(&t).copied()).collect();
            if let (Some(l), Some(r)) = (xs.first(), xs.last()) {
                if a <= e {
                    return Some((l + r) / 2.0);
                }
            }
            return command_x.range(..=e).next_back().map(|(_, &x)| x);
        }
        let below: Vec<f64> =
            self.edges.iter().filter(|e| e.to == k && self.nodes[e.from].row < n.row && !matches!(e.kind, EdgeKind::Uses)).map(|e| self.nodes[e.from].x).collect();
        if below.is_empty() {
            None
        } else {
            Some(below.iter().sum::<f64>() / below.len() as f64)
        }
    }

    fn write(&self, x: &Explanation) -> String {
        let mut w = Svg::new(1, Quotes::Both);
        self.write_header(&mut w, x);
        // edges, in the order built
        let labels = self.write_edges(&mut w);
        // nodes
        for n in &self.nodes {
            self.write_node(&mut w, n, x);
        }
        // edge labels last, nudged up off each other and off the boxes
        self.write_labels(&mut w, labels);
        w.finish()
    }

    /// The root element, the arrow markers, the background, the title and the legend.
    fn write_header(&self, w: &mut Svg, x: &Explanation) {
        let (wd, ht) = (self.width, self.height);
        w.root().num("width", wd).num("height", ht).nums("viewBox", &[0.0, 0.0, wd, ht]).attr("font-family", "sans-serif").num("font-size", FONT).open().nl();
        w.elem("title").text(&format!("explanation of episode {}: {}", x.episode, x.goal)).nl();
        w.elem("defs").open().nl();
        for (id, size, fill) in [("arrow", "7", "#333"), ("arrow-grey", "6", "#999"), ("arrow-blue", "7", "#2b5fa8")] {
            w.elem("marker")
                .attrs(&[("id", id), ("viewBox", "0 0 10 10"), ("refX", "10"), ("refY", "5"), ("markerWidth", size), ("markerHeight", size), ("orient", "auto-start-reverse")])
                .open();
            w.elem("path").attr("d", "M 0 0 L 10 5 L 0 10 z").attr("fill", fill).end();
            w.close().nl();
        }
        w.close().nl();
        w.elem("rect").attr("class", "background").num("x", 0.0).num("y", 0.0).num("width", wd).num("height", ht).attr("fill", "white").end().nl();
        w.elem("text").num("x", MARGIN).num("y", MARGIN + 12.0).attrs(&[("font-size", "14"), ("font-weight", "bold")]).text(&format!("episode {}: how the commands reach {}", x.episode, x.goal)).nl();
        w.elem("text")
            .num("x", MARGIN)
            .num("y", MARGIN + 30.0)
            .attr("fill", "#555")
            .text("bottom: commands (filled, bold: needed; dashed, grey: not needed). boxes: schema instances. dashed line: part of. blue curve: made a fluent true. ellipse: given (true from the start, or a static fit or dimension).")
            .nl();
    }

    /// Every edge; the achiever edges' labels (where, the fluents, the colour), to write last.
    fn write_edges(&self, w: &mut Svg) -> Vec<(f64, f64, Vec<String>, &'static str)> {
        let ends = self.anchors();
        let mut labels: Vec<(f64, f64, Vec<String>, &'static str)> = Vec::new();
        w.elem("g").attrs(&[("class", "edges"), ("fill", "none")]).open().nl();
        for (e, &((x1, y1), (x2, y2))) in self.edges.iter().zip(&ends) {
            let line: &[(&str, &str)] = match &e.kind {
                EdgeKind::Covers { needed: true } => &[("stroke", "#555"), ("stroke-width", "1")],
                EdgeKind::Covers { needed: false } => &[("stroke", "#aaa"), ("stroke-width", "1"), ("stroke-dasharray", "3 3")],
                EdgeKind::PartOf => &[("stroke", "#999"), ("stroke-width", "0.8"), ("stroke-dasharray", "5 3"), ("marker-end", "url(#arrow-grey)")],
                EdgeKind::Defines => &[("stroke", "#333"), ("stroke-width", "1.5"), ("marker-end", "url(#arrow)")],
                EdgeKind::Uses => &[("stroke", "#8a8a8a"), ("stroke-width", "0.9"), ("marker-end", "url(#arrow-grey)")],
                EdgeKind::Achieves(fluents) | EdgeKind::Unexplained(fluents) => {
                    let arch = (self.nodes[e.from].y - self.nodes[e.to].y).abs() < 1.0;
                    let (data, (lx, ly)) = curve(w, (x1, y1), (x2, y2), arch);
                    let (class, stroke, marker, dash): (_, _, _, &[(&str, &str)]) = match e.kind {
                        EdgeKind::Achieves(_) => ("achieves", "#2b5fa8", "url(#arrow-blue)", &[]),
                        _ => ("unexplained", "#b35900", "url(#arrow)", &[("stroke-dasharray", "6 3")]),
                    };
                    w.elem("path").attrs(&[("class", class), ("d", data.as_str()), ("stroke", stroke), ("stroke-width", "1.2")]).attrs(dash).attr("marker-end", marker).end().nl();
                    labels.push((lx, ly, fluents.clone(), stroke));
                    continue;
                }
            };
            let class = match e.kind {
                EdgeKind::Covers { .. } => "covers",
                EdgeKind::PartOf => "part-of",
                EdgeKind::Defines => "defines",
                _ => "uses",
            };
            w.elem("line").attr("class", class).num("x1", x1).num("y1", y1).num("x2", x2).num("y2", y2).attrs(line).end().nl();
        }
        w.close().nl();

        labels
    }

    /// The achiever edges' fluents, each label moved up until it overlaps no box or label.
    fn write_labels(&self, w: &mut Svg, labels: Vec<(f64, f64, Vec<String>, &'static str)>) {
        w.elem("g").attrs(&[("class", "labels"), ("text-anchor", "middle"), ("stroke", "white"), ("stroke-width", "3"), ("paint-order", "stroke")]).open().nl();
        let mut taken: Vec<(f64, f64, f64, f64)> = self.nodes.iter().map(|n| (n.left(), n.top(), n.right(), n.bottom())).collect();
        for (lx, ly, lines, colour) in labels {
            let half = lines.iter().map(|l| text_w(l, false)).fold(0.0, f64::max) / 2.0;
            let tall = lines.len() as f64 * 13.0;
            let mut y = ly;
            for _ in 0..8 {
                let r = (lx - half, y - 10.0 - tall + 13.0, lx + half, y + 3.0);
                if !taken.iter().any(|t| r.0 < t.2 && t.0 < r.2 && r.1 < t.3 && t.1 < r.3) {
                    break;
                }
                y -= 13.0;
            }
            taken.push((lx - half, y - 10.0 - tall + 13.0, lx + half, y + 3.0));
            // the last fluent on the anchor line, the others above it
            for (k, line) in lines.iter().enumerate() {
                let ty = y - (lines.len() - 1 - k) as f64 * 13.0;
                w.elem("text").num("x", lx).num("y", ty).attr("fill", colour).text(line).nl();
            }
        }
    }

    /// Both ends of every edge. Edges meeting a box's top (or bottom) side are spread evenly
    /// along it, ordered by where their other end is; a given feeds its box's left side.
    fn anchors(&self) -> Vec<((f64, f64), (f64, f64))> {
        // (node, top side?) of each end
        let sides: Vec<[(usize, bool); 2]> = self
            .edges
            .iter()
            .map(|e| {
                let (a, b) = (&self.nodes[e.from], &self.nodes[e.to]);
                if (a.y - b.y).abs() < 1.0 {
                    [(e.from, true), (e.to, true)]
                } else {
                    let up = b.y < a.y;
                    [(e.from, up), (e.to, !up)]
                }
            })
            .collect();
        // (node, top side?) -> (x of the other end, edge, which end)
        type Side = (usize, bool);
        let mut at: BTreeMap<Side, Vec<(f64, usize, usize)>> = BTreeMap::new();
        for (k, e) in self.edges.iter().enumerate() {
            if e.kind == EdgeKind::Uses {
                continue;
            }
            for end in 0..2 {
                let other = sides[k][1 - end].0;
                at.entry(sides[k][end]).or_default().push((self.nodes[other].x, k, end));
            }
        }
        let mut out = vec![((0.0, 0.0), (0.0, 0.0)); self.edges.len()];
        for ((node, top), mut list) in at {
            list.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
            let n = &self.nodes[node];
            let inset = (n.w / 2.0 - 10.0).clamp(0.0, 10.0);
            let span = n.w - 2.0 * inset;
            let y = if top { n.top() } else { n.bottom() };
            for (j, &(_, k, end)) in list.iter().enumerate() {
                let x = n.left() + inset + span * (j as f64 + 1.0) / (list.len() as f64 + 1.0);
                if end == 0 {
                    out[k].0 = (x, y);
                } else {
                    out[k].1 = (x, y);
                }
            }
        }
        for (k, e) in self.edges.iter().enumerate() {
            if e.kind == EdgeKind::Uses {
                let (g, u) = (&self.nodes[e.from], &self.nodes[e.to]);
                out[k] = ((g.right(), g.y), (u.left(), g.y.clamp(u.top() + 4.0, u.bottom() - 4.0)));
            }
        }
        out
    }

    fn write_node(&self, w: &mut Svg, n: &Node, x: &Explanation) {
        let first_y = n.top() + PAD_Y + LINE_H - 3.0;
        let goal_fill = if x.achieved { "#fff7b0" } else { "#f6d0d0" };
        let (class, id, rect, weight, fill_text): (_, _, &[(&str, &str)], _, _) = match &n.kind {
            Kind::Command { index, needed: true } => {
                ("command needed", format!("command-{index}"), &[("rx", "2"), ("fill", "#cfe8cf"), ("stroke", "#2f6b2f"), ("stroke-width", "1.6")], true, "#000")
            }
            Kind::Command { index, needed: false } => (
                "command not-needed",
                format!("command-{index}"),
                &[("rx", "2"), ("fill", "#f6f6f6"), ("stroke", "#aaa"), ("stroke-width", "1"), ("stroke-dasharray", "4 3")],
                false,
                "#888",
            ),
            Kind::Task(id) => ("instance task", format!("instance-{}", id.0), &[("rx", "8"), ("fill", "#eef3fb"), ("stroke", "#4a6a9a"), ("stroke-width", "1")], false, "#000"),
            Kind::Joint(id) => ("instance joint", format!("instance-{}", id.0), &[("rx", "14"), ("fill", "#fbf0dc"), ("stroke", "#a0722a"), ("stroke-width", "1.2")], false, "#000"),
            Kind::Goal => ("goal", "goal".to_string(), &[("rx", "4"), ("fill", goal_fill), ("stroke", "#333"), ("stroke-width", "2.5")], true, "#000"),
            Kind::Given => {
                w.elem("g").attr("class", "given").open();
                w.elem("title").text(&n.title);
                w.elem("ellipse").num("cx", n.x).num("cy", n.y).num("rx", n.w / 2.0).num("ry", n.h / 2.0).attrs(&[("fill", "#f4f4f4"), ("stroke", "#8a8a8a"), ("stroke-width", "0.9")]).end();
                w.elem("text").num("x", n.x).num("y", n.y + 4.0).attrs(&[("text-anchor", "middle"), ("fill", "#333")]).text(&n.lines[0]);
                w.close().nl();
                return;
            }
        };
        w.elem("g").attr("class", class).attr("id", &id).open();
        w.elem("title").text(&n.title);
        w.elem("rect").num("x", n.left()).num("y", n.top()).num("width", n.w).num("height", n.h).attrs(rect).end();
        for (k, line) in n.lines.iter().enumerate() {
            let bold = weight || (k == 0 && !matches!(n.kind, Kind::Command { .. }));
            let colour = if k > 0 && matches!(n.kind, Kind::Task(_) | Kind::Joint(_)) { "#555" } else { fill_text };
            let t = w.elem("text").num("x", n.x).num("y", first_y + k as f64 * LINE_H).attrs(&[("text-anchor", "middle"), ("fill", colour)]);
            if bold { t.attr("font-weight", "bold") } else { t }.text(line);
        }
        w.close().nl();
    }
}

/// A task instance: one that covers commands (not a joint or definition).
fn is_task(net: &Network, id: InstanceId) -> bool {
    let i = net.get(id);
    !i.joint && i.interval.is_some()
}

/// Whether an instance's condition is drawn as a given fact: a ground fact of three or more
/// arguments (the fits and dimensions a constraint rests on). Comparisons, negations and the
/// one- and two-place features (`piece(P)`, `hole(P, H)`), which the box's own text names,
/// are not.
fn is_static_constraint(c: &Literal) -> bool {
    let Literal::Pos(a) = c else { return false };
    let mut vars = Vec::new();
    a.args.iter().for_each(|t| crate::lang::term::vars_of(t, &mut vars));
    vars.is_empty()
        && a.args.len() >= 3
        && a.pred != relations::FL
        && a.pred != relations::BECAME
        && a.pred.starts_with(|ch: char| ch.is_ascii_lowercase())
}

/// Height of `id` over its parts (0: no parts), memoised; cycles are cut at a depth bound.
fn height_of(id: InstanceId, parts: &dyn Fn(InstanceId) -> Vec<InstanceId>, memo: &mut BTreeMap<InstanceId, usize>, depth: usize) -> usize {
    if let Some(&h) = memo.get(&id) {
        return h;
    }
    if depth > 64 {
        return 0;
    }
    let h = parts(id).into_iter().filter(|&p| p != id).map(|p| 1 + height_of(p, parts, memo, depth + 1)).max().unwrap_or(0);
    memo.insert(id, h);
    h
}

/// A curve from `p` to `q` with vertical ends, and the point halfway along it; an `arch`
/// joins two tops over the boxes between them.
fn curve(w: &Svg, (x1, y1): (f64, f64), (x2, y2): (f64, f64), arch: bool) -> (PathData, (f64, f64)) {
    let (c1, c2) = if arch {
        let lift = (18.0 + (x2 - x1).abs() * 0.12).min(GAP_Y * 0.8);
        (y1 - lift, y2 - lift)
    } else {
        ((y1 + y2) / 2.0, (y1 + y2) / 2.0)
    };
    // the cubic's point at t = 1/2
    let (mx, my) = ((x1 + x2) / 2.0, 0.125 * y1 + 0.375 * c1 + 0.375 * c2 + 0.125 * y2);
    let mut data = w.path_data(PathStyle::Spaced);
    data.move_to([x1, y1]).cubic_to([x1, c1], [x2, c2], [x2, y2]);
    (data, (mx, my - 3.0))
}

/// Centres for boxes in this order, as near `wanted` as possible (least squares) with at
/// least `gap` between neighbours: pool-adjacent-violators over the offsets.
fn spread(wanted: &[f64], widths: &[f64], gap: f64) -> Vec<f64> {
    let mut offset = vec![0.0; wanted.len()];
    for k in 1..wanted.len() {
        offset[k] = offset[k - 1] + (widths[k - 1] + widths[k]) / 2.0 + gap;
    }
    // blocks of (sum of targets, count)
    let mut blocks: Vec<(f64, usize)> = Vec::new();
    for k in 0..wanted.len() {
        blocks.push((wanted[k] - offset[k], 1));
        while blocks.len() > 1 {
            let (s2, n2) = blocks[blocks.len() - 1];
            let (s1, n1) = blocks[blocks.len() - 2];
            if s1 / n1 as f64 <= s2 / n2 as f64 {
                break;
            }
            blocks.pop();
            let last = blocks.len() - 1;
            blocks[last] = (s1 + s2, n1 + n2);
        }
    }
    let mut out = Vec::with_capacity(wanted.len());
    for (sum, n) in blocks {
        let z = sum / n as f64;
        for _ in 0..n {
            out.push(z + offset[out.len()]);
        }
    }
    out
}

/// Split `text` into lines of at most `max` characters, breaking after ", " or a space.
fn wrap(text: &str, max: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split_inclusive(' ') {
        if !line.is_empty() && line.chars().count() + word.trim_end().chars().count() > max {
            lines.push(line.trim_end().to_string());
            line.clear();
        }
        line.push_str(word);
    }
    if !line.trim().is_empty() || lines.is_empty() {
        lines.push(line.trim_end().to_string());
    }
    lines
}

fn text_w(text: &str, bold: bool) -> f64 {
    text.chars().count() as f64 * if bold { CHAR_W_BOLD } else { CHAR_W }
}


#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_keeps_order_and_gaps() {
        let xs = spread(&[100.0, 100.0, 300.0], &[40.0, 40.0, 40.0], 10.0);
        assert_eq!(xs, vec![75.0, 125.0, 300.0]);
    }

    #[test]
    fn wrap_breaks_after_spaces() {
        assert_eq!(wrap("move_to(pose([1, 2, 3]))", 12), vec!["move_to(pose([1,", "2, 3]))"]);
        assert_eq!(wrap("close", 12), vec!["close"]);
    }
}
