//! Interior optima of the Al-Hourani LoS/NLoS channels with noise (exact channel route): the
//! coverage-optimal height in each environment against a dense grid, and a two-variable design
//! (height, λ) under a coverage constraint against a grid search.

mod common;

use common::{Mix, assert_matches_grid, grid_1d};
use rayon::prelude::*;
use stochgeo::{Analysis, Channel, Environment, Network, Noise};
use uavcomp_design::{Constraint, Objective, Options, Parameter, Problem, Variable, optimize};

fn network(env: Environment, k: usize, lambda: f64, p_dbm: f64) -> Network {
    Network::builder()
        .k(k)
        .density_per_km2(lambda)
        .channel(Channel::environment(env).with_noise(Noise::new(p_dbm, 2e9, 10e6, 7.0).unwrap()))
        .build()
        .unwrap()
}

/// In each environment, at a randomized density (1–30 /km²), threshold (−5…5 dB), power
/// (0–30 dBm) and k ∈ {1, 2}, the height maximising P(SINR > θ) found by the scan and Brent
/// equals the maximum of a 61-point grid over 10–600 m to the grid's resolution (9.8 m).
#[test]
fn height_optimum_in_each_environment_matches_a_dense_grid() {
    let mut rng = Mix(4242);
    for (i, env) in Environment::ALL.into_iter().enumerate() {
        let k = 1 + i % 2;
        let lambda = rng.uniform(1.0, 30.0);
        let t = rng.uniform(-5.0, 5.0);
        let p_dbm = rng.uniform(0.0, 30.0);
        let p = Problem::new(
            network(env, k, lambda, p_dbm),
            Analysis::Exact,
            vec![Variable::new(Parameter::Height, 10.0, 600.0, false).unwrap()],
            Objective::Coverage { threshold_db: t },
            vec![],
        )
        .unwrap();
        let opt = optimize(&p, &Options::default(), None).unwrap();
        let g = grid_1d(&p, 0, &[0.0], 61);
        let what = format!("{env}: k = {k}, λ = {lambda:.2} /km², θ = {t:.2} dB, {p_dbm:.1} dBm");
        assert_matches_grid(&p, &opt, &g, 1e-6, &what);
        let s = p.variables()[0].coordinate(opt.best.x[0]);
        assert!(
            s > 0.0 && s < 1.0,
            "{what}: the optimum should be interior, s = {s}"
        );
    }
}

/// The smallest density for which some height gives P(SINR > 0 dB) ≥ 0.36 (urban, k = 1,
/// 0 dBm — a noise-limited budget, so density helps): Nelder–Mead over (height, λ) with the
/// feasibility-first ranking, against an 11 × 11 grid (heights 20–400 m, λ 0.5–16 /km²
/// log-spaced). The optimiser's design is feasible and needs no more density than the grid's
/// best feasible point; and a finer 9 × 9 grid around it (two coarse cells in height, one in λ
/// below it) holds no feasible design with less density beyond its own resolution.
#[test]
fn two_variable_design_under_a_coverage_constraint_matches_a_grid_search() {
    let target = 0.36;
    let p = Problem::new(
        network(Environment::Urban, 1, 4.0, 0.0),
        Analysis::Exact,
        vec![
            Variable::new(Parameter::Height, 20.0, 400.0, false).unwrap(),
            Variable::new(Parameter::Lambda, 0.5, 16.0, true).unwrap(),
        ],
        Objective::MinimiseLambda,
        vec![Constraint::Coverage {
            threshold_db: 0.0,
            at_least: target,
        }],
    )
    .unwrap();
    let opt = optimize(&p, &Options::default(), None).unwrap();
    let (h, l) = (opt.best.x[0], opt.best.x[1]);
    eprintln!(
        "optimiser: h = {h:.2} m, λ = {l:.4} /km², coverage {:.6}, {} evaluations, {} iterations, {:?}",
        opt.best.constraints[0],
        opt.evaluations.len(),
        opt.iterations,
        opt.terminations
    );
    assert!(opt.feasible());
    let vars = p.variables();
    let grid = |hs: Vec<f64>, ls: Vec<f64>| -> Vec<(f64, f64, f64)> {
        let pts: Vec<(f64, f64)> = ls
            .iter()
            .flat_map(|&l| hs.iter().map(move |&h| (h, l)))
            .collect();
        pts.par_iter()
            .map(|&(h, l)| (h, l, p.evaluate(&[h, l]).unwrap().constraints[0]))
            .collect()
    };
    let coarse = grid(
        (0..11).map(|i| vars[0].at(f64::from(i) / 10.0)).collect(),
        (0..11).map(|i| vars[1].at(f64::from(i) / 10.0)).collect(),
    );
    let best_grid = coarse
        .iter()
        .filter(|c| c.2 >= target)
        .map(|c| c.1)
        .fold(f64::INFINITY, f64::min);
    eprintln!("coarse grid: least feasible λ = {best_grid:.4} /km²");
    assert!(
        best_grid.is_finite(),
        "the coarse grid found no feasible design"
    );
    assert!(
        l <= best_grid * (1.0 + 1e-12),
        "optimiser λ {l} > grid's {best_grid}"
    );
    // The finer grid: heights h ± 2 coarse cells (38 m), λ from one coarse cell below
    // (a factor 32^0.1) up to the optimiser's.
    let cell_h = 38.0;
    let ratio = 32f64.powf(0.1);
    let hs: Vec<f64> = (0..9)
        .map(|i| (h - 2.0 * cell_h + f64::from(i) * cell_h / 2.0).clamp(20.0, 400.0))
        .collect();
    let ls: Vec<f64> = (0..9)
        .map(|i| (l / ratio * ratio.powf(f64::from(i) / 8.0)).max(0.5))
        .collect();
    let fine = grid(hs, ls);
    let fine_step = ratio.powf(1.0 / 8.0);
    let best_fine = fine
        .iter()
        .filter(|c| c.2 >= target)
        .map(|c| c.1)
        .fold(f64::INFINITY, f64::min);
    eprintln!("fine grid: least feasible λ = {best_fine:.4} /km² (step factor {fine_step:.4})");
    assert!(
        best_fine >= l / fine_step * (1.0 - 1e-9),
        "a fine-grid design needs only λ = {best_fine} < optimiser's {l} / {fine_step}"
    );
}
