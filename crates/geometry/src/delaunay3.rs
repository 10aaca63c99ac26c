//! 3D Delaunay tetrahedralization: incremental Bowyer–Watson over exact predicates.
//!
//! Design (no pure-Rust crate does this well, so it is ours):
//! * **Exact predicates** (`robust`: Shewchuk's adaptive orient3d/insphere) decide every
//!   topological question, so round-off never corrupts the mesh. They run on a copy rescaled
//!   by a power of two (exact) into the unit box, where they cannot under- or overflow; input
//!   whose bits span more than 180 binary orders falls back to big-integer predicates on the
//!   original coordinates. The result is the exact Delaunay tetrahedralization of the input at
//!   any scale of the double range (2^−1074 … 2^1023), never a wrong `Ok`.
//! * **Symbolic perturbation** (Devillers–Teillaud, as in CGAL) breaks every in-sphere tie, so
//!   cospherical input (a cubic lattice) yields a valid Delaunay tetrahedralization with no flat
//!   cells, and the result is a deterministic function of the input.
//! * **An infinite vertex** closes the hull with "ghost" cells instead of a finite super-simplex,
//!   so the hull is exact even when many hull points are coplanar.
//! * **Morton (Z-order) insertion** with a remembering visibility walk gives spatial locality:
//!   expected O(1) walk and cavity per point on random input.
//!
//! Degenerate input: exact duplicates are merged (first occurrence kept, the rest listed in
//! [`Tetrahedralization::duplicates`]); fewer than 4 distinct points, or all points coplanar,
//! is an [`Error`].

use crate::delaunay2::dedup_indices;
use crate::predicates::{Kernel, Scaling, in_sphere_perturbed, scale_by_power_of_two};
use crate::simplex::tetrahedron_volume;
use crate::{Error, Point3, Result};

const INF: u32 = u32::MAX;

/// A 3D Delaunay tetrahedralization (coordinates in metres).
#[derive(Clone, Debug)]
pub struct Tetrahedralization {
    points: Vec<Point3>,
    tets: Vec<[usize; 4]>,
    neighbors: Vec<[Option<usize>; 4]>,
    hull_faces: Vec<[usize; 3]>,
    duplicates: Vec<(usize, usize)>,
    scaling: Scaling,
}

struct Builder<'a> {
    /// The points the predicates see: exactly rescaled copies (`Kernel::Float`) or the
    /// originals (`Kernel::Exact`).
    pts: &'a [Point3],
    kernel: Kernel,
    verts: Vec<[u32; 4]>,
    nbrs: Vec<[u32; 4]>,
    alive: Vec<bool>,
    free: Vec<u32>,
    mark: Vec<u64>,
    stamp: u64,
    last: u32,
    walk_state: u64,
    stack: Vec<u32>,
    cavity: Vec<u32>,
    links: Vec<(u64, u32, u8)>,
}

fn morton_key(p: &Point3, lo: &Point3, scale: [f64; 3]) -> u64 {
    fn spread(v: u64) -> u64 {
        // Spread the low 21 bits so that there are two zero bits between consecutive ones.
        let mut x = v & 0x1f_ffff;
        x = (x | x << 32) & 0x1f_0000_0000_ffff;
        x = (x | x << 16) & 0x1f_0000_ff00_00ff;
        x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
        x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
        x = (x | x << 2) & 0x1249_2492_4924_9249;
        x
    }
    let q = |v: f64, l: f64, s: f64| ((v - l) * s).clamp(0.0, 2_097_151.0) as u64;
    spread(q(p.x, lo.x, scale[0]))
        | spread(q(p.y, lo.y, scale[1])) << 1
        | spread(q(p.z, lo.z, scale[2])) << 2
}

