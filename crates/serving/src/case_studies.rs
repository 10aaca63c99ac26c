//! The control case studies with their formation drawn from a 3D Poisson–Delaunay
//! tetrahedralization of the network's sampling, and the theorem numbers beside the paper's.

use control::theorems::{
    Theorem1, Theorem2, Theorem2Along, Theorem2Inputs, theorem1, theorem2, theorem2_along,
};
use control::{FormationRun, TrackingRun, Vec3, case_study, formation_from_tetrahedralization};
use dynamics::Method;
use geometry::Point3;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use serde::{Deserialize, Serialize};

pub use crate::error::{Error, Result};

/// Density of the 3D PPP of candidate UAV positions (per m³) from which the formation cell is
/// drawn: 2e-6 /m³ in the 50–300 m slab, ≈ 80 m between neighbours.
pub const FORMATION_DENSITY: f64 = 2e-6;

/// Draws the formation: a 3D PPP in [−500, 500]² × [50, 300] m, its Delaunay tetrahedralization,
/// a uniformly chosen cell with circumradius ≤ 120 m. Returns (cell vertices in m, follower
/// offsets relative to vertex 0 in m).
///
/// # Errors
/// Sampling or geometry errors.
pub fn draw_formation(seed: u64) -> Result<([Vec3; 4], Vec<Vec3>)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let pts = stochgeo::sampling::sample_ppp3_box(
        FORMATION_DENSITY,
        [-500.0, -500.0, 50.0],
        [500.0, 500.0, 300.0],
        &mut rng,
    )?;
    let pts: Vec<Point3> = pts.iter().map(|p| Point3::new(p[0], p[1], p[2])).collect();
    let (cell, offsets) = formation_from_tetrahedralization(&pts, 120.0, &mut rng)?;
    Ok((cell.map(|i| [pts[i].x, pts[i].y, pts[i].z]), offsets))
}

/// Result of the formation case study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FormationStudy {
    /// Follower offsets (m).
    pub offsets: Vec<Vec3>,
    /// The trajectory.
    pub run: FormationRun,
    /// Theorem 1 for the case study.
    pub theorem1: Theorem1,
    /// Time (s) after which every follower's velocity error component stays below 0.1 m/s,
    /// located on the integrator's steps (the same whatever `dt_out`).
    pub velocity_settling_s: f64,
}

/// The formation case study (Section III-C) over 800 s, recorded every `dt_out` s, RK45 at
/// rtol 1e-8; the settling time is measured on the integrator's steps, not on the record.
///
/// # Errors
/// Scenario errors.
pub fn formation_case_study(seed: u64, dt_out: f64) -> Result<FormationStudy> {
    let (_, offsets) = draw_formation(seed)?;
    let f = case_study::formation(offsets.clone())?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
    let init = case_study::formation_initial(offsets.len(), &mut rng);
    let mut settling = f.velocity_settling(0.1, &[(0.0, f64::INFINITY)])?;
    let run = f.simulate_observed(
        &init,
        800.0,
        dt_out,
        &Method::Rk45 {
            rtol: 1e-8,
            atol: 1e-8,
        },
        None,
        &mut settling,
    )?;
    let (r1, r2) = f
        .dynamics()
        .lipschitz()
        .expect("analytic for the case study");
    let theorem1 = theorem1(f.graph(), r1, r2)?;
    let velocity_settling_s = settling.times()[0];
    Ok(FormationStudy {
        offsets,
        run,
        theorem1,
        velocity_settling_s,
    })
}

/// Result of the tracking case study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrackingStudy {
    /// Follower offsets (m).
    pub offsets: Vec<Vec3>,
    /// The trajectory.
    pub run: TrackingRun,
    /// Theorem 2 with ℓ = the cap (steady state) and the sup norms over the integrator's steps.
    pub theorem2: Theorem2,
    /// Inputs used for Theorem 2.
    pub theorem2_inputs: Theorem2Inputs,
    /// Theorem 2's condition at every acting impulse of the run (the saturation and the speed
    /// limit cut ℓ_k below the cap in the transients).
    pub theorem2_along: Theorem2Along,
    /// Time (s) after which every agent's velocity error components stay below 0.1 m/s before
    /// the first turn, located on the integrator's steps (the same whatever `dt_out`).
    pub velocity_settling_s: f64,
    /// After each UE turn: time (s) until the velocity errors are back below 0.1 m/s (for
    /// good, up to the next turn), located the same way.
    pub turn_settling_s: Vec<f64>,
}

