//! Exact predicates in arbitrary precision, for any finite doubles.
//!
//! Every finite double is a dyadic rational m·2^e (|m| < 2^53, e ≥ −1074); sums and products of
//! dyadics are dyadics, so the predicates' polynomials evaluate exactly with big-integer
//! mantissas. This is the fallback for inputs whose bits span more binary orders of magnitude
//! than the floating-point predicates can take without underflow (see
//! [`crate::predicates::Scaling`]); it costs microseconds per predicate instead of nanoseconds.
//! Sign conventions are those of [`crate::predicates`].

use crate::{Point2, Point3};
use num_bigint::{BigInt, Sign};

/// An exact dyadic rational `m·2^e`.
#[derive(Clone, Debug)]
struct Dyadic {
    m: BigInt,
    e: i64,
}

impl Dyadic {
    /// The exact value of a finite double.
    fn from_f64(x: f64) -> Self {
        debug_assert!(x.is_finite());
        let bits = x.to_bits();
        let exp = i64::try_from((bits >> 52) & 0x7ff).unwrap_or(0);
        let frac = bits & ((1_u64 << 52) - 1);
        let (mant, e) = if exp == 0 {
            (frac, -1074)
        } else {
            (frac | (1_u64 << 52), exp - 1075)
        };
        let m = BigInt::from(mant);
        Self {
            m: if x.is_sign_negative() { -m } else { m },
            e,
        }
    }

    fn aligned(&self, e: i64) -> BigInt {
        // e <= self.e by construction; the shift is at most ~2100 × degree bits.
        let shift = usize::try_from(self.e - e).unwrap_or(0);
        &self.m << shift
    }

    fn add(&self, o: &Self) -> Self {
        let e = self.e.min(o.e);
        Self {
            m: self.aligned(e) + o.aligned(e),
            e,
        }
    }

    fn sub(&self, o: &Self) -> Self {
        let e = self.e.min(o.e);
        Self {
            m: self.aligned(e) - o.aligned(e),
            e,
        }
    }

    fn mul(&self, o: &Self) -> Self {
        Self {
            m: &self.m * &o.m,
            e: self.e + o.e,
        }
    }

    /// −1, 0 or +1 as a double.
    fn signum(&self) -> f64 {
        match self.m.sign() {
            Sign::Minus => -1.0,
            Sign::NoSign => 0.0,
            Sign::Plus => 1.0,
        }
    }
}

fn d(x: f64) -> Dyadic {
    Dyadic::from_f64(x)
}

fn det2(a: &Dyadic, b: &Dyadic, c: &Dyadic, e: &Dyadic) -> Dyadic {
    a.mul(e).sub(&b.mul(c))
}

/// Determinant of the 3 × 3 matrix with rows `r`.
fn det3(r: &[[Dyadic; 3]; 3]) -> Dyadic {
    let m0 = det2(&r[1][1], &r[1][2], &r[2][1], &r[2][2]);
    let m1 = det2(&r[1][0], &r[1][2], &r[2][0], &r[2][2]);
    let m2 = det2(&r[1][0], &r[1][1], &r[2][0], &r[2][1]);
    r[0][0]
        .mul(&m0)
        .sub(&r[0][1].mul(&m1))
        .add(&r[0][2].mul(&m2))
}

fn diff3(p: &Point3, o: &Point3) -> [Dyadic; 3] {
    [
        d(p.x).sub(&d(o.x)),
        d(p.y).sub(&d(o.y)),
        d(p.z).sub(&d(o.z)),
    ]
}

fn diff2(p: &Point2, o: &Point2) -> [Dyadic; 2] {
    [d(p.x).sub(&d(o.x)), d(p.y).sub(&d(o.y))]
}

/// Exact sign of `(b − a) × (c − a)`: positive iff counter-clockwise.
pub(crate) fn orient2d(a: &Point2, b: &Point2, c: &Point2) -> f64 {
    let u = diff2(b, a);
    let v = diff2(c, a);
    det2(&u[0], &u[1], &v[0], &v[1]).signum()
}

/// Exact sign of the in-circle determinant: positive iff `q` is strictly inside the circumcircle
/// of the counter-clockwise `(a, b, c)`.
pub(crate) fn incircle(a: &Point2, b: &Point2, c: &Point2, q: &Point2) -> f64 {
    let row = |p: &Point2| {
        let [x, y] = diff2(p, q);
        let lift = x.mul(&x).add(&y.mul(&y));
        [x, y, lift]
    };
    det3(&[row(a), row(b), row(c)]).signum()
}

/// Exact sign of `(b − a) · ((c − a) × (d − a))`: positive iff positively oriented.
pub(crate) fn orient3d(a: &Point3, b: &Point3, c: &Point3, q: &Point3) -> f64 {
    det3(&[diff3(b, a), diff3(c, a), diff3(q, a)]).signum()
}

