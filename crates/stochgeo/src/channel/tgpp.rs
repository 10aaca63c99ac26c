//! The 3GPP aerial-vehicle channel models of TR 36.777 ("Enhanced LTE support for aerial
//! vehicles", Annex B): UMa-AV, UMi-AV and RMa-AV for aerial heights — the LoS probability
//! (Table B-1), the path loss per state (Table B-2) and the shadow-fading σ (Table B-3).
//!
//! No copy of the report is stored here; the formulas were taken from public implementations
//! that cite it and agree where noted (`docs/model.md`, "3GPP TR 36.777 aerial models"):
//! `ardihikaru/ai-wireless-spring-2020` (`HW_02/Pr_LoS.m`, `Path_LoSS_LOS.m`,
//! `Path_LoSS_NLOS.m`, `Shadow_Fading_LOS.m`, `Shadow_Fading_NLOS.m`, citing Tables B-1 to B-3),
//! cross-checked against a NIST implementation (`computeLOSProbability.m`,
//! `computePathLoss.m`, `computeShadowFading.m`) and a UMi-AV class of `mmwchanmod`.
//!
//! Geometry (the report's link reversed): the report's UE is the aerial vehicle at height
//! h_UT and its terrestrial node a BS; here the UAV at height h transmits to a handset at
//! height h_u. The formulas are evaluated with h_UT = h (the UAV's own height), d_2D = r (the
//! horizontal distance) and d_3D = √(r² + (h − h_u)²): the terrestrial end enters only through
//! d_3D, at the handset's height (see `docs/model.md` for the consequence).
//!
//! Path losses are returned relative to free space at 1 m, PL − 20 log₁₀(4πf/c) (dB): every
//! formula of the aerial range carries the carrier only as 20 log₁₀ f_c — as free space does —
//! so the relative loss, and with it the library's path gain, does not depend on f.

use crate::channel::SPEED_OF_LIGHT;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// One power law of a path-loss formula, PL = a + b·log₁₀(d₃D) dB relative to free space at
/// 1 m; a state's path loss is the largest of its branches (the report's `max(·, ·)`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Branch {
    /// Intercept a (dB at d₃D = 1 m, relative to free space at 1 m).
    pub intercept_db: f64,
    /// Slope b (dB per decade of distance): the path-loss exponent is b/10.
    pub slope_db: f64,
}

impl Branch {
    /// a + b·log₁₀ d (dB) at the 3D distance d (m).
    pub fn loss_db(&self, d3d: f64) -> f64 {
        self.intercept_db + self.slope_db * d3d.log10()
    }
}

/// 20 log₁₀(4π·1 GHz/c) = 32.4478 dB: the free-space loss at 1 m and 1 GHz, which every
/// formula's 20 log₁₀ f_c (f_c in GHz) joins to the free-space reference.
fn free_space_1ghz_db() -> f64 {
    20.0 * (4.0 * std::f64::consts::PI * 1e9 / SPEED_OF_LIGHT).log10()
}

/// 20 log₁₀(40π f_c/3) − 20 log₁₀(4π f/c) = 20 log₁₀(c/(3·10⁸ m/s)) = −0.0060 dB: the term
/// 20 log₁₀(40π f_c/3) of the RMa and UMa-NLoS formulas is free space with c rounded to 3·10⁸.
fn rounded_free_space_db() -> f64 {
    20.0 * (SPEED_OF_LIGHT / 3e8).log10()
}

/// The three aerial scenarios of 3GPP TR 36.777, Annex B.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AerialScenario {
    /// Urban macro (the report's BS at 25 m): aerial range 22.5 m < h ≤ 300 m, d_2D ≤ 4 km.
    UmaAv,
    /// Urban micro (BS at 10 m): 22.5 m < h ≤ 300 m, d_2D ≤ 4 km.
    UmiAv,
    /// Rural macro (BS at 35 m): 10 m < h ≤ 300 m, d_2D ≤ 10 km.
    RmaAv,
}

impl AerialScenario {
    /// All three.
    pub const ALL: [Self; 3] = [Self::UmaAv, Self::UmiAv, Self::RmaAv];

