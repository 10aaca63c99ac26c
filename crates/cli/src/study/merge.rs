//! Merging parts: every part checked (checksum, name, study), all of one study, each point's
//! units covered exactly once and folded in chunk order, then the tables written. Merging only
//! writes tables; the command layer draws the default plots from them.

use super::compute::AnalysisResult;
use super::design::Study;
use super::folder::{STUDY_FILE, claim};
use super::parts::{PARTS_DIR, Part, part_files, read_part};
use super::tables::write_outputs;
use crate::engine::{Run, fold};
use crate::{Error, Result};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One point's results: its analyses and its merged simulation (if the study simulates).
pub type PointResult = (Vec<AnalysisResult>, Option<uavcomp::montecarlo::Estimate>);

/// Merges part files (any order, any shard layout) into `out`'s `coverage.csv`, `rate.csv`
/// (if wanted), `density.csv` (if wanted) and `meta.json`, written atomically, after claiming
/// `out` for the parts' study (a folder of another study is refused, as `study` refuses it).
/// Returns the study the parts belong to.
///
/// # Errors
/// Corrupt parts, parts of different studies, gaps, overlaps (each naming the files); another
/// study's folder; I/O.
pub fn merge(files: &[PathBuf], out: &Path) -> Result<Study> {
    let (study, results) = merged(files, folder_id(out).as_deref())?;
    claim(&study, out)?;
    write_outputs(&study, &results, out)?;
    Ok(study)
}

/// The study folder `out`'s results, in point order: every part of `out/parts` folded as
/// [`merge`] folds them (so the estimates are the bits behind its tables). For programs that
/// use the estimates themselves (`cargo xtask repro`'s figures).
///
/// # Errors
/// As [`merge`]: missing units, corrupt parts, parts of another study.
pub fn results(out: &Path) -> Result<(Study, Vec<PointResult>)> {
    let dir = out.join(PARTS_DIR);
    let files = part_files(&dir)?;
    if files.is_empty() {
        return Err(Error::Parts(format!(
            "{}: no part files (has the study run into {}?)",
            dir.display(),
            out.display()
        )));
    }
    merged(&files, folder_id(out).as_deref())
}

/// The id of the study a folder belongs to (its `study.toml`), if it has one.
fn folder_id(out: &Path) -> Option<String> {
    let text = std::fs::read_to_string(out.join(STUDY_FILE)).ok()?;
    Some(crate::fnv1a64(text.as_bytes()))
}

