//! The corpus of bad inputs in `tests/bad/`: each gets its exact error, exit code 3, no panic, and leaves the store as it was.

use crate::support::*;

/// Load `tests/bad/NAME` into a store holding the paper's episode; expect the error named on
/// the file's first line (`# error: MESSAGE`, with the path relative to tests/bad).
fn check(name: &str) {
    let dir = scratch();
    let store = dir.path().join("store");
    let first = robbie_at(&store, &["load", "facts/paper/fig4.robbie"]);
    assert_eq!(first.code, 0, "{}", first.stderr);
    let before = store_dump(&store);

    let rel = format!("tests/bad/{name}");
    let text = std::fs::read_to_string(root().join(&rel)).unwrap();
    let expected = text.lines().next().unwrap().strip_prefix("# error: ").expect("first line is `# error: ...`");
    let run = robbie_at(&store, &["load", &rel]);
    assert_eq!(run.code, 3, "{name}: exit code; stderr:\n{}", run.stderr);
    assert!(!run.stderr.contains("panicked"), "{name} panicked:\n{}", run.stderr);
    let want = format!("tests/bad/{expected}");
    assert!(run.stderr.contains(&want), "{name}: expected error\n  {want}\nbut stderr was\n{}", run.stderr);
    assert_eq!(store_dump(&store), before, "{name}: the store changed");
}

#[test]
fn every_bad_input_is_refused_with_its_error_and_the_store_is_unchanged() {
    let mut names: Vec<String> = std::fs::read_dir(root().join("tests/bad"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".robbie"))
        .collect();
    names.sort();
    assert!(names.len() >= 20, "the corpus has {} files", names.len());
    for n in names {
        check(&n);
    }
}

#[test]
fn a_load_is_all_or_nothing_across_files() {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["load", "facts/paper/fig4.robbie"]).code, 0);
    let before = store_dump(&store);
    // fig5 is good, the second file is bad: nothing of fig5 may be stored.
    let run = robbie_at(&store, &["load", "facts/paper/fig5.robbie", "tests/bad/unknown_piece.robbie"]);
    assert_eq!(run.code, 3);
    assert_eq!(store_dump(&store), before);
    assert!(!store_dump(&store).contains("fig5"));
}
