//! Figures with plotters: PNG and SVG from one description, the DejaVu font bundled (no system
//! fonts needed), written atomically.
//!
//! A [`Figure`] is a canvas of [`Cell`]s, each a 2D [`Panel`] or a 3D [`Panel3`]. Every series
//! has a [`Style`] (colour, line, marker); every axis an [`Axis`] with a [`Unit`] (or an
//! explicit `Unit::None`); legends are placed by the layer itself where they cover no drawn data
//! point of their panel (inside a corner if one is free, else in a strip beside the plot). Lines
//! are drawn first, then error bars, then markers, so markers are never hidden.
//!
//! [`render`] returns a [`Layout`]: what was drawn where, in the picture's own pixel
//! coordinates — series styles, their data and drawn pixels, axis titles, legend boxes — and
//! refuses a figure whose panel has two series of the same style or a legend over its data.
//! [`Layout::problems`] re-checks a layout read back from JSON (the tests do).

use crate::{Error, Result, write_atomic};
use plotters::coord::Shift;
use plotters::coord::combinators::{LogCoord, WithKeyPoints};
use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;

pub use plotters;

type DrawResult<T> = std::result::Result<T, String>;

fn err<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

/// Registers the bundled DejaVu font as "sans-serif" (once per process).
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

/// An RGB colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    fn plotters(self) -> RGBColor {
        RGBColor(self.0, self.1, self.2)
    }
}

/// The palette: Tableau 10 (distinct in hue and lightness); [`palette`] indexes it cyclically.
pub const PALETTE: [Rgb; 10] = [
    Rgb(31, 119, 180),
    Rgb(214, 39, 40),
    Rgb(44, 160, 44),
    Rgb(255, 127, 14),
    Rgb(148, 103, 189),
    Rgb(140, 86, 75),
    Rgb(227, 119, 194),
    Rgb(127, 127, 127),
    Rgb(188, 189, 34),
    Rgb(23, 190, 207),
];

/// Colour `i` of [`PALETTE`] (cyclic).
pub fn palette(i: usize) -> Rgb {
    PALETTE[i % PALETTE.len()]
}

/// Light grey, for context drawn behind the data (e.g. a triangulation).
pub const GREY: Rgb = Rgb(190, 190, 190);
/// Black.
pub const BLACK_RGB: Rgb = Rgb(0, 0, 0);

/// How the points of a series are joined.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Line {
    /// Not joined (markers only).
    None,
    /// A solid line.
    Solid,
    /// Dashes.
    Dashed,
    /// Dots.
    Dotted,
}

/// The marker drawn at each point of a series.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Marker {
    /// None.
    None,
    /// A filled disc.
    Disc,
    /// A hollow circle (white inside, so it stays visible over lines).
    Circle,
    /// A filled square.
    Square,
    /// A filled triangle.
    Triangle,
    /// A filled diamond.
    Diamond,
    /// A cross.
    Cross,
}

/// How a series is drawn: the (colour, line, marker) triple that tells it apart.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Style {
    /// Colour.
    pub color: Rgb,
    /// Line kind.
    pub line: Line,
    /// Marker kind.
    pub marker: Marker,
    /// Line width (px).
    pub width: u32,
}

impl Style {
    /// A solid line of palette colour `c`.
    pub fn solid(c: usize) -> Self {
        Self {
            color: palette(c),
            line: Line::Solid,
            marker: Marker::None,
            width: 2,
        }
    }

    /// A dashed line of palette colour `c`.
    pub fn dashed(c: usize) -> Self {
        Self {
            line: Line::Dashed,
            ..Self::solid(c)
        }
    }

    /// A dotted line of palette colour `c`.
    pub fn dotted(c: usize) -> Self {
        Self {
            line: Line::Dotted,
            ..Self::solid(c)
        }
    }

    /// Markers only, palette colour `c`.
    pub fn markers(c: usize, m: Marker) -> Self {
        Self {
            line: Line::None,
            marker: m,
            ..Self::solid(c)
        }
    }

    /// The same with another marker.
    pub fn with_marker(self, m: Marker) -> Self {
        Self { marker: m, ..self }
    }

    /// The same with another colour.
    pub fn with_color(self, c: Rgb) -> Self {
        Self { color: c, ..self }
    }

    /// The same with another line width (px).
    pub fn with_width(self, w: u32) -> Self {
        Self { width: w, ..self }
    }
}

