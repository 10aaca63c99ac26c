//! Al-Hourani's air-to-ground environments: the LoS probability of Al-Hourani, Kandeepan &
//! Lardner (IEEE WCL 2014) with its Table I, the frequency-dependent excess losses and the
//! elevation-dependent shadowing of Al-Hourani, Kandeepan & Jamalipour (IEEE GLOBECOM 2014),
//! and the LoS-probability laws a channel may use ([`LosProbability`]).

use crate::channel::shadowing::ElevationSigma;
use crate::channel::tgpp::AerialScenario;
use crate::error::check;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// The four ITU-R environments of Al-Hourani, Kandeepan & Lardner, "Optimal LAP altitude for
/// maximum coverage", IEEE Wireless Commun. Lett. 3(6):569–572, 2014, Table I: the S-curve
/// parameters (a, b) of their Eq. (5), fitted to the ITU-R P.1410 building statistics, and the
/// mean excess losses η_LoS, η_NLoS (dB) of their ray tracing at 2 GHz. The same 16 numbers are
/// quoted by Bor-Yaliniz, El-Keyi & Yanikomeroglu (IEEE ICC 2016) and in public code
/// (`zhangxiaochen95/cross_layer_opt_with_grl`, `envs/chan_models.py`); see `docs/model.md`,
/// "Citation check".
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Environment {
    /// Suburban: a = 4.88, b = 0.43, η_LoS = 0.1 dB, η_NLoS = 21 dB.
    Suburban,
    /// Urban: a = 9.61, b = 0.16, η_LoS = 1 dB, η_NLoS = 20 dB.
    Urban,
    /// Dense urban: a = 12.08, b = 0.11, η_LoS = 1.6 dB, η_NLoS = 23 dB.
    DenseUrban,
    /// High-rise urban: a = 27.23, b = 0.08, η_LoS = 2.3 dB, η_NLoS = 34 dB.
    HighRiseUrban,
}

impl Environment {
    /// All four, from the most open to the densest.
    pub const ALL: [Self; 4] = [
        Self::Suburban,
        Self::Urban,
        Self::DenseUrban,
        Self::HighRiseUrban,
    ];

    /// (a, b, η_LoS dB, η_NLoS dB) of Al-Hourani et al. (2014), Table I; a and b are the
    /// S-curve parameters of P_LoS(θ) with θ in degrees.
    pub fn parameters(self) -> (f64, f64, f64, f64) {
        match self {
            Self::Suburban => (4.88, 0.43, 0.1, 21.0),
            Self::Urban => (9.61, 0.16, 1.0, 20.0),
            Self::DenseUrban => (12.08, 0.11, 1.6, 23.0),
            Self::HighRiseUrban => (27.23, 0.08, 2.3, 34.0),
        }
    }

    /// The optimal elevation angle (degrees) that Al-Hourani et al. (2014) report for this
    /// environment (their analysis of the coverage radius, Eq. (12) and Fig. 3): the angle
    /// θ = atan(h/R) of the altitude that maximises the coverage radius for any maximum path
    /// loss. Not confirmed by a stored independent source (`docs/model.md`, "Citation
    /// check"); the test derives the same angles from Table I to 0.001°.
    pub fn reported_optimal_elevation_deg(self) -> f64 {
        match self {
            Self::Suburban => 20.34,
            Self::Urban => 42.44,
            Self::DenseUrban => 54.62,
            Self::HighRiseUrban => 75.52,
        }
    }
}

impl fmt::Display for Environment {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Suburban => "suburban",
            Self::Urban => "urban",
            Self::DenseUrban => "dense-urban",
            Self::HighRiseUrban => "high-rise-urban",
        })
    }
}

impl FromStr for Environment {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|e| e.to_string() == s)
            .ok_or(Error::InvalidParameter {
                name: "environment",
                value: f64::NAN,
                valid: "one of suburban, urban, dense-urban, high-rise-urban",
            })
    }
}

/// The carrier frequencies (Hz) of the GLOBECOM 2014 tables: 700 MHz, 2 GHz, 5.8 GHz.
pub const EXCESS_LOSS_FREQUENCIES_HZ: [f64; 3] = [0.7e9, 2e9, 5.8e9];

