//! Extension (not a figure of the paper): the tracking swarm serving a moving user, with
//! time-correlated links, a disk that follows the user, 95 % bands on every curve and paired
//! intervals on every difference quoted.

use crate::common::{Ctx, JobReport, JobResult, Meta, Progress, f, write_csv, write_meta};
use output::plot::{Axis, Chart, Figure, Marker, Panel, Series, Source, Style};
use std::fmt::Write as _;
use std::time::Instant;
use uavcomp::serving::{
    self, CONTRASTS, Motion, ServingConfig, ServingEstimate, Strategy, Variants,
};
use uavcomp::stochgeo::Network;

pub(super) const LABELS: [&str; 3] = ["no tracking (hover)", "re-selection", "impulsive tracking"];

/// The columns of `trace.csv` holding each strategy's SIR (dB), in [`Strategy::ALL`]'s order.
const SIR_COLUMNS: [&str; 3] = ["sir_hover_db", "sir_reselect_db", "sir_track_db"];

/// Index of the 0 dB threshold in the figures' thresholds (−5, 0, 5 dB).
pub(super) const TH0: usize = 1;

/// A contrast's CSV name, e.g. `track-hover`.
pub(super) fn contrast_name(a: Strategy, b: Strategy) -> String {
    format!("{}-{}", a.name(), b.name())
}

/// `x ± ci` for a report, with `digits` decimals.
pub(super) fn pm(x: f64, ci: f64, digits: usize) -> String {
    format!("{x:.digits$} ± {ci:.digits$}")
}

/// A paired difference for a report: `+d ± ci`, and whether its 95 % interval excludes 0.
pub(super) fn diff(d: f64, ci: f64) -> String {
    let sig = if d == 0.0 && ci == 0.0 {
        " (identical on every drop)"
    } else if d.abs() > ci {
        ""
    } else {
        " (interval contains 0)"
    };
    format!("{d:+.3} ± {ci:.3}{sig}")
}

pub(super) fn variants_run(
    cfgs: &[ServingConfig],
    drops: u64,
    seed: u64,
    what: &str,
) -> JobResult<Variants> {
    let p = Progress::new("serving", what, drops);
    let v = serving::run_variants(cfgs, drops, seed, &|d, _| p.set(d))?;
    p.finish();
    Ok(v)
}

/// One scenario's estimate (`variants_run` with one variant).
fn serving_run(
    cfg: &ServingConfig,
    drops: u64,
    seed: u64,
    what: &str,
) -> JobResult<ServingEstimate> {
    Ok(variants_run(std::slice::from_ref(cfg), drops, seed, what)?
        .estimates
        .remove(0))
}

/// Trajectories for one time-domain Monte Carlo curve: the quick or full budget, or `--drops`/64
/// (at least 16) — one trajectory is 40–400 SIR evaluations and a tracking simulation, so
/// `--drops` (sized for single-snapshot drops) is scaled down.
pub(super) fn trajectories(ctx: &Ctx, quick: u64, full: u64) -> u64 {
    match ctx.drops {
        Some(d) => (d / 64).max(16),
        None if ctx.full => full,
        None => quick,
    }
}

/// A thin grey vertical line at t (s): the user's turns (unlabelled, so outside the legend).
fn vline(t: f64, lo: f64, hi: f64) -> Series {
    Series::new("", vec![(t, lo), (t, hi)], Style::dotted(7).with_width(1))
}

/// A series of points (x, y) with 95 % error bars y ± ci from `pts` = (x, y, ci).
pub(super) fn with_bars(
    label: String,
    pts: &[(f64, f64, f64)],
    style: Style,
    source: Source,
) -> Series {
    Series::new(label, pts.iter().map(|q| (q.0, q.1)).collect(), style)
        .with_errors(pts.iter().map(|q| (q.1 - q.2, q.1 + q.2)).collect())
        .with_source(source)
}

/// The style of colour `c` for the first motion (solid) and the second (dashed, circles).
pub(super) fn motion_style(c: usize, first: bool) -> Style {
    if first {
        Style::solid(c)
    } else {
        Style::dashed(c).with_marker(Marker::Circle)
    }
}

