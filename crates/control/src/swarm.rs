//! Shared pieces of the swarm simulators: state layout, speed limit, gain schedule, records.

use crate::intrinsic::Vec3;
use serde::{Deserialize, Serialize};

/// State layout: agent a ∈ 0..=n (0 = leader) occupies `x[6a..6a+3]` (position, m) and
/// `x[6a+3..6a+6]` (velocity, m/s).
pub(crate) fn pos(x: &[f64], a: usize) -> Vec3 {
    [x[6 * a], x[6 * a + 1], x[6 * a + 2]]
}
pub(crate) fn vel(x: &[f64], a: usize) -> Vec3 {
    [x[6 * a + 3], x[6 * a + 4], x[6 * a + 5]]
}

/// Output times 0, dt, 2dt, … ≤ t_end (s), plus t_end itself: the times at which
/// [`crate::Formation::simulate`] and [`crate::Tracking::simulate`] record.
///
/// # Errors
/// dt ≤ 0, t_end < 0, either non-finite, or more than [`MAX_OUTPUTS`] times.
pub fn output_times(t_end: f64, dt_out: f64) -> crate::Result<Vec<f64>> {
    if !(dt_out.is_finite() && dt_out > 0.0 && t_end.is_finite() && t_end >= 0.0) {
        return Err(crate::Error::InvalidParameter {
            name: "output interval / horizon (s)",
            value: dt_out,
            valid: "dt > 0, t_end >= 0, both finite",
        });
    }
    let n = (t_end / dt_out + 1e-9).floor();
    if n >= MAX_OUTPUTS as f64 {
        return Err(crate::Error::InvalidParameter {
            name: "number of output times t_end / dt",
            value: n,
            valid: "below MAX_OUTPUTS = 1e7",
        });
    }
    let n = n as usize;
    let mut v: Vec<f64> = (0..=n).map(|k| (k as f64 * dt_out).min(t_end)).collect();
    if v.last().is_some_and(|&t| t < t_end) {
        v.push(t_end);
    }
    Ok(v)
}

/// Largest number of output times of one simulation (bounds the recorded trajectory).
pub const MAX_OUTPUTS: usize = 10_000_000;

/// Flattens (position, velocity) per agent, leader first, into the state layout.
pub(crate) fn initial_state(initial: &[(Vec3, Vec3)], followers: usize) -> crate::Result<Vec<f64>> {
    if initial.len() != followers + 1 {
        return Err(crate::Error::InvalidParameter {
            name: "number of initial states",
            value: initial.len() as f64,
            valid: "followers + 1 (leader first)",
        });
    }
    Ok(initial
        .iter()
        .flat_map(|(p, v)| p.iter().chain(v.iter()).copied())
        .collect())
}

/// Flattens (position, velocity) per agent, leader first, into the state layout, and checks
/// that no agent starts above the speed limit `vmax` (m/s): a limit that every integrator
/// step keeps cannot hold for a state that starts outside it.
pub(crate) fn initial_state_within(
    initial: &[(Vec3, Vec3)],
    followers: usize,
    vmax: f64,
) -> crate::Result<Vec<f64>> {
    let x = initial_state(initial, followers)?;
    if let Some((_, v)) = initial.iter().find(|(_, v)| norm(v) > vmax) {
        return Err(crate::Error::InvalidParameter {
            name: "initial speed (m/s)",
            value: norm(v),
            valid: "at most the speed limit vmax",
        });
    }
    Ok(x)
}

/// Euclidean norm.
pub(crate) fn norm(v: &Vec3) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Speed limit as a constraint on the acceleration: when |v| ≥ vmax·(1 − [`LIMIT_BAND`]) the
/// component of the commanded acceleration that would increase the speed is removed (the
/// speed never exceeds vmax for the exact flow, and nothing changes below the band).
pub(crate) fn limit_speed(v: &Vec3, a: &mut Vec3, vmax: f64) {
    let s2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    if s2 >= (vmax * (1.0 - LIMIT_BAND)).powi(2) {
        let va = v[0] * a[0] + v[1] * a[1] + v[2] * a[2];
        if va > 0.0 {
            for c in 0..3 {
                a[c] -= va / s2 * v[c];
            }
        }
    }
}

