//! A validated study: its points (the product of the axes), their units of work, scheme groups,
//! and the cut of all units into shards.

use super::axes::{resolve_axes, set_axis_value};
use super::plan::{DensityOutput, MAX_SHARDS, StudyFile};
use crate::engine::n_chunks;
use crate::scenario::{Scenario, ScenarioArgs, parse_analysis};
use crate::{Error, Result, fnv1a64};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Scheme groups (`common_drops` on the scheme / k axes): each group's first point (its common
/// axes at their first values) simulates every member's scheme on one set of drops; the others
/// simulate nothing themselves.
fn group_schemes(
    file: &StudyFile,
    values: &[Vec<toml::Value>],
    points: &mut [Point],
) -> Result<()> {
    if !file.outputs.simulation || !file.axes.iter().any(|a| a.common_drops) {
        return Ok(());
    }
    // The leader of point p: its coordinates with every common axis at 0.
    let leader = |p: usize| {
        let mut rest = p;
        let mut stride = 1;
        let mut out = 0;
        for (a, vals) in file.axes.iter().zip(values).rev() {
            let c = rest % vals.len();
            rest /= vals.len();
            if !a.common_drops {
                out += c * stride;
            }
            stride *= vals.len();
        }
        out
    };
    let mut members: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for p in 0..points.len() {
        members.entry(leader(p)).or_default().push(p);
    }
    for (l, ms) in members {
        // Each member's scheme on its own network (they differ at most in k).
        let members: Vec<_> = ms
            .iter()
            .map(|&m| {
                let sc = &points[m].scenario;
                (sc.network().clone(), sc.scheme())
            })
            .collect();
        let base = points[l].scenario.run_config();
        let mut cfg = uavcomp::montecarlo::RunConfig::common_drops(
            members,
            base.thresholds_db().to_vec(),
            base.drops(),
            base.seed(),
        )
        .map_err(|e| Error::Parts(format!("scheme group of point {l}: {e}")))?;
        if let Some(h) = base.histograms() {
            cfg = cfg.with_histograms(h)?;
        }
        for (j, &m) in ms.iter().enumerate() {
            points[m].simulated_by = (l, j);
            points[m].sim = None;
        }
        points[l].sim = Some(cfg);
    }
    Ok(())
}

/// One point of a study: its scenario, the axis values that made it, its units of work.
#[derive(Clone, Debug)]
pub struct Point {
    /// The validated scenario.
    pub scenario: Scenario,
    /// (analysis column name, resolved variant) pairs; empty for schemes without analysis.
    pub variants: Vec<(String, uavcomp::stochgeo::Analysis)>,
    /// Units of work: the engine's chunks, or 1 for a point that simulates nothing itself
    /// (analysis only, or a scheme group's member: its group's first point simulates it).
    pub units: u64,
    /// Where this point's simulation comes from: (the point whose chunks simulate it, the index
    /// of its scheme in that point's engine configuration); (itself, 0) outside a scheme group.
    pub simulated_by: (usize, usize),
    /// The engine configuration this point's chunks run: its own scenario's, or its scheme
    /// group's (every member's scheme, on common drops); `None` if its units simulate nothing.
    sim: Option<uavcomp::montecarlo::RunConfig>,
}

impl Point {
    /// The engine configuration this point's own chunks run (its scenario's, or its scheme
    /// group's); `None` if its units simulate nothing.
    pub fn run_config(&self) -> Option<&uavcomp::montecarlo::RunConfig> {
        self.sim.as_ref()
    }
}

/// A validated study: every point resolved before any work starts.
#[derive(Clone, Debug)]
pub struct Study {
    /// The study in its canonical form (axes named by their keys, values as their types).
    file: StudyFile,
    /// Its canonical text: what the id hashes and a study folder's `study.toml` holds.
    canonical: String,
    id: String,
    /// Where it was read from (named in messages).
    origin: PathBuf,
    points: Vec<Point>,
    analysis_names: Vec<String>,
    /// Each axis' values, in the file's order.
    values: Vec<Vec<toml::Value>>,
}

