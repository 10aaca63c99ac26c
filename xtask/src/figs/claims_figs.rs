//! Extension (not a figure of the paper): the paper's untested claims, each answered by a
//! number with its interval.

use crate::common::{
    Ctx, JobReport, JobResult, Meta, f, floats, simulate_schemes, simulate_study, write_csv,
    write_meta,
};
use output::plot::{Axis, Chart, Figure, Marker, Panel, Series, Source, Style};
use std::fmt::Write as _;
use std::time::Instant;
use uavcomp::scenarios::{formation_settling_time, noisy_formation_mse};
use uavcomp::stochgeo::Analysis;
use uavcomp_cli::ScenarioArgs;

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
    let mut increments = String::new();
    for (ai, &alpha) in alphas.iter().enumerate() {
        let mut ana = Vec::new();
        let mut sim = Vec::new();
        // (analysis, simulation, its half-width) of the rate at k = 4 and k = 8.
        let mut rate_at = [(0.0, 0.0, 0.0); 2];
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
            if k == 4 || k == 8 {
                rate_at[usize::from(k == 8)] = (ra, r.nats, r.ci95);
            }
        }
        // The rate gained per UAV added from k = 4 to 8: (r₈ − r₄)/4. Each k is its own engine
        // run (independent drops), so the half-widths add in quadrature.
        let ([a4, s4, c4], [a8, s8, c8]) = (rate_at[0].into(), rate_at[1].into());
        let _ = write!(
            increments,
            "at α = {alpha} the rate grows by {:.4} ± {:.4} nats per UAV added from k = 4 to k = 8 (simulation: ({s8:.3} − {s4:.3})/4; conditional-Gamma analysis {:.4}); ",
            (s8 - s4) / 4.0,
            c4.hypot(c8) / 4.0,
            (a8 - a4) / 4.0
        );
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
        &["t_s", "mean_sq_error", "ci95"],
        times
            .iter()
            .zip(&mse)
            .map(|(t, (m, ci))| vec![f(*t), f(*m), f(*ci)]),
    )?;
    let ntable = times
        .iter()
        .zip(&mse)
        .map(|(t, (m, ci))| format!("E‖ξ‖²({t} s) = {m:.3e} ± {ci:.1e}"))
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
            "**\"Four cooperative entities can almost obtain the largest cooperation gain\"** — coverage and rate vs k (analysis: exact route for coverage, conditional Gamma for the rate; simulation: {drops} drops per point):\n\n![coverage vs k](claims/coverage_vs_k.png)\n\n{table}\nThe rate does not saturate at k = 4: {}.\n\n**The Delaunay-triangle CoMP set** (Fig. 2's idea) beside the proposed nearest sets, {ddrops} common drops:\n\n{dtable}\n**\"This convergence time decreases with higher UAV speed\"** (formation case study, seed {}):\n\n{stable}\n**The additive-noise formation variant** (`Eq: AWGN`, σ = 0.02, {runs} Euler–Maruyama runs): {ntable}.\n\nThe simulations ran as studies of the cli (`uavcomp study`, checkpointed, resumed by a rerun): `{k_study}` (α × k), `{d_study}` (the Delaunay comparison, a `common_drops` scheme group).\n",
            increments.trim_end_matches("; "),
            ctx.seed
        ),
    })
}
