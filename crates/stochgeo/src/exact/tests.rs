//! Unit tests of `exact` (a sibling file: the module itself holds no test code).

use super::density::{GridTables, convolve_repeatedly, trapezoid_mass};
use super::lattice::InterferenceGrid;
use super::node::GridOutcome;
use super::*;
use crate::HeightLaw;
use crate::numerics::GaussLegendre;
use crate::numerics::{EULER_POINTS, euler_abscissae, euler_combine_checked, euler_inversion};
use crate::toolkit::psi::{EULER_CHECK_TOLERANCE, LARGE_Z_CUT};
use num_complex::Complex64;

/// Networks for the inner-rule tests: the paper's, heavy tails (α = 2.1), a narrow
/// amplitude law (m = 50, α = 6), a low Hmin, a dense network.
fn inner_rule_networks() -> Vec<Network> {
    vec![
        Network::builder().build().unwrap(),
        Network::builder().alpha(2.1).build().unwrap(),
        Network::builder()
            .nakagami(50.0, 1.0)
            .alpha(6.0)
            .build()
            .unwrap(),
        Network::builder()
            .nakagami(0.6, 1.0)
            .heights(HeightLaw::Uniform {
                min: 1.0,
                max: 120.0,
            })
            .build()
            .unwrap(),
        Network::builder()
            .density_per_km2(100.0)
            .alpha(4.0)
            .build()
            .unwrap(),
    ]
}

#[test]
fn inner_rule_in_w_matches_a_fine_product_rule() {
    // The rule in w against an independent product rule in (h, v): composite
    // Gauss–Legendre in ln h (24 panels × 12) and, per h, in y = ln(v + λπh²) (32 panels
    // × 12; in these variables the integrand has no nearby singularity even at a low Hmin,
    // where the plain (v, h) product rule converges slowly), compared for the total
    // weight, the moments E[c^p] and the mixture density Σ w·f_c(t) at fixed t (the values
    // the T grid takes), relative to the mixture's peak.
    let gl = GaussLegendre::new(12);
    let composite = |lo: f64, hi: f64, panels: usize| -> Vec<(f64, f64)> {
        let h = (hi - lo) / panels as f64;
        (0..panels)
            .flat_map(|i| {
                gl.on(lo + i as f64 * h, lo + (i + 1) as f64 * h)
                    .collect::<Vec<_>>()
            })
            .collect()
    };
    let mut worst_moment: f64 = 0.0;
    let mut worst_density: f64 = 0.0;
    for net in inner_rule_networks() {
        let HeightLaw::Uniform { min, max } = *net.heights() else {
            unreachable!()
        };
        let (l, a) = (net.lambda_pi(), net.alpha());
        let f = net.fading();
        let (m, omega) = (f.m, f.omega);
        let ln_norm = 2f64.ln() + m * m.ln() - ln_gamma(m) - m * omega.ln();
        let dens = |sc: &[(f64, f64)], t: f64| -> f64 {
            sc.iter()
                .map(|&(c, w)| {
                    let x = t / c;
                    w * (ln_norm + (2.0 * m - 1.0) * x.ln() - m * x * x / omega - c.ln()).exp()
                })
                .sum()
        };
        for u in [1e-3, 0.05, 1.0, 4.0, 20.0] {
            let mut fine = Vec::new();
            for (s, ws) in composite(min.ln(), max.ln(), 24) {
                let h = s.exp();
                let w0 = l * h * h;
                for (y, wy) in composite(w0.ln(), (w0 + u).ln(), 32) {
                    let w = y.exp();
                    // dh = h ds, dv = w dy; densities 1/(max − min) and 1/u.
                    let wt = ws * h / (max - min) * wy * w / u;
                    fine.push((l.powf(a / 4.0) * w.powf(-a / 4.0), wt));
                }
            }
            let by_w = net.inner_scales_by_w(u).expect("uniform heights, Hmin > 0");
            assert!(by_w.len() < INNER_POINTS * 24, "{}", by_w.len());
            let mass: f64 = by_w.iter().map(|&(_, w)| w).sum();
            assert!((mass - 1.0).abs() < 1e-13, "mass {mass} at u = {u}");
            for p in [-2.0, -1.0, 1.0, 2.0, 4.0] {
                let mom = |sc: &[(f64, f64)]| sc.iter().map(|&(c, w)| w * c.powf(p)).sum::<f64>();
                let (x, y) = (mom(&by_w), mom(&fine));
                worst_moment = worst_moment.max((x / y - 1.0).abs());
            }
            let mean: f64 = fine.iter().map(|&(c, w)| w * c).sum::<f64>() * f.mean_amplitude();
            let ts: Vec<f64> = (1..60).map(|i| mean * f64::from(i) / 20.0).collect();
            let peak = ts.iter().map(|&t| dens(&fine, t)).fold(0.0, f64::max);
            for &t in &ts {
                worst_density = worst_density.max((dens(&by_w, t) - dens(&fine, t)).abs() / peak);
            }
            eprintln!(
                "α = {a}, m = {m}, H ≥ {min}, u = {u}: {} nodes (worst so far: moments {worst_moment:e}, density {worst_density:e})",
                by_w.len()
            );
        }
    }
    eprintln!("rule in w: worst moment {worst_moment:e}, worst density {worst_density:e}");
    assert!(worst_moment < 1e-10, "{worst_moment}");
    assert!(worst_density < 1e-9, "{worst_density}");
}

