//! The grid in ln t and its shift operator E φ(t + Y): the direct sum, and the fast form
//! (a banded matrix for the near pairs, FFT convolutions for the far ones).

#[allow(clippy::wildcard_imports)]
use super::*;

/// The grid in ln t (node 0: t = 0; node i ≥ 1: t_lo·e^{(i−1)h}) with the interpolation
/// pattern of t_i + t_j: for d = |i − j|, ln(t_i + t_j) = ln t_max(i,j) + ln(1 + e^{−dh}),
/// i.e. node max(i, j) + `base[d]` + a fraction with Lagrange weights `lag[d]`.
pub(super) struct Grid {
    pub(super) ln_t_lo: f64,
    pub(super) h: f64,
    pub(super) n: usize,
    pub(super) base: Vec<usize>,
    pub(super) lag: Vec<[f64; 4]>,
}

/// 6-point Lagrange weights at fraction x ∈ [0, 1) for the nodes −2, −1, 0, 1, 2, 3.
pub(super) fn lagrange6(x: f64) -> [f64; 6] {
    let d = [x + 2.0, x + 1.0, x, x - 1.0, x - 2.0, x - 3.0];
    // Denominators Π_{j≠i}(i − j) for i = −2..=3.
    const DEN: [f64; 6] = [-120.0, 24.0, -12.0, 12.0, -24.0, 120.0];
    std::array::from_fn(|i| {
        let mut prod = 1.0;
        for (j, &dj) in d.iter().enumerate() {
            if j != i {
                prod *= dj;
            }
        }
        prod / DEN[i]
    })
}

/// 4-point Lagrange weights at fraction x ∈ [0, 1) for the nodes −1, 0, 1, 2.
pub(super) fn lagrange4(x: f64) -> [f64; 4] {
    [
        -x * (x - 1.0) * (x - 2.0) / 6.0,
        (x + 1.0) * (x - 1.0) * (x - 2.0) / 2.0,
        -(x + 1.0) * x * (x - 2.0) / 2.0,
        (x + 1.0) * x * (x - 1.0) / 6.0,
    ]
}

impl Grid {
    pub(super) fn new(ln_t_lo: f64, h: f64, n: usize) -> Self {
        let (mut base, mut lag) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for d in 0..n {
            let off = (-(d as f64) * h).exp().ln_1p() / h;
            let b = off.floor();
            base.push(b as usize);
            lag.push(lagrange4(off - b));
        }
        Self {
            ln_t_lo,
            h,
            n,
            base,
            lag,
        }
    }

    /// t at node i ≥ 1 (m^{…}, the amplitude's unit).
    pub(super) fn t(&self, i: usize) -> f64 {
        (self.ln_t_lo + (i - 1) as f64 * self.h).exp()
    }

    /// φ₀(t_i) = F_I(t_i²/γ) at every node (F_I at t = 0: the table's lowest value).
    pub(super) fn phi0(&self, fi: &FiTable, stride: usize, g: f64) -> Vec<f64> {
        let ln_g = g.ln();
        (0..self.n)
            .map(|i| {
                if i == 0 {
                    fi.bottom()
                } else {
                    fi.eval(
                        2.0 * (self.ln_t_lo + (i - 1) as f64 * self.h) - ln_g,
                        stride,
                    )
                }
            })
            .collect()
    }

    /// φ on log-nodes −1 … n + 2 (index + 1): below node 1 linear in t towards φ(0), above
    /// the last node 1.
    pub(super) fn extend(&self, phi: &[f64]) -> Vec<f64> {
        let n = self.n;
        let mut ext = vec![1.0; n + 4];
        for (k, slot) in ext.iter_mut().enumerate().take(2) {
            // log-node k − 1 ∈ {−1, 0}: t = t₁·e^{(k−2)h}.
            let r = ((k as f64 - 2.0) * self.h).exp();
            *slot = phi[0] + (phi[1] - phi[0]) * r;
        }
        ext[2..=n].copy_from_slice(&phi[1..n]);
        ext
    }

