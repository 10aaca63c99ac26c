//! The interpolation rules of the tabulated CDFs: cubic Hermite splines on uniform grids
//! with fourth-order slopes ([`hermite_slope`]), as a direct evaluation ([`interp`]) and as
//! per-cell polynomials for many evaluations on one table ([`Hermite`]).

/// Cubic Hermite interpolation ([`hermite_slope`]s) of samples `f` on the uniform grid `x`,
/// clamped to the end values outside.
pub(crate) fn interp(x0: f64, dx: f64, f: &[f64], x: f64) -> f64 {
    let n = f.len();
    let s = (x - x0) / dx;
    if s <= 0.0 {
        return f[0];
    }
    if s >= (n - 1) as f64 {
        return f[n - 1];
    }
    let i = s.floor() as usize;
    let t = s - i as f64;
    let (p0, p1, m0, m1) = (f[i], f[i + 1], hermite_slope(f, i), hermite_slope(f, i + 1));
    let (t2, t3) = (t * t, t * t * t);
    (2.0 * t3 - 3.0 * t2 + 1.0) * p0
        + (t3 - 2.0 * t2 + t) * m0
        + (-2.0 * t3 + 3.0 * t2) * p1
        + (t3 - t2) * m1
}

/// The slope (per grid step) of the cubic Hermite interpolant at node j of uniform samples f:
/// the fourth-order central difference (f_{j−2} − 8f_{j−1} + 8f_{j+1} − f_{j+2})/12 where two
/// neighbours exist on each side, the second-order one (Catmull–Rom) one node from an end, the
/// one-sided difference at the ends.
///
/// Why fourth order: with Catmull–Rom slopes the interpolant's error is O(h³) and it
/// dominated the exact route — F_I on 6 points per unit of ln y put P(SIR > γ | u_k) up to
/// 1.6e-5 off a direct double quadrature at k = 2 (m = 2, u_k = 2.5, 0 dB), 4.3e-5 on the
/// paper's k = 4 curve. Fourth-order slopes make the error O(h⁴) for the same samples
/// (`exact::logt::tests::uniform_route_matches_a_direct_double_quadrature_at_k2`).
pub(crate) fn hermite_slope(f: &[f64], j: usize) -> f64 {
    let n = f.len();
    if j >= 2 && j + 2 < n {
        (f[j - 2] - 8.0 * f[j - 1] + 8.0 * f[j + 1] - f[j + 2]) / 12.0
    } else {
        let (a, b) = (j.saturating_sub(1), (j + 1).min(n - 1));
        (f[b] - f[a]) / (b - a) as f64
    }
}

/// [`interp`] for many evaluations on one table: the same cubic Hermite interpolant
/// ([`hermite_slope`]s, clamped to the end values outside), held as its four polynomial
/// coefficients per cell (computed once: each evaluation is one Horner step), the cell found
/// by one multiplication and a truncation (s > 0 there, so truncation is the floor). Agrees
/// with [`interp`] to rounding (the cell coordinate is (x − x0)·(1/dx) instead of
/// (x − x0)/dx, and the cubic is in monomial instead of Hermite-basis form: ~1e-16 relative
/// to the samples; test `hermite_cells_match_interp`).
///
/// It also reports the flat ends: the leading cells where the interpolant is exactly the
/// constant f_0 (samples and slopes: every sample that a slope reads equal) and the trailing
/// ones where it is exactly f_{n−1}; there the Horner form is that constant exactly (its
/// higher coefficients are 0 without rounding), so a sum of weights times the interpolant
/// over a monotone set of arguments can take those parts as the constant times a sum of
/// weights ([`Self::weighted_sum`]).
pub(crate) struct Hermite {
    x0: f64,
    inv_dx: f64,
    /// The end values (the clamp outside the grid).
    first: f64,
    last: f64,
    /// (c0, c1, c2, c3) per cell i: the interpolant at s = i + t is c0 + t(c1 + t(c2 + t c3)).
    cells: Vec<[f64; 4]>,
    /// The interpolant is exactly `first` for s < `flat_lo` and exactly `last` for
    /// s ≥ `flat_hi` (cell indices, as f64 to compare with s).
    flat_lo: f64,
    flat_hi: f64,
}