#[test]
fn inner_rule_in_w_keeps_the_coverage_and_the_rate_of_the_product_rule() {
    // The route with the rule in w against the same route with the product rule it
    // replaced: the paper's k = 4 curve, heavy tails at k = 2, a large α at a low density
    // (the fig8 point whose rate stays on the product rule, see `exact_rate_truncated`).
    let th: Vec<f64> = (0..16)
        .map(|i| 10f64.powf((-10.0 + 2.0 * f64::from(i)) / 10.0))
        .collect();
    let nets = [
        Network::builder().build().unwrap(),
        Network::builder()
            .alpha(2.1)
            .k(2)
            .nakagami(1.5, 1.0)
            .build()
            .unwrap(),
        Network::builder()
            .alpha(3.6)
            .density_per_km2(8.0)
            .build()
            .unwrap(),
    ];
    let mut worst_cov: f64 = 0.0;
    let mut worst_rate: f64 = 0.0;
    for net in &nets {
        let u_nodes = net.exact_u_rule();
        let want = Want::Coverage(&th);
        let a = net
            .exact_over_uk(want, th.len(), InnerRule::Best, &u_nodes)
            .unwrap();
        let b = net
            .exact_over_uk(want, th.len(), InnerRule::Product, &u_nodes)
            .unwrap();
        for (x, y) in a.iter().zip(&b) {
            worst_cov = worst_cov.max((x - y).abs());
        }
        let want = Want::Rate {
            x_max: 14f64.exp_m1(),
        };
        let a = net
            .exact_over_uk(want, 2, InnerRule::Best, &u_nodes)
            .unwrap();
        let b = net
            .exact_over_uk(want, 2, InnerRule::Product, &u_nodes)
            .unwrap();
        worst_rate = worst_rate.max((a[0] - b[0]).abs());
    }
    eprintln!("rule in w vs product: coverage {worst_cov:e}, rate {worst_rate:e} nats");
    assert!(worst_cov < 1e-7, "{worst_cov}");
    assert!(worst_rate < 1e-6, "{worst_rate}");
}

