//! The one place that calls the Monte Carlo engine: chunk ranges in, mergeable runs out.
//!
//! A study's simulation work is the engine's chunks (`montecarlo::CHUNK` drops each, stream =
//! chunk index), so any split of a point's chunks over shards draws the same drops, and the
//! engine's exact, associative and commutative merge makes [`fold`] give the same bits for any
//! partition.

use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::ops::Range;
use std::sync::atomic::{AtomicU64, Ordering};
use uavcomp::montecarlo::{self, CHUNK, Estimate, RunConfig};

/// The simulation of a contiguous range of chunks of one scenario (one estimate per scheme).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct Run {
    /// First chunk.
    pub first: u64,
    /// One past the last chunk.
    pub end: u64,
    /// Estimates, one per scheme of the configuration.
    pub estimates: Vec<Estimate>,
}

/// Number of chunks of a configuration: ⌈drops / CHUNK⌉.
pub fn n_chunks(cfg: &RunConfig) -> u64 {
    montecarlo::n_chunks(cfg)
}

/// Simulates the chunks `chunks` of `cfg` on the current rayon pool (the engine's `run_chunks`:
/// chunk c always draws stream c of the seed); `progress(n)` is called with the number of
/// chunks just finished (from worker threads).
///
/// # Errors
/// The engine's errors (chunk range, configuration).
pub fn run_chunks(
    cfg: &RunConfig,
    chunks: Range<u64>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Run> {
    let (first, end) = (chunks.start, chunks.end);
    let reported = AtomicU64::new(0);
    let estimates = montecarlo::run_chunks(cfg, chunks, &|done_drops, _| {
        let c = done_drops / CHUNK;
        let before = reported.fetch_max(c, Ordering::Relaxed);
        if c > before {
            progress(c - before);
        }
    })?;
    let rest = (end - first).saturating_sub(reported.load(Ordering::Relaxed));
    if rest > 0 {
        progress(rest);
    }
    Ok(Run {
        first,
        end,
        estimates,
    })
}

/// Merges the runs of one configuration, checking that they cover every chunk
/// `0..n_chunks(cfg)` exactly once. The engine's merge is exact, so any partition into runs
/// gives the bits of the whole run; sorting by chunk makes the gap/overlap check simple.
///
/// # Errors
/// [`Error::Parts`] for a gap, an overlap or a run with another number of schemes; the engine's
/// merge errors (mismatched estimates).
pub fn fold(cfg: &RunConfig, runs: &[Run]) -> Result<Vec<Estimate>> {
    let mut order: Vec<&Run> = runs.iter().collect();
    order.sort_by_key(|r| (r.first, r.end));
    let mut total: Option<Vec<Estimate>> = None;
    let mut next = 0;
    for r in order {
        if r.first != next || r.end <= r.first {
            return Err(Error::Parts(format!(
                "chunks {}..{} do not continue chunk {next} (a gap or an overlap: parts of different shard layouts?)",
                r.first, r.end
            )));
        }
        if r.estimates.len() != cfg.schemes().len() {
            return Err(Error::Parts(format!(
                "chunks {}..{} hold {} estimates, expected {}",
                r.first,
                r.end,
                r.estimates.len(),
                cfg.schemes().len()
            )));
        }
        match &mut total {
            None => total = Some(r.estimates.clone()),
            Some(t) => {
                for (t, e) in t.iter_mut().zip(&r.estimates) {
                    t.merge(e)?;
                }
            }
        }
        next = r.end;
    }
    let n = n_chunks(cfg);
    if next != n {
        return Err(Error::Parts(format!("chunks {next}..{n} are missing")));
    }
    total.ok_or_else(|| Error::Parts("no chunk to merge".into()))
}
