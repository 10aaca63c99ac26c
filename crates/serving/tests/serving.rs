//! The tracking swarm serving a moving user: against the analysis, closed forms, a direct
//! recomputation, and the determinism contract.
#![allow(missing_docs)]

use montecarlo::{RunConfig, Scheme};
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use stochgeo::{Analysis, Channel, Environment, Network, Noise, Region};
use uavcomp_serving::{Error, Fading, Motion, ServingConfig, Strategy, run, simulate_drop};

fn static_cfg(k: usize, tau: f64) -> ServingConfig {
    let net = Network::builder().k(k).build().unwrap();
    ServingConfig::builder(net)
        .motion(Motion::Static)
        .horizon(2.0)
        .output_interval(0.5)
        .fading(Fading::Block { coherence: 0.5 })
        .tau(tau)
        .thresholds_db(vec![-5.0, 0.0, 5.0])
        .build()
        .unwrap()
}

/// With a static user and δ = τ → 0 the tracked swarm's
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
        let track = est.time_averaged_coverage(Strategy::Track).unwrap();
        for ((p, ci), a) in track.iter().zip(&exact) {
            let sigma = ci / 1.96;
            assert!(sigma > 0.0 && sigma < 0.01, "k = {k}: σ = {sigma}");
            assert!(
                (p - a).abs() < 4.0 * sigma,
                "k = {k}: simulation {p} ± {ci} vs exact {a}"
            );
        }
        assert_eq!(est.time_averaged_coverage(Strategy::Hover).unwrap(), track);
        assert_eq!(
            est.time_averaged_coverage(Strategy::Reselect).unwrap(),
            track
        );
        assert_eq!(est.impulses_per_drop(Strategy::Track), 0.0);
        assert_eq!(est.handovers_per_drop(Strategy::Reselect), 0.0);
        assert_eq!(est.short_drops, 0);
    }
}

mod common;

/// The networks of the t = 0 checks: the paper's channel (k = 3), and two Al-Hourani
/// environments (urban with 4 antennas and noise, high-rise urban with the strongest
/// association).
fn channel_networks() -> Vec<Network> {
    let mut v = vec![Network::builder().k(3).build().unwrap()];
    v.extend(common::al_hourani_networks());
    v
}

/// The first output time is the snapshot engine's drop: the SINR of every strategy at t = 0
/// equals the engine's sample of the proposed scheme on the same stream (`simulate_drop` of
/// the Monte Carlo engine: the same drop, the same links), to rounding, for every channel.
#[test]
fn first_sinr_is_the_engines_sample_of_the_same_drop() {
    for net in channel_networks() {
        let cfg = ServingConfig::builder(net.clone())
            .motion(Motion::Straight { speed: 10.0 })
            .horizon(1.0)
            .output_interval(0.5)
            .build()
            .unwrap();
        for seed in 0..20u64 {
            let out = simulate_drop(&cfg, 0, &mut ChaCha8Rng::seed_from_u64(seed)).unwrap();
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let snap = montecarlo::simulate_drop(&net, &[Scheme::Proposed], &mut rng).unwrap()[0];
            let want = snap.map_or(0.0, |s| s.sir());
            for s in 0..3 {
                let got = out.sir[s][0];
                assert!(
                    got == want || ((got - want) / want).abs() < 1e-9,
                    "seed {seed}, strategy {s}: {got} vs {want}"
                );
            }
        }
    }
}

