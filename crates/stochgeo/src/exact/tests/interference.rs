//! Unit tests of `exact`'s interference side: the batched Ψ sums against their per-s and
//! explicit forms, the F_I inversion where the interference is concentrated, and the u_k rule.

use super::*;

#[test]
fn non_integer_batched_log_laplace_matches_the_per_s_form() {
    // The real-arithmetic non-integer-m branch of `log_laplace_euler` against the
    // per-s complex-logarithm form `log_laplace_complex` (the same cut per s_k, so the
    // same explicit nodes; only the arithmetic differs): m < 1, m just above an integer,
    // large m; heights from 0 (nodes with |s·p| up to ~1e30) and a small α; u_k from
    // 0.01 to 20; y across the CDF's rise. Relative to |Ψ(s_k)|, worst over all k.
    let nets = [
        (0.5, 6.0, 0.0),
        (0.6, 5.9, 0.0),
        (0.75, 4.79, 1.0),
        (2.7, 2.1, 50.0),
        (7.3, 4.5, 0.0),
        (30.5, 3.0, 50.0),
    ]
    .map(|(m, alpha, hmin)| {
        Network::builder()
            .nakagami(m, 1.0)
            .alpha(alpha)
            .heights(HeightLaw::Uniform {
                min: hmin,
                max: 200.0,
            })
            .build()
            .unwrap()
    });
    let (mut worst, mut worst_raw): (f64, f64) = (0.0, 0.0);
    for net in &nets {
        for u in [0.01, 1.0, 20.0] {
            let (mean, _) = net.interference_mean_var_given(u).unwrap();
            let y_min = 1e-4 * mean;
            let table = InterferenceTable::new(net, u, euler_max_abs_s(y_min)).unwrap();
            for f in [1e-4, 1e-2, 0.3, 1.0, 3.0, 100.0] {
                let y = f * mean;
                let batched = table.log_laplace_euler(y);
                for (k, s) in euler_abscissae(y).into_iter().enumerate() {
                    let per_s = table.log_laplace_complex(s);
                    // `log_laplace_complex`'s ln(1 + z) = ln|1 + z| + i·arg loses
                    // ε/|z| of relative accuracy in ln|1 + z| at small |z|: its explicit
                    // terms with |z| < 0.01 are replaced by ln(1 + z) from its Taylor
                    // series (30 terms: error < 0.01³⁰) — independent of both forms.
                    let cut = 1e-6 / s.norm();
                    let fix: Complex64 = table
                        .nodes
                        .iter()
                        .take_while(|&&(_, p)| p >= cut)
                        .filter(|&&(_, p)| (s * p).norm() < 0.01)
                        .map(|&(jac, p)| {
                            let z = s * p;
                            let (mut ln1p, mut pow) = (Complex64::new(0.0, 0.0), z);
                            for j in 1..=30 {
                                let sign = if j % 2 == 1 { 1.0 } else { -1.0 };
                                ln1p += pow * (sign / f64::from(j));
                                pow *= z;
                            }
                            let term = |l: Complex64| {
                                -(l * -net.fading().m).exp() + Complex64::new(1.0, 0.0)
                            };
                            let one = Complex64::new(1.0, 0.0);
                            (term(ln1p) - term((one + z).ln())) * jac
                        })
                        .sum();
                    // Below the cut `log_laplace_complex` keeps the two-term expansion
                    // mz − m(m+1)z²/2, whose relative error (m+1)(m+2)|z|²/6 reaches
                    // ~1e-10 at m = 30.5, while `log_laplace_euler` sums four terms below
                    // its own cut (fi7's series): the reference adds the binomial series'
                    // terms j = 3..=8 of 1 − (1 + z)^{−m} = Σ (−1)^{j+1}·m(m+1)⋯(m+j−1)/j!·z^j
                    // there (|z| < 1e-6: the rest < 1e-50 relative).
                    let m = net.fading().m;
                    let beyond: Complex64 = table
                        .nodes
                        .iter()
                        .skip_while(|&&(_, p)| p >= cut)
                        .map(|&(jac, p)| {
                            let z = s * p;
                            let (mut coef, mut pow, mut sum) =
                                (m * (m + 1.0) / 2.0, z * z, Complex64::new(0.0, 0.0));
                            for j in 3..=8 {
                                coef *= (m + f64::from(j) - 1.0) / f64::from(j);
                                pow *= z;
                                let sign = if j % 2 == 1 { 1.0 } else { -1.0 };
                                sum += pow * (sign * coef);
                            }
                            sum * jac
                        })
                        .sum();
                    let reference = per_s + fix + beyond;
                    assert!(batched[k].re.is_finite() && batched[k].im.is_finite());
                    worst_raw = worst_raw.max((batched[k] - per_s).norm() / per_s.norm());
                    worst = worst.max((batched[k] - reference).norm() / reference.norm());
                }
            }
        }
    }
    eprintln!(
        "non-integer m: worst |batched − per-s|/|Ψ| = {worst:e} ({worst_raw:e} against the plain per-s form)"
    );
    assert!(worst < 3e-13, "{worst}");
}