/// The unit of an axis: SI text such as "m", "m/s", "dB", "nats/s/Hz", "m^−2.8", or an explicit
/// statement that the quantity is a pure number.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Unit {
    /// A unit, shown in parentheses after the title.
    Of(String),
    /// Dimensionless (a probability, a ratio): nothing is shown, but it was decided.
    None,
}

/// One axis: title, unit, scale, range.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Axis {
    /// What is plotted ("SIR threshold").
    pub title: String,
    /// Its unit.
    pub unit: Unit,
    /// Logarithmic scale.
    pub log: bool,
    /// Range; `None` fits the data with a margin.
    pub range: Option<(f64, f64)>,
}

impl Axis {
    /// A linear axis of `title` in `unit`.
    pub fn new(title: &str, unit: &str) -> Self {
        Self {
            title: title.into(),
            unit: Unit::Of(unit.into()),
            log: false,
            range: None,
        }
    }

    /// A linear axis of a dimensionless quantity.
    pub fn dimensionless(title: &str) -> Self {
        Self {
            unit: Unit::None,
            ..Self::new(title, "")
        }
    }

    /// The same, logarithmic.
    pub fn log(self) -> Self {
        Self { log: true, ..self }
    }

    /// The same with a fixed range.
    pub fn range(self, lo: f64, hi: f64) -> Self {
        Self {
            range: Some((lo, hi)),
            ..self
        }
    }

    /// The label as drawn: "title (unit)".
    pub fn label(&self) -> String {
        match &self.unit {
            Unit::Of(u) if !u.is_empty() => format!("{} ({u})", self.title),
            _ => self.title.clone(),
        }
    }
}

/// Where a series' numbers are in the figure's CSV files: `file` (relative to the figure's
/// folder), the rows where every `filter` column has the given text, and the `columns` holding
/// x, y (and z). Lets a test check that every plotted series is in the CSVs.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Source {
    /// CSV file name.
    pub file: String,
    /// (column, value) pairs selecting the rows.
    pub filter: Vec<(String, String)>,
    /// Columns of x, y (, z).
    pub columns: Vec<String>,
}

impl Source {
    /// Rows of `file` where each `filter` column equals its value; `columns` hold the coordinates.
    pub fn new(file: &str, filter: &[(&str, &str)], columns: &[&str]) -> Self {
        Self {
            file: file.into(),
            filter: filter
                .iter()
                .map(|(a, b)| ((*a).to_string(), (*b).to_string()))
                .collect(),
            columns: columns.iter().map(|c| (*c).to_string()).collect(),
        }
    }
}

/// One 2D series. Non-finite points break a line (a gap), so one series can hold many segments.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend label (empty: not in the legend).
    pub label: String,
    /// Points (x, y) in the axes' units.
    pub points: Vec<(f64, f64)>,
    /// How it is drawn.
    pub style: Style,
    /// Optional error bars: (low, high) per point.
    pub errors: Option<Vec<(f64, f64)>>,
    /// Where its numbers are in the CSVs.
    pub source: Option<Source>,
}

impl Series {
    /// A series with a label, points and style (no error bars, no source).
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, style: Style) -> Self {
        Self {
            label: label.into(),
            points,
            style,
            errors: None,
            source: None,
        }
    }

    /// The same with error bars (low, high) per point.
    pub fn with_errors(self, errors: Vec<(f64, f64)>) -> Self {
        Self {
            errors: Some(errors),
            ..self
        }
    }

    /// The same with its CSV source.
    pub fn with_source(self, source: Source) -> Self {
        Self {
            source: Some(source),
            ..self
        }
    }
}

/// A text drawn at a data position of a 2D panel.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    /// Position (x, y) in the axes' units.
    pub at: (f64, f64),
    /// The text.
    pub text: String,
    /// Colour.
    pub color: Rgb,
}

/// A 2D panel.
#[derive(Clone, Debug, PartialEq)]
pub struct Panel {
    /// Title (above the plot).
    pub title: String,
    /// x axis.
    pub x: Axis,
    /// y axis.
    pub y: Axis,
    /// The data.
    pub series: Vec<Series>,
    /// Texts at data positions.
    pub labels: Vec<Label>,
}

impl Panel {
    /// A panel with a title and axes, no series yet.
    pub fn new(title: impl Into<String>, x: Axis, y: Axis) -> Self {
        Self {
            title: title.into(),
            x,
            y,
            series: Vec::new(),
            labels: Vec::new(),
        }
    }

