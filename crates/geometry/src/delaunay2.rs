//! 2D Delaunay triangulation of UAV projections, built on `spade`.

use crate::predicates::{Kernel, Scaling, incircle, orient2d, scale_by_power_of_two};
use crate::{Error, Point2, Result};
use spade::handles::FixedFaceHandle;
use spade::{DelaunayTriangulation, HasPosition, PositionInTriangulation, Triangulation};

#[derive(Clone, Copy, Debug)]
struct Vertex {
    position: spade::Point2<f64>,
    index: usize,
}

impl HasPosition for Vertex {
    type Scalar = f64;
    fn position(&self) -> spade::Point2<f64> {
        self.position
    }
}

/// Where a query point lies relative to a [`Triangulation2`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Containing {
    /// The point lies in (the closure of) this triangle. A point on a shared edge or vertex is
    /// attributed to the adjacent triangle of smallest index, so the answer is deterministic.
    Triangle(usize),
    /// The point lies outside the convex hull of the input: no triangle contains it.
    OutsideConvexHull,
}

/// A 2D Delaunay triangulation (coordinates in metres).
///
/// Triangles are index triples into the *input* slice, counter-clockwise. Exact duplicates in
/// the input are merged: the first occurrence is the vertex, later ones are listed in
/// [`Triangulation2::duplicates`] and appear in no triangle.
pub struct Triangulation2 {
    points: Vec<Point2>,
    triangles: Vec<[usize; 3]>,
    neighbors: Vec<[Option<usize>; 3]>,
    duplicates: Vec<(usize, usize)>,
    inner: DelaunayTriangulation<Vertex>,
    face_to_triangle: Vec<usize>,
    /// The exact power-of-two rescaling spade sees (largest |coordinate| in [½, 1)).
    scaling: Scaling,
}

/// Smallest non-zero |coordinate| spade accepts (`spade::MIN_ALLOWED_VALUE` = 2^−142); its
/// predicates are exact on [2^−142, 2^201].
const SPADE_MIN: f64 = 1.793_662_034_335_766e-43;

impl std::fmt::Debug for Triangulation2 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Triangulation2")
            .field("points", &self.points.len())
            .field("triangles", &self.triangles.len())
            .field("duplicates", &self.duplicates.len())
            .finish_non_exhaustive()
    }
}

/// Merges exact duplicates; returns (kept indices, (duplicate, original) pairs).
pub(crate) fn dedup_indices<P: Copy, K: Ord>(
    points: &[P],
    key: impl Fn(&P) -> K,
) -> (Vec<usize>, Vec<(usize, usize)>) {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&i, &j| key(&points[i]).cmp(&key(&points[j])).then(i.cmp(&j)));
    let mut keep = Vec::with_capacity(points.len());
    let mut dups = Vec::new();
    let mut last: Option<usize> = None;
    for &i in &order {
        match last {
            Some(l) if key(&points[l]) == key(&points[i]) => dups.push((i, l)),
            _ => {
                keep.push(i);
                last = Some(i);
            }
        }
    }
    keep.sort_unstable();
    dups.sort_unstable();
    (keep, dups)
}

fn bits2(p: &Point2) -> (u64, u64) {
    // +0.0 and -0.0 are the same point: normalise before taking the bits.
    ((p.x + 0.0).to_bits(), (p.y + 0.0).to_bits())
}

impl Triangulation2 {
    /// Triangulates `points` (metres).
    ///
    /// The set is first rescaled by a power of two (exact) so that its largest |coordinate|
    /// lies in [½, 1); every predicate is then exact and the triangulation is that of the input
    /// at any scale of the double range.
    ///
    /// # Errors
    /// [`Error::NotFinite`] for a NaN/infinite coordinate, [`Error::TooFewPoints`] for fewer than
    /// 3 distinct points, [`Error::Degenerate`] if all points are collinear,
    /// [`Error::CoordinateRange`] for a non-zero |coordinate| below 2^−142 times the largest.
    pub fn new(points: &[Point2]) -> Result<Self> {
        for (i, p) in points.iter().enumerate() {
            for v in [p.x, p.y] {
                if !v.is_finite() {
                    return Err(Error::NotFinite {
                        what: "point coordinate",
                        index: i,
                        value: v,
                    });
                }
            }
        }
        let (keep, duplicates) = dedup_indices(points, bits2);
        if keep.len() < 3 {
            return Err(Error::TooFewPoints {
                dimension: 2,
                needed: 3,
                got: keep.len(),
            });
        }
        let scaling = Scaling::of(points.iter().flat_map(|p| [p.x, p.y]));
        check_spade_range(points, scaling)?;
        let vertices: Vec<Vertex> = keep
            .iter()
            .map(|&i| Vertex {
                position: spade::Point2::new(
                    scaling.apply(points[i].x),
                    scaling.apply(points[i].y),
                ),
                index: i,
            })
            .collect();
        let inner = DelaunayTriangulation::<Vertex>::bulk_load(vertices)
            .map_err(|e| Error::Backend(format!("{e:?}")))?;
        if inner.num_inner_faces() == 0 {
            return Err(Error::Degenerate {
                dimension: 2,
                shape: "collinear",
                count: keep.len(),
            });
        }
        let mut triangles = Vec::with_capacity(inner.num_inner_faces());
        let mut face_to_triangle = vec![usize::MAX; inner.num_all_faces()];
        for face in inner.inner_faces() {
            let [a, b, c] = face.vertices();
            face_to_triangle[face.fix().index()] = triangles.len();
            triangles.push([a.data().index, b.data().index, c.data().index]);
        }
        // Neighbours straight from spade's DCEL: the edge opposite vertex i of a face is its
        // (i + 1)-th edge (vertices()[i] = adjacent_edges()[i].from()); across it lies the twin's
        // face.
        let mut neighbors = vec![[None; 3]; triangles.len()];
        for face in inner.inner_faces() {
            let t = face_to_triangle[face.fix().index()];
            let edges = face.adjacent_edges();
            for i in 0..3 {
                neighbors[t][i] = edges[(i + 1) % 3]
                    .rev()
                    .face()
                    .as_inner()
                    .map(|f| face_to_triangle[f.fix().index()]);
            }
        }
        Ok(Self {
            points: points.to_vec(),
            triangles,
            neighbors,
            duplicates,
            inner,
            face_to_triangle,
            scaling,
        })
    }

