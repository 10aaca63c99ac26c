//! How approximate the approximate analyses are: every Gamma variant of Theorem 3 and the
//! conditional Gamma against the exact analysis, coverage at −10…20 dB (7 thresholds) and the
//! ergodic rate, over random networks of the cross-check (`uavcomp_tests::random_network`:
//! α in (2, 6], λ in [1, 100] /km², m in [0.5, 30], k in 1..=8, five height laws):
//! `cargo run --profile test -p uavcomp-tests --example analysis_error_map [networks] [seed]
//! [rates]` (default 120 networks, seed 26; rates = 1 also compares the ergodic rates, which
//! costs the exact rate per network). Prints, per analysis and per class of k (1, 2–4, 5–8),
//! the number of networks it answered and the largest and the median |coverage − exact| and
//! |rate − exact| (nats), then the overall table of docs/model.md ("Measured error of the
//! approximate analyses"). The exact analysis is the reference (accuracy ~5e-6 in coverage,
//! ~1e-5 nats in rate).
#![allow(missing_docs)]

use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use std::collections::BTreeMap;
use uavcomp::stochgeo::Analysis;

fn class(k: usize) -> &'static str {
    match k {
        1 => "k = 1",
        2..=4 => "k = 2–4",
        _ => "k = 5–8",
    }
}

fn summary(v: &mut [f64]) -> (f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    v.sort_by(f64::total_cmp);
    (v[v.len() - 1], v[v.len() / 2])
}

fn main() {
    let args: Vec<u64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("integer arguments"))
        .collect();
    let networks = args.first().copied().unwrap_or(120);
    let seed = args.get(1).copied().unwrap_or(26);
    let rates = args.get(2).copied().unwrap_or(0) == 1;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let th: Vec<f64> = [-10.0, -5.0, 0.0, 5.0, 10.0, 15.0, 20.0]
        .iter()
        .map(|d: &f64| 10f64.powf(d / 10.0))
        .collect();
    let approx: Vec<Analysis> = Analysis::all()
        .into_iter()
        .filter(|a| *a != Analysis::Exact)
        .collect();
    // (analysis, class) → (coverage errors, rate errors, refused)
    type Cell = (Vec<f64>, Vec<f64>, usize);
    let mut map: BTreeMap<(String, &'static str), Cell> = BTreeMap::new();
    let mut worst_case: BTreeMap<String, (f64, String)> = BTreeMap::new();
    let mut skipped = 0;
    for i in 0..networks {
        let net = uavcomp_tests::random_network(&mut rng);
        let Ok(exact) = net.evaluator(Analysis::Exact) else {
            skipped += 1;
            continue;
        };
        let Ok(p_exact) = exact.coverage(&th) else {
            skipped += 1;
            continue;
        };
        let r_exact = if rates {
            exact.ergodic_rate().ok()
        } else {
            None
        };
        let desc = format!(
            "#{i} α={:.2} λ={:.1}/km² m={:.2} k={} h={:?}",
            net.alpha(),
            net.lambda_per_km2(),
            net.fading().m,
            net.k(),
            net.heights()
        );
        for a in &approx {
            let cell = map.entry((a.name(), class(net.k()))).or_default();
            let Ok(ev) = net.evaluator(*a) else {
                cell.2 += 1;
                continue;
            };
            let Ok(p) = ev.coverage(&th) else {
                cell.2 += 1;
                continue;
            };
            let err = p
                .iter()
                .zip(&p_exact)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            cell.0.push(err);
            let w = worst_case.entry(a.name()).or_insert((0.0, String::new()));
            if err > w.0 {
                *w = (err, desc.clone());
            }
            if let Some(re) = r_exact
                && let Ok(r) = ev.ergodic_rate()
            {
                cell.1.push((r - re).abs());
            }
        }
        eprintln!("{desc}: done");
    }
    println!("networks: {networks} ({skipped} without an exact reference)");
    println!();
    println!(
        "| analysis | k | answered | refused | max \\|Δ coverage\\| | median | max \\|Δ rate\\| (nats) | median |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for ((name, cls), (cov, rate, refused)) in &mut map {
        let (cm, cmed) = summary(cov);
        let (rm, rmed) = summary(rate);
        println!(
            "| {name} | {cls} | {} | {refused} | {cm:.4} | {cmed:.4} | {rm:.4} | {rmed:.4} |",
            cov.len()
        );
    }
    println!();
    for (name, (err, desc)) in &worst_case {
        println!("worst {name}: {err:.4} at {desc}");
    }
}
