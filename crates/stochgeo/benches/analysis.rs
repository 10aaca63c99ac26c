//! The analysis' speed (see docs/performance.md).
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use uavcomp_stochgeo::{Analysis, InterferenceFit, Network, SignalFit};

fn bench(c: &mut Criterion) {
    let net = Network::builder().build().unwrap();
    c.bench_function("gamma_parameters_all_variants", |b| {
        b.iter(|| {
            for s in [
                SignalFit::Literal,
                SignalFit::Corrected,
                SignalFit::ExactMoments,
            ] {
                black_box(net.signal_gamma(s).unwrap());
            }
            for i in [
                InterferenceFit::Literal,
                InterferenceFit::Campbell,
                InterferenceFit::Excluded,
            ] {
                black_box(net.interference_gamma(i).unwrap());
            }
        });
    });
    let t3 = net
        .theorem3(SignalFit::ExactMoments, InterferenceFit::Excluded)
        .unwrap();
    c.bench_function("coverage_point_from_gamma_parameters", |b| {
        b.iter(|| t3.coverage(black_box(1.0)).unwrap());
    });
    c.bench_function("ergodic_rate_from_gamma_parameters", |b| {
        b.iter(|| t3.ergodic_rate().unwrap());
    });
    let th: Vec<f64> = (0..16)
        .map(|i| 10f64.powf((-10.0 + 2.0 * f64::from(i)) / 10.0))
        .collect();
    let mut g = c.benchmark_group("curves_16_thresholds");
    g.sample_size(10);
    g.bench_function("conditional_gamma", |b| {
        b.iter(|| {
            net.coverage_probability(Analysis::ConditionalGamma, black_box(&th))
                .unwrap()
        });
    });
    let k1 = net.to_builder().k(1).build().unwrap();
    g.bench_function("exact_k1", |b| {
        b.iter(|| {
            k1.coverage_probability(Analysis::Exact, black_box(&th))
                .unwrap()
        });
    });
    // The exact k = 4 route parallelises over its u_k nodes on the caller's rayon pool.
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        g.bench_function(format!("exact_k4_{threads}thread"), |b| {
            b.iter(|| {
                pool.install(|| {
                    net.coverage_probability(Analysis::Exact, black_box(&th))
                        .unwrap()
                })
            });
        });
    }
    // One exact ergodic rate at the paper's defaults (k = 4), one thread (target: ≤ 50 ms).
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let ev = net.evaluator(Analysis::Exact).unwrap();
    g.bench_function("exact_rate_k4_1thread", |b| {
        b.iter(|| one.install(|| black_box(&ev).ergodic_rate().unwrap()));
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
