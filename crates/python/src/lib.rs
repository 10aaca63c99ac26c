//! Python bindings of uavcomp: the Rust library itself behind `import uavcomp`, numpy arrays in
//! and out.
//!
//! This crate is the extension module `uavcomp._uavcomp`; the Python package `uavcomp`
//! (`python/uavcomp/__init__.py`) re-exports it with type stubs. Everything a Python call does is
//! a call of the Rust API with the same validation: a parameter outside its domain raises
//! `ValueError` carrying the library's message (parameter, value, valid range), a route that cannot
//! handle a network raises `uavcomp.UnsupportedError`, and long calls release the GIL and stop
//! within a second on Ctrl-C (`KeyboardInterrupt`).
//!
//! Units as in the library: metres, seconds, m/s, densities per km² at this edge (the keyword
//! `density_per_km2`), thresholds in dB at this edge, rates in nats.

use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLike1};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::time::Duration;
use uavcomp::control::AgentSample;
use uavcomp::montecarlo::{self, RunConfig, Scheme};
use uavcomp::stochgeo::{self, Analysis, HeightLaw, Network as RsNetwork, Quantity, Region};

create_exception!(
    _uavcomp,
    UnsupportedError,
    PyException,
    "An analysis route cannot evaluate this network (the message says why); another route may."
);

/// The most threads a Python call may ask for: far above any machine this runs on, low enough
/// that a typo (10⁸) is an error instead of a stall while the pool starts.
const MAX_THREADS: usize = 1024;

/// How often (s) a waiting call looks for a pending Ctrl-C: well under the one-second promise.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

#[allow(clippy::needless_pass_by_value)] // shaped for `map_err(model_error)`
fn model_error(e: stochgeo::Error) -> PyErr {
    match e {
        stochgeo::Error::InvalidParameter { .. } => PyValueError::new_err(e.to_string()),
        stochgeo::Error::Unsupported { .. } => UnsupportedError::new_err(e.to_string()),
        _ => PyRuntimeError::new_err(e.to_string()),
    }
}

/// Errors of reading and validating a study plan: all bad input (`ValueError`, whatever the
/// CLI's wrapping — an invalid point comes back as a message naming the point), except an
/// unreadable file.
#[allow(clippy::needless_pass_by_value)]
fn plan_error(e: uavcomp_cli::Error) -> PyErr {
    match e {
        uavcomp_cli::Error::Io { .. } => PyRuntimeError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

#[allow(
    clippy::needless_pass_by_value,
    clippy::match_wildcard_for_single_variants
)]
fn cli_error(e: uavcomp_cli::Error) -> PyErr {
    use uavcomp_cli::Error as E;
    match e {
        E::Model(m) => model_error(m),
        E::Engine(m) => engine_error(m),
        E::Invalid { .. } | E::Parse { .. } | E::NonFinite { .. } => {
            PyValueError::new_err(e.to_string())
        }
        _ => PyRuntimeError::new_err(e.to_string()),
    }
}

// Engine and facade errors gain variants as the library grows: the wildcard is deliberate.
#[allow(clippy::match_wildcard_for_single_variants)]
fn engine_error(e: montecarlo::Error) -> PyErr {
    match e {
        montecarlo::Error::Model(m) => model_error(m),
        montecarlo::Error::InvalidParameter { .. } => PyValueError::new_err(e.to_string()),
        _ => PyRuntimeError::new_err(e.to_string()),
    }
}

#[allow(clippy::match_wildcard_for_single_variants)]
fn facade_error(e: uavcomp::scenarios::Error) -> PyErr {
    match e {
        uavcomp::scenarios::Error::Model(m) => model_error(m),
        other => PyValueError::new_err(other.to_string()),
    }
}

fn db_to_linear(db: &[f64]) -> PyResult<Vec<f64>> {
    db.iter()
        .map(|&t| {
            if t.is_finite() {
                Ok(10f64.powf(t / 10.0))
            } else {
                Err(PyValueError::new_err(format!(
                    "invalid threshold = {t} dB: must be finite"
                )))
            }
        })
        .collect()
}

fn to_vec(a: &PyArrayLike1<'_, f64, AllowTypeChange>) -> Vec<f64> {
    // `as_array` follows the strides, so C-, F- and non-contiguous views all read correctly.
    a.as_array().iter().copied().collect()
}

