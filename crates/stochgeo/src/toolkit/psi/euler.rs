//! Ψ at the Euler abscissae and the checked inversion: the one-pass sums of
//! [`InterferenceTable::log_laplace_euler`] (split by |s·p| into series, explicit terms,
//! saturated and large-|z| nodes), F_I by [`checked_inversion`] (the 26-term Euler sum with its
//! convergence check, extended by blocks), and [`InterferenceLaw`], the sum of per-state tables.

use super::{InterferenceTable, SERIES_TERMS};
use crate::numerics::{
    EULER_A, EULER_POINTS, add_integer_m_euler_terms_nodes_from, euler_abscissae,
    euler_combine_checked, euler_combine_long,
};
use crate::{Error, Result};
use num_complex::Complex64;

impl InterferenceTable {
    /// Ψ(s) for complex s (|s| ≤ s_max): the Laplace transform of I is e^{−Ψ(s)}.
    ///
    /// Nodes with |s|·p < 1e-6 — most of them when |s| ≪ s_max — are summed through the
    /// two-term expansion 1 − (1+z)^{−m} ≈ mz − m(m+1)z²/2 (relative error ≤ (m+1)(m+2)/6·1e-12
    /// per term, the cubic term's share) from the
    /// precomputed suffix sums of jac·p and jac·p², so the cost per s is the number of nodes
    /// that matter for that s.
    // The per-s form: the tests' reference for [`Self::cdf`] and [`checked_inversion`].
    #[cfg(test)]
    pub(crate) fn log_laplace_complex(&self, s: Complex64) -> Complex64 {
        let one = Complex64::new(1.0, 0.0);
        let m = self.m;
        let cut = 1e-6 / s.norm();
        let mut acc = Complex64::new(0.0, 0.0);
        // Integer m (any m the route accepts): 1 − (1+z)^{−m} = zr·Σ_{j<m} r^j, r = 1/(1+z).
        // On the Bromwich line Re z > 0, so |r| ≤ 1/√(1+|z|²) and |zr| ≤ 1: nothing over- or
        // underflows for any |s|, and no cancellation (the sum is ≈ m for small z, ≈ 1 for
        // large z); relative rounding ≈ m·ε. One complex reciprocal and m products a node,
        // instead of a complex logarithm and exponential.
        let integer_m = self.m.fract() == 0.0 && self.m <= 64.0 && s.re >= 0.0;
        let n_explicit = self.nodes.partition_point(|&(_, p)| p >= cut);
        let explicit = &self.nodes[..n_explicit];
        if integer_m {
            let mi = self.m as u32;
            for &(jac, p) in explicit {
                acc += crate::numerics::integer_m_term(s * p, mi) * jac;
            }
        } else {
            // General m: −expm1(−m·ln(1+z)) on the principal branch (Re(1+z) > 0 here).
            for &(jac, p) in explicit {
                let z = s * p;
                let l = (one + z).ln() * -self.m;
                // expm1 for complex l: e^l − 1, accurate for small |l| via the real expm1.
                let e = Complex64::new(
                    l.re.exp_m1() * l.im.cos() - 2.0 * (0.5 * l.im).sin().powi(2),
                    l.re.exp() * l.im.sin(),
                );
                acc -= e * jac;
            }
        }
        if let Some(&[s1, s2, ..]) = self.suffix.get(n_explicit) {
            acc += s * (m * s1) - s * s * (0.5 * m * (m + 1.0) * s2);
        }
        for &(wt, wc, wend) in &self.tails {
            let so = s * self.omega;
            acc += (so * Self::power_integral(self.alpha / 2.0, wc, wend)
                - so * so * ((m + 1.0) / (2.0 * m)) * Self::power_integral(self.alpha, wc, wend))
                * (self.pil * wt);
        }
        acc
    }
}

