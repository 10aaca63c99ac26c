//! Mergeable estimators: coverage (Wilson 95 %), ergodic rate (95 % CLT interval), means of S and
//! I, densities — with exact merging (integer counts and [`ExactSum`]s), so that estimates of
//! chunks merge to the same bits in any grouping and order.

use serde::{Deserialize, Serialize};
use stochgeo::MAX_INTERFERENCE_FREE_PROBABILITY;

use crate::exact_sum::ExactSum;
use crate::scheme::Target;
use crate::stats::{mean_ci, wilson};
use crate::{DropSample, Error, Result, Scheme};

use crate::stats::Z95;

/// Largest |threshold| in dB the engine accepts (±200 dB: linear 10⁻²⁰ … 10²⁰, far beyond any
/// physical SIR, and far from overflow in 10^(γ/10)).
pub const MAX_THRESHOLD_DB: f64 = 200.0;

/// Most bins of one density histogram (bounds the memory of an estimate: 8 bytes a bin).
pub const MAX_HISTOGRAM_BINS: usize = 100_000;

/// A histogram on log-spaced bins (counts; densities on request).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "HistogramData")]
pub struct Histogram {
    /// Bin edges (len = bins + 1), log-spaced, in the unit of the quantity (W for S and I,
    /// dimensionless for the SIR).
    edges: Vec<f64>,
    /// Counts per bin.
    counts: Vec<u64>,
    /// Samples below the first / at or above the last edge (the SIR = +∞ of drops without
    /// interferer lands above).
    outside: (u64, u64),
}

/// The unchecked serde form of [`Histogram`].
#[derive(Deserialize)]
struct HistogramData {
    edges: Vec<f64>,
    counts: Vec<u64>,
    outside: (u64, u64),
}

impl TryFrom<HistogramData> for Histogram {
    type Error = Error;
    fn try_from(d: HistogramData) -> Result<Self> {
        let n = d.counts.len();
        let invalid = |why: String| Error::InvalidEstimate(format!("histogram: {why}"));
        if n == 0 || n > MAX_HISTOGRAM_BINS || d.edges.len() != n + 1 {
            return Err(invalid(format!(
                "{} bins with {} edges: must be 1..={MAX_HISTOGRAM_BINS} bins and one edge more",
                n,
                d.edges.len()
            )));
        }
        if !d.edges.iter().all(|e| e.is_finite() && *e > 0.0) || !d.edges.is_sorted_by(|a, b| a < b)
        {
            return Err(invalid(
                "edges must be finite, positive and strictly increasing".into(),
            ));
        }
        Ok(Self {
            edges: d.edges,
            counts: d.counts,
            outside: d.outside,
        })
    }
}

impl Histogram {
    /// `bins` log-spaced bins on [lo, hi] (0 < lo < hi < ∞, 1 ≤ bins ≤ [`MAX_HISTOGRAM_BINS`]).
    ///
    /// # Errors
    /// A bound or the bin count outside those ranges.
    pub fn log_spaced(lo: f64, hi: f64, bins: usize) -> Result<Self> {
        if !(lo.is_finite() && lo > 0.0) {
            return Err(Error::InvalidParameter {
                name: "histogram lower edge",
                value: lo,
                valid: "finite and > 0",
            });
        }
        if !(hi.is_finite() && hi > lo) {
            return Err(Error::InvalidParameter {
                name: "histogram upper edge",
                value: hi,
                valid: "finite and > the lower edge",
            });
        }
        if bins == 0 || bins > MAX_HISTOGRAM_BINS {
            return Err(Error::InvalidParameter {
                name: "histogram bins",
                value: bins as f64,
                valid: "1..=100000 (MAX_HISTOGRAM_BINS)",
            });
        }
        let (a, b) = (lo.ln(), hi.ln());
        let edges: Vec<f64> = (0..=bins)
            .map(|i| (a + (b - a) * i as f64 / bins as f64).exp())
            .collect();
        if !edges.is_sorted_by(|x, y| x < y) {
            return Err(Error::InvalidParameter {
                name: "histogram bins",
                value: bins as f64,
                valid: "few enough that the log-spaced edges between the bounds are distinct",
            });
        }
        Ok(Self {
            edges,
            counts: vec![0; bins],
            outside: (0, 0),
        })
    }

