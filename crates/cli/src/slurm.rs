//! Slurm: the job-array script of a study (K tasks running `--shard $SLURM_ARRAY_TASK_ID/K`, a
//! merge job after them), its submission, and [`local`], a one-node cluster for tests and CI.

pub mod local;

use crate::study::{PARTS_DIR, STUDY_FILE, Study, claim, missing_shards};
use crate::{Error, Result, write_atomic};
use std::path::{Path, PathBuf};
use std::process::Command;

/// How to run a study on Slurm.
#[derive(Clone, Debug)]
pub struct SlurmOptions {
    /// The study's output folder (absolute in the script). The study itself is copied into it
    /// (`study.toml`, its canonical text) when the scripts are written, and the tasks read that
    /// copy: editing the plan file after submission cannot split a study.
    pub out: PathBuf,
    /// Number of array tasks K.
    pub shards: u64,
    /// CPUs per task (`#SBATCH --cpus-per-task`); each task's rayon pool takes
    /// `$SLURM_CPUS_PER_TASK` on its node (so an `sbatch --cpus-per-task=N` override holds).
    pub cpus_per_task: usize,
    /// `--time` of each task (Slurm's format, e.g. `01:00:00`).
    pub time: String,
    /// `--partition`, if any.
    pub partition: Option<String>,
    /// The `uavcomp` binary the nodes run (default: this one).
    pub exe: PathBuf,
}

fn absolute(p: &Path) -> Result<PathBuf> {
    std::path::absolute(p).map_err(|e| Error::io(p, e))
}

/// `p` quoted for a POSIX shell (single quotes; a single quote inside as `'\''`).
pub fn shell_quote(p: &Path) -> String {
    format!("'{}'", p.display().to_string().replace('\'', "'\\''"))
}

/// The file `dir/tail` quoted for an `#SBATCH --output=` line: sbatch reads double quotes and
/// backslash escapes there (not a shell), and `%` starts a filename pattern, so a literal `%`
/// of `dir` is `%%`; `tail` is a pattern as written (`shard-%a.out`: `%a` = the array index).
fn sbatch_output(dir: &Path, tail: &str) -> String {
    let d = dir
        .display()
        .to_string()
        .replace('\\', "\\\\")
        .replace('"', "\\\"")
        .replace('%', "%%");
    format!("\"{d}/{tail}\"")
}

/// Claims `out` for `study` (its canonical text into `out/study.toml`, which the tasks read),
/// writes `out/slurm/array.sbatch` and `out/slurm/merge.sbatch`; returns their paths.
///
/// # Errors
/// Invalid options; another study's folder; I/O.
pub fn write_scripts(study: &Study, o: &SlurmOptions) -> Result<(PathBuf, PathBuf)> {
    if !(1..=crate::study::MAX_SHARDS).contains(&o.shards) {
        return Err(Error::invalid(
            "shards (--shards)",
            o.shards,
            format!("1 ..= {}", crate::study::MAX_SHARDS),
        ));
    }
    if !(1..=crate::MAX_THREADS).contains(&o.cpus_per_task) {
        return Err(Error::invalid(
            "CPUs per task (--threads)",
            o.cpus_per_task,
            format!("1 ..= {}", crate::MAX_THREADS),
        ));
    }
    let ok_time = !o.time.is_empty()
        && o.time
            .chars()
            .all(|c| c.is_ascii_digit() || c == ':' || c == '-');
    if !ok_time {
        return Err(Error::invalid(
            "time limit (--time)",
            &o.time,
            "Slurm's [D-]HH:MM:SS or minutes",
        ));
    }
    if let Some(p) = &o.partition
        && (p.is_empty()
            || !p
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c)))
    {
        return Err(Error::invalid(
            "partition (--partition)",
            p,
            "letters, digits, _ - .",
        ));
    }
    let (out, exe) = (absolute(&o.out)?, o.exe.clone());
    claim(study, &out)?;
    let plan = out.join(STUDY_FILE);
    let dir = out.join("slurm");
    let partition = o
        .partition
        .as_ref()
        .map(|p| format!("#SBATCH --partition={p}\n"))
        .unwrap_or_default();
    let header = |name: &str, cpus: usize| {
        format!(
            "#!/bin/bash\n#SBATCH --job-name=uavcomp-{name}\n#SBATCH --cpus-per-task={cpus}\n#SBATCH --time={}\n{partition}",
            o.time
        )
    };
    let array = format!(
        "{}#SBATCH --array=0-{}\n#SBATCH --output={}\n# One shard of the study (its copy in the study folder); rerunning a task only computes\n# its missing parts. Its threads: $SLURM_CPUS_PER_TASK.\nexec {} study {} --out {} --shard \"$SLURM_ARRAY_TASK_ID/{}\" --quiet\n",
        header("shard", o.cpus_per_task),
        o.shards - 1,
        sbatch_output(&dir, "shard-%a.out"),
        shell_quote(&exe),
        shell_quote(&plan),
        shell_quote(&out),
        o.shards,
    );
    let merge = format!(
        "{}#SBATCH --output={}\n# Runs after every array task succeeded (--dependency=afterok).\nexec {} merge --out {} {}\n",
        header("merge", 1),
        sbatch_output(&dir, "merge.out"),
        shell_quote(&exe),
        shell_quote(&out),
        shell_quote(&out.join(PARTS_DIR))
    );
    let (a, m) = (dir.join("array.sbatch"), dir.join("merge.sbatch"));
    write_atomic(&a, array.as_bytes())?;
    write_atomic(&m, merge.as_bytes())?;
    Ok((a, m))
}

