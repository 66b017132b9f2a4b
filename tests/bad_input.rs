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
    let text = String::from_utf8_lossy(&std::fs::read(root().join(&rel)).unwrap()).into_owned();
    let expected = text.lines().next().unwrap().strip_prefix("# error: ").expect("first line is `# error: ...`");
    let run = robbie_at(&store, &["load", &rel]);
    assert_eq!(run.code, 3, "{name}: exit code; stderr:\n{}", run.stderr);
    assert!(!run.stderr.contains("panicked"), "{name} panicked:\n{}", run.stderr);
    let want = format!("tests/bad/{expected}");
    assert!(run.stderr.contains(&want), "{name}: expected error\n  {want}\nbut stderr was\n{}", run.stderr);
    assert_eq!(store_dump(&store), before, "{name}: the store changed");
    let check = robbie_at(&store, &["store", "check"]);
    assert_eq!(check.code, 0, "{name}: store check after the refused load: {}{}", check.stdout, check.stderr);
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

#[test]
fn an_empty_file_says_nothing_to_load_and_stores_nothing() {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["load", "facts/paper/fig4.robbie"]).code, 0);
    let before = store_dump(&store);
    let empty = dir.path().join("empty.robbie");
    std::fs::write(&empty, "").unwrap();
    let run = robbie_at(&store, &["load", &empty.display().to_string()]);
    assert_eq!(run.code, 3, "{}", run.stderr);
    assert!(run.stderr.contains("empty.robbie:1:1: nothing to load"), "{}", run.stderr);
    assert_eq!(store_dump(&store), before);
}

#[test]
fn lf_crlf_and_lone_cr_line_ends_and_a_bom_read_alike() {
    let dir = scratch();
    let body = "# a comment\nline_end_fact(a).\nline_end_fact(b). # another\n";
    let mut stored = Vec::new();
    for (name, text) in [
        ("lf", body.to_string()),
        ("crlf", body.replace('\n', "\r\n")),
        ("cr", body.replace('\n', "\r")),
        ("bom", format!("\u{feff}{}", body.replace('\n', "\r\n"))),
    ] {
        let store = dir.path().join(format!("store-{name}"));
        let file = dir.path().join(format!("{name}.robbie"));
        std::fs::write(&file, text).unwrap();
        let run = robbie_at(&store, &["load", &file.display().to_string()]);
        assert_eq!(run.code, 0, "{name}: {}", run.stderr);
        assert!(run.stdout.contains("2 new knowledge clause(s)"), "{name}: {}", run.stdout);
        stored.push(robbie_at(&store, &["facts"]).stdout);
    }
    assert!(stored.iter().all(|s| s == &stored[0]), "{stored:?}");
    // and an error after lone CRs names the right line
    let store = dir.path().join("store-err");
    let file = dir.path().join("err.robbie");
    std::fs::write(&file, "a(1).\rb(2).\rc(.\r").unwrap();
    let run = robbie_at(&store, &["load", &file.display().to_string()]);
    assert_eq!(run.code, 3);
    assert!(run.stderr.contains("err.robbie:3:3:"), "{}", run.stderr);
}
