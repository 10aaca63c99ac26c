//! The serving scenario's parameters: the user's motion, the strategies, the tracking and the
//! output schedule, validated once by [`ServingBuilder::build`].

use control::{Graph, Tracking, UePath, Vec3};
use montecarlo::DropSampler;
use rand::{Rng, RngExt};
use serde::Serialize;
use stochgeo::{Network, Region};

use crate::error::{Result, invalid};

/// Drops per chunk of [`run`](crate::run): each chunk has its own RNG stream (seed, chunk index). Smaller
/// than the engine's [`montecarlo::CHUNK`] (4096) because one drop here is a whole trajectory
/// (hundreds of SIR evaluations and a tracking simulation), so that a quick run still spreads
/// over the threads.
pub const CHUNK: u64 = 8;

/// Radius R₀ of Q₀ for the serving swarm (m): the case study's R₀ = 0 ("every impulse acts"),
/// raised to 1 µm so that the rounding of p_i − (p_i − p_0) − p_0 (≈ 1e-13 m) in a swarm that is
/// exactly in formation does not count as an error that needs an impulse.
pub const R0: f64 = 1e-6;

/// Largest user speed accepted (m/s).
pub const MAX_SPEED: f64 = 100.0;
/// Largest horizon accepted (s).
pub const MAX_HORIZON: f64 = 3600.0;
/// Largest number of output times per drop.
pub const MAX_OUTPUTS: usize = 100_000;
/// Largest number of impulses per drop (horizon / τ).
pub const MAX_IMPULSES: f64 = 2e6;
/// Largest mean number of UAVs per drop λπR² (bounds the memory of one drop).
pub const MAX_MEAN_UAVS: f64 = 1e5;
/// Largest number of drops of one [`run`](crate::run).
pub const MAX_DROPS: u64 = 1 << 40;

/// Edges of the SIR histogram pooled over drops and output times (dB): 1 dB bins on
/// [`SIR_HIST_LO_DB`], [`SIR_HIST_HI_DB`], plus one bin below and one above.
pub const SIR_HIST_LO_DB: f64 = -30.0;
/// Upper edge of the SIR histogram (dB).
pub const SIR_HIST_HI_DB: f64 = 50.0;
pub(crate) const SIR_BINS: usize = 80;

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

    fn validate(&self) -> Result<()> {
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

/// The three ways of serving the moving user, evaluated on common random numbers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, serde::Deserialize)]
pub enum Strategy {
    /// No tracking: the CoMP set of the start keeps serving from where it was.
    Hover,
    /// Re-selection: the current k nearest UAVs (by horizontal distance) at every output time.
    Reselect,
    /// The paper's impulsive swarm tracking of the CoMP set of the start.
    Track,
}

impl Strategy {
    /// All strategies, in the order of every per-strategy array.
    pub const ALL: [Self; 3] = [Self::Hover, Self::Reselect, Self::Track];

    /// Stable name: `hover`, `reselect`, `track`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Hover => "hover",
            Self::Reselect => "reselect",
            Self::Track => "track",
        }
    }

    pub(crate) fn index(self) -> usize {
        self as usize
    }
}

/// A validated serving scenario; build it with [`ServingConfig::builder`].
#[derive(Clone, Debug)]
pub struct ServingConfig {
    network: Network,
    motion: Motion,
    horizon: f64,
    dt_out: f64,
    coherence: f64,
    tau: f64,
    delta_x: f64,
    delta_v: f64,
    c: f64,
    vmax: f64,
    thresholds_db: Vec<f64>,
    times: Vec<f64>,
}

/// Unchecked parameters of a [`ServingConfig`].
///
/// Defaults: the zigzag at 10 m/s, horizon 40 s, output every 0.1 s, fading coherence
/// interval 0.1 s, the tracking case study's τ = 0.02 s, δx^max = 0.2 m, δv^max = 0.2 m/s,
/// c = 0.1, vmax = 20 m/s, thresholds −5, 0, 5 dB. The links are the network's own: its
/// channel (link states, path gains, fading, antennas, noise, association) through the Monte
/// Carlo engine's link model.
#[derive(Clone, Debug)]
pub struct ServingBuilder {
    cfg: ServingConfig,
}

