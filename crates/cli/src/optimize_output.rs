//! The files of an `optimize` run: `optimum.json` (the report), `optimum.toml` (the optimum's
//! scenario for `uavcomp eval --config`), tidy CSVs (`evaluations.csv`: the optimiser's path;
//! `curves.csv`: each variable through the optimum; `sensitivity.csv`), one PNG + SVG per
//! variable, and the markdown of `REPORT.md`. Every file is written atomically.

use crate::optimize::Plan;
use crate::optimize_run::{Report, run_report};
use crate::{Error, Result, write_atomic};
use design::{Curve, Evaluation, Objective, Optimum, Parameter, Problem, Sample, Sensitivity};
use output::num::{csv as num, human};
use output::plot::{Axis, Chart, Figure, Marker, Panel, Series, Source, Style};
use std::fmt::Write as _;
use std::path::Path;

/// The CSV column of a parameter (the study CSVs' names where they exist).
fn column(p: Parameter) -> &'static str {
    match p {
        Parameter::Height => "height_m",
        Parameter::Hmin => "hmin_m",
        Parameter::Hmax => "hmax_m",
        Parameter::Lambda => "lambda_per_km2",
        Parameter::Alpha => "alpha",
        Parameter::TxPowerDbm => "tx_power_dbm",
        Parameter::K => "k",
        Parameter::Antennas => "antennas",
    }
}

/// The objective's column: `objective_coverage`, `objective_rate_nats`, …
fn objective_column(o: &Objective) -> String {
    let unit = match o {
        Objective::Rate => "_nats",
        Objective::AreaSpectralEfficiency => "_bit_per_s_hz_km2",
        Objective::MinimiseLambda => "_per_km2",
        Objective::CoverageRadius { .. } => "_m",
        _ => "",
    };
    format!("objective_{}{unit}", o.name())
}

/// The constraints' columns: `constraint_0_coverage`, `constraint_1_rate_nats`.
fn constraint_columns(p: &Problem) -> Vec<String> {
    p.constraints()
        .iter()
        .enumerate()
        .map(|(i, c)| match c {
            design::Constraint::Coverage { .. } => format!("constraint_{i}_coverage"),
            design::Constraint::Rate { .. } => format!("constraint_{i}_rate_nats"),
        })
        .collect()
}

/// The plot stem of a variable: `curve-height`, `curve-channel_tx_power_dbm`.
fn stem(p: Parameter) -> String {
    format!("curve-{}", p.name().replace('.', "_"))
}

/// Every name a run may write (a previous run's are removed when the folder is opened, so
/// every file left belongs to the run that `REPORT.md` names).
pub(crate) fn member_names() -> Vec<String> {
    let mut v: Vec<String> = [
        "optimum.json",
        "optimum.toml",
        "evaluations.csv",
        "curves.csv",
        "sensitivity.csv",
    ]
    .map(String::from)
    .to_vec();
    for p in Parameter::ALL {
        v.push(format!("{}.png", stem(p)));
        v.push(format!("{}.svg", stem(p)));
    }
    v
}

/// The value cells of a design point.
fn point_cells(x: &[f64]) -> Vec<String> {
    x.iter().map(|&v| num(v)).collect()
}

/// The objective, constraint and feasibility cells of an evaluation.
fn evaluation_cells(e: &Evaluation) -> Vec<String> {
    let mut r = vec![num(e.objective)];
    r.extend(e.constraints.iter().map(|&c| num(c)));
    r
}

fn head(p: &Problem, first: &[&str], last: &[&str]) -> Vec<String> {
    let mut h: Vec<String> = first.iter().map(|s| (*s).to_string()).collect();
    h.extend(
        p.variables()
            .iter()
            .map(|v| column(v.parameter()).to_string()),
    );
    h.push(objective_column(p.objective()));
    h.extend(constraint_columns(p));
    h.extend(last.iter().map(|s| (*s).to_string()));
    h
}

fn csv_file(path: &Path, header: &[String], rows: Vec<Vec<String>>) -> Result<()> {
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    Ok(output::write_csv(path, &header, rows)?)
}

/// A sample's cells: the evaluation's (empty where refused), then `status` and `message`.
fn sample_cells(p: &Problem, s: &Sample) -> Vec<String> {
    let mut r = point_cells(&s.x);
    match &s.outcome {
        Ok(e) => {
            r.extend(evaluation_cells(e));
            r.extend([e.feasible().to_string(), "ok".into(), String::new()]);
        }
        Err(err) => {
            r.extend(std::iter::repeat_n(
                String::new(),
                1 + p.constraints().len(),
            ));
            r.extend([String::new(), "refused".into(), err.to_string()]);
        }
    }
    r
}