    /// The aerial height range (m) of the formulas: (lower, exclusive; upper, inclusive).
    /// Below it TR 36.777 falls back to the terrestrial TR 38.901 models, which are not
    /// implemented; above 300 m the report gives nothing.
    pub fn height_range(self) -> (f64, f64) {
        match self {
            Self::UmaAv | Self::UmiAv => (22.5, 300.0),
            Self::RmaAv => (10.0, 300.0),
        }
    }

    /// The largest horizontal distance d_2D (m) of the formulas: 4 km (UMa-AV, UMi-AV),
    /// 10 km (RMa-AV).
    pub fn max_horizontal_distance(self) -> f64 {
        match self {
            Self::UmaAv | Self::UmiAv => 4_000.0,
            Self::RmaAv => 10_000.0,
        }
    }

    /// The report's terrestrial antenna height (m): 25 (UMa), 10 (UMi), 35 (RMa). Here the
    /// upper bound of the handset height: the fits were made for a terrestrial end at or below
    /// it.
    pub fn base_station_height(self) -> f64 {
        match self {
            Self::UmaAv => 25.0,
            Self::UmiAv => 10.0,
            Self::RmaAv => 35.0,
        }
    }

    /// Checks a UAV height h (m) against [`Self::height_range`].
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the scenario's range.
    pub fn check_height(self, h: f64) -> Result<()> {
        let (lo, hi) = self.height_range();
        if h > lo && h <= hi {
            return Ok(());
        }
        Err(Error::InvalidParameter {
            name: match self {
                Self::UmaAv => "UAV height h (m) for 3GPP UMa-AV",
                Self::UmiAv => "UAV height h (m) for 3GPP UMi-AV",
                Self::RmaAv => "UAV height h (m) for 3GPP RMa-AV",
            },
            value: h,
            valid: match self {
                Self::UmaAv | Self::UmiAv => {
                    "in (22.5, 300] m (TR 36.777 aerial range; below it the terrestrial TR 38.901 model applies, not implemented)"
                }
                Self::RmaAv => {
                    "in (10, 300] m (TR 36.777 aerial range; below it the terrestrial TR 38.901 model applies, not implemented)"
                }
            },
        })
    }

    /// P_LoS (dimensionless) of a UAV at height h (m, in [`Self::height_range`]) and
    /// horizontal distance d_2D (m), TR 36.777 Table B-1 (aerial rows):
    /// P = 1 for d_2D ≤ d₁, else d₁/d_2D + exp(−d_2D/p₁)(1 − d₁/d_2D), with
    /// * UMa-AV, 22.5 < h ≤ 100 m: p₁ = 4300 log₁₀h − 3800, d₁ = max(460 log₁₀h − 700, 18);
    ///   100 < h ≤ 300 m: P = 1;
    /// * UMi-AV: p₁ = 233.98 log₁₀h − 0.95, d₁ = max(294.05 log₁₀h − 432.94, 18);
    /// * RMa-AV, 10 < h ≤ 40 m: p₁ = max(15021 log₁₀h − 16053, 1000),
    ///   d₁ = max(1350.8 log₁₀h − 1602, 18); 40 < h ≤ 300 m: P = 1.
    pub fn los_probability(self, d2d: f64, h: f64) -> f64 {
        let lh = h.log10();
        let (p1, d1) = match self {
            Self::UmaAv if h > 100.0 => return 1.0,
            Self::UmaAv => (4300.0 * lh - 3800.0, (460.0 * lh - 700.0).max(18.0)),
            Self::UmiAv => (233.98 * lh - 0.95, (294.05 * lh - 432.94).max(18.0)),
            Self::RmaAv if h > 40.0 => return 1.0,
            Self::RmaAv => (
                (15021.0 * lh - 16053.0).max(1000.0),
                (1350.8 * lh - 1602.0).max(18.0),
            ),
        };
        if d2d <= d1 {
            return 1.0;
        }
        let q = d1 / d2d;
        q + (-d2d / p1).exp() * (1.0 - q)
    }

