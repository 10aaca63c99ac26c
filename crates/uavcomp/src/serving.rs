//! The swarm that tracks the user serves it: control and communication in one time-domain
//! simulation (Issue 13; `docs/model.md`, "Swarm serving a moving user").
//!
//! One **drop**: the marked PPP of the network ([`stochgeo::sampling::sample_disk`]) on the
//! disk centred at the user's start (the origin); the user's CoMP set — its k nearest UAVs by
//! horizontal distance, as in Section II — is the swarm, its nearest UAV the leader; every other
//! UAV hovers where it was drawn and interferes. The user moves ([`Motion`]); at each output
//! time the SIR of the user is computed for three [`Strategy`]s on the same drop and the same
//! fading (common random numbers):
//! * [`Strategy::Hover`] — no tracking: the swarm stays where it was;
//! * [`Strategy::Reselect`] — the user switches to its current k nearest UAVs at every output
//!   time (the idealised static-CoMP assumption), handovers counted;
//! * [`Strategy::Track`] — the paper's impulsive tracking (Section IV, [`control::Tracking`])
//!   with the formation offsets taken from the CoMP set's own geometry.
//!
//! The SIR is the engine's and the analysis' coherent-CoMP SIR (`Eq: SIR`):
//! S = (Σ_{Φ0} d_i^{−α/2}‖h_i‖)², I = Σ_{∉Φ0} d_j^{−α}|g_j|², with independent serving amplitudes
//! ‖h‖ (Nakagami-m, spread Ω) and interference gains |g|² ~ Gamma(m, Ω/m) per UAV, redrawn at
//! every coherence interval. The path gain comes from a [`Channel`], so that a channel with
//! LoS/NLoS states or noise can be plugged in (SINR = S / (I + N)).
//!
//! [`run`] is the Monte Carlo over drops, chunked like the engine: [`CHUNK`] drops per chunk,
//! one `ChaCha8Rng` stream per chunk (`seed_from_u64(seed)`, `set_stream(chunk)`), per-chunk
//! results merged in chunk order — byte-identical for any thread count.
//!
//! ```
//! use uavcomp::serving::{Motion, ServingConfig, Strategy, run};
//! use uavcomp::stochgeo::Network;
//! let net = Network::builder().k(2).build().unwrap();
//! let cfg = ServingConfig::builder(net)
//!     .motion(Motion::Straight { speed: 10.0 })
//!     .horizon(2.0)
//!     .output_interval(0.5)
//!     .thresholds_db(vec![0.0])
//!     .build()
//!     .unwrap();
//! let est = run(&cfg, 16, 1, &|_, _| {}).unwrap();
//! let (p, ci) = est.time_averaged_coverage(Strategy::Track)[0];
//! assert!(p > 0.0 && p < 1.0 && ci > 0.0);
//! ```

use control::{Graph, Tracking, UePath, Vec3};
use dynamics::Method;
use rand::rngs::ChaCha8Rng;
use rand::{Rng, RngExt, SeedableRng};
use rand_distr::{Distribution, Gamma};
use rayon::prelude::*;
use serde::Serialize;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use stochgeo::{MAX_INTERFERENCE_FREE_PROBABILITY, Network, Region};

use crate::scenarios::{Error, Result};

/// Drops per chunk of [`run`]: each chunk has its own RNG stream (seed, chunk index). Smaller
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
/// Largest number of drops of one [`run`].
pub const MAX_DROPS: u64 = 1 << 40;

/// Edges of the SIR histogram pooled over drops and output times (dB): 1 dB bins on
/// [`SIR_HIST_LO_DB`], [`SIR_HIST_HI_DB`], plus one bin below and one above.
pub const SIR_HIST_LO_DB: f64 = -30.0;
/// Upper edge of the SIR histogram (dB).
pub const SIR_HIST_HI_DB: f64 = 50.0;
const SIR_BINS: usize = 80;