    /// φ(t_i + t_j) for i, j ≥ 1 from the extended values (the direct [`Grid::apply`]'s;
    /// [`Grid::prepare`] gathers the same coefficients into its banded matrix).
    #[cfg(test)]
    pub(super) fn shifted(&self, ext: &[f64], i: usize, j: usize) -> f64 {
        let (hi, d) = if i >= j { (i, i - j) } else { (j, j - i) };
        let b = hi + self.base[d];
        if b >= self.n - 1 {
            return 1.0;
        }
        let l = &self.lag[d];
        // ext index of log-node b − 1 is b.
        l[0] * ext[b] + l[1] * ext[b + 1] + l[2] * ext[b + 2] + l[3] * ext[b + 3]
    }

    /// (Kφ)(t_i) = E φ(t_i + Y) at every node, Y the mixture of `wt`: the direct O(N²) sum,
    /// the tests' reference for [`Grid::apply_fast`].
    #[cfg(test)]
    pub(super) fn apply(&self, phi: &[f64], wt: &Weights) -> Vec<f64> {
        let ext = self.extend(phi);
        (0..self.n)
            .map(|i| {
                let mut acc = wt.top;
                for j in wt.lo..wt.hi {
                    let v = if j == 0 {
                        phi[i]
                    } else if i == 0 {
                        phi[j]
                    } else {
                        self.shifted(&ext, i, j)
                    };
                    acc += wt.w[j] * v;
                }
                acc
            })
            .collect()
    }
}

