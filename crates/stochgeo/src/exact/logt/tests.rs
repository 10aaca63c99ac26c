//! Unit tests of `exact::logt` (a sibling file: the module itself holds no test code).

use super::law::P_TABLE_X0;
use super::*;
use crate::exact::model::Model;
use crate::network::Network;

/// [`coverage_given_uk`] at one u_k node of `net` (the paper channel's conditional laws).
fn cov_at(net: &Network, u: f64, th: &[f64], yq: f64) -> Result<Vec<f64>> {
    let model = Model::new(net)?;
    let cond = model.conditional(u, false)?;
    coverage_given_uk(&model, &cond, th, yq)
}

/// [`rate_given_uk`] at one u_k node of `net`.
fn rate_at(net: &Network, u: f64, x_max: f64, yq: f64) -> Result<Vec<f64>> {
    let model = Model::new(net)?;
    let cond = model.conditional(u, false)?;
    rate_given_uk(&model, &cond, x_max, yq)
}

/// [`FiTable::new`] at one u_k node of `net`.
fn fi_table(net: &Network, u: f64, yq: f64, ln_y_min: f64, dy: f64) -> Result<FiTable> {
    let model = Model::new(net)?;
    let cond = model.conditional(u, false)?;
    FiTable::new((&model, &cond), yq, ln_y_min, dy)
}
use crate::network::HeightLaw;
use crate::numerics::GaussLegendre;
use rayon::prelude::*;

fn db(x: f64) -> f64 {
    10f64.powf(x / 10.0)
}

/// The coverage curve with the ln t grid at every u_k node.
fn logt_curve(net: &Network, th: &[f64]) -> Result<Vec<f64>> {
    let per: Vec<Result<Vec<f64>>> = net
        .exact_u_rule()
        .par_iter()
        .map(|&(u, _)| {
            let yq = net.interference_upper_point(u).unwrap();
            cov_at(net, u, th, yq)
        })
        .collect();
    let mut total = vec![0.0; th.len()];
    for (&(_, w), c) in net.exact_u_rule().iter().zip(per) {
        for (t, ci) in total.iter_mut().zip(c?) {
            *t += w * ci;
        }
    }
    Ok(total)
}

fn net(alpha: f64, lambda: f64, m: f64, k: usize, heights: HeightLaw, r: f64) -> Network {
    Network::builder()
        .alpha(alpha)
        .density_per_km2(lambda)
        .nakagami(m, 1.0)
        .k(k)
        .heights(heights)
        .disk(r)
        .build()
        .unwrap()
}

fn thresholds() -> Vec<f64> {
    [-10.0, -5.0, 0.0, 5.0, 10.0, 20.0].map(db).to_vec()
}

/// The truncated rate E[ln(1 + min(SIR, x_max))] (nats) and P(SIR > x_max) with the ln t
/// grid at every u_k node.
fn logt_rate_curve(net: &Network, x_max: f64) -> Result<(f64, f64)> {
    let per: Vec<Result<Vec<f64>>> = net
        .exact_u_rule()
        .par_iter()
        .map(|&(u, _)| {
            let yq = net.interference_upper_point(u)?;
            rate_at(net, u, x_max, yq)
        })
        .collect();
    let (mut rate, mut end) = (0.0, 0.0);
    for (&(_, w), v) in net.exact_u_rule().iter().zip(per) {
        let v = v?;
        rate += w * v[0];
        end += w * v[1];
    }
    Ok((rate, end))
}

/// Gauss–Legendre nodes (τ, weight) of ∫₀^{τ_end} dτ on panels graded towards τ = 0 (the
/// evaluator's `rate_by_thresholds` panels): E[ln(1 + min(SIR, e^{τ_end} − 1))] =
/// ∫₀^{τ_end} P(SIR > e^τ − 1) dτ.
fn tau_nodes(tau_end: u32) -> Vec<(f64, f64)> {
    let gl = GaussLegendre::new(8);
    let mut edges = vec![
        0.0, 1e-4, 1e-3, 3e-3, 1e-2, 3e-2, 0.1, 0.2, 0.35, 0.5, 0.75, 1.0,
    ];
    edges.extend((2..=tau_end).map(f64::from));
    edges
        .windows(2)
        .flat_map(|w| gl.on(w[0], w[1]).collect::<Vec<_>>())
        .collect()
}

