//! `uavcomp eval` (and `cargo xtask eval`): one scenario, analysis beside simulation; with
//! `--meta` also its meta distribution ([`meta`]).

pub mod meta;

use crate::engine::{fold, n_chunks, run_chunks};
use crate::error::finite;
use crate::progress::Progress;
use crate::scenario::{Scenario, ScenarioArgs};
use crate::{Result, pool};
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

/// The flags of `eval`: the scenario, plus how to run and print it.
#[derive(clap::Args, Debug, Default, Clone)]
pub struct EvalArgs {
    /// The scenario's parameters; each overrides the same key of `--config`.
    #[command(flatten)]
    pub scenario: ScenarioArgs,
    /// Threads of the simulation (1 ..= 1024; results do not depend on it) [default 1].
    #[arg(long)]
    pub threads: Option<usize>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also the meta distribution: per drop the success probability P_s(θ | Φ) with the
    /// fading averaged out, its moments M_b and F̄(θ, x) = P(P_s > x), simulated with
    /// intervals and analysed where the analysis answers.
    #[arg(long)]
    pub meta: bool,
    /// Reliabilities x of `--meta`, each in [0, 1] [default 0, 0.1, …, 0.9, 0.99].
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub reliabilities: Option<Vec<f64>>,
    /// Moment orders b of `--meta`, from 1, 2, 3, 4, -1 (the mean local delay) [default all].
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub orders: Option<Vec<i32>>,
    /// With `--meta`: also F̄(θ, x) by Gil–Pelaez inversion of the analytic imaginary moments
    /// (Rayleigh, k = 1; slow on a disk: 2048 moments, each an adaptive integral over u_1).
    #[arg(long)]
    pub gil_pelaez: bool,
    /// TOML file with any of the scenario's keys (alpha, lambda, m, omega, hmin, hmax, height,
    /// radius, scheme, k, drops, seed, thresholds_db, analysis, channel).
    #[arg(long)]
    pub config: Option<PathBuf>,
}

/// One analysis coverage point.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct AnalysisPoint {
    /// Threshold (dB).
    pub threshold_db: f64,
    /// P(SIR > γ).
    pub p: f64,
}

/// The analysis side of `eval`.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct AnalysisOut {
    /// The analysis it ran (what `best` resolved to).
    pub variant: String,
    /// Coverage per threshold within the analysis' range (the others are named in `notes`).
    pub coverage: Vec<AnalysisPoint>,
    /// Ergodic rate (nats); absent where it is not defined (see `notes`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ergodic_rate_nats: Option<f64>,
}

/// One simulated coverage point.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct SimPoint {
    /// Threshold (dB).
    pub threshold_db: f64,
    /// Estimated P(SIR > γ).
    pub p: f64,
    /// Half-width of the Wilson 95 % interval.
    pub ci95: f64,
}

/// The simulation side of `eval`.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct SimOut {
    /// The scheme's name.
    pub scheme: String,
    /// Coverage per threshold.
    pub coverage: Vec<SimPoint>,
    /// Ergodic rate (nats); absent where it is not defined.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ergodic_rate_nats: Option<f64>,
    /// Half-width of the rate's 95 % interval (nats).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ci95: Option<f64>,
    /// Drops evaluated.
    pub drops: u64,
    /// Drops with fewer UAVs than the scheme needs (outages).
    pub short_drops: u64,
    /// Wall time of the simulation (s).
    pub elapsed_s: f64,
    /// Throughput (drops per s).
    pub drops_per_s: f64,
}

/// `eval`'s result: every number finite.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct EvalOut {
    /// The analysis (`null` for schemes without one, or where the analysis cannot evaluate this
    /// scenario: `notes` says why).
    pub analysis: Option<AnalysisOut>,
    /// The simulation.
    pub simulation: SimOut,
    /// The meta distribution (`--meta` only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub meta: Option<meta::MetaOut>,
    /// Why a quantity is absent, if one is.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

/// Resolves the scenario of `a` (defaults ← `--config` ← flags) and validates it.
///
/// # Errors
/// Any invalid parameter, before any work.
pub fn resolve(a: &EvalArgs) -> Result<Scenario> {
    let base = match &a.config {
        Some(p) => ScenarioArgs::from_toml_file(p)?,
        None => ScenarioArgs::default(),
    };
    base.overlaid(&a.scenario)?.resolve()
}

