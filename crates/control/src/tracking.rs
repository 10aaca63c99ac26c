//! Swarm tracking of a mobile UE (Section IV): continuous consensus between impulses
//! (`Eq: C2-general`), saturated jumps at t_k = kτ (`Eq: C2-impulse`, `Eq: C2-l`).
//!
//! Interpretation of the saturation (`Eq: C2-impulse-e/f`): the printed 0 ≤ Δx ≤ δ^max cannot
//! hold for errors of either sign, so we read it as |Δx_c| ≤ δx^max and |Δv_c| ≤ δv^max per
//! component. Since Δx = −ℓ·e_x, this gives ℓ ≤ δx^max/|e_x,c| and ℓ ≤ δv^max/|e_v,c|, which is
//! `Eq: C2-l` with absolute values; ℓ is further capped at `ell_max` (< 1: a jump never
//! overshoots) and, as `Eq: C2-l` takes the minimum over i, shared by all agents by default so
//! that a jump moves the whole formation rigidly.

use crate::graph::Graph;
use crate::intrinsic::{Intrinsic, Vec3};
use crate::swarm::{AgentSample, initial_state, limit_speed, output_times, pos, vel};
use crate::{Error, Result};
use dynamics::{Method, Problem, System, equidistant, integrate};
use serde::{Deserialize, Serialize};

/// Largest number of legs of a [`UePath`] (bounds every loop over its turns).
pub const MAX_LEGS: usize = 1_000_000;

/// A UE moving at constant speed on the ground plane along straight legs: heading
/// `headings[k]` (rad from the x axis) between `turns[k−1]` and `turns[k]` (s). The zigzag of
/// Section IV-C, a straight line, a waypoint walk and a static UE are all such paths.
///
/// Validated at construction (private fields; deserialised through the same checks).
///
/// ```
/// use uavcomp_control::UePath;
/// let z = UePath::case_study();
/// let c = 0.5f64.sqrt();
/// let (p, _) = z.state(20.0); // the first turn
/// assert!((p[0] - 200.0 * c).abs() < 1e-9 && (p[1] - 200.0 * c).abs() < 1e-9);
/// let (_, v) = z.state(22.0); // heading −45° after it
/// assert!((v[1] + 10.0 * c).abs() < 1e-9);
/// assert!(UePath::new([0.0, 0.0], -1.0, vec![0.0], vec![]).is_err());
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "UePathRaw")]
pub struct UePath {
    start: [f64; 2],
    speed: f64,
    headings: Vec<f64>,
    turns: Vec<f64>,
}

#[derive(Deserialize)]
struct UePathRaw {
    start: [f64; 2],
    speed: f64,
    headings: Vec<f64>,
    turns: Vec<f64>,
}

impl TryFrom<UePathRaw> for UePath {
    type Error = Error;
    fn try_from(r: UePathRaw) -> Result<Self> {
        Self::new(r.start, r.speed, r.headings, r.turns)
    }
}

