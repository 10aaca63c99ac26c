//! Observers, continuous extensions and projection, against closed forms.
#![allow(missing_docs)]

use uavcomp_dynamics::{
    Method, Observer, Problem, Step, System, equidistant, integrate, integrate_observed,
};

/// The harmonic oscillator x″ = −x: (x, v) = (cos t, −sin t) from (1, 0).
struct Oscillator;
impl System for Oscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -x[0];
    }
}

fn problem(t_end: f64, outputs: Vec<f64>) -> Problem {
    Problem {
        t0: 0.0,
        t_end,
        x0: vec![1.0, 0.0],
        outputs,
        ..Problem::default()
    }
}

/// Records every step's interpolation error at interior points against cos t, and the steps.
#[derive(Default)]
struct Interior {
    dense: bool,
    max_err: f64,
    max_end_mismatch: f64,
    steps: Vec<(f64, f64)>,
    order: usize,
}
impl Observer for Interior {
    fn dense(&self) -> bool {
        self.dense
    }
    fn step(&mut self, s: &Step<'_>) {
        self.steps.push((s.t0, s.t1));
        self.order = s.order();
        let p = s.poly(&[(0, 1.0)]);
        self.max_end_mismatch = self
            .max_end_mismatch
            .max((p.eval(0.0) - s.x0[0]).abs())
            .max((p.eval(1.0) - s.x1[0]).abs());
        for th in [0.13, 0.5, 0.77] {
            let t = s.t0 + th * s.h();
            self.max_err = self.max_err.max((p.eval(th) - t.cos()).abs());
        }
    }
}

/// The oscillator integrated under an [`Interior`] observer.
fn interior(m: &Method, p: &Problem, dense: bool) -> Interior {
    let mut obs = Interior {
        dense,
        ..Interior::default()
    };
    integrate_observed(&Oscillator, m, p, &mut |_, _| {}, None, &mut obs).unwrap();
    obs
}

#[test]
fn shampine_extension_stays_within_the_tolerance_between_steps() {
    // The dense output of order 4 has errors of the order of the local error: within a small
    // multiple of the tolerance at interior points, while a linear interpolant of the same
    // steps is off by h²/8 (large steps: ≈ 1e-3 at rtol 1e-9 … here far above).
    for rtol in [1e-6, 1e-9] {
        let m = Method::Rk45 { rtol, atol: rtol };
        let obs = interior(&m, &problem(10.0, vec![10.0]), true);
        assert_eq!(obs.order, 4);
        assert!(obs.max_end_mismatch < 1e-15, "{}", obs.max_end_mismatch);
        assert!(obs.max_err < 50.0 * rtol, "rtol {rtol}: {}", obs.max_err);
        let lin = interior(&m, &problem(10.0, vec![10.0]), false);
        assert_eq!(lin.order, 1);
        assert!(lin.max_err > 1e3 * rtol, "linear {}", lin.max_err);
    }
}

#[test]
fn shampine_extension_is_of_order_four() {
    // Steps pinned to the output grid (a loose tolerance lets every step run to the next stop):
    // the error at interior points is O(h⁵), halving h divides it by ≈ 32 (the Hermite cubic
    // through the same ends would give ≈ 16).
    let err = |dt: f64| {
        let outputs: Vec<f64> = (0..=(4.0 / dt).round() as u32)
            .map(|i| f64::from(i) * dt)
            .collect();
        let obs = interior(
            &Method::Rk45 {
                rtol: 1.0,
                atol: 1.0,
            },
            &problem(4.0, outputs),
            true,
        );
        // Skip the first segment, where the initial step size is still growing.
        assert!(
            obs.steps
                .iter()
                .filter(|s| s.0 >= dt)
                .all(|s| (s.1 - s.0 - dt).abs() < 1e-12)
        );
        obs.max_err
    };
    let ratio = err(0.2) / err(0.1);
    assert!((26.0..40.0).contains(&ratio), "ratio {ratio}");
}

#[test]
fn hermite_extension_of_rk4_is_of_order_three() {
    // The Hermite cubic's error is O(h⁴): halving the step divides it by ≈ 16.
    let err = |dt: f64| {
        let obs = interior(&Method::Rk4 { dt }, &problem(6.0, vec![6.0]), true);
        assert_eq!(obs.order, 3);
        obs.max_err
    };
    let ratio = err(0.2) / err(0.1);
    assert!((12.0..20.0).contains(&ratio), "ratio {ratio}");
}

/// Counts what it sees, to check that the steps tile the horizon and that jumps come with
/// both limits.
#[derive(Default)]
struct Tiling {
    start: Option<(f64, Vec<f64>)>,
    steps: Vec<(f64, f64, Vec<f64>, Vec<f64>)>,
    jumps: Vec<(f64, Vec<f64>, Vec<f64>)>,
}
impl Observer for Tiling {
    fn start(&mut self, t0: f64, x0: &[f64]) {
        self.start = Some((t0, x0.to_vec()));
    }
    fn step(&mut self, s: &Step<'_>) {
        self.steps.push((s.t0, s.t1, s.x0.to_vec(), s.x1.to_vec()));
    }
    fn jump(&mut self, t: f64, before: &[f64], after: &[f64]) {
        self.jumps.push((t, before.to_vec(), after.to_vec()));
    }
}