#[test]
fn rate_matches_the_closed_k1_form_where_scales_spread() {
    // k = 1, heights from 0 at α = 5.73 (the uniform grid refuses its small-u_k nodes):
    // the ln t grid's rate at every u_k node against the threshold integral of the closed
    // k = 1 coverage (exact Laplace derivatives, no grid, no inversion), x_max = e^14 − 1.
    let x_max = 14f64.exp_m1();
    for (alpha, lambda, m, heights, r) in [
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
        (6.0, 20.0, 2, HeightLaw::Fixed(1e-3), 1500.0),
    ] {
        let net = net(alpha, lambda, f64::from(m), 1, heights, r);
        let t0 = std::time::Instant::now();
        let (rate, end) = logt_rate_curve(&net, x_max).unwrap();
        let secs = t0.elapsed().as_secs_f64();
        let nodes = tau_nodes(14);
        let closed: f64 = nodes
            .iter()
            .map(|&(t, w)| w * net.exact_coverage_k1(m, t.exp_m1()).unwrap())
            .sum();
        let closed_end = net.exact_coverage_k1(m, x_max).unwrap();
        eprintln!(
            "α = {alpha}, m = {m}: ln t rate {rate} closed {closed} (|Δ| = {:e}), end {end:e} vs {closed_end:e} ({secs:.2} s)",
            (rate - closed).abs()
        );
        // Measured: rate 6.0e-8 and 4.1e-8 nats from the closed form; P(SIR > x_max) at
        // 61 dB 1.7e-7 and 1.0e-6 (the coverage's accepted tolerance is 5e-6).
        assert!((rate - closed).abs() < 1e-5, "{rate} vs {closed}");
        assert!(
            (end - closed_end).abs() < LOGT_TOLERANCE,
            "{end} vs {closed_end}"
        );
    }
}

/// Two u_k nodes for the per-node checks: a spread-scale node the uniform grid refuses
/// (sweep scenario 13: m < 1, heights from 1 m, k = 3, u_k = 0.01) and a node of the
/// paper's network (k = 4, u_k = 2.5).
fn two_nodes() -> [(Network, f64); 2] {
    let spread = HeightLaw::Uniform {
        min: 1.0,
        max: 150.0,
    };
    [
        (net(4.79, 19.4, 0.75, 3, spread, 2214.0), 0.01),
        (Network::builder().build().unwrap(), 2.5),
    ]
}

#[test]
fn rate_matches_the_threshold_integral_of_its_own_coverage() {
    // k > 1 per u_k node (m < 1 with heights from 1 m, where the uniform grid refuses;
    // the paper's network): the rate's test function G against ∫ P(SIR > e^τ − 1 | u_k) dτ
    // of this module's coverage at the panels' thresholds (each within 5e-6).
    let x_max = 14f64.exp_m1();
    let nodes = tau_nodes(14);
    let th: Vec<f64> = nodes.iter().map(|&(t, _)| t.exp_m1()).collect();
    for (net, u) in two_nodes() {
        let yq = net.interference_upper_point(u).unwrap();
        let v = rate_at(&net, u, x_max, yq).unwrap();
        let cov = cov_at(&net, u, &th, yq).unwrap();
        let integral: f64 = nodes.iter().zip(&cov).map(|(&(_, w), p)| w * p).sum();
        let end = cov_at(&net, u, &[x_max], yq).unwrap()[0];
        eprintln!(
            "k = {}, u = {u}: rate {} integral {integral} (|Δ| = {:e}); end {:e} vs {end:e}",
            net.k(),
            v[0],
            (v[0] - integral).abs(),
            v[1]
        );
        // Measured: 1.9e-9 (k = 3, u_k = 0.01) and 1.9e-8 nats (k = 4, u_k = 2.5).
        assert!((v[0] - integral).abs() < 2e-5, "{} vs {integral}", v[0]);
        assert!((v[1] - end).abs() < 1e-6, "{} vs {end}", v[1]);
    }
}

