//! `uavcomp plot`: curves of a study's output (coverage at a threshold, or the ergodic rate;
//! every analysis variant as lines, the simulation as markers with 95 % CI bars) against any
//! swept axis, one panel per value of a facet axis, one curve per value of a curve axis, every
//! other axis held at one value. Read from a merged study folder's tidy CSV (`coverage.csv`,
//! `rate.csv`) and its `meta.json` (the study, hence each point's axis values); drawn through
//! the project's plot layer (`output::plot::render`, PNG + SVG, with its layout checks).

use crate::study::{Study, StudyFile};
use crate::{Error, Result};
use output::plot::{self, Axis, Chart, Figure, Marker, Panel, Series, Style};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Most curves of one panel: the palette's 10 colours (each curve has its own colour; the
/// analysis variants and the simulation differ by line and marker).
pub const MAX_CURVES: usize = 10;
/// Most panels of one figure.
pub const MAX_FACETS: usize = 12;
/// Panels per row of a figure.
const COLUMNS: usize = 3;
/// The size of one panel (px).
const PANEL: (u32, u32) = (620, 440);
/// The pseudo-axis of coverage thresholds (column `threshold_db`).
pub const THRESHOLD: &str = "threshold";
/// The pseudo-axis of a density's quantity (column `quantity`: signal, interference, sir).
pub const QUANTITY: &str = "quantity";
/// The abscissa of a density plot: each bin's geometric centre (column `x`).
pub const BIN_CENTRE: &str = "x";

/// Which output is plotted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Output {
    /// Coverage probability P(SIR > θ) (`coverage.csv`).
    Coverage,
    /// Ergodic rate in nats/s/Hz (`rate.csv`).
    Rate,
    /// Densities of S, I and the SIR (`density.csv`), drawn as x·f(x) over the bin centres x
    /// on a logarithmic axis (the density of ln x), a panel per quantity unless faceted
    /// otherwise.
    Density,
}

impl std::str::FromStr for Output {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "coverage" => Ok(Self::Coverage),
            "rate" => Ok(Self::Rate),
            "density" => Ok(Self::Density),
            other => Err(Error::invalid(
                "output (--y)",
                other,
                "one of: coverage, rate, density",
            )),
        }
    }
}

impl Output {
    fn name(self) -> &'static str {
        match self {
            Self::Coverage => "coverage",
            Self::Rate => "rate",
            Self::Density => "density",
        }
    }
}

/// What to plot.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PlotSpec {
    /// The output.
    pub y: Output,
    /// The x axis (a numeric swept axis, or `threshold` for coverage); default: `threshold`
    /// for coverage, the first numeric swept axis for the rate.
    pub x: Option<String>,
    /// One panel per value of this axis.
    pub facet: Option<String>,
    /// One curve per value of this axis.
    pub curves: Option<String>,
    /// Values of the other axes (`NAME=VALUE`); an axis not named is held at its first value.
    pub at: Vec<(String, String)>,
    /// Draw the analysis variants.
    pub analysis: bool,
    /// Draw the simulation.
    pub simulation: bool,
}

impl PlotSpec {
    /// `y` against its default x axis, nothing faceted, both analysis and simulation.
    pub fn new(y: Output) -> Self {
        Self {
            y,
            x: None,
            facet: None,
            curves: None,
            at: Vec::new(),
            analysis: true,
            simulation: true,
        }
    }
}

/// One dimension of the results: a swept axis or the threshold pseudo-axis.
struct Dim {
    name: String,
    /// Value labels as written in the study (strings unquoted).
    labels: Vec<String>,
    /// The values as numbers, if all are numbers.
    numbers: Option<Vec<f64>>,
    /// Log-spaced range axis.
    log: bool,
}

/// `name = value` with the axis' unit ("height = 20 m", "k = 2"), for titles, legends and
/// captions.
fn name_value(name: &str, value: &str) -> String {
    match axis_for(name, "SIR").unit {
        output::plot::Unit::Of(u) if !u.is_empty() => format!("{name} = {value} {u}"),
        _ => format!("{name} = {value}"),
    }
}

