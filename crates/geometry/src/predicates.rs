//! Exact geometric predicates (Shewchuk's adaptive arithmetic via `robust`) in the sign
//! conventions of this crate, plus symbolic perturbation for ties.
//!
//! Conventions: `orient3d(a, b, c, d) > 0` iff the signed volume
//! `(b − a) · ((c − a) × (d − a))` is positive (right-handed, "positively oriented");
//! `robust::orient3d` has the opposite sign. `orient2d(a, b, c) > 0` iff counter-clockwise.

use crate::{Point2, Point3};
use robust::{Coord, Coord3D};

fn c3(p: &Point3) -> Coord3D<f64> {
    Coord3D {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}
fn c2(p: &Point2) -> Coord<f64> {
    Coord { x: p.x, y: p.y }
}

/// Positive iff `(a, b, c, d)` is positively oriented (exact sign).
pub(crate) fn orient3d(a: &Point3, b: &Point3, c: &Point3, d: &Point3) -> f64 {
    -robust::orient3d(c3(a), c3(b), c3(c), c3(d))
}

/// Positive iff `(a, b, c)` turns counter-clockwise (exact sign).
pub(crate) fn orient2d(a: &Point2, b: &Point2, c: &Point2) -> f64 {
    robust::orient2d(c2(a), c2(b), c2(c))
}

/// For a positively oriented `(a, b, c, d)`: positive iff `e` is strictly inside the
/// circumsphere (exact sign).
pub(crate) fn insphere(a: &Point3, b: &Point3, c: &Point3, d: &Point3, e: &Point3) -> f64 {
    // robust::insphere expects robust-positive (= our negative) orientation; swapping a and b
    // turns our positive tetrahedron into a robust-positive one.
    robust::insphere(c3(b), c3(a), c3(c), c3(d), c3(e))
}

/// For a counter-clockwise `(a, b, c)`: positive iff `d` is strictly inside the circumcircle.
pub(crate) fn incircle(a: &Point2, b: &Point2, c: &Point2, d: &Point2) -> f64 {
    robust::incircle(c2(a), c2(b), c2(c), c2(d))
}

fn lex_less(a: &Point3, b: &Point3) -> std::cmp::Ordering {
    a.x.total_cmp(&b.x)
        .then(a.y.total_cmp(&b.y))
        .then(a.z.total_cmp(&b.z))
}

/// Perturbed in-sphere test (Devillers & Teillaud's symbolic perturbation, as in CGAL):
/// `true` iff `e` is inside the circumsphere of the positively oriented `(p[0..4])` after an
/// infinitesimal, lexicographically ordered lifting perturbation. Never ties, so cospherical
/// input yields a valid (unique, perturbed) Delaunay tetrahedralization with no flat cells.
pub(crate) fn in_sphere_perturbed(kernel: Kernel, p: [&Point3; 4], e: &Point3) -> bool {
    let s = kernel.insphere(p[0], p[1], p[2], p[3], e);
    if s != 0.0 {
        return s > 0.0;
    }
    // Indices 0..4 are the tetrahedron's vertices, 4 is the query point.
    let all = [p[0], p[1], p[2], p[3], e];
    let mut order = [0usize, 1, 2, 3, 4];
    order.sort_by(|&i, &j| lex_less(all[i], all[j]));
    for &i in order.iter().rev().take(3) {
        if i == 4 {
            return false;
        }
        let mut q = p;
        q[i] = e;
        let o = kernel.orient3d(q[0], q[1], q[2], q[3]);
        if o != 0.0 {
            return o > 0.0;
        }
    }
    false
}

/// How a triangulation evaluates its predicates: Shewchuk's floating-point predicates on
/// exactly rescaled coordinates, or the big-integer ones of [`crate::exact`] on the originals.
/// Both give the exact sign; `Float` is about a thousand times faster.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kernel {
    /// `robust` on coordinates rescaled by [`Scaling`] (exact there).
    Float,
    /// Arbitrary precision on any finite coordinates.
    Exact,
}