impl UePath {
    /// A path from `start` (m) at `speed` (m/s, ≥ 0) with `headings` (rad), one more than the
    /// `turns` (s, finite, strictly increasing, > 0).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the offending value.
    pub fn new(start: [f64; 2], speed: f64, headings: Vec<f64>, turns: Vec<f64>) -> Result<Self> {
        if let Some(c) = start.iter().find(|c| !c.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "UE start coordinate (m)",
                value: *c,
                valid: "finite",
            });
        }
        if !(speed >= 0.0 && speed.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "UE speed (m/s)",
                value: speed,
                valid: ">= 0 and finite",
            });
        }
        if headings.len() != turns.len() + 1 || headings.len() > MAX_LEGS {
            return Err(Error::InvalidParameter {
                name: "number of UE headings",
                value: headings.len() as f64,
                valid: "one more than the turn times, at most MAX_LEGS = 1e6",
            });
        }
        if let Some(h) = headings.iter().find(|h| !h.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "UE heading (rad)",
                value: *h,
                valid: "finite",
            });
        }
        let mut prev = 0.0;
        for &t in &turns {
            if !(t.is_finite() && t > prev) {
                return Err(Error::InvalidParameter {
                    name: "UE turn time (s)",
                    value: t,
                    valid: "finite, > 0 and strictly increasing",
                });
            }
            prev = t;
        }
        Ok(Self {
            start,
            speed,
            headings,
            turns,
        })
    }

    /// The case study: from the origin at 10 m/s, headings +45°, −45°, +45°, turns at 20 s and
    /// 25 s.
    pub fn case_study() -> Self {
        Self::zigzag([0.0, 0.0], 10.0).expect("valid case study")
    }

    /// The case study's zigzag (headings +45°, −45°, +45°, turns at 20 s and 25 s) from `start`
    /// (m) at `speed` (m/s).
    ///
    /// # Errors
    /// As [`Self::new`].
    pub fn zigzag(start: [f64; 2], speed: f64) -> Result<Self> {
        let q = std::f64::consts::FRAC_PI_4;
        Self::new(start, speed, vec![q, -q, q], vec![20.0, 25.0])
    }

    /// A straight line from `start` (m) at `speed` (m/s) with `heading` (rad).
    ///
    /// # Errors
    /// As [`Self::new`].
    pub fn straight(start: [f64; 2], speed: f64, heading: f64) -> Result<Self> {
        Self::new(start, speed, vec![heading], vec![])
    }

    /// A static UE at `start` (m).
    ///
    /// # Errors
    /// A non-finite start.
    pub fn stationary(start: [f64; 2]) -> Result<Self> {
        Self::new(start, 0.0, vec![0.0], vec![])
    }

    /// The walk from `start` through `waypoints` (m) at `speed` (m/s, > 0), without pauses,
    /// continuing along the last leg after the last waypoint. Waypoints equal to their
    /// predecessor are skipped.
    ///
    /// # Errors
    /// Speed ≤ 0 or non-finite, non-finite waypoints, more than [`MAX_LEGS`] legs.
    pub fn through_waypoints(start: [f64; 2], waypoints: &[[f64; 2]], speed: f64) -> Result<Self> {
        if !(speed > 0.0 && speed.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "UE waypoint speed (m/s)",
                value: speed,
                valid: "> 0 and finite",
            });
        }
        let mut headings = Vec::new();
        let mut turns = Vec::new();
        let (mut p, mut t) = (start, 0.0);
        for w in waypoints {
            if let Some(c) = w.iter().find(|c| !c.is_finite()) {
                return Err(Error::InvalidParameter {
                    name: "UE waypoint coordinate (m)",
                    value: *c,
                    valid: "finite",
                });
            }
            let (dx, dy) = (w[0] - p[0], w[1] - p[1]);
            let len = dx.hypot(dy);
            if len == 0.0 {
                continue;
            }
            if !headings.is_empty() {
                turns.push(t);
            }
            headings.push(dy.atan2(dx));
            t += len / speed;
            p = *w;
        }
        if headings.is_empty() {
            headings.push(0.0);
        }
        Self::new(start, speed, headings, turns)
    }

    /// Start position (m).
    pub fn start(&self) -> [f64; 2] {
        self.start
    }
    /// Speed (m/s).
    pub fn speed(&self) -> f64 {
        self.speed
    }
    /// Headings (rad from the x axis), one per leg.
    pub fn headings(&self) -> &[f64] {
        &self.headings
    }
    /// Turn times (s), increasing.
    pub fn turns(&self) -> &[f64] {
        &self.turns
    }

    /// Position (m) and velocity (m/s) at t (s).
    pub fn state(&self, t: f64) -> ([f64; 2], [f64; 2]) {
        let mut p = self.start;
        let mut t0 = 0.0;
        let mut k = 0;
        for (i, &tt) in self.turns.iter().enumerate() {
            if t <= tt {
                break;
            }
            let h = self.headings[i];
            p[0] += self.speed * (tt - t0) * h.cos();
            p[1] += self.speed * (tt - t0) * h.sin();
            t0 = tt;
            k = i + 1;
        }
        let h = self.headings[k];
        let v = [self.speed * h.cos(), self.speed * h.sin()];
        ([p[0] + v[0] * (t - t0), p[1] + v[1] * (t - t0)], v)
    }
}

/// How the impulse gain is shared.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum GainSharing {
    /// One ℓ for all agents, the minimum over i as `Eq: C2-l` prints (default).
    Common,
    /// Each agent its own ℓ^i from its own errors.
    PerUav,
}

/// A validated swarm-tracking scenario (`Eq: C2-general`, `Eq: C2-impulse`, `Eq: C2-l`).
///
/// Built only through [`Tracking::builder`]; [`TrackingBuilder::build`] checks every parameter.
/// The tracked reference of the leader is the UE lifted by `leader_offset` (m); follower i
/// keeps the offset x*_i (m) from it. A swarm without followers (a lone leader) is allowed.
///
/// ```
/// use uavcomp_control::{Graph, Tracking, UePath};
/// let t = Tracking::builder(UePath::case_study())
///     .followers(Graph::case_study(), vec![[10.0, 0.0, 0.0]; 3])
///     .tau(0.02)
///     .build()
///     .unwrap();
/// assert_eq!(t.followers(), 3);
/// assert!(Tracking::builder(UePath::case_study()).tau(0.0).build().is_err());
/// ```
pub struct Tracking {
    graph: Option<Graph>,
    dynamics: Box<dyn Intrinsic>,
    offsets: Vec<Vec3>,
    c: f64,
    vmax: f64,
    tau: f64,
    delta_x: f64,
    delta_v: f64,
    ell_max: f64,
    r0: f64,
    sharing: GainSharing,
    ue: UePath,
    leader_offset: Vec3,
}

