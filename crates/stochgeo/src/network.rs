//! The network model: a marked PPP of UAV base stations (planar PPP of density λ, i.i.d.
//! heights), path loss d^{−α}, Nakagami-m fading, CoMP set of the k nearest (horizontally).
//!
//! Every parameter is checked against a named lower and upper bound ([`limits`]) by
//! [`NetworkBuilder::build`]; deserialisation goes through the same checks
//! (`#[serde(try_from = …)]`), so no `Network` or [`HeightLaw`] exists that skipped them.

use crate::error::check;
use crate::numerics::GaussLegendre;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// The valid ranges of the model's parameters (SI units). Each bound and its reason is listed in
/// `docs/model.md` ("Network"); the error of a value outside names the parameter, the value and
/// the range.
pub mod limits {
    /// Smallest density λ (per m²): 1e-6 per km², one UAV per 10⁶ km².
    pub const DENSITY_MIN_PER_M2: f64 = 1e-12;
    /// Largest density λ (per m²): 1e4 per km², UAVs about 10 m apart.
    pub const DENSITY_MAX_PER_M2: f64 = 1e-2;
    /// Largest path-loss exponent α (dimensionless); measured exponents lie in 2–6.
    pub const ALPHA_MAX: f64 = 10.0;
    /// Largest UAV height (m): 100 km, above high-altitude platforms (≈ 20 km).
    pub const HEIGHT_MAX_M: f64 = 1e5;
    /// Smallest disk radius R (m).
    pub const RADIUS_MIN_M: f64 = 1.0;
    /// Largest disk radius R (m): 1000 km; with λ ≤ 1e-2 per m² the mean count λπR² ≤ 3.2e10.
    pub const RADIUS_MAX_M: f64 = 1e6;
    /// Smallest Nakagami shape m (dimensionless): the Nakagami law's own lower limit.
    pub const NAKAGAMI_M_MIN: f64 = 0.5;
    /// Largest Nakagami shape m (dimensionless): m = 100 is a gain with 10 % spread, practically
    /// no fading.
    pub const NAKAGAMI_M_MAX: f64 = 100.0;
    /// Smallest Nakagami spread Ω = E‖h‖² (dimensionless power gain).
    pub const OMEGA_MIN: f64 = 1e-6;
    /// Largest Nakagami spread Ω (dimensionless power gain).
    pub const OMEGA_MAX: f64 = 1e6;
    /// Largest CoMP set size k (UAVs): the analysis sums and convolves over k terms.
    pub const K_MAX: usize = 1000;
    /// Largest number of knots of a tabulated height law.
    pub const TABULATED_KNOTS_MAX: usize = 10_000;
}

use limits::{
    ALPHA_MAX, DENSITY_MAX_PER_M2, DENSITY_MIN_PER_M2, HEIGHT_MAX_M, K_MAX, NAKAGAMI_M_MAX,
    NAKAGAMI_M_MIN, OMEGA_MAX, OMEGA_MIN, RADIUS_MAX_M, RADIUS_MIN_M, TABULATED_KNOTS_MAX,
};

/// `lo <= v <= hi` and finite.
fn within(v: f64, lo: f64, hi: f64) -> bool {
    (lo..=hi).contains(&v)
}

/// A validated piecewise-linear height density through `(height m, density)` knots.
///
/// Construct with [`TabulatedHeights::new`] (or [`HeightLaw::tabulated`]); the fields are
/// private so that every value has passed the checks, and the normalising mass, the cumulative
/// panel masses (for exact inverse-CDF sampling) are computed once there.
#[derive(Clone, Debug, PartialEq)]
pub struct TabulatedHeights {
    heights: Vec<f64>,
    density: Vec<f64>,
    /// Trapezoid mass of the raw densities.
    mass: f64,
    /// `cumulative[i]` = raw mass of the panels before knot i (`cumulative[0] = 0`).
    cumulative: Vec<f64>,
}