#[test]
fn rate_matches_the_uniform_grid_where_both_answer() {
    // The uniform route's one-sweep rate (its own T density and logistic convolution,
    // ~1e-5 nats) against the ln t grid at every u_k node, x_max = e^14 − 1.
    let x_max = 14f64.exp_m1();
    for net in [
        Network::builder().build().unwrap(),
        net(3.5, 20.0, 1.5, 2, HeightLaw::Fixed(100.0), 3000.0),
    ] {
        let (uniform, uend) = net.exact_rate_truncated(x_max).unwrap();
        let (logt, lend) = logt_rate_curve(&net, x_max).unwrap();
        eprintln!(
            "k = {}: rate uniform {uniform} ln t {logt} (|Δ| = {:e}), end {uend:e} {lend:e}",
            net.k(),
            (uniform - logt).abs()
        );
        // Measured: 5.8e-8 (the paper's network) and 5.2e-9 nats.
        assert!((uniform - logt).abs() < 1e-5, "{uniform} vs {logt}");
        assert!((uend - lend).abs() < 1e-6);
    }
}

#[test]
fn fast_shift_operator_matches_the_direct_sum() {
    // `apply_fast` (banded matrix + FFT convolutions) against the direct O(N²) `apply`, on
    // the real weights of a spread-scale node (heights from 1 m, m < 1, k = 3) and of the
    // paper's network, both grids (h and 2h), φ₀ of three thresholds, three applications
    // (k = 4); and on synthetic weights that make every special term large: a node-0
    // weight (t = 0), mass above the grid, weight on the last node and the top rows whose
    // pairs lie beyond the grid.
    let compare = |grid: &Grid, wi: &Weights, phi: Vec<f64>| -> f64 {
        let shift = grid.prepare(wi);
        let (mut a, mut b) = (phi.clone(), phi);
        let mut worst: f64 = 0.0;
        for _ in 0..3 {
            a = grid.apply(&a, wi);
            b = grid.apply_fast(&b, &shift);
            let d = a
                .iter()
                .zip(&b)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            worst = worst.max(d);
        }
        worst
    };
    let mut worst: f64 = 0.0;
    for (net, u) in two_nodes() {
        let (kth, inner) = net.signal_scales(u);
        let yq = match net.interference_upper_point(u).unwrap() {
            y if y.is_finite() => y,
            _ => {
                let model = Model::new(&net).unwrap();
                far_upper_point(&model, &model.conditional(u, false).unwrap())
                    .unwrap()
                    .unwrap()
            }
        };
        let f = net.fading();
        let law = Law::new(f.m, f.omega);
        let c_min = kth
            .iter()
            .chain(&inner)
            .map(|&(c, _)| c)
            .fold(f64::INFINITY, f64::min);
        let t_lo = c_min * 1e-3;
        let t_hi = (db(20.0) * yq).sqrt();
        let h = LOGT_STEP;
        let cells = ((t_hi / t_lo).ln() / h / 4.0).ceil() as usize * 4;
        let n = cells + 2;
        let fi = fi_table(&net, u, yq, 2.0 * t_lo.ln() - db(20.0).ln(), LOGT_Y_STEP).unwrap();
        let pi = PartialMoments::new(&[(&law, &inner[..])], t_lo.ln(), h, n);
        for stride in [1usize, 2] {
            let grid = Grid::new(t_lo.ln(), h * stride as f64, (n - 2) / stride + 2);
            let wi = pi.weights(&grid, stride);
            for g in [db(-10.0), db(0.0), db(20.0)] {
                worst = worst.max(compare(&grid, &wi, grid.phi0(&fi, stride, g)));
            }
        }
    }
    let real = worst;
    // Synthetic: N = 602 nodes at h = 0.02 (d0 ≈ 195, so the top third of the rows has
    // pairs beyond the grid), positive weights on every node including 0 and N − 1,
    // summing to 0.9 with 0.1 above the grid; φ increasing from 0.05 to 1.
    for h in [0.02, 0.04] {
        let n = 602;
        let grid = Grid::new(-3.0, h, n);
        let raw: Vec<f64> = (0..n)
            .map(|j| 1.0 + (j as f64 * 0.37).sin().abs())
            .collect();
        let sum: f64 = raw.iter().sum();
        let w: Vec<f64> = raw.iter().map(|x| 0.9 * x / sum).collect();
        let phi: Vec<f64> = (0..n)
            .map(|i| 0.05 + 0.95 * (i as f64 / (n - 1) as f64).powf(0.7))
            .collect();
        let wi = Weights {
            w,
            top: 0.1,
            lo: 0,
            hi: n,
        };
        worst = worst.max(compare(&grid, &wi, phi));
    }
    eprintln!("worst |fast − direct| = {real:e} (real weights), {worst:e} (all)");
    assert!(worst < 1e-14, "{worst}");
}

