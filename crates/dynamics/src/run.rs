//! The integration loop: stop times, the three methods, projection, jumps, observers.

use crate::dense::{Derivatives, NoObserver, Observer, Step};
use crate::stepper::Stepper;
use crate::{Error, MAX_ADAPTIVE_STEPS, Method, Problem, Result, RngLike, System, Trajectory};

/// Integrates `sys` over the problem's horizon with `method`, calling `jump(t_k, x)` at each
/// impulse instant (x is x(t_k) on entry and must become x(t_k⁺)). `rng` is required for
/// Euler–Maruyama and ignored otherwise. The same as [`integrate_observed`] with an observer
/// that observes nothing.
///
/// # Errors
/// Invalid method parameters or schedule; a deterministic method for a system with diffusion
/// ([`Error::DiffusionIgnored`]); step-size underflow or the RK45 step budget
/// ([`Error::StepBudget`]); non-finite state.
pub fn integrate<S: System>(
    sys: &S,
    method: &Method,
    p: &Problem,
    jump: &mut dyn FnMut(f64, &mut [f64]),
    rng: Option<&mut dyn RngLike>,
) -> Result<Trajectory> {
    integrate_observed(sys, method, p, jump, rng, &mut NoObserver)
}

fn validate<S: System>(sys: &S, method: &Method, p: &Problem, has_rng: bool) -> Result<()> {
    let n = sys.dim();
    if p.x0.len() != n {
        return Err(Error::InvalidParameter {
            name: "initial state length",
            value: p.x0.len() as f64,
            valid: "equal to System::dim()",
        });
    }
    if !(p.t_end >= p.t0 && p.t0.is_finite() && p.t_end.is_finite()) {
        return Err(Error::InvalidParameter {
            name: "end time (s)",
            value: p.t_end,
            valid: ">= t0, finite",
        });
    }
    for w in p.impulses.windows(2) {
        if w[1] <= w[0] {
            return Err(Error::InvalidParameter {
                name: "impulse instant (s)",
                value: w[1],
                valid: "strictly increasing",
            });
        }
    }
    match method {
        Method::Rk4 { dt } | Method::EulerMaruyama { dt, .. } if !(*dt > 0.0 && dt.is_finite()) => {
            Err(Error::InvalidParameter {
                name: "step dt (s)",
                value: *dt,
                valid: "> 0 and finite",
            })
        }
        Method::Rk45 { rtol, atol } if !(*rtol > 0.0 && *atol >= 0.0) => {
            Err(Error::InvalidParameter {
                name: "rtol",
                value: *rtol,
                valid: "rtol > 0, atol >= 0",
            })
        }
        // Why an error and not a silent switch to Euler–Maruyama: the caller chose the step
        // control (dt, or rtol/atol) and supplied no rng; a different method with a different
        // accuracy order would answer another question than the one asked.
        Method::Rk4 { .. } | Method::Rk45 { .. } if sys.noise_dim() > 0 => {
            Err(Error::DiffusionIgnored {
                method: if matches!(method, Method::Rk4 { .. }) {
                    "RK4"
                } else {
                    "RK45"
                },
                noise_dim: sys.noise_dim(),
            })
        }
        Method::EulerMaruyama { sigma, .. } if sigma.len() != n || !has_rng => {
            Err(Error::InvalidParameter {
                name: "noise amplitudes σ / rng",
                value: sigma.len() as f64,
                valid: "one σ per state component, and an rng",
            })
        }
        _ => Ok(()),
    }
}

/// The steps (t₀, t₁, h) of a fixed-step method on [t, stop]: ⌈(stop − t)/dt⌉ equal steps of
/// h = (stop − t)/steps, step s from t + s·h; t₁ is where the next one starts (`stop` for the
/// last), so reported steps tile the segment exactly.
fn fixed_steps(t: f64, stop: f64, dt: f64) -> impl Iterator<Item = (f64, f64, f64)> {
    let steps = ((stop - t) / dt).ceil().max(1.0) as usize;
    let h = (stop - t) / steps as f64;
    let at = move |s: usize| if s == steps { stop } else { t + s as f64 * h };
    (0..steps).map(move |s| (at(s), at(s + 1), h))
}

