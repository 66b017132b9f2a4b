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
    let held = robbie::Kb::open_wait(&store, std::time::Duration::from_secs(10)).expect("the store opens");
    let started = std::time::Instant::now();
    let run = robbie_at(&store, &["--wait", "0.5", "facts"]);
    assert!(started.elapsed() >= std::time::Duration::from_millis(500), "it waited for the store");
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
    let run = robbie_raw(&file, &["load", "facts/paper/fig4.robbie"]);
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

#[test]
fn a_database_without_its_manifest_is_refused_not_reused() {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["load", "facts/paper/fig4.robbie"]).code, 0);
    std::fs::remove_file(store.join("robbie-manifest")).unwrap();
    let run = robbie_at(&store, &["load", "facts/paper/fig5.robbie"]);
    assert_eq!(run.code, 4, "{}", run.stderr);
    assert!(run.stderr.contains("not a robbie store, or one whose manifest is lost: robbie store repair"), "{}", run.stderr);
    // repair keeps the records that read back: the episode is still there, fig5 is not
    let repair = robbie_at(&store, &["store", "repair"]);
    assert_eq!(repair.code, 0, "{}", repair.stderr);
    assert!(repair.stdout.contains("dropped 0"), "{}", repair.stdout);
    assert_eq!(robbie_at(&store, &["store", "check"]).code, 0);
    let dump = store_dump(&store);
    assert!(dump.contains("fig4: ") && !dump.contains("fig5: "), "{dump}");
}

#[test]
fn garbage_in_place_of_the_database_is_refused_and_repair_keeps_the_evidence() {
    let dir = scratch();
    let store = dir.path().join("store");
    std::fs::create_dir_all(&store).unwrap();
    let garbage: Vec<u8> = (0..4096u32).map(|i| (i.wrapping_mul(2_654_435_761) >> 13) as u8).collect();
    std::fs::write(store.join("db"), &garbage).unwrap();
    let run = robbie_at(&store, &["facts"]);
    assert_eq!(run.code, 4, "{}", run.stderr);
    assert!(run.stderr.contains("manifest is lost"), "{}", run.stderr);
    assert!(std::fs::read(store.join("db")).unwrap() == garbage, "the evidence is untouched");
    let repair = robbie_at(&store, &["store", "repair"]);
    assert_eq!(repair.code, 0, "{}", repair.stderr);
    assert!(std::fs::read(store.join("damaged-1/db")).unwrap() == garbage, "repair moves the old files aside");
    assert_eq!(robbie_at(&store, &["store", "check"]).code, 0);
}

#[test]
fn an_unfinished_sled_snapshot_is_removed_on_open() {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["load", "facts/paper/fig4.robbie"]).code, 0);
    let before = store_dump(&store);
    let snap = store.join("snap.00000000000A0000.generating");
    std::fs::write(&snap, b"").unwrap();
    let check = robbie_at(&store, &["store", "check"]);
    assert_eq!(check.code, 0, "{}{}", check.stdout, check.stderr);
    assert!(check.stdout.contains("removed an unfinished sled snapshot"), "{}", check.stdout);
    assert!(!snap.exists());
    assert_eq!(store_dump(&store), before);
}

#[test]
fn store_check_names_a_record_that_does_not_read_back_and_repair_drops_only_it() {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["load", "facts/paper/fig4.robbie", "facts/paper/fig5.robbie"]).code, 0);
    {
        let kb = robbie::SledStorage::open(&store).unwrap();
        use robbie::Storage;
        let mut b = robbie::Batch::default();
        b.put(b"e/fig5".to_vec(), b"{not json".to_vec());
        kb.apply(b).unwrap();
        kb.flush().unwrap();
    }
    let check = robbie_at(&store, &["store", "check"]);
    assert_eq!(check.code, 4, "{}", check.stdout);
    assert!(check.stdout.contains("unreadable: e/fig5"), "{}", check.stdout);
    let repair = robbie_at(&store, &["store", "repair"]);
    assert_eq!(repair.code, 0, "{}", repair.stderr);
    assert!(repair.stdout.contains("dropped e/fig5") && repair.stdout.contains("dropped 1;"), "{}", repair.stdout);
    assert_eq!(robbie_at(&store, &["store", "check"]).code, 0);
    assert!(store_dump(&store).contains("fig4: "));
}

