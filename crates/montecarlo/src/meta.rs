//! The simulated meta distribution (`docs/model.md`, "Meta distribution"): per engine drop
//! Φ (UAV positions, heights, link states) and per scheme, the conditional success
//! probability P_s(θ | Φ) = P(SINR > θ | Φ) with the fading averaged out exactly given the
//! drop ([`stochgeo::meta::ConditionalSuccess`]: a closed form without CoMP, a Gil–Pelaez
//! inversion and Richardson lattices otherwise, error ≤ ~1e-6 a drop) — never an inner Monte
//! Carlo. Over the drops: the meta distribution F̄(θ, x) = P(P_s(θ | Φ) > x) at a grid of
//! reliabilities x with Wilson 95 % intervals (pointwise) and the DKW 95 % band (simultaneous
//! over x), and the moments M_b(θ) = E[P_s^b], b = 1, 2, 3, 4 and −1 (the mean local delay),
//! with 95 % intervals, both by the one estimators of [`crate::stats`].
//!
//! The drops are the engine's full drops ([`DropSampler`]) on the run's chunks and streams
//! (one ChaCha8 stream per chunk from (seed, chunk)), evaluated by the engine's one scheme
//! evaluation ([`crate::evaluate`]), so each drop's ordinary sample (S, I + σ²) is drawn too:
//! the paired difference M_1 − coverage of the same drops ([`MetaEstimate::coverage_gap`])
//! checks the per-drop average against the drawn fading. Estimates merge exactly (integer
//! counts, exact sums): byte-identical results for any thread count.
//!
//! A drop the scheme cannot serve has P_s = 0 (the engine's short-drop convention) in F̄ and
//! M_b, b ≥ 1; M_{−1} is over the served drops.
//! The conventional scheme chooses its set by the drawn fading, so its P_s given the
//! geometry is not the success probability of one set: it is refused ([`Error::Unsupported`]).

use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;
use serde::Serialize;
use stochgeo::meta::{ConditionalSuccess, ConditionalWork, InterferingTerm, ServingTerm};

use crate::evaluate::{Rules, Scratch, chosen_set, evaluate_all};
use crate::realisation::Realisation;
use crate::runner::{CHUNK, DropSampler, RunConfig, chunk_rng, n_chunks};
use crate::scheme::Target;
use crate::stats::{Mean, Paired, Proportion, wilson};
use crate::{Error, Result, Scheme};

/// The positive moment orders b of [`MetaEstimate::moments`] (and b = −1, the mean local
/// delay).
pub const META_ORDERS: [i32; 5] = [1, 2, 3, 4, -1];

/// Most reliabilities x of one run.
pub const MAX_RELIABILITIES: usize = 1024;

/// The largest share of Σ 1/P_s one drop may hold for the M_{−1} interval to be called
/// reliable: beyond it the sample is dominated by its largest term (a heavy tail, as where
/// the mean local delay is infinite), and the CLT interval means nothing.
pub const MAX_INVERSE_SHARE: f64 = 0.01;

/// Fewest served drops for an M_{−1} interval to be called reliable (below, the largest
/// term's share cannot be told from a heavy tail: it is ≥ 1/n for any law).
pub const MIN_INVERSE_DROPS: u64 = 1000;

/// What to simulate: a run configuration (network, schemes, thresholds, drops, seed) and the
/// reliabilities x ∈ [0, 1] of the meta distribution.
#[derive(Clone, Debug)]
pub struct MetaConfig {
    run: RunConfig,
    reliabilities: Vec<f64>,
}

/// Checks reliabilities: 1..=[`MAX_RELIABILITIES`] values, each in [0, 1]
/// ([`stochgeo::meta::check_reliabilities`]).
///
/// # Errors
/// [`Error::InvalidParameter`] for the count; the model's error naming a value outside
/// [0, 1].
pub fn check_reliabilities(xs: &[f64]) -> Result<()> {
    if xs.is_empty() || xs.len() > MAX_RELIABILITIES {
        return Err(Error::InvalidParameter {
            name: "number of reliabilities x",
            value: xs.len() as f64,
            valid: "1..=1024 (MAX_RELIABILITIES)",
        });
    }
    stochgeo::meta::check_reliabilities(xs)?;
    Ok(())
}

