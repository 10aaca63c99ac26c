//! The simulated meta distribution against Haenggi's closed form (k = 1, Rayleigh, heights 0,
//! a disk large enough that the missing interference is bounded below the tolerance), M_1
//! against the drawn coverage of the same drops, determinism and bad input.

use super::*;
use stochgeo::{Channel, Environment, HeightLaw, Network, Noise};

/// ₂F₁(b, −δ; 1 − δ; −θ) by Pfaff's transformation (1 + θ)^{−b}·₂F₁(b, 1; 1 − δ; θ/(1 + θ)):
/// its Gauss series converges for every θ > 0 (an evaluation independent of the library).
fn hyp2f1_haenggi(b: f64, delta: f64, theta: f64) -> f64 {
    let w = theta / (1.0 + theta);
    let (mut term, mut sum) = (1.0, 1.0);
    for n in 0..100_000 {
        let nf = f64::from(n);
        term *= (b + nf) / (1.0 - delta + nf) * w;
        sum += term;
        if term.abs() < 1e-17 * sum.abs() && n > 10 {
            break;
        }
    }
    sum * (-b * theta.ln_1p()).exp()
}

/// Haenggi (2016), Theorem 2: M_b = 1/₂F₁(b, −δ; 1 − δ; −θ), δ = 2/α (the plane).
fn haenggi(b: f64, alpha: f64, theta: f64) -> f64 {
    1.0 / hyp2f1_haenggi(b, 2.0 / alpha, theta)
}

/// Haenggi's model on a disk of `u` mean UAVs.
fn haenggi_network(alpha: f64, u: f64) -> Network {
    let net = Network::builder()
        .k(1)
        .nakagami(1.0, 1.0)
        .alpha(alpha)
        .heights(HeightLaw::Fixed(0.0))
        .build()
        .unwrap();
    let radius = (u / net.lambda_pi()).sqrt();
    net.to_builder().disk(radius).build().unwrap()
}

fn meta_run(
    net: Network,
    schemes: Vec<Scheme>,
    th: Vec<f64>,
    drops: u64,
    seed: u64,
) -> Vec<MetaEstimate> {
    let run = RunConfig::new(net, schemes, th, drops, seed).unwrap();
    let cfg = MetaConfig::new(run, vec![0.0, 0.5, 0.9]).unwrap();
    run_meta(&cfg, &|_, _| {}).unwrap()
}

/// Simulation against Haenggi's closed form within 4σ plus the disk's bias bound, at 11
/// (α, θ, b) triples (b = 1..4 and the mean local delay b = −1). The disk holds U = 2000
/// mean UAVs: the interferers beyond it, missing from every drop, raise ln P_s by at most
/// θ·u₁^{α/2}∫_U^∞ u^{−α/2} du, whose mean is θ·Γ(1 + α/2)·U^{1−α/2}/(α/2 − 1) (2θ/U at
/// α = 4), so M_b by at most b times that, relatively. Where the mean local delay is infinite
/// (α = 4, θ ≥ (1 − δ)/δ = 1) the estimate is flagged unreliable.
#[test]
fn simulation_reproduces_haenggis_closed_form() {
    let u = 2000.0;
    let drops = 20_000;
    for (alpha, th_db, orders) in [
        (4.0, vec![-3.0, 0.0, 3.0], vec![1, 2, 3, 4]),
        (5.0, vec![-3.0, 2.0], vec![1, 3, -1]),
    ] {
        let est = meta_run(
            haenggi_network(alpha, u),
            vec![Scheme::Proposed],
            th_db.clone(),
            drops,
            7,
        );
        let m = est[0].moments().unwrap();
        assert!(est[0].worst_drop_error() < 1e-12, "closed form per drop");
        let a2 = alpha / 2.0;
        let bias_ln = stochgeo::numerics::ln_gamma(1.0 + a2).exp() * u.powf(1.0 - a2) / (a2 - 1.0);
        for (i, &db) in th_db.iter().enumerate() {
            let theta = 10f64.powf(db / 10.0);
            for &b in &orders {
                let got = m.iter().find(|x| x.threshold_db == db && x.b == b).unwrap();
                if b == -1 && theta >= 1.5 {
                    continue; // α = 5: (1 − δ)/δ = 1.5, infinite beyond
                }
                let want = haenggi(f64::from(b), alpha, theta);
                let bias = want * f64::from(b.abs()) * theta * bias_ln;
                let sigma = got.ci95 / crate::stats::Z95;
                assert!(got.reliable, "α = {alpha}, θ = {db} dB, b = {b}: flagged");
                assert!(
                    (got.value - want).abs() < 4.0 * sigma + bias,
                    "α = {alpha}, θ = {db} dB, b = {b}: {} ± {} vs Haenggi {want} (bias ≤ {bias:e})",
                    got.value,
                    got.ci95
                );
                eprintln!(
                    "α = {alpha}, θ = {db} dB, b = {b}: z = {:.2}",
                    (got.value - want) / sigma
                );
            }
            let _ = i;
        }
    }
    // α = 4, θ = 3 dB > (1 − δ)/δ = 1: the mean local delay is infinite, and said to be.
    let est = meta_run(
        haenggi_network(4.0, u),
        vec![Scheme::Proposed],
        vec![3.0],
        drops,
        8,
    );
    let delay = est[0]
        .moments()
        .unwrap()
        .into_iter()
        .find(|x| x.b == -1)
        .unwrap();
    assert!(!delay.reliable, "{delay:?}");
}

