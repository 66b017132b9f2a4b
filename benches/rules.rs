//! Benchmarks of the rule engine: transitive closure against crepe (random graph and chains), and one incremental edge insertion against re-evaluation from scratch.
//!
//! Run with `cargo bench --bench rules`. Workloads (xorshift-seeded, so every run is the same):
//! - `tc_random`: 10^5 random edges over 10^5 nodes (closure: 4,761,344 tuples);
//! - `tc_chain_3000`: a 3,000-node chain (closure: 4,498,500 tuples);
//! - `incremental`: one new random edge into the evaluated `tc_random` model, against
//!   evaluating that model from scratch;
//! - after the criterion groups, a one-shot (single run each) 10^4-node chain
//!   (closure: 49,995,000 tuples), too slow for ten criterion samples.
//!
//! The engine is compiled into this benchmark by path, so the benchmark does not depend on
//! which names the library re-exports.
//!
//! robbie's engines run with no evaluation budget (the library default stops at 10^6 derived
//! tuples, which would cut every closure here short). Before a workload is timed, robbie's
//! closure (with and without provenance) is checked against crepe's: same number of tuples,
//! no budget stop. The one-shot chain checks the run it times. A cut-off run is never timed.

#[allow(dead_code, unused_imports)]
#[path = "../src/lang/mod.rs"]
mod lang;
#[allow(dead_code, unused_imports)]
#[path = "../src/rules/mod.rs"]
mod rules;

use std::time::{Duration, Instant};

use crepe::crepe;
use criterion::{criterion_group, BatchSize, Criterion, SamplingMode};

use lang::ast::{Atom, Clause, ClauseKind, Item, Literal, Module, Term};
use rules::{Config, Engine};

crepe! {
    @input
    struct Edge(u32, u32);

    @output
    struct Tc(u32, u32);

    // tc(x, y) :- edge(x, y).
    Tc(x, y) <- Edge(x, y);
    // tc(x, z) :- tc(x, y), edge(y, z).
    Tc(x, z) <- Tc(x, y), Edge(y, z);
}

const RANDOM_NODES: u32 = 100_000;
const RANDOM_EDGES: usize = 100_000;
const CHAIN: u32 = 3_000;
const LONG_CHAIN: u32 = 10_000;

struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: u32) -> u32 {
        (self.next() % n as u64) as u32
    }
}

fn random_edges() -> Vec<(u32, u32)> {
    let mut rng = Rng(0x9E37_79B9_7F4A_7C15);
    (0..RANDOM_EDGES).map(|_| (rng.below(RANDOM_NODES), rng.below(RANDOM_NODES))).collect()
}

fn chain(n: u32) -> Vec<(u32, u32)> {
    (0..n - 1).map(|i| (i, i + 1)).collect()
}

fn var(n: &str) -> Term {
    Term::Var(n.into(), Default::default())
}

/// tc(?x, ?y) :- edge(?x, ?y).   tc(?x, ?z) :- tc(?x, ?y), edge(?y, ?z).
fn tc_rules() -> Module {
    let rule = |head: Atom, body: Vec<Atom>| {
        Item::Clause(Clause {
            kind: ClauseKind::Rule,
            head,
            body: body.into_iter().map(Literal::Pos).collect(),
            span: Default::default(),
        })
    };
    Module {
        items: vec![
            rule(Atom::new("tc", vec![var("x"), var("y")]), vec![Atom::new("edge", vec![var("x"), var("y")])]),
            rule(
                Atom::new("tc", vec![var("x"), var("z")]),
                vec![Atom::new("tc", vec![var("x"), var("y")]), Atom::new("edge", vec![var("y"), var("z")])],
            ),
        ],
    }
}

fn edge_atom(a: u32, b: u32) -> Atom {
    Atom::new("edge", vec![Term::num(a as f64), Term::num(b as f64)])
}

/// No budget: a closure of 5*10^7 tuples must run to its fixpoint (`u64::MAX` milliseconds is
/// no time limit).
fn unlimited(provenance: bool) -> Config {
    Config { provenance, max_derived: usize::MAX, max_millis: u64::MAX, ..Config::default() }
}