/// At t = 0 the serving simulation's coverage equals the snapshot engine's
/// (`montecarlo::run`, independent seeds) within 4σ, for the paper's channel and two
/// Al-Hourani environments — the serving swarm draws its links from the network's link model,
/// not from a channel of its own (the old simulator always used the paper's).
#[test]
fn coverage_at_t0_equals_the_snapshot_engine_for_every_channel() {
    let th = vec![-5.0, 0.0, 5.0];
    for (i, net) in channel_networks().into_iter().enumerate() {
        let cfg = ServingConfig::builder(net.clone())
            .motion(Motion::Straight { speed: 10.0 })
            .horizon(0.5)
            .output_interval(0.5)
            .thresholds_db(th.clone())
            .build()
            .unwrap();
        let drops = 3000;
        let est = run(&cfg, drops, 40 + i as u64, &|_, _| {}).unwrap();
        let snap = montecarlo::run(
            &RunConfig::new(
                net,
                vec![Scheme::Proposed],
                th.clone(),
                20_000,
                50 + i as u64,
            )
            .unwrap(),
            &|_, _| {},
        )
        .unwrap()
        .remove(0);
        for s in Strategy::ALL {
            let at0 = &est.coverage_over_time(s).unwrap()[0];
            for (c, w) in snap.coverage().unwrap().iter().zip(at0) {
                let sd = (c.p * (1.0 - c.p) * (1.0 / drops as f64 + 1.0 / 20_000.0))
                    .sqrt()
                    .max(1e-4);
                assert!(
                    (w.p - c.p).abs() < 4.0 * sd,
                    "channel {i}, {s:?} at {} dB: serving {} vs engine {}",
                    c.threshold_db,
                    w.p,
                    c.p
                );
            }
        }
    }
}

/// The channel reaches the serving swarm: the same drops with an urban LoS/NLoS channel and 8
/// antennas give another SINR than the paper's channel (on the old simulator they were equal:
/// it always used the paper's path loss and single-antenna fading).
#[test]
fn the_networks_channel_changes_the_serving_sinr() {
    let paper = Network::builder().build().unwrap();
    let urban = paper
        .to_builder()
        .channel(Channel::environment(Environment::Urban).with_antennas(8))
        .build()
        .unwrap();
    let sir = |net: Network| {
        let cfg = ServingConfig::builder(net)
            .horizon(1.0)
            .output_interval(0.5)
            .build()
            .unwrap();
        simulate_drop(&cfg, 0, &mut ChaCha8Rng::seed_from_u64(3))
            .unwrap()
            .sir
    };
    assert_ne!(sir(paper), sir(urban));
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
        assert!(matches!(
            est.time_averaged_rate(s),
            Err(Error::NoRate { .. })
        ));
        let (p, _) = est.time_averaged_coverage(s).unwrap()[0];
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
        .fading(Fading::Block { coherence: 1.0 })
        .thresholds_db(vec![0.0])
        .build()
        .unwrap();
    let est = run(&cfg, 200, 21, &|_, _| {}).unwrap();
    let (track, ct) = est.time_averaged_coverage(Strategy::Track).unwrap()[0];
    let (hover, ch) = est.time_averaged_coverage(Strategy::Hover).unwrap()[0];
    assert!(
        track - hover > 2.0 * (ct + ch),
        "track {track} ± {ct}, hover {hover} ± {ch}"
    );
    assert!(est.handovers_per_drop(Strategy::Reselect) > 1.0);
    assert!(est.impulses_per_drop(Strategy::Track) > 100.0);
    assert!(est.effort(Strategy::Track).unwrap().0 > 0.0);
    assert_eq!(est.effort(Strategy::Hover).unwrap(), (0.0, 0.0));
}