/// A value as shown in titles, legends and captions: strings unquoted, floats as a person
/// writes them (9 significant digits, so a log range's 7.999999999999998 reads 8).
fn label(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Float(x) => output::num::human(*x, 9),
        other => other.to_string(),
    }
}

fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        #[allow(clippy::cast_precision_loss)] // axis integers (k, drops) are far below 2^53
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// The ratio a study's coverage is of: `SIR`, `SINR` (every point's channel has a link
/// budget), or `SIR/SINR` (some have).
fn ratio(study: &Study) -> &'static str {
    let noisy = study
        .points()
        .iter()
        .filter(|p| p.scenario.network().channel().noise().is_some())
        .count();
    match noisy {
        0 => "SIR",
        n if n == study.points().len() => "SINR",
        _ => "SIR/SINR",
    }
}

/// The title and unit of an axis by its study name (`ratio`: what the thresholds are of).
fn axis_for(name: &str, ratio: &str) -> Axis {
    match name {
        "alpha" => Axis::dimensionless("path-loss exponent α"),
        "lambda" => Axis::new("UAV density λ", "/km²"),
        "m" => Axis::dimensionless("Nakagami m"),
        "omega" => Axis::dimensionless("Nakagami spread Ω"),
        "hmin" => Axis::new("lowest UAV height Hmin", "m"),
        "hmax" => Axis::new("highest UAV height Hmax", "m"),
        "height" => Axis::new("UAV height H", "m"),
        "radius" => Axis::new("disk radius R", "m"),
        "k" => Axis::dimensionless("cooperating UAVs k"),
        "drops" => Axis::dimensionless("drops"),
        "seed" => Axis::dimensionless("seed"),
        THRESHOLD => Axis::new(&format!("{ratio} threshold θ"), "dB"),
        other => Axis::dimensionless(other),
    }
}

/// One CSV row: its point, its value on the pseudo-axis (the threshold of a coverage row, the
/// quantity of a density row) and named cells.
struct Row {
    point: usize,
    threshold: Option<String>,
    cells: BTreeMap<String, String>,
}

fn read_rows(path: &Path) -> Result<Vec<Row>> {
    let parse = |message: String| Error::Parse {
        path: path.into(),
        message,
    };
    let mut r = csv::Reader::from_path(path).map_err(|e| match e.into_kind() {
        csv::ErrorKind::Io(io) => Error::io(path, io),
        other => parse(format!("{other:?}")),
    })?;
    let head: Vec<String> = r
        .headers()
        .map_err(|e| parse(e.to_string()))?
        .iter()
        .map(str::to_string)
        .collect();
    let mut rows = Vec::new();
    for rec in r.records() {
        let rec = rec.map_err(|e| parse(e.to_string()))?;
        let cells: BTreeMap<String, String> = head
            .iter()
            .cloned()
            .zip(rec.iter().map(str::to_string))
            .collect();
        let point = cells
            .get("point")
            .and_then(|p| p.parse().ok())
            .ok_or_else(|| parse("a row without a valid `point` cell".into()))?;
        rows.push(Row {
            point,
            threshold: cells
                .get("threshold_db")
                .or_else(|| cells.get(QUANTITY))
                .cloned(),
            cells,
        });
    }
    Ok(rows)
}

/// Reads a merged study folder's study (from `meta.json`).
///
/// # Errors
/// [`Error::Input`] for a folder without `meta.json` (telling to run `uavcomp merge DIR` when
/// it holds parts: a sharded study not merged yet); a malformed `meta.json`; a study that no
/// longer validates.
pub fn read_study(dir: &Path) -> Result<Study> {
    let meta = dir.join("meta.json");
    let text = std::fs::read_to_string(&meta).map_err(|e| {
        let parts = crate::study::part_files(&dir.join(crate::study::PARTS_DIR)).unwrap_or_default();
        if e.kind() == std::io::ErrorKind::NotFound && !parts.is_empty() {
            Error::Parts(format!(
                "{} has no merged results yet ({} part files in {}, no meta.json): run `uavcomp merge {}` first",
                dir.display(),
                parts.len(),
                dir.join(crate::study::PARTS_DIR).display(),
                dir.display()
            ))
        } else {
            Error::input(&meta, e)
        }
    })?;
    let parse = |message: String| Error::Parse {
        path: meta.clone(),
        message,
    };
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| parse(e.to_string()))?;
    let file: StudyFile = serde_json::from_value(
        v.get("study")
            .cloned()
            .ok_or_else(|| parse("no `study` (not a study folder?)".into()))?,
    )
    .map_err(|e| parse(e.to_string()))?;
    Study::new(file, &meta)
}