/// Runs `work` on a fresh thread with the GIL released, polling for Ctrl-C every
/// [`SIGNAL_POLL`]. On a signal the cancel flag is raised (the work stops at its next check)
/// and `KeyboardInterrupt` is returned at once.
fn interruptible<T: Send + 'static>(
    py: Python<'_>,
    work: impl FnOnce(Arc<AtomicBool>) -> T + Send + 'static,
) -> PyResult<T> {
    let cancel = Arc::new(AtomicBool::new(false));
    let (tx, rx) = mpsc::channel();
    let flag = Arc::clone(&cancel);
    std::thread::spawn(move || {
        // The receiver may be gone after an interrupt: nothing to report then.
        let _ = tx.send(work(flag));
    });
    let mut rx = rx;
    loop {
        // The receiver is moved into the GIL-free closure and back: it is Send, not Sync.
        let (got, back) = py.detach(move || (rx.recv_timeout(SIGNAL_POLL), rx));
        rx = back;
        match got {
            Ok(v) => return Ok(v),
            Err(mpsc::RecvTimeoutError::Timeout) => {
                if let Err(e) = py.check_signals() {
                    cancel.store(true, Ordering::Relaxed);
                    return Err(e);
                }
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err(PyRuntimeError::new_err(
                    "the worker thread stopped unexpectedly",
                ));
            }
        }
    }
}

/// A validated UAV network (`stochgeo::Network`): a marked PPP of UAV base stations on a disk
/// (or the plane) around the typical user.
#[pyclass(frozen, module = "uavcomp")]
#[derive(Clone)]
struct Network {
    inner: RsNetwork,
}

fn heights_from_py(h: &Bound<'_, PyAny>) -> PyResult<HeightLaw> {
    if let Ok(x) = h.extract::<f64>() {
        return Ok(HeightLaw::Fixed(x));
    }
    if let Ok((lo, hi)) = h.extract::<(f64, f64)>() {
        return Ok(if lo == hi {
            HeightLaw::Fixed(lo)
        } else {
            HeightLaw::Uniform { min: lo, max: hi }
        });
    }
    Err(PyValueError::new_err(
        "invalid heights: must be a float (fixed height, m) or a pair (Hmin, Hmax) in m",
    ))
}

#[pymethods]
impl Network {
    /// Builds and validates a network; every keyword has the paper's default.
    ///
    /// density_per_km2: UAV density λ (per km²); alpha: path-loss exponent α; m, omega: Nakagami
    /// shape and spread; k: CoMP set size; heights: (Hmin, Hmax) in m for a uniform law or one
    /// float for a fixed height; radius_m: disk radius R (m), or None for the infinite plane.
    #[new]
    #[pyo3(signature = (density_per_km2=16.0, alpha=2.8, m=2.0, omega=1.0, k=4, heights=None, radius_m=Some(3000.0)))]
    fn new(
        density_per_km2: f64,
        alpha: f64,
        m: f64,
        omega: f64,
        k: i64,
        heights: Option<&Bound<'_, PyAny>>,
        radius_m: Option<f64>,
    ) -> PyResult<Self> {
        let k = usize::try_from(k).map_err(|_| {
            PyValueError::new_err(format!("invalid CoMP set size k = {k}: must be >= 1"))
        })?;
        let heights = match heights {
            Some(h) => heights_from_py(h)?,
            None => HeightLaw::default(),
        };
        let region = match radius_m {
            Some(radius) => Region::Disk { radius },
            None => Region::Plane,
        };
        let inner = RsNetwork::builder()
            .density_per_km2(density_per_km2)
            .alpha(alpha)
            .nakagami(m, omega)
            .comp_size(k)
            .heights(heights)
            .region(region)
            .build()
            .map_err(model_error)?;
        Ok(Self { inner })
    }