/// An engine holding the rules and edges, not yet evaluated.
fn robbie(edges: &[(u32, u32)], provenance: bool) -> Engine {
    let mut e = Engine::new(unlimited(provenance));
    e.load(&tc_rules()).expect("rules load");
    let facts: Vec<Atom> = edges.iter().map(|&(a, b)| edge_atom(a, b)).collect();
    e.add_facts(&facts).expect("facts load");
    e
}

fn crepe_runtime(edges: &[(u32, u32)]) -> Crepe {
    let mut rt = Crepe::new();
    rt.extend(edges.iter().map(|&(a, b)| Edge(a, b)));
    rt
}

/// Panics unless robbie's evaluation reached its fixpoint with exactly crepe's `crepe_tuples`
/// closure tuples (counted both as tuples derived and as the size of `tc`).
fn assert_complete(workload: &str, what: &str, e: &Engine, stats: &rules::EvalStats, crepe_tuples: usize) {
    assert!(stats.stopped.is_none() && e.stopped().is_none(), "{workload}/{what}: evaluation stopped by its budget: {:?}", stats.stopped);
    let tc = e.relation("tc").map_or(0, |r| e.len(r));
    assert!(
        stats.derived == crepe_tuples && tc == crepe_tuples,
        "{workload}/{what}: robbie derived {} tuples (tc holds {tc}), crepe {crepe_tuples}",
        stats.derived
    );
}

/// One untimed run of each engine on `edges`: robbie (with and without provenance) must derive
/// exactly crepe's closure and not stop on a budget. Returns crepe's tuple count.
fn check_against_crepe(workload: &str, edges: &[(u32, u32)]) -> usize {
    let n = crepe_runtime(edges).run().0.len();
    for provenance in [true, false] {
        let mut e = robbie(edges, provenance);
        let stats = e.evaluate();
        assert_complete(workload, if provenance { "robbie" } else { "robbie_no_provenance" }, &e, &stats, n);
    }
    n
}

/// The benchmark filter given on the command line (criterion's first free argument).
static FILTER: std::sync::OnceLock<Option<String>> = std::sync::OnceLock::new();

/// Whether the filter may select something of `group` (so its untimed check is worth running):
/// no filter, or one naming the group or something in it (`tc_random`, `tc_random/robbie`).
fn wanted(group: &str) -> bool {
    match FILTER.get().and_then(Option::as_deref) {
        None => true,
        Some(f) => group.contains(f) || f.contains(group),
    }
}

fn closure_against_crepe(c: &mut Criterion, name: &str, edges: &[(u32, u32)]) {
    if !wanted(name) {
        return;
    }
    check_against_crepe(name, edges);
    let mut g = c.benchmark_group(name);
    g.sample_size(10).sampling_mode(SamplingMode::Flat).warm_up_time(Duration::from_secs(1));
    g.bench_function("crepe", |b| b.iter_batched(|| crepe_runtime(edges), |rt| rt.run(), BatchSize::PerIteration));
    g.bench_function("robbie", |b| {
        b.iter_batched(|| robbie(edges, true), |mut e| (e.evaluate(), e), BatchSize::PerIteration)
    });
    g.bench_function("robbie_no_provenance", |b| {
        b.iter_batched(|| robbie(edges, false), |mut e| (e.evaluate(), e), BatchSize::PerIteration)
    });
    g.finish();
}

fn tc_random(c: &mut Criterion) {
    closure_against_crepe(c, "tc_random", &random_edges());
}

fn tc_chain(c: &mut Criterion) {
    closure_against_crepe(c, "tc_chain_3000", &chain(CHAIN));
}

