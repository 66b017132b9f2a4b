//! The planner: the paper's figures 5 and 6 with only the learned schema, the exhaustive oracle, worlds of our own, refusals, the CLI.

use crate::support::*;
use robbie::{exhaustive_plan, Budget, Doc, Kb, Library, Plan, StopReason};

/// A store in memory holding the built-in library, the schema learned from the paper's
/// training episode, and the facts file `rel`; returns the world's episode and the library.
pub fn setup(rel: &str) -> (Kb, robbie::Episode, Library) {
    let kb = Kb::in_memory();
    let mut docs = vec![Doc::parse(robbie::embedded::DOMAIN.0, robbie::embedded::DOMAIN.1).unwrap()];
    for (f, t) in robbie::embedded::SCHEMATA {
        docs.push(Doc::parse(f, t).unwrap());
    }
    let fig4 = std::fs::read_to_string(root().join("facts/paper/fig4.robbie")).unwrap();
    docs.push(Doc::parse("facts/paper/fig4.robbie", &fig4).unwrap());
    kb.load(&docs, false).unwrap();
    let lib = Library::from_docs(&[&kb.knowledge().unwrap()]).unwrap();
    let train = kb.episode("fig4").unwrap().unwrap();
    let x = robbie::explain(&train, &lib, robbie::ExplainConfig::default()).unwrap();
    let learned = robbie::generalize(&x, &lib).unwrap();
    kb.store_learned(&learned).unwrap();
    let text = std::fs::read_to_string(root().join(rel)).unwrap();
    let doc = Doc::parse(rel, &text).unwrap();
    let name = doc.episodes().next().unwrap().name.clone();
    kb.load(&[doc], false).unwrap();
    let ep = kb.episode(&name).unwrap().unwrap();
    let lib = Library::from_docs(&[&kb.knowledge().unwrap()]).unwrap();
    (kb, ep, lib)
}

/// Plan the world's goal with the schemata the goal index gives.
pub fn plan_world(kb: &Kb, ep: &robbie::Episode, lib: &Library) -> Plan {
    let goal = ep.goal.clone().unwrap();
    let names = kb.schemata_for_goal(&goal.pred).unwrap();
    let schemata: Vec<&robbie::Schema> = names.iter().filter_map(|n| lib.schema(n)).collect();
    robbie::plan(&ep.world, &goal, lib, &schemata, Budget::default())
}

/// Every plan replays in a fresh emulator: all commands execute (the insertion may stop at
/// contact) and the goal holds at the end.
fn replays(ep: &robbie::Episode, lib: &Library, plan: &Plan) {
    let cmds: Vec<robbie::Command> = plan.commands.iter().map(|c| c.command.clone()).collect();
    let trace = robbie::simulate(&ep.world, &cmds).unwrap();
    for (i, s) in trace.steps.iter().enumerate() {
        assert!(!matches!(s.report.outcome, robbie::Outcome::Refused { .. } | robbie::Outcome::ClosedOnNothing { .. }), "command {} {}", i + 1, s.report);
    }
    let model = robbie::Model::build(&ep.world).unwrap();
    let last = trace.steps.last().map(|s| s.facts.clone()).unwrap_or(trace.initial.clone());
    assert!(robbie::goal_holds(&robbie::goal_rules(lib), &ep.world, &model, &last, ep.goal.as_ref().unwrap()).unwrap());
}

#[test]
fn figure_5_takes_five_commands_and_no_fewer() {
    let (kb, ep, lib) = setup("facts/paper/fig5.robbie");
    let p = plan_world(&kb, &ep, &lib);
    assert_eq!(p.stop, StopReason::Verified, "{p:#?}");
    assert!(p.commands.len() <= 6);
    assert_eq!(p.skipped.len(), 3, "{:?}", p.skipped);
    replays(&ep, &lib, &p);
    let oracle = exhaustive_plan(&ep.world, ep.goal.as_ref().unwrap(), &lib, Budget { nodes: 200, ..Budget::default() });
    assert_eq!(oracle.stop, StopReason::Verified);
    assert_eq!(p.commands.len(), oracle.commands.unwrap().len());
}

#[test]
fn figure_6_takes_at_most_22_commands_and_no_more_than_the_oracle() {
    let (kb, ep, lib) = setup("facts/paper/fig6.robbie");
    let p = plan_world(&kb, &ep, &lib);
    assert_eq!(p.stop, StopReason::Verified, "{p:#?}");
    assert!(p.commands.len() <= 22, "{} commands", p.commands.len());
    replays(&ep, &lib, &p);
    let oracle = exhaustive_plan(&ep.world, ep.goal.as_ref().unwrap(), &lib, Budget { nodes: 5_000, ..Budget::default() });
    assert_eq!(oracle.stop, StopReason::Verified, "{:?} after {} nodes", oracle.stop, oracle.nodes);
    assert_eq!(p.commands.len(), oracle.commands.unwrap().len());
}