/// Writes every file and returns `REPORT.md`'s text (written last by the caller).
pub(crate) fn write_outputs(
    plan: &Plan,
    report: &mut Report,
    optimum: &Optimum,
    curves: &[Curve],
    sens: &[Sensitivity],
    out: &Path,
) -> Result<String> {
    let p = plan.problem();
    let mut files = vec![
        "optimum.json".to_string(),
        "optimum.toml".into(),
        "evaluations.csv".into(),
        "curves.csv".into(),
        "sensitivity.csv".into(),
    ];
    let rows = optimum
        .evaluations
        .iter()
        .enumerate()
        .map(|(i, e)| {
            let mut r = vec![i.to_string()];
            r.extend(point_cells(&e.x));
            r.extend(evaluation_cells(e));
            r.extend([num(e.violation), e.feasible().to_string(), num(p.cost(e))]);
            r
        })
        .collect();
    csv_file(
        &out.join("evaluations.csv"),
        &head(p, &["evaluation"], &["violation", "feasible", "cost"]),
        rows,
    )?;
    let mut rows = Vec::new();
    for c in curves {
        let name = p.variables()[c.variable].parameter().name();
        for s in &c.samples {
            let mut r = vec![name.to_string()];
            r.extend(sample_cells(p, s));
            rows.push(r);
        }
    }
    csv_file(
        &out.join("curves.csv"),
        &head(p, &["curve"], &["feasible", "status", "message"]),
        rows,
    )?;
    let rows = sens
        .iter()
        .map(|s| {
            let mut r = vec![
                p.variables()[s.variable].parameter().name().to_string(),
                s.side.to_string(),
                s.inside_bounds.to_string(),
                s.relative_loss.map(num).unwrap_or_default(),
            ];
            r.extend(sample_cells(p, &s.sample));
            r
        })
        .collect();
    csv_file(
        &out.join("sensitivity.csv"),
        &head(
            p,
            &["variable", "side", "inside_bounds", "relative_loss"],
            &["feasible", "status", "message"],
        ),
        rows,
    )?;
    if plan.file().verify.plots {
        for c in curves {
            let s = stem(p.variables()[c.variable].parameter());
            plot_curve(p, c, report, &out.join(&s))?;
            files.push(format!("{s}.png"));
            files.push(format!("{s}.svg"));
        }
    }
    report.files = files;
    let toml = toml::to_string(&report.scenario)
        .map_err(|e| Error::Parts(format!("optimum.toml: {e}")))?;
    write_atomic(
        &out.join("optimum.toml"),
        format!("# The optimum's scenario: uavcomp eval --config optimum.toml\n{toml}").as_bytes(),
    )?;
    write_atomic(&out.join("optimum.json"), run_report(report)?.as_bytes())?;
    Ok(markdown(report))
}

/// One figure per variable: the objective along it through the optimum (the optimum marked,
/// the simulation's estimate there with its 95 % interval), and each constraint with its
/// target.
fn plot_curve(p: &Problem, c: &Curve, report: &Report, stem: &Path) -> Result<()> {
    let v = p.variables()[c.variable];
    let par = v.parameter();
    let xcol = column(par);
    let name = par.name();
    let x_axis = || {
        let a = match par.unit() {
            "" => Axis::dimensionless(name),
            u => Axis::new(name, u),
        };
        if v.is_log() { a.log() } else { a }
    };
    let ok: Vec<(f64, &Evaluation)> = c
        .samples
        .iter()
        .filter_map(|s| s.outcome.as_ref().ok().map(|e| (s.x[c.variable], e)))
        .collect();
    let filter = [("curve", name), ("status", "ok")];
    let x_opt = report.variables[c.variable].value;
    let x_text = num(x_opt);
    let o = p.objective();
    let y_axis = |label: &str, unit: &str| match unit {
        "" => Axis::dimensionless(label),
        u => Axis::new(label, u),
    };
    let ocol = objective_column(o);
    let mut panel = Panel::new(
        format!("{} along {name}", o.label()),
        x_axis(),
        y_axis(&o.label(), o.unit()),
    )
    .with(
        Series::new(
            "analysis",
            ok.iter().map(|(x, e)| (*x, e.objective)).collect(),
            Style::solid(0),
        )
        .with_source(Source::new("curves.csv", &filter, &[xcol, &ocol])),
    )
    .with(
        Series::new(
            if report.feasible {
                "optimum"
            } else {
                "best (infeasible)"
            },
            vec![(x_opt, report.objective.value)],
            Style::markers(1, Marker::Circle),
        )
        .with_source(Source::new(
            "curves.csv",
            &[("curve", name), (xcol, x_text.as_str())],
            &[xcol, &ocol],
        )),
    );
    if let Some(q) = report
        .simulation
        .as_ref()
        .and_then(|s| s.quantities.iter().find(|q| q.role == "objective"))
    {
        panel = panel.with(
            Series::new(
                "simulation (95 % CI)",
                vec![(x_opt, q.estimate)],
                Style::markers(2, Marker::Square),
            )
            .with_errors(vec![(q.estimate - q.ci95, q.estimate + q.ci95)]),
        );
    }
    let mut charts = vec![Chart::D2(panel)];
    let (lo, hi) = v.bounds();
    for (i, (con, ccol)) in p
        .constraints()
        .iter()
        .zip(constraint_columns(p))
        .enumerate()
    {
        let unit = match con {
            design::Constraint::Coverage { .. } => "",
            design::Constraint::Rate { .. } => "nats",
        };
        let panel = Panel::new(
            format!("constraint {i}: {}", con.label()),
            x_axis(),
            y_axis(&con.label(), unit),
        )
        .with(
            Series::new(
                "analysis",
                ok.iter().map(|(x, e)| (*x, e.constraints[i])).collect(),
                Style::solid(0),
            )
            .with_source(Source::new("curves.csv", &filter, &[xcol, &ccol])),
        )
        .with(Series::new(
            "target",
            vec![(lo, con.target()), (hi, con.target())],
            Style::dashed(3),
        ));
        charts.push(Chart::D2(panel));
    }
    let fig = Figure::row(charts, (640, 440), None);
    output::plot::render(&fig, stem)?;
    Ok(())
}