impl InterferenceTable {
    /// Ψ(s_k) at every abscissa s_k = (A + 2kπi)/(2y), k = 0..=`EULER_TERMS`, of the Euler
    /// inversion for y > 0 (W), in one pass over the table (|s_k| must be ≤ the table's s_max,
    /// i.e. y ≥ the y the table was built for).
    ///
    /// The same sums as [`Self::log_laplace_complex`] at each s_k, with the work that does not
    /// depend on k shared: for a node p, z_k = s_k·p = x·p + i·k·(πp/y) is affine in k, so
    /// the node's scalars are formed once and the k-loop is straight-line arithmetic over
    /// arrays (vectorised by the compiler; for integer m under the SIMD dispatch of
    /// [`add_integer_m_euler_terms_nodes`], same bits on every instruction set). For integer
    /// m one cut serves all k: nodes with
    /// max_k |s_k|·p ≥ [`series_cut`] (≈ 1e-3) are explicit for every k, the rest are summed
    /// by the [`SERIES_TERMS`]-term expansion from the suffix sums (per-node relative error
    /// ≤ (m + 1)(m + 2)/6 · 1.02e-12, the bound of [`Self::log_laplace_complex`]'s two-term
    /// expansion below 1e-6); other m keep each s_k's own cut [`small_z_cut`]/|s_k| (their
    /// terms cost transcendentals; ≈ 1e-15 relative per node) and the same four-term sum
    /// beyond it, and sum the nodes with |z| ≥ [`LARGE_Z_CUT`] by the series in 1/z
    /// ([`Self::add_large_z_terms`]). For
    /// integer m the explicit term is z·r·Σ_{j<m} r^j, r = 1/(1+z), as in
    /// [`Self::log_laplace_complex`] (no cancellation, no over- or underflow; a node whose
    /// |1 + z_k|² could reach 1e300 is done per k with that function's scaling); for other m
    /// the same −expm1(−m·ln(1+z)) per (node, k), in real arithmetic (ln_1p, atan2, expm1,
    /// sin_cos: no complex ln; ≤ 6.2e-14 of |Ψ| from a reference with ln(1 + z) by its
    /// series at |z| < 0.01, 3.1e-12 from [`Self::log_laplace_complex`] itself, whose
    /// ln|1 + z| = ln(hypot) loses ε/|z| at small |z|). For integer m the rounding differs from
    /// [`Self::log_laplace_complex`] only in the order of a few products (relative ~1e-15).
    pub(crate) fn log_laplace_euler(&self, y: f64) -> [Complex64; EULER_POINTS] {
        self.log_laplace_euler_with(y, 0, true)
    }