#[test]
fn a_database_behind_its_manifest_file_has_lost_writes_and_is_refused() {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["load", "facts/paper/fig4.robbie"]).code, 0);
    let m = std::fs::read_to_string(store.join("robbie-manifest")).unwrap();
    let g: u64 = m.lines().nth(1).unwrap().strip_prefix("generation ").unwrap().parse().unwrap();
    std::fs::write(store.join("robbie-manifest"), format!("robbie-store 2\ngeneration {}\n", g + 1)).unwrap();
    let run = robbie_at(&store, &["facts"]);
    assert_eq!(run.code, 4);
    assert!(run.stderr.contains("lost committed writes"), "{}", run.stderr);
}

#[test]
fn four_plans_started_together_on_one_store_all_succeed() {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["load", "facts/paper/fig4.robbie", "facts/paper/fig5.robbie"]).code, 0);
    assert_eq!(robbie_at(&store, &["learn", "fig4"]).code, 0);
    let children: Vec<_> = (0..4)
        .map(|_| {
            std::process::Command::new(env!("CARGO_BIN_EXE_robbie"))
                .current_dir(root())
                .arg("--store")
                .arg(&store)
                .args(["plan", "fig5"])
                .stdout(std::process::Stdio::piped())
                .stderr(std::process::Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for c in children {
        let out = c.wait_with_output().unwrap();
        assert!(out.status.success(), "a plan failed: {}", String::from_utf8_lossy(&out.stderr));
    }
}

#[test]
fn a_writer_waits_for_a_reader_instead_of_failing_at_once() {
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["load", "facts/paper/fig4.robbie"]).code, 0);
    let held = robbie::SledStorage::open(&store).expect("the store opens");
    let releaser = std::thread::spawn(move || {
        std::thread::sleep(std::time::Duration::from_millis(400));
        drop(held);
    });
    let run = robbie_at(&store, &["--wait", "10", "load", "facts/paper/fig5.robbie"]);
    releaser.join().unwrap();
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert!(store_dump(&store).contains("fig5: "));
}