/// Unchecked parameters of a [`Tracking`]; [`Self::build`] validates them.
///
/// Defaults (the case study's choices, `docs/model.md`): no followers, no intrinsic dynamics
/// ([`crate::Free`]), c = 0.1, vmax = 20 m/s, τ = 0.02 s, δx^max = 0.2 m, δv^max = 0.2 m/s,
/// ℓ ≤ 0.5, R₀ = 0 m, [`GainSharing::Common`], leader offset (0, 0, 150) m.
pub struct TrackingBuilder {
    t: Tracking,
}

impl TrackingBuilder {
    /// The followers' graph (pinning gains unused: the impulses replace pinning) and their
    /// offsets x*_i (m) relative to the leader, one per follower.
    pub fn followers(mut self, graph: Graph, offsets: Vec<Vec3>) -> Self {
        self.t.graph = Some(graph);
        self.t.offsets = offsets;
        self
    }
    /// Intrinsic dynamics f (m/s²).
    pub fn dynamics(mut self, f: Box<dyn Intrinsic>) -> Self {
        self.t.dynamics = f;
        self
    }
    /// Consensus gain c between impulses (1/s² on positions, 1/s on velocities), ≥ 0.
    pub fn c(mut self, c: f64) -> Self {
        self.t.c = c;
        self
    }
    /// Speed limit between impulses (m/s), > 0.
    pub fn vmax(mut self, v: f64) -> Self {
        self.t.vmax = v;
        self
    }
    /// Impulse interval τ (s), > 0 and finite.
    pub fn tau(mut self, tau: f64) -> Self {
        self.t.tau = tau;
        self
    }
    /// Saturation per component and impulse: δx^max (m) and δv^max (m/s), ≥ 0.
    pub fn saturation(mut self, delta_x: f64, delta_v: f64) -> Self {
        self.t.delta_x = delta_x;
        self.t.delta_v = delta_v;
        self
    }
    /// Cap on ℓ, in [0, 1].
    pub fn ell_max(mut self, l: f64) -> Self {
        self.t.ell_max = l;
        self
    }
    /// Radius R₀ of Q₀ (m), ≥ 0: no impulse while every agent's position error is within it.
    pub fn r0(mut self, r0: f64) -> Self {
        self.t.r0 = r0;
        self
    }
    /// Gain sharing.
    pub fn sharing(mut self, s: GainSharing) -> Self {
        self.t.sharing = s;
        self
    }
    /// The leader's offset from the UE (m): it tracks (x_g, y_g, 0) + offset.
    pub fn leader_offset(mut self, o: Vec3) -> Self {
        self.t.leader_offset = o;
        self
    }
    /// Validates and builds.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the parameter, its value and the valid range.
    pub fn build(self) -> Result<Tracking> {
        self.t.validate()?;
        Ok(self.t)
    }
}

impl std::fmt::Debug for Tracking {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Tracking")
            .field("offsets", &self.offsets)
            .field("tau", &self.tau)
            .field("c", &self.c)
            .field("ue", &self.ue)
            .finish_non_exhaustive()
    }
}

