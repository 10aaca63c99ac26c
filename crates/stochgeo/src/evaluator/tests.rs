//! Unit tests of `evaluator` (a sibling file: the module itself holds no test code).

use super::*;
use crate::MAX_CLOSED_K1_M;
use crate::routes::RATE_SKIP_MARGIN;
use crate::toolkit::rate::RATE_TAIL_TOLERANCE;
use crate::{HeightLaw, Region};

fn db(x: f64) -> f64 {
    10f64.powf(x / 10.0)
}

#[test]
fn thresholds_outside_the_range_are_typed_errors_not_panics() {
    let net = Network::builder().k(2).build().unwrap();
    for a in [Analysis::Exact, Analysis::ConditionalGamma, Analysis::PAPER] {
        let ev = net.evaluator(a).unwrap();
        for g in [
            db(3100.0),
            f64::INFINITY,
            f64::NAN,
            -1.0,
            0.0,
            db(-51.0),
            db(61.0),
        ] {
            assert!(
                matches!(ev.coverage(&[1.0, g]), Err(Error::InvalidParameter { .. })),
                "{} at {g}",
                a.name()
            );
        }
        // The edges themselves are accepted and give probabilities.
        let p = ev.coverage(&[MIN_THRESHOLD, MAX_THRESHOLD]).unwrap();
        assert!(p.iter().all(|p| (0.0..=1.0).contains(p)), "{p:?}");
    }
}

#[test]
fn non_integer_m_at_k1_takes_the_general_route() {
    // The closed form needs an integer m; m = 1.5 used to be truncated to 1.
    let at = |m: f64| Network::builder().k(1).nakagami(m, 1.0).build().unwrap();
    let ev = at(1.5).evaluator(Analysis::Exact).unwrap();
    assert_eq!(ev.exact_strategy().as_deref(), Some("grid"));
    assert_eq!(
        at(2.0)
            .evaluator(Analysis::Exact)
            .unwrap()
            .exact_strategy()
            .as_deref(),
        Some("closed-k1 m = 2")
    );
    let th = [db(-5.0), 1.0, db(5.0)];
    let p15 = ev.coverage(&th).unwrap();
    let p1 = at(1.0).coverage_probability(Analysis::Exact, &th).unwrap();
    for (a, b) in p15.iter().zip(&p1) {
        assert!(
            (a - b).abs() > 1e-3,
            "m = 1.5 gives the m = 1 curve: {a} vs {b}"
        );
    }
}

#[test]
fn closed_k1_form_agrees_with_the_general_route_up_to_its_limit() {
    // The two k = 1 routes share only the interference table: the closed form uses exact
    // Laplace derivatives, the general one a T grid and Euler inversion.
    for m in [1u32, 3, MAX_CLOSED_K1_M] {
        let net = Network::builder()
            .k(1)
            .nakagami(f64::from(m), 1.0)
            .build()
            .unwrap();
        let th = [0.1, 1.0, 10.0];
        let general = net.exact_coverage_curve(&th).unwrap();
        for (&g, p) in th.iter().zip(&general) {
            let closed = net.exact_coverage_k1(m, g).unwrap();
            assert!(
                (p - closed).abs() < 1e-5,
                "m = {m}, γ = {g}: {p} vs {closed}"
            );
        }
    }
}

