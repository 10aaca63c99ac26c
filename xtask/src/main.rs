//! `cargo xtask` — automation for uavcomp in plain Rust.
//!
//! * `cargo xtask repro [--fig figN]… [--quick|--full] [--drops N] [--seed S] [--out DIR] [--jobs K]`
//!   reproduces the paper's figures (CSV + JSON metadata + PNG/SVG) and writes DIR/REPORT.md;
//! * `cargo xtask eval …` evaluates one scenario, analysis beside simulation (`uavcomp eval`);
//! * `cargo xtask slurm up|down` starts and stops a one-node Slurm cluster on this machine;
//! * `cargo xtask scan-corners [--random N] [--rate]` times the exact analysis over the corners of
//!   its accepted domain (the slow-corner table of `docs/performance.md`).

// A binary has no public API: `pub` here only crosses modules.
#![allow(unreachable_pub, missing_docs)]
// Results travel as (job index, result) tuples collected in job order; naming each is noise.
#![allow(clippy::type_complexity)]

mod common;
mod eval;
mod figs;
mod scan;
mod slurm;

use clap::{Parser, Subcommand};
use common::{Ctx, JobReport};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::Instant;

#[derive(Parser)]
#[command(
    name = "xtask",
    about = "uavcomp automation: reproduce the paper, evaluate scenarios"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Reproduce every figure of the paper (or those given with --fig).
    Repro(ReproArgs),
    /// Evaluate one scenario: analysis beside simulation.
    Eval(Box<eval::EvalArgs>),
    /// Start (`up`) or stop (`down`) a one-node Slurm cluster on this machine (root).
    Slurm(slurm::SlurmArgs),
    /// Time the exact analysis over the corners of its accepted domain (scan.csv, scan.md).
    ScanCorners(scan::ScanArgs),
}

#[derive(clap::Args, Clone)]
struct ReproArgs {
    /// Figures to produce (default: all). Repeatable: --fig fig8 --fig fig9.
    #[arg(long = "fig")]
    figs: Vec<String>,
    /// Quick budgets (the default).
    #[arg(long, conflicts_with = "full")]
    quick: bool,
    /// Paper-scale budgets (≥ 10⁶ drops per curve).
    #[arg(long)]
    full: bool,
    /// Override the drops of every Monte Carlo curve.
    #[arg(long)]
    drops: Option<u64>,
    /// Seed (default fixed).
    #[arg(long, default_value_t = 20240101)]
    seed: u64,
    /// Output folder.
    #[arg(long, default_value = "target/repro")]
    out: PathBuf,
    /// Concurrent jobs, each in its own 2-thread rayon pool.
    #[arg(long, default_value_t = 1)]
    jobs: usize,
    /// Also write each figure's layout (what was drawn where, `figN.layout.json`) for checks.
    #[arg(long, hide = true)]
    layout: bool,
}

fn fail(msg: &str) -> ! {
    eprintln!("error: {msg}");
    std::process::exit(2);
}

/// The budget line of the report.
fn budget(a: &ReproArgs) -> String {
    match a.drops {
        Some(d) => format!("{d} drops per curve"),
        None if a.full => "full".into(),
        None => "quick".into(),
    }
}

/// REPORT.md: the run id first, then one section per job in job order (those finished so far
/// when `interrupted`).
fn report_text(
    a: &ReproArgs,
    run: &output::RunId,
    selected: &[&figs::Job],
    results: &[(usize, Result<JobReport, String>)],
    elapsed_s: f64,
    interrupted: bool,
) -> String {
    let mut results: Vec<&(usize, Result<JobReport, String>)> = results.iter().collect();
    results.sort_by_key(|r| r.0);
    let mut report = format!(
        "# uavcomp — reproduction report\n\nRun `{run}`: seed {}, budget {}, {} job(s) in parallel, {} s in all. Every file in this folder was written by this run. Every deviation from the printed paper is derived and quantified in `docs/errata.md` of the repository; modelling choices are in `docs/model.md`.\n\n",
        a.seed,
        budget(a),
        a.jobs,
        common::h(elapsed_s, 3),
    );
    if interrupted {
        let done: Vec<&str> = results
            .iter()
            .filter(|r| r.1.is_ok())
            .map(|r| selected[r.0].name)
            .collect();
        let missing: Vec<&str> = selected
            .iter()
            .enumerate()
            .filter(|(i, _)| !results.iter().any(|r| r.0 == *i && r.1.is_ok()))
            .map(|(_, j)| j.name)
            .collect();
        let _ = write!(
            report,
            "**INCOMPLETE: this run was interrupted.** Complete: {}. Missing: {}.\n\n",
            if done.is_empty() {
                "none".into()
            } else {
                done.join(", ")
            },
            missing.join(", ")
        );
    }
    for (i, r) in results {
        let name = selected[*i].name;
        match r {
            Ok(rep) => {
                let _ = write!(report, "## {} — {}\n\n{}\n", rep.fig, rep.title, rep.body);
            }
            Err(e) => {
                let _ = write!(report, "## {name} — FAILED\n\n{e}\n\n");
            }
        }
    }
    report
}