    /// The branches of the path loss in state LoS (`los`) or NLoS at UAV height h (m), TR
    /// 36.777 Table B-2 (aerial rows), relative to free space at 1 m (dB; lh = log₁₀h,
    /// K = 20 log₁₀(4π·1 GHz/c) = 32.4478, ε = 20 log₁₀(c/3·10⁸) = −0.0060):
    /// * UMa-AV LoS: 28 + 22 log₁₀d − K; NLoS: −17.5 + (46 − 7 lh) log₁₀d + ε;
    /// * UMi-AV LoS: max(free space 20 log₁₀d, 30.9 + (22.25 − 0.5 lh) log₁₀d − K); NLoS:
    ///   max(PL_LoS, 32.4 + (43.2 − 7.6 lh) log₁₀d − K);
    /// * RMa-AV LoS: max(23.9 − 1.8 lh, 20) log₁₀d + ε; NLoS: max(PL_LoS, −12 +
    ///   (35 − 5.3 lh) log₁₀d + ε).
    ///
    /// Returns up to three branches and their count; the loss is their maximum.
    pub fn branches(self, los: bool, h: f64) -> ([Branch; 3], usize) {
        let lh = h.log10();
        let k = free_space_1ghz_db();
        let eps = rounded_free_space_db();
        let b = |a: f64, s: f64| Branch {
            intercept_db: a,
            slope_db: s,
        };
        let none = b(f64::NEG_INFINITY, 0.0);
        match (self, los) {
            (Self::UmaAv, true) => ([b(28.0 - k, 22.0), none, none], 1),
            (Self::UmaAv, false) => ([b(-17.5 + eps, 46.0 - 7.0 * lh), none, none], 1),
            (Self::UmiAv, true) => ([b(0.0, 20.0), b(30.9 - k, 22.25 - 0.5 * lh), none], 2),
            (Self::UmiAv, false) => (
                [
                    b(0.0, 20.0),
                    b(30.9 - k, 22.25 - 0.5 * lh),
                    b(32.4 - k, 43.2 - 7.6 * lh),
                ],
                3,
            ),
            (Self::RmaAv, true) => ([b(eps, (23.9 - 1.8 * lh).max(20.0)), none, none], 1),
            (Self::RmaAv, false) => (
                [
                    b(eps, (23.9 - 1.8 * lh).max(20.0)),
                    b(-12.0 + eps, 35.0 - 5.3 * lh),
                    none,
                ],
                2,
            ),
        }
    }

    /// The path loss (dB, relative to free space at 1 m) of state LoS (`los`) or NLoS at UAV
    /// height h and 3D distance d₃D (m): the largest of [`Self::branches`].
    pub fn path_loss_db(self, los: bool, d3d: f64, h: f64) -> f64 {
        let (br, n) = self.branches(los, h);
        br[..n]
            .iter()
            .map(|b| b.loss_db(d3d))
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// The shadow-fading standard deviation σ_SF (dB) of state LoS (`los`) or NLoS at UAV
    /// height h (m), TR 36.777 Table B-3 (aerial rows): UMa-AV LoS 4.64 exp(−0.0066 h), NLoS 6;
    /// UMi-AV LoS max(5 exp(−0.01 h), 2), NLoS 8; RMa-AV LoS 4.2 exp(−0.0046 h), NLoS 6.
    pub fn shadowing_db(self, los: bool, h: f64) -> f64 {
        match (self, los) {
            (Self::UmaAv, true) => 4.64 * (-0.0066 * h).exp(),
            (Self::UmaAv | Self::RmaAv, false) => 6.0,
            (Self::UmiAv, true) => (5.0 * (-0.01 * h).exp()).max(2.0),
            (Self::UmiAv, false) => 8.0,
            (Self::RmaAv, true) => 4.2 * (-0.0046 * h).exp(),
        }
    }
}

impl fmt::Display for AerialScenario {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::UmaAv => "uma-av",
            Self::UmiAv => "umi-av",
            Self::RmaAv => "rma-av",
        })
    }
}

impl FromStr for AerialScenario {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|e| e.to_string() == s)
            .ok_or(Error::InvalidParameter {
                name: "3GPP aerial scenario",
                value: f64::NAN,
                valid: "one of uma-av, umi-av, rma-av",
            })
    }
}

#[cfg(test)]
mod tests;
