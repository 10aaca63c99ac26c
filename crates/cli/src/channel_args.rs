//! The channel of `eval` and of a study: one struct for the command-line flags and the TOML
//! `[channel]` table, turned into a validated [`Channel`] by [`ChannelArgs::channel`].

use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use uavcomp::stochgeo::{
    AerialScenario, Association, Channel, Combining, Environment, InterfererGain, LinkState, Noise,
    Propagation, Shadowing,
};

/// Channel flags; each overrides the same key of the `[channel]` table of `--config`.
/// Without any of them the channel is the paper's (SIR, one state, one antenna, nearest,
/// coherent, no shadowing, the handset on the ground).
#[derive(clap::Args, Serialize, Deserialize, Debug, Default, Clone, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ChannelArgs {
    /// LoS/NLoS environment: of Al-Hourani et al. (2014): suburban, urban, dense-urban,
    /// high-rise-urban; or a 3GPP TR 36.777 aerial scenario: uma-av, umi-av, rma-av.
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
    /// Path-loss exponent of LoS links (with an Al-Hourani --environment; default 2).
    #[arg(long = "alpha-los")]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_los: Option<f64>,
    /// Path-loss exponent of NLoS links (with an Al-Hourani --environment; default 2).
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
    /// Log-normal shadowing: off (the default) or on — σ from the environment's source (the
    /// elevation fits of Al-Hourani et al., GLOBECOM 2014, at the carrier; TR 36.777 Table
    /// B-3 for a 3GPP scenario), or the constant --shadowing-db.
    #[arg(long)]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shadowing: Option<String>,
    /// Constant shadowing σ (dB, in [0, 60]) of LoS links or the single state, and of NLoS
    /// links unless --shadowing-nlos-db; turns shadowing on.
    #[arg(long = "shadowing-db")]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shadowing_db: Option<f64>,
    /// Constant shadowing σ (dB, in [0, 60]) of NLoS links (with --shadowing-db and a LoS/NLoS
    /// environment).
    #[arg(long = "shadowing-nlos-db")]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shadowing_nlos_db: Option<f64>,
    /// Handset height above ground (m, in [0, 100], at most the lowest UAV; for a 3GPP scenario
    /// at most its terrestrial antenna: 25, 10, 35 m; default 0).
    #[arg(long = "handset-height-m")]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub handset_height_m: Option<f64>,
    /// How the CoMP set's signals add: coherent (the paper, amplitudes add) or non-coherent
    /// (powers add).
    #[arg(long)]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub combining: Option<String>,
    /// The interferers' beamformed gain law with N antennas: gamma (the paper's Gamma(m, Ω/m))
    /// or projection (the channel vector projected on the interferer's own MRT beam).
    #[arg(long = "interferer-gain")]
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interferer_gain: Option<String>,
}

/// The valid `environment` names in words ("one of …"): Al-Hourani's, then the 3GPP aerial
/// scenarios'.
pub fn environment_names() -> String {
    let al: Vec<String> = Environment::ALL.iter().map(ToString::to_string).collect();
    let tgpp: Vec<String> = AerialScenario::ALL
        .iter()
        .map(ToString::to_string)
        .collect();
    format!("one of {}, {}", al.join(", "), tgpp.join(", "))
}