    /// The same with `series` added.
    pub fn with(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }
}

/// One 3D series: a polyline or markers (x, y, z) in m.
#[derive(Clone, Debug, PartialEq)]
pub struct Series3 {
    /// Legend label (empty: not in the legend).
    pub label: String,
    /// Points (x, y, z), z up.
    pub points: Vec<[f64; 3]>,
    /// How it is drawn.
    pub style: Style,
    /// Where its numbers are in the CSVs.
    pub source: Option<Source>,
}

/// A 3D panel (z up).
#[derive(Clone, Debug, PartialEq)]
pub struct Panel3 {
    /// Title.
    pub title: String,
    /// x, y, z axes (ranges honoured; log ignored).
    pub axes: [Axis; 3],
    /// The data.
    pub series: Vec<Series3>,
    /// View: yaw and pitch (rad).
    pub view: (f64, f64),
}

/// What a cell shows.
#[derive(Clone, Debug, PartialEq)]
pub enum Chart {
    /// A 2D panel.
    D2(Panel),
    /// A 3D panel.
    D3(Panel3),
    /// A text block (a caption or note), left-aligned lines.
    Text(Vec<String>),
}

/// A chart placed at a pixel rectangle of the canvas.
#[derive(Clone, Debug, PartialEq)]
pub struct Cell {
    /// Left, top (px).
    pub at: (u32, u32),
    /// Width, height (px).
    pub size: (u32, u32),
    /// The chart.
    pub chart: Chart,
}

/// A canvas with cells.
#[derive(Clone, Debug, PartialEq)]
pub struct Figure {
    /// Canvas size (px).
    pub size: (u32, u32),
    /// The cells.
    pub cells: Vec<Cell>,
}

impl Figure {
    /// Panels side by side, each `panel_size`, with an optional caption line below.
    pub fn row(charts: Vec<Chart>, panel_size: (u32, u32), caption: Option<&str>) -> Self {
        let n = charts.len() as u32;
        let cap = if caption.is_some() { 34 } else { 0 };
        let mut cells: Vec<Cell> = charts
            .into_iter()
            .enumerate()
            .map(|(i, chart)| Cell {
                at: (i as u32 * panel_size.0, 0),
                size: panel_size,
                chart,
            })
            .collect();
        if let Some(c) = caption {
            cells.push(Cell {
                at: (0, panel_size.1),
                size: (n * panel_size.0, cap),
                chart: Chart::Text(vec![c.to_string()]),
            });
        }
        Self {
            size: (n * panel_size.0, panel_size.1 + cap),
            cells,
        }
    }
}

/// What an axis shows, as drawn.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AxisLayout {
    /// The label as drawn.
    pub label: String,
    /// Its title part.
    pub title: String,
    /// Its unit.
    pub unit: Unit,
}

/// One series as drawn.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SeriesLayout {
    /// Legend label.
    pub label: String,
    /// Style.
    pub style: Style,
    /// CSV source.
    pub source: Option<Source>,
    /// Its finite data points (2 or 3 coordinates each).
    pub data: Vec<Vec<f64>>,
    /// Pixels drawn (marker centres, samples every few px along lines) inside the plot area.
    pub pixels: Vec<[i32; 2]>,
}

/// One panel as drawn.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PanelLayout {
    /// Title.
    pub title: String,
    /// "2d" or "3d".
    pub kind: String,
    /// The axes.
    pub axes: Vec<AxisLayout>,
    /// Plot area [x0, y0, x1, y1] (px).
    pub plot_area: [i32; 4],
    /// Legend box [x0, y0, x1, y1] (px), if any series is labelled.
    pub legend: Option<[i32; 4]>,
    /// The series.
    pub series: Vec<SeriesLayout>,
}

/// What a figure drew where, in its own pixel coordinates.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Layout {
    /// Canvas size (px).
    pub size: (u32, u32),
    /// Panels in cell order.
    pub panels: Vec<PanelLayout>,
}

/// Pixels of clearance kept between a legend box and any drawn data pixel.
const LEGEND_CLEARANCE: i32 = 5;