/// Buffers of the loop that an observer's [`Step`] borrows.
struct Buffers {
    /// State at the start of the current step (or before a jump).
    prev: Vec<f64>,
    /// F at the end of a step (RK4 dense output, or after a projection).
    dx1: Vec<f64>,
    /// Shampine's quartic term.
    quartic: Vec<f64>,
}

/// Integrates as [`integrate`] does and shows `observer` the initial state, every accepted
/// step (after [`System::project`], with its continuous extension: see [`Step::poly`]) and
/// both limits of the state at every impulse. The trajectory and the steps are the same as
/// without an observer; only the right-hand-side count grows when an RK4 observer asks for
/// dense output ([`Observer::dense`]: one evaluation per step).
///
/// ```
/// use uavcomp_dynamics::{integrate_observed, Method, Observer, Problem, Step, System};
/// struct Decay;
/// impl System for Decay {
///     fn dim(&self) -> usize { 1 }
///     fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) { dx[0] = -x[0]; }
/// }
/// /// The time (s) at which x falls through 0.5, located on the steps' interpolants.
/// struct Half(Option<f64>);
/// impl Observer for Half {
///     fn dense(&self) -> bool { true }
///     fn step(&mut self, s: &Step<'_>) {
///         if let Some(th) = s.poly(&[(0, 1.0)]).shifted(0.5).sign_changes(0.0, 1.0).first() {
///             self.0 = Some(s.t0 + th * s.h());
///         }
///     }
/// }
/// let p = Problem { t0: 0.0, t_end: 2.0, x0: vec![1.0], impulses: vec![], breakpoints: vec![], outputs: vec![2.0] };
/// let mut half = Half(None);
/// integrate_observed(&Decay, &Method::Rk4 { dt: 0.1 }, &p, &mut |_, _| {}, None, &mut half).unwrap();
/// assert!((half.0.unwrap() - 2f64.ln()).abs() < 1e-6);
/// ```
///
/// # Errors
/// As [`integrate`]; a jump that makes the state non-finite is [`Error::NonFinite`].
pub fn integrate_observed<S: System>(
    sys: &S,
    method: &Method,
    p: &Problem,
    jump: &mut dyn FnMut(f64, &mut [f64]),
    mut rng: Option<&mut dyn RngLike>,
    observer: &mut dyn Observer,
) -> Result<Trajectory> {
    validate(sys, method, p, rng.is_some())?;
    let n = sys.dim();
    // Stop times: impulses, breakpoints, outputs, end — merged, deduplicated.
    let mut stops: Vec<f64> = p
        .impulses
        .iter()
        .chain(&p.breakpoints)
        .chain(&p.outputs)
        .copied()
        .filter(|&t| t > p.t0 && t <= p.t_end)
        .collect();
    stops.push(p.t_end);
    stops.sort_by(f64::total_cmp);
    stops.dedup();
    let dense = observer.dense();
    let mut st = Stepper::new(sys, n);
    let mut buf = Buffers {
        prev: vec![0.0; n],
        dx1: vec![0.0; n],
        quartic: vec![0.0; n],
    };
    let mut x = p.x0.clone();
    let mut t = p.t0;
    let mut tr = Trajectory::default();
    let (mut oi, mut ii) = (0usize, 0usize);
    let record = |tr: &mut Trajectory, oi: &mut usize, t: f64, x: &[f64]| {
        while *oi < p.outputs.len() && p.outputs[*oi] <= t {
            if p.outputs[*oi] == t {
                tr.times.push(t);
                tr.states.push(x.to_vec());
            }
            *oi += 1;
        }
    };
    observer.start(t, &x);
    record(&mut tr, &mut oi, t, &x);
    let mut h_adapt: Option<f64> = None;
    let mut attempts = 0usize;
    let mut out = vec![0.0; n];
    for &stop in &stops {
        let len = stop - t;
        st.segment = (t, stop);
        if len > 0.0 {
            match method {
                Method::Rk4 { dt } => {
                    for (t0, t1, h) in fixed_steps(t, stop, *dt) {
                        buf.prev.copy_from_slice(&x);
                        st.rk4(t0, &mut x, h);
                        sys.project(t1, &mut x);
                        let derivatives = if dense {
                            st.f_into(t1, &x, &mut buf.dx1);
                            Some(Derivatives {
                                dx0: &st.k[0],
                                dx1: &buf.dx1,
                                quartic: None,
                            })
                        } else {
                            None
                        };
                        observer.step(&Step {
                            t0,
                            t1,
                            x0: &buf.prev,
                            x1: &x,
                            derivatives,
                        });
                    }
                }
                Method::EulerMaruyama { dt, sigma } => {
                    let r = rng.as_deref_mut().expect("checked");
                    let mut dw = vec![0.0; sys.noise_dim()];
                    let mut incr = vec![0.0; n];
                    for (ts, t1, h) in fixed_steps(t, stop, *dt) {
                        let sq = h.sqrt();
                        buf.prev.copy_from_slice(&x);
                        st.f(ts, &x, 0);
                        // Itô: drift and diffusion both evaluated at the start of the step.
                        for i in 0..n {
                            incr[i] = h * st.k[0][i] + sigma[i] * sq * r.normal();
                        }
                        if !dw.is_empty() {
                            for w in &mut dw {
                                *w = sq * r.normal();
                            }
                            sys.diffusion(ts, &x, &dw, &mut incr);
                        }
                        for i in 0..n {
                            x[i] += incr[i];
                        }
                        sys.project(t1, &mut x);
                        observer.step(&Step {
                            t0: ts,
                            t1,
                            x0: &buf.prev,
                            x1: &x,
                            derivatives: None,
                        });
                    }
                }
                Method::Rk45 { rtol, atol } => {
                    let mut tc = t;
                    let mut h = h_adapt
                        .unwrap_or_else(|| (len * 1e-3).max(1e-6 * len))
                        .min(len);
                    while tc < stop {
                        attempts += 1;
                        if attempts > MAX_ADAPTIVE_STEPS {
                            return Err(Error::StepBudget {
                                t: tc,
                                h,
                                budget: MAX_ADAPTIVE_STEPS,
                            });
                        }
                        let last = tc + h >= stop * (1.0 - 1e-15) - 1e-300;
                        let hh = if last { stop - tc } else { h };
                        let err = st.dopri(tc, &x, hh, *rtol, *atol, &mut out);
                        if err <= 1.0 {
                            let t0 = tc;
                            tc = if last { stop } else { tc + hh };
                            buf.prev.copy_from_slice(&x);
                            x.copy_from_slice(&out);
                            let projected = sys.project(tc, &mut x);
                            let derivatives = if !dense {
                                None
                            } else if projected {
                                // Shampine's extension ends at the unprojected state: fall
                                // back to the Hermite cubic through the projected one.
                                st.f_into(tc, &x, &mut buf.dx1);
                                Some(Derivatives {
                                    dx0: &st.k[0],
                                    dx1: &buf.dx1,
                                    quartic: None,
                                })
                            } else {
                                st.dopri_quartic(hh, &mut buf.quartic);
                                Some(Derivatives {
                                    dx0: &st.k[0],
                                    dx1: &st.k[6],
                                    quartic: Some(&buf.quartic),
                                })
                            };
                            observer.step(&Step {
                                t0,
                                t1: tc,
                                x0: &buf.prev,
                                x1: &x,
                                derivatives,
                            });
                            let fac = if err == 0.0 {
                                5.0
                            } else {
                                (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
                            };
                            if !last || fac < 1.0 {
                                h = hh * fac;
                            }
                        } else {
                            h = hh * (0.9 * err.powf(-0.2)).clamp(0.1, 0.9);
                            if h < 1e-14 * stop.abs().max(1.0) {
                                return Err(Error::StepUnderflow { t: tc, h });
                            }
                        }
                    }
                    h_adapt = Some(h);
                }
            }
            t = stop;
            if x.iter().any(|v| !v.is_finite()) {
                return Err(Error::NonFinite { t });
            }
        }
        record(&mut tr, &mut oi, t, &x);
        while ii < p.impulses.len() && p.impulses[ii] <= t {
            if p.impulses[ii] == t {
                buf.prev.copy_from_slice(&x);
                jump(t, &mut x);
                if x.iter().any(|v| !v.is_finite()) {
                    return Err(Error::NonFinite { t });
                }
                observer.jump(t, &buf.prev, &x);
            }
            ii += 1;
        }
    }
    tr.evaluations = st.evals;
    Ok(tr)
}
