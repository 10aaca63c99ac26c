//! The default channel costs the analysis nothing (see docs/performance.md,
//! "channel"): coverage curves on the builder's network (no channel set) against the same
//! network with `.channel(Channel::default())` (the `is_paper()` branch), alternated in one run.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use uavcomp_stochgeo::{Analysis, Channel, Network};

fn bench(c: &mut Criterion) {
    let without = Network::builder().build().unwrap();
    let with = Network::builder()
        .channel(Channel::default())
        .build()
        .unwrap();
    let th: Vec<f64> = (0..16)
        .map(|i| 10f64.powf((-10.0 + 2.0 * f64::from(i)) / 10.0))
        .collect();
    let mut g = c.benchmark_group("channel_analysis_16_thresholds");
    g.sample_size(10);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    // A, B, B, A: a drift of the machine's load over the run hits both alike.
    for round in 0..2 {
        let mut order = [("without_channel", &without), ("channel_default", &with)];
        if round == 1 {
            order.reverse();
        }
        for (name, net) in order {
            g.bench_function(format!("conditional_gamma_{name}_round{round}"), |b| {
                b.iter(|| {
                    net.coverage_probability(Analysis::ConditionalGamma, black_box(&th))
                        .unwrap()
                });
            });
            g.bench_function(format!("exact_k4_{name}_round{round}"), |b| {
                b.iter(|| {
                    pool.install(|| {
                        net.coverage_probability(Analysis::Exact, black_box(&th))
                            .unwrap()
                    })
                });
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
