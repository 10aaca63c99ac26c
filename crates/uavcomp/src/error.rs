//! The facade's error: every crate's error converts into it, so a program that uses several
//! crates through the facade can propagate them all with `?`.

/// An error from any crate of the workspace.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// From the network model and its analysis.
    #[error(transparent)]
    Model(#[from] stochgeo::Error),
    /// From the Monte Carlo engine.
    #[error(transparent)]
    Engine(#[from] montecarlo::Error),
    /// From the swarm control.
    #[error(transparent)]
    Control(#[from] control::Error),
    /// From the integrators.
    #[error(transparent)]
    Dynamics(#[from] dynamics::Error),
    /// From geometry.
    #[error(transparent)]
    Geometry(#[from] geometry::Error),
    /// From the serving scenario and the case studies.
    #[error(transparent)]
    Serving(#[from] uavcomp_serving::Error),
}

/// Result alias.
pub type Result<T> = std::result::Result<T, Error>;
