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
        &(1..=18).collect::<Vec<_>>(),
        &["A", "C", "D"],
    );
    // the goal held after the insertion (18); the open after it (19) is not needed
    assert_eq!((x.goal_first_held, x.not_needed.clone(), x.keeps_goal.clone()), (Some(18), vec![19], vec![]));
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
    for needle in ["InsertMove(18, 18, D, shaft", "Insert(15, 19, D, shaft", "RigidJoint(18, D, A)", "CylindricalJoint(18, C, D)", "RevoluteJoint(18, A, C)", "WheelAndPegAssembly(A, C)"] {
        assert!(text.iter().any(|t| t.contains(needle)), "{needle} not in {text:#?}");
    }
    let w7 = x.why_command(7).unwrap();
    assert!(w7.chain[0].text.contains("Carry(7, 9, D)"), "{:?}", w7.chain);
    assert!(w7.chain.iter().any(|s| s.text.contains("clear(C)")));
    let b = x.why_piece("B");
    assert!(!b.needed);
    assert!(x.why_piece("C").needed);
    assert!(x.why_command(20).is_none());
    let w19 = x.why_command(19).unwrap();
    assert!(!w19.needed && w19.chain.iter().any(|s| s.text.contains("after command 18")), "{:?}", w19.chain);
}

#[test]
fn joints_are_activated_with_the_command_that_makes_them_true() {
    for (f, insertion) in [("facts/paper/fig4.robbie", 18), ("facts/examples/axle.robbie", 8)] {
        let x = explain_file(f);
        let joints: Vec<(u32, &str)> =
            x.timeline.iter().filter(|e| e.event == "activated" && e.schema.ends_with("Joint")).map(|e| (e.command, e.schema.as_str())).collect();
        let mut kinds: Vec<&str> = joints.iter().map(|(_, k)| *k).collect();
        kinds.sort();
        assert_eq!(kinds, ["CylindricalJoint", "RevoluteJoint", "RigidJoint"], "{f}: {joints:?}");
        assert!(joints.iter().all(|(t, _)| *t == insertion), "{f}: {joints:?}");
        assert_eq!(x.goal_first_held, Some(insertion), "{f}");
        // nothing about a joint is cancelled while it holds (a joint that never held, as the
        // prismatic one a round shaft cannot make, is cancelled when the episode ends)
        assert!(!x.timeline.iter().any(|e| e.event == "cancelled" && kinds.contains(&e.schema.as_str())), "{f}: {}", x.trace_text());
    }
}

#[test]
fn a_command_after_the_goal_held_is_needed_only_when_it_keeps_the_goal() {
    // after the insertion (18) the gripper lets go (19) and rises (20): the goal holds after
    // each, and without the open the rise would pull the peg back out, so 19 keeps the goal;
    // the rise itself keeps nothing
    let text = std::fs::read_to_string("facts/paper/fig4.robbie").unwrap();
    let at = text.rfind('}').unwrap();
    let changed = format!("{}    command(20, translate([0, 0, 1], 50)).\n{}", &text[..at], &text[at..]);
    let kb = memory_store(&[]);
    kb.load(&[Doc::parse("after.robbie", &changed).unwrap()], false).unwrap();
    let ep = kb.episode("fig4").unwrap().unwrap();
    let x = explain(&ep, &library(&kb), ExplainConfig::default()).unwrap();
    assert!(x.achieved, "{}", x.to_text());
    assert_eq!((x.goal_first_held, x.keeps_goal.clone(), x.not_needed.clone()), (Some(18), vec![19], vec![20]), "{}", x.to_text());
    assert_eq!(x.needed, (1..=19).collect::<Vec<_>>());
    let w = x.why_command(19).unwrap();
    assert!(w.needed && w.chain.iter().any(|s| s.text.contains("keeps the goal")), "{:?}", w.chain);
    assert!(x.to_text().contains("kept by: 19"), "{}", x.to_text());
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
    // 24 is the clean 19, the open after the goal first held
    assert_eq!(noisy.not_needed, vec![1, 2, 7, 8, 9, 24, 25, 26, 27, 28]);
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
    assert!(u.contains("CylindricalJoint(19, C, D)") && u.contains("RigidJoint(19, D, A)"), "{u}");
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
        &(1..=8).collect::<Vec<_>>(),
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
    assert_eq!(j["needed"].as_array().unwrap().len(), 18);
    assert_eq!(j["not_needed"], serde_json::json!([19]));
    assert_eq!(j["goal_first_held"], 18);
    assert!(!j["pieces"].as_array().unwrap().iter().any(|p| p == "B"));
    let s = j["schemata"].as_array().unwrap();
    assert!(s.iter().any(|i| i["name"] == "RevoluteJoint" && i["bindings"]["a"] == "A" && i["bindings"]["c"] == "C"));
    assert!(s.iter().any(|i| i["name"] == "Carry" && i["commands"] == serde_json::json!([7, 8, 9])));
    let why = robbie_at(&store, &["why", "fig4", "18", "--json"]);
    let w: serde_json::Value = serde_json::from_str(&why.stdout).unwrap();
    assert_eq!(w["command"], 18);
    assert_eq!(w["needed"], true);
    assert!(w["chain"].as_array().unwrap().len() >= 4);
    assert!(j["redundant"].as_array().unwrap().iter().any(|r| r["commands"] == serde_json::json!([7, 8, 9]) && r["replacement"].as_str().is_some_and(|m| m.starts_with("move_to(")) && r["why"].is_string()));
    assert!(j["timeline"].as_array().unwrap().iter().any(|e| e["event"] == "cancelled"));
    let trace = robbie_at(&store, &["explain", "fig4", "--trace"]);
    assert_eq!(trace.code, 0, "{}", trace.stderr);
    assert!(trace.stdout.lines().any(|l| l.contains(": cancelled ") && l.contains("?p = ")), "{}", trace.stdout);
    let dot = robbie_at(&store, &["explain", "fig4", "--dot"]);
    assert!(dot.stdout.starts_with("digraph explanation {"));
    let kb = Kb::open_wait(&store, std::time::Duration::from_secs(10)).unwrap();
    let g = kb.explanation_graph("fig4").unwrap().expect("stored");
    assert!(g.node_count() > 19);
    drop(kb);
    let bad = robbie_at(&store, &["why", "fig4", "40"]);
    assert_eq!(bad.code, 2, "a command that does not exist is a usage error");
    assert!(bad.stderr.contains("there is no command 40"), "{}", bad.stderr);
}