    /// The input points (metres), including merged duplicates.
    pub fn points(&self) -> &[Point2] {
        &self.points
    }

    /// Triangles as counter-clockwise index triples into [`Self::points`].
    pub fn triangles(&self) -> &[[usize; 3]] {
        &self.triangles
    }

    /// `neighbors()[t][i]` is the triangle across the edge opposite vertex `i` of triangle `t`,
    /// `None` on the convex hull.
    pub fn neighbors(&self) -> &[[Option<usize>; 3]] {
        &self.neighbors
    }

    /// Merged exact duplicates as `(duplicate index, index of the kept point)`.
    pub fn duplicates(&self) -> &[(usize, usize)] {
        &self.duplicates
    }

    /// Number of distinct vertices.
    pub fn num_vertices(&self) -> usize {
        self.points.len() - self.duplicates.len()
    }

    /// Undirected edges `(i, j)` with `i < j`, sorted.
    pub fn edges(&self) -> Vec<(usize, usize)> {
        let mut e: Vec<(usize, usize)> = self
            .triangles
            .iter()
            .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
            .map(|(a, b)| (a.min(b), a.max(b)))
            .collect();
        e.sort_unstable();
        e.dedup();
        e
    }

    /// The triangle containing `q` (the user's cell in the paper's Fig. 2), decided with exact
    /// predicates at any scale. A non-finite `q` is outside.
    pub fn containing(&self, q: Point2) -> Containing {
        if !(q.x.is_finite() && q.y.is_finite()) {
            return Containing::OutsideConvexHull;
        }
        let s = self.scaling;
        let (x, y) = (s.apply(q.x), s.apply(q.y));
        // Every rescaled vertex has |coordinate| < 1: a query at 1 or beyond is outside.
        if x.abs() >= 1.0 || y.abs() >= 1.0 {
            return Containing::OutsideConvexHull;
        }
        let exact = |v: f64, orig: f64| {
            scale_by_power_of_two(v, -s.shift) == orig && (v == 0.0 || v.abs() >= SPADE_MIN)
        };
        if exact(x, q.x) && exact(y, q.y) {
            self.locate_scaled(spade::Point2::new(x, y))
        } else {
            self.containing_exact(&q)
        }
    }

    /// spade's exact walk on the rescaled triangulation, ties to the smallest triangle index.
    fn locate_scaled(&self, q: spade::Point2<f64>) -> Containing {
        let pos = self.inner.locate(q);
        let tri_of = |f: Option<FixedFaceHandle<spade::handles::InnerTag>>| {
            f.map(|f| self.face_to_triangle[f.index()])
        };
        match pos {
            PositionInTriangulation::OnFace(f) => {
                Containing::Triangle(self.face_to_triangle[f.index()])
            }
            PositionInTriangulation::OnEdge(e) => {
                let e = self.inner.directed_edge(e);
                let cands = [
                    tri_of(e.face().as_inner().map(|f| f.fix())),
                    tri_of(e.rev().face().as_inner().map(|f| f.fix())),
                ];
                cands
                    .into_iter()
                    .flatten()
                    .min()
                    .map_or(Containing::OutsideConvexHull, Containing::Triangle)
            }
            PositionInTriangulation::OnVertex(v) => self
                .inner
                .vertex(v)
                .out_edges()
                .filter_map(|e| tri_of(e.face().as_inner().map(|f| f.fix())))
                .min()
                .map_or(Containing::OutsideConvexHull, Containing::Triangle),
            PositionInTriangulation::OutsideOfConvexHull(_)
            | PositionInTriangulation::NoTriangulation => Containing::OutsideConvexHull,
        }
    }

