//! The justification analyzer: the paper's episode, its noisy version, a missed goal, a second assembly, why-chains and the CLI's JSON.

use crate::support::*;
use robbie::{explain, Doc, ExplainConfig, Explanation, Kb};

/// Explain the one episode of the facts file `rel` with the built-in library (in memory).
pub fn explain_file(rel: &str) -> Explanation {
    explain_file_with(rel, &[], ExplainConfig::default())
}

pub fn explain_file_with(rel: &str, extra: &[(&str, &str)], config: ExplainConfig) -> Explanation {
    let kb = memory_store(&[rel]);
    let extra_docs: Vec<Doc> = extra.iter().map(|(f, t)| Doc::parse(f, t).unwrap()).collect();
    if !extra_docs.is_empty() {
        kb.load(&extra_docs, false).unwrap();
    }
    let ep = kb.episode(&episode_name(rel)).unwrap().unwrap();
    explain(&ep, &library(&kb), config).expect("explains")
}

/// The instance texts of the explanation, without their command intervals.
fn instances(x: &Explanation) -> Vec<String> {
    let mut v: Vec<String> = x
        .network
        .instances
        .iter()
        .map(|i| format!("{}({})", i.schema, i.bindings.iter().map(|(_, v)| v.as_str()).collect::<Vec<_>>().join(", ")))
        .collect();
    v.sort();
    v.dedup();
    v
}

/// Check an explanation: reached or not, the instances it must contain, needed commands,
/// pieces of the result.
fn check(x: &Explanation, achieved: bool, contains: &[&str], needed: &[u32], pieces: &[&str]) {
    assert_eq!(x.achieved, achieved, "{}", x.to_text());
    let inst = instances(x);
    for c in contains {
        assert!(inst.iter().any(|i| i == c), "{c} missing from {inst:#?}");
    }
    assert_eq!(x.needed, needed, "{}", x.to_text());
    assert_eq!(x.pieces, pieces);
}

#[test]
fn the_papers_episode_is_explained() {
    let x = explain_file("facts/paper/fig4.robbie");
    check(
        &x,
        true,
        &[
            "OrientFeatureUp(A, socket)",
            "MoveAside(D, C, B)",
            "StackAligned(C, bore, A, socket)",
            "InsertThrough(D, shaft, C, bore, A, socket)",
            "Insert(D, shaft, A, socket)",
            "RigidJoint(D, A)",
            "CylindricalJoint(C, D)",
            "RevoluteJoint(A, C)",
        ],
        &(1..=19).collect::<Vec<_>>(),
        &["A", "C", "D"],
    );
    // commands 7-9 are one move of D aside
    let carry = x.network.instances.iter().find(|i| i.text == "Carry(7, 9, D)").expect("one carry over 7-9");
    let aside = x.network.instances.iter().find(|i| i.schema.0 == "MoveAside").unwrap();
    assert!(aside.parts.contains(&carry.id));
    assert!(!x.network.instances.iter().any(|i| i.schema.0 == "Carry" && i.interval.is_some_and(|(a, e)| a >= 7 && e <= 9 && (a, e) != (7, 9))));
    insta::assert_snapshot!("fig4_explanation", x.to_text());
}

#[test]
fn why_18_names_the_insertion_and_its_joints_up_to_the_goal() {
    let x = explain_file("facts/paper/fig4.robbie");
    let w = x.why_command(18).unwrap();
    assert!(w.needed);
    let text: Vec<&str> = w.chain.iter().map(|s| s.text.as_str()).collect();
    for needle in ["InsertMove(18, 18, D, shaft", "Insert(15, 19, D, shaft", "RigidJoint(D, A)", "CylindricalJoint(C, D)", "RevoluteJoint(A, C)", "WheelAndPegAssembly(A, C)"] {
        assert!(text.iter().any(|t| t.contains(needle)), "{needle} not in {text:#?}");
    }
    let w7 = x.why_command(7).unwrap();
    assert!(w7.chain[0].text.contains("Carry(7, 9, D)"), "{:?}", w7.chain);
    assert!(w7.chain.iter().any(|s| s.text.contains("clear(C)")));
    let b = x.why_piece("B");
    assert!(!b.needed);
    assert!(x.why_piece("C").needed);
    assert!(x.why_command(20).is_none());
}

