//! The amplitude laws of the ln t grid: tabulated incomplete gamma functions per (m, Ω)
//! (shared per thread), the mixtures' exact partial moments on the grid's double cells and
//! their Stieltjes weights.

#[allow(clippy::wildcard_imports)]
use super::*;

/// How many [`Law`]s a thread keeps ([`shared_law`]): one per link state of a channel.
const CACHED_LAWS: usize = 4;

thread_local! {
    /// The last [`Law`]s built on this thread (most recent last). Their incomplete-gamma
    /// tables (~3·11 000 `gamma_p` calls, ~5 % of a refused node's fallback) depend only on
    /// (m, Ω), so the refused nodes of one network share them; a pure cache (the same values).
    static LAST_LAWS: std::cell::RefCell<Vec<std::rc::Rc<Law>>> =
        const { std::cell::RefCell::new(Vec::new()) };
}

/// [`Law::new`]`(m, omega)`, from this thread's cache when (m, Ω) is that of a recent call.
pub(super) fn shared_law(m: f64, omega: f64) -> std::rc::Rc<Law> {
    LAST_LAWS.with(|cell| {
        let mut cached = cell.borrow_mut();
        if let Some(law) = cached
            .iter()
            .find(|l| l.m.to_bits() == m.to_bits() && l.omega.to_bits() == omega.to_bits())
        {
            return law.clone();
        }
        let law = std::rc::Rc::new(Law::new(m, omega));
        if cached.len() == CACHED_LAWS {
            cached.remove(0);
        }
        cached.push(law.clone());
        law
    })
}

/// The Nakagami amplitude law A (E A² = Ω) and what the partial moments need of it.
pub(super) struct Law {
    pub(super) m: f64,
    pub(super) omega: f64,
    /// E[A^r] for r = 0, 1, 2.
    pub(super) moments: [f64; 3],
    /// ln Γ(m + r/2 + 1) for r = 0, 1, 2 (the small-z series).
    pub(super) ln_gamma_next: [f64; 3],
    /// Above this z = mA²/Ω every P(m + r/2, z) (r ≤ 2) is 1 within 1e-17 (relative).
    pub(super) z_big: f64,
    /// ln `z_big`: the partial moments compare ln z, which they have without an exp.
    pub(super) ln_z_big: f64,
    /// P(m + r/2, e^x) for r = 0, 1, 2 on the uniform grid x_j = [`P_TABLE_X0`] +
    /// (j − [`P_TABLE_PAD`])·`step`, j = 0.., up to [`P_TABLE_PAD`] points beyond
    /// ln z_big: the partial moments' values between z = 1e-8 and z_big by interpolation
    /// (see [`Law::p`]).
    pub(super) table: [Vec<f64>; 3],
    /// The table's step δ in x = ln z: [`LOGT_STEP`]/⌈([`LOGT_STEP`]/[`P_TABLE_STEP`])·
    /// max(1, √(m/25))⌉ (see [`P_TABLE_STEP`]).
    pub(super) step: f64,
}

/// Lower end (ln z = ln 1e-8) of the tabulated P(m + r/2, e^x): below it the series of
/// [`Law::p`] is used.
pub(super) const P_TABLE_X0: f64 = -18.420_680_743_952_367;

/// Step in x = ln z of the tabulated P(m + r/2, e^x) for m ≤ 25; above, the step is
/// [`LOGT_STEP`]/⌈(LOGT_STEP/δ)·√(m/25)⌉, δ this step (≈ δ divided by √(m/25)). The 6-point Lagrange error is
/// ∝ δ⁶·max|∂⁶ₓP|, with ∂ₓP = e^{sx − e^x}/Γ(s) the log-gamma density, whose width in x is
/// ~1/√s: so it scales as (δ√s)⁶, and the step shrinks as 1/√m to keep it. Every step is
/// [`LOGT_STEP`] divided by an integer, so it divides 2h exactly for every fine step h of
/// the attempts (0.04, 0.02, 0.01): the nodes of one mixture component, ln z = ln z₀ + 2(i − 1)h, then all sit
/// at the same fraction of a table cell, and [`PartialMoments::new`] computes the six
/// Lagrange weights once per component. Measured against gamma_p over the window
/// (`tests::tabulated_incomplete_gamma_matches_gamma_p`, with δ = 1/500): ≤ 3.2e-15
/// for m ≤ 2, 3.1e-14 at m = 9.54, 2.1e-14 at 28.06, 2.6e-14 at 50 (gamma_p's own ~1e-14
/// relative), 5.8e-14 at m = 100 (with a fixed step it was 7e-13 at m = 100: hence the
/// scaling).
pub(super) const P_TABLE_STEP: f64 = 0.002;

