//! The UAV swarm: communication graphs, pinning formation control, impulsive swarm tracking,
//! and the conditions of Theorems 1 and 2 computed (Sections III–IV of the paper).
//!
//! * [`Graph`]: adjacency A, in-degree D, Laplacian L, pinning gains B, Assumption 1 checked;
//! * [`Intrinsic`]: the agents' f(t, x, v) (`Eq: case1-f` is [`CaseStudyDynamics`]);
//! * [`Formation`]: `Eq: C1-general` with `Eq: C1-pining control`, gain schedule, speed limit,
//!   leader guidance, the noisy variant `Eq: AWGN`;
//! * [`Tracking`]: `Eq: C2-general` with saturated impulses `Eq: C2-impulse`/`Eq: C2-l`, after a
//!   [`UePath`] (zigzag, straight line, waypoint walk, static); the speed limit holds between
//!   and through the impulses;
//! * [`Settling`]: when the velocity errors settle, measured on the integrator's own steps
//!   (independent of the output step);
//! * both are built through validating builders ([`Formation::builder`],
//!   [`Tracking::builder`]): their fields are private, so no unchecked value reaches a simulation;
//! * [`theorems`]: Theorem 1 (`Eq: thm`) and Theorem 2 quantities, with faer;
//! * [`case_study`]: the two case studies.
//!
//! ```
//! use uavcomp_control::{theorems::theorem1, Graph};
//! let t = theorem1(&Graph::case_study(), 1e-4, 0.0).unwrap();
//! assert!(t.c_min > 0.0);
//! ```

pub mod case_study;
mod formation;
mod graph;
mod intrinsic;
mod measure;
mod swarm;
pub mod theorems;
mod tracking;
mod ue;

pub use formation::{
    Formation, FormationBuilder, FormationRun, LeaderGuidance, formation_from_tetrahedralization,
};
pub use graph::Graph;
pub use intrinsic::{CaseStudyDynamics, Free, Intrinsic, Vec3, estimate_lipschitz};
pub use measure::Settling;
pub use swarm::{AgentSample, GainSchedule, MAX_OUTPUTS, output_times};
pub use tracking::{GainSharing, Tracking, TrackingBuilder, TrackingRun};
pub use ue::{MAX_LEGS, UePath};

/// Errors of the control crate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// Invalid parameter.
    #[error("invalid {name} = {value}: must be {valid}")]
    InvalidParameter {
        /// Name.
        name: &'static str,
        /// Value.
        value: f64,
        /// Valid range.
        valid: &'static str,
    },
    /// An adjacency weight is negative, non-finite, or on the diagonal.
    #[error(
        "invalid adjacency weight a[{i}][{j}] = {value}: must be finite, >= 0, and 0 on the diagonal"
    )]
    InvalidWeight {
        /// Row.
        i: usize,
        /// Column.
        j: usize,
        /// Value.
        value: f64,
    },
    /// Assumption 1 fails.
    #[error("the communication graph of {n} followers is not strongly connected (Assumption 1)")]
    NotStronglyConnected {
        /// Followers.
        n: usize,
    },
    /// No follower is pinned: L + B is singular.
    #[error("no follower is pinned by the leader (all b_i = 0): L + B is singular")]
    SingularLPlusB,
    /// A decomposition failed or a matrix lacks a property the theorem needs.
    #[error("numerical failure: {0}")]
    Numerical(&'static str),
    /// Integration error.
    #[error(transparent)]
    Dynamics(#[from] dynamics::Error),
    /// Geometry error (formation targets).
    #[error(transparent)]
    Geometry(#[from] geometry::Error),
}

/// Result alias.
pub type Result<T> = std::result::Result<T, Error>;
