//! The serving swarm's links and communication (part of the `serving` job): outage durations
//! with time-correlated and with independent links, the impulses the tracking sends vs R₀
//! beside a continuous-communication baseline, and the model's switches on common drops.

use super::serving_figs::{
    LinksPart, Messages, TH0, contrast_name, diff, motion_style, pm, trajectories, variants_run,
    with_bars,
};
use crate::common::{Ctx, JobResult, f, write_csv};
use output::plot::{Axis, Chart, Figure, Marker, Panel, Series, Source, Style};
use std::fmt::Write as _;
use std::path::Path;

/// Short strategy names for a crowded legend.
const SHORT: [&str; 3] = ["hover", "re-selection", "tracking"];
use uavcomp::serving::{
    Blockage, CONTRASTS, Fading, Field, Interferers, Motion, ServingConfig, ServingEstimate,
    Strategy, outage::survival,
};
use uavcomp::stochgeo::{Channel, Environment, Network};

/// The independent-links model: fading and states redrawn every output interval `dt` (s).
fn independent(cfg: &ServingConfig, dt: f64) -> JobResult<ServingConfig> {
    Ok(cfg
        .to_builder()
        .fading(Fading::Block { coherence: dt })
        .blockage(Blockage::Independent)
        .build()?)
}

/// The survival P(D > d) of the complete outages of `s` at 0 dB as CSV rows under `scenario`
/// and as plot points; `None` without a complete outage.
fn outage_rows(
    est: &ServingEstimate,
    s: Strategy,
    scenario: &str,
    rows: &mut Vec<Vec<String>>,
) -> JobResult<Option<Vec<(f64, f64)>>> {
    let (hist, censored) = est.outage_durations(s, TH0)?;
    let Ok(sv) = survival(&hist) else {
        return Ok(None);
    };
    for (&(d, c), &(_, p)) in hist.iter().zip(&sv) {
        rows.push(vec![
            scenario.into(),
            s.name().into(),
            f(d),
            c.to_string(),
            censored.to_string(),
            f(p),
        ]);
    }
    // P(D > d) = 0 at the longest outage cannot be drawn on a log axis: it ends the curve.
    Ok(Some(sv.into_iter().filter(|q| q.1 > 0.0).collect()))
}

