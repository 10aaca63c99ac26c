//! Unit tests of `lemmas` (a sibling file: the module itself holds no test code).

use super::*;

#[test]
fn literal_signal_matches_printed_formula() {
    // Eq: T-para1 / T-para2 evaluated term by term, as printed.
    let net = Network::builder().build().unwrap();
    let m: f64 = 2.0;
    let a = net.alpha();
    let mu1: Vec<f64> = (1..=4).map(|n| net.moment(n, a / 2.0).unwrap()).collect();
    let mu2: Vec<f64> = (1..=4).map(|n| net.moment(n, a).unwrap()).collect();
    let s1: f64 = mu1.iter().sum();
    let bracket: f64 = mu2.iter().sum::<f64>()
        + (0..4)
            .flat_map(|i| (0..4).map(move |j| (i, j)))
            .filter(|(i, j)| i != j)
            .map(|(i, j)| mu1[i] * mu1[j])
            .sum::<f64>();
    let g = (ln_gamma(m) - ln_gamma(m + 0.5)).exp();
    let nu = s1 * s1 / (m * g * g * bracket - s1 * s1);
    let theta = (m * 1.0f64).sqrt() * g / s1 * bracket - (1.0 / g) * (1.0 / m).sqrt() * s1;
    let p = net.signal_gamma(SignalFit::Literal).unwrap();
    assert!(((p.shape - nu) / nu).abs() < 1e-12 && ((p.scale - theta) / theta).abs() < 1e-12);
}

#[test]
fn log_rule_expectation_over_uk_matches_adaptive_quadrature() {
    // Every k, both fixed and spread heights, zero heights (singular at u = 0 in u), and a
    // conditional coverage: the fixed rule against adaptive Gauss–Kronrod.
    for k in [1, 2, 4, 7] {
        for heights in [
            crate::HeightLaw::default(),
            crate::HeightLaw::Fixed(120.0),
            crate::HeightLaw::Fixed(0.0),
        ] {
            let net = Network::builder()
                .k(k)
                .heights(heights.clone())
                .build()
                .unwrap();
            let conditional_coverage =
                |u: f64| net.conditional_theorem3(u).and_then(|t| t.coverage(1.0));
            let fns: [&dyn Fn(f64) -> Result<f64>; 4] = [
                &|u| net.interference_mean_var_given(u).map(|v| v.0),
                &|u| net.interference_mean_var_given(u).map(|v| v.1),
                &|u| Ok((-0.3 * u).exp() / (1.0 + u)),
                &conditional_coverage,
            ];
            for (c, f) in fns.iter().enumerate() {
                if k == 1 && heights == crate::HeightLaw::Fixed(0.0) {
                    // E[u^{1−α}] = ∞: the fit reports it.
                    assert!(matches!(
                        net.excluded_interference_moments(),
                        Err(Error::Divergent { .. })
                    ));
                    continue;
                }
                if c == 3 && k > 1 && heights == crate::HeightLaw::Fixed(0.0) {
                    // Zero heights inside r_k: the conditional signal law diverges.
                    continue;
                }
                if k == 2 && heights == crate::HeightLaw::Fixed(0.0) {
                    // u^{−0.8} at u = 0: both routes are the adaptive one here.
                    continue;
                }
                let a = net.expect_over_uk("t", f).unwrap();
                let b = net.expect_over_uk_adaptive("t", f).unwrap();
                assert!(
                    ((a - b) / b).abs() < 1e-10,
                    "k = {k}, {heights:?}, function {c}: {a} vs {b}"
                );
            }
        }
    }
}

#[test]
fn radial_integral_keeps_its_accuracy_at_the_disk_edge() {
    // ∫_{r0}^{R} r (r² + h²)^{−β/2} dr against adaptive quadrature, r0 up to 1e-10·R from
    // the edge (where the difference of powers cancelled).
    let big_r = 1038.8;
    for &h in &[0.0, 2.4, 120.0] {
        for &beta in &[2.0, 4.95, 9.9] {
            for &gap in &[0.5, 1e-3, 1e-6, 1e-10] {
                let r0 = big_r * (1.0 - gap);
                let a = Network::radial_integral(h, beta, r0, big_r);
                let b = crate::numerics::integrate(
                    "t",
                    |r| r * (r * r + h * h).powf(-beta / 2.0),
                    r0,
                    big_r,
                    1e-13,
                    0.0,
                )
                .unwrap();
                assert!(
                    ((a - b) / b).abs() < 1e-9,
                    "h={h} β={beta} gap={gap}: {a} vs {b}"
                );
            }
        }
    }
}

#[test]
fn campbell_and_literal_interference() {
    // Fixed height h on the plane: closed forms E[I] = 2πλΩ h^{2−α}/(α−2),
    // Var[I] = 2πλΩ²(m+1)/m · h^{2−2α}/(2α−2).
    let h: f64 = 100.0;
    let net = Network::builder()
        .heights(crate::HeightLaw::Fixed(h))
        .region(crate::Region::Plane)
        .build()
        .unwrap();
    let (lam, a, m) = (net.lambda(), net.alpha(), 2.0);
    let mean = 2.0 * std::f64::consts::PI * lam * h.powf(2.0 - a) / (a - 2.0);
    let var =
        2.0 * std::f64::consts::PI * lam * (m + 1.0) / m * h.powf(2.0 - 2.0 * a) / (2.0 * a - 2.0);
    let c = net.interference_gamma(InterferenceFit::Campbell).unwrap();
    assert!(((c.shape - mean * mean / var) / c.shape).abs() < 1e-12);
    assert!(((c.scale - var / mean) / c.scale).abs() < 1e-12);
    // The printed ν′ carries an extra factor m/Ω.
    let l = net.interference_gamma(InterferenceFit::Literal).unwrap();
    assert!((l.shape / c.shape - m).abs() < 1e-12);
    assert!((l.scale / c.scale - 1.0).abs() < 1e-12);
    // Excluding the serving UAVs lowers the mean interference.
    let e = net.interference_gamma(InterferenceFit::Excluded).unwrap();
    assert!(e.mean() < c.mean());
    // α ≤ 2 on the plane cannot be built; zero height from r = 0 diverges.
    let zero = Network::builder()
        .heights(crate::HeightLaw::Fixed(0.0))
        .region(crate::Region::Plane)
        .build()
        .unwrap();
    assert!(matches!(
        zero.interference_gamma(InterferenceFit::Campbell),
        Err(Error::Divergent { .. })
    ));
    assert!(zero.interference_gamma(InterferenceFit::Excluded).is_ok());
}
