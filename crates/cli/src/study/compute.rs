//! One task's work: the analysis of its point (in the part holding unit 0) and the simulation of
//! its chunks.

use super::design::{Study, Task};
use super::parts::Part;
use super::plan::{DENSITY_QUANTITIES, DensityOutput};
use crate::engine::run_chunks;
use crate::error::finite;
use crate::scenario::Scenario;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// The analysis of one point by one analysis (a column of the tables).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq)]
pub struct AnalysisResult {
    /// The column name (as in the study's `outputs.analysis`).
    pub name: String,
    /// The analysis it resolved to (what `best` became; the tables' `analysis_<n>_variant`).
    pub variant: String,
    /// Coverage (dimensionless) at each threshold not listed in `outside`, in threshold order.
    pub coverage: Vec<f64>,
    /// The thresholds (indices) outside the analysis' range: no value there (empty cells), the
    /// reason in `outside_note`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub outside: Vec<usize>,
    /// Why the thresholds of `outside` have no value.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outside_note: Option<String>,
    /// Ergodic rate (nats), where defined and wanted.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_nats: Option<f64>,
    /// Densities at the bin centres of `outputs.density`, per quantity (signal in 1/W,
    /// interference in 1/W, SIR dimensionless); empty when not wanted or the route has none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub density: Vec<Vec<f64>>,
    /// Why `density` is empty although densities were wanted (the route has no density, e.g.
    /// the exact route).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub density_note: Option<String>,
    /// Why this analysis has no result at this point (its coverage, rate and density cells are
    /// empty): the route failed here. The rest of the study is computed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<AnalysisFailure>,
}

impl AnalysisResult {
    /// The coverage at each of `n` thresholds (`None` outside the analysis' range, or where the
    /// analysis failed at this point).
    ///
    /// # Errors
    /// [`Error::Parts`] if the stored values do not account for exactly `n` thresholds (a part
    /// of another threshold list).
    pub fn coverage_at(&self, n: usize) -> Result<Vec<Option<f64>>> {
        if self.error.is_some() {
            return Ok(vec![None; n]);
        }
        let ok = self.coverage.len() + self.outside.len() == n
            && self.outside.windows(2).all(|w| w[0] < w[1])
            && self.outside.last().is_none_or(|&i| i < n);
        if !ok {
            return Err(Error::Parts(format!(
                "analysis {}: {} coverage values and {} thresholds outside its range for {n} thresholds",
                self.name,
                self.coverage.len(),
                self.outside.len()
            )));
        }
        let mut values = self.coverage.iter();
        Ok((0..n)
            .map(|j| {
                if self.outside.binary_search(&j).is_ok() {
                    None
                } else {
                    values.next().copied()
                }
            })
            .collect())
    }
}

/// An analysis' failure at one point, typed (`kind`) and explained (`message`, naming the
/// point).
#[derive(Serialize, Deserialize, Clone, Debug, PartialEq, Eq)]
pub struct AnalysisFailure {
    /// What failed: `unsupported` (the route refuses these parameters), `budget` (an evaluation
    /// budget used up), `quadrature`, `divergent`, `invalid-gamma-fit`, `invalid-parameter`,
    /// `non-finite` (a result that is not a finite number), or `model` (another model error).
    pub kind: String,
    /// The error's message, prefixed by the point and its axis values.
    pub message: String,
}

/// The `kind` of an analysis failure: the error's variant.
fn failure_kind(e: &Error) -> &'static str {
    use uavcomp::stochgeo::Error as M;
    let model = match e {
        Error::Analysis { source, .. } | Error::Model(source) => source,
        Error::NonFinite { .. } => return "non-finite",
        _ => return "other",
    };
    match model {
        M::Unsupported { .. } => "unsupported",
        M::Budget { .. } => "budget",
        M::Quadrature { .. } => "quadrature",
        M::Divergent { .. } => "divergent",
        M::InvalidGammaFit { .. } => "invalid-gamma-fit",
        M::InvalidParameter { .. } => "invalid-parameter",
        #[allow(unreachable_patterns)] // the model's enum may grow
        _ => "model",
    }
}

