//! `uavcomp`: evaluate a scenario, run (sharded, resumable) parameter studies, merge and plot
//! them, submit them to Slurm, and optimise a network design. Exit code 0 on success, 2 on bad input, 1 on environment failures.

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use std::path::PathBuf;
use uavcomp_cli::eval::{EvalArgs, eval_and_print};
use uavcomp_cli::optimize::{OptimizeOptions, Plan, run};
use uavcomp_cli::plot::{Output, PlotSpec, default_stem, plot};
use uavcomp_cli::slurm::{SlurmOptions, idle_warning, submit, submit_command, write_scripts};
use uavcomp_cli::study::{
    RunOptions, Shard, Study, errors_summary, missing_shards, recorded_errors,
};
use uavcomp_cli::{Error, Result, command};

#[derive(Parser)]
#[command(
    name = "uavcomp",
    version,
    about = "UAV CoMP networks: scenarios, studies, Slurm"
)]
struct Cli {
    #[command(subcommand)]
    cmd: Cmd,
}

#[derive(Subcommand)]
enum Cmd {
    /// Evaluate one scenario: analysis beside simulation.
    Eval(Box<EvalArgs>),
    /// Run a study file (all of it, one shard, or as a Slurm job array).
    Study(StudyArgs),
    /// Merge a study's parts (its folder, its parts/ folder or part files) into its final files.
    Merge(MergeArgs),
    /// Plot a merged study's output against a swept axis (PNG + SVG).
    Plot(PlotArgs),
    /// Find the design (height, density, k, power, antennas) that optimises an objective
    /// under constraints, verified at the optimum (see docs/design.md).
    Optimize(OptimizeArgs),
}

#[derive(clap::Args)]
struct OptimizeArgs {
    /// The problem file (TOML; see docs/design.md).
    plan: PathBuf,
    /// Output folder (owned by this run: optimum.json, CSVs, plots, REPORT.md).
    #[arg(long)]
    out: PathBuf,
    /// Threads (1 ..= 1024) [default: the machine's CPUs]; the results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// No progress output.
    #[arg(long)]
    quiet: bool,
}

fn optimize_cmd(a: &OptimizeArgs) -> Result<()> {
    let plan = Plan::from_file(&a.plan)?;
    let threads = a
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, std::num::NonZero::get));
    let r = run(
        &plan,
        &OptimizeOptions {
            out: a.out.clone(),
            threads,
            quiet: a.quiet,
        },
    )?;
    let at: Vec<String> = r
        .variables
        .iter()
        .map(|v| {
            format!("{} = {} {}", v.name, v.value, v.unit)
                .trim_end()
                .to_string()
        })
        .collect();
    println!(
        "{}{} {} = {} at {} ({} evaluations); wrote {}",
        if r.feasible { "" } else { "infeasible: " },
        r.objective.sense,
        r.objective.label,
        r.objective.value,
        at.join(", "),
        r.optimizer.evaluations,
        a.out.join("optimum.json").display()
    );
    Ok(())
}

