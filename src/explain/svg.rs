//! Draws an explanation network as a layered, byte-stable SVG read left to right: the commands down the first column, task instances in the columns after it (innermost first), joints after those, the goal last.
//!
//! Columns, left to right: the episode's commands in order (needed ones filled and bold, the
//! others dashed and grey); the task instances by height (a task with no task parts in the
//! first, a task one column right of its highest part); the joint instances the same way; the
//! goal. The width is the number of columns (the depth of the explanation, not the length of
//! the episode) times a column's width, which the wrapping of text bounds; a longer episode
//! only makes the drawing taller.
//!
//! Each instance is a card: its box, and under it the fluents it uses, one small shape each:
//! a grey ellipse for one given (true from the start, or a static fit or dimension its
//! constraints checked), a blue pill for fluents another instance made true (the blue edge
//! from that instance ends at the pill), an orange one for fluents a command made true that
//! no schema accounts for. Edges: command -> the innermost instances covering it; part ->
//! whole (dashed); achiever -> pill; roots -> goal.
//!
//! Layout (Sugiyama's): an edge that skips columns passes through a thin dummy slot in every
//! column between, so every edge runs inside a column only along its own box's, pill's or
//! dummy's band and crosses the gaps between columns as a curve; no edge can pass through a
//! box or a pill. Edges between instances of one column loop through the gap on its right.
//! The order in each column (the commands' is fixed) comes from barycentre sweeps, keeping
//! the order with the fewest crossings; boxes then sit as near the mean height of their
//! neighbours as the column allows (isotonic regression over the column's order), pills are
//! ordered by where their edges come from, and the edges meeting a box's side are spread
//! along it in the order of their other ends. The drawing depends on nothing but the input.
//! Text widths are estimated per character; every number is rounded to 0.1 px. Written with
//! the one SVG writer, [`crate::markup::Svg`] (apostrophes escaped, as this drawing always has).

use super::network::{InstanceId, Network, Source};
use super::Explanation;
use crate::lang::ast::Literal;
use crate::markup::{PathData, PathStyle, Quotes, Svg};
use crate::vocab::relations;
use std::collections::{BTreeMap, BTreeSet};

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
/// Horizontal gap between columns (where edges cross), and the vertical gap between cards.
const GAP_COL: f64 = 70.0;
const GAP_CARD: f64 = 14.0;
/// A dummy slot's height, and its gap to whatever is next to it in its column.
const DUMMY_H: f64 = 2.0;
const GAP_DUMMY: f64 = 5.0;
/// Height of a one-line given or pill; the gap above each; their indent under their box.
const BAND: f64 = 20.0;
const ATTACH_GAP: f64 = 4.0;
const INDENT: f64 = 14.0;
/// The least distance between two edges meeting one side of a box.
const PORT: f64 = 6.0;
const WRAP_COMMAND: usize = 34;
const WRAP_INSTANCE: usize = 32;
const WRAP_FLUENT: usize = 36;
/// The legend's least width in characters (it is as wide as the columns otherwise).
const WRAP_LEGEND: usize = 100;
/// Ordering sweeps (each one down and one back).
const SWEEPS: usize = 12;

#[derive(Clone, Debug, PartialEq)]
enum Kind {
    Command { index: u32, needed: bool },
    Task(InstanceId),
    Joint(InstanceId),
    Goal,
    /// A fluent a user takes as given.
    Given,
    /// Fluents an edge brings to a user (made true by an instance, or by a command no schema
    /// accounts for).
    Pill { unexplained: bool },
}

impl Kind {
    fn attached(&self) -> bool {
        matches!(self, Kind::Given | Kind::Pill { .. })
    }
}

#[derive(Clone, Debug)]
struct Node {
    kind: Kind,
    /// Visible lines; the first is the heading.
    lines: Vec<String>,
    /// Full text (a tooltip).
    title: String,
    col: usize,
    /// Initial order within the column: first command, then text.
    key: (u32, String),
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
    /// Ends at a pill naming the fluents the source made true for the pill's user.
    Achieves,
    Unexplained,
    Defines,
}

#[derive(Clone, Debug)]
struct Edge {
    from: usize,
    /// A box, or a pill.
    to: usize,
    kind: EdgeKind,
}

/// One slot of a column: a card (a box with its attachments), or the place where edge `.0`
/// passes through the column.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Item {
    Card(usize),
    Dummy(usize),
}

