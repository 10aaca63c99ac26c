//! Property tests (exact predicates) and Poisson–Delaunay constants.
#![allow(missing_docs)]

use proptest::prelude::*;
use rand::{RngExt, SeedableRng, rngs::ChaCha8Rng};
use rand_distr::{Distribution, Poisson};
use uavcomp_geometry::{Point2, Point3, Tetrahedralization, Triangulation2, simplex};

fn grid_or_float() -> impl Strategy<Value = (bool, Vec<(f64, f64, f64)>)> {
    (
        any::<bool>(),
        prop::collection::vec((0.0..8.0f64, 0.0..8.0f64, 0.0..8.0f64), 1..70),
    )
}

fn prepare3(snap: bool, raw: &[(f64, f64, f64)]) -> Vec<Point3> {
    // Snapping to a coarse grid creates duplicates, coplanar and cospherical subsets.
    let f = |v: f64| if snap { v.round() } else { v };
    let mut pts: Vec<Point3> = raw
        .iter()
        .map(|&(x, y, z)| Point3::new(f(x), f(y), f(z)))
        .collect();
    // The 8 corners of [0,8]^3 fix the hull: its volume is exactly 512.
    for i in 0..8 {
        pts.push(Point3::new(
            8.0 * f64::from(i & 1),
            8.0 * f64::from((i >> 1) & 1),
            8.0 * f64::from(i >> 2),
        ));
    }
    pts
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn tetrahedralization_is_delaunay_and_tiles_hull((snap, raw) in grid_or_float()) {
        let pts = prepare3(snap, &raw);
        let t = Tetrahedralization::new(&pts).unwrap();
        // Empty circumsphere (exact predicate) against every input point.
        for (ti, c) in t.tetrahedra().iter().enumerate() {
            let v = c.map(|i| pts[i]);
            prop_assert!(simplex::tetrahedron_volume(&v[0], &v[1], &v[2], &v[3]) > 0.0);
            for q in &pts {
                prop_assert!(!t.strictly_in_circumsphere(ti, q));
            }
        }
        // Every distinct point is a vertex.
        let mut used = vec![false; pts.len()];
        for c in t.tetrahedra() { for &i in c { used[i] = true; } }
        for &(d, _) in t.duplicates() { used[d] = true; }
        prop_assert!(used.iter().all(|&u| u));
        // Cells tile the hull.
        prop_assert!((t.volume() - 512.0).abs() <= 1e-9 * 512.0);
        // Neighbour relation is symmetric and shares a face.
        for (ti, nb) in t.neighbors().iter().enumerate() {
            for (i, n) in nb.iter().enumerate() {
                if let Some(n) = *n {
                    prop_assert!(t.neighbors()[n].contains(&Some(ti)));
                    let shared = t.tetrahedra()[ti].iter().filter(|v| t.tetrahedra()[n].contains(v)).count();
                    prop_assert_eq!(shared, 3);
                    prop_assert!(!t.tetrahedra()[n].contains(&t.tetrahedra()[ti][i]));
                }
            }
        }
    }

    #[test]
    fn triangulation_is_delaunay_and_tiles_hull((snap, raw) in grid_or_float()) {
        let f = |v: f64| if snap { v.round() } else { v };
        let mut pts: Vec<Point2> = raw.iter().map(|&(x, y, _)| Point2::new(f(x), f(y))).collect();
        pts.extend([Point2::new(0.0, 0.0), Point2::new(8.0, 0.0), Point2::new(0.0, 8.0), Point2::new(8.0, 8.0)]);
        let t = Triangulation2::new(&pts).unwrap();
        let mut area = 0.0;
        for (ti, tri) in t.triangles().iter().enumerate() {
            let a = simplex::triangle_area(&pts[tri[0]], &pts[tri[1]], &pts[tri[2]]);
            prop_assert!(a > 0.0);
            area += a;
            for q in &pts {
                prop_assert!(!t.strictly_in_circumcircle(ti, q));
            }
        }
        prop_assert!((area - 64.0).abs() <= 1e-9 * 64.0);
        let mut used = vec![false; pts.len()];
        for tri in t.triangles() { for &i in tri { used[i] = true; } }
        for &(d, _) in t.duplicates() { used[d] = true; }
        prop_assert!(used.iter().all(|&u| u));
        // Neighbour relation: symmetric, across the edge opposite vertex i (shares exactly the
        // two other vertices); the hull edges (None) bound the 8 × 8 square, perimeter 32.
        let mut hull_length = 0.0;
        for (ti, nb) in t.neighbors().iter().enumerate() {
            let tri = t.triangles()[ti];
            for (i, n) in nb.iter().enumerate() {
                let (a, b) = (tri[(i + 1) % 3], tri[(i + 2) % 3]);
                match *n {
                    Some(n) => {
                        prop_assert!(t.neighbors()[n].contains(&Some(ti)));
                        let other = t.triangles()[n];
                        prop_assert!(other.contains(&a) && other.contains(&b));
                        prop_assert!(!other.contains(&tri[i]));
                    }
                    None => hull_length += (pts[a] - pts[b]).norm(),
                }
            }
        }
        prop_assert!((hull_length - 32.0).abs() <= 1e-9 * 32.0);
    }
}