#[test]
fn the_carry_over_b_is_one_move_to_and_the_insertion_is_crucial() {
    let x = explain_file("facts/paper/fig4.robbie");
    let runs: Vec<(Vec<u32>, Option<String>)> = x.redundant.iter().map(|r| (r.commands.clone(), r.replacement.clone())).collect();
    assert_eq!(runs.len(), 1, "{runs:?}");
    assert_eq!(runs[0].0, vec![7, 8, 9]);
    // the pose the three translates end at: above B, where D is let go
    assert!(runs[0].1.as_deref().is_some_and(|m| m.starts_with("move_to(pose([-125, 250, 110]")), "{runs:?}");
    assert_eq!(x.crucial.iter().map(|c| c.command).collect::<Vec<_>>(), vec![18]);
    assert!(x.crucial[0].why.contains("interpenetrating"), "{}", x.crucial[0].why);
    let text = x.to_text();
    assert!(text.contains("redundant: 7-9, replaced by move_to(") && text.contains("crucial: 18."), "{text}");
    assert!(x.why_command(8).unwrap().chain.iter().any(|s| s.text.contains("redundant")));
    assert!(x.why_command(18).unwrap().chain.iter().any(|s| s.text.contains("crucial")));
    assert!(!x.why_command(13).unwrap().chain.iter().any(|s| s.text.contains("redundant") || s.text.contains("crucial")));
    // the joints hold once the shaft is pushed in, before the gripper lets go
    assert_eq!(x.goal_first_held, Some(18));
}

#[test]
fn a_wiggle_while_carrying_is_not_needed() {
    let x = explain_file("facts/examples/wiggle.robbie");
    assert!(x.achieved);
    assert!(x.not_needed.contains(&9) && x.not_needed.contains(&10), "{}", x.to_text());
    assert!(x.redundant.iter().any(|r| r.commands == [9, 10] && r.replacement.is_none()), "{:?}", x.redundant);
    assert!(x.redundant.iter().any(|r| r.commands == [7, 8, 11] && r.replacement.is_some()), "{:?}", x.redundant);
    assert_eq!(x.crucial.iter().map(|c| c.command).collect::<Vec<_>>(), vec![20]);
}

