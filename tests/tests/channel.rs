//! Channels: the extended exact analysis against the channel simulation over a
//! randomised set of settings, and the default channel leaving the paper's paths untouched.
#![allow(missing_docs)]

use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use uavcomp::montecarlo::{RunConfig, Scheme, run};
use uavcomp::stochgeo::{Analysis, Association, Channel, Environment, HeightLaw, Network, Noise};

fn db(x: f64) -> f64 {
    10f64.powf(x / 10.0)
}

/// Eight settings drawn with a fixed seed: each environment with SIR and with SINR, N = 1..8
/// (a random permutation), both associations, k ∈ {1, .., 4}, random height bands and transmit
/// powers. Disk of 1 km (50 UAVs per drop on average; P(N < k) < 1e-15).
fn settings() -> Vec<Network> {
    let mut rng = ChaCha8Rng::seed_from_u64(2014);
    let mut antennas: Vec<usize> = (1..=8).collect();
    for i in (1..antennas.len()).rev() {
        let j = rng.random_range(0..=i);
        antennas.swap(i, j);
    }
    (0..8)
        .map(|i| {
            let env = Environment::ALL[i % 4];
            let with_noise = (i < 4) == (i % 2 == 0);
            let association = if (i / 2) % 2 == 0 {
                Association::NearestHorizontal
            } else {
                Association::StrongestAverage
            };
            let mut ch = Channel::environment(env)
                .with_antennas(antennas[i])
                .with_association(association);
            if with_noise {
                let p = rng.random_range(5.0..25.0);
                ch = ch.with_noise(Noise::new(p, 2e9, 10e6, 7.0).unwrap());
            }
            let lo = rng.random_range(30.0..120.0);
            let hi = lo + rng.random_range(0.0..250.0);
            Network::builder()
                .k(rng.random_range(1..=4))
                .heights(HeightLaw::Uniform { min: lo, max: hi })
                .disk(1000.0)
                .channel(ch)
                .build()
                .unwrap()
        })
        .collect()
}

#[test]
fn channel_analysis_matches_simulation_over_randomised_settings() {
    let th_db = [-5.0, 0.0, 5.0, 10.0];
    let lin: Vec<f64> = th_db.iter().map(|&t| db(t)).collect();
    let drops = 20_000;
    let mut fails = Vec::new();
    for (i, net) in settings().into_iter().enumerate() {
        let ana = net.coverage_probability(Analysis::Exact, &lin).unwrap();
        let cfg = RunConfig::new(
            net.clone(),
            vec![Scheme::Proposed],
            th_db.to_vec(),
            drops,
            100 + i as u64,
        )
        .unwrap();
        let est = &run(&cfg, &|_, _| {}).unwrap()[0];
        for (c, &a) in est.coverage().unwrap().iter().zip(&ana) {
            // σ from the analysis' p; the floor keeps p ≈ 0 or 1 from demanding exactness.
            let sigma = (a * (1.0 - a) / drops as f64)
                .sqrt()
                .max(1.0 / drops as f64);
            let z = (c.p - a) / sigma;
            eprintln!(
                "setting {i} (k = {}, {:?}): {} dB: sim {:.4} analysis {:.4} z = {z:.2}",
                net.k(),
                net.channel().association(),
                c.threshold_db,
                c.p,
                a
            );
            if z.abs() > 4.0 {
                fails.push((i, c.threshold_db, c.p, a));
            }
        }
    }
    assert!(fails.is_empty(), "{fails:?}");
}

/// The ergodic rate with noise (finite even when a drop has no interferer) against the
/// simulation's mean of ln(1 + SINR), within 4σ.
#[test]
fn channel_rate_matches_simulation() {
    let ch = Channel::environment(Environment::DenseUrban)
        .with_antennas(2)
        .with_noise(Noise::new(20.0, 2e9, 10e6, 7.0).unwrap());
    let net = Network::builder()
        .k(2)
        .disk(1000.0)
        .channel(ch)
        .build()
        .unwrap();
    let r = net.ergodic_rate(Analysis::Exact).unwrap();
    let cfg = RunConfig::new(net.clone(), vec![Scheme::Proposed], vec![0.0], 20_000, 7).unwrap();
    let est = run(&cfg, &|_, _| {}).unwrap()[0].rate().unwrap();
    let sigma = est.ci95 / 1.96;
    assert!(
        (est.nats - r).abs() < 4.0 * sigma,
        "sim {} ± {} vs analysis {r}",
        est.nats,
        est.ci95
    );
}