    /// The smallest-index triangle whose closure holds `q`, by big-integer predicates on the
    /// original coordinates (for queries whose bits do not survive the rescaling; O(n)).
    fn containing_exact(&self, q: &Point2) -> Containing {
        self.triangles
            .iter()
            .position(|t| {
                (0..3).all(|i| {
                    let (a, b) = (&self.points[t[i]], &self.points[t[(i + 1) % 3]]);
                    crate::exact::orient2d(a, b, q) >= 0.0
                })
            })
            .map_or(Containing::OutsideConvexHull, Containing::Triangle)
    }

    /// Exact check of the empty-circumcircle property of triangle `t` against point `p` (m, any
    /// finite coordinates): `true` iff `p` is strictly inside the circumcircle.
    pub fn strictly_in_circumcircle(&self, t: usize, p: &Point2) -> bool {
        let [a, b, c] = self.triangles[t].map(|i| &self.points[i]);
        let s = self.scaling;
        if let (Some(x), Some(y)) = (s.query(p.x), s.query(p.y)) {
            let w = [a, b, c].map(|v| Point2::new(s.apply(v.x), s.apply(v.y)));
            let sign = orient2d(&w[0], &w[1], &w[2]).signum();
            incircle(&w[0], &w[1], &w[2], &Point2::new(x, y)) * sign > 0.0
        } else {
            let k = Kernel::Exact;
            k.incircle(a, b, c, p) * k.orient2d(a, b, c) > 0.0
        }
    }
}

/// Every non-zero rescaled coordinate must be at least spade's minimum 2^−142.
fn check_spade_range(points: &[Point2], s: Scaling) -> Result<()> {
    let largest = points
        .iter()
        .flat_map(|p| [p.x.abs(), p.y.abs()])
        .fold(0.0, f64::max);
    for (index, p) in points.iter().enumerate() {
        for value in [p.x, p.y] {
            let v = s.apply(value);
            if value != 0.0 && v.abs() < SPADE_MIN {
                return Err(Error::CoordinateRange {
                    index,
                    value,
                    largest,
                    ratio: value.abs() / largest,
                });
            }
        }
    }
    Ok(())
}

/// Neighbours across edges, from an edge → (triangle, opposite slot) map.
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_with_duplicate_and_centre() {
        let pts = [
            Point2::new(0.0, 0.0),
            Point2::new(1.0, 0.0),
            Point2::new(1.0, 1.0),
            Point2::new(0.0, 1.0),
            Point2::new(0.5, 0.4),
            Point2::new(1.0, 0.0),
        ];
        let t = Triangulation2::new(&pts).unwrap();
        assert_eq!(t.duplicates(), &[(5, 1)]);
        assert_eq!(t.triangles().len(), 4);
        for tri in t.triangles() {
            assert!(tri.contains(&4));
            let [a, b, c] = *tri;
            assert!(orient2d(&pts[a], &pts[b], &pts[c]) > 0.0);
        }
        assert!(matches!(
            t.containing(Point2::new(0.5, 0.1)),
            Containing::Triangle(_)
        ));
        assert_eq!(
            t.containing(Point2::new(2.0, 0.5)),
            Containing::OutsideConvexHull
        );
        // On a vertex and on an edge: deterministic smallest adjacent triangle.
        assert!(matches!(
            t.containing(Point2::new(0.5, 0.4)),
            Containing::Triangle(_)
        ));
        assert!(matches!(
            t.containing(Point2::new(0.5, 0.0)),
            Containing::Triangle(_)
        ));
        assert_eq!(
            t.containing(Point2::new(f64::NAN, 0.0)),
            Containing::OutsideConvexHull
        );
        let hull_edges = t
            .neighbors()
            .iter()
            .flatten()
            .filter(|n| n.is_none())
            .count();
        assert_eq!(hull_edges, 4);
    }

    #[test]
    fn degenerate_inputs_are_errors() {
        let line: Vec<Point2> = (0..10)
            .map(|i| Point2::new(f64::from(i), 2.0 * f64::from(i)))
            .collect();
        assert!(matches!(
            Triangulation2::new(&line),
            Err(Error::Degenerate { .. })
        ));
        let two = [
            Point2::new(0.0, 0.0),
            Point2::new(1.0, 1.0),
            Point2::new(0.0, 0.0),
        ];
        assert!(matches!(
            Triangulation2::new(&two),
            Err(Error::TooFewPoints { got: 2, .. })
        ));
        let nan = [
            Point2::new(0.0, 0.0),
            Point2::new(1.0, f64::NAN),
            Point2::new(0.0, 1.0),
        ];
        assert!(matches!(
            Triangulation2::new(&nan),
            Err(Error::NotFinite { index: 1, .. })
        ));
    }
}