#[test]
fn suggestions_carry_bindings_and_cancelled_ones_never_activate() {
    for f in ["facts/paper/fig4.robbie", "facts/paper/fig4-noisy.robbie", "facts/examples/axle.robbie"] {
        let x = explain_file(f);
        let cancelled: Vec<_> = x.timeline.iter().filter(|e| e.event == "cancelled").collect();
        assert!(!cancelled.is_empty(), "{f}");
        for c in &cancelled {
            // removed from the working set: never activated afterwards
            assert!(
                !x.timeline.iter().any(|e| e.event == "activated" && e.schema == c.schema && e.by == c.by && e.bindings == c.bindings),
                "{f}: {c}"
            );
            assert!(c.why.is_some());
        }
        // every suggestion ends activated or cancelled, once
        for s in x.timeline.iter().filter(|e| e.event == "suggested") {
            let ends = x
                .timeline
                .iter()
                .filter(|e| e.event != "suggested" && e.schema == s.schema && e.by == s.by && e.bindings == s.bindings && e.command >= s.command)
                .count();
            assert!(ends >= 1, "{f}: {s} neither activated nor cancelled");
        }
        // an activation agrees with the suggestion's bindings
        for a in x.timeline.iter().filter(|e| e.event == "activated") {
            let inst = a.instance.clone().unwrap_or_default();
            for (_, v) in &a.bindings {
                assert!(inst.contains(v.as_str()), "{f}: {a}");
            }
        }
    }
    let x = explain_file("facts/paper/fig4.robbie");
    // PutDown(4, 4, A, table) suggests stacking A on the table, which cannot be: cancelled at 4
    assert!(x.timeline.iter().any(|e| e.event == "cancelled" && e.command == 4 && e.schema == "Stack" && e.bindings.contains(&("p".into(), "A".into()))));
    assert!(x.trace_text().lines().count() > x.timeline.len());
    // an activation names the instance as far as it got with its command, not the empty carry
    // right after the grasp
    let carries: Vec<(u32, &str)> =
        x.timeline.iter().filter(|e| e.event == "activated" && e.schema == "Carry").map(|e| (e.command, e.instance.as_deref().unwrap_or(""))).collect();
    assert_eq!(carries, [(3, "Carry(3, 3, A)"), (7, "Carry(7, 7, D)"), (13, "Carry(13, 13, C)"), (17, "Carry(17, 17, D)")]);
    // one move inserts D into both holes: both insertions activate the suggestion of command 18
    let inserts: Vec<&str> =
        x.timeline.iter().filter(|e| e.event == "activated" && e.schema == "InsertMove").map(|e| e.instance.as_deref().unwrap_or("")).collect();
    assert_eq!(inserts, ["InsertMove(18, 18, D, shaft, A, socket)", "InsertMove(18, 18, D, shaft, C, bore)"]);
}

// ---- property: needed means needed, over random noisy versions of the paper's episode ----

use proptest::prelude::*;

/// The paper's episode with noise: at each point where the gripper is open and empty before
/// an approach (`noise`: a wander of the empty gripper, a turn of it, or a close on nothing
/// and an open), and a wiggle there and back after each lift of a held piece (`wiggle`).
fn noisy_episode(noise: &[(u8, i32, i32)], wiggle: Option<(u8, u32)>) -> String {
    let text = std::fs::read_to_string(root().join("facts/paper/fig4.robbie")).unwrap();
    let mut out = String::new();
    let mut cmds: Vec<String> = Vec::new();
    let mut prev: Option<String> = None;
    let mut slot = 0usize;
    for line in text.lines() {
        let t = line.trim_start();
        let Some(rest) = t.strip_prefix("command(") else {
            if t.starts_with('}') {
                for (k, c) in cmds.iter().enumerate() {
                    out.push_str(&format!("    command({}, {c}).\n", k + 1));
                }
            }
            out.push_str(&line.replace("episode fig4 {", "episode noisy {"));
            out.push('\n');
            continue;
        };
        let body = rest.split_once(", ").unwrap().1;
        let cmd = body[..body.rfind(").").unwrap()].to_string();
        let ready = prev.as_deref().is_none_or(|p| p == "open") && cmd.starts_with("move_to");
        if ready {
            if let Some(&(kind, x, y)) = noise.get(slot) {
                let wander = format!("move_to(pose([{x}, {y}, 300], rot(x, 180)))");
                match kind % 4 {
                    0 => cmds.push(wander),
                    1 => cmds.push(format!("rotate(z, {})", 10 + x.rem_euclid(60))),
                    2 => cmds.extend([wander, "close".into(), "open".into()]),
                    _ => {}
                }
            }
            slot += 1;
        }
        cmds.push(cmd.clone());
        if let (Some((dir, d)), true) = (wiggle, cmd.starts_with("translate([0, 0, 1]")) {
            let axis = ["[1, 0, 0]", "[-1, 0, 0]", "[0, 1, 0]", "[0, -1, 0]"][dir as usize % 4];
            let back = ["[-1, 0, 0]", "[1, 0, 0]", "[0, -1, 0]", "[0, 1, 0]"][dir as usize % 4];
            cmds.push(format!("translate({axis}, {d})"));
            cmds.push(format!("translate({back}, {d})"));
        }
        prev = Some(cmd.split('(').next().unwrap_or("").to_string());
    }
    out
}