/// The mean power gain of a link (dimensionless; transmit power 1) and the noise power (same
/// unit): the pluggable part of the channel. The small-scale fading stays the network's
/// Nakagami-m.
pub trait Channel: Send + Sync + std::fmt::Debug {
    /// Mean gain of a link from a UAV at squared horizontal distance `r2` (m²) and height `h`
    /// (m) from the user.
    fn path_gain(&self, r2: f64, h: f64) -> f64;
    /// Noise power relative to the unit transmit power (0: interference-limited, the paper's
    /// SIR).
    fn noise(&self) -> f64 {
        0.0
    }
}

/// The paper's channel: path gain d^{−α} with d² = r² + h² (m), no noise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathLoss {
    /// Path-loss exponent α (> 0).
    pub alpha: f64,
}

impl Channel for PathLoss {
    fn path_gain(&self, r2: f64, h: f64) -> f64 {
        (r2 + h * h).powf(-0.5 * self.alpha)
    }
}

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
    fn path<R: Rng + ?Sized>(&self, horizon: f64, rng: &mut R) -> Result<UePath> {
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

    fn index(self) -> usize {
        self as usize
    }
}

fn invalid(name: &'static str, value: f64, valid: &'static str) -> Error {
    Error::InvalidParameter { name, value, valid }
}

/// A validated serving scenario; build it with [`ServingConfig::builder`].
#[derive(Clone, Debug)]
pub struct ServingConfig {
    network: Network,
    channel: Arc<dyn Channel>,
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
/// c = 0.1, vmax = 20 m/s, thresholds −5, 0, 5 dB, the [`PathLoss`] channel of the network's α.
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
    /// Impulse interval τ of the tracking (s) — the paper's Δt_k (the issue's δ).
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
    /// The channel's path gain and noise.
    pub fn channel(mut self, ch: Arc<dyn Channel>) -> Self {
        self.cfg.channel = ch;
        self
    }

    /// Validates and builds.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the parameter, its value and the valid range: a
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
        let noise = c.channel.noise();
        if !(noise >= 0.0 && noise.is_finite()) {
            return Err(invalid("channel noise power", noise, ">= 0 and finite"));
        }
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
        let alpha = network.alpha();
        ServingBuilder {
            cfg: ServingConfig {
                network,
                channel: Arc::new(PathLoss { alpha }),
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

    fn tracking(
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
fn complete_graph(n: usize) -> Result<Graph> {
    let a: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| if i == j { 0.0 } else { 1.0 }).collect())
        .collect();
    Ok(Graph::new(&a, &vec![1.0; n])?)
}

/// The fading of one coherence interval: serving amplitude ‖h‖ and interference gain |g|² per
/// UAV (independent, as in the engine).
struct Fading {
    amp: Vec<f64>,
    gain: Vec<f64>,
}

impl Fading {
    fn draw<R: Rng + ?Sized>(&mut self, g: &Gamma<f64>, n: usize, rng: &mut R) {
        self.amp.clear();
        self.gain.clear();
        for _ in 0..n {
            self.amp.push(g.sample(rng).sqrt());
            self.gain.push(g.sample(rng));
        }
    }
}

/// Everything one drop produces.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DropOutcome {
    /// UAVs in the drop.
    pub uavs: usize,
    /// The user's positions at the output times (m).
    pub ue: Vec<[f64; 2]>,
    /// SINR (linear) per strategy ([`Strategy::ALL`] order) and output time; 0 for a drop with
    /// fewer than k UAVs (an outage), +∞ with no interferer and no noise.
    pub sir: [Vec<f64>; 3],
    /// Coverage conditional on the geometry at each output time, per strategy, time and
    /// threshold: the fraction of `fading_draws` independent fading draws covered (empty when
    /// none were asked for).
    pub conditional: [Vec<Vec<f64>>; 3],
    /// Handovers per strategy: UAVs replaced in the serving set over the horizon.
    pub handovers: [u64; 3],
    /// Impulses applied by the tracking (0 for the others).
    pub impulses: u64,
    /// Impulsive control effort Σ‖Δv‖²/τ of the tracking swarm (m²/s³; 0 for the others,
    /// whose UAVs do not move).
    pub effort: f64,
    /// Largest horizontal distance between the tracking leader's position and its reference
    /// (the user plus the leader's offset) over the output times (m).
    pub max_leader_error: f64,
}

/// A strategy's serving set at one time: indices, membership flags, and the swarm's own path
/// gains when it has moved (tracking).
type ServingSet<'a> = (&'a [usize], &'a [bool], Option<&'a [f64]>);

