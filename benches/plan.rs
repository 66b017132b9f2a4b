//! Planning the wheel-and-peg goal in workspaces of 5 to 50 pieces, and with 5 to 100 extra blocks stacked over the needed pieces, hierarchically from the library and by exhaustive search.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use robbie::{exhaustive_plan, generalize, plan, Budget, Doc, ExplainConfig, Kb, Library, StopReason};
use std::time::{Duration, Instant};

#[path = "common/clutter.rs"]
mod clutter;

/// Figure 5's pieces with the wheel under a crate, plus `n - 4` clutter blocks on a grid.
fn world(n: usize) -> String {
    format!("episode clutter {{\n{} goal(WheelAndPegAssembly(A, C)).\n}}\n", clutter::clutter_pieces(n))
}

fn setup(n: usize) -> (Kb, robbie::Episode, Library) {
    let (kb, ep, lib) = setup_world(&world(n), "clutter");
    assert_eq!(ep.world.pieces.len(), n);
    (kb, ep, lib)
}

/// A store with the built-in library, the schema learned from figure 4, and the world
/// `text` (its episode `name`).
fn setup_world(text: &str, name: &str) -> (Kb, robbie::Episode, Library) {
    let root = env!("CARGO_MANIFEST_DIR");
    let kb = Kb::in_memory();
    let mut docs = vec![Doc::parse(robbie::embedded::DOMAIN.0, robbie::embedded::DOMAIN.1).unwrap()];
    for (f, t) in robbie::embedded::SCHEMATA {
        docs.push(Doc::parse(f, t).unwrap());
    }
    let fig4 = std::fs::read_to_string(format!("{root}/facts/paper/fig4.robbie")).unwrap();
    docs.push(Doc::parse("fig4.robbie", &fig4).unwrap());
    kb.load(&docs, false).unwrap();
    let lib = Library::from_docs(&[&kb.knowledge().unwrap()]).unwrap();
    let ep = kb.episode("fig4").unwrap().unwrap();
    let x = robbie::explain(&ep, &lib, ExplainConfig::default()).unwrap();
    kb.store_learned(&generalize(&x, &ep, &lib).unwrap()).unwrap();
    kb.load(&[Doc::parse("world.robbie", text).unwrap()], true).unwrap();
    let ep = kb.episode(name).unwrap().unwrap();
    let lib = Library::from_docs(&[&kb.knowledge().unwrap()]).unwrap();
    (kb, ep, lib)
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("plan_wheel_and_peg");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(20));
    for n in [5usize, 10, 20, 50] {
        let (kb, ep, lib) = setup(n);
        let goal = ep.goal.clone().unwrap();
        let names = kb.schemata_for_goal(&goal.pred).unwrap();
        let schemata: Vec<&robbie::Schema> = names.iter().filter_map(|s| lib.schema(s)).collect();
        // one run of each to report nodes, plan lengths and single-run times side by side
        let t = Instant::now();
        let p = plan(&ep.world, &goal, &lib, &schemata, Budget::default());
        let schema_time = t.elapsed();
        assert_eq!(p.stop, StopReason::Verified);
        let t = Instant::now();
        let o = exhaustive_plan(&ep.world, &goal, &lib, Budget { nodes: 60, time: Duration::from_secs(120) });
        let ex_time = t.elapsed();
        println!(
            "one_shot/{n}_pieces: schema planner {} commands, {} node(s), {:.3} s; built-in only (exhaustive) {} after {} node(s), {:.3} s",
            p.commands.len(),
            p.nodes,
            schema_time.as_secs_f64(),
            match (&o.stop, &o.commands) {
                (StopReason::Verified, Some(cmds)) => format!("{} commands", cmds.len()),
                (stop, _) => format!("no plan ({stop:?})"),
            },
            o.nodes,
            ex_time.as_secs_f64()
        );
        group.bench_with_input(BenchmarkId::new("schema", n), &n, |b, _| b.iter(|| plan(&ep.world, &goal, &lib, &schemata, Budget::default())));
    }
    group.finish();
}