#[test]
fn large_z_series_matches_the_explicit_terms() {
    // `add_large_z_terms` (saturated nodes as jac, |z| ≥ 30 by the series in 1/z)
    // and the small-|z| cut `small_z_cut` against every node with |z| ≥ 1e-6 explicit, and
    // for integer m the saturated nodes against the full geometric sums, on random
    // networks (m from 0.5 to 40 and integers to 60, heights from 0, α in (2, 6], λ 1 to
    // 100 /km², u_k from 1e-3 to 30) and y from 1e-12 to 10 of E[I | u_k] (|z| up to
    // ~1e40). Relative to |Ψ(s_k)|, worst over all k.
    use rand::{RngExt, SeedableRng};
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(20261215);
    let mut worst: f64 = 0.0;
    let mut used = 0usize;
    for _ in 0..40 {
        let m = match rng.random_range(0..4) {
            0 | 1 => rng.random_range(0.5..12.5f64),
            2 => rng.random_range(12.5..40.0f64),
            // Integer m (the saturated nodes of the vectorised geometric sums).
            _ => f64::from(rng.random_range(1..=60u32)),
        };
        let alpha = rng.random_range(2.05..6.0);
        let lambda = rng.random_range(1.0..100.0);
        let hmin = if rng.random_bool(0.5) { 0.0 } else { 5.0 };
        let net = Network::builder()
            .nakagami(m, 1.0)
            .alpha(alpha)
            .density_per_km2(lambda)
            .heights(HeightLaw::Uniform {
                min: hmin,
                max: rng.random_range(hmin + 10.0..300.0),
            })
            .build()
            .unwrap();
        let u = 10f64.powf(rng.random_range(-3.0..1.5));
        let (mean, _) = net.interference_mean_var_given(u).unwrap();
        let y_min = 1e-12 * mean;
        let table = InterferenceTable::new(&net, u, euler_max_abs_s(y_min)).unwrap();
        for f in [1e-12, 1e-8, 1e-4, 1e-2, 1.0, 10.0] {
            let y = f * mean;
            let fast = table.log_laplace_euler_with(y, 0, true);
            let explicit = table.log_laplace_euler_with(y, 0, false);
            let big = table
                .nodes
                .partition_point(|&(_, p)| crate::numerics::EULER_A / (2.0 * y) * p >= LARGE_Z_CUT);
            used += usize::from(big > 0);
            for k in 0..EULER_POINTS {
                assert!(fast[k].re.is_finite() && fast[k].im.is_finite());
                worst = worst.max((fast[k] - explicit[k]).norm() / explicit[k].norm());
            }
        }
    }
    eprintln!("large-z series: worst relative difference {worst:e}, {used} of 240 cases use it");
    assert!(used >= 60, "{used}");
    assert!(worst < 1e-13, "{worst}");
}