#[test]
fn tabulated_incomplete_gamma_matches_gamma_p() {
    // The interpolated P(m + r/2, z) of the partial moments against gamma_p itself, over
    // the whole tabulated window (z from 1e-8 to z_big, off the table's nodes) and the
    // m range of the model, including m < 1, non-integers and m = 100.
    let mut worst: f64 = 0.0;
    for m in [0.5, 0.75, 1.0, 2.0, 9.54, 28.06, 50.0, 100.0] {
        let law = Law::new(m, 1.0);
        let mut worst_m: f64 = 0.0;
        let (a, b) = (1e-8f64.ln(), law.z_big.ln());
        for i in 0..20_011 {
            let ln_z = a + (b - a) * (f64::from(i) + 0.37) / 20_011.0;
            let z = ln_z.exp();
            for r in 0..3 {
                let d = (law.p(r, z, ln_z) - law.p_direct(r, z, ln_z)).abs();
                worst = worst.max(d);
                worst_m = worst_m.max(d);
            }
        }
        eprintln!("m = {m}: worst {worst_m:e}");
    }
    eprintln!("worst |interpolated − gamma_p| = {worst:e}");
    assert!(worst < 1e-13, "{worst}");
}

#[test]
fn partial_moments_match_gamma_p_per_node() {
    // PartialMoments::new (one stencil fraction per component when δ divides 2h; Law::p
    // per node otherwise: h = 0.013) against gamma_p itself node by node, for 40 spread
    // scales whose nodes run from the series (z ~ 1e-20) through the table to z_big.
    let (mut worst, mut worst_series): (f64, f64) = (0.0, 0.0);
    for m in [0.5, 0.75, 2.0, 9.54, 28.06, 50.0, 100.0] {
        let law = Law::new(m, 1.0);
        // The fast path's premise: δ divides 2h for both of the route's fine steps.
        for h in [LOGT_STEP, 0.5 * LOGT_STEP] {
            let cells = 2.0 * h / law.step;
            assert!(
                (cells - cells.round()).abs() < 1e-9,
                "m = {m}: 2h/δ = {cells}"
            );
        }
        let scales: Vec<(f64, f64)> = (0..40)
            .map(|j| {
                let c = 0.1 * 100f64.powf((f64::from(j) + 0.3) / 40.0);
                (c, (1.0 + (f64::from(j) * 0.7).sin().abs()) / 60.0)
            })
            .collect();
        let ln_t_lo = (0.1f64 * 1e-10).ln();
        for h in [LOGT_STEP, 0.5 * LOGT_STEP, 0.013] {
            let n = (80.0 / (2.0 * h)) as usize;
            let pm = PartialMoments::new(&[(&law, &scales[..])], ln_t_lo, h, n);
            let mut worst_h: f64 = 0.0;
            for r in 0..3 {
                let full: f64 = scales
                    .iter()
                    .map(|&(c, w)| w * c.powi(r as i32) * law.moments[r])
                    .sum();
                for i in 1..n {
                    let reference: f64 = scales
                        .iter()
                        .map(|&(c, w)| {
                            // The same ln z expression as PartialMoments::new (its
                            // rounding is amplified by s ≤ 101 in the series).
                            let ln_z = ((m / 1.0).ln() - 2.0 * c.ln() + 2.0 * ln_t_lo)
                                + 2.0 * (i - 1) as f64 * h;
                            let z = ln_z.exp();
                            w * c.powi(r as i32) * law.moments[r] * law.p_direct(r, z, ln_z)
                        })
                        .sum();
                    worst_h = worst_h.max((pm.c[r][i] - reference).abs() / full);
                    // Where every component is in the small-z series (the first ~570
                    // nodes), the values are tiny: check them relative to themselves
                    // (above 1e-290: below, subnormals, only the absolute error matters),
                    // in units of what the rounding of ln z alone gives in z^s = e^{s ln z}
                    // (s ≤ m + 1, |ln z| ≤ |ln z_top| + 2 ln 100): both the reference and
                    // the product recurrence carry it.
                    let ln_z_top =
                        m.ln() - 2.0 * 0.1f64.ln() + 2.0 * ln_t_lo + 2.0 * (i - 1) as f64 * h;
                    if ln_z_top < P_TABLE_X0 && reference > 1e-290 {
                        let rel = (pm.c[r][i] - reference).abs() / reference;
                        let unit = (m + 1.0) * (ln_z_top.abs() + 9.3) * f64::EPSILON;
                        worst_series = worst_series.max(rel / unit);
                    }
                }
                // The last node is above every component's z_big: the full moment.
                assert!((pm.c[r][n - 1] - full).abs() <= 1e-15 * full);
            }
            eprintln!("m = {m}, h = {h}: worst |C_r − gamma_p sum|/E[T^r] = {worst_h:e}");
            worst = worst.max(worst_h);
        }
    }
    eprintln!("series region: worst relative error {worst_series:.3} rounding units of s·ln z");
    assert!(worst < 1e-13, "{worst}");
    // Measured 1.6 units (each side carries up to ~1: bound 4).
    assert!(worst_series < 4.0, "{worst_series}");
}

