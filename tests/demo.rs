//! `robbie demo` on a fresh store: it loads, simulates, explains and learns from the paper's episode, plans figures 5 and 6, draws it all, and a second run changes nothing.

use crate::support::*;

#[test]
fn the_demo_tells_the_story_and_can_run_twice() {
    let dir = scratch();
    let store = dir.path().join("store");
    let out = dir.path().join("pictures");
    let o = out.display().to_string();
    let first = robbie_at(&store, &["demo", "--out", &o]);
    assert_eq!(first.code, 0, "{}", first.stderr);
    for needle in [
        "Loaded the paper's example",
        "3 new, 0 already there",
        "10. open [done; D fell 20.000 mm onto piece B]",
        "inserted(D, shaft, A, socket, 20)",
        "MoveAside(5, 10, D, C, B): makes clear(C)",
        "the goal WheelAndPegAssembly(A, C) holds; needed commands: 18 of 19; pieces of the result: A, C, D",
        "Why was command 18: translate([0, 0, -1], 50) needed?",
        "stored MakeWheelAndPegAssembly for the goal WheelAndPegAssembly(?a, ?c)",
        "plan for WheelAndPegAssembly(A, C) in fig5: 5 command(s), schema MakeWheelAndPegAssembly, verified in the emulator",
        "plan for WheelAndPegAssembly(A, C) in fig6: 23 command(s), schema MakeWheelAndPegAssembly, verified in the emulator",
        "Pictures in",
    ] {
        assert!(first.stdout.contains(needle), "`{needle}` missing from\n{}", first.stdout);
    }
    for f in ["fig4.html", "fig5_plan.html", "fig6_plan.html", "fig6_plan-final.svg", "fig4-explanation.svg"] {
        assert!(out.join(f).exists(), "{f} not written");
    }
    let before = store_dump(&store);
    let second = robbie_at(&store, &["demo", "--out", &o]);
    assert_eq!(second.code, 0, "{}", second.stderr);
    assert!(second.stdout.contains("0 new, 3 already there"));
    assert_eq!(store_dump(&store), before);
}
