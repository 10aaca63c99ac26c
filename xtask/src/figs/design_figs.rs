//! Extension (network design, `uavcomp optimize`): the coverage-optimal UAV altitude of each
//! Al-Hourani environment as a function of the density λ, beside the single-UAV optimum of
//! Al-Hourani et al. (2014) for the same link budget, both found by the same machinery (the
//! cli's problem files solved by `uavcomp_design`: a scan and argmin's Brent).
//!
//! The network: every UAV at one height h (the variable), k = 1 (the nearest serves, as in the
//! single-link analysis), the channel figure's link budget; objective P(SINR > 0 dB) by the
//! exact analysis. The single UAV: the largest coverage radius for a mean path loss of
//! P_t − σ² − θ (the SNR threshold θ = 0 dB at the cell edge, no fading, no interference).

use crate::common::{Ctx, JobReport, JobResult, Meta, f, h, write_csv, write_meta};
use crate::figs::channel_figs::scenario;
use output::plot::{Axis, Chart, Figure, Marker, Panel, Series, Source, Style};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::time::Instant;
use uavcomp::stochgeo::Environment;
use uavcomp_cli::optimize::{
    ObjectiveSpec, OptimizerSpec, Plan, PlanFile, VariableSpec, VerifySpec,
};

/// The SINR threshold of the objective and of the single-UAV edge (dB).
const THRESHOLD_DB: f64 = 0.0;

/// The network's height bounds (m).
const HEIGHTS_M: [f64; 2] = [5.0, 1000.0];

/// The single UAV's height bounds (m): its optimum sits kilometres up for this budget.
const SINGLE_HEIGHTS_M: [f64; 2] = [1.0, 50_000.0];

/// The densities (per km²): two in the quick run, eight in the full one.
fn densities(full: bool) -> Vec<f64> {
    if full {
        vec![0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0]
    } else {
        vec![1.0, 16.0]
    }
}

/// A plan over one height variable: `[fixed]` the channel figure's scenario in `env` with k = 1
/// (and λ for the network), solved without verification (the figure only needs the optimum).
fn plan(
    env: Environment,
    lambda: Option<f64>,
    objective: ObjectiveSpec,
    bounds: [f64; 2],
    (tolerance, scan): (f64, usize),
) -> JobResult<Plan> {
    let mut fixed = scenario(env, None);
    fixed.scheme = Some("proposed".into());
    fixed.k = Some(1);
    fixed.lambda = lambda.or(fixed.lambda);
    let file = PlanFile {
        fixed,
        variables: vec![VariableSpec {
            name: "height".into(),
            bounds: bounds.to_vec(),
            log: Some(true),
        }],
        objective,
        constraints: Vec::new(),
        optimizer: OptimizerSpec {
            tolerance: Some(tolerance),
            scan_points: Some(scan),
            ..OptimizerSpec::default()
        },
        verify: VerifySpec {
            simulation: false,
            ..VerifySpec::default()
        },
    };
    Ok(Plan::new(file)?)
}

/// One network optimum: (height m, coverage, evaluations).
fn network_optimum(
    env: Environment,
    lambda: f64,
    search: (f64, usize),
) -> JobResult<(f64, f64, usize)> {
    let p = plan(
        env,
        Some(lambda),
        ObjectiveSpec {
            maximise: Some("coverage".into()),
            threshold_db: Some(THRESHOLD_DB),
            ..ObjectiveSpec::default()
        },
        HEIGHTS_M,
        search,
    )?;
    let o = design::optimize(p.problem(), p.options(), None)?;
    Ok((o.best.x[0], o.best.objective, o.evaluations.len()))
}

/// The single-UAV optimum of the same budget: (max path loss dB, height m, radius m).
fn single_optimum(env: Environment) -> JobResult<(f64, f64, f64)> {
    let base = scenario(env, None).resolve()?;
    let ch = base.network().channel();
    let noise = ch
        .noise()
        .ok_or("the channel figure's scenario has no link budget")?;
    let pl = noise.tx_power_dbm() - noise.noise_power_dbm() - THRESHOLD_DB;
    let p = plan(
        env,
        None,
        ObjectiveSpec {
            maximise: Some("coverage_radius".into()),
            max_path_loss_db: Some(pl),
            ..ObjectiveSpec::default()
        },
        SINGLE_HEIGHTS_M,
        (1e-9, 9),
    )?;
    let o = design::optimize(p.problem(), p.options(), None)?;
    Ok((pl, o.best.x[0], o.best.objective))
}

/// The elevation (degrees) from the mean nearest-UAV distance 1/(2√λ) of a Poisson field to a
/// UAV at height h: the network's counterpart of Al-Hourani's edge angle.
fn elevation_deg(h: f64, lambda_per_km2: f64) -> f64 {
    let r = 0.5 / (lambda_per_km2 * 1e-6).sqrt();
    h.atan2(r).to_degrees()
}