#[test]
fn trapezoid_convolution_reports_the_atoms_it_drops_at_zero() {
    // f = a·δ₀, g = b·δ₀ + q·δ₃ on a grid of step dt (trapezoid values: 2a/dt at node 0,
    // q/dt inside). By hand: f ∗ g = ab·δ₀ + aq·δ₃ and (f ∗ g) ∗ g = ab²·δ₀ + 2abq·δ₃ +
    // aq²·δ₆. The trapezoid rule drops the atom products at node 0: after one step it
    // keeps aq (reports ab), after two aq(b + q) (reports ab: the second step has no atom
    // at 0 left, and what the first lost would have been carried by a factor
    // mass(g) = b + q ≤ 1, so the report bounds the total loss).
    let (a, b, q, dt) = (0.3, 0.25, 0.5, 0.01);
    let n = 16;
    let mut f = vec![0.0; n];
    f[0] = 2.0 * a / dt;
    let mut g = vec![0.0; n];
    g[0] = 2.0 * b / dt;
    g[3] = q / dt;
    let (one, loss1) = convolve_repeatedly(f.clone(), &g, 1, dt);
    assert!((loss1 - a * b).abs() < 1e-15, "{loss1}");
    assert!((trapezoid_mass(&one, dt) - a * q).abs() < 1e-14);
    let (two, loss2) = convolve_repeatedly(f, &g, 2, dt);
    assert!((loss2 - a * b).abs() < 1e-15, "{loss2}");
    assert!((trapezoid_mass(&two, dt) - a * q * (b + q)).abs() < 1e-14);
    let missing = a * (b + q).powi(2) - trapezoid_mass(&two, dt);
    assert!(missing <= loss2 + 1e-15, "{missing} {loss2}");
}

/// The exact route's values of `want` at one u_k node of `net` (the model's conditional laws,
/// the route's tables).
fn at_node(net: &Network, u: f64, want: Want<'_>) -> Result<Vec<f64>> {
    let model = Model::new(net)?;
    let cond = model.conditional(u, false)?;
    model.node(want, &model.tables(), &cond)
}

/// The ln t grid's coverage at one u_k node of `net`.
fn logt_coverage(net: &Network, u: f64, th: &[f64]) -> Result<Vec<f64>> {
    let model = Model::new(net)?;
    let cond = model.conditional(u, false)?;
    let y_q = net.interference_upper_point(u)?;
    super::logt::coverage_given_uk(&model, &cond, th, y_q)
}

/// The ln t grid's truncated rate and P(SIR > x_max) at one u_k node of `net`.
fn logt_rate(net: &Network, u: f64, x_max: f64) -> Result<Vec<f64>> {
    let model = Model::new(net)?;
    let cond = model.conditional(u, false)?;
    let y_q = net.interference_upper_point(u)?;
    super::logt::rate_given_uk(&model, &cond, x_max, y_q)
}

#[test]
fn signal_tail_bound_holds_for_known_laws() {
    // Exponential(1) (mean 1, variance 1): P(T > t) = e^{−t} ≤ the bound; the bound is
    // Markov's 1/t below the mean's Cantelli crossover and 1/(1 + (t − 1)²) above.
    for t in [0.1, 0.5, 1.0, 2.0, 3.0, 10.0, 100.0] {
        let bound = signal_tail_bound((1.0, 1.0), t);
        assert!((-t).exp() <= bound, "t = {t}: {bound}");
        let want = (1.0 / t).min(1.0).min(if t > 1.0 {
            1.0 / (1.0 + (t - 1.0) * (t - 1.0))
        } else {
            1.0
        });
        assert!((bound - want).abs() < 1e-15, "t = {t}: {bound} vs {want}");
    }
    assert_eq!(signal_tail_bound((f64::NAN, 1.0), 1.0), 1.0);
    assert_eq!(signal_tail_bound((1.0, f64::INFINITY), 5.0), 0.2);
}

