//! The paper's two case studies (Sections III-C and IV-C) with every parameter it states, and
//! documented choices for those it does not (see docs/model.md).

use crate::Result;
use crate::formation::{Formation, FormationBuilder, LeaderGuidance};
use crate::graph::Graph;
use crate::intrinsic::{CaseStudyDynamics, Vec3};
use crate::swarm::GainSchedule;
use crate::tracking::{GainSharing, Tracking, TrackingBuilder};
use crate::ue::UePath;
use rand::{Rng, RngExt};

/// Altitude of the leader above the UE (m).
pub const ALTITUDE: f64 = 150.0;
/// UAV speed limit (m/s).
pub const VMAX: f64 = 20.0;

/// Formation control of Section III-C: the Fig. 3 graph, f of `Eq: case1-f`, the paper's gain
/// schedule, 20 m/s, leader PD-guided to 150 m above the UE at the origin
/// (k_p = 0.0025 s⁻², k_d = 0.1 s⁻¹: critically damped, time constant 20 s — our choice), with
/// the followers' `offsets` (m). [`formation_builder`] gives the same as a builder, to change a
/// parameter (the speed limit, the noise of `Eq: AWGN`).
///
/// # Errors
/// Not three finite offsets.
pub fn formation(offsets: Vec<Vec3>) -> Result<Formation> {
    formation_builder(offsets).build()
}

/// The unchecked parameters of [`formation`].
pub fn formation_builder(offsets: Vec<Vec3>) -> FormationBuilder {
    Formation::builder(Graph::case_study(), offsets)
        .dynamics(Box::new(CaseStudyDynamics::default()))
        .gain(GainSchedule::paper())
        .vmax(VMAX)
        .leader(LeaderGuidance::Pd {
            target: [0.0, 0.0, ALTITUDE],
            kp: 0.0025,
            kd: 0.1,
        })
        .noise(0.0)
}

/// Initial state of the formation case study: every UAV at rest on the ground; the leader at
/// (−300, −200, 0) m, the followers uniformly within 100 m of it ("the followers randomly take
/// off from the ground").
pub fn formation_initial<R: Rng + ?Sized>(followers: usize, rng: &mut R) -> Vec<(Vec3, Vec3)> {
    let base = [-300.0, -200.0, 0.0];
    let mut v = vec![(base, [0.0; 3])];
    for _ in 0..followers {
        v.push((
            [
                base[0] + rng.random_range(-100.0..100.0),
                base[1] + rng.random_range(-100.0..100.0),
                0.0,
            ],
            [0.0; 3],
        ));
    }
    v
}

/// Swarm tracking of Section IV-C: τ = 0.02 s, zigzag UE at 10 m/s turning at 20 s and 25 s,
/// R₀ = 0 (Q₀ "just including the position of the UE"), ℓ capped at 0.5 (the paper's β = 0.5),
/// δx^max = 0.2 m and δv^max = 0.2 m/s per impulse (≤ 10 m/s², 10 m/s on average) and c = 0.1
/// (our choices: the paper gives none), the Fig. 3 graph with the followers' `offsets` (m), f of
/// `Eq: case1-f`, the leader 150 m above the UE.
///
/// # Errors
/// Not three finite offsets.
pub fn tracking(offsets: Vec<Vec3>) -> Result<Tracking> {
    tracking_builder(offsets).build()
}

/// The unchecked parameters of [`tracking`].
pub fn tracking_builder(offsets: Vec<Vec3>) -> TrackingBuilder {
    Tracking::builder(UePath::case_study())
        .followers(Graph::case_study(), offsets)
        .dynamics(Box::new(CaseStudyDynamics::default()))
        .c(0.1)
        .vmax(VMAX)
        .tau(0.02)
        .saturation(0.2, 0.2)
        .ell_max(0.5)
        .r0(0.0)
        .sharing(GainSharing::Common)
        .leader_offset([0.0, 0.0, ALTITUDE])
}

/// Initial state of the tracking case study: all UAVs at rest; the leader within 10 m of the
/// UE's start (horizontally, at the tracking altitude), each follower within 10 m of its
/// formation slot.
pub fn tracking_initial<R: Rng + ?Sized>(offsets: &[Vec3], rng: &mut R) -> Vec<(Vec3, Vec3)> {
    let mut disk = |r: f64| {
        let rho = r * rng.random::<f64>().sqrt();
        let phi = std::f64::consts::TAU * rng.random::<f64>();
        [rho * phi.cos(), rho * phi.sin()]
    };
    let l = disk(10.0);
    let mut v = vec![([l[0], l[1], ALTITUDE], [0.0; 3])];
    for o in offsets {
        let d = disk(10.0);
        v.push(([o[0] + d[0], o[1] + d[1], ALTITUDE + o[2]], [0.0; 3]));
    }
    v
}
