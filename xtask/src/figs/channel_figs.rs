//! Extension (not in the paper): coverage under the Al-Hourani LoS/NLoS environments
//! with thermal noise — vs the SINR threshold, and at 0 dB vs a fixed UAV height.
//!
//! The simulations run as studies of the cli (`common::simulate_study`, the `uavcomp study`
//! path): per environment one point over the thresholds, and a `height` axis at 0 dB.

use crate::common::{
    Ctx, JobReport, JobResult, Meta, db_to_lin, f, floats, simulate_study, thresholds_db,
    write_csv, write_meta,
};
use output::plot::{Axis, Chart, Figure, Marker, Panel, Series, Source, Style};
use std::fmt::Write as _;
use std::time::Instant;
use uavcomp::stochgeo::{Analysis, Environment, Network, Noise};
use uavcomp_cli::ScenarioArgs;
use uavcomp_cli::channel_args::ChannelArgs;

/// The link budget of the figure: transmit power (dBm), carrier (GHz), bandwidth (MHz), noise
/// figure (dB).
const BUDGET: (f64, f64, f64, f64) = (20.0, 2.0, 10.0, 7.0);

/// The link budget as the model's `Noise` (for meta.json).
fn noise() -> JobResult<Noise> {
    let (p, fc, b, nf) = BUDGET;
    Ok(Noise::new(p, fc * 1e9, b * 1e6, nf)?)
}

/// The figure's scenario in `env` (λ = 16 /km², the 4 nearest, the link budget above), every UAV
/// at `height` (m) if given, else the paper's U(50, 300) m: the study's `[fixed]` table, and,
/// resolved, the network the analysis evaluates — so analysis and simulation share one model.
pub(super) fn scenario(env: Environment, height: Option<f64>) -> ScenarioArgs {
    let (p, fc, b, nf) = BUDGET;
    ScenarioArgs {
        lambda: Some(16.0),
        height,
        scheme: Some("proposed4".into()),
        channel: ChannelArgs {
            environment: Some(env.to_string()),
            tx_power_dbm: Some(p),
            frequency_ghz: Some(fc),
            bandwidth_mhz: Some(b),
            noise_figure_db: Some(nf),
            ..ChannelArgs::default()
        },
        ..ScenarioArgs::default()
    }
}

/// The network of [`scenario`], validated by the cli's one resolution path.
fn network(env: Environment, height: Option<f64>) -> JobResult<Network> {
    Ok(scenario(env, height).resolve()?.network().clone())
}

/// The CSV's `analysis_status` of a row: "ok", or "refused" (a typed error, named in REPORT.md;
/// the analysis cell is then empty and no line is drawn through it).
fn status(a: Option<f64>) -> String {
    if a.is_some() { "ok" } else { "refused" }.into()
}

/// The fixed heights of the height sweep (m).
const HEIGHTS: [f64; 11] = [
    20.0, 40.0, 70.0, 100.0, 150.0, 200.0, 300.0, 400.0, 600.0, 800.0, 1000.0,
];

