//! The Monte Carlo over drops of the serving scenario, chunked like the engine: [`CHUNK`]
//! drops per chunk, one `ChaCha8Rng` stream per chunk (`seed_from_u64(seed)`,
//! `set_stream(chunk)`), per-chunk results merged exactly — byte-identical for any thread count.
//! Several scenarios can run on common drops ([`run_variants`]): each drop of each variant
//! starts from the same point of the chunk's stream, so the differences between variants are
//! paired.

use montecarlo::stats::Paired;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;
use std::sync::atomic::{AtomicU64, Ordering};

use crate::config::{CHUNK, MAX_DROPS, ServingConfig, Strategy};
use crate::error::{Error, Result, invalid};
use crate::estimate::{DropSummary, ServingEstimate};
use crate::trajectory::{DropOutcome, simulate_drop};

fn chunk_rng(seed: u64, chunk: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(chunk);
    r
}

/// A generator at the same point of the same stream as `r` (ChaCha8 is seekable: seed,
/// stream and word position define its state).
fn fork(r: &ChaCha8Rng) -> ChaCha8Rng {
    let mut f = ChaCha8Rng::from_seed(r.get_seed());
    f.set_stream(r.get_stream());
    f.set_word_pos(r.get_word_pos());
    f
}

/// Chunks evaluated in parallel before their results are folded (in chunk order) into the
/// total: memory independent of the number of drops (an estimate along a 401-step trajectory
/// holds ≈ 2 MB of exact sums, so 16 in flight).
const BATCH: u64 = 16;

/// Most variants of one [`run_variants`].
pub const MAX_VARIANTS: usize = 64;

/// Paired differences of one variant against the first, per strategy.
#[derive(Clone, Debug, PartialEq, Serialize)]
struct VariantContrast {
    /// Per strategy and threshold: each drop's time-averaged coverage (this variant, first).
    time_covered: [Vec<Paired>; 3],
    /// Per strategy: each drop's time-averaged rate (this variant, first), over the drops that
    /// are rate drops in both.
    rate: [Paired; 3],
}

impl VariantContrast {
    fn new(nth: usize) -> Self {
        Self {
            time_covered: std::array::from_fn(|_| vec![Paired::default(); nth]),
            rate: std::array::from_fn(|_| Paired::default()),
        }
    }

    fn add(&mut self, v: &DropSummary, first: &DropSummary) {
        for s in 0..3 {
            for (p, (a, b)) in self.time_covered[s]
                .iter_mut()
                .zip(v.time_covered[s].iter().zip(&first.time_covered[s]))
            {
                p.add(*a, *b);
            }
        }
        if let (Some(a), Some(b)) = (v.rate, first.rate) {
            for s in 0..3 {
                self.rate[s].add(a[s], b[s]);
            }
        }
    }

    fn merge(&mut self, o: &Self) {
        for s in 0..3 {
            for (a, b) in self.time_covered[s].iter_mut().zip(&o.time_covered[s]) {
                a.merge(b);
            }
            self.rate[s].merge(&o.rate[s]);
        }
    }
}

/// The result of [`run_variants`]: each variant's estimate, and the paired differences of
/// each variant against the first on the same drops.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Variants {
    /// The estimate of each variant, in the order given.
    pub estimates: Vec<ServingEstimate>,
    /// Per variant (the first's is empty): its differences against the first.
    contrasts: Vec<VariantContrast>,
}

impl Variants {
    fn contrast(&self, v: usize) -> Result<&VariantContrast> {
        if v == 0 || v >= self.estimates.len() {
            return Err(invalid(
                "variant index",
                v as f64,
                "in 1..variants (differences are against variant 0)",
            ));
        }
        Ok(&self.contrasts[v])
    }

    /// The paired difference of strategy `s`'s time-averaged coverage, variant `v` minus
    /// variant 0, per threshold, with the half-width of its 95 % interval.
    ///
    /// # Errors
    /// v = 0 or out of range; fewer than two drops.
    pub fn coverage_difference(&self, v: usize, s: Strategy) -> Result<Vec<(f64, f64)>> {
        self.contrast(v)?.time_covered[s.index()]
            .iter()
            .map(|p| Ok(p.difference("coverage difference between variants")?))
            .collect()
    }