/// The default channel is the paper's: a network with it serialises exactly as before (no
/// `channel` key), an old-format network deserialises to it, and the analysis and the engine
/// give the same bits for the builder's default and for `.channel(Channel::paper())`.
#[test]
fn default_channel_leaves_the_paper_paths_untouched() {
    let net = Network::builder().build().unwrap();
    let json = serde_json::to_string(&net).unwrap();
    assert!(!json.contains("channel"), "{json}");
    let back: Network = serde_json::from_str(&json).unwrap();
    assert!(back.channel().is_paper());
    let explicit = Network::builder()
        .channel(Channel::paper())
        .build()
        .unwrap();
    assert_eq!(explicit, net);
    let th = [0.5, 1.0, 2.0];
    let a = net
        .coverage_probability(Analysis::ConditionalGamma, &th)
        .unwrap();
    let b = back
        .coverage_probability(Analysis::ConditionalGamma, &th)
        .unwrap();
    assert_eq!(
        a.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        b.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );
    let run_of = |n: &Network| {
        let cfg = RunConfig::new(n.clone(), vec![Scheme::Proposed], vec![0.0], 5_000, 3).unwrap();
        serde_json::to_string(&run(&cfg, &|_, _| {}).unwrap()).unwrap()
    };
    assert_eq!(run_of(&net), run_of(&back));
    // A non-default channel takes the other route: different draws, different bits.
    let other = net
        .to_builder()
        .channel(Channel::paper().with_antennas(2))
        .build()
        .unwrap();
    assert_ne!(run_of(&net), run_of(&other));
}

/// The extension figure's scenario (λ = 16 /km², 3 km disk, k = 4 nearest, heights U(50, 300) m,
/// 20 dBm, 2 GHz, 10 MHz, NF 7 dB) in every environment: the analysis answers (its grid
/// self-check refused these before T's law was kept as exact cell masses split by link states)
/// and agrees with the simulation within 4σ.
#[test]
fn figure_scenario_analysis_matches_simulation() {
    let th_db = [-5.0, 0.0, 5.0, 10.0];
    let lin: Vec<f64> = th_db.iter().map(|&t| db(t)).collect();
    let drops = 20_000;
    let mut fails = Vec::new();
    for (i, env) in Environment::ALL.into_iter().enumerate() {
        let net = Network::builder()
            .density_per_km2(16.0)
            .heights(HeightLaw::default())
            .channel(
                Channel::environment(env).with_noise(Noise::new(20.0, 2e9, 10e6, 7.0).unwrap()),
            )
            .build()
            .unwrap();
        let ana = net.coverage_probability(Analysis::Exact, &lin).unwrap();
        let cfg = RunConfig::new(
            net.clone(),
            vec![Scheme::Proposed],
            th_db.to_vec(),
            drops,
            500 + i as u64,
        )
        .unwrap();
        let est = &run(&cfg, &|_, _| {}).unwrap()[0];
        for (c, &a) in est.coverage().unwrap().iter().zip(&ana) {
            let sigma = (a * (1.0 - a) / drops as f64)
                .sqrt()
                .max(1.0 / drops as f64);
            let z = (c.p - a) / sigma;
            eprintln!(
                "{env}: {} dB: sim {:.4} analysis {:.4} z = {z:.2}",
                c.threshold_db, c.p, a
            );
            if z.abs() > 4.0 {
                fails.push((env, c.threshold_db, c.p, a));
            }
        }
    }
    assert!(fails.is_empty(), "{fails:?}");
}

/// The strongest association with a height spread, where the route once disagreed with the
/// simulation by 1–2 % (z = −4.4 to −7.8; docs/reproduction.md, Channels): the sweep's scenario
/// 31 (high-rise, SINR 18 dBm, N = 2, k = 1, U(83.4, 281) m, R = 1751 m, λ = 18.6 /km²), its
/// narrower band U(83, 120) m, and k = 3 in dense urban, each within 4σ of 40 000 drops.
#[test]
fn strongest_association_with_a_height_spread_matches_simulation() {
    let th_db = [-5.0, 0.0, 5.0, 10.0];
    let lin: Vec<f64> = th_db.iter().map(|&t| db(t)).collect();
    let drops = 40_000;
    let cases = [
        (
            Environment::HighRiseUrban,
            1usize,
            83.4,
            281.0,
            1751.0,
            18.6,
        ),
        (Environment::HighRiseUrban, 1, 83.0, 120.0, 1751.0, 18.6),
        (Environment::DenseUrban, 3, 40.0, 250.0, 1200.0, 12.0),
    ];
    let mut fails = Vec::new();
    for (i, &(env, k, lo, hi, radius, density)) in cases.iter().enumerate() {
        let ch = Channel::environment(env)
            .with_antennas(2)
            .with_association(Association::StrongestAverage)
            .with_noise(Noise::new(18.0, 2e9, 10e6, 7.0).unwrap());
        let net = Network::builder()
            .k(k)
            .heights(HeightLaw::Uniform { min: lo, max: hi })
            .disk(radius)
            .density_per_km2(density)
            .channel(ch)
            .build()
            .unwrap();
        let ana = net.coverage_probability(Analysis::Exact, &lin).unwrap();
        let cfg = RunConfig::new(
            net.clone(),
            vec![Scheme::Proposed],
            th_db.to_vec(),
            drops,
            900 + i as u64,
        )
        .unwrap();
        let est = &run(&cfg, &|_, _| {}).unwrap()[0];
        for (c, &a) in est.coverage().unwrap().iter().zip(&ana) {
            let sigma = (a * (1.0 - a) / drops as f64)
                .sqrt()
                .max(1.0 / drops as f64);
            let z = (c.p - a) / sigma;
            eprintln!(
                "case {i} ({env}, k = {k}, U({lo}, {hi})): {} dB: sim {:.4} analysis {:.4} z = {z:.2}",
                c.threshold_db, c.p, a
            );
            if z.abs() > 4.0 {
                fails.push((i, c.threshold_db, c.p, a));
            }
        }
    }
    assert!(fails.is_empty(), "{fails:?}");
}