#[test]
fn uniform_route_agrees_with_the_ln_t_grid_where_t_sits_in_the_first_cell() {
    // Heights from 0, α = 5.9, m = 0.6, λ = 100 /km², k = 8 (a corner of the randomized cross-check): the
    // rate's grid at x_max = e¹⁴ − 1 spans ~10⁵ times T's typical value, so T's mass sits
    // within a cell of 0, where the trapezoid convolutions drop the atom products. Before
    // the check on that loss (and on `lost` against the moments' tail bound) the uniform
    // route accepted these nodes with 52 % of T's mass "beyond t_max": conditional rates
    // of 9.55 nats where the ln t grid (exact::logt, an independent method: test-function
    // convolutions against exact partial moments) gives 4.16, and P(SIR > e¹⁴ | u_k) of
    // 0.53 instead of 1.9e-3. Whatever route answers, the values must agree with it.
    let net = Network::builder()
        .alpha(5.9)
        .density_per_km2(100.0)
        .nakagami(0.6, 1.0)
        .k(8)
        .heights(HeightLaw::Uniform {
            min: 0.0,
            max: 300.0,
        })
        .build()
        .unwrap();
    let x_max = 14f64.exp_m1();
    let th = [10f64.powf(5.5)];
    for u in [1.2683, 4.1557, 9.5468] {
        let rate = at_node(&net, u, Want::Rate { x_max }).unwrap();
        let logt = logt_rate(&net, u, x_max).unwrap();
        let cover = at_node(&net, u, Want::Coverage(&th)).unwrap();
        let logt_cover = logt_coverage(&net, u, &th).unwrap();
        eprintln!(
            "u = {u}: rate {} vs {}, end {:e} vs {:e}, P(SIR > 55 dB) {:e} vs {:e}",
            rate[0], logt[0], rate[1], logt[1], cover[0], logt_cover[0]
        );
        assert!(
            (rate[0] - logt[0]).abs() < 2e-5,
            "u = {u}: {rate:?} vs {logt:?}"
        );
        assert!(
            (rate[1] - logt[1]).abs() < 1e-5,
            "u = {u}: {rate:?} vs {logt:?}"
        );
        assert!(
            (cover[0] - logt_cover[0]).abs() < 1e-5,
            "u = {u}: {cover:?} vs {logt_cover:?}"
        );
    }
}

#[test]
fn atom_skip_fires_only_where_the_finest_uniform_grid_refuses() {
    // `atoms_unresolvable` sends a u_k node to the ln t grid without any uniform attempt.
    // Where it fires, the finest attempt any path can reach (16 384 points at the first
    // attempt's t_max) must refuse, so the skip changes nothing but the time; on the
    // paper's network it must never fire.
    let corner = Network::builder()
        .alpha(5.0)
        .density_per_km2(100.0)
        .nakagami(0.5, 1.0)
        .k(4)
        .heights(HeightLaw::Uniform {
            min: 0.0,
            max: 200.0,
        })
        .build()
        .unwrap();
    let paper = Network::builder().build().unwrap();
    let x_max = 50f64.exp_m1();
    let th = [0.1, 1.0, 10.0];
    let mut fired = 0;
    for (net, expect_skip) in [(&corner, true), (&paper, false)] {
        let model = Model::new(net).unwrap();
        let tabs = vec![GridTables::new(MAX_T_GRID, net.fading().m)];
        for u in [2e-3, 1e-2, 0.1, 0.5, 1.0, 2.0, 4.0] {
            let cond = model.conditional(u, false).unwrap();
            let (mean, var) = model.grid_signal_moments(&cond);
            let y_q = net.interference_upper_point(u).unwrap();
            for want in [Want::Coverage(&th), Want::Rate { x_max }] {
                let gmax = match want {
                    Want::Coverage(_) => 10.0,
                    Want::Rate { x_max } => x_max,
                };
                let gmin = match want {
                    Want::Coverage(_) => 0.1,
                    Want::Rate { .. } => RATE_LOW_THRESHOLD,
                };
                let t_max = (mean + 14.0 * var.sqrt()).min((gmax * y_q).sqrt());
                let skip = model.atoms_unresolvable(&cond, t_max);
                if !expect_skip {
                    assert!(!skip, "paper network, u = {u}");
                    continue;
                }
                if !skip {
                    continue;
                }
                fired += 1;
                let mut fi = InterferenceGrid::new();
                let outcome = model
                    .on_grid(
                        want,
                        (gmin, gmax, y_q),
                        (t_max, false, (mean, var)),
                        MAX_T_GRID,
                        &tabs,
                        &cond,
                        &mut fi,
                    )
                    .unwrap();
                assert!(
                    matches!(outcome, GridOutcome::Refine),
                    "u = {u}: the finest grid answered where the skip fired"
                );
            }
        }
    }
    eprintln!("the atom skip fired at {fired} of 14 (u_k, quantity) pairs of the corner");
    assert!(fired >= 4, "{fired}");
}

