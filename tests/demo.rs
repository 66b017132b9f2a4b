//! `robbie demo` on a fresh store: it loads, simulates and explains the paper's episode, and a second run changes nothing.

use crate::support::*;

#[test]
fn the_demo_tells_the_story_and_can_run_twice() {
    let dir = scratch();
    let store = dir.path().join("store");
    let first = robbie_at(&store, &["demo"]);
    assert_eq!(first.code, 0, "{}", first.stderr);
    for needle in [
        "Loaded the paper's example",
        "3 new, 0 already there",
        "10. open [done; D fell 20.000 mm onto piece B]",
        "inserted(D, shaft, A, socket, 20)",
        "MoveAside(5, 10, D, C, B): makes clear(C)",
        "the goal WheelAndPegAssembly(A, C) holds; needed commands: 19 of 19; pieces of the result: A, C, D",
        "Why was command 18: translate([0, 0, -1], 50) needed?",
    ] {
        assert!(first.stdout.contains(needle), "`{needle}` missing from\n{}", first.stdout);
    }
    let before = store_dump(&store);
    let second = robbie_at(&store, &["demo"]);
    assert_eq!(second.code, 0, "{}", second.stderr);
    assert!(second.stdout.contains("0 new, 3 already there"));
    assert_eq!(store_dump(&store), before);
}