/// Figure 5's shapes with `extra` blocks: `deep` stacked on the base, `deep` on the wheel,
/// the rest in towers of `h` over a grid of the table (as tests/hierarchy.rs builds them).
fn clutter_world(extra: usize, deep: usize, h: usize) -> String {
    let mut t = String::from(
        "episode deep {\n  piece(Base, base_block).\n  piece(Wheel, wheel).\n  piece(Peg, peg).\n\
         place(Base, pose([-200, -200, 20])).\n  place(Wheel, pose([200, -200, 10])).\n  place(Peg, pose([0, -200, 0])).\n",
    );
    let mut k = 0;
    let mut block = |t: &mut String, x: f64, y: f64, z: f64| {
        k += 1;
        t.push_str(&format!("  piece(X{k}, block(40, 40, 20)).\n  place(X{k}, pose([{x}, {y}, {z}])).\n"));
    };
    let on_base = deep.min(extra);
    let on_wheel = deep.min(extra - on_base);
    for i in 0..on_base {
        block(&mut t, -200.0, -200.0, 50.0 + 20.0 * i as f64);
    }
    for i in 0..on_wheel {
        block(&mut t, 200.0, -200.0, 30.0 + 20.0 * i as f64);
    }
    let mut left = extra - on_base - on_wheel;
    'grid: for gy in 0..4 {
        for gx in 0..6 {
            let (x, y) = (-250.0 + 100.0 * gx as f64, 250.0 - 100.0 * gy as f64);
            for j in 0..h {
                if left == 0 {
                    break 'grid;
                }
                block(&mut t, x, y, 10.0 + 20.0 * j as f64);
                left -= 1;
            }
        }
    }
    assert_eq!(left, 0);
    t.push_str("  goal(WheelAndPegAssembly(Base, Wheel)).\n}\n");
    t
}

/// Needed pieces buried under clutter: 5 to 100 extra blocks, the hierarchical planner timed
/// by criterion, the exhaustive one run once with a 10 s budget.
fn bench_clutter(c: &mut Criterion) {
    let mut group = c.benchmark_group("plan_clutter");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(5));
    for (extra, deep, h) in [(5usize, 2usize, 1usize), (10, 3, 1), (20, 5, 1), (50, 5, 2), (100, 10, 4)] {
        let (kb, ep, lib) = setup_world(&clutter_world(extra, deep, h), "deep");
        let goal = ep.goal.clone().unwrap();
        let names = kb.schemata_for_goal(&goal.pred).unwrap();
        let schemata: Vec<&robbie::Schema> = names.iter().filter_map(|s| lib.schema(s)).collect();
        let budget = Budget { nodes: 100_000, ..Budget::default() };
        let t = Instant::now();
        let p = plan(&ep.world, &goal, &lib, &schemata, budget);
        let h_time = t.elapsed();
        assert_eq!(p.stop, StopReason::Verified, "{extra} extra blocks: {:?}", p.stop);
        let t = Instant::now();
        let o = exhaustive_plan(&ep.world, &goal, &lib, Budget { nodes: 200, time: Duration::from_secs(10) });
        let ex_time = t.elapsed();
        println!(
            "clutter/{extra}_extra ({} over the base and the wheel): hierarchical {} commands, {} node(s), {:.3} s; exhaustive {} after {} node(s), {:.3} s",
            2 * deep.min(extra),
            p.commands.len(),
            p.nodes,
            h_time.as_secs_f64(),
            match (&o.stop, &o.commands) {
                (StopReason::Verified, Some(cmds)) => format!("{} commands", cmds.len()),
                (stop, _) => format!("no plan ({stop:?})"),
            },
            o.nodes,
            ex_time.as_secs_f64()
        );
        group.bench_with_input(BenchmarkId::new("hierarchical", extra), &extra, |b, _| b.iter(|| plan(&ep.world, &goal, &lib, &schemata, budget)));
    }
    group.finish();
}

criterion_group!(benches, bench, bench_clutter);
criterion_main!(benches);
