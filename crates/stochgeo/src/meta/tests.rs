//! Tests of the analytic moments against Haenggi's closed form, the exact route and an
//! independent differentiation of the two-copy Laplace functional.

use super::*;
use crate::{Analysis, HeightLaw, Network, Region};
use num_complex::Complex64;

/// ₂F₁(b, −δ; 1 − δ; −θ) by Pfaff's transformation ₂F₁(a, b; c; z) =
/// (1 − z)^{−a}·₂F₁(a, c − b; c; z/(z − 1)), here (1 + θ)^{−b}·₂F₁(b, 1; 1 − δ; θ/(1 + θ)),
/// whose Gauss series Σ (b)_n/(1 − δ)_n w^n converges for every θ > 0 (w < 1): an evaluation
/// independent of the library's tables and quadratures, for complex b.
fn hyp2f1_haenggi(b: Complex64, delta: f64, theta: f64) -> Complex64 {
    let w = theta / (1.0 + theta);
    let (mut term, mut sum) = (Complex64::new(1.0, 0.0), Complex64::new(1.0, 0.0));
    for n in 0..20_000 {
        let nf = f64::from(n);
        term *= (b + nf) / (1.0 - delta + nf) * w;
        sum += term;
        if term.norm() < 1e-17 * sum.norm() && n > 10 {
            break;
        }
    }
    sum * (-b * (1.0 + theta).ln()).exp()
}

/// Haenggi (2016), Theorem 2 (Rayleigh cellular network, nearest BS, infinite plane):
/// M_b = 1/₂F₁(b, −δ; 1 − δ; −θ), δ = 2/α.
fn haenggi(b: Complex64, alpha: f64, theta: f64) -> Complex64 {
    1.0 / hyp2f1_haenggi(b, 2.0 / alpha, theta)
}

/// Haenggi's model in ours: k = 1, Rayleigh (m = 1), every UAV at height 0, the plane.
fn haenggi_network(alpha: f64) -> Network {
    Network::builder()
        .k(1)
        .nakagami(1.0, 1.0)
        .alpha(alpha)
        .heights(HeightLaw::Fixed(0.0))
        .region(Region::Plane)
        .build()
        .unwrap()
}

/// The analysis reproduces Haenggi's closed form to 1e-4 (measured: ~1e-9) at (α, θ, b)
/// triples across exponents, thresholds and orders, the mean local delay included.
#[test]
fn moments_reproduce_haenggis_closed_form() {
    let cases: [(f64, f64, i32); 8] = [
        (4.0, 1.0, 1),
        (4.0, 1.0, 2),
        (3.0, 0.5, 3),
        (2.5, 2.0, 4),
        (3.0, 10.0, 2),
        (4.0, 0.3, -1),
        (3.0, 0.2, -1),
        (6.0, 0.05, 4),
    ];
    let mut worst: f64 = 0.0;
    for (alpha, theta, b) in cases {
        let meta = MetaAnalysis::new(&haenggi_network(alpha)).unwrap();
        let got = meta.moments(&[theta], &[b]).unwrap()[0][0];
        let want = haenggi(Complex64::new(f64::from(b), 0.0), alpha, theta).re;
        let err = (got - want).abs();
        eprintln!("α = {alpha}, θ = {theta}, b = {b}: {got} vs Haenggi {want} (|Δ| = {err:e})");
        assert!(
            err < 1e-4 * want.max(1.0),
            "α = {alpha}, θ = {theta}, b = {b}"
        );
        worst = worst.max(err / want.max(1.0));
    }
    eprintln!("worst |Δ| against Haenggi: {worst:e}");
}

/// M_{−1} is infinite for θ ≥ (1 − δ)/δ (Haenggi 2016, Sec. III-C): a typed error there.
#[test]
fn mean_local_delay_diverges_beyond_haenggis_threshold() {
    let meta = MetaAnalysis::new(&haenggi_network(4.0)).unwrap();
    // δ = 1/2: finite iff θ < 1.
    assert!(meta.moments(&[0.9], &[-1]).is_ok());
    let e = meta.moments(&[1.2], &[-1]).unwrap_err();
    assert!(matches!(e, crate::Error::Divergent { .. }), "{e}");
}

/// The imaginary moments against Haenggi's closed form with complex b.
#[test]
fn imaginary_moments_reproduce_haenggis_closed_form() {
    let meta = MetaAnalysis::new(&haenggi_network(4.0)).unwrap();
    let ts = [0.1, 1.0, 5.0, 30.0];
    let got = meta.imaginary_moments(1.0, &ts).unwrap();
    for (&t, g) in ts.iter().zip(&got) {
        let want = haenggi(Complex64::new(0.0, t), 4.0, 1.0);
        assert!((g - want).norm() < 1e-6, "t = {t}: {g} vs {want}");
    }
}

