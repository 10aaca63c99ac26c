//! The serving scenario's parameters: the user's motion, the strategies, the tracking and the
//! output schedule, validated once by [`ServingBuilder::build`].

use control::{Graph, Tracking, UePath, Vec3};
use montecarlo::DropSampler;
use serde::Serialize;
use stochgeo::{Network, Region};

use crate::error::{Result, invalid};
use crate::field::{Field, Interferers, MAX_MEAN_UAVS, check_extended_count, user_reach};
use crate::links::{Blockage, DEFAULT_CARRIER_HZ, Fading, UMA_LOS_CORRELATION_DISTANCE};
use crate::motion::Motion;

/// Drops per chunk of [`run`](crate::run): each chunk has its own RNG stream (seed, chunk index). Smaller
/// than the engine's [`montecarlo::CHUNK`] (4096) because one drop here is a whole trajectory
/// (hundreds of SIR evaluations and a tracking simulation), so that a quick run still spreads
/// over the threads.
pub const CHUNK: u64 = 8;

/// Default radius R₀ of Q₀ for the serving swarm (m): the case study's R₀ = 0 ("every impulse
/// acts"), raised to 1 µm so that the rounding of p_i − (p_i − p_0) − p_0 (≈ 1e-13 m) in a swarm
/// that is exactly in formation does not count as an error that needs an impulse.
pub const R0: f64 = 1e-6;

/// Largest horizon accepted (s).
pub const MAX_HORIZON: f64 = 3600.0;
/// Largest number of output times per drop.
pub const MAX_OUTPUTS: usize = 100_000;
/// Largest number of impulses per drop (horizon / τ).
pub const MAX_IMPULSES: f64 = 2e6;
/// Largest number of drops of one [`run`](crate::run).
pub const MAX_DROPS: u64 = 1 << 40;

/// Edges of the SIR histogram pooled over drops and output times (dB): 1 dB bins on
/// [`SIR_HIST_LO_DB`], [`SIR_HIST_HI_DB`], plus one bin below and one above.
pub const SIR_HIST_LO_DB: f64 = -30.0;
/// Upper edge of the SIR histogram (dB).
pub const SIR_HIST_HI_DB: f64 = 50.0;
pub(crate) const SIR_BINS: usize = 80;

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
    fading: Fading,
    blockage: Blockage,
    field: Field,
    interferers: Interferers,
    tau: f64,
    delta_x: f64,
    delta_v: f64,
    c: f64,
    vmax: f64,
    r0: f64,
    /// The averaging window (s) asked for, if any.
    window: Option<f64>,
    thresholds_db: Vec<f64>,
    times: Vec<f64>,
    /// Each output time's averaging window, and the windows' (start, end) times (s).
    window_of: Vec<usize>,
    windows: Vec<(f64, f64)>,
    /// ρ² of the fading over one output step (Gauss–Markov), fixed by the motion's speed.
    rho2: Option<f64>,
}

