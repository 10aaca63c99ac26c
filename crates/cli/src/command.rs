//! The command layer of `study` and `merge`: the study machinery ([`crate::study`]) computes,
//! merges and writes tables; this layer adds the default plots ([`crate::plot`]) drawn from
//! those tables and the one-line summaries a person reads. `cargo xtask repro` runs its figures'
//! simulations through [`run_in`].

use crate::plot::default_plots;
use crate::study::{
    PARTS_DIR, PointResult, RunOptions, Shard, ShardRun, Study, StudyFile, compute_shard, merge,
    part_files, results, run_study,
};
use crate::{Error, Result};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The default plots of a merged study in `out` (unless `outputs.plots = false`), drawn from
/// the tables just written, so that a plot shows exactly what the files hold. Returns their
/// stems (each a `.png` and an `.svg`).
///
/// # Errors
/// As [`default_plots`].
pub fn finish(study: &Study, out: &Path) -> Result<Vec<PathBuf>> {
    if study.file().outputs.plots {
        default_plots(out, study)
    } else {
        Ok(Vec::new())
    }
}

/// The final files of a merged study, as a list for a person (`coverage.csv, …, 4 plots`).
fn files_written(study: &Study, plots: usize) -> String {
    let o = &study.file().outputs;
    let mut f = vec!["coverage.csv"];
    if o.rate {
        f.push("rate.csv");
    }
    if o.density.is_some() {
        f.push("density.csv");
    }
    f.push("meta.json");
    let mut s = f.join(", ");
    if plots > 0 {
        let _ = write!(s, ", {plots} plots (PNG + SVG)");
    }
    s
}

/// Runs `study` as `opts` says: the whole study (then merged, with the default plots), or one
/// shard when `opts.shard` was given (never merged, even `--shard 0/1`: a shard's command
/// computes parts only). Returns the summary line.
///
/// # Errors
/// As [`run_study`], [`compute_shard`] and [`finish`].
pub fn run(study: &Study, opts: &RunOptions, shard_given: bool) -> Result<String> {
    let units = |r: &ShardRun| {
        format!(
            "{} units ({} computed, {} from earlier parts)",
            r.units, r.computed, r.present
        )
    };
    if shard_given {
        let r = compute_shard(study, opts)?;
        return Ok(format!(
            "shard {} of study {}: {} → {}; when every shard is done: uavcomp merge {}",
            opts.shard,
            study.id(),
            units(&r),
            opts.out.join(PARTS_DIR).display(),
            opts.out.display()
        ));
    }
    let whole = RunOptions {
        shard: Shard::ALL,
        ..opts.clone()
    };
    let r = run_study(study, &whole)?;
    let plots = finish(study, &opts.out)?;
    Ok(format!(
        "study {}: {} points, {} → {}: {}",
        study.id(),
        study.points().len(),
        units(&r),
        opts.out.display(),
        files_written(study, plots.len())
    ))
}

/// The part files and the output folder that `uavcomp merge INPUTS [--out OUT]` means: each
/// input is a study folder (its `parts/`), a folder of parts, or a part file; the output is
/// `out`, else the study folder of the first input.
///
/// # Errors
/// [`Error::Parts`] if no part file is found (naming where it looked).
pub fn merge_inputs(inputs: &[PathBuf], out: Option<&Path>) -> Result<(Vec<PathBuf>, PathBuf)> {
    let mut files = Vec::new();
    let mut home: Option<PathBuf> = None;
    for p in inputs {
        let (found, folder) = if p.join(PARTS_DIR).is_dir() {
            (part_files(&p.join(PARTS_DIR))?, p.clone())
        } else if p.is_dir() {
            (part_files(p)?, parent(p))
        } else if p.exists() {
            (vec![p.clone()], parent(&parent(p)))
        } else {
            return Err(Error::input(
                p,
                std::io::Error::new(std::io::ErrorKind::NotFound, "no such file or folder"),
            ));
        };
        if found.is_empty() {
            return Err(Error::Parts(format!(
                "{}: no part files (neither {} nor part files p*.toml in it); has a shard of the study run into it?",
                p.display(),
                p.join(PARTS_DIR).display()
            )));
        }
        home.get_or_insert(folder);
        files.extend(found);
    }
    let out = match (out, home) {
        (Some(o), _) => o.to_path_buf(),
        (None, Some(h)) => h,
        (None, None) => {
            return Err(Error::Parts(
                "merge: no part files given (a study folder, its parts/ folder or part files)"
                    .into(),
            ));
        }
    };
    Ok((files, out))
}

/// The folder above `p` (`.` at the top).
fn parent(p: &Path) -> PathBuf {
    match p.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// `uavcomp merge`: merges the parts of `inputs` into `out` (see [`merge_inputs`]), draws the
/// default plots; returns the study, the folder and the summary line.
///
/// # Errors
/// As [`merge_inputs`], [`merge`] and [`finish`].
pub fn merge_command(inputs: &[PathBuf], out: Option<&Path>) -> Result<(Study, PathBuf, String)> {
    let (files, out) = merge_inputs(inputs, out)?;
    let study = merge(&files, &out)?;
    let plots = finish(&study, &out)?;
    let line = format!(
        "merged {} parts of study {} ({} points) → {}: {}",
        files.len(),
        study.id(),
        study.points().len(),
        out.display(),
        files_written(&study, plots.len())
    );
    Ok((study, out, line))
}

/// Runs a study given as a value (not a file) in its own folder `root/<name>-<study id>` (so a
/// changed study never meets another's parts; the folder's `study.toml` holds it), resuming
/// from the parts there, merges it into that folder's files with the default plots and returns
/// the folder and its results ([`results`]). This is how `cargo xtask repro` runs its figures'
/// simulations; `uavcomp study ROOT/NAME-ID/study.toml --out ROOT/NAME-ID --shard i/K` (or
/// `--slurm`) computes the same study's shards elsewhere.
///
/// # Errors
/// As [`Study::new`], [`run_study`] and [`results`].
pub fn run_in(
    file: StudyFile,
    root: &Path,
    name: &str,
    threads: usize,
) -> Result<(PathBuf, Vec<PointResult>)> {
    let study = Study::new(file, root)?;
    let out = root.join(format!("{name}-{}", study.id()));
    run_study(
        &study,
        &RunOptions {
            out: out.clone(),
            shard: Shard::ALL,
            threads,
            quiet: true,
        },
    )?;
    finish(&study, &out)?;
    let (_, results) = results(&out)?;
    Ok((out, results))
}
