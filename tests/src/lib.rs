//! Cross-crate integration tests live in `tests/`; this library holds what the tests and the
//! examples share: the random scenarios of the analysis-against-simulation cross-check.

use rand::{Rng, RngExt};
use uavcomp::montecarlo::{RunConfig, Scheme, run};
use uavcomp::stochgeo::{HeightLaw, Network};

/// A random network of the analysis-against-simulation cross-check: α in (2, 6], λ log-uniform in
/// [1, 100] /km², m in [0.5, 30] (a quarter below 1, a quarter integers 1..=8, the rest
/// continuous), k in 1..=8, one of five height laws (the default band, a low Hmin of 1 m,
/// Hmin = 0, a fixed height, a tabulated triangle), and a disk holding λπR² = μ UAVs on
/// average with μ log-uniform in [40, 400] (so that drops with fewer than k UAVs are below
/// 1e-6 at k ≤ 8 and the engine's handling of them cannot matter).
pub fn random_network(rng: &mut impl Rng) -> Network {
    let alpha = 6.0 - 4.0 * rng.random::<f64>(); // (2, 6]
    let lambda_km2 = 10f64.powf(2.0 * rng.random::<f64>());
    let m = match rng.random_range(0..4u32) {
        0 => 0.5 + 0.5 * rng.random::<f64>(),
        1 => f64::from(rng.random_range(1..=8u32)),
        _ => 1.0 + 29.0 * rng.random::<f64>(),
    };
    let k = rng.random_range(1..=8usize);
    let heights = match rng.random_range(0..5u32) {
        0 => HeightLaw::default(),
        1 => HeightLaw::Uniform {
            min: 1.0,
            max: 150.0,
        },
        2 => HeightLaw::Uniform {
            min: 0.0,
            max: 200.0,
        },
        3 => HeightLaw::Fixed(20.0 + 180.0 * rng.random::<f64>()),
        _ => HeightLaw::tabulated(vec![30.0, 100.0, 250.0], vec![0.0, 1.0, 0.2])
            .expect("a valid tabulated law"),
    };
    let mu = 40.0 * 10f64.powf(rng.random::<f64>());
    let radius = (mu / (lambda_km2 * 1e-6 * std::f64::consts::PI)).sqrt();
    Network::builder()
        .alpha(alpha)
        .density_per_km2(lambda_km2)
        .nakagami(m, 1.0)
        .k(k)
        .heights(heights)
        .disk(radius)
        .build()
        .expect("the generator draws valid parameters")
}

/// The outcome of one scenario of the cross-check.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// The analysis route used (the network's best).
    pub analysis: String,
    /// Per threshold: (dB, analysis, simulation, σ of the simulation at the analysis' value).
    pub points: Vec<(f64, f64, f64, f64)>,
    /// Seconds spent in the analysis.
    pub analysis_seconds: f64,
}

impl Comparison {
    /// The largest |simulation − analysis| / σ.
    pub fn worst_sigma(&self) -> f64 {
        self.points
            .iter()
            .map(|&(_, a, s, sd)| (s - a).abs() / sd)
            .fold(0.0, f64::max)
    }

    /// The largest |simulation − analysis|.
    pub fn worst_abs(&self) -> f64 {
        self.points
            .iter()
            .map(|&(_, a, s, _)| (s - a).abs())
            .fold(0.0, f64::max)
    }

    /// Whether every point is within `n_sigma`·σ + `abs_tol`.
    pub fn within(&self, n_sigma: f64, abs_tol: f64) -> bool {
        self.points
            .iter()
            .all(|&(_, a, s, sd)| (s - a).abs() <= n_sigma * sd + abs_tol)
    }
}

/// The default (best) analysis against `drops` simulated drops of the proposed scheme at
/// `thresholds_db`. σ is the binomial standard error at the analysis' value, floored at one
/// count.
///
/// # Errors
/// The analysis' or the engine's error, as a string.
pub fn compare(
    net: &Network,
    thresholds_db: &[f64],
    drops: u64,
    seed: u64,
) -> Result<Comparison, String> {
    let lin: Vec<f64> = thresholds_db.iter().map(|t| 10f64.powf(t / 10.0)).collect();
    let t0 = std::time::Instant::now();
    let ev = net.best_evaluator().map_err(|e| e.to_string())?;
    let analysis = ev.coverage(&lin).map_err(|e| e.to_string())?;
    let analysis_seconds = t0.elapsed().as_secs_f64();
    let cfg = RunConfig::new(
        net.clone(),
        vec![Scheme::Proposed],
        thresholds_db.to_vec(),
        drops,
        seed,
    )
    .map_err(|e| e.to_string())?;
    let est = run(&cfg, &|_, _| {}).map_err(|e| e.to_string())?;
    let n = drops as f64;
    let points = est[0]
        .coverage()
        .map_err(|e| e.to_string())?
        .iter()
        .zip(&analysis)
        .map(|(c, &a)| {
            let sd = (a.max(1.0 / n) * (1.0 - a).max(1.0 / n) / n).sqrt();
            (c.threshold_db, a, c.p, sd)
        })
        .collect();
    Ok(Comparison {
        analysis: ev.analysis().name(),
        points,
        analysis_seconds,
    })
}
