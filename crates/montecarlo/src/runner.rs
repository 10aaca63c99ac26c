//! The deterministic parallel runner: fixed-size chunks, one RNG stream per chunk, exact merges.

use std::ops::Range;
use std::sync::atomic::{AtomicU64, Ordering};

use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use rayon::prelude::*;
use stochgeo::Network;

use crate::estimate::validate_thresholds;
use crate::evaluate::{Rules, Scratch, evaluate_all};
use crate::fastmath::PhiloxKey;
use crate::link::LinkModel;
use crate::paper::{FastBuffers, FastKernel, KernelWork, Samplers, Serving};
pub use crate::realisation::MAX_MEAN_UAVS;
use crate::realisation::{DropSample, Realisation, check_mean_count};
use crate::scheme::Target;
use crate::{Error, Estimate, Histogram, Result, Scheme};

/// Largest CoMP set size of a scheme (a bound on per-drop work; the paper uses ≤ 4).
pub const MAX_COMP_SIZE: usize = 1024;

/// The probability that a served drop of a CoMP set of `set_size` UAVs has SINR = +∞
/// (dimensionless): P(N ≤ set size) without noise (no interferer), 0 with noise (σ² > 0 keeps
/// the SINR finite). It decides whether an ergodic rate is reported ([`Estimate::rate`]).
pub fn interference_free_probability(net: &Network, set_size: usize) -> f64 {
    if net.channel().normalized_noise() > 0.0 {
        0.0
    } else {
        net.at_most_probability(set_size)
    }
}

/// The engine's full drop of a network: every UAV on the disk with its link, nearest first —
/// the paper channel's batched drop for the paper's channel, the link model's drop otherwise
/// (one law, [`LinkModel::drop`]).
#[derive(Clone, Debug)]
pub struct DropSampler {
    paper: Option<Samplers>,
    model: LinkModel,
}

impl DropSampler {
    /// The drop of `net`.
    ///
    /// # Errors
    /// A network on the infinite plane or with λπR² above [`MAX_MEAN_UAVS`].
    pub fn new(net: &Network) -> Result<Self> {
        check_mean_count(net)?;
        Ok(Self {
            paper: if net.channel().is_paper() {
                Some(Samplers::new(net)?)
            } else {
                None
            },
            model: LinkModel::new(net)?,
        })
    }

    /// The network's link model.
    pub fn link_model(&self) -> &LinkModel {
        &self.model
    }

    /// Fills `drop` with one realisation drawn from `rng`.
    pub fn drop<R: rand::Rng + ?Sized>(&self, rng: &mut R, drop: &mut Realisation) {
        match &self.paper {
            Some(s) => s.full_drop(rng, drop),
            None => self.model.drop(rng, drop),
        }
    }
}

/// Simulates one drop of `net` and evaluates every scheme on it (common random numbers; the
/// proposed scheme at the network's k). Entries are `None` for a scheme the drop cannot serve
/// (too few UAVs).
///
/// # Errors
/// A network on the infinite plane or with λπR² above [`MAX_MEAN_UAVS`].
pub fn simulate_drop<R: rand::Rng + ?Sized>(
    net: &Network,
    schemes: &[Scheme],
    rng: &mut R,
) -> Result<Vec<Option<DropSample>>> {
    let mut d = Realisation::default();
    DropSampler::new(net)?.drop(rng, &mut d);
    let targets = Target::all_of(schemes, net.k());
    Ok(evaluate_all(&d, &targets, &Rules::of(net), &mut Scratch::default()).to_vec())
}

/// Drops per chunk: chunk c holds drops c·CHUNK … (c+1)·CHUNK − 1 and draws them from stream c
/// of the seed's ChaCha8 generator (the interferers beyond the K nearest, on the fast and the
/// all-scheme kernel paths: the Philox4x32-7 counters (interferer, drop within the chunk, c)
/// under key = seed).
pub const CHUNK: u64 = 4096;

/// Most drops of one run (2⁵³: every count stays exact as a double).
pub const MAX_DROPS: u64 = 1 << 53;

