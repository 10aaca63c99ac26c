//! The stochastic-geometry model of the UAV network and its analysis (Section V of the paper).
//!
//! * [`Network`]: density λ (per m²), height law, path-loss exponent α, Nakagami m and Ω, CoMP
//!   set size k, region — validated at construction;
//! * [`sampling`]: the marked PPP on a disk and homogeneous 3D PPPs;
//! * distance laws and moments ([`Network::moment`], [`Network::cross_moment`]);
//! * Lemma 1 / Lemma 2 Gamma approximations in every variant ([`SignalFit`],
//!   [`InterferenceFit`]), Theorem 3 ([`Theorem3`]) and the [`Analysis`] routes;
//! * [`Evaluator`] ([`Network::evaluator`]): one prepared route, the only place that decides
//!   whether a route can evaluate a network; `reference` (compiled for the unit tests only): the
//!   slow independent routes that the tests use as oracles;
//! * [`numerics`]: incomplete gamma of any order, parabolic cylinder D, quadrature, Laplace
//!   inversion.
//!
//! ```
//! use uavcomp_stochgeo::{Analysis, Network};
//! let net = Network::builder().density_per_km2(16.0).alpha(2.8).build().unwrap();
//! let p = net.coverage_probability(Analysis::ConditionalGamma, &[1.0]).unwrap()[0];
//! assert!(p > 0.0 && p < 1.0);
//! ```

mod channel;
mod coverage;
mod distance;
mod error;
mod evaluator;
mod exact;
mod exact_form;
mod lemmas;
pub mod meta;
mod network;
pub mod numerics;
#[cfg(test)]
mod reference;
mod routes;
pub mod sampling;
mod toolkit;

pub use channel::{
    AerialScenario, Association, Branch, Channel, Combining, EXCESS_LOSS_FREQUENCIES_HZ,
    ElevationSigma, Environment, InterfererGain, LinkState, LosProbability, MAX_ANTENNAS,
    MAX_HANDSET_HEIGHT_M, MAX_SHADOWING_DB, Noise, Propagation, SPEED_OF_LIGHT, Shadowing,
    THERMAL_NOISE_DBM_PER_HZ,
};
pub use coverage::{
    Analysis, CONDITIONAL_PROBE_LOW_UK, CONDITIONAL_PROBE_POINTS, CONDITIONAL_WORK_BUDGET,
    MAX_RATE_TERMS, MIN_RULE_SHAPE, Quantity, SMALL_INTERFERENCE_SHAPE, Theorem3,
};
pub use error::{Error, Result, Value};
pub use evaluator::{Evaluator, MAX_THRESHOLD, MIN_THRESHOLD};
pub use lemmas::{GammaParams, InterferenceFit, SignalFit};
pub use network::{
    HeightLaw, MAX_INTERFERENCE_FREE_PROBABILITY, Nakagami, Network, NetworkBuilder, Region,
    TabulatedHeights, limits,
};
pub use routes::{MAX_CLOSED_K1_M, MAX_EXACT_K, MAX_EXACT_M};
