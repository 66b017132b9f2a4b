//! Explaining the paper's episode with the built-in library plus 10 to 10,000 distractor schemata that no command suggests.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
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
        assert_eq!(lib.schemata().len(), n + 13);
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

criterion_group!(benches, bench);
criterion_main!(benches);