    /// [`Self::log_laplace_euler`]; with `large_z` = false every non-integer-m node with
    /// |z| ≥ 1e-6 explicit (the tests' reference for [`Self::add_large_z_terms`] and
    /// [`small_z_cut`]).
    ///
    /// `block` b > 0 gives Ψ at the abscissae s_{27b+k} = (A + 2(27b + k)πi)/(2y) of a longer
    /// Euler sum ([`checked_inversion`]): the same sums with k offset (b = 0: the same bits).
    pub(crate) fn log_laplace_euler_with(
        &self,
        y: f64,
        block: usize,
        large_z: bool,
    ) -> [Complex64; EULER_POINTS] {
        const K: usize = EULER_POINTS;
        let off = (block * K) as f64;
        let (x, h) = (EULER_A / (2.0 * y), std::f64::consts::PI / y);
        let s: [Complex64; K] = if block == 0 {
            euler_abscissae(y)
        } else {
            std::array::from_fn(|k| Complex64::new(x, h * (k as f64 + off)))
        };
        let m = self.m;
        let cut = series_cut(m) / s[K - 1].norm();
        let n_explicit = self.nodes.partition_point(|&(_, p)| p >= cut);
        let explicit = &self.nodes[..n_explicit];
        let kf: [f64; K] = std::array::from_fn(|k| k as f64 + off);
        let (mut acc_re, mut acc_im) = ([0.0f64; K], [0.0f64; K]);
        let integer_m = m.fract() == 0.0 && m <= 64.0;
        // The explicit nodes per k: all of `explicit` for integer m (cheap, vectorised), the
        // per-s cut [`small_z_cut`]/|s_k| otherwise.
        let n_k: [usize; K] = if integer_m {
            [n_explicit; K]
        } else {
            std::array::from_fn(|k| {
                let cut_k = if large_z { small_z_cut(m) } else { 1e-6 } / s[k].norm();
                self.nodes.partition_point(|&(_, p)| p >= cut_k)
            })
        };
        if integer_m {
            // Nodes with |s_0|·p ≥ 2^{60/m} ([`large_z_saturation`]; then |z_k| ≥ that at
            // every k) give jac·(1 − (1 + z)^{−m}) = jac to below rounding: at m = 50 (the
            // geometric sum is m terms a pair) that is every |z| ≥ 2.3, i.e. nearly all
            // nodes at the small y of the rate's F_I tables.
            let sat = if large_z {
                let (s0, z_sat) = (s[0].norm(), large_z_saturation(m));
                explicit.partition_point(|&(_, p)| s0 * p >= z_sat)
            } else {
                0
            };
            let jac_sat: f64 = explicit[..sat].iter().map(|&(jac, _)| jac).sum();
            for a in &mut acc_re {
                *a += jac_sat;
            }
            // One call for the whole slice: the SIMD dispatch is paid once (same bits as a
            // call per node).
            add_integer_m_euler_terms_nodes_from(
                (&mut acc_re, &mut acc_im),
                (x, h, off),
                &explicit[sat..],
                m as u32,
            );
        } else {
            // Transcendental work per (node, k), each s_k with its own cut, as in
            // `log_laplace_complex` (one cut for all k made up to twice as many of these
            // evaluations in small disks, where the cut moves across much of the table).
            // Node j is explicit for s_k iff j < n_k[k], and n_k is nondecreasing in k (|s_k|
            // grows with k), so each node runs over a tail k₀..K of the abscissae.
            //
            // Real arithmetic instead of the complex ln and expm1 (4 libm calls a term
            // instead of 8: hypot, ln, atan2, expm1, exp, sin, cos, sin): with
            // z = a′ + i·b, a′ = x·p ≥ 0 and b = k·(πp/y), the principal
            // ln(1 + z) = ½·ln_1p(2a′ + a′² + b²) + i·atan2(b, 1 + a′) (Re(1 + z) ≥ 1: no branch
            // cut), ℓ = −m·ln(1 + z), and e^ℓ − 1 = expm1(ℓ_r)·cos ℓ_i − 2 sin²(ℓ_i/2)
            // + i·e^{ℓ_r}·sin ℓ_i, with cos ℓ_i = 1 − 2 sin²(ℓ_i/2) and sin ℓ_i = 2 sin(ℓ_i/2)
            // cos(ℓ_i/2) from one sin_cos. ln_1p of the exact-form argument keeps the relative
            // accuracy of ln|1 + z| for small |z| (the complex ln's ln(hypot) loses up to
            // ε/|z| of it), so this is at least as accurate as `log_laplace_complex` (checked
            // against it: `tests::non_integer_batched_log_laplace_matches_the_per_s_form`).
            // Overflow of 2a′ + a′² + b² (|z| ≳ 1e154) gives ℓ_r = −∞, i.e. the exact limit
            // (1 + z)^{−m} = 0.
            //
            // The large-|z| side (this block's cost where y is small: |s_k| ~ 10/y makes every
            // |z| large, and the rate's F_I tables reach y ~ 1e-20 and below): nodes with
            // |z| ≥ [`LARGE_Z_CUT`] are summed by the binomial series in 1/z, the rest of
            // them (|(1 + z)^{−m}| below 2^−60) as the plain jac. See
            // [`Self::add_large_z_terms`].
            let abs_s: [f64; K] = std::array::from_fn(|k| s[k].norm());
            let z_sat = if large_z {
                large_z_saturation(m)
            } else {
                f64::INFINITY
            };
            let z_big = if large_z { LARGE_Z_CUT } else { f64::INFINITY };
            let sat_k: [usize; K] = std::array::from_fn(|k| {
                self.nodes.partition_point(|&(_, p)| abs_s[k] * p >= z_sat)
            });
            let big_k: [usize; K] = std::array::from_fn(|k| {
                self.nodes
                    .partition_point(|&(_, p)| abs_s[k] * p >= z_big)
                    .max(sat_k[k])
                    .min(n_k[k])
            });
            self.add_large_z_terms((&mut acc_re, &mut acc_im), &s, &sat_k, &big_k);
            // Node j is explicit for s_k iff big_k[k] ≤ j < n_k[k]; both bounds are
            // nondecreasing in k, so each node runs over a range first..end of abscissae.
            let (mut first, mut end) = (0, 0);
            for (j, &(jac, p)) in self.nodes[..n_k[K - 1]].iter().enumerate().skip(big_k[0]) {
                while n_k[first] <= j {
                    first += 1;
                }
                while end < K && big_k[end] <= j {
                    end += 1;
                }
                let ar = x * p;
                let q0 = ar * (2.0 + ar);
                let a = 1.0 + ar;
                let bp = h * p;
                for k in first..end {
                    let b = bp * kf[k];
                    let lr = -0.5 * m * (q0 + b * b).ln_1p();
                    let li = -m * b.atan2(a);
                    let em1 = lr.exp_m1();
                    let (sh, ch) = (0.5 * li).sin_cos();
                    let two_sh2 = 2.0 * sh * sh;
                    acc_re[k] -= (em1 * (1.0 - two_sh2) - two_sh2) * jac;
                    acc_im[k] -= ((em1 + 1.0) * (2.0 * sh * ch)) * jac;
                }
            }
        }
        std::array::from_fn(|k| {
            let sums = self
                .suffix
                .get(n_k[k])
                .copied()
                .unwrap_or([0.0; SERIES_TERMS]);
            let sk = s[k];
            let so = sk * self.omega;
            // Σ_j c_j·s^j·Σ jac·p^j, c_j = (−1)^{j+1}(m)_j/j! ((m)_j the rising factorial).
            let (mut series, mut sj, mut c) = (Complex64::new(0.0, 0.0), sk, m);
            for (j, &sum) in sums.iter().enumerate() {
                series += sj * (c * sum);
                sj *= sk;
                c *= -(m + (j + 1) as f64) / (j + 2) as f64;
            }
            Complex64::new(acc_re[k], acc_im[k]) + series + so * self.tail_lin
                - so * so * self.tail_quad
        })
    }