/// `value` parsed as one of `names` (a word key: `key` is its TOML name).
fn word<T: std::str::FromStr>(key: &str, value: &str, names: &str) -> Result<T> {
    value.parse::<T>().map_err(|_| {
        Error::invalid(
            format!("channel.{key} (--{})", key.replace('_', "-")),
            format!("'{value}'"),
            format!("one of {names}"),
        )
    })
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
            Some(e) => match (e.parse::<Environment>(), e.parse::<AerialScenario>()) {
                (Ok(env), _) => Channel::environment(env),
                (_, Ok(scenario)) => {
                    let given = [
                        ("alpha_los", self.alpha_los),
                        ("alpha_nlos", self.alpha_nlos),
                    ];
                    if let Some((k, v)) = given.iter().find_map(|(k, v)| v.map(|v| (k, v))) {
                        return Err(Error::invalid(
                            format!("channel.{k} (--{})", k.replace('_', "-")),
                            format!("{v} with the 3GPP scenario {scenario}"),
                            "given with an Al-Hourani environment only: a 3GPP path loss has its own height-dependent exponents",
                        ));
                    }
                    let preset = Channel::aerial(scenario);
                    let (m_los, m_nlos) = (
                        self.m_los.unwrap_or(preset.state_m(0, 1.0)),
                        self.m_nlos.unwrap_or(preset.state_m(1, 1.0)),
                    );
                    preset.with_fading_m(m_los, m_nlos)
                }
                _ => {
                    return Err(Error::invalid(
                        "channel.environment (--environment)",
                        format!("'{e}'"),
                        environment_names(),
                    ));
                }
            },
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
        ch = self.options(ch)?;
        ch.validate()
            .map_err(|e| Error::Model(e).context("channel (the [channel] keys)"))?;
        Ok(ch)
    }

    /// The shadowing, handset, combining and interferer-gain keys applied to `ch`.
    fn options(&self, mut ch: Channel) -> Result<Channel> {
        let on = match self.shadowing.as_deref() {
            None => self.shadowing_db.is_some(),
            Some("on") => true,
            Some("off") => false,
            Some(other) => {
                return Err(Error::invalid(
                    "channel.shadowing (--shadowing)",
                    format!("'{other}'"),
                    "on or off",
                ));
            }
        };
        let single = matches!(ch.propagation(), Propagation::Single);
        if let Some(v) = self.shadowing_nlos_db
            && (self.shadowing_db.is_none() || single)
        {
            return Err(Error::invalid(
                "channel.shadowing_nlos_db (--shadowing-nlos-db)",
                v,
                "given with channel.shadowing_db and a LoS/NLoS environment (the σ of its NLoS links)",
            ));
        }
        if on {
            let shadowing = match (self.shadowing_db, ch.propagation()) {
                (Some(los_db), _) => Shadowing::Constant {
                    los_db,
                    nlos_db: self.shadowing_nlos_db.unwrap_or(los_db),
                },
                (None, Propagation::Aerial { .. }) => Shadowing::Aerial,
                (None, Propagation::LosNlos { .. }) => {
                    let env: Environment = self.environment.as_deref().unwrap_or("").parse()?;
                    let f = self.frequency_ghz.unwrap_or(2.0) * 1e9;
                    let (los, nlos) = env.shadowing_at(f).map_err(|e| {
                        Error::Model(e).context(
                            "channel.shadowing = 'on' (the GLOBECOM 2014 fits at channel.frequency_ghz)",
                        )
                    })?;
                    Shadowing::Elevation { los, nlos }
                }
                (None, Propagation::Single) => {
                    return Err(Error::invalid(
                        "channel.shadowing (--shadowing)",
                        "'on' for the paper's single-state channel",
                        "given with an environment (whose source gives σ) or with channel.shadowing_db",
                    ));
                }
            };
            shadowing.validate().map_err(|e| {
                Error::Model(e)
                    .context("channel.shadowing_db (--shadowing-db, --shadowing-nlos-db)")
            })?;
            ch = ch.with_shadowing(shadowing);
        } else if let Some(v) = self.shadowing_db {
            return Err(Error::invalid(
                "channel.shadowing_db (--shadowing-db)",
                format!("{v} with shadowing = 'off'"),
                "given with shadowing on (or without channel.shadowing)",
            ));
        }
        if let Some(h) = self.handset_height_m {
            ch = ch.with_handset_height(h);
        }
        if let Some(c) = &self.combining {
            ch = ch.with_combining(word::<Combining>("combining", c, "coherent, non-coherent")?);
        }
        if let Some(g) = &self.interferer_gain {
            ch = ch.with_interferer_gain(word::<InterfererGain>(
                "interferer_gain",
                g,
                "gamma, projection",
            )?);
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
