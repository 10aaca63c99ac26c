//! Extensions (not figures of the paper): the tracking swarm serving a moving user,
//! and the numbers behind the paper's untested claims.

use crate::common::{
    Ctx, JobReport, JobResult, Meta, Progress, f, floats, simulate_schemes, simulate_study,
    write_csv, write_meta,
};
use output::plot::{Axis, Chart, Figure, Marker, Panel, Series, Source, Style};
use std::fmt::Write as _;
use std::time::Instant;
use uavcomp::scenarios::{formation_settling_time, noisy_formation_mse};
use uavcomp::serving::{self, Motion, ServingConfig, ServingEstimate, Strategy};
use uavcomp::stochgeo::{Analysis, Network};
use uavcomp_cli::ScenarioArgs;

const LABELS: [&str; 3] = ["no tracking (hover)", "re-selection", "impulsive tracking"];

/// The columns of `trace.csv` holding each strategy's SIR (dB), in [`Strategy::ALL`]'s order.
const SIR_COLUMNS: [&str; 3] = ["sir_hover_db", "sir_reselect_db", "sir_track_db"];

fn serving_run(
    cfg: &ServingConfig,
    drops: u64,
    seed: u64,
    what: &str,
) -> JobResult<ServingEstimate> {
    let p = Progress::new("serving", what, drops);
    let est = serving::run(cfg, drops, seed, &|d, _| p.set(d))?;
    p.finish();
    Ok(est)
}