#[test]
fn bad_input_is_a_typed_error_naming_the_parameter() {
    let named = |r: Result<ServingConfig, Error>, want: &str| match r {
        Err(
            Error::InvalidParameter { name, .. }
            | Error::Control(control::Error::InvalidParameter { name, .. }),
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
    named(
        b().fading(Fading::Block { coherence: -1.0 }).build(),
        "coherence",
    );
    named(b().tau(0.0).build(), "τ");
    named(b().thresholds_db(vec![]).build(), "thresholds");
    named(b().thresholds_db(vec![f64::NAN]).build(), "threshold");
    named(b().saturation(-1.0, 0.2).build(), "δx");
    let big = Network::builder().disk(1e6).build().unwrap();
    named(ServingConfig::builder(big).build(), "mean UAV count");
    named(
        b().fading(Fading::GaussMarkov { carrier_hz: 0.0 }).build(),
        "carrier",
    );
    named(
        b().blockage(uavcomp_serving::Blockage::Exponential { distance: -5.0 })
            .build(),
        "correlation distance",
    );
    named(
        b().interferers(uavcomp_serving::Interferers::RandomWaypoint {
            speed: 0.0,
            radius: 100.0,
        })
        .build(),
        "interferer speed",
    );
    named(
        b().interferers(uavcomp_serving::Interferers::RandomWaypoint {
            speed: 5.0,
            radius: f64::NAN,
        })
        .build(),
        "interferer waypoint radius",
    );
    named(b().r0(-1e-3).build(), "R₀");
    // A following disk must hold the user's whole reach: 100 m/s for an hour is 360 km.
    named(
        b().motion(Motion::Straight { speed: 100.0 })
            .horizon(3600.0)
            .output_interval(1.0)
            .build(),
        "disk that follows the user",
    );
    let cfg = b().build().unwrap();
    assert!(matches!(
        run(&cfg, 0, 1, &|_, _| {}),
        Err(Error::InvalidParameter { name: "drops", .. })
    ));
}

/// With noise a drop with exactly k UAVs has a finite SINR, so the rate is reported where the
/// interference-limited rate is refused (P(N <= k) > 1e-6), as the engine does.
#[test]
fn with_noise_the_rate_is_reported_on_a_small_disk() {
    let small = Network::builder().disk(250.0).k(2).build().unwrap();
    let noisy = small
        .to_builder()
        .channel(Channel::paper().with_noise(Noise::new(30.0, 2e9, 10e6, 7.0).unwrap()))
        .build()
        .unwrap();
    let go = |net: Network| {
        let cfg = ServingConfig::builder(net)
            .motion(Motion::Static)
            .horizon(1.0)
            .output_interval(0.5)
            .build()
            .unwrap();
        run(&cfg, 200, 4, &|_, _| {}).unwrap()
    };
    assert!(matches!(
        go(small).time_averaged_rate(Strategy::Track),
        Err(Error::NoRate { .. })
    ));
    let (r, ci) = go(noisy).time_averaged_rate(Strategy::Track).unwrap();
    assert!(r.is_finite() && r > 0.0 && ci > 0.0, "{r} ± {ci}");
}

/// The paired statistics are the differences of the strategies' own estimates (the mean of
/// the differences is the difference of the means, to rounding), with intervals narrower than
/// the two intervals combined — common random numbers; a difference with itself is refused.
#[test]
fn paired_differences_are_differences_of_the_means_with_narrower_intervals() {
    let net = Network::builder().build().unwrap();
    let cfg = ServingConfig::builder(net)
        .motion(Motion::Straight { speed: 10.0 })
        .horizon(10.0)
        .output_interval(0.5)
        .build()
        .unwrap();
    let est = run(&cfg, 300, 17, &|_, _| {}).unwrap();
    for (a, b) in uavcomp_serving::CONTRASTS {
        let (ca, cb) = (
            est.time_averaged_coverage(a).unwrap(),
            est.time_averaged_coverage(b).unwrap(),
        );
        let d = est.coverage_difference(a, b).unwrap();
        let rev = est.coverage_difference(b, a).unwrap();
        for i in 0..3 {
            assert!(
                (d[i].0 - (ca[i].0 - cb[i].0)).abs() < 1e-12,
                "{a:?} − {b:?}"
            );
            assert_eq!((rev[i].0, rev[i].1), (-d[i].0, d[i].1));
            assert!(d[i].1 < (ca[i].1.powi(2) + cb[i].1.powi(2)).sqrt() || d[i].1 == 0.0);
        }
        let over = est.coverage_difference_over_time(a, b).unwrap();
        let (pa, pb) = (
            est.coverage_over_time(a).unwrap(),
            est.coverage_over_time(b).unwrap(),
        );
        for (j, row) in over.iter().enumerate() {
            for (i, &(x, ci)) in row.iter().enumerate() {
                assert!((x - (pa[j][i].p - pb[j][i].p)).abs() < 1e-12);
                assert!(ci >= 0.0 && ci.is_finite());
            }
        }
        let (r, _) = est.rate_difference(a, b).unwrap();
        let want = est.time_averaged_rate(a).unwrap().0 - est.time_averaged_rate(b).unwrap().0;
        assert!((r - want).abs() < 1e-12);
    }
    assert!(
        est.coverage_difference(Strategy::Track, Strategy::Track)
            .is_err()
    );
}

/// Outage, handover and impulse statistics against a direct computation over the same drops
/// (the chunk streams of `run` replayed by `simulate_drop`): outages per second, the mean
/// duration of the complete outages, handovers per second and per km, impulses per second.
#[test]
fn outage_and_handover_statistics_match_a_direct_count() {
    let net = Network::builder().build().unwrap();
    let cfg = ServingConfig::builder(net)
        .motion(Motion::Zigzag { speed: 15.0 })
        .horizon(8.0)
        .output_interval(0.25)
        .build()
        .unwrap();
    let (drops, seed) = (40u64, 23u64);
    let est = run(&cfg, drops, seed, &|_, _| {}).unwrap();
    let g = 1.0; // 0 dB, the second threshold
    let (mut runs, mut complete, mut time, mut handovers, mut impulses) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let mut km = 0.0;
    for c in 0..drops.div_ceil(uavcomp_serving::CHUNK) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(c);
        for _ in 0..uavcomp_serving::CHUNK {
            let d = simulate_drop(&cfg, 0, &mut rng).unwrap();
            let x = &d.sir[Strategy::Track as usize];
            let mut run_len = 0;
            for &v in x {
                if v > g {
                    if run_len > 0 {
                        complete += 1.0;
                        time += f64::from(run_len) * 0.25;
                    }
                    run_len = 0;
                } else {
                    if run_len == 0 {
                        runs += 1.0;
                    }
                    run_len += 1;
                }
            }
            handovers += d.handovers[Strategy::Reselect as usize] as f64;
            impulses += d.impulses as f64;
            km += d.distance / 1000.0;
        }
    }
    let n = drops as f64;
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1e-300);
    assert!(close(
        est.outage_rate(Strategy::Track).unwrap()[1].0,
        runs / n / 8.0
    ));
    assert!(close(
        est.mean_outage_duration(Strategy::Track).unwrap()[1].0,
        time / complete
    ));
    assert!(close(
        est.handover_rate(Strategy::Reselect).unwrap().0,
        handovers / n / 8.0
    ));
    assert!(close(
        est.handovers_per_km(Strategy::Reselect).unwrap().0,
        handovers / km
    ));
    assert!(close(
        est.impulse_rate(Strategy::Track).unwrap().0,
        impulses / n / 8.0
    ));
    assert_eq!(est.impulse_rate(Strategy::Hover).unwrap(), (0.0, 0.0));
    let (hist, censored) = est.outage_durations(Strategy::Track, 1).unwrap();
    assert_eq!(hist.iter().map(|h| h.1).sum::<u64>() as f64, complete);
    assert_eq!(censored as f64 + complete, runs);
    assert!(est.outage_durations(Strategy::Track, 3).is_err());
}

