//! Network design for uavcomp: the altitude, density, CoMP size, power or antennas that
//! maximise coverage, rate or area spectral efficiency (or minimise density or power) subject to
//! coverage and rate targets.
//!
//! * [`Problem`]: a base [`stochgeo::Network`], [`Variable`]s over its [`Parameter`]s with
//!   bounds, an [`Objective`] and [`Constraint`]s, all checked before any work (including that
//!   the analysis can evaluate every corner of the box);
//! * [`optimize`]: argmin's Brent / golden-section search for one continuous variable,
//!   Nelder–Mead for several, integers by enumeration, constraints by feasibility-first
//!   ranking ([`Problem::cost`]), progress through an argmin observer;
//! * [`curves`] and [`sensitivity`]: the objective along each variable through the optimum and
//!   what is lost 10 % away.
//!
//! Every objective is a function of a network through its analysis
//! ([`stochgeo::Network::evaluator`]): no new analysis, deterministic, any channel the route
//! evaluates. See `docs/design.md`.
//!
//! ```
//! use uavcomp_design::{Objective, Options, Parameter, Problem, Variable, optimize};
//! use stochgeo::{Analysis, Network};
//! // The paper's network with k = 1: at which common height is P(SIR > 0 dB) largest?
//! let base = Network::builder().k(1).build().unwrap();
//! let height = Variable::new(Parameter::Height, 10.0, 500.0, false).unwrap();
//! let p = Problem::new(base, Analysis::Exact, vec![height],
//!     Objective::Coverage { threshold_db: 0.0 }, vec![]).unwrap();
//! let opt = optimize(&p, &Options::default(), None).unwrap();
//! assert!(opt.feasible() && (10.0..=500.0).contains(&opt.best.x[0]));
//! // Its objective is no worse than any point the optimiser saw.
//! assert!(opt.evaluations.iter().all(|e| e.objective <= opt.best.objective));
//! ```

mod driver;
mod error;
mod objective;
mod parameter;
mod problem;
mod tracker;
mod verify;

pub use driver::{
    MAX_INTEGER_POINTS, MAX_SCAN_POINTS, Method, Optimum, Options, STALL_TOLERANCE, STALL_WINDOW,
    optimize,
};
pub use error::{Error, Result};
pub use objective::{Constraint, Objective, Sense};
pub use parameter::{Parameter, Variable};
pub use problem::{Evaluation, MAX_CONSTRAINTS, MAX_VARIABLES, Problem};
pub use tracker::Progress;
pub use verify::{
    Curve, MAX_CURVE_POINTS, Sample, Sensitivity, check_curve_points, check_fraction, curves,
    sensitivity,
};