/// Mean excess losses (η_LoS, η_NLoS) in dB per environment (suburban, urban, dense urban,
/// high-rise urban) at the three frequencies of [`EXCESS_LOSS_FREQUENCIES_HZ`]: Al-Hourani,
/// Kandeepan & Jamalipour, "Modeling air-to-ground path loss for low altitude platforms in
/// urban environments", IEEE GLOBECOM 2014, as tabulated by the first author's own simulator
/// (`AkramHourani/NTNChannelSimulator`, `Model_Param.m`, `LoS_mu` and `NLoS_mu`). The 2 GHz
/// row is Table I of the WCL 2014 letter ([`Environment::parameters`]).
const EXCESS_LOSS_DB: [[(f64, f64); 4]; 3] = [
    [(0.0, 18.0), (0.6, 17.0), (1.0, 20.0), (1.5, 29.0)],
    [(0.1, 21.0), (1.0, 20.0), (1.6, 23.0), (2.3, 34.0)],
    [(0.2, 24.0), (1.2, 23.0), (1.8, 26.0), (2.5, 41.0)],
];

/// One environment's fits at one frequency: ((a_LoS, b_LoS), (a_NLoS, b_NLoS)), a in dB and b
/// per degree.
type StateFits = ((f64, f64), (f64, f64));

/// The shadowing fits σ_ξ(θ) = a·exp(b·θ) (dB, θ the elevation angle in degrees) of the same
/// source (`Model_Param.m`, `LoS_sigma` and `NLoS_sigma`): per frequency row and environment,
/// ((a_LoS, b_LoS), (a_NLoS, b_NLoS)).
const SHADOWING_FITS: [[StateFits; 4]; 3] = [
    [
        (
            (11.534_180_150_212_8, -0.058_077_615_436_468_6),
            (26.529_215_655_452_7, -0.032_189_972_384_652_0),
        ),
        (
            (10.980_365_181_593_8, -0.049_606_013_700_655_7),
            (23.307_253_016_706_3, -0.032_041_853_356_230_2),
        ),
        (
            (9.643_799_774_595_00, -0.040_155_980_256_519_7),
            (30.826_888_635_137_1, -0.040_679_136_001_274_2),
        ),
        (
            (9.157_510_457_431_47, -0.031_846_945_289_700_3),
            (32.134_566_013_082_2, -0.031_057_715_243_258_6),
        ),
    ],
    [
        (
            (11.246_457_829_765_1, -0.060_449_802_615_146_7),
            (32.173_314_705_942_6, -0.035_293_361_753_962_3),
        ),
        (
            (10.390_282_776_913_1, -0.049_163_710_369_362_4),
            (29.601_289_374_203_7, -0.035_593_613_749_895_5),
        ),
        (
            (8.964_813_149_399_70, -0.038_991_660_090_308_1),
            (35.967_783_999_456_8, -0.041_358_963_120_229_7),
        ),
        (
            (7.369_331_421_603_36, -0.027_988_742_744_148_7),
            (37.075_864_875_559_2, -0.032_917_563_942_157_0),
        ),
    ],
    [
        (
            (11.038_623_277_695_7, -0.060_324_947_631_929_4),
            (39.562_332_113_674_0, -0.038_585_041_893_854_5),
        ),
        (
            (10.668_669_898_025_8, -0.049_648_918_406_533_9),
            (35.847_059_163_101_5, -0.037_361_866_582_918_9),
        ),
        (
            (9.205_558_153_003_57, -0.040_497_192_191_621_4),
            (40.864_777_168_732_6, -0.041_375_957_479_886_4),
        ),
        (
            (7.153_081_489_501_06, -0.028_670_255_188_138_3),
            (40.964_171_139_052_2, -0.034_875_990_245_616_0),
        ),
    ],
];