impl Kernel {
    /// The kernel for a point set with this scaling.
    pub(crate) fn for_scaling(s: Scaling) -> Self {
        if s.float_exact {
            Self::Float
        } else {
            Self::Exact
        }
    }
    /// [`orient2d`] in this kernel.
    pub(crate) fn orient2d(self, a: &Point2, b: &Point2, c: &Point2) -> f64 {
        match self {
            Self::Float => orient2d(a, b, c),
            Self::Exact => crate::exact::orient2d(a, b, c),
        }
    }
    /// [`incircle`] in this kernel.
    pub(crate) fn incircle(self, a: &Point2, b: &Point2, c: &Point2, d: &Point2) -> f64 {
        match self {
            Self::Float => incircle(a, b, c, d),
            Self::Exact => crate::exact::incircle(a, b, c, d),
        }
    }
    /// [`orient3d`] in this kernel.
    pub(crate) fn orient3d(self, a: &Point3, b: &Point3, c: &Point3, d: &Point3) -> f64 {
        match self {
            Self::Float => orient3d(a, b, c, d),
            Self::Exact => crate::exact::orient3d(a, b, c, d),
        }
    }
    /// [`insphere`] in this kernel.
    pub(crate) fn insphere(
        self,
        a: &Point3,
        b: &Point3,
        c: &Point3,
        d: &Point3,
        e: &Point3,
    ) -> f64 {
        match self {
            Self::Float => insphere(a, b, c, d, e),
            Self::Exact => crate::exact::insphere(a, b, c, d, e),
        }
    }
}

/// Exponent E with |x| < 2^E ≤ 2|x| for a finite non-zero `x`.
fn magnitude_exponent(x: f64) -> i32 {
    let bits = x.to_bits();
    let exp = ((bits >> 52) & 0x7ff) as i32;
    if exp == 0 {
        let frac = bits & ((1_u64 << 52) - 1);
        // Subnormal: value = frac · 2^−1074, frac < 2^52.
        (64 - frac.leading_zeros() as i32) - 1074
    } else {
        exp - 1022
    }
}

/// Exponent of the lowest set bit of a finite non-zero `x` (x is an odd multiple of 2^that).
fn lowest_bit_exponent(x: f64) -> i32 {
    let bits = x.to_bits();
    let exp = ((bits >> 52) & 0x7ff) as i32;
    let frac = bits & ((1_u64 << 52) - 1);
    if exp == 0 {
        frac.trailing_zeros() as i32 - 1074
    } else {
        (frac | (1_u64 << 52)).trailing_zeros() as i32 + exp - 1075
    }
}

/// `x · 2^s`, exact whenever the result is a normal double or zero (the steps keep every
/// intermediate between `x` and the result).
pub(crate) fn scale_by_power_of_two(x: f64, s: i32) -> f64 {
    let mut v = x;
    let mut left = s;
    // At most three steps for |s| ≤ 2200 (the whole double range and back).
    for _ in 0..4 {
        if left == 0 {
            break;
        }
        let step = left.clamp(-1000, 1000);
        v *= f64::from_bits(((i64::from(step) + 1023) as u64) << 52);
        left -= step;
    }
    v
}

/// The exact power-of-two rescaling of a point set that makes the floating-point predicates
/// exact, or the verdict that they cannot be (then the big-integer predicates of
/// [`crate::exact`] take over).
///
/// The scaled coordinates are `x · 2^shift` with the largest |coordinate| in [½, 1). Shewchuk's
/// adaptive predicates are exact as long as no intermediate underflows or overflows. Each
/// coordinate is an integer multiple of 2^g (g = the exponent of its lowest set bit); a
/// predicate of degree n (orient2d 2, incircle 4, orient3d 3, insphere 5) then only forms
/// multiples of 2^{n·g}, and its error bounds multiply those by constants ≥ 2^−110. With
/// every scaled coordinate below 1 and a multiple of 2^[`Self::GRID_MIN`] (= 2^−180), every
/// intermediate lies in [2^−1010, 2^20]: normal doubles, so the predicates are exact, and their
/// signs equal those on the original coordinates (a degree-n polynomial scales by 2^{n·shift}).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Scaling {
    /// The exponent s of the factor 2^s.
    pub(crate) shift: i32,
    /// Whether every scaled coordinate is a multiple of 2^GRID_MIN (floating-point predicates
    /// exact); otherwise the exact big-integer predicates are used.
    pub(crate) float_exact: bool,
}

