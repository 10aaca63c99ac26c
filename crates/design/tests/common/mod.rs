//! Shared helpers of the design tests: the independent route is a dense grid of the same
//! objective, evaluated in parallel (its order does not matter: each point is a pure function).

#![allow(dead_code, unreachable_pub)]

use rayon::prelude::*;
use uavcomp_design::{Evaluation, Optimum, Problem};

/// `n` evenly spaced coordinates s in [0, 1] of one variable, as design points with the other
/// variables at `others` (their values, `None` at the moving index `i`).
pub fn grid_1d(p: &Problem, i: usize, others: &[f64], n: usize) -> Vec<Evaluation> {
    let v = p.variables()[i];
    let xs: Vec<Vec<f64>> = (0..n)
        .map(|j| {
            let mut x = others.to_vec();
            x[i] = v.at(j as f64 / (n - 1) as f64);
            x
        })
        .collect();
    xs.par_iter().map(|x| p.evaluate(x).unwrap()).collect()
}

/// The grid's best by the problem's own ranking (feasibility first), first on ties.
pub fn grid_best(p: &Problem, g: &[Evaluation]) -> usize {
    (0..g.len())
        .min_by(|&a, &b| p.cost(&g[a]).total_cmp(&p.cost(&g[b])).then(a.cmp(&b)))
        .unwrap()
}

/// The optimiser's one-variable answer equals the dense grid's to the grid's resolution:
/// (1) its objective is no worse than the grid's best (up to `eps`); (2) it is no better than
/// the grid's best by more than the objective changes over one grid cell next to that point;
/// (3) it lies within one grid cell of the grid's best point, unless the objective there is
/// flat to within `eps` (then the grid cannot tell the points apart).
pub fn assert_matches_grid(p: &Problem, opt: &Optimum, g: &[Evaluation], eps: f64, what: &str) {
    let i = 0;
    let v = p.variables()[i];
    let j = grid_best(p, g);
    let f = |e: &Evaluation| -p.cost(e);
    let fg = f(&g[j]);
    let fo = f(&opt.best);
    let cell = 1.0 / (g.len() - 1) as f64;
    let rise = [j.saturating_sub(1), (j + 1).min(g.len() - 1)]
        .iter()
        .map(|&n| (fg - f(&g[n])).abs())
        .fold(0.0, f64::max);
    let s_opt = v.coordinate(opt.best.x[i]);
    let s_grid = v.coordinate(g[j].x[i]);
    eprintln!(
        "{what}: optimiser {} at s = {s_opt:.5} (x = {}, {} evaluations); grid max {} at s = {s_grid:.5}, cell {cell:.4}, rise {rise:.2e}",
        fo,
        opt.best.x[i],
        opt.evaluations.len(),
        fg
    );
    assert!(
        fo >= fg - eps,
        "{what}: optimiser {fo} below the grid's {fg}"
    );
    assert!(
        fo <= fg + rise + eps,
        "{what}: optimiser {fo} above grid {fg} by more than a cell's rise {rise}"
    );
    assert!(
        (s_opt - s_grid).abs() <= cell * 1.0001 || (fo - fg).abs() <= eps,
        "{what}: optimiser at s = {s_opt}, grid at s = {s_grid} (cell {cell})"
    );
}

/// A small deterministic generator for randomized scenarios (SplitMix64).
pub struct Mix(pub u64);

impl Mix {
    /// A uniform number in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        lo + (hi - lo) * ((z >> 11) as f64 / (1u64 << 53) as f64)
    }
}
