//! Formation control of a static UE (Section III): the leader–follower system
//! `Eq: C1-general` with the pinning law `Eq: C1-pining control`, a gain schedule, a speed
//! limit (on the acceleration, with every accepted step projected onto |v| ≤ vmax), an
//! optional multiplicative-noise variant (`Eq: AWGN`).

use crate::graph::Graph;
use crate::intrinsic::{Intrinsic, Vec3};
use crate::measure::{Kinematics, Settling};
use crate::swarm::{
    AgentSample, GainSchedule, capped, initial_state_within, limit_speed, output_times, pos,
    project_speeds, vel,
};
use crate::{Error, Result};
use dynamics::{Method, NoObserver, Observer, Problem, System, integrate_observed};
use geometry::{Point3, Tetrahedralization};
use rand::{Rng, RngExt};
use serde::{Deserialize, Serialize};

/// How the leader is guided — the paper does not say. Default: a PD law to the point above
/// the UE, u₀ = k_p(p* − x₀) − k_d v₀, under the same speed limit as the followers.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum LeaderGuidance {
    /// PD towards `target` (m) with gains k_p (1/s²), k_d (1/s).
    Pd {
        /// Target point (m).
        target: Vec3,
        /// Proportional gain (1/s²).
        kp: f64,
        /// Derivative gain (1/s).
        kd: f64,
    },
    /// No guidance: v̇₀ = f(t, x₀, v₀) only (as in `Eq: C1-leader-b`).
    Free,
}

/// A validated formation-control scenario (`Eq: C1-general` with `Eq: C1-pining control`).
///
/// Built only through [`Formation::builder`], whose [`FormationBuilder::build`] checks every
/// parameter: a `Formation` cannot hold an inconsistent or out-of-range value.
///
/// ```
/// use uavcomp_control::{Formation, Graph, GainSchedule};
/// let f = Formation::builder(Graph::case_study(), vec![[10.0, 0.0, 0.0]; 3])
///     .gain(GainSchedule::constant(0.1))
///     .vmax(20.0)
///     .build()
///     .unwrap();
/// assert_eq!(f.vmax(), 20.0);
/// assert!(Formation::builder(Graph::case_study(), vec![]).build().is_err());
/// ```
pub struct Formation {
    graph: Graph,
    dynamics: Box<dyn Intrinsic>,
    offsets: Vec<Vec3>,
    gain: GainSchedule,
    vmax: f64,
    leader: LeaderGuidance,
    noise: f64,
}

/// Unchecked parameters of a [`Formation`]; [`Self::build`] validates them.
///
/// Defaults: no intrinsic dynamics ([`crate::Free`]), the paper's gain schedule
/// ([`GainSchedule::paper`]), speed limit 20 m/s, [`LeaderGuidance::Free`], no noise.
pub struct FormationBuilder {
    f: Formation,
}

impl FormationBuilder {
    /// Intrinsic dynamics f(t, x, v) (m/s²).
    pub fn dynamics(mut self, f: Box<dyn Intrinsic>) -> Self {
        self.f.dynamics = f;
        self
    }
    /// Coupling gain schedule c(t) (c_x = c_v = c, 1/s² and 1/s).
    pub fn gain(mut self, g: GainSchedule) -> Self {
        self.f.gain = g;
        self
    }
    /// Speed limit (m/s), > 0.
    pub fn vmax(mut self, v: f64) -> Self {
        self.f.vmax = v;
        self
    }
    /// Leader guidance.
    pub fn leader(mut self, l: LeaderGuidance) -> Self {
        self.f.leader = l;
        self
    }
    /// Noise intensity σ (1/s^{3/2}) of the coupling-matrix noise E (`Eq: AWGN`), ≥ 0; 0 = none.
    pub fn noise(mut self, sigma: f64) -> Self {
        self.f.noise = sigma;
        self
    }
    /// Validates and builds.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the parameter, its value and the valid range: not one
    /// offset per follower or a non-finite offset, vmax ≤ 0 or NaN, σ < 0 or non-finite, a gain
    /// schedule with the wrong number of gains, a negative gain or unordered breakpoints, PD
    /// gains or target that are negative or non-finite.
    pub fn build(self) -> Result<Formation> {
        self.f.validate()?;
        Ok(self.f)
    }
}

