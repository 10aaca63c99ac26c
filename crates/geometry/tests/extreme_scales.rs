//! The triangulations at any scale of the double range (inputs rescaled by powers of two, exact predicates).
//!
//! Independent checks: the truth is decided by `robust` (Shewchuk) on coordinates where it is
//! exact — the originals when they lie in its safe range, otherwise the unscaled base set, which
//! the test maps to the originals by an exact power of two (every sign is invariant under it) —
//! and by integer arithmetic for the issue's example.
#![allow(missing_docs)]

use proptest::prelude::*;
use robust::{Coord, Coord3D};
use uavcomp_geometry::{Containing, Error, Point2, Point3, Tetrahedralization, Triangulation2};

/// `x · 2^e`, exactly (asserted by the round trip).
fn pow2(x: f64, e: i32) -> f64 {
    let mut v = x;
    let mut left = e;
    while left != 0 {
        let step = left.clamp(-1000, 1000);
        v *= 2f64.powi(step);
        left -= step;
    }
    v
}

fn scale3(p: &Point3, e: i32) -> Point3 {
    Point3::new(pow2(p.x, e), pow2(p.y, e), pow2(p.z, e))
}

fn c3(p: &Point3) -> Coord3D<f64> {
    Coord3D {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}

/// Ours: positive iff positively oriented.
fn orient3d(a: &Point3, b: &Point3, c: &Point3, d: &Point3) -> f64 {
    -robust::orient3d(c3(a), c3(b), c3(c), c3(d))
}

/// For a positively oriented cell: positive iff `q` strictly inside its circumsphere.
fn insphere(v: [&Point3; 4], q: &Point3) -> f64 {
    robust::insphere(c3(v[1]), c3(v[0]), c3(v[2]), c3(v[3]), c3(q))
}

const ISSUE: [(i64, i64, i64); 5] = [(13, 4, 1), (4, 6, 13), (7, 1, 5), (9, 13, 11), (15, 3, 14)];

fn sorted_cells(t: &Tetrahedralization) -> Vec<[usize; 4]> {
    let mut v: Vec<[usize; 4]> = t
        .tetrahedra()
        .iter()
        .map(|c| {
            let mut c = *c;
            c.sort_unstable();
            c
        })
        .collect();
    v.sort_unstable();
    v
}

/// 6 × the hull volume of integer points by brute force: a triple is a hull face iff every
/// other point lies on one side (exact i128 orientation); the divergence theorem sums them.
fn hull_volume6(p: &[(i64, i64, i64)]) -> i128 {
    let o = |a: (i64, i64, i64), b: (i64, i64, i64), c: (i64, i64, i64), d: (i64, i64, i64)| {
        let u = [
            i128::from(b.0 - a.0),
            i128::from(b.1 - a.1),
            i128::from(b.2 - a.2),
        ];
        let v = [
            i128::from(c.0 - a.0),
            i128::from(c.1 - a.1),
            i128::from(c.2 - a.2),
        ];
        let w = [
            i128::from(d.0 - a.0),
            i128::from(d.1 - a.1),
            i128::from(d.2 - a.2),
        ];
        u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0])
            + u[2] * (v[0] * w[1] - v[1] * w[0])
    };
    let n = p.len();
    let mut six_v = 0;
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                if i == j || j == k || i == k {
                    continue;
                }
                // (i, j, k) outward iff every other point is on the negative side.
                let others = (0..n).filter(|&m| m != i && m != j && m != k);
                if others.clone().all(|m| o(p[i], p[j], p[k], p[m]) < 0) {
                    let (a, b, c) = (p[i], p[j], p[k]);
                    let (a, b, c) = (
                        [i128::from(a.0), i128::from(a.1), i128::from(a.2)],
                        [i128::from(b.0), i128::from(b.1), i128::from(b.2)],
                        [i128::from(c.0), i128::from(c.1), i128::from(c.2)],
                    );
                    // a · (b × c), each face counted once per cyclic order (3 times).
                    six_v += a[0] * (b[1] * c[2] - b[2] * c[1])
                        - a[1] * (b[0] * c[2] - b[2] * c[0])
                        + a[2] * (b[0] * c[1] - b[1] * c[0]);
                }
            }
        }
    }
    six_v / 3
}

