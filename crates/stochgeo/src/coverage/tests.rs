//! Unit tests of `coverage` (a sibling file: the module itself holds no test code).

use super::*;

fn t3() -> Theorem3 {
    let net = Network::builder().build().unwrap();
    net.theorem3(SignalFit::Corrected, InterferenceFit::Campbell)
        .unwrap()
}

#[test]
fn conditional_densities_integrate_to_one() {
    let net = Network::builder().build().unwrap();
    for q in [Quantity::Signal, Quantity::Interference, Quantity::Sir] {
        let scale = match q {
            Quantity::Signal => 3e-6,
            Quantity::Interference => 1e-6,
            Quantity::Sir => 3.0,
        };
        let total = Theorem3::integrate_log(
            "t",
            |x| net.density(Analysis::ConditionalGamma, q, x),
            scale,
        )
        .unwrap();
        assert!((total - 1.0).abs() < 1e-6, "{q:?}: {total}");
    }
}

#[test]
fn adr_routes_agree_and_adr1_misses_a_factor() {
    let t = t3();
    let (a, b, c) = (
        crate::reference::ergodic_rate_double(&t).unwrap(),
        crate::reference::ergodic_rate_pcf(&t).unwrap(),
        t.ergodic_rate().unwrap(),
    );
    assert!(((a - b) / a).abs() < 1e-6, "{a} vs {b}");
    assert!(((a - c) / a).abs() < 1e-8, "{a} vs {c}");
    assert!(t.adr1_missing_factor() > 1.0);
}

/// Gamma-parameter pairs spanning the variants' range (shapes 0.5…40, scales as in the
/// paper's network and far from it).
fn parameter_grid() -> Vec<Theorem3> {
    let mut out = Vec::new();
    for &nu in &[0.5, 1.0, 2.3, 6.06, 15.0, 40.0] {
        for &nu_i in &[0.5, 1.0, 1.91, 4.6, 12.06, 40.0] {
            for &(theta, theta_i) in &[(2.8e-4, 8.6e-8), (1.0, 1.0), (3.0e-4, 1.0e-5)] {
                out.push(Theorem3 {
                    signal: GammaParams::checked("t", nu, theta).unwrap(),
                    interference: GammaParams::checked("t", nu_i, theta_i).unwrap(),
                });
            }
        }
    }
    out
}

#[test]
fn fixed_rule_coverage_matches_adaptive_quadrature() {
    let mut worst = 0.0f64;
    for t in parameter_grid() {
        // Thresholds around the SIR's own scale, from far below to far above.
        let z0 = t.sir_scale();
        for f in [1e-4, 0.01, 0.3, 1.0, 3.0, 30.0, 1e3] {
            let g = z0 * f;
            let (a, b) = (
                t.coverage(g).unwrap(),
                crate::reference::coverage_adaptive(&t, g).unwrap(),
            );
            worst = worst.max((a - b).abs());
            assert!((a - b).abs() < 1e-10, "{t:?} γ = {g}: {a} vs {b}");
        }
    }
    eprintln!("worst |fixed − adaptive| coverage: {worst:e}");
}

#[test]
fn coverage_over_the_signal_matches_the_other_form_and_the_adaptive_reference() {
    // Where both forms apply (ν′ ≥ 0.5): the same probability by two different rules.
    let mut worst = 0.0f64;
    for t in parameter_grid() {
        let z0 = t.sir_scale();
        for f in [0.01, 1.0, 30.0] {
            let w = Work::unbounded();
            let a = t.coverage_over_interference(z0 * f, &w).unwrap();
            let b = t.coverage_over_signal(z0 * f, &w).unwrap();
            worst = worst.max((a - b).abs());
            assert!((a - b).abs() < 1e-10, "{t:?} γ = {}: {a} vs {b}", z0 * f);
        }
    }
    eprintln!("worst |over Y − over X| coverage: {worst:e}");
    // Small ν′ (a CoMP set reaching the disk's edge), where only the form over the signal
    // is within budget: against adaptive quadrature over ln y.
    for &nu_i in &[1e-3, 0.004, 0.02, 0.1, 0.45] {
        for &nu in &[0.6, 2.3, 15.0] {
            let t = Theorem3 {
                signal: GammaParams::checked("t", nu, 2.8e-4).unwrap(),
                interference: GammaParams::checked("t", nu_i, 8.6e-8).unwrap(),
            };
            for f in [1e-3, 0.1, 1.0, 10.0, 1e3] {
                let g = t.sir_scale() * f;
                let a = t.coverage(g).unwrap();
                let b = crate::reference::coverage_adaptive(&t, g).unwrap();
                assert!(
                    (a - b).abs() < 1e-10,
                    "ν = {nu}, ν′ = {nu_i}, γ = {g}: {a} vs {b}"
                );
            }
        }
    }
}