#[test]
fn noise_is_not_needed_and_leaves_the_explanation_the_same() {
    let clean = explain_file("facts/paper/fig4.robbie");
    let noisy = explain_file("facts/paper/fig4-noisy.robbie");
    // the noisy file's commands 3-6 and 10-24 are the clean 1-19
    let map = |t: u32| match t {
        1..=4 => t + 2,
        5..=19 => t + 5,
        _ => unreachable!(),
    };
    let mapped: Vec<u32> = clean.needed.iter().map(|&t| map(t)).collect();
    assert_eq!(noisy.needed, mapped);
    assert_eq!(noisy.not_needed, vec![1, 2, 7, 8, 9, 25, 26, 27, 28]);
    assert_eq!(instances(&noisy), instances(&clean));
    assert_eq!(noisy.pieces, clean.pieces);
    let w = noisy.why_command(8).unwrap();
    assert!(!w.needed);
    assert!(w.chain[0].text.contains("closed on nothing"), "{:?}", w.chain);
}

#[test]
fn an_episode_that_misses_the_goal_names_the_closest_unmet_condition() {
    let x = explain_file("facts/examples/headless.robbie");
    assert!(!x.achieved);
    let u = x.unmet.clone().unwrap();
    assert!(u.contains("CylindricalJoint(C, D)") && u.contains("RigidJoint(D, A)"), "{u}");
    assert!(u.contains("travel(C, ?h, D, ?s, ?lo, hard, ?hi, hard)") && u.contains("soft"), "{u}");
    assert!(x.network.instances.is_empty());
    assert!(x.needed.is_empty());
}

#[test]
fn a_second_assembly_is_explained() {
    let x = explain_file("facts/examples/axle.robbie");
    check(
        &x,
        true,
        &["StackAligned(Pulley, hub, Plate, pocket)", "InsertThrough(Pin, stem, Pulley, hub, Plate, pocket)", "RevoluteJoint(Plate, Pulley)"],
        &(1..=9).collect::<Vec<_>>(),
        &["Pin", "Plate", "Pulley"],
    );
}

#[test]
fn incremental_observation_gives_the_same_explanation_as_one_evaluation() {
    for f in ["facts/paper/fig4.robbie", "facts/paper/fig4-noisy.robbie", "facts/examples/axle.robbie", "facts/examples/headless.robbie"] {
        let a = explain_file_with(f, &[], ExplainConfig { incremental: true });
        let b = explain_file_with(f, &[], ExplainConfig { incremental: false });
        assert_eq!(a.to_text(), b.to_text(), "{f}");
    }
}

#[test]
fn the_cli_prints_json_and_stores_the_explanation() {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["load", "facts/paper/fig4.robbie"]).code, 0);
    let run = robbie_at(&store, &["explain", "fig4", "--json"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let j: serde_json::Value = serde_json::from_str(&run.stdout).unwrap();
    assert_eq!(j["goal"], "WheelAndPegAssembly(A, C)");
    assert_eq!(j["achieved"], true);
    assert_eq!(j["needed"].as_array().unwrap().len(), 19);
    assert_eq!(j["not_needed"].as_array().unwrap().len(), 0);
    assert!(!j["pieces"].as_array().unwrap().iter().any(|p| p == "B"));
    let s = j["schemata"].as_array().unwrap();
    assert!(s.iter().any(|i| i["name"] == "RevoluteJoint" && i["bindings"]["a"] == "A" && i["bindings"]["c"] == "C"));
    assert!(s.iter().any(|i| i["name"] == "Carry" && i["commands"] == serde_json::json!([7, 8, 9])));
    let why = robbie_at(&store, &["why", "fig4", "18", "--json"]);
    let w: serde_json::Value = serde_json::from_str(&why.stdout).unwrap();
    assert_eq!(w["command"], 18);
    assert_eq!(w["needed"], true);
    assert!(w["chain"].as_array().unwrap().len() >= 4);
    let dot = robbie_at(&store, &["explain", "fig4", "--dot"]);
    assert!(dot.stdout.starts_with("digraph explanation {"));
    let kb = Kb::open(&store).unwrap();
    let g = kb.explanation_graph("fig4").unwrap().expect("stored");
    assert!(g.node_count() > 19);
    drop(kb);
    let bad = robbie_at(&store, &["why", "fig4", "40"]);
    assert_eq!(bad.code, 2, "a command that does not exist is a usage error");
    assert!(bad.stderr.contains("there is no command 40"), "{}", bad.stderr);
}
