//! Mergeable estimators: coverage (Wilson 95 %), ergodic rate (95 % CLT interval), densities.

use serde::{Deserialize, Serialize};

/// z of a two-sided 95 % interval.
const Z95: f64 = 1.959_963_984_540_054;

/// A histogram on log-spaced bins (counts; densities on request).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Histogram {
    /// Bin edges (len = bins + 1), log-spaced.
    pub edges: Vec<f64>,
    /// Counts per bin.
    pub counts: Vec<u64>,
    /// Samples below the first / above the last edge.
    pub outside: (u64, u64),
}

impl Histogram {
    /// `bins` log-spaced bins on [lo, hi] (lo > 0).
    pub fn log_spaced(lo: f64, hi: f64, bins: usize) -> Self {
        let (a, b) = (lo.ln(), hi.ln());
        let edges = (0..=bins)
            .map(|i| (a + (b - a) * i as f64 / bins as f64).exp())
            .collect();
        Self {
            edges,
            counts: vec![0; bins],
            outside: (0, 0),
        }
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

    /// (bin centre (geometric), density) pairs, normalised by the total sample count `n`.
    pub fn density(&self, n: u64) -> Vec<(f64, f64)> {
        self.counts
            .iter()
            .enumerate()
            .map(|(i, &c)| {
                let (a, b) = (self.edges[i], self.edges[i + 1]);
                ((a * b).sqrt(), c as f64 / (n as f64 * (b - a)))
            })
            .collect()
    }
}

/// One coverage point.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CoverageEstimate {
    /// Threshold (dB).
    pub threshold_db: f64,
    /// Estimated P(SIR > γ).
    pub p: f64,
    /// Half-width of the Wilson 95 % interval.
    pub ci95: f64,
    /// The Wilson interval's centre (≠ p for small counts).
    pub centre: f64,
}

/// Ergodic-rate estimate.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RateEstimate {
    /// E[ln(1 + SIR)] (nats).
    pub nats: f64,
    /// Half-width of the 95 % interval (nats).
    pub ci95: f64,
}

impl RateEstimate {
    /// In bits per channel use.
    pub fn bits(&self) -> (f64, f64) {
        (
            self.nats / std::f64::consts::LN_2,
            self.ci95 / std::f64::consts::LN_2,
        )
    }
}

/// Accumulated statistics of one scheme; chunks merge exactly (counts are integers; float sums
/// are merged in chunk order by the runner, so results are reproducible).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// Thresholds (dB).
    pub thresholds_db: Vec<f64>,
    /// Linear thresholds.
    thresholds: Vec<f64>,
    /// Count of SIR > γ per threshold.
    pub covered: Vec<u64>,
    /// Drops evaluated.
    pub n: u64,
    /// Drops the scheme could not serve (too few UAVs, user outside the hull): excluded from
    /// the estimates and reported here.
    pub short_drops: u64,
    sum_rate: f64,
    sum_rate2: f64,
    sum_signal: f64,
    sum_signal2: f64,
    sum_interference: f64,
    sum_interference2: f64,
    /// Densities of S, I, SIR (if requested).
    pub histograms: Option<[Histogram; 3]>,
}

impl Estimate {
    /// An empty estimate for these thresholds (dB), with optional densities.
    pub fn new(thresholds_db: &[f64], histograms: Option<[Histogram; 3]>) -> Self {
        Self {
            thresholds_db: thresholds_db.to_vec(),
            thresholds: thresholds_db
                .iter()
                .map(|db| 10f64.powf(db / 10.0))
                .collect(),
            covered: vec![0; thresholds_db.len()],
            n: 0,
            short_drops: 0,
            sum_rate: 0.0,
            sum_rate2: 0.0,
            sum_signal: 0.0,
            sum_signal2: 0.0,
            sum_interference: 0.0,
            sum_interference2: 0.0,
            histograms,
        }
    }

    /// Adds one drop's sample (`None` = short drop).
    pub fn add(&mut self, s: Option<crate::DropSample>) {
        let Some(s) = s else {
            self.short_drops += 1;
            return;
        };
        let sir = s.sir();
        self.n += 1;
        for (c, &g) in self.covered.iter_mut().zip(&self.thresholds) {
            if sir > g {
                *c += 1;
            }
        }
        let r = sir.ln_1p();
        self.sum_rate += r;
        self.sum_rate2 += r * r;
        self.sum_signal += s.signal;
        self.sum_signal2 += s.signal * s.signal;
        self.sum_interference += s.interference;
        self.sum_interference2 += s.interference * s.interference;
        if let Some(h) = &mut self.histograms {
            h[0].add(s.signal);
            h[1].add(s.interference);
            h[2].add(sir);
        }
    }

    /// Merges another chunk's estimate (same thresholds).
    pub fn merge(&mut self, o: &Self) {
        for (a, b) in self.covered.iter_mut().zip(&o.covered) {
            *a += b;
        }
        self.n += o.n;
        self.short_drops += o.short_drops;
        self.sum_rate += o.sum_rate;
        self.sum_rate2 += o.sum_rate2;
        self.sum_signal += o.sum_signal;
        self.sum_signal2 += o.sum_signal2;
        self.sum_interference += o.sum_interference;
        self.sum_interference2 += o.sum_interference2;
        if let (Some(a), Some(b)) = (&mut self.histograms, &o.histograms) {
            for (x, y) in a.iter_mut().zip(b) {
                x.merge(y);
            }
        }
    }

    /// Coverage per threshold with Wilson 95 % intervals.
    pub fn coverage(&self) -> Vec<CoverageEstimate> {
        let n = self.n as f64;
        self.covered
            .iter()
            .zip(&self.thresholds_db)
            .map(|(&c, &db)| {
                if self.n == 0 {
                    return CoverageEstimate {
                        threshold_db: db,
                        p: f64::NAN,
                        ci95: f64::NAN,
                        centre: f64::NAN,
                    };
                }
                let p = c as f64 / n;
                let z2 = Z95 * Z95;
                let denom = 1.0 + z2 / n;
                let centre = (p + z2 / (2.0 * n)) / denom;
                let half = Z95 * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denom;
                CoverageEstimate {
                    threshold_db: db,
                    p,
                    ci95: half,
                    centre,
                }
            })
            .collect()
    }

    fn mean_ci(&self, s: f64, s2: f64) -> (f64, f64) {
        let n = self.n as f64;
        let m = s / n;
        let var = (s2 / n - m * m).max(0.0) * n / (n - 1.0);
        (m, Z95 * (var / n).sqrt())
    }

    /// Ergodic rate E[ln(1 + SIR)] with its 95 % interval.
    pub fn rate(&self) -> RateEstimate {
        let (nats, ci95) = self.mean_ci(self.sum_rate, self.sum_rate2);
        RateEstimate { nats, ci95 }
    }

    /// Mean of S and its standard error.
    pub fn signal_mean(&self) -> (f64, f64) {
        let (m, c) = self.mean_ci(self.sum_signal, self.sum_signal2);
        (m, c / Z95)
    }

    /// Mean of I and its standard error.
    pub fn interference_mean(&self) -> (f64, f64) {
        let (m, c) = self.mean_ci(self.sum_interference, self.sum_interference2);
        (m, c / Z95)
    }
}
