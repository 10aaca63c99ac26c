//! The channel options the exact analysis knows through an equivalent network — a handset
//! above ground, the 3GPP TR 36.777 aerial scenarios at a fixed height — against the
//! simulation, which draws them directly (geometry to the handset, height-dependent 3GPP
//! path losses); and the options it refuses (shadowing, non-coherent CoMP, MRT projection
//! gains with N > 1 and m ≠ 1, a 3GPP loss that changes branch on the disk), which the
//! simulation answers and the analysis names in a typed error.
#![allow(missing_docs)]

use uavcomp::montecarlo::{RunConfig, Scheme, run};
use uavcomp::stochgeo::{
    AerialScenario, Analysis, Channel, Combining, Environment, Error, HeightLaw, InterfererGain,
    Network, Noise, Shadowing,
};

const TH_DB: [f64; 4] = [-5.0, 0.0, 5.0, 10.0];
const DROPS: u64 = 50_000;

fn noise(p_dbm: f64) -> Noise {
    Noise::new(p_dbm, 2e9, 10e6, 7.0).unwrap()
}

fn net(ch: Channel, heights: HeightLaw, k: usize, radius: f64) -> Network {
    Network::builder()
        .channel(ch)
        .heights(heights)
        .k(k)
        .disk(radius)
        .build()
        .unwrap()
}

/// The simulated coverage at [`TH_DB`] (seed `seed`).
fn simulate(net: &Network, seed: u64) -> Vec<f64> {
    let cfg = RunConfig::new(
        net.clone(),
        vec![Scheme::Proposed],
        TH_DB.to_vec(),
        DROPS,
        seed,
    )
    .unwrap();
    run(&cfg, &|_, _| {}).unwrap()[0]
        .coverage()
        .unwrap()
        .iter()
        .map(|c| c.p)
        .collect()
}

/// max |z| of the simulation against the analysis, σ from the analysis' p (floor 1/drops).
fn worst_z(label: &str, sim: &[f64], ana: &[f64]) -> f64 {
    let mut worst = 0.0f64;
    for ((t, s), a) in TH_DB.iter().zip(sim).zip(ana) {
        let sigma = (a * (1.0 - a) / DROPS as f64)
            .sqrt()
            .max(1.0 / DROPS as f64);
        let z = (s - a) / sigma;
        eprintln!("{label}: {t} dB: sim {s:.4} analysis {a:.4} z = {z:.2}");
        worst = worst.max(z.abs());
    }
    worst
}

/// The handset height (1.5 m and the 3GPP BS-side 10 m) and the 3GPP UMa-AV / UMi-AV scenarios
/// at fixed heights (P_LoS < 1 and = 1), with and without noise, k = 1…3, against the
/// simulation within 4σ; RMa-AV, whose NLoS loss changes branch, refused.
#[test]
fn handset_height_and_fixed_height_3gpp_match_the_simulation() {
    let cases = [
        (
            "urban, handset 1.5 m, SINR",
            net(
                Channel::environment(Environment::Urban)
                    .with_noise(noise(15.0))
                    .with_handset_height(1.5),
                HeightLaw::Uniform {
                    min: 20.0,
                    max: 300.0,
                },
                3,
                1000.0,
            ),
        ),
        (
            "paper channel, handset 1.5 m",
            net(
                Channel::paper().with_handset_height(1.5),
                HeightLaw::Uniform {
                    min: 5.0,
                    max: 120.0,
                },
                2,
                1500.0,
            ),
        ),
        (
            "UMa-AV 100 m, handset 1.5 m, SINR",
            net(
                Channel::aerial(AerialScenario::UmaAv)
                    .with_noise(noise(10.0))
                    .with_handset_height(1.5),
                HeightLaw::Fixed(100.0),
                2,
                1500.0,
            ),
        ),
        (
            "UMa-AV 40 m (P_LoS < 1), SIR",
            net(
                Channel::aerial(AerialScenario::UmaAv),
                HeightLaw::Fixed(40.0),
                1,
                1500.0,
            ),
        ),
        (
            "UMi-AV 60 m, handset 10 m, SINR",
            net(
                Channel::aerial(AerialScenario::UmiAv)
                    .with_noise(noise(5.0))
                    .with_handset_height(10.0),
                HeightLaw::Fixed(60.0),
                3,
                1000.0,
            ),
        ),
        (
            "UMa-AV 150 m (P_LoS = 1), handset 1.5 m, SIR",
            net(
                Channel::aerial(AerialScenario::UmaAv).with_handset_height(1.5),
                HeightLaw::Fixed(150.0),
                2,
                800.0,
            ),
        ),
    ];
    let lin: Vec<f64> = TH_DB.iter().map(|t| 10f64.powf(t / 10.0)).collect();
    for (i, (label, n)) in cases.iter().enumerate() {
        let ana = n.coverage_probability(Analysis::Exact, &lin).unwrap();
        let sim = simulate(n, 500 + i as u64);
        let z = worst_z(label, &sim, &ana);
        assert!(z < 4.0, "{label}: worst z = {z}");
    }
    // RMa-AV's NLoS loss is the larger of its LoS law and an NLoS power law, which cross at
    // d ≈ 105 m for h = 30 m (21.24·L = −12 + 27.17·L, L = log₁₀d = 2.02): not one power law
    // on the disk, so the route refuses; the simulation answers.
    let rma = net(
        Channel::aerial(AerialScenario::RmaAv),
        HeightLaw::Fixed(30.0),
        2,
        1500.0,
    );
    match rma.coverage_probability(Analysis::Exact, &lin) {
        Err(Error::Unsupported { reason, .. }) => assert!(reason.contains("changes branch")),
        other => panic!("RMa-AV 30 m: expected Unsupported, got {other:?}"),
    }
    let sim = simulate(&rma, 506);
    assert!(sim.iter().all(|p| (0.0..=1.0).contains(p)), "{sim:?}");
}

