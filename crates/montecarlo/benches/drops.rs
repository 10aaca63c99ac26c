//! Drops per second (see docs/performance.md).
#![allow(missing_docs)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use stochgeo::Network;
use uavcomp_montecarlo::{RunConfig, Scheme, run};

fn bench(c: &mut Criterion) {
    let net = Network::builder().build().unwrap();
    let drops = 8 * 4096;
    let th: Vec<f64> = (-10..=20).map(f64::from).collect();
    let mut g = c.benchmark_group("drops");
    g.sample_size(10);
    g.throughput(Throughput::Elements(drops));
    let fig9 = vec![
        Scheme::Proposed { k: 4 },
        Scheme::WithoutComp,
        Scheme::Conventional { n: 1 },
        Scheme::Conventional { n: 2 },
        Scheme::Conventional { n: 3 },
        Scheme::Conventional { n: 4 },
    ];
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let cfg = RunConfig::new(
            net.clone(),
            vec![Scheme::Proposed { k: 4 }],
            th.clone(),
            drops,
            1,
        )
        .unwrap();
        g.bench_function(format!("proposed_{threads}thread"), |b| {
            b.iter(|| pool.install(|| run(&cfg, &|_, _| {}).unwrap()));
        });
        let cfg = RunConfig::new(net.clone(), fig9.clone(), th.clone(), drops, 1).unwrap();
        g.bench_function(format!("fig9_schemes_{threads}thread"), |b| {
            b.iter(|| pool.install(|| run(&cfg, &|_, _| {}).unwrap()));
        });
    }
    g.finish();
    // Scaling with twice the chunks (16 × 4096 drops): if 2 threads scale better here than on
    // the 8 chunks above, the loss there is the load balance of the last chunks
    // (docs/performance.md, "Session 7").
    let drops = 16 * 4096;
    let mut g = c.benchmark_group("scaling");
    g.sample_size(10);
    g.throughput(Throughput::Elements(drops));
    for threads in [1usize, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let cfg = RunConfig::new(
            net.clone(),
            vec![Scheme::Proposed { k: 4 }],
            th.clone(),
            drops,
            1,
        )
        .unwrap();
        g.bench_function(format!("proposed_16chunks_{threads}thread"), |b| {
            b.iter(|| pool.install(|| run(&cfg, &|_, _| {}).unwrap()));
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
