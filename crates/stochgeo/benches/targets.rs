//! The exact analysis' speed targets (docs/performance.md, "Exact analysis: targets"): one
//! thread, 16-threshold coverage curves (−10…20 dB) and one ergodic rate, at the paper's
//! channel and at Al-Hourani channels (noise, antennas, nearest or strongest association).
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use uavcomp_stochgeo::{
    Analysis, Association, Channel, Environment, HeightLaw, Network, Noise,
};

/// The paper's network at k = 4 (λ = 16 /km², 3 km disk, heights U(50, 300) m).
fn paper() -> Network {
    Network::builder().build().unwrap()
}

/// The channel figure's urban scenario: λ = 16 /km², k = 4 nearest, 3 km disk, heights
/// U(50, 300) m, 20 dBm at 2 GHz, 10 MHz, NF 7 dB; with `antennas` and `association`.
fn urban(antennas: usize, association: Association, k: usize) -> Network {
    let noise = Noise::new(20.0, 2e9, 10e6, 7.0).unwrap();
    Network::builder()
        .k(k)
        .channel(
            Channel::environment(Environment::Urban)
                .with_noise(noise)
                .with_antennas(antennas)
                .with_association(association),
        )
        .build()
        .unwrap()
}

/// Noise-limited high-rise urban, strongest association, every UAV at 100 m, λ = 1 /km² on a
/// 2 km disk, 10 dBm (the scenario of `tests/examples/channel_discrepancy.rs`), k = 1.
fn high_rise_noise_limited() -> Network {
    let noise = Noise::new(10.0, 2e9, 10e6, 7.0).unwrap();
    Network::builder()
        .k(1)
        .heights(HeightLaw::Fixed(100.0))
        .density_per_km2(1.0)
        .disk(2000.0)
        .channel(
            Channel::environment(Environment::HighRiseUrban)
                .with_noise(noise)
                .with_antennas(8)
                .with_association(Association::StrongestAverage),
        )
        .build()
        .unwrap()
}

fn bench(c: &mut Criterion) {
    let th: Vec<f64> = (0..16)
        .map(|i| 10f64.powf((-10.0 + 2.0 * f64::from(i)) / 10.0))
        .collect();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let cases = [
        ("paper_k4", paper()),
        ("urban_noise_k4", urban(1, Association::NearestHorizontal, 4)),
        (
            "urban_noise_8ant_strongest_k4",
            urban(8, Association::StrongestAverage, 4),
        ),
        (
            "urban_noise_4ant_strongest_k2",
            urban(4, Association::StrongestAverage, 2),
        ),
        ("high_rise_noise_limited_k1", high_rise_noise_limited()),
    ];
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
