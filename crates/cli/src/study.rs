//! Studies: fixed parameters plus swept axes → points; each point's work split into units (the
//! engine's chunks, or one unit for an analysis-only point); shard i/K computes a contiguous
//! K-th of all units and writes one part file per (point, unit range); `merge` folds the parts
//! in chunk order, so every K, every shard layout and every merge order give the same bytes.

use crate::engine::{Run, fold, n_chunks, run_chunks};
use crate::error::finite;
use crate::progress::Progress;
use crate::scenario::{Params, Scenario, ScenarioArgs, parse_variant};
use crate::{Error, Result, fnv1a64, write_atomic};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use uavcomp::montecarlo::CHUNK;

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
    /// k, drops, seed, thresholds_db, variant, channel), or `channel.<key>` for one key of the
    /// `[channel]` table (e.g. `channel.environment`, `channel.tx_power_dbm`).
    pub name: String,
    /// The values, in order.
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

/// `steps` values from `from` to `to` inclusive, evenly spaced (geometrically if `log`).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct AxisRange {
    /// First value.
    pub from: f64,
    /// Last value.
    pub to: f64,
    /// Number of values (1 ..= 10 000).
    pub steps: usize,
    /// Geometric spacing (from, to > 0).
    #[serde(default)]
    pub log: bool,
}

/// The outputs wanted.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Outputs {
    /// Analysis variants (columns `analysis_<name>`); default: the scenario's `variant` or
    /// `best`; `[]` for none. Points whose scheme has no analysis leave these cells empty.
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

/// Scheme groups (`common_drops` on the scheme / k axes): each group's first point (its common
/// axes at their first values) simulates every member's scheme on one set of drops; the others
/// simulate nothing themselves.
fn group_schemes(
    file: &StudyFile,
    values: &[Vec<toml::Value>],
    points: &mut [Point],
) -> Result<()> {
    for a in &file.axes {
        if a.common_drops && !COMMON_DROPS_AXES.contains(&a.name.as_str()) {
            return Err(Error::invalid(
                format!("axis {}: common_drops", a.name),
                true,
                format!(
                    "only on the axes {} (they change the CoMP scheme, not the drops)",
                    COMMON_DROPS_AXES.join(", ")
                ),
            ));
        }
    }
    if !file.outputs.simulation || !file.axes.iter().any(|a| a.common_drops) {
        return Ok(());
    }
    // The leader of point p: its coordinates with every common axis at 0.
    let leader = |p: usize| {
        let mut rest = p;
        let mut stride = 1;
        let mut out = 0;
        for (a, vals) in file.axes.iter().zip(values).rev() {
            let c = rest % vals.len();
            rest /= vals.len();
            if !a.common_drops {
                out += c * stride;
            }
            stride *= vals.len();
        }
        out
    };
    let mut members: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for p in 0..points.len() {
        members.entry(leader(p)).or_default().push(p);
    }
    for (l, ms) in members {
        // Each member's scheme on its own network (they differ at most in k).
        let members: Vec<_> = ms
            .iter()
            .map(|&m| {
                let sc = &points[m].scenario;
                (sc.network().clone(), sc.scheme())
            })
            .collect();
        let base = points[l].scenario.run_config();
        let mut cfg = uavcomp::montecarlo::RunConfig::common_drops(
            members,
            base.thresholds_db().to_vec(),
            base.drops(),
            base.seed(),
        )
        .map_err(|e| Error::Parts(format!("scheme group of point {l}: {e}")))?;
        if let Some(h) = base.histograms() {
            cfg = cfg.with_histograms(h)?;
        }
        for (j, &m) in ms.iter().enumerate() {
            points[m].simulated_by = (l, j);
            points[m].sim = None;
        }
        points[l].sim = Some(cfg);
    }
    Ok(())
}

/// Geometric bin centres √(e_i e_{i+1}) of `edges` (as the engine's `Histogram::density`).
fn centres(edges: &[f64]) -> Vec<f64> {
    edges.windows(2).map(|w| (w[0] * w[1]).sqrt()).collect()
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

/// One point of a study: its scenario, the axis values that made it, its units of work.
#[derive(Clone, Debug)]
pub struct Point {
    /// The validated scenario.
    pub scenario: Scenario,
    /// (analysis column name, resolved variant) pairs; empty for schemes without analysis.
    pub variants: Vec<(String, uavcomp::stochgeo::Analysis)>,
    /// Units of work: the engine's chunks, or 1 for a point that simulates nothing itself
    /// (analysis only, or a scheme group's member: its group's first point simulates it).
    pub units: u64,
    /// Where this point's simulation comes from: (the point whose chunks simulate it, the index
    /// of its scheme in that point's engine configuration); (itself, 0) outside a scheme group.
    pub simulated_by: (usize, usize),
    /// The engine configuration this point's chunks run: its own scenario's, or its scheme
    /// group's (every member's scheme, on common drops); `None` if its units simulate nothing.
    sim: Option<uavcomp::montecarlo::RunConfig>,
}

/// A validated study: every point resolved before any work starts.
#[derive(Clone, Debug)]
pub struct Study {
    file: StudyFile,
    file_hash: String,
    id: String,
    points: Vec<Point>,
    analysis_names: Vec<String>,
    /// Each axis' values, in the file's order.
    values: Vec<Vec<toml::Value>>,
}

/// Shard `index` of `count` (0-based): `--shard i/K`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// 0 ..= count − 1.
    pub index: u64,
    /// K ≥ 1.
    pub count: u64,
}

