//! Explaining the paper's episode with the built-in library plus 10 to 10,000 distractor schemata that no command suggests, and with 1,000 and 10,000 irrelevant commands before it (episode length).
//!
//! The episode-length runs are measured three times each, in turn, in fresh processes (a
//! 10,000-command explanation takes seconds) and printed as `one_shot/...` lines: each run's
//! time, the fastest of each length, their ratio, and the growth of the process's peak
//! resident memory per command.

use criterion::{criterion_group, BenchmarkId, Criterion};
use robbie::{explain, Doc, ExplainConfig, Kb, Library};

/// A library text of `n` schemata indexed by command kinds no episode uses.
fn distractors(n: usize) -> String {
    let mut s = String::new();
    for i in 0..n {
        s.push_str(&format!(
            "schema Distractor{i} {{\n    roles(?p, ?q).\n    suggested_by(weld{}).\n    steps(PickUp(?p), Carry(?p), PutDown(?p, ?q)).\n    effect(welded{i}(?p, ?q)).\n}}\n",
            i % 97
        ));
    }
    s
}

fn bench(c: &mut Criterion) {
    let root = env!("CARGO_MANIFEST_DIR");
    let fig4 = std::fs::read_to_string(format!("{root}/facts/paper/fig4.robbie")).unwrap();
    let mut group = c.benchmark_group("explain_fig4_with_distractors");
    group.sample_size(20);
    // the built-in library's size, so the distractors are counted on top of it
    let builtin = {
        let kb = Kb::in_memory();
        let mut docs = vec![Doc::parse(robbie::embedded::DOMAIN.0, robbie::embedded::DOMAIN.1).unwrap()];
        for (f, t) in robbie::embedded::SCHEMATA {
            docs.push(Doc::parse(f, t).unwrap());
        }
        kb.load(&docs, false).unwrap();
        Library::from_docs(&[&kb.knowledge().unwrap()]).unwrap().schemata().len()
    };
    for n in [10usize, 100, 1_000, 10_000] {
        let kb = Kb::in_memory();
        let mut docs = vec![Doc::parse(robbie::embedded::DOMAIN.0, robbie::embedded::DOMAIN.1).unwrap()];
        for (f, t) in robbie::embedded::SCHEMATA {
            docs.push(Doc::parse(f, t).unwrap());
        }
        docs.push(Doc::parse("distractors.robbie", &distractors(n)).unwrap());
        docs.push(Doc::parse("fig4.robbie", &fig4).unwrap());
        kb.load(&docs, false).unwrap();
        let ep = kb.episode("fig4").unwrap().unwrap();
        let lib = Library::from_docs(&[&kb.knowledge().unwrap()]).unwrap();
        assert_eq!(lib.schemata().len(), n + builtin);
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| {
                let x = explain(&ep, &lib, ExplainConfig::default()).unwrap();
                assert!(x.achieved);
                x
            })
        });
    }
    group.finish();
}

