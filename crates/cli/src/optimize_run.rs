//! Running a [`Plan`]: the optimisation, the verification at the optimum (curves,
//! sensitivity, the Monte Carlo check through the engine), and the report that `optimum.json`
//! holds and Python returns.

use crate::engine::{n_chunks, run_chunks};
use crate::optimize::Plan;
use crate::optimize_output::{member_names, write_outputs};
use crate::progress::Progress;
use crate::{Error, Result};
use design::{Constraint, Curve, Evaluation, Objective, Optimum, Sensitivity};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// Options of a run.
#[derive(Clone, Debug)]
pub struct OptimizeOptions {
    /// The output folder (owned by this run: `output::RunDir`).
    pub out: PathBuf,
    /// Threads of the rayon pool (the results do not depend on it).
    pub threads: usize,
    /// No progress on stderr.
    pub quiet: bool,
}

/// What `optimum.json` holds. Every number is the computed double, written exactly (shortest
/// round-trip text), so Python's dict and the file agree bit for bit; `run` is the only part
/// that differs between two runs of one plan.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Report {
    /// `uavcomp`.
    pub program: String,
    /// The program's version.
    pub version: String,
    /// The plan's id: FNV-1a of its canonical TOML (the same for a file and its dict).
    pub plan_id: String,
    /// The analysis that evaluated every design (`exact`, …).
    pub analysis: String,
    /// Whether the best design meets every constraint (false: infeasible inside the bounds;
    /// the design is then the one with the least shortfall).
    pub feasible: bool,
    /// The objective at the best design.
    pub objective: ObjectiveReport,
    /// The best design's variables.
    pub variables: Vec<VariableReport>,
    /// The constraints at the best design.
    pub constraints: Vec<ConstraintReport>,
    /// The summed shortfall of the constraints (0 when feasible).
    pub violation: f64,
    /// How the optimiser ran.
    pub optimizer: OptimizerReport,
    /// The elevation angle atan(h/R) (degrees) of a coverage-radius optimum.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub elevation_deg: Option<f64>,
    /// The objective a fraction away from the optimum, per variable and side.
    pub sensitivity: Vec<SensitivityReport>,
    /// The Monte Carlo check at the optimum (absent when `verify.simulation = false` or for
    /// the coverage radius, which has no random part).
    pub simulation: Option<SimulationReport>,
    /// The optimum's scenario (`optimum.toml`, for `uavcomp eval --config`).
    pub scenario: crate::ScenarioArgs,
    /// The files of the output folder.
    pub files: Vec<String>,
    /// The plan as parsed.
    pub plan: crate::optimize::PlanFile,
    /// This run: its id, wall time and threads.
    pub run: RunInfo,
}

/// The objective in the report.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct ObjectiveReport {
    /// `coverage`, `rate`, `area_spectral_efficiency`, `lambda`, `tx_power_dbm`,
    /// `coverage_radius`.
    pub name: String,
    /// `maximise` or `minimise`.
    pub sense: String,
    /// As in plots.
    pub label: String,
    /// Its unit ("" for a probability).
    pub unit: String,
    /// The value at the best design.
    pub value: f64,
}

/// One variable in the report.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct VariableReport {
    /// The study axis name.
    pub name: String,
    /// Its unit.
    pub unit: String,
    /// The best design's value.
    pub value: f64,
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
    /// Log-spaced coordinate.
    pub log: bool,
}

/// One constraint in the report.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct ConstraintReport {
    /// `coverage` or `rate`.
    pub quantity: String,
    /// As in plots.
    pub label: String,
    /// θ (dB) of a coverage constraint.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threshold_db: Option<f64>,
    /// The target (probability or nats).
    pub at_least: f64,
    /// The value at the best design.
    pub value: f64,
    /// Whether it is met.
    pub met: bool,
}

/// The optimiser's run in the report.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct OptimizerReport {
    /// `brent`, `golden-section`, `nelder-mead` or `enumeration`.
    pub method: String,
    /// Design points evaluated (scans included).
    pub evaluations: usize,
    /// Solver iterations.
    pub iterations: u64,
    /// Why each solver run stopped.
    pub terminations: Vec<String>,
    /// The tolerance (fraction of each variable's range).
    pub tolerance: f64,
}

/// One sensitivity probe in the report.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct SensitivityReport {
    /// The variable moved.
    pub variable: String,
    /// −1 below the optimum, +1 above.
    pub side: i8,
    /// Its value there.
    pub value: f64,
    /// Whether that value is inside the variable's bounds.
    pub inside_bounds: bool,
    /// The objective there.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub objective: Option<f64>,
    /// The objective lost relative to the optimum's (positive = worse).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relative_loss: Option<f64>,
    /// Whether the constraints hold there.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub feasible: Option<bool>,
    /// Why the probe has no value (the network or the analysis refused it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

