//! The interferer field around the moving user: where the UAVs outside the swarm are at each
//! output time, and which of them the user sees (`docs/model.md`, "Swarm serving a moving
//! user").
//!
//! **The disk that follows the user** ([`Field::FollowUser`]): the engine's drop on the
//! network's disk of radius R around the user's start is continued beyond R
//! ([`montecarlo::LinkModel::drop_beyond`]) to the radius R + D + w, D the user's largest
//! distance from its start over the horizon and w the interferers' reach (their patrol radius,
//! 0 when they hover); at every output time the user sees the UAVs within R of it
//! (horizontally), and its serving swarm. For hovering (or independently displaced) UAVs this
//! is a PPP on the disk of radius R around the user at every time — the network's own law, so
//! the snapshot at any time is the engine's and the analysis applies; with [`Field::StartDisk`]
//! the user drifts towards the edge of the start's disk and sees fewer interferers on one side.
//!
//! **Mobile interferers** ([`Interferers::RandomWaypoint`]): each UAV outside the swarm walks
//! from its drawn position through waypoints uniform in the disk of radius w around that
//! position at constant speed, without pauses (the random-waypoint model, Bettstetter, Hartenstein
//! & Pérez-Costa, *Wireless Networks* 10, 2004, with a home-centred area). Every UAV's
//! displacement is an independent copy of the same walk, independent of its start, so by the
//! displacement theorem (Kingman, *Poisson Processes*, 1993, §5.5) the field is a homogeneous
//! PPP at every time; its height is kept.

use control::{UePath, Vec3};
use montecarlo::{LinkModel, Realisation};
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::error::{Result, invalid};
use crate::links::Geo;
use crate::motion::{MAX_SPEED, Motion};

/// Largest mean number of UAVs per drop λπR² (bounds the memory of one drop; with a disk that
/// follows the user, of the continued drop).
pub const MAX_MEAN_UAVS: f64 = 1e5;

/// Which UAVs the moving user sees.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Field {
    /// The network's disk of radius R centred at the user's start (the engine's drop only):
    /// the field is not stationary around a user that moves towards its edge.
    StartDisk,
    /// A disk of radius R that follows the user (see the module documentation).
    FollowUser,
}

/// How the UAVs outside the serving swarm move.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Interferers {
    /// They hover where they were drawn.
    Hover,
    /// A random-waypoint walk around each UAV's drawn position (see the module documentation).
    RandomWaypoint {
        /// Speed (m/s), in (0, [`MAX_SPEED`]].
        speed: f64,
        /// Radius w of the waypoint disk around the drawn position (m), > 0 and finite.
        radius: f64,
    },
}

impl Interferers {
    pub(crate) fn validate(&self) -> Result<()> {
        if let Self::RandomWaypoint { speed, radius } = *self {
            if !(speed > 0.0 && speed <= MAX_SPEED) {
                return Err(invalid(
                    "interferer speed (m/s)",
                    speed,
                    "in (0, MAX_SPEED = 100]",
                ));
            }
            if !(radius > 0.0 && radius.is_finite()) {
                return Err(invalid(
                    "interferer waypoint radius (m)",
                    radius,
                    "> 0 and finite",
                ));
            }
        }
        Ok(())
    }

    /// How far a UAV can be from its drawn position (m).
    pub(crate) fn reach(&self) -> f64 {
        match *self {
            Self::Hover => 0.0,
            Self::RandomWaypoint { radius, .. } => radius,
        }
    }
}

/// The largest distance (m) from its start the user can reach over `horizon` (s): its speed ×
/// the horizon, or the waypoint disk's radius for a waypoint walk (its legs stay in the disk).
pub(crate) fn user_reach(motion: &Motion, horizon: f64) -> f64 {
    let run = motion.speed() * horizon;
    match *motion {
        Motion::RandomWaypoint { radius, .. } => run.min(radius),
        _ => run,
    }
}

/// The mean UAV count λπ(R + D + w)² of the drop that a following disk needs (`lambda_pi` =
/// λπ per m², R the network's radius, D = [`user_reach`], w the interferers' reach).
///
/// # Errors
/// Above [`MAX_MEAN_UAVS`].
pub(crate) fn check_extended_count(lambda_pi: f64, radius: f64, extra: f64) -> Result<f64> {
    let u = lambda_pi * (radius + extra).powi(2);
    if u > MAX_MEAN_UAVS {
        return Err(invalid(
            "mean UAV count of the disk that follows the user λπ(R + reach)²",
            u,
            "<= MAX_MEAN_UAVS = 1e5: shorten the horizon, slow the user or shrink the disk",
        ));
    }
    Ok(u)
}