/// The tracking case study (Section IV-C) over 40 s, recorded every `dt_out` s, RK4 with step
/// 2 ms; settling times and Theorem 2's sup norms are measured on the integrator's steps, so
/// they do not depend on `dt_out`.
///
/// # Errors
/// Scenario errors.
pub fn tracking_case_study(seed: u64, dt_out: f64) -> Result<TrackingStudy> {
    let (_, offsets) = draw_formation(seed)?;
    let tr = case_study::tracking(offsets.clone())?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x7ac);
    let init = case_study::tracking_initial(&offsets, &mut rng);
    let turns = tr.ue().turns().to_vec();
    // [0, first turn), then [turn k, turn k+1), the last one open.
    let mut bounds = vec![0.0];
    bounds.extend(&turns);
    bounds.push(f64::INFINITY);
    let windows: Vec<(f64, f64)> = bounds.windows(2).map(|w| (w[0], w[1])).collect();
    let mut settling = tr.velocity_settling(0.1, true, &windows)?;
    let run = tr.simulate_observed(
        &init,
        40.0,
        dt_out,
        &Method::Rk4 { dt: 0.002 },
        &mut settling,
    )?;
    let settled = settling.times();
    let velocity_settling_s = settled[0];
    let turn_settling_s = turns
        .iter()
        .zip(&settled[1..])
        .map(|(t0, s)| s - t0)
        .collect();
    let theorem2_inputs = Theorem2Inputs {
        c: tr.c(),
        tau: tr.tau(),
        ell: tr.ell_max(),
        f_followers: run.sup_f_followers,
        f_leader: run.sup_f_leader,
        g_ue: 0.0,
        r0: tr.r0(),
        vmax: tr.vmax(),
        ue_speed: tr.ue().speed(),
    };
    let theorem2 = theorem2(
        tr.graph().expect("the case study has followers"),
        &theorem2_inputs,
    )?;
    let theorem2_along = theorem2_along(&theorem2, &run.ells);
    Ok(TrackingStudy {
        offsets,
        run,
        theorem2,
        theorem2_inputs,
        theorem2_along,
        velocity_settling_s,
        turn_settling_s,
    })
}

/// The formation case study of `seed` (same formation and initial state as
/// [`formation_case_study`]) with the speed limit `vmax` (m/s) instead of 20 m/s: the time (s)
/// after which every follower's velocity-error component stays below 0.1 m/s within `t_end`
/// (s), located on the integrator's steps. Tests the paper's "this convergence time decreases
/// with higher UAV speed" (Section III-C).
///
/// # Errors
/// vmax ≤ 0 or NaN, t_end invalid, integration failure.
pub fn formation_settling_time(seed: u64, vmax: f64, t_end: f64) -> Result<f64> {
    let (_, offsets) = draw_formation(seed)?;
    let f = case_study::formation_builder(offsets.clone())
        .vmax(vmax)
        .build()?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
    let init = case_study::formation_initial(offsets.len(), &mut rng);
    let mut settling = f.velocity_settling(0.1, &[(0.0, f64::INFINITY)])?;
    // Nothing is recorded but the ends: the measurement is on the steps.
    f.simulate_observed(
        &init,
        t_end,
        t_end.max(f64::MIN_POSITIVE),
        &Method::Rk45 {
            rtol: 1e-8,
            atol: 1e-8,
        },
        None,
        &mut settling,
    )?;
    Ok(settling.times()[0])
}

/// The noisy formation of `Eq: AWGN` as an output: the mean over `runs` Euler–Maruyama runs
/// (step 0.05 s; run r uses ChaCha8 stream r of `seed`) of the followers' squared error
/// ‖ξ‖² = Σ‖ξx‖² + ‖ξv‖² (m², m²/s²) at each of `times` (s, increasing), for noise intensity
/// `sigma` (1/s^{3/2}); the formation and initial state of [`formation_case_study`]. Each entry
/// is (mean, the half-width of its 95 % interval over the independent runs —
/// `montecarlo::stats::Mean`).
///
/// # Errors
/// σ < 0, fewer than two runs, times not increasing or beyond 3600 s, integration failure.
pub fn noisy_formation_mse(
    seed: u64,
    sigma: f64,
    runs: u32,
    times: &[f64],
) -> Result<Vec<(f64, f64)>> {
    if runs < 2 {
        return Err(Error::InvalidParameter {
            name: "number of noisy runs",
            value: f64::from(runs),
            valid: ">= 2 (an interval needs two)",
        });
    }
    let t_end = times.last().copied().unwrap_or(0.0);
    if !(t_end > 0.0 && t_end <= 3600.0) || times.windows(2).any(|w| w[0] >= w[1] || w[1].is_nan())
    {
        return Err(Error::InvalidParameter {
            name: "last output time (s)",
            value: t_end,
            valid: "times increasing, the last in (0, 3600]",
        });
    }
    if let Some(t) = times.iter().find(|t| t.fract() != 0.0) {
        return Err(Error::InvalidParameter {
            name: "output time (s)",
            value: *t,
            valid: "a whole number of seconds",
        });
    }
    let (_, offsets) = draw_formation(seed)?;
    let f = case_study::formation_builder(offsets.clone())
        .noise(sigma)
        .build()?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
    let init = case_study::formation_initial(offsets.len(), &mut rng);
    let method = Method::EulerMaruyama {
        dt: 0.05,
        sigma: vec![0.0; 6 * (offsets.len() + 1)],
    };
    let mut mse = vec![0.0; times.len()];
    let mut spread = vec![montecarlo::stats::Mean::default(); times.len()];
    for r in 0..runs {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(u64::from(r));
        // Recorded every second: `times` must be whole seconds to be found (checked below).
        let run = f.simulate(&init, t_end, 1.0, &method, Some(&mut rng))?;
        for ((m, sp), &t) in mse.iter_mut().zip(&mut spread).zip(times) {
            let e = run
                .samples
                .iter()
                .filter(|s| s.uav > 0 && (s.t - t).abs() < 1e-9)
                .map(|s| s.ex.iter().chain(&s.ev).map(|e| e * e).sum::<f64>())
                .sum::<f64>();
            *m += e / f64::from(runs);
            sp.add(e);
        }
    }
    mse.iter()
        .zip(&spread)
        .map(|(&m, sp)| Ok((m, sp.estimate("noisy formation mean-square error")?.1)))
        .collect()
}