impl TabulatedHeights {
    /// A piecewise-linear density through the knots `(heights[i] m, density[i])`, normalised
    /// internally (any positive scale of `density`).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the parameter, value and range: between 2 and
    /// [`limits::TABULATED_KNOTS_MAX`] knots, equal lengths, heights strictly increasing in
    /// [0, [`limits::HEIGHT_MAX_M`]] m, densities finite and ≥ 0 with a positive total mass.
    pub fn new(heights: Vec<f64>, density: Vec<f64>) -> Result<Self> {
        if !(2..=TABULATED_KNOTS_MAX).contains(&heights.len()) {
            return Err(Error::InvalidParameter {
                name: "tabulated height law: number of height knots",
                value: heights.len() as f64,
                valid: "between 2 and 10000",
            });
        }
        if density.len() != heights.len() {
            return Err(Error::InvalidParameter {
                name: "tabulated height law: number of density values",
                value: density.len() as f64,
                valid: "equal to the number of height knots",
            });
        }
        check(
            "tabulated height (m)",
            heights[0],
            within(heights[0], 0.0, HEIGHT_MAX_M),
            "in [0, 1e5] m and finite",
        )?;
        for w in heights.windows(2) {
            check(
                "tabulated height (m)",
                w[1],
                w[1] > w[0] && w[1] <= HEIGHT_MAX_M,
                "strictly increasing, at most 1e5 m and finite",
            )?;
        }
        for &d in &density {
            check(
                "tabulated height density",
                d,
                within(d, 0.0, f64::MAX / HEIGHT_MAX_M),
                ">= 0 and finite (at most 1.8e303)",
            )?;
        }
        let mut cumulative = Vec::with_capacity(heights.len());
        let mut mass = 0.0;
        cumulative.push(0.0);
        for (h, d) in heights.windows(2).zip(density.windows(2)) {
            mass += 0.5 * (h[1] - h[0]) * (d[0] + d[1]);
            cumulative.push(mass);
        }
        check(
            "tabulated height density: total mass",
            mass,
            mass > 0.0,
            "> 0 and finite (some density value positive)",
        )?;
        Ok(Self {
            heights,
            density,
            mass,
            cumulative,
        })
    }

    /// The knots' heights (m), strictly increasing.
    pub fn heights(&self) -> &[f64] {
        &self.heights
    }

    /// The density values at the knots as given (any positive scale; per m after division by
    /// [`Self::mass`]).
    pub fn density(&self) -> &[f64] {
        &self.density
    }

    /// The trapezoid mass of the given density values (m × density unit): the normaliser.
    pub fn mass(&self) -> f64 {
        self.mass
    }

    /// The normalised density f_H(h) (per m); 0 outside [Hmin, Hmax].
    pub fn pdf(&self, h: f64) -> f64 {
        let (lo, hi) = (self.heights[0], self.heights[self.heights.len() - 1]);
        if !(lo..=hi).contains(&h) {
            return 0.0;
        }
        // The panel [heights[i], heights[i + 1]] holding h (the last one for h = Hmax).
        let i = (self.heights.partition_point(|&x| x <= h) - 1).min(self.heights.len() - 2);
        let t = (h - self.heights[i]) / (self.heights[i + 1] - self.heights[i]);
        (self.density[i] * (1.0 - t) + self.density[i + 1] * t) / self.mass
    }

    /// Exact inverse-CDF draw from two uniforms on [0, 1) (m): `u` picks the panel by its
    /// mass, `v` the height inside it (the root of the panel's quadratic CDF, in the form without
    /// cancellation). Bounded work: a binary search, no rejection loop.
    pub(crate) fn quantile(&self, u: f64, v: f64) -> f64 {
        let target = u * self.mass;
        let panels = self.heights.len() - 1;
        // First panel whose cumulative end exceeds the target; zero-mass panels are skipped.
        let i = (self.cumulative.partition_point(|&c| c <= target)).clamp(1, panels) - 1;
        let (h0, h1) = (self.heights[i], self.heights[i + 1]);
        let (d0, d1) = (self.density[i], self.density[i + 1]);
        // F(t) ∝ d0 t + (d1 − d0) t²/2 on t ∈ [0, 1]; F(t) = v F(1) ⇔
        // t = v (d0 + d1) / (d0 + √(d0² + v (d1² − d0²))).
        let den = d0 + (d0 * d0 + v * (d1 * d1 - d0 * d0)).max(0.0).sqrt();
        let t = if den > 0.0 {
            (v * (d0 + d1) / den).clamp(0.0, 1.0)
        } else {
            0.0
        };
        h0 + (h1 - h0) * t
    }
}