impl std::str::FromStr for Shard {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        let bad = || {
            Error::invalid(
                "shard (--shard)",
                format!("'{s}'"),
                format!("i/K with integers 0 <= i < K <= {MAX_SHARDS}"),
            )
        };
        let (i, k) = s.split_once('/').ok_or_else(bad)?;
        let index: u64 = i.trim().parse().map_err(|_| bad())?;
        let count: u64 = k.trim().parse().map_err(|_| bad())?;
        if count == 0 || count > MAX_SHARDS || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Shard {
    /// The whole study as one shard.
    pub const ALL: Self = Self { index: 0, count: 1 };
}

/// What a shard computes for one point: units `first..end` of point `point`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Task {
    /// Point index.
    pub point: usize,
    /// First unit.
    pub first: u64,
    /// One past the last unit.
    pub end: u64,
}

impl Task {
    /// The part file's name.
    pub fn file_name(&self) -> String {
        format!(
            "p{:06}-u{:012}-{:012}.toml",
            self.point, self.first, self.end
        )
    }
}

/// The analysis of one point by one variant.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct AnalysisResult {
    /// The column name (as in the study's `outputs.analysis`).
    pub name: String,
    /// The resolved route.
    pub variant: String,
    /// Coverage per threshold.
    pub coverage: Vec<f64>,
    /// Ergodic rate (nats), where defined and wanted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_nats: Option<f64>,
    /// Densities at the bin centres of `outputs.density`, per quantity (signal in 1/W,
    /// interference in 1/W, SIR dimensionless); empty when not wanted or the route has none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub density: Vec<Vec<f64>>,
    /// Why `density` is empty although densities were wanted (the route has no density, e.g.
    /// the exact route).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density_note: Option<String>,
    /// Why this variant has no result at this point (its coverage, rate and density cells are
    /// empty): the route failed here. The rest of the study is computed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<AnalysisFailure>,
}

/// A variant's failure at one point, typed (`kind`) and explained (`message`, naming the point).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, Eq)]
pub struct AnalysisFailure {
    /// What failed: `unsupported` (the route refuses these parameters), `budget` (an evaluation
    /// budget used up), `quadrature`, `divergent`, `invalid-gamma-fit`, `invalid-parameter`,
    /// `non-finite` (a result that is not a finite number), or `model` (another model error).
    pub kind: String,
    /// The error's message, prefixed by the point and its axis values.
    pub message: String,
}

/// The `kind` of an analysis failure: the error's variant.
fn failure_kind(e: &Error) -> &'static str {
    use uavcomp::stochgeo::Error as M;
    let model = match e {
        Error::Analysis { source, .. } | Error::Model(source) => source,
        Error::NonFinite { .. } => return "non-finite",
        _ => return "other",
    };
    match model {
        M::Unsupported { .. } => "unsupported",
        M::Budget { .. } => "budget",
        M::Quadrature { .. } => "quadrature",
        M::Divergent { .. } => "divergent",
        M::InvalidGammaFit { .. } => "invalid-gamma-fit",
        M::InvalidParameter { .. } => "invalid-parameter",
        #[allow(unreachable_patterns)] // the model's enum may grow
        _ => "model",
    }
}

/// One entry of `meta.json`'s `analysis_errors`: a variant that failed at one point (its cells
/// are empty; the rest of the study was computed).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, Eq)]
pub struct RecordedError {
    /// The point's index (the CSVs' `point` column).
    pub point: usize,
    /// The analysis column name (`outputs.analysis`).
    pub analysis: String,
    /// The route it resolved to.
    pub variant: String,
    /// The failure's kind (see [`AnalysisFailure::kind`]).
    pub kind: String,
    /// The message, naming the point and its axis values.
    pub message: String,
}

/// The analysis errors a merged study folder recorded (`out/meta.json`'s `analysis_errors`;
/// empty when there are none).
///
/// # Errors
/// `meta.json` missing, unreadable or malformed.
pub fn recorded_errors(out: &Path) -> Result<Vec<RecordedError>> {
    let path = out.join("meta.json");
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    let parse = |message: String| Error::Parse {
        path: path.clone(),
        message,
    };
    let meta: serde_json::Value = serde_json::from_str(&text).map_err(|e| parse(e.to_string()))?;
    match meta.get("analysis_errors") {
        None => Ok(Vec::new()),
        Some(v) => {
            serde_json::from_value(v.clone()).map_err(|e| parse(format!("analysis_errors: {e}")))
        }
    }
}

/// How many recorded errors [`errors_summary`] spells out; the rest are counted.
pub const ERRORS_SHOWN: usize = 5;

/// A summary of recorded analysis errors for a person (the `uavcomp study` binary prints it on
/// stderr at the end): the count, then the first [`ERRORS_SHOWN`] with their point's parameters
/// (the resolved scenario, not only its swept values) and message; `None` when there are none.
pub fn errors_summary(study: &Study, errors: &[RecordedError]) -> Option<String> {
    if errors.is_empty() {
        return None;
    }
    let points: std::collections::BTreeSet<usize> = errors.iter().map(|e| e.point).collect();
    let mut s = format!(
        "{} analysis error{} recorded at {} point{} (their cells are empty; meta.json's analysis_errors lists them all):",
        errors.len(),
        if errors.len() == 1 { "" } else { "s" },
        points.len(),
        if points.len() == 1 { "" } else { "s" },
    );
    for e in errors.iter().take(ERRORS_SHOWN) {
        let params = study
            .points
            .get(e.point)
            .map_or_else(|| "unknown point".into(), |p| p.scenario.context());
        let _ = write!(
            s,
            "\n  point {} ({params}): analysis {} ({}), {}: {}",
            e.point, e.analysis, e.variant, e.kind, e.message
        );
    }
    if errors.len() > ERRORS_SHOWN {
        let _ = write!(s, "\n  … and {} more", errors.len() - ERRORS_SHOWN);
    }
    Some(s)
}