    /// UAV density λ (per km²).
    #[getter]
    fn density_per_km2(&self) -> f64 {
        self.inner.lambda_per_km2()
    }
    /// Path-loss exponent α.
    #[getter]
    fn alpha(&self) -> f64 {
        self.inner.alpha()
    }
    /// Nakagami shape m.
    #[getter]
    fn m(&self) -> f64 {
        self.inner.fading().m
    }
    /// Nakagami spread Ω.
    #[getter]
    fn omega(&self) -> f64 {
        self.inner.fading().omega
    }
    /// CoMP set size k.
    #[getter]
    fn k(&self) -> usize {
        self.inner.k()
    }
    /// Disk radius R (m), None on the plane.
    #[getter]
    fn radius_m(&self) -> Option<f64> {
        match self.inner.region() {
            Region::Plane => None,
            Region::Disk { radius } => Some(radius),
        }
    }

    /// The prepared evaluator of one analysis route: "best" (the most accurate that applies),
    /// "exact", "conditional-gamma", "paper" (Theorem 3 as printed) or a Gamma variant
    /// "gamma-<signal>-<interference>". Raises UnsupportedError if the route cannot do this
    /// network.
    #[pyo3(signature = (route="best"))]
    fn evaluator(&self, route: &str) -> PyResult<Evaluator> {
        let analysis = if route == "best" {
            return Ok(Evaluator {
                inner: Arc::new(self.inner.best_evaluator().map_err(model_error)?),
            });
        } else {
            Analysis::parse(route).ok_or_else(|| {
                PyValueError::new_err(format!(
                    "invalid route = '{route}': must be best, paper, {}",
                    Analysis::all()
                        .iter()
                        .map(Analysis::name)
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
            })?
        };
        let inner = self.inner.evaluator(analysis).map_err(model_error)?;
        Ok(Evaluator {
            inner: Arc::new(inner),
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Network(density_per_km2={}, alpha={}, m={}, omega={}, k={}, radius_m={:?})",
            self.density_per_km2(),
            self.alpha(),
            self.m(),
            self.omega(),
            self.k(),
            self.radius_m()
        )
    }
}

/// One analysis route prepared for one network (`stochgeo::Evaluator`): built once, every
/// capability check done at construction.
#[pyclass(frozen, module = "uavcomp")]
struct Evaluator {
    inner: Arc<stochgeo::Evaluator>,
}

#[pymethods]
impl Evaluator {
    /// The route's name, e.g. "exact".
    #[getter]
    fn route(&self) -> String {
        self.inner.analysis().name()
    }

    // pyo3 hands extracted arguments over by value.
    #[allow(clippy::needless_pass_by_value)]
    /// Coverage probability P(SIR > γ) at each threshold γ (dB) — `Eq: CP` — as a float64
    /// array of the input's length. Releases the GIL.
    fn coverage<'py>(
        &self,
        py: Python<'py>,
        thresholds_db: PyArrayLike1<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let lin = db_to_linear(&to_vec(&thresholds_db))?;
        let ev = Arc::clone(&self.inner);
        let p = interruptible(py, move |_| ev.coverage(&lin))?.map_err(model_error)?;
        Ok(p.into_pyarray(py))
    }

    /// Ergodic rate E[ln(1 + SIR)] in nats — `Eq: ADR`. Releases the GIL.
    fn ergodic_rate(&self, py: Python<'_>) -> PyResult<f64> {
        let ev = Arc::clone(&self.inner);
        interruptible(py, move |_| ev.ergodic_rate())?.map_err(model_error)
    }

    #[allow(clippy::needless_pass_by_value)]
    /// Density of `quantity` ("signal", "interference" or "sir") at each x: powers are
    /// normalised (values in m^−α), the SIR linear.
    fn density<'py>(
        &self,
        py: Python<'py>,
        quantity: &str,
        x: PyArrayLike1<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let q = match quantity {
            "signal" => Quantity::Signal,
            "interference" => Quantity::Interference,
            "sir" => Quantity::Sir,
            other => {
                return Err(PyValueError::new_err(format!(
                    "invalid quantity = '{other}': must be signal, interference or sir"
                )));
            }
        };
        let xs = to_vec(&x);
        let ev = Arc::clone(&self.inner);
        let d = interruptible(py, move |_| ev.density(q, &xs))?.map_err(model_error)?;
        Ok(d.into_pyarray(py))
    }

    fn __repr__(&self) -> String {
        format!("Evaluator(route='{}')", self.inner.analysis().name())
    }
}

/// Chunks run between two looks at the cancel flag, per worker thread: long enough to keep the
/// pool busy (≈ 30 ms of work each at the paper's density), short enough to stop well within a
/// second of Ctrl-C.
const CHUNKS_PER_THREAD_PER_BATCH: u64 = 2;

/// `montecarlo::run` in batches of chunks with a look at `cancel` between batches. The engine's
/// merge is exact and associative, so the result is bit-identical to one `run` (and to the CLI)
/// whatever the batch size.
fn run_cancellable(
    cfg: &RunConfig,
    cancel: &AtomicBool,
) -> montecarlo::Result<Vec<montecarlo::Estimate>> {
    let n = montecarlo::n_chunks(cfg);
    let batch = (rayon::current_num_threads() as u64 * CHUNKS_PER_THREAD_PER_BATCH).max(1);
    let mut total = montecarlo::run_chunks(cfg, 0..batch.min(n), &|_, _| {})?;
    let mut start = batch.min(n);
    while start < n && !cancel.load(Ordering::Relaxed) {
        let end = (start + batch).min(n);
        let part = montecarlo::run_chunks(cfg, start..end, &|_, _| {})?;
        for (t, p) in total.iter_mut().zip(&part) {
            t.merge(p)?;
        }
        start = end;
    }
    Ok(total)
}

/// Monte Carlo simulation of one scheme on `drops` drops (seed `seed`, `threads` worker threads;
/// the result does not depend on `threads`). Returns a dict of numpy arrays and numbers:
/// thresholds_db, coverage, ci95 (Wilson 95 % half-widths), rate (nats) and rate_ci95 (None
/// with `rate_note` saying why when the rate is undefined), short_drop_fraction (with its
/// Wilson half-width short_drop_fraction_ci95), drops. Releases the GIL; Ctrl-C stops it within a second.
#[pyfunction]
#[pyo3(signature = (net, scheme="proposed", thresholds_db=None, drops=200_000, seed=1, threads=1))]
fn simulate<'py>(
    py: Python<'py>,
    net: &Network,
    scheme: &str,
    thresholds_db: Option<PyArrayLike1<'py, f64, AllowTypeChange>>,
    drops: i64,
    seed: u64,
    threads: i64,
) -> PyResult<Bound<'py, PyDict>> {
    let scheme = Scheme::parse(scheme).ok_or_else(|| {
        PyValueError::new_err(format!(
            "invalid scheme = '{scheme}': must be proposed, proposedK, without, conventional1..4, nearest3d1..4 or delaunay"
        ))
    })?;
    let thresholds =
        thresholds_db.map_or_else(|| vec![-10.0, -5.0, 0.0, 5.0, 10.0], |t| to_vec(&t));
    db_to_linear(&thresholds)?;
    let drops = u64::try_from(drops)
        .ok()
        .filter(|&d| d >= 1)
        .ok_or_else(|| PyValueError::new_err(format!("invalid drops = {drops}: must be >= 1")))?;
    let threads = usize::try_from(threads)
        .ok()
        .filter(|t| (1..=MAX_THREADS).contains(t))
        .ok_or_else(|| {
            PyValueError::new_err(format!(
                "invalid threads = {threads}: must be in 1..={MAX_THREADS}"
            ))
        })?;
    let k = match scheme {
        Scheme::Proposed { k } => k,
        _ => net.inner.k(),
    };
    let network = net
        .inner
        .to_builder()
        .comp_size(k)
        .build()
        .map_err(model_error)?;
    let cfg = RunConfig::new(network, vec![scheme], thresholds.clone(), drops, seed)
        .map_err(engine_error)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let est = interruptible(py, move |cancel| {
        pool.install(|| run_cancellable(&cfg, &cancel))
    })?
    .map_err(engine_error)?;
    let e = &est[0];
    let cov = e.coverage().map_err(engine_error)?;
    let out = PyDict::new(py);
    out.set_item("thresholds_db", thresholds.into_pyarray(py))?;
    out.set_item(
        "coverage",
        cov.iter().map(|c| c.p).collect::<Vec<_>>().into_pyarray(py),
    )?;
    out.set_item(
        "ci95",
        cov.iter()
            .map(|c| c.ci95)
            .collect::<Vec<_>>()
            .into_pyarray(py),
    )?;
    // An undefined rate (interference can be absent: the mean is infinite) is None with the
    // engine's reason, never NaN.
    match e.rate() {
        Ok(r) => {
            out.set_item("rate", r.nats)?;
            out.set_item("rate_ci95", r.ci95)?;
            out.set_item("rate_note", py.None())?;
        }
        Err(err) => {
            out.set_item("rate", py.None())?;
            out.set_item("rate_ci95", py.None())?;
            out.set_item("rate_note", err.to_string())?;
        }
    }
    out.set_item("drops", e.drops())?;
    let (short, short_ci) = e.short_fraction().map_err(engine_error)?;
    out.set_item("short_drop_fraction", short)?;
    out.set_item("short_drop_fraction_ci95", short_ci)?;
    Ok(out)
}