/// Variants on common drops: the first variant's estimate is `run`'s, bit for bit; a variant
/// equal to the first differs from it by exactly 0 with a zero interval; a variant that changes
/// R₀ changes the impulses, not the drop (same UAV count, same hovering SINR).
#[test]
fn variants_run_on_common_drops() {
    let net = Network::builder().build().unwrap();
    let cfg = ServingConfig::builder(net)
        .motion(Motion::Straight { speed: 10.0 })
        .horizon(6.0)
        .output_interval(0.5)
        .build()
        .unwrap();
    let coarse = cfg.to_builder().r0(0.05).build().unwrap();
    let v = uavcomp_serving::run_variants(&[cfg.clone(), cfg.clone(), coarse], 40, 3, &|_, _| {})
        .unwrap();
    let plain = run(&cfg, 40, 3, &|_, _| {}).unwrap();
    assert_eq!(
        serde_json::to_string(&v.estimates[0]).unwrap(),
        serde_json::to_string(&plain).unwrap()
    );
    for (d, ci) in v.coverage_difference(1, Strategy::Track).unwrap() {
        assert_eq!((d, ci), (0.0, 0.0));
    }
    let (hover, _) = v.coverage_difference(2, Strategy::Hover).unwrap()[1];
    assert_eq!(hover, 0.0);
    assert!(
        v.estimates[2].impulses_per_drop(Strategy::Track)
            < v.estimates[0].impulses_per_drop(Strategy::Track)
    );
    assert!(v.coverage_difference(0, Strategy::Track).is_err());
    assert!(uavcomp_serving::run_variants(&[], 10, 1, &|_, _| {}).is_err());
    let other = cfg.to_builder().thresholds_db(vec![1.0]).build().unwrap();
    assert!(uavcomp_serving::run_variants(&[cfg, other], 10, 1, &|_, _| {}).is_err());
}