/// The interval of [`EXCESS_LOSS_FREQUENCIES_HZ`] holding f and the weight t ∈ [0, 1] of its
/// upper end (linear in f, the interpolation of the source's simulator, `interp1`); t is
/// exactly 0 or 1 at a tabulated frequency.
fn frequency_interval(frequency_hz: f64) -> Result<(usize, f64)> {
    let f = EXCESS_LOSS_FREQUENCIES_HZ;
    check(
        "carrier frequency (Hz) of the frequency-dependent excess loss",
        frequency_hz,
        (f[0]..=f[2]).contains(&frequency_hz),
        "in [7e8, 5.8e9] Hz: Al-Hourani et al. (GLOBECOM 2014) tabulate 700 MHz, 2 GHz and 5.8 GHz",
    )?;
    let i = usize::from(frequency_hz > f[1]);
    Ok((i, (frequency_hz - f[i]) / (f[i + 1] - f[i])))
}

/// (1 − t)·a + t·b: a at t = 0 and b at t = 1 exactly.
fn lerp(a: f64, b: f64, t: f64) -> f64 {
    (1.0 - t) * a + t * b
}

impl Environment {
    /// The column of this environment in the GLOBECOM 2014 tables.
    fn column(self) -> usize {
        match self {
            Self::Suburban => 0,
            Self::Urban => 1,
            Self::DenseUrban => 2,
            Self::HighRiseUrban => 3,
        }
    }

    /// The mean excess losses (η_LoS, η_NLoS) in dB at a carrier `frequency_hz` in
    /// [700 MHz, 5.8 GHz]: Al-Hourani, Kandeepan & Jamalipour (GLOBECOM 2014) at 700 MHz, 2 GHz
    /// and 5.8 GHz, linear in f in between (as the first author's simulator interpolates). At
    /// 2 GHz exactly Table I of [`Self::parameters`].
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a frequency outside [7e8, 5.8e9] Hz.
    pub fn excess_losses_at(self, frequency_hz: f64) -> Result<(f64, f64)> {
        let (i, t) = frequency_interval(frequency_hz)?;
        let (lo, hi) = (
            EXCESS_LOSS_DB[i][self.column()],
            EXCESS_LOSS_DB[i + 1][self.column()],
        );
        Ok((lerp(lo.0, hi.0, t), lerp(lo.1, hi.1, t)))
    }

    /// The elevation-dependent shadowing σ_LoS(θ), σ_NLoS(θ) = a·exp(b·θ) (dB, θ in degrees)
    /// at `frequency_hz` in [700 MHz, 5.8 GHz], as the first author's simulator
    /// (`AkramHourani/NTNChannelSimulator`, `F02_GenNTNEta.m`) builds it from the GLOBECOM 2014
    /// fits: a_LoS and b_NLoS the means over the three frequencies (the source: "does not show
    /// clear dependency on the freq"), b_LoS and a_NLoS linear in f.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for a frequency outside [7e8, 5.8e9] Hz.
    pub fn shadowing_at(self, frequency_hz: f64) -> Result<(ElevationSigma, ElevationSigma)> {
        let (i, t) = frequency_interval(frequency_hz)?;
        let col = |row: usize| SHADOWING_FITS[row][self.column()];
        let mean = |f: fn(StateFits) -> f64| (0..3).map(|r| f(col(r))).sum::<f64>() / 3.0;
        let los = ElevationSigma::new(mean(|c| c.0.0), lerp(col(i).0.1, col(i + 1).0.1, t))?;
        let nlos = ElevationSigma::new(lerp(col(i).1.0, col(i + 1).1.0, t), mean(|c| c.1.1))?;
        Ok((los, nlos))
    }
}

/// The probability that a link is line-of-sight, as a function of its geometry: of the
/// elevation angle θ (degrees, 0 = horizon, 90 = overhead) for Al-Hourani's sigmoid and a
/// user table, of the horizontal distance for a 3GPP aerial scenario at a fixed UAV height.
/// Validated by [`LosProbability::validate`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum LosProbability {
    /// P_LoS(θ) = 1/(1 + a·exp(−b(θ − a))) (Al-Hourani et al. 2014, Eq. (5)); a > 0, b > 0.
    Sigmoid {
        /// a (dimensionless, of the order of degrees).
        a: f64,
        /// b (per degree).
        b: f64,
    },
    /// A user-supplied table: P_LoS at increasing angles (degrees), linear in between,
    /// constant beyond the first and last knots.
    Table {
        /// Strictly increasing angles in [0, 90] degrees, at least two.
        angles_deg: Vec<f64>,
        /// Probabilities in [0, 1] at those angles.
        probability: Vec<f64>,
    },
    /// A 3GPP TR 36.777 aerial scenario's P_LoS(d_2D) (Table B-1) for UAVs at the fixed height
    /// `uav_height_m` (h_UT) and `height_above_user_m` above the user: the exact analysis'
    /// form of a fixed-height aerial channel. The angle θ maps to d_2D = Δh/tan θ.
    Aerial {
        /// The scenario.
        scenario: AerialScenario,
        /// The UAVs' height h_UT (m), within the scenario's aerial range.
        uav_height_m: f64,
        /// Δh = h − h_u (m), in (0, h_UT].
        height_above_user_m: f64,
    },
}

