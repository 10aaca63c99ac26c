//! Simplex measures: circumcentres, circumradii, centroids, areas and volumes (metres, m², m³).
//!
//! All formulas are the textbook closed forms in floating point (not exact predicates); they
//! are meant for measurement, not for topological decisions.

use crate::{Point2, Point3};

/// Signed area of the triangle `(a, b, c)` in m²: positive when counter-clockwise.
pub fn triangle_area(a: &Point2, b: &Point2, c: &Point2) -> f64 {
    0.5 * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x))
}

/// Circumcentre of a triangle (m). Returns `None` for a degenerate (collinear) triangle.
pub fn triangle_circumcenter(a: &Point2, b: &Point2, c: &Point2) -> Option<Point2> {
    let (bx, by) = (b.x - a.x, b.y - a.y);
    let (cx, cy) = (c.x - a.x, c.y - a.y);
    let d = 2.0 * (bx * cy - by * cx);
    if d == 0.0 || !d.is_finite() {
        return None;
    }
    let b2 = bx * bx + by * by;
    let c2 = cx * cx + cy * cy;
    let ux = (cy * b2 - by * c2) / d;
    let uy = (bx * c2 - cx * b2) / d;
    Some(Point2::new(a.x + ux, a.y + uy))
}

/// Circumradius of a triangle (m); `None` when degenerate.
pub fn triangle_circumradius(a: &Point2, b: &Point2, c: &Point2) -> Option<f64> {
    triangle_circumcenter(a, b, c).map(|o| (o - a).norm())
}

/// Centroid of a triangle (m).
pub fn triangle_centroid(a: &Point2, b: &Point2, c: &Point2) -> Point2 {
    Point2::new((a.x + b.x + c.x) / 3.0, (a.y + b.y + c.y) / 3.0)
}

/// Signed volume of the tetrahedron `(a, b, c, d)` in m³: `(b−a)·((c−a)×(d−a)) / 6`,
/// positive for a positively oriented (right-handed) tetrahedron.
pub fn tetrahedron_volume(a: &Point3, b: &Point3, c: &Point3, d: &Point3) -> f64 {
    (b - a).dot(&(c - a).cross(&(d - a))) / 6.0
}

/// Circumcentre of a tetrahedron (m); `None` when degenerate (coplanar vertices).
pub fn tetrahedron_circumcenter(a: &Point3, b: &Point3, c: &Point3, d: &Point3) -> Option<Point3> {
    let (u, v, w) = (b - a, c - a, d - a);
    let det = 2.0 * u.dot(&v.cross(&w));
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let num = v.cross(&w) * u.norm_squared()
        + w.cross(&u) * v.norm_squared()
        + u.cross(&v) * w.norm_squared();
    Some(a + num / det)
}

/// Circumradius of a tetrahedron (m); `None` when degenerate.
pub fn tetrahedron_circumradius(a: &Point3, b: &Point3, c: &Point3, d: &Point3) -> Option<f64> {
    tetrahedron_circumcenter(a, b, c, d).map(|o| (o - a).norm())
}

/// Centroid of a tetrahedron (m).
pub fn tetrahedron_centroid(a: &Point3, b: &Point3, c: &Point3, d: &Point3) -> Point3 {
    Point3::from((a.coords + b.coords + c.coords + d.coords) / 4.0)
}

/// Circumcentre of a triangle in space (m): the centre of the smallest sphere through its
/// three vertices, lying in the triangle's plane. `None` when degenerate.
pub fn triangle3_circumcenter(a: &Point3, b: &Point3, c: &Point3) -> Option<Point3> {
    let (u, v) = (b - a, c - a);
    let n = u.cross(&v);
    let den = 2.0 * n.norm_squared();
    if den == 0.0 || !den.is_finite() {
        return None;
    }
    let num = v.cross(&n) * u.norm_squared() + n.cross(&u) * v.norm_squared();
    Some(a + num / den)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn right_triangle_circumcentre_is_hypotenuse_midpoint() {
        let (a, b, c) = (
            Point2::new(0.0, 0.0),
            Point2::new(4.0, 0.0),
            Point2::new(0.0, 3.0),
        );
        let o = triangle_circumcenter(&a, &b, &c).unwrap();
        assert!((o - Point2::new(2.0, 1.5)).norm() < 1e-15);
        assert!((triangle_circumradius(&a, &b, &c).unwrap() - 2.5).abs() < 1e-15);
        assert_eq!(triangle_area(&a, &b, &c), 6.0);
        assert!(triangle_circumcenter(&a, &b, &Point2::new(8.0, 0.0)).is_none());
    }

    #[test]
    fn corner_tetrahedron() {
        let o = Point3::origin();
        let (x, y, z) = (
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(0.0, 0.0, 1.0),
        );
        assert!((tetrahedron_volume(&o, &x, &y, &z) - 1.0 / 6.0).abs() < 1e-16);
        let cc = tetrahedron_circumcenter(&o, &x, &y, &z).unwrap();
        assert!((cc - Point3::new(0.5, 0.5, 0.5)).norm() < 1e-15);
        assert!((tetrahedron_circumradius(&o, &x, &y, &z).unwrap() - 0.75f64.sqrt()).abs() < 1e-15);
        let g = tetrahedron_centroid(&o, &x, &y, &z);
        assert!((g - Point3::new(0.25, 0.25, 0.25)).norm() < 1e-16);
        // Equidistance of the spatial triangle's circumcentre.
        let t = triangle3_circumcenter(&x, &y, &z).unwrap();
        let (r1, r2, r3) = ((t - x).norm(), (t - y).norm(), (t - z).norm());
        assert!((r1 - r2).abs() < 1e-15 && (r2 - r3).abs() < 1e-15);
        assert!((t - Point3::new(1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0)).norm() < 1e-15);
    }
}