impl MetaConfig {
    /// The meta distribution of `run`'s schemes at `reliabilities`.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] for reliabilities outside [0, 1] or too many;
    /// [`Error::Unsupported`] for the conventional scheme (its set depends on the fading), for
    /// non-coherent combining and for MRT projection interferer gains (laws the per-drop success
    /// probability does not average).
    pub fn new(run: RunConfig, reliabilities: Vec<f64>) -> Result<Self> {
        check_reliabilities(&reliabilities)?;
        if let Some(s) = run
            .schemes()
            .iter()
            .find(|s| matches!(s, Scheme::Conventional { .. }))
        {
            return Err(Error::Unsupported(format!(
                "the meta distribution of scheme '{s}': it chooses its CoMP set by the drawn \
                 fading, so P_s given the geometry is not the success probability of one set"
            )));
        }
        // P_s given the drop is computed for Gamma interferer gains and coherent combining (the
        // fading law `ConditionalSuccess` averages out); the other options of the link model
        // draw other laws, so a P_s from this formula would be the wrong number.
        let channel = run.network().channel();
        if channel.combining() != stochgeo::Combining::Coherent {
            return Err(Error::Unsupported(
                "the meta distribution with non-coherent combining: the per-drop success \
                 probability is computed for coherent joint transmission only"
                    .into(),
            ));
        }
        if channel.interferer_gain() != stochgeo::InterfererGain::Gamma {
            return Err(Error::Unsupported(
                "the meta distribution with MRT projection interferer gains: the per-drop \
                 success probability is computed for Gamma(m, Ω/m) interferer gains only"
                    .into(),
            ));
        }
        Ok(Self { run, reliabilities })
    }

    /// The run configuration.
    pub fn run_config(&self) -> &RunConfig {
        &self.run
    }

    /// The reliabilities x.
    pub fn reliabilities(&self) -> &[f64] {
        &self.reliabilities
    }

    fn targets(&self) -> Vec<Target> {
        self.run
            .schemes()
            .iter()
            .zip(self.run.comp_sizes())
            .map(|(&scheme, k)| Target { scheme, k })
            .collect()
    }
}

/// One scheme's meta-distribution estimate over the drops of a run (mergeable exactly).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MetaEstimate {
    scheme: Scheme,
    k: usize,
    thresholds_db: Vec<f64>,
    reliabilities: Vec<f64>,
    drops: u64,
    /// Drops with P_s > x, thresholds × reliabilities (row-major).
    above: Vec<u64>,
    /// E[P_s^b], b = 1..4, thresholds × 4 (row-major).
    powers: Vec<Mean>,
    /// 1/P_s over the served drops with P_s > 0, per threshold.
    inverse: Vec<Mean>,
    /// Served drops with P_s = 0 (1/P_s = +∞), per threshold.
    zero: Vec<u64>,
    /// The largest 1/P_s of the drops with P_s > 0, per threshold.
    inverse_max: Vec<f64>,
    /// (P_s, 1{SINR > θ}) of each drop, per threshold.
    paired: Vec<Paired>,
    /// The largest per-drop error estimate of P_s (dimensionless).
    worst_error: f64,
}

/// A moment M_b(θ) with its 95 % interval.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MomentEstimate {
    /// θ (dB).
    pub threshold_db: f64,
    /// The order b.
    pub b: i32,
    /// The estimate (dimensionless); +∞ for b = −1 when some served drop has P_s = 0. M_b
    /// for b ≥ 1 counts a drop the scheme cannot serve as P_s = 0; M_{−1} is over the served
    /// drops (the mean local delay of a user who has a serving set), as in the analysis.
    pub value: f64,
    /// Half-width of the 95 % interval (+∞ where `value` is).
    pub ci95: f64,
    /// Whether the interval is credible: always for b ≥ 1; for b = −1 only without a drop of
    /// P_s = 0, with at least [`MIN_INVERSE_DROPS`] served drops and none holding more than
    /// [`MAX_INVERSE_SHARE`] of Σ 1/P_s (a heuristic: a sample dominated by one term has a
    /// heavy tail, as where the mean local delay is infinite).
    pub reliable: bool,
}

