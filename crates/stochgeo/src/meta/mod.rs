//! The meta distribution of the SIR/SINR (Haenggi, "The Meta Distribution of the SIR in
//! Poisson Bipolar and Cellular Networks", IEEE TWC 15(4), 2016): the law over the network
//! geometry Φ (positions, heights, link states) of the conditional success probability
//! P_s(θ | Φ) = P(SIR > θ | Φ), the fading averaged out. F̄(θ, x) = P(P_s(θ | Φ) > x) is the
//! fraction of users whose link succeeds at θ with reliability at least x; its moments
//! M_b(θ) = E[P_s(θ | Φ)^b] are the coverage (b = 1), the second moment (b = 2: the variance
//! M_2 − M_1²) and the mean local delay (b = −1).
//!
//! * [`MetaAnalysis`]: the analytic moments (`moments.rs`): the closed k = 1 form for integer
//!   m (every b ≥ 1; Rayleigh: every real and imaginary b), M_1 alone (the exact analysis'
//!   coverage) elsewhere, with a typed `Unsupported` naming why;
//! * the meta distribution from moments (`distribution.rs`): [`beta_approximation`] (an
//!   approximation) and [`MetaAnalysis::gil_pelaez`] (Gil–Pelaez over the imaginary moments);
//! * [`ConditionalSuccess`] (`given.rs`): P_s(θ | Φ) of one drop, the fading averaged out
//!   exactly given the geometry, for the Monte Carlo engine's meta estimator (a closed form
//!   without CoMP, else the drop's interference CDF by Gil–Pelaez and the serving amplitude's
//!   law on lattices).
//!
//! `docs/model.md` ("Meta distribution") has the definitions, the derivations and the
//! accuracy of each method.

mod distribution;
mod given;
mod moments;
mod taylor;

pub use distribution::{
    GP_TRUNCATION_TOLERANCE, InvertedPoint, beta_approximation, check_reliabilities,
};
pub use given::{
    ConditionalSuccess, ConditionalWork, Evaluation, GRID_TOLERANCE, InterferingTerm, MAX_CELLS,
    MAX_CLOSED_SHAPE, START_CELLS, ServingTerm,
};
pub use moments::{DEFAULT_MOMENT_ORDERS, MAX_MOMENT_ORDER, MetaAnalysis, check_order};

#[cfg(test)]
mod tests;