    /// Adds Σ jac·(1 − (1 + z)^{−m}), z = s_k·p, over the nodes [0, `big_k[k]`) to each
    /// abscissa's sums (non-integer m): the nodes [0, `sat_k[k]`) as jac (|s_k|·p ≥
    /// [`large_z_saturation`]: |(1 + z)^{−m}| ≤ |z|^{−m} ≤ 2^−60, below the rounding of
    /// 1 − (1 + z)^{−m}), the nodes [`sat_k[k]`, `big_k[k]`) (|z| ≥ [`LARGE_Z_CUT`]) by the
    /// binomial series (1 + z)^{−m} = z^{−m}·(1 + 1/z)^{−m} = Σ_{j<J} b_j·z^{−m−j},
    /// b_j = (−1)^j·(m)_j/j!, J = [`LARGE_Z_TERMS`], with z^{−m−j} = (s_k/|s_0|)^{−m−j}·
    /// (|s_0|·p)^{−m−j} (principal branches: Re z > 0 and arg z = arg s_k, so
    /// Ln z = Ln(s_k/|s_0|) + ln(|s_0|·p) and Ln(1 + z) = Ln z + Ln(1 + 1/z)).
    ///
    /// Why: at small y every |z| is large and the explicit term costs four transcendental
    /// calls per node and abscissa; here it costs one power per node (shared by every
    /// abscissa) and one complex power per abscissa.
    ///
    /// Accuracy: the series' remainder after J terms is ≤ (m)_J/J!·|z|^{−J}/(1 −
    /// (m + J)/((J + 1)|z|)) of |z|^{−m}: at |z| ≥ 30, J = 12, ≤ 3.1e-19 of it at m = 0.5 and
    /// ≤ 2.5e-12 of 30^{−12} at m = 12.2, where the region ends (2^{60/m} < 30 above). No
    /// overflow: |s_k|/|s_0| ∈ [1, 8.2] and |s_0|·p ≥ 30/8.2 on every region, so each
    /// factor is ≤ 1 apart from (|s_k|/|s_0|)^{m+J} ≤ 8.2^{m+J}; the factors (|s_0|·p)^{−m−j}
    /// of nodes near saturation may underflow to 0, dropping terms below 2^−60 of jac.
    /// Checked against the per-s form with exact ln(1 + z)
    /// (`tests::non_integer_batched_log_laplace_matches_the_per_s_form`: |z| up to ~1e30) and
    /// against the all-explicit sum (`tests::large_z_series_matches_the_explicit_terms`).
    fn add_large_z_terms(
        &self,
        (acc_re, acc_im): (&mut [f64; EULER_POINTS], &mut [f64; EULER_POINTS]),
        s: &[Complex64; EULER_POINTS],
        sat_k: &[usize; EULER_POINTS],
        big_k: &[usize; EULER_POINTS],
    ) {
        const K: usize = EULER_POINTS;
        const J: usize = LARGE_Z_TERMS;
        let m = self.m;
        // The saturated nodes: their jac (one running sum over the union of the ranges).
        let mut jac_sum = 0.0;
        let mut next = 0;
        for k in 0..K {
            while next < sat_k[k] {
                jac_sum += self.nodes[next].0;
                next += 1;
            }
            acc_re[k] += jac_sum;
        }
        let (lo, hi) = (sat_k[0], big_k[K - 1]);
        if lo >= hi {
            return;
        }
        let s0 = s[0].norm();
        // e_j[l] = jac·(|s_0|·p)^{−m−j} for the union of the regions.
        let e: Vec<[f64; J]> = self.nodes[lo..hi]
            .iter()
            .map(|&(jac, p)| {
                let q = s0 * p;
                let r = 1.0 / q;
                let mut v = [0.0; J];
                v[0] = jac * (-m * q.ln()).exp();
                for j in 1..J {
                    v[j] = v[j - 1] * r;
                }
                v
            })
            .collect();
        let b: [f64; J] = {
            let mut b = [1.0; J];
            for j in 1..J {
                b[j] = -b[j - 1] * (m + (j - 1) as f64) / j as f64;
            }
            b
        };
        for k in 0..K {
            let (a, z) = (sat_k[k], big_k[k]);
            if a >= z {
                continue;
            }
            let mut sums = [0.0; J];
            let mut jac = 0.0;
            for (l, v) in e[a - lo..z - lo].iter().enumerate() {
                jac += self.nodes[a + l].0;
                for j in 0..J {
                    sums[j] += v[j];
                }
            }
            // (s_k/|s_0|)^{−m} and |s_0|/s_k.
            let ratio = s[k] / s0;
            let w = (ratio.ln() * -m).exp();
            let inv = ratio.inv();
            let (mut pow, mut series) = (w, Complex64::new(0.0, 0.0));
            for j in 0..J {
                series += pow * (b[j] * sums[j]);
                pow *= inv;
            }
            acc_re[k] += jac - series.re;
            acc_im[k] -= series.im;
        }
    }