/// M_1 (the per-drop fading average) against the coverage drawn on the same drops: their
/// paired difference within 4σ of 0 for every scheme the meta distribution supports, at the
/// paper's channel (k = 4, m = 2: the lattice route) and an Al-Hourani environment with noise
/// and two antennas; and every F̄ point within [0, 1], decreasing in x.
#[test]
fn first_moment_is_the_drawn_coverage_of_the_same_drops() {
    let paper = Network::builder().disk(600.0).build().unwrap();
    let urban = Network::builder()
        .disk(600.0)
        .k(2)
        .channel(
            Channel::environment(Environment::Urban)
                .with_antennas(2)
                .with_noise(Noise::new(20.0, 2e9, 1e6, 7.0).unwrap()),
        )
        .build()
        .unwrap();
    for net in [paper, urban] {
        let schemes = vec![
            Scheme::Proposed,
            Scheme::WithoutComp,
            Scheme::Nearest3d { n: 2 },
            Scheme::DelaunayTriangle,
        ];
        let est = meta_run(net, schemes, vec![-5.0, 0.0, 5.0], 3000, 3);
        for e in &est {
            // The per-drop estimate bounds the fine lattice's error (≤ GRID_TOLERANCE); the
            // extrapolated value is within ~3e-7 of 16× finer lattices (stochgeo's tests).
            assert!(
                e.worst_drop_error() <= stochgeo::meta::GRID_TOLERANCE + 1e-8,
                "{}: {}",
                e.name(),
                e.worst_drop_error()
            );
            for (j, (d, ci)) in e.coverage_gap().unwrap().into_iter().enumerate() {
                let sigma = ci / crate::stats::Z95;
                assert!(
                    d.abs() < 4.0 * sigma + 1e-12,
                    "{} at threshold {j}: {d} ± {ci}",
                    e.name()
                );
            }
            for c in e.distribution().unwrap() {
                assert!(c.points.windows(2).all(|w| w[0].p >= w[1].p));
                assert!(c.points.iter().all(|p| (0.0..=1.0).contains(&p.p)));
            }
        }
    }
}

/// Same seed ⇒ the same bytes on one and on two threads.
#[test]
fn results_do_not_depend_on_the_thread_count() {
    let net = Network::builder().disk(400.0).k(2).build().unwrap();
    let run = RunConfig::new(net, vec![Scheme::Proposed], vec![0.0], 2 * CHUNK + 10, 4).unwrap();
    let cfg = MetaConfig::new(run, vec![0.5]).unwrap();
    let out: Vec<String> = [1, 2]
        .iter()
        .map(|&t| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .unwrap();
            let e = pool.install(|| run_meta(&cfg, &|_, _| {})).unwrap();
            serde_json::to_string(&e).unwrap()
        })
        .collect();
    assert_eq!(out[0], out[1]);
}

/// Reliabilities outside [0, 1] and the conventional scheme are typed errors naming them.
#[test]
fn bad_input_is_a_typed_error() {
    let net = Network::builder().disk(400.0).build().unwrap();
    let run = RunConfig::new(net.clone(), vec![Scheme::Proposed], vec![0.0], 10, 1).unwrap();
    for bad in [vec![1.5], vec![-0.1], vec![f64::NAN], vec![]] {
        let e = MetaConfig::new(run.clone(), bad).unwrap_err().to_string();
        assert!(e.contains("reliabilit"), "{e}");
    }
    let conv = RunConfig::new(net, vec![Scheme::Conventional { n: 2 }], vec![0.0], 10, 1).unwrap();
    let e = MetaConfig::new(conv, vec![0.5]).unwrap_err();
    assert!(matches!(e, Error::Unsupported(_)), "{e}");
    assert!(e.to_string().contains("conventional"), "{e}");
}

/// Options whose fading laws the per-drop success probability does not average are refused
/// by name; shadowing (a property of the drop, in its path gains) is not.
#[test]
fn link_options_outside_the_per_drop_law_are_refused_by_name() {
    use stochgeo::{Combining, InterfererGain};
    let meta = |ch: Channel| {
        let net = Network::builder()
            .k(2)
            .channel(ch)
            .disk(1000.0)
            .build()
            .unwrap();
        let run = RunConfig::new(net, vec![Scheme::Proposed], vec![0.0], 64, 1).unwrap();
        MetaConfig::new(run, vec![0.5])
    };
    let urban = Channel::environment(Environment::Urban).with_antennas(2);
    for (ch, word) in [
        (
            urban.clone().with_combining(Combining::NonCoherent),
            "non-coherent",
        ),
        (
            urban
                .clone()
                .with_interferer_gain(InterfererGain::Projection),
            "projection",
        ),
    ] {
        match meta(ch) {
            Err(Error::Unsupported(msg)) => assert!(msg.contains(word), "{msg}"),
            other => panic!("{word}: expected Unsupported, got {:?}", other.map(|_| ())),
        }
    }
    assert!(meta(urban).is_ok());
}
