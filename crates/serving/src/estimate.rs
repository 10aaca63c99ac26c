//! Mergeable statistics of the serving scenario over drops, with the Monte Carlo engine's
//! estimators (`montecarlo::stats`: Wilson intervals, means with CLT intervals on exact sums,
//! paired differences and ratios on common drops).

use montecarlo::stats::{Mean, Paired, Proportion, paired_proportions, wilson};
use serde::Serialize;
use stochgeo::MAX_INTERFERENCE_FREE_PROBABILITY;

use crate::config::{SIR_BINS, SIR_HIST_HI_DB, SIR_HIST_LO_DB, ServingConfig, Strategy};
use crate::error::{Error, Result};
use crate::outage::OutageStats;
use crate::trajectory::DropOutcome;

/// The strategy pairs whose differences are estimated on common drops, as (a, b) for a − b:
/// tracking against hovering, re-selection against tracking, re-selection against hovering.
pub const CONTRASTS: [(Strategy, Strategy); 3] = [
    (Strategy::Track, Strategy::Hover),
    (Strategy::Reselect, Strategy::Track),
    (Strategy::Reselect, Strategy::Hover),
];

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
    /// Handovers per second of each drop.
    handover_rate: Mean,
    /// Per drop (handovers, km the user travelled).
    handovers_km: Paired,
    impulses: u64,
    /// Impulses per second of each drop.
    impulse_rate: Mean,
    /// The impulsive effort of each drop (m²/s³).
    effort: Mean,
    sir_hist: Vec<u64>,
    /// Per threshold: the outages.
    outage: Vec<OutageStats>,
    /// Per averaging window and threshold: the fraction of the window's output times covered,
    /// one value per drop.
    window_covered: Vec<Vec<Mean>>,
}

impl StrategyStats {
    fn new(nt: usize, nth: usize, nw: usize) -> Self {
        Self {
            window_covered: vec![vec![Mean::default(); nth]; nw],
            covered: vec![vec![0; nth]; nt],
            time_covered: vec![Mean::default(); nth],
            rate_t: vec![Mean::default(); nt],
            rate: Mean::default(),
            handovers: 0,
            handover_rate: Mean::default(),
            handovers_km: Paired::default(),
            impulses: 0,
            impulse_rate: Mean::default(),
            effort: Mean::default(),
            sir_hist: vec![0; SIR_BINS + 2],
            outage: vec![OutageStats::new(nt); nth],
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
        self.handover_rate.merge(&o.handover_rate);
        self.handovers_km.merge(&o.handovers_km);
        self.impulses += o.impulses;
        self.impulse_rate.merge(&o.impulse_rate);
        self.effort.merge(&o.effort);
        for (a, b) in self.sir_hist.iter_mut().zip(&o.sir_hist) {
            *a += b;
        }
        for (a, b) in self.outage.iter_mut().zip(&o.outage) {
            a.merge(b);
        }
        merge_rows(&mut self.window_covered, &o.window_covered);
    }
}

fn merge_rows(a: &mut [Vec<Mean>], b: &[Vec<Mean>]) {
    for (x, y) in a.iter_mut().zip(b) {
        for (p, q) in x.iter_mut().zip(y) {
            p.merge(q);
        }
    }
}

/// Mergeable paired statistics of one strategy pair (a, b) of [`CONTRASTS`] over drops.
#[derive(Clone, Debug, PartialEq, Serialize)]
struct ContrastStats {
    /// Per output time and threshold: drops covered under a but not b, and under b but not a.
    discordant: Vec<Vec<(u64, u64)>>,
    /// Per threshold: each drop's time-averaged coverage under a and b.
    time_covered: Vec<Paired>,
    /// Each rate drop's time-averaged rates under a and b (nats).
    rate: Paired,
    /// Per averaging window and threshold: each drop's difference of the covered fractions.
    window_diff: Vec<Vec<Mean>>,
}

impl ContrastStats {
    fn new(nt: usize, nth: usize, nw: usize) -> Self {
        Self {
            window_diff: vec![vec![Mean::default(); nth]; nw],
            discordant: vec![vec![(0, 0); nth]; nt],
            time_covered: vec![Paired::default(); nth],
            rate: Paired::default(),
        }
    }