impl Hermite {
    /// The interpolant of samples `f` (at least one) at x0 + i·dx.
    pub(crate) fn new(x0: f64, dx: f64, f: &[f64]) -> Self {
        let n = f.len();
        let slope: Vec<f64> = (0..n).map(|j| hermite_slope(f, j)).collect();
        let cells: Vec<[f64; 4]> = (0..n.saturating_sub(1))
            .map(|i| {
                let (p0, p1, m0, m1) = (f[i], f[i + 1], slope[i], slope[i + 1]);
                // The Hermite basis (2t³ − 3t² + 1, t³ − 2t² + t, −2t³ + 3t², t³ − t²)
                // collected by powers of t.
                [
                    p0,
                    m0,
                    -3.0 * p0 + 3.0 * p1 - 2.0 * m0 - m1,
                    2.0 * p0 - 2.0 * p1 + m0 + m1,
                ]
            })
            .collect();
        let flat = |c: &[f64; 4], v: f64| c[0] == v && c[1] == 0.0 && c[2] == 0.0 && c[3] == 0.0;
        let (first, last) = (f[0], f[n - 1]);
        let lo = cells.iter().take_while(|c| flat(c, first)).count();
        let hi = cells.len() - cells.iter().rev().take_while(|c| flat(c, last)).count();
        Self {
            x0,
            inv_dx: 1.0 / dx,
            first,
            last,
            cells,
            flat_lo: lo as f64,
            // With no cells (n = 1) the interpolant is the constant f_0 = f_{n−1} everywhere.
            flat_hi: hi as f64,
        }
    }

    /// The cell coordinate s of x (cells of width dx from x0).
    #[inline]
    pub(crate) fn coordinate(&self, x: f64) -> f64 {
        (x - self.x0) * self.inv_dx
    }

    /// The interpolant at cell coordinate s.
    #[inline]
    pub(crate) fn at(&self, s: f64) -> f64 {
        if s <= 0.0 {
            return self.first;
        }
        if s >= self.cells.len() as f64 {
            return self.last;
        }
        let i = s as usize;
        let t = s - i as f64;
        let c = &self.cells[i];
        c[0] + t * (c[1] + t * (c[2] + t * c[3]))
    }

    /// The interpolant at x.
    pub(crate) fn eval(&self, x: f64) -> f64 {
        self.at(self.coordinate(x))
    }

    /// Σ_j w_j·clamp(H(x_j), lo, hi) over the points of `x` (non-decreasing, −∞ allowed) with
    /// weights `w` and their prefix sums `cum` (cum_j = Σ_{i<j} w_i, one longer than `x`):
    /// the points where H is a flat end are summed as that constant times cum differences
    /// (found by bisection on the same cell coordinates that [`Self::at`] uses, so each point
    /// gets the value its own evaluation would give), the others evaluated. Equal to the
    /// plain sum up to the rounding of the cum differences (~1e-16 of Σ|w| absolute).
    pub(crate) fn weighted_sum(
        &self,
        x: impl Fn(usize) -> f64,
        w: &[f64],
        cum: &[f64],
        (lo, hi): (f64, f64),
    ) -> f64 {
        let n = w.len();
        let s = |j: usize| self.coordinate(x(j));
        // First point with s ≥ flat_lo, first with s ≥ flat_hi (s is monotone in j).
        let ja = partition(n, |j| s(j) < self.flat_lo);
        let jb = ja + partition(n - ja, |j| s(ja + j) < self.flat_hi);
        let mut sum = 0.0;
        if ja > 0 {
            sum += self.first.clamp(lo, hi) * (cum[ja] - cum[0]);
        }
        for j in ja..jb {
            sum += w[j] * self.at(s(j)).clamp(lo, hi);
        }
        if jb < n {
            sum += self.last.clamp(lo, hi) * (cum[n] - cum[jb]);
        }
        sum
    }
}

