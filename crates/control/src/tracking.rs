//! Swarm tracking of a mobile UE (Section IV): continuous consensus between impulses
//! (`Eq: C2-general`), saturated jumps at t_k = kτ (`Eq: C2-impulse`, `Eq: C2-l`).
//!
//! Interpretation of the saturation (`Eq: C2-impulse-e/f`): the printed 0 ≤ Δx ≤ δ^max cannot
//! hold for errors of either sign, so we read it as |Δx_c| ≤ δx^max and |Δv_c| ≤ δv^max per
//! component. Since Δx = −ℓ·e_x, this gives ℓ ≤ δx^max/|e_x,c| and ℓ ≤ δv^max/|e_v,c|, which is
//! `Eq: C2-l` with absolute values; ℓ is further capped at `ell_max` (< 1: a jump never
//! overshoots) and, as `Eq: C2-l` takes the minimum over i, shared by all agents by default so
//! that a jump moves the whole formation rigidly.
//!
//! The speed limit holds through the impulses (not in the paper; derivation in
//! `docs/model.md`, "Swarm tracking"). Two more terms enter the minimum of `Eq: C2-l` for
//! each agent, both the largest ℓ that keeps a ball:
//! * **velocity**: |v − ℓ·e_v| ≤ vmax — the post-impulse velocity is within the limit. Since
//!   v − ℓe_v = (1 − ℓ)v + ℓv_g, this binds only when the UE is faster than vmax;
//! * **displacement**: |D − ℓ·e_x| ≤ vmax·(t_k − t_{k−1}), D = x(t_k) − x(t_{k−1}⁺) the flight
//!   since the previous impulse instant — the flight plus the jump of one impulse interval is
//!   a displacement a UAV at ≤ vmax can fly in that interval, so the post-impulse positions are
//!   those of a path that never exceeds vmax.
//!
//! Between impulses the acceleration is constrained (`limit_speed`) and every accepted step is
//! projected onto |v| ≤ vmax ([`System::project`]), so no integrator step, impulses included,
//! has a UAV faster than vmax (up to rounding).

use crate::graph::Graph;
use crate::intrinsic::{Intrinsic, Vec3};
use crate::measure::{Kinematics, Settling};
use crate::swarm::{
    AgentSample, capped, initial_state_within, largest_gain, limit_speed, output_times, pos,
    project_speeds, vel,
};
use crate::ue::UePath;
use crate::{Error, Result};
use dynamics::{Method, NoObserver, Observer, Problem, System, equidistant, integrate_observed};
use serde::{Deserialize, Serialize};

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
    /// Speed limit (m/s), > 0: between impulses and through them (see the module docs).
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
    /// Speed limit (m/s), between and through the impulses.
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
    /// Impulses whose ℓ the speed limit cut below what `Eq: C2-l` and the caps give.
    pub speed_limited_impulses: usize,
    /// The largest UAV speed (m/s) over the initial state, every accepted integrator step and
    /// every post-impulse state: at most vmax (up to rounding).
    pub max_speed: f64,
    /// ‖f₀‖∞ (m/s²): the largest |component| of the leader's intrinsic dynamics over the
    /// same states (Theorem 2's input).
    pub sup_f_leader: f64,
    /// ‖F‖∞ (m/s²): the same over the followers.
    pub sup_f_followers: f64,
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
    /// first; positions m, velocities m/s, every speed ≤ vmax). Impulses at t_k = kτ; the UE's
    /// turns are breakpoints.
    ///
    /// # Errors
    /// Wrong number of initial states, an initial speed above vmax, invalid horizon or output
    /// interval, or integration failure.
    pub fn simulate(
        &self,
        initial: &[(Vec3, Vec3)],
        t_end: f64,
        dt_out: f64,
        method: &Method,
    ) -> Result<TrackingRun> {
        self.simulate_observed(initial, t_end, dt_out, method, &mut NoObserver)
    }

    /// [`Self::simulate`] with an `observer` of every accepted integrator step and impulse
    /// (state layout: agent a at `x[6a..6a+3]` position, `x[6a+3..6a+6]` velocity, leader
    /// first) — e.g. a [`Self::velocity_settling`].
    ///
    /// # Errors
    /// As [`Self::simulate`].
    pub fn simulate_observed(
        &self,
        initial: &[(Vec3, Vec3)],
        t_end: f64,
        dt_out: f64,
        method: &Method,
        observer: &mut dyn Observer,
    ) -> Result<TrackingRun> {
        let x0 = initial_state_within(initial, self.followers(), self.vmax)?;
        let outputs = output_times(t_end, dt_out)?;
        let impulses = equidistant(0.0, self.tau, t_end)?;
        let n = self.followers();
        let mut jumps = Jumps {
            tracking: self,
            ells: Vec::with_capacity(impulses.len()),
            applied: 0,
            limited: 0,
            effort: 0.0,
            prev_t: 0.0,
            prev_x: x0.clone(),
        };
        let p = Problem {
            t0: 0.0,
            t_end,
            x0,
            impulses,
            breakpoints: self.ue.turns().to_vec(),
            outputs,
        };
        let mut kin = Kinematics::new(Some(self.dynamics.as_ref()));
        let tr = integrate_observed(
            self,
            method,
            &p,
            &mut |t, x| jumps.apply(t, x),
            None,
            &mut (&mut kin, observer),
        )?;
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
            ells: jumps.ells,
            evaluations: tr.evaluations,
            impulses: jumps.applied,
            impulse_effort: jumps.effort,
            speed_limited_impulses: jumps.limited,
            max_speed: kin.max_speed(),
            sup_f_leader: kin.sup_f_leader,
            sup_f_followers: kin.sup_f_followers,
        })
    }

    /// An observer for [`Self::simulate_observed`] that measures when the velocity errors
    /// e_v = v − v_g of every agent (followers only unless `include_leader`) settle within
    /// `tol` (m/s), in each of the `windows` [a, b) (s; b may be +∞), on the integrator's own
    /// steps: see [`Settling`].
    ///
    /// # Errors
    /// tol ≤ 0 or non-finite, no window, a window with a non-finite start or b ≤ a.
    pub fn velocity_settling(
        &self,
        tol: f64,
        include_leader: bool,
        windows: &[(f64, f64)],
    ) -> Result<Settling> {
        let first = usize::from(!include_leader);
        let terms = (first..=self.followers())
            .flat_map(|a| (0..3).map(move |c| Settling::ue(6 * a + 3 + c, c)))
            .collect();
        Settling::new(tol, windows, terms, Some(self.ue.clone()))
    }
}

