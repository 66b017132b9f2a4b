//! The emulator's cost per command, the solid gripper against the point gripper it replaced
//! (`emulator/old.rs`, a copy of the old path), in one run: the paper's training episode
//! (4 pieces, 19 commands) and a 14-command assembly among 100 pieces.

#[path = "emulator/old.rs"]
mod old;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use robbie::{Command, Doc, Emulator, Kb, Outcome, World};

/// The paper's pieces with the wheel under a crate and `n - 5` clutter blocks on a grid
/// behind them (as the planning benchmark's world), and a 14-command assembly in it.
fn clutter(n: usize) -> String {
    let mut s = String::from(
        "episode clutter {\n piece(A, base_block).\n piece(C, wheel).\n piece(D, peg).\n piece(Crate, block(50, 50, 20)).\n\
         place(A, pose([0, 0, 20])).\n place(C, pose([-200, -200, 10])).\n place(Crate, pose([-200, -200, 30])).\n place(D, pose([200, -200, 0])).\n",
    );
    let mut k = 0;
    'outer: for gy in 0..8 {
        for gx in 0..8 {
            if k + 4 >= n {
                break 'outer;
            }
            let (x, y) = (-270.0 + gx as f64 * 75.0, 60.0 + gy as f64 * 30.0);
            if y > 280.0 {
                continue;
            }
            s.push_str(&format!(" piece(Box{k}, block(20, 20, 20)).\n place(Box{k}, pose([{x}, {y}, 10])).\n"));
            k += 1;
        }
    }
    let mut j = 0;
    while k + 4 < n {
        s.push_str(&format!(" piece(Box{k}, block(16, 16, 10)).\n place(Box{k}, pose([{}, {}, 25])).\n", -270.0 + (j % 8) as f64 * 75.0, 60.0 + (j / 8) as f64 * 30.0));
        k += 1;
        j += 1;
    }
    for (i, c) in [
        "move_to(pose([-200, -200, 30], rot(x, 180)))",
        "close",
        "translate([0, 0, 1], 30)",
        "translate([1, 0, 0], 100)",
        "open",
        "move_to(pose([-200, -200, 10], rot(x, 180)))",
        "close",
        "move_to(pose([0, 0, 51], rot(x, 180)))",
        "open",
        "move_to(pose([200, -200, 50], rot(x, 180)))",
        "close",
        "move_to(pose([0, 0, 120], rot(x, 180)))",
        "translate([0, 0, -1], 50)",
        "open",
    ]
    .iter()
    .enumerate()
    {
        s.push_str(&format!(" command({}, {c}).\n", i + 1));
    }
    s.push_str("}\n");
    s
}

fn episode(file: &str, text: &str, name: &str) -> robbie::Episode {
    let kb = Kb::in_memory();
    let domain = Doc::parse(robbie::embedded::DOMAIN.0, robbie::embedded::DOMAIN.1).unwrap();
    let paper = std::fs::read_to_string(format!("{}/facts/paper/fig4.robbie", env!("CARGO_MANIFEST_DIR"))).unwrap();
    kb.load(&[domain, Doc::parse("fig4.robbie", &paper).unwrap()], false).unwrap();
    kb.load(&[Doc::parse(file, text).unwrap()], true).unwrap();
    kb.episode(name).unwrap().unwrap()
}

/// Both emulators carry the commands out (so that they are timed doing the same work).
fn check(world: &World, cmds: &[Command]) {
    let mut new = Emulator::new(world).unwrap();
    for (i, c) in cmds.iter().enumerate() {
        let r = new.step(c);
        assert!(matches!(r.outcome, Outcome::Done | Outcome::StoppedAtContact { .. }), "command {}: {r}", i + 1);
    }
    let mut old = old::OldEmulator::new(world);
    assert!(cmds.iter().all(|c| old.step(c)));
}

fn bench(c: &mut Criterion) {
    let fig4 = std::fs::read_to_string(format!("{}/facts/paper/fig4.robbie", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let mut scenes = vec![("paper", episode("fig4.robbie", &fig4, "fig4"))];
    for n in [20, 100] {
        scenes.push((if n == 20 { "20 pieces" } else { "100 pieces" }, episode("clutter.robbie", &clutter(n), "clutter")));
    }
    let mut group = c.benchmark_group("emulator_episode");
    group.sample_size(10);
    for (label, ep) in &scenes {
        check(&ep.world, &ep.commands);
        let n = ep.commands.len();
        group.bench_with_input(BenchmarkId::new(format!("solid gripper ({n} commands)"), label), ep, |b, ep| {
            b.iter(|| {
                let mut e = Emulator::new(&ep.world).unwrap();
                for c in &ep.commands {
                    e.step(c);
                }
            })
        });
        group.bench_with_input(BenchmarkId::new(format!("point gripper, old ({n} commands)"), label), ep, |b, ep| {
            b.iter(|| {
                let mut e = old::OldEmulator::new(&ep.world);
                for c in &ep.commands {
                    e.step(c);
                }
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