/// The Monte Carlo check in the report.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct SimulationReport {
    /// Drops simulated.
    pub drops: u64,
    /// The seed of the per-chunk streams.
    pub seed: u64,
    /// Each random quantity of the objective and the constraints: analysis beside simulation.
    pub quantities: Vec<SimulatedQuantity>,
}

/// One quantity of the Monte Carlo check.
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct SimulatedQuantity {
    /// `objective` or `constraint <i>`.
    pub role: String,
    /// As in plots.
    pub label: String,
    /// The analysis's value at the optimum.
    pub analysis: f64,
    /// The simulation's estimate.
    pub estimate: f64,
    /// Its 95 % half-width (Wilson for coverage, normal for the rate).
    pub ci95: f64,
    /// (estimate − analysis)/σ with σ = ci95/1.96; absent where the interval is 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z: Option<f64>,
}

/// The run's own facts (they differ between runs of one plan).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct RunInfo {
    /// The run id (`output::RunId`).
    pub run_id: String,
    /// Wall time of the whole run (s).
    pub wall_time_s: f64,
    /// Threads of the pool.
    pub threads: usize,
}

/// Runs `plan` into `opts.out` (a folder owned by this run) and returns the report written
/// there as `optimum.json`.
///
/// # Errors
/// A busy or foreign folder; the optimisation's errors (an analysis failing at a design
/// point); the engine's; I/O.
pub fn run(plan: &Plan, opts: &OptimizeOptions) -> Result<Report> {
    let t0 = Instant::now();
    let id = output::RunId::new();
    let members = member_names();
    let names: Vec<&str> = members.iter().map(String::as_str).collect();
    let pool = crate::pool(opts.threads)?;
    let dir = output::RunDir::open(&opts.out, &id, &names, "uavcomp optimize")?;
    let (mut report, optimum, curves, sens) = pool.install(|| compute(plan, opts.quiet))?;
    report.run = RunInfo {
        run_id: id.to_string(),
        wall_time_s: t0.elapsed().as_secs_f64(),
        threads: opts.threads,
    };
    let md = write_outputs(plan, &mut report, &optimum, &curves, &sens, &opts.out)?;
    dir.finish(&md)?;
    Ok(report)
}

/// The report's JSON text exactly as `optimum.json` holds it.
///
/// # Errors
/// [`Error::Parts`] if it cannot be encoded.
pub fn run_report(report: &Report) -> Result<String> {
    serde_json::to_string_pretty(report)
        .map(|s| s + "\n")
        .map_err(|e| Error::Parts(format!("optimum.json: {e}")))
}

/// Everything but the files: the optimisation, the curves, the sensitivity and the simulation.
fn compute(plan: &Plan, quiet: bool) -> Result<(Report, Optimum, Vec<Curve>, Vec<Sensitivity>)> {
    let problem = plan.problem();
    let progress: Option<design::Progress> =
        (!quiet).then(|| Arc::new(|s: &str| eprintln!("optimize: {s}")) as design::Progress);
    let optimum = design::optimize(problem, plan.options(), progress)?;
    if !quiet {
        eprintln!(
            "optimize: {} after {} evaluations ({})",
            if optimum.feasible() {
                "optimum"
            } else {
                "no design meets the constraints; the least shortfall"
            },
            optimum.evaluations.len(),
            optimum.method
        );
    }
    let best = &optimum.best;
    let vars = problem.variables();
    let curves = design::curves(problem, &optimum, plan.file().verify.curve_points)?;
    let sens = design::sensitivity(problem, &optimum, plan.file().verify.sensitivity)?;
    let sensitivity = sens
        .iter()
        .map(|s| {
            let (objective, feasible, error) = match &s.sample.outcome {
                Ok(e) => (Some(e.objective), Some(e.feasible()), None),
                Err(e) => (None, None, Some(e.to_string())),
            };
            SensitivityReport {
                variable: vars[s.variable].parameter().name().into(),
                side: s.side,
                value: s.sample.x[s.variable],
                inside_bounds: s.inside_bounds,
                objective,
                relative_loss: s.relative_loss,
                feasible,
                error,
            }
        })
        .collect();
    let simulation = if plan.file().verify.simulation
        && !matches!(problem.objective(), Objective::CoverageRadius { .. })
    {
        Some(simulate(plan, best, quiet)?)
    } else {
        None
    };
    let o = problem.objective();
    let elevation_deg = matches!(o, Objective::CoverageRadius { .. })
        .then(|| best.x[0].atan2(best.objective).to_degrees());
    let report = Report {
        program: "uavcomp".into(),
        version: env!("CARGO_PKG_VERSION").into(),
        plan_id: plan.id().into(),
        analysis: problem.analysis().name(),
        feasible: optimum.feasible(),
        objective: ObjectiveReport {
            name: o.name().into(),
            sense: o.sense().name().into(),
            label: o.label(),
            unit: o.unit().into(),
            value: best.objective,
        },
        variables: vars
            .iter()
            .zip(&best.x)
            .map(|(v, &x)| VariableReport {
                name: v.parameter().name().into(),
                unit: v.parameter().unit().into(),
                value: x,
                lo: v.bounds().0,
                hi: v.bounds().1,
                log: v.is_log(),
            })
            .collect(),
        constraints: problem
            .constraints()
            .iter()
            .zip(&best.constraints)
            .map(|(c, &value)| ConstraintReport {
                quantity: match c {
                    Constraint::Coverage { .. } => "coverage".into(),
                    Constraint::Rate { .. } => "rate".into(),
                },
                label: c.label(),
                threshold_db: match c {
                    Constraint::Coverage { threshold_db, .. } => Some(*threshold_db),
                    Constraint::Rate { .. } => None,
                },
                at_least: c.target(),
                value,
                met: c.shortfall(value) == 0.0,
            })
            .collect(),
        violation: best.violation,
        optimizer: OptimizerReport {
            method: optimum.method.into(),
            evaluations: optimum.evaluations.len(),
            iterations: optimum.iterations,
            terminations: optimum.terminations.clone(),
            tolerance: plan.options().tolerance,
        },
        elevation_deg,
        sensitivity,
        simulation,
        scenario: plan.scenario_at(&best.x)?,
        files: Vec::new(),
        plan: plan.file().clone(),
        run: RunInfo {
            run_id: String::new(),
            wall_time_s: 0.0,
            threads: 0,
        },
    };
    Ok((report, optimum, curves, sens))
}

