//! Labelled ticks that fit: on each axis the layer keeps the richest set of round values (or of
//! the caller's values, [`super::Axis::ticks`]) whose labels, at their drawn size, leave a gap to
//! their neighbours and stay within the room at the axis' ends. Every loop is bounded by a fixed
//! count or by the number of given values.

use super::Axis;
use super::draw::{TICK_FONT, text_size};
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use std::ops::Range;

/// Least gap between two tick labels along the axis (px).
const GAP: i32 = 8;

/// The ticks of one axis: labelled (`bold`) and grid-only (`light`) values.
#[derive(Clone, Debug, Default, PartialEq)]
pub(super) struct Ticks {
    /// Labelled values, increasing.
    pub bold: Vec<f64>,
    /// Grid lines without labels.
    pub light: Vec<f64>,
}

/// Where an axis is drawn: its length along the axis (px), whether it runs left to right (x)
/// or bottom to top (y), and how far labels may reach beyond its two ends (px).
#[derive(Clone, Copy, Debug)]
pub(super) struct Extent {
    /// Length (px).
    pub len: i32,
    /// x axis (labels side by side) or y axis (labels stacked).
    pub horizontal: bool,
    /// Room beyond the start and the end (px).
    pub room: (i32, i32),
}

/// A coordinate whose labelled and grid-line key points are the chosen [`Ticks`] (plotters'
/// `WithKeyPoints`, but with the default formatting bound for any inner coordinate, linear or
/// logarithmic; the labels' text comes from the mesh's formatter).
#[derive(Clone, Debug)]
pub(super) struct Ticked<R> {
    inner: R,
    ticks: Ticks,
}

impl<R> Ticked<R> {
    /// `inner` with these ticks.
    pub(super) fn new(inner: R, ticks: &Ticks) -> Self {
        Self {
            inner,
            ticks: ticks.clone(),
        }
    }
}

impl<R: Ranged<ValueType = f64>> Ranged for Ticked<R> {
    type ValueType = f64;
    type FormatOption = DefaultFormatting;

    fn range(&self) -> Range<f64> {
        self.inner.range()
    }

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.ticks.light.clone()
        } else {
            self.ticks.bold.clone()
        }
    }

    fn axis_pixel_range(&self, limit: (i32, i32)) -> Range<i32> {
        self.inner.axis_pixel_range(limit)
    }
}

/// The label text of a tick value (the plot layer's one formatter).
pub(super) fn label(v: f64) -> String {
    crate::num::tick(&v)
}

/// Position of `v` on the axis in px from its start.
fn position(v: f64, lo: f64, hi: f64, log: bool, len: i32) -> f64 {
    let t = if log {
        (v.ln() - lo.ln()) / (hi.ln() - lo.ln())
    } else {
        (v - lo) / (hi - lo)
    };
    t * f64::from(len)
}

/// Whether the labels of `values` fit along the axis: consecutive labels at least [`GAP`] px
/// apart, the first and last within the room at the ends.
fn fits(values: &[f64], lo: f64, hi: f64, log: bool, e: Extent) -> bool {
    let mut prev_end = f64::NEG_INFINITY;
    for &v in values {
        let (w, h) = text_size(&label(v), TICK_FONT);
        let half = f64::from(if e.horizontal { w } else { h }) / 2.0;
        let c = position(v, lo, hi, log, e.len);
        let (a, b) = (c - half, c + half);
        if a < -f64::from(e.room.0) || b > f64::from(e.len + e.room.1) {
            return false;
        }
        if a - prev_end < f64::from(if e.horizontal { GAP } else { GAP / 2 }) {
            return false;
        }
        prev_end = b;
    }
    true
}

/// The ticks of `axis` over [lo, hi] (lo > 0 on a log axis) drawn along `e`.
pub(super) fn choose(axis: &Axis, lo: f64, hi: f64, e: Extent) -> Ticks {
    let inside = |v: f64| v >= lo - 1e-12 * lo.abs().max(hi.abs()) && v <= hi + 1e-12 * hi.abs();
    let bold = match &axis.ticks {
        Some(given) => {
            let vals: Vec<f64> = given
                .iter()
                .copied()
                .filter(|v| v.is_finite() && inside(*v) && (!axis.log || *v > 0.0))
                .collect();
            thin(&vals, lo, hi, axis.log, e)
        }
        None if axis.log => log_bold(lo, hi, e),
        None => linear_bold(lo, hi, e),
    };
    let light = if axis.log {
        log_light(lo, hi)
    } else {
        linear_light(lo, hi, e, &bold)
    };
    Ticks { bold, light }
}

