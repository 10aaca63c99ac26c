//! The study file as written: fixed parameters, axes (lists or ranges), outputs; its parsing
//! (an empty file is refused), its canonical form (the study's identity: comments, layout and
//! the spelling of numbers never matter) and the differences between two studies in words.

use crate::scenario::ScenarioArgs;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Most points of one study.
pub const MAX_POINTS: usize = 100_000;
/// Most values of one range axis.
pub const MAX_STEPS: usize = 10_000;
/// Most shards of one study.
pub const MAX_SHARDS: u64 = 100_000;

/// A study file (TOML), as written by the user. See `docs/studies.md` for the schema.
#[derive(Serialize, Deserialize, Clone, Debug, Default, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    /// Parameters common to every point (any key of [`ScenarioArgs`]).
    #[serde(default)]
    pub fixed: ScenarioArgs,
    /// Swept axes, the first varying slowest.
    #[serde(default, rename = "axis")]
    pub axes: Vec<Axis>,
    /// What to compute.
    #[serde(default)]
    pub outputs: Outputs,
}

/// One swept parameter: `values` (a list) or `range`.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// A key of [`ScenarioArgs`] (alpha, lambda, m, omega, hmin, hmax, height, radius, scheme,
    /// k, drops, seed, thresholds_db, analysis, channel), or `channel.<key>` for one key of the
    /// `[channel]` table (e.g. `channel.environment`, `channel.tx_power_dbm`). Each key is
    /// swept by at most one axis and is not also in `[fixed]`.
    pub name: String,
    /// The values, in order, each once.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<toml::Value>>,
    /// Or an evenly spaced range.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range: Option<AxisRange>,
    /// Only on the `scheme` and `k` axes: the points that differ only on such axes are
    /// simulated on the same drops (common random numbers), by one engine run that applies
    /// every scheme of the group to each drop. Not serialised when false, so studies written
    /// before this key keep their identity.
    #[serde(default, skip_serializing_if = "is_false")]
    pub common_drops: bool,
}

#[allow(clippy::trivially_copy_pass_by_ref)] // serde's skip_serializing_if passes a reference
fn is_false(b: &bool) -> bool {
    !*b
}

/// The axes on which `common_drops` may be set: they change the CoMP scheme, not the drops.
pub const COMMON_DROPS_AXES: [&str; 2] = ["scheme", "k"];

/// `steps` values from `from` to `to` inclusive, evenly spaced (geometrically if `log`): the
/// end points exactly as written, the points between them rounded to 12 significant digits
/// (the nearest double to that decimal), so that a log range from 1 to 10⁴ in 5 steps is 1,
/// 10, 100, 1000, 10000 and not 999.9999999999998 (a relative change below 5·10⁻¹³).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AxisRange {
    /// First value.
    pub from: f64,
    /// Last value.
    pub to: f64,
    /// Number of values (1 ..= 10 000; 1 only with `from` = `to`).
    pub steps: usize,
    /// Geometric spacing (from, to > 0).
    #[serde(default)]
    pub log: bool,
}

/// The outputs wanted.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Outputs {
    /// Analyses (columns `analysis_<name>`); default: the scenario's `analysis` or `best`;
    /// `[]` for none. Points whose scheme has no analysis leave these cells empty.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub analysis: Option<Vec<String>>,
    /// Monte Carlo with the scenario's `drops` per point [default true].
    #[serde(default = "yes")]
    pub simulation: bool,
    /// The ergodic rate (`rate.csv`) [default true].
    #[serde(default = "yes")]
    pub rate: bool,
    /// The default plots (`coverage.png|svg`, `rate.png|svg`) beside the CSVs [default true].
    /// Not serialised when true, so studies written before this key keep their identity.
    #[serde(default = "yes", skip_serializing_if = "is_true")]
    pub plots: bool,
    /// Densities of S, I and the SIR (`density.csv`): `[outputs.density]`. Absent = none (and
    /// not serialised, so studies without it keep their identity).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density: Option<DensityOutput>,
}

