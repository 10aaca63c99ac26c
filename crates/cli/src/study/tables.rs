//! The final tables of a merged study: `coverage.csv`, `rate.csv`, `density.csv`, `meta.json`.

use super::design::Study;
use super::merge::PointResult;
use super::plan::{DENSITY_QUANTITIES, DensityOutput};
use crate::error::finite;
use crate::scenario::Params;
use crate::{Error, Result, write_atomic};
use std::path::Path;
use uavcomp::montecarlo::CHUNK;

/// A number of the tables: the shortest exact text, in exponent notation where that is
/// shorter (`output::num::shortest`).
fn fmt(x: f64) -> String {
    output::num::shortest(x)
}

fn param_cells(p: &Params) -> Vec<String> {
    vec![
        fmt(p.alpha),
        fmt(p.lambda_per_km2),
        fmt(p.m),
        fmt(p.omega),
        fmt(p.hmin_m),
        fmt(p.hmax_m),
        fmt(p.radius_m),
        p.scheme.clone(),
        p.k.to_string(),
        p.drops.to_string(),
        p.seed.to_string(),
        p.channel.clone(),
    ]
}

const PARAM_COLUMNS: [&str; 12] = [
    "alpha",
    "lambda_per_km2",
    "m",
    "omega",
    "hmin_m",
    "hmax_m",
    "radius_m",
    "scheme",
    "k",
    "drops",
    "seed",
    "channel",
];

fn csv_bytes(rows: &[Vec<String>]) -> Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.write_record(r)
            .map_err(|e| Error::Parts(format!("csv: {e}")))?;
    }
    w.into_inner()
        .map_err(|e| Error::Parts(format!("csv: {e}")))
}

/// `density.csv`: one row per (point, quantity, bin); analysis densities at the bin centres,
/// the simulated histogram's count, total and density count / (total · width) with the Wilson
/// 95 % half-width of count / total divided by the width. Notes (routes without density) are
/// pushed onto `notes` for `meta.json`.
fn density_rows(
    study: &Study,
    results: &[PointResult],
    d: &DensityOutput,
    notes: &mut Vec<serde_json::Value>,
) -> Result<Vec<Vec<String>>> {
    let names = study.analysis_names();
    let edges = d.edges()?;
    let sim = study.file().outputs.simulation;
    let mut head: Vec<String> = ["point"]
        .iter()
        .chain(PARAM_COLUMNS.iter())
        .chain(["quantity", "bin", "x_lo", "x_hi", "x"].iter())
        .map(|s| (*s).to_string())
        .collect();
    for n in names {
        head.push(format!("analysis_{n}_variant"));
        head.push(format!("analysis_{n}_density"));
    }
    if sim {
        for c in ["sim_count", "sim_total", "sim_density", "sim_density_ci95"] {
            head.push(c.into());
        }
    }
    let mut rows = vec![head];
    for (i, (point, (analysis, est))) in study.points().iter().zip(results).enumerate() {
        let sc = &point.scenario;
        let ctx = sc.context();
        for a in analysis {
            if let Some(note) = &a.density_note {
                notes.push(serde_json::json!({"point": i, "analysis": a.name, "variant": a.variant, "note": note}));
            }
        }
        let hist = match est {
            Some(e) => Some(e.histograms().ok_or_else(|| {
                Error::Parts(format!(
                    "point {i}: the merged simulation holds no histograms (parts of a study without densities?)"
                ))
            })?),
            None => None,
        };
        let mut base = vec![i.to_string()];
        base.extend(param_cells(sc.params()));
        for (qi, (qname, _)) in DENSITY_QUANTITIES.iter().enumerate() {
            let e = &edges[qi];
            let sim_d = hist.map(|h| h[qi].density());
            if let Some(h) = hist
                && h[qi].edges() != e.as_slice()
            {
                return Err(Error::Parts(format!(
                    "point {i}: the {qname} histogram's bins differ from outputs.density"
                )));
            }
            for b in 0..e.len() - 1 {
                let mut row = base.clone();
                let x = (e[b] * e[b + 1]).sqrt();
                row.extend([
                    (*qname).to_string(),
                    b.to_string(),
                    fmt(e[b]),
                    fmt(e[b + 1]),
                    fmt(x),
                ]);
                for n in names {
                    match analysis.iter().find(|a| &a.name == n) {
                        Some(a) if !a.density.is_empty() => {
                            row.push(a.variant.clone());
                            row.push(fmt(finite(
                                &format!("analysis {n} density of {qname}"),
                                a.density[qi][b],
                                &ctx,
                            )?));
                        }
                        Some(a) => row.extend([a.variant.clone(), String::new()]),
                        None => row.extend([String::new(), String::new()]),
                    }
                }
                if let (Some(h), Some(sd)) = (hist, &sim_d) {
                    let h = &h[qi];
                    let (c, n) = (h.counts()[b], h.total());
                    row.push(c.to_string());
                    row.push(n.to_string());
                    if n > 0 {
                        let w = e[b + 1] - e[b];
                        row.push(fmt(finite("simulated density", sd[b].1, &ctx)?));
                        row.push(fmt(finite(
                            "simulated density interval",
                            uavcomp::montecarlo::stats::wilson(c, n, "simulated density")?.ci95 / w,
                            &ctx,
                        )?));
                    } else {
                        row.extend([String::new(), String::new()]);
                    }
                }
                rows.push(row);
            }
        }
    }
    Ok(rows)
}