/// Exact in-sphere sign: for a positively oriented `(a, b, c, d)`, positive iff `q` is strictly
/// inside the circumsphere.
pub(crate) fn insphere(a: &Point3, b: &Point3, c: &Point3, dd: &Point3, q: &Point3) -> f64 {
    // Rows (p − q, |p − q|²); the 4 × 4 determinant by cofactors of the lifted column.
    let rows: Vec<([Dyadic; 3], Dyadic)> = [a, b, c, dd]
        .iter()
        .map(|p| {
            let v = diff3(p, q);
            let lift = v[0].mul(&v[0]).add(&v[1].mul(&v[1])).add(&v[2].mul(&v[2]));
            (v, lift)
        })
        .collect();
    let minor = |skip: usize| {
        let idx: Vec<usize> = (0..4).filter(|&i| i != skip).collect();
        det3(&[
            rows[idx[0]].0.clone(),
            rows[idx[1]].0.clone(),
            rows[idx[2]].0.clone(),
        ])
    };
    // det = Σ_i (−1)^{i+3} lift_i · minor_i.
    let mut det = d(0.0);
    for (i, (_, lift)) in rows.iter().enumerate() {
        let term = lift.mul(&minor(i));
        det = if (i + 3) % 2 == 0 {
            det.add(&term)
        } else {
            det.sub(&term)
        };
    }
    // With rows p − q, this determinant is positive for q inside a *negatively* oriented
    // (a, b, c, d) in our convention: flip.
    -det.signum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::predicates;

    /// A deterministic stream of doubles on a coarse grid (ties and degeneracies appear) or
    /// with full mantissas.
    fn values(n: usize, seed: u64, coarse: bool) -> Vec<f64> {
        let mut x = seed;
        (0..n)
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 7;
                x ^= x << 17;
                let u = (x >> 11) as f64 / (1_u64 << 53) as f64 * 2.0 - 1.0;
                if coarse { (u * 4.0).round() / 2.0 } else { u }
            })
            .collect()
    }

    /// The big-integer predicates agree in sign with Shewchuk's (`robust`) wherever those are
    /// exact (coordinates in [−1, 1]); both conventions, including zeros on the coarse grid.
    #[test]
    fn exact_signs_match_robust_in_its_range() {
        for (seed, coarse) in [(1, true), (2, false), (3, true), (4, false)] {
            let v = values(15 * 400, seed, coarse);
            let mut zeros = 0;
            for c in v.chunks_exact(15) {
                let p: Vec<Point3> = c
                    .chunks_exact(3)
                    .map(|w| Point3::new(w[0], w[1], w[2]))
                    .collect();
                let q: Vec<Point2> = c.chunks_exact(2).map(|w| Point2::new(w[0], w[1])).collect();
                let o3 = predicates::orient3d(&p[0], &p[1], &p[2], &p[3]);
                assert_eq!(
                    orient3d(&p[0], &p[1], &p[2], &p[3]),
                    if o3 == 0.0 { 0.0 } else { o3.signum() }
                );
                let s = predicates::insphere(&p[0], &p[1], &p[2], &p[3], &p[4]);
                let s = if s == 0.0 { 0.0 } else { s.signum() };
                assert_eq!(insphere(&p[0], &p[1], &p[2], &p[3], &p[4]), s);
                zeros += usize::from(s == 0.0);
                let o2 = predicates::orient2d(&q[0], &q[1], &q[2]);
                assert_eq!(
                    orient2d(&q[0], &q[1], &q[2]),
                    if o2 == 0.0 { 0.0 } else { o2.signum() }
                );
                let ic = predicates::incircle(&q[0], &q[1], &q[2], &q[3]);
                assert_eq!(
                    incircle(&q[0], &q[1], &q[2], &q[3]),
                    if ic == 0.0 { 0.0 } else { ic.signum() }
                );
            }
            if coarse {
                assert!(zeros > 0, "the coarse grid should produce cospherical ties");
            }
        }
    }

    /// Scaling every coordinate by 2^−1000 or 2^+900 keeps every sign (positive homogeneity):
    /// the big-integer predicates are exact where the floating-point ones under/overflow.
    #[test]
    fn exact_signs_are_scale_invariant_over_the_double_range() {
        let v = values(15 * 200, 9, false);
        for e in [-1000_i32, -600, 600, 900] {
            let f = |x: f64| crate::predicates::scale_by_power_of_two(x, e);
            for c in v.chunks_exact(15) {
                let p: Vec<Point3> = c
                    .chunks_exact(3)
                    .map(|w| Point3::new(w[0], w[1], w[2]))
                    .collect();
                let s: Vec<Point3> = p
                    .iter()
                    .map(|p| Point3::new(f(p.x), f(p.y), f(p.z)))
                    .collect();
                // Exactness of the test's own scaling (2^−1000 × 53-bit mantissas stays normal).
                assert!(
                    s.iter()
                        .zip(&p)
                        .all(|(s, p)| crate::predicates::scale_by_power_of_two(s.x, -e) == p.x)
                );
                assert_eq!(
                    insphere(&s[0], &s[1], &s[2], &s[3], &s[4]),
                    insphere(&p[0], &p[1], &p[2], &p[3], &p[4])
                );
                assert_eq!(
                    orient3d(&s[0], &s[1], &s[2], &s[3]),
                    orient3d(&p[0], &p[1], &p[2], &p[3])
                );
            }
        }
    }
}