#[derive(Default)]
struct Diagram {
    nodes: Vec<Node>,
    edges: Vec<Edge>,
    cols: usize,
    /// The givens and pills under each box, top to bottom.
    attached: BTreeMap<usize, Vec<usize>>,
    /// The box a given or pill belongs to.
    owner: BTreeMap<usize, usize>,
    /// Each column's slots, top to bottom.
    columns: Vec<Vec<Item>>,
    /// Each column's left and right edge.
    extent: Vec<(f64, f64)>,
    /// Where each edge passes through the columns it skips, in column order: (column, y).
    passes: Vec<Vec<(usize, f64)>>,
    legend: Vec<String>,
    width: f64,
    height: f64,
}

impl Diagram {
    fn build(&mut self, x: &Explanation) {
        let net = &x.network;
        let needed: BTreeSet<u32> = x.needed.iter().copied().collect();
        let command_node = self.add_commands(x, &needed);
        let (inst_node, instance_cols) = self.add_instances(net);
        self.cols = 1 + instance_cols + 1;
        let goal = self.add_goal(x);
        self.add_covers(net, &command_node, &inst_node, &needed);
        self.add_links(net, &command_node, &inst_node);
        for r in &net.roots {
            self.edges.push(Edge { from: inst_node[r], to: goal, kind: EdgeKind::Defines });
        }
    }

    /// The commands, column 0; their nodes by command number.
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