/// Trajectories for one time-domain Monte Carlo curve: the quick or full budget, or `--drops`/64
/// (at least 16) — one trajectory is 40–400 SIR evaluations and a tracking simulation, so
/// `--drops` (sized for single-snapshot drops) is scaled down.
fn trajectories(ctx: &Ctx, quick: u64, full: u64) -> u64 {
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

/// SIR and coverage over time along the zigzag, coverage vs speed and vs τ.
pub fn serving(ctx: &Ctx) -> JobResult<JobReport> {
    let t0 = Instant::now();
    let dir = ctx.dir("serving");
    let net = Network::builder().build()?;
    let zig = ServingConfig::builder(net.clone())
        .motion(Motion::Zigzag { speed: 10.0 })
        .horizon(40.0)
        .output_interval(0.1)
        .coherence(0.1)
        .thresholds_db(vec![-5.0, 0.0, 5.0])
        .build()?;
    // One drop, SIR over time and the coverage conditional on its geometry.
    let draws = if ctx.full { 512 } else { 64 };
    let tr = serving::trace(&zig, ctx.seed, draws)?;
    let times = zig.times().to_vec();
    let db = |x: f64| 10.0 * x.log10();
    write_csv(
        &dir.join("trace.csv"),
        &[
            "t_s",
            "ue_x_m",
            "ue_y_m",
            SIR_COLUMNS[0],
            SIR_COLUMNS[1],
            SIR_COLUMNS[2],
            "pcond0_hover",
            "pcond0_reselect",
            "pcond0_track",
        ],
        times.iter().enumerate().map(|(j, &t)| {
            let mut r = vec![f(t), f(tr.ue[j][0]), f(tr.ue[j][1])];
            r.extend((0..3).map(|s| f(db(tr.sir[s][j]))));
            r.extend((0..3).map(|s| f(tr.conditional[s][j][1])));
            r
        }),
    )?;
    // Monte Carlo over drops along the zigzag.
    let drops = trajectories(ctx, 96, 2_000);
    let est = serving_run(&zig, drops, ctx.seed + 1, "zigzag over time")?;
    let cov_t: Vec<Vec<Vec<(f64, f64)>>> = Strategy::ALL
        .iter()
        .map(|&s| {
            Ok(est
                .coverage_over_time(s)?
                .into_iter()
                .map(|row| row.into_iter().map(|w| (w.p, w.ci95)).collect())
                .collect())
        })
        .collect::<JobResult<_>>()?;
    write_csv(
        &dir.join("over_time.csv"),
        &[
            "t_s",
            "strategy",
            "threshold_db",
            "coverage",
            "ci95",
            "rate_nats",
        ],
        Strategy::ALL.iter().enumerate().flat_map(|(si, &s)| {
            let rate = est.rate_over_time(s).ok();
            let cov = &cov_t[si];
            let th = est.thresholds_db.clone();
            times.iter().enumerate().flat_map(move |(j, &t)| {
                let rate = rate.as_ref().map_or(f64::NAN, |r| r[j]);
                th.iter()
                    .enumerate()
                    .map(move |(i, &g)| {
                        vec![
                            f(t),
                            s.name().into(),
                            f(g),
                            f(cov[j][i].0),
                            f(cov[j][i].1),
                            f(rate),
                        ]
                    })
                    .collect::<Vec<_>>()
            })
        }),
    )?;
    let turns = [20.0, 25.0];
    let mut sir_panel = Panel::new(
        "One drop along the zigzag (10 m/s): SIR",
        Axis::new("time t", "s"),
        Axis::new("SIR", "dB"),
    );
    let mut cov_panel = Panel::new(
        format!("P(SIR > 0 dB) over {drops} drops (turns: dotted)"),
        Axis::new("time t", "s"),
        Axis::dimensionless("coverage at 0 dB").range(0.0, 1.05),
    );
    let th0 = f(est.thresholds_db[1]);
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
        cov_panel.series.push(
            Series::new(
                LABELS[s],
                times
                    .iter()
                    .zip(&cov_t[s])
                    .map(|(&t, c)| (t, c[1].0))
                    .collect(),
                Style::solid(s),
            )
            .with_source(Source::new(
                "over_time.csv",
                &[
                    ("strategy", Strategy::ALL[s].name()),
                    ("threshold_db", &th0),
                ],
                &["t_s", "coverage"],
            )),
        );
    }
    let (lo, hi) = sir_panel
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
            (a.min(y), b.max(y))
        });
    for &t in &turns {
        sir_panel.series.push(vline(t, lo, hi));
        cov_panel.series.push(vline(t, 0.0, 1.0));
    }
    ctx.render(
        &Figure::row(
            vec![Chart::D2(sir_panel), Chart::D2(cov_panel)],
            (620, 480),
            Some("Extension (not in the paper): the tracking swarm as the user's CoMP set."),
        ),
        "serving_time",
    )?;

    // Time-averaged coverage vs the user's speed (random-waypoint walk and straight line).
    let speeds = [0.0, 5.0, 10.0, 20.0, 30.0];
    let sdrops = trajectories(ctx, 64, 1_000);
    let mut speed_rows = Vec::new();
    let mut speed_series: Vec<Series> = Vec::new();
    let mut speed_table = String::from(
        "| motion | speed (m/s) | hover | re-selection | tracking | handovers/drop (re-sel.) | impulses/drop | effort (m²/s³) |\n|---|---|---|---|---|---|---|---|\n",
    );
    for (mi, motion) in [
        Motion::RandomWaypoint {
            speed: 0.0,
            radius: 500.0,
        },
        Motion::Straight { speed: 0.0 },
    ]
    .into_iter()
    .enumerate()
    {
        let name = if mi == 0 { "waypoint" } else { "straight" };
        let mut pts = [vec![], vec![], vec![]];
        for (vi, &v) in speeds.iter().enumerate() {
            let cfg = zig
                .to_builder()
                .motion(motion.with_speed(v))
                .horizon(20.0)
                .output_interval(0.5)
                .coherence(0.5)
                .build()?;
            let e = serving_run(
                &cfg,
                sdrops,
                ctx.seed + 100 + 10 * mi as u64 + vi as u64,
                &format!("{name} {v} m/s"),
            )?;
            let mut cells = Vec::new();
            for (si, &s) in Strategy::ALL.iter().enumerate() {
                let (p, ci) = e.time_averaged_coverage(s)?[1];
                let (r, rci) = e.time_averaged_rate(s).unwrap_or((f64::NAN, f64::NAN));
                speed_rows.push(vec![
                    name.into(),
                    f(v),
                    s.name().into(),
                    f(p),
                    f(ci),
                    f(r),
                    f(rci),
                    f(e.handovers_per_drop(s)),
                    f(e.impulses_per_drop(s)),
                    f(e.effort_per_drop(s)),
                    f(e.sir_quantile_db(s, 0.05)?),
                    f(e.sir_quantile_db(s, 0.5)?),
                ]);
                pts[si].push((v, p));
                cells.push(format!("{p:.3} ± {ci:.3}"));
            }
            let _ = writeln!(
                speed_table,
                "| {name} | {v} | {} | {:.1} | {:.0} | {:.3} |",
                cells.join(" | "),
                e.handovers_per_drop(Strategy::Reselect),
                e.impulses_per_drop(Strategy::Track),
                e.effort_per_drop(Strategy::Track)
            );
        }
        for (si, p) in pts.into_iter().enumerate() {
            speed_series.push(
                Series::new(
                    format!("{} ({name})", LABELS[si]),
                    p,
                    if mi == 0 {
                        Style::solid(si)
                    } else {
                        Style::dashed(si).with_marker(Marker::Circle)
                    },
                )
                .with_source(Source::new(
                    "speed.csv",
                    &[("motion", name), ("strategy", Strategy::ALL[si].name())],
                    &["speed_mps", "coverage0"],
                )),
            );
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
            "handovers_per_drop",
            "impulses_per_drop",
            "effort_m2ps3",
            "sir_q05_db",
            "sir_q50_db",
        ],
        speed_rows,
    )?;

    // Tracking vs the impulse interval τ at 10 m/s on a straight line.
    let taus = [0.01, 0.02, 0.05, 0.1, 0.2];
    let mut tau_rows = Vec::new();
    let mut tau_pts = Vec::new();
    let mut tau_table = String::from(
        "| τ (s) | tracking coverage at 0 dB | impulses/drop | effort (m²/s³) |\n|---|---|---|---|\n",
    );
    for (ti, &tau) in taus.iter().enumerate() {
        let cfg = zig
            .to_builder()
            .motion(Motion::Straight { speed: 10.0 })
            .horizon(20.0)
            .output_interval(0.5)
            .coherence(0.5)
            .tau(tau)
            .build()?;
        let e = serving_run(
            &cfg,
            sdrops,
            ctx.seed + 200 + ti as u64,
            &format!("τ = {tau} s"),
        )?;
        let (p, ci) = e.time_averaged_coverage(Strategy::Track)?[1];
        tau_rows.push(vec![
            f(tau),
            f(p),
            f(ci),
            f(e.impulses_per_drop(Strategy::Track)),
            f(e.effort_per_drop(Strategy::Track)),
        ]);
        tau_pts.push((tau, p));
        let _ = writeln!(
            tau_table,
            "| {tau} | {p:.3} ± {ci:.3} | {:.0} | {:.3} |",
            e.impulses_per_drop(Strategy::Track),
            e.effort_per_drop(Strategy::Track)
        );
    }
    write_csv(
        &dir.join("tau.csv"),
        &[
            "tau_s",
            "coverage0",
            "ci95",
            "impulses_per_drop",
            "effort_m2ps3",
        ],
        tau_rows,
    )?;
    let mut speed_panel = Panel::new(
        format!("Time-averaged P(SIR > 0 dB) over 20 s ({sdrops} drops)"),
        Axis::new("user speed", "m/s"),
        Axis::dimensionless("coverage at 0 dB").range(0.0, 1.05),
    );
    speed_panel.series = speed_series;
    let tau_panel = Panel::new(
        "Tracking at 10 m/s vs the impulse interval",
        Axis::new("impulse interval τ", "s").log(),
        Axis::dimensionless("coverage at 0 dB").range(0.0, 1.05),
    )
    .with(
        Series::new("impulsive tracking", tau_pts, Style::solid(2)).with_source(Source::new(
            "tau.csv",
            &[],
            &["tau_s", "coverage0"],
        )),
    );
    ctx.render(
        &Figure::row(
            vec![Chart::D2(speed_panel), Chart::D2(tau_panel)],
            (620, 480),
            Some("Extension (not in the paper): solid = random-waypoint walk, dashed = straight line."),
        ),
        "serving_speed",
    )?;

    let avg = |s: Strategy| {
        est.time_averaged_coverage(s)
            .map_or("—".into(), |c| format!("{:.3} ± {:.3}", c[1].0, c[1].1))
    };
    let rate = |s: Strategy| {
        est.time_averaged_rate(s)
            .map_or("—".into(), |(r, c)| format!("{r:.3} ± {c:.3}"))
    };
    let at = |s: usize, t: f64| {
        let j = times
            .iter()
            .position(|&x| (x - t).abs() < 1e-9)
            .unwrap_or(0);
        cov_t[s][j][1].0
    };
    write_meta(
        &dir,
        &Meta {
            fig: "serving",
            run_id: &ctx.run_id,
            parameters: serde_json::json!({
                "network": "paper defaults (λ = 16 /km², α = 2.8, m = 2, U(50, 300) m, R = 3 km, k = 4)",
                "zigzag": {"speed_mps": 10.0, "horizon_s": 40.0, "dt_out_s": 0.1, "coherence_s": 0.1, "tau_s": zig.tau()},
                "trace_fading_draws": draws,
                "speeds_mps": speeds, "speed_drops": sdrops, "taus_s": taus,
            }),
            seed: ctx.seed,
            drops,
            analysis_variant: "none",
            elapsed_s: t0.elapsed().as_secs_f64(),
            crate_version: env!("CARGO_PKG_VERSION"),
        },
    )?;
    let body = format!(
        "**Extension, not a figure of the paper**: the user's CoMP set (k = 4 nearest) is the swarm; the other UAVs hover and interfere (`docs/model.md`, \"Swarm serving a moving user\").\n\n![serving over time](serving/serving_time.png)\n\nZigzag at 10 m/s over 40 s, {drops} drops: time-averaged P(SIR > 0 dB) — hover {}, re-selection {}, tracking {}; time-averaged rate (nats) — hover {}, re-selection {}, tracking {}. Coverage at t = 0 / 20 / 40 s: hover {:.3} / {:.3} / {:.3}, re-selection {:.3} / {:.3} / {:.3}, tracking {:.3} / {:.3} / {:.3}. Re-selection needs {:.1} handovers per drop; the tracking applies {:.0} impulses per drop (of {} impulse instants) with effort {:.3} m²/s³.\n\n![coverage vs speed](serving/serving_speed.png)\n\n{speed_table}\n{tau_table}",
        avg(Strategy::Hover),
        avg(Strategy::Reselect),
        avg(Strategy::Track),
        rate(Strategy::Hover),
        rate(Strategy::Reselect),
        rate(Strategy::Track),
        at(0, 0.0),
        at(0, 20.0),
        at(0, 40.0),
        at(1, 0.0),
        at(1, 20.0),
        at(1, 40.0),
        at(2, 0.0),
        at(2, 20.0),
        at(2, 40.0),
        est.handovers_per_drop(Strategy::Reselect),
        est.impulses_per_drop(Strategy::Track),
        (40.0 / zig.tau()).round(),
        est.effort_per_drop(Strategy::Track),
    );
    Ok(JobReport {
        fig: "serving",
        title: "Extension: the tracking swarm serving a moving user".into(),
        body,
    })
}