#[test]
fn degenerate_shapes_and_spent_budgets_are_typed_errors() {
    let t = Theorem3 {
        signal: GammaParams::checked("t", 6e-4, 1e-3).unwrap(),
        interference: GammaParams::checked("t", 4e-3, 1e-14).unwrap(),
    };
    assert!(matches!(t.coverage(1.0), Err(Error::Unsupported { .. })));
    let ok = t3();
    let w = Work::new("test budget", 10);
    assert!(matches!(
        ok.coverage_charged(1.0, &w),
        Err(Error::Budget { budget: 10, .. })
    ));
    assert!(matches!(
        ok.ergodic_rate_charged(&Work::new("test budget", 10)),
        Err(Error::Budget { .. })
    ));
    assert!(matches!(
        ok.sir_pdf_charged(1.0, &Work::new("test budget", 10)),
        Err(Error::Budget { .. })
    ));
}

/// The network the cli's fuzz test found (α = 4.95, λ = 1.52 /km², m = 4.14, Ω = 2.80,
/// heights 2.4–118 m, R = 1039 m, k = 2): as r_k grows the serving distances' d^{−α/2}
/// become so heavy-tailed that the conditional signal fit has ν ≈ 6e-4, and at the disk's
/// edge the interference's ν′ → 0 too. The constructor refuses it, naming the shapes.
#[test]
fn conditional_gamma_refuses_degenerate_fits_at_construction() {
    let net = Network::builder()
        .alpha(4.951188162323891)
        .density_per_km2(1.524414378747311)
        .nakagami(4.142354229451672, 2.797706660990674)
        .heights(crate::HeightLaw::Uniform {
            min: 2.3965650696333007,
            max: 117.88997851221478,
        })
        .disk(1038.794907631404)
        .k(2)
        .build()
        .unwrap();
    let t = net.conditional_theorem3(4.0).unwrap();
    assert!(t.signal.shape < MIN_RULE_SHAPE, "{t:?}");
    match net.evaluator(Analysis::ConditionalGamma) {
        Err(Error::Unsupported { route, reason }) => {
            assert_eq!(route, "conditional-gamma");
            assert!(
                reason.contains("ν = ") && reason.contains("exact route"),
                "{reason}"
            );
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn conditional_gamma_on_a_small_disk_memo_is_transparent() {
    // λπR² = 40 < k + 30√k + 80: the adaptive route over u_k runs, one integral per
    // threshold sharing one memo of the conditional laws' coverages; it must give the bits
    // of separate, uncached integrals. Fewer interferers than on a large disk: higher.
    let small = Network::builder()
        .k(2)
        .disk((40.0 / (16e-6 * std::f64::consts::PI)).sqrt())
        .build()
        .unwrap();
    let th = [0.1, 1.0, 10.0];
    let p = small.conditional_gamma_coverage(&th).unwrap();
    let large = small.to_builder().disk(1e5).build().unwrap();
    let q = large.conditional_gamma_coverage(&th).unwrap();
    for ((&a, &b), &g) in p.iter().zip(&q).zip(&th) {
        let separate = small
            .expect_over_uk_adaptive("t", |u| small.conditional_theorem3(u)?.coverage(g))
            .unwrap();
        assert_eq!(a.to_bits(), separate.to_bits(), "γ = {g}");
        assert!(a > b, "γ = {g}: {a} vs {b}");
    }
}

#[test]
fn fixed_rule_rate_matches_three_independent_routes() {
    let mut worst = 0.0f64;
    for t in parameter_grid() {
        let a = t.ergodic_rate().unwrap();
        let b = crate::reference::ergodic_rate_by_coverage(&t).unwrap();
        let d = crate::reference::ergodic_rate_double(&t).unwrap();
        let c = crate::reference::ergodic_rate_pcf(&t).unwrap();
        worst = worst.max(((a - d) / d).abs());
        assert!(
            ((a - b) / b).abs() < 1e-8,
            "{t:?}: {a} vs {b} (coverage integral)"
        );
        assert!(((a - d) / d).abs() < 1e-8, "{t:?}: {a} vs {d} (Eq: ADR)");
        // The adaptive Eq: ADR1 route degrades at extreme shapes (1.7e-6 at ν = 40,
        // ν′ = 0.5, where the three routes above agree to 1e-9); 1e-9 elsewhere.
        let tol = if t.signal.shape > 15.0 { 5e-6 } else { 1e-9 };
        assert!(((a - c) / c).abs() < tol, "{t:?}: {a} vs {c} (Eq: ADR1)");
    }
    eprintln!("worst relative |fixed − Eq: ADR| rate: {worst:e}");
}

#[test]
fn sir_pdf_integrates_to_one_and_matches_coverage() {
    let t = t3();
    let total = Theorem3::integrate_log("t", |z| t.sir_pdf(z), t.sir_scale()).unwrap();
    assert!((total - 1.0).abs() < 1e-8);
    let g = 2.0;
    let tail =
        crate::numerics::integrate_to_infinity("t", |z| t.sir_pdf(z).unwrap(), g, 5.0, 1e-11, 0.0)
            .unwrap();
    assert!((tail - t.coverage(g).unwrap()).abs() < 1e-8);
}

#[test]
fn coverage_is_a_decreasing_probability_in_every_variant() {
    let net = Network::builder().build().unwrap();
    let th: Vec<f64> = [-10.0, -5.0, 0.0, 5.0, 10.0, 20.0]
        .iter()
        .map(|db: &f64| 10f64.powf(db / 10.0))
        .collect();
    for a in Analysis::all() {
        if a == Analysis::Exact {
            continue;
        }
        let p = net.coverage_probability(a, &th).unwrap();
        assert!(p.iter().all(|x| (0.0..=1.0).contains(x)), "{}", a.name());
        assert!(p.windows(2).all(|w| w[1] <= w[0]), "{}: {p:?}", a.name());
    }
}

#[test]
fn tabulated_laplace_functional_matches_adaptive_reference() {
    for net in [
        Network::builder().k(1).nakagami(3.0, 1.0).build().unwrap(),
        Network::builder()
            .k(1)
            .nakagami(2.0, 1.5)
            .alpha(2.4)
            .region(crate::Region::Plane)
            .build()
            .unwrap(),
    ] {
        for &u in &[0.05, 1.0, 4.0] {
            for &s in &[1e3, 1e6, 1e8] {
                let t = InterferenceTable::new(&net, u, s).unwrap();
                let a = t.log_laplace(s, 2);
                let b = net.log_laplace_derivatives(s, u, 2).unwrap();
                for j in 0..3 {
                    assert!(
                        ((a[j] - b[j]) / b[j]).abs() < 1e-9,
                        "u={u} s={s} j={j}: {} vs {}",
                        a[j],
                        b[j]
                    );
                }
            }
        }
    }
}

#[test]
fn general_exact_route_reproduces_the_k1_closed_route() {
    // The grid/inversion route (built for k > 1) against the k = 1 route, which uses
    // neither a grid nor a Laplace inversion.
    let net = Network::builder().k(1).build().unwrap();
    let th = [0.1, 1.0, 3.0, 10.0];
    let general = net.exact_coverage_curve(&th).unwrap();
    let mut fails = Vec::new();
    for (&g, p) in th.iter().zip(&general) {
        let k1 = net.exact_coverage_k1(2, g).unwrap();
        eprintln!("γ = {g}: grid {p} vs closed {k1} diff {:e}", p - k1);
        if (p - k1).abs() >= 1e-5 {
            fails.push(g);
        }
    }
    assert!(fails.is_empty(), "{fails:?}");
}

#[test]
fn andrews_baccelli_ganti_from_the_exact_route() {
    let net = Network::builder()
        .k(1)
        .nakagami(1.0, 1.0)
        .heights(crate::HeightLaw::Fixed(0.0))
        .alpha(4.0)
        .region(crate::Region::Plane)
        .build()
        .unwrap();
    for db in [-10.0, -5.0, 0.0, 5.0, 10.0, 20.0] {
        let g: f64 = 10f64.powf(db / 10.0);
        let abg = 1.0 / (1.0 + g.sqrt() * (std::f64::consts::FRAC_PI_2 - (1.0 / g.sqrt()).atan()));
        let p = net.coverage_probability(Analysis::Exact, &[g]).unwrap()[0];
        assert!((p - abg).abs() < 1e-8, "{db} dB: {p} vs {abg}");
    }
}
