//! The channel of `eval` and of a study: one struct for the command-line flags and the TOML
//! `[channel]` table, turned into a validated [`Channel`] by [`ChannelArgs::channel`].

use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use uavcomp::stochgeo::{Association, Channel, Environment, LinkState, Noise, Propagation};

/// Channel flags; each overrides the same key of the `[channel]` table of `--config`.
/// Without any of them the channel is the paper's (SIR, one state, one antenna, nearest).
#[derive(clap::Args, Serialize, Deserialize, Debug, Default, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ChannelArgs {
    /// LoS/NLoS environment of Al-Hourani et al. (2014): suburban, urban, dense-urban,
    /// high-rise-urban.
    #[arg(long)]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub environment: Option<String>,
    /// Nakagami m of LoS links (with --environment; default 2).
    #[arg(long = "m-los")]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub m_los: Option<f64>,
    /// Nakagami m of NLoS links (with --environment; default 1).
    #[arg(long = "m-nlos")]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub m_nlos: Option<f64>,
    /// Path-loss exponent of LoS links (with --environment; default 2).
    #[arg(long = "alpha-los")]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_los: Option<f64>,
    /// Path-loss exponent of NLoS links (with --environment; default 2).
    #[arg(long = "alpha-nlos")]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_nlos: Option<f64>,
    /// Transmit power (dBm): any link-budget key switches SIR to SINR (default 30 dBm).
    #[arg(long = "tx-power-dbm", allow_hyphen_values = true)]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tx_power_dbm: Option<f64>,
    /// Carrier frequency (GHz; default 2).
    #[arg(long = "frequency-ghz")]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub frequency_ghz: Option<f64>,
    /// Bandwidth (MHz; default 10).
    #[arg(long = "bandwidth-mhz")]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bandwidth_mhz: Option<f64>,
    /// Receiver noise figure (dB; default 7).
    #[arg(long = "noise-figure-db")]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise_figure_db: Option<f64>,
    /// Transmit antennas per UAV with MRT (default 1).
    #[arg(long)]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub antennas: Option<usize>,
    /// Association: nearest (the paper) or strongest (largest average power).
    #[arg(long)]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub association: Option<String>,
}

impl ChannelArgs {
    /// No channel key set: the paper's channel.
    pub fn is_empty(&self) -> bool {
        *self == Self::default()
    }

    /// The keys set, as `key=value` pairs joined by `;` in alphabetical order of the keys
    /// (strings unquoted, numbers as TOML writes them), or "" for the paper's channel: the
    /// study CSVs' `channel` column, one canonical text per channel.
    pub fn summary(&self) -> String {
        let Ok(t) = toml::Table::try_from(self) else {
            // Every field is an optional string, number or integer: serialising cannot fail.
            return String::new();
        };
        t.iter()
            .map(|(k, v)| match v {
                toml::Value::String(s) => format!("{k}={s}"),
                other => format!("{k}={other}"),
            })
            .collect::<Vec<_>>()
            .join(";")
    }

    /// The validated channel (the network's builder validates it again against the region).
    ///
    /// # Errors
    /// [`Error::Invalid`] naming the key (`channel.<key>` and its flag), the value as given and
    /// the valid set; the model's range errors with the state or link budget they concern.
    pub fn channel(&self) -> Result<Channel> {
        let mut ch = match &self.environment {
            Some(e) => Channel::environment(e.parse::<Environment>().map_err(|_| {
                let names: Vec<String> = Environment::ALL.iter().map(ToString::to_string).collect();
                Error::invalid(
                    "channel.environment (--environment)",
                    format!("'{e}'"),
                    format!("one of {}", names.join(", ")),
                )
            })?),
            None => {
                let given = [
                    ("m_los", self.m_los),
                    ("m_nlos", self.m_nlos),
                    ("alpha_los", self.alpha_los),
                    ("alpha_nlos", self.alpha_nlos),
                ];
                if let Some((k, v)) = given.iter().find_map(|(k, v)| v.map(|v| (k, v))) {
                    return Err(Error::invalid(
                        format!("channel.{k} (--{})", k.replace('_', "-")),
                        format!("{v} without an environment"),
                        "given with channel.environment (--environment): LoS and NLoS states exist only there",
                    ));
                }
                Channel::paper()
            }
        };
        if let Propagation::LosNlos { los, nlos, .. } = ch.propagation().clone() {
            let state = |s: LinkState, a: Option<f64>, m: Option<f64>, which: &str| {
                LinkState::new(
                    a.unwrap_or(s.alpha()),
                    s.excess_loss_db(),
                    m.unwrap_or(s.m()),
                )
                .map_err(|e| {
                    Error::Model(e).context(format!(
                        "channel {which} state (channel.alpha_{which}, channel.m_{which})"
                    ))
                })
            };
            ch = ch.with_states(
                state(los, self.alpha_los, self.m_los, "los")?,
                state(nlos, self.alpha_nlos, self.m_nlos, "nlos")?,
            );
        }
        let budget = [
            self.tx_power_dbm,
            self.frequency_ghz,
            self.bandwidth_mhz,
            self.noise_figure_db,
        ];
        if budget.iter().any(Option::is_some) {
            let noise = Noise::new(
                self.tx_power_dbm.unwrap_or(30.0),
                self.frequency_ghz.unwrap_or(2.0) * 1e9,
                self.bandwidth_mhz.unwrap_or(10.0) * 1e6,
                self.noise_figure_db.unwrap_or(7.0),
            )
            .map_err(|e| {
                Error::Model(e).context(
                    "channel link budget (tx_power_dbm, frequency_ghz in GHz, bandwidth_mhz in MHz, noise_figure_db)",
                )
            })?;
            ch = ch.with_noise(noise);
        }
        if let Some(n) = self.antennas {
            ch = ch.with_antennas(n);
        }
        if let Some(a) = &self.association {
            ch = ch.with_association(a.parse::<Association>().map_err(|_| {
                Error::invalid(
                    "channel.association (--association)",
                    format!("'{a}'"),
                    "one of nearest, strongest",
                )
            })?);
        }
        Ok(ch)
    }

    /// Whether the channel has a link budget (any of its keys): the ratio is then the SINR.
    pub fn has_noise(&self) -> bool {
        self.tx_power_dbm
            .or(self.frequency_ghz)
            .or(self.bandwidth_mhz)
            .or(self.noise_figure_db)
            .is_some()
    }
}