/// Every j-th of `vals` (the last always kept) for the smallest j whose labels fit; at least
/// the last value.
fn thin(vals: &[f64], lo: f64, hi: f64, log: bool, e: Extent) -> Vec<f64> {
    let n = vals.len();
    for j in 1..=n.max(1) {
        let pick: Vec<f64> = (0..n)
            .filter(|i| (n - 1 - i).is_multiple_of(j))
            .map(|i| vals[i])
            .collect();
        if fits(&pick, lo, hi, log, e) {
            return pick;
        }
    }
    vals.last().copied().into_iter().collect()
}

/// A round step near `x` > 0: 1, 2 or 5 × 10ⁿ, and its mantissa.
fn nice(x: f64) -> (f64, u8) {
    let e = x.log10().floor();
    let f = x / 10f64.powf(e);
    let (m, mant) = if f < 1.5 {
        (1.0, 1)
    } else if f < 3.0 {
        (2.0, 2)
    } else if f < 7.0 {
        (5.0, 5)
    } else {
        (10.0, 1)
    };
    (m * 10f64.powf(e), mant)
}

/// The multiples of `step` in [lo, hi], each rounded to 12 significant digits (0.30000000000000004
/// is 0.3) and exact zero at zero.
fn multiples(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let (a, b) = ((lo / step - 1e-9).ceil(), (hi / step + 1e-9).floor());
    if !(a.is_finite() && b.is_finite()) || b - a > 1000.0 {
        return Vec::new();
    }
    let mut out = Vec::new();
    let mut k = a;
    while k <= b {
        let v = k * step;
        out.push(if v.abs() < step * 1e-9 {
            0.0
        } else {
            crate::num::round_sig(v, 12)
        });
        k += 1.0;
    }
    out
}

/// The most round ticks (1, 2, 5 × 10ⁿ apart, at most 12) whose labels fit.
fn linear_bold(lo: f64, hi: f64, e: Extent) -> Vec<f64> {
    let span = hi - lo;
    if !(span > 0.0 && span.is_finite()) {
        return vec![lo];
    }
    let mut last = Vec::new();
    for target in (2..=12).rev() {
        let (step, _) = nice(span / f64::from(target));
        let v = multiples(lo, hi, step);
        if v.len() >= 2 && fits(&v, lo, hi, false, e) {
            return v;
        }
        if !v.is_empty() {
            last = v;
        }
    }
    thin(&last, lo, hi, false, e)
}

/// Grid lines between the labels: the step between the first two labelled ticks cut in five
/// (or two) where those lines stay at least [`LIGHT_MIN_PX`] px apart, else none.
fn linear_light(lo: f64, hi: f64, e: Extent, bold: &[f64]) -> Vec<f64> {
    let (span, Some(step)) = (hi - lo, bold.get(1).zip(bold.first()).map(|(b, a)| b - a)) else {
        return Vec::new();
    };
    if !(span > 0.0 && step > 0.0 && span.is_finite()) {
        return Vec::new();
    }
    let px = step / span * f64::from(e.len);
    match [5.0, 2.0].into_iter().find(|sub| px / sub >= LIGHT_MIN_PX) {
        Some(sub) => multiples(lo, hi, step / sub),
        None => Vec::new(),
    }
}

/// Least distance between two grid lines without labels (px).
const LIGHT_MIN_PX: f64 = 12.0;

