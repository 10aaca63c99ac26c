//! Monte Carlo engine for the SIR of UAV CoMP schemes (Section VI of the paper).
//!
//! * [`Scheme`]: which UAVs form the CoMP set Φ0 of the typical user at the origin;
//! * [`Drop`] / [`simulate_drop`]: one realisation of the marked PPP on the disk with per-UAV
//!   serving and interference fading, and the (S, I, SIR) of each scheme on it — several schemes
//!   on the same drop (common random numbers);
//! * a fast path for the proposed scheme alone that generates the k nearest distances directly
//!   and the interferers beyond them as a PPP on the annulus (same law, no sorting);
//! * [`Estimate`]: coverage with Wilson 95 % intervals, ergodic rate with a 95 % interval,
//!   log-binned densities of S, I and SIR — all mergeable;
//! * [`run`]: rayon over fixed-size chunks, one ChaCha8 stream per chunk from (seed, chunk):
//!   byte-identical results for any thread count. The thread pool is the caller's.
//!
//! ```
//! use uavcomp_montecarlo::{run, RunConfig, Scheme};
//! use stochgeo::Network;
//! let net = Network::builder().build().unwrap();
//! let cfg = RunConfig::new(net, vec![Scheme::Proposed { k: 4 }], vec![-5.0, 0.0, 5.0], 2_000, 1).unwrap();
//! let out = run(&cfg, &|_, _| {}).unwrap();
//! let p0 = out[0].coverage()[1];
//! assert!(p0.p > 0.0 && p0.p < 1.0 && p0.ci95 < 0.05);
//! ```

mod channel_drop;
mod drop;
mod estimate;
mod fastmath;
mod runner;

pub use drop::{Drop, DropSample, Scheme, simulate_drop};
pub use estimate::{CoverageEstimate, Estimate, Histogram, RateEstimate};
pub use runner::{CHUNK, RunConfig, run};

/// Errors of the Monte Carlo engine.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// Invalid configuration value.
    #[error("invalid {name} = {value}: must be {valid}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// Offending value.
        value: f64,
        /// Valid range in words.
        valid: &'static str,
    },
    /// Error from the network model.
    #[error(transparent)]
    Model(#[from] stochgeo::Error),
    /// Error from geometry (Delaunay scheme).
    #[error(transparent)]
    Geometry(#[from] geometry::Error),
}

/// Result alias.
pub type Result<T> = std::result::Result<T, Error>;
