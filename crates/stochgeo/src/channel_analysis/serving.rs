//! The serving amplitude T of a channel given the conditioning: per-state Nakagami(N·m)
//! laws, exact cell masses of the scale mixtures, and T's law split by the link states of its
//! k terms, convolved as products of the toolkit convolver's spectra.

#[allow(clippy::wildcard_imports)]
use super::*;
pub(super) use crate::toolkit::amplitude::{AmplitudeLaw, masses_from_spectrum, mixture_masses};

/// One part of T's law: cell masses on [j·dt, (j+1)·dt) of the sum of k amplitudes, each term
/// rounded to its cell's midpoint, so that cell j stands for t_j = (j + k/2)·dt.
pub(super) struct Piece {
    pub(super) masses: Vec<f64>,
    pub(super) dt: f64,
}

/// State combinations of the serving set lighter than this are left out (their mass shows in
/// the mass check).
pub(super) const MIN_PIECE_WEIGHT: f64 = 1e-15;

/// The largest 1 − Σ(cell masses) of T's law accepted (a self-check of the grids' span: with
/// exact cell masses nothing else loses mass): the route's stated accuracy, 1e-6, since the
/// missing mass moves a coverage by at most that much (1e-7 refused heavy-tailed sets of many
/// terms, e.g. k = 14 at a 0.74 m height, whose grids miss 1.0–5.2e-7).
pub(super) const MAX_MASS_DEFECT: f64 = 1e-6;

/// The largest Richardson estimate |c₂ₙ − cₙ|/3 of the fine grid's coverage error accepted
/// at a grid size (observed ≤ 2e-5 at n = 8 192 over the extension figure's scenarios; the
/// extrapolated value, one order higher, is then accurate to ~1e-6). Above it the grid is
/// refined ([`GRID_REFINEMENTS`]); 1e-4 was accepted without refinement before.
pub(super) const MAX_GRID_ERROR: f64 = 1e-5;

/// The largest Richardson estimate accepted after the last refinement ([`GRID_REFINEMENTS`]):
/// where three doublings leave the estimate at 1–4e-5 it no longer falls like dt² (what is
/// left is the F_I interpolation read at other points, not the grid's rounding), so the
/// estimate bounds the fine grid's error there; the value is then good to this, not ~1e-6.
pub(super) const MAX_FINAL_GRID_ERROR: f64 = 5e-5;

/// How often [`Prepared::conditional_coverage`] doubles T's grid before its typed error
/// (8 192 → 65 536 coarse cells: heights near 0 with the strongest association need three).
pub(super) const GRID_REFINEMENTS: usize = 3;

/// The most F_I inversions of one conditioning node's grid (a bound on the work: 128 points
/// per unit over 128 units of ln y).
pub(super) const MAX_Y_POINTS: usize = 16_384;

