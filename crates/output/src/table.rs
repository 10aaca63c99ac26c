//! CSV and JSON files, written atomically.

use crate::{Error, Result, write_atomic};
use serde::Serialize;
use std::path::Path;

/// Writes a CSV file with a header row, atomically. Format numbers with [`crate::num::csv`].
///
/// # Errors
/// [`Error::Csv`] or [`Error::Io`] naming the path.
pub fn write_csv(
    path: &Path,
    header: &[&str],
    rows: impl IntoIterator<Item = Vec<String>>,
) -> Result<()> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let csv_err = |source| Error::Csv {
        path: path.to_path_buf(),
        source,
    };
    w.write_record(header).map_err(csv_err)?;
    for r in rows {
        w.write_record(&r).map_err(csv_err)?;
    }
    let bytes = w.into_inner().map_err(|e| Error::Io {
        op: "encode CSV for".into(),
        path: path.to_path_buf(),
        source: e.into_error(),
    })?;
    write_atomic(path, &bytes)
}

/// Writes `value` as pretty JSON with a final newline, atomically, every float rounded to 12
/// significant digits ([`crate::num::tidy_json`]).
///
/// # Errors
/// [`Error::Json`] or [`Error::Io`] naming the path.
pub fn write_json(path: &Path, value: &impl Serialize) -> Result<()> {
    let json_err = |source| Error::Json {
        path: path.to_path_buf(),
        source,
    };
    let mut v = serde_json::to_value(value).map_err(json_err)?;
    crate::num::tidy_json(&mut v);
    let mut s = serde_json::to_string_pretty(&v).map_err(json_err)?;
    s.push('\n');
    write_atomic(path, s.as_bytes())
}