impl Layout {
    /// The rules every figure keeps, checked from the layout alone: within each panel every
    /// labelled series has its own (colour, line, marker); every axis has a title and a decided
    /// unit; no legend box comes within [`LEGEND_CLEARANCE`] px of a drawn data pixel of its
    /// panel; every labelled series has data. Empty when all hold.
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        for p in &self.panels {
            let labelled: Vec<&SeriesLayout> =
                p.series.iter().filter(|s| !s.label.is_empty()).collect();
            for (i, a) in labelled.iter().enumerate() {
                for b in &labelled[i + 1..] {
                    if a.style.color == b.style.color
                        && a.style.line == b.style.line
                        && a.style.marker == b.style.marker
                    {
                        out.push(format!(
                            "panel '{}': '{}' and '{}' share colour and style",
                            p.title, a.label, b.label
                        ));
                    }
                }
                if a.data.is_empty() {
                    out.push(format!("panel '{}': '{}' has no data", p.title, a.label));
                }
            }
            for ax in &p.axes {
                if ax.title.trim().is_empty() {
                    out.push(format!("panel '{}': an axis has no title", p.title));
                }
                if matches!(&ax.unit, Unit::Of(u) if u.trim().is_empty()) {
                    out.push(format!(
                        "panel '{}': axis '{}' has an empty unit",
                        p.title, ax.title
                    ));
                }
            }
            if let Some([x0, y0, x1, y1]) = p.legend {
                let c = LEGEND_CLEARANCE;
                for s in &p.series {
                    if let Some(px) = s
                        .pixels
                        .iter()
                        .find(|[x, y]| *x >= x0 - c && *x <= x1 + c && *y >= y0 - c && *y <= y1 + c)
                    {
                        out.push(format!(
                            "panel '{}': the legend covers a point of '{}' at pixel {px:?}",
                            p.title, s.label
                        ));
                    }
                }
            }
        }
        out
    }
}

/// Renders `fig` to `stem.png` and `stem.svg` (atomically) and returns its layout.
///
/// # Errors
/// [`Error::Plot`] if drawing fails or the layout breaks a rule of [`Layout::problems`];
/// [`Error::Io`] naming the path.
pub fn render(fig: &Figure, stem: &Path) -> Result<Layout> {
    init_fonts();
    let plot_err = |message: String| Error::Plot {
        path: stem.to_path_buf(),
        message,
    };
    let (w, h) = fig.size;
    let mut buf = vec![0u8; w as usize * h as usize * 3];
    let layout = {
        let root = BitMapBackend::with_buffer(&mut buf, fig.size).into_drawing_area();
        let l = draw_figure(&root, fig).map_err(plot_err)?;
        root.present().map_err(|e| plot_err(err(e)))?;
        l
    };
    let problems = layout.problems();
    if !problems.is_empty() {
        return Err(plot_err(problems.join("; ")));
    }
    let img = image::RgbImage::from_raw(w, h, buf)
        .ok_or_else(|| plot_err("the bitmap has the wrong size".into()))?;
    let mut png = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut png),
        image::ImageOutputFormat::Png,
    )
    .map_err(|e| plot_err(e.to_string()))?;
    write_atomic(&stem.with_extension("png"), &png)?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, fig.size).into_drawing_area();
        draw_figure(&root, fig).map_err(plot_err)?;
        root.present().map_err(|e| plot_err(err(e)))?;
    }
    write_atomic(&stem.with_extension("svg"), svg.as_bytes())?;
    Ok(layout)
}

/// Renders a hand-drawn figure (a graph, a diagram) to `stem.png` and `stem.svg` atomically:
/// `draw` is called once per backend on a white canvas.
///
/// # Errors
/// [`Error::Plot`] if drawing fails; [`Error::Io`] naming the path.
pub fn render_custom(
    stem: &Path,
    size: (u32, u32),
    draw_png: &dyn Fn(&DrawingArea<BitMapBackend, Shift>) -> DrawResult<()>,
    draw_svg: &dyn Fn(&DrawingArea<SVGBackend, Shift>) -> DrawResult<()>,
) -> Result<()> {
    init_fonts();
    let plot_err = |message: String| Error::Plot {
        path: stem.to_path_buf(),
        message,
    };
    let mut buf = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(err(e)))?;
        draw_png(&root).map_err(plot_err)?;
        root.present().map_err(|e| plot_err(err(e)))?;
    }
    let img = image::RgbImage::from_raw(size.0, size.1, buf)
        .ok_or_else(|| plot_err("the bitmap has the wrong size".into()))?;
    let mut png = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut png),
        image::ImageOutputFormat::Png,
    )
    .map_err(|e| plot_err(e.to_string()))?;
    write_atomic(&stem.with_extension("png"), &png)?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_err(err(e)))?;
        draw_svg(&root).map_err(plot_err)?;
        root.present().map_err(|e| plot_err(err(e)))?;
    }
    write_atomic(&stem.with_extension("svg"), svg.as_bytes())
}

