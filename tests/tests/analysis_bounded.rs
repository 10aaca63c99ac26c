//! Bounded work for every non-exact route: on random accepted networks
//! across the model's domain, each public call of the Gamma variants of Theorem 3 and of the
//! conditional-Gamma route — building the evaluator, the coverage, the ergodic rate, the
//! densities — returns a finite value in range or a typed error: never NaN or ±∞, never a
//! panic, never a hang.
//!
//! Each call runs in its own thread and the test fails if it has not answered after
//! [`HANG_GUARD`]. That limit is a **hang guard, not a speed claim**: it is far above the
//! routes' budgets (a few seconds at most with optimisations, see
//! `stochgeo::CONDITIONAL_WORK_BUDGET`) so that an unoptimised build on a loaded machine
//! cannot make it flaky; speed is measured by the criterion benches only.
#![allow(missing_docs)]

use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use std::sync::mpsc;
use std::time::Duration;
use uavcomp::stochgeo::{Analysis, Error, HeightLaw, Network, Quantity};
use uavcomp_tests::random_network;

/// How long one call may run before the test calls it a hang (see the module comment).
const HANG_GUARD: Duration = Duration::from_mins(1);

/// Runs `f` on its own thread; fails the test on a panic or after [`HANG_GUARD`].
fn guarded<T: Send + 'static>(what: &str, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    let handle = std::thread::spawn(move || {
        // A panic drops `tx` without sending: `recv_timeout` then reports a disconnection.
        let _ = tx.send(f());
    });
    match rx.recv_timeout(HANG_GUARD) {
        Ok(v) => {
            handle
                .join()
                .expect("the call's thread ended after answering");
            v
        }
        Err(mpsc::RecvTimeoutError::Disconnected) => {
            let e = handle.join().expect_err("no answer without a panic");
            panic!("{what}: panicked: {e:?}")
        }
        Err(mpsc::RecvTimeoutError::Timeout) => panic!("{what}: no answer after {HANG_GUARD:?}"),
    }
}

/// A network from a wider domain than the cross-check's generator: α in (2, 10], λ
/// log-uniform in [0.1, 1000] /km², m log-uniform in [0.5, 100], k in 1..=16, low and zero
/// Hmin (including the heights of the cli's fuzz find, 2.4–118 m), the plane or a disk with
/// λπR² log-uniform in [1, 10⁴].
fn wide_network(rng: &mut ChaCha8Rng) -> Network {
    let alpha = 10.0 - 8.0 * rng.random::<f64>();
    let lambda_km2 = 10f64.powf(-1.0 + 4.0 * rng.random::<f64>());
    let m = 0.5 * 200f64.powf(rng.random::<f64>());
    let k = rng.random_range(1..=16usize);
    let heights = match rng.random_range(0..5u32) {
        0 => HeightLaw::Uniform {
            min: 2.4,
            max: 118.0,
        },
        1 => HeightLaw::Uniform {
            min: 0.0,
            max: 300.0,
        },
        2 => HeightLaw::Uniform {
            min: 0.3,
            max: 300.0,
        },
        3 => HeightLaw::Fixed(300.0 * rng.random::<f64>()),
        _ => HeightLaw::default(),
    };
    let b = Network::builder()
        .alpha(alpha)
        .density_per_km2(lambda_km2)
        .nakagami(m, 0.1 + 3.0 * rng.random::<f64>())
        .k(k)
        .heights(heights);
    let b = if rng.random_range(0..6u32) == 0 {
        b.region(uavcomp::stochgeo::Region::Plane)
    } else {
        let mu = 10f64.powf(4.0 * rng.random::<f64>());
        let radius = (mu / (lambda_km2 * 1e-6 * std::f64::consts::PI)).sqrt();
        b.disk(radius.clamp(1.0, 1e6))
    };
    b.build().expect("the generator draws accepted parameters")
}

/// An error is typed and its message has no NaN.
fn typed(what: &str, e: &Error) {
    let msg = e.to_string();
    assert!(!msg.contains("NaN"), "{what}: message prints NaN: {msg}");
}

/// Every non-exact route on `net`: outcomes counted as (values, typed errors).
fn check_routes(label: &str, net: &Network, counts: &mut (usize, usize)) {
    let thresholds: Vec<f64> = [-20.0, -5.0, 0.0, 5.0, 20.0, 40.0]
        .iter()
        .map(|db: &f64| 10f64.powf(db / 10.0))
        .collect();
    for analysis in Analysis::all() {
        if analysis == Analysis::Exact {
            continue;
        }
        let what = format!("{label} {} on {net:?}", analysis.name());
        let n = net.clone();
        let th = thresholds.clone();
        let (cov, rate, dens) = guarded(&what, move || {
            let ev = match n.evaluator(analysis) {
                Ok(ev) => ev,
                Err(e) => return (Err(e), None, None),
            };
            let cov = ev.coverage(&th);
            let rate = ev.ergodic_rate();
            let dens: Vec<_> = [Quantity::Signal, Quantity::Interference, Quantity::Sir]
                .into_iter()
                .map(|q| ev.density(q, &[0.0, 1e-12, 1e-6, 1.0, 1e3]))
                .collect();
            (cov, Some(rate), Some(dens))
        });
        match cov {
            Ok(p) => {
                assert!(
                    p.iter().all(|p| (0.0..=1.0).contains(p)),
                    "{what}: coverage {p:?}"
                );
                assert!(
                    p.windows(2).all(|w| w[1] <= w[0] + 1e-9),
                    "{what}: not decreasing {p:?}"
                );
                counts.0 += 1;
            }
            Err(e) => {
                typed(&what, &e);
                counts.1 += 1;
            }
        }
        match rate {
            Some(Ok(r)) => assert!(r.is_finite() && r >= 0.0, "{what}: rate {r}"),
            Some(Err(e)) => typed(&what, &e),
            None => {}
        }
        for d in dens.into_iter().flatten() {
            match d {
                Ok(v) => assert!(
                    v.iter().all(|x| x.is_finite() && *x >= 0.0),
                    "{what}: density {v:?}"
                ),
                Err(e) => typed(&what, &e),
            }
        }
    }
}

#[test]
fn non_exact_routes_answer_or_refuse_on_random_networks() {
    let mut counts = (0, 0);
    for i in 0..10u64 {
        let mut rng = ChaCha8Rng::seed_from_u64(9100 + i);
        check_routes(
            &format!("cross-check #{i}"),
            &random_network(&mut rng),
            &mut counts,
        );
        let mut rng = ChaCha8Rng::seed_from_u64(9200 + i);
        check_routes(&format!("wide #{i}"), &wide_network(&mut rng), &mut counts);
    }
    eprintln!("coverage values: {}, typed errors: {}", counts.0, counts.1);
    // The generators reach both outcomes: the test exercises values and refusals.
    assert!(counts.0 > 0 && counts.1 > 0, "{counts:?}");
}

/// The network of the cli's fuzz find: the conditional-Gamma constructor refuses it at once.
#[test]
fn conditional_gamma_with_small_heights_is_refused_promptly() {
    let net = Network::builder()
        .alpha(4.951188162323891)
        .density_per_km2(1.524414378747311)
        .nakagami(4.142354229451672, 2.797706660990674)
        .heights(HeightLaw::Uniform {
            min: 2.3965650696333007,
            max: 117.88997851221478,
        })
        .disk(1038.794907631404)
        .k(2)
        .build()
        .unwrap();
    let r = guarded("fuzz find", move || {
        net.evaluator(Analysis::ConditionalGamma).map(|_| ())
    });
    assert!(matches!(r, Err(Error::Unsupported { .. })), "{r:?}");
}
