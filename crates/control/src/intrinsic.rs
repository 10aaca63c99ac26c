//! Intrinsic dynamics f(t, x, v) of the agents (`Eq: C1-general`) and their Lipschitz constants
//! (Assumption 2).

use rand::{Rng, RngExt};

/// A 3D vector (m, m/s or m/s²).
pub type Vec3 = [f64; 3];

/// Intrinsic nonlinear dynamics f(t, x, v) (m/s²) shared by all agents.
pub trait Intrinsic: Send + Sync {
    /// f(t, x, v).
    fn f(&self, t: f64, x: &Vec3, v: &Vec3) -> Vec3;

    /// Lipschitz constants (ρ₁, ρ₂) of Assumption 2, if known analytically.
    fn lipschitz(&self) -> Option<(f64, f64)> {
        None
    }
}

/// No intrinsic dynamics: f ≡ 0 (ρ₁ = ρ₂ = 0).
#[derive(Clone, Copy, Debug, Default)]
pub struct Free;

impl Intrinsic for Free {
    fn f(&self, _t: f64, _x: &Vec3, _v: &Vec3) -> Vec3 {
        [0.0; 3]
    }
    fn lipschitz(&self) -> Option<(f64, f64)> {
        Some((0.0, 0.0))
    }
}

/// The case study's f = 1e-4·[1, 1/(x_Y² + 1), x_Z − 150]ᵀ (`Eq: case1-f`), with `altitude` =
/// 150 m by default.
#[derive(Clone, Copy, Debug)]
pub struct CaseStudyDynamics {
    /// The factor 1e-4 (1/s² for the Z term).
    pub scale: f64,
    /// The reference altitude (m).
    pub altitude: f64,
}

impl Default for CaseStudyDynamics {
    fn default() -> Self {
        Self {
            scale: 1e-4,
            altitude: 150.0,
        }
    }
}

impl Intrinsic for CaseStudyDynamics {
    fn f(&self, _t: f64, x: &Vec3, _v: &Vec3) -> Vec3 {
        [
            self.scale,
            self.scale / (x[1] * x[1] + 1.0),
            self.scale * (x[2] - self.altitude),
        ]
    }

    /// Analytic: the Jacobian in x is scale·Diag{0, −2y/(y²+1)², 1}, whose largest entry in
    /// modulus is max(3√3/8, 1) = 1, so ρ₁ = scale; f does not depend on v, ρ₂ = 0.
    fn lipschitz(&self) -> Option<(f64, f64)> {
        Some((self.scale, 0.0))
    }
}

/// A documented *lower-bound* estimate of (ρ₁, ρ₂) for a user's f: the largest difference
/// quotient over `samples` random pairs in the box |x_c − centre_c| ≤ half_width (m), |v_c| ≤ vmax
/// (m/s), plus pairs at distance 1e-3 m (local slopes). Sampling cannot prove an upper bound;
/// use the analytic constants where available.
pub fn estimate_lipschitz<R: Rng + ?Sized>(
    f: &dyn Intrinsic,
    centre: Vec3,
    half_width: f64,
    vmax: f64,
    samples: usize,
    rng: &mut R,
) -> (f64, f64) {
    let mut draw = |c: f64, w: f64| c + w * (2.0 * rng.random::<f64>() - 1.0);
    let norm = |a: &Vec3, b: &Vec3| {
        ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
    };
    let (mut r1, mut r2) = (0.0f64, 0.0f64);
    for s in 0..samples {
        let x: Vec3 = std::array::from_fn(|c| draw(centre[c], half_width));
        let v: Vec3 = std::array::from_fn(|_| draw(0.0, vmax));
        let local = s % 2 == 0;
        let x2: Vec3 = std::array::from_fn(|c| {
            if local {
                x[c] + draw(0.0, 1e-3)
            } else {
                draw(centre[c], half_width)
            }
        });
        let v2: Vec3 = std::array::from_fn(|c| {
            if local {
                v[c] + draw(0.0, 1e-3)
            } else {
                draw(0.0, vmax)
            }
        });
        let f0 = f.f(0.0, &x, &v);
        let dx = norm(&x, &x2);
        let dv = norm(&v, &v2);
        if dx > 0.0 {
            r1 = r1.max(norm(&f0, &f.f(0.0, &x2, &v)) / dx);
        }
        if dv > 0.0 {
            r2 = r2.max(norm(&f0, &f.f(0.0, &x, &v2)) / dv);
        }
    }
    (r1, r2)
}
