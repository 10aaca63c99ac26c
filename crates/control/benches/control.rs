//! Case studies and large-swarm theorem checks (see docs/performance.md).
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use dynamics::Method;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use std::hint::black_box;
use uavcomp_control::theorems::{Theorem2Inputs, theorem1, theorem2};
use uavcomp_control::{Graph, case_study};

fn bench(c: &mut Criterion) {
    let offsets = vec![[-60.0, 20.0, 40.0], [-30.0, 50.0, 90.0], [10.0, 70.0, 10.0]];
    let f = case_study::formation(offsets.clone()).unwrap();
    let init = case_study::formation_initial(3, &mut ChaCha8Rng::seed_from_u64(1));
    c.bench_function("formation_500s_rk45_rtol1e-8", |b| {
        b.iter(|| {
            f.simulate(
                black_box(&init),
                500.0,
                500.0,
                &Method::Rk45 {
                    rtol: 1e-8,
                    atol: 1e-8,
                },
                None,
            )
            .unwrap()
        });
    });
    let tr = case_study::tracking(offsets.clone()).unwrap();
    let init = case_study::tracking_initial(&offsets, &mut ChaCha8Rng::seed_from_u64(2));
    c.bench_function("tracking_30s_1500_impulses_rk4", |b| {
        b.iter(|| {
            tr.simulate(black_box(&init), 30.0, 30.0, &Method::Rk4 { dt: 0.02 })
                .unwrap()
        });
    });
    let n = 1000;
    let a: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    if (i + 1) % n == j || (j + 1) % n == i || (i * 7 + 3) % n == j {
                        1.0
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect();
    let a: Vec<Vec<f64>> = a
        .into_iter()
        .enumerate()
        .map(|(i, mut r)| {
            r[i] = 0.0;
            r
        })
        .collect();
    let b: Vec<f64> = (0..n)
        .map(|i| if i % 10 == 0 { 1.0 } else { 0.0 })
        .collect();
    let g = Graph::new(&a, &b).unwrap();
    let mut grp = c.benchmark_group("large_swarm_n1000");
    grp.sample_size(10);
    grp.bench_function("theorem1", |bch| {
        bch.iter(|| theorem1(black_box(&g), 1e-4, 0.0).unwrap());
    });
    let inp = Theorem2Inputs {
        c: 0.1,
        tau: 0.02,
        ell: 0.5,
        f_followers: 1e-4,
        f_leader: 1e-4,
        g_ue: 0.0,
        r0: 0.0,
        vmax: 20.0,
        ue_speed: 10.0,
    };
    grp.bench_function("theorem2", |bch| {
        bch.iter(|| theorem2(black_box(&g), &inp).unwrap());
    });
    grp.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