/// Most bins of one density (`outputs.density.bins`): bounds `density.csv` at
/// points × 3 × bins rows.
pub const MAX_DENSITY_BINS: usize = 1000;

/// The quantities of `density.csv`, in the engine's histogram order: (name, unit).
pub const DENSITY_QUANTITIES: [(&str, &str); 3] =
    [("signal", "W"), ("interference", "W"), ("sir", "")];

/// `[outputs.density]`: log-spaced bins on [lo, hi] for each of S (W of normalised received
/// power, transmit power 1 and path gain d^−α), I (W, same normalisation) and the SIR (linear).
/// The simulation histograms each point's drops on these bins (integer counts, merged exactly
/// across shards); each analysis variant's density is evaluated at the bins' geometric centres.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DensityOutput {
    /// Bins per quantity (1 ..= [`MAX_DENSITY_BINS`]).
    pub bins: usize,
    /// [lo, hi] of the signal power S (W), 0 < lo < hi < ∞.
    pub signal: [f64; 2],
    /// [lo, hi] of the interference power I (W), 0 < lo < hi < ∞.
    pub interference: [f64; 2],
    /// [lo, hi] of the SIR (linear), 0 < lo < hi < ∞.
    pub sir: [f64; 2],
}

impl DensityOutput {
    /// The engine's histogram bins (lo, hi, bins) of S, I, SIR, validated.
    ///
    /// # Errors
    /// [`Error::Invalid`] naming `outputs.density.<key>` for bins outside
    /// 1 ..= [`MAX_DENSITY_BINS`] or bounds not with 0 < lo < hi < ∞.
    pub fn bins(&self) -> Result<[(f64, f64, usize); 3]> {
        if !(1..=MAX_DENSITY_BINS).contains(&self.bins) {
            return Err(Error::invalid(
                "outputs.density.bins",
                self.bins,
                format!("1 ..= {MAX_DENSITY_BINS}"),
            ));
        }
        let r = [self.signal, self.interference, self.sir];
        for ((name, unit), [lo, hi]) in DENSITY_QUANTITIES.iter().zip(r) {
            if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo) {
                return Err(Error::invalid(
                    format!(
                        "outputs.density.{name} ([lo, hi]{})",
                        if unit.is_empty() {
                            String::new()
                        } else {
                            format!(", {unit}")
                        }
                    ),
                    format!("[{lo}, {hi}]"),
                    "0 < lo < hi, both finite",
                ));
            }
        }
        Ok(r.map(|[lo, hi]| (lo, hi, self.bins)))
    }

    /// Each quantity's bin edges (bins + 1, log-spaced), exactly the engine's
    /// (`Histogram::log_spaced`), so analysis and simulation share abscissae bit for bit.
    ///
    /// # Errors
    /// As [`Self::bins`]; the engine refusing the bins.
    pub fn edges(&self) -> Result<[Vec<f64>; 3]> {
        let b = self.bins()?;
        let e = |(lo, hi, n): (f64, f64, usize)| -> Result<Vec<f64>> {
            Ok(uavcomp::montecarlo::Histogram::log_spaced(lo, hi, n)?
                .edges()
                .to_vec())
        };
        Ok([e(b[0])?, e(b[1])?, e(b[2])?])
    }
}

fn yes() -> bool {
    true
}

#[allow(clippy::trivially_copy_pass_by_ref)] // serde's skip_serializing_if passes a reference
fn is_true(b: &bool) -> bool {
    *b
}

impl Default for Outputs {
    fn default() -> Self {
        Self {
            analysis: None,
            simulation: true,
            rate: true,
            plots: true,
            density: None,
        }
    }
}