/// The noise-limited, strongest-association, fixed-height high-rise-urban case (the reported
/// disagreement's kind; `tests/examples/channel_discrepancy.rs` runs it at 3.4·10⁷ drops).
fn noise_limited_strongest(k: usize, tx_dbm: f64) -> Network {
    Network::builder()
        .k(k)
        .heights(HeightLaw::Fixed(100.0))
        .density_per_km2(1.0)
        .disk(2000.0)
        .channel(
            Channel::environment(Environment::HighRiseUrban)
                .with_noise(Noise::new(tx_dbm, 2e9, 10e6, 7.0).unwrap())
                .with_association(Association::StrongestAverage),
        )
        .build()
        .unwrap()
}

/// Main answered these with typed errors — the k-th strongest's state law at the edge of the
/// gap between the LoS and NLoS gain ranges (20 dBm), and a Richardson estimate of 1.5e-4
/// (35 dBm: the noise jump of F_I(T²/γ − σ²) counted at lattice points made the lattice sum
/// first order) — and where it answered such cases it could be 3.3e-4 off. Now they answer,
/// within 4σ of 10⁶ simulated drops (at 3.4·10⁷ drops: within 3.2σ, |Δ| ≤ 1.8e-4).
#[test]
fn noise_limited_strongest_association_at_a_fixed_height_matches_simulation() {
    let th_db = [-5.0, 0.0, 5.0, 10.0];
    let lin: Vec<f64> = th_db.iter().map(|&t| db(t)).collect();
    let drops = 1_000_000;
    for (k, p) in [(1, 20.0), (1, 35.0)] {
        let net = noise_limited_strongest(k, p);
        let ev = net.best_evaluator().unwrap();
        assert_eq!(ev.analysis(), Analysis::Exact);
        let ana = ev.coverage(&lin).unwrap();
        let cfg = RunConfig::new(net, vec![Scheme::Proposed], th_db.to_vec(), drops, 26).unwrap();
        let est = run(&cfg, &|_, _| {}).unwrap();
        for (c, &a) in est[0].coverage().unwrap().iter().zip(&ana) {
            let sigma = (a * (1.0 - a) / drops as f64).sqrt();
            let z = (c.p - a) / sigma;
            assert!(
                z.abs() < 4.0,
                "k = {k}, {p} dBm, {} dB: analysis {a}, simulation {} (z = {z:.2})",
                c.threshold_db,
                c.p
            );
        }
    }
}

/// The exact route's domain is one for every channel: k ≤ 16 is checked for a non-default
/// channel too (main's evaluator returned early for every non-default channel and ran the
/// channel route at any k).
#[test]
fn the_exact_domain_is_checked_for_every_channel() {
    let net = Network::builder()
        .k(17)
        .channel(Channel::environment(Environment::Urban))
        .build()
        .unwrap();
    let e = net.evaluator(Analysis::Exact).unwrap_err().to_string();
    assert!(e.contains("k = 17") && e.contains("16"), "{e}");
    assert!(net.best_evaluator().is_err());
}

/// The rate's definition, one rule: without noise P(N ≤ k) > 1e-6 is refused (SIR = ∞ in
/// drops without interferer), with noise the SINR is finite and the rate answers.
#[test]
fn the_rate_is_defined_under_noise_whatever_the_interference_free_probability() {
    let build = |noise: bool| {
        let mut ch = Channel::environment(Environment::Suburban);
        if noise {
            ch = ch.with_noise(Noise::new(10.0, 2e9, 10e6, 7.0).unwrap());
        }
        Network::builder()
            .k(1)
            .density_per_km2(1.0)
            .disk(800.0)
            .heights(HeightLaw::Fixed(80.0))
            .channel(ch)
            .build()
            .unwrap()
    };
    let sir = build(false);
    assert!(sir.at_most_probability(1) > 1e-6);
    let e = sir
        .evaluator(Analysis::Exact)
        .unwrap()
        .ergodic_rate()
        .unwrap_err();
    assert!(e.to_string().contains("P(N <= k)"), "{e}");
    let sinr = build(true);
    let rate = sinr
        .evaluator(Analysis::Exact)
        .unwrap()
        .ergodic_rate()
        .unwrap();
    assert!(rate.is_finite() && rate > 0.0, "{rate}");
}
