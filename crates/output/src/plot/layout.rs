//! What a figure drew where (its own pixel coordinates), and the rules every figure keeps,
//! checked from that record alone.

use super::{Source, Style, Unit};
use serde::{Deserialize, Serialize};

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

/// One tick label as drawn: its axis (`"x"` or `"y"`), its text and its box [x0, y0, x1, y1]
/// (px), from the font's metrics at the position plotters draws it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct TickLayout {
    /// `"x"` or `"y"`.
    pub axis: String,
    /// The label.
    pub text: String,
    /// Its box (px).
    pub rect: [i32; 4],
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
    /// Legend box [x0, y0, x1, y1] (px), if the panel draws its own legend.
    pub legend: Option<[i32; 4]>,
    /// The series.
    pub series: Vec<SeriesLayout>,
    /// The labelled ticks of a 2D panel (empty for 3D panels, whose ticks plotters places).
    #[serde(default)]
    pub ticks: Vec<TickLayout>,
}

/// A legend drawn in a cell of its own (beside the panels whose series it lists).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LegendLayout {
    /// Its box [x0, y0, x1, y1] (px).
    pub rect: [i32; 4],
    /// Its entries: (label, style).
    pub entries: Vec<(String, Style)>,
}

/// What a figure drew where, in its own pixel coordinates.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Layout {
    /// Canvas size (px).
    pub size: (u32, u32),
    /// Panels in cell order.
    pub panels: Vec<PanelLayout>,
    /// Legends of their own cell, in cell order.
    #[serde(default)]
    pub legends: Vec<LegendLayout>,
}

/// Pixels of clearance kept between a legend box and any drawn data pixel.
pub(super) const LEGEND_CLEARANCE: i32 = 5;

/// Whether two boxes [x0, y0, x1, y1] share a pixel.
fn overlap(a: [i32; 4], b: [i32; 4]) -> bool {
    a[0] <= b[2] && b[0] <= a[2] && a[1] <= b[3] && b[1] <= a[3]
}

impl Layout {
    /// The rules every figure keeps, checked from the layout alone: within each panel every
    /// labelled series has its own (colour, line, marker); every axis has a title and a decided
    /// unit; no legend box comes within [`LEGEND_CLEARANCE`] px of a drawn data pixel of its
    /// panel, and no legend cell overlaps a plot area; every labelled series has data and is
    /// listed in a legend (its panel's, or a legend cell's); no two tick labels of the figure
    /// overlap. Empty when all hold.
    pub fn problems(&self) -> Vec<String> {
        let mut out = Vec::new();
        for p in &self.panels {
            self.series_problems(p, &mut out);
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
            for l in &self.legends {
                if overlap(l.rect, p.plot_area) {
                    out.push(format!(
                        "a legend cell at {:?} overlaps the plot of panel '{}'",
                        l.rect, p.title
                    ));
                }
            }
        }
        let ticks: Vec<(&str, &TickLayout)> = self
            .panels
            .iter()
            .flat_map(|p| p.ticks.iter().map(move |t| (p.title.as_str(), t)))
            .collect();
        for (i, (pa, a)) in ticks.iter().enumerate() {
            for (pb, b) in &ticks[i + 1..] {
                if overlap(a.rect, b.rect) {
                    out.push(format!(
                        "tick labels '{}' ({} axis of '{pa}') and '{}' ({} axis of '{pb}') overlap",
                        a.text, a.axis, b.text, b.axis
                    ));
                }
            }
        }
        out
    }

    /// Styles distinct within the panel, data present, and each labelled series in a legend.
    fn series_problems(&self, p: &PanelLayout, out: &mut Vec<String>) {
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
            let listed = p.legend.is_some()
                || self.legends.iter().any(|l| {
                    l.entries
                        .iter()
                        .any(|(t, s)| *t == a.label && *s == a.style)
                });
            if !listed {
                out.push(format!(
                    "panel '{}': '{}' is in no legend",
                    p.title, a.label
                ));
            }
        }
    }
}