    /// The instances: tasks by height over their task parts from column 1, joints after them
    /// by height over their other parts; their nodes, and the number of columns they take.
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
        let task_cols = task_h.values().max().map_or(0, |m| m + 1);
        let joint_cols = joint_h.values().max().map_or(0, |m| m + 1);
        let mut inst_node = BTreeMap::new();
        for i in &net.instances {
            let (col, kind) = if is_task(i.id) { (1 + task_h[&i.id], Kind::Task(i.id)) } else { (1 + task_cols + joint_h[&i.id], Kind::Joint(i.id)) };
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
            self.push(kind, lines, i.text.clone(), col, (start, i.text.clone()), false);
        }
        (inst_node, task_cols + joint_cols)
    }

    /// The goal, in the last column.
    fn add_goal(&mut self, x: &Explanation) -> usize {
        let mut goal_lines = wrap(&x.goal, WRAP_INSTANCE);
        goal_lines.push(if x.achieved { "goal: reached".to_string() } else { "goal: NOT reached".to_string() });
        if let Some(u) = &x.unmet {
            goal_lines.extend(wrap(u, 2 * WRAP_INSTANCE));
        }
        let goal = self.nodes.len();
        self.push(Kind::Goal, goal_lines, format!("goal {}", x.goal), self.cols - 1, (0, String::new()), true);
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

    /// Parts, achievers (and commands no schema accounts for) with a pill each at their user,
    /// and one ellipse per given fluent and user.
    fn add_links(&mut self, net: &Network, command_node: &BTreeMap<u32, usize>, inst_node: &BTreeMap<InstanceId, usize>) {
        let mut givens: BTreeMap<usize, BTreeSet<(String, &'static str)>> = BTreeMap::new();
        // (source, user, unexplained) -> fluents, in the order met
        let mut brought: BTreeMap<(usize, usize, bool), Vec<String>> = BTreeMap::new();
        let mut order: Vec<(usize, usize, bool)> = Vec::new();
        let mut seen = BTreeSet::new();
        for i in &net.instances {
            let me = inst_node[&i.id];
            for (c, _) in i.conditions.iter().zip(&i.condition_literals).filter(|(_, l)| is_static_constraint(l)) {
                givens.entry(me).or_default().insert((c.clone(), "static"));
            }
            for p in &i.parts {
                if seen.insert((inst_node[p], me)) {
                    self.edges.push(Edge { from: inst_node[p], to: me, kind: EdgeKind::PartOf });
                }
            }
            for u in &i.uses {
                let from = match u.source {
                    Source::By(a) => (inst_node[&a], me, false),
                    Source::Unexplained(t) => match command_node.get(&t) {
                        Some(&c) => (c, me, true),
                        None => continue,
                    },
                    Source::Initial => {
                        givens.entry(me).or_default().insert((u.fluent.clone(), "given"));
                        continue;
                    }
                    Source::Internal | Source::Resource => continue,
                };
                let fs = brought.entry(from).or_insert_with(|| {
                    order.push(from);
                    Vec::new()
                });
                if !fs.contains(&u.fluent) {
                    fs.push(u.fluent.clone());
                }
            }
        }
        for key in order {
            let (from, user, unexplained) = key;
            let fluents = &brought[&key];
            let lines: Vec<String> = fluents.iter().flat_map(|f| wrap(f, WRAP_FLUENT)).collect();
            let what = if unexplained { format!("made true by command {}, which no schema accounts for", self.nodes[from].key.0) } else { format!("made true by {}", self.nodes[from].title) };
            let pill = self.nodes.len();
            let col = self.nodes[user].col;
            self.push(Kind::Pill { unexplained }, lines, format!("{what}: {}", fluents.join(", ")), col, (0, String::new()), false);
            self.attach(user, pill);
            self.edges.push(Edge { from, to: pill, kind: if unexplained { EdgeKind::Unexplained } else { EdgeKind::Achieves } });
        }
        for (user, fluents) in givens {
            let col = self.nodes[user].col;
            let mut shown = BTreeSet::new();
            for (fluent, what) in fluents {
                if !shown.insert(fluent.clone()) {
                    continue;
                }
                let g = self.nodes.len();
                self.push(Kind::Given, wrap(&fluent, WRAP_FLUENT), format!("{what}: {fluent}"), col, (0, fluent.clone()), false);
                self.attach(user, g);
            }
        }
    }

    fn attach(&mut self, user: usize, a: usize) {
        self.attached.entry(user).or_default().push(a);
        self.owner.insert(a, user);
    }

    fn push(&mut self, kind: Kind, lines: Vec<String>, title: String, col: usize, key: (u32, String), bold: bool) {
        let widest = |b: &dyn Fn(usize) -> bool| lines.iter().enumerate().map(|(k, l)| text_w(l, b(k))).fold(0.0, f64::max);
        let (w, h) = if kind.attached() {
            (widest(&|_| false) + 2.0 * PAD_X + if kind == Kind::Given { 8.0 } else { 0.0 }, BAND + (lines.len() as f64 - 1.0) * (LINE_H - 1.0))
        } else {
            let is_command = matches!(kind, Kind::Command { .. });
            (widest(&|k| bold || k == 0 && !is_command) + 2.0 * PAD_X, lines.len() as f64 * LINE_H + 2.0 * PAD_Y)
        };
        self.nodes.push(Node { kind, lines, title, col, key, w, h, x: 0.0, y: 0.0 });
    }

    /// The card a node is drawn in: its own, or its owner's.
    fn card(&self, n: usize) -> usize {
        self.owner.get(&n).copied().unwrap_or(n)
    }

    /// The height of a box with its attachments.
    fn card_h(&self, k: usize) -> f64 {
        self.nodes[k].h + self.attached.get(&k).map_or(0.0, |a| a.iter().map(|&g| ATTACH_GAP + self.nodes[g].h).sum())
    }

    /// The columns an edge passes through, strictly between its ends, in column order.
    fn skipped(&self, e: &Edge) -> std::ops::Range<usize> {
        let (a, b) = (self.nodes[e.from].col, self.nodes[e.to].col);
        a.min(b) + 1..a.max(b)
    }

    /// Give every node its place: columns, the order in each, heights, then the edges'
    /// passes and the attachments' order.
    fn place(&mut self) {
        self.grow_for_ports();
        self.order();
        // x: columns left to right, boxes at their column's left, attachments indented
        let mut x = MARGIN;
        for c in 0..self.cols {
            let w = self.columns[c]
                .iter()
                .filter_map(|it| match *it {
                    Item::Card(k) => Some(self.attached.get(&k).map_or(0.0, |a| a.iter().map(|&g| INDENT + self.nodes[g].w).fold(0.0, f64::max)).max(self.nodes[k].w)),
                    Item::Dummy(_) => None,
                })
                .fold(0.0, f64::max);
            self.extent.push((x, x + w));
            x += w + GAP_COL;
        }
        // the legend as wide as the columns
        let right = self.extent.last().map_or(MARGIN, |e| e.1);
        self.legend = wrap(LEGEND, (((right - MARGIN) / CHAR_W) as usize).max(WRAP_LEGEND));
        let ys = self.heights();
        self.passes = vec![Vec::new(); self.edges.len()];
        for c in 0..self.cols {
            for (it, &y) in self.columns[c].clone().iter().zip(&ys[c]) {
                match *it {
                    Item::Dummy(e) => self.passes[e].push((c, y)),
                    Item::Card(k) => {
                        let left = self.extent[c].0;
                        let top = y - self.card_h(k) / 2.0;
                        let n = &mut self.nodes[k];
                        n.x = left + n.w / 2.0;
                        n.y = top + n.h / 2.0;
                    }
                }
            }
        }
        // every edge's passes ordered from its source to its target
        for (e, p) in self.edges.iter().zip(self.passes.iter_mut()) {
            if self.nodes[e.from].col > self.nodes[e.to].col {
                p.reverse();
            }
        }
        self.stack_attachments();
        let bottom = self.nodes.iter().map(Node::bottom).fold(0.0, f64::max);
        let legend_w = self.legend.iter().map(|l| text_w(l, false)).fold(0.0, f64::max);
        self.width = (right + MARGIN).max(MARGIN * 2.0 + legend_w).max(420.0);
        self.height = bottom + MARGIN;
    }

    /// Boxes tall enough for the edges meeting each side to be `PORT` apart.
    fn grow_for_ports(&mut self) {
        let mut count: BTreeMap<(usize, bool), usize> = BTreeMap::new();
        for e in &self.edges {
            for (end, right) in self.sides(e) {
                if !self.nodes[end].kind.attached() {
                    *count.entry((end, right)).or_default() += 1;
                }
            }
        }
        for ((k, _), n) in count {
            let h = &mut self.nodes[k].h;
            *h = h.max((n + 1) as f64 * PORT);
        }
    }

    /// Each end of an edge with the side it meets (right: true): an edge leaves toward its
    /// other end's column, and one within a column meets both ends on the right.
    fn sides(&self, e: &Edge) -> [(usize, bool); 2] {
        let (a, b) = (self.nodes[e.from].col, self.nodes[e.to].col);
        [(e.from, b >= a), (e.to, a >= b)]
    }

    /// Columns of slots, each edge skipping columns given a dummy in each; the orders from
    /// barycentre sweeps with the fewest crossings between neighbouring columns.
    fn order(&mut self) {
        let mut columns: Vec<Vec<Item>> = vec![Vec::new(); self.cols];
        let mut cards: Vec<usize> = (0..self.nodes.len()).filter(|&k| !self.nodes[k].kind.attached()).collect();
        cards.sort_by(|&a, &b| self.nodes[a].key.cmp(&self.nodes[b].key).then(a.cmp(&b)));
        for k in cards {
            columns[self.nodes[k].col].push(Item::Card(k));
        }
        for (e, edge) in self.edges.iter().enumerate() {
            for c in self.skipped(edge) {
                columns[c].push(Item::Dummy(e));
            }
        }
        // dummies start where their edge's source is in the initial order: after the cards
        // with that first command
        for c in 1..self.cols {
            let key = |it: &Item| match *it {
                Item::Card(k) => (self.nodes[k].key.0, 0, k),
                Item::Dummy(e) => (self.nodes[self.card(self.edges[e].from)].key.0, 1, e),
            };
            columns[c].sort_by_key(key);
        }
        let links = self.links();
        let mut best = (crossings(&columns, &links), columns.clone());
        for _ in 0..SWEEPS {
            for c in 1..self.cols {
                reorder(&mut columns, &links, c, c - 1);
            }
            for c in (1..self.cols.saturating_sub(1)).rev() {
                reorder(&mut columns, &links, c, c + 1);
            }
            let n = crossings(&columns, &links);
            if n < best.0 {
                best = (n, columns.clone());
            }
        }
        self.columns = best.1;
    }

    /// The links between slots of neighbouring columns: (column, slot, slot in column + 1).
    fn links(&self) -> Vec<(usize, Item, Item)> {
        let mut out = Vec::new();
        for (e, edge) in self.edges.iter().enumerate() {
            let (a, b) = (self.nodes[edge.from].col, self.nodes[edge.to].col);
            if a == b {
                continue;
            }
            let (lo, hi) = if a < b { (edge.from, edge.to) } else { (edge.to, edge.from) };
            let mut chain = vec![Item::Card(self.card(lo))];
            chain.extend(self.skipped(edge).map(|_| Item::Dummy(e)));
            chain.push(Item::Card(self.card(hi)));
            let c0 = a.min(b);
            for (j, w) in chain.windows(2).enumerate() {
                out.push((c0 + j, w[0], w[1]));
            }
        }
        out
    }

    /// The centre height of every slot: the commands stacked in order; every other column's
    /// slots as near the mean height of what they link to as their order allows, by passes
    /// right, left and right again.
    fn heights(&self) -> Vec<Vec<f64>> {
        let top = MARGIN + 24.0 + self.legend_lines() as f64 * 13.0 + 16.0;
        let size = |it: &Item| match *it {
            Item::Card(k) => self.card_h(k),
            Item::Dummy(_) => DUMMY_H,
        };
        let gap = |a: &Item, b: &Item| if matches!(a, Item::Dummy(_)) || matches!(b, Item::Dummy(_)) { GAP_DUMMY } else { GAP_CARD };
        // stacked from the top, to begin with
        let mut ys: Vec<Vec<f64>> = self
            .columns
            .iter()
            .map(|col| {
                let mut y = top;
                let mut out = Vec::new();
                for (j, it) in col.iter().enumerate() {
                    if j > 0 {
                        y += gap(&col[j - 1], it);
                    }
                    out.push(y + size(it) / 2.0);
                    y += size(it);
                }
                out
            })
            .collect();
        let links = self.links();
        let pos: BTreeMap<(usize, Item), usize> = self.columns.iter().enumerate().flat_map(|(c, col)| col.iter().enumerate().map(move |(j, &it)| ((c, it), j))).collect();
        let passes: Vec<(bool, bool)> = vec![(true, false), (true, true), (true, true)];
        for (k, &(left, right)) in passes.iter().enumerate() {
            // the commands keep their order, but move too (toward what they link to on the right)
            let cols: Vec<usize> = if k % 2 == 0 { (1..self.cols).collect() } else { (0..self.cols).rev().collect() };
            for c in cols {
                let col = &self.columns[c];
                let mut sum = vec![(0.0, 0usize); col.len()];
                for &(lc, a, b) in &links {
                    if left && lc + 1 == c {
                        let s = &mut sum[pos[&(c, b)]];
                        *s = (s.0 + ys[lc][pos[&(lc, a)]], s.1 + 1);
                    }
                    if right && lc == c && c + 1 < self.cols {
                        let s = &mut sum[pos[&(c, a)]];
                        *s = (s.0 + ys[c + 1][pos[&(c + 1, b)]], s.1 + 1);
                    }
                }
                let wanted: Vec<f64> = sum.iter().zip(&ys[c]).map(|(&(s, n), &y)| if n == 0 { y } else { s / n as f64 }).collect();
                let sizes: Vec<f64> = col.iter().map(size).collect();
                let gaps: Vec<f64> = (0..col.len()).map(|j| if j == 0 { 0.0 } else { gap(&col[j - 1], &col[j]) }).collect();
                ys[c] = spread(&wanted, &sizes, &gaps);
            }
        }
        // nothing above the legend: shift everything down as one
        let min_top = self.columns.iter().zip(&ys).flat_map(|(col, y)| col.iter().zip(y).map(|(it, y)| y - size(it) / 2.0)).fold(f64::INFINITY, f64::min);
        if min_top.is_finite() && min_top < top {
            ys.iter_mut().flatten().for_each(|y| *y += top - min_top);
        }
        ys
    }

    /// The legend, wrapped.
    fn legend_lines(&self) -> usize {
        self.legend.len()
    }

    /// The givens and pills under their box: pills first, ordered by the height their edge
    /// comes from, then the givens.
    fn stack_attachments(&mut self) {
        let users: Vec<usize> = self.attached.keys().copied().collect();
        for u in users {
            let mut list = self.attached[&u].clone();
            let from_y = |g: usize| -> f64 {
                let Some((e, edge)) = self.edges.iter().enumerate().find(|(_, e)| e.to == g) else { return f64::INFINITY };
                match self.passes[e].last() {
                    Some(&(_, y)) => y,
                    None => self.nodes[edge.from].y,
                }
            };
            let rank: BTreeMap<usize, (bool, i64, usize)> =
                list.iter().map(|&g| (g, (self.nodes[g].kind == Kind::Given, (from_y(g) * 10.0).round() as i64, g))).collect();
            list.sort_by_key(|g| rank[g]);
            let mut y = self.nodes[u].bottom();
            let left = self.nodes[u].left() + INDENT;
            for &g in &list {
                let n = &mut self.nodes[g];
                y += ATTACH_GAP;
                n.x = left + n.w / 2.0;
                n.y = y + n.h / 2.0;
                y += n.h;
            }
            self.attached.insert(u, list);
        }
    }

    fn write(&self, x: &Explanation) -> String {
        let mut w = Svg::new(1, Quotes::Both);
        self.write_header(&mut w, x);
        self.write_cards(&mut w);
        self.write_edges(&mut w);
        for n in &self.nodes {
            self.write_node(&mut w, n, x);
        }
        w.finish()
    }

    /// The root element, the arrow markers, the background, the title and the legend.
    fn write_header(&self, w: &mut Svg, x: &Explanation) {
        let (wd, ht) = (self.width, self.height);
        w.root().num("width", wd).num("height", ht).nums("viewBox", &[0.0, 0.0, wd, ht]).attr("font-family", "sans-serif").num("font-size", FONT).open().nl();
        w.elem("title").text(&format!("explanation of episode {}: {}", x.episode, x.goal)).nl();
        w.elem("defs").open().nl();
        for (id, size, fill) in [("arrow", "7", "#333"), ("arrow-grey", "6", "#999"), ("arrow-blue", "7", "#2b5fa8"), ("arrow-orange", "7", "#b35900")] {
            w.elem("marker")
                .attrs(&[("id", id), ("viewBox", "0 0 10 10"), ("refX", "10"), ("refY", "5"), ("markerWidth", size), ("markerHeight", size), ("orient", "auto-start-reverse")])
                .open();
            w.elem("path").attr("d", "M 0 0 L 10 5 L 0 10 z").attr("fill", fill).end();
            w.close().nl();
        }
        w.close().nl();
        w.elem("rect").attr("class", "background").num("x", 0.0).num("y", 0.0).num("width", wd).num("height", ht).attr("fill", "white").end().nl();
        w.elem("text").num("x", MARGIN).num("y", MARGIN + 12.0).attrs(&[("font-size", "14"), ("font-weight", "bold")]).text(&format!("episode {}: how the commands reach {}", x.episode, x.goal)).nl();
        for (k, line) in self.legend.iter().enumerate() {
            w.elem("text").attr("class", "legend").num("x", MARGIN).num("y", MARGIN + 30.0 + k as f64 * 13.0).attr("fill", "#555").text(line).nl();
        }
    }

    /// The light card behind each box that has attachments.
    fn write_cards(&self, w: &mut Svg) {
        w.elem("g").attrs(&[("class", "cards"), ("fill", "#f7f7f4"), ("stroke", "#deded6"), ("stroke-width", "1")]).open().nl();
        for (&u, list) in &self.attached {
            let n = &self.nodes[u];
            let right = list.iter().map(|&g| self.nodes[g].right()).fold(n.right(), f64::max);
            let bottom = list.iter().map(|&g| self.nodes[g].bottom()).fold(n.bottom(), f64::max);
            w.elem("rect").attr("class", "card").num("x", n.left() - 4.0).num("y", n.top() - 4.0).num("width", right - n.left() + 8.0).num("height", bottom - n.top() + 8.0).attr("rx", "10").end().nl();
        }
        w.close().nl();
    }

    /// Every edge as one path: a stub along its source's band to the column's side, a curve
    /// across each gap, a line along each dummy's band, a stub to its target.
    fn write_edges(&self, w: &mut Svg) {
        let ports = self.ports();
        w.elem("g").attrs(&[("class", "edges"), ("fill", "none")]).open().nl();
        for (k, e) in self.edges.iter().enumerate() {
            let (class, style): (_, &[(&str, &str)]) = match e.kind {
                EdgeKind::Covers { needed: true } => ("covers", &[("stroke", "#555"), ("stroke-width", "1")]),
                EdgeKind::Covers { needed: false } => ("covers", &[("stroke", "#aaa"), ("stroke-width", "1"), ("stroke-dasharray", "3 3")]),
                EdgeKind::PartOf => ("part-of", &[("stroke", "#999"), ("stroke-width", "0.8"), ("stroke-dasharray", "5 3"), ("marker-end", "url(#arrow-grey)")]),
                EdgeKind::Defines => ("defines", &[("stroke", "#333"), ("stroke-width", "1.5"), ("marker-end", "url(#arrow)")]),
                EdgeKind::Achieves => ("achieves", &[("stroke", "#2b5fa8"), ("stroke-width", "1.2"), ("marker-end", "url(#arrow-blue)")]),
                EdgeKind::Unexplained => ("unexplained", &[("stroke", "#b35900"), ("stroke-width", "1.2"), ("stroke-dasharray", "6 3"), ("marker-end", "url(#arrow-orange)")]),
            };
            let data = self.route(w, e, k, ports[k]);
            w.elem("path").attr("class", class).attr("d", data.as_str()).attrs(style).end().nl();
        }
        w.close().nl();
    }

    /// The path of edge `k` from port `p` to port `q`.
    fn route(&self, w: &Svg, e: &Edge, k: usize, (p, q): ((f64, f64), (f64, f64))) -> PathData {
        let (ca, cb) = (self.nodes[e.from].col, self.nodes[e.to].col);
        let mut data = w.path_data(PathStyle::Spaced);
        data.move_to([p.0, p.1]);
        if ca == cb {
            // a loop through the gap right of the column
            let side = self.extent[ca].1;
            let bulge = (16.0 + 0.08 * (q.1 - p.1).abs()).min(0.55 * GAP_COL);
            data.line_to([side, p.1]).cubic_to([side + bulge, p.1], [side + bulge, q.1], [side, q.1]).line_to([q.0, q.1]);
            return data;
        }
        let forward = cb > ca;
        // the column's side an edge leaves by, and the side it enters the next one by
        let out_of = |c: usize| if forward { self.extent[c].1 } else { self.extent[c].0 };
        let into = |c: usize| if forward { self.extent[c].0 } else { self.extent[c].1 };
        let (mut c, mut y) = (ca, p.1);
        data.line_to([out_of(c), y]);
        let hop = |data: &mut PathData, from: (f64, f64), to: (f64, f64)| {
            let mid = (from.0 + to.0) / 2.0;
            data.cubic_to([mid, from.1], [mid, to.1], [to.0, to.1]);
        };
        for &(d, dy) in &self.passes[k] {
            hop(&mut data, (out_of(c), y), (into(d), dy));
            data.line_to([out_of(d), dy]);
            (c, y) = (d, dy);
        }
        hop(&mut data, (out_of(c), y), (into(cb), q.1));
        data.line_to([q.0, q.1]);
        data
    }

    /// Both ends of every edge. Edges meeting one side of a box are spread evenly along it,
    /// ordered by the height of the next point of their way; a pill is met at its middle.
    fn ports(&self) -> Vec<((f64, f64), (f64, f64))> {
        type Side = (usize, bool);
        let mut at: BTreeMap<Side, Vec<(f64, usize, usize)>> = BTreeMap::new();
        for (k, e) in self.edges.iter().enumerate() {
            let sides = self.sides(e);
            for end in 0..2 {
                if self.nodes[sides[end].0].kind.attached() {
                    continue;
                }
                // the height the edge goes on to: its first (or last) pass, or its other end
                let pass = if end == 0 { self.passes[k].first() } else { self.passes[k].last() };
                let other = pass.map_or(self.nodes[sides[1 - end].0].y, |p| p.1);
                at.entry(sides[end]).or_default().push((other, k, end));
            }
        }
        let mut out = vec![((0.0, 0.0), (0.0, 0.0)); self.edges.len()];
        for (k, e) in self.edges.iter().enumerate() {
            for (end, (node, right)) in self.sides(e).into_iter().enumerate() {
                let n = &self.nodes[node];
                if n.kind.attached() {
                    let p = (if right { n.right() } else { n.left() }, n.y);
                    if end == 0 {
                        out[k].0 = p;
                    } else {
                        out[k].1 = p;
                    }
                }
            }
        }
        for ((node, right), mut list) in at {
            list.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
            let n = &self.nodes[node];
            let x = if right { n.right() } else { n.left() };
            let inset = (n.h / 2.0 - PORT).clamp(0.0, PORT);
            let span = n.h - 2.0 * inset;
            for (j, &(_, k, end)) in list.iter().enumerate() {
                let y = n.top() + inset + span * (j as f64 + 1.0) / (list.len() as f64 + 1.0);
                if end == 0 {
                    out[k].0 = (x, y);
                } else {
                    out[k].1 = (x, y);
                }
            }
        }
        out
    }

    fn write_node(&self, w: &mut Svg, n: &Node, x: &Explanation) {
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
            Kind::Given | Kind::Pill { .. } => {
                let (class, fill, stroke, text) = match n.kind {
                    Kind::Given => ("given", "#f4f4f4", "#8a8a8a", "#333"),
                    Kind::Pill { unexplained: false } => ("achieved", "#e8f0fc", "#2b5fa8", "#2b5fa8"),
                    _ => ("unexplained", "#fbeee0", "#b35900", "#b35900"),
                };
                w.elem("g").attr("class", class).open();
                w.elem("title").text(&n.title);
                if n.kind == Kind::Given {
                    w.elem("ellipse").num("cx", n.x).num("cy", n.y).num("rx", n.w / 2.0).num("ry", n.h / 2.0).attrs(&[("fill", fill), ("stroke", stroke), ("stroke-width", "0.9")]).end();
                } else {
                    w.elem("rect").num("x", n.left()).num("y", n.top()).num("width", n.w).num("height", n.h).attr("rx", "9").attrs(&[("fill", fill), ("stroke", stroke), ("stroke-width", "1")]).end();
                }
                for (k, line) in n.lines.iter().enumerate() {
                    w.elem("text").num("x", n.x).num("y", n.top() + 14.0 + k as f64 * (LINE_H - 1.0)).attrs(&[("text-anchor", "middle"), ("fill", text)]).text(line);
                }
                w.close().nl();
                return;
            }
        };
        w.elem("g").attr("class", class).attr("id", &id).open();
        w.elem("title").text(&n.title);
        w.elem("rect").num("x", n.left()).num("y", n.top()).num("width", n.w).num("height", n.h).attrs(rect).end();
        // the text block in the middle of a box (taller than its text when many edges meet it)
        let first_y = n.y - n.lines.len() as f64 * LINE_H / 2.0 + LINE_H - 3.0;
        for (k, line) in n.lines.iter().enumerate() {
            let bold = weight || (k == 0 && !matches!(n.kind, Kind::Command { .. }));
            let colour = if k > 0 && matches!(n.kind, Kind::Task(_) | Kind::Joint(_)) { "#555" } else { fill_text };
            let t = w.elem("text").num("x", n.x).num("y", first_y + k as f64 * LINE_H).attrs(&[("text-anchor", "middle"), ("fill", colour)]);
            if bold { t.attr("font-weight", "bold") } else { t }.text(line);
        }
        w.close().nl();
    }
}