/// A partial result: units `first..end` of one point, self-describing (it carries the study).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Part {
    /// The study's identity (FNV-1a of its canonical form).
    pub study_id: String,
    /// FNV-1a of the study file's bytes.
    pub study_file_hash: String,
    /// The study itself, so that `merge` needs nothing else.
    pub study: StudyFile,
    /// Point index.
    pub point: usize,
    /// First unit.
    pub first: u64,
    /// One past the last unit.
    pub end: u64,
    /// The analysis (in the part holding unit 0).
    #[serde(default)]
    pub analysis: Vec<AnalysisResult>,
    /// The simulation runs of this part's chunks.
    #[serde(default)]
    pub runs: Vec<Run>,
}

/// Sets an axis value in one point's scenario table: `name` is a key of [`ScenarioArgs`], or
/// `channel.<key>` for one key of its `[channel]` table (the other keys as `[fixed.channel]`
/// sets them). Unknown keys are refused when the table is parsed, naming the key.
fn set_axis_value(t: &mut toml::Table, name: &str, v: toml::Value) -> Result<()> {
    let Some((table, key)) = name.split_once('.') else {
        t.insert(name.into(), v);
        return Ok(());
    };
    if table != "channel" || key.is_empty() || key.contains('.') {
        return Err(Error::invalid(
            "axis name",
            name,
            "a key of the scenario, or channel.<key> for a key of the [channel] table",
        ));
    }
    match t
        .entry("channel")
        .or_insert_with(|| toml::Value::Table(toml::Table::new()))
    {
        toml::Value::Table(ch) => {
            ch.insert(key.into(), v);
            Ok(())
        }
        other => Err(Error::invalid(
            "channel",
            other.to_string(),
            "a table (the [fixed.channel] keys)",
        )),
    }
}

fn axis_values(a: &Axis) -> Result<Vec<toml::Value>> {
    let name = format!("axis {}", a.name);
    match (&a.values, &a.range) {
        (Some(v), None) => {
            if v.is_empty() || v.len() > MAX_STEPS {
                return Err(Error::invalid(
                    format!("{name}: number of values"),
                    v.len(),
                    format!("1 ..= {MAX_STEPS}"),
                ));
            }
            Ok(v.clone())
        }
        (None, Some(r)) => {
            if !(1..=MAX_STEPS).contains(&r.steps) {
                return Err(Error::invalid(
                    format!("{name}: steps"),
                    r.steps,
                    format!("1 ..= {MAX_STEPS}"),
                ));
            }
            for (what, x) in [("from", r.from), ("to", r.to)] {
                if !x.is_finite() || (r.log && x <= 0.0) {
                    return Err(Error::invalid(
                        format!("{name}: {what}"),
                        x,
                        if r.log {
                            "> 0 and finite (log = true)"
                        } else {
                            "finite"
                        },
                    ));
                }
            }
            let f = |i: usize| {
                if r.steps == 1 {
                    return r.from;
                }
                // The end points exactly as written; interior points evenly spaced.
                let t = i as f64 / (r.steps - 1) as f64;
                if i == 0 {
                    r.from
                } else if i + 1 == r.steps {
                    r.to
                } else if r.log {
                    (r.from.ln() + (r.to.ln() - r.from.ln()) * t).exp()
                } else {
                    r.from + (r.to - r.from) * t
                }
            };
            Ok((0..r.steps).map(|i| toml::Value::Float(f(i))).collect())
        }
        _ => Err(Error::invalid(
            name,
            "both or neither of values and range",
            "exactly one of `values = [...]` or `range = { from, to, steps, log }`",
        )),
    }
}

impl Study {
    /// Parses and validates a study file: every point is resolved, nothing computed.
    ///
    /// # Errors
    /// Unreadable or malformed file; any invalid point (named by its axis values).
    pub fn from_file(path: &Path) -> Result<Self> {
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        let text = String::from_utf8(bytes.clone()).map_err(|e| Error::Parse {
            path: path.into(),
            message: e.to_string(),
        })?;
        let file: StudyFile = toml::from_str(&text).map_err(|e| Error::Parse {
            path: path.into(),
            message: e.to_string(),
        })?;
        Self::new(file, &fnv1a64(&bytes), path)
    }

