//! Pure geometry for uavcomp — no randomness.
//!
//! * [`Point2`], [`Point3`] (nalgebra, metres) and [`horizontal`] projection;
//! * [`Triangulation2`]: 2D Delaunay triangulation of UAV projections (built on `spade`),
//!   with the triangle containing a query point (the user's cell of the paper's Fig. 2);
//! * [`Tetrahedralization`]: 3D Delaunay tetrahedralization (our own Bowyer–Watson over exact
//!   `robust` predicates with symbolic perturbation, Morton-sorted insertion);
//! * [`select`]: CoMP neighbour selection — k nearest (horizontal or 3D), k largest by weight,
//!   all in O(n) with deterministic tie-breaking;
//! * [`simplex`]: circumcentres, circumradii, centroids, areas and volumes.
//!
//! ```
//! use uavcomp_geometry::{Point2, Triangulation2, Containing};
//! let pts = [Point2::new(0.0, 0.0), Point2::new(10.0, 0.0), Point2::new(0.0, 10.0), Point2::new(10.0, 10.0)];
//! let tri = Triangulation2::new(&pts).unwrap();
//! assert_eq!(tri.triangles().len(), 2);
//! match tri.containing(Point2::new(2.0, 3.0)) {
//!     Containing::Triangle(t) => assert!(tri.triangles()[t].contains(&0)),
//!     Containing::OutsideConvexHull => unreachable!(),
//! }
//! ```

mod delaunay2;
mod delaunay3;
mod error;
mod exact;
mod predicates;
pub mod select;
pub mod simplex;

pub use delaunay2::{Containing, Triangulation2};
pub use delaunay3::Tetrahedralization;
pub use error::{Error, Result};

/// A point in the plane, coordinates in metres.
pub type Point2 = nalgebra::Point2<f64>;
/// A point in space, coordinates in metres; `z` is the height above the ground plane.
pub type Point3 = nalgebra::Point3<f64>;

/// Horizontal projection of a 3D point onto the ground plane `z = 0` (metres).
pub fn horizontal(p: &Point3) -> Point2 {
    Point2::new(p.x, p.y)
}
