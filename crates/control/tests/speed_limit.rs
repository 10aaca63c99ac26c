//! The speed limit holds at every integrator step, impulses included, over randomized
//! scenarios; a UE faster than the limit is not followed faster than the limit.
#![allow(missing_docs)]

use dynamics::{Method, Observer, Step};
use rand::rngs::ChaCha8Rng;
use rand::{Rng, RngExt, SeedableRng};
use uavcomp_control::{
    CaseStudyDynamics, GainSharing, Graph, Intrinsic, Tracking, UePath, Vec3, case_study,
};

fn speed(x: &[f64], a: usize) -> f64 {
    (x[6 * a + 3].powi(2) + x[6 * a + 4].powi(2) + x[6 * a + 5].powi(2)).sqrt()
}

/// Watches the raw states (the documented layout: 6 per agent, velocity in 3..6): the largest
/// speed relative to vmax over the start, every step's end and every post-impulse state, and
/// the largest displacement between consecutive post-impulse positions relative to what a UAV
/// at vmax can fly in between.
struct Watch {
    vmax: f64,
    speed_ratio: f64,
    /// max over impulses and agents of |P_k − P_{k−1}| / max(vmax·Δt, |D_k|): what the jump
    /// adds beyond the budget (or beyond the flight, where integration error made the flight
    /// itself longer than the budget).
    displacement_ratio: f64,
    /// max of |D_k| − vmax·Δt (m): the flight's own excess, an integration error.
    flight_excess: f64,
    /// max of (|D_k| − vmax·Δt)/(vmax·Δt).
    flight_excess_ratio: f64,
    steps: usize,
    prev: Option<(f64, Vec<f64>)>,
}

impl Watch {
    fn new(vmax: f64) -> Self {
        Self {
            vmax,
            speed_ratio: 0.0,
            displacement_ratio: 0.0,
            flight_excess: 0.0,
            flight_excess_ratio: 0.0,
            steps: 0,
            prev: None,
        }
    }
    fn speeds(&mut self, x: &[f64]) {
        for a in 0..x.len() / 6 {
            self.speed_ratio = self.speed_ratio.max(speed(x, a) / self.vmax);
        }
    }
}

impl Observer for Watch {
    fn start(&mut self, t0: f64, x0: &[f64]) {
        self.speeds(x0);
        self.prev = Some((t0, x0.to_vec()));
    }
    fn step(&mut self, s: &Step<'_>) {
        self.steps += 1;
        self.speeds(s.x1);
    }
    fn jump(&mut self, t: f64, before: &[f64], after: &[f64]) {
        self.speeds(after);
        let (t0, x0) = self.prev.take().expect("start seen");
        let dist = |x: &[f64], a: usize| {
            (0..3)
                .map(|c| (x[6 * a + c] - x0[6 * a + c]).powi(2))
                .sum::<f64>()
                .sqrt()
        };
        let budget = self.vmax * (t - t0);
        for a in 0..after.len() / 6 {
            let (flown, moved) = (dist(before, a), dist(after, a));
            self.displacement_ratio = self.displacement_ratio.max(moved / budget.max(flown));
            self.flight_excess = self.flight_excess.max(flown - budget);
            self.flight_excess_ratio = self.flight_excess_ratio.max((flown - budget) / budget);
        }
        self.prev = Some((t, after.to_vec()));
    }
}

fn complete_graph(n: usize) -> Graph {
    let a: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| f64::from(u8::from(i != j))).collect())
        .collect();
    Graph::new(&a, &vec![1.0; n]).unwrap()
}

fn log_uniform(rng: &mut impl Rng, lo: f64, hi: f64) -> f64 {
    (lo.ln() + (hi / lo).ln() * rng.random::<f64>()).exp()
}

fn in_ball(rng: &mut impl Rng, r: f64) -> Vec3 {
    loop {
        let v: Vec3 = std::array::from_fn(|_| r * (2.0 * rng.random::<f64>() - 1.0));
        if v.iter().map(|c| c * c).sum::<f64>() <= r * r {
            return v;
        }
    }
}

