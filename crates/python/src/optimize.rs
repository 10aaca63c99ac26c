//! `uavcomp.optimize`: the CLI's `optimize` code path (`uavcomp_cli::optimize`), so the answer
//! is the CLI's bit for bit; the Python package wraps the report into an `OptimizeResult`.

use crate::errors::cli_error;
use crate::interrupt::interruptible;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use uavcomp_cli::optimize::{OptimizeOptions, Plan, PlanFile, run, run_report};

/// Runs a design problem (a dict of the TOML file's structure, or a path to the file) through
/// the CLI's code path and returns `optimum.json`'s text; documented by `uavcomp.optimize`.
#[pyfunction]
#[pyo3(signature = (problem, out, threads))]
#[allow(clippy::needless_pass_by_value)]
pub(crate) fn _optimize<'py>(
    py: Python<'py>,
    problem: Bound<'py, PyAny>,
    out: Option<std::path::PathBuf>,
    threads: Bound<'py, PyAny>,
) -> PyResult<String> {
    let threads = crate::args::threads(&threads)?;
    let plan = if let Ok(dict) = problem.cast::<PyDict>() {
        let json: String = py
            .import("json")?
            .call_method1("dumps", (dict,))?
            .extract()?;
        let file: PlanFile = serde_json::from_str(&json).map_err(|e| {
            pyo3::exceptions::PyValueError::new_err(format!("invalid problem: {e}"))
        })?;
        Plan::new(file, &uavcomp_cli::fnv1a64(json.as_bytes())).map_err(cli_error)?
    } else {
        let path: std::path::PathBuf = problem.extract().map_err(|_| {
            crate::errors::wrong_type(
                "problem",
                "a path (str or os.PathLike) to a TOML problem file or a dict",
                &problem,
            )
        })?;
        Plan::from_file(&path).map_err(cli_error)?
    };
    let out = out
        .unwrap_or_else(|| std::env::temp_dir().join(format!("uavcomp-optimize-{}", plan.hash())));
    let opts = OptimizeOptions {
        out,
        threads,
        quiet: true,
    };
    let report = interruptible(py, move |_| run(&plan, &opts))?.map_err(cli_error)?;
    run_report(&report).map_err(cli_error)
}