/// Outage durations, messages vs R₀ and vs speed, the model's switches: `outages.csv`,
/// `r0.csv`, `variants.csv` and `serving_links.png`; `zest` is the zigzag's estimate (the
/// paper's channel with correlated links), `messages` the speed sweep's impulse rates.
pub(super) fn serving_links(
    ctx: &Ctx,
    dir: &Path,
    zig: &ServingConfig,
    zest: &ServingEstimate,
    messages: &Messages,
) -> JobResult<LinksPart> {
    let dt = zig.output_interval();
    let drops = trajectories(ctx, 32, 1_000);
    // An urban LoS/NLoS channel along the zigzag, correlated and independent links on common
    // drops: the states' correlation over 50 m (5 s at 10 m/s) is what makes outages last.
    let urban_net = Network::builder()
        .channel(Channel::environment(Environment::Urban))
        .build()?;
    let urban = ServingConfig::builder(urban_net)
        .motion(zig.motion())
        .horizon(20.0)
        .output_interval(dt)
        .thresholds_db(zig.thresholds_db().to_vec())
        .build()?;
    let urban_v = variants_run(
        &[urban.clone(), independent(&urban, dt)?],
        drops,
        ctx.seed + 300,
        "urban: correlated vs independent links",
    )?;
    let mut orows = Vec::new();
    let mut outage_panel = Panel::new(
        "Outage durations at 0 dB along the zigzag",
        Axis::new("outage duration d", "s").log(),
        Axis::dimensionless("P(duration > d)").log(),
    );
    for (si, &s) in Strategy::ALL.iter().enumerate() {
        if let Some(p) = outage_rows(zest, s, "paper", &mut orows)? {
            outage_panel.series.push(
                Series::new(format!("{} (paper)", SHORT[si]), p, Style::solid(si)).with_source(
                    Source::new(
                        "outages.csv",
                        &[("scenario", "paper"), ("strategy", s.name())],
                        &["duration_s", "survival"],
                    ),
                ),
            );
        }
    }
    for (vi, name) in ["urban-correlated", "urban-independent"].iter().enumerate() {
        let est = &urban_v.estimates[vi];
        if let Some(p) = outage_rows(est, Strategy::Track, name, &mut orows)? {
            let label = if vi == 0 {
                "tracking (urban, correlated)"
            } else {
                "tracking (urban, independent)"
            };
            outage_panel.series.push(
                Series::new(label, p, Style::dashed(3 + vi).with_marker(Marker::Circle))
                    .with_source(Source::new(
                        "outages.csv",
                        &[("scenario", name), ("strategy", "track")],
                        &["duration_s", "survival"],
                    )),
            );
        }
    }
    write_csv(
        &dir.join("outages.csv"),
        &[
            "scenario",
            "strategy",
            "duration_s",
            "count",
            "censored",
            "survival",
        ],
        orows,
    )?;
    let mut outage_text = String::new();
    for (vi, name) in ["correlated", "independent"].iter().enumerate() {
        let e = &urban_v.estimates[vi];
        let (r, rci) = e.outage_rate(Strategy::Track)?[TH0];
        let (d, dci) = e.mean_outage_duration(Strategy::Track)?[TH0];
        let _ = write!(
            outage_text,
            "{name} links: {} outages/s lasting {} s on average; ",
            pm(r, rci, 3),
            pm(d, dci, 2)
        );
    }
    let (cd, cci) = urban_v.coverage_difference(1, Strategy::Track)?[TH0];
    // Messages vs R₀ (straight line at 10 m/s over 20 s) on common drops; R₀ = 0 acts at
    // every impulse instant, as a continuous law sampled every τ would communicate.
    let r0s = [0.0, 1e-6, 1e-4, 1e-2, 0.1, 1.0];
    let line = zig
        .to_builder()
        .motion(Motion::Straight { speed: 10.0 })
        .horizon(20.0)
        .output_interval(0.5)
        .build()?;
    let cfgs: Vec<ServingConfig> = r0s
        .iter()
        .map(|&r| line.to_builder().r0(r).build())
        .collect::<Result<_, _>>()?;
    let rv = variants_run(
        &cfgs,
        trajectories(ctx, 48, 1_000),
        ctx.seed + 310,
        "R₀ sweep",
    )?;
    let baseline = 1.0 / zig.tau();
    let (mut rrows, mut msg) = (Vec::new(), Vec::new());
    let mut r0_table = String::from(
        "| R₀ (m) | impulses/s | tracking coverage at 0 dB | − the R₀ = 0 coverage (paired) |\n|---|---|---|---|\n",
    );
    for (vi, &r0) in r0s.iter().enumerate() {
        let e = &rv.estimates[vi];
        let (ir, ici) = e.impulse_rate(Strategy::Track)?;
        let (p, ci) = e.time_averaged_coverage(Strategy::Track)?[TH0];
        let (d, dci) = if vi == 0 {
            (0.0, 0.0)
        } else {
            rv.coverage_difference(vi, Strategy::Track)?[TH0]
        };
        rrows.push(vec![
            f(r0),
            f(ir),
            f(ici),
            f(p),
            f(ci),
            f(d),
            f(dci),
            f(baseline),
        ]);
        if vi > 0 {
            msg.push((r0, ir, ici));
        }
        let dtext = if vi == 0 { "—".into() } else { diff(d, dci) };
        let _ = writeln!(
            r0_table,
            "| {r0} | {} | {} | {dtext} |",
            pm(ir, ici, 1),
            pm(p, ci, 3)
        );
    }
    write_csv(
        &dir.join("r0.csv"),
        &[
            "r0_m",
            "impulses_per_s",
            "impulses_per_s_ci95",
            "coverage0",
            "ci95",
            "difference0",
            "difference_ci95",
            "continuous_per_s",
        ],
        rrows,
    )?;
    let (x0, x1) = (r0s[1] / 2.0, r0s[r0s.len() - 1] * 2.0);
    let r0_panel = Panel::new(
        format!("Messages of the tracking vs R₀ (continuous: {baseline:.0} /s)"),
        Axis::new("radius R₀ of Q₀", "m").log(),
        Axis::new("impulses per second", "1/s"),
    )
    .with(with_bars(
        "impulsive tracking".into(),
        &msg,
        Style::solid(2).with_marker(Marker::Circle),
        Source::new("r0.csv", &[], &["r0_m", "impulses_per_s"]),
    ))
    .with(
        Series::new(
            "continuous communication (every τ)",
            vec![(x0, baseline), (x1, baseline)],
            Style::dashed(7),
        )
        .with_source(Source::new("r0.csv", &[], &["continuous_per_s"])),
    );
    let mut speed_panel = Panel::new(
        "Messages of the tracking vs the user's speed",
        Axis::new("user speed", "m/s"),
        Axis::new("impulses per second", "1/s"),
    );
    for (mi, (name, pts)) in messages.iter().enumerate() {
        speed_panel.series.push(with_bars(
            format!("impulsive tracking ({name})"),
            pts,
            motion_style(2, mi == 0),
            Source::new(
                "speed.csv",
                &[("motion", name), ("strategy", "track")],
                &["speed_mps", "impulses_per_s"],
            ),
        ));
    }
    let vmax = messages
        .iter()
        .flat_map(|m| m.1.iter().map(|q| q.0))
        .fold(0.0f64, f64::max);
    speed_panel.series.push(
        Series::new(
            "continuous communication (every τ)",
            vec![(0.0, baseline), (vmax, baseline)],
            Style::dashed(7),
        )
        .with_source(Source::new("r0.csv", &[], &["continuous_per_s"])),
    );
    ctx.render(
        &Figure::row(
            vec![Chart::D2(outage_panel), Chart::D2(r0_panel), Chart::D2(speed_panel)],
            (560, 460),
            Some("Extension (not in the paper): outage durations; the tracking's messages vs R₀ and vs the user's speed, beside continuous communication."),
        ),
        "serving_links",
    )?;
    // The model's switches along the zigzag (paper's channel, 20 s), on common drops.
    let short = zig.to_builder().horizon(20.0).build()?;
    let variants = [
        ("default", short.clone()),
        ("independent links", independent(&short, dt)?),
        (
            "disk at the start",
            short.to_builder().field(Field::StartDisk).build()?,
        ),
        (
            "interferers walk (10 m/s, 200 m)",
            short
                .to_builder()
                .interferers(Interferers::RandomWaypoint {
                    speed: 10.0,
                    radius: 200.0,
                })
                .build()?,
        ),
    ];
    let cfgs: Vec<ServingConfig> = variants.iter().map(|v| v.1.clone()).collect();
    let vv = variants_run(&cfgs, drops, ctx.seed + 320, "model switches")?;
    let mut vrows = Vec::new();
    let mut vtable = String::from(
        "| variant (zigzag, 20 s) | hover | re-selection | tracking |\n|---|---|---|---|\n",
    );
    for (vi, (name, _)) in variants.iter().enumerate() {
        let mut cells = Vec::new();
        for s in Strategy::ALL {
            let (p, ci) = vv.estimates[vi].time_averaged_coverage(s)?[TH0];
            let (d, dci) = if vi == 0 {
                (0.0, 0.0)
            } else {
                vv.coverage_difference(vi, s)?[TH0]
            };
            vrows.push(vec![
                (*name).into(),
                s.name().into(),
                f(p),
                f(ci),
                f(d),
                f(dci),
            ]);
            cells.push(if vi == 0 {
                pm(p, ci, 3)
            } else {
                format!("{} (− default: {})", pm(p, ci, 3), diff(d, dci))
            });
        }
        let _ = writeln!(vtable, "| {name} | {} |", cells.join(" | "));
    }
    write_csv(
        &dir.join("variants.csv"),
        &[
            "variant",
            "strategy",
            "coverage0",
            "ci95",
            "difference0",
            "ci95_difference",
        ],
        vrows,
    )?;
    let names: Vec<String> = CONTRASTS
        .iter()
        .map(|&(a, b)| contrast_name(a, b))
        .collect();
    let body = format!(
        "![outages and communication](serving/serving_links.png)\n\n**Outages.** Along the zigzag with the paper's channel the fading decorrelates within ≈ 6 ms (2 GHz, 10 m/s: ρ² = {:.3} per 0.1 s step), so outage durations are set by the geometry. With an urban LoS/NLoS channel (Al-Hourani) and the tracking swarm, {drops} drops, 20 s: {}; the paired difference of the time-averaged coverage (independent − correlated) is {} — the correlation changes how long outages last, not how often the user is covered (the marginal law is the same).\n\n**Communication** (straight line at 10 m/s, 20 s, common drops): a continuous-communication law sampled every τ = {} s sends {:.0} messages per second; the impulsive tracking sends\n\n{r0_table}\n**The model's switches** (paper's channel, zigzag at 10 m/s over 20 s, {drops} common drops; differences paired against the default row):\n\n{vtable}\nPaired differences of the zigzag estimate in 1 s windows in `window_differences.csv`: {}.\n",
        zig.power_correlation().unwrap_or(0.0),
        outage_text.trim_end_matches("; "),
        diff(cd, cci),
        zig.tau(),
        baseline,
        names.join(", "),
    );
    Ok(LinksPart {
        body,
        parameters: serde_json::json!({
            "urban_drops": drops, "urban_horizon_s": 20.0,
            "r0_m": r0s, "r0_motion": "straight 10 m/s, 20 s, dt 0.5 s",
            "variants": variants.iter().map(|v| v.0).collect::<Vec<_>>(),
        }),
    })
}