#[test]
fn no_uav_exceeds_vmax_at_any_step_impulses_included() {
    // Randomized over the whole accepted domain: UEs up to twice the limit, impulse intervals
    // from 5 ms to 0.5 s, saturations from binding to irrelevant (so that the speed limit is
    // what binds), any ℓ cap, both gain sharings, lone leaders and swarms, random initial
    // velocities up to the limit, RK4 and RK45.
    let mut rng = ChaCha8Rng::seed_from_u64(32);
    let mut limited = 0usize;
    for case in 0..40 {
        let vmax = rng.random_range(2.0..40.0);
        let ue_speed = rng.random_range(0.0..2.0 * vmax);
        let start = [rng.random_range(-50.0..50.0), rng.random_range(-50.0..50.0)];
        let ue = match case % 3 {
            0 => UePath::straight(start, ue_speed, rng.random_range(-3.2..3.2)),
            1 => UePath::zigzag(start, ue_speed),
            _ => {
                let wps: Vec<[f64; 2]> = (0..4)
                    .map(|_| {
                        [
                            rng.random_range(-300.0..300.0),
                            rng.random_range(-300.0..300.0),
                        ]
                    })
                    .collect();
                UePath::through_waypoints(start, &wps, ue_speed.max(0.1))
            }
        }
        .unwrap();
        let tau = log_uniform(&mut rng, 0.005, 0.5);
        let n = [0usize, 1, 3, 5][case % 4];
        let offsets: Vec<Vec3> = (0..n).map(|_| in_ball(&mut rng, 60.0)).collect();
        let lead: Vec3 = [0.0, 0.0, rng.random_range(50.0..300.0)];
        let mut b = Tracking::builder(ue.clone())
            .vmax(vmax)
            .tau(tau)
            .saturation(
                log_uniform(&mut rng, 0.01, 100.0),
                log_uniform(&mut rng, 0.01, 100.0),
            )
            .ell_max(rng.random_range(0.05..=1.0))
            .r0(if rng.random::<bool>() {
                0.0
            } else {
                rng.random_range(0.0..5.0)
            })
            .c(rng.random_range(0.0..1.0))
            .sharing(if rng.random::<bool>() {
                GainSharing::Common
            } else {
                GainSharing::PerUav
            })
            .leader_offset(lead);
        if n > 0 {
            let g = if n == 3 && rng.random::<bool>() {
                Graph::case_study()
            } else {
                complete_graph(n)
            };
            b = b.followers(g, offsets.clone());
        }
        if rng.random::<bool>() {
            let f: Box<dyn Intrinsic> = Box::new(CaseStudyDynamics {
                scale: 1e-4,
                altitude: lead[2],
            });
            b = b.dynamics(f);
        }
        let tr = b.build().unwrap();
        let mut slot = |o: Vec3| -> (Vec3, Vec3) {
            let d = in_ball(&mut rng, 20.0);
            let p = [
                start[0] + o[0] + d[0],
                start[1] + o[1] + d[1],
                lead[2] + o[2] + d[2],
            ];
            let s = rng.random::<f64>();
            let v = in_ball(&mut rng, vmax);
            let norm = v.iter().map(|c| c * c).sum::<f64>().sqrt().max(1e-300);
            (p, v.map(|c| c / norm * vmax * s))
        };
        let mut init = vec![slot([0.0; 3])];
        init.extend(offsets.iter().map(|&o| slot(o)));
        let method = match case % 3 {
            0 => Method::Rk4 { dt: tau / 3.0 },
            1 => Method::Rk4 { dt: 0.01 },
            _ => Method::Rk45 {
                rtol: 1e-8,
                atol: 1e-8,
            },
        };
        let mut w = Watch::new(vmax);
        let t_end = 20.0;
        let run = tr
            .simulate_observed(&init, t_end, rng.random_range(0.05..3.0), &method, &mut w)
            .unwrap();
        limited += run.speed_limited_impulses;
        assert!(w.steps > 0);
        // Rounding only: the jump is solved in closed form on the ball, steps are projected.
        assert!(
            w.speed_ratio <= 1.0 + 1e-12,
            "case {case}: speed {} × vmax = {vmax} ({tr:?})",
            w.speed_ratio
        );
        assert!(run.max_speed <= vmax * (1.0 + 1e-12));
        // The jump adds no displacement beyond vmax·Δt (rounding only).
        assert!(
            w.displacement_ratio <= 1.0 + 1e-12,
            "case {case}: displacement {} × vmax·Δt",
            w.displacement_ratio
        );
        // The flight between impulses is ∫ capped velocity: with RK4's convex weights no
        // longer than vmax·Δt (rounding); with Dormand–Prince (one negative weight) up to its
        // local error, rtol·|x| per step with |x| < 10³ m here.
        let flight_tol = if matches!(method, Method::Rk4 { .. }) {
            1e-12 * vmax * tau
        } else {
            1e-5
        };
        assert!(
            w.flight_excess <= flight_tol,
            "case {case} {method:?}: flight {:e} m ({:e} × vmax·Δt) beyond vmax·Δt",
            w.flight_excess,
            w.flight_excess_ratio
        );
    }
    // The randomization reached the regime where the speed limit, not the saturation, binds.
    assert!(limited > 1000, "{limited} speed-limited impulses");
}

