//! End-to-end scenarios: the control case studies with their formation drawn from a 3D
//! Poisson–Delaunay tetrahedralization, and the theorem numbers beside the paper's.

use control::theorems::{Theorem1, Theorem2, Theorem2Inputs, theorem1, theorem2};
use control::{
    FormationRun, TrackingRun, Vec3, case_study, formation_from_tetrahedralization, settling_time,
};
use dynamics::Method;
use geometry::Point3;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Errors of the facade's scenarios.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// From the control crate.
    #[error(transparent)]
    Control(#[from] control::Error),
    /// From the network model.
    #[error(transparent)]
    Model(#[from] stochgeo::Error),
}

/// Result alias.
pub type Result<T> = std::result::Result<T, Error>;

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
    /// Time (s) after which every velocity error component stays below 0.1 m/s.
    pub velocity_settling_s: f64,
}

/// The formation case study (Section III-C) over 800 s, recorded every `dt_out` s, RK45 at
/// rtol 1e-8.
///
/// # Errors
/// Scenario errors.
pub fn formation_case_study(seed: u64, dt_out: f64) -> Result<FormationStudy> {
    let (_, offsets) = draw_formation(seed)?;
    let f = case_study::formation(offsets.clone());
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
    let init = case_study::formation_initial(offsets.len(), &mut rng);
    let run = f.simulate(
        &init,
        800.0,
        dt_out,
        &Method::Rk45 {
            rtol: 1e-8,
            atol: 1e-8,
        },
        None,
    )?;
    let (r1, r2) = f.dynamics.lipschitz().expect("analytic for the case study");
    let theorem1 = theorem1(&f.graph, r1, r2)?;
    let velocity_settling_s = settling_time(&run.samples, 0.1, 0.0, false);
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
    /// Theorem 2 with ℓ = the cap (steady state) and the sup norms seen on the trajectory.
    pub theorem2: Theorem2,
    /// Inputs used for Theorem 2.
    pub theorem2_inputs: Theorem2Inputs,
    /// Time (s) after which every agent's velocity error components stay below 0.1 m/s before
    /// the first turn.
    pub velocity_settling_s: f64,
    /// After each UE turn: time (s) until the velocity errors are back below 0.1 m/s.
    pub turn_settling_s: Vec<f64>,
}

/// The tracking case study (Section IV-C) over 40 s, recorded every `dt_out` s (a multiple of
/// τ is best), RK4 with step 2 ms.
///
/// # Errors
/// Scenario errors.
pub fn tracking_case_study(seed: u64, dt_out: f64) -> Result<TrackingStudy> {
    let (_, offsets) = draw_formation(seed)?;
    let tr = case_study::tracking(offsets.clone());
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x7ac);
    let init = case_study::tracking_initial(&offsets, &mut rng);
    let run = tr.simulate(&init, 40.0, dt_out, &Method::Rk4 { dt: 0.002 })?;
    let turns = tr.ue.turns.clone();
    let first = turns.first().copied().unwrap_or(f64::INFINITY);
    let before: Vec<_> = run
        .samples
        .iter()
        .copied()
        .filter(|s| s.t < first)
        .collect();
    let velocity_settling_s = settling_time(&before, 0.1, 0.0, true);
    let turn_settling_s = turns
        .iter()
        .enumerate()
        .map(|(k, &t0)| {
            let end = turns.get(k + 1).copied().unwrap_or(f64::INFINITY);
            let win: Vec<_> = run
                .samples
                .iter()
                .copied()
                .filter(|s| s.t >= t0 && s.t < end)
                .collect();
            settling_time(&win, 0.1, t0, true) - t0
        })
        .collect();
    let sup = |which: usize| -> f64 {
        run.samples
            .iter()
            .filter(|s| (which == 0) == (s.uav == 0))
            .map(|s| {
                tr.dynamics
                    .f(s.t, &s.x, &s.v)
                    .iter()
                    .fold(0.0f64, |m, c| m.max(c.abs()))
            })
            .fold(0.0, f64::max)
    };
    let theorem2_inputs = Theorem2Inputs {
        c: tr.c,
        tau: tr.tau,
        ell: tr.ell_max,
        f_followers: sup(1),
        f_leader: sup(0),
        g_ue: 0.0,
        r0: tr.r0,
    };
    let theorem2 = theorem2(&tr.graph, &theorem2_inputs)?;
    Ok(TrackingStudy {
        offsets,
        run,
        theorem2,
        theorem2_inputs,
        velocity_settling_s,
        turn_settling_s,
    })
}