fn dims(study: &Study, rows: &[Row], y: Output) -> Vec<Dim> {
    let mut out: Vec<Dim> = study
        .axis_values()
        .iter()
        .zip(&study.file().axes)
        .map(|((name, vals), a)| Dim {
            name: (*name).to_string(),
            labels: vals.iter().map(label).collect(),
            numbers: vals.iter().map(number).collect(),
            log: a.range.as_ref().is_some_and(|r| r.log),
        })
        .collect();
    if y == Output::Density {
        out.push(Dim {
            name: QUANTITY.into(),
            labels: crate::study::DENSITY_QUANTITIES
                .iter()
                .map(|q| q.0.to_string())
                .collect(),
            numbers: None,
            log: false,
        });
    }
    if y == Output::Coverage {
        // Thresholds as numbers, distinct, in increasing order (a swept `thresholds_db` axis
        // gives different points different lists: the union is the dimension).
        let mut th: Vec<(f64, String)> = rows
            .iter()
            .filter_map(|r| r.threshold.as_ref())
            .filter_map(|t| t.parse::<f64>().ok().map(|x| (x, t.clone())))
            .collect();
        th.sort_by(|a, b| a.0.total_cmp(&b.0));
        th.dedup_by(|a, b| a.1 == b.1);
        out.push(Dim {
            name: THRESHOLD.into(),
            labels: th.iter().map(|t| t.1.clone()).collect(),
            numbers: Some(th.iter().map(|t| t.0).collect()),
            log: false,
        });
    }
    out
}

fn names(dims: &[Dim], numeric_only: bool) -> String {
    let v: Vec<&str> = dims
        .iter()
        .filter(|d| !numeric_only || d.numbers.is_some())
        .map(|d| d.name.as_str())
        .collect();
    if v.is_empty() {
        "(none: the study sweeps no numeric axis)".into()
    } else {
        v.join(", ")
    }
}

fn find(dims: &[Dim], flag: &str, name: &str) -> Result<usize> {
    dims.iter().position(|d| d.name == name).ok_or_else(|| {
        Error::invalid(
            format!("axis ({flag})"),
            format!("'{name}'"),
            format!("one of the study's axes: {}", names(dims, false)),
        )
    })
}

/// A row's coordinate on each dimension.
fn coords(study: &Study, dims: &[Dim], r: &Row) -> Option<Vec<usize>> {
    let mut c = study.coordinates(r.point);
    if dims.len() > c.len() {
        let t = r.threshold.as_ref()?;
        c.push(dims.last()?.labels.iter().position(|l| l == t)?);
    }
    Some(c)
}

/// The value columns of `y`: (legend name, value column, CI column), analysis first.
fn columns(study: &Study, spec: &PlotSpec) -> Vec<(String, String, Option<String>)> {
    let mut out = Vec::new();
    if spec.analysis {
        for n in study.analysis_names() {
            let col = match spec.y {
                Output::Coverage => format!("analysis_{n}_coverage"),
                Output::Rate => format!("analysis_{n}_rate_nats"),
                Output::Density => format!("analysis_{n}_density"),
            };
            out.push((format!("analysis {n}"), col, None));
        }
    }
    if spec.simulation && study.file().outputs.simulation {
        let (c, ci) = match spec.y {
            Output::Coverage => ("sim_coverage", "sim_coverage_ci95"),
            Output::Rate => ("sim_rate_nats", "sim_rate_ci95_nats"),
            Output::Density => ("sim_density", "sim_density_ci95"),
        };
        out.push(("simulation (95 % CI)".into(), c.into(), Some(ci.into())));
    }
    out
}