/// Most schemes evaluated on common drops in one run.
pub const MAX_SCHEMES: usize = 64;

/// What to simulate: a validated configuration (construct with [`RunConfig::new`] or
/// [`RunConfig::common_drops`], add densities with [`RunConfig::with_histograms`]).
#[derive(Clone, Debug)]
pub struct RunConfig {
    /// The network whose drops are drawn (the first member's in a common-drops run).
    network: Network,
    schemes: Vec<Scheme>,
    /// Each scheme with the CoMP size k of its network.
    targets: Vec<Target>,
    thresholds_db: Vec<f64>,
    drops: u64,
    seed: u64,
    histograms: Option<[(f64, f64, usize); 3]>,
    /// Tests only: the link model's drop also on the paper's channel (the check that the paper
    /// channel's fast paths draw the same law).
    #[cfg(test)]
    link_model_path: bool,
}

impl RunConfig {
    /// A configuration without densities: `drops` drops of `network` (on a disk) for each of
    /// `schemes` on common drops, coverage at `thresholds_db` (dB), streams from `seed`. The
    /// proposed scheme uses the network's k ([`Network::k`]).
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the value and its valid range for: no scheme or more
    /// than [`MAX_SCHEMES`], a CoMP set size outside 1..=[`MAX_COMP_SIZE`], drops outside
    /// 1..=[`MAX_DROPS`], more than [`crate::MAX_THRESHOLDS`] thresholds or one outside
    /// ±[`crate::MAX_THRESHOLD_DB`] dB, a network on the plane, or a mean UAV count λπR² above
    /// [`crate::MAX_MEAN_UAVS`].
    pub fn new(
        network: Network,
        schemes: Vec<Scheme>,
        thresholds_db: Vec<f64>,
        drops: u64,
        seed: u64,
    ) -> Result<Self> {
        let targets = Target::all_of(&schemes, network.k());
        Self::build(network, schemes, targets, thresholds_db, drops, seed)
    }

    /// A configuration whose members — each a scheme on its own network — are simulated on
    /// common drops: the networks must be equal except for their CoMP size k (the drops do not
    /// depend on k), so the proposed scheme at several k, beside baselines, sees the same
    /// drops. Estimates come in the members' order.
    ///
    /// # Errors
    /// [`Error::Incompatible`] when two members' networks differ in anything but k; otherwise
    /// those of [`RunConfig::new`].
    pub fn common_drops(
        members: Vec<(Network, Scheme)>,
        thresholds_db: Vec<f64>,
        drops: u64,
        seed: u64,
    ) -> Result<Self> {
        let Some((first, _)) = members.first() else {
            return Err(Error::InvalidParameter {
                name: "number of schemes",
                value: 0.0,
                valid: "1..=64 (MAX_SCHEMES)",
            });
        };
        let network = first.clone();
        for (net, _) in &members {
            if net.to_builder().k(network.k()).build()? != network {
                return Err(Error::Incompatible {
                    what: "networks of a common-drops run (they may differ only in k)".into(),
                });
            }
        }
        let targets = members
            .iter()
            .map(|(net, scheme)| Target {
                scheme: *scheme,
                k: net.k(),
            })
            .collect();
        let schemes = members.into_iter().map(|(_, s)| s).collect();
        Self::build(network, schemes, targets, thresholds_db, drops, seed)
    }

    fn build(
        network: Network,
        schemes: Vec<Scheme>,
        targets: Vec<Target>,
        thresholds_db: Vec<f64>,
        drops: u64,
        seed: u64,
    ) -> Result<Self> {
        if schemes.is_empty() || schemes.len() > MAX_SCHEMES {
            return Err(Error::InvalidParameter {
                name: "number of schemes",
                value: schemes.len() as f64,
                valid: "1..=64 (MAX_SCHEMES)",
            });
        }
        if drops == 0 || drops > MAX_DROPS {
            return Err(Error::InvalidParameter {
                name: "drops",
                value: drops as f64,
                valid: "1..=2^53 (MAX_DROPS)",
            });
        }
        validate_thresholds(&thresholds_db)?;
        for t in &targets {
            if t.size() == 0 || t.size() > MAX_COMP_SIZE {
                return Err(Error::InvalidParameter {
                    name: "CoMP set size",
                    value: t.size() as f64,
                    valid: "1..=1024 (MAX_COMP_SIZE)",
                });
            }
        }
        check_mean_count(&network)?;
        LinkModel::new(&network)?;
        Ok(Self {
            network,
            schemes,
            targets,
            thresholds_db,
            drops,
            seed,
            histograms: None,
            #[cfg(test)]
            link_model_path: false,
        })
    }

