//! The one place that calls the Monte Carlo engine: chunk ranges in, mergeable runs out.
//!
//! A study's simulation work is the engine's chunks (`montecarlo::CHUNK` drops each, stream =
//! chunk index), so any split of a point's chunks over shards draws the same drops. [`fold`]
//! merges the runs of one point in chunk order; it is exact for any partition because every run
//! is merged the same way whatever shard computed it.

use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::ops::Range;
use uavcomp::montecarlo::{CHUNK, Estimate, RunConfig, run};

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
    cfg.drops.div_ceil(CHUNK)
}

/// Simulates the chunks `chunks` of `cfg` on the current rayon pool; `progress(n)` is called
/// with the number of chunks just finished (from worker threads).
///
/// Until the engine's `run_chunks` lands (Issue 11), each chunk c is the engine's `run` of
/// `min(CHUNK, rest)` drops with seed `chunk_seed(seed, c)`, returned as its own [`Run`]; the
/// per-chunk runs make the chunk-order fold exact with today's float sums.
///
/// # Errors
/// The engine's configuration errors.
pub fn run_chunks(
    cfg: &RunConfig,
    chunks: Range<u64>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Vec<Run>> {
    use rayon::prelude::*;
    let n = n_chunks(cfg);
    if chunks.end > n || chunks.start > chunks.end {
        return Err(Error::invalid(
            "chunk range",
            format!("{}..{}", chunks.start, chunks.end),
            format!("within 0..{n}"),
        ));
    }
    chunks
        .into_par_iter()
        .map(|c| {
            let drops = CHUNK.min(cfg.drops - c * CHUNK);
            let sub = RunConfig::new(
                cfg.network.clone(),
                cfg.schemes.clone(),
                cfg.thresholds_db.clone(),
                drops,
                chunk_seed(cfg.seed, c),
            )?;
            let estimates = run(&sub, &|_, _| {})?;
            progress(1);
            Ok(Run {
                first: c,
                end: c + 1,
                estimates,
            })
        })
        .collect()
}

/// A per-chunk seed (SplitMix64 of seed and chunk) for the interim per-chunk runs.
fn chunk_seed(seed: u64, chunk: u64) -> u64 {
    let mut z = seed ^ chunk.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// An estimate with nothing in it, for `cfg`'s thresholds.
pub fn empty(cfg: &RunConfig) -> Vec<Estimate> {
    cfg.schemes
        .iter()
        .map(|_| Estimate::new(&cfg.thresholds_db, None))
        .collect()
}

/// Merges the runs of one configuration in chunk order, checking that they cover every chunk
/// `0..n_chunks(cfg)` exactly once.
///
/// # Errors
/// [`Error::Parts`] for a gap, an overlap or a run with another number of schemes.
pub fn fold(cfg: &RunConfig, runs: &[Run]) -> Result<Vec<Estimate>> {
    let mut order: Vec<&Run> = runs.iter().collect();
    order.sort_by_key(|r| (r.first, r.end));
    let mut total = empty(cfg);
    let mut next = 0;
    for r in order {
        if r.first != next || r.end <= r.first {
            return Err(Error::Parts(format!(
                "chunks {}..{} do not continue chunk {next} (a gap or an overlap: parts of different shard layouts?)",
                r.first, r.end
            )));
        }
        if r.estimates.len() != total.len() {
            return Err(Error::Parts(format!(
                "chunks {}..{} hold {} estimates, expected {}",
                r.first,
                r.end,
                r.estimates.len(),
                total.len()
            )));
        }
        for (t, e) in total.iter_mut().zip(&r.estimates) {
            merge_into(t, e)?;
        }
        next = r.end;
    }
    let n = n_chunks(cfg);
    if next != n {
        return Err(Error::Parts(format!("chunks {next}..{n} are missing")));
    }
    Ok(total)
}

/// Merges `e` into `t` (the engine's merge; thresholds must match).
fn merge_into(t: &mut Estimate, e: &Estimate) -> Result<()> {
    if t.thresholds_db != e.thresholds_db {
        return Err(Error::Parts(
            "estimates with different thresholds cannot be merged".into(),
        ));
    }
    t.merge(e);
    Ok(())
}
