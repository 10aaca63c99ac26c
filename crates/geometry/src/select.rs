//! CoMP neighbour selection in O(n): k nearest by horizontal or 3D distance, k largest by a
//! weight. Ties are broken by index (smaller first), so results are deterministic; the
//! selected indices are returned in order (nearest / largest first).

use crate::{Error, Point2, Point3, Result};
use std::cmp::Ordering;

fn check_k(k: usize, n: usize) -> Result<()> {
    if k == 0 {
        return Err(Error::ZeroK);
    }
    if n < k {
        return Err(Error::NotEnoughCandidates { k, available: n });
    }
    Ok(())
}

/// The `k` indices with the smallest `key` (finite), ascending, ties by index.
/// `select_nth_unstable_by` partitions in O(n); only the k winners are then sorted.
fn k_smallest_by_key(keys: &[f64], k: usize, what: &'static str) -> Result<Vec<usize>> {
    check_k(k, keys.len())?;
    if let Some((i, &v)) = keys.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(Error::NotFinite {
            what,
            index: i,
            value: v,
        });
    }
    let cmp = |a: &usize, b: &usize| -> Ordering { keys[*a].total_cmp(&keys[*b]).then(a.cmp(b)) };
    let mut idx: Vec<usize> = (0..keys.len()).collect();
    if k < idx.len() {
        idx.select_nth_unstable_by(k - 1, cmp);
        idx.truncate(k);
    }
    idx.sort_unstable_by(cmp);
    Ok(idx)
}

/// The `k` UAVs nearest to `user` by horizontal distance (metres), nearest first — the
/// paper's CoMP set `Φ0` (Section II).
///
/// # Errors
/// `k = 0`, fewer than `k` points, or a non-finite coordinate.
///
/// ```
/// use uavcomp_geometry::{select, Point2, Point3};
/// let uavs = [Point3::new(5.0, 0.0, 100.0), Point3::new(1.0, 0.0, 300.0), Point3::new(3.0, 0.0, 50.0)];
/// assert_eq!(select::k_nearest_horizontal(&uavs, Point2::origin(), 2).unwrap(), vec![1, 2]);
/// ```
pub fn k_nearest_horizontal(points: &[Point3], user: Point2, k: usize) -> Result<Vec<usize>> {
    let keys: Vec<f64> = points
        .iter()
        .map(|p| (p.x - user.x).powi(2) + (p.y - user.y).powi(2))
        .collect();
    k_smallest_by_key(&keys, k, "point coordinate")
}

/// The `k` points nearest to `user` in 3D distance (metres), nearest first.
///
/// # Errors
/// `k = 0`, fewer than `k` points, or a non-finite coordinate.
pub fn k_nearest_3d(points: &[Point3], user: Point3, k: usize) -> Result<Vec<usize>> {
    let keys: Vec<f64> = points.iter().map(|p| (p - user).norm_squared()).collect();
    k_smallest_by_key(&keys, k, "point coordinate")
}

/// The `k` 2D points nearest to `user` (metres), nearest first.
///
/// # Errors
/// `k = 0`, fewer than `k` points, or a non-finite coordinate.
pub fn k_nearest_2d(points: &[Point2], user: Point2, k: usize) -> Result<Vec<usize>> {
    let keys: Vec<f64> = points.iter().map(|p| (p - user).norm_squared()).collect();
    k_smallest_by_key(&keys, k, "point coordinate")
}

/// The indices of the `k` largest `weights` (e.g. instantaneous received powers, W), largest
/// first, ties by index.
///
/// # Errors
/// `k = 0`, fewer than `k` weights, or a non-finite weight.
pub fn k_largest(weights: &[f64], k: usize) -> Result<Vec<usize>> {
    let neg: Vec<f64> = weights.iter().map(|w| -w).collect();
    k_smallest_by_key(&neg, k, "weight")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ties_and_errors() {
        let w = [1.0, 3.0, 3.0, 2.0, 0.5];
        assert_eq!(k_largest(&w, 3).unwrap(), vec![1, 2, 3]);
        assert_eq!(k_largest(&w, 5).unwrap(), vec![1, 2, 3, 0, 4]);
        assert_eq!(
            k_largest(&w, 6),
            Err(Error::NotEnoughCandidates { k: 6, available: 5 })
        );
        assert_eq!(k_largest(&w, 0), Err(Error::ZeroK));
        assert!(matches!(
            k_largest(&[1.0, f64::NAN], 1),
            Err(Error::NotFinite { index: 1, .. })
        ));
        let pts = [
            Point3::new(1.0, 0.0, 9.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(0.5, 0.0, 0.0),
        ];
        assert_eq!(
            k_nearest_horizontal(&pts, Point2::origin(), 3).unwrap(),
            vec![2, 0, 1]
        );
        assert_eq!(k_nearest_3d(&pts, Point3::origin(), 2).unwrap(), vec![2, 1]);
    }
}
