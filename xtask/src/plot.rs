//! Plotting with plotters: PNG and SVG from one drawing routine, the DejaVu font bundled (no
//! system fonts needed). Simulation as markers ("Sim."), analysis as lines ("Anal.").

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

pub type PlotResult = Result<(), Box<dyn std::error::Error>>;

/// Registers the bundled font once.
pub fn init_fonts() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold());
    });
}

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Style {
    /// Line (analysis).
    Line,
    /// Dashed-looking thin line.
    Thin,
    /// Markers (simulation).
    Markers,
}

/// One series.
#[derive(Clone, Debug)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub style: Style,
    pub color: usize,
}

/// One 2D panel.
#[derive(Clone, Debug, Default)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub log_x: bool,
    pub log_y: bool,
    pub series: Vec<Series>,
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    /// Where the legend goes (pick the corner the data leave empty).
    pub legend: Corner,
}

/// A corner of the plotting area.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Corner {
    #[default]
    UpperRight,
    UpperLeft,
}

impl Corner {
    fn position(self) -> SeriesLabelPosition {
        match self {
            Self::UpperRight => SeriesLabelPosition::UpperRight,
            Self::UpperLeft => SeriesLabelPosition::UpperLeft,
        }
    }
}

pub fn color(i: usize) -> RGBColor {
    const C: [RGBColor; 8] = [
        RGBColor(31, 119, 180),
        RGBColor(214, 39, 40),
        RGBColor(44, 160, 44),
        RGBColor(255, 127, 14),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(23, 190, 207),
    ];
    C[i % C.len()]
}

fn bounds(p: &Panel) -> ((f64, f64), (f64, f64)) {
    let pts = p
        .series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|(x, y)| {
            x.is_finite() && y.is_finite() && (!p.log_x || *x > 0.0) && (!p.log_y || *y > 0.0)
        });
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in pts {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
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
        p.x_range.unwrap_or_else(|| pad(x0, x1, p.log_x)),
        p.y_range.unwrap_or_else(|| pad(y0, y1, p.log_y)),
    )
}

macro_rules! draw_series_on {
    ($chart:expr, $p:expr, $ok:expr) => {{
        for s in &$p.series {
            let c = color(s.color);
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .copied()
                .filter(|&(x, y)| $ok(x, y))
                .collect();
            match s.style {
                Style::Line | Style::Thin => {
                    let w = if s.style == Style::Line { 2 } else { 1 };
                    let anno = $chart.draw_series(LineSeries::new(pts, c.stroke_width(w)))?;
                    if !s.label.is_empty() {
                        // The legend glyph has the series' own width (thin vs thick lines).
                        anno.label(s.label.clone()).legend(move |(x, y)| {
                            PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(w))
                        });
                    }
                }
                Style::Markers => {
                    let anno = $chart.draw_series(
                        pts.into_iter()
                            .map(|p| Circle::new(p, 3, c.stroke_width(1))),
                    )?;
                    if !s.label.is_empty() {
                        anno.label(s.label.clone())
                            .legend(move |(x, y)| Circle::new((x + 9, y), 3, c.stroke_width(1)));
                    }
                }
            }
        }
        $chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 13))
            .position($p.legend.position())
            .draw()?;
    }};
}

/// Tick labels of a log axis: 1e-6, 3e-6, … (one significant digit).
#[allow(clippy::trivially_copy_pass_by_ref)] // plotters' label-formatter signature
fn log_label(v: &f64) -> String {
    let e = v.abs().log10().floor();
    let m = v / 10f64.powf(e);
    if (0.01..1000.0).contains(&v.abs()) {
        format!("{}", (v * 1000.0).round() / 1000.0)
    } else {
        format!("{m:.0}e{e}")
    }
}

/// Draws one panel into an area.
pub fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: &Panel) -> PlotResult
where
    DB::ErrorType: 'static,
{
    let ((x0, x1), (y0, y1)) = bounds(p);
    let mut b = ChartBuilder::on(area);
    b.caption(&p.title, ("sans-serif", 17))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(64);
    let ok = |x: f64, y: f64| {
        x.is_finite() && y.is_finite() && (!p.log_x || x > 0.0) && (!p.log_y || y > 0.0)
    };
    match (p.log_x, p.log_y) {
        (false, false) => {
            let mut ch = b.build_cartesian_2d(x0..x1, y0..y1)?;
            ch.configure_mesh()
                .x_desc(&p.x_label)
                .y_desc(&p.y_label)
                .label_style(("sans-serif", 13))
                .draw()?;
            draw_series_on!(ch, p, ok);
        }
        (true, false) => {
            let mut ch = b.build_cartesian_2d((x0..x1).log_scale(), y0..y1)?;
            ch.configure_mesh()
                .x_label_formatter(&log_label)
                .x_desc(&p.x_label)
                .y_desc(&p.y_label)
                .label_style(("sans-serif", 13))
                .draw()?;
            draw_series_on!(ch, p, ok);
        }
        (false, true) => {
            let mut ch = b.build_cartesian_2d(x0..x1, (y0..y1).log_scale())?;
            ch.configure_mesh()
                .y_label_formatter(&log_label)
                .x_desc(&p.x_label)
                .y_desc(&p.y_label)
                .label_style(("sans-serif", 13))
                .draw()?;
            draw_series_on!(ch, p, ok);
        }
        (true, true) => {
            let mut ch = b.build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())?;
            ch.configure_mesh()
                .x_label_formatter(&log_label)
                .y_label_formatter(&log_label)
                .x_desc(&p.x_label)
                .y_desc(&p.y_label)
                .label_style(("sans-serif", 13))
                .draw()?;
            draw_series_on!(ch, p, ok);
        }
    }
    Ok(())
}

