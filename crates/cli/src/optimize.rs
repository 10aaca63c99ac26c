//! `uavcomp optimize`: a design problem in the study-file vocabulary — `[fixed]` scenario keys,
//! `[[variable]]`s with bounds, an `[objective]`, `[[constraint]]`s — solved by
//! `uavcomp_design` (argmin over the exact analysis) and verified at the optimum (curves,
//! sensitivity, a Monte Carlo check through the engine). See `docs/design.md`.
//!
//! [`Plan::new`] validates everything before any work: the scenario (through
//! [`ScenarioArgs::resolve`], with every variable at its lower bound), the problem
//! (`design::Problem::new`: bounds against the network's limits, the analysis at every
//! corner of the box), the optimiser's options and the verification settings.

use crate::{Error, Result, ScenarioArgs, fnv1a64};
use design::{
    Constraint, Method, Objective, Options, Parameter, Problem, Variable, check_curve_points,
    check_fraction,
};
use serde::{Deserialize, Serialize};
use std::path::Path;
use uavcomp::stochgeo::Analysis;

pub use crate::optimize_run::{OptimizeOptions, Report, run, run_report};

/// A problem file (TOML), as written by the user.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlanFile {
    /// The scenario every design starts from (any key of [`ScenarioArgs`] but
    /// `thresholds_db`, which the objective and constraints set). `drops` and `seed` are the
    /// Monte Carlo check's; `analysis` the analysis (default `exact`).
    #[serde(default)]
    pub fixed: ScenarioArgs,
    /// The design variables.
    #[serde(default, rename = "variable")]
    pub variables: Vec<VariableSpec>,
    /// What to optimise.
    pub objective: ObjectiveSpec,
    /// What every design must meet.
    #[serde(default, rename = "constraint", skip_serializing_if = "Vec::is_empty")]
    pub constraints: Vec<ConstraintSpec>,
    /// How the optimiser runs.
    #[serde(default)]
    pub optimizer: OptimizerSpec,
    /// What is checked at the optimum.
    #[serde(default)]
    pub verify: VerifySpec,
}

/// `[[variable]]`: a parameter and its bounds.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct VariableSpec {
    /// A study axis's name: height, hmin, hmax, lambda, alpha, channel.tx_power_dbm
    /// (or tx_power_dbm), k, channel.antennas (or antennas).
    pub name: String,
    /// `[lo, hi]` in the parameter's unit (m, per km², dBm; integers for k and antennas).
    pub bounds: Vec<f64>,
    /// Log spacing of the optimiser's coordinate [default: true for lambda, else false].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub log: Option<bool>,
}

/// `[objective]`: `maximise = "coverage" | "rate" | "area_spectral_efficiency" |
/// "coverage_radius" | "reliability"` or `minimise = "lambda" | "tx_power_dbm"`.
#[derive(Serialize, Deserialize, Clone, Debug, Default, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ObjectiveSpec {
    /// The quantity to maximise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub maximise: Option<String>,
    /// The quantity to minimise.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub minimise: Option<String>,
    /// θ (dB) of `coverage` and `reliability`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threshold_db: Option<f64>,
    /// The largest mean path loss (dB) of `coverage_radius`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_path_loss_db: Option<f64>,
    /// The conditional coverage each user must exceed, of `reliability`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reliability: Option<f64>,
}

/// `[[constraint]]`: `quantity = "coverage"` with `threshold_db` (dB) and `at_least` (a
/// probability), or `quantity = "rate"` with `at_least` (nats).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ConstraintSpec {
    /// coverage or rate.
    pub quantity: String,
    /// θ (dB) of a coverage constraint.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threshold_db: Option<f64>,
    /// The target (coverage: probability; rate: nats).
    pub at_least: f64,
}

/// `[optimizer]`: the solver and its settings (defaults: `design::Options`).
#[derive(Serialize, Deserialize, Clone, Debug, Default, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OptimizerSpec {
    /// auto (default), brent, golden-section, nelder-mead.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub method: Option<String>,
    /// Scan points per continuous variable (3 ..= 65).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scan_points: Option<usize>,
    /// Tolerance as a fraction of each variable's range (1e-12 ..= 0.1) [default 1e-3].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    /// Most iterations of one solver run (1 ..= 10 000) [default 200].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_iterations: Option<u64>,
}

/// `[verify]`: the checks at the optimum.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct VerifySpec {
    /// A Monte Carlo check at the optimum with `[fixed]`'s drops and seed [default true].
    #[serde(default = "yes")]
    pub simulation: bool,
    /// Points of each variable's curve through the optimum (2 ..= 1001) [default 21].
    #[serde(default = "curve_points")]
    pub curve_points: usize,
    /// The sensitivity's distance from the optimum, a fraction in (0, 0.5] [default 0.1].
    #[serde(default = "ten_percent")]
    pub sensitivity: f64,
    /// PNG + SVG of the curves [default true].
    #[serde(default = "yes")]
    pub plots: bool,
}

fn yes() -> bool {
    true
}
fn curve_points() -> usize {
    21
}
fn ten_percent() -> f64 {
    0.1
}