impl Tracking {
    /// Starts a tracking scenario of the UE path `ue`; see [`TrackingBuilder`] for defaults.
    pub fn builder(ue: UePath) -> TrackingBuilder {
        TrackingBuilder {
            t: Tracking {
                graph: None,
                dynamics: Box::new(crate::Free),
                offsets: vec![],
                c: 0.1,
                vmax: 20.0,
                tau: 0.02,
                delta_x: 0.2,
                delta_v: 0.2,
                ell_max: 0.5,
                r0: 0.0,
                sharing: GainSharing::Common,
                ue,
                leader_offset: [0.0, 0.0, 150.0],
            },
        }
    }
    /// The followers' graph (`None` for a lone leader).
    pub fn graph(&self) -> Option<&Graph> {
        self.graph.as_ref()
    }
    /// Number of followers n.
    pub fn followers(&self) -> usize {
        self.offsets.len()
    }
    /// Intrinsic dynamics f.
    pub fn dynamics(&self) -> &dyn Intrinsic {
        self.dynamics.as_ref()
    }
    /// Follower offsets x*_i relative to the leader (m).
    pub fn offsets(&self) -> &[Vec3] {
        &self.offsets
    }
    /// Consensus gain c.
    pub fn c(&self) -> f64 {
        self.c
    }
    /// Speed limit between impulses (m/s).
    pub fn vmax(&self) -> f64 {
        self.vmax
    }
    /// Impulse interval τ (s).
    pub fn tau(&self) -> f64 {
        self.tau
    }
    /// δx^max (m) per component and impulse.
    pub fn delta_x(&self) -> f64 {
        self.delta_x
    }
    /// δv^max (m/s) per component and impulse.
    pub fn delta_v(&self) -> f64 {
        self.delta_v
    }
    /// Cap on ℓ.
    pub fn ell_max(&self) -> f64 {
        self.ell_max
    }
    /// Radius R₀ of Q₀ (m).
    pub fn r0(&self) -> f64 {
        self.r0
    }
    /// Gain sharing.
    pub fn sharing(&self) -> GainSharing {
        self.sharing
    }
    /// The UE's path.
    pub fn ue(&self) -> &UePath {
        &self.ue
    }
    /// The leader's offset from the UE (m).
    pub fn leader_offset(&self) -> Vec3 {
        self.leader_offset
    }
}

/// A simulated tracking run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrackingRun {
    /// Samples at the output times (left limits at impulse instants).
    pub samples: Vec<AgentSample>,
    /// The UE at the output times: (t s, position m, velocity m/s).
    pub ue: Vec<(f64, [f64; 2], [f64; 2])>,
    /// ℓ applied at each impulse (the common one, or the largest per-UAV one).
    pub ells: Vec<f64>,
    /// Right-hand-side evaluations.
    pub evaluations: u64,
    /// Impulses applied.
    pub impulses: usize,
    /// Control effort of the impulses, Σ_k Σ_agents ‖Δv_k‖²/τ (m²/s³): a velocity jump Δv
    /// spread over one interval τ is an acceleration Δv/τ with ∫‖u‖²dt = ‖Δv‖²/τ. The
    /// consensus acceleration between impulses is not included (it vanishes for a swarm that
    /// starts in formation: the common ℓ moves it rigidly).
    pub impulse_effort: f64,
}

impl Tracking {
    fn reference(&self, t: f64) -> (Vec3, Vec3) {
        let (p, v) = self.ue.state(t);
        let o = self.leader_offset;
        ([p[0] + o[0], p[1] + o[1], o[2]], [v[0], v[1], 0.0])
    }

    fn offset(&self, agent: usize) -> Vec3 {
        if agent == 0 {
            [0.0; 3]
        } else {
            self.offsets[agent - 1]
        }
    }

    /// Tracking errors of an agent (`Eq: C2-error_0`, with x*₀ = 0).
    fn errors(&self, t: f64, x: &[f64], agent: usize) -> (Vec3, Vec3) {
        let (g, gv) = self.reference(t);
        let (p, v, o) = (pos(x, agent), vel(x, agent), self.offset(agent));
        (
            std::array::from_fn(|c| p[c] - o[c] - g[c]),
            std::array::from_fn(|c| v[c] - gv[c]),
        )
    }

    fn ell_of(&self, ex: &Vec3, ev: &Vec3) -> f64 {
        let mut l = self.ell_max;
        for c in 0..3 {
            if ex[c] != 0.0 {
                l = l.min(self.delta_x / ex[c].abs());
            }
            if ev[c] != 0.0 {
                l = l.min(self.delta_v / ev[c].abs());
            }
        }
        l
    }