impl LosProbability {
    /// The Al-Hourani sigmoid of an environment.
    pub fn environment(env: Environment) -> Self {
        let (a, b, _, _) = env.parameters();
        Self::Sigmoid { a, b }
    }

    /// Validates the parameters.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the offending field.
    pub fn validate(&self) -> Result<()> {
        match self {
            Self::Sigmoid { a, b } => {
                check("LoS sigmoid a", *a, *a > 0.0, "> 0 and finite")?;
                check("LoS sigmoid b (per degree)", *b, *b > 0.0, "> 0 and finite")
            }
            Self::Table {
                angles_deg,
                probability,
            } => {
                if angles_deg.len() < 2 || angles_deg.len() != probability.len() {
                    return Err(Error::InvalidParameter {
                        name: "LoS table: number of knots",
                        value: angles_deg.len() as f64,
                        valid: ">= 2, equal lengths of angles and probabilities",
                    });
                }
                for (i, &t) in angles_deg.iter().enumerate() {
                    let ok = (0.0..=90.0).contains(&t) && (i == 0 || t > angles_deg[i - 1]);
                    check(
                        "LoS table angle (degrees)",
                        t,
                        ok,
                        "in [0, 90] and strictly increasing",
                    )?;
                }
                for &p in probability {
                    check(
                        "LoS table probability",
                        p,
                        (0.0..=1.0).contains(&p),
                        "in [0, 1]",
                    )?;
                }
                Ok(())
            }
            Self::Aerial {
                scenario,
                uav_height_m,
                height_above_user_m,
            } => {
                scenario.check_height(*uav_height_m)?;
                check(
                    "height of the UAVs above the user Δh (m)",
                    *height_above_user_m,
                    *height_above_user_m > 0.0 && height_above_user_m <= uav_height_m,
                    "in (0, h_UT] m",
                )
            }
        }
    }

    /// P_LoS at elevation angle θ (degrees).
    pub fn at_angle_deg(&self, theta: f64) -> f64 {
        match self {
            Self::Sigmoid { a, b } => 1.0 / (1.0 + a * (-b * (theta - a)).exp()),
            Self::Table {
                angles_deg,
                probability,
            } => {
                let n = angles_deg.len();
                if theta <= angles_deg[0] {
                    return probability[0];
                }
                if theta >= angles_deg[n - 1] {
                    return probability[n - 1];
                }
                let i = angles_deg.partition_point(|&t| t <= theta) - 1;
                let s = (theta - angles_deg[i]) / (angles_deg[i + 1] - angles_deg[i]);
                probability[i] * (1.0 - s) + probability[i + 1] * s
            }
            Self::Aerial {
                scenario,
                uav_height_m,
                height_above_user_m,
            } => scenario.los_probability(
                height_above_user_m / theta.to_radians().tan(),
                *uav_height_m,
            ),
        }
    }

    /// P_LoS of a UAV at horizontal distance r (m) and height h (m) above the user:
    /// θ = atan2(h, r) in degrees (for [`Self::Aerial`] d_2D = r·Δh/h, i.e. r itself at its
    /// own height).
    pub fn at(&self, r: f64, h: f64) -> f64 {
        match self {
            Self::Aerial {
                scenario,
                uav_height_m,
                height_above_user_m,
            } => {
                let d2d = if h == *height_above_user_m {
                    r
                } else {
                    r * height_above_user_m / h
                };
                scenario.los_probability(d2d, *uav_height_m)
            }
            _ => self.at_angle_deg(h.atan2(r).to_degrees()),
        }
    }
}