impl Grid {
    /// The inner mixture's shift operator split at the distance `d0` beyond which the
    /// interpolation pattern of t_i + t_j is node max(i, j) itself (`base[d]` = 0: ln(1 +
    /// e^{−dh}) < h, d ≳ ln(1/h)/h): for those pairs φ(t_i + t_j) = Σ_r lag_r[d]·ext[max + r]
    /// (r = 0..3), so over j < i − d0 the sum is Σ_r ext[i + r]·(w ∗ lag_r)(i) — convolutions
    /// that do not depend on φ, done once here — and over j > i + d0 it is a correlation of
    /// (w_j·ext[j + r]) with lag_r, done by FFT in [`Grid::apply_fast`].
    ///
    /// Everything else of row i ≥ 1 reads ext at i + e for a few e ≥ 0 only, with
    /// coefficients that do not depend on φ either: the band |i − j| < d0 (j ≤ i: ext index
    /// i + base[i − j] + r; j > i: j + base[j − i] + r, both ≥ i), node 0 (φ(t_i + 0) =
    /// ext[i + 1]) and the far pairs below (ext[i + r]). So they are gathered here once into
    /// a banded matrix B[i][e], e < `width`, and a constant per row (the mass above the grid,
    /// the pairs whose stencil lies beyond the last node — value 1 — and the far node N − 1):
    /// each application is then one contiguous dot product per row instead of d0 4-point
    /// interpolations. Building B costs about one old application; it is shared by every
    /// threshold and every one of the k − 1 applications (memory N·width doubles, width ≈
    /// d0 + 4 rounded up to 8: ≤ 8 193 × 472 ≈ 31 MB at h = 0.01).
    pub(super) fn prepare<'a>(&self, wt: &'a Weights) -> Shift<'a> {
        let n = self.n;
        let d0 = self.base.iter().position(|&b| b == 0).unwrap_or(n).max(1);
        let len = (2 * n).next_power_of_two();
        let (fwd, inv) = crate::toolkit::fft::plans(len);
        let jlo = wt.lo.max(1);
        // w′: the weights of the nodes j ≥ 1 (node 0, t = 0, is φ itself).
        let mut wp = vec![Complex64::new(0.0, 0.0); len];
        for j in jlo..wt.hi {
            wp[j] = Complex64::new(wt.w[j], 0.0);
        }
        fwd.process(&mut wp);
        let norm = 1.0 / len as f64;
        let mut below = Vec::with_capacity(4);
        let mut k_hat = Vec::with_capacity(4);
        for r in 0..4 {
            let mut k = vec![Complex64::new(0.0, 0.0); len];
            for (d, slot) in k.iter_mut().enumerate().take(n).skip(d0) {
                *slot = Complex64::new(self.lag[d][r], 0.0);
            }
            fwd.process(&mut k);
            let mut a: Vec<Complex64> = wp.iter().zip(&k).map(|(x, y)| x * y).collect();
            inv.process(&mut a);
            below.push(a[..n].iter().map(|z| z.re * norm).collect::<Vec<f64>>());
            k_hat.push(k);
        }
        // At i = n − 1 every far pair is beyond the grid (value 1): Σ_{1 ≤ j ≤ n−1−d0} w_j.
        let below_top: f64 = (jlo..wt.hi).filter(|&j| j + d0 < n).map(|j| wt.w[j]).sum();
        // The far node j = n − 1 above (value 1, not in the FFT's sequence).
        let last = if wt.hi == n && n > jlo {
            wt.w[n - 1]
        } else {
            0.0
        };
        // Largest ext offset read by a band pair: j ≤ i gives base[d] + 3, j > i gives
        // d + base[d] + 3 (d < d0); the far pairs below and node 0 read offsets ≤ 3.
        let reach = (0..d0.min(n)).map(|d| d + self.base[d]).max().unwrap_or(0);
        let width = (reach + 4).div_ceil(DOT_LANES) * DOT_LANES;
        let mut band = vec![0.0; n * width];
        let mut row_const = vec![0.0; n];
        for i in 1..n {
            let row = &mut band[i * width..(i + 1) * width];
            let mut c = wt.top;
            if wt.lo == 0 {
                row[1] += wt.w[0];
            }
            let (a, b) = ((i + 1).saturating_sub(d0).max(jlo), (i + d0).min(wt.hi));
            for j in a..b {
                let (hi, d) = if i >= j { (i, i - j) } else { (j, j - i) };
                let bj = hi + self.base[d];
                if bj >= n - 1 {
                    // The stencil lies beyond the last node: φ = 1 there (`Grid::shifted`).
                    c += wt.w[j];
                    continue;
                }
                // ext index of log-node bj − 1 is bj: offset bj − i from the row's start.
                let e = bj - i;
                for (slot, l) in row[e..e + 4].iter_mut().zip(&self.lag[d]) {
                    *slot += wt.w[j] * l;
                }
            }
            if i + 1 >= n {
                c += below_top;
            } else {
                for (r, slot) in row[..4].iter_mut().enumerate() {
                    *slot += below[r][i];
                }
            }
            if i + d0 < n {
                c += last;
            }
            row_const[i] = c;
        }
        // The far-above sequences are real, so taps r and r + 1 share one complex FFT
        // (u_r + i·u_{r+1}): with Z that spectrum, U_r K_r + U_{r+1} K_{r+1} = Z[f]·P[f] +
        // conj(Z[−f])·Q[f], P = (K_r − i K_{r+1})/2, Q = (K_r + i K_{r+1})/2 (K real-input
        // spectra: U_r = (Z + conj Z[−f])/2, U_{r+1} = (Z − conj Z[−f])/(2i)).
        let half_i = Complex64::new(0.0, 0.5);
        let k_pairs = [0, 2].map(|r| {
            let p = (0..len)
                .map(|f| 0.5 * k_hat[r][f] - half_i * k_hat[r + 1][f])
                .collect();
            let q = (0..len)
                .map(|f| 0.5 * k_hat[r][f] + half_i * k_hat[r + 1][f])
                .collect();
            (p, q)
        });
        Shift {
            wt,
            len,
            width,
            band,
            row_const,
            k_pairs,
            fwd,
            inv,
        }
    }

    /// (Kφ)(t_i) = E φ(t_i + Y) at every node, Y the mixture of `shift`: the same sum as the
    /// direct [`Grid::apply`] (row 0 directly, the near pairs as the banded matrix of
    /// [`Grid::prepare`], the far pairs above by FFT convolution), O(N·d0 + N log N) instead
    /// of O(N²); equal to rounding (FFT: ~1e-16 × log N of Σ|w|; measured ≤ 1e-14,
    /// `tests::fast_shift_operator_matches_the_direct_sum`).
    pub(super) fn apply_fast(&self, phi: &[f64], shift: &Shift<'_>) -> Vec<f64> {
        let n = self.n;
        let wt = shift.wt;
        let mut ext = self.extend(phi);
        // Rows near the top read up to n − 1 + width − 1; those entries get coefficient 0
        // (or are log-nodes above the grid: 1), so pad with ones.
        ext.resize(n + shift.width, 1.0);
        let jlo = wt.lo.max(1);
        // The far pairs above: B(i) = Σ_r Σ_{j ≥ i + d0, j < n − 1} w_j·ext[j + r]·lag_r[j − i]
        // = Σ_r (ũ_r ∗ lag_r)(n − 1 − i) with ũ_r[p] = w_{n−1−p}·ext[n − 1 − p + r] (the
        // node n − 1 itself has value 1: in the row constant).
        // Two taps per complex FFT (see `Shift::k_pairs`).
        let len = shift.len;
        let mut acc = vec![Complex64::new(0.0, 0.0); len];
        let mut u = vec![Complex64::new(0.0, 0.0); len];
        for (pair, (kp, kq)) in shift.k_pairs.iter().enumerate() {
            let r = 2 * pair;
            u.fill(Complex64::new(0.0, 0.0));
            for j in jlo..wt.hi.min(n - 1) {
                u[n - 1 - j] = Complex64::new(wt.w[j] * ext[j + r], wt.w[j] * ext[j + r + 1]);
            }
            shift.fwd.process(&mut u);
            for f in 0..len {
                let mirror = u[(len - f) % len].conj();
                acc[f] += u[f] * kp[f] + mirror * kq[f];
            }
        }
        shift.inv.process(&mut acc);
        let norm = 1.0 / shift.len as f64;
        let w = shift.width;
        (0..n)
            .map(|i| {
                if i == 0 {
                    return wt.top + (wt.lo..wt.hi).map(|j| wt.w[j] * phi[j]).sum::<f64>();
                }
                let near = dot(&shift.band[i * w..(i + 1) * w], &ext[i..i + w]);
                shift.row_const[i] + near + acc[n - 1 - i].re * norm
            })
            .collect()
    }
}