pub fn channel(ctx: &Ctx) -> JobResult<JobReport> {
    let t0 = Instant::now();
    let dir = ctx.dir("channel");
    let th = thresholds_db();
    let lin: Vec<f64> = th.iter().map(|&t| db_to_lin(t)).collect();
    let drops = ctx.drops(20_000, 400_000);
    let h_drops = ctx.drops(5_000, 100_000);
    let mut rows = Vec::new();
    let mut h_rows = Vec::new();
    let (mut cov_series, mut h_series) = (Vec::new(), Vec::new());
    let mut fails: Vec<String> = Vec::new();
    let mut body = String::from(
        "**Extension (not in the paper).** Al-Hourani et al. (2014) LoS/NLoS environments, SINR with 20 dBm, 2 GHz, 10 MHz, NF 7 dB; λ = 16 /km², k = 4 nearest, 3 km disk, m_LoS = 2, m_NLoS = 1, α = 2 (free space + excess loss). Left: heights U(50, 300) m. Right: every UAV at the same height.\n\n![channel](channel/channel.png)\n\n| environment | max \\|sim − analysis\\| vs threshold | best height (m) | coverage there |\n|---|---|---|---|\n",
    );
    let mut studies = Vec::new();
    for (ei, env) in Environment::ALL.into_iter().enumerate() {
        let net = network(env, None)?;
        let (study, est) = simulate_study(
            ctx,
            &format!("channel-{env}"),
            ScenarioArgs {
                thresholds_db: Some(th.clone()),
                drops: Some(drops),
                seed: Some(ctx.seed + ei as u64),
                ..scenario(env, None)
            },
            Vec::new(),
        )?;
        studies.push(study);
        let est = &est[0];
        // An analysis that cannot reach its accuracy is left out and named, never drawn wrong.
        let anal = match net.coverage_probability(Analysis::Exact, &lin) {
            Ok(a) => Some(a),
            Err(e) => {
                fails.push(format!("{env}, coverage vs threshold: {e}"));
                None
            }
        };
        let cov = est.coverage()?;
        let mut worst: Option<f64> = None;
        for (i, c) in cov.iter().enumerate() {
            let a = anal.as_ref().map(|a| a[i]);
            if let Some(a) = a {
                worst = Some(worst.unwrap_or(0.0).max((c.p - a).abs()));
            }
            rows.push(vec![
                env.to_string(),
                f(c.threshold_db),
                f(c.p),
                f(c.ci95),
                a.map_or(String::new(), f),
                status(a),
            ]);
        }
        let name = env.to_string();
        if let Some(anal) = anal {
            cov_series.push(
                Series::new(
                    format!("Anal. {env}"),
                    th.iter().copied().zip(anal).collect(),
                    Style::solid(ei),
                )
                .with_source(Source::new(
                    "coverage.csv",
                    &[("environment", &name), ("analysis_status", "ok")],
                    &["threshold_db", "analysis"],
                )),
            );
        }
        cov_series.push(
            Series::new(
                format!("Sim. {env}"),
                cov.iter().map(|c| (c.threshold_db, c.p)).collect(),
                Style::markers(ei, Marker::Circle),
            )
            .with_errors(cov.iter().map(|c| (c.p - c.ci95, c.p + c.ci95)).collect())
            .with_source(Source::new(
                "coverage.csv",
                &[("environment", &name)],
                &["threshold_db", "sim"],
            )),
        );
        let mut best: Option<(f64, f64)> = None;
        let (mut sim_pts, mut an_pts, mut sim_ci) = (Vec::new(), Vec::new(), Vec::new());
        // The height sweep: one study with a `height` axis (every UAV at that height), one seed
        // for all its points (before the studies: a seed per height).
        let (study, h_est) = simulate_study(
            ctx,
            &format!("channel-{env}-height"),
            ScenarioArgs {
                thresholds_db: Some(vec![0.0]),
                drops: Some(h_drops),
                seed: Some(ctx.seed + 100 * (ei as u64 + 1)),
                ..scenario(env, None)
            },
            vec![("height", floats(&HEIGHTS))],
        )?;
        studies.push(study);
        for (&h, e) in HEIGHTS.iter().zip(&h_est) {
            let net = network(env, Some(h))?;
            let c = e.coverage()?[0];
            let a = match net.coverage_probability(Analysis::Exact, &[1.0]) {
                Ok(v) => Some(v[0]),
                Err(e) => {
                    fails.push(format!("{env}, height {h} m: {e}"));
                    None
                }
            };
            if let Some(a) = a {
                if best.is_none_or(|b| a > b.1) {
                    best = Some((h, a));
                }
                an_pts.push((h, a));
            }
            h_rows.push(vec![
                env.to_string(),
                f(h),
                f(c.p),
                f(c.ci95),
                a.map_or(String::new(), f),
                status(a),
            ]);
            sim_pts.push((h, c.p));
            sim_ci.push((c.p - c.ci95, c.p + c.ci95));
        }
        if !an_pts.is_empty() {
            h_series.push(
                Series::new(format!("Anal. {env}"), an_pts, Style::solid(ei)).with_source(
                    Source::new(
                        "coverage_vs_height.csv",
                        &[("environment", &name), ("analysis_status", "ok")],
                        &["height_m", "analysis"],
                    ),
                ),
            );
        }
        h_series.push(
            Series::new(
                format!("Sim. {env}"),
                sim_pts,
                Style::markers(ei, Marker::Circle),
            )
            .with_errors(sim_ci)
            .with_source(Source::new(
                "coverage_vs_height.csv",
                &[("environment", &name)],
                &["height_m", "sim"],
            )),
        );
        let _ = writeln!(
            body,
            "| {env} | {} | {} | {} |",
            worst.map_or("—".into(), |w| format!("{w:.4}")),
            best.map_or("—".into(), |b| f(b.0)),
            best.map_or("—".into(), |b| format!("{:.4}", b.1)),
        );
    }
    let _ = writeln!(
        body,
        "\nThe simulations ran as studies of the cli (`uavcomp study`, checkpointed, resumed by a rerun): {}.",
        studies
            .iter()
            .map(|s| format!("`{s}`"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    if !fails.is_empty() {
        let _ = writeln!(
            body,
            "\nAnalysis left out (typed errors, not drawn):\n{}",
            fails
                .iter()
                .map(|x| format!("- {x}"))
                .collect::<Vec<_>>()
                .join("\n")
        );
    }
    write_csv(
        &dir.join("coverage.csv"),
        &[
            "environment",
            "threshold_db",
            "sim",
            "sim_ci95",
            "analysis",
            "analysis_status",
        ],
        rows,
    )?;
    write_csv(
        &dir.join("coverage_vs_height.csv"),
        &[
            "environment",
            "height_m",
            "sim",
            "sim_ci95",
            "analysis",
            "analysis_status",
        ],
        h_rows,
    )?;
    let mut cov_panel = Panel::new(
        "Coverage, LoS/NLoS + noise (λ = 16 /km²)",
        Axis::new("SINR threshold", "dB"),
        Axis::dimensionless("coverage probability").range(0.0, 1.02),
    );
    cov_panel.series = cov_series;
    let mut h_panel = Panel::new(
        "Coverage at 0 dB vs UAV height",
        Axis::new("UAV height", "m").log(),
        Axis::dimensionless("coverage probability").range(0.0, 1.02),
    );
    h_panel.series = h_series;
    ctx.render(
        &Figure::row(
            vec![Chart::D2(cov_panel), Chart::D2(h_panel)],
            (680, 500),
            Some("Extension (not in the paper): Al-Hourani LoS/NLoS environments with thermal noise; lines: exact analysis, markers: simulation (95 % intervals)."),
        ),
        "channel",
    )?;
    write_meta(
        &dir,
        &Meta {
            fig: "channel",
            run_id: &ctx.run_id,
            parameters: serde_json::json!({
                "environments": Environment::ALL.map(|e| e.to_string()),
                "noise": noise()?,
                "thresholds_db": th,
                "heights_m": HEIGHTS,
                "height_sweep_drops": h_drops,
                "network": network(Environment::Urban, None)?,
                "studies": studies,
            }),
            seed: ctx.seed,
            drops,
            analysis_variant: "exact",
            elapsed_s: t0.elapsed().as_secs_f64(),
            crate_version: env!("CARGO_PKG_VERSION"),
        },
    )?;
    Ok(JobReport {
        fig: "channel",
        title: "Extension: LoS/NLoS environments with noise".into(),
        body,
    })
}