#[test]
fn a_ue_faster_than_the_limit_is_followed_at_the_limit() {
    // A lone leader behind a 30 m/s UE with a 20 m/s limit: without saturation of the jumps
    // the impulses pulled it to 30 m/s; now it flies at ≤ 20 m/s and falls behind by ≈ 10 m/s.
    // Its position jumps count against the same budget: flight plus jumps advance it 20 m/s.
    let ue = UePath::straight([0.0, 0.0], 30.0, 0.0).unwrap();
    let tr = Tracking::builder(ue).vmax(20.0).build().unwrap();
    let init = vec![([0.0, 0.0, 150.0], [0.0; 3])];
    let mut w = Watch::new(20.0);
    let run = tr
        .simulate_observed(&init, 40.0, 1.0, &Method::Rk4 { dt: 0.02 }, &mut w)
        .unwrap();
    assert!(w.speed_ratio <= 1.0 + 1e-12, "{}", w.speed_ratio);
    let last = run.samples.last().unwrap();
    assert!(last.v[0] <= 20.0 * (1.0 + 1e-12), "{:?}", last.v);
    assert!(
        last.x[0] <= 800.0 * (1.0 + 1e-12) && last.x[0] > 780.0,
        "{:?}",
        last.x
    );
    // The lag: 30·40 − (distance ≤ 20·40).
    assert!(-last.ex[0] >= 400.0 - 1e-9, "{:?}", last.ex);
    assert!(run.speed_limited_impulses > 1000);
    // The same UE under a 40 m/s limit is tracked.
    let fast = Tracking::builder(UePath::straight([0.0, 0.0], 30.0, 0.0).unwrap())
        .vmax(40.0)
        .build()
        .unwrap();
    let run = fast
        .simulate(&init, 40.0, 1.0, &Method::Rk4 { dt: 0.02 })
        .unwrap();
    let last = run.samples.last().unwrap();
    assert!(
        last.ex.iter().chain(&last.ev).all(|e| e.abs() < 1e-3),
        "{last:?}"
    );
    assert!(run.max_speed <= 40.0 * (1.0 + 1e-12));
}

#[test]
fn a_formation_at_a_low_limit_keeps_every_step_within_it() {
    // At 5 m/s the limit binds for most of the flight. The adaptive RK45 follows the sliding
    // motion on |v| = vmax without shrinking its step (with the constraint acting only from
    // vmax itself, it runs out of its 10⁶-attempt budget at t ≈ 52 s), and every accepted step
    // is within the limit.
    let offsets = vec![[-60.0, 20.0, 40.0], [-30.0, 50.0, 90.0], [10.0, 70.0, 10.0]];
    let f = case_study::formation_builder(offsets)
        .vmax(5.0)
        .build()
        .unwrap();
    let init = case_study::formation_initial(3, &mut ChaCha8Rng::seed_from_u64(1));
    let mut w = Watch::new(5.0);
    let run = f
        .simulate_observed(
            &init,
            800.0,
            800.0,
            &Method::Rk45 {
                rtol: 1e-8,
                atol: 1e-8,
            },
            None,
            &mut w,
        )
        .unwrap();
    assert!(w.speed_ratio <= 1.0 + 1e-12, "{}", w.speed_ratio);
    assert!(
        w.speed_ratio > 1.0 - 1e-5,
        "the limit binds: {}",
        w.speed_ratio
    );
    assert!(run.evaluations < 50_000, "{} evaluations", run.evaluations);
}

#[test]
fn an_initial_speed_above_the_limit_is_refused() {
    let tr = case_study::tracking(vec![[10.0, 0.0, 0.0]; 3]).unwrap();
    let mut init = vec![([0.0, 0.0, 150.0], [0.0; 3]); 4];
    init[2].1 = [0.0, 25.0, 0.0];
    let e = tr
        .simulate(&init, 1.0, 1.0, &Method::Rk4 { dt: 0.01 })
        .unwrap_err();
    assert!(e.to_string().contains("initial speed (m/s) = 25"), "{e}");
    let f = case_study::formation(vec![[10.0, 0.0, 0.0]; 3]).unwrap();
    assert!(
        f.simulate(&init, 1.0, 1.0, &Method::Rk4 { dt: 0.01 }, None)
            .is_err()
    );
}