    fn add(&mut self, x: f64) {
        let n = self.counts.len();
        if x.is_nan() || x < self.edges[0] {
            self.outside.0 += 1;
        } else if x >= self.edges[n] {
            self.outside.1 += 1;
        } else {
            let (a, b) = (self.edges[0].ln(), self.edges[n].ln());
            let i = (((x.ln() - a) / (b - a)) * n as f64) as usize;
            self.counts[i.min(n - 1)] += 1;
        }
    }

    fn merge(&mut self, o: &Self) {
        for (a, b) in self.counts.iter_mut().zip(&o.counts) {
            *a += b;
        }
        self.outside.0 += o.outside.0;
        self.outside.1 += o.outside.1;
    }

    /// Bin edges (bins + 1 of them), in the quantity's unit.
    pub fn edges(&self) -> &[f64] {
        &self.edges
    }

    /// Counts per bin.
    pub fn counts(&self) -> &[u64] {
        &self.counts
    }

    /// Samples below the first edge and at or above the last.
    pub fn outside(&self) -> (u64, u64) {
        self.outside
    }

    /// Samples counted, inside and outside the bins.
    pub fn total(&self) -> u64 {
        self.counts.iter().sum::<u64>() + self.outside.0 + self.outside.1
    }

    /// (bin centre (geometric), density) pairs: count / (total · bin width), in the inverse of
    /// the quantity's unit, so that the density integrates to the fraction inside the bins.
    /// All densities are 0 for an empty histogram.
    pub fn density(&self) -> Vec<(f64, f64)> {
        let total = self.total().max(1) as f64;
        self.counts
            .iter()
            .enumerate()
            .map(|(i, &c)| {
                let (a, b) = (self.edges[i], self.edges[i + 1]);
                ((a * b).sqrt(), c as f64 / (total * (b - a)))
            })
            .collect()
    }

    fn same_bins(&self, o: &Self) -> bool {
        self.counts.len() == o.counts.len()
            && self
                .edges
                .iter()
                .zip(&o.edges)
                .all(|(a, b)| a.to_bits() == b.to_bits())
    }
}

/// One coverage point.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CoverageEstimate {
    /// Threshold γ (dB).
    pub threshold_db: f64,
    /// Estimated P(SIR > γ) over all drops (outages count as not covered; dimensionless).
    pub p: f64,
    /// Half-width of the Wilson 95 % interval.
    pub ci95: f64,
    /// The Wilson interval's centre (≠ p for small counts).
    pub centre: f64,
}

/// Ergodic-rate estimate.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RateEstimate {
    /// E[ln(1 + SIR)] (nats per channel use).
    pub nats: f64,
    /// Half-width of the 95 % interval (nats per channel use).
    pub ci95: f64,
}

impl RateEstimate {
    /// (rate, half-width) in bits per channel use.
    pub fn bits(&self) -> (f64, f64) {
        (
            self.nats / std::f64::consts::LN_2,
            self.ci95 / std::f64::consts::LN_2,
        )
    }
}