    /// Validates `file` (whose bytes hash to `file_hash`).
    ///
    /// # Errors
    /// As [`Self::from_file`].
    pub fn new(file: StudyFile, file_hash: &str, origin: &Path) -> Result<Self> {
        let canonical = toml::to_string(&file).map_err(|e| Error::Parse {
            path: origin.into(),
            message: e.to_string(),
        })?;
        let values: Vec<Vec<toml::Value>> =
            file.axes.iter().map(axis_values).collect::<Result<_>>()?;
        // A whole-table `channel` axis would replace (or be merged into, by the axes' order)
        // the tables that `channel.<key>` axes set: refused rather than either.
        if file.axes.iter().any(|a| a.name == "channel")
            && let Some(a) = file.axes.iter().find(|a| a.name.starts_with("channel."))
        {
            return Err(Error::invalid(
                "axis name",
                &a.name,
                "not together with an axis named channel (sweep the whole [channel] table or single keys of it)",
            ));
        }
        let mut n: usize = 1;
        for v in &values {
            n = n
                .checked_mul(v.len())
                .filter(|&n| n <= MAX_POINTS)
                .ok_or_else(|| {
                    Error::invalid("number of points", "more", format!("<= {MAX_POINTS}"))
                })?;
        }
        let analysis_names = match &file.outputs.analysis {
            Some(v) => v.clone(),
            None => vec![file.fixed.variant.clone().unwrap_or_else(|| "best".into())],
        };
        if !file.outputs.simulation && analysis_names.is_empty() {
            return Err(Error::invalid(
                "outputs",
                "simulation = false and analysis = []",
                "at least one of simulation and analysis",
            ));
        }
        let hist = file
            .outputs
            .density
            .as_ref()
            .map(DensityOutput::bins)
            .transpose()?;
        let base = file.fixed.to_table()?;
        let mut points = Vec::with_capacity(n);
        for p in 0..n {
            let mut t = base.clone();
            let mut rest = p;
            let mut label = String::new();
            for (axis, vals) in file.axes.iter().zip(&values).rev() {
                let v = &vals[rest % vals.len()];
                rest /= vals.len();
                set_axis_value(&mut t, &axis.name, v.clone())?;
                let _ = write!(label, " {}={v}", axis.name);
            }
            let args = ScenarioArgs::from_table(t, origin)?;
            let at = |e: Error| Error::Parts(format!("point {p} ({}): {e}", label.trim()));
            let mut scenario = args.resolve().map_err(at)?;
            if let (Some(h), true) = (hist, file.outputs.simulation) {
                scenario = scenario.with_histograms(h).map_err(at)?;
            }
            let variants = if scenario.has_analysis() {
                analysis_names
                    .iter()
                    .map(|a| Ok((a.clone(), parse_variant(a, scenario.network())?)))
                    .collect::<Result<Vec<_>>>()
                    .map_err(at)?
            } else {
                Vec::new()
            };
            if !file.outputs.simulation && variants.is_empty() {
                return Err(at(Error::invalid(
                    "outputs",
                    format!(
                        "simulation = false with scheme {}",
                        scenario.params().scheme
                    ),
                    "simulation for schemes without analysis",
                )));
            }
            points.push(Point {
                sim: file
                    .outputs
                    .simulation
                    .then(|| scenario.run_config().clone()),
                scenario,
                variants,
                units: 0,
                simulated_by: (p, 0),
            });
        }
        group_schemes(&file, &values, &mut points)?;
        for p in &mut points {
            p.units = p.sim.as_ref().map_or(1, n_chunks);
        }
        Ok(Self {
            id: fnv1a64(canonical.as_bytes()),
            file_hash: file_hash.into(),
            file,
            points,
            analysis_names,
            values,
        })
    }

    /// The study file as parsed.
    pub fn file(&self) -> &StudyFile {
        &self.file
    }

    /// The analysis column names (`analysis_<name>_…`).
    pub fn analysis_names(&self) -> &[String] {
        &self.analysis_names
    }

    /// The swept axes: (name, values in order), the first varying slowest.
    pub fn axis_values(&self) -> Vec<(&str, &[toml::Value])> {
        self.file
            .axes
            .iter()
            .zip(&self.values)
            .map(|(a, v)| (a.name.as_str(), v.as_slice()))
            .collect()
    }

    /// The index into each axis' values of point `p` (the inverse of the product order).
    pub fn coordinates(&self, p: usize) -> Vec<usize> {
        let mut rest = p;
        let mut out = vec![0; self.values.len()];
        for (i, vals) in self.values.iter().enumerate().rev() {
            out[i] = rest % vals.len();
            rest /= vals.len();
        }
        out
    }

    /// The points, the first axis varying slowest.
    pub fn points(&self) -> &[Point] {
        &self.points
    }

    /// The study's identity (FNV-1a of its canonical TOML).
    pub fn id(&self) -> &str {
        &self.id
    }

    /// Total units of work.
    pub fn total_units(&self) -> u64 {
        self.points.iter().map(|p| p.units).sum()
    }

    /// The tasks of `shard`: a contiguous block of the units, all points in order, cut at point
    /// boundaries into one task per point touched.
    pub fn tasks(&self, shard: Shard) -> Vec<Task> {
        let total = u128::from(self.total_units());
        let cut = |i: u64| (total * u128::from(i) / u128::from(shard.count)) as u64;
        let (lo, hi) = (cut(shard.index), cut(shard.index + 1));
        let mut out = Vec::new();
        let mut offset = 0u64;
        for (point, p) in self.points.iter().enumerate() {
            let (a, b) = (lo.max(offset), hi.min(offset + p.units));
            if a < b {
                out.push(Task {
                    point,
                    first: a - offset,
                    end: b - offset,
                });
            }
            offset += p.units;
        }
        out
    }

    /// Computes one task (analysis if it holds unit 0, simulation of its chunks).
    ///
    /// # Errors
    /// Analysis or engine failures, non-finite analysis values.
    pub fn compute(&self, t: Task, progress: &(dyn Fn(u64) + Sync)) -> Result<Part> {
        let p = &self.points[t.point];
        let mut analysis = Vec::new();
        if t.first == 0 {
            let at = |e: Error| {
                let coords = self.coordinates(t.point);
                let at: Vec<String> = self
                    .axis_values()
                    .iter()
                    .zip(&coords)
                    .map(|((name, vals), &i)| format!("{name}={}", vals[i]))
                    .collect();
                Error::Parts(format!("point {} ({}): {e}", t.point, at.join(" ")))
            };
            let edges = self
                .file
                .outputs
                .density
                .as_ref()
                .map(DensityOutput::edges)
                .transpose()?;
            for (name, v) in &p.variants {
                let result = p.scenario.analyse(*v).and_then(|(coverage, rate)| {
                    let (density, density_note) = match &edges {
                        Some(edges) => analysis_density(&p.scenario, *v, edges)?,
                        None => (Vec::new(), None),
                    };
                    Ok((coverage, rate, density, density_note))
                });
                let mut r = AnalysisResult {
                    name: name.clone(),
                    variant: v.name(),
                    coverage: Vec::new(),
                    rate_nats: None,
                    density: Vec::new(),
                    density_note: None,
                    error: None,
                };
                match result {
                    Ok((coverage, rate, density, density_note)) => {
                        r.coverage = coverage;
                        r.rate_nats = rate.filter(|_| self.file.outputs.rate);
                        r.density = density;
                        r.density_note = density_note;
                    }
                    // The route failed at this point: recorded (typed, with the point), its
                    // cells left empty; the other points and variants are still computed.
                    Err(e @ (Error::Analysis { .. } | Error::NonFinite { .. })) => {
                        r.error = Some(AnalysisFailure {
                            kind: failure_kind(&e).into(),
                            message: at(e).to_string(),
                        });
                    }
                    Err(e) => return Err(at(e)),
                }
                analysis.push(r);
            }
        }
        let runs = if let Some(cfg) = &p.sim {
            vec![run_chunks(cfg, t.first..t.end, progress)?]
        } else {
            progress(1);
            Vec::new()
        };
        Ok(Part {
            study_id: self.id.clone(),
            study_file_hash: self.file_hash.clone(),
            study: self.file.clone(),
            point: t.point,
            first: t.first,
            end: t.end,
            analysis,
            runs,
        })
    }
}