/// The law of UAV heights f_H on [Hmin, Hmax] (metres). The paper never states f_H; the default
/// is uniform on the 3GPP TR 23.754 band 50–300 m that it cites.
///
/// Deserialisation validates (the same checks as [`HeightLaw::validate`]); the serialised form
/// is `{"Uniform": {"min": …, "max": …}}`, `{"Fixed": h}` or
/// `{"Tabulated": {"heights": […], "density": […]}}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "HeightLawRaw", into = "HeightLawRaw")]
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
    /// A piecewise-linear density through `(height m, density)` knots, normalised internally;
    /// built by [`HeightLaw::tabulated`].
    Tabulated(TabulatedHeights),
}

/// The serialised form of [`HeightLaw`], before validation.
#[derive(Clone, Debug, Serialize, Deserialize)]
enum HeightLawRaw {
    Uniform {
        min: f64,
        max: f64,
    },
    Fixed(f64),
    Tabulated {
        heights: Vec<f64>,
        density: Vec<f64>,
    },
}

impl TryFrom<HeightLawRaw> for HeightLaw {
    type Error = Error;
    fn try_from(raw: HeightLawRaw) -> Result<Self> {
        let law = match raw {
            HeightLawRaw::Uniform { min, max } => Self::Uniform { min, max },
            HeightLawRaw::Fixed(h) => Self::Fixed(h),
            HeightLawRaw::Tabulated { heights, density } => Self::tabulated(heights, density)?,
        };
        law.validate()?;
        Ok(law)
    }
}

impl From<HeightLaw> for HeightLawRaw {
    fn from(law: HeightLaw) -> Self {
        match law {
            HeightLaw::Uniform { min, max } => Self::Uniform { min, max },
            HeightLaw::Fixed(h) => Self::Fixed(h),
            HeightLaw::Tabulated(t) => Self::Tabulated {
                heights: t.heights,
                density: t.density,
            },
        }
    }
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

impl HeightLaw {
    /// A tabulated (piecewise-linear) law through `(heights[i] m, density[i])`; see
    /// [`TabulatedHeights::new`].
    ///
    /// # Errors
    /// As [`TabulatedHeights::new`].
    pub fn tabulated(heights: Vec<f64>, density: Vec<f64>) -> Result<Self> {
        TabulatedHeights::new(heights, density).map(Self::Tabulated)
    }

    /// Validates the law: heights in [0, [`limits::HEIGHT_MAX_M`]] m, Hmin ≤ Hmax (a tabulated
    /// law was validated when it was built).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the height, its value and the range.
    pub fn validate(&self) -> Result<()> {
        match self {
            Self::Uniform { min, max } => {
                check(
                    "Hmin (m)",
                    *min,
                    within(*min, 0.0, HEIGHT_MAX_M),
                    "in [0, 1e5] m and finite",
                )?;
                check(
                    "Hmax (m)",
                    *max,
                    within(*max, *min, HEIGHT_MAX_M),
                    "in [Hmin, 1e5] m and finite",
                )
            }
            Self::Fixed(h) => check(
                "fixed height (m)",
                *h,
                within(*h, 0.0, HEIGHT_MAX_M),
                "in [0, 1e5] m and finite",
            ),
            Self::Tabulated(_) => Ok(()),
        }
    }

