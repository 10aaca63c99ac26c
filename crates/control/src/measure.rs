//! Measurements on the integrator's own steps: when the velocity errors settle
//! ([`Settling`]), and the largest speed and intrinsic accelerations of a run ([`Kinematics`]).
//!
//! Both are [`dynamics::Observer`]s: they see every accepted step and both limits of every
//! impulse, never only the recorded output times, so their results do not depend on how often
//! the trajectory is recorded.

use crate::intrinsic::{Intrinsic, Vec3};
use crate::swarm::{pos, vel};
use crate::ue::UePath;
use crate::{Error, Result};
use dynamics::{Observer, Step};

/// When the velocity errors settle, measured on the integrator's steps: for each window
/// [a, b) (s), the last time t in it at which some monitored velocity-error component has
/// |e_v,c(t)| > tol (m/s), or a if none does — "the time after which every component stays
/// within tol" up to the window's end.
///
/// Between the ends of a step the error is the step's continuous extension
/// ([`dynamics::Step::poly`]: order 4 for RK45, the Hermite cubic for RK4) and the crossing of
/// ±tol is located on it to adjacent doubles, so the result is the crossing of the integrated
/// trajectory to within the extension's error (of the order of the step's local error; for
/// RK4 ≤ h⁴·max|e⁗|/384) divided by the error's slope at the crossing. An impulse counts with
/// both limits: a jump from above tol to below it settles at the impulse instant exactly.
/// Built by [`crate::Formation::velocity_settling`] or [`crate::Tracking::velocity_settling`].
#[derive(Clone, Debug)]
pub struct Settling {
    tol: f64,
    windows: Vec<(f64, f64)>,
    last: Vec<Option<f64>>,
    /// Monitored errors: e = x[i] − x[j] (j: the leader's same component, formation) or
    /// e = x[i] − v_g,c(t) (c: the UE's velocity component, tracking).
    terms: Vec<Term>,
    ue: Option<UePath>,
}

#[derive(Clone, Copy, Debug)]
pub(crate) enum Term {
    /// x[i] − x[j].
    Relative(usize, usize),
    /// x[i] − (UE velocity)_c.
    Ue(usize, usize),
}

impl Settling {
    /// Validates tol and the windows.
    pub(crate) fn new(
        tol: f64,
        windows: &[(f64, f64)],
        terms: Vec<Term>,
        ue: Option<UePath>,
    ) -> Result<Self> {
        if !(tol > 0.0 && tol.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "settling tolerance (m/s)",
                value: tol,
                valid: "> 0 and finite",
            });
        }
        if windows.is_empty() {
            return Err(Error::InvalidParameter {
                name: "number of settling windows",
                value: 0.0,
                valid: ">= 1",
            });
        }
        for &(a, b) in windows {
            if !(a.is_finite() && b > a) {
                return Err(Error::InvalidParameter {
                    name: "settling window start (s)",
                    value: a,
                    valid: "finite and below the window's end",
                });
            }
        }
        Ok(Self {
            tol,
            windows: windows.to_vec(),
            last: vec![None; windows.len()],
            terms,
            ue,
        })
    }

    pub(crate) fn relative(i: usize, j: usize) -> Term {
        Term::Relative(i, j)
    }

    pub(crate) fn ue(i: usize, c: usize) -> Term {
        Term::Ue(i, c)
    }

    /// For each window [a, b): the settling time (s), i.e. the last time in the window at
    /// which some monitored |e_v,c| exceeded tol, or a if none did.
    pub fn times(&self) -> Vec<f64> {
        self.windows
            .iter()
            .zip(&self.last)
            .map(|(&(a, _), l)| l.unwrap_or(a))
            .collect()
    }

    /// The tolerance (m/s).
    pub fn tol(&self) -> f64 {
        self.tol
    }

    /// The windows [a, b) (s).
    pub fn windows(&self) -> &[(f64, f64)] {
        &self.windows
    }

    fn reference(&self, t: f64, c: usize) -> f64 {
        self.ue
            .as_ref()
            .map_or(0.0, |u| u.state(t).1.get(c).copied().unwrap_or(0.0))
    }

    fn error(&self, term: Term, t: f64, x: &[f64]) -> f64 {
        match term {
            Term::Relative(i, j) => x[i] - x[j],
            Term::Ue(i, c) => x[i] - self.reference(t, c),
        }
    }

    /// Records t as an exceedance if the state x at t exceeds the tolerance.
    fn at_point(&mut self, t: f64, x: &[f64]) {
        if self
            .terms
            .iter()
            .any(|&term| self.error(term, t, x).abs() > self.tol)
        {
            for (w, l) in self.windows.iter().zip(&mut self.last) {
                if w.0 <= t && t < w.1 {
                    *l = Some(l.map_or(t, |v| v.max(t)));
                }
            }
        }
    }
}

