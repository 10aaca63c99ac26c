//! `uavcomp.optimize`: the CLI's `optimize` code path (`uavcomp_cli::optimize`), so the answer
//! is the CLI's bit for bit; the Python package wraps the report into an `OptimizeResult`.

use crate::args::{DictOrPath, dict_or_path};
use crate::errors::cli_error;
use crate::interrupt::interruptible;
use pyo3::prelude::*;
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
    let plan = match dict_or_path::<PlanFile>("problem", "problem", &problem)? {
        DictOrPath::Dict(file) => Plan::new(file).map_err(cli_error)?,
        DictOrPath::Path(path) => Plan::from_file(&path).map_err(cli_error)?,
    };
    let out =
        out.unwrap_or_else(|| std::env::temp_dir().join(format!("uavcomp-optimize-{}", plan.id())));
    let opts = OptimizeOptions {
        out,
        threads,
        quiet: true,
    };
    let report = interruptible(py, move |_| run(&plan, &opts))?.map_err(cli_error)?;
    run_report(&report).map_err(cli_error)
}