/// Lanes of [`dot`]'s accumulator (and the granule of [`Shift::width`]).
pub(super) const DOT_LANES: usize = 8;

/// Σ a_e·b_e over equal lengths that are multiples of [`DOT_LANES`]: eight independent
/// partial sums (so LLVM vectorises the loop without reassociating anything: the same bits
/// on every machine), folded pairwise.
pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; DOT_LANES];
    for (x, y) in a.chunks_exact(DOT_LANES).zip(b.chunks_exact(DOT_LANES)) {
        for k in 0..DOT_LANES {
            acc[k] += x[k] * y[k];
        }
    }
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]))
}

/// One mixture's shift operator on one grid, prepared for repeated application
/// ([`Grid::prepare`]).
pub(super) struct Shift<'a> {
    pub(super) wt: &'a Weights,
    /// FFT length (≥ 2N − 1: linear, not circular, convolutions).
    pub(super) len: usize,
    /// Row length of `band`: a multiple of [`DOT_LANES`] ≥ the largest ext offset + 1.
    pub(super) width: usize,
    /// Row-major N × `width`: row i's near part is Σ_e band[i][e]·ext[i + e] (the band, node
    /// 0 and the far pairs below; row 0 unused).
    pub(super) band: Vec<f64>,
    /// Per row i ≥ 1 the φ-independent part: the mass above the grid, the pairs beyond the
    /// last node and the far node N − 1 (all value 1).
    pub(super) row_const: Vec<f64>,
    /// For the tap pairs (0, 1) and (2, 3): (P, Q) = ((K_r − i K_{r+1})/2, (K_r + i
    /// K_{r+1})/2), K_r the spectrum of lag_r[d] for d ≥ d0 (0 below): the far pairs above
    /// of two taps from one complex FFT ([`Grid::apply_fast`]).
    pub(super) k_pairs: [(Vec<Complex64>, Vec<Complex64>); 2],
    pub(super) fwd: Arc<dyn Fft<f64>>,
    pub(super) inv: Arc<dyn Fft<f64>>,
}

impl Grid {
    /// The rate's φ₀(t_i) = G(ln t_i²)/ln(1 + x_max) at every node (t = 0: F_I(0)).
    pub(super) fn phi0_rate(&self, gt: &GTable) -> Vec<f64> {
        (0..self.n)
            .map(|i| {
                if i == 0 {
                    gt.bottom
                } else {
                    gt.eval(2.0 * (self.ln_t_lo + (i - 1) as f64 * self.h))
                }
            })
            .collect()
    }
}