impl ServingBuilder {
    /// The user's motion.
    pub fn motion(mut self, m: Motion) -> Self {
        self.cfg.motion = m;
        self
    }
    /// Simulated time (s), > 0, at most [`MAX_HORIZON`], a multiple of the output interval.
    pub fn horizon(mut self, t: f64) -> Self {
        self.cfg.horizon = t;
        self
    }
    /// Output interval (s): the SIR is evaluated at 0, dt, 2dt, …
    pub fn output_interval(mut self, dt: f64) -> Self {
        self.cfg.dt_out = dt;
        self
    }
    /// Fading coherence interval (s): the fading is redrawn whenever ⌊t / T_c⌋ changes.
    pub fn coherence(mut self, t: f64) -> Self {
        self.cfg.coherence = t;
        self
    }
    /// Impulse interval τ of the tracking (s) — the paper's Δt_k (the δ).
    pub fn tau(mut self, tau: f64) -> Self {
        self.cfg.tau = tau;
        self
    }
    /// Tracking saturation per component and impulse: δx^max (m), δv^max (m/s).
    pub fn saturation(mut self, dx: f64, dv: f64) -> Self {
        self.cfg.delta_x = dx;
        self.cfg.delta_v = dv;
        self
    }
    /// Consensus gain between impulses (1/s², 1/s).
    pub fn consensus_gain(mut self, c: f64) -> Self {
        self.cfg.c = c;
        self
    }
    /// UAV speed limit between impulses (m/s).
    pub fn vmax(mut self, v: f64) -> Self {
        self.cfg.vmax = v;
        self
    }
    /// Coverage thresholds (dB), finite, at least one.
    pub fn thresholds_db(mut self, t: Vec<f64>) -> Self {
        self.cfg.thresholds_db = t;
        self
    }
    /// Validates and builds.
    ///
    /// # Errors
    /// [`crate::Error::InvalidParameter`] naming the parameter, its value and the valid range: a
    /// network on the plane or with λπR² above [`MAX_MEAN_UAVS`], a bad motion, horizon,
    /// output or coherence interval, thresholds, or tracking parameter (checked by building
    /// the tracking of a lone leader).
    pub fn build(mut self) -> Result<ServingConfig> {
        let c = &self.cfg;
        if c.network.region() == Region::Plane {
            return Err(invalid(
                "region radius (m)",
                f64::INFINITY,
                "finite: the drop is sampled on a disk",
            ));
        }
        if c.network.mean_count() > MAX_MEAN_UAVS {
            return Err(invalid(
                "mean UAV count λπR²",
                c.network.mean_count(),
                "<= MAX_MEAN_UAVS = 1e5",
            ));
        }
        c.motion.validate()?;
        if !(c.horizon > 0.0 && c.horizon <= MAX_HORIZON) {
            return Err(invalid(
                "horizon (s)",
                c.horizon,
                "in (0, MAX_HORIZON = 3600]",
            ));
        }
        if !(c.dt_out > 0.0 && c.dt_out.is_finite()) {
            return Err(invalid("output interval (s)", c.dt_out, "> 0 and finite"));
        }
        let steps = c.horizon / c.dt_out;
        if steps > MAX_OUTPUTS as f64 || (steps - steps.round()).abs() > 1e-9 * steps.max(1.0) {
            return Err(invalid(
                "horizon / output interval",
                steps,
                "an integer <= MAX_OUTPUTS = 1e5",
            ));
        }
        if !(c.coherence > 0.0 && c.coherence.is_finite()) {
            return Err(invalid(
                "coherence interval (s)",
                c.coherence,
                "> 0 and finite",
            ));
        }
        if !(c.tau > 0.0 && c.horizon / c.tau <= MAX_IMPULSES) {
            return Err(invalid(
                "impulse interval τ (s)",
                c.tau,
                "> 0 with horizon / τ <= MAX_IMPULSES = 2e6",
            ));
        }
        if c.thresholds_db.is_empty() {
            return Err(invalid("number of thresholds", 0.0, ">= 1"));
        }
        if let Some(t) = c.thresholds_db.iter().find(|t| !t.is_finite()) {
            return Err(invalid("threshold (dB)", *t, "finite"));
        }
        DropSampler::new(&self.cfg.network)?;
        self.cfg
            .tracking(UePath::stationary([0.0, 0.0])?, [0.0, 0.0, 100.0], None)?;
        self.cfg.times = control::output_times(self.cfg.horizon, self.cfg.dt_out)?;
        Ok(self.cfg)
    }
}

impl ServingConfig {
    /// A scenario on `network` (which must be on a disk; its k is the CoMP set size); see
    /// [`ServingBuilder`] for the defaults.
    pub fn builder(network: Network) -> ServingBuilder {
        ServingBuilder {
            cfg: ServingConfig {
                network,
                motion: Motion::Zigzag { speed: 10.0 },
                horizon: 40.0,
                dt_out: 0.1,
                coherence: 0.1,
                tau: 0.02,
                delta_x: 0.2,
                delta_v: 0.2,
                c: 0.1,
                vmax: 20.0,
                thresholds_db: vec![-5.0, 0.0, 5.0],
                times: vec![],
            },
        }
    }

    /// A builder starting from this configuration.
    pub fn to_builder(&self) -> ServingBuilder {
        ServingBuilder { cfg: self.clone() }
    }
    /// The network.
    pub fn network(&self) -> &Network {
        &self.network
    }
    /// Simulated time (s).
    pub fn horizon(&self) -> f64 {
        self.horizon
    }
    /// Output interval (s).
    pub fn output_interval(&self) -> f64 {
        self.dt_out
    }
    /// The user's motion.
    pub fn motion(&self) -> Motion {
        self.motion
    }
    /// Output times (s).
    pub fn times(&self) -> &[f64] {
        &self.times
    }
    /// Coverage thresholds (dB).
    pub fn thresholds_db(&self) -> &[f64] {
        &self.thresholds_db
    }
    /// Impulse interval τ (s).
    pub fn tau(&self) -> f64 {
        self.tau
    }
    /// Fading coherence interval (s).
    pub fn coherence(&self) -> f64 {
        self.coherence
    }

    pub(crate) fn tracking(
        &self,
        ue: UePath,
        leader_offset: Vec3,
        followers: Option<(Graph, Vec<Vec3>)>,
    ) -> Result<Tracking> {
        let mut b = Tracking::builder(ue)
            .c(self.c)
            .vmax(self.vmax)
            .tau(self.tau)
            .saturation(self.delta_x, self.delta_v)
            .r0(R0)
            .leader_offset(leader_offset);
        if let Some((g, o)) = followers {
            b = b.followers(g, o);
        }
        Ok(b.build()?)
    }
}

/// The followers' graph of a swarm of `n` followers: complete, unit weights, every follower
/// pinned (pinning is unused by the tracking law; the graph only carries the consensus, which
/// vanishes for a swarm that starts in formation).
pub(crate) fn complete_graph(n: usize) -> Result<Graph> {
    let a: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| if i == j { 0.0 } else { 1.0 }).collect())
        .collect();
    Ok(Graph::new(&a, &vec![1.0; n])?)
}