/// The issue's five points at 2^−230, 2^205, 2^1000, 2^−400 (and the ends of the range): the
/// same cells as at scale 1, each Delaunay by `robust` on the unscaled integers, tiling the
/// hull (integer brute force), and a volume that is V·2^{3e} where representable — never
/// NaN. On main: non-Delaunay `Ok` at 2^−230 and 2^205, NaN volume at 2^1000, `Degenerate`
/// at 2^−400.
#[test]
fn issue_example_at_every_scale() {
    let base: Vec<Point3> = ISSUE
        .iter()
        .map(|&(x, y, z)| Point3::new(x as f64, y as f64, z as f64))
        .collect();
    let t1 = Tetrahedralization::new(&base).unwrap();
    let cells = sorted_cells(&t1);
    for c in t1.tetrahedra() {
        let v = c.map(|i| &base[i]);
        assert!(orient3d(v[0], v[1], v[2], v[3]) > 0.0);
        for q in &base {
            assert!(insphere(v, q) <= 0.0, "not Delaunay at scale 1");
        }
    }
    let v6 = hull_volume6(&ISSUE);
    assert!(v6 > 0);
    let hull = v6 as f64 / 6.0;
    assert!((t1.volume() - hull).abs() <= 1e-12 * hull);
    for e in [-230, 205, 1000, -400, -1070, 1019, -150, 150] {
        let pts: Vec<Point3> = base.iter().map(|p| scale3(p, e)).collect();
        assert!(
            pts.iter().zip(&base).all(|(p, b)| scale3(p, -e) == *b),
            "exact scaling"
        );
        let t = Tetrahedralization::new(&pts).unwrap_or_else(|err| panic!("2^{e}: {err}"));
        assert_eq!(sorted_cells(&t), cells, "2^{e}");
        for (ti, c) in t.tetrahedra().iter().enumerate() {
            let v = c.map(|i| &base[i]);
            assert!(
                orient3d(v[0], v[1], v[2], v[3]) > 0.0,
                "2^{e}: negatively oriented cell"
            );
            for q in &pts {
                assert!(!t.strictly_in_circumsphere(ti, q));
            }
        }
        let vol = t.volume();
        assert!(!vol.is_nan() && vol >= 0.0, "2^{e}: volume {vol}");
        let want = pow2(hull, 3 * e);
        if want.is_finite() && want > f64::MIN_POSITIVE {
            assert!((vol - want).abs() <= 1e-12 * want, "2^{e}: {vol} vs {want}");
        } else if want.is_infinite() {
            assert_eq!(vol, f64::INFINITY);
        } else {
            assert!(vol <= 2.0 * f64::MIN_POSITIVE);
        }
    }
}

/// Bits spanning more binary orders than the floating-point predicates take (2^900 beside
/// 2^−1074): the big-integer fallback decides. A point strictly inside a tetrahedron makes the
/// Delaunay tetrahedralization the star of that point (4 cells), whatever its distance to a
/// vertex.
#[test]
fn wide_span_inputs_are_exact() {
    for (scale, t) in [
        (0, -300),
        (900, -1074),
        (300, -1074),
        (-100, -1000),
        (0, -181),
    ] {
        let s = |x: f64| pow2(x, scale);
        let tiny = pow2(1.0, t);
        let pts = [
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(s(1.0), 0.0, 0.0),
            Point3::new(0.0, s(1.0), 0.0),
            Point3::new(0.0, 0.0, s(1.0)),
            Point3::new(tiny, tiny, tiny),
        ];
        let tet = Tetrahedralization::new(&pts).unwrap();
        assert_eq!(tet.tetrahedra().len(), 4, "2^{scale}, 2^{t}");
        assert!(tet.tetrahedra().iter().all(|c| c.contains(&4)));
        let want = pow2(1.0 / 6.0, 3 * scale);
        if want.is_finite() {
            assert!((tet.volume() - want).abs() <= 1e-12 * want);
        } else {
            assert_eq!(tet.volume(), f64::INFINITY);
        }
        // The tiny point just outside the face x = 0 instead: it is on the hull now.
        let mut out = pts;
        out[4] = Point3::new(-tiny, s(0.25), s(0.25));
        let tet = Tetrahedralization::new(&out).unwrap();
        assert!(tet.tetrahedra().iter().any(|c| c.contains(&4)));
        assert!(tet.hull_faces().iter().any(|f| f.contains(&4)));
    }
}

