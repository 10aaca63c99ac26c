//! The followers' communication graph 𝒢: weighted adjacency A, in-degree D, Laplacian
//! L = D − A, pinning gains B = Diag{b_i} (Section III-A).

use crate::{Error, Result};
use nalgebra::DMatrix;

/// A validated weighted digraph of n followers with pinning gains.
///
/// Convention (the paper's): `a[i][j] > 0` means follower i receives information from j, so
/// row i of L = D − A acts on follower i.
#[derive(Clone, Debug, PartialEq)]
pub struct Graph {
    a: DMatrix<f64>,
    b: Vec<f64>,
}

impl Graph {
    /// Builds the graph from row-major adjacency `a` (n×n) and pinning gains `b` (n).
    ///
    /// # Errors
    /// Non-square or ragged `a`, negative/non-finite weights, non-zero diagonal, `b` of the wrong
    /// length or negative, a graph that is not strongly connected (Assumption 1), or no pinned
    /// follower (then L + B is singular).
    pub fn new(a: &[Vec<f64>], b: &[f64]) -> Result<Self> {
        let n = a.len();
        if n == 0 {
            return Err(Error::InvalidParameter {
                name: "number of followers",
                value: 0.0,
                valid: ">= 1",
            });
        }
        for (i, row) in a.iter().enumerate() {
            if row.len() != n {
                return Err(Error::InvalidParameter {
                    name: "adjacency row length",
                    value: row.len() as f64,
                    valid: "equal to the number of rows (square A)",
                });
            }
            for (j, &w) in row.iter().enumerate() {
                if !(w.is_finite() && w >= 0.0) {
                    return Err(Error::InvalidWeight { i, j, value: w });
                }
                if i == j && w != 0.0 {
                    return Err(Error::InvalidWeight { i, j, value: w });
                }
            }
        }
        if b.len() != n {
            return Err(Error::InvalidParameter {
                name: "pinning gain vector length",
                value: b.len() as f64,
                valid: "equal to the number of followers",
            });
        }
        for &bi in b {
            if !(bi.is_finite() && bi >= 0.0) {
                return Err(Error::InvalidParameter {
                    name: "pinning gain b_i",
                    value: bi,
                    valid: ">= 0 and finite",
                });
            }
        }
        let g = Self {
            a: DMatrix::from_fn(n, n, |i, j| a[i][j]),
            b: b.to_vec(),
        };
        if !g.is_strongly_connected() {
            return Err(Error::NotStronglyConnected { n });
        }
        if b.iter().all(|&x| x == 0.0) {
            return Err(Error::SingularLPlusB);
        }
        Ok(g)
    }

    /// The case study of Fig. 3: a chain 2 — 1 — 3 with a₁₂ = a₂₁ = 0.5, a₁₃ = a₃₁ = 1, and the
    /// leader pinning followers 1 and 3 (B = Diag{1, 0, 1}).
    pub fn case_study() -> Self {
        Self::new(
            &[
                vec![0.0, 0.5, 1.0],
                vec![0.5, 0.0, 0.0],
                vec![1.0, 0.0, 0.0],
            ],
            &[1.0, 0.0, 1.0],
        )
        .expect("valid case study")
    }

    /// Number of followers n.
    pub fn len(&self) -> usize {
        self.b.len()
    }

    /// Always false (a graph has at least one follower).
    pub fn is_empty(&self) -> bool {
        self.b.is_empty()
    }

    /// Adjacency A.
    pub fn adjacency(&self) -> &DMatrix<f64> {
        &self.a
    }

    /// Pinning gains b_i.
    pub fn pinning(&self) -> &[f64] {
        &self.b
    }

    /// In-degree matrix D = Diag{Σ_j a_ij}.
    pub fn in_degree(&self) -> DMatrix<f64> {
        DMatrix::from_diagonal(&nalgebra::DVector::from_fn(self.len(), |i, _| {
            self.a.row(i).sum()
        }))
    }

    /// Laplacian L = D − A.
    pub fn laplacian(&self) -> DMatrix<f64> {
        self.in_degree() - &self.a
    }

    /// L + B.
    pub fn laplacian_plus_pinning(&self) -> DMatrix<f64> {
        let mut m = self.laplacian();
        for i in 0..self.len() {
            m[(i, i)] += self.b[i];
        }
        m
    }

    /// Strong connectivity (Assumption 1): every follower reaches every other along edges,
    /// checked by a forward and a backward search from follower 0.
    pub fn is_strongly_connected(&self) -> bool {
        let n = self.len();
        let reach = |forward: bool| {
            let mut seen = vec![false; n];
            let mut stack = vec![0usize];
            seen[0] = true;
            while let Some(i) = stack.pop() {
                for j in 0..n {
                    let w = if forward {
                        self.a[(j, i)]
                    } else {
                        self.a[(i, j)]
                    };
                    if w > 0.0 && !seen[j] {
                        seen[j] = true;
                        stack.push(j);
                    }
                }
            }
            seen.into_iter().all(|s| s)
        };
        reach(true) && reach(false)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn case_study_matrices_are_the_papers() {
        let g = Graph::case_study();
        let d = g.in_degree();
        assert_eq!((d[(0, 0)], d[(1, 1)], d[(2, 2)]), (1.5, 0.5, 1.0));
        let l = g.laplacian();
        let expected =
            DMatrix::from_row_slice(3, 3, &[1.5, -0.5, -1.0, -0.5, 0.5, 0.0, -1.0, 0.0, 1.0]);
        assert_eq!(l, expected);
    }

    #[test]
    fn bad_graphs_are_typed_errors() {
        assert!(matches!(
            Graph::new(&[vec![0.0, 1.0]], &[1.0]),
            Err(Error::InvalidParameter { .. })
        ));
        assert!(matches!(
            Graph::new(&[vec![0.0, -1.0], vec![1.0, 0.0]], &[1.0, 0.0]),
            Err(Error::InvalidWeight { i: 0, j: 1, .. })
        ));
        assert!(matches!(
            Graph::new(&[vec![1.0, 1.0], vec![1.0, 0.0]], &[1.0, 0.0]),
            Err(Error::InvalidWeight { i: 0, j: 0, .. })
        ));
        // 0 → 1 only: not strongly connected.
        assert!(matches!(
            Graph::new(&[vec![0.0, 0.0], vec![1.0, 0.0]], &[1.0, 0.0]),
            Err(Error::NotStronglyConnected { .. })
        ));
        assert!(matches!(
            Graph::new(&[vec![0.0, 1.0], vec![1.0, 0.0]], &[0.0, 0.0]),
            Err(Error::SingularLPlusB)
        ));
        assert!(Graph::new(&[vec![0.0, 1.0], vec![1.0, 0.0]], &[1.0, f64::NAN]).is_err());
    }
}