impl<'a> Builder<'a> {
    fn pt(&self, v: u32) -> &'a Point3 {
        &self.pts[v as usize]
    }

    fn new_tet(&mut self, v: [u32; 4]) -> u32 {
        if let Some(t) = self.free.pop() {
            self.verts[t as usize] = v;
            self.nbrs[t as usize] = [INF; 4];
            self.alive[t as usize] = true;
            t
        } else {
            self.verts.push(v);
            self.nbrs.push([INF; 4]);
            self.alive.push(true);
            self.mark.push(0);
            (self.verts.len() - 1) as u32
        }
    }

    /// Does point `p` conflict with (lie inside the perturbed circumsphere of) cell `t`?
    fn conflict(&self, t: u32, p: &Point3) -> bool {
        let v = self.verts[t as usize];
        if let Some(j) = v.iter().position(|&x| x == INF) {
            // Ghost cell: its "circumsphere" is the open half-space beyond the hull face, plus
            // the face's circumdisk when p is exactly coplanar. That disk is the trace on the
            // plane of the circumsphere of the finite cell behind the face, so the coplanar case
            // is decided by that cell's (perturbed) in-sphere test: exact, and consistent with it.
            let q: [&Point3; 4] = std::array::from_fn(|k| if k == j { p } else { self.pt(v[k]) });
            let o = self.kernel.orient3d(q[0], q[1], q[2], q[3]);
            if o != 0.0 {
                return o > 0.0;
            }
            let inner = self.verts[self.nbrs[t as usize][j] as usize];
            in_sphere_perturbed(self.kernel, inner.map(|x| self.pt(x)), p)
        } else {
            in_sphere_perturbed(
                self.kernel,
                [self.pt(v[0]), self.pt(v[1]), self.pt(v[2]), self.pt(v[3])],
                p,
            )
        }
    }

    fn is_ghost(&self, t: u32) -> bool {
        self.verts[t as usize].contains(&INF)
    }

    /// Visibility walk from the last created cell to a cell in conflict with `p`.
    fn locate(&mut self, p: &Point3) -> u32 {
        let mut t = self.last;
        if self.is_ghost(t) {
            let j = self.verts[t as usize]
                .iter()
                .position(|&x| x == INF)
                .unwrap();
            t = self.nbrs[t as usize][j];
        }
        loop {
            // xorshift: a deterministic random face order prevents cycling in the walk.
            self.walk_state ^= self.walk_state << 13;
            self.walk_state ^= self.walk_state >> 7;
            self.walk_state ^= self.walk_state << 17;
            let start = (self.walk_state % 4) as usize;
            let v = self.verts[t as usize];
            let mut next = None;
            for k in 0..4 {
                let i = (start + k) % 4;
                let q: [&Point3; 4] =
                    std::array::from_fn(|m| if m == i { p } else { self.pt(v[m]) });
                if self.kernel.orient3d(q[0], q[1], q[2], q[3]) < 0.0 {
                    next = Some(self.nbrs[t as usize][i]);
                    break;
                }
            }
            match next {
                None => return t,
                Some(n) if self.is_ghost(n) => return n,
                Some(n) => t = n,
            }
        }
    }

    fn insert(&mut self, pi: u32) {
        let p = self.pt(pi);
        let seed = self.locate(p);
        self.stamp += 1;
        let in_cav = 2 * self.stamp;
        let tested_out = in_cav + 1;
        self.cavity.clear();
        self.stack.clear();
        self.stack.push(seed);
        self.mark[seed as usize] = in_cav;
        while let Some(t) = self.stack.pop() {
            self.cavity.push(t);
            for i in 0..4 {
                let n = self.nbrs[t as usize][i];
                let m = self.mark[n as usize];
                if m == in_cav || m == tested_out {
                    continue;
                }
                if self.conflict(n, p) {
                    self.mark[n as usize] = in_cav;
                    self.stack.push(n);
                } else {
                    self.mark[n as usize] = tested_out;
                }
            }
        }
        // Star the cavity boundary from p.
        self.links.clear();
        let cavity = std::mem::take(&mut self.cavity);
        let mut newest = INF;
        for &t in &cavity {
            for i in 0..4 {
                let n = self.nbrs[t as usize][i];
                if self.mark[n as usize] == in_cav {
                    continue;
                }
                let mut v = self.verts[t as usize];
                v[i] = pi;
                let nt = self.new_tet(v);
                self.nbrs[nt as usize][i] = n;
                let back = self.nbrs[n as usize].iter().position(|&x| x == t).unwrap();
                self.nbrs[n as usize][back] = nt;
                for j in 0..4 {
                    if j == i {
                        continue;
                    }
                    let (a, b) = {
                        let mut e = (0..4).filter(|&k| k != i && k != j).map(|k| v[k]);
                        (e.next().unwrap(), e.next().unwrap())
                    };
                    let key = (u64::from(a.min(b)) << 32) | u64::from(a.max(b));
                    self.links.push((key, nt, j as u8));
                }
                if newest == INF || !v.contains(&INF) {
                    newest = nt;
                }
            }
        }
        self.links.sort_unstable_by_key(|l| l.0);
        for pair in self.links.chunks_exact(2) {
            let ((k1, t1, j1), (k2, t2, j2)) = (pair[0], pair[1]);
            debug_assert_eq!(k1, k2);
            self.nbrs[t1 as usize][j1 as usize] = t2;
            self.nbrs[t2 as usize][j2 as usize] = t1;
        }
        for &t in &cavity {
            self.alive[t as usize] = false;
            self.free.push(t);
        }
        self.cavity = cavity;
        self.last = newest;
    }
}