#[derive(clap::Args)]
#[allow(clippy::struct_excessive_bools)] // independent command-line switches
struct PlotArgs {
    /// A merged study folder (the `--out` of `uavcomp study`: coverage.csv, rate.csv, meta.json).
    dir: PathBuf,
    /// The output: coverage (at each threshold), rate, or density (x·f(x) of S, I and the SIR
    /// against the bin centres, a panel per quantity; needs `[outputs.density]`).
    #[arg(long, default_value = "coverage")]
    y: String,
    /// The x axis: a numeric swept axis, or `threshold` [default: threshold for coverage, the
    /// first numeric axis for the rate; always the bin centre `x` for a density].
    #[arg(long)]
    x: Option<String>,
    /// One panel per value of this axis (at most 12 values).
    #[arg(long)]
    facet: Option<String>,
    /// One curve per value of this axis (at most 10 values).
    #[arg(long)]
    curves: Option<String>,
    /// Hold another axis at a value, e.g. `--at k=2 --at threshold=0` [default: first value].
    #[arg(long, value_name = "AXIS=VALUE")]
    at: Vec<String>,
    /// Only the analysis variants.
    #[arg(long, conflicts_with = "simulation_only")]
    analysis_only: bool,
    /// Only the simulation.
    #[arg(long)]
    simulation_only: bool,
    /// File stem: writes STEM.png and STEM.svg [default: DIR/plot-<y>-<x>[-by-<facet>][-per-<curves>]].
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(clap::Args)]
#[allow(clippy::struct_excessive_bools)] // independent command-line switches
struct StudyArgs {
    /// The study file (TOML; see docs/studies.md).
    plan: PathBuf,
    /// Output folder (owned by this study; parts in DIR/parts).
    #[arg(long)]
    out: PathBuf,
    /// Compute only shard i of K (0-based), e.g. `--shard 3/8`; no merge (`uavcomp merge DIR`
    /// when every shard is done), even for `--shard 0/1`.
    #[arg(long)]
    shard: Option<String>,
    /// Threads (1 ..= 1024) [default: $SLURM_CPUS_PER_TASK inside a Slurm job, else the
    /// machine's CPUs]; with --slurm: the CPUs per task [default 1].
    #[arg(long)]
    threads: Option<usize>,
    /// No progress output.
    #[arg(long)]
    quiet: bool,
    /// Write a Slurm job array (DIR/slurm/array.sbatch) and its merge job instead of running.
    #[arg(long)]
    slurm: bool,
    /// With --slurm: submit them (sbatch).
    #[arg(long, requires = "slurm")]
    submit: bool,
    /// With --slurm: only the shards whose parts are missing (submitted with --submit, else
    /// listed with the command that submits them).
    #[arg(long, requires = "slurm")]
    resume: bool,
    /// With --slurm: number of array tasks K (1 ..= 100000) [default 4].
    #[arg(long, requires = "slurm")]
    shards: Option<u64>,
    /// With --slurm: time limit per task.
    #[arg(long, default_value = "01:00:00")]
    time: String,
    /// With --slurm: partition.
    #[arg(long)]
    partition: Option<String>,
    /// With --slurm: the uavcomp binary the nodes run [default: this one].
    #[arg(long)]
    exe: Option<PathBuf>,
}

#[derive(clap::Args)]
struct MergeArgs {
    /// A study folder (DIR: its DIR/parts), folders of part files or part files.
    #[arg(required = true)]
    parts: Vec<PathBuf>,
    /// Where the final files go (claimed for the parts' study: another study's folder is
    /// refused) [default: the study folder of the first input].
    #[arg(long)]
    out: Option<PathBuf>,
}

/// The threads of a run: `--threads`, else `$SLURM_CPUS_PER_TASK` (a Slurm task's CPUs), else
/// this machine's CPUs.
fn threads(given: Option<usize>) -> Result<usize> {
    if let Some(t) = given {
        return Ok(t);
    }
    if let Ok(v) = std::env::var("SLURM_CPUS_PER_TASK") {
        return v.trim().parse::<usize>().map_err(|_| {
            Error::invalid(
                "SLURM_CPUS_PER_TASK (environment)",
                format!("'{v}'"),
                "a number of CPUs 1 ..= 1024 (or pass --threads)",
            )
        });
    }
    Ok(std::thread::available_parallelism().map_or(1, std::num::NonZero::get))
}

fn study(a: &StudyArgs) -> Result<()> {
    let study = Study::from_file(&a.plan)?;
    if a.slurm {
        return slurm(a, &study);
    }
    let shard = match &a.shard {
        Some(s) => s.parse::<Shard>()?,
        None => Shard::ALL,
    };
    let opts = RunOptions {
        out: a.out.clone(),
        shard,
        threads: threads(a.threads)?,
        quiet: a.quiet,
    };
    let line = command::run(&study, &opts, a.shard.is_some())?;
    if a.shard.is_none() {
        // The study finished (exit 0) even where an analysis failed at a point: say so at the
        // end, where a person looks, not only in meta.json.
        report_errors(&study, &a.out)?;
    }
    println!("{line}");
    Ok(())
}

