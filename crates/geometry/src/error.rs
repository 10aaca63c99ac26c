//! The geometry crate's error type.

/// Errors of the geometry crate; each message names the offending parameter and value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A coordinate or weight is NaN or infinite.
    #[error(
        "{what} #{index} is not finite ({value}); all coordinates and weights must be finite numbers"
    )]
    NotFinite {
        /// Which input (e.g. "point", "weight").
        what: &'static str,
        /// Index of the offending element.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// Fewer candidates than requested.
    #[error(
        "requested k = {k} neighbours but only {available} candidates exist (valid: 1 <= k <= {available})"
    )]
    NotEnoughCandidates {
        /// Requested count.
        k: usize,
        /// Available candidates.
        available: usize,
    },
    /// `k = 0` requested.
    #[error("k = 0 neighbours requested; k must be at least 1")]
    ZeroK,
    /// Too few distinct points for a triangulation of the requested dimension.
    #[error("{dimension}D Delaunay needs at least {needed} distinct points, got {got}")]
    TooFewPoints {
        /// 2 or 3.
        dimension: usize,
        /// Minimum count.
        needed: usize,
        /// Distinct points supplied.
        got: usize,
    },
    /// All points lie on one line (2D) or one plane (3D): no full-dimensional simplex exists.
    #[error(
        "all {count} distinct points are {shape}: the {dimension}D Delaunay triangulation is empty"
    )]
    Degenerate {
        /// 2 or 3.
        dimension: usize,
        /// "collinear" or "coplanar".
        shape: &'static str,
        /// Distinct points supplied.
        count: usize,
    },
    /// A non-zero coordinate is too small relative to the largest one for the 2D backend
    /// (`spade` takes |x| ≥ 2^−142 once the largest |coordinate| is rescaled into [½, 1)).
    #[error(
        "point #{index} has coordinate {value}, {ratio:e} times the largest |coordinate| {largest}: the 2D triangulation needs every non-zero |coordinate| >= 2^-142 (about 1.8e-43) times the largest (the set is rescaled by a power of two, so any overall scale is fine)"
    )]
    CoordinateRange {
        /// Index of the offending point.
        index: usize,
        /// The offending coordinate (m).
        value: f64,
        /// The largest |coordinate| of the input (m).
        largest: f64,
        /// |value| / largest.
        ratio: f64,
    },
    /// Error reported by the 2D triangulation backend (`spade`).
    #[error("2D triangulation backend failed: {0}")]
    Backend(String),
}

/// Result alias of the geometry crate.
pub type Result<T> = std::result::Result<T, Error>;