/// The densities of S, I and the SIR by `variant` at the geometric centres of `edges`, each
/// checked finite; (empty, the reason) if the route has no density (the exact route), any other
/// failure an error.
fn analysis_density(
    sc: &Scenario,
    variant: uavcomp::stochgeo::Analysis,
    edges: &[Vec<f64>; 3],
) -> Result<(Vec<Vec<f64>>, Option<String>)> {
    use uavcomp::stochgeo::{Error as ModelError, Quantity};
    let wrap = |source| Error::Analysis {
        variant: variant.name(),
        source,
    };
    let ev = sc.network().evaluator(variant).map_err(wrap)?;
    let ctx = sc.context();
    let mut out = Vec::with_capacity(3);
    let qs = [Quantity::Signal, Quantity::Interference, Quantity::Sir];
    for ((q, e), (name, _)) in qs.into_iter().zip(edges).zip(DENSITY_QUANTITIES) {
        match ev.density(q, &centres(e)) {
            Ok(d) => {
                for (x, f) in centres(e).iter().zip(&d) {
                    finite(
                        &format!("analysis {} density of {name} at {x}", variant.name()),
                        *f,
                        &ctx,
                    )?;
                }
                out.push(d);
            }
            Err(err @ ModelError::Unsupported { .. }) => {
                return Ok((Vec::new(), Some(err.to_string())));
            }
            Err(err) => return Err(wrap(err)),
        }
    }
    Ok((out, None))
}

/// Reads a part file.
///
/// # Errors
/// Unreadable or malformed.
pub fn read_part(path: &Path) -> Result<Part> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    toml::from_str(&text).map_err(|e| Error::Parse {
        path: path.into(),
        message: e.to_string(),
    })
}

fn write_part(path: &Path, part: &Part) -> Result<()> {
    let text = toml::to_string(part).map_err(|e| Error::Parse {
        path: path.into(),
        message: e.to_string(),
    })?;
    write_atomic(path, text.as_bytes())
}

/// The part files of a folder (`*.toml`, sorted), temporary files ignored.
///
/// # Errors
/// The folder cannot be read.
pub fn part_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut v = Vec::new();
    if !dir.exists() {
        return Ok(v);
    }
    for e in std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))? {
        let p = e.map_err(|e| Error::io(dir, e))?.path();
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let toml = p.extension().is_some_and(|e| e == "toml");
        if name.starts_with('p') && toml {
            v.push(p);
        }
    }
    v.sort();
    Ok(v)
}

/// Options of a study run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Output folder (owned by this study: parts in `parts/`, final files at the top).
    pub out: PathBuf,
    /// Which shard ([`Shard::ALL`] = the whole study, then merged).
    pub shard: Shard,
    /// Threads of the rayon pool.
    pub threads: usize,
    /// No progress output.
    pub quiet: bool,
}

/// Checks that `dir` holds nothing of another study.
fn check_owner(study: &Study, out: &Path) -> Result<()> {
    let meta = out.join("meta.json");
    if meta.exists() {
        let text = std::fs::read_to_string(&meta).map_err(|e| Error::io(&meta, e))?;
        let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| Error::Parse {
            path: meta.clone(),
            message: e.to_string(),
        })?;
        if v.get("study_id").and_then(serde_json::Value::as_str) != Some(study.id()) {
            return Err(Error::Parts(format!(
                "{} holds the results of another study; use a new --out folder",
                out.display()
            )));
        }
    }
    if let Some(first) = part_files(&out.join("parts"))?.first() {
        let part = read_part(first)?;
        if part.study_id != study.id() {
            return Err(Error::Parts(format!(
                "{} belongs to study {}, not {} (this study); use a new --out folder",
                first.display(),
                part.study_id,
                study.id()
            )));
        }
    }
    Ok(())
}

/// Runs `opts.shard` of `study`: computes every task whose part file is missing (resume), then,
/// for the whole study, merges into the final files.
///
/// # Errors
/// Another study's folder; computation or I/O failures.
pub fn run_study(study: &Study, opts: &RunOptions) -> Result<()> {
    check_owner(study, &opts.out)?;
    let pool = crate::pool(opts.threads)?;
    let parts = opts.out.join("parts");
    let todo: Vec<Task> = study
        .tasks(opts.shard)
        .into_iter()
        .filter(|t| read_part(&parts.join(t.file_name())).is_err())
        .collect();
    let units: u64 = todo.iter().map(|t| t.end - t.first).sum();
    let progress = Progress::new(&format!("shard {}", opts.shard), units, opts.quiet);
    for t in todo {
        let part = pool.install(|| study.compute(t, &|n| progress.add(n)))?;
        write_part(&parts.join(t.file_name()), &part)?;
    }
    progress.finish();
    if opts.shard == Shard::ALL {
        merge(&part_files(&parts)?, &opts.out)?;
    }
    Ok(())
}