/// M_1 of the closed form equals the exact route's coverage (to 1e-6; measured ~1e-12) on
/// the paper's disk, for m = 1, 2, 4, with uniform and fixed heights.
#[test]
fn first_moment_is_the_exact_coverage() {
    for (m, heights) in [
        (
            2.0,
            HeightLaw::Uniform {
                min: 50.0,
                max: 300.0,
            },
        ),
        (1.0, HeightLaw::Fixed(100.0)),
        (
            4.0,
            HeightLaw::Uniform {
                min: 5.0,
                max: 150.0,
            },
        ),
    ] {
        let net = Network::builder()
            .k(1)
            .nakagami(m, 1.0)
            .heights(heights)
            .build()
            .unwrap();
        let th = [0.1, 1.0, 10.0];
        let meta = MetaAnalysis::new(&net).unwrap();
        let m1 = &meta.moments(&th, &[1]).unwrap()[0];
        let cov = net.coverage_probability(Analysis::Exact, &th).unwrap();
        for (a, b) in m1.iter().zip(&cov) {
            assert!((a - b).abs() < 1e-6, "m = {m}: {a} vs {b}");
        }
    }
    // k > 1: M_1 is the exact route's coverage itself, higher orders are refused by name.
    let net = Network::builder().build().unwrap();
    let meta = MetaAnalysis::new(&net).unwrap();
    let m1 = meta.moments(&[1.0], &[1]).unwrap()[0][0];
    assert_eq!(
        m1,
        net.coverage_probability(Analysis::Exact, &[1.0]).unwrap()[0]
    );
    let e = meta.moments(&[1.0], &[2]).unwrap_err().to_string();
    assert!(e.contains("share the k - 1 inner serving UAVs"), "{e}");
}

/// M_2 at m = 2 (heights 0, plane) against an independent route: P_s = E[Q(2, κI) | Φ] =
/// L(κ) − κL′(κ) given Φ, so P_s² averaged over the PPP is
/// Σ_{i,j<2} (−κ)^{i+j} ∂^i_1 ∂^j_2 L_2(κ, κ), L_2(s_1, s_2) = exp(−Ψ_2) with
/// Ψ_2 = 2πλ∫ r [1 − (1 + s_1 p)^{−2}(1 + s_2 p)^{−2}] dr by adaptive quadrature and the
/// derivatives by central differences, averaged over u_1 ~ Exp(1).
#[test]
fn second_moment_matches_finite_differences_of_the_two_copy_functional() {
    let (alpha, theta) = (3.5, 1.0);
    let net = Network::builder()
        .k(1)
        .nakagami(2.0, 1.0)
        .alpha(alpha)
        .heights(HeightLaw::Fixed(0.0))
        .region(Region::Plane)
        .build()
        .unwrap();
    let got = MetaAnalysis::new(&net)
        .unwrap()
        .moments(&[theta], &[2])
        .unwrap()[0][0];
    // With heights 0 on the plane everything scales with u_1: κ p = m θ (r_1/r)^α/m = θ t^{−α/2}
    // with t = r²/r_1² ≥ 1, and Ψ_2 = u_1·ψ(σ_1, σ_2), σ_l = s_l/κ.
    let psi = |s1: f64, s2: f64| -> f64 {
        let g = |x: f64| {
            let t = x.exp();
            if !t.is_finite() {
                return 0.0;
            }
            // κp = θ t^{−α/2} (Ω/m = 1/2, κ = 2θ r_1^α): 1 − Π_l (1 + σ_l κp)^{−2}.
            let z = theta * t.powf(-alpha / 2.0);
            -(-2.0 * (s1 * z).ln_1p() - 2.0 * (s2 * z).ln_1p()).exp_m1() * t
        };
        crate::numerics::integrate_to_infinity("ψ₂ reference", g, 0.0, 1.0, 1e-13, 0.0).unwrap()
    };
    // E over u ~ Exp(1) of exp(−u ψ) = 1/(1 + ψ); the σ-derivatives of 1/(1 + ψ(σ)) at (1, 1)
    // give the moment: Σ_{i,j<2} (−1)^{i+j} ∂^i ∂^j [1/(1 + ψ)] (κ^{i+j} absorbed by σ).
    let f = |a: f64, b: f64| 1.0 / (1.0 + psi(a, b));
    let e = 1e-3;
    let f00 = f(1.0, 1.0);
    let f10 = (f(1.0 + e, 1.0) - f(1.0 - e, 1.0)) / (2.0 * e);
    let f11 = (f(1.0 + e, 1.0 + e) - f(1.0 + e, 1.0 - e) - f(1.0 - e, 1.0 + e)
        + f(1.0 - e, 1.0 - e))
        / (4.0 * e * e);
    let want = f00 - 2.0 * f10 + f11;
    eprintln!("M_2: closed form {got}, finite differences {want}");
    assert!((got - want).abs() < 1e-5, "{got} vs {want}");
}