/// Writes a layout as JSON beside the figure (`stem.layout.json`), for checks.
///
/// # Errors
/// As [`crate::write_json`].
pub fn write_layout(stem: &Path, layout: &Layout) -> Result<()> {
    let name = stem
        .file_name()
        .map_or_else(|| "figure".into(), |n| n.to_string_lossy().into_owned());
    crate::write_json(&stem.with_file_name(format!("{name}.layout.json")), layout)
}

fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &Figure,
) -> DrawResult<Layout>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(err)?;
    let mut layout = Layout {
        size: fig.size,
        panels: Vec::new(),
    };
    for cell in &fig.cells {
        let (x, y) = (cell.at.0 as i32, cell.at.1 as i32);
        let area = root.clone().shrink((x, y), cell.size);
        match &cell.chart {
            Chart::D2(p) => layout.panels.push(draw_panel(&area, p)?),
            Chart::D3(p) => layout.panels.push(draw_panel3(&area, p)?),
            Chart::Text(lines) => {
                let font = ("sans-serif", 14).into_font().color(&RGBColor(60, 60, 60));
                for (k, l) in lines.iter().enumerate() {
                    area.draw(&Text::new(l.clone(), (14, 8 + 18 * k as i32), font.clone()))
                        .map_err(err)?;
                }
            }
        }
    }
    Ok(layout)
}

const FONT: u32 = 14;

fn font<'a>() -> TextStyle<'a> {
    ("sans-serif", FONT).into_font().into()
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

/// Legend entries of labelled series.
fn legend_entries<'a>(styles: impl Iterator<Item = (&'a str, Style)>) -> Vec<(String, Style)> {
    styles
        .filter(|(l, _)| !l.is_empty())
        .map(|(l, s)| (l.to_string(), s))
        .collect()
}

/// Size (px) of the legend box for these entries.
fn legend_size<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    entries: &[(String, Style)],
) -> (i32, i32) {
    let tw = entries
        .iter()
        .map(|(l, _)| {
            area.estimate_text_size(l, &font())
                .map_or(8 * l.len() as u32, |s| s.0)
        })
        .max()
        .unwrap_or(0) as i32;
    (tw + 30 + 16, entries.len() as i32 * ROW + 10)
}

const ROW: i32 = FONT as i32 + 6;

/// Candidate legend positions inside `plot` (absolute px), best first: the four corners, then
/// the middles of the edges.
fn candidates(plot: [i32; 4], size: (i32, i32)) -> Vec<[i32; 4]> {
    let [x0, y0, x1, y1] = plot;
    let (w, h) = size;
    let m = 8;
    let (l, r) = (x0 + m, x1 - m - w);
    let (t, b) = (y0 + m, y1 - m - h);
    let (cx, cy) = ((x0 + x1 - w) / 2, (y0 + y1 - h) / 2);
    [
        (r, t),
        (l, t),
        (r, b),
        (l, b),
        (cx, t),
        (cx, b),
        (r, cy),
        (l, cy),
    ]
    .into_iter()
    .filter(|&(x, y)| x >= x0 && y >= y0)
    .map(|(x, y)| [x, y, x + w, y + h])
    .collect()
}

fn clear_of(rect: [i32; 4], pixels: &[[i32; 2]]) -> bool {
    let c = LEGEND_CLEARANCE + 1;
    !pixels.iter().any(|[x, y]| {
        *x >= rect[0] - c && *x <= rect[2] + c && *y >= rect[1] - c && *y <= rect[3] + c
    })
}

/// Draws a legend box at `rect` (absolute px) on `area`.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    rect: [i32; 4],
    entries: &[(String, Style)],
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let (bx, by) = area.get_base_pixel();
    let r = |x: i32, y: i32| (x - bx, y - by);
    area.draw(&Rectangle::new(
        [r(rect[0], rect[1]), r(rect[2], rect[3])],
        WHITE.mix(0.92).filled(),
    ))
    .map_err(err)?;
    area.draw(&Rectangle::new(
        [r(rect[0], rect[1]), r(rect[2], rect[3])],
        RGBColor(120, 120, 120).stroke_width(1),
    ))
    .map_err(err)?;
    for (k, e) in entries.iter().enumerate() {
        draw_legend_entry(area, (rect[0], rect[1] + ROW * k as i32), e)?;
    }
    Ok(())
}

