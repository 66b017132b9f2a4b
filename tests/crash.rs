//! The kill loop: `kill -9` at random moments during `load`, `load --replace` and `learn`; afterwards the store always opens, passes `store check`, holds no partial load and has lost no acknowledged write.
//!
//! `cargo test` runs a few dozen kills; `ROBBIE_KILLS=2000 cargo test --release kill_loop -- --nocapture`
//! runs thousands and prints the tally (refused / partial / lost); `ROBBIE_KILL_SCALE=3`
//! stretches the kill delays threefold (more acknowledged writes, later kills).

use crate::support::*;
use std::collections::BTreeSet;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};


#[derive(Default, Debug)]
struct Tally {
    runs: usize,
    killed: usize,
    acknowledged: usize,
    /// Killed after its write was committed, before it said so (the window that once left
    /// data and manifest disagreeing).
    committed_unacknowledged: usize,
    refused: usize,
    partial: usize,
    lost: usize,
}

fn episode_file(dir: &Path, name: &str, size: u64) -> String {
    let path = dir.join(format!("{name}-{size}.robbie"));
    std::fs::write(&path, format!("episode {name} {{\n    piece(P, block({size}, {size}, {size})).\n    place(P, pose([0, 0, {}])).\n}}\n", size as f64 / 2.0)).unwrap();
    path.display().to_string()
}

/// Episodes listed by `robbie facts`.
fn stored_episodes(store: &Path) -> Option<BTreeSet<String>> {
    let run = robbie_at(store, &["facts"]);
    if run.code != 0 {
        return None;
    }
    Some(run.stdout.lines().skip_while(|l| !l.starts_with("# episodes")).skip(1).filter_map(|l| l.split_once(':').map(|(n, _)| n.to_string())).collect())
}

/// Run `robbie ARGS` on `store` and kill it after `delay` unless it finished first; `true`
/// when it finished with exit 0 (the write was acknowledged).
fn run_or_kill(store: &Path, args: &[&str], delay: Duration) -> (bool, bool) {
    // ROBBIE_BIN: a copy of the binary, so a long run is not disturbed by a rebuild
    let bin = std::env::var("ROBBIE_BIN").unwrap_or_else(|_| env!("CARGO_BIN_EXE_robbie").to_string());
    let mut child = Command::new(bin)
        .current_dir(root())
        .arg("--store")
        .arg(store)
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return (status.success(), false);
        }
        if start.elapsed() >= delay {
            let _ = child.kill(); // SIGKILL
            let status = child.wait().unwrap();
            return (status.success(), !status.success());
        }
        std::thread::sleep(Duration::from_micros(200));
    }
}

/// `scale` stretches the random kill delays (0-15 ms for a load, 0-100 ms for a learn).
fn kill_loop(kills: usize, seed: u64, scale: u64) -> Tally {
    let dir = scratch();
    let mut rng = Rng(seed);
    let mut t = Tally::default();
    let mut generation = 0;
    while t.killed < kills {
        // a fresh store every 40 runs keeps each run short
        generation += 1;
        let store = dir.path().join(format!("store{generation}"));
        assert_eq!(robbie_at(&store, &["load", "facts/paper/fig4.robbie"]).code, 0);
        let mut must_have: BTreeSet<String> = BTreeSet::from(["fig4".to_string()]);
        let mut pairs: Vec<(String, String)> = Vec::new();
        let mut replaced: Option<u64> = None; // the last acknowledged size of episode `rep`
        let mut tried: BTreeSet<u64> = BTreeSet::new();
        let mut learned = false;
        for i in 0..40 {
            if t.killed >= kills {
                break;
            }
            t.runs += 1;
            let mut late_kill: Option<String> = None;
            let op = rng.below(3);
            let (ok, killed) = match op {
                0 => {
                    let a = format!("g{generation}_{i}_a");
                    let b = format!("g{generation}_{i}_b");
                    let fa = episode_file(dir.path(), &a, 10);
                    let fb = episode_file(dir.path(), &b, 12);
                    let r = run_or_kill(&store, &["load", &fa, &fb], Duration::from_micros(rng.below(15_000 * scale)));
                    if r.0 {
                        must_have.insert(a.clone());
                        must_have.insert(b.clone());
                    } else if r.1 {
                        late_kill = Some(a.clone());
                    }
                    pairs.push((a, b));
                    r
                }
                1 => {
                    let size = 10 + rng.below(40);
                    let f = episode_file(dir.path(), "rep", size);
                    let r = run_or_kill(&store, &["load", "--replace", &f], Duration::from_micros(rng.below(15_000 * scale)));
                    tried.insert(size);
                    if r.0 {
                        replaced = Some(size);
                        tried = BTreeSet::from([size]);
                    }
                    r
                }
                _ => {
                    let r = run_or_kill(&store, &["learn", "fig4"], Duration::from_micros(rng.below(100_000 * scale)));
                    learned |= r.0;
                    r
                }
            };
            t.acknowledged += ok as usize;
            t.killed += killed as usize;
            // the store opens and checks
            let check = robbie_at(&store, &["store", "check"]);
            if check.code != 0 {
                eprintln!("run {}: refused after op {op}: {}{}", t.runs, check.stdout, check.stderr);
                t.refused += 1;
                assert_eq!(robbie_at(&store, &["store", "repair"]).code, 0);
            }
            let Some(eps) = stored_episodes(&store) else {
                t.refused += 1;
                continue;
            };
            if late_kill.is_some_and(|a| eps.contains(&a)) {
                t.committed_unacknowledged += 1;
            }
            if pairs.iter().any(|(a, b)| eps.contains(a) != eps.contains(b)) {
                eprintln!("run {}: a partial load: {eps:?}", t.runs);
                t.partial += 1;
            }
            let missing: Vec<&String> = must_have.iter().filter(|n| !eps.contains(*n)).collect();
            let rep = robbie_at(&store, &["facts", "--episode", "rep"]).stdout;
            let rep_size = tried.iter().find(|s| rep.contains(&format!("block({s}, {s}, {s})")));
            let rep_lost = replaced.is_some() && rep_size.is_none();
            let schema_lost = learned && !robbie_at(&store, &["schemas"]).stdout.contains("learned from fig4");
            if !missing.is_empty() || rep_lost || schema_lost {
                eprintln!("run {}: lost {missing:?} rep_lost {rep_lost} schema_lost {schema_lost}", t.runs);
                t.lost += 1;
            }
        }
    }
    t
}

#[test]
fn kill_loop_leaves_no_store_refused_partial_or_lost() {
    let kills = std::env::var("ROBBIE_KILLS").ok().and_then(|v| v.parse().ok()).unwrap_or(12);
    let seed = std::env::var("ROBBIE_KILL_SEED").ok().and_then(|v| v.parse().ok()).unwrap_or(0x9e37_79b9_7f4a_7c15);
    let scale = std::env::var("ROBBIE_KILL_SCALE").ok().and_then(|v| v.parse().ok()).unwrap_or(1).max(1);
    let t = kill_loop(kills, seed, scale);
    eprintln!("kill loop: {t:?}");
    assert!(t.killed >= kills, "{t:?}");
    assert_eq!((t.refused, t.partial, t.lost), (0, 0, 0), "{t:?}");
}