/// α = 2.59, λ = 93.6 /km², m = 39.92, k = 16, U(10.9, 169.6) m: I | u_k concentrated
/// about its mean (sd/mean 0.05…0.2), a case of the random scan.
fn concentrated_network() -> Network {
    Network::builder()
        .alpha(2.59)
        .density_per_km2(93.6)
        .nakagami(39.92, 1.0)
        .k(16)
        .heights(HeightLaw::Uniform {
            min: 10.9,
            max: 169.6,
        })
        .build()
        .unwrap()
}

#[test]
fn concentrated_interference_coverage_does_not_depend_on_the_threshold_set() {
    // α = 2.59, m = 39.92, λ = 93.6 /km², k = 16: I | u_k has sd/mean 0.05…0.2, F_I rises
    // within a fraction of a unit of ln y. The y lattice's step follows from the threshold
    // range (≥ 96 points) unless the spread sets it (`y_per_unit`): with the fixed 1/8
    // step P(SIR > 10 dB) was 0.894055 with −10…30 dB and 0.894843 alone (a simulation of
    // 400 000 drops: 0.89477 ± 0.00095).
    let net = concentrated_network();
    let db = |x: f64| 10f64.powf(x / 10.0);
    let alone = net.exact_coverage_curve(&[db(10.0)]).unwrap()[0];
    let wide = net
        .exact_coverage_curve(&[-10.0, -5.0, 0.0, 5.0, 10.0, 20.0, 30.0].map(db))
        .unwrap();
    eprintln!("P(SIR > 10 dB): alone {alone}, in −10…30 dB {}", wide[4]);
    assert!((alone - wide[4]).abs() < 2e-6, "{alone} vs {}", wide[4]);
    // 5 dB: none of 400 000 simulated drops uncovered.
    assert!(wide[3] > 1.0 - 1e-5, "{}", wide[3]);
}

#[test]
fn concentrated_interference_cdf_has_its_exact_moments() {
    // I | u_k concentrated about its mean (α = 2.59, m = 39.92, λ = 93.6 /km², k = 16;
    // sd/mean 0.10 … 0.05 at u_k = 5.85 … 40.9), where the 26-term Euler sum had not
    // converged near the top of the CDF's rise (values up to 1.0076). Against the exact
    // conditional moments (`interference_mean_var_given`, closed form per height node):
    // E I = ∫ (1 − F) dy and E I² = 2∫ y (1 − F) dy by Simpson's rule on 4 000 points up
    // to 4 means (the rest of the tail is below 1 − F(y_q) ≤ 2e-8 there). F within
    // [−1e-6, 1 + 1e-6] everywhere.
    let net = concentrated_network();
    for u in [5.85, 16.455, 40.86] {
        let (mean, var) = net.interference_mean_var_given(u).unwrap();
        let top = 4.0 * mean;
        let n: u32 = 4_000;
        let h = top / f64::from(n);
        let table = InterferenceTable::new(&net, u, euler_max_abs_s(0.2 * mean)).unwrap();
        let (mut m1, mut m2) = (0.0, 0.0);
        let mut long = 0;
        for i in 0..=n {
            let y = f64::from(i) * h;
            // Below 0.2 mean F < 1e-9 here (the rise is ≥ 5 sd above): 0, not inverted.
            let f = if y < 0.2 * mean {
                0.0
            } else {
                table.cdf(y).unwrap()
            };
            assert!(
                (-1e-6..=1.0 + 1e-6).contains(&f),
                "u = {u}, y = {y:e}: F = {f}"
            );
            let s = euler_abscissae(y.max(1e-300));
            if y >= 0.2 * mean {
                let psi = table.log_laplace_euler(y);
                let re: [f64; EULER_POINTS] = std::array::from_fn(|k| ((-psi[k]).exp() / s[k]).re);
                long += usize::from(euler_combine_checked(&re, y).1 > EULER_CHECK_TOLERANCE);
            }
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            } * h
                / 3.0;
            m1 += w * (1.0 - f);
            m2 += w * 2.0 * y * (1.0 - f);
        }
        let second = var + mean * mean;
        eprintln!(
            "u = {u}: sd/mean {:.3}, E I rel. error {:.2e}, E I² {:.2e}, {long} of {n} points on the long sum",
            var.sqrt() / mean,
            (m1 - mean) / mean,
            (m2 - second) / second
        );
        assert!(long > 0, "u = {u}: the case no longer needs the long sum");
        assert!(((m1 - mean) / mean).abs() < 2e-6, "u = {u}: {m1} vs {mean}");
        assert!(
            ((m2 - second) / second).abs() < 4e-6,
            "u = {u}: {m2} vs {second}"
        );
    }
}

