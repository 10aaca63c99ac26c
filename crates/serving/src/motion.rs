//! How the user moves: the motions of the serving scenario and the path of one drop.

use control::UePath;
use rand::{Rng, RngExt};
use serde::Serialize;

use crate::error::{Result, invalid};

/// Largest user speed accepted (m/s).
pub const MAX_SPEED: f64 = 100.0;

/// How the user moves; every path starts at the origin (the centre of the network's disk).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
pub enum Motion {
    /// A static user at the origin.
    Static,
    /// A straight line at `speed` (m/s) with a heading drawn uniformly per drop.
    Straight {
        /// Speed (m/s).
        speed: f64,
    },
    /// The zigzag of Section IV-C (headings +45°, −45°, +45°, turns at 20 s and 25 s) at
    /// `speed` (m/s).
    Zigzag {
        /// Speed (m/s).
        speed: f64,
    },
    /// A random-waypoint walk without pauses: waypoints uniform in the disk of radius `radius`
    /// (m) around the origin, visited at `speed` (m/s).
    RandomWaypoint {
        /// Speed (m/s).
        speed: f64,
        /// Radius of the waypoint disk (m).
        radius: f64,
    },
}

impl Motion {
    /// The user's speed (m/s).
    pub fn speed(&self) -> f64 {
        match *self {
            Self::Static => 0.0,
            Self::Straight { speed }
            | Self::Zigzag { speed }
            | Self::RandomWaypoint { speed, .. } => speed,
        }
    }

    /// The same kind of motion at another speed (m/s); `Static` stays static.
    pub fn with_speed(self, speed: f64) -> Self {
        match self {
            Self::Static => Self::Static,
            Self::Straight { .. } => Self::Straight { speed },
            Self::Zigzag { .. } => Self::Zigzag { speed },
            Self::RandomWaypoint { radius, .. } => Self::RandomWaypoint { speed, radius },
        }
    }

    pub(crate) fn validate(&self) -> Result<()> {
        let s = self.speed();
        if !(0.0..=MAX_SPEED).contains(&s) {
            return Err(invalid("user speed (m/s)", s, "in [0, MAX_SPEED = 100]"));
        }
        if let Self::RandomWaypoint { radius, .. } = *self
            && !(radius > 0.0 && radius.is_finite())
        {
            return Err(invalid("waypoint radius (m)", radius, "> 0 and finite"));
        }
        Ok(())
    }

    /// The path of one drop (draws from `rng` for the random kinds). A waypoint walk gets
    /// enough waypoints to last `horizon` (s): each leg is at least 1 mm long.
    pub(crate) fn path<R: Rng + ?Sized>(&self, horizon: f64, rng: &mut R) -> Result<UePath> {
        let p = match *self {
            Self::Static | Self::RandomWaypoint { speed: 0.0, .. } => {
                UePath::stationary([0.0, 0.0])
            }
            Self::Straight { speed } => UePath::straight(
                [0.0, 0.0],
                speed,
                std::f64::consts::TAU * rng.random::<f64>(),
            ),
            Self::Zigzag { speed } => UePath::zigzag([0.0, 0.0], speed),
            Self::RandomWaypoint { speed, radius } => {
                let need = speed * horizon;
                let mut len = 0.0;
                let mut prev = [0.0, 0.0];
                let mut w = Vec::new();
                // Bounded: the expected leg is ≈ 0.9·radius, and at most MAX_LEGS − 1 legs.
                while len <= need && w.len() + 1 < control::MAX_LEGS {
                    let r = radius * rng.random::<f64>().sqrt();
                    let phi = std::f64::consts::TAU * rng.random::<f64>();
                    let q = [r * phi.cos(), r * phi.sin()];
                    len += (q[0] - prev[0]).hypot(q[1] - prev[1]).max(1e-3);
                    prev = q;
                    w.push(q);
                }
                UePath::through_waypoints([0.0, 0.0], &w, speed)
            }
        };
        Ok(p?)
    }
}