pub fn design(ctx: &Ctx) -> JobResult<JobReport> {
    let t0 = Instant::now();
    let dir = ctx.dir("design");
    let lambdas = densities(ctx.full);
    // (tolerance in the log-height coordinate, scan points): the quick run's 3e-3 is 1.6 % in
    // height over 5–1000 m, enough for the figure; the full run's 1e-4 is 0.05 %.
    let search = if ctx.full { (1e-4, 9) } else { (3e-3, 7) };
    let jobs: Vec<(Environment, f64)> = Environment::ALL
        .into_iter()
        .flat_map(|e| lambdas.iter().map(move |&l| (e, l)))
        .collect();
    // Each optimum is a pure function of its (environment, λ): computed in parallel, collected
    // in order, so the CSV does not depend on the thread count.
    let net: Vec<(f64, f64, usize)> = jobs
        .par_iter()
        .map(|&(e, l)| network_optimum(e, l, search).map_err(|err| err.to_string()))
        .collect::<Result<_, _>>()?;
    let single: Vec<(f64, f64, f64)> = Environment::ALL
        .into_iter()
        .map(single_optimum)
        .collect::<JobResult<_>>()?;
    let mut rows = Vec::new();
    for (&(env, l), &(hh, c, n)) in jobs.iter().zip(&net) {
        rows.push(vec![
            env.to_string(),
            f(l),
            f(hh),
            f(c),
            f(elevation_deg(hh, l)),
            n.to_string(),
        ]);
    }
    write_csv(
        &dir.join("network_optimum.csv"),
        &[
            "environment",
            "lambda_per_km2",
            "height_m",
            "coverage",
            "elevation_deg",
            "evaluations",
        ],
        rows,
    )?;
    let single_rows = Environment::ALL
        .iter()
        .zip(&single)
        .map(|(env, &(pl, hh, r))| {
            vec![
                env.to_string(),
                f(pl),
                f(hh),
                f(r),
                f(hh.atan2(r).to_degrees()),
                f(env.reported_optimal_elevation_deg()),
            ]
        })
        .collect::<Vec<_>>();
    write_csv(
        &dir.join("single_uav_optimum.csv"),
        &[
            "environment",
            "max_path_loss_db",
            "height_m",
            "radius_m",
            "elevation_deg",
            "reported_elevation_deg",
        ],
        single_rows,
    )?;
    let (lo, hi) = (lambdas[0], lambdas[lambdas.len() - 1]);
    let mut h_panel = Panel::new(
        "Coverage-optimal UAV altitude",
        Axis::new("density λ", "per km²").log(),
        Axis::new("altitude", "m").log(),
    );
    let mut a_panel = Panel::new(
        "Elevation of the optimum",
        Axis::new("density λ", "per km²").log(),
        Axis::new("elevation angle", "°"),
    );
    for (ei, env) in Environment::ALL.into_iter().enumerate() {
        let name = env.to_string();
        let pts: Vec<(f64, f64, f64)> = jobs
            .iter()
            .zip(&net)
            .filter(|((e, _), _)| *e == env)
            .map(|(&(_, l), &(hh, _, _))| (l, hh, elevation_deg(hh, l)))
            .collect();
        let src = |col: &str| {
            Source::new(
                "network_optimum.csv",
                &[("environment", &name)],
                &["lambda_per_km2", col],
            )
        };
        let (_, sh, sr) = single[ei];
        let single_src =
            |col: &str| Source::new("single_uav_optimum.csv", &[("environment", &name)], &[col]);
        h_panel = h_panel
            .with(
                Series::new(
                    format!("network, {env}"),
                    pts.iter().map(|p| (p.0, p.1)).collect(),
                    Style::solid(ei).with_marker(Marker::Circle),
                )
                .with_source(src("height_m")),
            )
            .with(
                Series::new(
                    format!("single UAV, {env}"),
                    vec![(lo, sh), (hi, sh)],
                    Style::dashed(ei),
                )
                .with_source(single_src("height_m")),
            );
        a_panel = a_panel
            .with(
                Series::new(
                    format!("network, {env}"),
                    pts.iter().map(|p| (p.0, p.2)).collect(),
                    Style::solid(ei).with_marker(Marker::Circle),
                )
                .with_source(src("elevation_deg")),
            )
            .with(
                Series::new(
                    format!("single UAV, {env}"),
                    vec![
                        (lo, sh.atan2(sr).to_degrees()),
                        (hi, sh.atan2(sr).to_degrees()),
                    ],
                    Style::dashed(ei),
                )
                .with_source(single_src("elevation_deg")),
            );
    }
    ctx.render(
        &Figure::row(
            vec![Chart::D2(h_panel), Chart::D2(a_panel)],
            (680, 500),
            Some("Solid: the altitude maximising P(SINR > 0 dB) of a network (k = 1, exact analysis); dashed: the single-UAV optimum (Al-Hourani 2014), same budget."),
        ),
        "design",
    )?;
    let body = report_body(&jobs, &net, &single, &lambdas);
    write_meta(
        &dir,
        &Meta {
            fig: "design",
            run_id: &ctx.run_id,
            parameters: serde_json::json!({
                "densities_per_km2": lambdas,
                "threshold_db": THRESHOLD_DB,
                "height_bounds_m": HEIGHTS_M,
                "tolerance": search.0,
                "scan_points": search.1,
                "scenario": scenario(Environment::Urban, None),
                "k": 1,
            }),
            seed: ctx.seed,
            drops: 0,
            analysis_variant: "exact",
            elapsed_s: t0.elapsed().as_secs_f64(),
            crate_version: env!("CARGO_PKG_VERSION"),
        },
    )?;
    Ok(JobReport {
        fig: "design",
        title: "Extension: network design — the coverage-optimal altitude (uavcomp optimize)"
            .into(),
        body,
    })
}