fn samples_to_dict<'py>(py: Python<'py>, s: &[AgentSample]) -> PyResult<Bound<'py, PyDict>> {
    let rows = |f: &dyn Fn(&AgentSample) -> [f64; 3]| -> PyResult<Bound<'py, PyArray2<f64>>> {
        let flat: Vec<f64> = s.iter().flat_map(f).collect();
        let a = Array2::from_shape_vec((s.len(), 3), flat)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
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
fn check_dt_out(dt_out: f64) -> PyResult<()> {
    if dt_out.is_finite() && dt_out > 0.0 {
        Ok(())
    } else {
        Err(PyValueError::new_err(format!(
            "invalid dt_out = {dt_out} s: must be > 0 and finite"
        )))
    }
}

/// The formation case study (Section III-C, 800 s): a dict with the long-format trajectory
/// (t s, uav index — 0 the leader —, x m, v m/s, ex m, ev m/s as (n, 3) arrays), the follower
/// offsets (m) and the velocity settling time (s).
#[pyfunction]
#[pyo3(signature = (seed=1, dt_out=1.0))]
fn formation_case_study(py: Python<'_>, seed: u64, dt_out: f64) -> PyResult<Bound<'_, PyDict>> {
    check_dt_out(dt_out)?;
    let study = interruptible(py, move |_| {
        uavcomp::scenarios::formation_case_study(seed, dt_out)
    })?
    .map_err(facade_error)?;
    let d = samples_to_dict(py, &study.run.samples)?;
    let offsets: Vec<f64> = study.offsets.iter().flatten().copied().collect();
    let n = study.offsets.len();
    d.set_item(
        "offsets",
        Array2::from_shape_vec((n, 3), offsets)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?
            .into_pyarray(py),
    )?;
    d.set_item("velocity_settling_s", study.velocity_settling_s)?;
    Ok(d)
}

/// The tracking case study (Section IV-C, 40 s zigzag UE): the long-format trajectory as for
/// `formation_case_study`, the UE track (ue_t s, ue_x m as (n, 2)), the impulse count, the
/// settling time (s) and the settling time after each turn (s).
#[pyfunction]
#[pyo3(signature = (seed=1, dt_out=0.02))]
fn tracking_case_study(py: Python<'_>, seed: u64, dt_out: f64) -> PyResult<Bound<'_, PyDict>> {
    check_dt_out(dt_out)?;
    let study = interruptible(py, move |_| {
        uavcomp::scenarios::tracking_case_study(seed, dt_out)
    })?
    .map_err(facade_error)?;
    let d = samples_to_dict(py, &study.run.samples)?;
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
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?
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

/// Reads a tidy CSV written by a study into columns: numeric columns as float64 arrays (an
/// empty cell — no analysis for that point's scheme — is NaN, as pandas reads it), the others as
/// lists of str.
fn csv_columns<'py>(py: Python<'py>, path: &std::path::Path) -> PyResult<Bound<'py, PyDict>> {
    let mut rd = csv::Reader::from_path(path)
        .map_err(|e| PyRuntimeError::new_err(format!("{}: {e}", path.display())))?;
    let header: Vec<String> = rd
        .headers()
        .map_err(|e| PyRuntimeError::new_err(format!("{}: {e}", path.display())))?
        .iter()
        .map(str::to_string)
        .collect();
    let mut cols: Vec<Vec<String>> = vec![Vec::new(); header.len()];
    for rec in rd.records() {
        let rec = rec.map_err(|e| PyRuntimeError::new_err(format!("{}: {e}", path.display())))?;
        for (c, v) in cols.iter_mut().zip(rec.iter()) {
            c.push(v.to_string());
        }
    }
    let d = PyDict::new(py);
    for (name, col) in header.iter().zip(cols) {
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

/// Runs a study — a TOML file's path or the same structure as a dict (schema:
/// `docs/studies.md`) — into `out` (default: a folder named after the study's id under the
/// system's temporary directory, so a rerun resumes) and returns its tidy tables as columns:
/// `{"coverage": {column: array}, "rate": {column: array}, "density": {column: array} (with
/// `[outputs.density]`), "analysis_errors": [{point, analysis, variant, kind, message}], "out":
/// path}`. The same code path as
/// `uavcomp study`, so the same bytes. Releases the GIL; Ctrl-C returns at once (the parts
/// already written stay, and a rerun computes only what is missing).
#[pyfunction]
#[pyo3(signature = (study, out=None, threads=1))]
fn study<'py>(
    py: Python<'py>,
    study: &Bound<'py, PyAny>,
    out: Option<std::path::PathBuf>,
    threads: i64,
) -> PyResult<Bound<'py, PyDict>> {
    use uavcomp_cli::study::{RunOptions, Shard, Study, StudyFile, run_study};
    let threads = usize::try_from(threads)
        .ok()
        .filter(|t| (1..=MAX_THREADS).contains(t))
        .ok_or_else(|| {
            PyValueError::new_err(format!(
                "invalid threads = {threads}: must be in 1..={MAX_THREADS}"
            ))
        })?;
    let plan = if let Ok(dict) = study.cast::<PyDict>() {
        let json: String = py
            .import("json")?
            .call_method1("dumps", (dict,))?
            .extract()?;
        let file: StudyFile = serde_json::from_str(&json)
            .map_err(|e| PyValueError::new_err(format!("invalid study: {e}")))?;
        Study::new(file, std::path::Path::new("<dict>")).map_err(plan_error)?
    } else {
        let path: std::path::PathBuf = study.extract().map_err(|_| {
            PyValueError::new_err("invalid study: must be a path to a TOML study file or a dict")
        })?;
        Study::from_file(&path).map_err(plan_error)?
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
    let rate = out.join("rate.csv");
    if rate.exists() {
        d.set_item("rate", csv_columns(py, &rate)?)?;
    }
    let density = out.join("density.csv");
    if density.exists() {
        d.set_item("density", csv_columns(py, &density)?)?;
    }
    // meta.json's `analysis_errors` (empty list if none): a variant that failed at a point
    // leaves its cells empty (NaN here); this says where and why, as the CLI prints it.
    let errors = uavcomp_cli::study::recorded_errors(&out).map_err(cli_error)?;
    let list = pyo3::types::PyList::empty(py);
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

/// A pure-CPU wait used by the test suite to check that Ctrl-C interrupts a long call within a
/// second: spins for `seconds` s (bounded to 600 s) on a worker thread, GIL released.
#[pyfunction]
fn _busy_wait(py: Python<'_>, seconds: f64) -> PyResult<()> {
    if !(seconds.is_finite() && (0.0..=600.0).contains(&seconds)) {
        return Err(PyValueError::new_err(format!(
            "invalid seconds = {seconds}: must be in [0, 600]"
        )));
    }
    interruptible(py, move |cancel| {
        let end = std::time::Instant::now() + Duration::from_secs_f64(seconds);
        while std::time::Instant::now() < end && !cancel.load(Ordering::Relaxed) {
            std::hint::spin_loop();
        }
    })
}

/// The extension module `uavcomp._uavcomp`.
#[pymodule]
fn _uavcomp(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Network>()?;
    m.add_class::<Evaluator>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(study, m)?)?;
    m.add_function(wrap_pyfunction!(formation_case_study, m)?)?;
    m.add_function(wrap_pyfunction!(tracking_case_study, m)?)?;
    m.add_function(wrap_pyfunction!(_busy_wait, m)?)?;
    m.add("UnsupportedError", m.py().get_type::<UnsupportedError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