#[test]
fn observed_steps_tile_the_horizon_and_do_not_change_the_trajectory() {
    let impulses = equidistant(0.0, 0.7, 5.0).unwrap();
    let outputs: Vec<f64> = (0..=50).map(|i| 0.1 * f64::from(i)).collect();
    let p = Problem {
        impulses: impulses.clone(),
        ..problem(5.0, outputs)
    };
    let kick = |_t: f64, x: &mut [f64]| x[1] *= 0.5;
    for m in [
        Method::Rk4 { dt: 0.03 },
        Method::Rk45 {
            rtol: 1e-9,
            atol: 1e-12,
        },
    ] {
        let plain = integrate(&Oscillator, &m, &p, &mut kick.clone(), None).unwrap();
        let mut obs = Tiling::default();
        let seen =
            integrate_observed(&Oscillator, &m, &p, &mut kick.clone(), None, &mut obs).unwrap();
        assert_eq!(plain.states, seen.states, "{m:?}");
        assert_eq!(obs.start, Some((0.0, vec![1.0, 0.0])));
        // Consecutive steps meet, except across a jump where the next step starts from x(t⁺).
        let mut t = 0.0;
        let mut x = vec![1.0, 0.0];
        for (t0, t1, x0, x1) in &obs.steps {
            assert_eq!(*t0, t);
            if let Some((_, before, after)) = obs.jumps.iter().find(|j| j.0 == *t0) {
                assert_eq!(&x, before);
                assert_eq!(x0, after);
                assert_eq!(after[1], 0.5 * before[1]);
            } else {
                assert_eq!(x0, &x);
            }
            assert!(t1 > t0);
            t = *t1;
            x = x1.clone();
        }
        assert_eq!(t, 5.0);
        assert_eq!(
            obs.jumps.iter().map(|j| j.0).collect::<Vec<_>>(),
            impulses,
            "{m:?}"
        );
    }
}

/// First crossing of x = 0.3 by cos t (at acos 0.3) located on the steps' interpolants.
struct Crossing(Option<f64>);
impl Observer for Crossing {
    fn dense(&self) -> bool {
        true
    }
    fn step(&mut self, s: &Step<'_>) {
        if self.0.is_none() {
            let p = s.poly(&[(0, 1.0)]).shifted(0.3);
            if let Some(th) = p.sign_changes(0.0, 1.0).first() {
                self.0 = Some(s.t0 + th * s.h());
            }
        }
    }
}

#[test]
fn an_event_located_on_the_steps_does_not_depend_on_the_output_grid() {
    // The output times are stop times, so they change the step sequence; an event located on
    // the continuous extension moves only by the integration error, not by the output step.
    let exact = 0.3f64.acos();
    for m in [
        Method::Rk45 {
            rtol: 1e-10,
            atol: 1e-12,
        },
        Method::Rk4 { dt: 0.01 },
    ] {
        let mut found = vec![];
        for dt_out in [0.013, 0.1, 1.0, 3.0] {
            let outputs: Vec<f64> = (0..=(3.0 / dt_out) as u32)
                .map(|i| f64::from(i) * dt_out)
                .collect();
            let mut c = Crossing(None);
            integrate_observed(
                &Oscillator,
                &m,
                &problem(3.0, outputs),
                &mut |_, _| {},
                None,
                &mut c,
            )
            .unwrap();
            found.push(c.0.unwrap());
        }
        for f in &found {
            assert!((f - exact).abs() < 1e-8, "{m:?}: {found:?} vs {exact}");
        }
    }
}

/// Uniform rotation on the unit circle with a constraint |x| ≤ 1: RK4 drifts outwards by
/// O(h⁵) per step on the exact invariant; the projection holds it at every step.
struct Circle;
impl System for Circle {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        // Spiral outward slightly so that the constraint binds: ẋ = Jx + 0.01x.
        dx[0] = -x[1] + 0.01 * x[0];
        dx[1] = x[0] + 0.01 * x[1];
    }
    fn project(&self, _t: f64, x: &mut [f64]) -> bool {
        let r = x[0].hypot(x[1]);
        if r > 1.0 {
            x[0] /= r;
            x[1] /= r;
            true
        } else {
            false
        }
    }
}

#[derive(Default)]
struct Radius(f64, usize);
impl Observer for Radius {
    fn step(&mut self, s: &Step<'_>) {
        self.0 = self.0.max(s.x1[0].hypot(s.x1[1]));
        self.1 += 1;
    }
}

#[test]
fn projection_holds_the_constraint_at_every_step() {
    let p = Problem {
        x0: vec![0.9, 0.0],
        ..problem(100.0, vec![100.0])
    };
    for m in [
        Method::Rk4 { dt: 0.05 },
        Method::Rk45 {
            rtol: 1e-8,
            atol: 1e-10,
        },
    ] {
        let mut r = Radius::default();
        let tr = integrate_observed(&Circle, &m, &p, &mut |_, _| {}, None, &mut r).unwrap();
        assert!(r.1 > 100);
        assert!(r.0 <= 1.0 + 1e-15, "{m:?}: {}", r.0);
        // The spiral reached the circle (ln(1/0.9)/0.01 ≈ 10.5 s) and stays on it.
        let end = tr.states[0][0].hypot(tr.states[0][1]);
        assert!((end - 1.0).abs() < 1e-15, "{end}");
    }
}