impl Default for VerifySpec {
    fn default() -> Self {
        Self {
            simulation: true,
            curve_points: curve_points(),
            sensitivity: ten_percent(),
            plots: true,
        }
    }
}

/// A validated problem file: everything a run needs, checked.
#[derive(Clone, Debug)]
pub struct Plan {
    file: PlanFile,
    id: String,
    problem: Problem,
    options: Options,
}

impl Plan {
    /// Reads and validates a problem file.
    ///
    /// # Errors
    /// Unreadable or malformed file; anything [`Plan::new`] refuses (named with the file).
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = crate::read_text(path)?;
        let file: PlanFile = toml::from_str(&text).map_err(|e| Error::Parse {
            path: path.into(),
            message: e.to_string(),
        })?;
        Self::new(file).map_err(|e| e.in_file(path))
    }

    /// Validates `file`: the scenario, the problem, the options and the verification
    /// settings. Nothing is computed. Its id is the FNV-1a of its canonical TOML (what `toml`
    /// writes for the parsed value: comments, key order and the spelling of numbers do not
    /// count), so a file and the same problem as a Python dict have one id.
    ///
    /// # Errors
    /// [`Error::Invalid`], [`Error::Model`] / [`Error::Engine`] from the scenario,
    /// [`Error::Design`] from the problem (bounds, corners the analysis refuses, the
    /// reliability objective not yet implemented).
    pub fn new(file: PlanFile) -> Result<Self> {
        if let Some(t) = &file.fixed.thresholds_db {
            return Err(Error::invalid(
                "[fixed] thresholds_db",
                format!("{t:?}"),
                "absent: the objective's and the constraints' threshold_db set the thresholds",
            ));
        }
        let variables = file
            .variables
            .iter()
            .map(variable)
            .collect::<Result<Vec<_>>>()?;
        let objective = objective(&file.objective)?;
        let constraints = file
            .constraints
            .iter()
            .enumerate()
            .map(|(i, c)| constraint(i, c))
            .collect::<Result<Vec<_>>>()?;
        // The scenario with every variable at its lower bound: the keys a variable needs exist
        // (a tx_power_dbm variable makes the channel's link budget), and conflicts with
        // [fixed] (height beside a fixed hmin) are the scenario's own errors.
        let lows: Vec<f64> = variables.iter().map(|v| v.bounds().0).collect();
        let base = scenario_at(&file.fixed, &variables, &lows)?
            .resolve()
            .map_err(|e| {
                Error::Parts(format!(
                    "[fixed] with every variable at its lower bound: {e}"
                ))
            })?;
        if !base.has_analysis() {
            return Err(Error::invalid(
                "[fixed] scheme",
                &base.params().scheme,
                "a scheme with an analysis (proposed, without): the objective is the analysis's",
            ));
        }
        let analysis = match (&file.fixed.analysis, base.variant()) {
            (Some(_), Some(a)) => a,
            _ => Analysis::Exact,
        };
        let problem = Problem::new(
            base.network().clone(),
            analysis,
            variables,
            objective,
            constraints,
        )?;
        let o = &file.optimizer;
        let defaults = Options::default();
        let options = Options {
            method: o
                .method
                .as_deref()
                .map_or(Ok(defaults.method), str::parse::<Method>)?,
            scan_points: o.scan_points.or(defaults.scan_points),
            tolerance: o.tolerance.unwrap_or(defaults.tolerance),
            max_iterations: o.max_iterations.unwrap_or(defaults.max_iterations),
        };
        options.validate(&problem)?;
        check_curve_points(file.verify.curve_points)?;
        check_fraction(file.verify.sensitivity)?;
        let canonical = toml::to_string(&file).map_err(|e| Error::Parse {
            path: "problem".into(),
            message: e.to_string(),
        })?;
        Ok(Self {
            id: fnv1a64(canonical.as_bytes()),
            file,
            problem,
            options,
        })
    }

    /// The file as parsed.
    pub fn file(&self) -> &PlanFile {
        &self.file
    }
    /// The plan's id: FNV-1a of its canonical TOML (16 hex digits).
    pub fn id(&self) -> &str {
        &self.id
    }
    /// The design problem.
    pub fn problem(&self) -> &Problem {
        &self.problem
    }
    /// The optimiser's options.
    pub fn options(&self) -> &Options {
        &self.options
    }

    /// The scenario of design point `x` — `[fixed]` with each variable's key set, the
    /// thresholds those of the problem (0 dB if it has none), the problem's analysis — as
    /// `uavcomp eval --config` reads it.
    ///
    /// # Errors
    /// As [`ScenarioArgs::to_table`].
    pub fn scenario_at(&self, x: &[f64]) -> Result<ScenarioArgs> {
        let mut s = scenario_at(&self.file.fixed, self.problem.variables(), x)?;
        let t = self.problem.thresholds_db();
        s.thresholds_db = Some(if t.is_empty() { vec![0.0] } else { t.to_vec() });
        s.analysis = Some(self.problem.analysis().name());
        Ok(s)
    }
}