/// Accumulated statistics of one scheme over a set of drops.
///
/// Counts are integers and float sums are [exact](crate) (a superaccumulator), so merging
/// estimates is exact, associative and commutative: the estimates of any partition of a run's
/// chunks merge, in any grouping and order, to the same bits as the whole run. Serialisable for
/// shards; deserialisation checks every invariant.
///
/// The short-drop convention (`docs/model.md`): a drop the scheme cannot serve (fewer UAVs than
/// the CoMP set, or the user outside the Delaunay hull) is an outage — not covered, rate 0; a
/// served drop without interferer (I = 0) has SIR = +∞ and is covered at every threshold; the
/// ergodic rate is the mean over the drops that are not interference-free, and is reported only
/// when P(N ≤ set size) ≤ [`MAX_INTERFERENCE_FREE_PROBABILITY`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "EstimateData", into = "EstimateData")]
pub struct Estimate {
    scheme: Scheme,
    /// The CoMP size k of the simulated network (the proposed scheme's set size).
    k: usize,
    thresholds_db: Vec<f64>,
    /// Linear thresholds, derived from `thresholds_db` (not serialised).
    thresholds: Vec<f64>,
    /// P(N ≤ set size) of the network (dimensionless): decides whether a rate is reported.
    interference_free_probability: f64,
    drops: u64,
    short_drops: u64,
    interference_free: u64,
    covered: Vec<u64>,
    sums: Sums,
    histograms: Option<Box<[Histogram; 3]>>,
}

/// The exact float sums of an estimate.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
struct Sums {
    /// Σ ln(1 + SIR) and its square, over served drops with I > 0.
    rate: ExactSum,
    rate2: ExactSum,
    /// Σ S, Σ S², Σ I, Σ I² over served drops.
    signal: ExactSum,
    signal2: ExactSum,
    interference: ExactSum,
    interference2: ExactSum,
}

impl Sums {
    fn merge(&mut self, o: &Self) {
        self.rate.merge(&o.rate);
        self.rate2.merge(&o.rate2);
        self.signal.merge(&o.signal);
        self.signal2.merge(&o.signal2);
        self.interference.merge(&o.interference);
        self.interference2.merge(&o.interference2);
    }
}

/// The serde form of [`Estimate`] (validated on the way in).
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct EstimateData {
    scheme: Scheme,
    k: usize,
    thresholds_db: Vec<f64>,
    interference_free_probability: f64,
    drops: u64,
    short_drops: u64,
    interference_free: u64,
    covered: Vec<u64>,
    sums: Sums,
    histograms: Option<Box<[Histogram; 3]>>,
}

impl From<Estimate> for EstimateData {
    fn from(e: Estimate) -> Self {
        Self {
            scheme: e.scheme,
            k: e.k,
            thresholds_db: e.thresholds_db,
            interference_free_probability: e.interference_free_probability,
            drops: e.drops,
            short_drops: e.short_drops,
            interference_free: e.interference_free,
            covered: e.covered,
            sums: e.sums,
            histograms: e.histograms,
        }
    }
}

impl TryFrom<EstimateData> for Estimate {
    type Error = Error;
    fn try_from(d: EstimateData) -> Result<Self> {
        let bad = |why: String| Err(Error::InvalidEstimate(why));
        let mut e = Estimate::new(
            Target {
                scheme: d.scheme,
                k: d.k,
            },
            &d.thresholds_db,
            d.interference_free_probability,
            None,
        )
        .map_err(|e| Error::InvalidEstimate(e.to_string()))?;
        if d.covered.len() != d.thresholds_db.len() {
            return bad(format!(
                "{} coverage counts for {} thresholds: must be equal",
                d.covered.len(),
                d.thresholds_db.len()
            ));
        }
        let Some(served) = d.drops.checked_sub(d.short_drops) else {
            return bad(format!("short drops {} > drops {}", d.short_drops, d.drops));
        };
        if d.interference_free > served {
            return bad(format!(
                "interference-free drops {} > served drops {served}",
                d.interference_free
            ));
        }
        // Drops without interferer are covered at every threshold; coverage cannot rise with γ.
        if let Some(c) = d
            .covered
            .iter()
            .find(|&&c| c < d.interference_free || c > served)
        {
            return bad(format!(
                "coverage count {c}: must lie in [interference-free drops {}, served drops {served}]",
                d.interference_free
            ));
        }
        let mut order: Vec<usize> = (0..d.covered.len()).collect();
        order.sort_by(|&a, &b| d.thresholds_db[a].total_cmp(&d.thresholds_db[b]));
        if order.windows(2).any(|w| {
            d.thresholds_db[w[0]] < d.thresholds_db[w[1]] && d.covered[w[0]] < d.covered[w[1]]
                || d.thresholds_db[w[0]] == d.thresholds_db[w[1]]
                    && d.covered[w[0]] != d.covered[w[1]]
        }) {
            return bad("coverage counts must not increase with the threshold".into());
        }
        if let Some(h) = &d.histograms
            && let Some(x) = h.iter().find(|x| x.total() != served)
        {
            return bad(format!(
                "a histogram holds {} samples for {served} served drops: must be equal",
                x.total()
            ));
        }
        e.drops = d.drops;
        e.short_drops = d.short_drops;
        e.interference_free = d.interference_free;
        e.covered = d.covered;
        e.sums = d.sums;
        e.histograms = d.histograms;
        Ok(e)
    }
}

