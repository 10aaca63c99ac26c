//! Thermal noise from a link budget (SINR instead of SIR).

use crate::channel::{SPEED_OF_LIGHT, THERMAL_NOISE_DBM_PER_HZ};
use crate::error::check;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// Thermal noise from a link budget: σ² = −174 dBm/Hz + 10 log₁₀ B + NF, against a transmit
/// power P_t and the free-space gain at 1 m, (c/4πf)². Construct with [`Noise::new`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "NoiseRaw")]
#[allow(clippy::struct_field_names)] // `noise_figure_db` is the link-budget term's own name
pub struct Noise {
    tx_power_dbm: f64,
    frequency_hz: f64,
    bandwidth_hz: f64,
    noise_figure_db: f64,
}

#[derive(Deserialize)]
#[allow(clippy::struct_field_names)] // the serialised keys of `Noise`
struct NoiseRaw {
    tx_power_dbm: f64,
    frequency_hz: f64,
    bandwidth_hz: f64,
    noise_figure_db: f64,
}

impl TryFrom<NoiseRaw> for Noise {
    type Error = Error;
    fn try_from(r: NoiseRaw) -> Result<Self> {
        Self::new(
            r.tx_power_dbm,
            r.frequency_hz,
            r.bandwidth_hz,
            r.noise_figure_db,
        )
    }
}

impl Noise {
    /// Transmit power (dBm), carrier frequency (Hz), bandwidth (Hz), noise figure (dB).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`]: P_t in [−50, 80] dBm, f in [1e6, 1e12] Hz, B in
    /// [1, 1e11] Hz, NF in [0, 40] dB.
    pub fn new(
        tx_power_dbm: f64,
        frequency_hz: f64,
        bandwidth_hz: f64,
        noise_figure_db: f64,
    ) -> Result<Self> {
        check(
            "transmit power (dBm)",
            tx_power_dbm,
            (-50.0..=80.0).contains(&tx_power_dbm),
            "in [-50, 80] dBm",
        )?;
        check(
            "carrier frequency (Hz)",
            frequency_hz,
            (1e6..=1e12).contains(&frequency_hz),
            "in [1e6, 1e12] Hz",
        )?;
        check(
            "bandwidth (Hz)",
            bandwidth_hz,
            (1.0..=1e11).contains(&bandwidth_hz),
            "in [1, 1e11] Hz",
        )?;
        check(
            "noise figure (dB)",
            noise_figure_db,
            (0.0..=40.0).contains(&noise_figure_db),
            "in [0, 40] dB",
        )?;
        Ok(Self {
            tx_power_dbm,
            frequency_hz,
            bandwidth_hz,
            noise_figure_db,
        })
    }
    /// Transmit power (dBm).
    pub fn tx_power_dbm(&self) -> f64 {
        self.tx_power_dbm
    }
    /// Carrier frequency (Hz).
    pub fn frequency_hz(&self) -> f64 {
        self.frequency_hz
    }
    /// Bandwidth (Hz).
    pub fn bandwidth_hz(&self) -> f64 {
        self.bandwidth_hz
    }
    /// Noise figure (dB).
    pub fn noise_figure_db(&self) -> f64 {
        self.noise_figure_db
    }
    /// Noise power −174 dBm/Hz + 10 log₁₀ B + NF (dBm).
    pub fn noise_power_dbm(&self) -> f64 {
        THERMAL_NOISE_DBM_PER_HZ + 10.0 * self.bandwidth_hz.log10() + self.noise_figure_db
    }
    /// Free-space path loss at 1 m, 20 log₁₀(4πf/c) (dB); 38.4 dB at 2 GHz.
    pub fn reference_loss_db(&self) -> f64 {
        20.0 * (4.0 * std::f64::consts::PI * self.frequency_hz / SPEED_OF_LIGHT).log10()
    }
    /// The noise normalised by P_t·G₁ (in the units of path gains, m^{−α}):
    /// 10^{(σ²_dBm − P_t,dBm + FSPL₁)/10}.
    pub fn normalized_power(&self) -> f64 {
        10f64.powf((self.noise_power_dbm() - self.tx_power_dbm + self.reference_loss_db()) / 10.0)
    }
}
