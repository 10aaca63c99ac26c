//! Case-study behaviour: convergence, limits respected, noisy variant, large swarms.
#![allow(missing_docs)]

use dynamics::Method;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use uavcomp_control::theorems::{Theorem2Inputs, theorem1, theorem2};
use uavcomp_control::{CaseStudyDynamics, Graph, case_study, estimate_lipschitz};

fn offsets() -> Vec<[f64; 3]> {
    vec![[-60.0, 20.0, 40.0], [-30.0, 50.0, 90.0], [10.0, 70.0, 10.0]]
}

fn speed(v: &[f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

#[test]
fn formation_case_study_converges_within_the_speed_limit() {
    let f = case_study::formation(offsets()).unwrap();
    let init = case_study::formation_initial(3, &mut ChaCha8Rng::seed_from_u64(1));
    let mut settling = f.velocity_settling(0.1, &[(0.0, f64::INFINITY)]).unwrap();
    let run = f
        .simulate_observed(
            &init,
            800.0,
            1.0,
            &Method::Rk45 {
                rtol: 1e-8,
                atol: 1e-8,
            },
            None,
            &mut settling,
        )
        .unwrap();
    assert!(
        run.samples
            .iter()
            .all(|s| speed(&s.v) <= case_study::VMAX * (1.0 + 1e-12))
    );
    assert!(run.max_speed <= case_study::VMAX * (1.0 + 1e-12));
    let settle = settling.times()[0];
    assert!(settle > 100.0 && settle < 800.0, "settling {settle}");
    let last = &run.samples[run.samples.len() - 4..];
    // Velocity errors vanish; the leader sits 150 m above the UE.
    assert!(last.iter().all(|s| s.ev.iter().all(|e| e.abs() < 1e-3)));
    assert!((last[0].x[2] - 150.0).abs() < 1e-3 && last[0].x[0].abs() < 0.1);
    // RK4 at 0.05 s agrees with RK45 (an independent integrator on the same system).
    let rk4 = f
        .simulate(&init, 800.0, 1.0, &Method::Rk4 { dt: 0.05 }, None)
        .unwrap();
    for (a, b) in run.samples.iter().zip(&rk4.samples) {
        for c in 0..3 {
            assert!(
                (a.x[c] - b.x[c]).abs() < 1e-4,
                "t={} uav {}: {:?} vs {:?}",
                a.t,
                a.uav,
                a.x,
                b.x
            );
        }
    }
}

#[test]
fn noisy_formation_mean_square_error_settles_near_zero() {
    let f = case_study::formation_builder(offsets())
        .noise(0.02)
        .build()
        .unwrap();
    let init = case_study::formation_initial(3, &mut ChaCha8Rng::seed_from_u64(2));
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let runs = 40;
    let mut mse = [0.0f64; 2];
    for _ in 0..runs {
        let r = f
            .simulate(
                &init,
                800.0,
                400.0,
                &Method::EulerMaruyama {
                    dt: 0.05,
                    sigma: vec![0.0; 24],
                },
                Some(&mut rng),
            )
            .unwrap();
        for (k, t) in [0.0, 800.0].iter().enumerate() {
            mse[k] += r
                .samples
                .iter()
                .filter(|s| s.t == *t && s.uav > 0)
                .map(|s| s.ex.iter().chain(&s.ev).map(|e| e * e).sum::<f64>())
                .sum::<f64>()
                / f64::from(runs);
        }
    }
    assert!(mse[1] < 1e-4 * mse[0], "E‖ξ‖²: {mse:?}");
}

#[test]
fn tracking_jumps_respect_the_saturation_and_the_swarm_follows_the_turns() {
    let tr = case_study::tracking(offsets()).unwrap();
    let init = case_study::tracking_initial(&offsets(), &mut ChaCha8Rng::seed_from_u64(4));
    let turns = tr.ue().turns().to_vec();
    let windows: Vec<(f64, f64)> = turns
        .iter()
        .enumerate()
        .map(|(k, &t)| (t, turns.get(k + 1).copied().unwrap_or(f64::INFINITY)))
        .collect();
    let mut settling = tr.velocity_settling(0.1, true, &windows).unwrap();
    let run = tr
        .simulate_observed(
            &init,
            40.0,
            tr.tau(),
            &Method::Rk4 { dt: 0.002 },
            &mut settling,
        )
        .unwrap();
    assert_eq!(run.ells.len(), 2000);
    // Outputs every τ are the left limits at the impulses: |ℓ·e| ≤ δ per component.
    for (k, &l) in run.ells.iter().enumerate() {
        let t = tr.tau() * (k + 1) as f64;
        for s in run.samples.iter().filter(|s| (s.t - t).abs() < 1e-9) {
            for c in 0..3 {
                assert!(
                    l * s.ex[c].abs() <= tr.delta_x() * (1.0 + 1e-12)
                        && l * s.ev[c].abs() <= tr.delta_v() * (1.0 + 1e-12)
                );
            }
        }
        assert!((0.0..=tr.ell_max()).contains(&l));
    }
    for (&turn, settled) in turns.iter().zip(settling.times()) {
        let settle = settled - turn;
        assert!(
            settle > 0.0 && settle < 2.0,
            "after the turn at {turn} s: {settle} s"
        );
    }
    let last = &run.samples[run.samples.len() - 4..];
    assert!(
        last.iter()
            .all(|s| s.ex.iter().chain(&s.ev).all(|e| e.abs() < 1e-3))
    );
}

#[test]
fn lipschitz_estimate_is_a_tight_lower_bound_of_the_analytic_constant() {
    let f = CaseStudyDynamics::default();
    let (r1, r2) = estimate_lipschitz(
        &f,
        [0.0, 0.0, 150.0],
        200.0,
        20.0,
        20_000,
        &mut ChaCha8Rng::seed_from_u64(5),
    );
    assert!(r1 <= 1e-4 * (1.0 + 1e-9) && r1 > 0.9e-4, "{r1}");
    assert_eq!(r2, 0.0);
}

#[test]
fn theorems_for_a_large_swarm() {
    // A bidirectional ring of 200 followers with every tenth pinned.
    let n = 200;
    let a: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    if (i + 1) % n == j || (j + 1) % n == i {
                        1.0
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect();
    let b: Vec<f64> = (0..n)
        .map(|i| if i % 10 == 0 { 1.0 } else { 0.0 })
        .collect();
    let g = Graph::new(&a, &b).unwrap();
    let t1 = theorem1(&g, 1e-4, 0.0).unwrap();
    assert!(t1.q.iter().all(|&q| q > 0.0) && t1.lambda_min_q > 0.0);
    let t2 = theorem2(
        &g,
        &Theorem2Inputs {
            c: 0.1,
            tau: 0.02,
            ell: 0.5,
            f_followers: 1e-4,
            f_leader: 1e-4,
            g_ue: 0.0,
            r0: 0.0,
            vmax: 20.0,
            ue_speed: 10.0,
        },
    )
    .unwrap();
    assert!(t2.eta_derived >= 1.0 && t2.rho_max_derived > 1.0);
}

#[test]
fn builders_reject_bad_parameters_with_typed_errors() {
    use uavcomp_control::{Error, Formation, GainSchedule, Tracking, UePath};
    let named = |r: Result<(), Error>, want: &str| match r {
        Err(Error::InvalidParameter { name, .. }) => {
            assert!(name.contains(want), "{name} should name {want}");
        }
        other => panic!("expected an error naming {want}, got {other:?}"),
    };
    let f = |b: uavcomp_control::FormationBuilder| b.build().map(|_| ());
    named(f(case_study::formation_builder(vec![])), "offsets");
    named(
        f(case_study::formation_builder(offsets()).vmax(0.0)),
        "vmax",
    );
    named(f(case_study::formation_builder(offsets()).noise(-1.0)), "σ");
    named(
        f(case_study::formation_builder(offsets()).noise(f64::NAN)),
        "σ",
    );
    named(
        f(Formation::builder(
            Graph::case_study(),
            vec![[f64::INFINITY, 0.0, 0.0]; 3],
        )),
        "offset",
    );
    named(
        f(case_study::formation_builder(offsets()).gain(GainSchedule {
            breakpoints: vec![200.0, 100.0],
            values: vec![0.1, 0.1, 0.1],
        })),
        "breakpoint",
    );
    let t = |b: uavcomp_control::TrackingBuilder| b.build().map(|_| ());
    named(t(case_study::tracking_builder(offsets()).tau(0.0)), "τ");
    named(
        t(case_study::tracking_builder(offsets()).tau(f64::INFINITY)),
        "τ",
    );
    named(t(case_study::tracking_builder(offsets()).ell_max(1.5)), "ℓ");
    named(
        t(case_study::tracking_builder(offsets()).saturation(-0.1, 0.2)),
        "δx",
    );
    named(t(case_study::tracking_builder(vec![[0.0; 3]])), "offsets");
    named(
        t(Tracking::builder(UePath::case_study()).leader_offset([0.0, f64::NAN, 150.0])),
        "leader offset",
    );
    named(
        UePath::new([0.0, 0.0], 1.0, vec![0.0, 1.0], vec![]).map(|_| ()),
        "headings",
    );
    named(
        UePath::new([0.0, 0.0], 1.0, vec![0.0, 1.0], vec![-1.0]).map(|_| ()),
        "turn",
    );
    named(
        UePath::through_waypoints([0.0; 2], &[[1.0, 0.0]], 0.0).map(|_| ()),
        "speed",
    );
    // Deserialising goes through the same checks.
    let bad = r#"{"start":[0,0],"speed":-3,"headings":[0],"turns":[]}"#;
    assert!(serde_json::from_str::<UePath>(bad).is_err());
    let good = serde_json::to_string(&UePath::case_study()).unwrap();
    assert_eq!(
        serde_json::from_str::<UePath>(&good).unwrap(),
        UePath::case_study()
    );
    // Noise with a deterministic integrator is refused instead of silently ignored.
    let noisy = case_study::formation_builder(offsets())
        .noise(0.02)
        .build()
        .unwrap();
    let init = case_study::formation_initial(3, &mut ChaCha8Rng::seed_from_u64(1));
    assert!(
        noisy
            .simulate(&init, 1.0, 1.0, &Method::Rk4 { dt: 0.1 }, None)
            .is_err()
    );
}

#[test]
fn waypoint_walk_passes_through_its_waypoints() {
    use uavcomp_control::UePath;
    let wps = [[100.0, 0.0], [100.0, 0.0], [100.0, 50.0], [-20.0, 10.0]];
    let p = UePath::through_waypoints([0.0, 0.0], &wps, 5.0).unwrap();
    // Duplicate skipped: three legs, two turns, at the cumulative leg lengths / speed.
    let legs = [100.0, 50.0, (120.0f64).hypot(40.0)];
    assert_eq!(p.turns().len(), 2);
    let mut t = 0.0;
    for (leg, w) in legs.iter().zip([wps[0], wps[2], wps[3]]) {
        t += leg / 5.0;
        let (x, v) = p.state(t);
        assert!(
            (x[0] - w[0]).abs() < 1e-9 && (x[1] - w[1]).abs() < 1e-9,
            "{x:?} vs {w:?}"
        );
        assert!((v[0].hypot(v[1]) - 5.0).abs() < 1e-12);
    }
    let s = UePath::stationary([3.0, 4.0]).unwrap();
    assert_eq!(s.state(100.0), ([3.0, 4.0], [0.0, 0.0]));
}

#[test]
fn a_lone_leader_tracks_a_straight_line_within_the_saturation_bound() {
    use uavcomp_control::{Tracking, UePath};
    let ue = UePath::straight([0.0, 0.0], 10.0, 0.3).unwrap();
    let tr = Tracking::builder(ue.clone())
        .leader_offset([5.0, -5.0, 100.0])
        .build()
        .unwrap();
    let init = vec![([5.0, -5.0, 100.0], [0.0; 3])];
    let run = tr
        .simulate(&init, 30.0, tr.tau(), &Method::Rk4 { dt: 0.02 })
        .unwrap();
    // Velocity error 10 m/s, at most 0.2 m/s per component per impulse: ≥ 10·cos(0.3)/0.2
    // impulses before the x velocity error vanishes; after 30 s everything has converged.
    let first_ok = run
        .samples
        .iter()
        .find(|s| s.ev.iter().all(|e| e.abs() < 1e-6))
        .map(|s| s.t)
        .unwrap();
    assert!(
        first_ok >= 10.0 * 0.3f64.cos() / 0.2 * tr.tau() - 1e-9,
        "{first_ok}"
    );
    let last = run.samples.last().unwrap();
    let (g, _) = ue.state(last.t);
    assert!((last.x[0] - g[0] - 5.0).abs() < 1e-3 && (last.x[1] - g[1] + 5.0).abs() < 1e-3);
    assert!((last.x[2] - 100.0).abs() < 1e-9);
}
