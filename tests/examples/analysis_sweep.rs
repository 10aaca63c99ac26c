//! The larger sweep of the randomized analysis-against-simulation cross-check:
//! `cargo run --release -p uavcomp-tests --example analysis_sweep [scenarios] [drops] [first]`
//! (defaults 200 scenarios, 40 000 drops each, from scenario 0; `first` runs the window
//! first..first + scenarios, e.g. to time one slow scenario). Prints one line per scenario and
//! a summary table for docs/reproduction.md. Deterministic: scenario i uses seed 1000 + i
//! whatever the window.
#![allow(missing_docs)]

use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use uavcomp_tests::{compare, random_network};

fn main() {
    let args: Vec<u64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("integer arguments"))
        .collect();
    let scenarios = args.first().copied().unwrap_or(200);
    let drops = args.get(1).copied().unwrap_or(40_000);
    let first = args.get(2).copied().unwrap_or(0);
    let th = [-10.0, -5.0, 0.0, 5.0, 10.0, 20.0];
    let (mut ok, mut errors) = (0u64, Vec::new());
    let (mut worst_sigma, mut worst_abs, mut worst_time) = (0.0f64, 0.0f64, 0.0f64);
    let mut beyond_4sigma = 0u64;
    let mut worst_line = String::new();
    for i in first..first + scenarios {
        let mut rng = ChaCha8Rng::seed_from_u64(1000 + i);
        let net = random_network(&mut rng);
        let desc = format!(
            "α={:.2} λ={:.1}/km² m={:.2} k={} h={:?} R={:.0} m",
            net.alpha(),
            net.lambda_per_km2(),
            net.fading().m,
            net.k(),
            net.heights(),
            net.radius()
        );
        match compare(&net, &th, drops, 1000 + i) {
            Ok(c) => {
                ok += 1;
                let (s, a) = (c.worst_sigma(), c.worst_abs());
                if !c.within(4.0, 0.0) {
                    beyond_4sigma += 1;
                }
                if s > worst_sigma {
                    worst_sigma = s;
                    worst_line.clone_from(&desc);
                }
                worst_abs = worst_abs.max(a);
                worst_time = worst_time.max(c.analysis_seconds);
                println!(
                    "{i:4} {desc}: {} worst {s:.2}σ {a:.4} abs ({:.2} s)",
                    c.analysis, c.analysis_seconds
                );
            }
            Err(e) => {
                println!("{i:4} {desc}: ERROR {e}");
                errors.push((i, e));
            }
        }
    }
    println!();
    println!(
        "| scenarios | evaluated | typed errors | beyond 4σ | worst error (σ) | worst |error| | slowest analysis |"
    );
    println!("|---|---|---|---|---|---|---|");
    println!(
        "| {scenarios} | {ok} | {} | {beyond_4sigma} | {worst_sigma:.2} | {worst_abs:.4} | {worst_time:.2} s |",
        errors.len()
    );
    println!("worst scenario: {worst_line}");
    for (i, e) in errors {
        println!("error in scenario {i}: {e}");
    }
}
