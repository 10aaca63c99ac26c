//! Shared context of the figure jobs: the job's folder, budgets, progress, CSV and metadata.

use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

pub type JobResult<T> = Result<T, Box<dyn std::error::Error + Send + Sync>>;

/// What every job gets.
#[derive(Clone, Debug)]
pub struct Ctx {
    /// The job's own folder: a staging folder that the runner renames into place whole when the
    /// job succeeds, so a figure's files always come from one run.
    pub dir: PathBuf,
    pub seed: u64,
    pub full: bool,
    pub drops: Option<u64>,
    /// The run's id, written into every meta.json.
    pub run_id: String,
    /// Where the figures' simulations run as studies of the cli (`OUT/studies`): kept across
    /// runs (not a figure folder), so a rerun resumes from the parts there.
    pub studies: PathBuf,
    /// Also write each figure's layout (`figN.layout.json`: what was drawn where) for checks.
    pub layout: bool,
}

impl Ctx {
    /// The job's folder (already created by the runner).
    pub fn dir(&self, _fig: &str) -> PathBuf {
        self.dir.clone()
    }

    /// Drops for one Monte Carlo curve: `--drops` if given, else the quick or full budget.
    pub fn drops(&self, quick: u64, full: u64) -> u64 {
        self.drops.unwrap_or(if self.full { full } else { quick })
    }

    /// Renders a figure to `dir/stem.png|svg` (and its layout if asked).
    pub fn render(&self, fig: &output::plot::Figure, stem: &str) -> JobResult<()> {
        let stem = self.dir.join(stem);
        let layout = output::plot::render(fig, &stem)?;
        if self.layout {
            output::plot::write_layout(&stem, &layout)?;
        }
        Ok(())
    }
}

/// A figure's Monte Carlo points run as a study of the cli (`uavcomp_cli::command::run_in`: the
/// points are the product of `axes` over `fixed`, every part checkpointed atomically in
/// `OUT/studies/<name>-<study id>`, merged exactly in chunk order), so that a rerun computes
/// only what is missing and the numbers are those `uavcomp study` gives for the same file.
/// Returns that folder (relative to the run's root) and each point's merged estimate, in point
/// order (the first axis varying slowest).
pub fn simulate_study(
    ctx: &Ctx,
    name: &str,
    fixed: uavcomp_cli::ScenarioArgs,
    axes: Vec<(&str, Vec<toml::Value>)>,
) -> JobResult<(String, Vec<uavcomp::montecarlo::Estimate>)> {
    simulate_study_with(ctx, name, fixed, axes, &[], None)
}

/// [`simulate_study`] with `common_drops` on the axes named in `common` (a scheme group: the
/// points that differ only there are simulated on the same drops, by one engine run) and
/// `[outputs.density]` (the simulated histograms of S, I, SIR on those bins, in each estimate
/// and in the folder's `density.csv`).
pub fn simulate_study_with(
    ctx: &Ctx,
    name: &str,
    fixed: uavcomp_cli::ScenarioArgs,
    axes: Vec<(&str, Vec<toml::Value>)>,
    common: &[&str],
    density: Option<uavcomp_cli::study::DensityOutput>,
) -> JobResult<(String, Vec<uavcomp::montecarlo::Estimate>)> {
    use uavcomp_cli::command::run_in;
    use uavcomp_cli::study::{Axis, Outputs, StudyFile};
    let file = StudyFile {
        fixed,
        axes: axes
            .into_iter()
            .map(|(n, v)| Axis {
                name: n.into(),
                values: Some(v),
                range: None,
                common_drops: common.contains(&n),
            })
            .collect(),
        outputs: Outputs {
            // The figures draw their own analyses (every variant, densities) beside these.
            analysis: Some(Vec::new()),
            density,
            ..Outputs::default()
        },
    };
    let p = Progress::new(name, "simulation (study)", 1);
    let (dir, results) = run_in(file, &ctx.studies, name, rayon::current_num_threads())?;
    p.set(1);
    p.finish();
    let est = results
        .into_iter()
        .enumerate()
        .map(|(i, (_, e))| e.ok_or_else(|| format!("{name}: point {i} has no simulation")))
        .collect::<Result<Vec<_>, _>>()?;
    let rel = dir
        .strip_prefix(ctx.studies.parent().unwrap_or(&ctx.studies))
        .unwrap_or(&dir)
        .display()
        .to_string();
    Ok((rel, est))
}