    /// F_I(y) (dimensionless) at y > 0 (W, ≥ the y the table was built for): the Euler
    /// inversion of e^{−Ψ(s)}/s, i.e. [`euler_inversion`] with Ψ from
    /// [`Self::log_laplace_euler`], accepted when the Euler sum's own truncation estimate
    /// ([`euler_combine_checked`]) is ≤ [`EULER_CHECK_TOLERANCE`]; else the same inversion
    /// with more terms ([`checked_inversion`]). Accuracy: that estimate plus the discretisation
    /// error ≈ 2e-9.
    ///
    /// Why the check: where I | u_k is concentrated about its mean (sd/mean ≲ 0.1: large m,
    /// small α, dense networks, large u_k) the 26-term sum had not converged near the top of
    /// the CDF's rise: values 1.0016 and 0.99995 where the truth is 1 − 1e-6 (α = 2.59,
    /// m = 39.92, λ = 93.6 /km², u_k = 16.5), which moved P(SIR > 5 dB) there by 5e-5 and,
    /// through y_q, let 1 − F_I ≤ 2e-8 pass on an overshoot.
    ///
    /// # Errors
    /// [`Error::Quadrature`] when even [`LONG_EULER_BLOCKS`] blocks do not reach the tolerance
    /// or would leave the table's |s| range by more than [`LONG_EULER_S_RANGE`].
    pub(crate) fn cdf(&self, y: f64) -> Result<f64> {
        checked_inversion(y, self.s_max, |block| {
            if block == 0 {
                self.log_laplace_euler(y)
            } else {
                self.log_laplace_euler_with(y, block, true)
            }
        })
    }

