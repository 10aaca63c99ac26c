//! The interferer field over time against the analysis: with the disk following the user the
//! field is the network's own law at every time (re-selection is the snapshot: the exact
//! analysis), and at long times the tracked swarm sees interferers from r = 0 (the void-free
//! network, by an independent quadrature). The speed limit holds on every serving trajectory.
#![allow(missing_docs)]

use montecarlo::stats::Mean;
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use stochgeo::numerics::integrate;
use stochgeo::{Analysis, HeightLaw, Network};
use uavcomp_serving::{
    Field, Interferers, Motion, ServingConfig, Strategy, run_variants, simulate_drop,
};

/// Re-selection picks the k nearest UAVs the user sees at every output time: with a disk that
/// follows the user the field is a PPP on the disk around it at every time (hovering, or
/// displaced by independent walks), so its time-averaged coverage is the exact analysis of the
/// static network within 4σ — here for a user at 30 m/s that leaves the 1 km disk of its
/// start. On the start's disk the same user ends outside it with interferers on one side only:
/// the paired difference (start disk − following disk) of re-selection's coverage is positive
/// beyond 4σ, the edge effect the following disk removes.
#[test]
fn a_following_disk_keeps_the_snapshot_law_at_every_time() {
    let net = Network::builder().disk(1000.0).build().unwrap();
    let th_db = [-5.0, 0.0, 5.0];
    let lin: Vec<f64> = th_db.iter().map(|d| 10f64.powf(d / 10.0)).collect();
    let exact = net.coverage_probability(Analysis::Exact, &lin).unwrap();
    for (i, inter) in [
        Interferers::Hover,
        Interferers::RandomWaypoint {
            speed: 10.0,
            radius: 200.0,
        },
    ]
    .into_iter()
    .enumerate()
    {
        let follow = ServingConfig::builder(net.clone())
            .motion(Motion::Straight { speed: 30.0 })
            .horizon(40.0)
            .output_interval(4.0)
            .interferers(inter)
            .thresholds_db(th_db.to_vec())
            .build()
            .unwrap();
        let start = follow.to_builder().field(Field::StartDisk).build().unwrap();
        let v = run_variants(&[follow, start], 2000, 70 + i as u64, &|_, _| {}).unwrap();
        let got = v.estimates[0]
            .time_averaged_coverage(Strategy::Reselect)
            .unwrap();
        for ((p, ci), a) in got.iter().zip(&exact) {
            assert!(
                (p - a).abs() < 4.0 * ci / 1.96 + 1e-12,
                "{inter:?}: following disk {p} ± {ci} vs exact {a}"
            );
        }
        let (d, ci) = v.coverage_difference(1, Strategy::Reselect).unwrap()[1];
        assert!(
            d > 4.0 * ci / 1.96,
            "{inter:?}: start − following disk {d} ± {ci}"
        );
    }
}

/// P(SIR > γ) of the void-free network — the serving UAV at the nearest-neighbour distance of
/// a PPP of density λ on the disk of radius R, the interferers an independent PPP of density
/// λ on the disk of radius R around the user, from r = 0 — for k = 1, Rayleigh fading and a
/// fixed height h: E_{r₁}[L_I(γ d₁^α)] with the Laplace functional
/// L_I(s) = exp(−2πλ ∫₀^R (1 − 1/(1 + s(ρ² + h²)^{−α/2})) ρ dρ), both by adaptive quadrature.
fn void_free_coverage(lambda: f64, r: f64, h: f64, alpha: f64, gamma: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    let laplace = |s: f64| {
        let inner = integrate(
            "void-free interference",
            |p: f64| (1.0 - 1.0 / (1.0 + s * (p * p + h * h).powf(-alpha / 2.0))) * p,
            0.0,
            r,
            1e-11,
            1e-15,
        )
        .unwrap();
        (-tau * lambda * inner).exp()
    };
    integrate(
        "void-free coverage",
        |x: f64| {
            let density = tau * lambda * x * (-lambda * std::f64::consts::PI * x * x).exp();
            density * laplace(gamma * (x * x + h * h).powf(alpha / 2.0))
        },
        0.0,
        r,
        1e-10,
        1e-14,
    )
    .unwrap()
}

