//! The randomized cross-check of the default analysis against the simulation over
//! non-default channels: `cargo run --profile test -p uavcomp-tests --example channel_sweep
//! [scenarios] [drops] [first]` (defaults 208 scenarios from scenario 0, 20 000 drops each).
//! Scenario i takes its association (fastest), environment, link budget (SIR; SINR
//! interference-limited, 20–40 dBm on a dense network; SINR noise-limited, −10–10 dBm on a
//! sparse one) from the factorial design 2 × 4 × 3 (i mod 24), and draws the rest from ChaCha8
//! seeded 3000 + i: antennas N log-uniform in 1..=64, k log-uniform in 1..=16, the LoS and
//! NLoS Nakagami m (the environment's 2 and 1 in one scenario of three, else log-uniform in
//! [0.5, 50] each), heights fixed or uniform with the lower end log-uniform in [0.5, 150] m
//! (near 0 included), the disk radius in [500, 3000] m, the density log-uniform in the budget's
//! range. The analysis is the default one ([`Network::best_evaluator`]); the check is
//! |simulation − analysis| ≤ 4σ + 0.005 at −5, 0, 5, 10 dB, σ = √(p(1 − p)/drops) with the
//! analysis' p (floor 1/drops). Prints one line per scenario and the summary table of
//! docs/reproduction.md ("Channels").
#![allow(missing_docs)]

use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use std::collections::BTreeMap;
use std::time::Instant;
use uavcomp::montecarlo::{RunConfig, Scheme, run};
use uavcomp::stochgeo::{Association, Channel, Environment, HeightLaw, LinkState, Network, Noise};

const DESIGN: usize = 2 * 4 * 3;

/// Log-uniform in [lo, hi].
fn log_uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    (rng.random_range(lo.ln()..hi.ln())).exp()
}

fn scenario(i: u64) -> Result<Network, String> {
    let d = (i as usize) % DESIGN;
    let association = if d.is_multiple_of(2) {
        Association::NearestHorizontal
    } else {
        Association::StrongestAverage
    };
    let env = Environment::ALL[(d / 2) % 4];
    let budget = (d / 8) % 3;
    let mut rng = ChaCha8Rng::seed_from_u64(3000 + i);
    let antennas = (log_uniform(&mut rng, 1.0, 64.99).floor() as usize).clamp(1, 64);
    let k = (log_uniform(&mut rng, 1.0, 16.99).floor() as usize).clamp(1, 16);
    let (_, _, el, en) = env.parameters();
    let (m_los, m_nlos) = if rng.random_range(0..3) == 0 {
        (2.0, 1.0)
    } else {
        (
            log_uniform(&mut rng, 0.5, 50.0),
            log_uniform(&mut rng, 0.5, 50.0),
        )
    };
    let los = LinkState::new(2.0, el, m_los).map_err(|e| e.to_string())?;
    let nlos = LinkState::new(2.0, en, m_nlos).map_err(|e| e.to_string())?;
    let mut ch = Channel::environment(env)
        .with_states(los, nlos)
        .with_antennas(antennas)
        .with_association(association);
    let density = match budget {
        0 => log_uniform(&mut rng, 2.0, 60.0),
        1 => {
            let p = rng.random_range(20.0..40.0);
            ch = ch.with_noise(Noise::new(p, 2e9, 10e6, 7.0).map_err(|e| e.to_string())?);
            log_uniform(&mut rng, 10.0, 100.0)
        }
        _ => {
            let p = rng.random_range(-10.0..10.0);
            ch = ch.with_noise(Noise::new(p, 2e9, 10e6, 7.0).map_err(|e| e.to_string())?);
            log_uniform(&mut rng, 0.5, 5.0)
        }
    };
    let lo = log_uniform(&mut rng, 0.5, 150.0);
    let heights = if rng.random_range(0..2) == 0 {
        HeightLaw::Fixed(lo)
    } else {
        HeightLaw::Uniform {
            min: lo,
            max: lo + rng.random_range(10.0..250.0),
        }
    };
    Network::builder()
        .k(k)
        .heights(heights)
        .disk(rng.random_range(500.0..3000.0))
        .density_per_km2(density)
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
    let scenarios = args.first().copied().unwrap_or(208);
    let drops = args.get(1).copied().unwrap_or(20_000);
    let first = args.get(2).copied().unwrap_or(0);
    let th_db = [-5.0, 0.0, 5.0, 10.0];
    let lin: Vec<f64> = th_db.iter().map(|&t: &f64| 10f64.powf(t / 10.0)).collect();
    let (mut evaluated, mut beyond, mut values, mut outside) = (0u64, 0u64, 0u64, 0u64);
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
        let (m_los, m_nlos) = (ch.state_m(0, net.fading().m), ch.state_m(1, net.fading().m));
        let desc = format!(
            "{} {} N={} {} k={} m={m_los:.2}/{m_nlos:.2} h={:?} R={:.0} m λ={:.2}/km²",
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
        let ana = match net.best_evaluator().and_then(|ev| ev.coverage(&lin)) {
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
            vec![Scheme::Proposed],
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
        let (mut s_max, mut a_max, mut out) = (0.0f64, 0.0f64, 0);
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
            if (c.p - a).abs() > 4.0 * sigma + 0.005 {
                out += 1;
            }
        }
        if s_max > worst_sigma {
            worst_sigma = s_max;
            worst_line.clone_from(&desc);
        }
        worst_abs = worst_abs.max(a_max);
        outside += out;
        println!(
            "{i:4} {desc}: worst {s_max:.2}σ {a_max:.4} abs{} ({secs:.2} s)",
            if out > 0 { " OUTSIDE 4σ + 0.005" } else { "" }
        );
    }
    let n_err: usize = errors.values().map(Vec::len).sum();
    println!();
    println!(
        "| scenarios | evaluated | typed errors | values | beyond 4σ | beyond 4σ + 0.005 | worst error (σ) | worst \\|error\\| | slowest analysis |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    println!(
        "| {scenarios} | {evaluated} | {n_err} | {values} | {beyond} | {outside} | {worst_sigma:.2} | {worst_abs:.4} | {slowest:.2} s |"
    );
    println!("worst scenario: {worst_line}");
    for (r, ids) in &errors {
        println!("typed error ({} scenarios: {ids:?}): {r}", ids.len());
    }
}
