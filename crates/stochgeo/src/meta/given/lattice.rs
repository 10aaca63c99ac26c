//! The law of the coherent serving amplitude T = Σ_i X_i of one drop (X_i² ~ Gamma(M_i, s_i),
//! independent) on two nested lattices, by the toolkit's exact cell masses
//! (`toolkit::amplitude::mixture_masses`) and products of the toolkit convolver's
//! spectra.
//!
//! Cell j of a lattice of step dt stands for t_j = (j + k/2)·dt (each of the k terms rounded
//! to its cell's midpoint); E[g(T)] on it is off by O(dt²), so a sum over the coarse (dt) and
//! the fine (dt/2) lattice is Richardson-extrapolated, S_f + (S_f − S_c)/3, with
//! |S_f − S_c|/3 (the fine lattice's error) as the estimate.

use super::ServingTerm;
use crate::toolkit::amplitude::{AmplitudeLaw, Scale, masses_from_spectrum, mixture_masses};
use crate::toolkit::fft::Convolver;
use crate::{Error, Result};

/// The largest 1 − Σ(lattice masses) accepted: the T mass beyond the lattice, which moves a
/// success probability by at most this.
pub(super) const MAX_LOST_MASS: f64 = 1e-9;

/// How often the span is widened (×2) before a typed error.
const MAX_WIDENINGS: usize = 4;

/// T's law on the coarse (index 0, `cells` cells) and fine (index 1, 2·`cells`) lattices
/// over the same span: masses, their prefix sums and the cell points t_j.
pub(super) struct TLattice {
    pub(super) masses: [Vec<f64>; 2],
    pub(super) cum: [Vec<f64>; 2],
    pub(super) t: [Vec<f64>; 2],
    /// 1 − Σ masses (the larger of the two lattices').
    pub(super) lost: f64,
}

/// The span [0, t_max] of T's lattice: mean + 20 sd of T, and at least the largest term's
/// 1 − 1e-16 quantile (a term much larger than the others sets the scale), at most the sum of
/// all terms' quantiles (beyond which T has no mass to 1e-16 per term).
fn span(serving: &[ServingTerm], laws: &[AmplitudeLaw]) -> f64 {
    let (mut mean, mut var, mut top, mut sum_bounds) = (0.0, 0.0, 0.0f64, 0.0);
    for (s, l) in serving.iter().zip(laws) {
        let c = s.power_scale.sqrt();
        let m1 = c * l.mean;
        mean += m1;
        var += (s.power_scale * s.shape - m1 * m1).max(0.0);
        let b = c * l.bound();
        top = top.max(b);
        sum_bounds += b;
    }
    (mean + 20.0 * var.sqrt()).max(top).min(sum_bounds)
}

/// T's law on lattices of `cells` and 2·`cells` cells.
///
/// # Errors
/// [`Error::Quadrature`] when the lattice misses more than [`MAX_LOST_MASS`] of T's law after
/// [`MAX_WIDENINGS`] widenings.
pub(super) fn t_lattice(serving: &[ServingTerm], cells: usize) -> Result<TLattice> {
    let laws: Vec<AmplitudeLaw> = serving
        .iter()
        .map(|s| AmplitudeLaw::new(s.shape, 1.0, s.shape))
        .collect();
    let k = serving.len();
    let mut t_max = span(serving, &laws);
    let mut lost = 1.0;
    for _ in 0..=MAX_WIDENINGS {
        let dt_fine = t_max / (2 * cells) as f64;
        let mut masses: [Vec<f64>; 2] = [Vec::new(), Vec::new()];
        for (r, slot) in masses.iter_mut().enumerate() {
            let n = cells * (r + 1);
            // Each lattice's own cell masses (not the coarse as pair sums of the fine): for a
            // wide non-integer-shape term `mixture_masses` samples the density at midpoints
            // (an O(dt²) redistribution), and only masses discretised the same way at both
            // steps make the error c·dt² on both, which the extrapolation removes.
            let dt = dt_fine * (2 - r) as f64;
            let per_term: Vec<Vec<f64>> = serving
                .iter()
                .enumerate()
                .map(|(i, s)| {
                    let sc = [Scale {
                        c: s.power_scale.sqrt(),
                        w: 1.0,
                        state: i,
                    }];
                    mixture_masses(&sc, &laws, dt, n)
                })
                .collect();
            *slot = if k == 1 {
                per_term.into_iter().next().unwrap_or_default()
            } else {
                let mut conv = Convolver::new(n);
                let mut spec = conv.spectrum(&per_term[0]);
                for f in &per_term[1..] {
                    let g = conv.spectrum(f);
                    for (x, y) in spec.iter_mut().zip(&g) {
                        *x *= y;
                    }
                }
                masses_from_spectrum(&mut conv, spec, n)
            };
        }
        lost = masses
            .iter()
            .map(|m| 1.0 - m.iter().sum::<f64>())
            .fold(0.0, f64::max);
        if lost <= MAX_LOST_MASS {
            let dt = [2.0 * dt_fine, dt_fine];
            let half = k as f64 / 2.0;
            let t = [0, 1].map(|r| {
                (0..masses[r].len())
                    .map(|j| (j as f64 + half) * dt[r])
                    .collect()
            });
            let cum = [0, 1].map(|r| {
                let mut c = Vec::with_capacity(masses[r].len() + 1);
                c.push(0.0);
                for &w in &masses[r] {
                    c.push(c[c.len() - 1] + w);
                }
                c
            });
            return Ok(TLattice {
                masses,
                cum,
                t,
                lost: lost.max(0.0),
            });
        }
        t_max *= 2.0;
    }
    Err(Error::Quadrature {
        what: "conditional success probability: mass of the serving amplitude's law on its lattice",
        value: 1.0 - lost,
        error: lost,
    })
}
