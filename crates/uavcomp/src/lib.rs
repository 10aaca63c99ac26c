//! uavcomp — UAV swarms as CoMP base stations: network model, formation control, swarm
//! tracking and coverage/rate analysis, after Fan, Wu & Xia (IEEE TWC).
//!
//! This facade re-exports the focused crates as modules.

pub use control;
pub use dynamics;
pub use geometry;
pub use montecarlo;
pub use stochgeo;

pub mod scenarios;
