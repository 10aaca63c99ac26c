//! The network model: a marked PPP of UAV base stations (planar PPP of density λ, i.i.d.
//! heights), path loss d^{−α}, Nakagami-m fading, CoMP set of the k nearest (horizontally).

use crate::error::check;
use crate::numerics::GaussLegendre;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// The law of UAV heights f_H on [Hmin, Hmax] (metres). The paper never states f_H; the default
/// is uniform on the 3GPP TR 23.754 band 50–300 m that it cites.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum HeightLaw {
    /// Uniform on [min, max] metres.
    Uniform {
        /// Hmin (m).
        min: f64,
        /// Hmax (m).
        max: f64,
    },
    /// Every UAV at the same height (m).
    Fixed(f64),
    /// A piecewise-linear density through `(height m, density)` knots, normalised internally.
    Tabulated {
        /// Increasing heights (m), at least two.
        heights: Vec<f64>,
        /// Non-negative density values at the knots (any positive scale).
        density: Vec<f64>,
    },
}

impl Default for HeightLaw {
    fn default() -> Self {
        Self::Uniform {
            min: 50.0,
            max: 300.0,
        }
    }
}

/// Quadrature nodes of a height law: `(h in m, probability weight)`, weights summing to 1.
pub(crate) type HeightNodes = Vec<(f64, f64)>;

/// Total mass of a piecewise-linear density through the knots (exact trapezoid rule).
fn trapezoid_mass(heights: &[f64], density: &[f64]) -> f64 {
    heights
        .windows(2)
        .zip(density.windows(2))
        .map(|(h, d)| 0.5 * (h[1] - h[0]) * (d[0] + d[1]))
        .sum()
}

impl HeightLaw {
    /// Validates the law.
    ///
    /// # Errors
    /// Negative or non-finite heights, Hmin > Hmax, bad tabulation.
    pub fn validate(&self) -> Result<()> {
        match self {
            Self::Uniform { min, max } => {
                check("Hmin (m)", *min, *min >= 0.0, ">= 0 and finite")?;
                check("Hmax (m)", *max, *max >= *min, ">= Hmin and finite")
            }
            Self::Fixed(h) => check("fixed height (m)", *h, *h >= 0.0, ">= 0 and finite"),
            Self::Tabulated { heights, density } => {
                if heights.len() < 2 || heights.len() != density.len() {
                    return Err(Error::InvalidParameter {
                        name: "tabulated height law: number of knots",
                        value: heights.len() as f64,
                        valid: ">= 2, equal lengths of heights and density",
                    });
                }
                check(
                    "tabulated height (m)",
                    heights[0],
                    heights[0] >= 0.0,
                    ">= 0 and finite",
                )?;
                for w in heights.windows(2) {
                    check(
                        "tabulated height (m)",
                        w[1],
                        w[1] > w[0],
                        "strictly increasing and finite",
                    )?;
                }
                for &d in density {
                    check("tabulated height density", d, d >= 0.0, ">= 0 and finite")?;
                }
                let mass = trapezoid_mass(heights, density);
                check(
                    "tabulated height density: total mass",
                    mass,
                    mass > 0.0,
                    "> 0",
                )
            }
        }
    }

    /// Hmin, Hmax (m).
    pub fn range(&self) -> (f64, f64) {
        match self {
            Self::Uniform { min, max } => (*min, *max),
            Self::Fixed(h) => (*h, *h),
            Self::Tabulated { heights, .. } => (heights[0], heights[heights.len() - 1]),
        }
    }

    /// The density f_H(h) (per m); for `Fixed` a point mass, reported as 0 everywhere.
    pub fn pdf(&self, h: f64) -> f64 {
        match self {
            Self::Uniform { min, max } => {
                if max > min && (*min..=*max).contains(&h) {
                    1.0 / (max - min)
                } else {
                    0.0
                }
            }
            Self::Fixed(_) => 0.0,
            Self::Tabulated { heights, density } => {
                let mass = trapezoid_mass(heights, density);
                match heights.windows(2).position(|w| (w[0]..=w[1]).contains(&h)) {
                    Some(i) => {
                        let t = (h - heights[i]) / (heights[i + 1] - heights[i]);
                        (density[i] * (1.0 - t) + density[i + 1] * t) / mass
                    }
                    None => 0.0,
                }
            }
        }
    }

