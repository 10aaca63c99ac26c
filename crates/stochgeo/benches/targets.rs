//! The exact analysis' speed targets (docs/performance.md, "Exact analysis: targets"): one
//! thread, 16-threshold coverage curves (−10…20 dB) and one ergodic rate, at the paper's
//! channel and at Al-Hourani channels (noise, antennas, nearest or strongest association):
//! the scenarios of `common::scenario`.
#![allow(missing_docs)]

mod common;

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use uavcomp_stochgeo::Analysis;

fn bench(c: &mut Criterion) {
    let th = common::thresholds();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let cases: Vec<_> = common::NAMES
        .iter()
        .map(|&name| (name, common::scenario(name)))
        .collect();
    let mut g = c.benchmark_group("exact_targets");
    g.sample_size(10);
    for (name, net) in &cases {
        let ev = net.evaluator(Analysis::Exact).unwrap();
        g.bench_function(format!("curve16_{name}"), |b| {
            b.iter(|| one.install(|| black_box(&ev).coverage(black_box(&th)).unwrap()));
        });
    }
    for (name, net) in cases.iter().take(3) {
        let ev = net.evaluator(Analysis::Exact).unwrap();
        g.bench_function(format!("rate_{name}"), |b| {
            b.iter(|| one.install(|| black_box(&ev).ergodic_rate().unwrap()));
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