impl Prepared<'_> {
    /// T's law given the conditional serving laws, as [`Piece`]s on their own grids.
    ///
    /// With two link states, the serving set is split by the states of its k terms: the two
    /// *pure* combinations (the k-th and all k − 1 inner terms in state ξ, weight
    /// p_ξ·q_ξ^{k−1}) each get a grid spanning that state alone, so that an all-NLoS set, tens of
    /// dB weaker than a LoS one, is resolved on its own scale; every *mixed* combination shares
    /// one grid spanning both states (in it, a LoS term sets the scale). On each grid the
    /// (k − 1)-fold convolution is a product of spectra: mixed = Σ_s p_s F_s·(Q^{k−1} −
    /// (q_s G_s)^{k−1}), Q = q₀G₀ + q₁G₁ (binomial over the inner states, pure term removed).
    pub(super) fn serving_law(
        &self,
        kth: &[Scale],
        inner: &[Scale],
        laws: &[AmplitudeLaw],
        cells: usize,
    ) -> Result<[Vec<Piece>; 2]> {
        let kin = self.net.k() - 1;
        let ns = laws.len();
        // Span of a grid: mean + 16 sd of T, and at least twice the largest single term's bound.
        let t_max = |kg: &[Scale], ig: &[Scale]| {
            let moments = |sc: &[Scale]| {
                sc.iter().fold((0.0, 0.0, 0.0f64), |(m1, m2, b), s| {
                    let l = &laws[s.state];
                    (
                        m1 + s.w * s.c * l.mean,
                        m2 + s.w * s.c * s.c * l.spread,
                        b.max(s.c * l.bound()),
                    )
                })
            };
            let (km1, km2, kb) = moments(kg);
            let (im1, im2, ib) = moments(ig);
            let n = kin as f64;
            let mean = km1 + n * im1;
            let var = (km2 - km1 * km1).max(0.0) + n * (im2 - im1 * im1).max(0.0);
            (mean + 16.0 * var.sqrt()).max(2.0 * kb.max(if kin > 0 { ib } else { 0.0 }))
        };
        // Scales of one state, normalised, with their total weight.
        let split = |sc: &[Scale], xi: usize| {
            let v: Vec<Scale> = sc.iter().filter(|s| s.state == xi).copied().collect();
            let w: f64 = v.iter().map(|s| s.w).sum();
            let v = if w > 0.0 {
                v.into_iter().map(|s| Scale { w: s.w / w, ..s }).collect()
            } else {
                Vec::new()
            };
            (v, w)
        };
        let kth_by: Vec<(Vec<Scale>, f64)> = (0..ns).map(|xi| split(kth, xi)).collect();
        let inner_by: Vec<(Vec<Scale>, f64)> = (0..ns)
            .map(|xi| {
                if kin > 0 {
                    split(inner, xi)
                } else {
                    (Vec::new(), 1.0)
                }
            })
            .collect();
        // Both resolutions at once: the coarse grid (cells) has twice the fine grid's step over
        // the same span, so a component's coarse cell masses are sums of fine pairs.
        let mut spectra = [Convolver::new(cells), Convolver::new(2 * cells)];
        let masses = |sc: &[Scale], dt_fine: f64| {
            let fine = mixture_masses(sc, laws, dt_fine, 2 * cells);
            let coarse: Vec<f64> = fine.chunks(2).map(|c| c[0] + c[1]).collect();
            [coarse, fine]
        };
        let powk = |z: Complex64| z.powu(kin as u32);
        let mut pieces: [Vec<Piece>; 2] = [Vec::new(), Vec::new()];
        let mut pure_weight = 0.0;
        for xi in 0..ns {
            let ((kg, p), (ig, q)) = (&kth_by[xi], &inner_by[xi]);
            let w = if ns == 1 { 1.0 } else { p * q.powi(kin as i32) };
            pure_weight += w;
            if w < MIN_PIECE_WEIGHT {
                continue;
            }
            let dt_fine = t_max(kg, ig) / (2 * cells) as f64;
            let f = masses(kg, dt_fine);
            let g = (kin > 0).then(|| masses(ig, dt_fine));
            for r in 0..2 {
                let mut spec = spectra[r].spectrum(&f[r]);
                match &g {
                    Some(g) => {
                        let g = spectra[r].spectrum(&g[r]);
                        for (x, y) in spec.iter_mut().zip(&g) {
                            *x *= powk(*y) * w;
                        }
                    }
                    None => spec.iter_mut().for_each(|x| *x *= w),
                }
                let n = cells * (r + 1);
                pieces[r].push(Piece {
                    masses: masses_from_spectrum(&mut spectra[r], spec, n),
                    dt: dt_fine * (2 - r) as f64,
                });
            }
        }
        if ns == 2 && kin > 0 && 1.0 - pure_weight >= MIN_PIECE_WEIGHT {
            let dt_fine = t_max(kth, inner) / (2 * cells) as f64;
            let fm: Vec<[Vec<f64>; 2]> = kth_by.iter().map(|(s, _)| masses(s, dt_fine)).collect();
            let gm: Vec<[Vec<f64>; 2]> = inner_by.iter().map(|(s, _)| masses(s, dt_fine)).collect();
            let (p, q) = ([kth_by[0].1, kth_by[1].1], [inner_by[0].1, inner_by[1].1]);
            for r in 0..2 {
                let f: Vec<Vec<Complex64>> =
                    fm.iter().map(|m| spectra[r].spectrum(&m[r])).collect();
                let g: Vec<Vec<Complex64>> =
                    gm.iter().map(|m| spectra[r].spectrum(&m[r])).collect();
                let spec = (0..f[0].len())
                    .map(|i| {
                        let (g0, g1) = (g[0][i] * q[0], g[1][i] * q[1]);
                        let all = powk(g0 + g1);
                        f[0][i] * p[0] * (all - powk(g0)) + f[1][i] * p[1] * (all - powk(g1))
                    })
                    .collect();
                let n = cells * (r + 1);
                pieces[r].push(Piece {
                    masses: masses_from_spectrum(&mut spectra[r], spec, n),
                    dt: dt_fine * (2 - r) as f64,
                });
            }
        }
        for ps in &pieces {
            let mass: f64 = ps.iter().map(|p| p.masses.iter().sum::<f64>()).sum();
            // A deficit means a grid too short (or a left-out combination); an excess, round-off.
            if !(1.0 - mass < MAX_MASS_DEFECT && mass - 1.0 < 1e-9) {
                return Err(Error::Quadrature {
                    what: "channel route: mass of the serving amplitude's law on its grids",
                    value: mass,
                    error: (1.0 - mass).abs(),
                });
            }
        }
        Ok(pieces)
    }
}