/// The impulses of one run: `Eq: C2-impulse` with ℓ from `Eq: C2-l`, the caps and the speed
/// limit, and the run's impulse records.
struct Jumps<'a> {
    tracking: &'a Tracking,
    ells: Vec<f64>,
    applied: usize,
    limited: usize,
    effort: f64,
    /// The previous impulse instant (s) and the state right after it (t = 0: the start).
    prev_t: f64,
    prev_x: Vec<f64>,
}

impl Jumps<'_> {
    fn apply(&mut self, t: f64, x: &mut [f64]) {
        let tr = self.tracking;
        let n = tr.followers();
        let errs: Vec<(Vec3, Vec3)> = (0..=n).map(|a| tr.errors(t, x, a)).collect();
        let outside = errs
            .iter()
            .any(|(ex, _)| (ex[0] * ex[0] + ex[1] * ex[1] + ex[2] * ex[2]).sqrt() > tr.r0);
        if outside {
            self.applied += 1;
            // Per agent: (ℓ of Eq. C2-l and the caps, ℓ the speed limit allows).
            let budget = tr.vmax * (t - self.prev_t);
            let per: Vec<(f64, f64)> = errs
                .iter()
                .enumerate()
                .map(|(a, (ex, ev))| {
                    let (p, v, p_prev) = (pos(x, a), vel(x, a), pos(&self.prev_x, a));
                    let flown: Vec3 = std::array::from_fn(|c| p[c] - p_prev[c]);
                    let l = tr.ell_of(ex, ev);
                    let speed =
                        largest_gain(&v, ev, tr.vmax, l).min(largest_gain(&flown, ex, budget, l));
                    (l, speed)
                })
                .collect();
            let gain = |(l, s): (f64, f64)| l.min(s);
            let common = per.iter().copied().map(gain).fold(tr.ell_max, f64::min);
            let common_unlimited = per.iter().map(|p| p.0).fold(tr.ell_max, f64::min);
            let shared = tr.sharing == GainSharing::Common;
            let cut = if shared {
                common < common_unlimited
            } else {
                per.iter().any(|&(l, s)| s < l)
            };
            self.limited += usize::from(cut);
            for (a, (ex, ev)) in errs.iter().enumerate() {
                let l = if shared { common } else { gain(per[a]) };
                for c in 0..3 {
                    x[6 * a + c] -= l * ex[c];
                    x[6 * a + 3 + c] -= l * ev[c];
                    self.effort += (l * ev[c]).powi(2) / tr.tau;
                }
            }
            // The ball test above is exact; this removes only a rounding-level excess.
            project_speeds(x, tr.vmax);
            self.ells.push(if shared {
                common
            } else {
                per.iter().copied().map(gain).fold(0.0, f64::max)
            });
        } else {
            self.ells.push(0.0);
        }
        self.prev_t = t;
        self.prev_x.copy_from_slice(x);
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
            dx[6 * agent..6 * agent + 3].copy_from_slice(&capped(&v, self.vmax));
            dx[6 * agent + 3..6 * agent + 6].copy_from_slice(&acc);
        }
    }

    fn project(&self, _t: f64, x: &mut [f64]) -> bool {
        project_speeds(x, self.vmax)
    }
}