/// The windowed curves: one window over the whole horizon is the time-averaged coverage and
/// its paired difference; 1 s windows are the per-drop fractions of each window's output times
/// (every window holds 4 of the 0.25 s steps, the last also the time at the horizon), against a
/// direct count over the replayed drops; a window that is not a multiple of the output
/// interval is refused.
#[test]
fn windowed_coverage_is_the_mean_of_each_windows_fractions() {
    let net = Network::builder().build().unwrap();
    let base = ServingConfig::builder(net)
        .motion(Motion::Straight { speed: 15.0 })
        .horizon(4.0)
        .output_interval(0.25);
    let whole = base.clone().window(4.0).build().unwrap();
    let (drops, seed) = (24u64, 5u64);
    let e = run(&whole, drops, seed, &|_, _| {}).unwrap();
    assert_eq!(e.windows, vec![(0.0, 4.0)]);
    for s in Strategy::ALL {
        let w = e.windowed_coverage(s).unwrap();
        let t = e.time_averaged_coverage(s).unwrap();
        for i in 0..3 {
            assert!((w[0][i].0 - t[i].0).abs() < 1e-12 && (w[0][i].1 - t[i].1).abs() < 1e-9);
        }
    }
    let (wd, td) = (
        e.windowed_difference(Strategy::Track, Strategy::Hover)
            .unwrap(),
        e.coverage_difference(Strategy::Track, Strategy::Hover)
            .unwrap(),
    );
    assert!((wd[0][1].0 - td[1].0).abs() < 1e-12);
    let cfg = base.clone().window(1.0).build().unwrap();
    assert_eq!(cfg.windows().len(), 4);
    let e = run(&cfg, drops, seed, &|_, _| {}).unwrap();
    let mut want = [0.0f64; 4];
    for c in 0..drops.div_ceil(uavcomp_serving::CHUNK) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(c);
        for _ in 0..uavcomp_serving::CHUNK {
            let d = simulate_drop(&cfg, 0, &mut rng).unwrap();
            for (j, &x) in d.sir[Strategy::Hover as usize].iter().enumerate() {
                let w = (j / 4).min(3);
                let n = if w == 3 { 5.0 } else { 4.0 };
                want[w] += f64::from(u8::from(x > 1.0)) / n / drops as f64;
            }
        }
    }
    let got = e.windowed_coverage(Strategy::Hover).unwrap();
    for w in 0..4 {
        assert!(
            (got[w][1].0 - want[w]).abs() < 1e-12,
            "window {w}: {} vs {}",
            got[w][1].0,
            want[w]
        );
    }
    assert!(base.clone().window(0.3).build().is_err());
    assert!(base.window(5.0).build().is_err());
}
