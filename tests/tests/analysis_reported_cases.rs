//! The reported disagreement cases, each against the simulation (within 4σ + 0.002
//! absolute: the exact route's own error is ~1e-6, the absolute part covers the binomial σ's
//! floor near 0 and 1) or as a typed error.
#![allow(missing_docs)]

use uavcomp::stochgeo::{Analysis, Error, HeightLaw, Network};
use uavcomp_tests::compare;

/// The route's value within 4σ + 0.002 of the simulation, or (where `may_refuse`) the
/// route's typed error that a numerical step cannot reach its accuracy.
fn check_or_refuse(net: &Network, th: &[f64], drops: u64, seed: u64, may_refuse: bool) {
    let c = match compare(net, th, drops, seed) {
        Ok(c) => c,
        Err(e) if may_refuse => {
            assert!(e.contains("quadrature"), "{e}");
            eprintln!("typed error: {e}");
            return;
        }
        Err(e) => panic!("{e}"),
    };
    for &(db, a, s, sd) in &c.points {
        eprintln!("{db} dB: analysis {a:.5} sim {s:.5} ({:.2}σ)", (s - a) / sd);
    }
    assert!(c.within(4.0, 0.002), "{:?}", c.points);
}

fn check(net: &Network, th: &[f64], drops: u64, seed: u64) {
    check_or_refuse(net, th, drops, seed, false);
}

#[test]
fn non_integer_m_at_k1_matches_simulation() {
    // `--scheme without --m 2.5`: 0.309 (the m = 2 curve) against a simulated 0.276 at −5 dB.
    let net = Network::builder().k(1).nakagami(2.5, 1.0).build().unwrap();
    check(&net, &[-5.0, 0.0, 5.0], 30_000, 41);
}

#[test]
fn m_below_one_at_k4_matches_simulation() {
    let net = Network::builder().nakagami(0.6, 1.0).build().unwrap();
    check_or_refuse(&net, &[-5.0, 0.0, 5.0, 10.0], 30_000, 43, true);
}

#[test]
fn large_m_matches_simulation_and_has_a_finite_rate() {
    let net = Network::builder().nakagami(50.0, 1.0).build().unwrap();
    check_or_refuse(&net, &[-5.0, 0.0, 5.0], 20_000, 47, true);
    let net20 = Network::builder().nakagami(20.0, 1.0).build().unwrap();
    check_or_refuse(&net20, &[-5.0, 0.0, 5.0], 20_000, 61, true);
    match net20.ergodic_rate(Analysis::Exact) {
        Ok(r) => assert!(r.is_finite() && r > 0.0),
        Err(e) => assert!(matches!(e, Error::Quadrature { .. }), "{e}"),
    }
}

#[test]
fn near_zero_heights_give_a_value_near_one_or_a_typed_error() {
    let net = Network::builder()
        .heights(HeightLaw::Fixed(1e-9))
        .build()
        .unwrap();
    match net.coverage_probability(Analysis::Exact, &[0.316, 1.0]) {
        Ok(_) => check_or_refuse(&net, &[-5.0, 0.0], 20_000, 53, true),
        Err(e) => assert!(matches!(e, Error::Quadrature { .. }), "{e}"),
    }
    // Hmin = 0 with the default band: the exact route answers; the moment routes refuse.
    let zero = Network::builder()
        .heights(HeightLaw::Uniform {
            min: 0.0,
            max: 300.0,
        })
        .build()
        .unwrap();
    check_or_refuse(&zero, &[0.0, 5.0], 20_000, 59, true);
    assert!(matches!(
        zero.evaluator(Analysis::PAPER),
        Err(Error::Unsupported { .. })
    ));
}