/// Unchecked parameters of a [`ServingConfig`].
///
/// Defaults: the zigzag at 10 m/s, horizon 40 s, output every 0.1 s; Gauss–Markov fading at
/// the channel's carrier (its link budget's, else [`DEFAULT_CARRIER_HZ`] = 2 GHz), blockage
/// correlated over [`UMA_LOS_CORRELATION_DISTANCE`] = 50 m, the disk following the user,
/// hovering interferers; the tracking case study's τ = 0.02 s, δx^max = 0.2 m,
/// δv^max = 0.2 m/s, c = 0.1, vmax = 20 m/s, R₀ = [`R0`]; thresholds −5, 0, 5 dB. The links
/// are the network's own: its channel (link states, path gains, fading, antennas, noise,
/// association) through the Monte Carlo engine's link model.
///
/// Independent links on the start's disk (every link redrawn each coherence interval, the
/// interferers on the disk centred at the user's start):
/// `.fading(Fading::Block { coherence }).blockage(Blockage::Independent).field(Field::StartDisk)`.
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
    /// How the links' fading evolves ([`Fading`]).
    pub fn fading(mut self, f: Fading) -> Self {
        self.cfg.fading = f;
        self
    }
    /// How the links' LoS/NLoS states evolve ([`Blockage`]; no effect on one-state channels).
    pub fn blockage(mut self, b: Blockage) -> Self {
        self.cfg.blockage = b;
        self
    }
    /// Which UAVs the user sees ([`Field`]).
    pub fn field(mut self, f: Field) -> Self {
        self.cfg.field = f;
        self
    }
    /// How the UAVs outside the swarm move ([`Interferers`]).
    pub fn interferers(mut self, i: Interferers) -> Self {
        self.cfg.interferers = i;
        self
    }
    /// Radius R₀ of the tracking's Q₀ (m), >= 0: impulses act only on errors beyond it, so R₀
    /// sets how often the swarm communicates.
    pub fn r0(mut self, r0: f64) -> Self {
        self.cfg.r0 = r0;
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
    /// UAV speed limit (m/s), held through the impulses.
    pub fn vmax(mut self, v: f64) -> Self {
        self.cfg.vmax = v;
        self
    }
    /// Length of the windows of the time-averaged curves (s): a multiple of the output
    /// interval, at most the horizon. Default: the largest multiple of the output interval up
    /// to 1 s (at least one interval), capped by the horizon.
    pub fn window(mut self, w: f64) -> Self {
        self.cfg.window = Some(w);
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
    /// network on the plane or with λπR² above [`MAX_MEAN_UAVS`] (with a following disk: of the
    /// disk the user's reach needs), a bad motion, horizon, output interval, fading, blockage,
    /// interferer motion, thresholds, or tracking parameter (checked by building the tracking
    /// of a lone leader).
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
        let w = c.window.unwrap_or_else(|| {
            (c.dt_out * (1.0 / c.dt_out + 1e-9).floor().max(1.0)).min(c.horizon)
        });
        let per = w / c.dt_out;
        if !(w > 0.0 && w <= c.horizon * (1.0 + 1e-12))
            || (per - per.round()).abs() > 1e-9 * per.max(1.0)
            || per.round() < 1.0
        {
            return Err(invalid(
                "averaging window (s)",
                w,
                "a positive multiple of the output interval, at most the horizon",
            ));
        }
        c.fading.validate()?;
        c.blockage.validate()?;
        c.interferers.validate()?;
        if c.field == Field::FollowUser {
            let reach = user_reach(&c.motion, c.horizon) + c.interferers.reach();
            check_extended_count(c.network.lambda_pi(), c.network.radius(), reach)?;
        }
        if !(c.r0 >= 0.0 && c.r0.is_finite()) {
            return Err(invalid("R₀ of Q₀ (m)", c.r0, ">= 0 and finite"));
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
        let nw = ((self.cfg.horizon / w) - 1e-9).ceil().max(1.0) as usize;
        self.cfg.window_of = self
            .cfg
            .times
            .iter()
            .map(|&t| ((t / w + 1e-9).floor() as usize).min(nw - 1))
            .collect();
        self.cfg.windows = (0..nw)
            .map(|i| (i as f64 * w, ((i + 1) as f64 * w).min(self.cfg.horizon)))
            .collect();
        self.cfg.rho2 = self
            .cfg
            .fading
            .power_correlation(self.cfg.motion.speed(), self.cfg.dt_out);
        Ok(self.cfg)
    }
}

impl ServingConfig {
    /// A scenario on `network` (which must be on a disk; its k is the CoMP set size); see
    /// [`ServingBuilder`] for the defaults.
    pub fn builder(network: Network) -> ServingBuilder {
        let carrier_hz = network
            .channel()
            .noise()
            .map_or(DEFAULT_CARRIER_HZ, |n| n.frequency_hz());
        ServingBuilder {
            cfg: ServingConfig {
                network,
                motion: Motion::Zigzag { speed: 10.0 },
                horizon: 40.0,
                dt_out: 0.1,
                fading: Fading::GaussMarkov { carrier_hz },
                blockage: Blockage::Exponential {
                    distance: UMA_LOS_CORRELATION_DISTANCE,
                },
                field: Field::FollowUser,
                interferers: Interferers::Hover,
                tau: 0.02,
                delta_x: 0.2,
                delta_v: 0.2,
                c: 0.1,
                vmax: 20.0,
                r0: R0,
                window: None,
                thresholds_db: vec![-5.0, 0.0, 5.0],
                times: vec![],
                window_of: vec![],
                windows: vec![],
                rho2: None,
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
    /// The averaging windows of the time-averaged curves: (start, end) (s); the last holds the
    /// output time at the horizon.
    pub fn windows(&self) -> &[(f64, f64)] {
        &self.windows
    }
    /// The averaging window of each output time (indices into [`Self::windows`]).
    pub(crate) fn window_of(&self) -> &[usize] {
        &self.window_of
    }
    /// Coverage thresholds (dB).
    pub fn thresholds_db(&self) -> &[f64] {
        &self.thresholds_db
    }
    /// Impulse interval τ (s).
    pub fn tau(&self) -> f64 {
        self.tau
    }
    /// How the links' fading evolves.
    pub fn fading(&self) -> Fading {
        self.fading
    }
    /// How the links' LoS/NLoS states evolve.
    pub fn blockage(&self) -> Blockage {
        self.blockage
    }
    /// Which UAVs the user sees.
    pub fn field(&self) -> Field {
        self.field
    }
    /// How the UAVs outside the swarm move.
    pub fn interferers(&self) -> Interferers {
        self.interferers
    }
    /// Radius R₀ of the tracking's Q₀ (m).
    pub fn r0(&self) -> f64 {
        self.r0
    }
    /// The fading's power correlation ρ² over one output step (`None` for independent
    /// blocks): J₀(2π f_D Δt)² with f_D from the user's speed.
    pub fn power_correlation(&self) -> Option<f64> {
        self.rho2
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
            .r0(self.r0)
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