/// Nodes of one component's small-z series advanced by products between two exact
/// evaluations ([`PartialMoments::new`]).
pub(super) const SERIES_RESTART: usize = 32;

/// Extra table points at each end, so that every 6-point stencil inside [x0, ln z_big] is
/// made of exact values.
pub(super) const P_TABLE_PAD: usize = 3;

impl Law {
    pub(super) fn new(m: f64, omega: f64) -> Self {
        let s = |r: usize| m + 0.5 * r as f64;
        let moments = [0, 1, 2]
            .map(|r| (ln_gamma(s(r)) - ln_gamma(m) + 0.5 * r as f64 * (omega / m).ln()).exp());
        let ln_gamma_next = [0, 1, 2].map(|r| ln_gamma(s(r) + 1.0));
        // Q(s, z) decreases in z and increases in s: search for s = m + 1 (bounded: z grows
        // by 10 % a step from m + 1; Q < 1e-17 well before z = 2(m + 1) + 100).
        let mut z_big = s(2);
        for _ in 0..200 {
            if gamma_q(s(2), z_big) < 1e-17 {
                break;
            }
            z_big *= 1.1;
        }
        // One table of the exact gamma_p per order, shared by every component and node of
        // this u_k node's partial moments: ~3·11 000 calls instead of ~3 per (component,
        // node) (≈ 10⁶ for the 768 inner components).
        // An integer divisor of LOGT_STEP (10 for m ≤ 25): see P_TABLE_STEP.
        let divisor = ((LOGT_STEP / P_TABLE_STEP).round() * (m / 25.0).sqrt().max(1.0)).ceil();
        let step = LOGT_STEP / divisor;
        let len = ((z_big.ln() - P_TABLE_X0) / step).ceil().max(0.0) as usize + 2 * P_TABLE_PAD + 1;
        let table = [0, 1, 2].map(|r| {
            (0..len)
                .map(|j| {
                    let x = P_TABLE_X0 + (j as f64 - P_TABLE_PAD as f64) * step;
                    gamma_p(s(r), x.exp())
                })
                .collect()
        });
        Self {
            m,
            omega,
            moments,
            ln_gamma_next,
            z_big,
            ln_z_big: z_big.ln(),
            table,
            step,
        }
    }

    /// P(m + r/2, z): the leading two terms of its series below z = 1e-8 (relative error
    /// < z² ≤ 1e-16, and no underflow before the exponential), 1 above `z_big`, else
    /// 6-point Lagrange interpolation in x = ln z of the table of exact [`gamma_p`] values
    /// (absolute error ≤ 6e-14 measured, see [`P_TABLE_STEP`]; the direct [`Law::p_direct`]
    /// is the tests' reference).
    pub(super) fn p(&self, r: usize, z: f64, ln_z: f64) -> f64 {
        if z < 1e-8 {
            self.series(r, z, ln_z)
        } else if z >= self.z_big {
            1.0
        } else {
            let tab = &self.table[r];
            let q = (ln_z - P_TABLE_X0) / self.step + P_TABLE_PAD as f64;
            // Stencil b − 2 … b + 3 around q ∈ [b, b + 1), inside the table (the pads).
            let b = (q.floor().max(2.0) as usize).min(tab.len() - 4);
            let l = lagrange6(q - b as f64);
            let v: f64 = (0..6).map(|i| l[i] * tab[b + i - 2]).sum();
            v.clamp(0.0, 1.0)
        }
    }

    /// P(m + r/2, z) for z < 1e-8: z^s e^{−z}/Γ(s + 1)·(1 + z/(s + 1)), s = m + r/2 (the
    /// leading two terms of the series; relative error < z² ≤ 1e-16, evaluated in logs so
    /// that nothing underflows before the exponential).
    pub(super) fn series(&self, r: usize, z: f64, ln_z: f64) -> f64 {
        let s = self.s(r);
        (s * ln_z - self.ln_gamma_next[r] - z).exp() * (1.0 + z / (s + 1.0))
    }

    /// The shape s = m + r/2 of order r's partial moment.
    pub(super) fn s(&self, r: usize) -> f64 {
        self.m + 0.5 * r as f64
    }

    /// P(m + r/2, z) as [`Law::p`] but by [`gamma_p`] itself between 1e-8 and `z_big`.
    #[cfg(test)]
    pub(super) fn p_direct(&self, r: usize, z: f64, ln_z: f64) -> f64 {
        if z < 1e-8 {
            self.series(r, z, ln_z)
        } else if z >= self.z_big {
            1.0
        } else {
            gamma_p(self.m + 0.5 * r as f64, z)
        }
    }
}

