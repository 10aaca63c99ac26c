//! Unit tests of `numerics` (a sibling file: the module itself holds no test code).

use super::euler::euler_terms_on;
use super::*;
use num_complex::Complex64;

fn quad_upper_gamma(s: f64, x: f64) -> f64 {
    // Independent: direct quadrature of the definition in log-space, t = x·e^u.
    integrate_to_infinity(
        "test",
        |u: f64| (s * (x.ln() + u) - x * u.exp()).exp(),
        0.0,
        1.0,
        1e-13,
        0.0,
    )
    .unwrap()
}

#[test]
fn upper_gamma_matches_quadrature_all_orders() {
    for &s in &[
        -3.0, -2.6, -1.4, -1.0, -0.4, 0.0, 1e-9, 0.3, 0.7, 1.0, 1.3, 2.6, 4.3,
    ] {
        for &x in &[1e-6, 0.01, 0.126, 0.5, 0.999, 1.0, 1.7, 4.5, 12.0, 40.0] {
            let a = upper_gamma(s, x);
            let b = quad_upper_gamma(s, x);
            assert!(((a - b) / b).abs() < 2e-12, "s={s} x={x}: {a} vs {b}");
        }
    }
}

#[test]
fn upper_gamma_identities() {
    // E1 reference values (Abramowitz & Stegun table 5.1).
    assert!((exp_integral_e1(1.0) - 0.219_383_934_395_520_27).abs() < 1e-15);
    assert!((exp_integral_e1(0.1) - 1.822_923_958_419_390_7).abs() < 1e-14);
    // Recurrence Γ(s+1, x) = sΓ(s, x) + x^s e^{−x} across the s = 0 and s < 0 branches.
    for &s in &[-2.5, -1.0, -0.5, 0.0, 0.5] {
        for &x in &[0.05, 0.8, 3.0] {
            let lhs = upper_gamma(s + 1.0, x);
            let rhs = s * upper_gamma(s, x) + x.powf(s) * (-x).exp();
            assert!(((lhs - rhs) / lhs).abs() < 1e-13, "s={s} x={x}");
        }
    }
    // Γ(1, x) = e^{−x}; Γ(½, 0.7) = √π erfc(√0.7) from mpmath 1.3 at 30 digits (statrs'
    // erfc is off by 5e-11 here, so it cannot serve as the reference).
    assert!((upper_gamma(1.0, 2.0) - (-2.0f64).exp()).abs() < 1e-16);
    let e = 0.419_581_604_377_174_247_78;
    assert!(
        ((upper_gamma(0.5, 0.7) - e) / e).abs() < 1e-14,
        "{} vs {e}",
        upper_gamma(0.5, 0.7)
    );
}

#[test]
fn parabolic_cylinder_identities() {
    // D_{−1}(z) = e^{z²/4}√(π/2)erfc(z/√2) and D_{−2.5}(z): mpmath 1.3 `pcfd` at 30 digits.
    let reference = [
        (
            0.0,
            1.253_314_137_315_500_251_2,
            0.810_853_476_171_680_188_74,
        ),
        (
            0.3,
            0.979_547_758_286_636_911_29,
            0.525_657_986_568_044_112_51,
        ),
        (
            1.0,
            0.510_643_741_079_660_674_9,
            0.183_206_394_638_937_719_05,
        ),
        (
            2.5,
            0.074_258_001_405_076_151_837,
            0.013_223_242_130_492_058_825,
        ),
        (
            6.0,
            0.000_020_038_995_319_335_700_172,
            1.253_451_459_657_520_205_7e-6,
        ),
    ];
    for &(z, d1, d25) in &reference {
        // D_0(z) = e^{−z²/4}
        assert!((pcf_d(0.0, z).unwrap() - (-z * z / 4.0).exp()).abs() < 1e-15);
        let got = pcf_d(-1.0, z).unwrap();
        assert!(((got - d1) / d1).abs() < 1e-12, "z={z}: {got} vs {d1}");
        let got = pcf_d(-2.5, z).unwrap();
        assert!(((got - d25) / d25).abs() < 1e-12, "z={z}: {got} vs {d25}");
        // Recurrence D_{ν+1} − z D_ν + ν D_{ν−1} = 0 at negative and positive orders.
        for &nu in &[-4.3, -2.5, -0.5, 0.7, 2.0] {
            let (a, b, c) = (
                pcf_d(nu + 1.0, z).unwrap(),
                pcf_d(nu, z).unwrap(),
                pcf_d(nu - 1.0, z).unwrap(),
            );
            let scale = a.abs().max(b.abs()).max((nu * c).abs());
            assert!((a - z * b + nu * c).abs() < 1e-11 * scale, "nu={nu} z={z}");
        }
    }
    // D_1(z) = z e^{−z²/4}, D_2(z) = (z² − 1) e^{−z²/4}.
    let z: f64 = 1.3;
    assert!((pcf_d(1.0, z).unwrap() - z * (-z * z / 4.0).exp()).abs() < 1e-13);
    assert!((pcf_d(2.0, z).unwrap() - (z * z - 1.0) * (-z * z / 4.0).exp()).abs() < 1e-13);
    assert!(pcf_d_scaled(-1.0, 1.0).is_err());
}

