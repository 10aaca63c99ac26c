//! The link processes against independent computations: J₀ against mpmath and its power
//! series, the fading chain's autocorrelation against ρ^{2j} and its transition against the
//! Gaussian components it stands for, the blockage's joint LoS probability against the
//! bivariate normal integral.

use super::*;
use montecarlo::stats::Mean;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;

/// J₀ at mpmath's values (mpmath 1.3 `besselj(0, x)`, 30 digits), across both methods and
/// the switch at 1e4, and at its first zero.
#[test]
fn bessel_j0_matches_mpmath() {
    let table = [
        (0.5, 0.938_469_807_240_812_9),
        (1.0, 0.765_197_686_557_966_6),
        (2.0, 0.223_890_779_141_235_67),
        (5.0, -0.177_596_771_314_338_3),
        (10.0, -0.245_935_764_451_348_34),
        (41.887_902_047_863_91, -0.119_170_611_795_496_77),
        (100.0, 0.019_985_850_304_223_122),
        (1000.0, 0.024_786_686_152_420_175),
        (9999.5, -0.004_478_727_403_128_425),
        (1e4, -0.007_096_160_353_388_801),
        (12345.678, 3.058_671_332_275_825e-5),
        (1e6, 3.310_430_137_398_737_4e-4),
    ];
    for (x, want) in table {
        let got = bessel_j0(x);
        assert!((got - want).abs() < 2e-15, "J0({x}) = {got}, mpmath {want}");
        assert_eq!(bessel_j0(-x), got);
    }
    assert!(bessel_j0(2.404_825_557_695_773).abs() < 1e-15);
    assert_eq!(bessel_j0(0.0), 1.0);
}

/// J₀ against its power series Σ (−x²/4)^k/(k!)² (an independent route) on random x in
/// [0, 8], where the series loses at most a few digits to cancellation.
#[test]
fn bessel_j0_matches_its_power_series() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for _ in 0..200 {
        let x = 8.0 * rng.random::<f64>();
        let q = -x * x / 4.0;
        let (mut term, mut sum) = (1.0, 1.0);
        for k in 1..60 {
            term *= q / f64::from(k * k);
            sum += term;
        }
        assert!((bessel_j0(x) - sum).abs() < 1e-13, "x = {x}");
    }
}

/// Stationary chains of [`gamma_markov_step`] keep the Gamma(shape, scale) marginal and their
/// autocorrelation at lags 1, 4 and 12 is the model's ρ^{2j}, within 4σ (σ over independent
/// chains, with the exact marginal moments), for shapes from 0.55 to 64 and ρ² from 0.3 to
/// 0.97 drawn at random.
#[test]
fn fading_chain_autocorrelation_is_rho_to_the_2j() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let lags = [1usize, 4, 12];
    let cases = [
        (0.55, 1.0, 0.9),
        (1.0, 0.5, 0.5),
        (2.7, 0.37, 0.97),
        (17.3, 0.05, 0.3),
    ];
    let extra: Vec<(f64, f64, f64)> = (0..3)
        .map(|_| {
            (
                0.5 + 63.5 * rng.random::<f64>().powi(3),
                0.01 + rng.random::<f64>(),
                0.3 + 0.67 * rng.random::<f64>(),
            )
        })
        .collect();
    for &(shape, scale, rho2) in cases.iter().chain(&extra) {
        let law = Gamma::new(shape, scale).unwrap();
        let (mu, var) = (shape * scale, shape * scale * scale);
        let mut acf: Vec<Mean> = vec![Mean::default(); lags.len()];
        let (mut last, mut last2) = (Mean::default(), Mean::default());
        for _ in 0..4000 {
            let mut x = vec![law.sample(&mut rng)];
            for _ in 0..12 {
                let next = gamma_markov_step(&mut rng, x[x.len() - 1], shape, scale, rho2).unwrap();
                x.push(next);
            }
            for (a, &j) in acf.iter_mut().zip(&lags) {
                a.add((x[0] - mu) * (x[j] - mu) / var);
            }
            last.add(x[12] / mu);
            last2.add((x[12] - mu).powi(2) / var);
        }
        for (a, &j) in acf.iter().zip(&lags) {
            let (m, ci) = a.estimate("acf").unwrap();
            let want = rho2.powi(j as i32);
            assert!(
                (m - want).abs() < 4.0 * ci / 1.96,
                "shape {shape}, ρ² {rho2}, lag {j}: {m} ± {ci} vs {want}"
            );
        }
        let (m, ci) = last.estimate("mean").unwrap();
        assert!((m - 1.0).abs() < 4.0 * ci / 1.96, "shape {shape}: mean {m}");
        let (v, ci) = last2.estimate("var").unwrap();
        assert!(
            (v - 1.0).abs() < 4.0 * ci / 1.96,
            "shape {shape}: variance {v}"
        );
    }
}