/// The largest distance (m) of `path` from its start over [0, `horizon`]: on straight legs the
/// distance is convex, so its maximum is at a turn or at the end.
fn path_reach(path: &UePath, horizon: f64) -> f64 {
    let s = path.start();
    let d = |t: f64| {
        let p = path.state(t).0;
        (p[0] - s[0]).hypot(p[1] - s[1])
    };
    path.turns()
        .iter()
        .take_while(|&&t| t < horizon)
        .map(|&t| d(t))
        .fold(d(horizon), f64::max)
}

/// The field of one drop: every UAV's start (m), its walk, and the user's disk.
#[derive(Clone, Debug)]
pub(crate) struct DropField {
    /// (x, y, height) of every UAV at t = 0 (m), the engine's drop first.
    pub(crate) home: Vec<Vec3>,
    /// Each UAV's displacement walk (empty when the interferers hover).
    walks: Vec<UePath>,
    /// The user's disk radius R (m) when it follows the user.
    disk: Option<f64>,
}

impl DropField {
    /// The field of `drop` (the engine's drop around the origin on the network's disk of
    /// radius `radius` (m), continued beyond it here when the disk follows the user) for the
    /// user's `path` over `horizon` (s): draws the continuation and the walks from `rng`, in
    /// that order.
    ///
    /// # Errors
    /// A continued drop above [`MAX_MEAN_UAVS`]; a walk the control crate refuses.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new<R: Rng + ?Sized>(
        field: Field,
        interferers: Interferers,
        radius: f64,
        horizon: f64,
        model: &LinkModel,
        path: &UePath,
        drop: &mut Realisation,
        rng: &mut R,
    ) -> Result<Self> {
        let reach = interferers.reach();
        let disk = match field {
            Field::StartDisk => None,
            Field::FollowUser => {
                let extra = path_reach(path, horizon) + reach;
                if extra > 0.0 {
                    let u = check_extended_count(model.lambda_pi(), radius, extra)?;
                    model.drop_beyond(rng, u, drop)?;
                }
                Some(radius)
            }
        };
        let lp = model.lambda_pi();
        let home: Vec<Vec3> = drop
            .uavs()
            .iter()
            .map(|x| {
                let r = (x.u / lp).sqrt();
                [r * x.phi.cos(), r * x.phi.sin(), x.h]
            })
            .collect();
        let walks = match interferers {
            Interferers::Hover => Vec::new(),
            Interferers::RandomWaypoint { speed, radius } => {
                let walk = Motion::RandomWaypoint { speed, radius };
                (0..home.len())
                    .map(|_| walk.path(horizon, rng))
                    .collect::<Result<_>>()?
            }
        };
        Ok(Self { home, walks, disk })
    }

    /// UAVs in the field.
    pub(crate) fn len(&self) -> usize {
        self.home.len()
    }

    /// Whether the UAVs outside the swarm move.
    pub(crate) fn moving(&self) -> bool {
        !self.walks.is_empty()
    }

    /// Horizontal positions (m) of every UAV in the field at `t` (s) into `out`.
    pub(crate) fn positions(&self, t: f64, out: &mut Vec<[f64; 2]>) {
        out.clear();
        if self.walks.is_empty() {
            out.extend(self.home.iter().map(|p| [p[0], p[1]]));
        } else {
            out.extend(self.home.iter().zip(&self.walks).map(|(p, w)| {
                let d = w.state(t).0;
                [p[0] + d[0], p[1] + d[1]]
            }));
        }
    }

    /// Whether a UAV at squared horizontal distance `r2` (m²) from the user is in its disk.
    pub(crate) fn sees(&self, r2: f64) -> bool {
        self.disk.is_none_or(|r| r2 <= r * r)
    }
}

/// (squared horizontal distance (m²), height (m)) of a UAV at `p` (m; height `h`) from the
/// user at `u`.
pub(crate) fn geo(p: [f64; 2], h: f64, u: [f64; 2]) -> Geo {
    ((p[0] - u[0]).powi(2) + (p[1] - u[1]).powi(2), h)
}
