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

/// A UE moving on a zigzag at constant speed on the ground plane.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Zigzag {
    /// Start position (m).
    pub start: [f64; 2],
    /// Speed (m/s).
    pub speed: f64,
    /// Headings (rad from the x axis), one more than turn times.
    pub headings: Vec<f64>,
    /// Turn times (s), increasing.
    pub turns: Vec<f64>,
}

impl Zigzag {
    /// The case study: 10 m/s, headings +45°, −45°, +45°, turns at 20 s and 25 s.
    pub fn case_study() -> Self {
        let q = std::f64::consts::FRAC_PI_4;
        Self {
            start: [0.0, 0.0],
            speed: 10.0,
            headings: vec![q, -q, q],
            turns: vec![20.0, 25.0],
        }
    }

    /// Position (m) and velocity (m/s) at t.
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

/// A tracking scenario.
pub struct Tracking {
    /// Followers' graph (pinning gains unused: the impulses replace pinning).
    pub graph: Graph,
    /// Intrinsic dynamics f.
    pub dynamics: Box<dyn Intrinsic>,
    /// Formation offsets x*_i relative to the tracked point (m).
    pub offsets: Vec<Vec3>,
    /// Consensus gain c between impulses.
    pub c: f64,
    /// Speed limit between impulses (m/s).
    pub vmax: f64,
    /// Impulse interval τ (s).
    pub tau: f64,
    /// δx^max (m) per component and impulse.
    pub delta_x: f64,
    /// δv^max (m/s) per component and impulse.
    pub delta_v: f64,
    /// Cap on ℓ.
    pub ell_max: f64,
    /// Radius R₀ of Q₀ (m): no impulse while every agent's position error is within it.
    pub r0: f64,
    /// Gain sharing.
    pub sharing: GainSharing,
    /// The UE.
    pub ue: Zigzag,
    /// Altitude (m) of the tracked point above the UE: the leader tracks (x_g, y_g, altitude).
    pub altitude: f64,
}

impl std::fmt::Debug for Tracking {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Tracking")
            .field("tau", &self.tau)
            .field("c", &self.c)
            .field("ue", &self.ue)
            .finish_non_exhaustive()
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
}

impl Tracking {
    fn reference(&self, t: f64) -> (Vec3, Vec3) {
        let (p, v) = self.ue.state(t);
        ([p[0], p[1], self.altitude], [v[0], v[1], 0.0])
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
        if self.offsets.len() != self.graph.len() {
            return Err(Error::InvalidParameter {
                name: "number of formation offsets",
                value: self.offsets.len() as f64,
                valid: "one per follower",
            });
        }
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
        if self.ue.headings.len() != self.ue.turns.len() + 1 {
            return Err(Error::InvalidParameter {
                name: "zigzag headings",
                value: self.ue.headings.len() as f64,
                valid: "one more than turn times",
            });
        }
        Ok(())
    }

    /// Simulates over [0, t_end] (s), recording every `dt_out` (s), from `initial` (leader
    /// first). Impulses at t_k = kτ; the UE's turns are breakpoints.
    ///
    /// # Errors
    /// Invalid scenario (τ ≤ 0, negative limits…) or integration failure.
    pub fn simulate(
        &self,
        initial: &[(Vec3, Vec3)],
        t_end: f64,
        dt_out: f64,
        method: &Method,
    ) -> Result<TrackingRun> {
        self.validate()?;
        let x0 = initial_state(initial, self.graph.len())?;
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
        let n = self.graph.len();
        let mut ells = Vec::new();
        let mut applied = 0usize;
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
        })
    }
}

impl System for Tracking {
    fn dim(&self) -> usize {
        6 * (self.graph.len() + 1)
    }

    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        let n = self.graph.len();
        let a = self.graph.adjacency();
        for agent in 0..=n {
            let (p, v) = (pos(x, agent), vel(x, agent));
            let mut acc = self.dynamics.f(t, &p, &v);
            if agent > 0 {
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