/// Writes the final tables of `study` from its merged `results` into `out`: `coverage.csv`,
/// `rate.csv` (if wanted), `density.csv` (if wanted) and `meta.json`, each atomically.
///
/// # Errors
/// A non-finite value (never written), I/O.
pub(super) fn write_outputs(study: &Study, results: &[PointResult], out: &Path) -> Result<()> {
    let names = study.analysis_names();
    let mut head: Vec<String> = ["point"]
        .iter()
        .chain(PARAM_COLUMNS.iter())
        .map(|s| (*s).to_string())
        .collect();
    let mut cov_head = head.clone();
    cov_head.push("threshold_db".into());
    for n in names {
        cov_head.push(format!("analysis_{n}_variant"));
        cov_head.push(format!("analysis_{n}_coverage"));
    }
    let sim = study.file().outputs.simulation;
    if sim {
        for c in [
            "sim_coverage",
            "sim_coverage_ci95",
            "sim_drops",
            "sim_short_drops",
        ] {
            cov_head.push(c.into());
        }
    }
    let mut cov_rows = vec![cov_head];
    let mut rate_rows = Vec::new();
    for n in names {
        head.push(format!("analysis_{n}_rate_nats"));
    }
    if sim {
        head.push("sim_rate_nats".into());
        head.push("sim_rate_ci95_nats".into());
    }
    rate_rows.push(head);
    for (i, (point, (analysis, est))) in study.points().iter().zip(results).enumerate() {
        let sc = &point.scenario;
        let ctx = sc.context();
        let mut base = vec![i.to_string()];
        base.extend(param_cells(sc.params()));
        let sim_cov = match est {
            Some(e) => e.coverage()?,
            None => Vec::new(),
        };
        let n_thresholds = sc.thresholds_db().len();
        let cells: Vec<(&str, Option<Vec<Option<f64>>>)> = names
            .iter()
            .map(|n| match analysis.iter().find(|a| &a.name == n) {
                Some(a) => a
                    .coverage_at(n_thresholds)
                    .map(|c| (a.variant.as_str(), Some(c)))
                    .map_err(|e| e.context(format!("point {i}"))),
                None => Ok(("", None)),
            })
            .collect::<Result<_>>()?;
        for (j, t) in sc.thresholds_db().iter().enumerate() {
            let mut row = base.clone();
            row.push(fmt(*t));
            for (variant, c) in &cells {
                // Empty where the analysis failed here or the threshold is outside its range
                // (meta.json's analysis_errors says why), or the scheme has no analysis.
                let c = c.as_ref().and_then(|c| c[j]);
                row.push((*variant).to_string());
                row.push(match c {
                    Some(c) => fmt(finite("analysis coverage", c, &ctx)?),
                    None => String::new(),
                });
            }
            if let (Some(e), Some(c)) = (est, sim_cov.get(j)) {
                row.push(fmt(finite(
                    &format!("simulated coverage at {t} dB"),
                    c.p,
                    &ctx,
                )?));
                row.push(fmt(finite("coverage interval", c.ci95, &ctx)?));
                row.push(e.drops().to_string());
                row.push(e.short_drops().to_string());
            }
            cov_rows.push(row);
        }
        let mut row = base;
        for n in names {
            let r = analysis
                .iter()
                .find(|a| &a.name == n)
                .and_then(|a| a.rate_nats);
            row.push(r.map(fmt).unwrap_or_default());
        }
        if let Some(e) = est {
            if let (true, Ok(r)) = (study.file().outputs.rate, e.rate()) {
                row.push(fmt(finite("simulated rate", r.nats, &ctx)?));
                row.push(fmt(finite("simulated rate interval", r.ci95, &ctx)?));
            } else {
                row.extend([String::new(), String::new()]);
            }
        }
        rate_rows.push(row);
    }
    write_atomic(&out.join("coverage.csv"), &csv_bytes(&cov_rows)?)?;
    let mut files = vec!["coverage.csv"];
    if study.file().outputs.rate {
        write_atomic(&out.join("rate.csv"), &csv_bytes(&rate_rows)?)?;
        files.push("rate.csv");
    }
    let mut density_notes = Vec::new();
    if let Some(d) = &study.file().outputs.density {
        let rows = density_rows(study, results, d, &mut density_notes)?;
        write_atomic(&out.join("density.csv"), &csv_bytes(&rows)?)?;
        files.push("density.csv");
    }
    let meta = serde_json::json!({
        "program": "uavcomp",
        "version": env!("CARGO_PKG_VERSION"),
        "study_id": study.id(),
        "points": study.points().len(),
        "axes": study.file().axes.iter().map(|a| a.name.clone()).collect::<Vec<_>>(),
        "seed": study.file().fixed.seed.unwrap_or(1),
        "chunk_drops": CHUNK,
        "analysis": names,
        "simulation": sim,
        "rate": study.file().outputs.rate,
        "files": files,
        "study": serde_json::to_value(study.file()).map_err(|e| Error::Parts(format!("meta: {e}")))?,
    });
    let mut meta = meta;
    if !density_notes.is_empty() {
        meta["density_notes"] = serde_json::Value::Array(density_notes);
    }
    let errors: Vec<serde_json::Value> = super::errors::collect(results)
        .iter()
        .map(|e| serde_json::to_value(e).map_err(|x| Error::Parts(format!("meta: {x}"))))
        .collect::<Result<_>>()?;
    if !errors.is_empty() {
        meta["analysis_errors"] = serde_json::Value::Array(errors);
    }
    let text =
        serde_json::to_string_pretty(&meta).map_err(|e| Error::Parts(format!("meta: {e}")))?;
    write_atomic(&out.join("meta.json"), format!("{text}\n").as_bytes())
}