#[test]
fn uniform_height_table_matches_a_direct_double_quadrature() {
    // Ψ(s) of the table (the closed-form height density for uniform heights, and the step
    // table it replaced) against an independent double quadrature of its definition,
    // πλ·E_h∫_{r₀²+h²}^{R²+h²} [1 − (1 + s·p(w))^{−m}] dw: composite Gauss–Legendre in h
    // (8 panels × 20) and, per h, in ln w (panels of 0.25 × 20 up to where |s|·p < 1e-10,
    // then the two-term expansion in closed form, error ~1e-30 relative), at the Euler
    // abscissae k = 0, 1, 6, 13, 26 of y = 0.01 and 0.3 × E[I | u] (both sides of the
    // cut's range) — through both evaluators (`cdf`'s
    // batched one with its four-term cut, and the per-s one). Networks: the paper's, m = 1,
    // a low Hmin (wide ramp), a small disk (the ramps r₀² + h² and R² + h² overlap), the
    // plane, large α with m = 3.
    let nets = [
        Network::builder().build().unwrap(),
        Network::builder().nakagami(1.0, 1.0).build().unwrap(),
        Network::builder()
            .heights(HeightLaw::Uniform {
                min: 1.0,
                max: 120.0,
            })
            .alpha(2.2)
            .build()
            .unwrap(),
        Network::builder()
            .disk(200.0)
            .density_per_km2(100.0)
            .build()
            .unwrap(),
        Network::builder()
            .region(crate::Region::Plane)
            .build()
            .unwrap(),
        Network::builder()
            .nakagami(3.0, 1.0)
            .alpha(5.0)
            .build()
            .unwrap(),
    ];
    let gl = GaussLegendre::new(20);
    let (mut worst_new, mut worst_old, mut worst_euler): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for net in &nets {
        let HeightLaw::Uniform { min: a, max: b } = *net.heights() else {
            unreachable!()
        };
        let f = net.fading();
        let (m, omega, alpha) = (f.m, f.omega, net.alpha());
        let mi = m as u32;
        let q = omega / m;
        let big2 = net.radius().powi(2);
        let pil = std::f64::consts::PI * net.lambda();
        for u in [0.05, 2.0, (0.5 * net.mean_count()).min(9.0)] {
            let r0sq = u / net.lambda_pi();
            let (mean, _) = net.interference_mean_var_given(u).unwrap();
            let s_max = euler_max_abs_s(1e-3 * mean);
            let new = InterferenceTable::new(net, u, s_max).unwrap();
            let old = InterferenceTable::build(net, u, s_max, false).unwrap();
            for yf in [0.01, 0.3] {
                let y = yf * mean;
                let abscissae = euler_abscissae(y);
                let batched = new.log_laplace_euler(y);
                for k in [0, 1, 6, 13, EULER_POINTS - 1] {
                    let sk = abscissae[k];
                    let w_far = (1e10 * sk.norm() * q).powf(2.0 / alpha);
                    let mut reference = Complex64::new(0.0, 0.0);
                    let hp = (b - a) / 8.0;
                    for i in 0..8u32 {
                        for (h, wh) in gl.on(a + f64::from(i) * hp, a + f64::from(i + 1) * hp) {
                            let (lo, hi) = (r0sq + h * h, big2 + h * h);
                            let top = hi.min(w_far.max(lo));
                            let mut inner = Complex64::new(0.0, 0.0);
                            if top > lo {
                                let (xa, xb) = (lo.ln(), top.ln());
                                let panels = ((xb - xa) / 0.25).ceil().max(1.0) as usize;
                                let xp = (xb - xa) / panels as f64;
                                for j in 0..panels {
                                    let x0 = xa + j as f64 * xp;
                                    for (x, wx) in gl.on(x0, x0 + xp) {
                                        let w = x.exp();
                                        let z = sk * (q * w.powf(-alpha / 2.0));
                                        inner += crate::numerics::integer_m_term(z, mi) * (wx * w);
                                    }
                                }
                            }
                            if hi > top {
                                let e1 = InterferenceTable::power_integral(alpha / 2.0, top, hi);
                                let e2 = InterferenceTable::power_integral(alpha, top, hi);
                                inner += sk * (m * q * e1)
                                    - sk * sk * (0.5 * m * (m + 1.0) * q * q * e2);
                            }
                            reference += inner * (pil * wh / (b - a));
                        }
                    }
                    let rel = |v: Complex64| (v - reference).norm() / reference.norm();
                    worst_new = worst_new.max(rel(new.log_laplace_complex(sk)));
                    worst_old = worst_old.max(rel(old.log_laplace_complex(sk)));
                    worst_euler = worst_euler.max(rel(batched[k]));
                }
            }
            eprintln!(
                "α = {alpha}, m = {m}, H ∈ [{a}, {b}], R² = {big2:e}, u = {u}: {} nodes (step table {}); worst so far: closed ρ {worst_new:e} (batched {worst_euler:e}), step table {worst_old:e}",
                new.nodes.len(),
                old.nodes.len()
            );
        }
    }
    assert!(worst_new < 1e-11, "{worst_new}");
    assert!(worst_euler < 1e-11, "{worst_euler}");
}