/// The shards of `count` whose parts are not all present in `out/parts`.
pub fn missing_shards(study: &Study, out: &Path, count: u64) -> Vec<u64> {
    let parts = out.join("parts");
    (0..count)
        .filter(|&i| {
            study
                .tasks(Shard { index: i, count })
                .iter()
                .any(|t| read_part(&parts.join(t.file_name())).is_err())
        })
        .collect()
}

/// Merges part files (any order, any shard layout) into `out`'s `coverage.csv`, `rate.csv`
/// (if wanted) and `meta.json`, written atomically, then the default plots (`coverage.png|svg`,
/// `rate.png|svg`, unless `outputs.plots = false`). Returns the study the parts belong to (the
/// `uavcomp merge` binary uses it to print the recorded analysis errors, as `uavcomp study`
/// does).
///
/// # Errors
/// Parts of different studies, gaps, overlaps; I/O.
pub fn merge(files: &[PathBuf], out: &Path) -> Result<Study> {
    let (study, results) = merged(files)?;
    write_outputs(&study, &results, out)?;
    if study.file.outputs.plots {
        // Drawn from the CSVs just written, so a plot shows exactly what the files hold.
        crate::plot::default_plots(out, &study)?;
    }
    Ok(study)
}

/// The study folder `out`'s results, in point order: every part of `out/parts` folded as
/// [`merge`] folds them (so the estimates are the bits behind its CSVs). For programs that use
/// the estimates themselves (`cargo xtask repro`'s figures).
///
/// # Errors
/// As [`merge`]: missing units, parts of another study.
pub fn results(out: &Path) -> Result<(Study, Vec<PointResult>)> {
    merged(&part_files(&out.join("parts"))?)
}

/// Runs a study given as a value (not a file) in its own folder `root/<name>-<study id>`
/// (so a changed study never meets another's parts), written there as `study.toml`, resuming
/// from the parts there, merges it
/// into that folder's files and returns the folder and its results ([`results`]). Its
/// `study_file_fnv1a64` is that of its canonical TOML (what `toml::to_string` writes). This is
/// how `cargo xtask repro` runs its figures' simulations.
///
/// # Errors
/// As [`Study::new`], [`run_study`] and [`results`].
pub fn run_in(
    file: StudyFile,
    root: &Path,
    name: &str,
    threads: usize,
) -> Result<(PathBuf, Vec<PointResult>)> {
    let text = toml::to_string(&file).map_err(|e| Error::Parse {
        path: root.into(),
        message: e.to_string(),
    })?;
    let study = Study::new(file, &fnv1a64(text.as_bytes()), root)?;
    let out = root.join(format!("{name}-{}", study.id()));
    // The study as a file beside its parts: `uavcomp study out/study.toml --out out --shard i/K`
    // (or `--slurm`) computes its shards elsewhere, with the same identity (same bytes).
    check_owner(&study, &out)?;
    write_atomic(&out.join("study.toml"), text.as_bytes())?;
    run_study(
        &study,
        &RunOptions {
            out: out.clone(),
            shard: Shard::ALL,
            threads,
            quiet: true,
        },
    )?;
    let (_, results) = results(&out)?;
    Ok((out, results))
}

fn merged(files: &[PathBuf]) -> Result<(Study, Vec<PointResult>)> {
    let Some(first) = files.first() else {
        return Err(Error::Parts("merge: no part files given".into()));
    };
    let mut parts = Vec::with_capacity(files.len());
    for f in files {
        parts.push((f.clone(), read_part(f)?));
    }
    let head = &parts[0].1;
    let study = Study::new(head.study.clone(), &head.study_file_hash, first)?;
    if study.id() != head.study_id {
        return Err(Error::Parts(format!(
            "{}: study id {} does not match its study ({})",
            first.display(),
            head.study_id,
            study.id()
        )));
    }
    let mut by_point: BTreeMap<usize, Vec<&Part>> = BTreeMap::new();
    for (f, p) in &parts {
        if p.study_id != study.id() || p.study_file_hash != head.study_file_hash {
            return Err(Error::Parts(format!(
                "{} belongs to study {} (file {}), {} to {} (file {})",
                f.display(),
                p.study_id,
                p.study_file_hash,
                first.display(),
                study.id(),
                head.study_file_hash
            )));
        }
        if p.point >= study.points.len() {
            return Err(Error::Parts(format!(
                "{}: no point {}",
                f.display(),
                p.point
            )));
        }
        by_point.entry(p.point).or_default().push(p);
    }
    let mut results = Vec::with_capacity(study.points.len());
    // Each simulating point's folded estimates (one per scheme of its configuration); a scheme
    // group's first point comes before its members, so they find it here.
    let mut folded: BTreeMap<usize, Vec<uavcomp::montecarlo::Estimate>> = BTreeMap::new();
    for (i, point) in study.points.iter().enumerate() {
        let mut ps = by_point.remove(&i).unwrap_or_default();
        ps.sort_by_key(|p| (p.first, p.end));
        ps.dedup_by(|a, b| a.first == b.first && a.end == b.end && a == b);
        let mut next = 0;
        for p in &ps {
            if p.first != next {
                return Err(Error::Parts(format!(
                    "point {i}: units {}..{} missing or overlapping (parts of different shard layouts?)",
                    next.min(p.first),
                    next.max(p.first)
                )));
            }
            next = p.end;
        }
        if next != point.units {
            return Err(Error::Parts(format!(
                "point {i}: units {next}..{} missing (a shard has not finished: rerun it, or `study --slurm --resume`)",
                point.units
            )));
        }
        let analysis = ps.first().map(|p| p.analysis.clone()).unwrap_or_default();
        if let Some(cfg) = &point.sim {
            let runs: Vec<Run> = ps.iter().flat_map(|p| p.runs.iter().cloned()).collect();
            folded.insert(i, fold(cfg, &runs)?);
        }
        let est = if study.file.outputs.simulation {
            let (l, j) = point.simulated_by;
            Some(
                folded
                    .get(&l)
                    .and_then(|e| e.get(j))
                    .cloned()
                    .ok_or_else(|| {
                        Error::Parts(format!("point {i}: no simulation from point {l}"))
                    })?,
            )
        } else {
            None
        };
        results.push((analysis, est));
    }
    Ok((study, results))
}