/// The SINR of one serving set at one time.
fn sinr(
    serving: &[usize],
    is_serving: &[bool],
    path: &[f64],
    swarm_path: Option<&[f64]>,
    f: &Fading,
    noise: f64,
) -> f64 {
    let mut t = 0.0;
    for (s, &i) in serving.iter().enumerate() {
        let p = swarm_path.map_or(path[i], |sp| sp[s]);
        t += p.sqrt() * f.amp[i];
    }
    let mut int = noise;
    for (j, (&p, &g)) in path.iter().zip(&f.gain).enumerate() {
        if !is_serving[j] {
            int += p * g;
        }
    }
    t * t / int
}

/// The k nearest of `r2` (squared horizontal distances) in increasing (r², index) order.
fn k_nearest(r2: &[f64], k: usize, out: &mut Vec<usize>) {
    out.clear();
    out.extend(0..r2.len());
    let by = |a: &usize, b: &usize| r2[*a].total_cmp(&r2[*b]).then(a.cmp(b));
    if k < out.len() {
        out.select_nth_unstable_by(k - 1, by);
        out.truncate(k);
    }
    out.sort_unstable_by(by);
}

/// Simulates one drop (`rng` is the drop's stream: network, then motion, then fading).
/// `fading_draws` > 0 adds the coverage conditional on the geometry by that many extra fading
/// draws per output time (common to the three strategies).
///
/// # Errors
/// A tracking simulation that fails (not expected for a validated configuration).
pub fn simulate_drop<R: Rng + ?Sized>(
    cfg: &ServingConfig,
    fading_draws: usize,
    rng: &mut R,
) -> Result<DropOutcome> {
    let net = &cfg.network;
    let k = net.k();
    let mut uavs = stochgeo::sampling::sample_disk(net, rng)?;
    // Nearest first (horizontal distance to the start), ties by draw order: the CoMP set of
    // the start is uavs[..k].
    uavs.sort_by(|a, b| (a.x * a.x + a.y * a.y).total_cmp(&(b.x * b.x + b.y * b.y)));
    let path = cfg.motion.path(cfg.horizon, rng)?;
    let times = &cfg.times;
    let ue: Vec<[f64; 2]> = times.iter().map(|&t| path.state(t).0).collect();
    let n = uavs.len();
    let nt = times.len();
    let mut out = DropOutcome {
        uavs: n,
        ue,
        sir: [vec![0.0; nt], vec![0.0; nt], vec![0.0; nt]],
        conditional: [vec![], vec![], vec![]],
        handovers: [0; 3],
        impulses: 0,
        effort: 0.0,
        max_leader_error: 0.0,
    };
    if n < k {
        if fading_draws > 0 {
            let th = cfg.thresholds_db.len();
            out.conditional = std::array::from_fn(|_| vec![vec![0.0; th]; nt]);
        }
        return Ok(out);
    }
    // The swarm: the CoMP set of the start, leader = the nearest.
    let p: Vec<Vec3> = uavs[..k].iter().map(|u| [u.x, u.y, u.h]).collect();
    let offsets: Vec<Vec3> = p[1..]
        .iter()
        .map(|q| [q[0] - p[0][0], q[1] - p[0][1], q[2] - p[0][2]])
        .collect();
    let followers = if k > 1 {
        Some((complete_graph(k - 1)?, offsets))
    } else {
        None
    };
    let tracking = cfg.tracking(path.clone(), p[0], followers)?;
    let init: Vec<(Vec3, Vec3)> = p.iter().map(|q| (*q, [0.0; 3])).collect();
    let run = tracking.simulate(
        &init,
        cfg.horizon,
        cfg.dt_out,
        &Method::Rk4 {
            dt: cfg.tau.min(0.05),
        },
    )?;
    if run.samples.len() != nt * k {
        return Err(invalid(
            "recorded tracking samples",
            run.samples.len() as f64,
            "one per agent and output time",
        ));
    }
    out.impulses = run.impulses as u64;
    out.effort = run.impulse_effort;
    let f = net.fading();
    let gamma = Gamma::new(f.m, f.omega / f.m).map_err(|_| invalid("Nakagami m", f.m, ">= 0.5"))?;
    let noise = cfg.channel.noise();
    let thr: Vec<f64> = cfg
        .thresholds_db
        .iter()
        .map(|d| 10f64.powf(d / 10.0))
        .collect();
    let mut fading = Fading {
        amp: vec![],
        gain: vec![],
    };
    let mut extra = Fading {
        amp: vec![],
        gain: vec![],
    };
    let mut block = u64::MAX;
    let start: Vec<usize> = (0..k).collect();
    let mut is_start = vec![false; n];
    for &i in &start {
        is_start[i] = true;
    }
    let mut reselect: Vec<usize> = start.clone();
    let mut is_reselect = is_start.clone();
    let mut next = Vec::with_capacity(k);
    let (mut r2, mut gain) = (vec![0.0; n], vec![0.0; n]);
    let mut swarm_gain = vec![0.0; k];
    if fading_draws > 0 {
        out.conditional = std::array::from_fn(|_| Vec::with_capacity(nt));
    }
    for (j, &t) in times.iter().enumerate() {
        let b = (t / cfg.coherence + 1e-9).floor() as u64;
        if b != block {
            fading.draw(&gamma, n, rng);
            block = b;
        }
        let u = out.ue[j];
        for (i, x) in uavs.iter().enumerate() {
            r2[i] = (x.x - u[0]).powi(2) + (x.y - u[1]).powi(2);
            gain[i] = cfg.channel.path_gain(r2[i], x.h);
        }
        let samples = &run.samples[j * k..(j + 1) * k];
        for (s, a) in samples.iter().enumerate() {
            swarm_gain[s] = cfg
                .channel
                .path_gain((a.x[0] - u[0]).powi(2) + (a.x[1] - u[1]).powi(2), a.x[2]);
        }
        let lead = &samples[0];
        let (g, _) = path.state(t);
        let e = (lead.x[0] - g[0] - p[0][0]).hypot(lead.x[1] - g[1] - p[0][1]);
        out.max_leader_error = out.max_leader_error.max(e);
        k_nearest(&r2, k, &mut next);
        if j > 0 {
            out.handovers[Strategy::Reselect.index()] +=
                next.iter().filter(|&&i| !is_reselect[i]).count() as u64;
        }
        for &i in &reselect {
            is_reselect[i] = false;
        }
        std::mem::swap(&mut reselect, &mut next);
        for &i in &reselect {
            is_reselect[i] = true;
        }
        let sets: [ServingSet<'_>; 3] = [
            (&start, &is_start, None),
            (&reselect, &is_reselect, None),
            (&start, &is_start, Some(&swarm_gain)),
        ];
        for (s, (set, flags, sp)) in sets.iter().enumerate() {
            out.sir[s][j] = sinr(set, flags, &gain, *sp, &fading, noise);
        }
        if fading_draws > 0 {
            let mut cov = [
                vec![0u64; thr.len()],
                vec![0u64; thr.len()],
                vec![0u64; thr.len()],
            ];
            for _ in 0..fading_draws {
                extra.draw(&gamma, n, rng);
                for (s, (set, flags, sp)) in sets.iter().enumerate() {
                    let x = sinr(set, flags, &gain, *sp, &extra, noise);
                    for (c, &g) in cov[s].iter_mut().zip(&thr) {
                        *c += u64::from(x > g);
                    }
                }
            }
            for s in 0..3 {
                out.conditional[s].push(
                    cov[s]
                        .iter()
                        .map(|&c| c as f64 / fading_draws as f64)
                        .collect(),
                );
            }
        }
    }
    Ok(out)
}