    /// The same configuration with log-binned densities of S (W), I (W) and SIR: (lo, hi, bins)
    /// for each, as in [`Histogram::log_spaced`].
    ///
    /// # Errors
    /// The bounds or bin counts of [`Histogram::log_spaced`].
    pub fn with_histograms(mut self, bins: [(f64, f64, usize); 3]) -> Result<Self> {
        for (lo, hi, n) in bins {
            Histogram::log_spaced(lo, hi, n)?;
        }
        self.histograms = Some(bins);
        Ok(self)
    }

    /// The network simulated (in a common-drops run: the first member's; the others differ
    /// from it only in k).
    pub fn network(&self) -> &Network {
        &self.network
    }

    /// The schemes, evaluated on common drops (one [`Estimate`] each, in this order).
    pub fn schemes(&self) -> &[Scheme] {
        &self.schemes
    }

    /// The CoMP size k of each scheme's network, in the order of [`Self::schemes`] (all
    /// [`Network::k`] of [`Self::network`] unless built by [`RunConfig::common_drops`]).
    pub fn comp_sizes(&self) -> Vec<usize> {
        self.targets.iter().map(|t| t.k).collect()
    }

    /// Coverage thresholds (dB).
    pub fn thresholds_db(&self) -> &[f64] {
        &self.thresholds_db
    }

    /// Number of drops.
    pub fn drops(&self) -> u64 {
        self.drops
    }

    /// The seed of the chunk streams.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Density bins (lo, hi, bins) of S, I and SIR, if requested.
    pub fn histograms(&self) -> Option<[(f64, f64, usize); 3]> {
        self.histograms
    }

    /// Empty estimates, one per scheme.
    fn empty(&self) -> Result<Vec<Estimate>> {
        self.targets
            .iter()
            .map(|&t| {
                let h = match self.histograms {
                    Some([a, b, c]) => Some([
                        Histogram::log_spaced(a.0, a.1, a.2)?,
                        Histogram::log_spaced(b.0, b.1, b.2)?,
                        Histogram::log_spaced(c.0, c.1, c.2)?,
                    ]),
                    None => None,
                };
                Estimate::new(
                    t,
                    &self.thresholds_db,
                    interference_free_probability(&self.network, t.size()),
                    h,
                )
            })
            .collect()
    }

    /// Drops in chunk `c` (< [`n_chunks`]).
    fn chunk_drops(&self, c: u64) -> u64 {
        CHUNK.min(self.drops - c * CHUNK)
    }
}

/// The chunks of a run, ⌈drops / [`CHUNK`]⌉: the unit of sharding.
pub fn n_chunks(cfg: &RunConfig) -> u64 {
    cfg.drops.div_ceil(CHUNK)
}

pub(crate) fn chunk_rng(seed: u64, chunk: u64) -> ChaCha8Rng {
    let mut r = ChaCha8Rng::seed_from_u64(seed);
    r.set_stream(chunk);
    r
}

/// Which drop path a run takes. Any channel: the link model's drop ([`LinkModel::drop`]).
/// The paper's channel, the same law by faster paths: the fast one when the only scheme is the
/// proposed one (or no CoMP), the all-scheme kernel drop when the f32 kernel applies and no
/// scheme is the Delaunay triangle, the batched full ordered drop otherwise.
#[derive(Clone, Copy)]
enum Path<'a> {
    Fast { k: usize },
    Kernel,
    Full,
    Link(&'a LinkModel),
}

