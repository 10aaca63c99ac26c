//! The default channel costs the engine nothing (see docs/performance.md, "channel"):
//! the proposed scheme on the builder's network (no channel set) against the same network with
//! `.channel(Channel::default())` (the `is_paper()` branch), alternated in one run.
#![allow(missing_docs)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use stochgeo::{Channel, Network};
use uavcomp_montecarlo::{RunConfig, Scheme, run};

fn bench(c: &mut Criterion) {
    let without = Network::builder().build().unwrap();
    let with = Network::builder()
        .channel(Channel::default())
        .build()
        .unwrap();
    let drops = 8 * 4096;
    let th: Vec<f64> = (-10..=20).map(f64::from).collect();
    let mut g = c.benchmark_group("channel_engine");
    g.sample_size(10);
    g.throughput(Throughput::Elements(drops));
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
            let cfg =
                RunConfig::new(net.clone(), vec![Scheme::Proposed], th.clone(), drops, 1).unwrap();
            g.bench_function(format!("proposed_{name}_round{round}"), |b| {
                b.iter(|| pool.install(|| run(&cfg, &|_, _| {}).unwrap()));
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