impl Estimate {
    /// An empty estimate of a scheme on a network of CoMP size k (`target`) at these thresholds
    /// (dB, |γ| ≤ [`MAX_THRESHOLD_DB`]), for a network with P(N ≤ set size) =
    /// `interference_free_probability`.
    pub(crate) fn new(
        target: Target,
        thresholds_db: &[f64],
        interference_free_probability: f64,
        histograms: Option<[Histogram; 3]>,
    ) -> Result<Self> {
        validate_thresholds(thresholds_db)?;
        if target.size() == 0 || target.size() > crate::MAX_COMP_SIZE {
            return Err(Error::InvalidParameter {
                name: "CoMP set size",
                value: target.size() as f64,
                valid: "1..=1024 (MAX_COMP_SIZE)",
            });
        }
        if !(0.0..=1.0).contains(&interference_free_probability) {
            return Err(Error::InvalidParameter {
                name: "interference-free probability P(N <= set size)",
                value: interference_free_probability,
                valid: "in [0, 1]",
            });
        }
        Ok(Self {
            scheme: target.scheme,
            k: target.k,
            thresholds_db: thresholds_db.to_vec(),
            thresholds: thresholds_db
                .iter()
                .map(|db| 10f64.powf(db / 10.0))
                .collect(),
            interference_free_probability,
            drops: 0,
            short_drops: 0,
            interference_free: 0,
            covered: vec![0; thresholds_db.len()],
            sums: Sums::default(),
            histograms: histograms.map(Box::new),
        })
    }

    /// Adds one drop's sample (`None`: the scheme could not serve the drop, an outage).
    pub(crate) fn add(&mut self, s: Option<DropSample>) {
        self.drops += 1;
        let Some(s) = s else {
            self.short_drops += 1;
            return;
        };
        let sir = s.sir();
        if s.interference == 0.0 {
            // SIR = +∞: covered at every (finite) threshold; no finite rate.
            self.interference_free += 1;
            for c in &mut self.covered {
                *c += 1;
            }
        } else {
            for (c, &g) in self.covered.iter_mut().zip(&self.thresholds) {
                if sir > g {
                    *c += 1;
                }
            }
            let r = sir.ln_1p();
            self.sums.rate.add(r);
            self.sums.rate2.add(r * r);
        }
        self.sums.signal.add(s.signal);
        self.sums.signal2.add(s.signal * s.signal);
        self.sums.interference.add(s.interference);
        self.sums.interference2.add(s.interference * s.interference);
        if let Some(h) = &mut self.histograms {
            h[0].add(s.signal);
            h[1].add(s.interference);
            h[2].add(sir);
        }
    }