/// Whether the goal holds after the episode's commands without those in `drop`.
fn goal_without(kb: &Kb, drop: &[u32]) -> bool {
    let ep = kb.episode("noisy").unwrap().unwrap();
    let lib = library(kb);
    let cmds: Vec<robbie::Command> =
        ep.commands.iter().enumerate().filter(|(i, _)| !drop.contains(&(*i as u32 + 1))).map(|(_, c)| c.clone()).collect();
    let trace = robbie::simulate(&ep.world, &cmds).unwrap();
    let model = robbie::Model::build(&ep.world).unwrap();
    let last = trace.steps.last().map_or(&trace.initial, |s| &s.facts);
    robbie::goal_holds(&robbie::goal_rules(&lib), &ep.world, &model, last, ep.goal.as_ref().unwrap()).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 5, ..ProptestConfig::default() })]

    #[test]
    fn needed_means_needed_over_random_noisy_episodes(
        noise in prop::collection::vec((0..4u8, -100..100i32, -100..100i32), 4),
        wiggle in prop::option::of((0..4u8, 5..30u32)),
    ) {
        let kb = memory_store(&[]);
        let text = noisy_episode(&noise, wiggle);
        kb.load(&[Doc::parse("noisy.robbie", &text).unwrap()], false).unwrap();
        let ep = kb.episode("noisy").unwrap().unwrap();
        let x = explain(&ep, &library(&kb), ExplainConfig::default()).unwrap();
        prop_assert!(x.achieved, "{}", x.to_text());
        let n = x.commands.len() as u32;
        // one answer: why and explain agree on every command
        for t in 1..=n {
            prop_assert_eq!(x.why_command(t).unwrap().needed, x.needed.contains(&t), "command {}", t);
        }
        let idle: Vec<&Vec<u32>> = x.redundant.iter().filter(|r| r.replacement.is_none()).map(|r| &r.commands).collect();
        let merged: Vec<u32> = x.redundant.iter().filter(|r| r.replacement.is_some()).flat_map(|r| r.commands.clone()).collect();
        // deleting a stretch that changes nothing, as a whole, still reaches the goal
        for run in &idle {
            prop_assert!(goal_without(&kb, run), "without {:?}:\n{}", run, x.to_text());
        }
        // and so does deleting them all (one alone may be half of a pair that changes
        // nothing, a close on nothing and the open after it)
        prop_assert!(goal_without(&kb, &x.not_needed), "without {:?}:\n{}", x.not_needed, x.to_text());
        // deleting a needed command breaks the goal, unless it is reported redundant (or
        // comes after the goal first held)
        let held = x.goal_first_held.unwrap_or(n);
        let schemata = |x: &Explanation| -> Vec<String> {
            let mut v: Vec<String> = x.network.instances.iter().map(|i| i.schema.0.clone()).collect();
            v.sort();
            v
        };
        for &t in x.needed.iter().filter(|t| !merged.contains(t) && **t <= held) {
            if goal_without(&kb, &[t]) {
                // the goal survives (a drop can insert a shaft too): then a step of the
                // explanation must be gone
                let mut ep2 = ep.clone();
                ep2.commands.remove(t as usize - 1);
                ep2.command_text.remove(t as usize - 1);
                let y = explain(&ep2, &library(&kb), ExplainConfig::default()).unwrap();
                prop_assert!(!y.achieved || schemata(&y) != schemata(&x), "without needed {}, nothing breaks:\n{}", t, x.to_text());
            }
        }
    }
}

/// Explain the one episode of a missed-goal fixture and check the named failure.
fn check_failure(rel: &str, command: u32, event: &[&str], pieces: &[&str]) {
    let x = explain_file(rel);
    assert!(!x.achieved, "{}", x.to_text());
    let f = x.failure.clone().unwrap_or_else(|| panic!("{rel}: no failing command named\n{}", x.to_text()));
    assert_eq!(f.command, command, "{rel}: {f:?}");
    assert_eq!(f.text, x.commands[command as usize - 1]);
    for e in event {
        assert!(f.event.contains(e), "{rel}: {e:?} not in {:?}", f.event);
    }
    assert_eq!(f.pieces, pieces, "{rel}");
    let text = x.to_text();
    assert!(text.contains(&format!("failing command: {command} {}: {}", f.text, f.event)), "{text}");
    // the unmet condition in words: the relation's documentation with the pieces put in
    assert!(!x.unmet_in_words.is_empty(), "{text}");
    assert!(x.unmet_in_words.iter().all(|w| !w.contains("fl(")), "{:?}", x.unmet_in_words);
    assert!(text.contains("in words: "), "{text}");
}

#[test]
fn a_press_beside_the_hole_names_the_translate_that_stopped_at_contact() {
    check_failure("tests/fixtures/failures/offset.robbie", 4, &["stopped at contact with piece Base", "of 40.000 mm"], &["Base", "Pin"]);
    let x = explain_file("tests/fixtures/failures/offset.robbie");
    assert!(x.unmet_in_words.iter().any(|w| w.contains("of Pin lies coaxially in hole of Base")), "{:?}", x.unmet_in_words);
    // no insertion ever held: no fact of another fluent (a pose) is offered as the nearest
    assert!(!x.unmet.as_deref().unwrap_or("").contains("nearest"), "{:?}", x.unmet);
}

#[test]
fn a_grasp_of_nothing_names_the_close_on_nothing() {
    check_failure("tests/fixtures/failures/empty.robbie", 2, &["closed on nothing", "no piece at the hotspot"], &[]);
}

#[test]
fn the_headless_peg_names_the_insertion_that_stopped_at_the_wheel_not_the_release() {
    // the open after it lets D settle 5 mm into the socket: what letting go does, not a failure
    check_failure("facts/examples/headless.robbie", 18, &["stopped at contact", "with piece C", "of 50.000 mm"], &["C", "D"]);
    // the nearest is the same fluent with other values: the travel has a soft end, not a stop
    let x = explain_file("facts/examples/headless.robbie");
    assert!(x.unmet.as_deref().unwrap_or("").contains("(nearest: fl(19, travel(C, bore, D, shaft, -25, soft, 0, hard)))"), "{:?}", x.unmet);
}