/// Shard `index` of `count` (0-based): `--shard i/K`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// 0 ..= count − 1.
    pub index: u64,
    /// K ≥ 1.
    pub count: u64,
}

impl std::str::FromStr for Shard {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        let bad = || {
            Error::invalid(
                "shard (--shard)",
                format!("'{s}'"),
                format!("i/K with integers 0 <= i < K <= {MAX_SHARDS}"),
            )
        };
        let (i, k) = s.split_once('/').ok_or_else(bad)?;
        let index: u64 = i.trim().parse().map_err(|_| bad())?;
        let count: u64 = k.trim().parse().map_err(|_| bad())?;
        if count == 0 || count > MAX_SHARDS || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl Shard {
    /// The whole study as one shard.
    pub const ALL: Self = Self { index: 0, count: 1 };
}

/// What a shard computes for one point: units `first..end` of point `point`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Task {
    /// Point index.
    pub point: usize,
    /// First unit.
    pub first: u64,
    /// One past the last unit.
    pub end: u64,
}

impl Task {
    /// The part file's name.
    pub fn file_name(&self) -> String {
        format!(
            "p{:06}-u{:012}-{:012}.toml",
            self.point, self.first, self.end
        )
    }
}

impl Study {
    /// Reads, parses and validates a study file: every point is resolved, nothing computed.
    ///
    /// # Errors
    /// [`Error::Input`] naming the path if it cannot be read (exit 2: it is the input); as
    /// [`StudyFile::parse`] and [`Self::new`].
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = crate::read_text(path)?;
        Self::new(StudyFile::parse(&text, path)?, path)
    }

    /// Validates `file` (read from `origin`, which messages name): its axes ([`resolve_axes`]:
    /// values, repeated values and keys, conflicts with `[fixed]`), then every point.
    ///
    /// # Errors
    /// Any invalid axis or point (named by its index and axis values), prefixed by `origin`.
    pub fn new(file: StudyFile, origin: &Path) -> Result<Self> {
        Self::validate(file, origin).map_err(|e| e.in_file(origin))
    }

    fn validate(file: StudyFile, origin: &Path) -> Result<Self> {
        let (file, values) = resolve_axes(file, origin)?;
        let canonical = file.canonical()?;
        let n: usize = values.iter().map(Vec::len).product();
        let analysis_names = match &file.outputs.analysis {
            Some(v) => v.clone(),
            None => vec![file.fixed.analysis.clone().unwrap_or_else(|| "best".into())],
        };
        if !file.outputs.simulation && analysis_names.is_empty() {
            return Err(Error::invalid(
                "outputs",
                "simulation = false and analysis = []",
                "at least one of simulation and analysis",
            ));
        }
        let hist = file
            .outputs
            .density
            .as_ref()
            .map(DensityOutput::bins)
            .transpose()?;
        let base = file.fixed.to_table()?;
        let mut points = Vec::with_capacity(n);
        for p in 0..n {
            let mut t = base.clone();
            let mut rest = p;
            let mut label = Vec::new();
            for (axis, vals) in file.axes.iter().zip(&values).rev() {
                let v = &vals[rest % vals.len()];
                rest /= vals.len();
                set_axis_value(&mut t, &axis.name, v.clone())?;
                label.push(format!("{}={v}", axis.name));
            }
            label.reverse();
            let at = |e: Error| Error::Parts(format!("point {p} ({}): {e}", label.join(" ")));
            let args = ScenarioArgs::from_table(t, origin).map_err(at)?;
            let mut scenario = args.resolve().map_err(at)?;
            if let (Some(h), true) = (hist, file.outputs.simulation) {
                scenario = scenario.with_histograms(h).map_err(at)?;
            }
            let variants = if scenario.has_analysis() {
                analysis_names
                    .iter()
                    .map(|a| Ok((a.clone(), parse_analysis(a, scenario.network())?)))
                    .collect::<Result<Vec<_>>>()
                    .map_err(at)?
            } else {
                Vec::new()
            };
            if !file.outputs.simulation && variants.is_empty() {
                return Err(at(Error::invalid(
                    "outputs",
                    format!(
                        "simulation = false with scheme {}",
                        scenario.params().scheme
                    ),
                    "simulation for schemes without analysis",
                )));
            }
            points.push(Point {
                sim: file
                    .outputs
                    .simulation
                    .then(|| scenario.run_config().clone()),
                scenario,
                variants,
                units: 0,
                simulated_by: (p, 0),
            });
        }
        group_schemes(&file, &values, &mut points)?;
        for p in &mut points {
            p.units = p.sim.as_ref().map_or(1, n_chunks);
        }
        Ok(Self {
            id: fnv1a64(canonical.as_bytes()),
            canonical,
            origin: origin.into(),
            file,
            points,
            analysis_names,
            values,
        })
    }

    /// The study in its canonical form (axes named by their keys, values as their types).
    pub fn file(&self) -> &StudyFile {
        &self.file
    }

    /// The canonical text (what [`Self::id`] hashes; a study folder's `study.toml`).
    pub fn canonical(&self) -> &str {
        &self.canonical
    }

    /// Where the study was read from.
    pub fn origin(&self) -> &Path {
        &self.origin
    }

    /// A point's axis values as `name=value` pairs (the label of messages).
    pub fn point_label(&self, p: usize) -> String {
        self.axis_values()
            .iter()
            .zip(self.coordinates(p))
            .map(|((name, vals), i)| format!("{name}={}", vals[i]))
            .collect::<Vec<_>>()
            .join(" ")
    }

    /// The analysis column names (`analysis_<name>_…`).
    pub fn analysis_names(&self) -> &[String] {
        &self.analysis_names
    }

    /// The swept axes: (name, values in order), the first varying slowest.
    pub fn axis_values(&self) -> Vec<(&str, &[toml::Value])> {
        self.file
            .axes
            .iter()
            .zip(&self.values)
            .map(|(a, v)| (a.name.as_str(), v.as_slice()))
            .collect()
    }

    /// The index into each axis' values of point `p` (the inverse of the product order).
    pub fn coordinates(&self, p: usize) -> Vec<usize> {
        let mut rest = p;
        let mut out = vec![0; self.values.len()];
        for (i, vals) in self.values.iter().enumerate().rev() {
            out[i] = rest % vals.len();
            rest /= vals.len();
        }
        out
    }

    /// The points, the first axis varying slowest.
    pub fn points(&self) -> &[Point] {
        &self.points
    }

    /// The study's identity: FNV-1a (64 bit, 16 hex digits) of its canonical text. Two files
    /// that differ only in comments, layout, key order or the spelling of numbers have one id.
    pub fn id(&self) -> &str {
        &self.id
    }

    /// Total units of work.
    pub fn total_units(&self) -> u64 {
        self.points.iter().map(|p| p.units).sum()
    }

    /// The tasks of `shard`: a contiguous block of the units, all points in order, cut at point
    /// boundaries into one task per point touched.
    pub fn tasks(&self, shard: Shard) -> Vec<Task> {
        let total = u128::from(self.total_units());
        let cut = |i: u64| (total * u128::from(i) / u128::from(shard.count)) as u64;
        let (lo, hi) = (cut(shard.index), cut(shard.index + 1));
        let mut out = Vec::new();
        let mut offset = 0u64;
        for (point, p) in self.points.iter().enumerate() {
            let (a, b) = (lo.max(offset), hi.min(offset + p.units));
            if a < b {
                out.push(Task {
                    point,
                    first: a - offset,
                    end: b - offset,
                });
            }
            offset += p.units;
        }
        out
    }
}
