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
pub(crate) fn in_sphere_perturbed(p: [&Point3; 4], e: &Point3) -> bool {
    let s = insphere(p[0], p[1], p[2], p[3], e);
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
        let o = orient3d(q[0], q[1], q[2], q[3]);
        if o != 0.0 {
            return o > 0.0;
        }
    }
    false
}