    /// Gauss–Legendre nodes of the law: E[g(H)] ≈ Σ w g(h). 24 nodes per panel: exact for
    /// polynomials of degree 47; for the smooth integrands of the analysis (≥ 1e-13 relative
    /// when Hmin ≥ 10 m, see the tests).
    pub(crate) fn nodes(&self) -> HeightNodes {
        let gl = GaussLegendre::new(24);
        match self {
            Self::Uniform { min, max } if max > min => gl
                .on(*min, *max)
                .map(|(h, w)| (h, w / (max - min)))
                .collect(),
            Self::Uniform { min, .. } => vec![(*min, 1.0)],
            Self::Fixed(h) => vec![(*h, 1.0)],
            Self::Tabulated { heights, .. } => {
                let mut v = Vec::new();
                for w in heights.windows(2) {
                    for (h, wt) in gl.on(w[0], w[1]) {
                        v.push((h, wt * self.pdf(h)));
                    }
                }
                v
            }
        }
    }
}

/// The simulated/analysed region of the planar PPP.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Region {
    /// The infinite plane (the analysis of the paper).
    Plane,
    /// A disk of this radius (m) centred on the typical user (the paper simulates R = 3 km).
    Disk {
        /// Radius (m).
        radius: f64,
    },
}

/// Nakagami-m fading: amplitude ‖h‖ with E‖h‖² = Ω; power gain ~ Gamma(m, Ω/m) (`Eq: nakagami`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Nakagami {
    /// Shape m ≥ 0.5.
    pub m: f64,
    /// Spread Ω = E‖h‖² > 0.
    pub omega: f64,
}

impl Nakagami {
    /// E‖h‖ = Γ(m + ½)/Γ(m)·√(Ω/m).
    pub fn mean_amplitude(&self) -> f64 {
        (crate::numerics::ln_gamma(self.m + 0.5) - crate::numerics::ln_gamma(self.m)).exp()
            * (self.omega / self.m).sqrt()
    }
    /// E‖h‖⁴ = E|g|⁴ = Ω²(m + 1)/m.
    pub fn fourth_moment(&self) -> f64 {
        self.omega * self.omega * (self.m + 1.0) / self.m
    }
}

/// A validated UAV network. Construct with [`Network::builder`].
///
/// ```
/// use uavcomp_stochgeo::{Network, Region};
/// let net = Network::builder().density_per_km2(16.0).alpha(2.8).build().unwrap();
/// assert!((net.lambda() - 16e-6).abs() < 1e-18);
/// assert_eq!(net.region(), Region::Disk { radius: 3000.0 });
/// assert!(Network::builder().nakagami(0.3, 1.0).build().is_err());
/// ```
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Network {
    lambda: f64,
    alpha: f64,
    heights: HeightLaw,
    fading: Nakagami,
    k: usize,
    region: Region,
    // --- channel (Issue 12): the default is exactly the paper's model; omitted from the
    // serialised form when default, so existing JSON is unchanged.
    #[serde(default, skip_serializing_if = "crate::channel::Channel::is_paper")]
    channel: crate::channel::Channel,
    // --- end channel
}

/// Builder for [`Network`]; defaults are the paper's Section VI: λ = 16 /km², α = 2.8,
/// heights U(50, 300) m, m = 2, Ω = 1, k = 4, disk of R = 3 km.
#[derive(Clone, Debug)]
pub struct NetworkBuilder {
    net: Network,
}