#[test]
fn a_reached_goal_names_no_failure() {
    let x = explain_file("facts/paper/fig4.robbie");
    assert!(x.failure.is_none() && x.unmet_in_words.is_empty());
}

/// The explanation as stored for `why` answers every command and piece as the one computed.
#[test]
fn the_stored_answers_agree_with_the_explanation_on_every_command_and_piece() {
    for f in ["facts/paper/fig4.robbie", "facts/paper/fig4-noisy.robbie", "facts/examples/wiggle.robbie", "facts/examples/spindle.robbie", "facts/examples/axle.robbie", "facts/examples/headless.robbie"] {
        let x = explain_file(f);
        let back = robbie::explanation_from_answers(&robbie::explanation_answers(&x), &x.digest).expect("reads back");
        assert!(back.trace.is_none());
        for t in 1..=x.commands.len() as u32 + 1 {
            assert_eq!(back.why_command(t), x.why_command(t), "{f} command {t}");
        }
        let kb = memory_store(&[f]);
        let ep = kb.episode(&episode_name(f)).unwrap().unwrap();
        for p in &ep.world.pieces {
            assert_eq!(back.why_piece(&p.name), x.why_piece(&p.name), "{f} piece {}", p.name);
        }
        assert_eq!((&back.needed, &back.redundant, &back.crucial, &back.timeline, &back.failure), (&x.needed, &x.redundant, &x.crucial, &x.timeline, &x.failure));
    }
}

/// `why` answers from the stored explanation while the episode and library are unchanged,
/// and recomputes (and records) it when either changed; both answers agree.
#[test]
fn why_reads_the_stored_explanation_until_the_episode_or_library_changes() {
    let dir = scratch();
    let store = dir.path().join("store");
    let why = |store: &std::path::Path| -> serde_json::Value {
        let run = robbie_at(store, &["why", "fig4", "19", "--json"]);
        assert_eq!(run.code, 0, "{}", run.stderr);
        serde_json::from_str(&run.stdout).unwrap()
    };
    assert_eq!(robbie_at(&store, &["load", "facts/paper/fig4.robbie"]).code, 0);
    assert_eq!(why(&store)["explanation"], "recomputed", "nothing stored yet");
    assert_eq!(robbie_at(&store, &["explain", "fig4"]).code, 0);
    let stored = why(&store);
    assert_eq!(stored["explanation"], "stored");
    // another assembly's knowledge changes the library: recomputed, the same answer
    assert_eq!(robbie_at(&store, &["load", "facts/examples/axle.robbie"]).code, 0);
    let again = why(&store);
    assert_eq!(again["explanation"], "recomputed");
    assert_eq!((&again["chain"], &again["needed"]), (&stored["chain"], &stored["needed"]));
    assert_eq!(why(&store)["explanation"], "stored", "the recomputed explanation was recorded");
    // the episode changed (a command more): recomputed, and the answer follows the episode
    let text = std::fs::read_to_string("facts/paper/fig4.robbie").unwrap();
    let at = text.rfind('}').unwrap();
    let changed = dir.path().join("fig4.robbie");
    std::fs::write(&changed, format!("{}    command(20, translate([0, 0, 1], 50)).\n{}", &text[..at], &text[at..])).unwrap();
    assert_eq!(robbie_at(&store, &["load", "--replace", changed.to_str().unwrap()]).code, 0);
    let changed = why(&store);
    assert_eq!(changed["explanation"], "recomputed");
    assert_eq!(changed["needed"], true, "with a rise after it, the open keeps the goal: {changed}");
}

/// The joints' free variables follow from the shapes' symmetry: each episode's result has the
/// joint named, with exactly these free variables, its observed pose fitting the transform,
/// and none of the joints listed as absent (a square shaft loose in a square bore slides but
/// cannot turn: prismatic, not cylindrical).
#[test]
fn joints_follow_from_the_shapes_symmetry() {
    let cases: &[(&str, &str, &[&str], &[&str])] = &[
        ("facts/examples/axle.robbie", "CylindricalJoint", &["tz", "rz"], &["PrismaticJoint"]),
        ("tests/fixtures/square-slide.robbie", "PrismaticJoint", &["tz"], &["CylindricalJoint", "RigidJoint"]),
    ];
    for (rel, kind, free, absent) in cases {
        let x = explain_file(rel);
        assert!(x.achieved, "{rel}: {}", x.to_text());
        let j = x.joints.iter().find(|j| j.kind == *kind).unwrap_or_else(|| panic!("{rel}: no {kind} in {:#?}", x.joints));
        assert_eq!(j.free.iter().map(|(v, _)| v.name()).collect::<Vec<_>>(), *free, "{rel}");
        assert!(j.holds.is_ok(), "{rel}: {:?}", j.holds);
        for a in *absent {
            assert!(x.joints.iter().all(|j| j.kind != *a), "{rel}: {a} in {:#?}", x.joints);
        }
    }
}