/// One point's results: its analyses and its merged simulation (if the study simulates).
pub type PointResult = (Vec<AnalysisResult>, Option<uavcomp::montecarlo::Estimate>);

fn fmt(x: f64) -> String {
    format!("{x}")
}

fn param_cells(p: &Params) -> Vec<String> {
    vec![
        fmt(p.alpha),
        fmt(p.lambda_per_km2),
        fmt(p.m),
        fmt(p.omega),
        fmt(p.hmin_m),
        fmt(p.hmax_m),
        fmt(p.radius_m),
        p.scheme.clone(),
        p.k.to_string(),
        p.drops.to_string(),
        p.seed.to_string(),
        p.channel.clone(),
    ]
}

const PARAM_COLUMNS: [&str; 12] = [
    "alpha",
    "lambda_per_km2",
    "m",
    "omega",
    "hmin_m",
    "hmax_m",
    "radius_m",
    "scheme",
    "k",
    "drops",
    "seed",
    "channel",
];

fn csv_bytes(rows: &[Vec<String>]) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.write_record(r)
            .map_err(|e| Error::Parts(format!("csv: {e}")))?;
    }
    w.into_inner()
        .map_err(|e| Error::Parts(format!("csv: {e}")))
}

/// z of a two-sided 95 % normal interval (Φ⁻¹(0.975)), as the engine's coverage intervals.
const Z95: f64 = 1.959_963_984_540_054;

/// Half-width of the Wilson 95 % interval of a proportion `count / n` (n ≥ 1), dimensionless:
/// z √(p(1−p)/n + z²/(4n²)) / (1 + z²/n), the engine's coverage interval.
pub fn wilson_half_width(count: u64, n: u64) -> f64 {
    let nf = n as f64;
    let p = count as f64 / nf;
    let z2 = Z95 * Z95;
    Z95 * (p * (1.0 - p) / nf + z2 / (4.0 * nf * nf)).sqrt() / (1.0 + z2 / nf)
}

/// `density.csv`: one row per (point, quantity, bin); analysis densities at the bin centres,
/// the simulated histogram's count, total and density count / (total · width) with the Wilson
/// 95 % half-width of count / total divided by the width. Notes (routes without density) are
/// pushed onto `notes` for `meta.json`.
fn density_rows(
    study: &Study,
    results: &[PointResult],
    d: &DensityOutput,
    notes: &mut Vec<serde_json::Value>,
) -> Result<Vec<Vec<String>>> {
    let names = &study.analysis_names;
    let edges = d.edges()?;
    let sim = study.file.outputs.simulation;
    let mut head: Vec<String> = ["point"]
        .iter()
        .chain(PARAM_COLUMNS.iter())
        .chain(["quantity", "bin", "x_lo", "x_hi", "x"].iter())
        .map(|s| (*s).to_string())
        .collect();
    for n in names {
        head.push(format!("analysis_{n}_variant"));
        head.push(format!("analysis_{n}_density"));
    }
    if sim {
        for c in ["sim_count", "sim_total", "sim_density", "sim_density_ci95"] {
            head.push(c.into());
        }
    }
    let mut rows = vec![head];
    for (i, (point, (analysis, est))) in study.points.iter().zip(results).enumerate() {
        let sc = &point.scenario;
        let ctx = sc.context();
        for a in analysis {
            if let Some(note) = &a.density_note {
                notes.push(serde_json::json!({"point": i, "analysis": a.name, "variant": a.variant, "note": note}));
            }
        }
        let hist = match est {
            Some(e) => Some(e.histograms().ok_or_else(|| {
                Error::Parts(format!(
                    "point {i}: the merged simulation holds no histograms (parts of a study without densities?)"
                ))
            })?),
            None => None,
        };
        let mut base = vec![i.to_string()];
        base.extend(param_cells(sc.params()));
        for (qi, (qname, _)) in DENSITY_QUANTITIES.iter().enumerate() {
            let e = &edges[qi];
            let sim_d = hist.map(|h| h[qi].density());
            if let Some(h) = hist
                && h[qi].edges() != e.as_slice()
            {
                return Err(Error::Parts(format!(
                    "point {i}: the {qname} histogram's bins differ from outputs.density"
                )));
            }
            for b in 0..e.len() - 1 {
                let mut row = base.clone();
                let x = (e[b] * e[b + 1]).sqrt();
                row.extend([
                    (*qname).to_string(),
                    b.to_string(),
                    fmt(e[b]),
                    fmt(e[b + 1]),
                    fmt(x),
                ]);
                for n in names {
                    match analysis.iter().find(|a| &a.name == n) {
                        Some(a) if !a.density.is_empty() => {
                            row.push(a.variant.clone());
                            row.push(fmt(finite(
                                &format!("analysis {n} density of {qname}"),
                                a.density[qi][b],
                                &ctx,
                            )?));
                        }
                        Some(a) => row.extend([a.variant.clone(), String::new()]),
                        None => row.extend([String::new(), String::new()]),
                    }
                }
                if let (Some(h), Some(sd)) = (hist, &sim_d) {
                    let h = &h[qi];
                    let (c, n) = (h.counts()[b], h.total());
                    row.push(c.to_string());
                    row.push(n.to_string());
                    if n > 0 {
                        let w = e[b + 1] - e[b];
                        row.push(fmt(finite("simulated density", sd[b].1, &ctx)?));
                        row.push(fmt(finite(
                            "simulated density interval",
                            wilson_half_width(c, n) / w,
                            &ctx,
                        )?));
                    } else {
                        row.extend([String::new(), String::new()]);
                    }
                }
                rows.push(row);
            }
        }
    }
    Ok(rows)
}