fn collinear(kernel: Kernel, a: &Point3, b: &Point3, c: &Point3) -> bool {
    use crate::Point2;
    let xy = |p: &Point3| Point2::new(p.x, p.y);
    let yz = |p: &Point3| Point2::new(p.y, p.z);
    let zx = |p: &Point3| Point2::new(p.z, p.x);
    kernel.orient2d(&xy(a), &xy(b), &xy(c)) == 0.0
        && kernel.orient2d(&yz(a), &yz(b), &yz(c)) == 0.0
        && kernel.orient2d(&zx(a), &zx(b), &zx(c)) == 0.0
}

fn scaled3(s: Scaling, p: &Point3) -> Point3 {
    Point3::new(s.apply(p.x), s.apply(p.y), s.apply(p.z))
}

/// The indices `keep` in Morton (Z) order of their (rescaled, |coordinate| < 1) positions.
fn morton_order(scaled: &[Point3], keep: &[usize]) -> Vec<u32> {
    let mut lo = scaled[keep[0]];
    let mut hi = lo;
    for &i in keep {
        let p = &scaled[i];
        lo = Point3::new(lo.x.min(p.x), lo.y.min(p.y), lo.z.min(p.z));
        hi = Point3::new(hi.x.max(p.x), hi.y.max(p.y), hi.z.max(p.z));
    }
    let s = |a: f64, b: f64| if b > a { 2_097_151.0 / (b - a) } else { 0.0 };
    let scale = [s(lo.x, hi.x), s(lo.y, hi.y), s(lo.z, hi.z)];
    let mut order: Vec<(u64, u32)> = keep
        .iter()
        .map(|&i| (morton_key(&scaled[i], &lo, scale), i as u32))
        .collect();
    order.sort_unstable();
    order.into_iter().map(|(_, i)| i).collect()
}