/// Cumulative partial moments C_r(t) = E[T^r; T ≤ t] (r = 0, 1, 2) of a scale mixture
/// Σ w·Law(c·A) at the fine grid nodes (index 0: t = 0; i ≥ 1: t = t_lo·e^{(i−1)h}).
pub(super) struct PartialMoments {
    pub(super) c: [Vec<f64>; 3],
    pub(super) total: f64,
}

impl PartialMoments {
    /// C_r at the fine nodes (step `h` in ln t from t_lo = e^{ln_t_lo}, `n` nodes with node
    /// 0 at t = 0). Component c·A has C_r(t) = w·c^r·E[A^r]·P(m + r/2, z), z = m t²/(Ω c²),
    /// so along the grid ln z = ln z₀ + 2(i − 1)h: below ln 1e-8 the series
    /// ([`Law::series`], advanced by products from node to node), up to ln z_big the table,
    /// 1 above.
    ///
    /// Method and accuracy: when the table step δ divides 2h (every h the route uses: see
    /// [`P_TABLE_STEP`]), the table position of node i is that of the component's first
    /// table node plus (i − i₀)·2h/δ cells, the fraction is the same for all of them, and
    /// each node is six multiply-adds per order from consecutive table entries with the
    /// Lagrange weights of that one fraction: the same interpolant as [`Law::p`] (node
    /// positions differ from the per-node ln z by ≤ N·2h·1e-16 ≈ 2e-13 in ln z, a change of
    /// ≤ 1e-12 relative in t and far below the table's 6e-14 in P). Other h: [`Law::p`] per
    /// node. (`tests::partial_moments_match_gamma_p_per_node`: against gamma_p node by node.)
    pub(super) fn new(groups: &[(&Law, &[(f64, f64)])], ln_t_lo: f64, h: f64, n: usize) -> Self {
        let mut c = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
        // Per component, beyond z_big its full moments are added from that node on: a
        // difference array, prefix-summed at the end.
        let mut step = [vec![0.0; n + 1], vec![0.0; n + 1], vec![0.0; n + 1]];
        let mut total = 0.0;
        for &(law, scales) in groups {
            Self::add(law, scales, (ln_t_lo, h), (&mut c, &mut step, &mut total));
        }
        for r in 0..3 {
            let mut run = 0.0;
            for i in 0..n {
                run += step[r][i];
                c[r][i] += run;
            }
        }
        Self { c, total }
    }

    /// Adds one link state's mixture (components of the amplitude law `law`) to the
    /// cumulative moments `c`, their steps beyond z_big and the total weight.
    #[allow(clippy::type_complexity)]
    fn add(
        law: &Law,
        scales: &[(f64, f64)],
        (ln_t_lo, h): (f64, f64),
        (c, step, total): (&mut [Vec<f64>; 3], &mut [Vec<f64>; 3], &mut f64),
    ) {
        let n = c[0].len();
        let ln_ratio = (law.m / law.omega).ln();
        let cells = 2.0 * h / law.step;
        let stride = cells.round();
        let uniform = (cells - stride).abs() <= 1e-9 * cells && stride >= 1.0;
        let stride = stride as usize;
        let len = law.table[0].len();
        let series_grow = [0, 1, 2].map(|r| (2.0 * h * law.s(r)).exp());
        let series_inv = [0, 1, 2].map(|r| 1.0 / (law.s(r) + 1.0));
        let z_grow = (2.0 * h).exp();
        for &(sc, w) in scales {
            if w <= 0.0 {
                continue;
            }
            *total += w;
            let k = [0, 1, 2].map(|r| w * sc.powi(r as i32) * law.moments[r]);
            let ln_z0 = ln_ratio - 2.0 * sc.ln() + 2.0 * ln_t_lo;
            let ln_z_at = |i: usize| ln_z0 + 2.0 * (i - 1) as f64 * h;
            let mut i = 1;
            if uniform {
                // The series below the table (z < 1e-8), P = E_r·e^{−z}·(1 + z/(s_r + 1)) with
                // E_r = z^{s_r}/Γ(s_r + 1): along the nodes z and E_r are geometric (factors
                // e^{2h}, e^{2h·s_r}), so they are advanced by products and recomputed
                // exactly every SERIES_RESTART nodes (drift ≤ 32 roundings ≈ 7e-15 relative),
                // and at every node while some E_r is below the normal range: a subnormal (or
                // underflowed) start carries too few digits into the products (factor
                // e^{2h·s_r} a node, e^{8} at h = 0.04, m = 100), which gave values near
                // 1e-290 with ~1e-11 relative error. e^{−z} = 1 − z + z²/2 within z³/6 < 2e-25
                // (relative).
                let mut left = 0;
                let (mut z, mut e) = (0.0, [0.0; 3]);
                while i < n && ln_z_at(i) < P_TABLE_X0 {
                    if left == 0 || e.iter().any(|&x| x < f64::MIN_POSITIVE) {
                        let ln_z = ln_z_at(i);
                        z = ln_z.exp();
                        e = [0, 1, 2].map(|r| (law.s(r) * ln_z - law.ln_gamma_next[r]).exp());
                        left = SERIES_RESTART;
                    }
                    let damp = 1.0 - z + 0.5 * z * z;
                    for r in 0..3 {
                        c[r][i] += k[r] * e[r] * damp * (1.0 + z * series_inv[r]);
                        e[r] *= series_grow[r];
                    }
                    z *= z_grow;
                    left -= 1;
                    i += 1;
                }
                // The table, one stencil fraction for the component.
                if i < n && ln_z_at(i) < law.ln_z_big {
                    let q = (ln_z_at(i) - P_TABLE_X0) / law.step + P_TABLE_PAD as f64;
                    let b0 = q.floor();
                    let l = lagrange6(q - b0);
                    let mut b = b0 as usize;
                    while i < n && ln_z_at(i) < law.ln_z_big {
                        // Stencil b − 2 … b + 3 (q ≥ PAD, so b ≥ 2; b ≤ len − 4 as in Law::p).
                        let bb = b.clamp(2, len - 4);
                        for r in 0..3 {
                            let tab = &law.table[r][bb - 2..bb + 4];
                            let v = l[0] * tab[0]
                                + l[1] * tab[1]
                                + l[2] * tab[2]
                                + l[3] * tab[3]
                                + l[4] * tab[4]
                                + l[5] * tab[5];
                            c[r][i] += k[r] * v.clamp(0.0, 1.0);
                        }
                        b += stride;
                        i += 1;
                    }
                }
            } else {
                while i < n && ln_z_at(i) < law.ln_z_big {
                    let ln_z = ln_z_at(i);
                    let z = ln_z.exp();
                    for r in 0..3 {
                        c[r][i] += k[r] * law.p(r, z, ln_z);
                    }
                    i += 1;
                }
            }
            if i < n {
                for r in 0..3 {
                    step[r][i] += k[r];
                }
            }
        }
    }

