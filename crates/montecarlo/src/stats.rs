//! The engine's interval estimators, the one implementation every Monte Carlo output of the
//! workspace uses: the Wilson score interval of a proportion and the CLT interval of a mean,
//! both at 95 %, with exact (order-free) sums so that estimates of any partition merge to the
//! same bits.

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
}