    fn validate(&self) -> Result<()> {
        crate::formation::check_offsets(&self.offsets, self.graph.as_ref().map_or(0, Graph::len))?;
        for (name, v) in [
            ("δx^max (m)", self.delta_x),
            ("δv^max (m/s)", self.delta_v),
            ("R0 (m)", self.r0),
            ("consensus gain c", self.c),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(Error::InvalidParameter {
                    name,
                    value: v,
                    valid: ">= 0 and finite",
                });
            }
        }
        if !(0.0..=1.0).contains(&self.ell_max) {
            return Err(Error::InvalidParameter {
                name: "ℓ cap",
                value: self.ell_max,
                valid: "in [0, 1]",
            });
        }
        if self.vmax.is_nan() || self.vmax <= 0.0 {
            return Err(Error::InvalidParameter {
                name: "speed limit vmax (m/s)",
                value: self.vmax,
                valid: "> 0",
            });
        }
        if !(self.tau > 0.0 && self.tau.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "impulse interval τ (s)",
                value: self.tau,
                valid: "> 0 and finite",
            });
        }
        if let Some(c) = self.leader_offset.iter().find(|c| !c.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "leader offset component (m)",
                value: *c,
                valid: "finite",
            });
        }
        Ok(())
    }

    /// Simulates over [0, t_end] (s), recording every `dt_out` (s), from `initial` (leader
    /// first; positions m, velocities m/s). Impulses at t_k = kτ; the UE's turns are
    /// breakpoints.
    ///
    /// # Errors
    /// Wrong number of initial states, invalid horizon or output interval, or integration
    /// failure.
    pub fn simulate(
        &self,
        initial: &[(Vec3, Vec3)],
        t_end: f64,
        dt_out: f64,
        method: &Method,
    ) -> Result<TrackingRun> {
        let x0 = initial_state(initial, self.followers())?;
        let outputs = output_times(t_end, dt_out)?;
        let impulses = equidistant(0.0, self.tau, t_end)?;
        let p = Problem {
            t0: 0.0,
            t_end,
            x0,
            impulses,
            breakpoints: self.ue.turns.clone(),
            outputs,
        };
        let n = self.followers();
        let mut ells = Vec::new();
        let mut applied = 0usize;
        let mut effort = 0.0;
        let mut jump = |t: f64, x: &mut [f64]| {
            let errs: Vec<(Vec3, Vec3)> = (0..=n).map(|a| self.errors(t, x, a)).collect();
            let outside = errs
                .iter()
                .any(|(ex, _)| (ex[0] * ex[0] + ex[1] * ex[1] + ex[2] * ex[2]).sqrt() > self.r0);
            if !outside {
                ells.push(0.0);
                return;
            }
            applied += 1;
            let per: Vec<f64> = errs.iter().map(|(ex, ev)| self.ell_of(ex, ev)).collect();
            let common = per.iter().copied().fold(self.ell_max, f64::min);
            for (a, (ex, ev)) in errs.iter().enumerate() {
                let l = if self.sharing == GainSharing::Common {
                    common
                } else {
                    per[a]
                };
                for c in 0..3 {
                    x[6 * a + c] -= l * ex[c];
                    x[6 * a + 3 + c] -= l * ev[c];
                    effort += (l * ev[c]).powi(2) / self.tau;
                }
            }
            ells.push(if self.sharing == GainSharing::Common {
                common
            } else {
                per.iter().copied().fold(0.0, f64::max)
            });
        };
        let tr = integrate(self, method, &p, &mut jump, None)?;
        let mut samples = Vec::with_capacity(tr.times.len() * (n + 1));
        let mut ue = Vec::with_capacity(tr.times.len());
        for (t, x) in tr.times.iter().zip(&tr.states) {
            for a in 0..=n {
                let (ex, ev) = self.errors(*t, x, a);
                samples.push(AgentSample {
                    t: *t,
                    uav: a,
                    x: pos(x, a),
                    v: vel(x, a),
                    ex,
                    ev,
                });
            }
            let (up, uv) = self.ue.state(*t);
            ue.push((*t, up, uv));
        }
        Ok(TrackingRun {
            samples,
            ue,
            ells,
            evaluations: tr.evaluations,
            impulses: applied,
            impulse_effort: effort,
        })
    }
}

impl System for Tracking {
    fn dim(&self) -> usize {
        6 * (self.followers() + 1)
    }

    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        let n = self.followers();
        for agent in 0..=n {
            let (p, v) = (pos(x, agent), vel(x, agent));
            let mut acc = self.dynamics.f(t, &p, &v);
            if let (Some(g), true) = (&self.graph, agent > 0) {
                let a = g.adjacency();
                let i = agent - 1;
                let oi = self.offsets[i];
                for j in 0..n {
                    let w = a[(i, j)];
                    if w > 0.0 {
                        let (pj, vj, oj) = (pos(x, j + 1), vel(x, j + 1), self.offsets[j]);
                        for k in 0..3 {
                            acc[k] +=
                                w * self.c * ((pj[k] - oj[k] - p[k] + oi[k]) + (vj[k] - v[k]));
                        }
                    }
                }
            }
            limit_speed(&v, &mut acc, self.vmax);
            dx[6 * agent..6 * agent + 3].copy_from_slice(&v);
            dx[6 * agent + 3..6 * agent + 6].copy_from_slice(&acc);
        }
    }
}