#[test]
fn rate_test_function_window_sums_match_the_direct_sum() {
    // GTable::new (prefix-sum window over the nodes where F_I = 1, end corrections)
    // against the term-by-term Gregory sum, on real F_I tables of both test nodes, both
    // strides and three truncations.
    let mut worst: f64 = 0.0;
    for (net, u) in two_nodes() {
        let yq = match net.interference_upper_point(u).unwrap() {
            y if y.is_finite() => y,
            _ => {
                let model = Model::new(&net).unwrap();
                far_upper_point(&model, &model.conditional(u, false).unwrap())
                    .unwrap()
                    .unwrap()
            }
        };
        let ln_t_lo = 0.5 * yq.ln() - 30.0;
        let fi = fi_table(&net, u, yq, 2.0 * ln_t_lo - 10.0, LOGT_Y_STEP).unwrap();
        for stride in [1usize, 2] {
            for x_max in [1.0, 1e3, 1e6] {
                let fast = GTable::new(&fi, stride, x_max, ln_t_lo);
                let direct = GTable::build(&fi, stride, x_max, ln_t_lo, true);
                assert_eq!(fast.psi.len(), direct.psi.len());
                let d = fast
                    .psi
                    .iter()
                    .zip(&direct.psi)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
                worst = worst.max(d);
            }
        }
    }
    eprintln!("worst |window − direct| in ψ = {worst:e}");
    assert!(worst < 1e-13, "{worst}");
}

/// Timing of the slowest sweep scenario (13 of `analysis_sweep`: every u_k node refused
/// by the uniform grid): per node the uniform route (with its fallback) and the fallback
/// alone. Not a check: `cargo test --release -p uavcomp-stochgeo -- --ignored
/// slow_scenario_timing --nocapture`.
#[test]
#[ignore = "timing harness"]
fn slow_scenario_timing() {
    let net = net(
        4.79,
        19.4,
        0.75,
        3,
        HeightLaw::Uniform {
            min: 1.0,
            max: 150.0,
        },
        2214.0,
    );
    let th = thresholds();
    let (mut t_all, mut t_fb) = (0.0, 0.0);
    for &(u, _) in &net.exact_u_rule() {
        let t0 = std::time::Instant::now();
        let a = net.uniform_conditional_coverage(u, &th);
        let t1 = t0.elapsed().as_secs_f64();
        let yq = net.interference_upper_point(u).unwrap();
        let t0 = std::time::Instant::now();
        let b = cov_at(&net, u, &th, yq);
        let t2 = t0.elapsed().as_secs_f64();
        t_all += t1;
        t_fb += t2;
        eprintln!(
            "u = {u:.4}: route {t1:.3} s, fallback {t2:.3} s, same {}",
            a.as_ref().ok() == b.as_ref().ok()
        );
    }
    eprintln!("total: route {t_all:.2} s, fallback alone {t_fb:.2} s");
    let t0 = std::time::Instant::now();
    let v = net.exact_coverage_curve(&th).unwrap();
    eprintln!("curve {v:?} in {:.2} s", t0.elapsed().as_secs_f64());
}