/// Reads, checks and folds `files` (each path once). Parts of more than one study are refused,
/// naming a part that is not of the reference study: `folder`'s (the id of the folder being
/// merged into, if it is among the parts' studies), else the first part's.
pub(super) fn merged(files: &[PathBuf], folder: Option<&str>) -> Result<(Study, Vec<PointResult>)> {
    let mut files: Vec<&PathBuf> = files.iter().collect();
    files.sort();
    files.dedup();
    let Some(first) = files.first() else {
        return Err(Error::Parts(
            "merge: no part files given (a study folder, its parts/ folder or part files)".into(),
        ));
    };
    let mut parts = Vec::with_capacity(files.len());
    for f in &files {
        parts.push(((*f).clone(), read_part(f)?));
    }
    let reference = folder
        .filter(|id| parts.iter().any(|(_, p)| p.study_id == *id))
        .map_or_else(|| parts[0].1.study_id.clone(), str::to_string);
    let (home, head) = parts
        .iter()
        .find(|(_, p)| p.study_id == reference)
        .map(|(f, p)| (f.clone(), p))
        .ok_or_else(|| Error::Parts("merge: no part of the reference study".into()))?;
    if let Some((f, p)) = parts.iter().find(|(_, p)| p.study_id != reference) {
        return Err(Error::Parts(format!(
            "parts of two studies: {} belongs to study {}, not {reference} (the study of {}); remove it, or merge each study's parts into its own folder",
            f.display(),
            p.study_id,
            if folder == Some(reference.as_str()) {
                "this folder".to_string()
            } else {
                home.display().to_string()
            }
        )));
    }
    let study = Study::new(head.study.clone(), &home)?;
    let mut by_point: BTreeMap<usize, Vec<(&PathBuf, &Part)>> = BTreeMap::new();
    for (f, p) in &parts {
        if p.point >= study.points().len() {
            return Err(Error::Parts(format!(
                "{}: point {} does not exist (the study has {} points)",
                f.display(),
                p.point,
                study.points().len()
            )));
        }
        by_point.entry(p.point).or_default().push((f, p));
    }
    let mut results = Vec::with_capacity(study.points().len());
    // Each simulating point's folded estimates (one per scheme of its configuration); a scheme
    // group's first point comes before its members, so they find it here.
    let mut folded: BTreeMap<usize, Vec<uavcomp::montecarlo::Estimate>> = BTreeMap::new();
    let folder = first.parent().unwrap_or(Path::new("."));
    for (i, point) in study.points().iter().enumerate() {
        let here = || format!("point {i} ({})", study.point_label(i));
        let ps = chain(by_point.remove(&i).unwrap_or_default(), point.units)
            .map_err(|(from, to)| missing(&here(), from, to, folder))?;
        let analysis = ps
            .first()
            .map(|(_, p)| p.analysis.clone())
            .unwrap_or_default();
        if let Some(cfg) = point_config(&study, i) {
            let runs: Vec<Run> = ps
                .iter()
                .flat_map(|(_, p)| p.runs.iter().cloned())
                .collect();
            let names: Vec<String> = ps.iter().map(|(f, _)| f.display().to_string()).collect();
            let est = fold(cfg, &runs)
                .map_err(|e| e.context(format!("{} in {}", here(), names.join(", "))))?;
            folded.insert(i, est);
        }
        let est = if study.file().outputs.simulation {
            let (l, j) = point.simulated_by;
            Some(
                folded
                    .get(&l)
                    .and_then(|e| e.get(j))
                    .cloned()
                    .ok_or_else(|| {
                        Error::Parts(format!("{}: no simulation from point {l}", here()))
                    })?,
            )
        } else {
            None
        };
        results.push((analysis, est));
    }
    Ok((study, results))
}

/// Parts of one point that cover its units `0..units` exactly once, in unit order: parts of
/// several shard layouts may overlap (any exact cover folds to the same bits, the merge being
/// exact), so a chain from 0 to `units` is chosen among them — the first found, searching
/// positions in increasing order. Err((a, b)): no part starts at unit a, the first reachable
/// position from which the chain cannot go on; b is where the next part starts (or `units`).
fn chain<'a>(
    mut parts: Vec<(&'a PathBuf, &'a Part)>,
    units: u64,
) -> std::result::Result<Vec<(&'a PathBuf, &'a Part)>, (u64, u64)> {
    parts.sort_by_key(|(f, p)| (p.first, p.end, (*f).clone()));
    // came[pos] = the part that first reached unit position pos.
    let mut came: BTreeMap<u64, usize> = BTreeMap::new();
    let mut reached = std::collections::BTreeSet::from([0u64]);
    for (k, (_, p)) in parts.iter().enumerate() {
        if reached.contains(&p.first) && p.end <= units && !reached.contains(&p.end) {
            reached.insert(p.end);
            came.insert(p.end, k);
        }
    }
    if !reached.contains(&units) {
        let stuck = reached
            .iter()
            .copied()
            .filter(|&r| r < units)
            .max()
            .unwrap_or(0);
        let next = parts
            .iter()
            .map(|(_, p)| p.first)
            .filter(|&f| f > stuck)
            .min()
            .unwrap_or(units)
            .min(units);
        return Err((stuck, next));
    }
    let mut out = Vec::new();
    let mut at = units;
    while at > 0 {
        let k = came[&at];
        out.push(parts[k]);
        at = parts[k].1.first;
    }
    out.reverse();
    Ok(out)
}

/// The engine configuration point `i`'s own chunks run, if it simulates itself.
fn point_config(study: &Study, i: usize) -> Option<&uavcomp::montecarlo::RunConfig> {
    study.points()[i].run_config()
}

/// Units `from..to` of a point have no part in `folder`.
fn missing(here: &str, from: u64, to: u64, folder: &Path) -> Error {
    Error::Parts(format!(
        "{here}: units {from}..{to} missing: no part in {} covers them (a shard has not finished: rerun it with the same command, or `uavcomp study … --slurm --resume`)",
        folder.display()
    ))
}