fn write_outputs(study: &Study, results: &[PointResult], out: &Path) -> Result<()> {
    let names = &study.analysis_names;
    let mut head: Vec<String> = ["point"]
        .iter()
        .chain(PARAM_COLUMNS.iter())
        .map(|s| (*s).to_string())
        .collect();
    let mut cov_head = head.clone();
    cov_head.push("threshold_db".into());
    for n in names {
        cov_head.push(format!("analysis_{n}_variant"));
        cov_head.push(format!("analysis_{n}_coverage"));
    }
    let sim = study.file.outputs.simulation;
    if sim {
        for c in [
            "sim_coverage",
            "sim_coverage_ci95",
            "sim_drops",
            "sim_short_drops",
        ] {
            cov_head.push(c.into());
        }
    }
    let mut cov_rows = vec![cov_head];
    let mut rate_rows = Vec::new();
    for n in names {
        head.push(format!("analysis_{n}_rate_nats"));
    }
    if sim {
        head.push("sim_rate_nats".into());
        head.push("sim_rate_ci95_nats".into());
    }
    rate_rows.push(head);
    for (i, (point, (analysis, est))) in study.points.iter().zip(results).enumerate() {
        let sc = &point.scenario;
        let ctx = sc.context();
        let mut base = vec![i.to_string()];
        base.extend(param_cells(sc.params()));
        let sim_cov = match est {
            Some(e) => e.coverage()?,
            None => Vec::new(),
        };
        for (j, t) in sc.thresholds_db().iter().enumerate() {
            let mut row = base.clone();
            row.push(fmt(*t));
            for n in names {
                match analysis.iter().find(|a| &a.name == n) {
                    Some(a) if a.error.is_none() => {
                        let c = a.coverage.get(j).copied().ok_or_else(|| {
                            Error::Parts(format!(
                                "point {i}: analysis {n} holds {} coverage values for {} thresholds",
                                a.coverage.len(),
                                sc.thresholds_db().len()
                            ))
                        })?;
                        row.push(a.variant.clone());
                        row.push(fmt(finite("analysis coverage", c, &ctx)?));
                    }
                    // The route failed here (meta.json's analysis_errors says why).
                    Some(a) => row.extend([a.variant.clone(), String::new()]),
                    None => row.extend([String::new(), String::new()]),
                }
            }
            if let (Some(e), Some(c)) = (est, sim_cov.get(j)) {
                row.push(fmt(finite(
                    &format!("simulated coverage at {t} dB"),
                    c.p,
                    &ctx,
                )?));
                row.push(fmt(finite("coverage interval", c.ci95, &ctx)?));
                row.push(e.drops().to_string());
                row.push(e.short_drops().to_string());
            }
            cov_rows.push(row);
        }
        let mut row = base;
        for n in names {
            let r = analysis
                .iter()
                .find(|a| &a.name == n)
                .and_then(|a| a.rate_nats);
            row.push(r.map(fmt).unwrap_or_default());
        }
        if let Some(e) = est {
            if let (true, Ok(r)) = (study.file.outputs.rate, e.rate()) {
                row.push(fmt(finite("simulated rate", r.nats, &ctx)?));
                row.push(fmt(finite("simulated rate interval", r.ci95, &ctx)?));
            } else {
                row.extend([String::new(), String::new()]);
            }
        }
        rate_rows.push(row);
    }
    write_atomic(&out.join("coverage.csv"), &csv_bytes(&cov_rows)?)?;
    let mut files = vec!["coverage.csv"];
    if study.file.outputs.rate {
        write_atomic(&out.join("rate.csv"), &csv_bytes(&rate_rows)?)?;
        files.push("rate.csv");
    }
    let mut density_notes = Vec::new();
    if let Some(d) = &study.file.outputs.density {
        let rows = density_rows(study, results, d, &mut density_notes)?;
        write_atomic(&out.join("density.csv"), &csv_bytes(&rows)?)?;
        files.push("density.csv");
    }
    let meta = serde_json::json!({
        "program": "uavcomp",
        "version": env!("CARGO_PKG_VERSION"),
        "study_id": study.id(),
        "study_file_fnv1a64": study.file_hash,
        "points": study.points.len(),
        "axes": study.file.axes.iter().map(|a| a.name.clone()).collect::<Vec<_>>(),
        "seed": study.file.fixed.seed.unwrap_or(1),
        "chunk_drops": CHUNK,
        "analysis": names,
        "simulation": sim,
        "rate": study.file.outputs.rate,
        "files": files,
        "study": serde_json::to_value(&study.file).map_err(|e| Error::Parts(format!("meta: {e}")))?,
    });
    let mut meta = meta;
    if !density_notes.is_empty() {
        meta["density_notes"] = serde_json::Value::Array(density_notes);
    }
    let errors: Vec<serde_json::Value> = results
        .iter()
        .enumerate()
        .flat_map(|(i, (analysis, _))| {
            analysis.iter().filter_map(move |a| {
                a.error.as_ref().map(|e| {
                    serde_json::json!({"point": i, "analysis": a.name, "variant": a.variant, "kind": e.kind, "message": e.message})
                })
            })
        })
        .collect();
    if !errors.is_empty() {
        meta["analysis_errors"] = serde_json::Value::Array(errors);
    }
    let text =
        serde_json::to_string_pretty(&meta).map_err(|e| Error::Parts(format!("meta: {e}")))?;
    write_atomic(&out.join("meta.json"), format!("{text}\n").as_bytes())
}
