//! A 3D panel (z up): axis titles at the axes' ends, the legend in a strip below.

use super::draw::{DrawResult, draw_marker, err, font, sample_polyline};
use super::layout::{AxisLayout, PanelLayout, SeriesLayout};
use super::legend::{ROW, draw_legend_grid, legend_entries, legend_size};
use super::{Line, Marker, Panel3};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Draws a 3D panel into `area` (z up) with axis titles at the axes' ends, and returns what it
/// drew where.
///
/// # Errors
/// A message if plotters fails.
pub fn draw_panel3<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Panel3,
) -> DrawResult<PanelLayout>
where
    DB::ErrorType: 'static,
{
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for s in &p.series {
        for q in &s.points {
            for k in 0..3 {
                if q[k].is_finite() {
                    lo[k] = lo[k].min(q[k]);
                    hi[k] = hi[k].max(q[k]);
                }
            }
        }
    }
    for k in 0..3 {
        if let Some((a, b)) = p.axes[k].range {
            (lo[k], hi[k]) = (a, b);
        }
        if hi[k].partial_cmp(&lo[k]) != Some(std::cmp::Ordering::Greater) {
            let c = if lo[k].is_finite() { lo[k] } else { 0.0 };
            (lo[k], hi[k]) = (c - 1.0, c + 1.0);
        }
    }
    let titled = area.titled(&p.title, ("sans-serif", 17)).map_err(err)?;
    let entries = legend_entries(p.series.iter().map(|s| (s.label.as_str(), s.style)));
    let lsize = legend_size(&entries);
    // The legend goes in a strip at the bottom of the panel; the chart takes the rest.
    let (dim_w, dim_h) = titled.dim_in_pixel();
    let strip_h = if entries.is_empty() {
        0
    } else {
        let cols = ((dim_w as i32 - 20) / lsize.0.max(1)).max(1);
        let rows = (entries.len() as i32 + cols - 1) / cols;
        rows * ROW + 14
    };
    let (chart_area, legend_area) = titled.split_vertically(dim_h as i32 - strip_h);
    let mut ch = ChartBuilder::on(&chart_area)
        .margin(18)
        .build_cartesian_3d(lo[0]..hi[0], lo[2]..hi[2], lo[1]..hi[1])
        .map_err(err)?;
    ch.with_projection(|mut pb| {
        pb.yaw = p.view.0;
        pb.pitch = p.view.1;
        pb.scale = 0.8;
        pb.into_matrix()
    });
    ch.configure_axes()
        .label_style(("sans-serif", 11))
        .x_formatter(&crate::num::tick)
        .y_formatter(&crate::num::tick)
        .z_formatter(&crate::num::tick)
        .light_grid_style(RGBColor(235, 235, 235))
        .max_light_lines(2)
        .draw()
        .map_err(err)?;
    let proj = |q: &[f64; 3]| ch.as_coord_spec().translate(&(q[0], q[2], q[1]));
    let finite = |q: &[f64; 3]| q.iter().all(|v| v.is_finite());
    let projected: Vec<Vec<Option<(i32, i32)>>> = p
        .series
        .iter()
        .map(|s| {
            s.points
                .iter()
                .map(|q| finite(q).then(|| proj(q)))
                .collect()
        })
        .collect();
    // Axis titles beyond the far end of each axis' drawn edge.
    let ends = [
        ([0.5 * (lo[0] + hi[0]), lo[1], lo[2]], [0.0, -0.16, 0.0]),
        ([hi[0], 0.5 * (lo[1] + hi[1]), lo[2]], [0.16, 0.0, 0.0]),
        ([lo[0], hi[1], hi[2]], [0.0, 0.0, 0.08]),
    ];
    let (bx, by) = chart_area.get_base_pixel();
    let title_px: Vec<(i32, i32)> = ends
        .iter()
        .map(|(at, off)| {
            proj(&[
                at[0] + off[0] * (hi[0] - lo[0]),
                at[1] + off[1] * (hi[1] - lo[1]),
                at[2] + off[2] * (hi[2] - lo[2]),
            ])
        })
        .collect();
    for (k, px) in title_px.iter().enumerate() {
        let label = p.axes[k].label();
        let w = chart_area
            .estimate_text_size(&label, &font())
            .map_or(60, |s| s.0 as i32);
        chart_area
            .draw(&Text::new(
                label,
                (px.0 - bx - w / 2, px.1 - by - 7),
                ("sans-serif", 14).into_font(),
            ))
            .map_err(err)?;
    }
    let mut series_layout = Vec::new();
    let plot = {
        let (xs, ys) = chart_area.get_pixel_range();
        [xs.start, ys.start, xs.end - 1, ys.end - 1]
    };
    for (s, pix) in p.series.iter().zip(&projected) {
        let c = s.style.color.plotters().stroke_width(s.style.width);
        let mut px = Vec::new();
        // Non-finite points break the line.
        for run in s.points.split(|q| !finite(q)) {
            let pts: Vec<(f64, f64, f64)> = run.iter().map(|q| (q[0], q[2], q[1])).collect();
            match s.style.line {
                Line::None => {}
                Line::Solid => {
                    ch.draw_series(LineSeries::new(pts.iter().copied(), c))
                        .map_err(err)?;
                }
                Line::Dashed => {
                    ch.draw_series(DashedLineSeries::new(pts.iter().copied(), 8, 5, c))
                        .map_err(err)?;
                }
                Line::Dotted => {
                    ch.draw_series(DashedLineSeries::new(pts.iter().copied(), 2, 4, c))
                        .map_err(err)?;
                }
            }
        }
        for run in pix.split(Option::is_none) {
            let run: Vec<(i32, i32)> = run.iter().flatten().copied().collect();
            if s.style.line == Line::None {
                px.extend(run.iter().map(|q| [q.0, q.1]));
            } else {
                sample_polyline(&run, &mut px);
            }
        }
        series_layout.push(SeriesLayout {
            label: s.label.clone(),
            style: s.style,
            source: s.source.clone(),
            data: s
                .points
                .iter()
                .filter(|q| finite(q))
                .map(|q| q.to_vec())
                .collect(),
            pixels: px,
        });
    }
    for (s, pix) in p.series.iter().zip(&projected) {
        if s.style.marker != Marker::None {
            for px in pix.iter().flatten() {
                draw_marker(&chart_area, (px.0 - bx, px.1 - by), &s.style)?;
            }
        }
    }
    // Legend: entries in columns inside the bottom strip, clear of the chart by construction.
    let legend = if entries.is_empty() {
        None
    } else {
        let (lx, ly) = legend_area.get_base_pixel();
        let (lw, _) = legend_area.dim_in_pixel();
        let cols = ((lw as i32 - 20) / lsize.0.max(1)).clamp(1, entries.len() as i32);
        let rows = (entries.len() as i32 + cols - 1) / cols;
        let col_w = lsize.0 - 16;
        let w = cols * col_w + 16;
        let x0 = lx + (lw as i32 - w) / 2;
        let rect = [x0, ly + 2, x0 + w, ly + 2 + rows * ROW + 10];
        draw_legend_grid(&legend_area, rect, &entries, cols, col_w)?;
        Some(rect)
    };
    Ok(PanelLayout {
        title: p.title.clone(),
        kind: "3d".into(),
        axes: p
            .axes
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
        ticks: Vec::new(),
    })
}
