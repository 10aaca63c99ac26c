//! uavcomp — UAV swarms as CoMP base stations: network model, formation control, swarm
//! tracking and coverage/rate analysis, after Fan, Wu & Xia (IEEE TWC).
//!
//! This facade holds no domain code: it re-exports the focused crates as modules, offers a
//! [`prelude`] and one [`Error`] that every crate's error converts into. [`serving`] is the
//! tracking swarm as the CoMP set of a moving user (`uavcomp-serving`); [`scenarios`] its
//! control case studies, whose formation is drawn from a 3D Poisson–Delaunay
//! tetrahedralization.
//!
//! ```
//! use uavcomp::prelude::*;
//! // The paper's network: λ = 16 /km², α = 2.8, m = 2, heights U(50, 300) m, 3 km disk, k = 4.
//! let net = Network::builder().density_per_km2(16.0).alpha(2.8).build()?;
//! let analysis = net.coverage_probability(Analysis::ConditionalGamma, &[1.0])?[0];
//! let cfg = RunConfig::new(net, vec![Scheme::Proposed], vec![0.0], 20_000, 7)?;
//! let sim = run(&cfg, &|_, _| {})?[0].coverage()?[0];
//! assert!((analysis - sim.p).abs() < 0.1);
//! # Ok::<(), uavcomp::Error>(())
//! ```

pub use control;
pub use dynamics;
pub use geometry;
pub use montecarlo;
pub use stochgeo;
/// The tracking swarm serving a moving user (the `uavcomp-serving` crate).
pub use uavcomp_serving as serving;

/// The control case studies (`uavcomp_serving::case_studies`).
pub mod scenarios {
    pub use uavcomp_serving::case_studies::*;
}

mod error;
pub use error::{Error, Result};

/// The names most programs need.
pub mod prelude {
    pub use crate::{Error, Result};
    pub use control::{Formation, Graph, Tracking};
    pub use montecarlo::{Estimate, LinkModel, PAPER_K, RunConfig, Scheme, run, run_chunks};
    pub use stochgeo::{
        Analysis, Association, Channel, Environment, Evaluator, HeightLaw, InterferenceFit,
        LinkState, LosProbability, Network, Noise, Quantity, Region, SignalFit,
    };
    pub use uavcomp_serving::{Motion, ServingConfig, ServingEstimate, Strategy};
}

#[doc = include_str!("../../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