/// A scheme comparison: [`simulate_study_with`] with one axis, `scheme`, over the scheme texts
/// `schemes` (each point's network takes the k its text states), on common drops (one engine
/// run applies every scheme to each drop, as a figure that compares schemes wants). The
/// estimates are in the order of `schemes`.
pub fn simulate_schemes(
    ctx: &Ctx,
    name: &str,
    fixed: uavcomp_cli::ScenarioArgs,
    schemes: &[String],
) -> JobResult<(String, Vec<uavcomp::montecarlo::Estimate>)> {
    let values = schemes
        .iter()
        .map(|s| toml::Value::String(s.clone()))
        .collect();
    simulate_study_with(
        ctx,
        name,
        fixed,
        vec![("scheme", values)],
        &["scheme"],
        None,
    )
}

/// Floats as study axis values.
pub fn floats(xs: &[f64]) -> Vec<toml::Value> {
    xs.iter().map(|&x| toml::Value::Float(x)).collect()
}

/// Progress on stderr: an indicatif bar on a terminal, plain lines every 10 % otherwise.
pub struct Progress {
    bar: Option<ProgressBar>,
    name: String,
    total: u64,
    last_decile: AtomicU64,
    start: Instant,
}

impl Progress {
    /// A progress reporter for `total` units of work of job `fig`.
    pub fn new(fig: &str, what: &str, total: u64) -> Self {
        let name = format!("{fig}: {what}");
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = ProgressBar::new(total);
            b.set_style(
                ProgressStyle::with_template("{msg:28} [{bar:40}] {pos}/{len} {per_sec} eta {eta}")
                    .expect("template")
                    .progress_chars("=> "),
            );
            b.set_message(name.clone());
            b
        });
        Self {
            bar,
            name,
            total: total.max(1),
            last_decile: AtomicU64::new(0),
            start: Instant::now(),
        }
    }

    /// Reports `done` units (monotone, callable from worker threads).
    pub fn set(&self, done: u64) {
        if let Some(b) = &self.bar {
            b.set_position(done);
            return;
        }
        let decile = done * 10 / self.total;
        if self.last_decile.fetch_max(decile, Ordering::Relaxed) < decile {
            eprintln!(
                "{}: {}% ({done}/{}) after {:.1} s",
                self.name,
                decile * 10,
                self.total,
                self.start.elapsed().as_secs_f64()
            );
        }
    }

    /// Finishes the bar.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
        eprintln!(
            "{}: done in {:.1} s",
            self.name,
            self.start.elapsed().as_secs_f64()
        );
    }
}

/// Writes a CSV with a header row, atomically.
pub fn write_csv(
    path: &Path,
    header: &[&str],
    rows: impl IntoIterator<Item = Vec<String>>,
) -> JobResult<()> {
    Ok(output::write_csv(path, header, rows)?)
}

/// Formats a float for CSV: the shortest text that reads back exactly (deterministic).
pub fn f(x: f64) -> String {
    output::num::csv(x)
}

/// A number for a person (report tables): `digits` significant digits, no trailing zeros.
pub fn h(x: f64, digits: usize) -> String {
    output::num::human(x, digits)
}

/// The metadata every job writes.
#[derive(Serialize)]
pub struct Meta<'a, P: Serialize> {
    pub fig: &'a str,
    pub run_id: &'a str,
    pub parameters: P,
    pub seed: u64,
    pub drops: u64,
    pub analysis_variant: &'a str,
    pub elapsed_s: f64,
    pub crate_version: &'a str,
}

/// Writes `dir/meta.json` atomically, numbers tidied to 12 significant digits.
pub fn write_meta<P: Serialize>(dir: &Path, meta: &Meta<'_, P>) -> JobResult<()> {
    Ok(output::write_json(&dir.join("meta.json"), meta)?)
}

/// A job's contribution to REPORT.md.
#[derive(Clone, Debug)]
pub struct JobReport {
    pub fig: &'static str,
    pub title: String,
    /// Markdown body (tables, numbers); images are referenced relative to the report.
    pub body: String,
}

pub fn db_to_lin(db: f64) -> f64 {
    10f64.powf(db / 10.0)
}

/// Thresholds −10, −8, …, 20 dB (16 points).
pub fn thresholds_db() -> Vec<f64> {
    (0..16).map(|i| -10.0 + 2.0 * f64::from(i)).collect()
}