/// The number of leading indices in 0..n where `pred` holds (`pred` true then false).
pub(crate) fn partition(n: usize, pred: impl Fn(usize) -> bool) -> usize {
    let (mut a, mut b) = (0, n);
    // Bisection: at most ⌈log₂(n + 1)⌉ steps.
    while a < b {
        let mid = a + (b - a) / 2;
        if pred(mid) {
            a = mid + 1;
        } else {
            b = mid;
        }
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A CDF-like table: exactly 0 for the first `z` samples, exactly 1 for the last `o`, a
    /// logistic rise with a small deterministic wobble between.
    fn cdf_like(n: usize, z: usize, o: usize) -> Vec<f64> {
        (0..n)
            .map(|i| {
                if i < z {
                    0.0
                } else if i >= n - o {
                    1.0
                } else {
                    let x = (i as f64 - n as f64 / 2.0) / 6.0;
                    (1.0 / (1.0 + (-x).exp()) + 1e-3 * (i as f64 * 1.7).sin()).clamp(0.0, 1.0)
                }
            })
            .collect()
    }

    #[test]
    fn hermite_cells_match_interp() {
        // The per-cell Horner form against `interp` (the Hermite basis with the slopes
        // recomputed per call): inside, at the nodes, in the flat ends and outside the grid.
        let mut worst: f64 = 0.0;
        for (n, z, o) in [
            (96, 20, 15),
            (40, 0, 0),
            (7, 3, 2),
            (2, 0, 0),
            (300, 100, 120),
        ] {
            let f = cdf_like(n, z, o);
            let (x0, dx) = (-3.7, 0.125);
            let h = Hermite::new(x0, dx, &f);
            for k in 0..(40 * n) {
                let x = x0 - 2.0 + (n as f64 * dx + 4.0) * k as f64 / (40 * n) as f64;
                worst = worst.max((h.eval(x) - interp(x0, dx, &f, x)).abs());
            }
            for i in 0..n {
                let x = x0 + i as f64 * dx;
                worst = worst.max((h.eval(x) - interp(x0, dx, &f, x)).abs());
            }
        }
        eprintln!("worst |Horner cells − interp| = {worst:e}");
        assert!(worst < 1e-14, "{worst}");
    }

    #[test]
    fn weighted_sum_takes_the_flat_ends_exactly() {
        // `weighted_sum` (flat ends by prefix sums, bisection for their edges) against the
        // plain sum of w_j·clamp(H(x_j)) over increasing points that start at −∞ and cross
        // both flat ends; the tables have flat ends of the sizes the route produces.
        let mut worst: f64 = 0.0;
        let mut flat_seen = (false, false);
        for (n, z, o) in [(96, 20, 15), (40, 0, 0), (200, 60, 50), (12, 11, 0)] {
            let f = cdf_like(n, z, o);
            let (x0, dx) = (1.3, 0.1);
            let h = Hermite::new(x0, dx, &f);
            flat_seen.0 |= h.flat_lo > 0.0;
            flat_seen.1 |= h.flat_hi < h.cells.len() as f64;
            for (np, shift) in [(2048usize, 0.0), (333, -0.77), (5, 0.4), (1, 0.0)] {
                let xs: Vec<f64> = (0..np)
                    .map(|j| {
                        if j == 0 {
                            f64::NEG_INFINITY
                        } else {
                            2.0 * (j as f64 / np as f64).ln() + x0 + n as f64 * dx + shift
                        }
                    })
                    .collect();
                let w: Vec<f64> = (0..np)
                    .map(|j| 1e-3 * (1.0 + 0.5 * (j as f64 * 0.37).sin()))
                    .collect();
                let mut cum = vec![0.0];
                for &x in &w {
                    cum.push(cum.last().unwrap() + x);
                }
                let fast = h.weighted_sum(|j| xs[j], &w, &cum, (0.0, 1.0));
                let plain: f64 = (0..np).map(|j| w[j] * h.eval(xs[j]).clamp(0.0, 1.0)).sum();
                worst = worst.max((fast - plain).abs() / cum[np]);
            }
        }
        assert!(flat_seen.0 && flat_seen.1, "the tables must have flat ends");
        eprintln!("worst relative |weighted_sum − plain| = {worst:e}");
        assert!(worst < 1e-14, "{worst}");
    }
}
