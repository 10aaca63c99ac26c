//! The tracking swarm serving a moving user: against the analysis, closed forms, a direct
//! recomputation, and the determinism contract.
#![allow(missing_docs)]

use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rand_distr::{Distribution, Gamma};
use uavcomp::scenarios::Error;
use uavcomp::serving::{Motion, ServingConfig, Strategy, run, simulate_drop};
use uavcomp::stochgeo::{Analysis, Network, Region};

fn static_cfg(k: usize, tau: f64) -> ServingConfig {
    let net = Network::builder().k(k).build().unwrap();
    ServingConfig::builder(net)
        .motion(Motion::Static)
        .horizon(2.0)
        .output_interval(0.5)
        .coherence(0.5)
        .tau(tau)
        .thresholds_db(vec![-5.0, 0.0, 5.0])
        .build()
        .unwrap()
}

/// Issue 13's acceptance test: with a static user and δ = τ → 0 the tracked swarm's
/// time-averaged coverage is the static CoMP coverage of the exact analysis for the same k,
/// within 4σ of a fixed-seed run; the three strategies coincide on every drop.
#[test]
fn static_user_small_tau_matches_the_exact_analysis() {
    for (k, seed) in [(4usize, 11u64), (2, 12)] {
        let cfg = static_cfg(k, 0.002);
        let est = run(&cfg, 3000, seed, &|_, _| {}).unwrap();
        let lin: Vec<f64> = cfg
            .thresholds_db()
            .iter()
            .map(|d| 10f64.powf(d / 10.0))
            .collect();
        let exact = cfg
            .network()
            .coverage_probability(Analysis::Exact, &lin)
            .unwrap();
        let track = est.time_averaged_coverage(Strategy::Track);
        for ((p, ci), a) in track.iter().zip(&exact) {
            let sigma = ci / 1.96;
            assert!(sigma > 0.0 && sigma < 0.01, "k = {k}: σ = {sigma}");
            assert!(
                (p - a).abs() < 4.0 * sigma,
                "k = {k}: simulation {p} ± {ci} vs exact {a}"
            );
        }
        assert_eq!(est.time_averaged_coverage(Strategy::Hover), track);
        assert_eq!(est.time_averaged_coverage(Strategy::Reselect), track);
        assert_eq!(est.impulses_per_drop(Strategy::Track), 0.0);
        assert_eq!(est.handovers_per_drop(Strategy::Reselect), 0.0);
        assert_eq!(est.short_drops, 0);
    }
}

/// The SIR of the first output time recomputed directly from the same stream: the marked PPP
/// from `sample_disk`, the k nearest, fading drawn UAV by UAV (amplitude, then interference
/// gain), S = (Σ d^{−α/2}‖h‖)², I over the complement.
#[test]
fn first_sir_matches_a_direct_recomputation() {
    let cfg = static_cfg(3, 0.02);
    let net = cfg.network().clone();
    for seed in 0..5u64 {
        let out = simulate_drop(&cfg, 0, &mut ChaCha8Rng::seed_from_u64(seed)).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut uavs = uavcomp::stochgeo::sampling::sample_disk(&net, &mut rng).unwrap();
        uavs.sort_by(|a, b| a.horizontal_distance().total_cmp(&b.horizontal_distance()));
        let g = Gamma::new(2.0, 0.5).unwrap();
        let (mut t, mut i) = (0.0, 0.0);
        for (n, u) in uavs.iter().enumerate() {
            let amp: f64 = g.sample(&mut rng);
            let gain: f64 = g.sample(&mut rng);
            let d = u.distance();
            if n < 3 {
                t += d.powf(-1.4) * amp.sqrt();
            } else {
                i += d.powf(-2.8) * gain;
            }
        }
        let want = t * t / i;
        for s in 0..3 {
            let got = out.sir[s][0];
            assert!(
                ((got - want) / want).abs() < 1e-12,
                "seed {seed}: {got} vs {want}"
            );
        }
    }
}