impl Observer for Settling {
    fn dense(&self) -> bool {
        true
    }

    fn start(&mut self, t0: f64, x0: &[f64]) {
        self.at_point(t0, x0);
    }

    fn step(&mut self, s: &Step<'_>) {
        let h = s.h();
        if h <= 0.0 {
            return;
        }
        // The UE's velocity is constant inside a step (its turns are breakpoints): take it at
        // the midpoint, away from the turn at either end.
        let mid = 0.5 * (s.t0 + s.t1);
        for k in 0..self.windows.len() {
            let (a, b) = self.windows[k];
            if b <= s.t0 || a > s.t1 {
                continue;
            }
            let lo = ((a - s.t0) / h).max(0.0);
            let hi = ((b - s.t0) / h).min(1.0);
            let mut best: Option<f64> = None;
            for &term in &self.terms {
                let p = match term {
                    Term::Relative(i, j) => s.poly(&[(i, 1.0), (j, -1.0)]),
                    Term::Ue(i, c) => s.poly(&[(i, 1.0)]).shifted(self.reference(mid, c)),
                };
                // |p| ≤ Σ|c_j| on [0, 1]: most steps are decided without a root search.
                if p.coefficients().iter().map(|c| c.abs()).sum::<f64>() <= self.tol {
                    continue;
                }
                if let Some(th) = p.last_above(self.tol, lo, hi) {
                    best = Some(best.map_or(th, |b: f64| b.max(th)));
                    if th >= hi {
                        break;
                    }
                }
            }
            if let Some(th) = best {
                let t = (s.t0 + th * h).min(s.t1).min(b);
                self.last[k] = Some(self.last[k].map_or(t, |v| v.max(t)));
            }
        }
    }

    fn jump(&mut self, t: f64, before: &[f64], after: &[f64]) {
        self.at_point(t, before);
        self.at_point(t, after);
    }
}

/// The largest speed (m/s) and, if given the intrinsic dynamics, the sup norms ‖f‖∞ (m/s²,
/// the leader's and the followers' apart: Theorem 2's ‖f₀‖∞ and ‖F‖∞) over the initial
/// state, every accepted step's end and every post-impulse state of a run.
pub(crate) struct Kinematics<'a> {
    dynamics: Option<&'a dyn Intrinsic>,
    max_speed2: f64,
    pub(crate) sup_f_leader: f64,
    pub(crate) sup_f_followers: f64,
}

impl<'a> Kinematics<'a> {
    pub(crate) fn new(dynamics: Option<&'a dyn Intrinsic>) -> Self {
        Self {
            dynamics,
            max_speed2: 0.0,
            sup_f_leader: 0.0,
            sup_f_followers: 0.0,
        }
    }

    /// The largest speed (m/s).
    pub(crate) fn max_speed(&self) -> f64 {
        self.max_speed2.sqrt()
    }

    fn at(&mut self, t: f64, x: &[f64]) {
        for a in 0..x.len() / 6 {
            let (p, v): (Vec3, Vec3) = (pos(x, a), vel(x, a));
            // Squared here, the root once in `max_speed`.
            self.max_speed2 = self.max_speed2.max(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
            let Some(dynamics) = self.dynamics else {
                continue;
            };
            let f = dynamics
                .f(t, &p, &v)
                .iter()
                .fold(0.0f64, |m, c| m.max(c.abs()));
            if a == 0 {
                self.sup_f_leader = self.sup_f_leader.max(f);
            } else {
                self.sup_f_followers = self.sup_f_followers.max(f);
            }
        }
    }
}

impl Observer for Kinematics<'_> {
    fn start(&mut self, t0: f64, x0: &[f64]) {
        self.at(t0, x0);
    }
    fn step(&mut self, s: &Step<'_>) {
        self.at(s.t1, s.x1);
    }
    fn jump(&mut self, t: f64, _before: &[f64], after: &[f64]) {
        self.at(t, after);
    }
}