    /// Merges another estimate of the same scheme, thresholds, network and histogram bins
    /// (exact: the result does not depend on the order or grouping of merges).
    ///
    /// # Errors
    /// [`Error::Incompatible`] if the scheme, thresholds, interference-free probability or
    /// histogram bins differ (nothing is merged then).
    pub fn merge(&mut self, o: &Self) -> Result<()> {
        let incompatible = |what: &str| {
            Err(Error::Incompatible {
                what: what.to_string(),
            })
        };
        if self.scheme != o.scheme || self.k != o.k {
            return incompatible(&format!("schemes ({} vs {})", self.name(), o.name()));
        }
        if self.thresholds_db.len() != o.thresholds_db.len()
            || self
                .thresholds_db
                .iter()
                .zip(&o.thresholds_db)
                .any(|(a, b)| a.to_bits() != b.to_bits())
        {
            return incompatible("thresholds");
        }
        if self.interference_free_probability.to_bits() != o.interference_free_probability.to_bits()
        {
            return incompatible("networks (P(N <= set size))");
        }
        match (&mut self.histograms, &o.histograms) {
            (None, None) => {}
            (Some(a), Some(b)) if a.iter().zip(b.iter()).all(|(x, y)| x.same_bins(y)) => {
                for (x, y) in a.iter_mut().zip(b.iter()) {
                    x.merge(y);
                }
            }
            _ => return incompatible("histograms"),
        }
        for (a, b) in self.covered.iter_mut().zip(&o.covered) {
            *a += b;
        }
        self.drops += o.drops;
        self.short_drops += o.short_drops;
        self.interference_free += o.interference_free;
        self.sums.merge(&o.sums);
        Ok(())
    }

    /// The scheme estimated.
    pub fn scheme(&self) -> Scheme {
        self.scheme
    }

    /// The CoMP size k of the simulated network (the proposed scheme's set size).
    pub fn k(&self) -> usize {
        self.k
    }

    /// The CoMP set size of the scheme on the simulated network ([`Scheme::size`] at k).
    pub fn set_size(&self) -> usize {
        self.scheme.size(self.k)
    }

    /// The scheme's stable name on the simulated network ([`Scheme::name`] at k: `proposed`
    /// at the paper's k = 4, `proposed2` at k = 2, `conventional3`, …).
    pub fn name(&self) -> String {
        self.scheme.name(self.k)
    }

    /// Thresholds γ (dB).
    pub fn thresholds_db(&self) -> &[f64] {
        &self.thresholds_db
    }

    /// All drops, served or not.
    pub fn drops(&self) -> u64 {
        self.drops
    }

    /// Drops the scheme could not serve (fewer UAVs than its set, or the user outside the
    /// Delaunay hull): outages, counted as not covered.
    pub fn short_drops(&self) -> u64 {
        self.short_drops
    }

    /// Served drops (`drops − short_drops`): those that enter the means of S and I and the
    /// histograms.
    pub fn served_drops(&self) -> u64 {
        self.drops - self.short_drops
    }

    /// Served drops without any interferer (I = 0, SIR = +∞, covered at every threshold).
    pub fn interference_free_drops(&self) -> u64 {
        self.interference_free
    }

    /// Fraction of short drops (dimensionless), with the Wilson 95 % half-width.
    ///
    /// # Errors
    /// [`Error::NoEstimate`] with no drop.
    pub fn short_fraction(&self) -> Result<(f64, f64)> {
        let (p, ci, _) = self.wilson(self.short_drops, "short-drop fraction")?;
        Ok((p, ci))
    }

    /// Coverage count per threshold (drops with SIR > γ).
    pub fn covered(&self) -> &[u64] {
        &self.covered
    }

    /// P(N ≤ set size) of the simulated network (dimensionless).
    pub fn interference_free_probability(&self) -> f64 {
        self.interference_free_probability
    }

    fn wilson(&self, count: u64, quantity: &'static str) -> Result<(f64, f64, f64)> {
        let w = wilson(count, self.drops, quantity)?;
        Ok((w.p, w.ci95, w.centre))
    }