    /// Hmin, Hmax (m).
    pub fn range(&self) -> (f64, f64) {
        match self {
            Self::Uniform { min, max } => (*min, *max),
            Self::Fixed(h) => (*h, *h),
            Self::Tabulated(t) => (t.heights[0], t.heights[t.heights.len() - 1]),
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
            Self::Tabulated(t) => t.pdf(h),
        }
    }

    /// Gauss–Legendre nodes of the law: E[g(H)] ≈ Σ w g(h). 24 nodes per panel: exact for
    /// polynomials of degree 47; for the smooth integrands of the analysis (≥ 1e-13 relative
    /// when Hmin ≥ 10 m, see the tests).
    ///
    /// The 24-point rule is built once per process (bilby finds its nodes by Newton iteration:
    /// ≈ 2 % of the exact route when every call rebuilt it); the nodes are the same values.
    pub(crate) fn nodes(&self) -> HeightNodes {
        static RULE: std::sync::OnceLock<GaussLegendre> = std::sync::OnceLock::new();
        let gl = RULE.get_or_init(|| GaussLegendre::new(24));
        match self {
            Self::Uniform { min, max } if max > min => gl
                .on(*min, *max)
                .map(|(h, w)| (h, w / (max - min)))
                .collect(),
            Self::Uniform { min, .. } => vec![(*min, 1.0)],
            Self::Fixed(h) => vec![(*h, 1.0)],
            Self::Tabulated(t) => {
                let mut v = Vec::new();
                for w in t.heights.windows(2) {
                    for (h, wt) in gl.on(w[0], w[1]) {
                        v.push((h, wt * t.pdf(h)));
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
///
/// Deserialisation runs [`NetworkBuilder::build`] (`#[serde(try_from = …)]`): a file with
/// m = 0.1 or λ = 1e308 is refused with the same message as the builder's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "NetworkRaw", into = "NetworkRaw")]
pub struct Network {
    lambda: f64,
    alpha: f64,
    heights: HeightLaw,
    fading: Nakagami,
    k: usize,
    region: Region,
    /// The channel; the default is exactly the paper's model.
    channel: crate::channel::Channel,
}

/// The serialised form of [`Network`] (same field names), before validation.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct NetworkRaw {
    lambda: f64,
    alpha: f64,
    heights: HeightLaw,
    fading: Nakagami,
    k: usize,
    region: Region,
    /// Omitted from the serialised form when it is the paper's, so existing JSON is unchanged.
    #[serde(default, skip_serializing_if = "crate::channel::Channel::is_paper")]
    channel: crate::channel::Channel,
}

impl TryFrom<NetworkRaw> for Network {
    type Error = Error;
    fn try_from(r: NetworkRaw) -> Result<Self> {
        NetworkBuilder {
            net: Network {
                lambda: r.lambda,
                alpha: r.alpha,
                heights: r.heights,
                fading: r.fading,
                k: r.k,
                region: r.region,
                channel: r.channel,
            },
        }
        .build()
    }
}

impl From<Network> for NetworkRaw {
    fn from(n: Network) -> Self {
        Self {
            lambda: n.lambda,
            alpha: n.alpha,
            heights: n.heights,
            fading: n.fading,
            k: n.k,
            region: n.region,
            channel: n.channel,
        }
    }
}

/// Builder for [`Network`]; defaults are the paper's Section VI: λ = 16 /km², α = 2.8,
/// heights U(50, 300) m, m = 2, Ω = 1, k = 4, disk of R = 3 km.
#[derive(Clone, Debug)]
pub struct NetworkBuilder {
    net: Network,
}

impl NetworkBuilder {
    /// Density λ of the planar PPP (per m²), valid in [1e-12, 1e-2].
    pub fn density_per_m2(mut self, lambda: f64) -> Self {
        self.net.lambda = lambda;
        self
    }
    /// Density λ in UAVs per km², valid in [1e-6, 1e4].
    pub fn density_per_km2(self, lambda: f64) -> Self {
        self.density_per_m2(lambda * 1e-6)
    }
    /// Path-loss exponent α (dimensionless), valid in (0, 10] on a disk, (2, 10] on the plane.
    pub fn alpha(mut self, alpha: f64) -> Self {
        self.net.alpha = alpha;
        self
    }
    /// Height law f_H (heights in m, valid in [0, 1e5]).
    pub fn heights(mut self, h: HeightLaw) -> Self {
        self.net.heights = h;
        self
    }
    /// Nakagami shape m (valid in [0.5, 100]) and spread Ω (dimensionless power, [1e-6, 1e6]).
    pub fn nakagami(mut self, m: f64, omega: f64) -> Self {
        self.net.fading = Nakagami { m, omega };
        self
    }
    /// CoMP set size k (UAVs), valid in [1, 1000].
    pub fn k(mut self, k: usize) -> Self {
        self.net.k = k;
        self
    }
    /// Region (plane or disk).
    pub fn region(mut self, r: Region) -> Self {
        self.net.region = r;
        self
    }
    /// A disk region of radius R (m), valid in [1, 1e6].
    pub fn disk(self, radius: f64) -> Self {
        self.region(Region::Disk { radius })
    }
    /// The air-to-ground channel (LoS/NLoS, noise, antennas, association); default
    /// [`crate::Channel::paper`].
    pub fn channel(mut self, c: crate::channel::Channel) -> Self {
        self.net.channel = c;
        self
    }
    /// Validates and builds: every parameter within its bounds of [`limits`] (so λπR² ≤ 3.2e10
    /// is finite, d^{−α} and Gamma(m) draws stay finite), then the channel.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the parameter, its value and the valid range; the
    /// first parameter out of range in the order λ, m, Ω, heights, k, R, α.
    pub fn build(self) -> Result<Network> {
        let n = self.net;
        n.channel.validate()?;
        if n.region == Region::Plane {
            for s in n.channel.states(n.alpha, n.fading.m) {
                check(
                    "link-state path-loss exponent α (infinite plane)",
                    s.alpha(),
                    !n.channel.is_state_mixture() || s.alpha() > 2.0,
                    "> 2 on the infinite plane (interference diverges otherwise)",
                )?;
            }
        }
        check(
            "density λ (per m²)",
            n.lambda,
            within(n.lambda, DENSITY_MIN_PER_M2, DENSITY_MAX_PER_M2),
            "in [1e-12, 1e-2] per m² (1e-6 to 1e4 per km²)",
        )?;
        check(
            "Nakagami m",
            n.fading.m,
            within(n.fading.m, NAKAGAMI_M_MIN, NAKAGAMI_M_MAX),
            "in [0.5, 100]",
        )?;
        check(
            "Nakagami spread Ω",
            n.fading.omega,
            within(n.fading.omega, OMEGA_MIN, OMEGA_MAX),
            "in [1e-6, 1e6]",
        )?;
        n.heights.validate()?;
        if !(1..=K_MAX).contains(&n.k) {
            return Err(Error::InvalidParameter {
                name: "CoMP set size k",
                value: n.k as f64,
                valid: "an integer in [1, 1000]",
            });
        }
        match n.region {
            Region::Plane => check(
                "path-loss exponent α (infinite plane)",
                n.alpha,
                n.alpha > 2.0 && n.alpha <= ALPHA_MAX,
                "in (2, 10] on the infinite plane (interference diverges for α <= 2)",
            )?,
            Region::Disk { radius } => {
                check(
                    "disk radius R (m)",
                    radius,
                    within(radius, RADIUS_MIN_M, RADIUS_MAX_M),
                    "in [1, 1e6] m",
                )?;
                check(
                    "path-loss exponent α",
                    n.alpha,
                    n.alpha > 0.0 && n.alpha <= ALPHA_MAX,
                    "in (0, 10] on a disk",
                )?;
            }
        }
        let (hmin, hmax) = n.heights.range();
        n.channel.check_geometry(hmin, hmax, n.radius())?;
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
                channel: crate::channel::Channel::paper(),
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
    /// The air-to-ground channel; [`crate::Channel::paper`] unless set.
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
mod tests;