impl std::fmt::Debug for Formation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Formation")
            .field("offsets", &self.offsets)
            .field("gain", &self.gain)
            .field("vmax", &self.vmax)
            .field("leader", &self.leader)
            .field("noise", &self.noise)
            .finish_non_exhaustive()
    }
}

pub(crate) fn check_offsets(offsets: &[Vec3], followers: usize) -> Result<()> {
    if offsets.len() != followers {
        return Err(Error::InvalidParameter {
            name: "number of formation offsets",
            value: offsets.len() as f64,
            valid: "one per follower",
        });
    }
    if let Some(bad) = offsets.iter().flatten().find(|c| !c.is_finite()) {
        return Err(Error::InvalidParameter {
            name: "formation offset component (m)",
            value: *bad,
            valid: "finite",
        });
    }
    Ok(())
}

impl Formation {
    /// Starts a formation of the followers of `graph` with offsets x*_i (m) relative to the
    /// leader, one per follower; see [`FormationBuilder`] for the defaults.
    pub fn builder(graph: Graph, offsets: Vec<Vec3>) -> FormationBuilder {
        FormationBuilder {
            f: Formation {
                graph,
                dynamics: Box::new(crate::Free),
                offsets,
                gain: GainSchedule::paper(),
                vmax: 20.0,
                leader: LeaderGuidance::Free,
                noise: 0.0,
            },
        }
    }

    /// The followers' graph with pinning gains.
    pub fn graph(&self) -> &Graph {
        &self.graph
    }
    /// The intrinsic dynamics f.
    pub fn dynamics(&self) -> &dyn Intrinsic {
        self.dynamics.as_ref()
    }
    /// Formation offsets x*_i of the followers relative to the leader (m).
    pub fn offsets(&self) -> &[Vec3] {
        &self.offsets
    }
    /// Coupling gain schedule c(t).
    pub fn gain(&self) -> &GainSchedule {
        &self.gain
    }
    /// Speed limit (m/s).
    pub fn vmax(&self) -> f64 {
        self.vmax
    }
    /// Leader guidance.
    pub fn leader(&self) -> LeaderGuidance {
        self.leader
    }
    /// Noise intensity σ of `Eq: AWGN` (1/s^{3/2}).
    pub fn noise(&self) -> f64 {
        self.noise
    }

    fn validate(&self) -> Result<()> {
        check_offsets(&self.offsets, self.graph.len())?;
        if self.vmax.is_nan() || self.vmax <= 0.0 {
            return Err(Error::InvalidParameter {
                name: "speed limit vmax (m/s)",
                value: self.vmax,
                valid: "> 0",
            });
        }
        if !(self.noise >= 0.0 && self.noise.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "noise intensity σ (1/s^1.5)",
                value: self.noise,
                valid: ">= 0 and finite",
            });
        }
        if let LeaderGuidance::Pd { target, kp, kd } = self.leader {
            for (name, v) in [
                ("leader PD gain k_p (1/s²)", kp),
                ("leader PD gain k_d (1/s)", kd),
            ] {
                if !(v >= 0.0 && v.is_finite()) {
                    return Err(Error::InvalidParameter {
                        name,
                        value: v,
                        valid: ">= 0 and finite",
                    });
                }
            }
            if let Some(bad) = target.iter().find(|c| !c.is_finite()) {
                return Err(Error::InvalidParameter {
                    name: "leader target component (m)",
                    value: *bad,
                    valid: "finite",
                });
            }
        }
        self.gain.validate()
    }

    /// Position and velocity errors ξ of follower i (`Eq: C1-error-x`, `Eq: C1-error-v`).
    fn errors(&self, x: &[f64], i: usize) -> (Vec3, Vec3) {
        let (p0, v0, p, v) = (pos(x, 0), vel(x, 0), pos(x, i + 1), vel(x, i + 1));
        let o = self.offsets[i];
        (
            std::array::from_fn(|c| p[c] - p0[c] - o[c]),
            std::array::from_fn(|c| v[c] - v0[c]),
        )
    }
}