fn grid_or_float() -> impl Strategy<Value = (bool, Vec<(f64, f64, f64)>, i32)> {
    (
        any::<bool>(),
        prop::collection::vec((0.0..8.0f64, 0.0..8.0f64, 0.0..8.0f64), 1..40),
        -1070..1020i32,
    )
}

/// Exact predicates are safe on the original coordinates for these scales of a base set in
/// [0, 8] whose bits reach 2^−60 (degree 5: no underflow, no overflow).
fn originals_safe(e: i32) -> bool {
    (-120..=190).contains(&e)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Random point sets scaled by random powers of two over the whole double range: every
    /// cell empty (robust on the originals where exact there, else on the base set), positively
    /// oriented, the cells tile the hull of the cube's corners, every distinct point a vertex.
    #[test]
    fn tetrahedralization_at_any_scale((snap, raw, e) in grid_or_float()) {
        let f = |v: f64| if snap { v.round() } else { (v * 2f64.powi(50)).round() / 2f64.powi(50) };
        let mut base: Vec<Point3> = raw.iter().map(|&(x, y, z)| Point3::new(f(x), f(y), f(z))).collect();
        for i in 0..8 {
            base.push(Point3::new(8.0 * f64::from(i & 1), 8.0 * f64::from((i >> 1) & 1), 8.0 * f64::from(i >> 2)));
        }
        let pts: Vec<Point3> = base.iter().map(|p| scale3(p, e)).collect();
        prop_assume!(pts.iter().zip(&base).all(|(p, b)| scale3(p, -e) == *b));
        let t = Tetrahedralization::new(&pts).unwrap();
        let truth: &[Point3] = if originals_safe(e) { &pts } else { &base };
        let mut vol = 0.0;
        for c in t.tetrahedra() {
            let v = c.map(|i| &truth[i]);
            prop_assert!(orient3d(v[0], v[1], v[2], v[3]) > 0.0);
            for q in truth {
                prop_assert!(insphere(v, q) <= 0.0);
            }
            let b = c.map(|i| base[i]);
            vol += (b[1] - b[0]).dot(&(b[2] - b[0]).cross(&(b[3] - b[0]))) / 6.0;
        }
        prop_assert!((vol - 512.0).abs() <= 1e-9 * 512.0);
        let want = pow2(512.0, 3 * e);
        let got = t.volume();
        prop_assert!(!got.is_nan());
        if want.is_finite() && want > 1e-290 {
            prop_assert!((got - want).abs() <= 1e-9 * want);
        }
        let mut used = vec![false; pts.len()];
        for c in t.tetrahedra() { for &i in c { used[i] = true; } }
        for &(d, _) in t.duplicates() { used[d] = true; }
        prop_assert!(used.iter().all(|&u| u));
    }

    /// The same for the 2D triangulation, plus `containing` against a brute-force exact
    /// search on the base set (smallest-index triangle whose closure holds the query).
    #[test]
    fn triangulation_at_any_scale((snap, raw, e) in grid_or_float()) {
        let f = |v: f64| if snap { v.round() } else { (v * 2f64.powi(50)).round() / 2f64.powi(50) };
        let mut base: Vec<Point2> = raw.iter().map(|&(x, y, _)| Point2::new(f(x), f(y))).collect();
        base.extend([Point2::new(0.0, 0.0), Point2::new(8.0, 0.0), Point2::new(0.0, 8.0), Point2::new(8.0, 8.0)]);
        let s2 = |p: &Point2, e: i32| Point2::new(pow2(p.x, e), pow2(p.y, e));
        let pts: Vec<Point2> = base.iter().map(|p| s2(p, e)).collect();
        prop_assume!(pts.iter().zip(&base).all(|(p, b)| s2(p, -e) == *b));
        let c2 = |p: &Point2| Coord { x: p.x, y: p.y };
        let t = Triangulation2::new(&pts).unwrap();
        let mut area = 0.0;
        for (ti, tri) in t.triangles().iter().enumerate() {
            let [a, b, c] = tri.map(|i| &base[i]);
            prop_assert!(robust::orient2d(c2(a), c2(b), c2(c)) > 0.0);
            for q in &base {
                prop_assert!(robust::incircle(c2(a), c2(b), c2(c), c2(q)) <= 0.0);
            }
            for q in &pts {
                prop_assert!(!t.strictly_in_circumcircle(ti, q));
            }
            area += 0.5 * ((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
        }
        prop_assert!((area - 64.0).abs() <= 1e-9 * 64.0);
        // Queries: the raw z values as x, y (inside, on edges when snapped) and outside ones.
        for (k, &(_, y, z)) in raw.iter().enumerate() {
            let qb = Point2::new(f(z) - if k % 3 == 0 { 1.0 } else { 0.0 }, f(y));
            if s2(&s2(&qb, e), -e) != qb {
                continue; // the test's own scaling of this query is not exact
            }
            let want = t.triangles().iter().position(|tri| {
                (0..3).all(|i| robust::orient2d(c2(&base[tri[i]]), c2(&base[tri[(i + 1) % 3]]), c2(&qb)) >= 0.0)
            });
            let got = t.containing(s2(&qb, e));
            match want {
                Some(w) => prop_assert_eq!(got, Containing::Triangle(w)),
                None => prop_assert_eq!(got, Containing::OutsideConvexHull),
            }
        }
    }
}

/// spade's own range was [2^−142, 2^201] in absolute terms; rescaling leaves only the ratio:
/// a set at 1e-45 or 1e70 triangulates; a coordinate 2^−150 times the largest is a typed error
/// naming the point, the value and the range.
#[test]
fn triangulation2_range_is_relative() {
    let square = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0), (0.25, 0.5)];
    for e in [-149, -1060, 233, 1019] {
        let pts: Vec<Point2> = square
            .iter()
            .map(|&(x, y)| Point2::new(pow2(x, e), pow2(y, e)))
            .collect();
        let t = Triangulation2::new(&pts).unwrap();
        assert_eq!(t.triangles().len(), 4);
        assert_eq!(
            t.containing(Point2::new(pow2(0.25, e), pow2(0.25, e))),
            t.containing(Point2::new(pow2(0.3, e), pow2(0.25, e)))
        );
        assert!(matches!(
            t.containing(Point2::new(pow2(0.5, e), pow2(0.5, e))),
            Containing::Triangle(_)
        ));
        let just_left = -pow2(1.0, (e - 60).max(-1074));
        assert_eq!(
            t.containing(Point2::new(just_left, pow2(0.5, e))),
            Containing::OutsideConvexHull
        );
    }
    let mut pts: Vec<Point2> = square.iter().map(|&(x, y)| Point2::new(x, y)).collect();
    pts.push(Point2::new(pow2(1.0, -150), 0.5));
    let err = Triangulation2::new(&pts).unwrap_err();
    assert!(
        matches!(err, Error::CoordinateRange { index: 5, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("2^-142"), "{err}");
    // A query far finer than the vertices' grid is decided exactly: just outside, on, inside.
    let t = Triangulation2::new(&pts[..5]).unwrap();
    assert_eq!(
        t.containing(Point2::new(-pow2(1.0, -1074), 0.5)),
        Containing::OutsideConvexHull
    );
    assert!(matches!(
        t.containing(Point2::new(0.0, 0.5)),
        Containing::Triangle(_)
    ));
    assert!(matches!(
        t.containing(Point2::new(pow2(1.0, -1074), 0.5)),
        Containing::Triangle(_)
    ));
}
