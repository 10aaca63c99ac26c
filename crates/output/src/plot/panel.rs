//! A 2D panel: bounds from the data, ticks that fit, the legend where it hides nothing, then
//! lines, error bars and markers, and the record of what was drawn where.

use super::draw::{
    DrawResult, MARKER, TICK_FONT, draw_marker, err, inside, sample_polyline, text_size,
};
use super::layout::{AxisLayout, PanelLayout, SeriesLayout, TickLayout};
use super::legend::{
    candidates, clear_of, draw_legend, draw_legend_grid, legend_entries, legend_size, strip_box,
    strip_height,
};
use super::ticks::{self, Extent, Ticked, Ticks};
use super::{Line, Marker, Panel, Style};
use plotters::coord::Shift;
use plotters::coord::combinators::LogCoord;
use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// Where a panel's legend goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Place {
    /// Inside the plot, at the first corner or edge middle clear of the data.
    Inside,
    /// In a strip beside the plot (only while the strip takes at most [`SIDE_SHARE`] of it).
    Beside,
    /// In a strip below the plot, entries in columns.
    Below,
}

/// The largest share of a panel's width (in tenths) a legend strip beside the plot may take;
/// a wider legend goes below the plot, in columns.
const SIDE_SHARE: i32 = 3;
/// Pixels between the plot and the x tick labels (plotters: twice its tick size).
const LABEL_DIST: i32 = 10;
/// Margin around a panel's chart (px).
const MARGIN: i32 = 10;
/// Height of the x label area (ticks and axis title) and width of the y label area (px).
const X_LABELS: i32 = 44;
const Y_LABELS: i32 = 66;

/// Draws a 2D panel into `area` and returns what it drew where.
///
/// # Errors
/// A message if plotters fails.
pub fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
) -> DrawResult<PanelLayout>
where
    DB::ErrorType: 'static,
{
    let ((x0, x1), (y0, y1)) = bounds(p);
    let titled = area.titled(&p.title, ("sans-serif", 17)).map_err(err)?;
    let entries = if p.legend {
        legend_entries(p.series.iter().map(|s| (s.label.as_str(), s.style)))
    } else {
        Vec::new()
    };
    let lsize = legend_size(&entries);
    let (w, h) = titled.dim_in_pixel();
    let (w, h) = (w as i32, h as i32);
    let mut places = vec![Place::Inside];
    if !entries.is_empty() {
        if (lsize.0 + 14) * 10 <= w * SIDE_SHARE {
            places.push(Place::Beside);
        }
        places.push(Place::Below);
    }
    for place in places {
        let chart_area = match place {
            Place::Inside => titled.clone(),
            Place::Beside => {
                titled
                    .clone()
                    .split_horizontally((w - lsize.0 - 14).max(50))
                    .0
            }
            Place::Below => {
                titled
                    .clone()
                    .split_vertically((h - strip_height(&entries, w)).max(80))
                    .0
            }
        };
        let probe = ChartBuilder::on(&chart_area)
            .margin(MARGIN)
            .x_label_area_size(X_LABELS)
            .y_label_area_size(Y_LABELS)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        let (xs, ys) = probe.plotting_area().get_pixel_range();
        let xt = ticks::choose(
            &p.x,
            x0,
            x1,
            Extent {
                len: xs.end - xs.start,
                horizontal: true,
                room: (Y_LABELS, MARGIN),
            },
        );
        let yt = ticks::choose(
            &p.y,
            y0,
            y1,
            Extent {
                len: ys.end - ys.start,
                horizontal: false,
                room: (MARGIN, MARGIN),
            },
        );
        let at = Attempt {
            chart_area: &chart_area,
            titled: &titled,
            place,
            entries: &entries,
            lsize,
        };
        let lin = |a: f64, b: f64, t: &Ticks| Ticked::new(RangedCoordf64::from(a..b), t);
        let log = |a: f64, b: f64, t: &Ticks| Ticked::new(LogCoord::from((a..b).log_scale()), t);
        let drawn = match (p.x.log, p.y.log) {
            (false, false) => attempt(&at, p, lin(x0, x1, &xt), lin(y0, y1, &yt), &xt, &yt)?,
            (true, false) => attempt(&at, p, log(x0, x1, &xt), lin(y0, y1, &yt), &xt, &yt)?,
            (false, true) => attempt(&at, p, lin(x0, x1, &xt), log(y0, y1, &yt), &xt, &yt)?,
            (true, true) => attempt(&at, p, log(x0, x1, &xt), log(y0, y1, &yt), &xt, &yt)?,
        };
        if let Some(layout) = drawn {
            return Ok(layout);
        }
    }
    Err("no legend position found".into())
}

/// One placement of the legend to try.
struct Attempt<'a, 'b, DB: DrawingBackend> {
    chart_area: &'a DrawingArea<DB, Shift>,
    titled: &'a DrawingArea<DB, Shift>,
    place: Place,
    entries: &'b [(String, Style)],
    lsize: (i32, i32),
}