/// `REPORT.md`: the answer first, then the verification.
fn markdown(r: &Report) -> String {
    let mut s = String::new();
    let unit = |u: &str| {
        if u.is_empty() {
            String::new()
        } else {
            format!(" {u}")
        }
    };
    let o = &r.objective;
    let at: Vec<String> = r
        .variables
        .iter()
        .map(|v| format!("{} = {}{}", v.name, human(v.value, 6), unit(&v.unit)))
        .collect();
    let _ = writeln!(
        s,
        "# uavcomp optimize\n\nRun {}, {:.1} s, {} threads; analysis '{}'.\n",
        r.run.run_id, r.run.wall_time_s, r.run.threads, r.analysis
    );
    let _ = writeln!(
        s,
        "**{} {}: {}{} at {}** — {}.\n",
        o.sense,
        o.label,
        human(o.value, 6),
        unit(&o.unit),
        at.join(", "),
        if r.feasible {
            "every constraint met".to_string()
        } else {
            format!(
                "**infeasible**: no design inside the bounds meets the constraints; this is the least shortfall ({})",
                human(r.violation, 4)
            )
        }
    );
    if let Some(e) = r.elevation_deg {
        let _ = writeln!(s, "Elevation angle atan(h/R) = {}°.\n", human(e, 6));
    }
    let _ = writeln!(
        s,
        "Optimiser: {}, {} evaluations, {} iterations ({}).\n",
        r.optimizer.method,
        r.optimizer.evaluations,
        r.optimizer.iterations,
        r.optimizer.terminations.join("; ")
    );
    if !r.constraints.is_empty() {
        s.push_str("| constraint | value | met |\n|---|---|---|\n");
        for c in &r.constraints {
            let _ = writeln!(s, "| {} | {} | {} |", c.label, human(c.value, 6), c.met);
        }
        s.push('\n');
    }
    s.push_str("Sensitivity (the objective lost a fraction away from the optimum):\n\n| variable | value | objective | lost |\n|---|---|---|---|\n");
    for q in &r.sensitivity {
        let (obj, lost) = match (&q.error, q.objective, q.relative_loss) {
            (Some(e), _, _) => (format!("refused: {e}"), String::new()),
            (None, Some(f), Some(l)) => (
                format!(
                    "{}{}",
                    human(f, 6),
                    if q.feasible == Some(false) {
                        " (infeasible)"
                    } else {
                        ""
                    }
                ),
                format!("{} %", human(100.0 * l, 3)),
            ),
            (None, Some(f), None) => (human(f, 6), String::new()),
            _ => (String::new(), String::new()),
        };
        let _ = writeln!(
            s,
            "| {} | {}{} | {obj} | {lost} |",
            q.variable,
            human(q.value, 6),
            if q.inside_bounds {
                ""
            } else {
                " (outside the bounds)"
            }
        );
    }
    s.push('\n');
    if let Some(sim) = &r.simulation {
        let _ = writeln!(
            s,
            "Monte Carlo at the optimum ({} drops, seed {}):\n\n| quantity | analysis | simulation ± 95 % | z |\n|---|---|---|---|",
            sim.drops, sim.seed
        );
        for q in &sim.quantities {
            let _ = writeln!(
                s,
                "| {} | {} | {} ± {} | {} |",
                q.label,
                human(q.analysis, 6),
                human(q.estimate, 6),
                human(q.ci95, 2),
                q.z.map(|z| human(z, 2)).unwrap_or_default()
            );
        }
        s.push('\n');
    }
    // Our own file names (lower-case `.png` by construction).
    for f in r
        .files
        .iter()
        .filter(|f| Path::new(f).extension() == Some("png".as_ref()))
    {
        let _ = writeln!(s, "![{f}]({f})");
    }
    let _ = writeln!(s, "\nFiles: {}.", r.files.join(", "));
    s
}