#[test]
fn two_thousand_episodes_in_one_file_load_in_seconds_not_minutes() {
    // a load once re-parsed the whole file for every episode: 2,000 took 73 s and 19 GB
    let dir = scratch();
    let file = dir.path().join("many.robbie");
    let mut text = String::new();
    for i in 0..2000 {
        text.push_str(&format!("episode e{i} {{\n    piece(P, block(10, 10, 10)).\n    place(P, pose([0, 0, 5])).\n    command(1, open).\n}}\n"));
    }
    std::fs::write(&file, text).unwrap();
    let started = std::time::Instant::now();
    let run = robbie_at(&dir.path().join("store"), &["load", &file.display().to_string()]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert!(run.stdout.contains("e1999"), "{}", &run.stdout[..200.min(run.stdout.len())]);
    assert!(started.elapsed() < std::time::Duration::from_secs(20), "took {:?}", started.elapsed());
}

#[test]
fn a_file_read_lean_for_a_load_stores_what_the_whole_file_would() {
    // a load keeps of a file's tree only what its readers look into; the facts it drops must
    // still be stored, once each and in order, and the kept ones (shapes) still read
    let mut text = String::from("shape(cube, block(20, 20, 20)).\nbig(?x) :- size(?x, ?n), ?n > 500.\n");
    for i in 0..3000 {
        text.push_str(&format!("size(k{i}, {}).\n", i % 1000));
    }
    text.push_str("size(k7, 7).\nepisode lean { piece(P, cube). place(P, pose([0, 0, 10])). command(1, open). }\n");
    let lean = robbie::LoadDoc::parse("lean.robbie", &text).unwrap();
    assert!(lean.doc.clauses().count() < 10, "the lean tree keeps {} clauses", lean.doc.clauses().count());
    assert_eq!(lean.forms().count(), 3003);
    let (a, b) = (robbie::Robbie::in_memory().unwrap(), robbie::Robbie::in_memory().unwrap());
    let ra = a.load_files(&[lean], false).unwrap();
    let rb = b.load(&[robbie::Doc::parse("lean.robbie", &text).unwrap()], false).unwrap();
    assert_eq!(ra, rb);
    assert_eq!((ra.knowledge_added, ra.knowledge_unchanged, ra.episodes_added.clone()), (3002, 1, vec!["lean".to_string()]));
    let shown = |r: &robbie::Robbie| robbie::lang::print(&r.kb().knowledge().unwrap().module);
    assert_eq!(shown(&a), shown(&b));
    assert!(shown(&a).contains("size(k2999, 999)."));
    assert_eq!(a.episode("lean").unwrap(), b.episode("lean").unwrap());
}

#[test]
fn shapes_belong_to_the_file_that_defines_them() {
    // two worlds define `lug` differently; each is placed so that only its own solid rests on
    // the table (the other would float or sink), so each stored episode must keep its own
    let dir = scratch();
    let store = dir.path().join("store");
    let (block, drum, unsaid) = ("tests/fixtures/shapes/crate-block.robbie", "tests/fixtures/shapes/crate-drum.robbie", "tests/fixtures/shapes/crate-unsaid.robbie");
    for files in [vec![block, drum], vec![drum], vec![block]] {
        let run = robbie_at(&store, &[&["load"], &files[..]].concat());
        assert_eq!(run.code, 0, "load {files:?}: {}", run.stderr);
    }
    for (episode, own) in [("crate_block", "shape(lug, block(40, 30, 20))."), ("crate_drum", "shape(lug, cylinder(15, 50)).")] {
        let shown = robbie_raw(&store, &["facts", "--episode", episode]);
        assert!(shown.stdout.contains(own), "{episode} is stored without its shape:\n{}", shown.stdout);
        let sim = robbie_raw(&store, &["simulate", episode]);
        assert_eq!(sim.code, 0, "{episode}: {}", sim.stderr);
        // and as a file read against the store holding the other definition
        let file = if episode == "crate_block" { block } else { drum };
        assert_eq!(robbie_raw(&store, &["simulate", file]).code, 0, "{file}");
    }
    assert_eq!(robbie_raw(&store, &["store", "check"]).code, 0);
    // a file naming `lug` without defining it cannot tell which: both definitions named
    let run = robbie_at(&store, &["load", unsaid]);
    assert_eq!(run.code, 3, "{}", run.stderr);
    assert!(run.stderr.contains("crate-unsaid.robbie:3:14: shape `lug` is defined differently in"), "{}", run.stderr);
    for f in [block, drum] {
        assert!(run.stderr.contains(&format!("(loaded from {f})")), "{f} not named: {}", run.stderr);
    }
}

#[test]
fn a_world_plans_after_another_world_with_its_shape_names_was_stored() {
    // README order: the twin-rotors lesson stores an `axle`; buried.robbie has its own
    let dir = scratch();
    let store = dir.path().join("store");
    assert_eq!(robbie_at(&store, &["learn", "facts/paper/fig4.robbie"]).code, 0);
    assert_eq!(robbie_at(&store, &["load", "facts/examples/twin-rotors.robbie"]).code, 0);
    let run = robbie_raw(&store, &["plan", "facts/worlds/buried.robbie"]);
    assert_eq!(run.code, 0, "{}", run.stderr);
    assert!(run.stdout.contains("verified in the emulator"), "{}", run.stdout);
}