#[test]
fn batched_euler_cdf_matches_per_point_inversion() {
    // `cdf` (Ψ at all Euler abscissae in one pass, one cut for all of them) against the
    // per-s route (`log_laplace_complex` + `euler_inversion`): integer m (the vectorised
    // geometric sum), non-integer m (complex logarithm), m = 1, heights from 0 and a
    // small α (many explicit nodes), on both sides of the CDF's rise.
    let nets = [
        Network::builder().build().unwrap(),
        Network::builder().nakagami(1.0, 1.0).build().unwrap(),
        Network::builder()
            .nakagami(2.7, 1.0)
            .alpha(2.1)
            .build()
            .unwrap(),
        Network::builder()
            .nakagami(7.0, 1.0)
            .alpha(4.5)
            .heights(HeightLaw::Uniform {
                min: 0.0,
                max: 200.0,
            })
            .build()
            .unwrap(),
    ];
    let mut worst: f64 = 0.0;
    for net in &nets {
        for u in [0.05, 1.0, 6.0] {
            let (mean, _) = net.interference_mean_var_given(u).unwrap();
            let y_min = 1e-3 * mean;
            let table = InterferenceTable::new(net, u, euler_max_abs_s(y_min)).unwrap();
            for f in [1e-3, 0.03, 0.3, 1.0, 3.0, 30.0] {
                let y = f * mean;
                let per_s = euler_inversion(|s| (-table.log_laplace_complex(s)).exp() / s, y);
                // The 26-term sum itself (`cdf` may go on to more terms where its
                // truncation estimate is large: `cdf_long`, tested separately).
                let s = euler_abscissae(y);
                let psi = table.log_laplace_euler(y);
                let re: [f64; EULER_POINTS] = std::array::from_fn(|k| ((-psi[k]).exp() / s[k]).re);
                let batched = euler_combine_checked(&re, y).0;
                assert!(batched.is_finite() && per_s.is_finite());
                worst = worst.max((batched - per_s).abs());
            }
        }
    }
    eprintln!("worst |batched − per-s| = {worst:e}");
    // The two differ in rounding order and in the cut (≤ 1e-12 of Ψ): far below the
    // inversion's own ~1e-8.
    assert!(worst < 1e-10, "{worst}");
}

#[test]
fn cantelli_bound_holds_for_the_inverted_cdf() {
    // The coverage pre-check widens only if ½·lost·(1 − U) > tol with U Cantelli's bound;
    // that is safe when F_I(y) ≤ U, checked here against the inversion (accuracy ~1e-8)
    // below the mean, where the bound is used, for the widening nodes' range of u_k and
    // two other networks. Also checks that the bound is not vacuous there (U < 1).
    let nets = [
        Network::builder().build().unwrap(),
        Network::builder()
            .alpha(2.1)
            .nakagami(1.5, 1.0)
            .build()
            .unwrap(),
        Network::builder()
            .alpha(3.6)
            .density_per_km2(8.0)
            .build()
            .unwrap(),
    ];
    let mut worst_margin = f64::INFINITY;
    for net in &nets {
        for u in [0.5, 5.6, 12.0, 30.0, 48.0] {
            let (mean, var) = net.interference_mean_var_given(u).unwrap();
            for frac in [0.2, 0.5, 0.7, 0.8, 0.95] {
                let y = frac * mean;
                let table = InterferenceTable::new(net, u, euler_max_abs_s(y)).unwrap();
                let f = table.cdf(y).unwrap();
                let upper = var / (var + (mean - y).powi(2));
                assert!(upper < 1.0);
                assert!(
                    f <= upper + 1e-8,
                    "u = {u}, y/mean = {frac}: F = {f}, U = {upper}"
                );
                worst_margin = worst_margin.min(upper - f);
            }
        }
    }
    eprintln!("smallest Cantelli margin U − F_I = {worst_margin:e}");
}