/// `study --slurm`: the scripts (with `--submit` submitted; with `--resume` only the missing
/// shards).
fn slurm(a: &StudyArgs, study: &Study) -> Result<()> {
    if a.shard.is_some() {
        return Err(Error::invalid(
            "--shard",
            "with --slurm",
            "absent: the array gives each task its shard",
        ));
    }
    let exe = match &a.exe {
        Some(e) => e.clone(),
        None => std::env::current_exe().map_err(|e| Error::io("current executable", e))?,
    };
    let o = SlurmOptions {
        out: a.out.clone(),
        shards: a.shards.unwrap_or(4),
        cpus_per_task: a.threads.unwrap_or(1),
        time: a.time.clone(),
        partition: a.partition.clone(),
        exe,
    };
    if let Some(w) = idle_warning(study, o.shards) {
        eprintln!("{w}");
    }
    if a.submit {
        let s = submit(study, &o, a.resume)?;
        let shards: Vec<String> = s.shards.iter().map(u64::to_string).collect();
        println!(
            "array job {} (shards {}), merge job {}",
            s.array.as_deref().unwrap_or("none"),
            if shards.is_empty() {
                "none missing".into()
            } else {
                shards.join(",")
            },
            s.merge
        );
        return Ok(());
    }
    let (array, merge) = write_scripts(study, &o)?;
    println!("wrote {} and {}", array.display(), merge.display());
    if a.resume {
        let missing = missing_shards(study, &o.out, o.shards)?;
        if missing.is_empty() {
            println!(
                "no shard is missing (of {}); merge with: sbatch {}",
                o.shards,
                uavcomp_cli::slurm::shell_quote(&merge)
            );
        } else {
            let list: Vec<String> = missing.iter().map(u64::to_string).collect();
            println!("missing shards: {} (of {})", list.join(","), o.shards);
            println!("submit: {}", submit_command(&array, &merge, Some(&missing)));
        }
    } else {
        println!("submit: {}", submit_command(&array, &merge, None));
    }
    Ok(())
}

/// Prints the analysis errors `out/meta.json` recorded (count and the first few) on stderr.
fn report_errors(study: &Study, out: &std::path::Path) -> Result<()> {
    if let Some(s) = errors_summary(study, &recorded_errors(out)?) {
        eprintln!("{s}");
    }
    Ok(())
}

fn merge_cmd(a: &MergeArgs) -> Result<()> {
    let (study, out, line) = command::merge_command(&a.parts, a.out.as_deref())?;
    // A Slurm merge job's log is where a person looks: the same summary as `uavcomp study`.
    report_errors(&study, &out)?;
    println!("{line}");
    Ok(())
}

fn plot_cmd(a: &PlotArgs) -> Result<()> {
    let mut spec = PlotSpec::new(a.y.parse::<Output>()?);
    spec.x.clone_from(&a.x);
    spec.facet.clone_from(&a.facet);
    spec.curves.clone_from(&a.curves);
    spec.analysis = !a.simulation_only;
    spec.simulation = !a.analysis_only;
    for at in &a.at {
        let (k, v) = at
            .split_once('=')
            .ok_or_else(|| Error::invalid("--at", format!("'{at}'"), "AXIS=VALUE, e.g. k=2"))?;
        spec.at.push((k.trim().to_string(), v.trim().to_string()));
    }
    let stem = a.out.clone().unwrap_or_else(|| default_stem(&a.dir, &spec));
    plot(&a.dir, &spec, &stem)?;
    println!(
        "wrote {} and {}",
        stem.with_extension("png").display(),
        stem.with_extension("svg").display()
    );
    Ok(())
}

/// The command line, every option that takes a value accepting negative numbers (`--alpha -3`
/// reaches the model's range check instead of clap's "unexpected argument").
fn command_line() -> clap::Command {
    fn negatives(c: clap::Command) -> clap::Command {
        c.mut_args(|a| {
            if a.get_action().takes_values() {
                a.allow_negative_numbers(true)
            } else {
                a
            }
        })
        .mut_subcommands(negatives)
    }
    negatives(Cli::command())
}

fn main() {
    let cli = match Cli::from_arg_matches(&command_line().get_matches()) {
        Ok(c) => c,
        Err(e) => e.exit(),
    };
    let r = match &cli.cmd {
        Cmd::Eval(a) => eval_and_print(a),
        Cmd::Study(a) => study(a),
        Cmd::Merge(a) => merge_cmd(a),
        Cmd::Plot(a) => plot_cmd(a),
        Cmd::Optimize(a) => optimize_cmd(a),
    };
    if let Err(e) = r {
        eprintln!("error: {e}");
        std::process::exit(e.exit_code());
    }
}
