//! A study folder: which study owns it, computing a shard into it (resuming from its parts), and
//! which shards are still missing.
//!
//! A folder belongs to the study whose canonical text its `study.toml` holds. Every command that
//! writes into it (`study`, a shard, `merge --out`, the Slurm scripts) first *claims* it: under
//! the folder's exclusive lock ([`output::FolderLock`]) it compares that file with its own study
//! — the same study goes on, another one is refused before any work, naming what differs — or,
//! in a folder without one, writes it. The lock makes the check and the claim one step, so of two
//! different studies started at once the second refuses at once; it is held only for that step,
//! so the shards of one study (a job array) run side by side.

use super::axes::resolve_axes;
use super::design::{Shard, Study, Task};
use super::merge::merge;
use super::parts::{PARTS_DIR, part_files, read_part, task_of_name, write_part};
use super::plan::StudyFile;
use crate::progress::Progress;
use crate::{Error, Result, write_atomic};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The canonical study a study folder belongs to.
pub const STUDY_FILE: &str = "study.toml";

/// How long a claim waits for another process' claim of the same folder (a claim takes
/// milliseconds; the tasks of a job array may start at once).
const CLAIM_WAIT: Duration = Duration::from_secs(30);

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

/// What a shard run did, in units of work.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShardRun {
    /// Units of the shard.
    pub units: u64,
    /// Units computed now.
    pub computed: u64,
    /// Units found in parts written before (a resumed run).
    pub present: u64,
}

/// Makes `out` the folder of `study` (see the module docs), or refuses.
///
/// # Errors
/// [`Error::Parts`] if `out` belongs to another study (naming what differs) or holds files of
/// one this version cannot read; [`Error::Output`] (busy) if another process holds the lock
/// longer than a claim takes; I/O.
pub fn claim(study: &Study, out: &Path) -> Result<()> {
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let holder = format!(
        "uavcomp (pid {}) claiming it for study {}",
        std::process::id(),
        study.id()
    );
    let _lock = output::FolderLock::acquire_within(out, &holder, CLAIM_WAIT)?;
    let file = out.join(STUDY_FILE);
    match std::fs::read_to_string(&file) {
        Ok(text) if text == study.canonical() => Ok(()),
        Ok(text) => {
            let theirs = StudyFile::parse(&text, &file)
                .and_then(|f| resolve_axes(f, &file))
                .map_err(|e| {
                    Error::Parts(format!(
                        "{} holds a study.toml that is not a study this version reads ({e}): use a new --out folder",
                        out.display()
                    ))
                })?
                .0;
            let diffs = study.file().differences(
                &theirs,
                &study.origin().display().to_string(),
                &file.display().to_string(),
            );
            if diffs.is_empty() {
                // The same study in another layout (written by hand): ours is canonical.
                return write_atomic(&file, study.canonical().as_bytes());
            }
            Err(Error::Parts(format!(
                "{} belongs to another study (id {}, this one is {}); nothing was computed. What differs:\n  {}\nUse a new --out folder, or delete {} to start over",
                out.display(),
                crate::fnv1a64(theirs.canonical()?.as_bytes()),
                study.id(),
                diffs.join("\n  "),
                out.display()
            )))
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            check_unclaimed(study, out)?;
            write_atomic(&file, study.canonical().as_bytes())
        }
        Err(e) => Err(Error::io(&file, e)),
    }
}

/// A folder without `study.toml` may hold a merged study (`meta.json`) or parts written by
/// another program: refused unless they are this study's.
fn check_unclaimed(study: &Study, out: &Path) -> Result<()> {
    let meta = out.join("meta.json");
    if meta.exists() {
        let text = std::fs::read_to_string(&meta).map_err(|e| Error::io(&meta, e))?;
        let id = serde_json::from_str::<serde_json::Value>(&text)
            .ok()
            .and_then(|v| v.get("study_id")?.as_str().map(str::to_string));
        if id.as_deref() != Some(study.id()) {
            return Err(Error::Parts(format!(
                "{} holds the results of another study ({} has study id {}, this one is {}): use a new --out folder",
                out.display(),
                meta.display(),
                id.as_deref().unwrap_or("none"),
                study.id()
            )));
        }
    }
    if let Some(first) = part_files(&out.join(PARTS_DIR))?.first() {
        let part = read_part(first).map_err(|e| {
            Error::Parts(format!(
                "{} holds parts this study cannot use ({e}): use a new --out folder",
                out.display()
            ))
        })?;
        if part.study_id != study.id() {
            return Err(Error::Parts(format!(
                "{} belongs to study {}, not {} (this study): use a new --out folder",
                first.display(),
                part.study_id,
                study.id()
            )));
        }
    }
    Ok(())
}