    fn merge(&mut self, o: &Self) {
        for (a, b) in self.discordant.iter_mut().zip(&o.discordant) {
            for (x, y) in a.iter_mut().zip(b) {
                x.0 += y.0;
                x.1 += y.1;
            }
        }
        for (a, b) in self.time_covered.iter_mut().zip(&o.time_covered) {
            a.merge(b);
        }
        self.rate.merge(&o.rate);
        merge_rows(&mut self.window_diff, &o.window_diff);
    }
}

/// What one drop gives each strategy: per threshold its time-averaged coverage, and its
/// time-averaged rate (nats; `None` unless a rate drop) — the values paired across strategies
/// and across variants on common drops.
#[derive(Clone, Debug)]
pub(crate) struct DropSummary {
    pub(crate) time_covered: [Vec<f64>; 3],
    pub(crate) rate: Option<[f64; 3]>,
}

/// Monte Carlo result of [`crate::run`]: per strategy, coverage and rate over time,
/// time-averaged coverage and rate with 95 % intervals over drops, paired differences between
/// the strategies ([`CONTRASTS`]) over time and averaged, outages (rate, durations),
/// handovers, impulses, effort, the SINR histogram. Merges exactly (integer counts, exact
/// sums).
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
    /// Output interval and horizon (s).
    dt: f64,
    horizon: f64,
    /// The averaging windows (start, end) (s) and each output time's window.
    pub windows: Vec<(f64, f64)>,
    window_of: Vec<usize>,
    stats: [StrategyStats; 3],
    contrasts: [ContrastStats; 3],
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
            dt: cfg.output_interval(),
            horizon: cfg.horizon(),
            windows: cfg.windows().to_vec(),
            window_of: cfg.window_of().to_vec(),
            stats: std::array::from_fn(|_| StrategyStats::new(nt, nth, cfg.windows().len())),
            contrasts: std::array::from_fn(|_| ContrastStats::new(nt, nth, cfg.windows().len())),
        }
    }

    pub(crate) fn add(&mut self, d: &DropOutcome, k: usize, thr: &[f64]) -> DropSummary {
        self.drops += 1;
        let short = d.uavs < k;
        self.short_drops += u64::from(short);
        let rate_drop = d.uavs != k || self.noisy;
        self.rate_drops += u64::from(rate_drop);
        let nt = self.times.len() as f64;
        let km = d.distance / 1000.0;
        let mut time_covered: [Vec<f64>; 3] =
            std::array::from_fn(|_| Vec::with_capacity(thr.len()));
        let mut rates = [0.0; 3];
        let nw = self.windows.len();
        let mut in_window = vec![0u32; nw];
        for &w in &self.window_of {
            in_window[w] += 1;
        }
        // Per strategy, window and threshold: the fraction of the window's times covered.
        let mut wfrac = [
            vec![vec![0.0; thr.len()]; nw],
            vec![vec![0.0; thr.len()]; nw],
            vec![vec![0.0; thr.len()]; nw],
        ];
        for (s, st) in self.stats.iter_mut().enumerate() {
            let mut rate = 0.0;
            for (j, &x) in d.sir[s].iter().enumerate() {
                let w = self.window_of[j];
                for ((c, &g), f) in st.covered[j].iter_mut().zip(thr).zip(&mut wfrac[s][w]) {
                    *c += u64::from(x > g);
                    if x > g {
                        *f += 1.0 / f64::from(in_window[w]);
                    }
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
                let c = d.sir[s].iter().filter(|&&x| x > g).count() as f64 / nt;
                st.time_covered[i].add(c);
                time_covered[s].push(c);
                st.outage[i].add(d.sir[s].iter().map(|&x| x > g), self.dt, self.horizon);
            }
            if rate_drop {
                rates[s] = rate / nt;
                st.rate.add(rate / nt);
            }
            for (row, fr) in st.window_covered.iter_mut().zip(&wfrac[s]) {
                for (m, &v) in row.iter_mut().zip(fr) {
                    m.add(v);
                }
            }
            let h = d.handovers[s] as f64;
            st.handovers += d.handovers[s];
            st.handover_rate.add(h / self.horizon);
            st.handovers_km.add(h, km);
        }
        let track = &mut self.stats[Strategy::Track.index()];
        track.impulses += d.impulses;
        track.impulse_rate.add(d.impulses as f64 / self.horizon);
        track.effort.add(d.effort);
        for s in [Strategy::Hover, Strategy::Reselect] {
            self.stats[s.index()].impulse_rate.add(0.0);
            self.stats[s.index()].effort.add(0.0);
        }
        for (c, &(a, b)) in self.contrasts.iter_mut().zip(&CONTRASTS) {
            let (sa, sb) = (&d.sir[a.index()], &d.sir[b.index()]);
            for (j, row) in c.discordant.iter_mut().enumerate() {
                for (cell, &g) in row.iter_mut().zip(thr) {
                    let (ca, cb) = (sa[j] > g, sb[j] > g);
                    cell.0 += u64::from(ca && !cb);
                    cell.1 += u64::from(cb && !ca);
                }
            }
            for (i, p) in c.time_covered.iter_mut().enumerate() {
                p.add(time_covered[a.index()][i], time_covered[b.index()][i]);
            }
            if rate_drop {
                c.rate.add(rates[a.index()], rates[b.index()]);
            }
            for (w, row) in c.window_diff.iter_mut().enumerate() {
                for (i, m) in row.iter_mut().enumerate() {
                    m.add(wfrac[a.index()][w][i] - wfrac[b.index()][w][i]);
                }
            }
        }
        DropSummary {
            time_covered,
            rate: rate_drop.then_some(rates),
        }
    }

    pub(crate) fn merge(&mut self, o: &Self) {
        self.drops += o.drops;
        self.short_drops += o.short_drops;
        self.rate_drops += o.rate_drops;
        for (a, b) in self.stats.iter_mut().zip(&o.stats) {
            a.merge(b);
        }
        for (a, b) in self.contrasts.iter_mut().zip(&o.contrasts) {
            a.merge(b);
        }
    }

    fn st(&self, s: Strategy) -> &StrategyStats {
        &self.stats[s.index()]
    }

    /// The contrast of (a, b) and the sign that turns it into a − b.
    fn contrast(&self, a: Strategy, b: Strategy) -> Result<(&ContrastStats, f64)> {
        for (c, &(x, y)) in self.contrasts.iter().zip(&CONTRASTS) {
            if (x, y) == (a, b) {
                return Ok((c, 1.0));
            }
            if (y, x) == (a, b) {
                return Ok((c, -1.0));
            }
        }
        Err(Error::InvalidParameter {
            name: "strategy pair (the same strategy twice)",
            value: a.index() as f64,
            valid: "two different strategies",
        })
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

    /// The paired difference P_a(SINR(t) > γ) − P_b(SINR(t) > γ) per output time and threshold
    /// on the same drops, with the half-width of its 95 % interval
    /// ([`montecarlo::stats::paired_proportions`]).
    ///
    /// # Errors
    /// a = b; fewer than two drops.
    pub fn coverage_difference_over_time(
        &self,
        a: Strategy,
        b: Strategy,
    ) -> Result<Vec<Vec<(f64, f64)>>> {
        let (c, sign) = self.contrast(a, b)?;
        c.discordant
            .iter()
            .map(|row| {
                row.iter()
                    .map(|&(x, y)| {
                        let (d, ci) =
                            paired_proportions(x, y, self.drops, "coverage difference over time")?;
                        Ok((sign * d, ci))
                    })
                    .collect()
            })
            .collect()
    }

    /// Coverage averaged over each window of [`Self::windows`], per window and threshold: the
    /// mean over drops of the fraction of the window's output times covered, with the
    /// half-width of its 95 % interval (CLT over drops).
    ///
    /// # Errors
    /// Fewer than two drops.
    pub fn windowed_coverage(&self, s: Strategy) -> Result<Vec<Vec<(f64, f64)>>> {
        self.st(s)
            .window_covered
            .iter()
            .map(|row| {
                row.iter()
                    .map(|m| Ok(m.estimate("windowed coverage")?))
                    .collect()
            })
            .collect()
    }

    /// The paired difference of the windowed coverage, a − b, per window and threshold, with
    /// the half-width of its 95 % interval over the per-drop differences.
    ///
    /// # Errors
    /// a = b; fewer than two drops.
    pub fn windowed_difference(&self, a: Strategy, b: Strategy) -> Result<Vec<Vec<(f64, f64)>>> {
        let (c, sign) = self.contrast(a, b)?;
        c.window_diff
            .iter()
            .map(|row| {
                row.iter()
                    .map(|m| {
                        let (d, ci) = m.estimate("windowed coverage difference")?;
                        Ok((sign * d, ci))
                    })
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

    /// The paired difference of the time-averaged coverage, a − b, per threshold, with the
    /// half-width of its 95 % interval over the per-drop differences (common drops, so the
    /// interval is far narrower than the two strategies' own intervals combined).
    ///
    /// # Errors
    /// a = b; fewer than two drops.
    pub fn coverage_difference(&self, a: Strategy, b: Strategy) -> Result<Vec<(f64, f64)>> {
        let (c, sign) = self.contrast(a, b)?;
        c.time_covered
            .iter()
            .map(|p| {
                let (d, ci) = p.difference("time-averaged coverage difference")?;
                Ok((sign * d, ci))
            })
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

    /// The paired difference of the time-averaged rate, a − b (nats), with the half-width of
    /// its 95 % interval.
    ///
    /// # Errors
    /// As [`Self::rate_over_time`]; a = b.
    pub fn rate_difference(&self, a: Strategy, b: Strategy) -> Result<(f64, f64)> {
        self.rate_reportable()?;
        let (c, sign) = self.contrast(a, b)?;
        let (d, ci) = c.rate.difference("time-averaged rate difference")?;
        Ok((sign * d, ci))
    }

    /// Mean handovers per drop (UAVs replaced in the serving set over the horizon).
    pub fn handovers_per_drop(&self, s: Strategy) -> f64 {
        self.st(s).handovers as f64 / self.drops.max(1) as f64
    }

    /// Handovers per second (UAVs replaced in the serving set per second of flight) with the
    /// half-width of its 95 % interval over drops.
    ///
    /// # Errors
    /// Fewer than two drops.
    pub fn handover_rate(&self, s: Strategy) -> Result<(f64, f64)> {
        Ok(self.st(s).handover_rate.estimate("handover rate")?)
    }

    /// Handovers per km the user travels, Σ handovers / Σ km over drops, with the half-width
    /// of its 95 % interval (a ratio over drops).
    ///
    /// # Errors
    /// A user at rest (no km); fewer than two drops.
    pub fn handovers_per_km(&self, s: Strategy) -> Result<(f64, f64)> {
        Ok(self.st(s).handovers_km.ratio("handovers per km")?)
    }

    /// Mean impulses applied per drop (the tracking's messages; 0 for the others).
    pub fn impulses_per_drop(&self, s: Strategy) -> f64 {
        self.st(s).impulses as f64 / self.drops.max(1) as f64
    }

    /// Impulses (messages) per second with the half-width of its 95 % interval over drops (0
    /// for the static strategies).
    ///
    /// # Errors
    /// Fewer than two drops.
    pub fn impulse_rate(&self, s: Strategy) -> Result<(f64, f64)> {
        Ok(self.st(s).impulse_rate.estimate("impulse rate")?)
    }

    /// Outages per second at each threshold (maximal runs of uncovered output times, see
    /// [`crate::outage`]) with the half-widths of their 95 % intervals over drops.
    ///
    /// # Errors
    /// Fewer than two drops.
    pub fn outage_rate(&self, s: Strategy) -> Result<Vec<(f64, f64)>> {
        self.st(s).outage.iter().map(OutageStats::rate).collect()
    }

    /// The mean duration (s) of the complete outages at each threshold, with the half-width
    /// of its 95 % interval (total outage time / number of outages, a ratio over drops).
    ///
    /// # Errors
    /// No complete outage; fewer than two drops.
    pub fn mean_outage_duration(&self, s: Strategy) -> Result<Vec<(f64, f64)>> {
        self.st(s)
            .outage
            .iter()
            .map(OutageStats::mean_duration)
            .collect()
    }

    /// The complete outages at threshold index `i`: (duration (s), count) for every duration
    /// seen (multiples of the output interval), and the outages cut by the horizon.
    ///
    /// # Errors
    /// A threshold index out of range.
    pub fn outage_durations(&self, s: Strategy, i: usize) -> Result<(Vec<(f64, u64)>, u64)> {
        let o = self.st(s).outage.get(i).ok_or(Error::InvalidParameter {
            name: "threshold index",
            value: i as f64,
            valid: "below the number of thresholds",
        })?;
        Ok((o.durations(self.dt), o.censored()))
    }

    /// The impulsive control effort per drop Σ‖Δv‖²/τ (m²/s³) with the half-width of its 95 %
    /// interval over drops (0 ± 0 for the static strategies, whose UAVs do not move).
    ///
    /// # Errors
    /// Fewer than two drops.
    pub fn effort(&self, s: Strategy) -> Result<(f64, f64)> {
        Ok(self.st(s).effort.estimate("impulsive effort")?)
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
