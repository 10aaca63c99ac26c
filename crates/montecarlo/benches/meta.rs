//! The simulated meta distribution's cost per drop (issue target: 10⁵ drops at 5 thresholds
//! ≤ 5 s on one core at the paper's parameters, m = 2, k = 4): `run_meta` on one thread at the
//! paper's network for the proposed scheme (the lattice route: four serving terms) and
//! without CoMP (the closed form), 5 thresholds, one chunk of drops.
#![allow(missing_docs)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use stochgeo::Network;
use uavcomp_montecarlo::{MetaConfig, RunConfig, Scheme, run_meta};

fn bench(c: &mut Criterion) {
    let net = Network::builder().build().unwrap();
    let drops = 1024;
    let th = vec![-10.0, -5.0, 0.0, 5.0, 10.0];
    let mut g = c.benchmark_group("meta_engine");
    g.sample_size(10);
    g.throughput(Throughput::Elements(drops));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    for scheme in [Scheme::Proposed, Scheme::WithoutComp] {
        let run = RunConfig::new(net.clone(), vec![scheme], th.clone(), drops, 1).unwrap();
        let cfg = MetaConfig::new(run, vec![0.5, 0.9]).unwrap();
        g.bench_function(format!("{scheme}_5_thresholds"), |b| {
            b.iter(|| pool.install(|| run_meta(&cfg, &|_, _| {}).unwrap()));
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
