//! One exact evaluation of a named scenario of `benches/targets.rs`, for a profiler:
//! `cargo build --release -p uavcomp-stochgeo --example exact_profile`, then e.g.
//! `valgrind --tool=callgrind target/release/examples/exact_profile urban_noise_k4 curve`
//! (instruction counts are repeatable on a loaded machine, wall times are not) or
//! `perf record -g target/release/examples/exact_profile …`. One rayon thread.
//!
//! Scenarios: `paper_k4`, `urban_noise_k4`, `urban_noise_8ant_strongest_k4`,
//! `urban_noise_4ant_strongest_k2`, `high_rise_noise_limited_k1`; quantities: `curve`
//! (16 thresholds, −10…20 dB) or `rate`.

use std::time::Instant;
use uavcomp_stochgeo::{
    Analysis, Association, Channel, Environment, HeightLaw, Network, Noise,
};

fn urban(antennas: usize, association: Association, k: usize) -> Network {
    let noise = Noise::new(20.0, 2e9, 10e6, 7.0).expect("noise");
    Network::builder()
        .k(k)
        .channel(
            Channel::environment(Environment::Urban)
                .with_noise(noise)
                .with_antennas(antennas)
                .with_association(association),
        )
        .build()
        .expect("network")
}

fn scenario(name: &str) -> Network {
    match name {
        "paper_k4" => Network::builder().build().expect("network"),
        "urban_noise_k4" => urban(1, Association::NearestHorizontal, 4),
        "urban_noise_8ant_strongest_k4" => urban(8, Association::StrongestAverage, 4),
        "urban_noise_4ant_strongest_k2" => urban(4, Association::StrongestAverage, 2),
        "high_rise_noise_limited_k1" => Network::builder()
            .k(1)
            .heights(HeightLaw::Fixed(100.0))
            .density_per_km2(1.0)
            .disk(2000.0)
            .channel(
                Channel::environment(Environment::HighRiseUrban)
                    .with_noise(Noise::new(10.0, 2e9, 10e6, 7.0).expect("noise"))
                    .with_antennas(8)
                    .with_association(Association::StrongestAverage),
            )
            .build()
            .expect("network"),
        other => panic!("unknown scenario {other}"),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name = args.first().map_or("urban_noise_k4", String::as_str);
    let what = args.get(1).map_or("curve", String::as_str);
    let net = scenario(name);
    let th: Vec<f64> = (0..16)
        .map(|i| 10f64.powf((-10.0 + 2.0 * f64::from(i)) / 10.0))
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    let t0 = Instant::now();
    let ev = net.evaluator(Analysis::Exact).expect("evaluator");
    pool.install(|| match what {
        "rate" => println!("rate {:.9}", ev.ergodic_rate().expect("rate")),
        _ => println!("curve {:?}", ev.coverage(&th).expect("coverage")),
    });
    eprintln!("{name} {what}: {:.3} s", t0.elapsed().as_secs_f64());
}