/// The paper's untested claims, each answered by a number.
pub fn claims(ctx: &Ctx) -> JobResult<JobReport> {
    let t0 = Instant::now();
    let dir = ctx.dir("claims");
    // "Four cooperative entities can almost obtain the largest cooperation gain": coverage and
    // rate vs k at α = 3 (Fig. 9's setting) and α = 2.8.
    let drops = ctx.drops(20_000, 1_000_000);
    let mut rows = Vec::new();
    let mut panel_series = Vec::new();
    let mut table = String::from(
        "| α | k | P(SIR > 0 dB) analysis (exact) | simulation | rate analysis (nats) | rate simulation |\n|---|---|---|---|---|---|\n",
    );
    // α = 3 is Fig. 9's setting (and the 0.950 vs 0.994); --full adds α = 2.8.
    let alphas: &[f64] = if ctx.full { &[3.0, 2.8] } else { &[3.0] };
    // The simulation: one study of the cli, α × k (the proposed scheme, 0 dB), one seed for every
    // point (before the studies: a seed per (α, k)); each k its own engine run, as before.
    let ks: Vec<usize> = (1..=8).collect();
    let (k_study, k_est) = simulate_study(
        ctx,
        "claims-k",
        ScenarioArgs {
            scheme: Some("proposed".into()),
            thresholds_db: Some(vec![0.0]),
            drops: Some(drops),
            seed: Some(ctx.seed + 300),
            ..ScenarioArgs::default()
        },
        vec![
            ("alpha", floats(alphas)),
            (
                "k",
                ks.iter()
                    .map(|&k| toml::Value::Integer(i64::try_from(k).unwrap_or(i64::MAX)))
                    .collect(),
            ),
        ],
    )?;
    let mut k_est = k_est.iter();
    for (ai, &alpha) in alphas.iter().enumerate() {
        let mut ana = Vec::new();
        let mut sim = Vec::new();
        for &k in &ks {
            // The point's own model, as the cli resolves it (k = the CoMP set size).
            let net = ScenarioArgs {
                alpha: Some(alpha),
                scheme: Some("proposed".into()),
                k: Some(k),
                ..ScenarioArgs::default()
            }
            .resolve()?
            .network()
            .clone();
            let a = net.coverage_probability(Analysis::Exact, &[1.0])?[0];
            let ra = net.ergodic_rate(Analysis::ConditionalGamma)?;
            // Points in the study's order: α slowest, then k.
            let e = k_est
                .next()
                .ok_or("claims: the α × k study has fewer points than the grid")?;
            let c = e.coverage()?[0];
            let r = e.rate()?;
            rows.push(vec![
                f(alpha),
                k.to_string(),
                f(a),
                f(c.p),
                f(c.ci95),
                f(ra),
                f(r.nats),
                f(r.ci95),
            ]);
            let _ = writeln!(
                table,
                "| {alpha} | {k} | {a:.4} | {:.4} ± {:.4} | {ra:.3} | {:.3} ± {:.3} |",
                c.p, c.ci95, r.nats, r.ci95
            );
            ana.push((k as f64, a));
            sim.push((k as f64, c.p));
        }
        let a_text = f(alpha);
        panel_series.push(
            Series::new(
                format!("analysis (exact), α = {alpha}"),
                ana,
                Style::solid(ai),
            )
            .with_source(Source::new(
                "coverage_vs_k.csv",
                &[("alpha", &a_text)],
                &["k", "coverage0_exact"],
            )),
        );
        panel_series.push(
            Series::new(
                format!("simulation, α = {alpha}"),
                sim,
                Style::markers(ai, Marker::Circle),
            )
            .with_source(Source::new(
                "coverage_vs_k.csv",
                &[("alpha", &a_text)],
                &["k", "coverage0_sim"],
            )),
        );
    }
    write_csv(
        &dir.join("coverage_vs_k.csv"),
        &[
            "alpha",
            "k",
            "coverage0_exact",
            "coverage0_sim",
            "ci95",
            "rate_cond_gamma_nats",
            "rate_sim_nats",
            "rate_ci95",
        ],
        rows,
    )?;
    // The Delaunay-triangle CoMP set (Fig. 2's idea) beside the proposed 3 and 4 nearest.
    // Each text states its network's k (delaunay 3, proposed3 3, proposed the paper's 4); the
    // study runs the three members on common drops.
    let schemes = ["delaunay", "proposed3", "proposed"].map(String::from);
    let th = vec![-5.0, 0.0, 5.0];
    let ddrops = ctx.drops(20_000, 1_000_000);
    // A study with a scheme axis on common drops (`common_drops`: one engine run applies the three
    // schemes to each drop, as the direct run of the same configuration did before).
    let (d_study, est) = simulate_schemes(
        ctx,
        "claims-delaunay",
        ScenarioArgs {
            alpha: Some(3.0),
            thresholds_db: Some(th.clone()),
            drops: Some(ddrops),
            seed: Some(ctx.seed + 400),
            ..ScenarioArgs::default()
        },
        &schemes,
    )?;
    let mut dtable =
        String::from("| CoMP set (α = 3) | −5 dB | 0 dB | 5 dB |\n|---|---|---|---|\n");
    let mut drows = Vec::new();
    for e in &est {
        let cov = e.coverage()?;
        let cells: Vec<String> = cov
            .iter()
            .map(|c| format!("{:.4} ± {:.4}", c.p, c.ci95))
            .collect();
        let _ = writeln!(dtable, "| {} | {} |", e.name(), cells.join(" | "));
        for c in &cov {
            drows.push(vec![e.name(), f(c.threshold_db), f(c.p), f(c.ci95)]);
        }
    }
    write_csv(
        &dir.join("delaunay.csv"),
        &["scheme", "threshold_db", "coverage", "ci95"],
        drows,
    )?;
    // "This convergence time decreases with higher UAV speed": settling vs the speed limit.
    let vmaxes = [5.0, 10.0, 20.0, 30.0, 40.0];
    let mut srows = Vec::new();
    let mut stable =
        String::from("| speed limit (m/s) | velocity errors < 0.1 m/s after (s) |\n|---|---|\n");
    for &v in &vmaxes {
        let s = formation_settling_time(ctx.seed, v, 800.0)?;
        srows.push(vec![f(v), f(s)]);
        let _ = writeln!(stable, "| {v} | {s:.0} |");
    }
    write_csv(
        &dir.join("settling_vs_vmax.csv"),
        &["vmax_mps", "settling_s"],
        srows,
    )?;
    // The additive-noise formation variant (`Eq: AWGN`) as an output.
    let times = [0.0, 100.0, 200.0, 400.0, 800.0];
    let runs = if ctx.full { 200 } else { 20 };
    let mse = noisy_formation_mse(ctx.seed, 0.02, runs, &times)?;
    write_csv(
        &dir.join("noisy_formation.csv"),
        &["t_s", "mean_sq_error"],
        times.iter().zip(&mse).map(|(t, m)| vec![f(*t), f(*m)]),
    )?;
    let ntable = times
        .iter()
        .zip(&mse)
        .map(|(t, m)| format!("E‖ξ‖²({t} s) = {m:.3e}"))
        .collect::<Vec<_>>()
        .join(", ");
    let mut panel = Panel::new(
        "Coverage at 0 dB vs the CoMP set size k",
        Axis::dimensionless("CoMP set size k"),
        Axis::dimensionless("P(SIR > 0 dB)").range(0.0, 1.05),
    );
    panel.series = panel_series;
    ctx.render(
        &Figure::row(
            vec![Chart::D2(panel)],
            (760, 520),
            Some("Extension (not in the paper): how many cooperating UAVs are enough."),
        ),
        "coverage_vs_k",
    )?;
    write_meta(
        &dir,
        &Meta {
            fig: "claims",
            run_id: &ctx.run_id,
            parameters: serde_json::json!({"alphas": alphas, "k": "1..=8", "delaunay_alpha": 3.0, "vmax_mps": vmaxes, "noise_sigma": 0.02, "noise_runs": runs, "studies": [&k_study, &d_study]}),
            seed: ctx.seed,
            drops,
            analysis_variant: "exact (coverage), conditional-gamma (rate)",
            elapsed_s: t0.elapsed().as_secs_f64(),
            crate_version: env!("CARGO_PKG_VERSION"),
        },
    )?;
    Ok(JobReport {
        fig: "claims",
        title: "Extension: the paper's untested claims, answered".into(),
        body: format!(
            "**\"Four cooperative entities can almost obtain the largest cooperation gain\"** — coverage and rate vs k (analysis: exact route for coverage, conditional Gamma for the rate; simulation: {drops} drops per point):\n\n![coverage vs k](claims/coverage_vs_k.png)\n\n{table}\n**The Delaunay-triangle CoMP set** (Fig. 2's idea) beside the proposed nearest sets, {ddrops} common drops:\n\n{dtable}\n**\"This convergence time decreases with higher UAV speed\"** (formation case study, seed {}):\n\n{stable}\n**The additive-noise formation variant** (`Eq: AWGN`, σ = 0.02, {runs} Euler–Maruyama runs): {ntable}.\n\nThe simulations ran as studies of the cli (`uavcomp study`, checkpointed, resumed by a rerun): `{k_study}` (α × k), `{d_study}` (the Delaunay comparison, a `common_drops` scheme group).\n",
            ctx.seed
        ),
    })
}