#[test]
fn u_rule_matches_a_rule_of_three_times_the_nodes() {
    // The 48-node u_k rule against 24 panels × 6 points on the old, wider top
    // k + 12√k + 20 (an independent placement of every node): the paper's k = 4, k = 1 at
    // λ = 16 /km² and m = 1, k = 8 with fixed heights, m = 5, λ = 100 /km². The broad scan
    // (`u_rule_scan`, ignored) gave ≤ 5e-8 here.
    let th: Vec<f64> = (0..21)
        .map(|i| 10f64.powf((-10.0 + 2.0 * f64::from(i)) / 10.0))
        .collect();
    let x_max = 14f64.exp_m1();
    let nets = scan_networks();
    let (mut worst_cov, mut worst_rate): (f64, f64) = (0.0, 0.0);
    for net in [&nets[0], &nets[1], &nets[7]] {
        let eval = |nodes: &[(f64, f64)]| {
            let c = net
                .exact_over_uk(Want::Coverage(&th), th.len(), InnerRule::Best, nodes)
                .unwrap();
            let r = net
                .exact_over_uk(Want::Rate { x_max }, 2, InnerRule::Best, nodes)
                .unwrap();
            (c, r[0])
        };
        let nodes = net.exact_u_rule();
        assert_eq!(nodes.len(), U_PANELS * U_POINTS);
        let (c, r) = eval(&nodes);
        let (rc, rr) = eval(&net.graded_u_rule(24, 6, 3, (12.0, 20.0)));
        for (a, b) in c.iter().zip(&rc) {
            worst_cov = worst_cov.max((a - b).abs());
        }
        worst_rate = worst_rate.max((r - rr).abs());
    }
    eprintln!("u_k rule vs 144 nodes: coverage {worst_cov:e}, rate {worst_rate:e} nats");
    assert!(worst_cov < 1e-6, "{worst_cov}");
    assert!(worst_rate < 2e-6, "{worst_rate}");
}

/// Networks of the u_k rule's checks: k = 1…16, m from 0.5 to 5, α = 2.5 and 4, λ from 1
/// to 100 /km², fixed heights and a low Hmin.
fn scan_networks() -> Vec<Network> {
    let b = |k: usize, m: f64, alpha: f64, lambda: f64, h: HeightLaw| {
        Network::builder()
            .k(k)
            .nakagami(m, 1.0)
            .alpha(alpha)
            .density_per_km2(lambda)
            .heights(h)
            .build()
            .unwrap()
    };
    let fixed = HeightLaw::Fixed(100.0);
    let low = HeightLaw::Uniform {
        min: 5.0,
        max: 300.0,
    };
    let paper = HeightLaw::default();
    vec![
        Network::builder().build().unwrap(),
        b(1, 1.0, 4.0, 16.0, paper.clone()),
        b(1, 0.5, 2.5, 100.0, fixed.clone()),
        b(2, 5.0, 4.0, 16.0, low.clone()),
        b(4, 0.5, 2.5, 100.0, fixed.clone()),
        b(4, 2.0, 4.0, 1.0, low.clone()),
        b(8, 1.0, 2.5, 16.0, paper.clone()),
        b(8, 5.0, 4.0, 100.0, fixed.clone()),
        b(16, 2.0, 4.0, 16.0, paper.clone()),
        b(16, 0.5, 2.5, 100.0, low.clone()),
        b(1, 5.0, 2.5, 1.0, low),
        b(2, 1.0, 4.0, 100.0, fixed),
    ]
}
