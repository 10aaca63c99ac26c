//! The analysis toolkit: the numerical parts that every analysis route shares, each written
//! once, so that a fix made here reaches every route.
//!
//! * [`amplitude`]: the Nakagami serving amplitude's law and its exact cell masses on a
//!   lattice (single terms, scale mixtures, convolutions);
//! * [`rate`]: the threshold integral of the ergodic rate with its tail check, and the checks
//!   that keep a failed computation from becoming a number;
//! * [`interp`]: the cubic Hermite interpolation rules of the tabulated CDFs;
//! * [`fft`]: the FFT convolver with cached plans;
//! * [`grids`]: the named grid constants shared by the routes, each with its reason;
//! * [`psi`]: the interference's Ψ / Laplace table and its checked Euler inversion (with its
//!   block extensions).
//!
//! The routes (`exact` with its ln t fallback `exact::logt`, the Gamma routes) bring the model
//! and call these parts;
//! only the Ψ table's builders read the network's geometry.

pub(crate) mod amplitude;
pub(crate) mod fft;
pub(crate) mod grids;
pub(crate) mod interp;
pub(crate) mod psi;
pub(crate) mod rate;
