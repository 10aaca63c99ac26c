//! The UE's motion on the ground: straight legs at constant speed (`Eq: C2-gUE` with
//! g = 0 between turns) — the zigzag of Section IV-C, a straight line, a waypoint walk, a
//! static UE.

use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// Largest number of legs of a [`UePath`] (bounds every loop over its turns).
pub const MAX_LEGS: usize = 1_000_000;

/// A UE moving at constant speed on the ground plane along straight legs: heading
/// `headings[k]` (rad from the x axis) between `turns[k−1]` and `turns[k]` (s). The zigzag of
/// Section IV-C, a straight line, a waypoint walk and a static UE are all such paths.
///
/// Validated at construction (private fields; deserialised through the same checks).
///
/// ```
/// use uavcomp_control::UePath;
/// let z = UePath::case_study();
/// let c = 0.5f64.sqrt();
/// let (p, _) = z.state(20.0); // the first turn
/// assert!((p[0] - 200.0 * c).abs() < 1e-9 && (p[1] - 200.0 * c).abs() < 1e-9);
/// let (_, v) = z.state(22.0); // heading −45° after it
/// assert!((v[1] + 10.0 * c).abs() < 1e-9);
/// assert!(UePath::new([0.0, 0.0], -1.0, vec![0.0], vec![]).is_err());
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "UePathRaw")]
pub struct UePath {
    start: [f64; 2],
    speed: f64,
    headings: Vec<f64>,
    turns: Vec<f64>,
}

#[derive(Deserialize)]
struct UePathRaw {
    start: [f64; 2],
    speed: f64,
    headings: Vec<f64>,
    turns: Vec<f64>,
}

impl TryFrom<UePathRaw> for UePath {
    type Error = Error;
    fn try_from(r: UePathRaw) -> Result<Self> {
        Self::new(r.start, r.speed, r.headings, r.turns)
    }
}

impl UePath {
    /// A path from `start` (m) at `speed` (m/s, ≥ 0) with `headings` (rad), one more than the
    /// `turns` (s, finite, strictly increasing, > 0).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the offending value.
    pub fn new(start: [f64; 2], speed: f64, headings: Vec<f64>, turns: Vec<f64>) -> Result<Self> {
        if let Some(c) = start.iter().find(|c| !c.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "UE start coordinate (m)",
                value: *c,
                valid: "finite",
            });
        }
        if !(speed >= 0.0 && speed.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "UE speed (m/s)",
                value: speed,
                valid: ">= 0 and finite",
            });
        }
        if headings.len() != turns.len() + 1 || headings.len() > MAX_LEGS {
            return Err(Error::InvalidParameter {
                name: "number of UE headings",
                value: headings.len() as f64,
                valid: "one more than the turn times, at most MAX_LEGS = 1e6",
            });
        }
        if let Some(h) = headings.iter().find(|h| !h.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "UE heading (rad)",
                value: *h,
                valid: "finite",
            });
        }
        let mut prev = 0.0;
        for &t in &turns {
            if !(t.is_finite() && t > prev) {
                return Err(Error::InvalidParameter {
                    name: "UE turn time (s)",
                    value: t,
                    valid: "finite, > 0 and strictly increasing",
                });
            }
            prev = t;
        }
        Ok(Self {
            start,
            speed,
            headings,
            turns,
        })
    }

    /// The case study: from the origin at 10 m/s, headings +45°, −45°, +45°, turns at 20 s and
    /// 25 s.
    pub fn case_study() -> Self {
        Self::zigzag([0.0, 0.0], 10.0).expect("valid case study")
    }

    /// The case study's zigzag (headings +45°, −45°, +45°, turns at 20 s and 25 s) from `start`
    /// (m) at `speed` (m/s).
    ///
    /// # Errors
    /// As [`Self::new`].
    pub fn zigzag(start: [f64; 2], speed: f64) -> Result<Self> {
        let q = std::f64::consts::FRAC_PI_4;
        Self::new(start, speed, vec![q, -q, q], vec![20.0, 25.0])
    }

    /// A straight line from `start` (m) at `speed` (m/s) with `heading` (rad).
    ///
    /// # Errors
    /// As [`Self::new`].
    pub fn straight(start: [f64; 2], speed: f64, heading: f64) -> Result<Self> {
        Self::new(start, speed, vec![heading], vec![])
    }

    /// A static UE at `start` (m).
    ///
    /// # Errors
    /// A non-finite start.
    pub fn stationary(start: [f64; 2]) -> Result<Self> {
        Self::new(start, 0.0, vec![0.0], vec![])
    }

    /// The walk from `start` through `waypoints` (m) at `speed` (m/s, > 0), without pauses,
    /// continuing along the last leg after the last waypoint. Waypoints equal to their
    /// predecessor are skipped.
    ///
    /// # Errors
    /// Speed ≤ 0 or non-finite, non-finite waypoints, more than [`MAX_LEGS`] legs.
    pub fn through_waypoints(start: [f64; 2], waypoints: &[[f64; 2]], speed: f64) -> Result<Self> {
        if !(speed > 0.0 && speed.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "UE waypoint speed (m/s)",
                value: speed,
                valid: "> 0 and finite",
            });
        }
        let mut headings = Vec::new();
        let mut turns = Vec::new();
        let (mut p, mut t) = (start, 0.0);
        for w in waypoints {
            if let Some(c) = w.iter().find(|c| !c.is_finite()) {
                return Err(Error::InvalidParameter {
                    name: "UE waypoint coordinate (m)",
                    value: *c,
                    valid: "finite",
                });
            }
            let (dx, dy) = (w[0] - p[0], w[1] - p[1]);
            let len = dx.hypot(dy);
            if len == 0.0 {
                continue;
            }
            if !headings.is_empty() {
                turns.push(t);
            }
            headings.push(dy.atan2(dx));
            t += len / speed;
            p = *w;
        }
        if headings.is_empty() {
            headings.push(0.0);
        }
        Self::new(start, speed, headings, turns)
    }

    /// Start position (m).
    pub fn start(&self) -> [f64; 2] {
        self.start
    }
    /// Speed (m/s).
    pub fn speed(&self) -> f64 {
        self.speed
    }
    /// Headings (rad from the x axis), one per leg.
    pub fn headings(&self) -> &[f64] {
        &self.headings
    }
    /// Turn times (s), increasing.
    pub fn turns(&self) -> &[f64] {
        &self.turns
    }

    /// Position (m) and velocity (m/s) at t (s).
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