/// At t = 0 the serving UAV is the nearest and the interferers lie beyond it (the exact
/// analysis); the tracked swarm keeps that distance while the user flies away from the void its
/// start left, so after 30 s at 10 m/s (≥ 300 m from the start, the void ≈ 56 m wide) its
/// coverage is the void-free network's (within 4σ), well below the analysis with the void.
#[test]
fn tracking_tends_to_the_void_free_network() {
    let (lambda, r, h, alpha) = (100e-6, 600.0, 100.0, 2.8);
    let net = Network::builder()
        .density_per_m2(lambda)
        .disk(r)
        .k(1)
        .nakagami(1.0, 1.0)
        .heights(HeightLaw::Fixed(h))
        .build()
        .unwrap();
    let th_db = [-10.0, -5.0];
    let lin: Vec<f64> = th_db.iter().map(|d| 10f64.powf(d / 10.0)).collect();
    let with_void = net.coverage_probability(Analysis::Exact, &lin).unwrap();
    let free: Vec<f64> = lin
        .iter()
        .map(|&g| void_free_coverage(lambda, r, h, alpha, g))
        .collect();
    let cfg = ServingConfig::builder(net)
        .motion(Motion::Straight { speed: 10.0 })
        .horizon(60.0)
        .output_interval(2.0)
        .thresholds_db(th_db.to_vec())
        .build()
        .unwrap();
    let late = cfg.times().iter().position(|&t| t >= 30.0).unwrap();
    let (mut at0, mut after) = (vec![Mean::default(); 2], vec![Mean::default(); 2]);
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for _ in 0..3000 {
        let d = simulate_drop(&cfg, 0, &mut rng).unwrap();
        let x = &d.sir[Strategy::Track as usize];
        for (i, &g) in lin.iter().enumerate() {
            let tail = &x[late..];
            after[i].add(tail.iter().filter(|&&v| v > g).count() as f64 / tail.len() as f64);
            at0[i].add(f64::from(u8::from(x[0] > g)));
        }
    }
    for i in 0..2 {
        let (p0, c0) = at0[i].estimate("t = 0").unwrap();
        let (p, c) = after[i].estimate("late").unwrap();
        assert!(
            (p0 - with_void[i]).abs() < 4.0 * c0 / 1.96,
            "t = 0: {p0} vs {}",
            with_void[i]
        );
        assert!(
            (p - free[i]).abs() < 4.0 * c / 1.96,
            "late: {p} ± {c} vs void-free {}",
            free[i]
        );
        assert!(
            with_void[i] - p > 4.0 * c / 1.96,
            "the void matters: {} vs {p}",
            with_void[i]
        );
    }
}

/// No serving swarm flies faster than its speed limit at any integrator step, impulses
/// included, over randomized scenarios: users up to twice the limit, every motion, τ from
/// 5 ms to 0.2 s, k from 1 to 6.
#[test]
fn the_speed_limit_holds_on_every_serving_trajectory() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    for case in 0..24 {
        let speed = 40.0 * rng.random::<f64>();
        let motion = match case % 3 {
            0 => Motion::Straight { speed },
            1 => Motion::Zigzag { speed },
            _ => Motion::RandomWaypoint {
                speed,
                radius: 300.0,
            },
        };
        let k = 1 + case % 6;
        let tau = 0.005 * 40f64.powf(rng.random::<f64>());
        let net = Network::builder().k(k).build().unwrap();
        let cfg = ServingConfig::builder(net)
            .motion(motion)
            .horizon(6.0)
            .output_interval(0.5)
            .tau(tau)
            .build()
            .unwrap();
        let mut r = ChaCha8Rng::seed_from_u64(case as u64);
        for _ in 0..4 {
            let d = simulate_drop(&cfg, 0, &mut r).unwrap();
            assert!(
                d.max_speed <= 20.0 * (1.0 + 1e-12),
                "case {case}: {motion:?}, τ = {tau}: {} m/s",
                d.max_speed
            );
        }
    }
}
