//! Generic ODE/SDE integration with impulsive jumps — knows nothing of UAVs.
//!
//! * [`System`]: the right-hand side ẋ = F(t, x) on a state vector (`&[f64]`);
//! * [`Method`]: fixed-step classical RK4, adaptive Dormand–Prince RK45 (5(4), FSAL, PI-free
//!   elementary step-size control with rtol/atol), Euler–Maruyama for additive noise;
//! * [`integrate`]: lands **exactly** on every stop time — impulse instants t_k, breakpoints of
//!   piecewise-constant parameters, output times — applies the jump x(t_k⁺) = J(t_k, x(t_k)) and
//!   continues from x(t_k⁺). Recorded values at an impulse instant are the left limits x(t_k);
//! * [`System::project`]: a constraint set the discrete solution is projected onto after every
//!   accepted step (Hairer, Lubich & Wanner, *Geometric Numerical Integration*, §IV.4);
//! * [`integrate_observed`]: the same integration shown to an [`Observer`] — every accepted
//!   step with its continuous extension ([`Step::poly`]: Shampine's order-4 extension for RK45,
//!   the cubic Hermite interpolant for RK4) and both limits at every impulse — so that events
//!   (a last crossing, a largest speed) are measured on the integrator's own steps, not on
//!   the recorded output times.
//!
//! ```
//! use uavcomp_dynamics::{integrate, Method, Problem, System};
//! struct Decay;
//! impl System for Decay {
//!     fn dim(&self) -> usize { 1 }
//!     fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) { dx[0] = -x[0]; }
//! }
//! let p = Problem { t0: 0.0, t_end: 1.0, x0: vec![1.0], impulses: vec![], breakpoints: vec![], outputs: vec![1.0] };
//! let tr = integrate(&Decay, &Method::Rk45 { rtol: 1e-10, atol: 1e-12 }, &p, &mut |_t, _x| {}, None).unwrap();
//! assert!((tr.states[0][0] - (-1.0f64).exp()).abs() < 1e-9);
//! ```

use rand::Rng;
use rand_distr::{Distribution, StandardNormal};

mod dense;
mod run;
mod stepper;

pub use dense::{NoObserver, Observer, Poly, Step};
pub use run::{integrate, integrate_observed};

/// Errors of the integrators.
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
    /// The adaptive step fell below the floor (stiff or singular right-hand side).
    #[error("step size underflow at t = {t} (h = {h})")]
    StepUnderflow {
        /// Time reached.
        t: f64,
        /// Last step tried.
        h: f64,
    },
    /// A deterministic method (RK4, RK45) was given a system with a diffusion term
    /// ([`System::noise_dim`] > 0): it would silently integrate the drift alone.
    #[error(
        "{method} is deterministic and would drop the diffusion G(t, x)·dW of a system with noise_dim = {noise_dim}: integrate it with Method::EulerMaruyama"
    )]
    DiffusionIgnored {
        /// The method asked for.
        method: &'static str,
        /// The system's number of Wiener processes.
        noise_dim: usize,
    },
    /// The adaptive RK45 used up [`MAX_ADAPTIVE_STEPS`] step attempts in one call.
    #[error(
        "RK45 used up its budget of {budget} step attempts at t = {t} s (h = {h} s) before t_end: the right-hand side is too stiff or the tolerance too tight for an explicit method"
    )]
    StepBudget {
        /// Time reached (s).
        t: f64,
        /// Last step tried (s).
        h: f64,
        /// The budget ([`MAX_ADAPTIVE_STEPS`]).
        budget: usize,
    },
    /// The state became non-finite.
    #[error("state became non-finite at t = {t}")]
    NonFinite {
        /// Time.
        t: f64,
    },
}

/// Result alias.
pub type Result<T> = std::result::Result<T, Error>;

/// The budget of step attempts (accepted and rejected) of one RK45 [`integrate`] call: 10⁶,
/// i.e. 7·10⁶ right-hand-side evaluations (about a second for a swarm of a few UAVs). The
/// step-size floor alone bounds the count only by the horizon over 1e-14·t: this keeps every
/// call short and makes running out a typed error ([`Error::StepBudget`]).
pub const MAX_ADAPTIVE_STEPS: usize = 1_000_000;