impl Path<'_> {
    fn paper(targets: &[Target], s: &Samplers) -> Self {
        match targets {
            [
                t @ Target {
                    scheme: Scheme::Proposed | Scheme::WithoutComp,
                    ..
                },
            ] => Self::Fast { k: t.size() },
            _ if s.all_schemes_kernel_applies(targets) => Self::Kernel,
            _ => Self::Full,
        }
    }
}

/// Per-worker buffers, reused over the chunks a worker folds.
#[derive(Default)]
struct Work {
    drop: Realisation,
    scratch: Scratch,
    fast: FastBuffers,
    kernel: KernelWork,
    /// The serving parts of a chunk's fast-path drops, in drop order.
    serving: Vec<Option<Serving>>,
}

/// Fewest drops of one parallel task of a chunk's kernel stage: an estimate's clone and merge
/// (≈ 1–2 µs) stay below 1 % of the task (64 drops ≈ 150 µs at 450 k drops/s).
const KERNEL_TASK_MIN_DROPS: usize = 64;

/// Adds chunk `c`'s drops to `est` (`empty`: empty estimates, the identity of the merge).
///
/// # Errors
/// A merge of the chunk's parts failing (never for parts of one configuration).
#[allow(clippy::too_many_arguments)]
fn simulate_chunk(
    cfg: &RunConfig,
    s: &Samplers,
    rules: &Rules,
    path: Path<'_>,
    key: &PhiloxKey,
    c: u64,
    est: &mut [Estimate],
    empty: &[Estimate],
    w: &mut Work,
) -> Result<()> {
    let mut rng = chunk_rng(cfg.seed, c);
    // The fast path's interferers: Philox counters (j, drop within the chunk, chunk).
    let stream = |d: u64| [d as u32, c as u32, (c >> 32) as u32];
    if let (Path::Fast { k }, Some(kernel)) = (path, s.fast_kernel()) {
        // Two stages with the same draws as one drop at a time: the serving parts from the
        // chunk's ChaCha8 stream in drop order (≈ 15 % of the work), then the kernel, which
        // depends on (serving part, counter) alone, as parallel tasks of ≥ 64 drops. The
        // estimates merge exactly (integer counts, exact sums), so the bits do not depend on
        // how the tasks are split; the finer tasks let two threads share a run's last chunks
        // instead of one thread finishing a whole chunk alone.
        w.serving.clear();
        for _ in 0..cfg.chunk_drops(c) {
            let sv = s.proposed_serving(&mut rng, k);
            w.serving.push(sv);
        }
        let part = kernel_stage(s, kernel, key, &w.serving, &stream, empty)?;
        return merge_into(est, &part);
    }
    for d in 0..cfg.chunk_drops(c) {
        match path {
            Path::Fast { k } => {
                est[0].add(s.proposed_fast(&mut rng, k, key, stream(d), &mut w.fast));
            }
            Path::Kernel => {
                let samples =
                    s.all_schemes_kernel(&mut rng, &cfg.targets, key, stream(d), &mut w.kernel);
                for (e, x) in est.iter_mut().zip(samples) {
                    e.add(*x);
                }
            }
            Path::Link(model) => {
                model.drop(&mut rng, &mut w.drop);
                let samples = evaluate_all(&w.drop, &cfg.targets, rules, &mut w.scratch);
                for (e, x) in est.iter_mut().zip(samples) {
                    e.add(*x);
                }
            }
            Path::Full => {
                s.full_drop(&mut rng, &mut w.drop);
                let samples = evaluate_all(&w.drop, &cfg.targets, rules, &mut w.scratch);
                for (e, x) in est.iter_mut().zip(samples) {
                    e.add(*x);
                }
            }
        }
    }
    Ok(())
}