/// The stored explanation's digest covers the robbie that computed it: another version, or the
/// same version built with other built-in facts (a rule of the schema library changed), gives
/// another digest, and `why` recomputes rather than read back the older build's answers.
#[test]
fn a_stored_explanation_from_another_build_is_not_read_back() {
    use robbie::{explanation_digest, explanation_digest_by, ExplanationBuild};
    let kb = memory_store(&["facts/paper/fig4.robbie"]);
    let ep = kb.episode("fig4").unwrap().unwrap();
    let lib = library(&kb);
    let this = ExplanationBuild::current();
    assert_eq!(explanation_digest(&ep, &lib), explanation_digest_by(this, &ep, &lib));
    let older = ExplanationBuild { version: "0.0.0-older", ..this };
    assert_ne!(explanation_digest_by(older, &ep, &lib), explanation_digest(&ep, &lib), "the version is covered");
    // one built-in file changed by one character (a comparison of a task schema's rule)
    let mut files: Vec<(&str, String)> = this.builtin.iter().map(|(f, t)| (*f, t.to_string())).collect();
    let tasks = files.iter_mut().find(|(f, _)| f.ends_with("tasks.robbie")).expect("the task schemata are built in");
    assert!(tasks.1.contains("next(?e, ?s)"));
    tasks.1 = tasks.1.replacen("next(?e, ?s)", "next(?s, ?e)", 1);
    let refs: Vec<(&str, &str)> = files.iter().map(|(f, t)| (*f, t.as_str())).collect();
    let edited = ExplanationBuild { builtin: &refs, ..this };
    assert_ne!(explanation_digest_by(edited, &ep, &lib), explanation_digest(&ep, &lib), "the built-in facts are covered");
    // a record an older build stored is recomputed by this one
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["load", "facts/paper/fig4.robbie"]).code, 0);
    assert_eq!(robbie_at(&store, &["explain", "fig4"]).code, 0);
    let why = |store: &std::path::Path| -> serde_json::Value {
        let run = robbie_at(store, &["why", "fig4", "8", "--json"]);
        assert_eq!(run.code, 0, "{}", run.stderr);
        serde_json::from_str(&run.stdout).unwrap()
    };
    let fresh = why(&store);
    assert_eq!(fresh["explanation"], "stored");
    {
        let kb = Kb::open_wait(&store, std::time::Duration::from_secs(10)).unwrap();
        let ep = kb.episode("fig4").unwrap().unwrap();
        let lib = library(&kb);
        let mut rec: robbie::ExplanationRecord = kb.explanation_record("fig4").unwrap().unwrap();
        assert_eq!(rec.digest, explanation_digest(&ep, &lib));
        rec.digest = explanation_digest_by(older, &ep, &lib);
        // the older build's answer, which this build must not repeat
        rec.answers["needed"] = serde_json::json!([]);
        kb.put_explanation_record("fig4", Some(&rec)).unwrap();
        kb.flush().unwrap();
    }
    let again = why(&store);
    assert_eq!(again["explanation"], "recomputed", "{again}");
    assert_eq!((&again["needed"], &again["chain"]), (&fresh["needed"], &fresh["chain"]));
}

/// Needed means needed on every example episode: without all the commands not needed the goal
/// is still reached; without any one needed command (not in a run one move_to replaces) the
/// goal, or a step of the explanation, breaks. A translate's start counts: the spindle's
/// approach (a move_to above it, a translate down) needs both.
#[test]
fn needed_means_needed_on_the_example_episodes() {
    let files = [
        "facts/paper/fig4.robbie",
        "facts/paper/fig4-noisy.robbie",
        "facts/examples/wiggle.robbie",
        "facts/examples/spindle.robbie",
        "facts/examples/axle.robbie",
        "facts/examples/rotate.robbie",
        "facts/examples/dowel.robbie",
    ];
    for f in files {
        let kb = memory_store(&[f]);
        let ep = kb.episode(&episode_name(f)).unwrap().unwrap();
        let lib = library(&kb);
        let x = explain(&ep, &lib, ExplainConfig::default()).unwrap();
        assert!(x.achieved, "{f}: {}", x.to_text());
        let reaches = |drop: &[u32]| {
            let cmds: Vec<robbie::Command> = ep.commands.iter().enumerate().filter(|(i, _)| !drop.contains(&(*i as u32 + 1))).map(|(_, c)| c.clone()).collect();
            let trace = robbie::simulate(&ep.world, &cmds).unwrap();
            let model = robbie::Model::build(&ep.world).unwrap();
            let last = trace.steps.last().map_or(&trace.initial, |s| &s.facts);
            robbie::goal_holds(&robbie::goal_rules(&lib), &ep.world, &model, last, ep.goal.as_ref().unwrap()).unwrap()
        };
        assert!(reaches(&x.not_needed), "{f}: without {:?}\n{}", x.not_needed, x.to_text());
        let merged: Vec<u32> = x.redundant.iter().filter(|r| r.replacement.is_some()).flat_map(|r| r.commands.clone()).collect();
        let held = x.goal_first_held.unwrap();
        for &t in x.needed.iter().filter(|t| !merged.contains(t) && **t <= held) {
            if reaches(&[t]) {
                let mut ep2 = ep.clone();
                ep2.commands.remove(t as usize - 1);
                ep2.command_text.remove(t as usize - 1);
                let y = explain(&ep2, &lib, ExplainConfig::default()).unwrap();
                let schemata = |x: &Explanation| {
                    let mut v: Vec<String> = x.network.instances.iter().map(|i| i.schema.0.clone()).collect();
                    v.sort();
                    v
                };
                assert!(!y.achieved || schemata(&y) != schemata(&x), "{f}: without needed {t}, nothing breaks\n{}", x.to_text());
            }
        }
    }
    let x = explain_file("facts/examples/spindle.robbie");
    assert_eq!(x.supports.iter().map(|s| (s.command, s.for_command)).collect::<Vec<_>>(), vec![(6, 7)], "{}", x.to_text());
    let why = x.why_command(6).unwrap();
    assert!(why.needed && why.chain[1].text.contains("command 7 (translate([0, 0, -1], 32)) moves on from the pose it reached"), "{why:?}");
    assert!(why.chain.iter().any(|s| s.text.contains("PickUp(7, 8, Spindle)")), "{why:?}");
    assert!(x.to_text().contains("needed as a start: 6, the pose command 7 moves on from"), "{}", x.to_text());
}