/// Mergeable statistics of one strategy over drops.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StrategyStats {
    /// Drops covered per output time and threshold.
    covered: Vec<Vec<u64>>,
    /// Σ over drops of the number of covered output times, per threshold.
    time_covered: Vec<u64>,
    /// Σ over drops of its square, per threshold.
    time_covered2: Vec<u128>,
    /// Σ over rate drops of ln(1 + SINR) per output time (nats).
    rate_t: Vec<f64>,
    /// Σ over rate drops of the time-averaged rate, and of its square.
    rate_sum: f64,
    rate_sum2: f64,
    handovers: u64,
    impulses: u64,
    effort: f64,
    sir_hist: Vec<u64>,
}

impl StrategyStats {
    fn new(nt: usize, nth: usize) -> Self {
        Self {
            covered: vec![vec![0; nth]; nt],
            time_covered: vec![0; nth],
            time_covered2: vec![0; nth],
            rate_t: vec![0.0; nt],
            rate_sum: 0.0,
            rate_sum2: 0.0,
            handovers: 0,
            impulses: 0,
            effort: 0.0,
            sir_hist: vec![0; SIR_BINS + 2],
        }
    }

    fn merge(&mut self, o: &Self) {
        for (a, b) in self.covered.iter_mut().zip(&o.covered) {
            for (x, y) in a.iter_mut().zip(b) {
                *x += y;
            }
        }
        for (a, b) in self.time_covered.iter_mut().zip(&o.time_covered) {
            *a += b;
        }
        for (a, b) in self.time_covered2.iter_mut().zip(&o.time_covered2) {
            *a += b;
        }
        for (a, b) in self.rate_t.iter_mut().zip(&o.rate_t) {
            *a += b;
        }
        self.rate_sum += o.rate_sum;
        self.rate_sum2 += o.rate_sum2;
        self.handovers += o.handovers;
        self.impulses += o.impulses;
        self.effort += o.effort;
        for (a, b) in self.sir_hist.iter_mut().zip(&o.sir_hist) {
            *a += b;
        }
    }
}