impl StudyFile {
    /// Parses a study file's text. A file without any key (empty, or comments only) is refused:
    /// it would run the paper's default scenario with 200 000 drops, which nobody writes a
    /// file for.
    ///
    /// # Errors
    /// [`Error::Parse`] naming `origin` for malformed TOML, unknown keys and wrong types;
    /// [`Error::Invalid`] for an empty study.
    pub fn parse(text: &str, origin: &Path) -> Result<Self> {
        let parse = |message: String| Error::Parse {
            path: origin.into(),
            message,
        };
        let table: toml::Table = toml::from_str(text).map_err(|e| parse(e.to_string()))?;
        if table.is_empty() {
            return Err(Error::invalid(
                format!("study file {}", origin.display()),
                "empty (no key at all)",
                "a study: [fixed] keys, [[axis]] tables and/or [outputs] (see docs/studies.md)",
            ));
        }
        toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| parse(e.to_string()))
    }

    /// The canonical text of the study (what its id hashes): the TOML that `toml` writes for
    /// the parsed value. Comments, blank lines, key order and the spelling of numbers (`2.50`,
    /// `25e-1`) never reach it; [`super::Study::new`] also writes each axis value as its key's
    /// type (an α of `3` is `3.0`) and each key by its current name (`variant` is `analysis`).
    ///
    /// # Errors
    /// A value TOML cannot write (cannot happen for a parsed file).
    pub fn canonical(&self) -> Result<String> {
        toml::to_string(self).map_err(|e| Error::Parse {
            path: "study".into(),
            message: e.to_string(),
        })
    }

    /// What differs between `self` (the study `mine` names) and `other` (named `theirs`): up to
    /// [`MAX_DIFFERENCES`] lines `key: value here, value there` (`absent` for a missing key).
    pub fn differences(&self, other: &Self, mine: &str, theirs: &str) -> Vec<String> {
        let (Ok(a), Ok(b)) = (toml::Value::try_from(self), toml::Value::try_from(other)) else {
            return vec!["the studies cannot be compared (not serialisable)".into()];
        };
        let mut out = Vec::new();
        diff(&a, &b, "", &mut out);
        let more = out.len().saturating_sub(MAX_DIFFERENCES);
        out.truncate(MAX_DIFFERENCES);
        let mut out: Vec<String> = out
            .into_iter()
            .map(|(k, x, y)| format!("{k}: {x} in {mine}, {y} in {theirs}"))
            .collect();
        if more > 0 {
            out.push(format!("… and {more} more"));
        }
        out
    }
}

/// How many differences [`StudyFile::differences`] spells out.
pub const MAX_DIFFERENCES: usize = 5;

/// Collects (key path, value in a, value in b) where `a` and `b` differ.
fn diff(a: &toml::Value, b: &toml::Value, at: &str, out: &mut Vec<(String, String, String)>) {
    let key = |k: &str| {
        if at.is_empty() {
            k.to_string()
        } else {
            format!("{at}.{k}")
        }
    };
    let show = |v: Option<&toml::Value>| v.map_or_else(|| "absent".to_string(), show_value);
    match (a, b) {
        (toml::Value::Table(x), toml::Value::Table(y)) => {
            let keys: std::collections::BTreeSet<&String> = x.keys().chain(y.keys()).collect();
            for k in keys {
                match (x.get(k), y.get(k)) {
                    (Some(p), Some(q)) => diff(p, q, &key(k), out),
                    (p, q) => out.push((key(k), show(p), show(q))),
                }
            }
        }
        (toml::Value::Array(x), toml::Value::Array(y))
            if x.len() == y.len() && x.iter().all(toml::Value::is_table) =>
        {
            // The axes: compared one by one (axis 1, axis 2, …).
            for (i, (p, q)) in x.iter().zip(y).enumerate() {
                diff(p, q, &format!("{at}[{}]", i + 1), out);
            }
        }
        _ if a != b => out.push((at.to_string(), show_value(a), show_value(b))),
        _ => {}
    }
}

/// A value as TOML writes it inline.
fn show_value(v: &toml::Value) -> String {
    match v {
        toml::Value::Array(a) if a.iter().all(toml::Value::is_table) => {
            format!("{} tables", a.len())
        }
        other => other.to_string(),
    }
}