#[test]
fn matches_the_closed_k1_form_where_scales_spread() {
    // The closed k = 1 form (exact Laplace derivatives at s = mγ/(Ωc²), no T grid, no
    // inversion) against the ln t grid at every u_k node of the same rule: heights from 0,
    // a fixed tiny height, large α — where the uniform grid refuses (the first is the
    // network on which a uniform-grid variant was 7.7e-4 off).
    let u0200 = HeightLaw::Uniform {
        min: 0.0,
        max: 200.0,
    };
    let cases = [
        (5.73, 5.4, 1u32, u0200.clone(), 2617.0),
        (4.96, 12.2, 3, u0200.clone(), 2018.0),
        (3.5, 34.7, 1, HeightLaw::Fixed(57.7), 1134.0),
        (6.0, 20.0, 2, HeightLaw::Fixed(1e-3), 1500.0),
        (
            5.5,
            60.0,
            4,
            HeightLaw::Uniform {
                min: 0.0,
                max: 30.0,
            },
            900.0,
        ),
    ];
    let th = thresholds();
    for (alpha, lambda, m, heights, r) in cases {
        let net = net(alpha, lambda, f64::from(m), 1, heights, r);
        let t0 = std::time::Instant::now();
        let v = logt_curve(&net, &th).unwrap();
        let mut worst: f64 = 0.0;
        for (&g, p) in th.iter().zip(&v) {
            worst = worst.max((p - net.exact_coverage_k1(m, g).unwrap()).abs());
        }
        eprintln!(
            "α = {alpha}, m = {m}: worst |ln t grid − closed| = {worst:e} ({:.2} s)",
            t0.elapsed().as_secs_f64()
        );
        assert!(worst < 1e-5, "α = {alpha}, m = {m}: {worst}");
    }
}

#[test]
fn matches_the_uniform_grid_where_both_answer() {
    // k > 1 where the uniform route answers (its stated accuracy ~5e-6): m < 1 at k = 3
    // and a non-integer m at k = 2, fixed height; the whole curve within 1e-5 (measured
    // 4.2e-6 and 5.9e-6).
    let th = thresholds();
    let mut worst_all: f64 = 0.0;
    for net in [
        net(
            3.3,
            20.0,
            0.7,
            3,
            HeightLaw::Uniform {
                min: 50.0,
                max: 150.0,
            },
            2000.0,
        ),
        net(3.5, 20.0, 1.5, 2, HeightLaw::Fixed(100.0), 3000.0),
    ] {
        let uniform = net.exact_coverage_curve(&th).unwrap();
        let t0 = std::time::Instant::now();
        let logt = logt_curve(&net, &th).unwrap();
        let worst = uniform
            .iter()
            .zip(&logt)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "k = {}, m = {}: worst |ln t − uniform| = {worst:e} ({:.2} s)\n  uniform {uniform:?}\n  ln t    {logt:?}",
            net.k(),
            net.fading().m,
            t0.elapsed().as_secs_f64()
        );
        worst_all = worst_all.max(worst);
    }
    assert!(worst_all < 1e-5, "{worst_all}");
}