#[test]
fn general_route_matches_the_closed_k1_form_coverage_and_rate() {
    // k = 1, m = 2: the closed form (exact Laplace derivatives, no T grid, no inversion;
    // its rate as a threshold integral over graded panels) against the general route (T
    // grid, Euler inversion; the rate as one logistic convolution per u node).
    let net = Network::builder().k(1).build().unwrap();
    let th: Vec<f64> = (-10..=30).step_by(4).map(|d| db(f64::from(d))).collect();
    let general = net.exact_coverage_curve(&th).unwrap();
    let mut worst: f64 = 0.0;
    for (&g, p) in th.iter().zip(&general) {
        let closed = net.exact_coverage_k1(2, g).unwrap();
        worst = worst.max((p - closed).abs());
    }
    eprintln!("k = 1 coverage: worst |general − closed| = {worst:e}");
    // Measured: 5.1e-6 at −6 dB (the general route's T grid and inversion), ≤ 2e-6
    // elsewhere.
    assert!(worst < 1e-5, "{worst}");
    let ev = net.evaluator(Analysis::Exact).unwrap();
    assert_eq!(ev.exact_strategy().as_deref(), Some("closed-k1 m = 2"));
    let (closed_rate, end) = ev.rate_by_thresholds(14).unwrap();
    let general_rate = ev.ergodic_rate().unwrap();
    eprintln!("k = 1 rate: closed {closed_rate} general {general_rate} (tail {end:e})");
    // Measured: 3e-9.
    assert!(end < 1e-6 && (general_rate - closed_rate).abs() < 1e-6);
}

#[test]
fn general_route_matches_the_closed_k1_form_where_scales_spread() {
    // Heights from 0 (or a low fixed height) at large α: the single-UAV amplitude scales
    // spread over orders of magnitude, so the T grid holds narrow components (moment and
    // cell-mass representation) beside resolved ones with their endpoint correction; the
    // closed k = 1 form (exact Laplace derivatives, no T grid) is the independent check.
    // Before those two representations the grid refused the first two networks.
    let cases = [
        (
            5.73,
            5.4,
            1u32,
            HeightLaw::Uniform {
                min: 0.0,
                max: 200.0,
            },
            2617.0,
        ),
        (
            4.96,
            12.2,
            3,
            HeightLaw::Uniform {
                min: 0.0,
                max: 200.0,
            },
            2018.0,
        ),
        (3.5, 34.7, 1, HeightLaw::Fixed(57.7), 1134.0),
    ];
    let th: Vec<f64> = [-10.0, -5.0, 0.0, 5.0, 10.0, 20.0].map(db).to_vec();
    let mut answered = 0;
    for (alpha, lambda, m, heights, radius) in cases {
        let net = Network::builder()
            .alpha(alpha)
            .density_per_km2(lambda)
            .nakagami(f64::from(m), 1.0)
            .k(1)
            .heights(heights)
            .disk(radius)
            .build()
            .unwrap();
        let general = match net.exact_coverage_curve(&th) {
            Ok(v) => v,
            Err(e) => {
                // Where the grid cannot resolve the coverage functional it must say so.
                eprintln!("α = {alpha}, m = {m}: {e}");
                assert!(matches!(e, Error::Quadrature { .. }), "{e}");
                continue;
            }
        };
        answered += 1;
        let mut worst: f64 = 0.0;
        for (&g, p) in th.iter().zip(&general) {
            worst = worst.max((p - net.exact_coverage_k1(m, g).unwrap()).abs());
        }
        eprintln!("α = {alpha}, m = {m}: worst |general − closed| = {worst:e}");
        assert!(worst < 2e-5, "α = {alpha}, m = {m}: {worst}");
    }
    eprintln!("{answered} of 3 answered");
    assert!(answered >= 1);
}

#[test]
fn rate_by_convolution_matches_the_threshold_integral() {
    // k = 4 (the paper's defaults), a non-integer m at k = 2, and fig8's α = 4 at
    // λ = 8 /km² (where the rate's widenings at a fixed grid size once put it 9.3e-5 nats
    // below this integral): the one-sweep rate against ∫ P(SIR > e^t − 1) dt over the same
    // route's coverage curve.
    for net in [
        Network::builder().build().unwrap(),
        Network::builder().k(2).nakagami(1.5, 1.0).build().unwrap(),
        Network::builder()
            .alpha(4.0)
            .density_per_km2(8.0)
            .build()
            .unwrap(),
    ] {
        let ev = net.evaluator(Analysis::Exact).unwrap();
        assert_eq!(ev.exact_strategy().as_deref(), Some("grid"));
        let fast = ev.ergodic_rate().unwrap();
        let (by_thresholds, end) = ev.rate_by_thresholds(14).unwrap();
        eprintln!(
            "k = {}: rate {fast} vs threshold integral {by_thresholds}",
            net.k()
        );
        assert!(end < 1e-6);
        assert!(
            (fast - by_thresholds).abs() < 1e-5,
            "{fast} vs {by_thresholds}"
        );
    }
}