/// The two bounds of a 95 % band as thin dotted lines of colour `c` (unlabelled), traced to
/// `columns` (x, low, high) of `file` rows matching `filter`.
pub(super) fn band(
    c: usize,
    pts: &[(f64, f64, f64)],
    file: &str,
    filter: &[(&str, &str)],
    cols: [&str; 3],
) -> [Series; 2] {
    let line = |i: usize| {
        Series::new(
            "",
            pts.iter()
                .map(|p| (p.0, if i == 0 { p.1 } else { p.2 }))
                .collect(),
            Style::dotted(c).with_width(1),
        )
        .with_source(Source::new(file, filter, &[cols[0], cols[1 + i]]))
    };
    [line(0), line(1)]
}

/// The scenario of the figures: the paper's network and the zigzag at 10 m/s, with the
/// serving crate's defaults for the links (Gauss–Markov fading at 2 GHz, blockage correlated
/// over 50 m), the disk following the user and hovering interferers.
fn zigzag(net: &Network) -> JobResult<ServingConfig> {
    Ok(ServingConfig::builder(net.clone())
        .motion(Motion::Zigzag { speed: 10.0 })
        .horizon(40.0)
        .output_interval(0.1)
        .thresholds_db(vec![-5.0, 0.0, 5.0])
        .build()?)
}

/// What the links part gives the report and the metadata.
pub(super) struct LinksPart {
    pub(super) body: String,
    pub(super) parameters: serde_json::Value,
}

