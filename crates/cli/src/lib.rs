//! The `uavcomp` command-line program as a library: `eval` (one scenario), `study` (parameter
//! sweeps split into shards of the engine's chunks, resumable, with an exact merge), `merge`,
//! `plot` (curves of a study's outputs through `output::plot`), `optimize` (network design:
//! argmin over the exact analysis, verified at the optimum), and the Slurm tooling (job-array
//! scripts, a one-node local cluster for tests). [`command`] is the layer of `study` and `merge`
//! that draws the default plots after the study machinery wrote its tables.
//!
//! One serde struct, [`ScenarioArgs`], is the `eval` flags, `eval --config` TOML, a study's
//! `[fixed]` table and each study point; [`ScenarioArgs::resolve`] is its only validation.
//! `cargo xtask eval` calls [`eval::eval_and_print`], the binary calls the same.

pub mod channel_args;
pub mod command;
pub mod engine;
mod error;
pub mod eval;
pub mod optimize;
mod optimize_output;
mod optimize_run;
pub mod plot;
pub mod progress;
pub mod scenario;
pub mod slurm;
pub mod study;

pub use error::{Error, Result, finite};
pub use scenario::{Params, Scenario, ScenarioArgs};

use std::path::Path;

/// Most threads of a rayon pool: 1024. Results never depend on the thread count; the bound
/// only stops a typo (10⁸ threads) from stalling the machine. It is fixed, not derived from
/// this machine's CPUs, so a study valid on a cluster node is valid on a laptop.
pub const MAX_THREADS: usize = 1024;

/// A rayon pool of `threads` threads (1 ..= [`MAX_THREADS`]).
///
/// # Errors
/// [`Error::Invalid`] outside the range; the OS refusing threads.
pub fn pool(threads: usize) -> Result<rayon::ThreadPool> {
    if !(1..=MAX_THREADS).contains(&threads) {
        return Err(Error::invalid(
            "threads (--threads)",
            threads,
            format!("1 ..= {MAX_THREADS}"),
        ));
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Slurm(format!("cannot start {threads} threads: {e}")))
}

/// Writes `bytes` to `path` atomically: a temporary file in the same folder, flushed, then
/// renamed over `path` (readers see the old file or the new one, never a part).
///
/// # Errors
/// [`Error::Io`] naming the path.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    // One atomic writer for the project: `output`'s (temporary name, fsync, rename).
    output::write_atomic(path, bytes).map_err(|e| match e {
        output::Error::Io { path, source, .. } => Error::io(&path, source),
        other => Error::io(path, std::io::Error::other(other.to_string())),
    })
}

/// The text of an input file (a study, a problem, a scenario).
///
/// # Errors
/// [`Error::Input`] if it cannot be read, [`Error::Parse`] if it is not UTF-8 (both exit 2).
pub fn read_text(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|e| Error::input(path, e))?;
    String::from_utf8(bytes).map_err(|e| Error::Parse {
        path: path.into(),
        message: e.to_string(),
    })
}

/// FNV-1a (64 bit) of `bytes`, as 16 hex digits: a study's id (of its canonical text) and a part
/// file's checksum (a check against accidents, not a cryptographic hash).
pub fn fnv1a64(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}