/// Sort column `c` by the mean place of what its slots link to in column `by` (a slot that
/// links to nothing there keeps its place), ties by the current order.
fn reorder(columns: &mut [Vec<Item>], links: &[(usize, Item, Item)], c: usize, by: usize) {
    let place: BTreeMap<Item, usize> = columns[by].iter().enumerate().map(|(j, &it)| (it, j)).collect();
    let mut sum: BTreeMap<Item, (f64, usize)> = BTreeMap::new();
    for &(lc, a, b) in links {
        let (mine, other) = if lc == c && lc + 1 == by { (a, b) } else if lc == by && lc + 1 == c { (b, a) } else { continue };
        let s = sum.entry(mine).or_default();
        *s = (s.0 + place[&other] as f64, s.1 + 1);
    }
    let mut keyed: Vec<(f64, usize, Item)> = columns[c]
        .iter()
        .enumerate()
        .map(|(j, &it)| (sum.get(&it).map_or(j as f64, |&(s, n)| s / n as f64), j, it))
        .collect();
    keyed.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    columns[c] = keyed.into_iter().map(|k| k.2).collect();
}

/// Pairs of links between neighbouring columns that cross (their ends in opposite orders).
fn crossings(columns: &[Vec<Item>], links: &[(usize, Item, Item)]) -> usize {
    let place: BTreeMap<(usize, Item), usize> = columns.iter().enumerate().flat_map(|(c, col)| col.iter().enumerate().map(move |(j, &it)| ((c, it), j))).collect();
    let mut by_gap: BTreeMap<usize, Vec<(usize, usize)>> = BTreeMap::new();
    for &(c, a, b) in links {
        by_gap.entry(c).or_default().push((place[&(c, a)], place[&(c + 1, b)]));
    }
    let mut n = 0;
    for segs in by_gap.values() {
        for (i, s) in segs.iter().enumerate() {
            n += segs[i + 1..].iter().filter(|t| (s.0 < t.0 && s.1 > t.1) || (s.0 > t.0 && s.1 < t.1)).count();
        }
    }
    n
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

/// Centres for slots of these sizes in this order, as near `wanted` as possible (least
/// squares) with at least `gaps[k]` between slot k - 1 and slot k: pool-adjacent-violators
/// over the offsets.
fn spread(wanted: &[f64], sizes: &[f64], gaps: &[f64]) -> Vec<f64> {
    let mut offset = vec![0.0; wanted.len()];
    for k in 1..wanted.len() {
        offset[k] = offset[k - 1] + (sizes[k - 1] + sizes[k]) / 2.0 + gaps[k];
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

/// What the drawing's shapes and edges mean.
const LEGEND: &str = "left: the commands in order (filled, bold: needed; dashed, grey: not needed); then schema instances, innermost first; the goal last. \
grey line: the command is part of the instance; dashed line: part of. under a box, what it uses: a blue pill, fluents another instance made true (the blue edge comes from it); \
an orange pill, fluents a command made true that no schema accounts for; a grey ellipse, given (true from the start, or a static fit or dimension).";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_keeps_order_and_gaps() {
        let xs = spread(&[100.0, 100.0, 300.0], &[40.0, 40.0, 40.0], &[0.0, 10.0, 10.0]);
        assert_eq!(xs, vec![75.0, 125.0, 300.0]);
    }

    #[test]
    fn wrap_breaks_after_spaces() {
        assert_eq!(wrap("move_to(pose([1, 2, 3]))", 12), vec!["move_to(pose([1,", "2, 3]))"]);
        assert_eq!(wrap("close", 12), vec!["close"]);
    }

    #[test]
    fn crossings_count_links_whose_ends_are_in_opposite_orders() {
        let columns = vec![vec![Item::Card(0), Item::Card(1)], vec![Item::Card(2), Item::Card(3)]];
        let straight = [(0, Item::Card(0), Item::Card(2)), (0, Item::Card(1), Item::Card(3))];
        let crossed = [(0, Item::Card(0), Item::Card(3)), (0, Item::Card(1), Item::Card(2))];
        assert_eq!(crossings(&columns, &straight), 0);
        assert_eq!(crossings(&columns, &crossed), 1);
        let mut c = columns.clone();
        reorder(&mut c, &crossed, 1, 0);
        assert_eq!(crossings(&c, &crossed), 0, "one sweep uncrosses them: {c:?}");
    }
}
