//! Monte Carlo engine for the SINR of UAV CoMP schemes (Section VI of the paper), for any link
//! model of the network.
//!
//! * [`Scheme`]: how the CoMP set Φ0 of the typical user at the origin is chosen (the proposed
//!   scheme at the network's k);
//! * [`LinkModel`]: the network's channel as the engine samples it — per UAV a link state
//!   (the paper's single state, or LoS/NLoS with P_LoS(θ)), the state's path gain, a serving
//!   amplitude (MRT over N antennas) and an interference gain; noise; association;
//! * one drop type, [`Realisation`] (every UAV with its [`Link`]), drawn by [`DropSampler`] and
//!   evaluated for every scheme at once ([`simulate_drop`]; [`association_set`] and
//!   [`set_sample`] for a given set): S and I + σ² ([`DropSample`]) on common random numbers;
//! * the paper channel's fast paths, the same law drawn faster and chosen by the runner when
//!   the link model is the paper's: batched transcendental functions, the proposed scheme's
//!   k nearest plus a PPP on the annulus beyond (no sorting), a counter-based f32 interferer
//!   kernel whose error bound is derived in its module docs;
//! * [`Estimate`]: coverage with Wilson 95 % intervals, ergodic rate with a 95 % interval,
//!   log-binned densities of S, I and SIR, the short-drop (outage) fraction — merged exactly
//!   (integer counts, exact float sums), serialisable for shards; the interval estimators are
//!   [`stats`], the one implementation of the workspace;
//! * [`run_meta`]: the meta distribution — per drop and scheme P_s(θ | Φ), the fading averaged
//!   out exactly given the drop, then F̄(θ, x) and the moments M_b with intervals
//!   ([`MetaEstimate`]);
//! * [`run`] / [`run_chunks`]: rayon over fixed-size chunks ([`CHUNK`]), one ChaCha8 stream per
//!   chunk from (seed, chunk) — and, on the proposed scheme's fast path, the interferers from
//!   Philox4x32-7 counters (interferer, drop within the chunk, chunk) under key = seed:
//!   byte-identical results for any thread count, any partition of the chunks into shards and
//!   any instruction set (scalar, AVX2, AVX-512). The thread pool is the caller's.
//!
//! ```
//! use uavcomp_montecarlo::{run, RunConfig, Scheme};
//! use stochgeo::Network;
//! let net = Network::builder().k(4).build().unwrap();
//! let cfg = RunConfig::new(net, vec![Scheme::Proposed], vec![-5.0, 0.0, 5.0], 2_000, 1).unwrap();
//! let out = run(&cfg, &|_, _| {}).unwrap();
//! let p0 = out[0].coverage().unwrap()[1];
//! assert!(p0.p > 0.0 && p0.p < 1.0 && p0.ci95 < 0.05);
//! ```

mod estimate;
mod evaluate;
mod exact_sum;
mod fastmath;
mod link;
mod meta;
mod paper;
mod realisation;
mod runner;
mod scheme;
pub mod stats;

pub use estimate::{
    CoverageEstimate, Estimate, Histogram, MAX_HISTOGRAM_BINS, MAX_THRESHOLD_DB, MAX_THRESHOLDS,
    RateEstimate,
};
pub use evaluate::{association_set, set_sample};
pub use link::LinkModel;
pub use meta::{
    MAX_INVERSE_SHARE, MAX_RELIABILITIES, META_ORDERS, MIN_INVERSE_DROPS, MetaConfig, MetaCurve,
    MetaEstimate, MomentEstimate, check_reliabilities, run_meta,
};
pub use realisation::{DropSample, Link, Realisation, Uav};
pub use runner::{
    CHUNK, DropSampler, MAX_COMP_SIZE, MAX_DROPS, MAX_MEAN_UAVS, MAX_SCHEMES, RunConfig,
    interference_free_probability, n_chunks, run, run_chunks, simulate_drop,
};
pub use scheme::{PAPER_K, Scheme};

/// The engine's interferer kernel, for `benches/floor.rs` only (not a stable API).
#[doc(hidden)]
pub mod bench_support {
    pub use crate::fastmath::{Isa, floor_interference_sum};
}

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
    /// A scheme name that [`Scheme::name`] does not produce.
    #[error(
        "unknown scheme '{0}': use proposed (the network's k), proposed<k> (k = the network's \
         k), without, conventional, conventional<n>, nearest3d, nearest3d<n> or delaunay \
         (n >= 1)"
    )]
    UnknownScheme(String),
    /// A scheme text that states a CoMP size other than the network's k.
    #[error(
        "scheme '{scheme}' states k = {stated} but the network's CoMP size is k = {k}: use \
         'proposed' (the network's k) or set the network's k to {stated}"
    )]
    SchemeConflict {
        /// The scheme's text.
        scheme: String,
        /// The k the text states.
        stated: usize,
        /// The network's k.
        k: usize,
    },
    /// Estimates that cannot be merged.
    #[error("cannot merge estimates: their {what} differ")]
    Incompatible {
        /// What differs (schemes, thresholds, networks, histograms).
        what: String,
    },
    /// An estimate that cannot be given (no drops, undefined rate, overflow).
    #[error("no {quantity} estimate: {reason}")]
    NoEstimate {
        /// The quantity asked for.
        quantity: &'static str,
        /// Why there is none.
        reason: String,
    },
    /// Serialised estimate data that violates an invariant.
    #[error("invalid estimate data: {0}")]
    InvalidEstimate(String),
    /// A chunk range outside the run.
    #[error("invalid chunk range {start}..{end}: must lie within 0..{n_chunks} (n_chunks)")]
    ChunkRange {
        /// First chunk asked for.
        start: u64,
        /// One past the last chunk asked for.
        end: u64,
        /// Chunks of the run.
        n_chunks: u64,
    },
    /// A quantity the engine cannot estimate for this configuration, with the reason.
    #[error("unsupported: {0}")]
    Unsupported(String),
    /// Error from the network model.
    #[error(transparent)]
    Model(#[from] stochgeo::Error),
    /// Error from geometry (Delaunay scheme).
    #[error(transparent)]
    Geometry(#[from] geometry::Error),
}

/// Result alias.
pub type Result<T> = std::result::Result<T, Error>;
