//! One exact evaluation of a named scenario of `benches/targets.rs`, for a profiler:
//! `cargo build --release -p uavcomp-stochgeo --example exact_profile`, then e.g.
//! `valgrind --tool=callgrind target/release/examples/exact_profile urban_noise_k4 curve`
//! (instruction counts are repeatable on a loaded machine, wall times are not) or
//! `perf record -g target/release/examples/exact_profile …`. One rayon thread.
//!
//! Scenarios: `paper_k4`, `urban_noise_k4`, `urban_noise_8ant_strongest_k4`,
//! `urban_noise_4ant_strongest_k2`, `high_rise_noise_limited_k1`; quantities: `curve`
//! (16 thresholds, −10…20 dB) or `rate`.

#[path = "../benches/common/mod.rs"]
mod common;

use std::time::Instant;
use uavcomp_stochgeo::Analysis;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name = args.first().map_or("urban_noise_k4", String::as_str);
    let what = args.get(1).map_or("curve", String::as_str);
    if !common::NAMES.contains(&name) {
        eprintln!("scenarios: {}", common::NAMES.join(", "));
        std::process::exit(2);
    }
    let net = common::scenario(name);
    let th = common::thresholds();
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