    /// Coverage P(SIR > γ) per threshold over all drops (outages not covered), with Wilson 95 %
    /// intervals.
    ///
    /// # Errors
    /// [`Error::NoEstimate`] with no drop.
    pub fn coverage(&self) -> Result<Vec<CoverageEstimate>> {
        self.covered
            .iter()
            .zip(&self.thresholds_db)
            .map(|(&c, &db)| {
                let (p, ci95, centre) = self.wilson(c, "coverage")?;
                Ok(CoverageEstimate {
                    threshold_db: db,
                    p,
                    ci95,
                    centre,
                })
            })
            .collect()
    }

    /// Ergodic rate E[ln(1 + SIR)] (nats per channel use) with its 95 % interval: the mean over
    /// the drops that have an interferer or are outages (rate 0); drops without interferer are
    /// left out (their rate is infinite), which is within every interval the engine can reach
    /// because it is reported only when P(N ≤ set size) ≤ [`MAX_INTERFERENCE_FREE_PROBABILITY`].
    ///
    /// # Errors
    /// [`Error::NoEstimate`] when P(N ≤ set size) exceeds that bound (add noise or enlarge the
    /// region), with fewer than two drops entering the mean, or on overflow.
    pub fn rate(&self) -> Result<RateEstimate> {
        if self.interference_free_probability > MAX_INTERFERENCE_FREE_PROBABILITY {
            return Err(Error::NoEstimate {
                quantity: "ergodic rate",
                reason: format!(
                    "P(N <= {}) = {:.3e} > {MAX_INTERFERENCE_FREE_PROBABILITY:e}: drops without \
                     interferer (SIR = +inf) make the interference-limited mean rate infinite; \
                     enlarge the region or the density",
                    self.set_size(),
                    self.interference_free_probability
                ),
            });
        }
        let (nats, ci95) = mean_ci(
            self.drops - self.interference_free,
            &self.sums.rate,
            &self.sums.rate2,
            "ergodic rate",
        )?;
        Ok(RateEstimate { nats, ci95 })
    }

    /// Mean of S over served drops and its standard error (W).
    ///
    /// # Errors
    /// [`Error::NoEstimate`] with fewer than two served drops, or on overflow.
    pub fn signal_mean(&self) -> Result<(f64, f64)> {
        let (m, c) = mean_ci(
            self.served_drops(),
            &self.sums.signal,
            &self.sums.signal2,
            "mean signal power",
        )?;
        Ok((m, c / Z95))
    }

    /// Mean of I over served drops and its standard error (W).
    ///
    /// # Errors
    /// [`Error::NoEstimate`] with fewer than two served drops, or on overflow.
    pub fn interference_mean(&self) -> Result<(f64, f64)> {
        let (m, c) = mean_ci(
            self.served_drops(),
            &self.sums.interference,
            &self.sums.interference2,
            "mean interference power",
        )?;
        Ok((m, c / Z95))
    }

    /// Densities of S (W), I (W) and SIR over served drops, if requested.
    pub fn histograms(&self) -> Option<&[Histogram; 3]> {
        self.histograms.as_deref()
    }
}

/// Most thresholds of one estimate (bounds its memory and the per-drop work).
pub const MAX_THRESHOLDS: usize = 10_000;

/// Thresholds: at most [`MAX_THRESHOLDS`] of them, finite, |γ| ≤ [`MAX_THRESHOLD_DB`] dB.
pub(crate) fn validate_thresholds(thresholds_db: &[f64]) -> Result<()> {
    if thresholds_db.len() > MAX_THRESHOLDS {
        return Err(Error::InvalidParameter {
            name: "number of thresholds",
            value: thresholds_db.len() as f64,
            valid: "<= 10000 (MAX_THRESHOLDS)",
        });
    }
    if let Some(t) = thresholds_db
        .iter()
        .find(|t| !t.is_finite() || t.abs() > MAX_THRESHOLD_DB)
    {
        return Err(Error::InvalidParameter {
            name: "threshold (dB)",
            value: *t,
            valid: "finite, within [-200, 200] dB (MAX_THRESHOLD_DB)",
        });
    }
    Ok(())
}