/// z of a two-sided 95 % normal interval, as the engine's.
const Z95: f64 = 1.959_963_984_540_054;

/// The Monte Carlo check at the optimum: its scenario (`optimum.toml`) resolved as `eval`
/// resolves it, checked to be the design's network, simulated through the engine.
fn simulate(plan: &Plan, best: &Evaluation, quiet: bool) -> Result<SimulationReport> {
    let problem = plan.problem();
    let sc = plan.scenario_at(&best.x)?.resolve()?;
    let net = problem.network_at(&best.x)?;
    if sc.network() != &net {
        return Err(Error::Parts(format!(
            "internal: the optimum's scenario resolves to another network than the design's at {}",
            problem.describe(&best.x)
        )));
    }
    let cfg = sc.run_config();
    let n = n_chunks(cfg);
    let bar = Progress::new("optimize: simulation", n, quiet);
    let run = run_chunks(cfg, 0..n, &|c| bar.add(c))?;
    bar.finish();
    let est = run
        .estimates
        .first()
        .ok_or_else(|| Error::Parts("the engine returned no estimate".into()))?;
    let cov = est.coverage()?;
    let thresholds = problem.thresholds_db();
    let at = |t: f64| -> Result<(f64, f64)> {
        thresholds
            .iter()
            .position(|&u| u == t)
            .and_then(|i| cov.get(i))
            .map(|c| (c.p, c.ci95))
            .ok_or_else(|| Error::Parts(format!("no simulated coverage at {t} dB")))
    };
    let rate = || -> Result<(f64, f64)> {
        let r = est.rate()?;
        Ok((r.nats, r.ci95))
    };
    let mut quantities = Vec::new();
    let mut push = |role: String, label: String, analysis: f64, (estimate, ci95): (f64, f64)| {
        quantities.push(SimulatedQuantity {
            role,
            label,
            analysis,
            estimate,
            ci95,
            z: (ci95 > 0.0).then(|| (estimate - analysis) / (ci95 / Z95)),
        });
    };
    let o = problem.objective();
    match *o {
        Objective::Coverage { threshold_db } => {
            push(
                "objective".into(),
                o.label(),
                best.objective,
                at(threshold_db)?,
            );
        }
        Objective::Rate => push("objective".into(), o.label(), best.objective, rate()?),
        Objective::AreaSpectralEfficiency => {
            let (r, ci) = rate()?;
            let bits_per_km2 = net.lambda_per_km2() / std::f64::consts::LN_2;
            push(
                "objective".into(),
                o.label(),
                best.objective,
                (r * bits_per_km2, ci * bits_per_km2),
            );
        }
        _ => {}
    }
    for (i, (c, &v)) in problem
        .constraints()
        .iter()
        .zip(&best.constraints)
        .enumerate()
    {
        let sim = match *c {
            Constraint::Coverage { threshold_db, .. } => at(threshold_db)?,
            Constraint::Rate { .. } => rate()?,
        };
        push(format!("constraint {i}"), c.label(), v, sim);
    }
    for q in &quantities {
        crate::finite(&q.label, q.estimate, "the simulation at the optimum")?;
        crate::finite(&q.label, q.ci95, "the simulation at the optimum")?;
    }
    Ok(SimulationReport {
        drops: cfg.drops(),
        seed: cfg.seed(),
        quantities,
    })
}