/// Short drops follow the project's convention: fewer than k UAVs is an outage at every time
/// for every strategy; their fraction is P(N < k) for N ~ Poisson(λπR²); the rate is withheld
/// because P(N ≤ k) > 1e-6.
#[test]
fn short_drops_are_outages_at_the_poisson_rate() {
    let net = Network::builder()
        .density_per_km2(16.0)
        .disk(250.0)
        .k(4)
        .build()
        .unwrap();
    let cfg = ServingConfig::builder(net.clone())
        .motion(Motion::Straight { speed: 5.0 })
        .horizon(1.0)
        .output_interval(0.5)
        .build()
        .unwrap();
    let drops = 4000;
    let est = run(&cfg, drops, 5, &|_, _| {}).unwrap();
    let p_short = net.at_most_probability(3);
    let frac = est.short_drops as f64 / drops as f64;
    let sigma = (p_short * (1.0 - p_short) / drops as f64).sqrt();
    assert!((frac - p_short).abs() < 4.0 * sigma, "{frac} vs {p_short}");
    for s in Strategy::ALL {
        assert!(est.time_averaged_rate(s).is_none());
        let (p, _) = est.time_averaged_coverage(s)[0];
        assert!(p <= 1.0 - frac + 1e-12, "{s:?}: {p} > 1 − {frac}");
    }
}

/// Same seed ⇒ identical bytes for any thread count (chunk c always uses stream c; merges in
/// chunk order).
#[test]
fn results_are_identical_for_any_thread_count() {
    let net = Network::builder().k(3).build().unwrap();
    let cfg = ServingConfig::builder(net)
        .motion(Motion::RandomWaypoint {
            speed: 15.0,
            radius: 300.0,
        })
        .horizon(4.0)
        .output_interval(0.5)
        .build()
        .unwrap();
    let go = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let e = pool.install(|| run(&cfg, 45, 9, &|_, _| {}).unwrap());
        serde_json::to_string(&e).unwrap()
    };
    let one = go(1);
    assert_eq!(one, go(3));
    assert_eq!(one, go(2));
    assert!(one.contains("\"drops\":45"));
}

/// With a moving user the tracking keeps the swarm's geometry: on common random numbers its
/// time-averaged coverage beats the hovering swarm's, and re-selection hands over.
#[test]
fn tracking_beats_hovering_for_a_moving_user() {
    let net = Network::builder().build().unwrap();
    let cfg = ServingConfig::builder(net)
        .motion(Motion::Straight { speed: 20.0 })
        .horizon(20.0)
        .output_interval(1.0)
        .coherence(1.0)
        .thresholds_db(vec![0.0])
        .build()
        .unwrap();
    let est = run(&cfg, 200, 21, &|_, _| {}).unwrap();
    let (track, ct) = est.time_averaged_coverage(Strategy::Track)[0];
    let (hover, ch) = est.time_averaged_coverage(Strategy::Hover)[0];
    assert!(
        track - hover > 2.0 * (ct + ch),
        "track {track} ± {ct}, hover {hover} ± {ch}"
    );
    assert!(est.handovers_per_drop(Strategy::Reselect) > 1.0);
    assert!(est.impulses_per_drop(Strategy::Track) > 100.0);
    assert!(est.effort_per_drop(Strategy::Track) > 0.0);
    assert_eq!(est.effort_per_drop(Strategy::Hover), 0.0);
}

#[test]
fn bad_input_is_a_typed_error_naming_the_parameter() {
    let named = |r: Result<ServingConfig, Error>, want: &str| match r {
        Err(
            Error::InvalidParameter { name, .. }
            | Error::Control(uavcomp::control::Error::InvalidParameter { name, .. }),
        ) => {
            assert!(name.contains(want), "{name} should name {want}");
        }
        other => panic!("expected an error naming {want}, got {other:?}"),
    };
    let b = || ServingConfig::builder(Network::builder().build().unwrap());
    let plane = Network::builder().region(Region::Plane).build().unwrap();
    named(ServingConfig::builder(plane).build(), "region");
    named(
        b().motion(Motion::Straight { speed: 200.0 }).build(),
        "speed",
    );
    named(
        b().motion(Motion::Zigzag { speed: f64::NAN }).build(),
        "speed",
    );
    named(
        b().motion(Motion::RandomWaypoint {
            speed: 1.0,
            radius: 0.0,
        })
        .build(),
        "radius",
    );
    named(b().horizon(1.25).output_interval(0.5).build(), "horizon");
    named(b().horizon(f64::INFINITY).build(), "horizon");
    named(b().output_interval(0.0).build(), "output interval");
    named(b().coherence(-1.0).build(), "coherence");
    named(b().tau(0.0).build(), "τ");
    named(b().thresholds_db(vec![]).build(), "thresholds");
    named(b().thresholds_db(vec![f64::NAN]).build(), "threshold");
    named(b().saturation(-1.0, 0.2).build(), "δx");
    let big = Network::builder().disk(1e6).build().unwrap();
    named(ServingConfig::builder(big).build(), "mean UAV count");
    let cfg = b().build().unwrap();
    assert!(matches!(
        run(&cfg, 0, 1, &|_, _| {}),
        Err(Error::InvalidParameter { name: "drops", .. })
    ));
}