#[test]
fn rate_tail_check_never_claims_more_than_the_exact_coverage() {
    // The check that lets the exact rate skip its first pass, against the route's own
    // P(SIR > x) (an independent computation: inversions and T grids, where the check's
    // lower bound has neither) at x = 30, 50 and 60 dB (the top of the accepted range,
    // just below e¹⁴ − 1), on the paper's network (tails ≪ 1e-6: the first pass is kept)
    // and on a heavy-tailed corner (heights from 0, α = 5.9, m = 0.6, λ = 100 /km², k = 4,
    // where it must fire to be of use): it may never say "above p + 5e-6" (the route's
    // accuracy), and on the corner its bound is within a factor 10 (measured ~3).
    let corner = Network::builder()
        .alpha(5.9)
        .density_per_km2(100.0)
        .nakagami(0.6, 1.0)
        .heights(crate::HeightLaw::Uniform {
            min: 0.0,
            max: 300.0,
        })
        .build()
        .unwrap();
    let xs = [1e3, 1e5, 1e6];
    for (net, heavy) in [(Network::builder().build().unwrap(), false), (corner, true)] {
        let ev = net.evaluator(Analysis::Exact).unwrap();
        let cover = ev.coverage(&xs).unwrap();
        for (&x, &p) in xs.iter().zip(&cover) {
            eprintln!("heavy = {heavy}, x = {x:e}: coverage {p:e}");
            assert!(
                !net.rate_tail_exceeds(x, p + 5e-6).unwrap(),
                "x = {x}, p = {p}"
            );
            if heavy {
                assert!(
                    net.rate_tail_exceeds(x, 0.1 * p).unwrap(),
                    "x = {x}, p = {p}"
                );
            }
        }
        let skip = net
            .rate_tail_exceeds(14f64.exp_m1(), RATE_SKIP_MARGIN * RATE_TAIL_TOLERANCE)
            .unwrap();
        assert_eq!(skip, heavy);
    }
}

#[test]
fn large_m_gives_finite_values() {
    for m in [20.0, 50.0] {
        let net = Network::builder().nakagami(m, 1.0).build().unwrap();
        let ev = net.evaluator(Analysis::Exact).unwrap();
        let p = ev.coverage(&[db(-10.0), 1.0, db(10.0)]).unwrap();
        assert!(
            p[0] > 0.99 && p[0] >= p[1] && p[1] >= p[2],
            "m = {m}: {p:?}"
        );
        match ev.ergodic_rate() {
            Ok(r) => assert!(r.is_finite() && r > 0.5, "m = {m}: rate {r}"),
            Err(e) => assert!(matches!(e, Error::Quadrature { .. }), "m = {m}: {e}"),
        }
    }
}

/// The default analysis does not change route as m grows to the network's limit 100: at
/// m = 50 and m = 100 `best` is the exact analysis (main refused m > 50 and `best` jumped
/// to conditional-gamma: 0.9424 against the simulation's 0.9899 at 0 dB), and the two
/// values are as close as the physics makes them (0.98857 and 0.98952 measured, the
/// simulation 0.98861 ± 0.00015 and 0.98941 ± 0.00015 at 2·10⁶ drops).
#[test]
fn best_is_exact_up_to_the_network_limit_of_m_and_does_not_jump() {
    let at = |m: f64| Network::builder().nakagami(m, 1.0).build().unwrap();
    let mut values = Vec::new();
    for m in [50.0, 100.0] {
        let ev = at(m).best_evaluator().unwrap();
        assert_eq!(ev.analysis(), Analysis::Exact, "m = {m}");
        values.push(ev.coverage(&[1.0]).unwrap()[0]);
    }
    assert!((values[0] - 0.98857).abs() < 2e-4, "{values:?}");
    assert!((values[1] - 0.98952).abs() < 2e-4, "{values:?}");
}