impl NetworkBuilder {
    /// Density λ of the planar PPP (per m²).
    pub fn density_per_m2(mut self, lambda: f64) -> Self {
        self.net.lambda = lambda;
        self
    }
    /// Density λ in UAVs per km².
    pub fn density_per_km2(self, lambda: f64) -> Self {
        self.density_per_m2(lambda * 1e-6)
    }
    /// Path-loss exponent α.
    pub fn alpha(mut self, alpha: f64) -> Self {
        self.net.alpha = alpha;
        self
    }
    /// Height law f_H.
    pub fn heights(mut self, h: HeightLaw) -> Self {
        self.net.heights = h;
        self
    }
    /// Nakagami shape m and spread Ω.
    pub fn nakagami(mut self, m: f64, omega: f64) -> Self {
        self.net.fading = Nakagami { m, omega };
        self
    }
    /// CoMP set size k.
    pub fn comp_size(mut self, k: usize) -> Self {
        self.net.k = k;
        self
    }
    /// Region (plane or disk).
    pub fn region(mut self, r: Region) -> Self {
        self.net.region = r;
        self
    }
    /// A disk region of radius R (m).
    pub fn disk(self, radius: f64) -> Self {
        self.region(Region::Disk { radius })
    }
    // --- channel (Issue 12)
    /// The air-to-ground channel (LoS/NLoS, noise, antennas, association); default
    /// [`crate::Channel::paper`].
    pub fn channel(mut self, c: crate::channel::Channel) -> Self {
        self.net.channel = c;
        self
    }
    // --- end channel
    /// Validates and builds.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the parameter, its value and the valid range.
    pub fn build(self) -> Result<Network> {
        let n = self.net;
        n.channel.validate(n.region)?; // channel (Issue 12)
        check(
            "density λ (per m²)",
            n.lambda,
            n.lambda > 0.0,
            "> 0 and finite",
        )?;
        check(
            "Nakagami m",
            n.fading.m,
            n.fading.m >= 0.5,
            ">= 0.5 and finite",
        )?;
        check(
            "Nakagami spread Ω",
            n.fading.omega,
            n.fading.omega > 0.0,
            "> 0 and finite",
        )?;
        n.heights.validate()?;
        if n.k == 0 {
            return Err(Error::InvalidParameter {
                name: "CoMP set size k",
                value: 0.0,
                valid: ">= 1",
            });
        }
        match n.region {
            Region::Plane => check(
                "path-loss exponent α (infinite plane)",
                n.alpha,
                n.alpha > 2.0,
                "> 2 on the infinite plane (interference diverges otherwise)",
            )?,
            Region::Disk { radius } => {
                check("disk radius R (m)", radius, radius > 0.0, "> 0 and finite")?;
                check(
                    "path-loss exponent α",
                    n.alpha,
                    n.alpha > 0.0,
                    "> 0 and finite",
                )?;
            }
        }
        Ok(n)
    }
}