#[test]
fn small_order_parabolic_cylinder_matches_mpmath() {
    // e^{z²/4}·D_{−ν}(z), mpmath 1.3 `exp(z**2/4)*pcfd(-nu, z)` at 30 digits.
    for &(nu, z, want) in &[
        (0.001, 1.0, 0.999_733_117_768_937_317_4),
        (0.001, 0.0, 1.000_634_766_301_716_603_6),
        (0.02, 0.5, 1.002_108_845_106_505_710_7),
        (0.5, 0.0, 1.216_280_214_257_520_283_1),
        (0.03, 2.0, 0.976_504_966_289_894_115_8),
        (1e-6, 3.0, 0.999_998_852_829_203_423_4),
    ] {
        let got = pcf_d_scaled(nu, z).unwrap();
        assert!(
            ((got - want) / want).abs() < 1e-12,
            "ν = {nu}, z = {z}: {got} vs {want}"
        );
    }
    // pcf_d inherits it for p in (−0.03, 0) and just below an integer.
    for &(p, z, want) in &[
        (-0.01, 1.0, 0.776_711_459_943_350_104_9),
        (0.99, 1.0, 0.781_789_824_859_360_240_5),
        (1.995, 0.7, -0.444_260_778_425_840_741_5),
    ] {
        let got = pcf_d(p, z).unwrap();
        assert!(
            ((got - want) / want).abs() < 1e-11,
            "p = {p}: {got} vs {want}"
        );
    }
}

#[test]
fn incomplete_gamma_edges_match_mpmath_and_never_panic() {
    // mpmath 1.3 gammainc at 30 digits.
    let cases = [
        (1e-9, 0.5, 5.597_735_950_695_406_4e-10),
        (1e-9, 3.0, 1.304_838_111_894_277_5e-11),
    ];
    for &(s, x, q) in &cases {
        assert!(
            ((gamma_q(s, x) - q) / q).abs() < 1e-12,
            "Q({s}, {x}) = {}",
            gamma_q(s, x)
        );
        assert!((gamma_p(s, x) - (1.0 - q)).abs() < 1e-15);
    }
    let p = gamma_p(300.0, 250.0);
    assert!(((p - 0.001_162_393_631_054_618_3) / p).abs() < 1e-12, "{p}");
    let p = gamma_p(2.5, 1e-3);
    assert!(((p - 9.508_534_598_607_949_8e-9) / p).abs() < 1e-13, "{p}");
    // Values that leave the range of Γ(s)·Q(s, x) but not of Γ(s, x).
    for &(s, x, want) in &[
        (170.0, 1000.0, 6.106_763_595_778_072_3e72),
        (50.0, 1000.0, 5.337_207_681_941_719_6e-288),
        (170.0, 100.0, 4.269_068_008_483_379_6e304),
    ] {
        let got = upper_gamma(s, x);
        assert!(((got - want) / want).abs() < 1e-12, "Γ({s}, {x}) = {got}");
    }
    assert!(upper_gamma(300.0, 250.0).is_infinite()); // 1.0e612: beyond the double range
    // Outside the domain: NaN as documented, never a panic or a silent finite value.
    for (s, x) in [
        (0.0, 1.0),
        (-1.0, 1.0),
        (f64::INFINITY, 1.0),
        (f64::NAN, 1.0),
        (1.0, -1.0),
        (1.0, f64::NAN),
    ] {
        assert!(
            gamma_q(s, x).is_nan() && gamma_p(s, x).is_nan(),
            "({s}, {x})"
        );
    }
    assert!(upper_gamma(0.5, -3.0).is_nan());
    assert!(upper_gamma(f64::INFINITY, 1.0).is_nan());
    assert_eq!(upper_gamma(2.0, f64::INFINITY), 0.0);
    assert!(ln_gamma(0.0).is_nan() && ln_gamma(-2.5).is_nan());
    assert!((gamma(170.0) / 4.269_068_009_004_705e304 - 1.0).abs() < 1e-12);
}