/// Marker radius (px).
const MARKER: i32 = 4;

/// Draws `st`'s marker centred at `c` (coordinates of `area`).
fn draw_marker<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    c: (i32, i32),
    st: &Style,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let col = st.color.plotters();
    let r = MARKER;
    let (x, y) = c;
    match st.marker {
        Marker::None => Ok(()),
        Marker::Disc => area
            .draw(&Circle::new(c, r, col.filled()))
            .map_err(err)
            .and_then(|()| {
                area.draw(&Circle::new(c, r, WHITE.stroke_width(1)))
                    .map_err(err)
            }),
        Marker::Circle => area
            .draw(&Circle::new(c, r, WHITE.filled()))
            .map_err(err)
            .and_then(|()| {
                area.draw(&Circle::new(c, r, col.stroke_width(2)))
                    .map_err(err)
            }),
        Marker::Square => area
            .draw(&Rectangle::new(
                [(x - r, y - r), (x + r, y + r)],
                col.filled(),
            ))
            .map_err(err),
        Marker::Triangle => area
            .draw(&Polygon::new(
                vec![(x, y - r - 1), (x - r - 1, y + r), (x + r + 1, y + r)],
                col.filled(),
            ))
            .map_err(err),
        Marker::Diamond => area
            .draw(&Polygon::new(
                vec![
                    (x, y - r - 1),
                    (x - r - 1, y),
                    (x, y + r + 1),
                    (x + r + 1, y),
                ],
                col.filled(),
            ))
            .map_err(err),
        Marker::Cross => {
            area.draw(&PathElement::new(
                vec![(x - r, y - r), (x + r, y + r)],
                col.stroke_width(2),
            ))
            .map_err(err)?;
            area.draw(&PathElement::new(
                vec![(x - r, y + r), (x + r, y - r)],
                col.stroke_width(2),
            ))
            .map_err(err)
        }
    }
}

/// Pixels along a polyline (absolute px), every ≤ 3 px, consecutive duplicates removed.
fn sample_polyline(px: &[(i32, i32)], out: &mut Vec<[i32; 2]>) {
    for w in px.windows(2) {
        let (a, b) = (w[0], w[1]);
        let d = (b.0 - a.0).abs().max((b.1 - a.1).abs());
        let steps = (d / 3).max(1);
        for k in 0..=steps {
            let t = f64::from(k) / f64::from(steps);
            let p = [
                a.0 + (t * f64::from(b.0 - a.0)).round() as i32,
                a.1 + (t * f64::from(b.1 - a.1)).round() as i32,
            ];
            if out.last() != Some(&p) {
                out.push(p);
            }
        }
    }
    if px.len() == 1 {
        out.push([px[0].0, px[0].1]);
    }
}

fn inside(p: (i32, i32), plot: [i32; 4]) -> bool {
    p.0 >= plot[0] && p.0 <= plot[2] && p.1 >= plot[1] && p.1 <= plot[3]
}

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
    let (lx, ly) = (|| log_axis(x0, x1), || log_axis(y0, y1));
    match (p.x.log, p.y.log) {
        (false, false) => panel_with(area, p, || x0..x1, || y0..y1),
        (true, false) => panel_with(area, p, lx, || y0..y1),
        (false, true) => panel_with(area, p, || x0..x1, ly),
        (true, true) => panel_with(area, p, lx, ly),
    }
}

