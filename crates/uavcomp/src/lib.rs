//! uavcomp — UAV swarms as CoMP base stations: network model, formation control, swarm
//! tracking and coverage/rate analysis, after Fan, Wu & Xia (IEEE TWC).
//!
//! This facade re-exports the focused crates as modules, offers a [`prelude`], and the
//! end-to-end [`scenarios`] (the control case studies with a formation drawn from a 3D
//! Poisson–Delaunay tetrahedralization) and [`serving`] (the tracking swarm as the CoMP set of
//! a moving user, its SIR over time beside the non-tracking baselines).
//!
//! ```
//! use uavcomp::prelude::*;
//! // The paper's network: λ = 16 /km², α = 2.8, m = 2, heights U(50, 300) m, 3 km disk.
//! let net = Network::builder().density_per_km2(16.0).alpha(2.8).build().unwrap();
//! let analysis = net.coverage_probability(Analysis::ConditionalGamma, &[1.0]).unwrap()[0];
//! let cfg = RunConfig::new(net, vec![Scheme::Proposed], vec![0.0], 20_000, 7).unwrap();
//! let sim = run(&cfg, &|_, _| {}).unwrap()[0].coverage().unwrap()[0];
//! assert!((analysis - sim.p).abs() < 0.1);
//! ```

pub use control;
pub use dynamics;
pub use geometry;
pub use montecarlo;
pub use stochgeo;

pub mod scenarios;
pub mod serving;

/// The names most programs need.
pub mod prelude {
    pub use control::{Formation, Graph, Tracking};
    pub use montecarlo::{RunConfig, Scheme, run};
    pub use stochgeo::{
        Analysis, HeightLaw, InterferenceFit, Network, Quantity, Region, SignalFit,
    };
}

#[doc = include_str!("../../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
