//! The noise-limited, strongest-association, fixed-height high-rise-urban case against a long
//! simulation: `cargo run --profile test -p uavcomp-tests --example channel_discrepancy
//! [drops] [k] [tx dBm]` (default 34 000 000 drops, k = 1, 10 dBm). Prints, per threshold, the exact analysis
//! (and the same analysis' coverage on the ±0.05 dB neighbours, to show the curve's local
//! smoothness), the simulation with its Wilson 95 % interval, and the difference in σ of the
//! simulation (σ = ci95/1.96). Scenario: high-rise urban, strongest average association,
//! every UAV at 100 m, λ = 1 /km² on a 2 km disk, the transmit power at 2 GHz, 10 MHz,
//! NF 7 dB (noise −97 dBm: the link budget is noise-limited beyond a few hundred metres).
#![allow(missing_docs)]

use std::time::Instant;
use uavcomp::montecarlo::{RunConfig, Scheme, run};
use uavcomp::stochgeo::{Association, Channel, Environment, HeightLaw, Network, Noise};

fn main() {
    let args: Vec<u64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("integer arguments"))
        .collect();
    let drops = args.first().copied().unwrap_or(34_000_000);
    let k = args.get(1).copied().unwrap_or(1) as usize;
    let tx_dbm = args.get(2).copied().unwrap_or(10) as f64;
    let noise = Noise::new(tx_dbm, 2e9, 10e6, 7.0).expect("noise");
    let net = Network::builder()
        .k(k)
        .heights(HeightLaw::Fixed(100.0))
        .density_per_km2(1.0)
        .disk(2000.0)
        .channel(
            Channel::environment(Environment::HighRiseUrban)
                .with_noise(noise)
                .with_association(Association::StrongestAverage),
        )
        .build()
        .expect("network");
    let th_db = [-5.0, 0.0, 5.0, 10.0];
    let lin = |d: f64| 10f64.powf(d / 10.0);
    let t0 = Instant::now();
    let ev = net.best_evaluator().expect("an analysis");
    let th: Vec<f64> = th_db.iter().map(|&d| lin(d)).collect();
    let ana = ev.coverage(&th).expect("coverage");
    let near: Vec<(f64, f64)> = th_db
        .iter()
        .map(|&d| {
            let v = ev
                .coverage(&[lin(d - 0.05), lin(d + 0.05)])
                .expect("coverage");
            (v[0], v[1])
        })
        .collect();
    let secs = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let cfg = RunConfig::new(
        net.clone(),
        vec![Scheme::Proposed],
        th_db.to_vec(),
        drops,
        20_261_224,
    )
    .expect("config");
    let est = run(&cfg, &|_, _| {}).expect("simulation");
    let cov = est[0].coverage().expect("coverage estimate");
    println!(
        "k = {k}, P_t = {tx_dbm} dBm, {drops} drops; analysis '{}' in {secs:.1} s, simulation in {:.1} s",
        ev.analysis().name(),
        t1.elapsed().as_secs_f64()
    );
    println!(
        "| γ (dB) | analysis | analysis at γ ∓ 0.05 dB | simulation ± 95 % | difference | σ |"
    );
    println!("|---|---|---|---|---|---|");
    for (i, c) in cov.iter().enumerate() {
        let sigma = c.ci95 / 1.96;
        let d = ana[i] - c.p;
        println!(
            "| {} | {:.6} | {:.6} / {:.6} | {:.6} ± {:.6} | {:+.2e} | {:+.2} |",
            th_db[i],
            ana[i],
            near[i].0,
            near[i].1,
            c.p,
            c.ci95,
            d,
            d / sigma
        );
    }
}