/// The tracking's impulses per second vs the user's speed, per motion: (name, (speed m/s,
/// impulses/s, 95 % half-width)).
pub(super) type Messages = Vec<(&'static str, Vec<(f64, f64, f64)>)>;

/// What the sweeps give the report and the links figure.
struct Sweeps {
    table: String,
    tau_table: String,
    drops: u64,
    messages: Messages,
}

/// What the zigzag part gives the report.
struct ZigzagPart {
    est: ServingEstimate,
    drops: u64,
    draws: usize,
}

/// One drop's trace and the Monte Carlo over time along the zigzag: `trace.csv`,
/// `over_time.csv`, `differences_over_time.csv` and `serving_time.png`.
fn over_time(ctx: &Ctx, dir: &std::path::Path, zig: &ServingConfig) -> JobResult<ZigzagPart> {
    let draws = if ctx.full { 512 } else { 32 };
    let tr = serving::trace(zig, ctx.seed, draws)?;
    let times = zig.times().to_vec();
    let db = |x: f64| 10.0 * x.log10();
    let mut header = vec!["t_s", "ue_x_m", "ue_y_m"];
    header.extend(SIR_COLUMNS);
    header.extend([
        "pcond0_hover",
        "pcond0_reselect",
        "pcond0_track",
        "leader_gain_db",
    ]);
    write_csv(
        &dir.join("trace.csv"),
        &header,
        times.iter().enumerate().map(|(j, &t)| {
            let mut r = vec![f(t), f(tr.ue[j][0]), f(tr.ue[j][1])];
            r.extend((0..3).map(|s| f(db(tr.sir[s][j]))));
            r.extend((0..3).map(|s| f(tr.conditional[s][j][TH0])));
            r.push(f(db(tr.leader_gain[j])));
            r
        }),
    )?;
    let drops = trajectories(ctx, 64, 2_000);
    let est = serving_run(zig, drops, ctx.seed + 1, "zigzag over time")?;
    let cov: Vec<Vec<Vec<_>>> = Strategy::ALL
        .iter()
        .map(|&s| est.coverage_over_time(s))
        .collect::<Result<_, _>>()?;
    let rates: Vec<Option<Vec<f64>>> = Strategy::ALL
        .iter()
        .map(|&s| est.rate_over_time(s).ok())
        .collect();
    let th = est.thresholds_db.clone();
    let mut rows = Vec::new();
    for (si, s) in Strategy::ALL.iter().enumerate() {
        for (j, &t) in times.iter().enumerate() {
            for (i, &g) in th.iter().enumerate() {
                let w = cov[si][j][i];
                let rate = rates[si].as_ref().map_or(f64::NAN, |r| r[j]);
                rows.push(vec![
                    f(t),
                    s.name().into(),
                    f(g),
                    f(w.p),
                    f(w.ci95),
                    f(w.centre - w.ci95),
                    f(w.centre + w.ci95),
                    f(rate),
                ]);
            }
        }
    }
    write_csv(
        &dir.join("over_time.csv"),
        &[
            "t_s",
            "strategy",
            "threshold_db",
            "coverage",
            "ci95",
            "ci_lo",
            "ci_hi",
            "rate_nats",
        ],
        rows,
    )?;
    // Coverage and paired differences averaged over windows (1 s): per-drop fractions, CLT
    // bands over drops.
    let mids: Vec<f64> = est.windows.iter().map(|w| 0.5 * (w.0 + w.1)).collect();
    let wcov: Vec<Vec<Vec<(f64, f64)>>> = Strategy::ALL
        .iter()
        .map(|&s| est.windowed_coverage(s))
        .collect::<Result<_, _>>()?;
    let mut wrows = Vec::new();
    for (si, s) in Strategy::ALL.iter().enumerate() {
        for (w, &(a, b)) in est.windows.iter().enumerate() {
            for (i, &g) in th.iter().enumerate() {
                let (p, ci) = wcov[si][w][i];
                wrows.push(vec![
                    f(a),
                    f(b),
                    f(mids[w]),
                    s.name().into(),
                    f(g),
                    f(p),
                    f(ci),
                    f(p - ci),
                    f(p + ci),
                ]);
            }
        }
    }
    write_csv(
        &dir.join("windows.csv"),
        &[
            "window_start_s",
            "window_end_s",
            "t_mid_s",
            "strategy",
            "threshold_db",
            "coverage",
            "ci95",
            "ci_lo",
            "ci_hi",
        ],
        wrows,
    )?;
    let mut drows = Vec::new();
    let mut dpts: Vec<Vec<(f64, f64, f64, f64)>> = Vec::new();
    for &(a, b) in &CONTRASTS {
        let d = est.windowed_difference(a, b)?;
        let name = contrast_name(a, b);
        let mut pts = Vec::new();
        for (w, &t) in mids.iter().enumerate() {
            for (i, &g) in th.iter().enumerate() {
                let (x, ci) = d[w][i];
                drows.push(vec![
                    f(t),
                    name.clone(),
                    f(g),
                    f(x),
                    f(ci),
                    f(x - ci),
                    f(x + ci),
                ]);
                if i == TH0 {
                    pts.push((t, x, x - ci, x + ci));
                }
            }
        }
        dpts.push(pts);
    }
    write_csv(
        &dir.join("window_differences.csv"),
        &[
            "t_mid_s",
            "contrast",
            "threshold_db",
            "difference",
            "ci95",
            "ci_lo",
            "ci_hi",
        ],
        drows,
    )?;
    let th0 = f(th[TH0]);
    let mut sir_panel = Panel::new(
        "One drop along the zigzag (10 m/s): SIR",
        Axis::new("time t", "s"),
        Axis::new("SIR", "dB"),
    );
    let win = est.windows.first().map_or(0.0, |w| w.1 - w.0);
    let mut cov_panel = Panel::new(
        format!("P(SIR > 0 dB) in {win} s windows, {drops} drops, 95 % bands"),
        Axis::new("time t", "s"),
        Axis::dimensionless("coverage at 0 dB").range(0.0, 1.05),
    );
    let (dlo, dhi) = dpts
        .iter()
        .take(2)
        .flatten()
        .fold((0.0f64, 0.0f64), |(a, b), q| (a.min(q.2), b.max(q.3)));
    let mut diff_panel = Panel::new(
        "Paired differences at 0 dB, 95 % bands",
        Axis::new("time t", "s"),
        Axis::dimensionless("coverage difference")
            .range((dlo * 10.0).floor() / 10.0, (dhi * 10.0).ceil() / 10.0),
    );
    for s in 0..3 {
        sir_panel.series.push(
            Series::new(
                LABELS[s],
                times
                    .iter()
                    .zip(&tr.sir[s])
                    .map(|(&t, &x)| (t, db(x).clamp(-40.0, 60.0)))
                    .collect(),
                Style::solid(s).with_width(1),
            )
            .with_source(Source::new("trace.csv", &[], &["t_s", SIR_COLUMNS[s]])),
        );
        let filter = [
            ("strategy", Strategy::ALL[s].name()),
            ("threshold_db", th0.as_str()),
        ];
        cov_panel.series.push(
            Series::new(
                LABELS[s],
                mids.iter()
                    .zip(&wcov[s])
                    .map(|(&t, c)| (t, c[TH0].0))
                    .collect(),
                Style::solid(s),
            )
            .with_source(Source::new(
                "windows.csv",
                &filter,
                &["t_mid_s", "coverage"],
            )),
        );
        let pts: Vec<(f64, f64, f64)> = mids
            .iter()
            .zip(&wcov[s])
            .map(|(&t, c)| (t, c[TH0].0 - c[TH0].1, c[TH0].0 + c[TH0].1))
            .collect();
        cov_panel.series.extend(band(
            s,
            &pts,
            "windows.csv",
            &filter,
            ["t_mid_s", "ci_lo", "ci_hi"],
        ));
    }
    for (ci, (&(a, b), pts)) in CONTRASTS.iter().zip(&dpts).enumerate().take(2) {
        let name = contrast_name(a, b);
        let filter = [("contrast", name.as_str()), ("threshold_db", th0.as_str())];
        diff_panel.series.push(
            Series::new(
                format!("{} − {}", LABELS[a as usize], LABELS[b as usize]),
                pts.iter().map(|q| (q.0, q.1)).collect(),
                Style::solid(3 + ci),
            )
            .with_source(Source::new(
                "window_differences.csv",
                &filter,
                &["t_mid_s", "difference"],
            )),
        );
        let bounds: Vec<(f64, f64, f64)> = pts.iter().map(|q| (q.0, q.2, q.3)).collect();
        diff_panel.series.extend(band(
            3 + ci,
            &bounds,
            "window_differences.csv",
            &filter,
            ["t_mid_s", "ci_lo", "ci_hi"],
        ));
    }
    diff_panel.series.push(Series::new(
        "",
        vec![(0.0, 0.0), (zig.horizon(), 0.0)],
        Style::dotted(7).with_width(1),
    ));
    let (lo, hi) = sir_panel
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
            (a.min(y), b.max(y))
        });
    for t in [20.0, 25.0] {
        sir_panel.series.push(vline(t, lo, hi));
        cov_panel.series.push(vline(t, 0.0, 1.0));
    }
    ctx.render(
        &Figure::row(
            vec![Chart::D2(sir_panel), Chart::D2(cov_panel), Chart::D2(diff_panel)],
            (560, 460),
            Some("Extension (not in the paper): the tracking swarm as the user's CoMP set; time-correlated links, the disk follows the user."),
        ),
        "serving_time",
    )?;
    Ok(ZigzagPart { est, drops, draws })
}

