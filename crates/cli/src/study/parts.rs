//! Part files: one atomically written TOML per (point, unit range), carrying the whole study, and
//! a checksum of its content on its first line, so that a part changed after it was written
//! (truncated, edited, a flipped byte) is named and refused, never merged.
//!
//! The first line is `checksum = "fnv1a64:<16 hex digits>"`: FNV-1a (64 bit) of every byte
//! after that line. FNV-1a's step h ↦ (h ⊕ b)·p is a bijection of h for each byte b, and for a
//! given h distinct bytes give distinct results, so a change of any single byte changes the sum
//! with certainty; other damage (a truncation, changes in several places) goes unseen with
//! probability about 2⁻⁶⁴. A check against accidents, not an
//! attacker (a cryptographic hash would be the tool for that).

use super::compute::AnalysisResult;
use super::design::Task;
use super::plan::StudyFile;
use crate::engine::Run;
use crate::{Error, Result, fnv1a64, write_atomic};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The part files' folder inside a study folder.
pub const PARTS_DIR: &str = "parts";

/// The start of a part file's first line; the checksum follows in hex, then `"`.
const CHECKSUM_PREFIX: &str = "checksum = \"fnv1a64:";

/// A partial result: units `first..end` of one point, self-describing (it carries the study).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Part {
    /// The study's identity (FNV-1a of its canonical text).
    pub study_id: String,
    /// The study itself (canonical), so that `merge` needs nothing else.
    pub study: StudyFile,
    /// Point index.
    pub point: usize,
    /// First unit.
    pub first: u64,
    /// One past the last unit.
    pub end: u64,
    /// The analysis (in the part holding unit 0).
    #[serde(default)]
    pub analysis: Vec<AnalysisResult>,
    /// The simulation runs of this part's chunks.
    #[serde(default)]
    pub runs: Vec<Run>,
}

impl Part {
    /// The task this part holds (its file name is that task's).
    pub fn task(&self) -> Task {
        Task {
            point: self.point,
            first: self.first,
            end: self.end,
        }
    }
}

/// The task a part file's name says it holds (`pPPPPPP-uFIRST-END.toml`), if it is such a name.
pub(super) fn task_of_name(path: &Path) -> Option<Task> {
    let name = path.file_name()?.to_str()?;
    let rest = name.strip_prefix('p')?.strip_suffix(".toml")?;
    let (point, rest) = rest.split_once("-u")?;
    let (first, end) = rest.split_once('-')?;
    let t = Task {
        point: point.parse().ok()?,
        first: first.parse().ok()?,
        end: end.parse().ok()?,
    };
    (t.file_name() == name && t.first < t.end).then_some(t)
}

/// What to do with a corrupt part.
const REMEDY: &str = "delete it and rerun the study (or its shard) to compute it again";

/// Reads a part file, checking its checksum, that it parses, that its study id is its study's
/// and that its name is its task's.
///
/// # Errors
/// [`Error::CorruptPart`] naming the file and what is wrong; [`Error::Io`] if it cannot be read.
pub fn read_part(path: &Path) -> Result<Part> {
    let corrupt = |reason: String| Error::CorruptPart {
        path: path.into(),
        reason,
    };
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let text = String::from_utf8(bytes)
        .map_err(|_| corrupt(format!("not UTF-8 text: not a part as written; {REMEDY}")))?;
    let (first, body) = text.split_once('\n').unwrap_or((&text, ""));
    let sum = first
        .strip_prefix(CHECKSUM_PREFIX)
        .and_then(|r| r.strip_suffix('"'))
        .filter(|h| h.len() == 16 && h.chars().all(|c| c.is_ascii_hexdigit()))
        .ok_or_else(|| {
            corrupt(format!(
                "no checksum line (`{CHECKSUM_PREFIX}…\"`): damaged, or not a part file of this version of uavcomp; {REMEDY}"
            ))
        })?;
    let actual = fnv1a64(body.as_bytes());
    if actual != sum.to_ascii_lowercase() {
        return Err(corrupt(format!(
            "its checksum {sum} does not match its content ({actual}): the file was changed or damaged after it was written; {REMEDY}"
        )));
    }
    let part: Part =
        toml::from_str(body).map_err(|e| corrupt(format!("does not parse ({e}); {REMEDY}")))?;
    let id = fnv1a64(part.study.canonical()?.as_bytes());
    if part.study_id != id {
        return Err(corrupt(format!(
            "its study id {} is not that of the study it carries ({id}); {REMEDY}",
            part.study_id
        )));
    }
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let want = part.task().file_name();
    if name != want {
        return Err(corrupt(format!(
            "it holds units {}..{} of point {} (a file named {want}): renamed or copied; {REMEDY}",
            part.first, part.end, part.point
        )));
    }
    Ok(part)
}

/// Writes a part file atomically, its checksum on the first line.
///
/// # Errors
/// [`Error::Io`] naming the path.
pub fn write_part(path: &Path, part: &Part) -> Result<()> {
    let body = toml::to_string(part).map_err(|e| Error::Parse {
        path: path.into(),
        message: e.to_string(),
    })?;
    let text = format!("{CHECKSUM_PREFIX}{}\"\n{body}", fnv1a64(body.as_bytes()));
    write_atomic(path, text.as_bytes())
}

/// The part files of a folder (`p*.toml`, sorted), temporary files ignored.
///
/// # Errors
/// The folder cannot be read.
pub fn part_files(dir: &Path) -> Result<Vec<PathBuf>> {
    let mut v = Vec::new();
    if !dir.exists() {
        return Ok(v);
    }
    for e in std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))? {
        let p = e.map_err(|e| Error::io(dir, e))?.path();
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let toml = p.extension().is_some_and(|e| e == "toml");
        if name.starts_with('p') && toml {
            v.push(p);
        }
    }
    v.sort();
    Ok(v)
}
