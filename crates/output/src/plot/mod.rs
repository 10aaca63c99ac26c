//! Figures with plotters: PNG and SVG from one description, the DejaVu font bundled (no system
//! fonts needed), written atomically.
//!
//! A [`Figure`] is a canvas of [`Cell`]s, each a 2D [`Panel`], a 3D [`Panel3`], a text or a
//! legend shared by several panels ([`Figure::grid`]). Every series has a [`Style`] (colour,
//! line, marker); every axis an [`Axis`] with a [`Unit`] (or an explicit `Unit::None`) and tick
//! labels chosen by the layer so that they never overlap (or given: [`Axis::ticks`]). A panel's
//! legend is placed by the layer where it covers no drawn data point (inside a corner or an
//! edge's middle if one is free, else in a strip beside the plot when that strip stays narrow,
//! else below it, in columns). Lines are drawn first, then error bars, then markers, so markers
//! are never hidden.
//!
//! [`render`] returns a [`Layout`]: what was drawn where, in the picture's own pixel
//! coordinates — series styles, their data and drawn pixels, axis titles, tick labels, legend
//! boxes — and refuses a figure that breaks a rule of [`Layout::problems`] (two series of one
//! style in a panel, a legend over data, overlapping tick labels, a series in no legend).
//! [`Layout::problems`] re-checks a layout read back from JSON (the tests do).
//!
//! Files: this one (the description types), `layout` (what was drawn, the rules), `render`
//! (figures to PNG + SVG), `panel` (2D panels), `ticks` (tick positions that fit), `legend`,
//! `draw` (markers, fonts), `panel3` (3D panels).

use serde::{Deserialize, Serialize};

mod draw;
mod layout;
mod legend;
mod panel;
mod panel3;
mod render;
mod ticks;

pub use draw::init_fonts;
pub use layout::{AxisLayout, Layout, LegendLayout, PanelLayout, SeriesLayout, TickLayout};
pub use legend::legend_box;
pub use panel::draw_panel;
pub use panel3::draw_panel3;
pub use plotters;
pub use render::{render, render_custom, write_layout};

/// An RGB colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    fn plotters(self) -> plotters::style::RGBColor {
        plotters::style::RGBColor(self.0, self.1, self.2)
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

/// One axis: title, unit, scale, range, ticks.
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
    /// Labelled ticks at these values (e.g. the values of a swept parameter, so that each one is
    /// ticked); `None` lets the layer choose round values. Either way the layer keeps only as
    /// many as fit without overlapping (every j-th, the last always kept).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ticks: Option<Vec<f64>>,
}

impl Axis {
    /// A linear axis of `title` in `unit`.
    pub fn new(title: &str, unit: &str) -> Self {
        Self {
            title: title.into(),
            unit: Unit::Of(unit.into()),
            log: false,
            range: None,
            ticks: None,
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

    /// The same with labelled ticks at `values` (see [`Axis::ticks`]).
    pub fn with_ticks(self, values: Vec<f64>) -> Self {
        Self {
            ticks: Some(values),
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
    /// Whether the panel draws its own legend (default); `false` when a legend shared by
    /// several panels lists its series ([`Figure::grid`]; [`Layout::problems`] checks that
    /// every labelled series is in some legend).
    pub legend: bool,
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
            legend: true,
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
    /// A legend of its own (label, style) entries, in columns that fit the cell: the legend of
    /// panels that draw none ([`Panel::legend`] = false), beside them.
    Legend(Vec<(String, Style)>),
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

    /// Panels in rows of `columns` (the last row may be shorter), each `panel_size`, an optional
    /// caption line below. With more than one 2D panel, the panels draw no legend of their own:
    /// one legend beside the grid lists every labelled (label, style) once, in the order of
    /// first appearance — the panels keep their whole width and a style means the same in each.
    pub fn grid(
        charts: Vec<Chart>,
        columns: usize,
        panel_size: (u32, u32),
        caption: Option<&str>,
    ) -> Self {
        const CAPTION: u32 = 34;
        let n = charts.len().max(1);
        let cols = n.min(columns.max(1));
        let rows = n.div_ceil(cols);
        let (cols, rows) = (as_u32(cols), as_u32(rows));
        let shared = charts.iter().filter(|c| matches!(c, Chart::D2(_))).count() > 1;
        let mut entries: Vec<(String, Style)> = Vec::new();
        let mut cells: Vec<Cell> = Vec::new();
        for (i, mut chart) in charts.into_iter().enumerate() {
            if let (true, Chart::D2(p)) = (shared, &mut chart) {
                p.legend = false;
                for s in p.series.iter().filter(|s| !s.label.is_empty()) {
                    if !entries
                        .iter()
                        .any(|(l, st)| *l == s.label && *st == s.style)
                    {
                        entries.push((s.label.clone(), s.style));
                    }
                }
            }
            let i = as_u32(i);
            cells.push(Cell {
                at: ((i % cols) * panel_size.0, (i / cols) * panel_size.1),
                size: panel_size,
                chart,
            });
        }
        let grid = (cols * panel_size.0, rows * panel_size.1);
        let legend_w = if entries.is_empty() {
            0
        } else {
            let (w, _) = legend_box(&entries, grid.1);
            cells.push(Cell {
                at: (grid.0, 0),
                size: (w, grid.1),
                chart: Chart::Legend(entries),
            });
            w
        };
        let width = grid.0 + legend_w;
        let mut height = grid.1;
        if let Some(c) = caption {
            cells.push(Cell {
                at: (0, grid.1),
                size: (width, CAPTION),
                chart: Chart::Text(vec![c.to_string()]),
            });
            height += CAPTION;
        }
        Self {
            size: (width, height),
            cells,
        }
    }
}

/// A count of panels or cells (small) as pixels' integer type.
fn as_u32(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

#[cfg(test)]
mod tests;