/// The fast path's kernel stage of one chunk: the estimate (one scheme) of the drops whose
/// serving parts are `serving` (drop d of the chunk at index d, Philox counters `stream(d)`),
/// on the current rayon pool in tasks of ≥ [`KERNEL_TASK_MIN_DROPS`] drops.
fn kernel_stage(
    s: &Samplers,
    kernel: FastKernel,
    key: &PhiloxKey,
    serving: &[Option<Serving>],
    stream: &(dyn Fn(u64) -> [u32; 3] + Sync),
    empty: &[Estimate],
) -> Result<Vec<Estimate>> {
    serving
        .par_iter()
        .enumerate()
        .with_min_len(KERNEL_TASK_MIN_DROPS)
        .fold(
            || empty.to_vec(),
            |mut est, (d, sv)| {
                let x = sv.map(|sv| s.proposed_kernel_sample(kernel, &sv, key, stream(d as u64)));
                est[0].add(x);
                est
            },
        )
        .map(Ok)
        .try_reduce(
            || empty.to_vec(),
            |mut a, b| {
                merge_into(&mut a, &b)?;
                Ok(a)
            },
        )
}

fn merge_into(a: &mut [Estimate], b: &[Estimate]) -> Result<()> {
    for (x, y) in a.iter_mut().zip(b) {
        x.merge(y)?;
    }
    Ok(())
}