/// Monte Carlo result of [`run`]: per strategy, coverage and rate over time, time-averaged
/// coverage and rate with 95 % intervals over drops, handovers, impulses, effort, the SIR
/// histogram.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ServingEstimate {
    /// Output times (s).
    pub times: Vec<f64>,
    /// Thresholds (dB).
    pub thresholds_db: Vec<f64>,
    /// Drops simulated.
    pub drops: u64,
    /// Drops with fewer than k UAVs (outages at every time for every strategy).
    pub short_drops: u64,
    /// Drops with at least one interferer, over which the rate is averaged (short drops count
    /// with rate 0; drops with exactly k UAVs, whose rate is infinite, are left out).
    pub rate_drops: u64,
    /// P(N ≤ k) of the network: the rate is reported only when it is at most
    /// [`MAX_INTERFERENCE_FREE_PROBABILITY`].
    interference_free_probability: f64,
    stats: [StrategyStats; 3],
}

const Z95: f64 = 1.959_963_984_540_054;

impl ServingEstimate {
    fn new(cfg: &ServingConfig) -> Self {
        let (nt, nth) = (cfg.times.len(), cfg.thresholds_db.len());
        Self {
            times: cfg.times.clone(),
            thresholds_db: cfg.thresholds_db.clone(),
            drops: 0,
            short_drops: 0,
            rate_drops: 0,
            interference_free_probability: cfg.network.at_most_probability(cfg.network.k()),
            stats: std::array::from_fn(|_| StrategyStats::new(nt, nth)),
        }
    }

    fn add(&mut self, d: &DropOutcome, k: usize, thr: &[f64]) {
        self.drops += 1;
        let short = d.uavs < k;
        self.short_drops += u64::from(short);
        let rate_drop = d.uavs != k;
        self.rate_drops += u64::from(rate_drop);
        let nt = self.times.len() as f64;
        for (s, st) in self.stats.iter_mut().enumerate() {
            let mut rate = 0.0;
            for (j, &x) in d.sir[s].iter().enumerate() {
                for (c, &g) in st.covered[j].iter_mut().zip(thr) {
                    *c += u64::from(x > g);
                }
                if rate_drop {
                    let r = x.ln_1p();
                    st.rate_t[j] += r;
                    rate += r;
                }
                let db = 10.0 * x.log10();
                let bin = if db.is_nan() || db < SIR_HIST_LO_DB {
                    0
                } else if db >= SIR_HIST_HI_DB {
                    SIR_BINS + 1
                } else {
                    1 + ((db - SIR_HIST_LO_DB) as usize).min(SIR_BINS - 1)
                };
                st.sir_hist[bin] += 1;
            }
            for (i, &g) in thr.iter().enumerate() {
                let c = d.sir[s].iter().filter(|&&x| x > g).count() as u64;
                st.time_covered[i] += c;
                st.time_covered2[i] += u128::from(c) * u128::from(c);
            }
            if rate_drop {
                let r = rate / nt;
                st.rate_sum += r;
                st.rate_sum2 += r * r;
            }
            st.handovers += d.handovers[s];
        }
        let track = &mut self.stats[Strategy::Track.index()];
        track.impulses += d.impulses;
        track.effort += d.effort;
    }

