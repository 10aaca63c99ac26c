//! The analysis errors a study recorded (`meta.json`'s `analysis_errors`) and their summary for
//! a person.

use super::design::Study;
use super::merge::PointResult;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::Path;

/// One entry of `meta.json`'s `analysis_errors`: an analysis that failed at one point, or whose
/// range excludes some of its thresholds (those cells are empty; the rest of the study was
/// computed).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, Eq)]
pub struct RecordedError {
    /// The point's index (the CSVs' `point` column).
    pub point: usize,
    /// The analysis column name (`outputs.analysis`).
    pub analysis: String,
    /// The route it resolved to.
    pub variant: String,
    /// The failure's kind (see [`super::AnalysisFailure::kind`]), or `threshold-range` for
    /// thresholds outside the analysis' range.
    pub kind: String,
    /// The message, naming the point and its axis values.
    pub message: String,
}

/// Kind of the record of thresholds outside an analysis' range.
pub const THRESHOLD_RANGE: &str = "threshold-range";

/// The records of merged results, in point order: each failed analysis, each analysis with
/// thresholds outside its range.
pub(super) fn collect(results: &[PointResult]) -> Vec<RecordedError> {
    let mut out = Vec::new();
    for (i, (analysis, _)) in results.iter().enumerate() {
        for a in analysis {
            let record = |kind: &str, message: &str| RecordedError {
                point: i,
                analysis: a.name.clone(),
                variant: a.variant.clone(),
                kind: kind.into(),
                message: message.into(),
            };
            if let Some(e) = &a.error {
                out.push(record(&e.kind, &e.message));
            }
            if let Some(note) = &a.outside_note {
                out.push(record(THRESHOLD_RANGE, note));
            }
        }
    }
    out
}

/// The analysis errors a merged study folder recorded (`out/meta.json`'s `analysis_errors`;
/// empty when there are none).
///
/// # Errors
/// `meta.json` missing, unreadable or malformed.
pub fn recorded_errors(out: &Path) -> Result<Vec<RecordedError>> {
    let path = out.join("meta.json");
    let text = std::fs::read_to_string(&path).map_err(|e| Error::input(&path, e))?;
    let parse = |message: String| Error::Parse {
        path: path.clone(),
        message,
    };
    let meta: serde_json::Value = serde_json::from_str(&text).map_err(|e| parse(e.to_string()))?;
    match meta.get("analysis_errors") {
        None => Ok(Vec::new()),
        Some(v) => {
            serde_json::from_value(v.clone()).map_err(|e| parse(format!("analysis_errors: {e}")))
        }
    }
}

/// How many recorded errors [`errors_summary`] spells out; the rest are counted.
pub const ERRORS_SHOWN: usize = 5;

/// A summary of recorded analysis errors for a person (the `uavcomp study` binary prints it on
/// stderr at the end): the count, then the first [`ERRORS_SHOWN`] with their point's parameters
/// (the resolved scenario, not only its swept values) and message; `None` when there are none.
pub fn errors_summary(study: &Study, errors: &[RecordedError]) -> Option<String> {
    if errors.is_empty() {
        return None;
    }
    let points: std::collections::BTreeSet<usize> = errors.iter().map(|e| e.point).collect();
    let mut s = format!(
        "{} analysis error{} recorded at {} point{} (their cells are empty; meta.json's analysis_errors lists them all):",
        errors.len(),
        if errors.len() == 1 { "" } else { "s" },
        points.len(),
        if points.len() == 1 { "" } else { "s" },
    );
    for e in errors.iter().take(ERRORS_SHOWN) {
        let params = study
            .points()
            .get(e.point)
            .map_or_else(|| "unknown point".into(), |p| p.scenario.context());
        let _ = write!(
            s,
            "\n  point {} ({params}): analysis {} ({}), {}: {}",
            e.point, e.analysis, e.variant, e.kind, e.message
        );
    }
    if errors.len() > ERRORS_SHOWN {
        let _ = write!(s, "\n  … and {} more", errors.len() - ERRORS_SHOWN);
    }
    Some(s)
}
