//! The engine's interval estimators, the one implementation every Monte Carlo output of the
//! workspace uses: the Wilson score interval of a proportion, the CLT interval of a mean, and
//! the paired estimators of quantities measured on common random numbers (the difference of
//! two means or proportions, a ratio of sums), all at 95 %, with exact (order-free) sums so
//! that estimates of any partition merge to the same bits.

use serde::{Deserialize, Serialize};

use crate::exact_sum::ExactSum;
use crate::{Error, Result};

/// z of a two-sided 95 % interval (Φ⁻¹(0.975)).
pub const Z95: f64 = 1.959_963_984_540_054;

/// A proportion with its Wilson 95 % interval.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Proportion {
    /// The estimate count / n (dimensionless).
    pub p: f64,
    /// Half-width of the Wilson 95 % interval.
    pub ci95: f64,
    /// The Wilson interval's centre (≠ p for small counts).
    pub centre: f64,
}

/// The Wilson score interval (95 %) of `count` successes in `n` trials: centre
/// (p + z²/2n)/(1 + z²/n), half-width z·√(p(1−p)/n + z²/4n²)/(1 + z²/n) (Wilson 1927; exact
/// coverage ≈ 95 % down to a handful of counts, never outside [0, 1]).
///
/// # Errors
/// [`Error::NoEstimate`] naming `quantity` when n = 0 or count > n.
pub fn wilson(count: u64, n: u64, quantity: &'static str) -> Result<Proportion> {
    if n == 0 || count > n {
        return Err(Error::NoEstimate {
            quantity,
            reason: if n == 0 {
                "no drops".into()
            } else {
                format!("{count} successes in {n} trials")
            },
        });
    }
    let n = n as f64;
    let p = count as f64 / n;
    let z2 = Z95 * Z95;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let ci95 = Z95 * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denom;
    Ok(Proportion { p, ci95, centre })
}

/// Mean and 95 % half-width (CLT, unbiased variance) of a quantity over `n` values whose exact
/// sum and sum of squares are `s`, `s2` (values not added count as 0).
///
/// # Errors
/// [`Error::NoEstimate`] naming `quantity` with fewer than two values or when a sum or moment
/// overflowed the double range.
pub(crate) fn mean_ci(
    n: u64,
    s: &ExactSum,
    s2: &ExactSum,
    quantity: &'static str,
) -> Result<(f64, f64)> {
    if n < 2 {
        return Err(Error::NoEstimate {
            quantity,
            reason: format!("{n} drops enter it: at least 2 are needed for an interval"),
        });
    }
    let (Some(s), Some(s2)) = (s.value(), s2.value()) else {
        return Err(Error::NoEstimate {
            quantity,
            reason: "a sum overflowed the double range".into(),
        });
    };
    let nf = n as f64;
    let m = s / nf;
    // s and s2 are finite here; their correctly rounded values can give s2/n − m² a few ulps
    // below 0 when every value is equal (variance 0), never NaN.
    let var = (s2 / nf - m * m).max(0.0) * nf / (nf - 1.0);
    let ci = Z95 * (var / nf).sqrt();
    if !(m.is_finite() && ci.is_finite()) {
        return Err(Error::NoEstimate {
            quantity,
            reason: "a moment overflowed the double range".into(),
        });
    }
    Ok((m, ci))
}

/// A mergeable mean: the count of values and their exact sum and sum of squares.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Mean {
    n: u64,
    sum: ExactSum,
    sum2: ExactSum,
}

impl Mean {
    /// Adds one value (a non-finite value leaves the mean without estimate).
    pub fn add(&mut self, x: f64) {
        self.n += 1;
        self.sum.add(x);
        self.sum2.add(x * x);
    }

    /// Merges another mean (exact: any grouping and order give the same bits).
    pub fn merge(&mut self, o: &Self) {
        self.n += o.n;
        self.sum.merge(&o.sum);
        self.sum2.merge(&o.sum2);
    }

    /// Values added.
    pub fn count(&self) -> u64 {
        self.n
    }

    /// The mean and the half-width of its 95 % interval ([`Z95`]·s/√n).
    ///
    /// # Errors
    /// [`Error::NoEstimate`] naming `quantity` with fewer than two values or on overflow.
    pub fn estimate(&self, quantity: &'static str) -> Result<(f64, f64)> {
        mean_ci(self.n, &self.sum, &self.sum2, quantity)
    }
}

