//! A mutation fuzz loop over the facts language: files of `facts/` and `tests/bad/`, mutated at random, must never panic or overflow, and whatever a load accepts must read back from the store.
//!
//! Runs for `ROBBIE_FUZZ_SECS` seconds (default 3) from seed `ROBBIE_FUZZ_SEED`; a failure
//! prints the input that caused it.

use robbie::lang::{parse, print};
use robbie::{Doc, Kb};
use crate::support::Rng;
use std::path::Path;
use std::time::{Duration, Instant};

/// Fragments worth inserting: the language's punctuation and the shapes that once broke it.
const PIECES: &[&[u8]] = &[
    b"(", b")", b"[", b"]", b"{", b"}", b",", b".", b":-", b":=", b"?-", b"not ", b"?x", b"-", b"+", b"*", b"/", b"\"", b"#", b"\r", b"\n", b"\r\n",
    b"\xef\xbb\xbf", b"\xff", b"1e308", b"-1", b"episode e {", b"schema S {", b"p(", b"f(f(f(", b"0.5", b" = ", b" < ",
];

fn corpus() -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut dirs = vec![root.join("facts"), root.join("tests/bad")];
    while let Some(d) = dirs.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                dirs.push(p);
            } else if p.extension().is_some_and(|x| x == "robbie") {
                let bytes = std::fs::read(&p).unwrap();
                if bytes.len() < 20_000 {
                    out.push(bytes);
                }
            }
        }
    }
    out.sort();
    out
}

fn mutate(rng: &mut Rng, base: &[u8], other: &[u8]) -> Vec<u8> {
    let mut b = base.to_vec();
    for _ in 0..1 + rng.index(4) {
        let at = rng.index(b.len() + 1);
        match rng.index(6) {
            0 if !b.is_empty() => {
                let i = at.min(b.len() - 1);
                b[i] ^= 1 << rng.index(8);
            }
            1 => {
                let p = PIECES[rng.index(PIECES.len())];
                let times = if rng.index(8) == 0 { 1 + rng.index(400) } else { 1 };
                for _ in 0..times {
                    b.splice(at..at, p.iter().copied());
                }
            }
            2 if !b.is_empty() => {
                let end = (at + rng.index(40)).min(b.len());
                b.drain(at.min(end)..end);
            }
            3 if !other.is_empty() => {
                let s = rng.index(other.len());
                let e = (s + rng.index(200)).min(other.len());
                b.splice(at..at, other[s..e].iter().copied());
            }
            4 if !b.is_empty() => {
                let s = rng.index(b.len());
                let e = (s + rng.index(60)).min(b.len());
                let piece = b[s..e].to_vec();
                b.splice(at..at, piece);
            }
            _ => b.truncate(at),
        }
    }
    b
}

/// Everything a load does with `bytes`, in memory; panics only on a broken invariant. `true`
/// when the load was accepted and stored.
fn exercise(bytes: &[u8]) -> bool {
    let Ok(text) = std::str::from_utf8(bytes) else { return false };
    let Ok(m) = parse(text, "fuzz.robbie") else {
        // a refused input still renders its error
        let e = parse(text, "fuzz.robbie").unwrap_err();
        let _ = format!("{:?}", miette::Report::new(e));
        return false;
    };
    let printed = print(&m);
    assert_eq!(parse(&printed, "printed.robbie").as_ref().ok(), Some(&m), "the printed form reads back alike:\n{printed}");
    let Ok(doc) = Doc::parse("fuzz.robbie", text) else { return false };
    let kb = Kb::in_memory();
    let Ok(prepared) = kb.prepare_load(std::slice::from_ref(&doc), true) else { return false };
    if robbie::check_rules(&prepared.knowledge, &[&doc]).is_err() {
        return false;
    }
    if prepared.episodes.iter().any(|(ep, d)| robbie::check_solids(ep, d).is_err()) {
        return false;
    }
    kb.commit(prepared).expect("an accepted load commits");
    // what was stored reads back: the knowledge, and every episode
    kb.knowledge().expect("the stored knowledge reads back");
    for name in kb.episode_names().unwrap() {
        kb.episode(&name).unwrap_or_else(|e| panic!("stored episode {name} does not read back: {e}"));
    }
    true
}

#[test]
fn mutated_facts_files_never_panic_and_what_loads_reads_back() {
    let secs: f64 = std::env::var("ROBBIE_FUZZ_SECS").ok().and_then(|v| v.parse().ok()).unwrap_or(3.0);
    let seed: u64 = std::env::var("ROBBIE_FUZZ_SEED").ok().and_then(|v| v.parse().ok()).unwrap_or(0x2545_f491_4f6c_dd1d);
    let files = corpus();
    assert!(files.len() > 20, "the corpus has {} files", files.len());
    let mut rng = Rng(seed);
    let deadline = Instant::now() + Duration::from_secs_f64(secs);
    let mut runs = 0;
    let mut accepted = 0;
    while Instant::now() < deadline {
        let base = &files[rng.index(files.len())];
        let other = &files[rng.index(files.len())];
        let input = mutate(&mut rng, base, other);
        match std::panic::catch_unwind(|| exercise(&input)) {
            Ok(stored) => accepted += stored as usize,
            Err(e) => {
            let msg = e.downcast_ref::<String>().cloned().or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string())).unwrap_or_default();
                panic!("run {runs} (seed {seed}): {msg}\ninput:\n{}", String::from_utf8_lossy(&input));
            }
        }
        runs += 1;
    }
    eprintln!("fuzz: {runs} inputs in {secs} s, {accepted} loaded and read back");
    assert!(accepted > 0, "no mutated input loaded ({runs} tried)");
}