    /// The paired difference of strategy `s`'s time-averaged rate (nats), variant `v` minus
    /// variant 0, with the half-width of its 95 % interval.
    ///
    /// # Errors
    /// As [`Self::coverage_difference`]; a variant whose rate is not reported.
    pub fn rate_difference(&self, v: usize, s: Strategy) -> Result<(f64, f64)> {
        let c = self.contrast(v)?;
        self.estimates[v].time_averaged_rate(s)?;
        self.estimates[0].time_averaged_rate(s)?;
        Ok(c.rate[s.index()].difference("rate difference between variants")?)
    }
}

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
    let mut v = run_variants(std::slice::from_ref(cfg), drops, seed, progress)?;
    Ok(v.estimates.remove(0))
}

/// Several variants of the scenario on common drops: drop i of chunk c of every variant starts
/// from the point of stream c where variant 0's drop i starts (variant 0 draws exactly as
/// [`run`] does), so a variant that differs only after the drop is drawn (τ, R₀, the field,
/// the link dynamics, the speed of a motion whose heading is drawn alike) sees the same
/// network, and the differences against variant 0 are paired ([`Variants`]).
///
/// # Errors
/// No variant or more than [`MAX_VARIANTS`]; variants with different thresholds; as [`run`].
pub fn run_variants(
    cfgs: &[ServingConfig],
    drops: u64,
    seed: u64,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<Variants> {
    if drops == 0 || drops > MAX_DROPS {
        return Err(invalid("drops", drops as f64, "in [1, MAX_DROPS = 2^40]"));
    }
    if cfgs.is_empty() || cfgs.len() > MAX_VARIANTS {
        return Err(invalid(
            "number of variants",
            cfgs.len() as f64,
            "in [1, MAX_VARIANTS = 64]",
        ));
    }
    let th = cfgs[0].thresholds_db();
    if cfgs.iter().any(|c| c.thresholds_db() != th) {
        return Err(Error::InvalidParameter {
            name: "thresholds of the variants (dB)",
            value: th.len() as f64,
            valid: "the same thresholds in every variant",
        });
    }
    let thr: Vec<f64> = th.iter().map(|d| 10f64.powf(d / 10.0)).collect();
    let empty = || Variants {
        estimates: cfgs.iter().map(ServingEstimate::new).collect(),
        contrasts: (0..cfgs.len())
            .map(|v| VariantContrast::new(if v == 0 { 0 } else { thr.len() }))
            .collect(),
    };
    let chunks = drops.div_ceil(CHUNK);
    let done = AtomicU64::new(0);
    let mut total = empty();
    let mut first = 0;
    while first < chunks {
        let last = (first + BATCH).min(chunks);
        let part: Vec<Result<Variants>> = (first..last)
            .into_par_iter()
            .map(|c| {
                let mut rng = chunk_rng(seed, c);
                let n = CHUNK.min(drops - c * CHUNK);
                let mut acc = empty();
                for _ in 0..n {
                    let at = (cfgs.len() > 1).then(|| fork(&rng));
                    let d: DropOutcome = simulate_drop(&cfgs[0], 0, &mut rng)?;
                    let s0 = acc.estimates[0].add(&d, cfgs[0].network().k(), &thr);
                    let Some(at) = &at else { continue };
                    for (v, cfg) in cfgs.iter().enumerate().skip(1) {
                        let mut r = fork(at);
                        let d = simulate_drop(cfg, 0, &mut r)?;
                        let sv = acc.estimates[v].add(&d, cfg.network().k(), &thr);
                        acc.contrasts[v].add(&sv, &s0);
                    }
                }
                progress(done.fetch_add(n, Ordering::Relaxed) + n, drops);
                Ok(acc)
            })
            .collect();
        for p in part {
            let p = p?;
            for (a, b) in total.estimates.iter_mut().zip(&p.estimates) {
                a.merge(b);
            }
            for (a, b) in total.contrasts.iter_mut().zip(&p.contrasts) {
                a.merge(b);
            }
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