/// Episodes with a command the emulator refuses in the middle: (fixture, the command's
/// number, a part of the refusal in words); the rest of each reaches its goal.
pub const REFUSED: [(&str, u32, &str); 2] = [
    ("tests/fixtures/failures/refused.robbie", 4, "the gripper is already closed"),
    ("tests/fixtures/failures/refused-move.robbie", 3, "Dowel would end interpenetrating Plate"),
];

#[test]
fn a_refused_command_is_named_in_the_text_and_the_json() {
    let dir = scratch();
    let store = dir.path().join("store");
    for (rel, command, reason) in REFUSED {
        // the emulator refuses it: simulate exits 5 naming it
        let sim = robbie_at(&store, &["simulate", rel]);
        assert_eq!(sim.code, 5, "{rel}: {}", sim.stderr);
        assert!(sim.stderr.contains(&format!("command {command} (")) && sim.stderr.contains(reason), "{rel}: {}", sim.stderr);
        let x = explain_file(rel);
        assert!(x.achieved, "{rel}: the rest reaches the goal\n{}", x.to_text());
        assert_eq!(x.refused.len(), 1, "{rel}: {:?}", x.refused);
        let r = &x.refused[0];
        assert_eq!((r.command, r.text.as_str()), (command, x.commands[command as usize - 1].as_str()), "{rel}");
        assert!(r.reason.contains(reason), "{rel}: {:?}", r.reason);
        assert!(!x.needed.contains(&command), "{rel}: a refused command changed nothing, so it is not needed: {:?}", x.needed);
        // the CLI: text and JSON, exit 0 (an explanation, not an error)
        let text = robbie_at(&store, &["explain", rel]);
        assert_eq!(text.code, 0, "{rel}: {}", text.stderr);
        let line = format!("refused command: {command} {}: ", r.text);
        let said = text.stdout.lines().find(|l| l.starts_with(&line)).unwrap_or_else(|| panic!("{rel}: no {line:?} in\n{}", text.stdout));
        assert!(said.contains(reason), "{rel}: {said}");
        let json = robbie_at(&store, &["explain", rel, "--json"]);
        assert_eq!(json.code, 0, "{rel}: {}", json.stderr);
        let v: serde_json::Value = serde_json::from_str(&json.stdout).unwrap();
        let refused = v["refused"].as_array().unwrap_or_else(|| panic!("{rel}: no refused array in {}", json.stdout));
        assert_eq!(refused.len(), 1, "{rel}: {refused:?}");
        assert_eq!(refused[0]["command"], command, "{rel}");
        assert_eq!(refused[0]["text"], r.text.as_str(), "{rel}");
        assert!(refused[0]["reason"].as_str().is_some_and(|s| s.contains(reason)), "{rel}: {refused:?}");
    }
}