impl Study {
    /// Computes one task: the analysis of its point if it holds unit 0 (each analysis that
    /// fails there is recorded in the part, typed, and the others go on), then the simulation of
    /// its chunks.
    ///
    /// # Errors
    /// Engine failures; errors that are not the analysis' (bad input found late).
    pub fn compute(&self, t: Task, progress: &(dyn Fn(u64) + Sync)) -> Result<Part> {
        let p = &self.points()[t.point];
        let at = |e: Error| e.context(format!("point {} ({})", t.point, self.point_label(t.point)));
        let analysis = if t.first == 0 {
            self.analyse(p, &at)?
        } else {
            Vec::new()
        };
        let runs = if let Some(cfg) = p.run_config() {
            vec![run_chunks(cfg, t.first..t.end, progress).map_err(at)?]
        } else {
            progress(1);
            Vec::new()
        };
        Ok(Part {
            study_id: self.id().to_string(),
            study: self.file().clone(),
            point: t.point,
            first: t.first,
            end: t.end,
            analysis,
            runs,
        })
    }

    /// Every analysis of point `p`.
    fn analyse(
        &self,
        p: &super::design::Point,
        at: &dyn Fn(Error) -> Error,
    ) -> Result<Vec<AnalysisResult>> {
        let edges = self
            .file()
            .outputs
            .density
            .as_ref()
            .map(DensityOutput::edges)
            .transpose()?;
        let mut out = Vec::new();
        for (name, v) in &p.variants {
            let result = p.scenario.analyse(*v).and_then(|a| {
                let (density, density_note) = match &edges {
                    Some(edges) => analysis_density(&p.scenario, *v, edges)?,
                    None => (Vec::new(), None),
                };
                Ok((a, density, density_note))
            });
            let mut r = AnalysisResult {
                name: name.clone(),
                variant: v.name(),
                coverage: Vec::new(),
                outside: Vec::new(),
                outside_note: None,
                rate_nats: None,
                density: Vec::new(),
                density_note: None,
                error: None,
            };
            match result {
                Ok((a, density, density_note)) => {
                    for (j, c) in a.coverage.iter().enumerate() {
                        match c {
                            Some(c) => r.coverage.push(*c),
                            None => r.outside.push(j),
                        }
                    }
                    r.outside_note = a.outside.map(|n| at(Error::Parts(n)).to_string());
                    r.rate_nats = a.rate_nats.filter(|_| self.file().outputs.rate);
                    r.density = density;
                    r.density_note = density_note;
                }
                // The route failed at this point: recorded (typed, with the point), its cells
                // left empty; the other points and analyses are still computed.
                Err(e @ (Error::Analysis { .. } | Error::NonFinite { .. })) => {
                    r.error = Some(AnalysisFailure {
                        kind: failure_kind(&e).into(),
                        message: at(e).to_string(),
                    });
                }
                Err(e) => return Err(at(e)),
            }
            out.push(r);
        }
        Ok(out)
    }
}

/// The densities of S, I and the SIR by `variant` at the geometric centres of `edges`, each
/// checked finite; (empty, the reason) if the route has no density (the exact route), any other
/// failure an error.
fn analysis_density(
    sc: &Scenario,
    variant: uavcomp::stochgeo::Analysis,
    edges: &[Vec<f64>; 3],
) -> Result<(Vec<Vec<f64>>, Option<String>)> {
    use uavcomp::stochgeo::{Error as ModelError, Quantity};
    let wrap = |source| Error::Analysis {
        variant: variant.name(),
        source,
    };
    let ev = sc.network().evaluator(variant).map_err(wrap)?;
    let ctx = sc.context();
    let mut out = Vec::with_capacity(3);
    let qs = [Quantity::Signal, Quantity::Interference, Quantity::Sir];
    for ((q, e), (name, _)) in qs.into_iter().zip(edges).zip(DENSITY_QUANTITIES) {
        match ev.density(q, &centres(e)) {
            Ok(d) => {
                for (x, f) in centres(e).iter().zip(&d) {
                    finite(
                        &format!("analysis {} density of {name} at {x}", variant.name()),
                        *f,
                        &ctx,
                    )?;
                }
                out.push(d);
            }
            Err(err @ ModelError::Unsupported { .. }) => {
                return Ok((Vec::new(), Some(err.to_string())));
            }
            Err(err) => return Err(wrap(err)),
        }
    }
    Ok((out, None))
}

/// Geometric bin centres √(e_i e_{i+1}) of `edges` (as the engine's `Histogram::density`).
fn centres(edges: &[f64]) -> Vec<f64> {
    edges.windows(2).map(|w| (w[0] * w[1]).sqrt()).collect()
}