/// Time-averaged coverage, paired differences and rates vs the user's speed (random-waypoint
/// walk and straight line) and the tracking vs τ: `speed.csv`, `speed_differences.csv`,
/// `tau.csv`, `serving_speed.png`. Returns the report's two tables.
fn sweeps(ctx: &Ctx, dir: &std::path::Path, zig: &ServingConfig) -> JobResult<Sweeps> {
    let speeds = [0.0, 5.0, 10.0, 20.0, 30.0];
    let mut messages: Messages = vec![("waypoint", vec![]), ("straight", vec![])];
    let sdrops = trajectories(ctx, 48, 1_000);
    let (mut rows, mut drows, mut cov_series, mut diff_series) = (vec![], vec![], vec![], vec![]);
    let mut table = String::from(
        "| motion | speed (m/s) | hover | re-selection | tracking | re-selection − tracking (paired) | tracking − hover (paired) | handovers/s (re-sel.) | impulses/s (tracking) |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    let motions = [
        Motion::RandomWaypoint {
            speed: 0.0,
            radius: 500.0,
        },
        Motion::Straight { speed: 0.0 },
    ];
    for (mi, motion) in motions.into_iter().enumerate() {
        let name = if mi == 0 { "waypoint" } else { "straight" };
        let (mut pts, mut dpts) = ([vec![], vec![], vec![]], [vec![], vec![]]);
        for (vi, &v) in speeds.iter().enumerate() {
            let cfg = zig
                .to_builder()
                .motion(motion.with_speed(v))
                .horizon(20.0)
                .output_interval(0.5)
                .build()?;
            let e = serving_run(
                &cfg,
                sdrops,
                ctx.seed + 100 + 10 * mi as u64 + vi as u64,
                &format!("{name} {v} m/s"),
            )?;
            let mut cells = Vec::new();
            for (si, &s) in Strategy::ALL.iter().enumerate() {
                let (p, ci) = e.time_averaged_coverage(s)?[TH0];
                let (r, rci) = e.time_averaged_rate(s)?;
                let (hr, hci) = e.handover_rate(s)?;
                let (ir, ici) = e.impulse_rate(s)?;
                let (ef, efci) = e.effort(s)?;
                rows.push(vec![
                    name.into(),
                    f(v),
                    s.name().into(),
                    f(p),
                    f(ci),
                    f(r),
                    f(rci),
                    f(hr),
                    f(hci),
                    f(ir),
                    f(ici),
                    f(ef),
                    f(efci),
                    f(e.sir_quantile_db(s, 0.05)?),
                    f(e.sir_quantile_db(s, 0.5)?),
                ]);
                pts[si].push((v, p, ci));
                cells.push(pm(p, ci, 3));
            }
            let mut dcells = Vec::new();
            for (di, (a, b)) in [
                (Strategy::Reselect, Strategy::Track),
                (Strategy::Track, Strategy::Hover),
            ]
            .into_iter()
            .enumerate()
            {
                let (d, ci) = e.coverage_difference(a, b)?[TH0];
                let (rd, rci) = e.rate_difference(a, b)?;
                drows.push(vec![
                    name.into(),
                    f(v),
                    contrast_name(a, b),
                    f(d),
                    f(ci),
                    f(rd),
                    f(rci),
                ]);
                dpts[di].push((v, d, ci));
                dcells.push(diff(d, ci));
            }
            let (hr, hci) = e.handover_rate(Strategy::Reselect)?;
            let (ir, ici) = e.impulse_rate(Strategy::Track)?;
            messages[mi].1.push((v, ir, ici));
            let _ = writeln!(
                table,
                "| {name} | {v} | {} | {} | {} | {} |",
                cells.join(" | "),
                dcells.join(" | "),
                pm(hr, hci, 3),
                pm(ir, ici, 1)
            );
        }
        for (si, p) in pts.iter().enumerate() {
            cov_series.push(with_bars(
                format!("{} ({name})", LABELS[si]),
                p,
                motion_style(si, mi == 0),
                Source::new(
                    "speed.csv",
                    &[("motion", name), ("strategy", Strategy::ALL[si].name())],
                    &["speed_mps", "coverage0"],
                ),
            ));
        }
        for (di, p) in dpts.iter().enumerate() {
            let (label, c, cname) = if di == 0 {
                ("re-selection − tracking", 3, "reselect-track")
            } else {
                ("tracking − hover", 4, "track-hover")
            };
            diff_series.push(with_bars(
                format!("{label} ({name})"),
                p,
                motion_style(c, mi == 0),
                Source::new(
                    "speed_differences.csv",
                    &[("motion", name), ("contrast", cname)],
                    &["speed_mps", "difference0"],
                ),
            ));
        }
    }
    write_csv(
        &dir.join("speed.csv"),
        &[
            "motion",
            "speed_mps",
            "strategy",
            "coverage0",
            "ci95",
            "rate_nats",
            "rate_ci95",
            "handovers_per_s",
            "handovers_per_s_ci95",
            "impulses_per_s",
            "impulses_per_s_ci95",
            "effort_m2ps3",
            "effort_ci95",
            "sir_q05_db",
            "sir_q50_db",
        ],
        rows,
    )?;
    write_csv(
        &dir.join("speed_differences.csv"),
        &[
            "motion",
            "speed_mps",
            "contrast",
            "difference0",
            "ci95",
            "rate_difference_nats",
            "rate_ci95",
        ],
        drows,
    )?;
    let taus = [0.01, 0.02, 0.05, 0.1, 0.2];
    let (mut tau_rows, mut tau_pts) = (Vec::new(), Vec::new());
    let mut tau_table = String::from(
        "| τ (s) | tracking coverage at 0 dB | impulses/s | effort (m²/s³) |\n|---|---|---|---|\n",
    );
    for (ti, &tau) in taus.iter().enumerate() {
        let cfg = zig
            .to_builder()
            .motion(Motion::Straight { speed: 10.0 })
            .horizon(20.0)
            .output_interval(0.5)
            .tau(tau)
            .build()?;
        let e = serving_run(
            &cfg,
            sdrops,
            ctx.seed + 200 + ti as u64,
            &format!("τ = {tau} s"),
        )?;
        let (p, ci) = e.time_averaged_coverage(Strategy::Track)?[TH0];
        let (ir, ici) = e.impulse_rate(Strategy::Track)?;
        let (ef, efci) = e.effort(Strategy::Track)?;
        tau_rows.push(vec![f(tau), f(p), f(ci), f(ir), f(ici), f(ef), f(efci)]);
        tau_pts.push((tau, p, ci));
        let _ = writeln!(
            tau_table,
            "| {tau} | {} | {} | {} |",
            pm(p, ci, 3),
            pm(ir, ici, 1),
            pm(ef, efci, 1)
        );
    }
    write_csv(
        &dir.join("tau.csv"),
        &[
            "tau_s",
            "coverage0",
            "ci95",
            "impulses_per_s",
            "impulses_per_s_ci95",
            "effort_m2ps3",
            "effort_ci95",
        ],
        tau_rows,
    )?;
    let mut speed_panel = Panel::new(
        format!("Time-averaged P(SIR > 0 dB) over 20 s ({sdrops} drops)"),
        Axis::new("user speed", "m/s"),
        Axis::dimensionless("coverage at 0 dB").range(0.0, 1.05),
    );
    speed_panel.series = cov_series;
    let mut diff_panel = Panel::new(
        "Paired differences of the time-averaged coverage",
        Axis::new("user speed", "m/s"),
        Axis::dimensionless("coverage difference at 0 dB"),
    );
    diff_panel.series = diff_series;
    let tau_panel = Panel::new(
        "Tracking at 10 m/s vs the impulse interval",
        Axis::new("impulse interval τ", "s").log(),
        Axis::dimensionless("coverage at 0 dB").range(0.0, 1.05),
    )
    .with(with_bars(
        "impulsive tracking".into(),
        &tau_pts,
        Style::solid(2),
        Source::new("tau.csv", &[], &["tau_s", "coverage0"]),
    ));
    ctx.render(
        &Figure::row(
            vec![Chart::D2(speed_panel), Chart::D2(diff_panel), Chart::D2(tau_panel)],
            (560, 460),
            Some("Extension (not in the paper): solid = random-waypoint walk, dashed = straight line; bars = 95 % intervals."),
        ),
        "serving_speed",
    )?;
    Ok(Sweeps {
        table,
        tau_table,
        drops: sdrops,
        messages,
    })
}

