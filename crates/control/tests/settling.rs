//! Settling times are measured on the integrator's steps: the same whatever the output step,
//! and bracketed by an independent dense sampling of the trajectory.
#![allow(missing_docs)]

use dynamics::Method;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use uavcomp_control::{AgentSample, case_study};

fn offsets() -> Vec<[f64; 3]> {
    vec![[-60.0, 20.0, 40.0], [-30.0, 50.0, 90.0], [10.0, 70.0, 10.0]]
}

/// The sampled definition, computed here independently: the last recorded time in [a, b) at
/// which some |velocity-error component| exceeds tol (a if none).
fn last_sampled(samples: &[AgentSample], tol: f64, a: f64, b: f64, leader: bool) -> f64 {
    samples
        .iter()
        .filter(|s| s.t >= a && s.t < b && (leader || s.uav > 0))
        .filter(|s| s.ev.iter().any(|e| e.abs() > tol))
        .map(|s| s.t)
        .fold(a, f64::max)
}

#[test]
fn tracking_settling_does_not_depend_on_the_output_step() {
    let tr = case_study::tracking(offsets()).unwrap();
    let init = case_study::tracking_initial(&offsets(), &mut ChaCha8Rng::seed_from_u64(4));
    let windows = [(0.0, 20.0), (20.0, 25.0), (25.0, f64::INFINITY)];
    let method = Method::Rk4 { dt: 0.002 };
    let settle = |dt_out: f64| {
        let mut s = tr.velocity_settling(0.1, true, &windows).unwrap();
        tr.simulate_observed(&init, 40.0, dt_out, &method, &mut s)
            .unwrap();
        s.times()
    };
    // The output steps of the issue report (sampled: 0.96 / 0.9 / 0.5 / 0.0 s), one that is
    // not a multiple of τ (it moves the RK4 grid), and a single output at the end.
    let reference = settle(0.02);
    for dt_out in [0.1, 0.5, 1.0, 0.03, 40.0] {
        let got = settle(dt_out);
        for (g, r) in got.iter().zip(&reference) {
            assert!(
                (g - r).abs() < 1e-9,
                "dt_out {dt_out}: {got:?} vs {reference:?}"
            );
        }
    }
    // Independent bracket: the trajectory sampled at every RK4 step (outputs every 2 ms land
    // on the same grid) puts the last exceedance at most one step before the located one.
    let dense = tr.simulate(&init, 40.0, 0.002, &method).unwrap();
    for (&(a, b), r) in windows.iter().zip(&reference) {
        let sampled = last_sampled(&dense.samples, 0.1, a, b, true);
        assert!(
            sampled <= r + 1e-12 && *r <= sampled + 0.002 + 1e-12,
            "window [{a}, {b}): sampled {sampled} vs located {r}"
        );
    }
    // Settled before the first turn, and again within 2 s of each turn (Section IV-C).
    assert!(reference[0] > 0.0 && reference[0] < 20.0, "{reference:?}");
    assert!(
        reference[1] - 20.0 < 2.0 && reference[2] - 25.0 < 2.0,
        "{reference:?}"
    );
}

#[test]
fn formation_settling_does_not_depend_on_the_output_step() {
    let f = case_study::formation(offsets()).unwrap();
    let init = case_study::formation_initial(3, &mut ChaCha8Rng::seed_from_u64(1));
    let method = Method::Rk45 {
        rtol: 1e-8,
        atol: 1e-8,
    };
    let settle = |dt_out: f64| {
        let mut s = f.velocity_settling(0.1, &[(0.0, f64::INFINITY)]).unwrap();
        f.simulate_observed(&init, 800.0, dt_out, &method, None, &mut s)
            .unwrap();
        s.times()[0]
    };
    // RK45 lands on every output time, so the output step changes the step sequence: the
    // crossing moves by the integration error only (rtol 1e-8: ≈ 1.5 µs here), far below
    // 0.1 ms.
    let reference = settle(1.0);
    for dt_out in [0.1, 10.0, 100.0, 800.0] {
        let got = settle(dt_out);
        assert!(
            (got - reference).abs() < 1e-4,
            "dt_out {dt_out}: {got} vs {reference}"
        );
    }
    // Independent bracket from samples every 0.05 s.
    let dense = f.simulate(&init, 800.0, 0.05, &method, None).unwrap();
    let sampled = last_sampled(&dense.samples, 0.1, 0.0, f64::INFINITY, false);
    assert!(
        sampled <= reference + 1e-6 && reference <= sampled + 0.05 + 1e-6,
        "sampled {sampled} vs located {reference}"
    );
}

#[test]
fn settling_windows_are_validated() {
    let tr = case_study::tracking(offsets()).unwrap();
    for (tol, w) in [
        (0.0, vec![(0.0, 1.0)]),
        (f64::NAN, vec![(0.0, 1.0)]),
        (0.1, vec![]),
        (0.1, vec![(1.0, 1.0)]),
        (0.1, vec![(f64::NEG_INFINITY, 1.0)]),
    ] {
        assert!(tr.velocity_settling(tol, true, &w).is_err(), "{tol} {w:?}");
    }
}
