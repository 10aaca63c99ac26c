//! The Monte Carlo over drops of the serving scenario, chunked like the engine: [`CHUNK`]
//! drops per chunk, one `ChaCha8Rng` stream per chunk (`seed_from_u64(seed)`,
//! `set_stream(chunk)`), per-chunk results merged exactly — byte-identical for any thread count.

use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::config::{CHUNK, MAX_DROPS, ServingConfig};
use crate::error::{Result, invalid};
use crate::estimate::ServingEstimate;
use crate::trajectory::{DropOutcome, simulate_drop};

fn chunk_rng(seed: u64, chunk: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(chunk);
    r
}

/// Chunks evaluated in parallel before their results are folded (in chunk order) into the
/// total: memory independent of the number of drops.
const BATCH: u64 = 64;

/// Monte Carlo over `drops` drops on the current rayon pool. Drop i of chunk c uses stream c
/// of `seed` (after the chunk's previous drops); chunk results are merged in chunk order, so
/// the result is byte-identical for any pool size. `progress(done, total)` is called after each
/// chunk (from worker threads).
///
/// # Errors
/// Zero drops or more than [`MAX_DROPS`]; a failed tracking simulation.
pub fn run(
    cfg: &ServingConfig,
    drops: u64,
    seed: u64,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<ServingEstimate> {
    if drops == 0 || drops > MAX_DROPS {
        return Err(invalid("drops", drops as f64, "in [1, MAX_DROPS = 2^40]"));
    }
    let k = cfg.network().k();
    let thr: Vec<f64> = cfg
        .thresholds_db()
        .iter()
        .map(|d| 10f64.powf(d / 10.0))
        .collect();
    let chunks = drops.div_ceil(CHUNK);
    let done = AtomicU64::new(0);
    let mut total = ServingEstimate::new(cfg);
    let mut first = 0;
    while first < chunks {
        let last = (first + BATCH).min(chunks);
        let part: Vec<Result<ServingEstimate>> = (first..last)
            .into_par_iter()
            .map(|c| {
                let mut rng = chunk_rng(seed, c);
                let n = CHUNK.min(drops - c * CHUNK);
                let mut est = ServingEstimate::new(cfg);
                for _ in 0..n {
                    let d = simulate_drop(cfg, 0, &mut rng)?;
                    est.add(&d, k, &thr);
                }
                progress(done.fetch_add(n, Ordering::Relaxed) + n, drops);
                Ok(est)
            })
            .collect();
        for p in part {
            total.merge(&p?);
        }
        first = last;
    }
    Ok(total)
}

/// One drop of the scenario with its own stream (`seed`, stream 0) and `fading_draws` extra
/// fading draws per output time for the conditional coverage: the trajectory of Fig. "serving
/// over time".
///
/// # Errors
/// As [`simulate_drop`].
pub fn trace(cfg: &ServingConfig, seed: u64, fading_draws: usize) -> Result<DropOutcome> {
    simulate_drop(cfg, fading_draws, &mut chunk_rng(seed, 0))
}