#[test]
fn tiny_and_zero_heights_give_values_or_typed_errors_quickly() {
    let t0 = std::time::Instant::now();
    let fixed_tiny = Network::builder()
        .heights(HeightLaw::Fixed(1e-9))
        .build()
        .unwrap();
    // Serving UAVs almost on the ground make T heavy-tailed: either a value (the
    // simulation gives ≈ 1) or the route's typed error that the truncation is not resolved.
    match fixed_tiny.coverage_probability(Analysis::Exact, &[db(-5.0), 1.0, db(10.0)]) {
        Ok(p) => assert!(p[0] > 0.9, "{p:?}"),
        Err(e) => assert!(matches!(e, Error::Quadrature { .. }), "{e}"),
    }
    let zero = Network::builder()
        .heights(HeightLaw::Uniform {
            min: 0.0,
            max: 300.0,
        })
        .build()
        .unwrap();
    assert_eq!(zero.best_analysis(), Analysis::Exact);
    match zero.coverage_probability(Analysis::Exact, &[1.0]) {
        Ok(p) => assert!((0.0..=1.0).contains(&p[0])),
        Err(e) => assert!(matches!(e, Error::Quadrature { .. }), "{e}"),
    }
    for a in [Analysis::ConditionalGamma, Analysis::PAPER] {
        assert!(
            matches!(zero.evaluator(a), Err(Error::Unsupported { .. })),
            "{}",
            a.name()
        );
        let tiny = zero
            .to_builder()
            .heights(HeightLaw::Uniform {
                min: 1e-9,
                max: 300.0,
            })
            .build()
            .unwrap();
        assert!(matches!(tiny.evaluator(a), Err(Error::Unsupported { .. })));
    }
    assert!(t0.elapsed().as_secs_f64() < 60.0, "{:?}", t0.elapsed());
}

#[test]
fn rate_follows_the_short_drop_convention() {
    // μ = λπR² ≈ 2.8: P(N ≤ 4) ≈ 0.85, the rate is infinite in the model.
    let small = Network::builder()
        .disk(300.0)
        .density_per_km2(10.0)
        .build()
        .unwrap();
    let ev = small.evaluator(Analysis::Exact).unwrap();
    assert!(matches!(ev.ergodic_rate(), Err(Error::Divergent { .. })));
    // The coverage is still defined (short drops are outages).
    let p = ev.coverage(&[1.0]).unwrap()[0];
    assert!(p < 1.0 - small.at_most_probability(3) + 1e-9);
    let plane = Network::builder().region(Region::Plane).build().unwrap();
    assert!(
        plane
            .evaluator(Analysis::ConditionalGamma)
            .unwrap()
            .ergodic_rate()
            .is_ok()
    );
}

#[test]
fn exact_route_has_no_densities_and_says_so() {
    let net = Network::builder().build().unwrap();
    let ev = net.evaluator(Analysis::Exact).unwrap();
    assert!(matches!(
        ev.density(Quantity::Sir, &[1.0]),
        Err(Error::Unsupported { .. })
    ));
    let cg = net.evaluator(Analysis::ConditionalGamma).unwrap();
    assert!(cg.density(Quantity::Sir, &[-1.0]).is_err());
    let d = cg.density(Quantity::Sir, &[0.5, 2.0]).unwrap();
    assert!(d.iter().all(|v| v.is_finite() && *v > 0.0));
}