impl Scaling {
    /// The finest grid 2^GRID_MIN of scaled coordinates that the floating-point predicates
    /// handle exactly (insphere, degree 5: 5 × −180 − 110 = −1010 > −1022).
    pub(crate) const GRID_MIN: i32 = -180;
    /// The largest |scaled coordinate| of a query point evaluated in floating point: 2^60
    /// (degree-5 terms ≤ 2^{60 + 4 + 12} ≪ 2^1023).
    pub(crate) const QUERY_MAX_EXPONENT: i32 = 60;

    /// The scaling of finite coordinates `xs`.
    pub(crate) fn of(xs: impl Iterator<Item = f64>) -> Self {
        let (mut top, mut low) = (i32::MIN, i32::MAX);
        for x in xs.filter(|&x| x != 0.0) {
            top = top.max(magnitude_exponent(x));
            low = low.min(lowest_bit_exponent(x));
        }
        if top == i32::MIN {
            return Self {
                shift: 0,
                float_exact: true,
            };
        }
        Self {
            shift: -top,
            float_exact: low - top >= Self::GRID_MIN,
        }
    }

    /// `x · 2^shift` (exact for the triangulated points when `float_exact`).
    pub(crate) fn apply(self, x: f64) -> f64 {
        scale_by_power_of_two(x, self.shift)
    }

    /// The scaled value of a query coordinate if the floating-point predicates take it exactly
    /// (zero, or |x·2^shift| < 2^60 on the grid 2^GRID_MIN), else `None`.
    pub(crate) fn query(self, x: f64) -> Option<f64> {
        if !self.float_exact {
            return None;
        }
        if x == 0.0 {
            return Some(0.0);
        }
        let ok = magnitude_exponent(x) + self.shift <= Self::QUERY_MAX_EXPONENT
            && lowest_bit_exponent(x) + self.shift >= Self::GRID_MIN;
        ok.then(|| self.apply(x))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponents_and_scaling() {
        assert_eq!(magnitude_exponent(1.0), 1);
        assert_eq!(magnitude_exponent(0.75), 0);
        assert_eq!(magnitude_exponent(f64::from_bits(1)), -1073);
        assert_eq!(lowest_bit_exponent(1.0), 0);
        assert_eq!(lowest_bit_exponent(12.0), 2);
        assert_eq!(lowest_bit_exponent(0.375), -3);
        assert_eq!(lowest_bit_exponent(f64::from_bits(1)), -1074);
        assert_eq!(lowest_bit_exponent(f64::MAX), 1023 - 52);
        assert_eq!(scale_by_power_of_two(3.0, 2000), f64::INFINITY);
        assert_eq!(scale_by_power_of_two(f64::from_bits(3), 1074), 3.0);
        assert_eq!(scale_by_power_of_two(f64::MAX, -1024), 1.0 - 2f64.powi(-53));
        let s = Scaling::of([15.0 * 2f64.powi(1000), 4.0 * 2f64.powi(1000)].into_iter());
        assert_eq!(s.shift, -1004);
        assert!(s.float_exact);
        assert_eq!(s.apply(15.0 * 2f64.powi(1000)), 15.0 / 16.0);
        // 1 and 2^−300 span 300 binary orders: beyond the floating-point predicates.
        assert!(!Scaling::of([1.0, 2f64.powi(-300)].into_iter()).float_exact);
        assert!(Scaling::of([1.0, 2f64.powi(-179)].into_iter()).float_exact);
        assert!(!Scaling::of([1.0, 2f64.powi(-181)].into_iter()).float_exact);
    }
}
