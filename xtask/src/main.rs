//! `cargo xtask` — automation for uavcomp in plain Rust.
//!
//! * `cargo xtask repro [--fig figN]… [--quick|--full] [--drops N] [--seed S] [--out DIR] [--jobs K]`
//!   reproduces the paper's figures (CSV + JSON metadata + PNG/SVG) and writes DIR/REPORT.md;
//! * `cargo xtask eval …` evaluates one scenario, analysis beside simulation (`uavcomp eval`);
//! * `cargo xtask slurm up|down` starts and stops a one-node Slurm cluster on this machine.

// A binary has no public API: `pub` here only crosses modules.
#![allow(unreachable_pub, missing_docs)]

mod common;
mod eval;
mod figs;
mod plot;
mod slurm;

use clap::{Parser, Subcommand};
use common::{Ctx, JobReport};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::Mutex;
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
}

#[derive(clap::Args)]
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
}

fn fail(msg: &str) -> ! {
    eprintln!("error: {msg}");
    std::process::exit(2);
}

fn repro(a: &ReproArgs) {
    let _ = a.quick;
    let selected: Vec<&figs::Job> = if a.figs.is_empty() {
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
    let ctx = Ctx {
        out: a.out.clone(),
        seed: a.seed,
        full: a.full,
        drops: a.drops,
    };
    if let Err(e) = std::fs::create_dir_all(&ctx.out) {
        fail(&format!("cannot create {}: {e}", ctx.out.display()));
    }
    let t0 = Instant::now();
    let queue = Mutex::new(
        selected
            .iter()
            .enumerate()
            .collect::<std::collections::VecDeque<_>>(),
    );
    let results: Mutex<Vec<(usize, Result<JobReport, String>)>> = Mutex::new(Vec::new());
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
                    let r = pool.install(|| (job.run)(&ctx)).map_err(|e| e.to_string());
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
    let mut results = results.into_inner().expect("results");
    results.sort_by_key(|r| r.0);
    let mut report = format!(
        "# uavcomp — reproduction report\n\nSeed {}, budget {}, {} job(s) in parallel, {:.1} s in all. Every deviation from the printed paper is derived and quantified in `docs/errata.md` of the repository; modelling choices are in `docs/model.md`.\n\n",
        a.seed,
        if a.drops.is_some() {
            format!("{} drops per curve", a.drops.unwrap_or(0))
        } else if a.full {
            "full".into()
        } else {
            "quick".into()
        },
        a.jobs,
        t0.elapsed().as_secs_f64()
    );
    let mut failed = Vec::new();
    for (i, r) in &results {
        let name = selected[*i].name;
        match r {
            Ok(rep) => {
                let _ = write!(report, "## {} — {}\n\n{}\n", rep.fig, rep.title, rep.body);
            }
            Err(e) => {
                let _ = write!(report, "## {name} — FAILED\n\n{e}\n\n");
                failed.push(name);
            }
        }
    }
    if let Err(e) = std::fs::write(ctx.out.join("REPORT.md"), report) {
        fail(&format!("cannot write the report: {e}"));
    }
    eprintln!(
        "wrote {} ({:.1} s)",
        ctx.out.join("REPORT.md").display(),
        t0.elapsed().as_secs_f64()
    );
    if !failed.is_empty() {
        eprintln!("error: failed jobs: {}", failed.join(", "));
        std::process::exit(1);
    }
}

fn main() {
    let cli = Cli::parse();
    match cli.cmd {
        Cmd::Repro(a) => repro(&a),
        Cmd::Eval(a) => eval::eval(&a),
        Cmd::Slurm(a) => slurm::slurm(&a),
    }
}