#[test]
fn the_paper_network_agrees_with_the_uniform_grid_to_its_k_dependent_error() {
    // The paper's network (k = 4, m = 2) and k = 2, m = 1.5 with its heights: two
    // independent representations of T's law (uniform grid with FFT convolutions, ln t
    // grid with moment-matched cell sums). They differed by 4.3e-5 and 1.1e-5 while the
    // uniform route interpolated F_I with Catmull–Rom slopes on 6 points per unit of ln y;
    // with fourth-order slopes on 8 points per unit, 5.9e-7 and 1.8e-7 (measured).
    let th = thresholds();
    for net in [
        Network::builder().build().unwrap(),
        Network::builder().k(2).nakagami(1.5, 1.0).build().unwrap(),
    ] {
        let uniform = net.exact_coverage_curve(&th).unwrap();
        let logt = logt_curve(&net, &th).unwrap();
        let worst = uniform
            .iter()
            .zip(&logt)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        eprintln!("k = {}: worst |ln t − uniform| = {worst:e}", net.k());
        assert!(worst < 2e-6, "{worst}");
    }
}

#[test]
fn the_exact_route_answers_where_its_uniform_grid_refused() {
    // Through the hook in `exact_conditional`: the network of
    // `evaluator::tests::general_route_matches_the_closed_k1_form_where_scales_spread`
    // that was a typed error (a uniform-grid variant without its 32-cell check was 7.7e-4
    // off here) now answers, within 1e-5 of the closed k = 1 form.
    let net = net(
        5.73,
        5.4,
        1.0,
        1,
        HeightLaw::Uniform {
            min: 0.0,
            max: 200.0,
        },
        2617.0,
    );
    let th = thresholds();
    let v = net.exact_coverage_curve(&th).unwrap();
    for (&g, p) in th.iter().zip(&v) {
        let c = net.exact_coverage_k1(1, g).unwrap();
        eprintln!("γ = {g:.3}: exact route {p} closed {c}");
        assert!((p - c).abs() < 1e-5, "γ = {g}: {p} vs {c}");
    }
}

#[test]
fn matches_a_direct_double_quadrature_at_k2() {
    direct_double_quadrature_at_k2(false);
}

/// The same oracle for the uniform route's conditional (`exact.rs`): it decided the
/// 4.3e-5 gap between the two routes on the paper's curve — with Catmull–Rom slopes in
/// the F_I interpolation the uniform route was 1.6e-5 off here (m = 2, u_k = 2.5, 0 dB),
/// the ln t route 5e-7.
#[test]
fn uniform_route_matches_a_direct_double_quadrature_at_k2() {
    direct_double_quadrature_at_k2(true);
}

fn direct_double_quadrature_at_k2(uniform: bool) {
    // k = 2 at a fixed height: P(SIR > γ | u_k) = Σ_i w_i ∬ φ₀(c_k a + c_i b) f(a) f(b) da db
    // (c_i the inner scales, f the Nakagami amplitude density) by composite Gauss–Legendre
    // in a and b (60 panels × 8 points on [0, 6], where f is smooth for m ≥ 1 and holds
    // all but 1e-20 of its mass), with φ₀ = F_I(t²/γ) from a finer F_I table (Δy = 1/64):
    // no grid in ln t, no moment rule, no interpolation of φ. Independent of both grid
    // routes; it decides between them where they differ.
    let th = thresholds();
    for (m, k, u) in [(1.5, 2usize, 1.0), (1.5, 2, 4.0), (2.0, 2, 2.5)] {
        let net = net(3.5, 20.0, m, k, HeightLaw::Fixed(100.0), 3000.0);
        let (kth, inner) = net.signal_scales(u);
        let yq = net.interference_upper_point(u).unwrap();
        let got = if uniform {
            net.uniform_conditional_coverage(u, &th).unwrap()
        } else {
            cov_at(&net, u, &th, yq).unwrap()
        };
        let fi = fi_table(&net, u, yq, (yq * 1e-12).ln(), 1.0 / 64.0).unwrap();
        let gl = GaussLegendre::new(8);
        let ln_norm = 2f64.ln() + m * m.ln() - ln_gamma(m);
        let nodes: Vec<(f64, f64)> = (0..60)
            .flat_map(|p| {
                gl.on(0.1 * f64::from(p), 0.1 * f64::from(p + 1))
                    .collect::<Vec<_>>()
            })
            .map(|(a, w)| {
                (
                    a,
                    w * (ln_norm + (2.0 * m - 1.0) * a.ln() - m * a * a).exp(),
                )
            })
            .collect();
        let mut worst: f64 = 0.0;
        for (&g, &p) in th.iter().zip(&got) {
            let ln_g = g.ln();
            let phi = |t: f64| fi.eval(2.0 * t.ln() - ln_g, 1);
            let mut direct = 0.0;
            for &(ck, wk) in &kth {
                for &(ci, wi) in &inner {
                    for &(a, wa) in &nodes {
                        for &(b, wb) in &nodes {
                            direct += wk * wi * wa * wb * phi(ck * a + ci * b);
                        }
                    }
                }
            }
            eprintln!("m = {m}, u = {u}, γ = {g:.3}: route {p} direct {direct}");
            worst = worst.max((p - direct).abs());
        }
        // The uniform route's stated accuracy is ~5e-6; the ln t route's 1e-6.
        let tol = if uniform { 2e-6 } else { 1e-6 };
        assert!(worst < tol, "m = {m}, u = {u}: {worst}");
    }
}