fn incremental(c: &mut Criterion) {
    if !wanted("incremental") {
        return;
    }
    let edges = random_edges();
    let mut g = c.benchmark_group("incremental");
    g.sample_size(10).sampling_mode(SamplingMode::Flat).warm_up_time(Duration::from_secs(1));
    g.bench_function("evaluate_from_scratch", |b| {
        b.iter_batched(|| robbie(&edges, true), |mut e| (e.evaluate_from_scratch(), e), BatchSize::PerIteration)
    });
    let mut engine = robbie(&edges, true);
    let n = crepe_runtime(&edges).run().0.len();
    let stats = engine.evaluate();
    assert_complete("incremental", "evaluate", &engine, &stats, n);
    let mut rng = Rng(0xD1B5_4A32_D192_ED03);
    g.sampling_mode(SamplingMode::Auto).measurement_time(Duration::from_secs(2));
    g.bench_function("add_one_edge", |b| {
        b.iter_custom(|iters| {
            let mut total = Duration::ZERO;
            for _ in 0..iters {
                let fact = [edge_atom(rng.below(RANDOM_NODES), rng.below(RANDOM_NODES))];
                let t = Instant::now();
                let stats = engine.add_facts(&fact).expect("insert");
                total += t.elapsed();
                assert!(stats.stopped.is_none(), "incremental/add_one_edge: insertion stopped by its budget");
                criterion::black_box(stats);
            }
            total
        })
    });
    g.finish();
}

/// Single runs: the 10^4-node chain, and the first insertion after a full evaluation.
fn one_shot(filter: Option<&str>) {
    let wanted = |name: &str| filter.is_none_or(|f| name.contains(f));
    if wanted("one_shot/tc_chain_10000") {
        let edges = chain(LONG_CHAIN);
        let t = Instant::now();
        let n = crepe_runtime(&edges).run().0.len();
        let crepe_time = t.elapsed();
        let mut e = robbie(&edges, true);
        let t = Instant::now();
        let stats = e.evaluate();
        let robbie_time = t.elapsed();
        assert_complete("one_shot/tc_chain_10000", "robbie", &e, &stats, n);
        drop(e);
        println!(
            "one_shot/tc_chain_10000: crepe {crepe_time:.2?} ({n} tuples), robbie {robbie_time:.2?} ({} tuples), robbie/crepe {:.2}",
            stats.derived,
            robbie_time.as_secs_f64() / crepe_time.as_secs_f64()
        );
    }
    if wanted("one_shot/first_insertion") {
        let edges = random_edges();
        let mut e = robbie(&edges, true);
        let t = Instant::now();
        let stats = e.evaluate();
        let full = t.elapsed();
        let n = crepe_runtime(&edges).run().0.len();
        assert_complete("one_shot/first_insertion", "evaluate", &e, &stats, n);
        let mut rng = Rng(0xD1B5_4A32_D192_ED03);
        let t = Instant::now();
        let stats = e.add_facts(&[edge_atom(rng.below(RANDOM_NODES), rng.below(RANDOM_NODES))]).expect("insert");
        let first = t.elapsed();
        assert!(stats.stopped.is_none(), "one_shot/first_insertion: insertion stopped by its budget");
        println!(
            "one_shot/first_insertion: evaluation {full:.2?}; first insertion after it {first:.2?} ({} new tuples), evaluation/insertion {:.0}",
            stats.derived,
            full.as_secs_f64() / first.as_secs_f64()
        );
    }
}

/// The first argument that is neither an option nor an option's value (criterion's filter);
/// cargo passes `--bench` first.
fn free_argument(args: &[String]) -> Option<&str> {
    const WITH_VALUE: [&str; 6] = ["--sample-size", "--measurement-time", "--warm-up-time", "--save-baseline", "--baseline", "--output-format"];
    let mut i = 0;
    while i < args.len() {
        let a = args[i].as_str();
        if WITH_VALUE.contains(&a) {
            i += 2;
        } else if a.starts_with('-') {
            i += 1;
        } else {
            return Some(a);
        }
    }
    None
}

criterion_group!(benches, tc_random, tc_chain, incremental);

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.iter().any(|a| a == "--list") {
        return;
    }
    let filter = free_argument(&args);
    FILTER.set(filter.map(str::to_owned)).expect("set once");
    benches();
    Criterion::default().configure_from_args().final_summary();
    one_shot(filter);
}