impl Tetrahedralization {
    /// Tetrahedralizes `points` (metres, any finite coordinates).
    ///
    /// Expected O(n log n) (the sort) plus O(n) insertion work on random input; about a
    /// thousand times more when the big-integer fallback is needed (bits spanning more than 180
    /// binary orders of magnitude, e.g. 1 m beside 1e-60 m).
    ///
    /// # Errors
    /// [`Error::NotFinite`] for a NaN/infinite coordinate, [`Error::TooFewPoints`] for fewer
    /// than 4 distinct points, [`Error::Degenerate`] if all points are coplanar.
    ///
    /// ```
    /// use uavcomp_geometry::{Point3, Tetrahedralization};
    /// let cube: Vec<Point3> = (0..8)
    ///     .map(|i| Point3::new(f64::from(i & 1), f64::from((i >> 1) & 1), f64::from(i >> 2)))
    ///     .collect();
    /// let t = Tetrahedralization::new(&cube).unwrap();
    /// assert!((t.volume() - 1.0).abs() < 1e-12); // the cells tile the unit cube
    /// ```
    pub fn new(points: &[Point3]) -> Result<Self> {
        if points.len() >= INF as usize {
            return Err(Error::TooFewPoints {
                dimension: 3,
                needed: 4,
                got: 0,
            });
        }
        for (i, p) in points.iter().enumerate() {
            for v in [p.x, p.y, p.z] {
                if !v.is_finite() {
                    return Err(Error::NotFinite {
                        what: "point coordinate",
                        index: i,
                        value: v,
                    });
                }
            }
        }
        let (keep, duplicates) = dedup_indices(points, |p| {
            (
                (p.x + 0.0).to_bits(),
                (p.y + 0.0).to_bits(),
                (p.z + 0.0).to_bits(),
            )
        });
        if keep.len() < 4 {
            return Err(Error::TooFewPoints {
                dimension: 3,
                needed: 4,
                got: keep.len(),
            });
        }
        // Rescale by a power of two (exact) into the unit box where the floating-point
        // predicates are exact; if the input's bits span too many binary orders for that, the
        // big-integer predicates decide on the original coordinates (see `Scaling`).
        let scaling = Scaling::of(points.iter().flat_map(|p| [p.x, p.y, p.z]));
        let kernel = Kernel::for_scaling(scaling);
        let scaled: Vec<Point3> = points.iter().map(|p| scaled3(scaling, p)).collect();
        let work: &[Point3] = match kernel {
            Kernel::Float => &scaled,
            Kernel::Exact => points,
        };
        let order = morton_order(&scaled, &keep);

        // First non-degenerate simplex along the order.
        let p = |i: u32| &work[i as usize];
        let i0 = order[0];
        let i1 = order[1];
        let Some(k2) = (2..order.len()).find(|&k| !collinear(kernel, p(i0), p(i1), p(order[k])))
        else {
            return Err(Error::Degenerate {
                dimension: 3,
                shape: "collinear",
                count: keep.len(),
            });
        };
        let i2 = order[k2];
        let Some(k3) = (k2 + 1..order.len())
            .find(|&k| kernel.orient3d(p(i0), p(i1), p(i2), p(order[k])) != 0.0)
        else {
            return Err(Error::Degenerate {
                dimension: 3,
                shape: "coplanar",
                count: keep.len(),
            });
        };
        let i3 = order[k3];
        let first = if kernel.orient3d(p(i0), p(i1), p(i2), p(i3)) > 0.0 {
            [i0, i1, i2, i3]
        } else {
            [i1, i0, i2, i3]
        };

        let mut b = Builder {
            pts: work,
            kernel,
            verts: Vec::with_capacity(8 * keep.len()),
            nbrs: Vec::with_capacity(8 * keep.len()),
            alive: Vec::with_capacity(8 * keep.len()),
            free: Vec::new(),
            mark: Vec::with_capacity(8 * keep.len()),
            stamp: 0,
            last: 0,
            walk_state: 0x9e37_79b9_7f4a_7c15,
            stack: Vec::new(),
            cavity: Vec::new(),
            links: Vec::new(),
        };
        let t0 = b.new_tet(first);
        // Ghost cell opposite vertex i: replace it by INF and swap two others to keep the
        // orientation convention (INF on the outer side of the face).
        let mut ghosts = [0u32; 4];
        for (i, g) in ghosts.iter_mut().enumerate() {
            let mut v = first;
            v[i] = INF;
            let (x, y) = match i {
                0 => (1, 2),
                1 => (0, 2),
                _ => (0, 1),
            };
            v.swap(x, y);
            *g = b.new_tet(v);
            b.nbrs[t0 as usize][i] = *g;
        }
        // Link ghosts to t0 and to each other by shared faces.
        let cells: Vec<u32> = std::iter::once(t0).chain(ghosts).collect();
        for &a in &cells {
            for &c in &cells {
                if a == c {
                    continue;
                }
                for i in 0..4 {
                    let mut fa: Vec<u32> = (0..4)
                        .filter(|&k| k != i)
                        .map(|k| b.verts[a as usize][k])
                        .collect();
                    fa.sort_unstable();
                    for j in 0..4 {
                        let mut fc: Vec<u32> = (0..4)
                            .filter(|&k| k != j)
                            .map(|k| b.verts[c as usize][k])
                            .collect();
                        fc.sort_unstable();
                        if fa == fc {
                            b.nbrs[a as usize][i] = c;
                        }
                    }
                }
            }
        }
        b.last = t0;
        let skip = [i0, i1, i2, i3];
        for &i in &order {
            if !skip.contains(&i) {
                b.insert(i);
            }
        }

        // Compact: finite cells, neighbours, hull faces.
        let mut new_index = vec![usize::MAX; b.verts.len()];
        let mut tets = Vec::new();
        for t in 0..b.verts.len() {
            if b.alive[t] && !b.verts[t].contains(&INF) {
                new_index[t] = tets.len();
                tets.push(b.verts[t].map(|v| v as usize));
            }
        }
        let mut neighbors = Vec::with_capacity(tets.len());
        let mut hull_faces = Vec::new();
        for t in 0..b.verts.len() {
            if new_index[t] == usize::MAX {
                continue;
            }
            neighbors.push(b.nbrs[t].map(|n| {
                let k = new_index[n as usize];
                (k != usize::MAX).then_some(k)
            }));
        }
        for t in 0..b.verts.len() {
            if b.alive[t]
                && let Some(j) = b.verts[t].iter().position(|&x| x == INF)
            {
                {
                    // Outward orientation: the face as seen with INF "outside".
                    let v = b.verts[t];
                    let f: Vec<usize> = (0..4).filter(|&k| k != j).map(|k| v[k] as usize).collect();
                    // (f0,f1,f2,INF) positive ⇔ INF beyond the face; fix parity by position of INF.
                    hull_faces.push(if j % 2 == 1 {
                        [f[0], f[1], f[2]]
                    } else {
                        [f[1], f[0], f[2]]
                    });
                }
            }
        }
        Ok(Self {
            points: points.to_vec(),
            tets,
            neighbors,
            hull_faces,
            duplicates,
            scaling,
        })
    }

