//! The swarm that tracks the user serves it: control and communication in one time-domain
//! simulation (`docs/model.md`, "Swarm serving a moving user"), and the control case studies
//! whose formation is drawn from the network's 3D sampling ([`case_studies`]).
//!
//! One **drop**: the Monte Carlo engine's drop of the network ([`montecarlo::DropSampler`]) on
//! the disk centred at the user's start (the origin), continued beyond it when the user's
//! disk follows it ([`field`]); the user's CoMP set — its k UAVs by the network's association
//! rule (the k nearest by horizontal distance by default, as in Section II) — is the swarm,
//! its first UAV the leader; every other UAV hovers where it was drawn (or walks) and
//! interferes. The user moves ([`Motion`]); at each output time the SINR of the user
//! is computed for three [`Strategy`]s on the same drop and the same links (common random
//! numbers):
//! * [`Strategy::Hover`] — no tracking: the swarm stays where it was;
//! * [`Strategy::Reselect`] — the user switches to its current k UAVs by the association rule
//!   at every output time (the idealised static-CoMP assumption), handovers counted;
//! * [`Strategy::Track`] — the paper's impulsive tracking (Section IV, [`control::Tracking`])
//!   with the formation offsets taken from the CoMP set's own geometry.
//!
//! Every link comes from the network's link model ([`montecarlo::LinkModel`]: link states
//! with P_LoS of the current elevation, per-state path gain and Nakagami fading, MRT over the
//! antennas, noise), and the SINR of a set is the engine's ([`montecarlo::set_sample`]):
//! S = (Σ_{Φ0} √(path gain)·‖h‖)², I + σ² over the rest. At t = 0 the links are the engine's
//! drop itself, so the first output time is the snapshot engine's sample. Over time
//! ([`links`]) the fading is a Gauss–Markov process with Clarke's correlation J₀(2π f_D Δt)
//! and the LoS/NLoS state is spatially consistent over a correlation distance (3GPP TR
//! 38.901 §7.6.3.3) — or, switched off, both are redrawn independently every coherence
//! interval. The user sees a disk of the network's radius that follows it ([`Field`]), and the
//! other UAVs hover or walk ([`Interferers`]). Estimates use the engine's estimators
//! ([`montecarlo::stats`]), with paired intervals on every difference between strategies and
//! between variants on common drops ([`run_variants`]).
//!
//! ```
//! use uavcomp_serving::{Motion, ServingConfig, Strategy, run};
//! use stochgeo::Network;
//! let net = Network::builder().k(2).build().unwrap();
//! let cfg = ServingConfig::builder(net)
//!     .motion(Motion::Straight { speed: 10.0 })
//!     .horizon(2.0)
//!     .output_interval(0.5)
//!     .thresholds_db(vec![0.0])
//!     .build()
//!     .unwrap();
//! let est = run(&cfg, 16, 1, &|_, _| {}).unwrap();
//! let (p, ci) = est.time_averaged_coverage(Strategy::Track).unwrap()[0];
//! assert!(p > 0.0 && p < 1.0 && ci > 0.0);
//! ```

pub mod case_studies;
mod config;
mod error;
mod estimate;
pub mod field;
pub mod links;
mod motion;
pub mod outage;
mod runner;
mod trajectory;

pub use config::{
    CHUNK, MAX_DROPS, MAX_HORIZON, MAX_IMPULSES, MAX_OUTPUTS, R0, SIR_HIST_HI_DB, SIR_HIST_LO_DB,
    ServingBuilder, ServingConfig, Strategy,
};
pub use error::{Error, Result};
pub use estimate::{CONTRASTS, ServingEstimate};
pub use field::{Field, Interferers, MAX_MEAN_UAVS};
pub use links::{Blockage, Fading};
pub use motion::{MAX_SPEED, Motion};
pub use runner::{MAX_VARIANTS, Variants, run, run_variants, trace};
pub use trajectory::{DropOutcome, simulate_drop};