impl System for Formation {
    fn dim(&self) -> usize {
        6 * (self.graph.len() + 1)
    }

    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.rhs_on_segment(t, (t, t), x, dx);
    }

    fn rhs_on_segment(&self, t: f64, seg: (f64, f64), x: &[f64], dx: &mut [f64]) {
        let c = self.gain.at(0.5 * (seg.0 + seg.1));
        let n = self.graph.len();
        let a = self.graph.adjacency();
        let b = self.graph.pinning();
        for agent in 0..=n {
            let (p, v) = (pos(x, agent), vel(x, agent));
            let mut acc = self.dynamics.f(t, &p, &v);
            if agent == 0 {
                if let LeaderGuidance::Pd { target, kp, kd } = self.leader {
                    for k in 0..3 {
                        acc[k] += kp * (target[k] - p[k]) - kd * v[k];
                    }
                }
            } else {
                let i = agent - 1;
                let (exi, evi) = self.errors(x, i);
                for j in 0..n {
                    let w = a[(i, j)];
                    if w > 0.0 {
                        let (exj, evj) = self.errors(x, j);
                        for k in 0..3 {
                            // x_j − x*_j − x_i + x*_i = ξx_j − ξx_i (the leader's x₀ cancels).
                            acc[k] += w * c * ((exj[k] - exi[k]) + (evj[k] - evi[k]));
                        }
                    }
                }
                for k in 0..3 {
                    acc[k] -= c * b[i] * (exi[k] + evi[k]);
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

    fn noise_dim(&self) -> usize {
        if self.noise > 0.0 {
            self.graph.len().pow(2)
        } else {
            0
        }
    }

    /// `Eq: AWGN`: c(L + B) becomes c(L + B) − E with E a white-noise matrix of intensity σ, so
    /// follower i's acceleration gains Σ_j σ·dW_ij·(ξx_j + ξv_j) (the same dW_ij on every axis,
    /// E ⊗ I_m). The noise is multiplicative: it vanishes with the errors, which is why
    /// `Eq: AWGN` can ask for E‖ξ‖² → 0.
    fn diffusion(&self, _t: f64, x: &[f64], dw: &[f64], dx: &mut [f64]) {
        let n = self.graph.len();
        for i in 0..n {
            for j in 0..n {
                let (exj, evj) = self.errors(x, j);
                let g = self.noise * dw[i * n + j];
                for k in 0..3 {
                    dx[6 * (i + 1) + 3 + k] += g * (exj[k] + evj[k]);
                }
            }
        }
    }
}

/// A simulated formation run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FormationRun {
    /// Samples at the output times, every agent (leader first).
    pub samples: Vec<AgentSample>,
    /// Right-hand-side evaluations.
    pub evaluations: u64,
    /// The largest UAV speed (m/s) over the initial state and every accepted integrator
    /// step: at most vmax (up to rounding).
    pub max_speed: f64,
}

impl Formation {
    /// Integrates from `initial` (agents' positions m and velocities m/s, leader first, every
    /// speed ≤ vmax) over [0, t_end] (s), recording every `dt_out` (s). With `noise > 0` the
    /// method must be Euler–Maruyama and `rng` given.
    ///
    /// # Errors
    /// Wrong number of initial states, an initial speed above vmax, invalid horizon or output
    /// interval, noise with a deterministic method, or integration failure.
    pub fn simulate(
        &self,
        initial: &[(Vec3, Vec3)],
        t_end: f64,
        dt_out: f64,
        method: &Method,
        rng: Option<&mut dyn dynamics::RngLike>,
    ) -> Result<FormationRun> {
        self.simulate_observed(initial, t_end, dt_out, method, rng, &mut NoObserver)
    }

    /// [`Self::simulate`] with an `observer` of every accepted integrator step (state layout:
    /// agent a at `x[6a..6a+3]` position, `x[6a+3..6a+6]` velocity, leader first) — e.g. a
    /// [`Self::velocity_settling`].
    ///
    /// # Errors
    /// As [`Self::simulate`].
    pub fn simulate_observed(
        &self,
        initial: &[(Vec3, Vec3)],
        t_end: f64,
        dt_out: f64,
        method: &Method,
        rng: Option<&mut dyn dynamics::RngLike>,
        observer: &mut dyn Observer,
    ) -> Result<FormationRun> {
        if self.noise > 0.0 && !matches!(method, Method::EulerMaruyama { .. }) {
            return Err(Error::InvalidParameter {
                name: "noise intensity σ (1/s^1.5) with a deterministic method",
                value: self.noise,
                valid: "0 unless the method is Euler–Maruyama",
            });
        }
        let x0 = initial_state_within(initial, self.graph.len(), self.vmax)?;
        let outputs = output_times(t_end, dt_out)?;
        let p = Problem {
            t0: 0.0,
            t_end,
            x0,
            impulses: vec![],
            breakpoints: self.gain.breakpoints.clone(),
            outputs,
        };
        let mut kin = Kinematics::new(None);
        let tr = integrate_observed(
            self,
            method,
            &p,
            &mut |_, _| {},
            rng,
            &mut (&mut kin, observer),
        )?;
        let mut samples = Vec::with_capacity(tr.times.len() * (self.graph.len() + 1));
        for (t, x) in tr.times.iter().zip(&tr.states) {
            samples.push(AgentSample {
                t: *t,
                uav: 0,
                x: pos(x, 0),
                v: vel(x, 0),
                ex: [0.0; 3],
                ev: [0.0; 3],
            });
            for i in 0..self.graph.len() {
                let (ex, ev) = self.errors(x, i);
                samples.push(AgentSample {
                    t: *t,
                    uav: i + 1,
                    x: pos(x, i + 1),
                    v: vel(x, i + 1),
                    ex,
                    ev,
                });
            }
        }
        Ok(FormationRun {
            samples,
            evaluations: tr.evaluations,
            max_speed: kin.max_speed(),
        })
    }

    /// An observer for [`Self::simulate_observed`] that measures when the followers'
    /// velocity errors ξv_i = v_i − v₀ (`Eq: C1-error-v`) settle within `tol` (m/s), in each of
    /// the `windows` [a, b) (s; b may be +∞), on the integrator's own steps: see [`Settling`].
    /// (With Euler–Maruyama the steps are interpolated linearly.)
    ///
    /// # Errors
    /// tol ≤ 0 or non-finite, no window, a window with a non-finite start or b ≤ a.
    pub fn velocity_settling(&self, tol: f64, windows: &[(f64, f64)]) -> Result<Settling> {
        let terms = (1..=self.graph.len())
            .flat_map(|a| (0..3).map(move |c| Settling::relative(6 * a + 3 + c, 3 + c)))
            .collect();
        Settling::new(tol, windows, terms, None)
    }
}

/// Formation offsets from a tetrahedron of a 3D Poisson–Delaunay tetrahedralization of the
/// caller's points: the leader takes vertex 0, follower i the offset p_i − p_0 (m). The cell is
/// drawn uniformly among those whose circumradius is at most `max_circumradius` (m), so that
/// a degenerate hull sliver is not chosen. Returns (cell vertices, offsets).
///
/// # Errors
/// Geometry errors, or no cell within the radius.
pub fn formation_from_tetrahedralization<R: Rng + ?Sized>(
    points: &[Point3],
    max_circumradius: f64,
    rng: &mut R,
) -> Result<([usize; 4], Vec<Vec3>)> {
    let t = Tetrahedralization::new(points)?;
    let ok: Vec<usize> = (0..t.tetrahedra().len())
        .filter(|&c| {
            let v = t.tetrahedra()[c].map(|i| points[i]);
            geometry::simplex::tetrahedron_circumradius(&v[0], &v[1], &v[2], &v[3])
                .is_some_and(|r| r <= max_circumradius)
        })
        .collect();
    if ok.is_empty() {
        return Err(Error::InvalidParameter {
            name: "max circumradius (m)",
            value: max_circumradius,
            valid: "large enough that some cell qualifies",
        });
    }
    let cell = t.tetrahedra()[ok[rng.random_range(0..ok.len())]];
    let p0 = points[cell[0]];
    let offsets = cell[1..]
        .iter()
        .map(|&i| {
            let d = points[i] - p0;
            [d.x, d.y, d.z]
        })
        .collect();
    Ok((cell, offsets))
}
