//! `uavcomp.study` (the CLI's study code path) and the formation and tracking case studies; the
//! Python package wraps their dicts into result objects.

use crate::args::real;
use crate::errors::{cli_error, facade_error, internal, invalid};
use crate::interrupt::interruptible;
use numpy::IntoPyArray;
use numpy::ndarray::Array2;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use uavcomp::control::AgentSample;

/// Columns of a study's CSVs that hold integers (`docs/studies.md`): read as int64, exactly
/// (a seed of 2⁶⁰ + 1 does not survive a float64). Every other numeric column is float64,
/// even where its cells look like integers ("-10" dB).
const INTEGER_COLUMNS: [&str; 9] = [
    "point",
    "k",
    "drops",
    "seed",
    "bin",
    "sim_drops",
    "sim_short_drops",
    "sim_count",
    "sim_total",
];

fn samples_to_dict<'py>(py: Python<'py>, s: &[AgentSample]) -> PyResult<Bound<'py, PyDict>> {
    let rows =
        |f: &dyn Fn(&AgentSample) -> [f64; 3]| -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
            let flat: Vec<f64> = s.iter().flat_map(f).collect();
            let a = Array2::from_shape_vec((s.len(), 3), flat).map_err(internal)?;
            Ok(a.into_pyarray(py))
        };
    let d = PyDict::new(py);
    d.set_item(
        "t",
        s.iter().map(|x| x.t).collect::<Vec<_>>().into_pyarray(py),
    )?;
    d.set_item(
        "uav",
        s.iter()
            .map(|x| x.uav as i64)
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    d.set_item("x", rows(&|a| a.x)?)?;
    d.set_item("v", rows(&|a| a.v)?)?;
    d.set_item("ex", rows(&|a| a.ex)?)?;
    d.set_item("ev", rows(&|a| a.ev)?)?;
    Ok(d)
}

/// The output step of a case study (s): positive and finite.
fn dt_out(obj: &Bound<'_, PyAny>) -> PyResult<f64> {
    let dt = real("dt_out", obj)?;
    if dt.is_finite() && dt > 0.0 {
        Ok(dt)
    } else {
        Err(invalid(
            "dt_out",
            format!("{} s", crate::args::py_repr(obj.py(), dt)),
            "> 0 s and finite",
        ))
    }
}

/// Runs a case study off the GIL after reading its seed and output step.
fn run_case<T: Send + 'static>(
    py: Python<'_>,
    seed: &Bound<'_, PyAny>,
    dt_out: &Bound<'_, PyAny>,
    study: fn(u64, f64) -> uavcomp::scenarios::Result<T>,
) -> PyResult<T> {
    let seed = crate::args::seed(seed)?;
    let dt = self::dt_out(dt_out)?;
    interruptible(py, move |_| study(seed, dt))?.map_err(facade_error)
}

/// Rows of 3-vectors (m) as an (n, 3) float64 array.
fn rows3<'py>(py: Python<'py>, v: &[[f64; 3]]) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
    let flat: Vec<f64> = v.iter().flatten().copied().collect();
    Ok(Array2::from_shape_vec((v.len(), 3), flat)
        .map_err(internal)?
        .into_pyarray(py))
}

/// The formation case study's arrays; documented by `uavcomp.formation_case_study`.
#[pyfunction]
#[pyo3(signature = (seed, dt_out))]
pub(crate) fn _formation_case_study<'py>(
    py: Python<'py>,
    seed: &Bound<'py, PyAny>,
    dt_out: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let study = run_case(py, seed, dt_out, uavcomp::scenarios::formation_case_study)?;
    let d = samples_to_dict(py, &study.run.samples)?;
    d.set_item("offsets", rows3(py, &study.offsets)?)?;
    d.set_item("velocity_settling_s", study.velocity_settling_s)?;
    Ok(d)
}

/// The tracking case study's arrays; documented by `uavcomp.tracking_case_study`.
#[pyfunction]
#[pyo3(signature = (seed, dt_out))]
pub(crate) fn _tracking_case_study<'py>(
    py: Python<'py>,
    seed: &Bound<'py, PyAny>,
    dt_out: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let study = run_case(py, seed, dt_out, uavcomp::scenarios::tracking_case_study)?;
    let d = samples_to_dict(py, &study.run.samples)?;
    d.set_item("offsets", rows3(py, &study.offsets)?)?;
    d.set_item(
        "ue_t",
        study
            .run
            .ue
            .iter()
            .map(|u| u.0)
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    let ue: Vec<f64> = study.run.ue.iter().flat_map(|u| u.1).collect();
    d.set_item(
        "ue_x",
        Array2::from_shape_vec((study.run.ue.len(), 2), ue)
            .map_err(internal)?
            .into_pyarray(py),
    )?;
    d.set_item("impulses", study.run.impulses)?;
    d.set_item("velocity_settling_s", study.velocity_settling_s)?;
    d.set_item(
        "turn_settling_s",
        study.turn_settling_s.clone().into_pyarray(py),
    )?;
    Ok(d)
}