fn repro(a: &ReproArgs) {
    let _ = a.quick;
    let selected: Vec<&'static figs::Job> = if a.figs.is_empty() {
        figs::JOBS.iter().collect()
    } else {
        a.figs
            .iter()
            .map(|n| {
                figs::JOBS.iter().find(|j| j.name == n).unwrap_or_else(|| {
                    fail(&format!(
                        "unknown figure '{n}'; known: {}",
                        figs::JOBS
                            .iter()
                            .map(|j| j.name)
                            .collect::<Vec<_>>()
                            .join(", ")
                    ))
                })
            })
            .collect()
    };
    if a.jobs == 0 {
        fail("--jobs must be >= 1");
    }
    if a.drops == Some(0) {
        fail("--drops must be >= 1");
    }
    let run = output::RunId::new();
    let members: Vec<&str> = figs::JOBS.iter().map(|j| j.name).collect();
    let command = std::env::args().skip(1).collect::<Vec<_>>().join(" ");
    let dir = match output::RunDir::open(&a.out, &run, &members, &format!("xtask {command}")) {
        Ok(d) => Arc::new(d),
        Err(e) => fail(&e.to_string()),
    };
    if let Some(old) = dir.stale_lock() {
        eprintln!(
            "note: {} was locked by a run that is no longer running ({old}); its files were removed",
            a.out.display()
        );
    }
    eprintln!("run {run} into {}", a.out.display());
    let t0 = Instant::now();
    let results: Arc<Mutex<Vec<(usize, Result<JobReport, String>)>>> =
        Arc::new(Mutex::new(Vec::new()));
    // Set when the run starts to end (normally or by a signal): the other path then stands back.
    let ending = Arc::new(Mutex::new(false));
    {
        let (dir, results, ending) = (dir.clone(), results.clone(), ending.clone());
        let selected = selected.clone();
        let args = a.clone();
        let installed = ctrlc::set_handler(move || {
            let mut e = ending
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            if *e {
                return;
            }
            *e = true;
            // No write starts after this, and those under way have finished.
            output::interrupt::close();
            let res = results
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            let report = report_text(
                &args,
                dir.run(),
                &selected,
                &res,
                t0.elapsed().as_secs_f64(),
                true,
            );
            match dir.interrupted(&report, "Ctrl-C or SIGTERM") {
                Ok(()) => eprintln!(
                    "interrupted: {} holds the complete figures and an INCOMPLETE marker",
                    dir.root().display()
                ),
                Err(err) => eprintln!("interrupted; could not write the report: {err}"),
            }
            std::process::exit(130);
        });
        if let Err(e) = installed {
            eprintln!(
                "note: no Ctrl-C handler ({e}); an interrupted run leaves its INCOMPLETE marker"
            );
        }
    }
    let queue = Mutex::new(
        selected
            .iter()
            .enumerate()
            .collect::<std::collections::VecDeque<_>>(),
    );
    std::thread::scope(|s| {
        for _ in 0..a.jobs.min(selected.len()) {
            s.spawn(|| {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(2)
                    .build()
                    .expect("thread pool");
                let next = || queue.lock().expect("queue").pop_front();
                while let Some((i, job)) = next() {
                    let t = Instant::now();
                    eprintln!("{}: started ({})", job.name, job.what);
                    let r = run_job(&dir, job, a, &pool);
                    eprintln!(
                        "{}: {} in {:.1} s",
                        job.name,
                        if r.is_ok() { "finished" } else { "FAILED" },
                        t.elapsed().as_secs_f64()
                    );
                    results.lock().expect("results").push((i, r));
                }
            });
        }
    });
    let mut e = ending
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    if *e {
        // A signal came first: its handler writes the report and exits.
        drop(e);
        loop {
            std::thread::park();
        }
    }
    *e = true;
    let results = results.lock().expect("results").clone();
    let report = report_text(
        a,
        &run,
        &selected,
        &results,
        t0.elapsed().as_secs_f64(),
        false,
    );
    if let Err(err) = dir.finish(&report) {
        fail(&format!("cannot finish the run: {err}"));
    }
    eprintln!(
        "wrote {} (run {run}, {:.1} s)",
        a.out.join(output::REPORT_FILE).display(),
        t0.elapsed().as_secs_f64()
    );
    let failed: Vec<&str> = results
        .iter()
        .filter(|r| r.1.is_err())
        .map(|r| selected[r.0].name)
        .collect();
    if !failed.is_empty() {
        eprintln!("error: failed jobs: {}", failed.join(", "));
        std::process::exit(1);
    }
}

/// One job in its staging folder, renamed into place whole when it succeeds.
fn run_job(
    dir: &output::RunDir,
    job: &figs::Job,
    a: &ReproArgs,
    pool: &rayon::ThreadPool,
) -> Result<JobReport, String> {
    let stage = dir.stage(job.name).map_err(|e| e.to_string())?;
    let ctx = Ctx {
        dir: stage.path().to_path_buf(),
        seed: a.seed,
        full: a.full,
        drops: a.drops,
        run_id: dir.run().to_string(),
        studies: dir.root().join("studies"),
        layout: a.layout,
    };
    let rep = pool
        .install(|| (job.run)(&ctx))
        .map_err(|e| e.to_string())?;
    stage.commit().map_err(|e| e.to_string())?;
    Ok(rep)
}

fn main() {
    let cli = Cli::parse();
    match cli.cmd {
        Cmd::Repro(a) => repro(&a),
        Cmd::Eval(a) => eval::eval(&a),
        Cmd::Slurm(a) => slurm::slurm(&a),
        Cmd::ScanCorners(a) => scan::scan(&a),
    }
}