    /// A table from explicit nodes (πλ·weight·dw, p = Ω·G/m) in increasing w (so p
    /// decreasing) with Nakagami shape `m`, valid for every |s| (no analytic tail: every node
    /// is either explicit or summed by the series from the suffix sums): the tables of the
    /// channel route, one per link state ([`InterferenceLaw`]).
    pub(crate) fn from_nodes(mut nodes: Vec<(f64, f64)>, m: f64) -> Self {
        nodes.sort_by(|a, b| b.1.total_cmp(&a.1));
        let suffix = super::suffix_sums(&nodes);
        Self {
            nodes,
            suffix,
            tails: Vec::new(),
            tail_lin: 0.0,
            tail_quad: 0.0,
            m,
            omega: 1.0,
            alpha: 1.0,
            pil: 0.0,
            s_max: f64::INFINITY,
        }
    }

    /// E[I] = Ψ′(0) (W) and Var I = −Ψ″(0) (W²) of a table without analytic tails
    /// ([`Self::from_nodes`]): m·Σ jac·p and m(m + 1)·Σ jac·p².
    pub(crate) fn node_moments(&self) -> (f64, f64) {
        self.suffix.first().map_or((0.0, 0.0), |s| {
            (self.m * s[0], self.m * (self.m + 1.0) * s[1])
        })
    }

    /// The mean number of interferers Σ jac of a table without analytic tails (its void
    /// probability is e^{−this}).
    pub(crate) fn node_count(&self) -> f64 {
        self.nodes.iter().map(|n| n.0).sum()
    }
}

