//! `uavcomp.simulate`: the engine's Monte Carlo run of one scheme on a network, bit-identical to
//! the CLI's for the same inputs and seed, in batches of chunks with a look at Ctrl-C between
//! batches.

use crate::args::{MAX_DROPS, integer, text};
use crate::errors::{engine_error, internal, invalid};
use crate::interrupt::interruptible;
use crate::network::Network;
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::atomic::{AtomicBool, Ordering};
use uavcomp::montecarlo::{self, RunConfig, Scheme};

/// Chunks run between two looks at the cancel flag, per worker thread: long enough to keep the
/// pool busy (≈ 30 ms of work each at the paper's density), short enough to stop well within a
/// second of Ctrl-C.
const CHUNKS_PER_THREAD_PER_BATCH: u64 = 2;

/// The thresholds (dB) of a simulation without `thresholds_db`: the CLI's.
const DEFAULT_THRESHOLDS_DB: [f64; 5] = [-10.0, -5.0, 0.0, 5.0, 10.0];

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

/// The scheme a name means on a network of CoMP set size `k` (the engine's one rule,
/// [`Scheme::parse_for`]): `proposed` is the network's k; `proposed<K>` only where K = k;
/// `conventional` / `nearest3d` without a number take n = k; `without` and `delaunay` are fixed
/// by definition.
fn resolve_scheme(name: &str, k: usize) -> PyResult<Scheme> {
    Scheme::parse_for(name, k).map_err(engine_error)
}

/// The engine's run of one scheme; the Python wrapper `uavcomp.simulate` documents it and turns
/// the dict into a `SimulationResult`.
#[pyfunction]
#[pyo3(signature = (net, scheme, thresholds_db, drops, seed, threads))]
#[allow(clippy::needless_pass_by_value)]
pub(crate) fn _simulate<'py>(
    py: Python<'py>,
    net: Bound<'py, PyAny>,
    scheme: Bound<'py, PyAny>,
    thresholds_db: Option<Bound<'py, PyAny>>,
    drops: Bound<'py, PyAny>,
    seed: Bound<'py, PyAny>,
    threads: Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let net = net
        .cast::<Network>()
        .map_err(|_| crate::errors::wrong_type("net", "a uavcomp.Network", &net))?
        .borrow()
        .inner
        .clone();
    let scheme = resolve_scheme(&text("scheme", &scheme)?, net.k())?;
    let thresholds = match &thresholds_db {
        None => DEFAULT_THRESHOLDS_DB.to_vec(),
        Some(t) => {
            let a = crate::args::thresholds_db(t)?;
            if a.shape.len() > 1 || a.values.is_empty() {
                return Err(invalid(
                    "thresholds_db",
                    format!("an array of shape {:?}", a.shape),
                    "a scalar or a non-empty 1-d sequence of thresholds in dB",
                ));
            }
            a.values
        }
    };
    let drops = integer("drops", &drops, 1, MAX_DROPS)?;
    let seed = crate::args::seed(&seed)?;
    let threads = crate::args::threads(&threads)?;
    let k = net.k();
    let cfg =
        RunConfig::new(net, vec![scheme], thresholds.clone(), drops, seed).map_err(engine_error)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(internal)?;
    let est = interruptible(py, move |cancel| {
        pool.install(|| run_cancellable(&cfg, &cancel))
    })?
    .map_err(engine_error)?;
    let e = &est[0];
    let cov = e.coverage().map_err(engine_error)?;
    let out = PyDict::new(py);
    out.set_item("scheme", scheme.name(k))?;
    out.set_item("k", scheme.size(k))?;
    out.set_item("seed", seed)?;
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
            out.set_item("rate_note", crate::errors::for_python(&err.to_string()))?;
        }
    }
    out.set_item("drops", e.drops())?;
    let (short, short_ci) = e.short_fraction().map_err(engine_error)?;
    out.set_item("short_drop_fraction", short)?;
    out.set_item("short_drop_fraction_ci95", short_ci)?;
    Ok(out)
}
