//! The reference planner: uniform-cost search over every operator application (no schema), the oracle the schema planner's plans are checked against on small problems.
//!
//! A node is an emulator state and the commands that led to it; its children apply, in every
//! way the world allows, the operators the schema planner uses (`plan::applications`: move a
//! piece resting on another aside, turn a hole up, stack a piece on another with two holes
//! aligned, insert a shaft into a hole or through two stacked coaxial holes). The cost is the number of
//! commands, so the first state where the goal holds gives a shortest plan over these
//! operators. States are told apart by the rounded poses of the pieces.

use crate::vocab::goal::{goal_holds, goal_rules};
use super::{Budget, StopReason};
use crate::emulator::Emulator;
use crate::vocab::Library;
use crate::lang::ast::Atom;
use crate::plan::{applications, run_commands, Operators};
use crate::solid::Model;
use crate::world::{Command, World};
use std::collections::{BinaryHeap, HashSet};

/// What the exhaustive search found.
#[derive(Clone, Debug, PartialEq)]
pub struct ExhaustiveResult {
    /// A shortest command sequence, if one was found within the budget.
    pub commands: Option<Vec<Command>>,
    /// Nodes expanded.
    pub nodes: usize,
    pub stop: StopReason,
}

struct Node {
    cost: usize,
    order: usize,
    emu: Emulator,
    commands: Vec<Command>,
}

impl PartialEq for Node {
    fn eq(&self, o: &Node) -> bool {
        (self.cost, self.order) == (o.cost, o.order)
    }
}
impl Eq for Node {}
impl PartialOrd for Node {
    fn partial_cmp(&self, o: &Node) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Node {
    fn cmp(&self, o: &Node) -> std::cmp::Ordering {
        (o.cost, o.order).cmp(&(self.cost, self.order))
    }
}

fn key(emu: &Emulator) -> String {
    let mut s = String::new();
    for p in emu.poses() {
        let t = p.translation.vector;
        let r = p.rotation.coords;
        s.push_str(&format!("{:.1},{:.1},{:.1},{:.2},{:.2},{:.2},{:.2};", t.x, t.y, t.z, r.x, r.y, r.z, r.w));
    }
    s.push_str(&format!("{:?}", emu.holding()));
    s
}

/// A shortest plan for `goal` over all operator applications, within `budget` nodes.
pub fn exhaustive_plan(world: &World, goal: &Atom, lib: &Library, budget: Budget) -> ExhaustiveResult {
    let started = std::time::Instant::now();
    let (Ok(model), Ok(start)) = (Model::build(world), Emulator::new(world)) else {
        return ExhaustiveResult { commands: None, nodes: 0, stop: StopReason::Refused("the world's solids are not valid".into()) };
    };
    let rules = goal_rules(lib);
    let ops = Operators::new(world);
    let mut heap = BinaryHeap::new();
    let mut seen = HashSet::new();
    let mut order = 0;
    heap.push(Node { cost: 0, order, emu: start, commands: Vec::new() });
    let mut nodes = 0;
    while let Some(n) = heap.pop() {
        if !seen.insert(key(&n.emu)) {
            continue;
        }
        let state = n.emu.state_facts(0);
        if goal_holds(&rules, world, &model, &state, goal).unwrap_or(false) {
            return ExhaustiveResult { commands: Some(n.commands), nodes, stop: StopReason::Verified };
        }
        nodes += 1;
        if nodes > budget.nodes || started.elapsed() > budget.time {
            return ExhaustiveResult { commands: None, nodes, stop: StopReason::OutOfBudget { nodes, elapsed_ms: started.elapsed().as_millis() } };
        }
        for cmds in applications(&ops, &n.emu, world, &model) {
            let mut emu = n.emu.clone();
            let stop_ok = cmds.iter().position(|c| matches!(c, Command::Translate { .. }));
            if run_commands(&mut emu, &cmds, stop_ok).is_err() {
                continue;
            }
            order += 1;
            let mut commands = n.commands.clone();
            commands.extend(cmds);
            heap.push(Node { cost: commands.len(), order, emu, commands });
        }
    }
    ExhaustiveResult { commands: None, nodes, stop: StopReason::Refused("no sequence of operators reaches the goal".into()) }
}
