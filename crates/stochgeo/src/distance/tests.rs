//! Unit tests of `distance` (a sibling file: the module itself holds no test code).

use super::*;
use crate::network::HeightLaw;
use crate::numerics::{integrate, integrate_to_infinity};

fn net() -> Network {
    Network::builder()
        .density_per_km2(16.0)
        .alpha(2.8)
        .build()
        .unwrap()
}

/// Independent 2D quadrature of E[d_n^-β] = ∫∫ f_H(h) f_{r_n}(r) (r² + h²)^{-β/2} dr dh in
/// the original variables, adaptive in both.
fn moment_2d(net: &Network, n: usize, beta: f64) -> f64 {
    let (lo, hi) = net.heights().range();
    let inner = |h: f64| {
        let rs = (n as f64 / net.lambda_pi()).sqrt();
        integrate_to_infinity(
            "t",
            |r| net.horizontal_pdf(n, r) * (r * r + h * h).powf(-beta / 2.0),
            0.0,
            rs,
            1e-13,
            0.0,
        )
        .unwrap()
    };
    integrate("t", |h| inner(h) / (hi - lo), lo, hi, 1e-13, 0.0).unwrap()
}

#[test]
fn moment_matches_direct_2d_quadrature() {
    let net = net();
    for n in 1..=4 {
        for &beta in &[1.2, 1.4, 2.0, 2.8, 4.0, 5.6] {
            let a = net.moment(n, beta).unwrap();
            let b = moment_2d(&net, n, beta);
            assert!(((a - b) / b).abs() < 1e-10, "n={n} β={beta}: {a} vs {b}");
        }
    }
    // Large a (dense network, high UAVs): the closed form cancels and the guard switches
    // to quadrature; still right.
    let dense = Network::builder()
        .density_per_km2(400.0)
        .heights(HeightLaw::Uniform {
            min: 200.0,
            max: 300.0,
        })
        .build()
        .unwrap();
    for n in [1, 4, 8] {
        let (a, b) = (dense.moment(n, 2.8).unwrap(), moment_2d(&dense, n, 2.8));
        assert!(((a - b) / b).abs() < 1e-10, "dense n={n}: {a} vs {b}");
    }
}

#[test]
fn zero_height_moments_are_gamma_ratios_or_divergent() {
    let net = Network::builder()
        .heights(HeightLaw::Fixed(0.0))
        .build()
        .unwrap();
    // E[r_n^-β] = (λπ)^{β/2} Γ(n − β/2)/Γ(n).
    let v = net.moment(3, 2.8).unwrap();
    let exact = net.lambda_pi().powf(1.4) * crate::numerics::gamma(1.6) / 2.0;
    assert!(((v - exact) / exact).abs() < 1e-13);
    assert!(matches!(net.moment(1, 2.8), Err(Error::Divergent { .. })));
}

#[test]
fn cross_moment_against_double_quadrature_and_bounds() {
    let net = net();
    let lp = net.lambda_pi();
    let nodes = net.heights().nodes();
    let g = |u: f64, s: f64| -> f64 {
        nodes
            .iter()
            .map(|&(h, w)| w * (u + lp * h * h).powf(-s))
            .sum()
    };
    // Independent: nested adaptive quadrature over (u_i, w) with no closed form inside.
    let direct = |i: usize, j: usize, beta: f64| {
        let s = beta / 2.0;
        let gi = ln_gamma(i as f64);
        let gd = ln_gamma((j - i) as f64);
        let outer = |u: f64| {
            let inner = integrate_to_infinity(
                "t",
                |w: f64| {
                    if w <= 0.0 && j - i > 1 {
                        0.0
                    } else {
                        (((j - i) as f64 - 1.0) * w.ln() - w - gd).exp() * g(u + w, s)
                    }
                },
                0.0,
                (j - i) as f64,
                1e-12,
                0.0,
            )
            .unwrap();
            let d = if i == 1 {
                (-u).exp()
            } else {
                ((i as f64 - 1.0) * u.ln() - u - gi).exp()
            };
            d * g(u, s) * inner
        };
        lp.powf(beta) * integrate_to_infinity("t", outer, 0.0, i as f64, 1e-12, 0.0).unwrap()
    };
    for &(i, j) in &[(1, 2), (1, 4), (2, 3), (3, 4)] {
        let a = net.cross_moment(i, j, 1.4).unwrap();
        let b = direct(i, j, 1.4);
        assert!(((a - b) / b).abs() < 1e-9, "({i},{j}): {a} vs {b}");
        // Dependence: positive correlation, bounded by Cauchy–Schwarz.
        let (mi, mj) = (net.moment(i, 1.4).unwrap(), net.moment(j, 1.4).unwrap());
        let (si, sj) = (net.moment(i, 2.8).unwrap(), net.moment(j, 2.8).unwrap());
        assert!(a > mi * mj && a <= (si * sj).sqrt());
    }
}

#[test]
fn distance_pdf_integrates_to_cdf() {
    let net = net();
    for n in [1, 4] {
        for &x in &[120.0, 250.0, 400.0] {
            let c = integrate(
                "t",
                |y| net.distance_pdf(n, y).unwrap(),
                50.0,
                x,
                1e-10,
                0.0,
            )
            .unwrap();
            assert!(
                (c - net.distance_cdf(n, x).unwrap()).abs() < 1e-9,
                "n={n} x={x}"
            );
        }
    }
}