/// The style of value column `j` in colour `c`: analysis lines solid, dashed, dotted (then with
/// markers), the simulation hollow circles.
fn style(c: usize, j: usize, is_sim: bool) -> Style {
    const MARKERS: [Marker; 5] = [
        Marker::Square,
        Marker::Triangle,
        Marker::Diamond,
        Marker::Cross,
        Marker::Disc,
    ];
    if is_sim {
        return Style::markers(c, Marker::Circle);
    }
    let line = match j % 3 {
        0 => Style::solid(c),
        1 => Style::dashed(c),
        _ => Style::dotted(c),
    };
    if j < 3 {
        line
    } else {
        line.with_marker(MARKERS[(j / 3 - 1) % MARKERS.len()])
    }
}

/// One point to draw: x, y and the 95 % CI half-width (simulation only).
type Drawn = (f64, f64, Option<f64>);

/// Builds the figure of `spec` for the study folder `dir`.
///
/// # Errors
/// [`Error::Invalid`] for an unknown or non-numeric axis, an unknown `--at` value, too many
/// curves or panels, nothing to draw; unreadable files.
pub fn figure(dir: &Path, spec: &PlotSpec) -> Result<Figure> {
    let study = read_study(dir)?;
    if spec.y == Output::Rate && !study.file().outputs.rate {
        return Err(Error::invalid(
            "output (--y)",
            "rate",
            "coverage: this study has `outputs.rate = false` (no rate.csv)",
        ));
    }
    if spec.y == Output::Density && study.file().outputs.density.is_none() {
        return Err(Error::invalid(
            "output (--y)",
            "density",
            "coverage or rate: this study has no `[outputs.density]` (no density.csv)",
        ));
    }
    let rows = read_rows(&dir.join(format!("{}.csv", spec.y.name())))?;
    let dims = dims(&study, &rows, spec.y);
    let density = spec.y == Output::Density;
    if density && spec.x.as_deref().is_some_and(|x| x != BIN_CENTRE) {
        return Err(Error::invalid(
            "axis (--x)",
            format!("'{}'", spec.x.as_deref().unwrap_or_default()),
            format!("'{BIN_CENTRE}' (a density is drawn against its bin centres) or unset"),
        ));
    }
    // A density is faceted by its quantity unless told otherwise (or held at one by --at).
    let mut spec = spec.clone();
    if density && spec.facet.is_none() && !spec.at.iter().any(|(n, _)| n == QUANTITY) {
        spec.facet = Some(QUANTITY.into());
    }
    let spec = &spec;
    let x_name = match (&spec.x, spec.y) {
        (_, Output::Density) => BIN_CENTRE.into(),
        (Some(x), _) => x.clone(),
        (None, Output::Coverage) => THRESHOLD.into(),
        (None, Output::Rate) => dims
            .iter()
            .find(|d| d.numbers.is_some())
            .map(|d| d.name.clone())
            .ok_or_else(|| {
                Error::invalid(
                    "axis (--x)",
                    "(default)",
                    "a numeric swept axis: this study sweeps none, so the rate has nothing to be plotted against",
                )
            })?,
    };
    // The x dimension (none for a density: its x is each row's bin centre).
    let (xi, xs) = if density {
        (None, Vec::new())
    } else {
        let xi = find(&dims, "--x", &x_name)?;
        let xs = dims[xi].numbers.clone().ok_or_else(|| {
            Error::invalid(
                "axis (--x)",
                format!("'{x_name}' (its values are not numbers)"),
                format!("a numeric axis: {}", names(&dims, true)),
            )
        })?;
        (Some(xi), xs)
    };
    let fi = spec
        .facet
        .as_ref()
        .map(|f| find(&dims, "--facet", f))
        .transpose()?;
    let ci = spec
        .curves
        .as_ref()
        .map(|c| find(&dims, "--curves", c))
        .transpose()?;
    let roles = [xi, fi, ci];
    for (a, b) in [(0, 1), (0, 2), (1, 2)] {
        if let (Some(p), Some(q)) = (roles[a], roles[b])
            && p == q
        {
            return Err(Error::invalid(
                "axes (--x, --facet, --curves)",
                format!("'{}' twice", dims[p].name),
                "three different axes",
            ));
        }
    }
    // Every other dimension is held at one value: `--at`, else its first.
    let mut fixed: Vec<Option<usize>> = vec![Some(0); dims.len()];
    for i in roles.into_iter().flatten() {
        fixed[i] = None;
    }
    for (name, value) in &spec.at {
        let i = find(&dims, "--at", name)?;
        if fixed[i].is_none() {
            return Err(Error::invalid(
                "--at",
                format!("{name}={value}"),
                format!("an axis that is not --x, --facet or --curves ({name} is)"),
            ));
        }
        let d = &dims[i];
        let want: Option<f64> = value.parse().ok();
        // The text as shown, or the number within 1e-9 relative (a range's interior values
        // are not the decimals a person types).
        let pos = d.labels.iter().enumerate().position(|(k, l)| {
            l == value
                || matches!((want, &d.numbers), (Some(w), Some(ns))
                    if (ns[k] - w).abs() <= 1e-9 * w.abs().max(ns[k].abs()))
        });
        fixed[i] = Some(pos.ok_or_else(|| {
            Error::invalid(
                format!("--at {name}"),
                format!("'{value}'"),
                format!("one of its values: {}", d.labels.join(", ")),
            )
        })?);
    }
    let n_facets = fi.map_or(1, |f| dims[f].labels.len());
    let n_curves = ci.map_or(1, |c| dims[c].labels.len());
    if n_facets > MAX_FACETS {
        return Err(Error::invalid(
            "--facet",
            format!("{} ({n_facets} values)", dims[fi.unwrap_or(0)].name),
            format!("an axis of at most {MAX_FACETS} values"),
        ));
    }
    if n_curves > MAX_CURVES {
        return Err(Error::invalid(
            "--curves",
            format!("{} ({n_curves} values)", dims[ci.unwrap_or(0)].name),
            format!("an axis of at most {MAX_CURVES} values (one colour each)"),
        ));
    }
    let cols = columns(&study, spec);
    if cols.is_empty() {
        return Err(Error::invalid(
            "--analysis/--simulation",
            "nothing selected",
            "the analysis, the simulation or both (and the study must have computed it)",
        ));
    }
    // (facet, curve, column) → points (x, y, ci).
    let mut data: BTreeMap<(usize, usize, usize), Vec<Drawn>> = BTreeMap::new();
    for r in &rows {
        let Some(c) = coords(&study, &dims, r) else {
            continue;
        };
        if fixed
            .iter()
            .zip(&c)
            .any(|(f, v)| f.is_some_and(|f| f != *v))
        {
            continue;
        }
        let (f, g) = (fi.map_or(0, |i| c[i]), ci.map_or(0, |i| c[i]));
        for (j, (_, col, ci_col)) in cols.iter().enumerate() {
            // Empty cells (no analysis for this scheme, the rate not defined) are gaps.
            let Some(y) = r.cells.get(col).and_then(|v| v.parse::<f64>().ok()) else {
                continue;
            };
            let e = ci_col
                .as_ref()
                .and_then(|k| r.cells.get(k))
                .and_then(|v| v.parse::<f64>().ok());
            let point = match xi {
                Some(xi) => (xs[c[xi]], y, e),
                None => {
                    // x · f(x) against the bin centre x (> 0, written by the merge).
                    let Some(x) = r.cells.get(BIN_CENTRE).and_then(|v| v.parse::<f64>().ok())
                    else {
                        continue;
                    };
                    (x, x * y, e.map(|e| x * e))
                }
            };
            data.entry((f, g, j)).or_default().push(point);
        }
    }
    let fixed_text: Vec<String> = fixed
        .iter()
        .enumerate()
        .filter(|(i, f)| f.is_some() && dims[*i].labels.len() > 1)
        .map(|(i, f)| name_value(&dims[i].name, &dims[i].labels[f.unwrap_or(0)]))
        .collect();
    let ratio = ratio(&study);
    // Every value of the x axis ticked (the layer keeps as many as fit, the last always).
    let mut x_axis = axis_for(&x_name, ratio).with_ticks(xs.clone());
    if let Some(xi) = xi
        && dims[xi].log
        && xs.iter().all(|&x| x > 0.0)
    {
        x_axis = x_axis.log();
    }
    let y_axis = match spec.y {
        Output::Coverage => {
            Axis::dimensionless(&format!("coverage probability P({ratio} > θ)")).range(0.0, 1.02)
        }
        Output::Rate => Axis::new("ergodic rate", "nats/s/Hz"),
        Output::Density => Axis::dimensionless("x · f(x) (density of ln x)"),
    };
    // A density's x axis names its quantity (and unit) when the panel or the held value says
    // which; otherwise a generic bin-centre axis.
    let quantity_of = |f: usize| -> Option<usize> {
        let qi = dims.iter().position(|d| d.name == QUANTITY)?;
        if fi == Some(qi) { Some(f) } else { fixed[qi] }
    };
    let density_axis = |q: Option<usize>| {
        match q {
            Some(0) => Axis::new("signal power S (normalised)", "W"),
            Some(1) => Axis::new("interference power I (normalised)", "W"),
            Some(_) => Axis::dimensionless("SIR (linear)"),
            None => Axis::dimensionless("bin centre x (S, I in W; SIR linear)"),
        }
        .log()
    };
    let mut charts = Vec::new();
    let mut drawn = 0usize;
    for f in 0..n_facets {
        let title = match fi {
            Some(i) => name_value(&dims[i].name, &dims[i].labels[f]),
            None => spec.y.name().to_string(),
        };
        let xa = if density {
            density_axis(quantity_of(f))
        } else {
            x_axis.clone()
        };
        let mut panel = Panel::new(title, xa, y_axis.clone());
        for g in 0..n_curves {
            for (j, (legend, _, _)) in cols.iter().enumerate() {
                let Some(mut pts) = data.remove(&(f, g, j)) else {
                    continue;
                };
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                let name = match ci {
                    Some(i) => format!(
                        "{}, {legend}",
                        name_value(&dims[i].name, &dims[i].labels[g])
                    ),
                    None => legend.clone(),
                };
                let is_sim = cols[j].2.is_some();
                let mut s = Series::new(
                    name,
                    pts.iter().map(|p| (p.0, p.1)).collect(),
                    style(g, j, is_sim),
                );
                if is_sim {
                    s = s.with_errors(
                        pts.iter()
                            .map(|p| p.2.map_or((p.1, p.1), |e| (p.1 - e, p.1 + e)))
                            .collect(),
                    );
                }
                panel = panel.with(s);
                drawn += 1;
            }
        }
        charts.push(Chart::D2(panel));
    }
    if drawn == 0 {
        return Err(Error::invalid(
            "plot",
            format!("{} against {x_name}", spec.y.name()),
            "a selection with numbers: every cell selected is empty (no analysis for this scheme, or the rate not defined)",
        ));
    }
    let caption = if fixed_text.is_empty() {
        None
    } else {
        Some(format!("held at: {}", fixed_text.join(", ")))
    };
    Ok(Figure::grid(charts, COLUMNS, PANEL, caption.as_deref()))
}

