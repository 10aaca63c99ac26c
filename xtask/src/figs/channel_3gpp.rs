//! Extension (not in the paper): coverage at 0 dB vs a fixed UAV height under Al-Hourani's
//! urban channel and the 3GPP TR 36.777 UMa-AV and UMi-AV aerial channels (a handset at 1.5 m,
//! the same link budget), simulated with 95 % intervals and analysed where the exact route
//! answers; UMa-AV with its Table B-3 shadowing is simulated only (the analysis refuses
//! shadowing, named in REPORT.md).
//!
//! The simulations run as studies of the cli (`common::simulate_study`): per channel one study
//! with a `height` axis.

use super::channel_figs::{height_series, report_tail, status, write_height_csv};
use crate::common::{Ctx, JobReport, JobResult, Meta, f, floats, simulate_study, write_meta};
use output::plot::{Axis, Chart, Figure, Panel};
use std::fmt::Write as _;
use std::time::Instant;
use uavcomp::stochgeo::{Analysis, Network};
use uavcomp_cli::ScenarioArgs;
use uavcomp_cli::channel_args::ChannelArgs;

/// The link budget: transmit power (dBm), carrier (GHz), bandwidth (MHz), noise figure (dB) —
/// the channel figure's.
const BUDGET: (f64, f64, f64, f64) = (20.0, 2.0, 10.0, 7.0);

/// The handset height (m).
const HANDSET_M: f64 = 1.5;

/// The fixed heights (m): inside every 3GPP aerial range (22.5, 300] m.
const HEIGHTS: [f64; 7] = [30.0, 50.0, 70.0, 100.0, 150.0, 200.0, 300.0];

/// The curves: (label, environment key, shadowing on).
const CURVES: [(&str, &str, bool); 4] = [
    ("Al-Hourani urban", "urban", false),
    ("3GPP UMa-AV", "uma-av", false),
    ("3GPP UMi-AV", "umi-av", false),
    ("3GPP UMa-AV + shadowing", "uma-av", true),
];

/// The scenario of one curve (λ = 16 /km², the 4 nearest, 3 km disk, the budget above), every
/// UAV at `height` (m) if given (the study's `[fixed]` table leaves it to the `height` axis).
fn scenario(env: &str, shadowing: bool, height: Option<f64>) -> ScenarioArgs {
    let (p, fc, b, nf) = BUDGET;
    ScenarioArgs {
        lambda: Some(16.0),
        height,
        scheme: Some("proposed4".into()),
        channel: ChannelArgs {
            environment: Some(env.into()),
            tx_power_dbm: Some(p),
            frequency_ghz: Some(fc),
            bandwidth_mhz: Some(b),
            noise_figure_db: Some(nf),
            handset_height_m: Some(HANDSET_M),
            shadowing: shadowing.then(|| "on".into()),
            ..ChannelArgs::default()
        },
        ..ScenarioArgs::default()
    }
}

/// The network of [`scenario`], by the cli's one resolution path.
fn network(env: &str, shadowing: bool, height: f64) -> JobResult<Network> {
    Ok(scenario(env, shadowing, Some(height))
        .resolve()?
        .network()
        .clone())
}

pub fn channel_3gpp(ctx: &Ctx) -> JobResult<JobReport> {
    let t0 = Instant::now();
    let dir = ctx.dir("channel-3gpp");
    let drops = ctx.drops(4_000, 100_000);
    let mut rows = Vec::new();
    let mut series = Vec::new();
    let mut fails: Vec<String> = Vec::new();
    let mut studies = Vec::new();
    let mut body = String::from(
        "**Extension (not in the paper).** Coverage at 0 dB vs the UAV height (every UAV at the same height): Al-Hourani et al. (2014) urban against the 3GPP TR 36.777 UMa-AV and UMi-AV aerial channels (h_UT = the UAV's height, the handset at 1.5 m), SINR with 20 dBm, 2 GHz, 10 MHz, NF 7 dB; λ = 16 /km², k = 4 nearest, 3 km disk, m_LoS = 2, m_NLoS = 1. UMa-AV with its Table B-3 shadowing is simulated only.\n\n![channel-3gpp](channel-3gpp/channel_3gpp.png)\n\n| channel | max \\|sim − analysis\\| | best height (m), simulated | coverage there |\n|---|---|---|---|\n",
    );
    for (ci, (label, env, shadowing)) in CURVES.into_iter().enumerate() {
        let (study, est) = simulate_study(
            ctx,
            &format!("channel-3gpp-{ci}"),
            ScenarioArgs {
                thresholds_db: Some(vec![0.0]),
                drops: Some(drops),
                seed: Some(ctx.seed + 300 + ci as u64),
                ..scenario(env, shadowing, None)
            },
            vec![("height", floats(&HEIGHTS))],
        )?;
        studies.push(study);
        let (mut sim_pts, mut sim_ci, mut an_pts) = (Vec::new(), Vec::new(), Vec::new());
        let mut worst: Option<f64> = None;
        let mut best: Option<(f64, f64)> = None;
        for (&h, e) in HEIGHTS.iter().zip(&est) {
            let c = e.coverage()?[0];
            // An analysis that cannot answer is left out and named, never drawn.
            let a = match network(env, shadowing, h)?.coverage_probability(Analysis::Exact, &[1.0])
            {
                Ok(v) => Some(v[0]),
                Err(e) => {
                    fails.push(format!("{label}, height {h} m: {e}"));
                    None
                }
            };
            if let Some(a) = a {
                worst = Some(worst.unwrap_or(0.0).max((c.p - a).abs()));
                an_pts.push((h, a));
            }
            if best.is_none_or(|b| c.p > b.1) {
                best = Some((h, c.p));
            }
            rows.push(vec![
                label.to_string(),
                f(h),
                f(c.p),
                f(c.ci95),
                a.map_or(String::new(), f),
                status(a),
            ]);
            sim_pts.push((h, c.p));
            sim_ci.push((c.p - c.ci95, c.p + c.ci95));
        }
        series.extend(height_series(
            ("channel", label),
            ci,
            an_pts,
            sim_pts,
            sim_ci,
        ));
        let _ = writeln!(
            body,
            "| {label} | {} | {} | {} |",
            worst.map_or("—".into(), |w| format!("{w:.4}")),
            best.map_or("—".into(), |b| f(b.0)),
            best.map_or("—".into(), |b| format!("{:.4}", b.1)),
        );
    }
    report_tail(&mut body, &studies, &fails);
    write_height_csv(&dir, "channel", rows)?;
    let mut panel = Panel::new(
        "Coverage at 0 dB vs UAV height, handset at 1.5 m",
        Axis::new("UAV height", "m").log(),
        Axis::dimensionless("coverage probability").range(0.0, 1.02),
    );
    panel.series = series;
    ctx.render(
        &Figure::row(
            vec![Chart::D2(panel)],
            (760, 520),
            Some("Extension: Al-Hourani urban vs 3GPP TR 36.777; lines: exact analysis, markers: simulation (95 %)."),
        ),
        "channel_3gpp",
    )?;
    write_meta(
        &dir,
        &Meta {
            fig: "channel-3gpp",
            run_id: &ctx.run_id,
            parameters: serde_json::json!({
                "curves": CURVES.map(|(l, e, s)| serde_json::json!({"label": l, "environment": e, "shadowing": s})),
                "heights_m": HEIGHTS,
                "handset_height_m": HANDSET_M,
                "network": network("uma-av", false, HEIGHTS[0])?,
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
        fig: "channel-3gpp",
        title: "Extension: Al-Hourani urban vs 3GPP aerial channels".into(),
        body,
    })
}