#[test]
fn matches_a_direct_quadrature_at_k1_for_small_and_non_integer_m() {
    // k = 1, heights from 0, m < 1 and non-integer m (the closed form needs integer m):
    // P(SIR > γ | u_k) = Σ_h w_h ∫ φ₀(c_h a) f(a) da by composite Gauss–Legendre after
    // a = s^{1/(2m)} for m < 1, which makes f(a) da = K/(2m)·e^{−m s^{1/m}} ds smooth at 0
    // (400 panels × 8 points on s ∈ [0, 6^{2m}]; in a on [0, 6] for m ≥ 1), φ₀ from a
    // finer F_I table (Δy = 1/64).
    let th = thresholds();
    for (m, u) in [(0.5, 0.4), (0.5, 3.0), (0.7, 1.0), (2.5, 2.0)] {
        let net = net(
            5.0,
            10.0,
            m,
            1,
            HeightLaw::Uniform {
                min: 0.0,
                max: 200.0,
            },
            2500.0,
        );
        let (kth, _) = net.signal_scales(u);
        let yq = net.interference_upper_point(u).unwrap();
        let got = cov_at(&net, u, &th, yq).unwrap();
        let fi = fi_table(&net, u, yq, (yq * 1e-14).ln(), 1.0 / 64.0).unwrap();
        let gl = GaussLegendre::new(8);
        let s_top = 6f64.powf(2.0 * m);
        let ln_k = 2f64.ln() + m * m.ln() - ln_gamma(m) - (2.0 * m).ln();
        // For m ≥ 1 the density is smooth in a itself (a^{2m−1}); the map would squeeze
        // its bulk into the first panel.
        let nodes: Vec<(f64, f64)> = if m < 1.0 {
            (0..400)
                .flat_map(|p| {
                    let w = s_top / 400.0;
                    gl.on(w * f64::from(p), w * f64::from(p + 1))
                        .collect::<Vec<_>>()
                })
                .map(|(s, w)| (s.powf(0.5 / m), w * (ln_k - m * s.powf(1.0 / m)).exp()))
                .collect()
        } else {
            let ln_norm = 2f64.ln() + m * m.ln() - ln_gamma(m);
            (0..400)
                .flat_map(|p| {
                    gl.on(0.015 * f64::from(p), 0.015 * f64::from(p + 1))
                        .collect::<Vec<_>>()
                })
                .map(|(a, w)| {
                    (
                        a,
                        w * (ln_norm + (2.0 * m - 1.0) * a.ln() - m * a * a).exp(),
                    )
                })
                .collect()
        };
        let mut worst: f64 = 0.0;
        for (&g, &p) in th.iter().zip(&got) {
            let ln_g = g.ln();
            let mut direct = 0.0;
            for &(c, wc) in &kth {
                for &(a, wa) in &nodes {
                    direct += wc * wa * fi.eval(2.0 * (c * a).ln() - ln_g, 1);
                }
            }
            eprintln!("m = {m}, u = {u}, γ = {g:.3}: ln t {p} direct {direct}");
            worst = worst.max((p - direct).abs());
        }
        assert!(worst < 1e-6, "m = {m}, u = {u}: {worst}");
    }
}
