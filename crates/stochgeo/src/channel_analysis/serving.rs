//! The serving amplitude T of a channel given the conditioning: per-state Nakagami(N·m)
//! laws, exact cell masses of the scale mixtures, and T's law split by the link states of its
//! k terms, convolved as products of the toolkit convolver's spectra.

#[allow(clippy::wildcard_imports)]
use super::*;

/// Per-state amplitude law: shape M = N·m, spread Ω_A = N·Ω.
pub(super) struct AmplitudeLaw {
    pub(super) shape: f64,
    pub(super) spread: f64,
    pub(super) ln_norm: f64,
    pub(super) mean: f64,
}

impl AmplitudeLaw {
    pub(super) fn new(m: f64, n: f64, omega: f64) -> Self {
        let shape = n * m;
        let spread = n * omega;
        let ln_norm = 2f64.ln() + shape * shape.ln() - ln_gamma(shape) - shape * spread.ln();
        let mean = (ln_gamma(shape + 0.5) - ln_gamma(shape)).exp() * (spread / shape).sqrt();
        Self {
            shape,
            spread,
            ln_norm,
            mean,
        }
    }
    /// The amplitude's upper bound (quantile 1 − 1e-16).
    pub(super) fn bound(&self) -> f64 {
        (self.spread * gamma_upper_bound(self.shape) / self.shape).sqrt()
    }
}

/// Non-integer shapes: components spanning fewer cells than this get exact cell masses from
/// P(M, ·) at the cell edges; wider ones midpoint samples rescaled to their exact mass on the
/// grid (the midpoint rule's O(dt²) error is then a redistribution inside the component).
pub(super) const NARROW_CELLS: f64 = 64.0;
/// Integer shapes up to this get exact cell masses from the closed upper tail (M terms a cell).
pub(super) const MAX_CLOSED_SHAPE: f64 = 64.0;

/// The exact cell masses P(c·A ∈ [j·dt, (j+1)·dt)), j < n, of the mixture Σ w·law(c·A), A ~
/// Nakagami(M, Ω_A) (mass beyond n·dt is dropped and shows up in the caller's mass check).
///
/// Why masses and not point values of the density: LoS and NLoS scales differ by orders of
/// magnitude, so on a grid sized for the LoS terms an NLoS term may sit inside one cell; a
/// point-sampled density (the trapezoid convolution used before) then loses the product of the
/// half-cell masses at t = 0 in every convolution (12 % in the high-rise 3 km disk of the
/// extension figure), whereas cell masses keep every component's mass exactly.
pub(super) fn mixture_masses(
    scales: &[Scale],
    laws: &[AmplitudeLaw],
    dt: f64,
    n: usize,
) -> Vec<f64> {
    let mut out = vec![0.0; n];
    for s in scales {
        let law = &laws[s.state];
        let (mm, om) = (law.shape, law.spread);
        let x1 = dt / s.c;
        // y = M·A²/Ω_A at the edge j·dt is a·j².
        let a = mm * x1 * x1 / om;
        let peak = (((2.0 * mm - 1.0).max(0.0) * om / (2.0 * mm)).sqrt() / x1) as usize;
        if mm.fract() == 0.0 && mm <= MAX_CLOSED_SHAPE {
            // Q(M, y) = Σ_{i<M} e^{−y} y^i/i! (each term ≤ 1: no overflow), with e^{−a j²} by
            // the recurrence e^{−a(j+1)²} = e^{−a j²}·e^{−a(2j+1)}.
            let e2 = (-2.0 * a).exp();
            let (mut g, mut r) = (1.0f64, (-a).exp());
            let mut q_prev = 1.0;
            for (j, o) in out.iter_mut().enumerate() {
                g *= r;
                r *= e2;
                let y = a * ((j + 1) as f64).powi(2);
                let (mut term, mut q) = (g, g);
                for i in 1..mm as usize {
                    term *= y / i as f64;
                    q += term;
                }
                let q = q.min(1.0);
                *o += s.w * (q_prev - q).max(0.0);
                q_prev = q;
                // Beyond the mode, the rest of the component (< 1e-18 of it) is dropped.
                if q < 1e-18 && j > peak {
                    break;
                }
            }
            continue;
        }
        let cdf = |t: f64| crate::numerics::gamma_p(mm, mm * (t / s.c).powi(2) / om);
        let span = s.c * law.bound() / dt;
        if span < NARROW_CELLS {
            let cells = (span.ceil() as usize + 2).min(n);
            let mut lo = 0.0;
            for (j, o) in out.iter_mut().enumerate().take(cells) {
                let hi = cdf((j + 1) as f64 * dt);
                *o += s.w * (hi - lo).max(0.0);
                lo = hi;
            }
            continue;
        }
        let vals: Vec<f64> = (0..n.min(span.ceil() as usize + 2))
            .map(|j| {
                let x = (j as f64 + 0.5) * x1;
                (law.ln_norm + (2.0 * mm - 1.0) * x.ln() - mm * x * x / om).exp()
            })
            .collect();
        let sum: f64 = vals.iter().sum();
        if sum > 0.0 {
            let scale = s.w * cdf(n as f64 * dt) / sum;
            for (o, v) in out.iter_mut().zip(vals) {
                *o += scale * v;
            }
        }
    }
    out
}

/// The cell masses on [0, n) of the linear convolution whose spectrum (zero-padded to the
/// convolver's L ≥ 2n) is `spec`: round-off negatives (~1e-16) clamped to 0. A product of
/// several spectra wraps around only the mass beyond L·dt, which the caller's mass check of
/// the masses on [0, n) bounds.
pub(super) fn masses_from_spectrum(
    conv: &mut Convolver,
    mut spec: Vec<Complex64>,
    n: usize,
) -> Vec<f64> {
    let norm = 1.0 / conv.len() as f64;
    conv.inverse(&mut spec)[..n]
        .iter()
        .map(|z| (z.re * norm).max(0.0))
        .collect()
}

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