/// The paper's episode after `n` commands that shuffle an extra crate between two free spots
/// on the table (pick it up, put it down on the other spot, and back), renamed `long{n}`.
fn long_episode(fig4: &str, n: usize) -> String {
    let spots = ["pose([250, -250, 20], rot(x, 180))", "pose([250, -150, 20], rot(x, 180))"];
    let mut noise = Vec::new();
    let mut k = 0;
    while noise.len() < n {
        let (a, b) = (spots[k % 2], spots[(k + 1) % 2]);
        noise.extend([format!("move_to({a})"), "close".into(), format!("move_to({b})"), "open".into()]);
        k += 1;
    }
    noise.truncate(n);
    let mut out = String::from("shape(crate, block(40, 40, 40)).\n");
    for line in fig4.lines() {
        let t = line.trim_start();
        if t.starts_with("episode fig4 {") {
            out.push_str(&format!("episode long{n} {{\n    piece(E, crate).\n    place(E, pose([250, -250, 20])).\n"));
            for (i, c) in noise.iter().enumerate() {
                out.push_str(&format!("    command({}, {c}).\n", i + 1));
            }
        } else if let Some(rest) = t.strip_prefix("command(") {
            let (num, tail) = rest.split_once(',').expect("command(k, ..)");
            let k: usize = num.trim().parse().expect("a command number");
            out.push_str(&format!("    command({}, {}\n", k + n, tail.trim_start()));
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

/// The process's peak resident set so far, in KiB (Linux; 0 elsewhere).
fn peak_rss_kib() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap_or(0)
}

/// CPU time of this process so far (user + system, from /proc/self/stat at 100 ticks per
/// second; 0 elsewhere): on a shared machine a steadier measure than wall time.
fn cpu_secs() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit_once(')').map(|(_, r)| r).unwrap_or("");
    let fields: Vec<&str> = after.split_whitespace().collect();
    // fields after the name: state is 0, utime 11, stime 12
    let tick = |i: usize| fields.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (tick(11) + tick(12)) / 100.0
}

/// Explains `long{n}` in this process and prints `wall cpu peak_kib` (the child's side).
fn measure_in_child(n: usize) {
    let root = env!("CARGO_MANIFEST_DIR");
    let fig4 = std::fs::read_to_string(format!("{root}/facts/paper/fig4.robbie")).unwrap();
    let kb = Kb::in_memory();
    let mut docs = vec![Doc::parse(robbie::embedded::DOMAIN.0, robbie::embedded::DOMAIN.1).unwrap()];
    for (f, t) in robbie::embedded::SCHEMATA {
        docs.push(Doc::parse(f, t).unwrap());
    }
    docs.push(Doc::parse("long.robbie", &long_episode(&fig4, n)).unwrap());
    kb.load(&docs, false).unwrap();
    let ep = kb.episode(&format!("long{n}")).unwrap().unwrap();
    let lib = Library::from_docs(&[&kb.knowledge().unwrap()]).unwrap();
    let (start, cpu0) = (std::time::Instant::now(), cpu_secs());
    let x = explain(&ep, &lib, ExplainConfig::default()).unwrap();
    let (secs, cpu) = (start.elapsed().as_secs_f64(), cpu_secs() - cpu0);
    assert!(x.achieved);
    // the shuffles of the crate are never needed
    assert!(x.needed.iter().all(|&t| t as usize > n), "{:?}", x.needed);
    println!("{secs} {cpu} {}", peak_rss_kib());
}

/// Each length is explained in a fresh process (this benchmark binary, run again), so that
/// its peak memory is its own; the lengths take turns for [`ROUNDS`] rounds, and the ratio is
/// taken between the fastest run of each, so that a run slowed by another process on a shared
/// machine does not decide it (every run is printed).
fn episode_length(_c: &mut Criterion) {
    let exe = std::env::current_exe().unwrap();
    let lengths = [0usize, 1_000, 10_000];
    // per length: (wall, cpu, peak KiB) of each round
    let mut runs: Vec<Vec<(f64, f64, f64)>> = vec![Vec::new(); lengths.len()];
    for round in 1..=ROUNDS {
        for (i, &n) in lengths.iter().enumerate() {
            let out = std::process::Command::new(&exe).env(CHILD, n.to_string()).output().unwrap();
            let text = String::from_utf8_lossy(&out.stdout);
            let v: Vec<f64> = text.lines().last().unwrap_or("").split_whitespace().filter_map(|x| x.parse().ok()).collect();
            assert!(out.status.success() && v.len() == 3, "child for {n}: {text} {}", String::from_utf8_lossy(&out.stderr));
            if n > 0 {
                println!("one_shot/explain_episode_length/{n}/run{round}: {:.2} s ({:.2} s CPU)", v[0], v[1]);
            }
            runs[i].push((v[0], v[1], v[2]));
        }
    }
    let min = |i: usize, f: fn(&(f64, f64, f64)) -> f64| runs[i].iter().map(f).fold(f64::INFINITY, f64::min);
    let base_kib = min(0, |r| r.2);
    for (i, &n) in lengths.iter().enumerate().skip(1) {
        let (secs, cpu, kib) = (min(i, |r| r.0), min(i, |r| r.1), min(i, |r| r.2));
        let commands = (n + 19) as f64;
        println!(
            "one_shot/explain_episode_length/{n}: fastest {secs:.2} s ({cpu:.2} s CPU), {:.0} us per command; peak memory {:.0} MiB, {:.1} KiB per command over the 19-command episode's",
            secs * 1e6 / commands,
            kib / 1024.0,
            (kib - base_kib) / n as f64
        );
    }
    let (wall, cpu) = (min(2, |r| r.0) / min(1, |r| r.0), min(2, |r| r.1) / min(1, |r| r.1).max(0.01));
    println!(
        "one_shot/explain_episode_length/ratio_10000_to_1000: {wall:.1}x wall, {cpu:.1}x CPU, fastest of {ROUNDS} runs each (target at most 12x, and under 60 s)"
    );
}

/// How many times each episode length is explained.
const ROUNDS: usize = 3;

/// Set in the child process of [`episode_length`]: the episode length to measure.
const CHILD: &str = "ROBBIE_BENCH_EPISODE_LENGTH";

criterion_group!(benches, bench, episode_length);

fn main() {
    if let Some(n) = std::env::var(CHILD).ok().and_then(|v| v.parse().ok()) {
        measure_in_child(n);
        return;
    }
    benches();
    criterion::Criterion::default().configure_from_args().final_summary();
}
