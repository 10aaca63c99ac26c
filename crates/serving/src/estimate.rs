//! Mergeable statistics of the serving scenario over drops, with the Monte Carlo engine's
//! estimators (`montecarlo::stats`: Wilson intervals, means with CLT intervals on exact sums).

use montecarlo::stats::{Mean, Proportion, wilson};
use serde::Serialize;
use stochgeo::MAX_INTERFERENCE_FREE_PROBABILITY;

use crate::config::{SIR_BINS, SIR_HIST_HI_DB, SIR_HIST_LO_DB, ServingConfig, Strategy};
use crate::error::{Error, Result};
use crate::trajectory::DropOutcome;

/// Mergeable statistics of one strategy over drops.
#[derive(Clone, Debug, PartialEq, Serialize)]
struct StrategyStats {
    /// Drops covered per output time and threshold.
    covered: Vec<Vec<u64>>,
    /// Per threshold: the fraction of output times covered, one value per drop.
    time_covered: Vec<Mean>,
    /// Per output time: ln(1 + SINR) over the rate drops (nats).
    rate_t: Vec<Mean>,
    /// The time-averaged rate of each rate drop (nats).
    rate: Mean,
    handovers: u64,
    impulses: u64,
    /// Σ over drops of the impulsive effort (m²/s³), merged in chunk order.
    effort: f64,
    sir_hist: Vec<u64>,
}

impl StrategyStats {
    fn new(nt: usize, nth: usize) -> Self {
        Self {
            covered: vec![vec![0; nth]; nt],
            time_covered: vec![Mean::default(); nth],
            rate_t: vec![Mean::default(); nt],
            rate: Mean::default(),
            handovers: 0,
            impulses: 0,
            effort: 0.0,
            sir_hist: vec![0; SIR_BINS + 2],
        }
    }

    fn merge(&mut self, o: &Self) {
        for (a, b) in self.covered.iter_mut().zip(&o.covered) {
            for (x, y) in a.iter_mut().zip(b) {
                *x += y;
            }
        }
        for (a, b) in self.time_covered.iter_mut().zip(&o.time_covered) {
            a.merge(b);
        }
        for (a, b) in self.rate_t.iter_mut().zip(&o.rate_t) {
            a.merge(b);
        }
        self.rate.merge(&o.rate);
        self.handovers += o.handovers;
        self.impulses += o.impulses;
        self.effort += o.effort;
        for (a, b) in self.sir_hist.iter_mut().zip(&o.sir_hist) {
            *a += b;
        }
    }
}

/// Monte Carlo result of [`crate::run`]: per strategy, coverage and rate over time,
/// time-averaged coverage and rate with 95 % intervals over drops, handovers, impulses,
/// effort, the SINR histogram. Merges exactly (integer counts, exact sums).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ServingEstimate {
    /// Output times (s).
    pub times: Vec<f64>,
    /// Thresholds (dB).
    pub thresholds_db: Vec<f64>,
    /// Drops simulated.
    pub drops: u64,
    /// Drops with fewer than k UAVs (outages at every time for every strategy).
    pub short_drops: u64,
    /// Drops over which the rate is averaged: all but those whose SINR is +∞ (exactly k UAVs
    /// and no noise); short drops count with rate 0.
    pub rate_drops: u64,
    /// P(SINR = +∞) of a served drop (the engine's
    /// `montecarlo::interference_free_probability`): the rate is reported only when it is at
    /// most [`MAX_INTERFERENCE_FREE_PROBABILITY`].
    interference_free_probability: f64,
    /// Whether the channel has noise (then no served drop has an infinite SINR).
    noisy: bool,
    stats: [StrategyStats; 3],
}

impl ServingEstimate {
    pub(crate) fn new(cfg: &ServingConfig) -> Self {
        let (nt, nth) = (cfg.times().len(), cfg.thresholds_db().len());
        let net = cfg.network();
        Self {
            times: cfg.times().to_vec(),
            thresholds_db: cfg.thresholds_db().to_vec(),
            drops: 0,
            short_drops: 0,
            rate_drops: 0,
            interference_free_probability: montecarlo::interference_free_probability(net, net.k()),
            noisy: net.channel().normalized_noise() > 0.0,
            stats: std::array::from_fn(|_| StrategyStats::new(nt, nth)),
        }
    }

    pub(crate) fn add(&mut self, d: &DropOutcome, k: usize, thr: &[f64]) {
        self.drops += 1;
        let short = d.uavs < k;
        self.short_drops += u64::from(short);
        let rate_drop = d.uavs != k || self.noisy;
        self.rate_drops += u64::from(rate_drop);
        let nt = self.times.len() as f64;
        for (s, st) in self.stats.iter_mut().enumerate() {
            let mut rate = 0.0;
            for (j, &x) in d.sir[s].iter().enumerate() {
                for (c, &g) in st.covered[j].iter_mut().zip(thr) {
                    *c += u64::from(x > g);
                }
                if rate_drop {
                    let r = x.ln_1p();
                    st.rate_t[j].add(r);
                    rate += r;
                }
                let db = 10.0 * x.log10();
                let bin = if db.is_nan() || db < SIR_HIST_LO_DB {
                    0
                } else if db >= SIR_HIST_HI_DB {
                    SIR_BINS + 1
                } else {
                    1 + ((db - SIR_HIST_LO_DB) as usize).min(SIR_BINS - 1)
                };
                st.sir_hist[bin] += 1;
            }
            for (i, &g) in thr.iter().enumerate() {
                let c = d.sir[s].iter().filter(|&&x| x > g).count();
                st.time_covered[i].add(c as f64 / nt);
            }
            if rate_drop {
                st.rate.add(rate / nt);
            }
            st.handovers += d.handovers[s];
        }
        let track = &mut self.stats[Strategy::Track.index()];
        track.impulses += d.impulses;
        track.effort += d.effort;
    }