    /// The input points (metres), including merged duplicates.
    pub fn points(&self) -> &[Point3] {
        &self.points
    }

    /// Tetrahedra as positively oriented index quadruples into [`Self::points`]
    /// (`(b−a)·((c−a)×(d−a)) > 0`).
    pub fn tetrahedra(&self) -> &[[usize; 4]] {
        &self.tets
    }

    /// `neighbors()[t][i]` is the cell across the face opposite vertex `i`, `None` on the hull.
    pub fn neighbors(&self) -> &[[Option<usize>; 4]] {
        &self.neighbors
    }

    /// Convex-hull faces, each ordered so that its normal `(b−a)×(c−a)` points outward.
    pub fn hull_faces(&self) -> &[[usize; 3]] {
        &self.hull_faces
    }

    /// Merged exact duplicates as `(duplicate index, index of the kept point)`.
    pub fn duplicates(&self) -> &[(usize, usize)] {
        &self.duplicates
    }

    /// Number of distinct vertices.
    pub fn num_vertices(&self) -> usize {
        self.points.len() - self.duplicates.len()
    }

    /// Total volume of the cells (m³): the volume of the convex hull.
    ///
    /// Summed over the exactly rescaled cells (|coordinate| < 1) and scaled back by 2^{−3s}, so
    /// it is accurate (relative ~1e-15 per cell) at any scale whose volume is a normal double;
    /// beyond the double range it is +∞ (overflow) or 0 (underflow), never NaN.
    pub fn volume(&self) -> f64 {
        let v: f64 = self
            .tets
            .iter()
            .map(|t| {
                let p = t.map(|i| scaled3(self.scaling, &self.points[i]));
                tetrahedron_volume(&p[0], &p[1], &p[2], &p[3])
            })
            .sum();
        scale_by_power_of_two(v, -3 * self.scaling.shift)
    }

    /// Undirected edges `(i, j)`, `i < j`, sorted.
    pub fn edges(&self) -> Vec<(usize, usize)> {
        let mut e = Vec::with_capacity(self.tets.len() * 6);
        for t in &self.tets {
            for a in 0..4 {
                for b in a + 1..4 {
                    e.push((t[a].min(t[b]), t[a].max(t[b])));
                }
            }
        }
        e.sort_unstable();
        e.dedup();
        e
    }

