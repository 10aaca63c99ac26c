//! Outages over time: maximal runs of output times at which a strategy is not covered at a
//! threshold, their rate and their durations, merged exactly over drops.
//!
//! A run of L consecutive uncovered output times is an outage of duration L·Δt (s), Δt the
//! output interval: durations are resolved to Δt (an outage shorter than Δt between two covered
//! samples is not seen, one that spans a sample counts Δt). A run that reaches the horizon is
//! *censored* (its end is not seen): it counts in the rate but not in the durations.

use montecarlo::stats::{Mean, Paired};
use serde::Serialize;

use crate::error::{Result, invalid};

/// Outage statistics of one strategy at one threshold, over drops.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub(crate) struct OutageStats {
    /// Outages (runs) per second of each drop.
    rate: Mean,
    /// Per drop: (total duration of its complete runs (s), number of complete runs).
    duration: Paired,
    /// Complete runs by length in output steps: `lengths[L − 1]` runs of L steps.
    lengths: Vec<u64>,
    /// Runs that reach the horizon.
    censored: u64,
}

impl OutageStats {
    pub(crate) fn new(nt: usize) -> Self {
        Self {
            lengths: vec![0; nt],
            ..Self::default()
        }
    }

    /// Adds one drop's covered/uncovered sequence (`covered[j]` at output time j) with output
    /// interval `dt` and horizon `horizon` (s).
    pub(crate) fn add(&mut self, covered: impl Iterator<Item = bool>, dt: f64, horizon: f64) {
        let (mut runs, mut complete, mut time, mut run) = (0u64, 0u64, 0.0, 0usize);
        for c in covered {
            if c {
                if run > 0 {
                    self.lengths[run - 1] += 1;
                    complete += 1;
                    time += run as f64 * dt;
                    run = 0;
                }
            } else {
                if run == 0 {
                    runs += 1;
                }
                run += 1;
            }
        }
        if run > 0 {
            self.censored += 1;
        }
        self.rate.add(runs as f64 / horizon);
        self.duration.add(time, complete as f64);
    }

    pub(crate) fn merge(&mut self, o: &Self) {
        self.rate.merge(&o.rate);
        self.duration.merge(&o.duration);
        for (a, b) in self.lengths.iter_mut().zip(&o.lengths) {
            *a += b;
        }
        self.censored += o.censored;
    }

    /// Outages per second with the half-width of its 95 % interval over drops.
    pub(crate) fn rate(&self) -> Result<(f64, f64)> {
        Ok(self.rate.estimate("outage rate")?)
    }

    /// The mean duration of the complete outages (s) with its 95 % half-width: total outage
    /// time over the number of outages, a ratio over drops (delta method).
    pub(crate) fn mean_duration(&self) -> Result<(f64, f64)> {
        Ok(self.duration.ratio("mean outage duration")?)
    }

    /// The complete outages by duration: (duration (s), count) for every length seen, with
    /// output interval `dt` (s).
    pub(crate) fn durations(&self, dt: f64) -> Vec<(f64, u64)> {
        self.lengths
            .iter()
            .enumerate()
            .filter(|(_, c)| **c > 0)
            .map(|(l, &c)| ((l + 1) as f64 * dt, c))
            .collect()
    }

    /// Outages that reach the horizon.
    pub(crate) fn censored(&self) -> u64 {
        self.censored
    }
}

/// The fraction of complete outages longer than each duration: (d (s), P(D > d)) at the
/// durations seen, from a histogram of (duration, count) pairs.
///
/// # Errors
/// An empty histogram.
pub fn survival(durations: &[(f64, u64)]) -> Result<Vec<(f64, f64)>> {
    let total: u64 = durations.iter().map(|d| d.1).sum();
    if total == 0 {
        return Err(invalid("complete outages", 0.0, ">= 1"));
    }
    let mut above = total;
    Ok(durations
        .iter()
        .map(|&(d, c)| {
            above -= c;
            (d, above as f64 / total as f64)
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs are found, measured and censored as defined, against a hand count.
    #[test]
    fn runs_are_counted_and_censored() {
        let mut s = OutageStats::new(10);
        // covered: 1 0 0 1 0 1 1 0 0 0 → runs of 2 and 1 complete, one of 3 censored.
        let seq = [
            true, false, false, true, false, true, true, false, false, false,
        ];
        s.add(seq.iter().copied(), 0.5, 5.0);
        assert_eq!(s.durations(0.5), vec![(0.5, 1), (1.0, 1)]);
        assert_eq!(s.censored(), 1);
        let mut t = OutageStats::new(10);
        t.add([false; 10].iter().copied(), 0.5, 5.0);
        t.add([true; 10].iter().copied(), 0.5, 5.0);
        t.merge(&s);
        assert_eq!(t.censored(), 2);
        // Rates: 3/5, 1/5, 0 per second; durations: 1.5 s over 2 runs.
        let (r, _) = t.rate().unwrap();
        assert!((r - (0.6 + 0.2) / 3.0).abs() < 1e-15);
        let (d, _) = t.mean_duration().unwrap();
        assert!((d - 0.75).abs() < 1e-15);
        let sv = survival(&t.durations(0.5)).unwrap();
        assert_eq!(sv, vec![(0.5, 0.5), (1.0, 0.0)]);
        assert!(survival(&[]).is_err());
    }
}
