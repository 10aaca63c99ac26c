//! Criterion benchmarks of the geometry crate (see docs/performance.md).
#![allow(missing_docs)]

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng, rngs::ChaCha8Rng};
use std::hint::black_box;
use uavcomp_geometry::{Point2, Point3, Tetrahedralization, Triangulation2, select};

fn bench(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut g = c.benchmark_group("triangulation2");
    g.sample_size(10);
    for n in [100_000usize, 1_000_000] {
        let pts: Vec<Point2> = (0..n)
            .map(|_| Point2::new(rng.random(), rng.random()))
            .collect();
        g.bench_with_input(BenchmarkId::from_parameter(n), &pts, |b, p| {
            b.iter(|| Triangulation2::new(black_box(p)).unwrap());
        });
    }
    g.finish();
    let mut g = c.benchmark_group("tetrahedralization");
    g.sample_size(10);
    for n in [10_000usize, 100_000] {
        let pts: Vec<Point3> = (0..n)
            .map(|_| Point3::new(rng.random(), rng.random(), rng.random()))
            .collect();
        g.bench_with_input(BenchmarkId::from_parameter(n), &pts, |b, p| {
            b.iter(|| Tetrahedralization::new(black_box(p)).unwrap());
        });
    }
    g.finish();
    // One Monte Carlo drop: λ = 16 /km² in a 3 km disk ≈ 452 UAVs.
    let pts: Vec<Point3> = (0..452)
        .map(|_| {
            Point3::new(
                rng.random_range(-3000.0..3000.0),
                rng.random_range(-3000.0..3000.0),
                rng.random_range(50.0..300.0),
            )
        })
        .collect();
    c.bench_function("k4_nearest_horizontal_452", |b| {
        b.iter(|| select::k_nearest_horizontal(black_box(&pts), Point2::origin(), 4).unwrap());
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
