//! Drops per second (see docs/performance.md).
#![allow(missing_docs)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use stochgeo::Network;
use uavcomp_montecarlo::{RunConfig, Scheme, run};

/// A benchmark group: its name, its number of 4096-drop chunks, its (case name, schemes).
type Group<'a> = (&'a str, u64, &'a [(&'a str, &'a Vec<Scheme>)]);

fn bench(c: &mut Criterion) {
    let net = Network::builder().build().unwrap();
    let th: Vec<f64> = (-10..=20).map(f64::from).collect();
    let fig9 = vec![
        Scheme::Proposed,
        Scheme::WithoutComp,
        Scheme::Conventional { n: 1 },
        Scheme::Conventional { n: 2 },
        Scheme::Conventional { n: 3 },
        Scheme::Conventional { n: 4 },
    ];
    let proposed = vec![Scheme::Proposed];
    // `drops`: 8 chunks of 4096 drops, the proposed scheme and the six Fig. 9 schemes.
    // `scaling`: twice the chunks (16 × 4096 drops), the proposed scheme: if 2 threads scale
    // better there than on the 8 chunks, the loss on 8 is the load balance of the last chunks
    // (docs/performance.md).
    let groups: [Group<'_>; 2] = [
        (
            "drops",
            8,
            &[("proposed", &proposed), ("fig9_schemes", &fig9)],
        ),
        ("scaling", 16, &[("proposed_16chunks", &proposed)]),
    ];
    for (group, chunks, cases) in groups {
        let drops = chunks * 4096;
        let mut g = c.benchmark_group(group);
        g.sample_size(10);
        g.throughput(Throughput::Elements(drops));
        for threads in [1usize, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            for &(name, schemes) in cases {
                let cfg =
                    RunConfig::new(net.clone(), schemes.clone(), th.clone(), drops, 1).unwrap();
                g.bench_function(format!("{name}_{threads}thread"), |b| {
                    b.iter(|| pool.install(|| run(&cfg, &|_, _| {}).unwrap()));
                });
            }
        }
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