    fn merge(&mut self, o: &Self) {
        self.drops += o.drops;
        self.short_drops += o.short_drops;
        self.rate_drops += o.rate_drops;
        for (a, b) in self.stats.iter_mut().zip(&o.stats) {
            a.merge(b);
        }
    }

    fn st(&self, s: Strategy) -> &StrategyStats {
        &self.stats[s.index()]
    }

    /// Coverage P(SINR(t) > γ) per output time and threshold, with the half-width of its 95 %
    /// (normal) interval over drops.
    pub fn coverage_over_time(&self, s: Strategy) -> Vec<Vec<(f64, f64)>> {
        let n = self.drops as f64;
        self.st(s)
            .covered
            .iter()
            .map(|row| {
                row.iter()
                    .map(|&c| {
                        let p = c as f64 / n;
                        (p, Z95 * (p * (1.0 - p) / n).sqrt())
                    })
                    .collect()
            })
            .collect()
    }

    /// Time-averaged coverage per threshold: the mean over drops of the fraction of output
    /// times covered, with the half-width of its 95 % interval (CLT over drops, which are
    /// independent; the output times within a drop are not).
    pub fn time_averaged_coverage(&self, s: Strategy) -> Vec<(f64, f64)> {
        let n = self.drops as f64;
        let nt = self.times.len() as f64;
        let st = self.st(s);
        st.time_covered
            .iter()
            .zip(&st.time_covered2)
            .map(|(&a, &b)| {
                let m = a as f64 / (n * nt);
                let m2 = b as f64 / (n * nt * nt);
                let var = (m2 - m * m).max(0.0) * n / (n - 1.0).max(1.0);
                (m, Z95 * (var / n).sqrt())
            })
            .collect()
    }

    /// Mean rate E[ln(1 + SINR(t))] per output time (nats), or `None` when drops without
    /// interferer are too likely (P(N ≤ k) > [`MAX_INTERFERENCE_FREE_PROBABILITY`]).
    pub fn rate_over_time(&self, s: Strategy) -> Option<Vec<f64>> {
        self.rate_reportable().then(|| {
            let n = self.rate_drops as f64;
            self.st(s).rate_t.iter().map(|r| r / n).collect()
        })
    }

    /// Time-averaged rate (nats) with the half-width of its 95 % interval over drops, or `None`
    /// as for [`Self::rate_over_time`].
    pub fn time_averaged_rate(&self, s: Strategy) -> Option<(f64, f64)> {
        self.rate_reportable().then(|| {
            let n = self.rate_drops as f64;
            let st = self.st(s);
            let m = st.rate_sum / n;
            let var = (st.rate_sum2 / n - m * m).max(0.0) * n / (n - 1.0).max(1.0);
            (m, Z95 * (var / n).sqrt())
        })
    }

    fn rate_reportable(&self) -> bool {
        self.rate_drops > 0
            && self.interference_free_probability <= MAX_INTERFERENCE_FREE_PROBABILITY
    }

    /// Mean handovers per drop (UAVs replaced in the serving set over the horizon).
    pub fn handovers_per_drop(&self, s: Strategy) -> f64 {
        self.st(s).handovers as f64 / self.drops as f64
    }

    /// Mean impulses applied per drop (the tracking's messages; 0 for the others).
    pub fn impulses_per_drop(&self, s: Strategy) -> f64 {
        self.st(s).impulses as f64 / self.drops as f64
    }