/// F_I(y) (dimensionless) at y > 0 from Ψ at the Euler abscissae, `psi(b)` giving Ψ at the
/// 27 abscissae of block b (b = 0: the default sum's): the default 26-term Euler inversion of
/// e^{−Ψ(s)}/s, accepted when its own truncation estimate ([`euler_combine_checked`]) is
/// ≤ [`EULER_CHECK_TOLERANCE`]; else longer sums of [`LONG_EULER_BLOCKS`] blocks (n + 12
/// terms, n = 27·blocks − 13), the first whose estimate is ≤ the tolerance, as long as their
/// largest |s| stays within [`LONG_EULER_S_RANGE`]·`s_max` (the table's range). Accuracy: the
/// estimate plus the discretisation error ≈ 2e-9.
///
/// Why the check: where I | u_k is concentrated about its mean (sd/mean ≲ 0.1: large m,
/// small α, dense networks, large u_k) the 26-term sum had not converged near the top of
/// the CDF's rise: values 1.0016 and 0.99995 where the truth is 1 − 1e-6 (α = 2.59,
/// m = 39.92, λ = 93.6 /km², u_k = 16.5), which moved P(SIR > 5 dB) there by 5e-5.
///
/// # Errors
/// [`Error::Quadrature`] when even the longest sum does not reach the tolerance or would leave
/// the table's |s| range.
pub(crate) fn checked_inversion(
    y: f64,
    s_max: f64,
    psi: impl Fn(usize) -> [Complex64; EULER_POINTS],
) -> Result<f64> {
    const M: usize = 12;
    let s = euler_abscissae(y);
    let psi0 = psi(0);
    let first: [f64; EULER_POINTS] = std::array::from_fn(|k| ((-psi0[k]).exp() / s[k]).re);
    let (value, mut estimate) = euler_combine_checked(&first, y);
    if estimate <= EULER_CHECK_TOLERANCE {
        return Ok(value);
    }
    let mut re: Vec<f64> = first.to_vec();
    let (x, h) = (EULER_A / (2.0 * y), std::f64::consts::PI / y);
    for &blocks in &LONG_EULER_BLOCKS {
        let terms = blocks * EULER_POINTS - 1;
        let top = (x * x + (h * terms as f64).powi(2)).sqrt();
        if top > LONG_EULER_S_RANGE * s_max {
            break;
        }
        for b in re.len() / EULER_POINTS..blocks {
            let psi = psi(b);
            let off = (b * EULER_POINTS) as f64;
            re.extend((0..EULER_POINTS).map(|k| {
                let s = Complex64::new(x, h * (k as f64 + off));
                ((-psi[k]).exp() / s).re
            }));
        }
        let (value, est) = euler_combine_long(&re, y, terms - M, M);
        estimate = est;
        if est <= EULER_CHECK_TOLERANCE {
            return Ok(value);
        }
    }
    Err(Error::Quadrature {
        what: "interference CDF F_I(y | u_k) (Euler inversion): the alternating series has not converged within 270 terms (interference concentrated about its mean)",
        value: y,
        error: estimate,
    })
}

/// The interference of a multi-state link model: Ψ(s) = Σ_ξ Ψ_ξ(s), one table per link
/// state with its own Nakagami m (links independent given the geometry, so the Laplace
/// functionals multiply), and F_I by the same checked inversion as one table
/// ([`checked_inversion`]).
pub(crate) struct InterferenceLaw {
    pub(super) tables: Vec<InterferenceTable>,
}

impl InterferenceLaw {
    /// The law of the sum of the tables' interferences (at least one table).
    pub(crate) fn new(tables: Vec<InterferenceTable>) -> Self {
        Self { tables }
    }

    /// E[I] (W) and Var I (W²): the sums of the tables' ([`InterferenceTable::node_moments`]).
    pub(crate) fn moments(&self) -> (f64, f64) {
        self.tables.iter().fold((0.0, 0.0), |(m, v), t| {
            let (tm, tv) = t.node_moments();
            (m + tm, v + tv)
        })
    }

    /// The mean number of interferers (the void probability is e^{−this}).
    pub(crate) fn count(&self) -> f64 {
        self.tables.iter().map(InterferenceTable::node_count).sum()
    }

    /// F_I(y) at y > 0 (W) by [`checked_inversion`] of the summed Ψ.
    ///
    /// # Errors
    /// As [`checked_inversion`].
    pub(crate) fn cdf(&self, y: f64) -> Result<f64> {
        let s_max = self
            .tables
            .iter()
            .map(|t| t.s_max)
            .fold(f64::INFINITY, f64::min);
        checked_inversion(y, s_max, |block| {
            let mut sum = [Complex64::new(0.0, 0.0); EULER_POINTS];
            for t in &self.tables {
                let psi = t.log_laplace_euler_with(y, block, true);
                for (a, b) in sum.iter_mut().zip(psi) {
                    *a += b;
                }
            }
            sum
        })
    }
}

/// The |z| = |s|·p at and above which [`InterferenceTable::cdf`] (non-integer m) sums a node
/// by the binomial series in 1/z ([`InterferenceTable::add_large_z_terms`]): with
/// [`LARGE_Z_TERMS`] terms the remainder is ≤ (m)_12/12!·30^{−12}/(1 − (m + 12)/390) of
/// |z|^{−m} (3.1e-19 at m = 0.5).
pub(crate) const LARGE_Z_CUT: f64 = 30.0;

/// The number of terms of the large-|z| series of [`InterferenceTable::add_large_z_terms`].
const LARGE_Z_TERMS: usize = 12;