/// The default file stem of `spec` in `dir`:
/// `plot-<y>-<x>[-by-<facet>][-per-<curves>][-at-<axis>-<value>…]`, `<x>` the axis drawn
/// (`threshold` for coverage, `x` for a density, the first numeric axis for the rate when no
/// `--x` is given), so that plots of different selections never share a file.
pub fn default_stem(dir: &Path, spec: &PlotSpec) -> PathBuf {
    let x = match (&spec.x, spec.y) {
        (_, Output::Density) => BIN_CENTRE.to_string(),
        (Some(x), _) => x.clone(),
        (None, Output::Coverage) => THRESHOLD.to_string(),
        (None, Output::Rate) => read_study(dir)
            .ok()
            .and_then(|st| {
                st.axis_values()
                    .iter()
                    .find(|(_, v)| v.iter().all(|x| number(x).is_some()))
                    .map(|(n, _)| (*n).to_string())
            })
            .unwrap_or_else(|| "default".into()),
    };
    let mut s = format!("plot-{}-{x}", spec.y.name());
    if let Some(f) = &spec.facet {
        let _ = write!(s, "-by-{f}");
    }
    if let Some(c) = &spec.curves {
        let _ = write!(s, "-per-{c}");
    }
    for (a, v) in &spec.at {
        let _ = write!(s, "-at-{}-{}", file_word(a), file_word(v));
    }
    dir.join(s)
}