    /// The Stieltjes weights of this mixture on `grid` (every `stride`-th fine node) and the
    /// mass above the grid's last node: see the module documentation (three-moment weights
    /// on double cells, two moments on [0, t₁]).
    pub(super) fn weights(&self, grid: &Grid, stride: usize) -> Weights {
        let n = grid.n;
        let fine = |j: usize| if j == 0 { 0 } else { 1 + (j - 1) * stride };
        let at = |r: usize, j: usize| self.c[r][fine(j)];
        let mut w = vec![0.0; n];
        let t1 = grid.t(1);
        let (m0, m1) = (at(0, 1), at(1, 1));
        w[1] += m1 / t1;
        w[0] += m0 - m1 / t1;
        // Nodes of a double cell in units of its left end: 1, e^h, e^{2h}.
        let (s0, s1, s2) = (1.0, grid.h.exp(), (2.0 * grid.h).exp());
        let (d0, d1, d2) = (
            (s0 - s1) * (s0 - s2),
            (s1 - s0) * (s1 - s2),
            (s2 - s0) * (s2 - s1),
        );
        let mut l = 1;
        while l + 2 < n {
            let a = grid.t(l);
            let mu0 = at(0, l + 2) - at(0, l);
            let mu1 = (at(1, l + 2) - at(1, l)) / a;
            let mu2 = (at(2, l + 2) - at(2, l)) / (a * a);
            w[l] += (mu2 - (s1 + s2) * mu1 + s1 * s2 * mu0) / d0;
            w[l + 1] += (mu2 - (s0 + s2) * mu1 + s0 * s2 * mu0) / d1;
            w[l + 2] += (mu2 - (s0 + s1) * mu1 + s0 * s1 * mu0) / d2;
            l += 2;
        }
        let top = (self.total - at(0, n - 1)).max(0.0);
        let lo = w.iter().position(|&x| x != 0.0).unwrap_or(n);
        let hi = w.iter().rposition(|&x| x != 0.0).map_or(0, |i| i + 1);
        Weights { w, top, lo, hi }
    }
}

/// Stieltjes weights of a mixture on a grid's nodes (`w`, non-zero only in lo..hi) and its
/// mass above the last node (`top`, where every φ_j is 1).
pub(super) struct Weights {
    pub(super) w: Vec<f64>,
    pub(super) top: f64,
    pub(super) lo: usize,
    pub(super) hi: usize,
}

impl Weights {
    /// E φ(X), X this mixture, φ given at the grid's nodes.
    pub(super) fn mean_of(&self, phi: &[f64]) -> f64 {
        self.top + (self.lo..self.hi).map(|j| self.w[j] * phi[j]).sum::<f64>()
    }
}