/// Bad input: orders outside the set, thresholds outside the range, reliabilities outside
/// [0, 1] are typed errors naming the parameter; no NaN.
#[test]
fn bad_input_is_a_typed_error() {
    let meta = MetaAnalysis::new(&haenggi_network(4.0)).unwrap();
    for b in [0, 9, -2] {
        let e = meta.moments(&[1.0], &[b]).unwrap_err().to_string();
        assert!(e.contains("moment order b"), "{e}");
    }
    let e = meta.moments(&[1e7], &[1]).unwrap_err().to_string();
    assert!(e.contains("threshold"), "{e}");
    let e = beta_approximation(0.5, 0.3, &[1.5])
        .unwrap_err()
        .to_string();
    assert!(e.contains("reliability"), "{e}");
    assert!(beta_approximation(0.5, 0.2, &[0.5]).is_err()); // M_2 < M_1²: no law
    let e = meta.gil_pelaez(1.0, &[-0.1]).unwrap_err().to_string();
    assert!(e.contains("reliability"), "{e}");
    // m = 2 has no imaginary moments.
    let m2 = MetaAnalysis::new(&Network::builder().k(1).build().unwrap()).unwrap();
    assert!(m2.imaginary_moments(1.0, &[1.0]).is_err() && m2.moments(&[1.0], &[-1]).is_err());
}

/// The beta approximation is a law on [0, 1]: F̄(0) = 1, F̄(1) = 0, non-increasing, and its
/// mean ∫F̄ dx is M_1.
#[test]
fn beta_approximation_has_the_moments_it_was_fitted_to() {
    let (m1, m2) = (0.7, 0.55);
    let n = 4000;
    let x: Vec<f64> = (0..=n).map(|i| i as f64 / n as f64).collect();
    let f = beta_approximation(m1, m2, &x).unwrap();
    assert!((f[0] - 1.0).abs() < 1e-14 && f[n].abs() < 1e-14);
    assert!(f.windows(2).all(|w| w[1] <= w[0] + 1e-15));
    // E[P] = ∫ F̄, E[P²] = ∫ 2x F̄ (trapezoid on a fine grid).
    let trap = |g: &dyn Fn(usize) -> f64| -> f64 {
        (0..n).map(|i| 0.5 * (g(i) + g(i + 1)) / n as f64).sum()
    };
    assert!((trap(&|i| f[i]) - m1).abs() < 1e-5);
    assert!((trap(&|i| 2.0 * x[i] * f[i]) - m2).abs() < 1e-5);
}

/// The Gil–Pelaez inversion of the library's imaginary moments against the same inversion of
/// Haenggi's moments in his integral form (adaptive quadrature) with another step and length
/// (a different discretisation of an independent transform), and its estimates within
/// tolerance.
#[test]
fn gil_pelaez_matches_an_inversion_of_the_closed_form() {
    let (alpha, theta) = (4.0, 1.0);
    let meta = MetaAnalysis::new(&haenggi_network(alpha)).unwrap();
    let xs = [0.1, 0.3, 0.5, 0.7, 0.9];
    let got = meta.gil_pelaez(theta, &xs).unwrap();
    // Haenggi's integral form of the moments (his Eq. (22)): M_b = 1/(1 + ∫_1^∞ [1 −
    // (1 + θ t^{−1/δ})^{−b}] dt), here for b = it by adaptive quadrature (re, im) in x = ln t.
    let delta = 2.0 / alpha;
    let moment = |t: f64| -> Complex64 {
        let part = |im: bool| {
            let g = |x: f64| {
                if x > 700.0 {
                    return 0.0;
                }
                let l = (theta * (-x / delta).exp()).ln_1p();
                let z = Complex64::new(0.0, -t * l).exp(); // (1 + θ e^{−x/δ})^{−it}
                let v = (Complex64::new(1.0, 0.0) - z) * x.exp();
                if im { v.im } else { v.re }
            };
            crate::numerics::integrate_to_infinity(
                "Haenggi M_it",
                g,
                0.0,
                delta / (1.0 - delta),
                1e-12,
                1e-14,
            )
            .unwrap()
        };
        1.0 / (Complex64::new(1.0, 0.0) + Complex64::new(part(false), part(true)))
    };
    let h = 0.1;
    let ms: Vec<(f64, Complex64)> = (0..6000)
        .map(|k| {
            let t = (f64::from(k) + 0.5) * h;
            (t, moment(t))
        })
        .collect();
    for p in &got {
        let lx = p.reliability.ln();
        let sum: f64 = ms
            .iter()
            .enumerate()
            .map(|(k, &(t, m))| (Complex64::from_polar(1.0, -t * lx) * m).im / (k as f64 + 0.5))
            .sum();
        let want = 0.5 + sum / std::f64::consts::PI;
        eprintln!(
            "x = {}: GP {} vs closed-form GP {want} (aliasing ≤ {:e}, truncation ≈ {:e})",
            p.reliability, p.value, p.aliasing_bound, p.truncation_estimate
        );
        assert!((p.value - want).abs() < 2e-3, "x = {}", p.reliability);
        assert!(p.aliasing_bound < 1e-6 && p.truncation_estimate <= GP_TRUNCATION_TOLERANCE);
    }
    // F̄ is non-increasing in x.
    assert!(got.windows(2).all(|w| w[1].value <= w[0].value + 1e-3));
}