impl Network {
    /// A builder with the paper's defaults.
    pub fn builder() -> NetworkBuilder {
        NetworkBuilder {
            net: Network {
                lambda: 16e-6,
                alpha: 2.8,
                heights: HeightLaw::default(),
                fading: Nakagami { m: 2.0, omega: 1.0 },
                k: 4,
                region: Region::Disk { radius: 3000.0 },
                channel: crate::channel::Channel::paper(), // channel (Issue 12)
            },
        }
    }
    /// A builder starting from this network's parameters.
    pub fn to_builder(&self) -> NetworkBuilder {
        NetworkBuilder { net: self.clone() }
    }
    /// λ (per m²).
    pub fn lambda(&self) -> f64 {
        self.lambda
    }
    /// λ (per km²).
    pub fn lambda_per_km2(&self) -> f64 {
        self.lambda * 1e6
    }
    /// α.
    pub fn alpha(&self) -> f64 {
        self.alpha
    }
    /// The height law.
    pub fn heights(&self) -> &HeightLaw {
        &self.heights
    }
    /// Fading.
    pub fn fading(&self) -> Nakagami {
        self.fading
    }
    /// CoMP set size k.
    pub fn k(&self) -> usize {
        self.k
    }
    /// Region.
    pub fn region(&self) -> Region {
        self.region
    }
    /// The air-to-ground channel (Issue 12); [`crate::Channel::paper`] unless set.
    pub fn channel(&self) -> &crate::channel::Channel {
        &self.channel
    }
    /// Radius (m) of the region, ∞ for the plane.
    pub fn radius(&self) -> f64 {
        match self.region {
            Region::Plane => f64::INFINITY,
            Region::Disk { radius } => radius,
        }
    }
    /// λπ (per m²): u = λπr² maps horizontal distances to a unit-rate Poisson process.
    pub fn lambda_pi(&self) -> f64 {
        self.lambda * std::f64::consts::PI
    }
    /// Mean number of UAVs in the region (∞ for the plane).
    pub fn mean_count(&self) -> f64 {
        self.lambda_pi() * self.radius().powi(2)
    }
    /// P(N ≤ n): the probability that the region holds at most `n` UAVs, N ~ Poisson(λπR²)
    /// (dimensionless; 0 on the plane).
    ///
    /// The project's convention for such drops (`docs/model.md`, "Short and interference-free
    /// drops"): a drop with fewer than k UAVs is an **outage** (not covered, rate 0) in the
    /// analysis and the simulation alike; a drop with exactly k UAVs has no interferer, its SIR
    /// is +∞ (covered at every threshold) and its rate ln(1 + SIR) is infinite. The ergodic rate
    /// is therefore finite only on the plane; on a disk it is reported only where
    /// `at_most_probability(k) ≤` [`MAX_INTERFERENCE_FREE_PROBABILITY`], as the mean over drops
    /// with at least one interferer, and is a typed error otherwise.
    ///
    /// Method: log-sum-exp of the k + 1 Poisson terms e^{−μ}μ^j/j! (relative accuracy ~1e-15,
    /// no overflow for any finite μ).
    pub fn at_most_probability(&self, n: usize) -> f64 {
        let mu = self.mean_count();
        if !mu.is_finite() {
            return 0.0;
        }
        let ln_mu = mu.ln();
        let terms: Vec<f64> = (0..=n)
            .map(|j| -mu + j as f64 * ln_mu - crate::numerics::ln_gamma(j as f64 + 1.0))
            .collect();
        let top = terms.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let sum: f64 = terms.iter().map(|t| (t - top).exp()).sum();
        (top + sum.ln()).exp().min(1.0)
    }
}

/// The largest probability P(N ≤ k) of a drop without interferer for which an ergodic rate is
/// reported (dimensionless). Such drops have SIR = +∞ and make the mean rate infinite; below this
/// bound their contribution is dropped (the rate is the mean over drops with at least one
/// interferer) and the difference is below every Monte Carlo interval the engine can reach
/// (10⁸ drops give a relative CI of ~1e-4 ≫ 1e-6). Above it both the analysis and the
/// simulation refuse with a typed error instead of printing a number.
pub const MAX_INTERFERENCE_FREE_PROBABILITY: f64 = 1e-6;

#[cfg(test)]
mod tests {
    use super::*;

    /// P(N ≤ n) for N ~ Poisson(μ) equals Q(n + 1, μ), the regularized upper incomplete gamma
    /// (an independent route through statrs), over small and large means.
    #[test]
    fn at_most_probability_is_the_poisson_cdf() {
        for (density_per_km2, radius) in
            [(0.01, 3000.0), (0.1, 3000.0), (16.0, 3000.0), (1.0, 500.0)]
        {
            let net = Network::builder()
                .density_per_km2(density_per_km2)
                .disk(radius)
                .build()
                .unwrap();
            for n in [0_usize, 1, 4, 8, 16] {
                let got = net.at_most_probability(n);
                let want = crate::numerics::gamma_q(n as f64 + 1.0, net.mean_count());
                assert!(
                    (got - want).abs() <= 1e-12 * want.max(1e-300) + 1e-300,
                    "λ = {density_per_km2}/km², n = {n}: {got} vs {want}"
                );
            }
        }
        let plane = Network::builder().region(Region::Plane).build().unwrap();
        assert_eq!(plane.at_most_probability(4), 0.0);
    }
}