/// SIR and coverage over time along the zigzag with bands and paired differences; coverage,
/// differences and rates vs speed and vs τ; outages, communication and the model's switches
/// (`serving_links`).
pub fn serving(ctx: &Ctx) -> JobResult<JobReport> {
    let t0 = Instant::now();
    let dir = ctx.dir("serving");
    let net = Network::builder().build()?;
    let zig = zigzag(&net)?;
    let z = over_time(ctx, &dir, &zig)?;
    let Sweeps {
        table: speed_table,
        tau_table,
        drops: sdrops,
        messages,
    } = sweeps(ctx, &dir, &zig)?;
    let links = super::serving_links::serving_links(ctx, &dir, &zig, &z.est, &messages)?;
    let est = &z.est;
    let avg = |s: Strategy| -> JobResult<String> {
        let (p, ci) = est.time_averaged_coverage(s)?[TH0];
        Ok(pm(p, ci, 3))
    };
    let rate = |s: Strategy| -> JobResult<String> {
        let (r, ci) = est.time_averaged_rate(s)?;
        Ok(pm(r, ci, 3))
    };
    let at = |s: Strategy, t: f64| -> JobResult<String> {
        let j = est
            .times
            .iter()
            .position(|&x| (x - t).abs() < 1e-9)
            .ok_or("serving: no output at the asked time")?;
        let w = est.coverage_over_time(s)?[j][TH0];
        Ok(format!(
            "{:.3} [{:.3}, {:.3}]",
            w.p,
            w.centre - w.ci95,
            w.centre + w.ci95
        ))
    };
    let mut contrasts = String::new();
    for &(a, b) in &CONTRASTS {
        let (d, ci) = est.coverage_difference(a, b)?[TH0];
        let (rd, rci) = est.rate_difference(a, b)?;
        let _ = write!(
            contrasts,
            "{} − {}: coverage {}, rate {} nats; ",
            a.name(),
            b.name(),
            diff(d, ci),
            diff(rd, rci)
        );
    }
    let mut outages = String::new();
    for s in Strategy::ALL {
        let (r, rci) = est.outage_rate(s)?[TH0];
        let dur = est.mean_outage_duration(s)?[TH0];
        let _ = write!(
            outages,
            "{} {} outages/s lasting {} s on average; ",
            s.name(),
            pm(r, rci, 3),
            pm(dur.0, dur.1, 2)
        );
    }
    let (hs, hsci) = est.handover_rate(Strategy::Reselect)?;
    let (hk, hkci) = est.handovers_per_km(Strategy::Reselect)?;
    let (ir, ici) = est.impulse_rate(Strategy::Track)?;
    let body = format!(
        "**Extension, not a figure of the paper**: the user's CoMP set (k = 4 nearest) is the swarm; the other UAVs hover and interfere; the links are time-correlated (Gauss–Markov fading with Clarke's J₀ correlation at 2 GHz, LoS/NLoS states correlated over 50 m) and the user sees the disk of radius 3 km around it (`docs/model.md`, \"Swarm serving a moving user\"). Every interval below is 95 %; differences are paired on common drops.\n\n![serving over time](serving/serving_time.png)\n\nZigzag at 10 m/s over 40 s, {} drops: time-averaged P(SIR > 0 dB) — hover {}, re-selection {}, tracking {}; time-averaged rate (nats) — hover {}, re-selection {}, tracking {}. Paired differences: {}\n\nCoverage at t = 0 / 20 / 40 s (Wilson intervals): hover {} / {} / {}; re-selection {} / {} / {}; tracking {} / {} / {}. Re-selection hands over {} UAVs per second ({} per km); the tracking sends {} impulses per second (a continuous-communication baseline at the same τ sends {:.0}). Outages at 0 dB: {}\n\n![coverage vs speed](serving/serving_speed.png)\n\n{speed_table}\n({sdrops} drops per row.)\n\n{tau_table}\n{}",
        z.drops,
        avg(Strategy::Hover)?,
        avg(Strategy::Reselect)?,
        avg(Strategy::Track)?,
        rate(Strategy::Hover)?,
        rate(Strategy::Reselect)?,
        rate(Strategy::Track)?,
        contrasts.trim_end_matches("; "),
        at(Strategy::Hover, 0.0)?,
        at(Strategy::Hover, 20.0)?,
        at(Strategy::Hover, 40.0)?,
        at(Strategy::Reselect, 0.0)?,
        at(Strategy::Reselect, 20.0)?,
        at(Strategy::Reselect, 40.0)?,
        at(Strategy::Track, 0.0)?,
        at(Strategy::Track, 20.0)?,
        at(Strategy::Track, 40.0)?,
        pm(hs, hsci, 3),
        pm(hk, hkci, 2),
        pm(ir, ici, 1),
        1.0 / zig.tau(),
        outages.trim_end_matches("; "),
        links.body,
    );
    write_meta(
        &dir,
        &Meta {
            fig: "serving",
            run_id: &ctx.run_id,
            parameters: serde_json::json!({
                "network": "paper defaults (λ = 16 /km², α = 2.8, m = 2, U(50, 300) m, R = 3 km, k = 4)",
                "zigzag": {"speed_mps": 10.0, "horizon_s": 40.0, "dt_out_s": 0.1, "tau_s": zig.tau(), "r0_m": zig.r0()},
                "links": {"fading": zig.fading(), "blockage": zig.blockage(), "field": zig.field(), "interferers": zig.interferers()},
                "trace_fading_draws": z.draws,
                "speed_drops": sdrops,
                "links_job": links.parameters,
            }),
            seed: ctx.seed,
            drops: z.drops,
            analysis_variant: "none",
            elapsed_s: t0.elapsed().as_secs_f64(),
            crate_version: env!("CARGO_PKG_VERSION"),
        },
    )?;
    Ok(JobReport {
        fig: "serving",
        title: "Extension: the tracking swarm serving a moving user".into(),
        body,
    })
}