/// Runs `eval`: validation first, then the analysis, then the simulation. A valid scenario the
/// analysis cannot evaluate (it refuses it, a quadrature does not converge, a value is not
/// finite) still gives the simulation: the analysis is absent and `notes` says why. Thresholds
/// outside the analysis' range have no analysis value (named in `notes`).
///
/// # Errors
/// Invalid input; engine failures; non-finite simulated values.
pub fn eval(a: &EvalArgs) -> Result<EvalOut> {
    let sc = resolve(a)?;
    let reliabilities = a
        .reliabilities
        .clone()
        .unwrap_or_else(|| meta::DEFAULT_RELIABILITIES.to_vec());
    let orders = a
        .orders
        .clone()
        .unwrap_or_else(|| uavcomp::montecarlo::META_ORDERS.to_vec());
    if a.meta {
        meta::check_meta_input(&reliabilities, &orders)?;
    } else if a.reliabilities.is_some() || a.orders.is_some() || a.gil_pelaez {
        return Err(crate::Error::invalid(
            "--reliabilities / --orders / --gil-pelaez",
            "given without --meta",
            "used with --meta only",
        ));
    }
    let pool = pool(a.threads.unwrap_or(1))?;
    let ctx = sc.context();
    let mut notes: Vec<String> = sc.rate_note().into_iter().collect();
    let analysis = match sc.variant() {
        Some(v) => match pool.install(|| sc.analyse(v)) {
            Ok(an) => {
                notes.extend(an.outside.clone());
                Some(AnalysisOut {
                    variant: v.name(),
                    coverage: sc
                        .thresholds_db()
                        .iter()
                        .zip(&an.coverage)
                        .filter_map(|(&threshold_db, p)| {
                            p.map(|p| AnalysisPoint { threshold_db, p })
                        })
                        .collect(),
                    ergodic_rate_nats: an.rate_nats,
                })
            }
            Err(crate::Error::Analysis { variant, source }) => {
                notes.push(format!("analysis {variant} not computed: {source}"));
                None
            }
            Err(e @ crate::Error::NonFinite { .. }) => {
                notes.push(format!("analysis not computed: {e}"));
                None
            }
            Err(e) => return Err(e),
        },
        None => {
            notes.push(format!("no analysis for scheme {}", sc.params().scheme));
            None
        }
    };
    let cfg = sc.run_config();
    let chunks = n_chunks(cfg);
    let progress = Progress::new("eval", chunks, a.json);
    let t0 = Instant::now();
    let run = pool.install(|| run_chunks(cfg, 0..chunks, &|n| progress.add(n)))?;
    progress.finish();
    let elapsed = t0.elapsed().as_secs_f64();
    let est = fold(cfg, &[run])?.swap_remove(0);
    let meta = if a.meta {
        Some(pool.install(|| meta::meta(&sc, &reliabilities, &orders, a.gil_pelaez, &mut notes))?)
    } else {
        None
    };
    let mut coverage = Vec::new();
    for c in est.coverage()? {
        let what = format!("simulated coverage at {} dB", c.threshold_db);
        coverage.push(SimPoint {
            threshold_db: c.threshold_db,
            p: finite(&what, c.p, &ctx)?,
            ci95: finite(&what, c.ci95, &ctx)?,
        });
    }
    let (rate, ci) = match est.rate() {
        Ok(r) => (
            Some(finite("simulated ergodic rate", r.nats, &ctx)?),
            Some(finite("simulated ergodic rate's interval", r.ci95, &ctx)?),
        ),
        Err(e) => {
            if sc.rate_defined() {
                notes.push(format!("simulated ergodic rate not reported: {e}"));
            }
            (None, None)
        }
    };
    Ok(EvalOut {
        analysis,
        simulation: SimOut {
            scheme: sc.params().scheme.clone(),
            coverage,
            ergodic_rate_nats: rate,
            ci95: ci,
            drops: est.drops(),
            short_drops: est.short_drops(),
            elapsed_s: elapsed,
            drops_per_s: sc.params().drops as f64 / elapsed.max(1e-9),
        },
        meta,
        notes,
    })
}

/// Runs `eval` and prints its result (JSON or a table) on stdout.
///
/// # Errors
/// As [`eval`].
pub fn eval_and_print(a: &EvalArgs) -> Result<()> {
    let out = eval(a)?;
    if a.json {
        let text = serde_json::to_string(&out)
            .map_err(|e| crate::Error::Parts(format!("serialising the result: {e}")))?;
        println!("{text}");
        return Ok(());
    }
    let sc = resolve(a)?;
    println!("{}", sc.context());
    let name = out
        .analysis
        .as_ref()
        .map_or("—".to_string(), |x| x.variant.clone());
    println!("{:>10} {:>18} {:>18}", "γ (dB)", "simulation ± 95%", name);
    for s in &out.simulation.coverage {
        let an = out
            .analysis
            .as_ref()
            .and_then(|x| x.coverage.iter().find(|c| c.threshold_db == s.threshold_db))
            .map_or("—".into(), |c| format!("{:.4}", c.p));
        println!(
            "{:>10.1} {:>10.4} ± {:.4} {an:>18}",
            s.threshold_db, s.p, s.ci95
        );
    }
    let fmt = |x: Option<f64>| x.map_or("—".to_string(), |v| format!("{v:.4}"));
    println!(
        "ergodic rate (nats): simulation {} ± {}, analysis {}",
        fmt(out.simulation.ergodic_rate_nats),
        fmt(out.simulation.ci95),
        fmt(out.analysis.as_ref().and_then(|x| x.ergodic_rate_nats))
    );
    println!(
        "{} drops ({} short) in {:.2} s: {:.0} drops/s",
        out.simulation.drops,
        out.simulation.short_drops,
        out.simulation.elapsed_s,
        out.simulation.drops_per_s
    );
    if let Some(m) = &out.meta {
        meta::print(m);
    }
    for n in &out.notes {
        println!("note: {n}");
    }
    Ok(())
}