/// `w` with every character that is not a letter, a digit, `.`, `-` or `_` as `_` (a file
/// name's word).
fn file_word(w: &str) -> String {
    w.chars()
        .map(|c| {
            if c.is_alphanumeric() || "._-".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Draws `spec` from the study folder `dir` to `stem.png` and `stem.svg`.
///
/// # Errors
/// As [`figure`]; the plot layer's drawing, layout-rule and I/O errors.
pub fn plot(dir: &Path, spec: &PlotSpec, stem: &Path) -> Result<()> {
    let fig = figure(dir, spec)?;
    render(&fig, stem)
}

fn render(fig: &Figure, stem: &Path) -> Result<()> {
    plot::render(fig, stem).map(|_| ()).map_err(|e| match e {
        output::Error::Io { path, source, .. } => Error::io(&path, source),
        other => Error::Parts(format!("plot: {other}")),
    })
}

/// The default plots of a merged study in `dir`: `coverage.png|svg` (coverage against the
/// threshold, a panel per value of the first swept axis, a curve per value of the second),
/// if the rate is wanted and an axis is numeric, `rate.png|svg` (the rate against the first
/// numeric axis, faceted and coloured by the next two), and with `[outputs.density]`
/// `density.png|svg` (x·f(x), a panel per quantity, a curve per value of the first axis). Axes with too many values for a facet
/// or a curve set are held at their first value (the caption says so).
///
/// # Errors
/// As [`plot`].
pub fn default_plots(dir: &Path, study: &Study) -> Result<Vec<PathBuf>> {
    let axes: Vec<(&str, usize, bool)> = study
        .axis_values()
        .iter()
        .map(|(n, v)| (*n, v.len(), v.iter().all(|x| number(x).is_some())))
        .filter(|(_, len, _)| *len > 1)
        .collect();
    let pick = |skip: &[&str], max: usize| {
        axes.iter()
            .find(|(n, len, _)| *len <= max && !skip.contains(n))
            .map(|(n, _, _)| (*n).to_string())
    };
    let mut out = Vec::new();
    let mut cov = PlotSpec::new(Output::Coverage);
    cov.facet = pick(&[], MAX_FACETS);
    let skip: Vec<&str> = cov.facet.iter().map(String::as_str).collect();
    cov.curves = pick(&skip, MAX_CURVES);
    let stem = dir.join("coverage");
    plot(dir, &cov, &stem)?;
    out.push(stem);
    if study.file().outputs.rate
        && let Some((x, _, _)) = axes.iter().find(|(_, _, numeric)| *numeric)
    {
        let mut rate = PlotSpec::new(Output::Rate);
        rate.x = Some((*x).to_string());
        rate.facet = pick(&[x], MAX_FACETS);
        let mut skip = vec![*x];
        skip.extend(rate.facet.iter().map(String::as_str));
        rate.curves = pick(&skip, MAX_CURVES);
        let stem = dir.join("rate");
        match figure(dir, &rate) {
            Ok(fig) => {
                render(&fig, &stem)?;
                out.push(stem);
            }
            // A study whose rate is nowhere defined (every cell empty) has no rate plot; any
            // other problem is an error.
            Err(Error::Invalid { name, .. }) if name == "plot" => {}
            Err(e) => return Err(e),
        }
    }
    if study.file().outputs.density.is_some() {
        // A panel per quantity, a curve per value of the first swept axis that has few enough.
        let mut d = PlotSpec::new(Output::Density);
        d.curves = pick(&[], MAX_CURVES);
        let stem = dir.join("density");
        plot(dir, &d, &stem)?;
        out.push(stem);
    }
    Ok(out)
}