/// The mean difference of two indicators measured on the same `n` drops (a paired
/// proportion): `a_only` drops where the first holds and the second does not, `b_only` the
/// reverse. Returns (p_a − p_b, the half-width of its 95 % interval): the per-drop differences
/// d ∈ {1, −1, 0} have Σd = a_only − b_only and Σd² = a_only + b_only, and go through the same
/// CLT interval as [`Mean`] (the Wald interval of McNemar's paired design).
///
/// # Errors
/// [`Error::NoEstimate`] naming `quantity` with fewer than two drops or a_only + b_only > n.
pub fn paired_proportions(
    a_only: u64,
    b_only: u64,
    n: u64,
    quantity: &'static str,
) -> Result<(f64, f64)> {
    if a_only.saturating_add(b_only) > n {
        return Err(Error::NoEstimate {
            quantity,
            reason: format!("{a_only} + {b_only} discordant drops of {n}"),
        });
    }
    let (mut s, mut s2) = (ExactSum::default(), ExactSum::default());
    // Exact: the counts are integers far below 2^53 (n <= MAX_DROPS).
    s.add(a_only as f64);
    s.add(-(b_only as f64));
    s2.add((a_only + b_only) as f64);
    mean_ci(n, &s, &s2, quantity)
}

/// Paired statistics of two quantities x and y measured on the same drops (common random
/// numbers): the mean difference x̄ − ȳ with the interval of the per-drop differences, and the
/// ratio Σx / Σy with its delta-method interval. Mergeable exactly, like [`Mean`].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Paired {
    x: Mean,
    y: Mean,
    /// x − y of each drop.
    d: Mean,
    xy: ExactSum,
}

impl Paired {
    /// Adds the pair (x, y) of one drop.
    pub fn add(&mut self, x: f64, y: f64) {
        self.x.add(x);
        self.y.add(y);
        self.d.add(x - y);
        self.xy.add(x * y);
    }

    /// Merges another set of pairs (exact: any grouping and order give the same bits).
    pub fn merge(&mut self, o: &Self) {
        self.x.merge(&o.x);
        self.y.merge(&o.y);
        self.d.merge(&o.d);
        self.xy.merge(&o.xy);
    }

    /// Pairs added.
    pub fn count(&self) -> u64 {
        self.d.count()
    }

    /// The mean difference x̄ − ȳ and the half-width of its 95 % interval, Z95·s_d/√n with s_d
    /// the standard deviation of the per-drop differences: narrower than the unpaired
    /// Z95·√((s_x² + s_y²)/n) by the covariance the common random numbers induce.
    ///
    /// # Errors
    /// As [`Mean::estimate`].
    pub fn difference(&self, quantity: &'static str) -> Result<(f64, f64)> {
        self.d.estimate(quantity)
    }

    /// The means (x̄, ȳ) with their own 95 % half-widths: ((x̄, ±), (ȳ, ±)).
    ///
    /// # Errors
    /// As [`Mean::estimate`].
    pub fn means(&self, quantity: &'static str) -> Result<((f64, f64), (f64, f64))> {
        Ok((self.x.estimate(quantity)?, self.y.estimate(quantity)?))
    }