/// For 2·shape an integer the chain is the squared norm of 2·shape real Gauss–Markov
/// components: from a given gain x, one step of [`gamma_markov_step`] and one step of the
/// components (a random direction of norm² x, each z' = ρz + √(1 − ρ²)σw, σ² = scale/2) have the
/// same law — mean, variance and P(X' ≤ x) agree within 4σ.
#[test]
fn fading_step_is_the_gaussian_components_step() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let normal = |rng: &mut ChaCha8Rng| -> f64 { rng.sample(StandardNormal) };
    for (shape, scale, rho2, x) in [
        // (shape, scale, ρ², x)
        (0.5f64, 1.0f64, 0.6f64, 0.3f64),
        (1.0, 2.0, 0.8, 5.0),
        (1.5, 0.4, 0.3, 0.1),
        (3.0, 1.0 / 3.0, 0.95, 1.2),
    ] {
        let dims = (2.0 * shape) as usize;
        let (rho, sigma) = (f64::sqrt(rho2), f64::sqrt(scale / 2.0));
        let n = 40_000;
        let (mut a, mut b) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for _ in 0..n {
            a.push(gamma_markov_step(&mut rng, x, shape, scale, rho2).unwrap());
            let dir: Vec<f64> = (0..dims).map(|_| normal(&mut rng)).collect();
            let norm = dir.iter().map(|d| d * d).sum::<f64>().sqrt();
            let y: f64 = dir
                .iter()
                .map(|d| {
                    let z = d / norm * x.sqrt();
                    (rho * z + (1.0 - rho2).sqrt() * sigma * normal(&mut rng)).powi(2)
                })
                .sum();
            b.push(y);
        }
        let stats = |v: &[f64]| {
            let m = v.iter().sum::<f64>() / n as f64;
            let s2 = v.iter().map(|y| (y - m).powi(2)).sum::<f64>() / (n as f64 - 1.0);
            let below = v.iter().filter(|&&y| y <= x).count() as f64 / n as f64;
            (m, s2, below)
        };
        let ((ma, va, pa), (mb, vb, pb)) = (stats(&a), stats(&b));
        let se_m = ((va + vb) / n as f64).sqrt();
        assert!(
            (ma - mb).abs() < 4.0 * se_m,
            "shape {shape}: mean {ma} vs {mb}"
        );
        // The variance of a sample variance ≈ 2σ⁴/n (Gaussian) to a few σ⁴/n here: 3σ⁴/n·4.
        let se_v = (3.0 * (va * va + vb * vb) / n as f64).sqrt() * 2.0;
        assert!(
            (va - vb).abs() < 4.0 * se_v,
            "shape {shape}: variance {va} vs {vb}"
        );
        let se_p = (pa * (1.0 - pa) * 2.0 / n as f64).sqrt();
        assert!(
            (pa - pb).abs() < 4.0 * se_p,
            "shape {shape}: P(X' <= x) {pa} vs {pb}"
        );
        // The conditional mean is the closed form ρ²x + (1 − ρ²)·shape·scale.
        let want = rho2 * x + (1.0 - rho2) * shape * scale;
        assert!(
            (ma - want).abs() < 4.0 * (va / n as f64).sqrt(),
            "shape {shape}"
        );
    }
}

/// ρ² = 1 (a user at rest) and 1 − ρ² below [`MIN_DECORRELATION`] hold the gain; bad input is
/// a typed error.
#[test]
fn fading_step_holds_at_rest_and_refuses_bad_input() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    assert_eq!(
        gamma_markov_step(&mut rng, 0.7, 2.0, 0.5, 1.0).unwrap(),
        0.7
    );
    assert_eq!(
        gamma_markov_step(&mut rng, 0.7, 2.0, 0.5, 1.0 - 1e-13).unwrap(),
        0.7
    );
    assert_ne!(
        gamma_markov_step(&mut rng, 0.7, 2.0, 0.5, 1.0 - 1e-9).unwrap(),
        0.7
    );
    for (x, shape, scale, rho2) in [
        (0.7, 2.0, 0.5, 1.5),
        (0.7, 0.0, 0.5, 0.5),
        (0.7, 2.0, -1.0, 0.5),
        (-1.0, 2.0, 0.5, 0.5),
        (0.7, 2.0, 0.5, f64::NAN),
    ] {
        assert!(gamma_markov_step(&mut rng, x, shape, scale, rho2).is_err());
    }
    let f = Fading::GaussMarkov { carrier_hz: 2e9 };
    assert_eq!(f.power_correlation(0.0, 0.1), Some(1.0));
    // 10 m/s at 2 GHz: f_D = 66.7 Hz, coherence ≈ 0.423/f_D = 6.3 ms; over 0.1 s ρ² ≈ 0.014.
    let r2 = f.power_correlation(10.0, 0.1).unwrap();
    let x = std::f64::consts::TAU * 10.0 * 2e9 / SPEED_OF_LIGHT * 0.1;
    assert!((r2 - bessel_j0(x).powi(2)).abs() < 1e-15 && r2 < 0.02);
    assert_eq!(
        Fading::Block { coherence: 0.1 }.power_correlation(10.0, 0.1),
        None
    );
}