/// Mean and standard error over spatial blocks (batch means absorb the local correlation).
fn block_stats(num: &[f64], den: &[f64]) -> (f64, f64) {
    let ratios: Vec<f64> = num.iter().zip(den).map(|(n, d)| n / d).collect();
    let b = ratios.len() as f64;
    let mean = num.iter().sum::<f64>() / den.iter().sum::<f64>();
    let m = ratios.iter().sum::<f64>() / b;
    let var = ratios.iter().map(|r| (r - m).powi(2)).sum::<f64>() / (b - 1.0);
    (mean, (var / b).sqrt())
}

fn assert_constant(name: &str, (mean, se): (f64, f64), exact: f64) {
    let tol = 0.015 * exact;
    eprintln!("{name}: {mean:.4} ± {se:.4} (exact {exact:.4}, tolerance {tol:.4})");
    assert!(
        tol >= 4.0 * se,
        "{name}: sample too small, 4 SE = {} > tolerance {tol}",
        4.0 * se
    );
    assert!((mean - exact).abs() <= tol, "{name}: {mean} vs {exact}");
}

#[test]
fn poisson_delaunay_2d_constants() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let n = Poisson::new(200_000.0).unwrap().sample(&mut rng) as usize;
    let pts: Vec<Point2> = (0..n)
        .map(|_| Point2::new(rng.random(), rng.random()))
        .collect();
    let t = Triangulation2::new(&pts).unwrap();
    let (margin, blocks) = (0.05, 4usize);
    let block = |p: &Point2| -> Option<usize> {
        let u = (p.x - margin) / (1.0 - 2.0 * margin);
        let v = (p.y - margin) / (1.0 - 2.0 * margin);
        ((0.0..1.0).contains(&u) && (0.0..1.0).contains(&v))
            .then(|| (u * blocks as f64) as usize * blocks + (v * blocks as f64) as usize)
    };
    let mut degree = vec![0usize; n];
    for (a, b) in t.edges() {
        degree[a] += 1;
        degree[b] += 1;
    }
    let nb = blocks * blocks;
    let (mut deg_sum, mut count, mut tri_count) = (vec![0.0; nb], vec![0.0; nb], vec![0.0; nb]);
    for (i, p) in pts.iter().enumerate() {
        if let Some(b) = block(p) {
            deg_sum[b] += degree[i] as f64;
            count[b] += 1.0;
        }
    }
    for tri in t.triangles() {
        let c = simplex::triangle_centroid(&pts[tri[0]], &pts[tri[1]], &pts[tri[2]]);
        if let Some(b) = block(&c) {
            tri_count[b] += 1.0;
        }
    }
    assert_constant("2D mean vertex degree", block_stats(&deg_sum, &count), 6.0);
    assert_constant(
        "2D triangles per point",
        block_stats(&tri_count, &count),
        2.0,
    );
}

#[test]
fn poisson_delaunay_3d_constants() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let n = Poisson::new(100_000.0).unwrap().sample(&mut rng) as usize;
    let pts: Vec<Point3> = (0..n)
        .map(|_| Point3::new(rng.random(), rng.random(), rng.random()))
        .collect();
    let t = Tetrahedralization::new(&pts).unwrap();
    let (margin, blocks) = (0.08, 3usize);
    let block = |p: &Point3| -> Option<usize> {
        let s = 1.0 - 2.0 * margin;
        let (u, v, w) = ((p.x - margin) / s, (p.y - margin) / s, (p.z - margin) / s);
        let inside = [u, v, w].iter().all(|c| (0.0..1.0).contains(c));
        let q = |c: f64| (c * blocks as f64) as usize;
        inside.then(|| (q(u) * blocks + q(v)) * blocks + q(w))
    };
    let mut degree = vec![0usize; n];
    for (a, b) in t.edges() {
        degree[a] += 1;
        degree[b] += 1;
    }
    let nb = blocks.pow(3);
    let (mut deg_sum, mut count, mut tet_count) = (vec![0.0; nb], vec![0.0; nb], vec![0.0; nb]);
    for (i, p) in pts.iter().enumerate() {
        if let Some(b) = block(p) {
            deg_sum[b] += degree[i] as f64;
            count[b] += 1.0;
        }
    }
    for c in t.tetrahedra() {
        let g = simplex::tetrahedron_centroid(&pts[c[0]], &pts[c[1]], &pts[c[2]], &pts[c[3]]);
        if let Some(b) = block(&g) {
            tet_count[b] += 1.0;
        }
    }
    let pi2 = std::f64::consts::PI.powi(2);
    assert_constant(
        "3D tetrahedra per point",
        block_stats(&tet_count, &count),
        24.0 * pi2 / 35.0,
    );
    assert_constant(
        "3D mean vertex degree",
        block_stats(&deg_sum, &count),
        2.0 + 48.0 * pi2 / 35.0,
    );
}