/// A logarithmic axis over [lo, hi] (lo > 0) whose labelled ticks never crowd: 1, 2, 3, 5 ×
/// 10ⁿ over at most 1.5 decades, 1, 2, 5 × 10ⁿ up to 3, the decades up to 7, every j-th decade
/// beyond (≤ 7 labels); grid lines at 1…9 × 10ⁿ up to 7 decades. (plotters' own log key points
/// label every 1…9 × 10ⁿ on short axes, whose labels overlap near the top of each decade.)
fn log_axis(lo: f64, hi: f64) -> WithKeyPoints<LogCoord<f64>> {
    let decades = (hi / lo).log10();
    let mantissas: &[f64] = if decades <= 1.5 {
        &[1.0, 2.0, 3.0, 5.0]
    } else if decades <= 3.0 {
        &[1.0, 2.0, 5.0]
    } else {
        &[1.0]
    };
    let every = (decades / 7.0).ceil().max(1.0) as i32;
    let (e0, e1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let inside = |v: f64| v >= lo * (1.0 - 1e-12) && v <= hi * (1.0 + 1e-12);
    let mut bold = Vec::new();
    let mut light = Vec::new();
    // e1 − e0 ≤ 2 + log10(f64::MAX / f64::MIN_POSITIVE) ≈ 620: the loops are bounded.
    for e in e0..=e1 {
        let d = 10f64.powi(e);
        if (e - e0) % every == 0 {
            bold.extend(mantissas.iter().map(|m| m * d).filter(|&v| inside(v)));
        }
        if decades <= 7.0 {
            light.extend((1..10).map(|m| f64::from(m) * d).filter(|&v| inside(v)));
        }
    }
    (lo..hi)
        .log_scale()
        .with_key_points(bold)
        .with_light_points(light)
}

fn panel_with<DB, XR, YR>(
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
    xr: impl Fn() -> XR,
    yr: impl Fn() -> YR,
) -> DrawResult<PanelLayout>
where
    DB: DrawingBackend,
    DB::ErrorType: 'static,
    XR: AsRangedCoord<Value = f64>,
    YR: AsRangedCoord<Value = f64>,
    XR::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
    YR::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let titled = area.titled(&p.title, ("sans-serif", 17)).map_err(err)?;
    let entries = legend_entries(p.series.iter().map(|s| (s.label.as_str(), s.style)));
    let lsize = legend_size(area, &entries);
    let ok = |x: f64, y: f64| {
        x.is_finite() && y.is_finite() && (!p.x.log || x > 0.0) && (!p.y.log || y > 0.0)
    };
    // Two attempts: the legend inside the plot where it hides nothing, else in a strip beside it.
    for strip in [false, true] {
        if strip && entries.is_empty() {
            break;
        }
        let chart_area = if strip {
            titled
                .clone()
                .split_horizontally((titled.dim_in_pixel().0 as i32 - lsize.0 - 14).max(50))
                .0
        } else {
            titled.clone()
        };
        let mut ch = ChartBuilder::on(&chart_area)
            .margin(10)
            .x_label_area_size(44)
            .y_label_area_size(66)
            .build_cartesian_2d(xr(), yr())
            .map_err(err)?;
        let (xs, ys) = ch.plotting_area().get_pixel_range();
        let plot = [xs.start, ys.start, xs.end - 1, ys.end - 1];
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
        let legend = if entries.is_empty() {
            None
        } else if strip {
            let x = plot[2] + 12;
            Some([x, plot[1], x + lsize.0, plot[1] + lsize.1])
        } else {
            match candidates(plot, lsize)
                .into_iter()
                .find(|r| clear_of(*r, &all))
            {
                Some(r) => Some(r),
                None => continue,
            }
        };
        ch.configure_mesh()
            .x_desc(p.x.label())
            .y_desc(p.y.label())
            .x_label_formatter(&crate::num::tick)
            .y_label_formatter(&crate::num::tick)
            .label_style(("sans-serif", 13))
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
                        draw_marker(&chart_area, rel(px), &s.style)?;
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
        if let Some(r) = legend {
            draw_legend(&titled, r, &entries)?;
        }
        return Ok(PanelLayout {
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
        });
    }
    Err("no legend position found".into())
}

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
    let lsize = legend_size(area, &entries);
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
    })
}

/// A legend in `cols` columns of width `col_w`.
fn draw_legend_grid<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    rect: [i32; 4],
    entries: &[(String, Style)],
    cols: i32,
    col_w: i32,
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    let (bx, by) = area.get_base_pixel();
    area.draw(&Rectangle::new(
        [(rect[0] - bx, rect[1] - by), (rect[2] - bx, rect[3] - by)],
        RGBColor(120, 120, 120).stroke_width(1),
    ))
    .map_err(err)?;
    for (k, e) in entries.iter().enumerate() {
        let (c, r) = (k as i32 % cols, k as i32 / cols);
        let x = rect[0] + c * col_w;
        let y = rect[1] + r * ROW;
        // One-entry legend boxes without their own frame.
        draw_legend_entry(area, (x, y), e)?;
    }
    Ok(())
}

