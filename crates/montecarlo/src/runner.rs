//! The deterministic parallel runner.

use crate::drop::{Drop, FastBuffers, Samplers, Scratch, evaluate_all};
use crate::{Error, Estimate, Histogram, Result, Scheme};
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};
use stochgeo::Network;

/// Drops per chunk: each chunk has its own RNG stream (seed, chunk index).
pub const CHUNK: u64 = 4096;

/// What to simulate.
#[derive(Clone, Debug)]
pub struct RunConfig {
    /// The network (must be on a disk).
    pub network: Network,
    /// Schemes, evaluated on common drops.
    pub schemes: Vec<Scheme>,
    /// Coverage thresholds (dB).
    pub thresholds_db: Vec<f64>,
    /// Number of drops.
    pub drops: u64,
    /// Seed.
    pub seed: u64,
    /// Log-binned densities of S, I, SIR: (lo, hi, bins) for each.
    pub histograms: Option<[(f64, f64, usize); 3]>,
}

impl RunConfig {
    /// A configuration without densities.
    ///
    /// # Errors
    /// No scheme, zero drops, non-finite thresholds, a network on the plane.
    pub fn new(
        network: Network,
        schemes: Vec<Scheme>,
        thresholds_db: Vec<f64>,
        drops: u64,
        seed: u64,
    ) -> Result<Self> {
        if schemes.is_empty() {
            return Err(Error::InvalidParameter {
                name: "number of schemes",
                value: 0.0,
                valid: ">= 1",
            });
        }
        if drops == 0 {
            return Err(Error::InvalidParameter {
                name: "drops",
                value: 0.0,
                valid: ">= 1",
            });
        }
        if let Some(t) = thresholds_db.iter().find(|t| !t.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "threshold (dB)",
                value: *t,
                valid: "finite",
            });
        }
        for s in &schemes {
            if s.size() == 0 {
                return Err(Error::InvalidParameter {
                    name: "CoMP set size",
                    value: 0.0,
                    valid: ">= 1",
                });
            }
        }
        Samplers::new(&network)?;
        Ok(Self {
            network,
            schemes,
            thresholds_db,
            drops,
            seed,
            histograms: None,
        })
    }
}

fn chunk_rng(seed: u64, chunk: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(chunk);
    r
}

/// Runs the simulation on the current rayon pool. `progress(done, total)` is called after each
/// chunk (from worker threads). Results are byte-identical for any pool size: chunk c always
/// uses stream c of the seed, and chunk results are merged in chunk order.
///
/// # Errors
/// Invalid configuration.
pub fn run(cfg: &RunConfig, progress: &(dyn Fn(u64, u64) + Sync)) -> Result<Vec<Estimate>> {
    // channel (Issue 12): a non-default channel is sampled by channel_drop.rs.
    if !cfg.network.channel().is_paper() {
        return crate::channel_drop::run(cfg, progress);
    }
    let s = Samplers::new(&cfg.network)?;
    let chunks = cfg.drops.div_ceil(CHUNK);
    let done = AtomicU64::new(0);
    let empty = || {
        cfg.schemes
            .iter()
            .map(|_| {
                Estimate::new(
                    &cfg.thresholds_db,
                    cfg.histograms
                        .map(|h| h.map(|(lo, hi, b)| Histogram::log_spaced(lo, hi, b))),
                )
            })
            .collect::<Vec<_>>()
    };
    let fast = match cfg.schemes.as_slice() {
        [Scheme::Proposed { k }] => Some(*k),
        [Scheme::WithoutComp] => Some(1),
        _ => None,
    };
    let per_chunk: Vec<Vec<Estimate>> = (0..chunks)
        .into_par_iter()
        .map(|c| {
            let mut rng = chunk_rng(cfg.seed, c);
            let n = CHUNK.min(cfg.drops - c * CHUNK);
            let mut est = empty();
            let mut drop = Drop::default();
            let mut scratch = Scratch::default();
            let mut buf = FastBuffers::default();
            for _ in 0..n {
                if let Some(k) = fast {
                    est[0].add(s.proposed_fast(&mut rng, k, &mut buf));
                } else {
                    s.full_drop(&mut rng, &mut drop);
                    for (e, x) in est.iter_mut().zip(
                        evaluate_all(&s, &drop, &cfg.schemes, &mut scratch)
                            .iter()
                            .copied(),
                    ) {
                        e.add(x);
                    }
                }
            }
            let d = done.fetch_add(n, Ordering::Relaxed) + n;
            progress(d, cfg.drops);
            est
        })
        .collect();
    let mut total = empty();
    for chunk in &per_chunk {
        for (t, e) in total.iter_mut().zip(chunk) {
            t.merge(e);
        }
    }
    Ok(total)
}
