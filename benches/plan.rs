//! Planning the wheel-and-peg goal in workspaces of 5 to 100 pieces, and with 2 to 100 extra blocks stacked over the needed pieces, hierarchically from the library and by exhaustive search, side by side.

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

/// The exhaustive planner's budget in the benchmark: nodes and time (checked between nodes).
const ORACLE: Budget = Budget { nodes: 5_000, time: Duration::from_secs(10) };

/// One run of each planner on one world, side by side: the hierarchical planner's plan, nodes
/// and time, the exhaustive planner's, and the ratio of their times. Returns the line.
fn side_by_side(label: &str, ep: &robbie::Episode, lib: &Library, schemata: &[&robbie::Schema], budget: Budget) -> String {
    let goal = ep.goal.clone().unwrap();
    let t = Instant::now();
    let p = plan(&ep.world, &goal, lib, schemata, budget);
    let h_time = t.elapsed();
    assert_eq!(p.stop, StopReason::Verified, "{label}: {:?}", p.stop);
    let t = Instant::now();
    let o = exhaustive_plan(&ep.world, &goal, lib, ORACLE);
    let ex_time = t.elapsed();
    let oracle = match (&o.stop, &o.commands) {
        (StopReason::Verified, Some(cmds)) => {
            // where the exhaustive planner finishes, its optimum is the plan's length
            assert_eq!(cmds.len(), p.commands.len(), "{label}: the hierarchical plan is not the optimum");
            format!("{} commands", cmds.len())
        }
        (StopReason::OutOfBudget { .. }, _) => String::from("out of budget"),
        (stop, _) => format!("no plan ({stop:?})"),
    };
    format!(
        "{label}: hierarchical {} commands, {} nodes, {:.1} ms; exhaustive {oracle}, {} nodes, {} generator calls, {:.2} s; time ratio {:.0}x",
        p.commands.len(),
        p.nodes,
        h_time.as_secs_f64() * 1e3,
        o.nodes,
        o.generated,
        ex_time.as_secs_f64(),
        ex_time.as_secs_f64() / h_time.as_secs_f64()
    )
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("plan_wheel_and_peg");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(5));
    for n in [5usize, 10, 20, 50, 100] {
        let (kb, ep, lib) = setup(n);
        let goal = ep.goal.clone().unwrap();
        let names = kb.schemata_for_goal(&goal.pred).unwrap();
        let schemata: Vec<&robbie::Schema> = names.iter().filter_map(|s| lib.schema(s)).collect();
        println!("one_shot/{}", side_by_side(&format!("{n}_pieces"), &ep, &lib, &schemata, Budget::default()));
        group.bench_with_input(BenchmarkId::new("hierarchical", n), &n, |b, _| b.iter(|| plan(&ep.world, &goal, &lib, &schemata, Budget::default())));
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
/// by criterion, both planners run once side by side; and the target, 50 extra blocks
/// planned and proved in under 100 ms (the criterion mean is the figure; the line says whether
/// the one-shot run met it).
fn bench_clutter(c: &mut Criterion) {
    let mut group = c.benchmark_group("plan_clutter");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(5));
    for (extra, deep, h) in [(2usize, 1usize, 1usize), (5, 2, 1), (10, 3, 1), (20, 5, 1), (50, 5, 2), (50, 25, 0), (100, 10, 4), (100, 50, 0)] {
        let (kb, ep, lib) = setup_world(&clutter_world(extra, deep, h), "deep");
        let goal = ep.goal.clone().unwrap();
        let names = kb.schemata_for_goal(&goal.pred).unwrap();
        let schemata: Vec<&robbie::Schema> = names.iter().filter_map(|s| lib.schema(s)).collect();
        let budget = Budget { nodes: 100_000, ..Budget::default() };
        let over = deep.min(extra) + deep.min(extra - deep.min(extra));
        println!("clutter/{}", side_by_side(&format!("{extra}_extra_{over}_over"), &ep, &lib, &schemata, budget));
        if extra == 50 && deep == 5 {
            let t = Instant::now();
            let p = plan(&ep.world, &goal, &lib, &schemata, budget);
            let ms = t.elapsed().as_secs_f64() * 1e3;
            println!("target/50_extra: planned and proved ({} commands, {:?}) in {ms:.1} ms: {}", p.commands.len(), p.stop, if ms < 100.0 { "under 100 ms" } else { "NOT under 100 ms" });
        }
        group.bench_with_input(BenchmarkId::new("hierarchical", format!("{extra}_extra_{over}_over")), &extra, |b, _| b.iter(|| plan(&ep.world, &goal, &lib, &schemata, budget)));
    }
    group.finish();
}

criterion_group!(benches, bench, bench_clutter);
criterion_main!(benches);