fn draw_legend_entry<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    at: (i32, i32),
    entry: &(String, Style),
) -> DrawResult<()>
where
    DB::ErrorType: 'static,
{
    // One legend row whose top-left corner is `at` (absolute px): the boxed legend draws its
    // rows with it, the grid legend its cells.
    let (label, st) = entry;
    let (bx, by) = area.get_base_pixel();
    let r = |x: i32, y: i32| (x - bx, y - by);
    let y = at.1 + 5 + ROW / 2;
    let x = at.0 + 8;
    let c = st.color.plotters();
    match st.line {
        Line::None => {}
        Line::Solid => area
            .draw(&PathElement::new(
                vec![r(x, y), r(x + 26, y)],
                c.stroke_width(st.width),
            ))
            .map_err(err)?,
        Line::Dashed => {
            for a in [x, x + 10, x + 20] {
                area.draw(&PathElement::new(
                    vec![r(a, y), r(a + 6, y)],
                    c.stroke_width(st.width),
                ))
                .map_err(err)?;
            }
        }
        Line::Dotted => {
            for a in (x..x + 26).step_by(5) {
                area.draw(&PathElement::new(
                    vec![r(a, y), r(a + 2, y)],
                    c.stroke_width(st.width),
                ))
                .map_err(err)?;
            }
        }
    }
    draw_marker(area, r(x + 13, y), st)?;
    area.draw(&Text::new(
        label.clone(),
        r(x + 34, y - FONT as i32 / 2 - 2),
        font(),
    ))
    .map_err(err)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn panel() -> Panel {
        let xs: Vec<f64> = (0..20).map(f64::from).collect();
        Panel::new(
            "test",
            Axis::new("time", "s"),
            Axis::dimensionless("probability").range(0.0, 1.0),
        )
        .with(Series::new(
            "rising",
            xs.iter().map(|&x| (x, x / 20.0)).collect(),
            Style::solid(0),
        ))
        .with(
            Series::new(
                "falling",
                xs.iter().map(|&x| (x, 1.0 - x / 20.0)).collect(),
                Style::markers(1, Marker::Disc),
            )
            .with_errors(
                xs.iter()
                    .map(|&x| (0.95 - x / 20.0, 1.0 - x / 20.0 + 0.05))
                    .collect(),
            ),
        )
    }

    #[test]
    fn legends_avoid_the_data_and_layouts_check() {
        let dir = std::env::temp_dir().join(format!("uavcomp-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let fig = Figure::row(vec![Chart::D2(panel())], (500, 400), Some("a caption"));
        let l = render(&fig, &dir.join("t")).unwrap();
        assert!(l.problems().is_empty(), "{:?}", l.problems());
        let p = &l.panels[0];
        let [x0, y0, x1, y1] = p.legend.unwrap();
        assert!(x1 > x0 && y1 > y0);
        assert!(p.series.iter().all(|s| !s.pixels.is_empty()));
        assert!(std::fs::metadata(dir.join("t.png")).unwrap().len() > 1000);
        assert!(
            std::fs::read_to_string(dir.join("t.svg"))
                .unwrap()
                .contains("<svg")
        );
        // Same style twice: refused with the series named.
        let mut bad = panel();
        bad.series[1].style = bad.series[0].style;
        let e = render(
            &Figure::row(vec![Chart::D2(bad)], (500, 400), None),
            &dir.join("bad"),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("'rising' and 'falling'"), "{e}");
        // A doctored layout with the legend over a point is reported.
        let mut l2 = l.clone();
        let px = l2.panels[0].series[0].pixels[3];
        l2.panels[0].legend = Some([px[0] - 2, px[1] - 2, px[0] + 2, px[1] + 2]);
        assert!(l2.problems().iter().any(|m| m.contains("covers")));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn a_full_panel_moves_the_legend_beside_it() {
        // Points everywhere: no corner is free.
        let mut pts = Vec::new();
        for i in 0..40 {
            for j in 0..40 {
                pts.push((f64::from(i), f64::from(j)));
            }
        }
        let p = Panel::new("full", Axis::new("x", "m"), Axis::new("y", "m")).with(Series::new(
            "grid",
            pts,
            Style::markers(2, Marker::Square),
        ));
        let mut buf = vec![0u8; 500 * 400 * 3];
        init_fonts();
        let root = BitMapBackend::with_buffer(&mut buf, (500, 400)).into_drawing_area();
        let l = draw_panel(&root, &p).unwrap();
        let leg = l.legend.unwrap();
        assert!(leg[0] > l.plot_area[2], "{leg:?} {:?}", l.plot_area);
        assert!(
            Layout {
                size: (500, 400),
                panels: vec![l]
            }
            .problems()
            .is_empty()
        );
    }
}