#[test]
fn fallible_quadrature_keeps_the_first_error() {
    let e = try_integrate(
        "t",
        |x| {
            if x > 0.5 {
                Err(Error::Divergent {
                    quantity: "first",
                    reason: String::new(),
                })
            } else {
                Ok(x)
            }
        },
        0.0,
        1.0,
        1e-10,
        0.0,
    );
    assert!(
        matches!(
            e,
            Err(Error::Divergent {
                quantity: "first",
                ..
            })
        ),
        "{e:?}"
    );
    // A non-finite integrand value is an error, not a silent 0.
    assert!(
        integrate_to_infinity(
            "t",
            |x| if x > 2.0 { f64::NAN } else { 1.0 },
            0.0,
            1.0,
            1e-8,
            0.0
        )
        .is_err()
    );
    let r = LogGammaRule::new(2.0, 0.5, 1e-13);
    assert!(r.is_complete());
    assert!(
        r.mean_of("t", |y| if y > 3.0 {
            Err(Error::Divergent {
                quantity: "g",
                reason: String::new(),
            })
        } else {
            Ok(1.0)
        })
        .is_err()
    );
    assert!(!LogGammaRule::new(1e-4, 0.25, 1e-13).is_complete());
}

#[test]
fn euler_inversion_of_known_cdfs() {
    // Exp(2): F(t) = 1 − e^{−2t}, F̂(s) = 2/(s(s+2)).
    for &t in &[0.05, 0.5, 1.0, 3.0] {
        let f = euler_inversion(|s| Complex64::new(2.0, 0.0) / (s * (s + 2.0)), t);
        assert!((f - (1.0 - (-2.0 * t).exp())).abs() < 1e-8, "t={t}");
    }
    // Gamma(2.5, 1) CDF: F̂(s) = (1+s)^{−2.5}/s.
    for &t in &[0.3, 2.0, 6.0] {
        let f = euler_inversion(|s| (Complex64::new(1.0, 0.0) + s).powf(-2.5) / s, t);
        assert!(
            (f - gamma_p(2.5, t)).abs() < 1e-8,
            "t={t}: {f} vs {}",
            gamma_p(2.5, t)
        );
    }
}

#[test]
fn complex_gamma_modulus_matches_reflection_identities() {
    // |Γ(1 + iy)|² = πy/sinh(πy) and |Γ(½ + iy)|² = π/cosh(πy), exactly.
    for y in [0.1, 1.0, 5.0, 20.0, 60.0] {
        let pi = std::f64::consts::PI;
        let a = ln_abs_gamma_complex(1.0, y);
        let b = 0.5 * (pi * y / (pi * y).sinh()).ln();
        assert!(
            (a - b).abs() < 1e-11 * b.abs().max(1.0),
            "y = {y}: {a} vs {b}"
        );
        let c = ln_abs_gamma_complex(0.5, y);
        let d = 0.5 * (pi / (pi * y).cosh()).ln();
        assert!(
            (c - d).abs() < 1e-11 * d.abs().max(1.0),
            "y = {y}: {c} vs {d}"
        );
    }
    // On the real axis it is ln Γ.
    assert!((ln_abs_gamma_complex(7.3, 0.0) - ln_gamma(7.3)).abs() < 1e-10);
}

#[test]
fn log_gamma_rule_reproduces_gamma_moments() {
    // E[Y^j] = Γ(shape + j)/Γ(shape) and E[ln Y] = ψ(shape), for shapes across the range
    // the analysis uses.
    for shape in [0.5, 1.0, 2.3, 6.06, 12.06, 40.0, 200.0] {
        let r = LogGammaRule::new(shape, 0.5, 1e-13);
        for j in 0..=3 {
            let e: f64 = r.nodes.iter().map(|&(y, w)| w * y.powi(j)).sum();
            let exact = (ln_gamma(shape + f64::from(j)) - ln_gamma(shape)).exp();
            // The rule is sized for the density (j = 0) at 1e-13. y^j turns it into the
            // Gamma(shape + j) density, whose aliasing error is larger by ≈ (2π/h)^j.
            let tol = 1e-12 * (std::f64::consts::TAU / r.step).powi(j);
            assert!(
                ((e - exact) / exact).abs() < tol,
                "shape {shape}, j {j}: {e}"
            );
        }
        let e_ln: f64 = r.nodes.iter().map(|&(y, w)| w * y.ln()).sum();
        // ψ by recurrence up to x ≥ 20, then its asymptotic series (error < 1e-15).
        let (mut x, mut psi) = (shape, 0.0);
        while x < 20.0 {
            psi -= 1.0 / x;
            x += 1.0;
        }
        let x2 = x * x;
        psi += x.ln() - 0.5 / x - 1.0 / (12.0 * x2) + 1.0 / (120.0 * x2 * x2)
            - 1.0 / (252.0 * x2 * x2 * x2);
        assert!(
            (e_ln - psi).abs() < 1e-11,
            "shape {shape}: {e_ln} vs ψ = {psi}"
        );
    }
}