/// The richest of 1, 2, 3, 5 × 10ⁿ (up to 1.5 decades), 1, 2, 5 × 10ⁿ (up to 3), the decades,
/// every j-th decade, whose labels fit. (plotters' own log key points label every 1…9 × 10ⁿ on
/// short axes, whose labels overlap near the top of each decade.)
fn log_bold(lo: f64, hi: f64, e: Extent) -> Vec<f64> {
    let decades = (hi / lo).log10();
    let sets: &[&[f64]] = if decades <= 1.5 {
        &[&[1.0, 2.0, 3.0, 5.0], &[1.0, 2.0, 5.0], &[1.0]]
    } else if decades <= 3.0 {
        &[&[1.0, 2.0, 5.0], &[1.0]]
    } else {
        &[&[1.0]]
    };
    let (e0, e1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let inside = |v: f64| v >= lo * (1.0 - 1e-12) && v <= hi * (1.0 + 1e-12);
    // e1 − e0 ≤ 2 + log10(f64::MAX / f64::MIN_POSITIVE) ≈ 620: the loops are bounded.
    let first_every = (decades / 7.0).ceil().max(1.0) as i32;
    let mut last = Vec::new();
    for mantissas in sets {
        for every in first_every..=(e1 - e0 + 1).max(1) {
            let v: Vec<f64> = (e0..=e1)
                .filter(|d| (d - e0) % every == 0)
                .flat_map(|d| mantissas.iter().map(move |m| m * 10f64.powi(d)))
                .filter(|&v| inside(v))
                .collect();
            if !v.is_empty() && fits(&v, lo, hi, true, e) {
                return v;
            }
            if !v.is_empty() {
                last = v;
            }
            if mantissas.len() > 1 {
                break; // thin the mantissas before the decades
            }
        }
    }
    thin(&last, lo, hi, true, e)
}

/// Grid lines at 1…9 × 10ⁿ over at most 7 decades.
fn log_light(lo: f64, hi: f64) -> Vec<f64> {
    if (hi / lo).log10() > 7.0 {
        return Vec::new();
    }
    let (e0, e1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    (e0..=e1)
        .flat_map(|d| (1..10).map(move |m| f64::from(m) * 10f64.powi(d)))
        .filter(|&v| v >= lo * (1.0 - 1e-12) && v <= hi * (1.0 + 1e-12))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn x(len: i32) -> Extent {
        Extent {
            len,
            horizontal: true,
            room: (60, 10),
        }
    }

    #[test]
    fn round_ticks_fit_the_width_and_narrow_axes_get_fewer() {
        let wide = linear_bold(-10.5, 10.5, x(500));
        let narrow = linear_bold(-10.5, 10.5, x(120));
        assert!(
            wide.len() > narrow.len() && narrow.len() >= 2,
            "{wide:?} {narrow:?}"
        );
        assert!(fits(&wide, -10.5, 10.5, false, x(500)));
        assert!(fits(&narrow, -10.5, 10.5, false, x(120)));
        assert!(wide.contains(&0.0) && wide.iter().all(|v| (-10.5..=10.5).contains(v)));
        // Clean decimals, never 0.30000000000000004.
        let t = linear_bold(0.0, 1.0, x(500));
        assert!(t.iter().all(|v| label(*v).len() <= 3), "{t:?}");
    }

    #[test]
    fn given_ticks_keep_the_last_value() {
        let axis = Axis::dimensionless("α").with_ticks(vec![2.5, 3.0, 3.5, 4.0]);
        let t = choose(&axis, 2.4, 4.1, x(400));
        assert_eq!(t.bold, [2.5, 3.0, 3.5, 4.0]);
        let many: Vec<f64> = (0..40).map(|i| 1000.0 + f64::from(i) * 25.0).collect();
        let axis = Axis::dimensionless("R").with_ticks(many.clone());
        let t = choose(&axis, 990.0, 2000.0, x(300));
        assert_eq!(t.bold.last(), many.last());
        assert!(t.bold.len() < many.len() && fits(&t.bold, 990.0, 2000.0, false, x(300)));
    }

    #[test]
    fn log_ticks_thin_on_short_axes() {
        let t = log_bold(1e-9, 1e-3, x(150));
        assert!(!t.is_empty() && fits(&t, 1e-9, 1e-3, true, x(150)), "{t:?}");
        let wide = log_bold(1e-9, 1e-3, x(600));
        assert!(wide.len() >= t.len());
    }
}