    /// Exact check: is point `q` (m, any finite coordinates) strictly inside the circumsphere
    /// of cell `t`? Floating-point predicates on the rescaled coordinates where they are exact,
    /// big-integer ones otherwise.
    pub fn strictly_in_circumsphere(&self, t: usize, q: &Point3) -> bool {
        let v = self.tets[t].map(|i| &self.points[i]);
        let s = self.scaling;
        if let (Some(x), Some(y), Some(z)) = (s.query(q.x), s.query(q.y), s.query(q.z)) {
            let w = v.map(|p| scaled3(s, p));
            crate::predicates::insphere(&w[0], &w[1], &w[2], &w[3], &Point3::new(x, y, z)) > 0.0
        } else {
            crate::exact::insphere(v[0], v[1], v[2], v[3], q) > 0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lattice(n: usize) -> Vec<Point3> {
        let mut v = Vec::new();
        for i in 0..n {
            for j in 0..n {
                for k in 0..n {
                    v.push(Point3::new(i as f64, j as f64, k as f64));
                }
            }
        }
        v
    }

    #[test]
    fn orientation_and_insphere_conventions() {
        let o = Point3::origin();
        let (x, y, z) = (
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(0.0, 0.0, 1.0),
        );
        assert!(crate::predicates::orient3d(&o, &x, &y, &z) > 0.0);
        assert!(crate::predicates::insphere(&o, &x, &y, &z, &Point3::new(0.2, 0.2, 0.2)) > 0.0);
        assert!(crate::predicates::insphere(&o, &x, &y, &z, &Point3::new(2.0, 2.0, 2.0)) < 0.0);
    }

    #[test]
    fn cubic_lattice_is_tiled_without_flat_cells() {
        let pts = lattice(5);
        let t = Tetrahedralization::new(&pts).unwrap();
        assert!((t.volume() - 64.0).abs() < 1e-9);
        for c in t.tetrahedra() {
            let v = c.map(|i| &pts[i]);
            assert!(crate::predicates::orient3d(v[0], v[1], v[2], v[3]) > 0.0);
        }
        for (ti, _) in t.tetrahedra().iter().enumerate() {
            for q in &pts {
                assert!(!t.strictly_in_circumsphere(ti, q));
            }
        }
        // Hull of the 4×4×4 cube: area 6·16 = 96 from outward faces.
        let area: f64 = t
            .hull_faces()
            .iter()
            .map(|f| ((pts[f[1]] - pts[f[0]]).cross(&(pts[f[2]] - pts[f[0]]))).norm() / 2.0)
            .sum();
        assert!((area - 96.0).abs() < 1e-9);
        // Outward: divergence theorem gives the volume back.
        let vol: f64 = t
            .hull_faces()
            .iter()
            .map(|f| {
                pts[f[0]]
                    .coords
                    .dot(&(pts[f[1]] - pts[f[0]]).cross(&(pts[f[2]] - pts[f[0]])))
                    / 6.0
            })
            .sum();
        assert!((vol - 64.0).abs() < 1e-9);
    }

    #[test]
    fn degenerate_inputs() {
        let plane: Vec<Point3> = (0..20)
            .map(|i| Point3::new(f64::from(i % 5), f64::from(i / 5), 3.0))
            .collect();
        assert!(matches!(
            Tetrahedralization::new(&plane),
            Err(Error::Degenerate {
                shape: "coplanar",
                ..
            })
        ));
        let line: Vec<Point3> = (0..6)
            .map(|i| Point3::new(f64::from(i), 0.0, 0.0))
            .collect();
        assert!(matches!(
            Tetrahedralization::new(&line),
            Err(Error::Degenerate {
                shape: "collinear",
                ..
            })
        ));
        let few = [
            Point3::origin(),
            Point3::new(1.0, 0.0, 0.0),
            Point3::origin(),
        ];
        assert!(matches!(
            Tetrahedralization::new(&few),
            Err(Error::TooFewPoints { got: 2, .. })
        ));
        let mut dup = lattice(3);
        dup.push(Point3::new(1.0, 1.0, 1.0));
        dup.push(Point3::new(-0.0, 0.0, 0.0));
        let t = Tetrahedralization::new(&dup).unwrap();
        assert_eq!(t.duplicates(), &[(27, 13), (28, 0)]);
        assert_eq!(t.num_vertices(), 27);
        assert!((t.volume() - 8.0).abs() < 1e-12);
        let bad = [Point3::new(f64::INFINITY, 0.0, 0.0)];
        assert!(matches!(
            Tetrahedralization::new(&bad),
            Err(Error::NotFinite { .. })
        ));
    }
}