/// The report's table and its one sentence, which says only what these numbers carry.
fn report_body(
    jobs: &[(Environment, f64)],
    net: &[(f64, f64, usize)],
    single: &[(f64, f64, f64)],
    lambdas: &[f64],
) -> String {
    let mut body = String::from(
        "**Extension (not in the paper).** The altitude maximising P(SINR > 0 dB) for every UAV at one height (k = 1, the channel figure's link budget, exact analysis), found by `uavcomp optimize`'s machinery (scan + Brent), against the single-UAV optimum of Al-Hourani et al. (2014) for the same budget (largest coverage radius at a mean path loss of P_t − σ² − 0 dB), found by the same driver.\n\n![design](design/design.png)\n\n| environment | λ (/km²) | network optimum (m) | coverage there | elevation to 1/(2√λ) | single UAV (m) | its elevation |\n|---|---|---|---|---|---|---|\n",
    );
    for (ei, env) in Environment::ALL.into_iter().enumerate() {
        let (_, sh, sr) = single[ei];
        for (&(e, l), &(hh, c, _)) in jobs.iter().zip(net) {
            if e == env {
                let _ = writeln!(
                    body,
                    "| {env} | {} | {} | {} | {}° | {} | {}° |",
                    h(l, 3),
                    h(hh, 4),
                    h(c, 4),
                    h(elevation_deg(hh, l), 3),
                    h(sh, 4),
                    h(sh.atan2(sr).to_degrees(), 4)
                );
            }
        }
    }
    let (lo, hi) = (lambdas[0], lambdas[lambdas.len() - 1]);
    // Per environment: the altitudes in λ order, the elevations' range, the single link's.
    let mut ranges = Vec::new();
    let (mut spread, mut gap_lo, mut gap_hi, mut ratio, mut falls) =
        (0.0f64, f64::INFINITY, 0.0f64, 0.0f64, true);
    for (ei, env) in Environment::ALL.into_iter().enumerate() {
        let rows: Vec<(f64, f64)> = jobs
            .iter()
            .zip(net)
            .filter(|((e, _), _)| *e == env)
            .map(|(&(_, l), r)| (r.0, elevation_deg(r.0, l)))
            .collect();
        let (_, sh, sr) = single[ei];
        let single_angle = sh.atan2(sr).to_degrees();
        let a_min = rows.iter().map(|r| r.1).fold(f64::INFINITY, f64::min);
        let a_max = rows.iter().map(|r| r.1).fold(0.0, f64::max);
        falls &= rows.windows(2).all(|w| w[1].0 < w[0].0);
        spread = spread.max(a_max - a_min);
        gap_lo = gap_lo.min(single_angle - a_max);
        gap_hi = gap_hi.max(single_angle - a_min);
        ratio = rows.iter().map(|r| r.0 / sh).fold(ratio, f64::max);
        ranges.push(format!("{env} {}–{}°", h(a_min, 3), h(a_max, 3)));
    }
    let _ = writeln!(
        body,
        "\nWith interfering neighbours the coverage-optimal altitude is below the single link's — at most {} % of its environment's single-UAV altitude — and, as λ (and with it the interference) grows from {} to {} /km², it {} with an elevation to the mean nearest-UAV distance that moves by at most {}° ({}), {}–{}° below Al-Hourani's single-UAV angles.",
        h(100.0 * ratio, 2),
        h(lo, 3),
        h(hi, 3),
        if falls { "falls" } else { "changes" },
        h(spread, 2),
        ranges.join(", "),
        h(gap_lo, 2),
        h(gap_hi, 2)
    );
    body
}