/// Reads a tidy CSV written by a study into columns: [`INTEGER_COLUMNS`] as int64, the other
/// numeric columns as float64 (an empty cell — no analysis for that point's scheme — is NaN,
/// as pandas reads it), the rest as lists of str.
fn csv_columns<'py>(py: Python<'py>, path: &std::path::Path) -> PyResult<Bound<'py, PyDict>> {
    let fail = |e: csv::Error| internal(format!("{}: {e}", path.display()));
    let mut rd = csv::Reader::from_path(path).map_err(fail)?;
    let header: Vec<String> = rd
        .headers()
        .map_err(fail)?
        .iter()
        .map(str::to_string)
        .collect();
    let mut cols: Vec<Vec<String>> = vec![Vec::new(); header.len()];
    for rec in rd.records() {
        let rec = rec.map_err(fail)?;
        for (c, v) in cols.iter_mut().zip(rec.iter()) {
            c.push(v.to_string());
        }
    }
    let d = PyDict::new(py);
    for (name, col) in header.iter().zip(cols) {
        if INTEGER_COLUMNS.contains(&name.as_str())
            && let Some(x) = col
                .iter()
                .map(|v| v.parse::<i64>().ok())
                .collect::<Option<Vec<_>>>()
        {
            d.set_item(name, x.into_pyarray(py))?;
            continue;
        }
        let numeric: Option<Vec<f64>> = col
            .iter()
            .map(|v| {
                if v.is_empty() {
                    Some(f64::NAN)
                } else {
                    v.parse::<f64>().ok()
                }
            })
            .collect();
        match numeric {
            Some(x) if col.iter().any(|v| !v.is_empty()) => d.set_item(name, x.into_pyarray(py))?,
            _ => d.set_item(name, col)?,
        }
    }
    Ok(d)
}

/// Runs a study through the CLI's code path; documented by `uavcomp.study`.
#[pyfunction]
#[pyo3(signature = (study, out, threads))]
#[allow(clippy::needless_pass_by_value)]
pub(crate) fn _study<'py>(
    py: Python<'py>,
    study: Bound<'py, PyAny>,
    out: Option<std::path::PathBuf>,
    threads: Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    use crate::args::DictOrPath;
    use uavcomp_cli::study::{RunOptions, Shard, Study, StudyFile, run_study};
    let threads = crate::args::threads(&threads)?;
    let plan = match crate::args::dict_or_path::<StudyFile>("study", "study", &study)? {
        DictOrPath::Dict(file) => {
            Study::new(file, std::path::Path::new("<dict>")).map_err(cli_error)?
        }
        DictOrPath::Path(path) => Study::from_file(&path).map_err(cli_error)?,
    };
    let out =
        out.unwrap_or_else(|| std::env::temp_dir().join(format!("uavcomp-study-{}", plan.id())));
    let opts = RunOptions {
        out: out.clone(),
        shard: Shard::ALL,
        threads,
        quiet: true,
    };
    interruptible(py, move |_| run_study(&plan, &opts))?.map_err(cli_error)?;
    let d = PyDict::new(py);
    d.set_item("coverage", csv_columns(py, &out.join("coverage.csv"))?)?;
    for table in ["rate", "density"] {
        let path = out.join(format!("{table}.csv"));
        if path.exists() {
            d.set_item(table, csv_columns(py, &path)?)?;
        }
    }
    // meta.json's `analysis_errors` (empty list if none): a variant that failed at a point
    // leaves its cells empty (NaN here); this says where and why, as the CLI prints it.
    let errors = uavcomp_cli::study::recorded_errors(&out).map_err(cli_error)?;
    let list = PyList::empty(py);
    for e in errors {
        let item = PyDict::new(py);
        item.set_item("point", e.point)?;
        item.set_item("analysis", e.analysis)?;
        item.set_item("variant", e.variant)?;
        item.set_item("kind", e.kind)?;
        item.set_item("message", e.message)?;
        list.append(item)?;
    }
    d.set_item("analysis_errors", list)?;
    d.set_item("out", out.display().to_string())?;
    Ok(d)
}
