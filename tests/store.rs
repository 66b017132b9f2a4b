//! The store: loads dedupe, replace on request, a store in use or corrupt gives a clear error and exit code 4.

use crate::support::*;

#[test]
fn loading_the_same_file_twice_does_not_duplicate() {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["load", "facts/paper/fig4.robbie"]).code, 0);
    let once = store_dump(&store);
    let again = robbie_at(&store, &["load", "facts/paper/fig4.robbie", "facts/paper/fig4.robbie"]);
    assert_eq!(again.code, 0, "{}", again.stderr);
    assert!(again.stdout.contains("0 new knowledge clause(s)"), "{}", again.stdout);
    assert!(again.stdout.contains("unchanged: [fig4]"), "{}", again.stdout);
    assert_eq!(store_dump(&store), once);
}

#[test]
fn replace_swaps_an_episode_only_when_asked() {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["load", "facts/paper/fig4.robbie"]).code, 0);
    let other = dir.path().join("fig4b.robbie");
    std::fs::write(&other, "episode fig4 {\n    piece(P, block(10, 10, 10)).\n    place(P, pose([0, 0, 5])).\n}\n").unwrap();
    let o = other.display().to_string();
    assert_eq!(robbie_at(&store, &["load", &o]).code, 3);
    let run = robbie_at(&store, &["load", "--replace", &o]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert!(run.stdout.contains("replaced: [fig4]"), "{}", run.stdout);
    assert!(robbie_at(&store, &["facts", "--episode", "fig4"]).stdout.contains("piece(P, block(10, 10, 10))."));
}

#[test]
fn a_store_open_in_another_process_is_in_use() {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["load", "facts/paper/fig4.robbie"]).code, 0);
    let held = robbie::Kb::open(&store).expect("the store opens");
    let run = robbie_at(&store, &["facts"]);
    assert_eq!(run.code, 4, "{}", run.stderr);
    assert!(run.stderr.contains("store in use"), "{}", run.stderr);
    drop(held);
    assert_eq!(robbie_at(&store, &["facts"]).code, 0);
}

#[test]
fn a_corrupt_store_is_reported_not_a_panic() {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["load", "facts/paper/fig4.robbie"]).code, 0);
    let db = store.join("db");
    let mut bytes = std::fs::read(&db).unwrap();
    for (i, b) in bytes.iter_mut().enumerate().skip(16) {
        *b = (i as u8).wrapping_mul(31) ^ 0x5a;
    }
    std::fs::write(&db, bytes).unwrap();
    let run = robbie_at(&store, &["facts"]);
    assert_eq!(run.code, 4, "stdout {}\nstderr {}", run.stdout, run.stderr);
    assert!(run.stderr.contains("corrupt store"), "{}", run.stderr);
    assert!(!run.stderr.contains("panicked"));
}

#[test]
fn a_store_path_that_is_a_file_is_refused() {
    let dir = scratch();
    let file = dir.path().join("plain");
    std::fs::write(&file, "x").unwrap();
    let run = robbie_at(&file, &["facts"]);
    assert_eq!(run.code, 4);
    assert!(run.stderr.contains("it is a file, not a directory"), "{}", run.stderr);
}

#[test]
fn the_store_option_works_after_the_subcommand_and_from_the_environment() {
    let dir = scratch();
    let store = dir.path().join("elsewhere");
    let s = store.display().to_string();
    let run = robbie(&root(), &["load", "facts/paper/fig5.robbie", "--store", &s]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_robbie"))
        .current_dir(root())
        .env("ROBBIE_STORE", &s)
        .args(["facts"])
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&out.stdout).contains("fig5: 3 piece(s)"));
}