/// The unit ranges the parts in `out` hold, per point, for the points `wanted` accepts; every
/// such part checked (checksum, name, study). Parts of any shard layout count.
fn present(
    study: &Study,
    out: &Path,
    wanted: impl Fn(usize) -> bool,
) -> Result<BTreeMap<usize, Vec<(u64, u64)>>> {
    let mut have: BTreeMap<usize, Vec<(u64, u64)>> = BTreeMap::new();
    for f in part_files(&out.join(PARTS_DIR))? {
        let Some(t) = task_of_name(&f).filter(|t| wanted(t.point)) else {
            continue;
        };
        let part = read_part(&f)?;
        if part.study_id != study.id() {
            return Err(Error::Parts(format!(
                "{} belongs to study {}, not {} (this study)",
                f.display(),
                part.study_id,
                study.id()
            )));
        }
        have.entry(t.point).or_default().push((t.first, t.end));
    }
    for v in have.values_mut() {
        v.sort_unstable();
    }
    Ok(have)
}

/// The units of `t` that none of `have` (sorted unit ranges of its point) holds, as tasks.
fn gaps(t: Task, have: &[(u64, u64)]) -> Vec<Task> {
    let mut out = Vec::new();
    let mut at = t.first;
    for &(a, b) in have {
        if at >= t.end {
            break;
        }
        if b <= at {
            continue;
        }
        if a > at {
            out.push(Task {
                point: t.point,
                first: at,
                end: a.min(t.end),
            });
        }
        at = at.max(b);
    }
    if at < t.end {
        out.push(Task {
            point: t.point,
            first: at,
            end: t.end,
        });
    }
    out
}

/// The tasks of `shard` still to compute, given the unit ranges `have` present per point: the
/// units no part holds (whatever layout wrote the parts). Returns the shard's units too.
fn todo(study: &Study, shard: Shard, have: &BTreeMap<usize, Vec<(u64, u64)>>) -> (u64, Vec<Task>) {
    let tasks = study.tasks(shard);
    let units: u64 = tasks.iter().map(|t| t.end - t.first).sum();
    let todo = tasks
        .into_iter()
        .flat_map(|t| gaps(t, have.get(&t.point).map_or(&[][..], Vec::as_slice)))
        .collect();
    (units, todo)
}

/// The points that `shard`'s tasks touch (none for a shard without units).
fn touched(study: &Study, shard: Shard) -> Option<std::ops::RangeInclusive<usize>> {
    let tasks = study.tasks(shard);
    Some(tasks.first()?.point..=tasks.last()?.point)
}

/// Computes `opts.shard` of `study` into `opts.out` (claimed first): every unit of the shard
/// that no part there holds; parts already there (of any shard layout) are checked (checksum,
/// study) and kept, so a rerun resumes. Never merges.
///
/// # Errors
/// Another study's folder, a corrupt part (named), computation or I/O failures.
pub fn compute_shard(study: &Study, opts: &RunOptions) -> Result<ShardRun> {
    claim(study, &opts.out)?;
    let pool = crate::pool(opts.threads)?;
    let points = touched(study, opts.shard);
    let have = present(study, &opts.out, |p| {
        points.as_ref().is_some_and(|r| r.contains(&p))
    })?;
    let (units, todo) = todo(study, opts.shard, &have);
    let computed: u64 = todo.iter().map(|t| t.end - t.first).sum();
    let name = if opts.shard == Shard::ALL {
        format!("study {}", study.id())
    } else {
        format!("shard {}", opts.shard)
    };
    let progress = Progress::new(&name, computed, opts.quiet);
    let parts = opts.out.join(PARTS_DIR);
    for t in todo {
        let part = pool.install(|| study.compute(t, &|n| progress.add(n)))?;
        write_part(&parts.join(t.file_name()), &part)?;
    }
    progress.finish();
    Ok(ShardRun {
        units,
        computed,
        present: units - computed,
    })
}

/// Runs `opts.shard` of `study` ([`compute_shard`]), then, for [`Shard::ALL`], merges the parts
/// into the folder's tables ([`merge`]; the command layer adds the plots).
///
/// # Errors
/// As [`compute_shard`] and [`merge`].
pub fn run_study(study: &Study, opts: &RunOptions) -> Result<ShardRun> {
    let run = compute_shard(study, opts)?;
    if opts.shard == Shard::ALL {
        merge(&part_files(&opts.out.join(PARTS_DIR))?, &opts.out)?;
    }
    Ok(run)
}

/// The shards of `count` whose parts are not all present in `out/parts`.
///
/// # Errors
/// A present part that is corrupt or another study's (named).
pub fn missing_shards(study: &Study, out: &Path, count: u64) -> Result<Vec<u64>> {
    let have = present(study, out, |_| true)?;
    Ok((0..count)
        .filter(|&i| !todo(study, Shard { index: i, count }, &have).1.is_empty())
        .collect())
}