/// A labelled 3D polyline or point set: (legend label, points in m, colour index).
pub type Labeled3 = (String, Vec<(f64, f64, f64)>, usize);

/// One 3D trajectory plot: polylines with labels.
#[derive(Clone, Debug, Default)]
pub struct Traj3d {
    pub title: String,
    pub lines: Vec<Labeled3>,
    pub points: Vec<Labeled3>,
}

pub fn draw_traj3d<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, t: &Traj3d) -> PlotResult
where
    DB::ErrorType: 'static,
{
    let all = t
        .lines
        .iter()
        .chain(&t.points)
        .flat_map(|(_, p, _)| p.iter());
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for &(x, y, z) in all {
        for (k, v) in [x, y, z].into_iter().enumerate() {
            lo[k] = lo[k].min(v);
            hi[k] = hi[k].max(v);
        }
    }
    for k in 0..3 {
        if hi[k].is_nan() || lo[k].is_nan() || hi[k] <= lo[k] {
            lo[k] -= 1.0;
            hi[k] += 1.0;
        }
    }
    let mut ch = ChartBuilder::on(area)
        .caption(&t.title, ("sans-serif", 17))
        .margin(10)
        .build_cartesian_3d(lo[0]..hi[0], lo[2]..hi[2], lo[1]..hi[1])?;
    ch.with_projection(|mut pb| {
        pb.yaw = 0.6;
        pb.pitch = 0.35;
        pb.scale = 0.85;
        pb.into_matrix()
    });
    ch.configure_axes().label_style(("sans-serif", 11)).draw()?;
    for (label, pts, ci) in &t.lines {
        let c = color(*ci);
        let anno = ch.draw_series(LineSeries::new(
            pts.iter().map(|&(x, y, z)| (x, z, y)),
            c.stroke_width(2),
        ))?;
        if !label.is_empty() {
            anno.label(label.clone()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
            });
        }
    }
    for (label, pts, ci) in &t.points {
        let c = color(*ci);
        let anno = ch.draw_series(
            pts.iter()
                .map(|&(x, y, z)| Circle::new((x, z, y), 4, c.filled())),
        )?;
        if !label.is_empty() {
            anno.label(label.clone())
                .legend(move |(x, y)| Circle::new((x + 9, y), 4, c.filled()));
        }
    }
    ch.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 12))
        .draw()?;
    Ok(())
}

/// Renders a figure to `stem.png` and `stem.svg` with `draw(area)` on a white canvas.
pub fn render(
    stem: &Path,
    size: (u32, u32),
    draw: &dyn Fn(&DrawingArea<BitMapBackend, Shift>) -> PlotResult,
    draw_svg: &dyn Fn(&DrawingArea<SVGBackend, Shift>) -> PlotResult,
) -> PlotResult {
    init_fonts();
    {
        let png = stem.with_extension("png");
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        root.fill(&WHITE)?;
        draw(&root)?;
        root.present()?;
    }
    let svg = stem.with_extension("svg");
    let root = SVGBackend::new(&svg, size).into_drawing_area();
    root.fill(&WHITE)?;
    draw_svg(&root)?;
    root.present()?;
    Ok(())
}

/// Renders panels side by side (a row).
pub fn render_panels(stem: &Path, panels: &[Panel], panel_size: (u32, u32)) -> PlotResult {
    let size = (panel_size.0 * panels.len() as u32, panel_size.1);
    let n = panels.len();
    render(
        stem,
        size,
        &|root| {
            for (a, p) in root.split_evenly((1, n)).iter().zip(panels) {
                draw_panel(a, p)?;
            }
            Ok(())
        },
        &|root| {
            for (a, p) in root.split_evenly((1, n)).iter().zip(panels) {
                draw_panel(a, p)?;
            }
            Ok(())
        },
    )
}
