//! The shared drop types: one realisation of the network around a user, with every UAV's link
//! (state, path gain, serving amplitude, interference gain), and the (S, I + σ²) of a CoMP set
//! on it. Every drop path of the engine (the link model's drop, the paper channel's batched and
//! fast paths) and the serving swarm fill and evaluate these types.

use rand::{Rng, RngExt};
use rand_distr::Exp1;
use stochgeo::Network;

use crate::{Error, Result};

/// Largest mean UAV count per drop λπR² the engine accepts (dimensionless). A drop holds
/// ≈ λπR² UAVs, 56 bytes each in the full drop: 10⁶ is ≈ 56 MB per worker and ≈ 10 ms a drop,
/// 2 200× the paper's 452 — beyond that a run would exhaust memory or time long before it
/// converged.
pub const MAX_MEAN_UAVS: f64 = 1e6;

/// The mean UAV count λπR² of a network the engine can simulate.
///
/// # Errors
/// [`Error::InvalidParameter`] for the infinite plane (λπR² = +∞: `Region::Plane` is a valid
/// network, the analysis' plane) or λπR² above [`MAX_MEAN_UAVS`]. NaN cannot occur: the
/// builder keeps λ in [1e-12, 1e-2] /m² and a disk's R in [1, 1e6] m.
pub(crate) fn check_mean_count(net: &Network) -> Result<f64> {
    let u_max = net.mean_count();
    if !u_max.is_finite() {
        return Err(Error::InvalidParameter {
            name: "region radius (m)",
            value: f64::INFINITY,
            valid: "finite: simulate on a disk",
        });
    }
    if u_max > MAX_MEAN_UAVS {
        return Err(Error::InvalidParameter {
            name: "mean UAV count per drop λπR²",
            value: u_max,
            valid: "<= 1e6 (MAX_MEAN_UAVS): lower the density or the radius",
        });
    }
    Ok(u_max)
}

/// The link of one UAV to the user: its state and the gains drawn for it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Link {
    /// Link state index: 0 for the single state of the paper's channel or LoS, 1 for NLoS.
    pub state: usize,
    /// Path gain of the state with its shadowing, 10^{−η/10}·d^{−α}·`shadowing` (m^{−α};
    /// d^{−α} for the paper's channel).
    pub path_gain: f64,
    /// Serving amplitude ‖h‖ (‖h‖² ~ Gamma(N·m, Ω/m) for N antennas with MRT; dimensionless).
    pub amplitude: f64,
    /// Interference power gain: |g|² ~ Gamma(m, Ω/m), or the MRT projection |hᴴw|²
    /// (dimensionless).
    pub interference_gain: f64,
    /// The shadowing factor 10^{−X/10} in `path_gain` (dimensionless; exactly 1 without
    /// shadowing): a process that moves the UAV recomputes the path gain from the geometry and
    /// keeps this factor.
    pub shadowing: f64,
}

impl Default for Link {
    /// State 0, zero gains, no shadowing (factor 1).
    fn default() -> Self {
        Self {
            state: 0,
            path_gain: 0.0,
            amplitude: 0.0,
            interference_gain: 0.0,
            shadowing: 1.0,
        }
    }
}

/// One UAV of a drop, in the unit-rate coordinates of the analysis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Uav {
    /// u = λπr² (dimensionless), r the horizontal distance to the user (m).
    pub u: f64,
    /// Height (m).
    pub h: f64,
    /// Azimuth (rad) around the user.
    pub phi: f64,
    /// The UAV's link to the user.
    pub link: Link,
}

/// A drop: the UAVs around the user with their links. The engine's own drops are sorted by
/// horizontal distance (nearest first); a realisation filled by [`Realisation::push`] is not
/// assumed to be.
#[derive(Clone, Debug, Default)]
pub struct Realisation {
    pub(crate) uavs: Vec<Uav>,
    /// Whether `uavs` is in increasing (u, index) order (the engine's ordered construction).
    pub(crate) sorted: bool,
    /// Structure-of-arrays work space (d², serving and interference gains) for the batched
    /// transcendental functions of the paper channel's full drop.
    pub(crate) buffers: [Vec<f64>; 3],
}

impl Realisation {
    /// An empty realisation (no UAV).
    pub fn new() -> Self {
        Self::default()
    }

    /// Removes every UAV.
    pub fn clear(&mut self) {
        self.uavs.clear();
        self.sorted = true;
    }

    /// Adds a UAV (in any order).
    pub fn push(&mut self, uav: Uav) {
        self.uavs.push(uav);
        self.sorted = false;
    }

    /// The UAVs (nearest first for the engine's drops).
    pub fn uavs(&self) -> &[Uav] {
        &self.uavs
    }

    /// The UAVs, mutable (e.g. to update links over time); the order is no longer assumed.
    pub fn uavs_mut(&mut self) -> &mut [Uav] {
        self.sorted = false;
        &mut self.uavs
    }
}

/// Signal power S, interference-plus-noise I + σ² and SINR of one CoMP set on one drop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DropSample {
    /// S = (Σ_{Φ0} √(path gain)·‖h‖)² under coherent combining, Σ_{Φ0} path gain·‖h‖² under
    /// non-coherent combining (W per unit transmit power).
    pub signal: f64,
    /// I + σ² = Σ_{∉Φ0} path gain·|g|² + the normalised noise σ² (W per unit transmit power; σ²
    /// = 0 for the paper's interference-limited channel).
    pub interference: f64,
}

impl DropSample {
    /// S / (I + σ²) (dimensionless); +∞ exactly when there is neither interferer nor noise, so
    /// such a drop is covered at every finite threshold.
    pub fn sir(&self) -> f64 {
        if self.interference == 0.0 {
            f64::INFINITY
        } else {
            self.signal / self.interference
        }
    }
}

/// The ordered construction of a PPP of unit rate on (0, `u_max`]: u_n = Σ_{i ≤ n} E_i with
/// E_i ~ Exp(1) (the ziggurat: no logarithm). Calls `point(rng, u_n)` for each point in order
/// (which draws the point's marks from the same `rng`) until u_n passes `u_max` or `limit`
/// points were made; returns (points made, the last u_n ≤ `u_max`, 0 if none).
///
/// Bounded: each step adds an Exp(1) and the caller's `u_max` = λπR² is finite (a disk).
pub(crate) fn ordered_points<R: Rng + ?Sized>(
    rng: &mut R,
    u_max: f64,
    limit: usize,
    mut point: impl FnMut(&mut R, f64),
) -> (usize, f64) {
    let mut u = 0.0;
    let mut last = 0.0;
    let mut made = 0;
    while made < limit {
        u += rng.sample::<f64, _>(Exp1);
        if u > u_max {
            break;
        }
        point(rng, u);
        last = u;
        made += 1;
    }
    (made, last)
}