/// Shadowing, non-coherent CoMP and MRT projection gains (N = 8, m = 2): the analysis refuses
/// each with a typed error naming the option; the simulation answers. Shadowing (elevation σ
/// of 4–9 dB) and non-coherent combining (the CoMP set's amplitudes no longer add) move the
/// coverage by more than 4σ of the difference of two independent estimates; the projection's
/// move (≈ 0.01 here) is below this run's resolution, and its law is tested directly by the
/// engine's KS tests.
#[test]
fn options_the_analysis_does_not_know_are_simulated_and_refused() {
    let base = Channel::environment(Environment::Urban)
        .with_noise(noise(15.0))
        .with_antennas(8);
    let heights = HeightLaw::Uniform {
        min: 50.0,
        max: 300.0,
    };
    let plain = net(base.clone(), heights.clone(), 3, 1000.0);
    let plain_sim = simulate(&plain, 7);
    let (los, nlos) = Environment::Urban.shadowing_at(2e9).unwrap();
    for (option, ch, moves) in [
        (
            "shadowing",
            base.clone()
                .with_shadowing(Shadowing::Elevation { los, nlos }),
            true,
        ),
        (
            "non-coherent",
            base.clone().with_combining(Combining::NonCoherent),
            true,
        ),
        (
            "projection",
            base.clone()
                .with_interferer_gain(InterfererGain::Projection),
            false,
        ),
    ] {
        let n = net(ch, heights.clone(), 3, 1000.0);
        match n.evaluator(Analysis::Exact) {
            Err(Error::Unsupported { route, reason }) => {
                assert_eq!(route, "exact");
                assert!(reason.contains(option), "{reason}");
            }
            other => panic!("{option}: expected Unsupported, got {other:?}"),
        }
        assert!(n.best_evaluator().is_err());
        let sim = simulate(&n, 8);
        eprintln!("{option}: coverage {sim:?} against {plain_sim:?}");
        assert!(
            sim.iter().all(|p| (0.0..=1.0).contains(p)),
            "{option}: {sim:?}"
        );
        if moves {
            let z = sim
                .iter()
                .zip(&plain_sim)
                .map(|(a, b)| {
                    let var = (a * (1.0 - a) + b * (1.0 - b)) / DROPS as f64;
                    (a - b).abs() / var.sqrt().max(1.0 / DROPS as f64)
                })
                .fold(0.0, f64::max);
            assert!(z > 4.0, "{option} moved the coverage by only {z:.2}σ");
        }
    }
}