/// `fixed` with each variable's scenario key set to its value in `x`.
fn scenario_at(fixed: &ScenarioArgs, vars: &[Variable], x: &[f64]) -> Result<ScenarioArgs> {
    let mut s = fixed.clone();
    for (v, &x) in vars.iter().zip(x) {
        match v.parameter() {
            Parameter::Height => s.height = Some(x),
            Parameter::Hmin => s.hmin = Some(x),
            Parameter::Hmax => s.hmax = Some(x),
            Parameter::Lambda => s.lambda = Some(x),
            Parameter::Alpha => s.alpha = Some(x),
            Parameter::TxPowerDbm => s.channel.tx_power_dbm = Some(x),
            // Integer-valued by construction (Variable::new checks the bounds, the drivers
            // round): the conversion is exact.
            Parameter::K => s.k = Some(x as usize),
            Parameter::Antennas => s.channel.antennas = Some(x as usize),
        }
    }
    // Through the table form, as an overlay: the same validation of keys as any scenario.
    ScenarioArgs::from_table(s.to_table()?, Path::new("[fixed] and [[variable]]"))
}

fn variable(v: &VariableSpec) -> Result<Variable> {
    let p: Parameter = v.name.parse()?;
    let [lo, hi] = v.bounds[..] else {
        return Err(Error::invalid(
            format!("variable {}: bounds", v.name),
            format!("{:?}", v.bounds),
            "[lo, hi]: two numbers",
        ));
    };
    Ok(Variable::new(
        p,
        lo,
        hi,
        v.log.unwrap_or(p == Parameter::Lambda),
    )?)
}

fn objective(o: &ObjectiveSpec) -> Result<Objective> {
    let (sense, name) = match (&o.maximise, &o.minimise) {
        (Some(n), None) => ("maximise", n.as_str()),
        (None, Some(n)) => ("minimise", n.as_str()),
        _ => {
            return Err(Error::invalid(
                "[objective]",
                "both or neither of maximise and minimise",
                "exactly one of maximise = \"coverage\" | \"rate\" | \"area_spectral_efficiency\" | \"coverage_radius\" or minimise = \"lambda\" | \"tx_power_dbm\"",
            ));
        }
    };
    let need = |key: &str, v: Option<f64>| {
        v.ok_or_else(|| {
            Error::invalid(
                format!("[objective] {sense} = \"{name}\""),
                format!("without {key}"),
                format!("{key} set"),
            )
        })
    };
    let obj = match (sense, name) {
        ("maximise", "coverage") => Objective::Coverage {
            threshold_db: need("threshold_db", o.threshold_db)?,
        },
        ("maximise", "rate") => Objective::Rate,
        ("maximise", "area_spectral_efficiency") => Objective::AreaSpectralEfficiency,
        ("maximise", "coverage_radius") => Objective::CoverageRadius {
            max_path_loss_db: need("max_path_loss_db", o.max_path_loss_db)?,
        },
        ("maximise", "reliability") => Objective::Reliability {
            threshold_db: need("threshold_db", o.threshold_db)?,
            reliability: need("reliability", o.reliability)?,
        },
        ("minimise", "lambda") => Objective::MinimiseLambda,
        ("minimise", "tx_power_dbm" | "channel.tx_power_dbm") => Objective::MinimiseTxPower,
        _ => {
            return Err(Error::invalid(
                format!("[objective] {sense}"),
                format!("'{name}'"),
                "maximise: coverage, rate, area_spectral_efficiency, coverage_radius, reliability; minimise: lambda, tx_power_dbm",
            ));
        }
    };
    // A key the objective does not use is refused rather than ignored.
    let used: &[&str] = match obj {
        Objective::Coverage { .. } => &["threshold_db"],
        Objective::CoverageRadius { .. } => &["max_path_loss_db"],
        Objective::Reliability { .. } => &["threshold_db", "reliability"],
        _ => &[],
    };
    for (key, v) in [
        ("threshold_db", o.threshold_db),
        ("max_path_loss_db", o.max_path_loss_db),
        ("reliability", o.reliability),
    ] {
        if v.is_some() && !used.contains(&key) {
            return Err(Error::invalid(
                format!("[objective] {key}"),
                format!("with {sense} = \"{name}\""),
                "absent (the objective does not use it)",
            ));
        }
    }
    Ok(obj)
}

fn constraint(i: usize, c: &ConstraintSpec) -> Result<Constraint> {
    match (c.quantity.as_str(), c.threshold_db) {
        ("coverage", Some(t)) => Ok(Constraint::Coverage {
            threshold_db: t,
            at_least: c.at_least,
        }),
        ("rate", None) => Ok(Constraint::Rate {
            at_least_nats: c.at_least,
        }),
        ("coverage", None) => Err(Error::invalid(
            format!("constraint {i} (coverage)"),
            "without threshold_db",
            "threshold_db set (dB)",
        )),
        ("rate", Some(_)) => Err(Error::invalid(
            format!("constraint {i} (rate)"),
            "with threshold_db",
            "no threshold_db (the rate has none)",
        )),
        (q, _) => Err(Error::invalid(
            format!("constraint {i}: quantity"),
            format!("'{q}'"),
            "coverage or rate",
        )),
    }
}