/// Runs the chunks `chunks` (a sub-range of 0..[`n_chunks`]) on the current rayon pool and
/// returns one [`Estimate`] per scheme over their drops. Chunk c always draws from stream c of
/// the seed, and estimates merge exactly, so the estimates of any partition of 0..n_chunks,
/// merged with [`Estimate::merge`] in any order, are identical to [`run`]'s — for any pool
/// size. Memory is independent of the number of chunks (workers fold chunks as they finish).
/// `progress(done, total)` counts drops of this call, from worker threads, after each chunk.
/// An empty range gives empty estimates (0 drops), the identity of the merge.
///
/// # Errors
/// [`Error::ChunkRange`] if the range is not within 0..n_chunks.
pub fn run_chunks(
    cfg: &RunConfig,
    chunks: Range<u64>,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<Vec<Estimate>> {
    let n = n_chunks(cfg);
    if chunks.start > chunks.end || chunks.end > n {
        return Err(Error::ChunkRange {
            start: chunks.start,
            end: chunks.end,
            n_chunks: n,
        });
    }
    let s = Samplers::new(&cfg.network)?;
    let rules = Rules::of(&cfg.network);
    // Any other channel draws from its link model: same chunks, streams and merge.
    #[cfg(test)]
    let paper = cfg.network.channel().is_paper() && !cfg.link_model_path;
    #[cfg(not(test))]
    let paper = cfg.network.channel().is_paper();
    let model = if paper {
        None
    } else {
        Some(LinkModel::new(&cfg.network)?)
    };
    let path = model
        .as_ref()
        .map_or_else(|| Path::paper(&cfg.targets, &s), Path::Link);
    let empty = cfg.empty()?;
    let key = PhiloxKey::from_seed(cfg.seed);
    let first = chunks.start * CHUNK;
    let total = (chunks.end * CHUNK).min(cfg.drops) - first.min(cfg.drops);
    let done = AtomicU64::new(0);
    chunks
        .into_par_iter()
        .fold(
            || (Ok(empty.clone()), Work::default()),
            |(est, mut work), c| {
                let est = est.and_then(|mut est| {
                    simulate_chunk(cfg, &s, &rules, path, &key, c, &mut est, &empty, &mut work)?;
                    Ok(est)
                });
                let d = cfg.chunk_drops(c);
                progress(done.fetch_add(d, Ordering::Relaxed) + d, total);
                (est, work)
            },
        )
        .map(|(est, _)| est)
        .try_reduce(
            || empty.clone(),
            |mut a, b| {
                merge_into(&mut a, &b)?;
                Ok(a)
            },
        )
}

/// Runs the whole simulation on the current rayon pool: [`run_chunks`] over 0..[`n_chunks`].
/// Results are byte-identical for any pool size. The thread pool is the caller's.
///
/// # Errors
/// Invalid configuration.
pub fn run(cfg: &RunConfig, progress: &(dyn Fn(u64, u64) + Sync)) -> Result<Vec<Estimate>> {
    run_chunks(cfg, 0..n_chunks(cfg), progress)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The two-stage chunk (serving parts, then the kernel as parallel tasks) gives the bytes
    /// of drawing each drop whole, one after the other ([`Samplers::proposed_fast`]: serving
    /// set, count and kernel of drop d before drop d + 1), on 1 and 2 threads, for a run whose
    /// last chunk is partial, with short drops (sparse network) and without.
    #[test]
    fn two_stage_chunks_give_the_bytes_of_one_drop_at_a_time() {
        let dense = Network::builder().build().unwrap();
        let sparse = Network::builder()
            .density_per_km2(2.0)
            .disk(800.0)
            .build()
            .unwrap();
        for (net, k) in [(dense, 4), (sparse, 3)] {
            let net = net.to_builder().k(k).build().unwrap();
            let cfg = RunConfig::new(
                net,
                vec![Scheme::Proposed],
                vec![-5.0, 0.0, 5.0],
                2 * CHUNK + 1000,
                11,
            )
            .unwrap();
            let s = Samplers::new(&cfg.network).unwrap();
            assert!(s.fast_kernel().is_some(), "the two stages must apply");
            let key = PhiloxKey::from_seed(cfg.seed);
            let mut reference = cfg.empty().unwrap();
            let mut buf = FastBuffers::default();
            for c in 0..n_chunks(&cfg) {
                let mut rng = chunk_rng(cfg.seed, c);
                for d in 0..cfg.chunk_drops(c) {
                    let stream = [d as u32, c as u32, (c >> 32) as u32];
                    reference[0].add(s.proposed_fast(&mut rng, k, &key, stream, &mut buf));
                }
            }
            let reference = serde_json::to_string(&reference).unwrap();
            for threads in [1, 2] {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                let out = pool.install(|| run(&cfg, &|_, _| {})).unwrap();
                assert_eq!(
                    serde_json::to_string(&out).unwrap(),
                    reference,
                    "k = {k}, {threads} threads"
                );
            }
        }
    }

    /// The paper channel's paths and the link model's drop draw one law: coverage, short
    /// drops and rate of every path (fast, all-scheme kernel, batched full drop) against the
    /// link model's drop on the same network, within 4σ (independent seeds), at m = 2 and at a
    /// non-integer m with fixed heights (the f64 annulus of the fast path).
    #[test]
    fn the_paper_paths_and_the_link_model_draw_one_law() {
        let nets = [
            Network::builder().disk(1500.0).build().unwrap(),
            Network::builder()
                .disk(1500.0)
                .nakagami(1.7, 1.0)
                .heights(stochgeo::HeightLaw::Fixed(80.0))
                .k(2)
                .build()
                .unwrap(),
        ];
        let drops = 40_000;
        let th = vec![-5.0, 0.0, 5.0];
        for net in nets {
            for schemes in [
                vec![Scheme::Proposed],
                vec![Scheme::Proposed, Scheme::Conventional { n: 2 }],
                vec![Scheme::Proposed, Scheme::DelaunayTriangle],
            ] {
                let fast =
                    RunConfig::new(net.clone(), schemes.clone(), th.clone(), drops, 5).unwrap();
                let mut link = RunConfig::new(net.clone(), schemes, th.clone(), drops, 6).unwrap();
                link.link_model_path = true;
                let a = run(&fast, &|_, _| {}).unwrap();
                let b = run(&link, &|_, _| {}).unwrap();
                for (x, y) in a.iter().zip(&b) {
                    for (p, q) in x.coverage().unwrap().iter().zip(y.coverage().unwrap()) {
                        let sd = (p.p * (1.0 - p.p) * 2.0 / drops as f64).sqrt().max(1e-4);
                        assert!(
                            (p.p - q.p).abs() < 4.0 * sd,
                            "{} at {} dB: {} vs {}",
                            x.name(),
                            p.threshold_db,
                            p.p,
                            q.p
                        );
                    }
                    let (r, s) = (x.rate().unwrap(), y.rate().unwrap());
                    let sd = (r.ci95.powi(2) + s.ci95.powi(2)).sqrt() / 1.96;
                    assert!((r.nats - s.nats).abs() < 4.0 * sd, "{}: rate", x.name());
                }
            }
        }
    }
}