/// Φ₂(a, a; r) = P(Z₁ < a, Z₂ < a) for standard normals with correlation r, by quadrature of
/// ∫_{−∞}^{a} φ(x) Φ((a − r x)/√(1 − r²)) dx (an independent route to the joint law).
fn bivariate_normal_cdf(a: f64, r: f64) -> f64 {
    let phi = |x: f64| (-0.5 * x * x).exp() / (std::f64::consts::TAU).sqrt();
    let s = (1.0 - r * r).sqrt();
    stochgeo::numerics::integrate(
        "bivariate normal",
        |x| phi(x) * normal_cdf((a - r * x) / s),
        -12.0,
        a,
        1e-12,
        1e-15,
    )
    .unwrap()
}

/// The spatially consistent state: along a path with steps of d metres, a link with P_LoS = p
/// is LoS at both ends of j steps with probability Φ₂(a, a; e^{−jd/d_corr}), a = Φ⁻¹(p), at
/// three lags within 4σ, and LoS alone with probability p (the marginal is kept).
#[test]
fn blockage_joint_probability_is_the_bivariate_normal() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let (d, dcorr) = (5.0, UMA_LOS_CORRELATION_DISTANCE);
    let r = (-d / dcorr).exp();
    let lags = [1usize, 5, 20];
    for p in [0.3, 0.8] {
        let a = normal_quantile(p);
        assert!((normal_cdf(a) - p).abs() < 5e-11);
        let chains = 20_000u64;
        let mut both = [0u64; 3];
        let mut marginal = 0u64;
        for _ in 0..chains {
            let v: f64 = rng.sample(Open01);
            let z0 = normal_quantile(v);
            let mut z = z0;
            let mut at = Vec::with_capacity(21);
            at.push(z);
            for _ in 0..20 {
                z = blockage_step(&mut rng, z, r);
                at.push(z);
            }
            for (b, &j) in both.iter_mut().zip(&lags) {
                *b += u64::from(normal_cdf(at[0]) < p && normal_cdf(at[j]) < p);
            }
            marginal += u64::from(normal_cdf(at[20]) < p);
        }
        for (b, &j) in both.iter().zip(&lags) {
            let want = bivariate_normal_cdf(a, r.powi(j as i32));
            let got = *b as f64 / chains as f64;
            let sigma = (want * (1.0 - want) / chains as f64).sqrt();
            assert!(
                (got - want).abs() < 4.0 * sigma,
                "p {p}, lag {j}: {got} vs {want}"
            );
        }
        let got = marginal as f64 / chains as f64;
        let sigma = (p * (1.0 - p) / chains as f64).sqrt();
        assert!((got - p).abs() < 4.0 * sigma, "p {p}: marginal {got}");
    }
    // The two limits of the oracle: independence (p²) and identity (p).
    assert!((bivariate_normal_cdf(normal_quantile(0.3), 0.0) - 0.09).abs() < 1e-10);
}

/// Bad model parameters are typed errors naming the parameter.
#[test]
fn bad_model_parameters_are_refused() {
    for f in [
        Fading::Block { coherence: 0.0 },
        Fading::Block {
            coherence: f64::INFINITY,
        },
        Fading::GaussMarkov { carrier_hz: 1e3 },
        Fading::GaussMarkov {
            carrier_hz: f64::NAN,
        },
    ] {
        assert!(matches!(
            f.validate(),
            Err(crate::Error::InvalidParameter { .. })
        ));
    }
    for b in [
        Blockage::Exponential { distance: 0.0 },
        Blockage::Exponential { distance: 1e9 },
    ] {
        assert!(b.validate().is_err());
    }
    assert!(Blockage::Independent.validate().is_ok());
}