/// The meta distribution at one threshold: F̄(θ, x) at every reliability x with Wilson 95 %
/// intervals (pointwise), and the DKW half-width of a 95 % band simultaneous over every x.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MetaCurve {
    /// θ (dB).
    pub threshold_db: f64,
    /// The reliabilities x.
    pub reliabilities: Vec<f64>,
    /// F̄(θ, x) = P(P_s(θ | Φ) > x), one per x.
    pub points: Vec<Proportion>,
    /// √(ln(2/0.05)/(2n)): the empirical F̄ lies within this of the true one at every x at
    /// once with probability ≥ 95 % (Dvoretzky–Kiefer–Wolfowitz–Massart).
    pub band95: f64,
}

impl MetaEstimate {
    fn empty(t: Target, thresholds_db: &[f64], reliabilities: &[f64]) -> Self {
        let nt = thresholds_db.len();
        Self {
            scheme: t.scheme,
            k: t.k,
            thresholds_db: thresholds_db.to_vec(),
            reliabilities: reliabilities.to_vec(),
            drops: 0,
            above: vec![0; nt * reliabilities.len()],
            powers: vec![Mean::default(); nt * 4],
            inverse: vec![Mean::default(); nt],
            zero: vec![0; nt],
            inverse_max: vec![0.0; nt],
            paired: vec![Paired::default(); nt],
            worst_error: 0.0,
        }
    }

    /// Adds one drop: P_s at every threshold and the drawn coverage indicators.
    fn add(&mut self, ps: &[f64], covered: &[bool], served: bool, error: f64) {
        self.drops += 1;
        self.worst_error = self.worst_error.max(error);
        let nx = self.reliabilities.len();
        for (i, (&p, &c)) in ps.iter().zip(covered).enumerate() {
            for (j, &x) in self.reliabilities.iter().enumerate() {
                if p > x {
                    self.above[i * nx + j] += 1;
                }
            }
            let mut pb = 1.0;
            for b in 0..4 {
                pb *= p;
                self.powers[i * 4 + b].add(pb);
            }
            if !served {
                // M_{−1} is the mean local delay of a user who has a serving set.
            } else if p > 0.0 {
                let inv = 1.0 / p;
                self.inverse[i].add(inv);
                self.inverse_max[i] = self.inverse_max[i].max(inv);
            } else {
                self.zero[i] += 1;
            }
            self.paired[i].add(p, f64::from(u8::from(c)));
        }
    }

    fn merge(&mut self, o: &Self) {
        self.drops += o.drops;
        self.worst_error = self.worst_error.max(o.worst_error);
        for (a, b) in self.above.iter_mut().zip(&o.above) {
            *a += b;
        }
        for (a, b) in self.powers.iter_mut().zip(&o.powers) {
            a.merge(b);
        }
        for (a, b) in self.inverse.iter_mut().zip(&o.inverse) {
            a.merge(b);
        }
        for (a, b) in self.zero.iter_mut().zip(&o.zero) {
            *a += b;
        }
        for (a, b) in self.inverse_max.iter_mut().zip(&o.inverse_max) {
            *a = a.max(*b);
        }
        for (a, b) in self.paired.iter_mut().zip(&o.paired) {
            a.merge(b);
        }
    }

    /// The scheme's name with the network's k ([`Scheme::name`]).
    pub fn name(&self) -> String {
        self.scheme.name(self.k)
    }

    /// Drops.
    pub fn drops(&self) -> u64 {
        self.drops
    }

    /// Thresholds θ (dB).
    pub fn thresholds_db(&self) -> &[f64] {
        &self.thresholds_db
    }