#[test]
fn skipping_negligible_u_nodes_moves_the_sums_by_at_most_their_weight() {
    // At k = 16 the first u_k nodes carry Gamma(16) weights < 1e-20 and are skipped: the
    // curve and the rate against the full sums with those nodes computed.
    let net = Network::builder().k(16).build().unwrap();
    let nodes = net.exact_u_rule();
    let skipped: Vec<(f64, f64)> = nodes
        .iter()
        .copied()
        .filter(|&(_, w)| w.abs() <= NEGLIGIBLE_U_WEIGHT)
        .collect();
    assert!(skipped.len() >= 3, "{}", skipped.len());
    let th = [0.1, 1.0, 10.0];
    let x_max = 14f64.exp_m1();
    let full = |want: Want<'_>, len: usize| -> Vec<f64> {
        let mut total = vec![0.0; len];
        for &(u, w) in &nodes {
            let v = at_node(&net, u, want).unwrap();
            for (t, x) in total.iter_mut().zip(v) {
                *t += w * x;
            }
        }
        total
    };
    let got = net
        .exact_over_uk(Want::Coverage(&th), 3, InnerRule::Best, &nodes)
        .unwrap();
    let want = full(Want::Coverage(&th), 3);
    let bound: f64 = skipped.iter().map(|&(_, w)| w.abs()).sum::<f64>() + 1e-16;
    for (a, b) in got.iter().zip(&want) {
        assert!((a - b).abs() <= bound, "{a} vs {b}");
    }
    let got = net
        .exact_over_uk(Want::Rate { x_max }, 2, InnerRule::Best, &nodes)
        .unwrap();
    let want = full(Want::Rate { x_max }, 2);
    assert!((got[0] - want[0]).abs() <= bound * x_max.ln_1p() + 1e-14);
    assert!((got[1] - want[1]).abs() <= bound);
}

mod interference;