/// The relative band below vmax in which the acceleration constraint already acts: 1e-6.
///
/// Why a band: the projection ([`project_speeds`]) puts a limited UAV exactly on |v| = vmax,
/// where the constraint switches. A Runge–Kutta stage lies O((h·|a|/vmax)²) off the state's
/// sphere, on either side; a stage just inside sees the unconstrained acceleration, the error
/// estimate sees the switch, and the adaptive RK45 shrinks its step without end (without the
/// band the formation of seed 1 at vmax = 5 m/s runs out of its step budget at t = 79.6 s with
/// h = 3.4e-5 s). With
/// the band the stages of a step at the limit agree once h·|a|/vmax ≲ √(8·1e-6); the price is
/// that a UAV accelerating from below stops gaining speed at vmax·(1 − 1e-6) (20 µm/s below
/// 20 m/s).
pub(crate) const LIMIT_BAND: f64 = 1e-6;

/// The position's rate ẋ = v·min(1, vmax/|v|) (m/s): v itself on the exact flow, where
/// |v| ≤ vmax, but a Runge–Kutta stage evaluated off it (v + h·a/2 can leave the sphere
/// |v| = vmax by O(h²)) still moves at most vmax. With RK4's positive weights summing to 1 a
/// step's displacement is then at most vmax·h (convexity of the ball).
pub(crate) fn capped(v: &Vec3, vmax: f64) -> Vec3 {
    let s2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    if s2 > vmax * vmax {
        let f = vmax / s2.sqrt();
        v.map(|c| c * f)
    } else {
        *v
    }
}

/// The projection that keeps the speed limit on every accepted step ([`System::project`]):
/// an agent whose discrete velocity ended above `vmax` (m/s) — by the O(h²) outward drift of
/// a step tangent to the sphere |v| = vmax — is scaled back onto it; positions are untouched.
/// Returns whether any velocity changed.
///
/// [`System::project`]: dynamics::System::project
pub(crate) fn project_speeds(x: &mut [f64], vmax: f64) -> bool {
    let mut changed = false;
    for v in x.chunks_exact_mut(6).map(|a| &mut a[3..]) {
        let s2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        if s2 > vmax * vmax {
            let f = vmax / s2.sqrt();
            for c in v.iter_mut() {
                *c *= f;
            }
            changed = true;
        }
    }
    changed
}

/// min(cap, the largest ℓ ≥ 0 with |base − ℓ·dir| ≤ radius), for |base| ≤ radius (a start
/// inside the ball; rounding above it is treated as on it) and cap ≥ 0. The ball is convex,
/// so the whole segment ℓ ∈ [0, cap] is inside when its end is (no square root then);
/// otherwise the ray leaves the ball at the larger root of
/// |dir|²ℓ² − 2(base·dir)ℓ + |base|² − radius² = 0, taken in the form without cancellation:
/// (b + √Δ)/|dir|² for b = base·dir ≥ 0, (radius² − |base|²)/(√Δ − b) otherwise,
/// Δ = b² + |dir|²(radius² − |base|²).
pub(crate) fn largest_gain(base: &Vec3, dir: &Vec3, radius: f64, cap: f64) -> f64 {
    let end: Vec3 = std::array::from_fn(|c| base[c] - cap * dir[c]);
    if end[0] * end[0] + end[1] * end[1] + end[2] * end[2] <= radius * radius {
        return cap;
    }
    let d2 = dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2];
    let b = base[0] * dir[0] + base[1] * dir[1] + base[2] * dir[2];
    let slack =
        (radius * radius - (base[0] * base[0] + base[1] * base[1] + base[2] * base[2])).max(0.0);
    let disc = (b * b + d2 * slack).sqrt();
    let root = if b >= 0.0 {
        (b + disc) / d2
    } else if slack == 0.0 {
        0.0
    } else {
        slack / (disc - b)
    };
    root.min(cap)
}

/// A piecewise-constant gain c(t): `values[k]` on (b_{k−1}, b_k] with b = `breakpoints`.
/// The paper's schedule: 0.002 for t ≤ 100 s, 0.02 for 100 < t ≤ 200 s, 0.1 after.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GainSchedule {
    /// Increasing switching times (s).
    pub breakpoints: Vec<f64>,
    /// Gains, one more than breakpoints.
    pub values: Vec<f64>,
}