/// A right-hand side ẋ = F(t, x).
pub trait System {
    /// State dimension.
    fn dim(&self) -> usize;
    /// Writes F(t, x) into `dx`.
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]);
    /// F on the integration segment `(a, b)` between two consecutive stop times. A system with
    /// piecewise-constant parameters (breakpoints in [`Problem::breakpoints`]) looks them up at
    /// the segment, so a stage evaluated exactly at an endpoint never sees the neighbouring
    /// piece. Default: [`Self::rhs`].
    fn rhs_on_segment(&self, t: f64, _segment: (f64, f64), x: &[f64], dx: &mut [f64]) {
        self.rhs(t, x, dx);
    }
    /// Number of independent Wiener processes of a state-dependent diffusion G(t, x) (0: none).
    /// Only Euler–Maruyama integrates the diffusion; [`integrate`] refuses RK4 and RK45 for a
    /// system with `noise_dim() > 0` ([`Error::DiffusionIgnored`]) rather than drop it.
    fn noise_dim(&self) -> usize {
        0
    }
    /// Adds G(t, x)·dW to `dx` for the Wiener increments `dw` (length [`Self::noise_dim`]).
    fn diffusion(&self, _t: f64, _x: &[f64], _dw: &[f64], _dx: &mut [f64]) {}
    /// Projects the state onto the system's constraint set after every accepted step (time t,
    /// the step's end, in s) and returns whether it changed anything. A constraint that the
    /// right-hand side keeps invariant (e.g. a speed limit enforced on the acceleration) holds
    /// for the exact flow, but a discrete step drifts off it by the local error; projecting
    /// keeps every accepted step on it at a cost of the same order (Hairer, Lubich & Wanner,
    /// §IV.4). Default: no constraint.
    fn project(&self, _t: f64, _x: &mut [f64]) -> bool {
        false
    }
}

/// The integration method.
#[derive(Clone, Debug, PartialEq)]
pub enum Method {
    /// Classical RK4 with steps ≤ `dt` (s), shortened to land on stop times.
    Rk4 {
        /// Maximum step (s).
        dt: f64,
    },
    /// Dormand–Prince 5(4) with error control ‖e_i/(atol + rtol·|x_i|)‖_∞ ≤ 1.
    Rk45 {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance (state units).
        atol: f64,
    },
    /// Euler–Maruyama for dX = F dt + diag(σ) dW + G(t, X) dW′ with steps ≤ `dt` (s); the
    /// state-dependent part G comes from [`System::diffusion`]. Strong order ½, weak order 1.
    EulerMaruyama {
        /// Maximum step (s).
        dt: f64,
        /// Noise amplitude per component (state units per √s).
        sigma: Vec<f64>,
    },
}

/// What to integrate.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Problem {
    /// Start time (s).
    pub t0: f64,
    /// End time (s).
    pub t_end: f64,
    /// Initial state.
    pub x0: Vec<f64>,
    /// Impulse instants t_k (s), strictly increasing, in (t0, t_end].
    pub impulses: Vec<f64>,
    /// Times (s) where piecewise-constant parameters change: the integrator stops there so no
    /// step straddles a discontinuity of F.
    pub breakpoints: Vec<f64>,
    /// Output times (s), increasing, in [t0, t_end].
    pub outputs: Vec<f64>,
}

/// Recorded trajectory.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Trajectory {
    /// Output times (s).
    pub times: Vec<f64>,
    /// States at the output times (left limits at impulse instants).
    pub states: Vec<Vec<f64>>,
    /// Right-hand-side evaluations used.
    pub evaluations: u64,
}

/// An equidistant impulse schedule t_k = t0 + kτ, k ≥ 1, up to `t_end` (s).
///
/// # Errors
/// τ ≤ 0 or non-finite.
pub fn equidistant(t0: f64, tau: f64, t_end: f64) -> Result<Vec<f64>> {
    if !(tau > 0.0 && tau.is_finite()) {
        return Err(Error::InvalidParameter {
            name: "impulse interval τ (s)",
            value: tau,
            valid: "> 0 and finite",
        });
    }
    let n = ((t_end - t0) / tau + 1e-9).floor() as usize;
    Ok((1..=n).map(|k| t0 + k as f64 * tau).collect())
}

/// A source of standard normal variates (object-safe wrapper over any `Rng`).
pub trait RngLike {
    /// One N(0, 1) variate.
    fn normal(&mut self) -> f64;
}

impl<R: Rng> RngLike for R {
    fn normal(&mut self) -> f64 {
        StandardNormal.sample(self)
    }
}