    /// The largest per-drop error estimate of P_s over the run (dimensionless, absolute).
    pub fn worst_drop_error(&self) -> f64 {
        self.worst_error
    }

    /// F̄(θ, x) at every threshold and reliability.
    ///
    /// # Errors
    /// [`Error::NoEstimate`] without drops.
    pub fn distribution(&self) -> Result<Vec<MetaCurve>> {
        let nx = self.reliabilities.len();
        self.thresholds_db
            .iter()
            .enumerate()
            .map(|(i, &db)| {
                let points = (0..nx)
                    .map(|j| wilson(self.above[i * nx + j], self.drops, "meta distribution"))
                    .collect::<Result<Vec<_>>>()?;
                Ok(MetaCurve {
                    threshold_db: db,
                    reliabilities: self.reliabilities.clone(),
                    points,
                    band95: ((2.0f64 / 0.05).ln() / (2.0 * self.drops as f64)).sqrt(),
                })
            })
            .collect()
    }

    /// M_b(θ) for b in [`META_ORDERS`] at every threshold (threshold-major).
    ///
    /// # Errors
    /// [`Error::NoEstimate`] with fewer than two drops.
    pub fn moments(&self) -> Result<Vec<MomentEstimate>> {
        let mut out = Vec::with_capacity(self.thresholds_db.len() * META_ORDERS.len());
        for (i, &db) in self.thresholds_db.iter().enumerate() {
            for b in 0..4 {
                let (value, ci95) = self.powers[i * 4 + b].estimate("meta-distribution moment")?;
                out.push(MomentEstimate {
                    threshold_db: db,
                    b: b as i32 + 1,
                    value,
                    ci95,
                    reliable: true,
                });
            }
            out.push(self.local_delay(i, db)?);
        }
        Ok(out)
    }

    fn local_delay(&self, i: usize, db: f64) -> Result<MomentEstimate> {
        if self.zero[i] > 0 {
            return Ok(MomentEstimate {
                threshold_db: db,
                b: -1,
                value: f64::INFINITY,
                ci95: f64::INFINITY,
                reliable: false,
            });
        }
        let (value, ci95) = self.inverse[i].estimate("mean local delay M_{-1}")?;
        let share = self.inverse_max[i] / (value * self.inverse[i].count() as f64);
        Ok(MomentEstimate {
            threshold_db: db,
            b: -1,
            value,
            ci95,
            reliable: share <= MAX_INVERSE_SHARE && self.inverse[i].count() >= MIN_INVERSE_DROPS,
        })
    }

    /// M_1 − (drawn coverage) of the same drops at every threshold, with the 95 %
    /// half-width of the paired difference: the per-drop average of the fading against the
    /// fading drawn, zero in expectation (the check of P_s against the engine's own draws).
    ///
    /// # Errors
    /// [`Error::NoEstimate`] with fewer than two drops.
    pub fn coverage_gap(&self) -> Result<Vec<(f64, f64)>> {
        self.paired
            .iter()
            .map(|p| p.difference("M_1 − coverage"))
            .collect()
    }
}

/// Per-worker buffers.
#[derive(Default)]
struct MetaWork {
    drop: Realisation,
    scratch: Scratch,
    cond: ConditionalWork,
    serving: Vec<ServingTerm>,
    interferers: Vec<InterferingTerm>,
    member: Vec<bool>,
    ps: Vec<f64>,
    covered: Vec<bool>,
}

