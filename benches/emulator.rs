//! The emulator's cost per command, the solid gripper against the point gripper it replaced
//! (`emulator/old.rs`, a copy of the old path), in one run: the paper's training episode
//! (4 pieces, 19 commands) and a 14-command assembly among 100 pieces.

#[path = "common/clutter.rs"]
mod clutter;
#[path = "emulator/old.rs"]
mod old;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use robbie::{Command, Doc, Emulator, Kb, Outcome, World};

/// The paper's pieces with the wheel under a crate and `n - 5` clutter blocks on a grid
/// behind them (as the planning benchmark's world), and a 14-command assembly in it.
fn clutter(n: usize) -> String {
    let mut s = format!("episode clutter {{\n{}", clutter::clutter_pieces(n));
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