#[test]
fn chebyshev_interpolant_is_accurate_and_checks_itself() {
    // Runge's function needs many coefficients; the fit finds how many.
    let f = |x: f64| 1.0 / (1.0 + 25.0 * x * x);
    let c = Chebyshev::fit("t", f, -1.0, 1.0, 1e-13).unwrap();
    assert!(c.len() >= 128);
    for i in 0..=200 {
        let x = -1.0 + 2.0 * f64::from(i) / 200.0;
        assert!((c.eval(x) - f(x)).abs() < 1e-12, "x = {x}");
    }
    let e = Chebyshev::fit("t", f64::exp, 0.0, 3.0, 1e-14).unwrap();
    assert!(e.len() <= 32);
    assert!((e.eval(1.7) - 1.7f64.exp()).abs() < 1e-13 * 1.7f64.exp());
    // A kink cannot be fitted to 1e-15 with 512 coefficients: a typed error, not garbage.
    assert!(matches!(
        Chebyshev::fit("kink", f64::abs, -1.0, 1.0, 1e-15),
        Err(Error::Quadrature { .. })
    ));
}

/// Random nodes (fixed seed) over 60 decades of p, t from 1e-9 to 1e9, m = 1..=20, with
/// some nodes on the |1 + z|² ≥ 1e300 guard path: (i) every compiled path (portable, and
/// AVX2 / AVX-512 where this CPU has them) and the dispatching slice function give the
/// same bits as one call per node; (ii) each abscissa's sum is within 4e-15·m·Σ|term| of
/// the independent per-k sum of [`integer_m_term`] (its rounding, ≈ m·ε per term); (iii)
/// all equal the previous (unpadded, undispatched) code bit for bit.
#[test]
fn euler_terms_paths_agree_bitwise() {
    use rand::{RngExt, SeedableRng};
    // The per-node function as it was before the padded SIMD form (unpadded arrays, no
    // dispatch), verbatim: the new paths must reproduce its bits.
    fn main_add_integer_m_euler_terms(
        (re, im): (&mut [f64; EULER_POINTS], &mut [f64; EULER_POINTS]),
        (x, h): (f64, f64),
        (jac, p): (f64, f64),
        mi: u32,
    ) {
        const K: usize = EULER_POINTS;
        let zr = x * p;
        let a = 1.0 + zr;
        let b = h * p;
        let top = b * (K - 1) as f64;
        if a * a + top * top >= 1e300 {
            for k in 0..K {
                let v = integer_m_term(Complex64::new(x, h * k as f64) * p, mi) * jac;
                re[k] += v.re;
                im[k] += v.im;
            }
            return;
        }
        let kf: [f64; K] = std::array::from_fn(|k| k as f64);
        let (mut rr, mut ri) = ([0.0f64; K], [0.0f64; K]);
        for k in 0..K {
            let bk = b * kf[k];
            let inv = 1.0 / (a * a + bk * bk);
            rr[k] = a * inv;
            ri[k] = -bk * inv;
        }
        // geo_k = Σ_{j<m} r_k^j.
        let (mut gr, mut gi) = ([1.0f64; K], [0.0f64; K]);
        let (mut pr, mut pi) = ([1.0f64; K], [0.0f64; K]);
        for _ in 1..mi {
            for k in 0..K {
                let (nr, ni) = (pr[k] * rr[k] - pi[k] * ri[k], pr[k] * ri[k] + pi[k] * rr[k]);
                pr[k] = nr;
                pi[k] = ni;
                gr[k] += nr;
                gi[k] += ni;
            }
        }
        // += jac·(z_k·r_k)·geo_k.
        for k in 0..K {
            let zi = b * kf[k];
            let (qr, qi) = (zr * rr[k] - zi * ri[k], zr * ri[k] + zi * rr[k]);
            re[k] += (qr * gr[k] - qi * gi[k]) * jac;
            im[k] += (qr * gi[k] + qi * gr[k]) * jac;
        }
    }
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(8);
    let (mut guarded, mut simd_paths) = (0, 0);
    for case in 0..400 {
        let t = 10f64.powf(rng.random::<f64>() * 18.0 - 9.0);
        let s = euler_abscissae(t);
        let xh = (s[0].re, std::f64::consts::PI / t);
        let mi = 1 + (case % 20) as u32;
        let n = 1 + (rng.random::<f64>() * 40.0) as usize;
        let nodes: Vec<(f64, f64)> = (0..n)
            .map(|j| {
                let jac = 10f64.powf(rng.random::<f64>() * 6.0 - 3.0);
                // Every 7th case: one node far out, |z| up to ~1e155 (the guard path).
                let lp = if case % 7 == 0 && j == 0 {
                    150.0 - t.log10() + rng.random::<f64>() * 5.0
                } else {
                    rng.random::<f64>() * 60.0 - 30.0 - t.log10()
                };
                (jac, 10f64.powf(lp))
            })
            .collect();
        for &(_, p) in &nodes {
            let (a, top) = (1.0 + xh.0 * p, xh.1 * p * (EULER_POINTS - 1) as f64);
            if a * a + top * top >= 1e300 {
                guarded += 1;
            }
        }
        let start: [f64; EULER_POINTS] = std::array::from_fn(|k| k as f64 * 0.25 - 1.0);
        let run = |f: &dyn Fn(&mut [f64; EULER_POINTS], &mut [f64; EULER_POINTS])| {
            let (mut re, mut im) = (start, start.map(|v| -v));
            f(&mut re, &mut im);
            (re.map(f64::to_bits), im.map(f64::to_bits))
        };
        let per_node = run(&|re, im| {
            for &node in &nodes {
                add_integer_m_euler_terms((re, im), xh, node, mi);
            }
        });
        let sliced = run(&|re, im| add_integer_m_euler_terms_nodes((re, im), xh, &nodes, mi));
        let scalar = run(&|re, im| {
            euler_terms_on(pulp::Arch::Scalar, (re, im), (xh.0, xh.1, 0.0), &nodes, mi);
        });
        let before = run(&|re, im| {
            for &node in &nodes {
                main_add_integer_m_euler_terms((re, im), xh, node, mi);
            }
        });
        assert_eq!(before, sliced, "case {case}: against the previous code");
        assert_eq!(per_node, sliced, "case {case}");
        assert_eq!(scalar, sliced, "case {case}: scalar");
        #[cfg(target_arch = "x86_64")]
        {
            if let Some(v3) = pulp::x86::V3::try_new() {
                let arch = pulp::Arch::V3(v3);
                let v = run(&|re, im| {
                    euler_terms_on(arch, (re, im), (xh.0, xh.1, 0.0), &nodes, mi);
                });
                assert_eq!(v, scalar, "case {case}: AVX2");
                simd_paths += 1;
            }
            if let Some(v4) = pulp::x86::V4::try_new() {
                let arch = pulp::Arch::V4(v4);
                let v = run(&|re, im| {
                    euler_terms_on(arch, (re, im), (xh.0, xh.1, 0.0), &nodes, mi);
                });
                assert_eq!(v, scalar, "case {case}: AVX-512");
                simd_paths += 1;
            }
        }
        // (ii) against integer_m_term per k, from zero sums.
        let (mut re, mut im) = ([0.0; EULER_POINTS], [0.0; EULER_POINTS]);
        add_integer_m_euler_terms_nodes((&mut re, &mut im), xh, &nodes, mi);
        for k in 0..EULER_POINTS {
            let (mut want, mut scale) = (Complex64::new(0.0, 0.0), 0.0);
            for &(jac, p) in &nodes {
                let v = integer_m_term(s[k] * p, mi) * jac;
                want += v;
                scale += v.norm();
            }
            let err = (Complex64::new(re[k], im[k]) - want).norm();
            assert!(
                err <= 4e-15 * f64::from(mi) * scale,
                "case {case} k {k} m {mi}: {err:e} of {scale:e}"
            );
        }
    }
    assert!(guarded >= 20, "only {guarded} guard-path nodes");
    // Which wide paths this CPU exercised (0 on one without AVX2: then only the scalar).
    eprintln!("euler_terms_paths_agree_bitwise: {simd_paths} AVX2/AVX-512 comparisons");
}