/// P_s of `target` on the drop in `w.drop` (after [`evaluate_all`] on it) into `w.ps`, and
/// its error estimate; `None` (and P_s = 0) where the scheme cannot serve the drop.
fn drop_success(
    sampler: &DropSampler,
    cs: &ConditionalSuccess,
    target: Target,
    rules: &Rules,
    w: &mut MetaWork,
) -> Result<Option<f64>> {
    let model = sampler.link_model();
    let MetaWork {
        drop,
        scratch,
        cond,
        serving,
        interferers,
        member,
        ps,
        ..
    } = w;
    ps.clear();
    ps.resize(cs.thresholds().len(), 0.0);
    let Some(set) = chosen_set(drop, target, rules, scratch) else {
        return Ok(None);
    };
    member.clear();
    member.resize(drop.uavs().len(), false);
    serving.clear();
    for &i in set {
        member[i] = true;
        let l = &drop.uavs()[i].link;
        let (shape, _, scale) = model.gain_law(l.state);
        serving.push(ServingTerm {
            power_scale: l.path_gain * scale,
            shape,
        });
    }
    interferers.clear();
    for (x, _) in drop.uavs().iter().zip(member.iter()).filter(|(_, m)| !**m) {
        let (_, shape, scale) = model.gain_law(x.link.state);
        interferers.push(InterferingTerm {
            scale: x.link.path_gain * scale,
            shape,
        });
    }
    let ev = cs.evaluate(serving, interferers, cond, ps)?;
    Ok(Some(ev.error_estimate))
}

/// Runs the meta distribution on the current rayon pool: every chunk of the run, one
/// [`MetaEstimate`] per scheme. `progress(done, total)` counts drops after each chunk.
///
/// ```
/// use uavcomp_montecarlo::{MetaConfig, RunConfig, Scheme, run_meta};
/// use stochgeo::Network;
/// let net = Network::builder().k(1).disk(1000.0).build().unwrap();
/// let run = RunConfig::new(net, vec![Scheme::Proposed], vec![0.0], 200, 1).unwrap();
/// let cfg = MetaConfig::new(run, vec![0.5, 0.9]).unwrap();
/// let out = run_meta(&cfg, &|_, _| {}).unwrap();
/// let m = out[0].moments().unwrap();
/// assert!(m[0].value > m[1].value); // M_1 > M_2
/// ```
///
/// # Errors
/// A per-drop P_s that does not reach its accuracy (the typed error of
/// [`ConditionalSuccess::evaluate`]); the configuration's errors.
pub fn run_meta(
    cfg: &MetaConfig,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<Vec<MetaEstimate>> {
    let run = &cfg.run;
    let net = run.network();
    let sampler = DropSampler::new(net)?;
    let rules = Rules::of(net);
    let targets = cfg.targets();
    let thresholds: Vec<f64> = run
        .thresholds_db()
        .iter()
        .map(|db| 10f64.powf(db / 10.0))
        .collect();
    let cs = ConditionalSuccess::new(&thresholds, rules.noise)?;
    let empty: Vec<MetaEstimate> = targets
        .iter()
        .map(|&t| MetaEstimate::empty(t, run.thresholds_db(), &cfg.reliabilities))
        .collect();
    let total = run.drops();
    let done = AtomicU64::new(0);
    (0..n_chunks(run))
        .into_par_iter()
        .fold(
            || (Ok(empty.clone()), MetaWork::default()),
            |(est, mut w), c| {
                let d = CHUNK.min(total - c * CHUNK);
                let est = est.and_then(|mut est| {
                    let mut rng = chunk_rng(run.seed(), c);
                    for _ in 0..d {
                        sampler.drop(&mut rng, &mut w.drop);
                        let samples =
                            evaluate_all(&w.drop, &targets, &rules, &mut w.scratch).to_vec();
                        for ((e, &t), s) in est.iter_mut().zip(&targets).zip(samples) {
                            let err = drop_success(&sampler, &cs, t, &rules, &mut w)?;
                            w.covered.clear();
                            w.covered
                                .extend(thresholds.iter().map(|&g| s.is_some_and(|s| s.sir() > g)));
                            e.add(&w.ps, &w.covered, err.is_some(), err.unwrap_or(0.0));
                        }
                    }
                    Ok(est)
                });
                progress(done.fetch_add(d, Ordering::Relaxed) + d, total);
                (est, w)
            },
        )
        .map(|(est, _)| est)
        .try_reduce(
            || empty.clone(),
            |mut a, b| {
                for (x, y) in a.iter_mut().zip(&b) {
                    x.merge(y);
                }
                Ok(a)
            },
        )
}

#[cfg(test)]
mod tests;