    /// The ratio R = Σx / Σy and the half-width of its 95 % interval by the delta method
    /// (Cochran, *Sampling Techniques*, 3rd ed., §6.3): Var R ≈ Σ(x_i − R y_i)² / (n(n − 1) ȳ²),
    /// with Σ(x − Ry)² = Σx² − 2RΣxy + R²Σy² from the exact sums. Valid for many drops (n ≳ 30);
    /// e.g. the mean outage duration = total outage time / number of outages.
    ///
    /// # Errors
    /// [`Error::NoEstimate`] naming `quantity` with fewer than two pairs, Σy = 0 (no
    /// denominator) or a sum out of the double range.
    pub fn ratio(&self, quantity: &'static str) -> Result<(f64, f64)> {
        let n = self.count();
        if n < 2 {
            return Err(Error::NoEstimate {
                quantity,
                reason: format!("{n} drops enter it: at least 2 are needed for an interval"),
            });
        }
        let sums = [
            self.x.sum.value(),
            self.y.sum.value(),
            self.x.sum2.value(),
            self.y.sum2.value(),
            self.xy.value(),
        ];
        let [Some(sx), Some(sy), Some(sxx), Some(syy), Some(sxy)] = sums else {
            return Err(Error::NoEstimate {
                quantity,
                reason: "a sum overflowed the double range".into(),
            });
        };
        if sy == 0.0 {
            return Err(Error::NoEstimate {
                quantity,
                reason: "the denominator's sum is 0".into(),
            });
        }
        let r = sx / sy;
        let nf = n as f64;
        let ybar = sy / nf;
        // The residual sum of squares is >= 0; its value from the three correctly rounded sums
        // can fall a few ulps of Σx² below 0 when every x_i = R·y_i (no spread), never NaN.
        let ss = (sxx - 2.0 * r * sxy + r * r * syy).max(0.0);
        let ci = Z95 * (ss / (nf * (nf - 1.0))).sqrt() / ybar.abs();
        if !(r.is_finite() && ci.is_finite()) {
            return Err(Error::NoEstimate {
                quantity,
                reason: "a moment overflowed the double range".into(),
            });
        }
        Ok((r, ci))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Wilson interval's ends are the roots of (1 + z²/n)p² − (2p̂ + z²/n)p + p̂² = 0 (an
    /// independent route: the quadratic's discriminant).
    #[test]
    fn wilson_ends_solve_the_score_equation() {
        for (c, n) in [
            (0u64, 10u64),
            (3, 10),
            (10, 10),
            (517, 2000),
            (1, 1_000_000),
        ] {
            let w = wilson(c, n, "test").unwrap();
            let (nf, ph) = (n as f64, c as f64 / n as f64);
            let a = 1.0 + Z95 * Z95 / nf;
            let b = -(2.0 * ph + Z95 * Z95 / nf);
            let cc = ph * ph;
            let disc = (b * b - 4.0 * a * cc).sqrt();
            assert!((w.centre - (-b / (2.0 * a))).abs() < 1e-12, "{c}/{n}");
            assert!((w.ci95 - disc / (2.0 * a)).abs() < 1e-12, "{c}/{n}");
        }
        assert!(wilson(0, 0, "x").is_err() && wilson(3, 2, "x").is_err());
    }

    /// The mean's interval against a two-pass computation, and merging in any split.
    #[test]
    fn mean_matches_a_two_pass_computation_and_merges_exactly() {
        let xs: Vec<f64> = (0..1000)
            .map(|i: i32| f64::from((i * 37) % 101) / 7.0 + 1e-3)
            .collect();
        let mut all = Mean::default();
        for &x in &xs {
            all.add(x);
        }
        let (m, ci) = all.estimate("x").unwrap();
        let n = xs.len() as f64;
        let mean = xs.iter().sum::<f64>() / n;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
        assert!((m - mean).abs() < 1e-12 && (ci - Z95 * (var / n).sqrt()).abs() < 1e-12);
        let (mut a, mut b) = (Mean::default(), Mean::default());
        for (i, &x) in xs.iter().enumerate() {
            if i % 3 == 0 { a.add(x) } else { b.add(x) }
        }
        b.merge(&a);
        assert_eq!(b.estimate("x").unwrap(), (m, ci));
        assert!(Mean::default().estimate("x").is_err());
    }

    /// A deterministic, correlated sample of pairs (x, y): y = x/2 + noise-like terms.
    fn pairs() -> Vec<(f64, f64)> {
        (0..400)
            .map(|i: i32| {
                let x = f64::from((i * 37) % 101) / 10.0 + 1.0;
                let y = 0.5 * x + f64::from((i * 53) % 17) / 20.0;
                (x, y)
            })
            .collect()
    }

    /// The paired difference and the ratio against two-pass computations of their definitions,
    /// and exact merging in any split.
    #[test]
    fn paired_matches_two_pass_computations_and_merges_exactly() {
        let xy = pairs();
        let n = xy.len() as f64;
        let mut p = Paired::default();
        for &(x, y) in &xy {
            p.add(x, y);
        }
        let d: Vec<f64> = xy.iter().map(|(x, y)| x - y).collect();
        let dbar = d.iter().sum::<f64>() / n;
        let sd2 = d.iter().map(|v| (v - dbar).powi(2)).sum::<f64>() / (n - 1.0);
        let (m, ci) = p.difference("d").unwrap();
        assert!((m - dbar).abs() < 1e-12 && (ci - Z95 * (sd2 / n).sqrt()).abs() < 1e-12);
        // The unpaired interval of the same difference is wider: x and y are correlated.
        let var = |v: &[f64]| {
            let m = v.iter().sum::<f64>() / n;
            v.iter().map(|a| (a - m).powi(2)).sum::<f64>() / (n - 1.0)
        };
        let xs: Vec<f64> = xy.iter().map(|q| q.0).collect();
        let ys: Vec<f64> = xy.iter().map(|q| q.1).collect();
        assert!(ci < Z95 * ((var(&xs) + var(&ys)) / n).sqrt());
        let r = xs.iter().sum::<f64>() / ys.iter().sum::<f64>();
        let ybar = ys.iter().sum::<f64>() / n;
        let ss: f64 = xy.iter().map(|(x, y)| (x - r * y).powi(2)).sum();
        let (rr, rci) = p.ratio("r").unwrap();
        assert!((rr - r).abs() < 1e-12 * r);
        assert!((rci - Z95 * (ss / (n * (n - 1.0))).sqrt() / ybar).abs() < 1e-9 * rci);
        let (mut a, mut b) = (Paired::default(), Paired::default());
        for (i, &(x, y)) in xy.iter().enumerate() {
            if i % 3 == 1 { a.add(x, y) } else { b.add(x, y) }
        }
        a.merge(&b);
        assert_eq!(a.difference("d").unwrap(), (m, ci));
        assert_eq!(a.ratio("r").unwrap(), (rr, rci));
        assert!(Paired::default().ratio("r").is_err());
        let mut zero = Paired::default();
        zero.add(1.0, 0.0);
        zero.add(2.0, 0.0);
        assert!(zero.ratio("r").is_err());
    }

    /// The intervals hold their 95 %: over 2000 independent replications of n = 100 correlated
    /// pairs with known means (x = a + e, y = a/2 + f; a, e, f exponential), the paired
    /// difference's and the ratio's intervals cover the true values 95 % ± 4σ of the time.
    #[test]
    fn paired_intervals_cover_at_their_level() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(7);
        let exp = |rng: &mut rand::rngs::ChaCha8Rng| -(1.0 - rng.random::<f64>()).ln();
        let (reps, mut hit_d, mut hit_r) = (2000u32, 0u32, 0u32);
        // E[x] = 1 + 1 = 2, E[y] = 0.5 + 1 = 1.5: difference 0.5, ratio 4/3.
        for _ in 0..reps {
            let mut p = Paired::default();
            for _ in 0..100 {
                let a = exp(&mut rng);
                p.add(a + exp(&mut rng), 0.5 * a + exp(&mut rng));
            }
            let (d, cd) = p.difference("d").unwrap();
            let (r, cr) = p.ratio("r").unwrap();
            hit_d += u32::from((d - 0.5).abs() <= cd);
            hit_r += u32::from((r - 4.0 / 3.0).abs() <= cr);
        }
        let sigma = (0.95 * 0.05 / f64::from(reps)).sqrt();
        for (what, h) in [("difference", hit_d), ("ratio", hit_r)] {
            let c = f64::from(h) / f64::from(reps);
            assert!((c - 0.95).abs() < 4.0 * sigma, "{what}: coverage {c}");
        }
    }

    /// The paired proportion difference is the Mean of the per-drop differences d ∈ {1, −1, 0}.
    #[test]
    fn paired_proportions_equal_the_mean_of_the_differences() {
        let (a_only, b_only, n) = (37u64, 12u64, 500u64);
        let mut m = Mean::default();
        for i in 0..n {
            m.add(if i < a_only {
                1.0
            } else if i < a_only + b_only {
                -1.0
            } else {
                0.0
            });
        }
        assert_eq!(
            paired_proportions(a_only, b_only, n, "p").unwrap(),
            m.estimate("p").unwrap()
        );
        assert!(paired_proportions(400, 200, 500, "p").is_err());
        assert!(paired_proportions(0, 0, 1, "p").is_err());
    }
}