/// Data bounds of a panel with a margin; log axes only see positive values.
fn bounds(p: &Panel) -> ((f64, f64), (f64, f64)) {
    let ok = |x: f64, y: f64| {
        x.is_finite() && y.is_finite() && (!p.x.log || x > 0.0) && (!p.y.log || y > 0.0)
    };
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for s in &p.series {
        for (k, &(x, y)) in s.points.iter().enumerate() {
            if !ok(x, y) {
                continue;
            }
            let (lo, hi) = s
                .errors
                .as_ref()
                .and_then(|e| e.get(k).copied())
                .unwrap_or((y, y));
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y).min(if ok(x, lo) { lo } else { y });
            y1 = y1.max(y).max(if ok(x, hi) { hi } else { y });
        }
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (1.0, 10.0, 1.0, 10.0);
    }
    let pad = |a: f64, b: f64, log: bool| {
        if log {
            (a / 1.3, b * 1.3)
        } else if b > a {
            let d = 0.05 * (b - a);
            (a - d, b + d)
        } else {
            (a - 1.0, b + 1.0)
        }
    };
    (
        p.x.range.unwrap_or_else(|| pad(x0, x1, p.x.log)),
        p.y.range.unwrap_or_else(|| pad(y0, y1, p.y.log)),
    )
}

/// The boxes of the tick labels as plotters draws them: x labels centred under their tick,
/// [`LABEL_DIST`] px below the plot; y labels right-aligned [`LABEL_DIST`] px left of it,
/// centred on their tick.
fn tick_boxes(
    xt: &Ticks,
    yt: &Ticks,
    plot: [i32; 4],
    px: impl Fn(f64) -> i32,
    py: impl Fn(f64) -> i32,
) -> Vec<TickLayout> {
    let mut out = Vec::new();
    for &v in &xt.bold {
        let text = ticks::label(v);
        let (w, h) = text_size(&text, TICK_FONT);
        let (c, top) = (px(v), plot[3] + 1 + LABEL_DIST);
        out.push(TickLayout {
            axis: "x".into(),
            rect: [c - w / 2, top, c + (w + 1) / 2, top + h],
            text,
        });
    }
    for &v in &yt.bold {
        let text = ticks::label(v);
        let (w, h) = text_size(&text, TICK_FONT);
        let (c, right) = (py(v), plot[0] - 1 - LABEL_DIST);
        out.push(TickLayout {
            axis: "y".into(),
            rect: [right - w, c - h / 2, right, c + (h + 1) / 2],
            text,
        });
    }
    out
}

