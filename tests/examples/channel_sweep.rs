//! The larger sweep of the channel analysis against the channel simulation:
//! `cargo run --profile test -p uavcomp-tests --example channel_sweep [scenarios] [drops] [first]`
//! (defaults 128 scenarios from scenario 0, 20 000 drops each; `first` runs a window of the
//! design, e.g. the N ≥ 6 scenarios 80..128). Scenario i takes its association, environment,
//! SIR or SINR and antenna count N ∈ 1..=8 from the full factorial design 2 × 4 × 2 × 8 (i mod
//! 128, the association varying fastest), and draws the rest from ChaCha8 seeded 3000 + i: k ∈ 1..=4, heights U(lo, lo + Δ) with
//! lo ∈ [30, 120] m, Δ ∈ [0, 250] m, the disk radius in [800, 2000] m, the density in
//! [8, 30] /km², the transmit power in [5, 30] dBm (SINR; 2 GHz, 10 MHz, NF 7 dB).
//! Prints one line per scenario and the summary table of docs/reproduction.md ("Channels").
//! σ of a coverage estimate is √(p(1 − p)/drops) with the analysis' p (floor 1/drops).
#![allow(missing_docs)]

use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use std::collections::BTreeMap;
use std::time::Instant;
use uavcomp::montecarlo::{RunConfig, Scheme, run};
use uavcomp::stochgeo::{Analysis, Association, Channel, Environment, HeightLaw, Network, Noise};

const DESIGN: usize = 4 * 2 * 8 * 2;

fn scenario(i: u64) -> Result<Network, String> {
    // Association fastest, then environment, SIR/SINR, N: any prefix of 16 scenarios holds
    // every environment with both associations and both SIR and SINR.
    let d = (i as usize) % DESIGN;
    let association = if d.is_multiple_of(2) {
        Association::NearestHorizontal
    } else {
        Association::StrongestAverage
    };
    let env = Environment::ALL[(d / 2) % 4];
    let sinr = (d / 8) % 2 == 1;
    let antennas = (d / 16) % 8 + 1;
    let mut rng = ChaCha8Rng::seed_from_u64(3000 + i);
    let mut ch = Channel::environment(env)
        .with_antennas(antennas)
        .with_association(association);
    if sinr {
        let p = rng.random_range(5.0..30.0);
        ch = ch.with_noise(Noise::new(p, 2e9, 10e6, 7.0).map_err(|e| e.to_string())?);
    }
    let lo = rng.random_range(30.0..120.0);
    let hi = lo + rng.random_range(0.0..250.0);
    Network::builder()
        .k(rng.random_range(1..=4))
        .heights(HeightLaw::Uniform { min: lo, max: hi })
        .disk(rng.random_range(800.0..2000.0))
        .density_per_km2(rng.random_range(8.0..30.0))
        .channel(ch)
        .build()
        .map_err(|e| e.to_string())
}

/// The reason of a typed error: its message up to the first number.
fn reason(e: &str) -> String {
    let cut = e.find(|c: char| c.is_ascii_digit()).unwrap_or(e.len());
    e[..cut].trim_end_matches([' ', '=', '(']).to_string()
}

fn main() {
    let args: Vec<u64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("integer arguments"))
        .collect();
    let scenarios = args.first().copied().unwrap_or(DESIGN as u64);
    let drops = args.get(1).copied().unwrap_or(20_000);
    let first = args.get(2).copied().unwrap_or(0);
    let th_db = [-5.0, 0.0, 5.0, 10.0];
    let lin: Vec<f64> = th_db.iter().map(|&t: &f64| 10f64.powf(t / 10.0)).collect();
    let (mut evaluated, mut beyond, mut values) = (0u64, 0u64, 0u64);
    let (mut worst_sigma, mut worst_abs, mut slowest) = (0.0f64, 0.0f64, 0.0f64);
    let mut worst_line = String::new();
    let mut errors: BTreeMap<String, Vec<u64>> = BTreeMap::new();
    for i in first..first + scenarios {
        let net = match scenario(i) {
            Ok(n) => n,
            Err(e) => {
                println!("{i:4} invalid scenario: {e}");
                errors.entry(reason(&e)).or_default().push(i);
                continue;
            }
        };
        let ch = net.channel();
        let desc = format!(
            "{} {} N={} {} k={} h={:?} R={:.0} m λ={:.1}/km²",
            Environment::ALL[(i as usize % DESIGN / 2) % 4],
            ch.noise().map_or("SIR".into(), |n| format!(
                "SINR {:.1} dBm",
                n.tx_power_dbm()
            )),
            ch.antennas(),
            ch.association(),
            net.k(),
            net.heights(),
            net.radius(),
            net.lambda_per_km2()
        );
        let t0 = Instant::now();
        let ana = match net.coverage_probability(Analysis::Exact, &lin) {
            Ok(a) => a,
            Err(e) => {
                let e = e.to_string();
                println!("{i:4} {desc}: ERROR {e}");
                errors.entry(reason(&e)).or_default().push(i);
                continue;
            }
        };
        let secs = t0.elapsed().as_secs_f64();
        let sim = RunConfig::new(
            net.clone(),
            vec![Scheme::Proposed { k: net.k() }],
            th_db.to_vec(),
            drops,
            3000 + i,
        )
        .map_err(|e| e.to_string())
        .and_then(|cfg| run(&cfg, &|_, _| {}).map_err(|e| e.to_string()))
        .and_then(|est| est[0].coverage().map_err(|e| e.to_string()));
        let cov = match sim {
            Ok(c) => c,
            Err(e) => {
                println!("{i:4} {desc}: SIMULATION ERROR {e}");
                errors.entry(reason(&e)).or_default().push(i);
                continue;
            }
        };
        evaluated += 1;
        slowest = slowest.max(secs);
        let (mut s_max, mut a_max) = (0.0f64, 0.0f64);
        for (c, &a) in cov.iter().zip(&ana) {
            values += 1;
            let sigma = (a * (1.0 - a) / drops as f64)
                .sqrt()
                .max(1.0 / drops as f64);
            let z = ((c.p - a) / sigma).abs();
            s_max = s_max.max(z);
            a_max = a_max.max((c.p - a).abs());
            if z > 4.0 {
                beyond += 1;
            }
        }
        if s_max > worst_sigma {
            worst_sigma = s_max;
            worst_line.clone_from(&desc);
        }
        worst_abs = worst_abs.max(a_max);
        println!("{i:4} {desc}: worst {s_max:.2}σ {a_max:.4} abs ({secs:.2} s)");
    }
    let n_err: usize = errors.values().map(Vec::len).sum();
    println!();
    println!(
        "| scenarios | evaluated | typed errors | values | beyond 4σ | worst error (σ) | worst \\|error\\| | slowest analysis |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    println!(
        "| {scenarios} | {evaluated} | {n_err} | {values} | {beyond} | {worst_sigma:.2} | {worst_abs:.4} | {slowest:.2} s |"
    );
    println!("worst scenario: {worst_line}");
    for (r, ids) in &errors {
        println!("typed error ({} scenarios: {ids:?}): {r}", ids.len());
    }
}
