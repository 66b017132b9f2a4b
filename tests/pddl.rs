//! `robbie export pddl`: one action per task schema with a generator, and files Fast Downward solves at the cost of robbie's own plan (figures 5 and 6 and a clutter world; skipped, saying so, when Fast Downward is not installed: `scripts/compare-planners --install` puts it in target/fd-venv, `ROBBIE_FD_VENV` names another venv).

use crate::support::*;
use serde_json::Value;
use std::path::{Path, PathBuf};

#[path = "../benches/common/clutter.rs"]
mod clutter;

/// A store holding the paper's example with its schema learned.
fn learned_store(dir: &Path) -> PathBuf {
    let store = dir.join("store");
    assert_eq!(robbie_at(&store, &["load", "facts/paper/fig4.robbie"]).code, 0);
    let run = robbie_at(&store, &["learn", "fig4"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    store
}

/// The schemata of the built-in library that name a generator (`by(..)`), from its text.
fn generator_schemata() -> Vec<String> {
    let mut out = Vec::new();
    for f in ["facts/schemata/tasks.robbie", "facts/schemata/causality.robbie", "facts/schemata/joints.robbie"] {
        let text = repo_file(f);
        let text = std::fs::read_to_string(text).unwrap();
        let mut current: Option<String> = None;
        for line in text.lines() {
            let l = line.trim();
            if let Some(rest) = l.strip_prefix("schema ") {
                current = rest.split_whitespace().next().map(str::to_string);
            } else if l.starts_with("by(") {
                out.extend(current.take());
            }
        }
    }
    out.sort();
    out
}

#[test]
fn export_pddl_writes_an_action_per_generator_schema_and_the_worlds_goal() {
    let dir = scratch();
    let store = learned_store(dir.path());
    let out = dir.path().join("fig6");
    let o = out.display().to_string();
    let run = robbie_at(&store, &["export", "pddl", "facts/paper/fig6.robbie", "-o", &o, "--json"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let v: Value = serde_json::from_str(&run.stdout).unwrap();
    let mut schemata: Vec<String> = v["actions"].as_array().unwrap().iter().map(|a| a["schema"].as_str().unwrap().to_string()).collect();
    schemata.sort();
    assert_eq!(schemata, generator_schemata());
    let domain = std::fs::read_to_string(out.join("domain.pddl")).unwrap();
    for a in v["actions"].as_array().unwrap() {
        let name = a["action"].as_str().unwrap();
        assert!(domain.contains(&format!("(:action {name}\n")), "no action {name} in\n{domain}");
    }
    // the goal is the learned schema's pre and effects, bound to the world's pieces
    let goal: Vec<&str> = v["goals"][0].as_array().unwrap().iter().map(|g| g.as_str().unwrap()).collect();
    for g in ["facing(A, socket, up)", "on(C, A)", "coaxial(C, bore, A, socket)"] {
        assert!(goal.contains(&g), "{g} not in the goal {goal:?}");
    }
    let problem = std::fs::read_to_string(out.join("problem.pddl")).unwrap();
    assert!(problem.contains("(facing A socket up)") && problem.contains("(:goal (and"), "{problem}");
    // the start: figure 6's tower, and no fact about a feature no condition names
    for f in ["(on A table)", "(on C A)", "(on D C)", "(facing A socket down)"] {
        assert!(problem.contains(f), "{f} not in\n{problem}");
    }
    // `-o -`: both files on standard output
    let run = robbie_at(&store, &["export", "pddl", "facts/paper/fig6.robbie", "-o", "-"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert_eq!(run.stdout, format!("{domain}\n{problem}"));
}

/// The venv's python and Fast Downward's driver script, when installed.
fn fast_downward() -> Option<(PathBuf, PathBuf)> {
    let venv = std::env::var_os("ROBBIE_FD_VENV").map(PathBuf::from).unwrap_or_else(|| root().join("target/fd-venv"));
    let python = venv.join("bin/python");
    let lib = std::fs::read_dir(venv.join("lib")).ok()?;
    for e in lib.flatten() {
        let script = e.path().join("site-packages/up_fast_downward/downward/fast-downward.py");
        if python.exists() && script.exists() {
            return Some((python, script));
        }
    }
    None
}

/// The cost of Fast Downward's optimal plan (A* with the admissible h^max, which handles the
/// domain's conditional effects) for the export in `dir`.
fn optimal_cost(fd: &(PathBuf, PathBuf), dir: &Path) -> u64 {
    let plan = dir.join("plan");
    let out = std::process::Command::new(&fd.0)
        .current_dir(dir)
        .arg(&fd.1)
        .args(["--plan-file", "plan"])
        .arg(dir.join("domain.pddl"))
        .arg(dir.join("problem.pddl"))
        .args(["--search", "astar(hmax())"])
        .output()
        .expect("fast-downward.py runs");
    let text = std::fs::read_to_string(&plan).unwrap_or_else(|_| panic!("no plan from Fast Downward:\n{}", String::from_utf8_lossy(&out.stdout)));
    let cost = text.lines().find_map(|l| l.strip_prefix("; cost = ")).and_then(|l| l.split_whitespace().next()).and_then(|n| n.parse().ok());
    cost.unwrap_or_else(|| panic!("no cost in\n{text}"))
}

#[test]
fn fast_downward_solves_the_export_at_the_cost_of_robbies_plan() {
    let Some(fd) = fast_downward() else {
        eprintln!("skipped: Fast Downward is not installed (scripts/compare-planners --install, or ROBBIE_FD_VENV=VENV)");
        return;
    };
    let dir = scratch();
    let store = learned_store(dir.path());
    let world = dir.path().join("clutter.robbie");
    std::fs::write(&world, format!("episode clutter {{\n{} goal(WheelAndPegAssembly(A, C)).\n}}\n", clutter::clutter_pieces(9))).unwrap();
    // and a jig whose one well is taken: the rim goes into the other, nothing moved (the room
    // over a hole, not the jig's whole top, is what StackAligned needs), or only the block in
    // its way (in_way)
    let worlds = [
        repo_file("facts/paper/fig5.robbie"),
        repo_file("facts/paper/fig6.robbie"),
        world.display().to_string(),
        repo_file("tests/fixtures/wells/one-well-taken.robbie"),
        repo_file("tests/fixtures/wells/crowded-jig.robbie"),
    ];
    let mut costs = Vec::new();
    for (i, w) in worlds.iter().enumerate() {
        let plan = robbie_at(&store, &["plan", w, "--json"]);
        assert_eq!(plan.code, 0, "robbie plan {w}: {}", plan.stderr);
        let v: Value = serde_json::from_str(&plan.stdout).unwrap();
        let commands = v["commands"].as_array().unwrap().len() as u64;
        let out = dir.path().join(format!("export{i}"));
        let o = out.display().to_string();
        let run = robbie_at(&store, &["export", "pddl", w, "-o", &o]);
        assert_eq!(run.code, 0, "robbie export pddl {w}: {}", run.stderr);
        let cost = optimal_cost(&fd, &out);
        assert_eq!(cost, commands, "{w}: Fast Downward's optimal plan costs {cost}, robbie's plan has {commands} commands");
        costs.push(cost);
    }
    // figure 6 turns the base over (a half turn costs two commands more than a quarter turn)
    assert!(costs[1] > costs[0], "{costs:?}");
}