/// Draws the panel with this placement of its legend and these coordinates; `None` if the
/// placement is inside the plot and no position there is clear of the data.
fn attempt<DB, XR, YR>(
    at: &Attempt<'_, '_, DB>,
    p: &Panel,
    xr: XR,
    yr: YR,
    xt: &Ticks,
    yt: &Ticks,
) -> DrawResult<Option<PanelLayout>>
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
    XR: AsRangedCoord<Value = f64>,
    YR: AsRangedCoord<Value = f64>,
    XR::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
    YR::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let (chart_area, entries, lsize) = (at.chart_area, at.entries, at.lsize);
    let ok = |x: f64, y: f64| {
        x.is_finite() && y.is_finite() && (!p.x.log || x > 0.0) && (!p.y.log || y > 0.0)
    };
    let mut ch = ChartBuilder::on(chart_area)
        .margin(MARGIN)
        .x_label_area_size(X_LABELS)
        .y_label_area_size(Y_LABELS)
        .build_cartesian_2d(xr, yr)
        .map_err(err)?;
    let (xs, ys) = ch.plotting_area().get_pixel_range();
    let plot = [xs.start, ys.start, xs.end - 1, ys.end - 1];
    // Pixels of every series (lines sampled, markers and error bars).
    // Pixels of every series (lines sampled, markers and error bars).
    let mut series_layout = Vec::new();
    let mut all = Vec::new();
    for s in &p.series {
        let mut px = Vec::new();
        for run in s.points.split(|&(x, y)| !ok(x, y)) {
            let pix: Vec<(i32, i32)> = run.iter().map(|q| ch.backend_coord(q)).collect();
            if s.style.line == Line::None {
                px.extend(pix.iter().map(|q| [q.0, q.1]));
            } else {
                sample_polyline(&pix, &mut px);
            }
        }
        if let Some(e) = &s.errors {
            for (&(x, _), &(lo, hi)) in s.points.iter().zip(e) {
                if ok(x, lo) && ok(x, hi) {
                    let a = ch.backend_coord(&(x, lo));
                    let b = ch.backend_coord(&(x, hi));
                    sample_polyline(&[a, b], &mut px);
                }
            }
        }
        px.retain(|q| inside((q[0], q[1]), plot));
        all.extend_from_slice(&px);
        series_layout.push(SeriesLayout {
            label: s.label.clone(),
            style: s.style,
            source: s.source.clone(),
            data: s
                .points
                .iter()
                .filter(|&&(x, y)| x.is_finite() && y.is_finite())
                .map(|&(x, y)| vec![x, y])
                .collect(),
            pixels: px,
        });
    }
    let (any_x, any_y) = (
        xt.bold.first().copied().unwrap_or(0.0),
        yt.bold.first().copied().unwrap_or(0.0),
    );
    let ticks = tick_boxes(
        xt,
        yt,
        plot,
        |v| ch.backend_coord(&(v, any_y)).0,
        |v| ch.backend_coord(&(any_x, v)).1,
    );
    let (legend, strip_cols) = if entries.is_empty() {
        (None, 0)
    } else {
        match at.place {
            Place::Beside => {
                let x = plot[2] + 12;
                (Some([x, plot[1], x + lsize.0, plot[1] + lsize.1]), 0)
            }
            Place::Below => {
                let (bx, by) = chart_area.get_base_pixel();
                let (cw, chh) = chart_area.dim_in_pixel();
                let (cols, r) = strip_box(entries, (bx, by + chh as i32 + 4), cw as i32);
                (Some(r), cols)
            }
            Place::Inside => match candidates(plot, lsize)
                .into_iter()
                .find(|r| clear_of(*r, &all))
            {
                Some(r) => (Some(r), 0),
                None => return Ok(None),
            },
        }
    };
    ch.configure_mesh()
        .x_desc(p.x.label())
        .y_desc(p.y.label())
        .x_label_formatter(&crate::num::tick)
        .y_label_formatter(&crate::num::tick)
        .label_style(("sans-serif", TICK_FONT))
        .axis_desc_style(("sans-serif", 15))
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(220, 220, 220))
        .draw()
        .map_err(err)?;
    // Lines first, then error bars, then markers on top.
    for s in &p.series {
        let c = s.style.color.plotters().stroke_width(s.style.width);
        for run in s.points.split(|&(x, y)| !ok(x, y)) {
            match s.style.line {
                Line::None => {}
                Line::Solid => {
                    ch.draw_series(LineSeries::new(run.iter().copied(), c))
                        .map_err(err)?;
                }
                Line::Dashed => {
                    ch.draw_series(DashedLineSeries::new(run.iter().copied(), 8, 5, c))
                        .map_err(err)?;
                }
                Line::Dotted => {
                    ch.draw_series(DashedLineSeries::new(run.iter().copied(), 2, 4, c))
                        .map_err(err)?;
                }
            }
        }
    }
    let (bx, by) = chart_area.get_base_pixel();
    let rel = |q: (i32, i32)| (q.0 - bx, q.1 - by);
    for s in &p.series {
        if let Some(e) = &s.errors {
            let c = s.style.color.plotters().stroke_width(1);
            for (&(x, _), &(lo, hi)) in s.points.iter().zip(e) {
                if !(ok(x, lo) && ok(x, hi)) {
                    continue;
                }
                let a = ch.backend_coord(&(x, lo));
                let b = ch.backend_coord(&(x, hi));
                if (a.1 - b.1).abs() < 2 * MARKER + 2 {
                    continue; // hidden by the marker anyway
                }
                let clamp = |q: (i32, i32)| (q.0, q.1.clamp(plot[1], plot[3]));
                let (a, b) = (clamp(a), clamp(b));
                for seg in [
                    vec![rel(a), rel(b)],
                    vec![rel((a.0 - 3, a.1)), rel((a.0 + 3, a.1))],
                    vec![rel((b.0 - 3, b.1)), rel((b.0 + 3, b.1))],
                ] {
                    chart_area.draw(&PathElement::new(seg, c)).map_err(err)?;
                }
            }
        }
    }
    for s in &p.series {
        if s.style.marker == Marker::None {
            continue;
        }
        for q in &s.points {
            if ok(q.0, q.1) {
                let px = ch.backend_coord(q);
                if inside(px, plot) {
                    draw_marker(chart_area, rel(px), &s.style)?;
                }
            }
        }
    }
    for l in &p.labels {
        let px = ch.backend_coord(&l.at);
        chart_area
            .draw(&Text::new(
                l.text.clone(),
                rel(px),
                ("sans-serif", 13).into_font().color(&l.color.plotters()),
            ))
            .map_err(err)?;
    }
    match (legend, at.place) {
        (Some(r), Place::Below) => {
            let (w, _) = legend_size(entries);
            draw_legend_grid(at.titled, r, entries, strip_cols, w - 16)?;
        }
        (Some(r), _) => draw_legend(at.titled, r, entries)?,
        (None, _) => {}
    }
    Ok(Some(PanelLayout {
        title: p.title.clone(),
        kind: "2d".into(),
        axes: [&p.x, &p.y]
            .iter()
            .map(|a| AxisLayout {
                label: a.label(),
                title: a.title.clone(),
                unit: a.unit.clone(),
            })
            .collect(),
        plot_area: plot,
        legend,
        series: series_layout,
        ticks,
    }))
}