fn sbatch(args: &[String]) -> Result<String> {
    let out = Command::new("sbatch")
        .arg("--parsable")
        .args(args)
        .output()
        .map_err(|e| Error::Slurm(format!("cannot run sbatch: {e}")))?;
    if !out.status.success() {
        return Err(Error::Slurm(format!(
            "sbatch {} failed: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        )));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let id = text.trim().split(';').next().unwrap_or("").to_string();
    if id.is_empty() || !id.chars().all(|c| c.is_ascii_digit()) {
        return Err(Error::Slurm(format!(
            "sbatch printed no job id: '{}'",
            text.trim()
        )));
    }
    Ok(id)
}

/// Submitted job ids.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Submitted {
    /// The array job (absent if no shard was missing).
    pub array: Option<String>,
    /// The merge job.
    pub merge: String,
    /// The array indices submitted.
    pub shards: Vec<u64>,
}

/// Submits the array (all shards, or with `resume` only those with missing parts) and the merge
/// job with `--dependency=afterok:<array id>`.
///
/// # Errors
/// As [`write_scripts`]; a corrupt part; sbatch failing or absent.
pub fn submit(study: &Study, o: &SlurmOptions, resume: bool) -> Result<Submitted> {
    let (array, merge) = write_scripts(study, o)?;
    let shards: Vec<u64> = if resume {
        missing_shards(study, &o.out, o.shards)?
    } else {
        (0..o.shards).collect()
    };
    let array_id = if shards.is_empty() {
        None
    } else {
        let list = shards
            .iter()
            .map(u64::to_string)
            .collect::<Vec<_>>()
            .join(",");
        Some(sbatch(&[
            format!("--array={list}"),
            array.display().to_string(),
        ])?)
    };
    let mut args = Vec::new();
    if let Some(id) = &array_id {
        args.push(format!("--dependency=afterok:{id}"));
    }
    args.push(merge.display().to_string());
    let merge_id = sbatch(&args)?;
    Ok(Submitted {
        array: array_id,
        merge: merge_id,
        shards,
    })
}

/// The shell command that submits `shards` of the array (all of them when `None`) and the merge
/// job after them, as a person types it (paths quoted).
pub fn submit_command(array: &Path, merge: &Path, shards: Option<&[u64]>) -> String {
    let list = shards.map(|s| {
        format!(
            " --array={}",
            s.iter().map(u64::to_string).collect::<Vec<_>>().join(",")
        )
    });
    format!(
        "id=$(sbatch --parsable{} {}) && sbatch --dependency=afterok:$id {}",
        list.unwrap_or_default(),
        shell_quote(array),
        shell_quote(merge)
    )
}

/// A warning when `shards` exceeds the study's units of work (the extra tasks compute nothing).
pub fn idle_warning(study: &Study, shards: u64) -> Option<String> {
    let units = study.total_units();
    (shards > units).then(|| {
        format!(
            "warning: --shards {shards} exceeds the study's {units} units of work: {} array tasks will have nothing to compute (use --shards {units} or fewer)",
            shards - units
        )
    })
}