#[test]
fn why_a_refused_command_gives_the_refusal_in_words() {
    let dir = scratch();
    let store = dir.path().join("store");
    for (rel, command, reason) in REFUSED {
        let n = command.to_string();
        // twice: the first explains afresh, the second answers from the stored explanation
        for pass in ["fresh", "stored"] {
            let why = robbie_at(&store, &["why", rel, &n]);
            assert_eq!(why.code, 0, "{rel} ({pass}): {}", why.stderr);
            let line = format!("refused command: {command} ");
            let said = why.stdout.lines().find(|l| l.trim_start().starts_with(&line)).unwrap_or_else(|| panic!("{rel} ({pass}): no {line:?} in\n{}", why.stdout));
            assert!(said.contains(reason), "{rel} ({pass}): {said}");
            assert!(why.stdout.contains("not needed") && why.stdout.contains("did not execute it"), "{rel} ({pass}): {}", why.stdout);
            // not the chain of a command that ran and made something true nothing used
            assert!(!why.stdout.contains("it did:") && !why.stdout.contains("redundant") && !why.stdout.contains("what it made true"), "{rel} ({pass}): {}", why.stdout);
        }
        let json = robbie_at(&store, &["why", rel, &n, "--json"]);
        assert_eq!(json.code, 0, "{rel}: {}", json.stderr);
        let v: serde_json::Value = serde_json::from_str(&json.stdout).unwrap();
        assert_eq!(v["needed"], false, "{rel}: {}", json.stdout);
        assert!(v["chain"][0].as_str().is_some_and(|s| s.starts_with(&format!("refused command: {command} ")) && s.contains(reason)), "{rel}: {}", json.stdout);
    }
}

#[test]
fn an_episode_the_emulator_runs_whole_has_nothing_refused() {
    for rel in ["facts/paper/fig4.robbie", "tests/fixtures/failures/offset.robbie", "tests/fixtures/failures/empty.robbie"] {
        let x = explain_file(rel);
        assert!(x.refused.is_empty(), "{rel}: {:?}", x.refused);
        assert!(!x.to_text().contains("refused command"), "{rel}");
    }
}

fn repo_text(rel: &str) -> String {
    std::fs::read_to_string(repo_file(rel)).unwrap()
}

#[test]
fn an_assembly_given_built_holds_from_the_start() {
    // no command suggests a joint: the start state's own `inserted` facts do
    let x = explain_file_with("tests/fixtures/assembled.robbie", &[("fig4.robbie", &repo_text("facts/paper/fig4.robbie"))], ExplainConfig::default());
    assert!(x.achieved, "{}", x.to_text());
    assert_eq!(x.goal_first_held, Some(0), "{}", x.to_text());
    assert!(x.needed.is_empty() && x.commands.is_empty(), "{:?}", x.needed);
    let mut joints: Vec<&str> = x.network.instances.iter().filter(|i| i.joint).map(|i| i.schema.0.as_str()).collect();
    joints.sort_unstable();
    assert_eq!(joints, ["CylindricalJoint", "RevoluteJoint", "RigidJoint"], "{}", x.to_text());
    let text = x.to_text();
    assert!(text.contains("the goal held from the start") && text.contains("needed commands: none"), "{text}");
    // taken apart (the stud lifted out of the stand's well), the same start does not hold it
    let apart = repo_file("tests/fixtures/assembled.robbie");
    let apart = std::fs::read_to_string(apart).unwrap().replace("place(Stud, pose([-40, 60, 15]))", "place(Stud, pose([90, -60, 0]))");
    let dir = scratch();
    let f = dir.path().join("apart.robbie");
    std::fs::write(&f, apart).unwrap();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["load", "facts/paper/fig4.robbie"]).code, 0);
    let run = robbie_at(&store, &["explain", &f.display().to_string()]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert!(run.stdout.contains("is NOT reached"), "{}", run.stdout);
}

#[test]
fn an_assembly_given_built_teaches_nothing() {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["load", "facts/paper/fig4.robbie"]).code, 0);
    let run = robbie_at(&store, &["learn", "tests/fixtures/assembled.robbie"]);
    assert_ne!(run.code, 0);
    assert!(run.stderr.contains("holds from the start: no command builds it"), "{}", run.stderr);
    assert!(!run.stderr.contains("panicked"), "{}", run.stderr);
}

/// My demonstration of a pulley pinned onto a bracket a crate sits on: moving the crate off
/// (1-4) is needed, since the stack onto the bracket needs its top clear (what StackAligned's
/// generator `needs`, made true there by MoveAside), and learning replays the needed commands
/// to the goal. Regression: "not needed: 1-4, 13", why 3 "does not matter for the goal", and
/// learn's replay "its command 3 ... refused: Wheel1 would end interpenetrating Box".
#[test]
fn a_crate_taken_off_the_base_before_a_stack_onto_it_is_needed() {
    let x = explain_file("tests/fixtures/crate-on-bracket.robbie");
    check(&x, true, &["MoveAside(Box, Holder, table)", "StackAligned(Wheel1, eye, Holder, seat)"], &(1..=12).collect::<Vec<u32>>(), &["Holder", "Pin1", "Wheel1"]);
    assert!(x.to_text().contains("needs clear(Holder) (at 4): made true by MoveAside(1, 4, Box, Holder, table)"), "{}", x.to_text());
    let kb = memory_store(&["tests/fixtures/crate-on-bracket.robbie"]);
    let ep = kb.episode("pulley_demo").unwrap().unwrap();
    let lib = library(&kb);
    let learned = robbie::generalize(&x, &ep, &lib).unwrap();
    assert!(learned.reduced.reaches_goal, "{:?}", learned.reduced);
}