    pub(crate) fn merge(&mut self, o: &Self) {
        self.drops += o.drops;
        self.short_drops += o.short_drops;
        self.rate_drops += o.rate_drops;
        for (a, b) in self.stats.iter_mut().zip(&o.stats) {
            a.merge(b);
        }
    }

    fn st(&self, s: Strategy) -> &StrategyStats {
        &self.stats[s.index()]
    }

    /// Coverage P(SINR(t) > γ) per output time and threshold, with its Wilson 95 % interval
    /// over drops.
    ///
    /// # Errors
    /// No drops.
    pub fn coverage_over_time(&self, s: Strategy) -> Result<Vec<Vec<Proportion>>> {
        self.st(s)
            .covered
            .iter()
            .map(|row| {
                row.iter()
                    .map(|&c| Ok(wilson(c, self.drops, "coverage over time")?))
                    .collect()
            })
            .collect()
    }

    /// Time-averaged coverage per threshold: the mean over drops of the fraction of output
    /// times covered, with the half-width of its 95 % interval (CLT over drops, which are
    /// independent; the output times within a drop are not).
    ///
    /// # Errors
    /// Fewer than two drops.
    pub fn time_averaged_coverage(&self, s: Strategy) -> Result<Vec<(f64, f64)>> {
        self.st(s)
            .time_covered
            .iter()
            .map(|m| Ok(m.estimate("time-averaged coverage")?))
            .collect()
    }

    /// Mean rate E[ln(1 + SINR(t))] per output time (nats).
    ///
    /// # Errors
    /// [`Error::NoRate`] when drops with an infinite SINR are too likely (P > [`MAX_INTERFERENCE_FREE_PROBABILITY`]);
    /// fewer than two rate drops.
    pub fn rate_over_time(&self, s: Strategy) -> Result<Vec<f64>> {
        self.rate_reportable()?;
        self.st(s)
            .rate_t
            .iter()
            .map(|m| Ok(m.estimate("rate over time")?.0))
            .collect()
    }

    /// Time-averaged rate (nats) with the half-width of its 95 % interval over drops.
    ///
    /// # Errors
    /// As [`Self::rate_over_time`].
    pub fn time_averaged_rate(&self, s: Strategy) -> Result<(f64, f64)> {
        self.rate_reportable()?;
        Ok(self.st(s).rate.estimate("time-averaged rate")?)
    }

    fn rate_reportable(&self) -> Result<()> {
        if self.interference_free_probability > MAX_INTERFERENCE_FREE_PROBABILITY {
            return Err(Error::NoRate {
                probability: self.interference_free_probability,
            });
        }
        Ok(())
    }

    /// Mean handovers per drop (UAVs replaced in the serving set over the horizon).
    pub fn handovers_per_drop(&self, s: Strategy) -> f64 {
        self.st(s).handovers as f64 / self.drops.max(1) as f64
    }

    /// Mean impulses applied per drop (the tracking's messages; 0 for the others).
    pub fn impulses_per_drop(&self, s: Strategy) -> f64 {
        self.st(s).impulses as f64 / self.drops.max(1) as f64
    }

    /// Mean impulsive control effort per drop Σ‖Δv‖²/τ (m²/s³; 0 for the static strategies).
    pub fn effort_per_drop(&self, s: Strategy) -> f64 {
        self.st(s).effort / self.drops.max(1) as f64
    }

    /// SINR histogram pooled over drops and output times: (lower edge dB, upper edge dB,
    /// count), the first bin from −∞ and the last to +∞.
    pub fn sir_histogram(&self, s: Strategy) -> Vec<(f64, f64, u64)> {
        self.st(s)
            .sir_hist
            .iter()
            .enumerate()
            .map(|(i, &c)| {
                let lo = if i == 0 {
                    f64::NEG_INFINITY
                } else {
                    SIR_HIST_LO_DB + (i - 1) as f64
                };
                let hi = if i == SIR_BINS + 1 {
                    f64::INFINITY
                } else {
                    SIR_HIST_LO_DB + i as f64
                };
                (lo, hi, c)
            })
            .collect()
    }

    /// The q-quantile (0 < q < 1) of the pooled SINR (dB) from the histogram, to 1 dB (±∞ in
    /// the open end bins).
    ///
    /// # Errors
    /// q outside (0, 1), or an empty histogram.
    pub fn sir_quantile_db(&self, s: Strategy, q: f64) -> Result<f64> {
        if !(q > 0.0 && q < 1.0) {
            return Err(Error::InvalidParameter {
                name: "quantile q",
                value: q,
                valid: "in (0, 1)",
            });
        }
        let h = &self.st(s).sir_hist;
        let total: u64 = h.iter().sum();
        let target = ((q * total as f64).ceil() as u64).max(1);
        let mut acc = 0;
        for (i, &c) in h.iter().enumerate() {
            acc += c;
            if acc >= target {
                return Ok(if i == 0 {
                    f64::NEG_INFINITY
                } else if i == SIR_BINS + 1 {
                    f64::INFINITY
                } else {
                    SIR_HIST_LO_DB + i as f64 - 0.5
                });
            }
        }
        Err(Error::InvalidParameter {
            name: "SINR histogram samples",
            value: total as f64,
            valid: ">= 1 (run at least one drop)",
        })
    }
}