/// The |z| below which [`InterferenceTable::cdf`] (non-integer m) sums a node by the
/// [`SERIES_TERMS`]-term expansion from the suffix sums: ζ = max(1e-6, (1.2e-13/((m + 1)
/// (m + 2)(m + 3)(m + 4)))^{1/4}).
///
/// Why this value: the remainder after four terms is ≤ (m)_5/5!·ζ⁵/(1 − ζ(m + 5)/6) per
/// node, relative to the node's term (≈ m·ζ) ≤ (m + 1)(m + 2)(m + 3)(m + 4)/120·ζ⁴·
/// (1 + 2ζ(m + 5)/6) ≈ 1e-15: 2.8e-4 at m = 0.5, 5.8e-5 at m = 10, 1.8e-5 at m = 30 (the
/// integer-m [`series_cut`] keeps the looser bound of the earlier two-term rule).
pub(crate) fn small_z_cut(m: f64) -> f64 {
    (1.2e-13 / ((m + 1.0) * (m + 2.0) * (m + 3.0) * (m + 4.0)))
        .powf(0.25)
        .max(1e-6)
}

/// |z| = 2^{60/m}: at and above it |(1 + z)^{−m}| ≤ 2^−60 and a node's term
/// 1 − (1 + z)^{−m} is 1 to below its rounding ([`InterferenceTable::add_large_z_terms`]).
fn large_z_saturation(m: f64) -> f64 {
    (60.0 * std::f64::consts::LN_2 / m).exp()
}

/// The largest truncation estimate of the Euler sum ([`euler_combine_checked`]) at which
/// [`InterferenceTable::cdf`] accepts a value (dimensionless, absolute in F_I): of the order of
/// the exact route's stated accuracy (~1e-6); at the paper's parameters only points near the
/// top of the CDF's rise at large u_k (weight ≲ 1e-3) exceed it.
pub(crate) const EULER_CHECK_TOLERANCE: f64 = 1e-6;

/// The numbers of 27-abscissa blocks of [`checked_inversion`]'s Euler sums, in
/// order (54, 108, 270 terms; each block costs about one default inversion). Two blocks
/// first: at the paper's network the check's share of the whole curve fell from ~15 % with
/// three blocks first to ~5–7 % (criterion, noisy machine).
const LONG_EULER_BLOCKS: [usize; 3] = [2, 4, 10];

/// How far beyond the table's own s_max [`checked_inversion`] may evaluate Ψ: the
/// table's nodes beyond w_cut are a two-term expansion in s·p < 1e-6 at s_max, whose relative
/// error (m + 1)(m + 2)/6·(s·p)² stays ≤ 1e-10·(m + 1)(m + 2)/6 at 10·s_max.
const LONG_EULER_S_RANGE: f64 = 10.0;

/// The |z| = |s|·p below which [`InterferenceTable::cdf`] (integer m) replaces a node's term
/// by the [`SERIES_TERMS`]-term expansion: ζ = 10⁻³·(20/((m + 3)(m + 4)))^{1/4}.
///
/// Why this value: the remainder after four terms is at most (m)_5/5!·ζ⁵/(1 − ζ(m + 5)/6)
/// per node, i.e. relative to the node's term (≈ m·z) ≤ (m + 1)(m + 2)(m + 3)(m + 4)/120 ·
/// ζ⁴·(1 + 2ζ(m + 5)/6), the same bound as that of the two-term expansion below 10⁻⁶ used
/// before ((m + 1)(m + 2)/6 · 10⁻¹², i.e. ≤ 2e-12 at m = 2) up to the
/// factor 1 + 2ζ(m + 5)/6 ≤ 1.02. The cut moves by (10³·ζ)^{2/α} in w: at m = 2, α = 2.8,
/// ≈ 5 units of ln w, a quarter of the explicit nodes of the paper's tables.
fn series_cut(m: f64) -> f64 {
    1e-3 * (20.0 / ((m + 3.0) * (m + 4.0))).powf(0.25)
}