    /// Mean impulsive control effort per drop Σ‖Δv‖²/τ (m²/s³; 0 for the static strategies).
    pub fn effort_per_drop(&self, s: Strategy) -> f64 {
        self.st(s).effort / self.drops as f64
    }

    /// SIR histogram pooled over drops and output times: (lower edge dB, upper edge dB, count),
    /// the first bin from −∞ and the last to +∞.
    pub fn sir_histogram(&self, s: Strategy) -> Vec<(f64, f64, u64)> {
        self.st(s)
            .sir_hist
            .iter()
            .enumerate()
            .map(|(i, &c)| {
                let lo = if i == 0 {
                    f64::NEG_INFINITY
                } else {
                    SIR_HIST_LO_DB + (i - 1) as f64
                };
                let hi = if i == SIR_BINS + 1 {
                    f64::INFINITY
                } else {
                    SIR_HIST_LO_DB + i as f64
                };
                (lo, hi, c)
            })
            .collect()
    }

    /// The q-quantile (0 < q < 1) of the pooled SIR (dB) from the histogram, to 1 dB.
    pub fn sir_quantile_db(&self, s: Strategy, q: f64) -> f64 {
        let h = &self.st(s).sir_hist;
        let total: u64 = h.iter().sum();
        let target = (q.clamp(0.0, 1.0) * total as f64).ceil() as u64;
        let mut acc = 0;
        for (i, &c) in h.iter().enumerate() {
            acc += c;
            if acc >= target.max(1) {
                return if i == 0 {
                    f64::NEG_INFINITY
                } else if i == SIR_BINS + 1 {
                    f64::INFINITY
                } else {
                    SIR_HIST_LO_DB + i as f64 - 0.5
                };
            }
        }
        f64::NAN
    }
}

fn chunk_rng(seed: u64, chunk: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(chunk);
    r
}

/// Chunks evaluated in parallel before their results are folded (in chunk order) into the
/// total: memory independent of the number of drops.
const BATCH: u64 = 64;

/// Monte Carlo over `drops` drops on the current rayon pool. Drop i of chunk c uses stream c
/// of `seed` (after the chunk's previous drops); chunk results are merged in chunk order, so
/// the result is byte-identical for any pool size. `progress(done, total)` is called after each
/// chunk (from worker threads).
///
/// # Errors
/// Zero drops or more than [`MAX_DROPS`]; a failed tracking simulation.
pub fn run(
    cfg: &ServingConfig,
    drops: u64,
    seed: u64,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<ServingEstimate> {
    if drops == 0 || drops > MAX_DROPS {
        return Err(invalid("drops", drops as f64, "in [1, MAX_DROPS = 2^40]"));
    }
    let k = cfg.network.k();
    let thr: Vec<f64> = cfg
        .thresholds_db
        .iter()
        .map(|d| 10f64.powf(d / 10.0))
        .collect();
    let chunks = drops.div_ceil(CHUNK);
    let done = AtomicU64::new(0);
    let mut total = ServingEstimate::new(cfg);
    let mut first = 0;
    while first < chunks {
        let last = (first + BATCH).min(chunks);
        let part: Vec<Result<ServingEstimate>> = (first..last)
            .into_par_iter()
            .map(|c| {
                let mut rng = chunk_rng(seed, c);
                let n = CHUNK.min(drops - c * CHUNK);
                let mut est = ServingEstimate::new(cfg);
                for _ in 0..n {
                    let d = simulate_drop(cfg, 0, &mut rng)?;
                    est.add(&d, k, &thr);
                }
                progress(done.fetch_add(n, Ordering::Relaxed) + n, drops);
                Ok(est)
            })
            .collect();
        for p in part {
            total.merge(&p?);
        }
        first = last;
    }
    Ok(total)
}

/// One drop of the scenario with its own stream (`seed`, stream 0) and `fading_draws` extra
/// fading draws per output time for the conditional coverage: the trajectory of Fig. "serving
/// over time".
///
/// # Errors
/// As [`simulate_drop`].
pub fn trace(cfg: &ServingConfig, seed: u64, fading_draws: usize) -> Result<DropOutcome> {
    simulate_drop(cfg, fading_draws, &mut chunk_rng(seed, 0))
}