impl GainSchedule {
    /// A constant gain.
    pub fn constant(c: f64) -> Self {
        Self {
            breakpoints: vec![],
            values: vec![c],
        }
    }
    /// The case study's schedule (Section III-C).
    pub fn paper() -> Self {
        Self {
            breakpoints: vec![100.0, 200.0],
            values: vec![0.002, 0.02, 0.1],
        }
    }
    /// c on the segment containing t (use a segment midpoint to stay off the breakpoints).
    pub fn at(&self, t: f64) -> f64 {
        let k = self.breakpoints.iter().filter(|&&b| t > b).count();
        self.values[k]
    }
    /// The smallest gain.
    pub fn min(&self) -> f64 {
        self.values.iter().copied().fold(f64::INFINITY, f64::min)
    }
    pub(crate) fn validate(&self) -> crate::Result<()> {
        if self.values.len() != self.breakpoints.len() + 1
            || self.values.iter().any(|c| !(c.is_finite() && *c >= 0.0))
        {
            return Err(crate::Error::InvalidParameter {
                name: "gain schedule",
                value: self.values.len() as f64,
                valid: "one more gain than breakpoints, gains >= 0",
            });
        }
        let mut prev = f64::NEG_INFINITY;
        for &b in &self.breakpoints {
            if !(b.is_finite() && b > prev) {
                return Err(crate::Error::InvalidParameter {
                    name: "gain schedule breakpoint (s)",
                    value: b,
                    valid: "finite and strictly increasing",
                });
            }
            prev = b;
        }
        Ok(())
    }
}

/// One recorded sample of one agent (agent 0 is the leader). Errors are relative to the
/// reference of the scenario: the leader for formation control (`Eq: C1-error-x`), the UE for
/// tracking (`Eq: C2-error-x`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AgentSample {
    /// Time (s).
    pub t: f64,
    /// Agent index (0 = leader).
    pub uav: usize,
    /// Position (m).
    pub x: Vec3,
    /// Velocity (m/s).
    pub v: Vec3,
    /// Position error (m).
    pub ex: Vec3,
    /// Velocity error (m/s).
    pub ev: Vec3,
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::ChaCha8Rng;
    use rand::{RngExt, SeedableRng};

    #[test]
    fn largest_gain_against_bisection() {
        // Random starts inside the ball (on its surface too), random directions of any scale:
        // the closed form against a bisection on |base − ℓ·dir| ≤ radius.
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for case in 0..2000 {
            let r = 10f64.powf(rng.random_range(-3.0..3.0));
            let mut base: Vec3 = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
            let n = norm(&base).max(1e-300);
            let depth = if case % 5 == 0 {
                1.0
            } else {
                rng.random::<f64>()
            };
            base = base.map(|c| c / n * r * depth);
            let scale = 10f64.powf(rng.random_range(-4.0..4.0));
            let dir: Vec3 = std::array::from_fn(|_| scale * rng.random_range(-1.0..1.0));
            let cap = if case % 3 == 0 {
                f64::INFINITY
            } else {
                rng.random_range(0.0..2.0)
            };
            let got = largest_gain(&base, &dir, r, cap);
            let inside = |l: f64| norm(&std::array::from_fn(|c| base[c] - l * dir[c])) <= r;
            // Bisection between an inside and an outside gain (the root is below 2r/|dir| + 1).
            let (mut lo, mut hi) = (0.0f64, 2.0 * r / norm(&dir) + 1.0);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if inside(mid) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let want = lo.min(cap);
            let tol = 1e-12 * (r / norm(&dir)).max(want);
            assert!(
                (got - want).abs() <= tol || (depth == 1.0 && got <= tol),
                "case {case}: {got} vs {want} (r {r}, |dir| {})",
                norm(&dir)
            );
            if got.is_finite() {
                let end: Vec3 = std::array::from_fn(|c| base[c] - got * dir[c]);
                assert!(norm(&end) <= r * (1.0 + 1e-12), "case {case}");
            }
        }
        assert_eq!(largest_gain(&[1.0, 0.0, 0.0], &[0.0; 3], 2.0, 0.5), 0.5);
    }
}
