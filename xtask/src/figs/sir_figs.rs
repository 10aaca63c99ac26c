//! Figs. 7–9: densities of S, I, SIR; coverage and rate against the analysis (the paper's
//! Theorem 3 as printed beside the corrected analysis); scheme comparison with both readings of
//! "conventional CoMP".

use crate::common::Progress;
use crate::common::{
    Ctx, JobReport, JobResult, Meta, db_to_lin, f, floats, h, simulate_schemes, simulate_study,
    simulate_study_with, thresholds_db, write_csv, write_meta,
};
use output::plot::{Axis, Chart, Figure, Marker, Panel, Series, Source, Style};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::time::Instant;
use uavcomp::montecarlo::{PAPER_K, Scheme};
use uavcomp::stochgeo::{Analysis, Network, Quantity};
use uavcomp_cli::ScenarioArgs;
use uavcomp_cli::study::DensityOutput;

fn network(alpha: f64, lambda: f64) -> JobResult<Network> {
    Ok(Network::builder()
        .alpha(alpha)
        .density_per_km2(lambda)
        .build()?)
}

fn coverage_curve(net: &Network, a: Analysis, th: &[f64]) -> JobResult<Vec<f64>> {
    let lin: Vec<f64> = th.iter().map(|&t| db_to_lin(t)).collect();
    Ok(net.coverage_probability(a, &lin)?)
}

/// How a variant is named in legends.
fn legend_name(a: Analysis) -> String {
    if a == Analysis::PAPER {
        "paper's Theorem 3 as printed".into()
    } else {
        match a {
            Analysis::Exact => "exact analysis".into(),
            Analysis::ConditionalGamma => "conditional Gamma".into(),
            other @ Analysis::Gamma { .. } => other.name(),
        }
    }
}

/// Variants whose analysis failed: (variant, where, error), reported, never plotted as NaN.
type Failures = Vec<(String, String, String)>;

fn failures_md(fails: &Failures) -> String {
    if fails.is_empty() {
        return String::new();
    }
    let mut s = String::from(
        "\nLeft out (the analysis returned an error; nothing is plotted or tabulated for them):\n\n",
    );
    for (v, at, e) in fails {
        let _ = writeln!(s, "- `{v}` at {at}: {e}");
    }
    s
}

pub fn fig7(ctx: &Ctx) -> JobResult<JobReport> {
    let t0 = Instant::now();
    let dir = ctx.dir("fig7");
    let alpha = 2.8;
    let net = network(alpha, 16.0)?;
    let drops = ctx.drops(100_000, 1_000_000);
    let bins = 40;
    // Wide enough for every curve, the paper's Lemma 2 (off by a factor ≈ 4.5) included.
    let ranges = [(1e-8, 1e-4), (1e-9, 1e-4), (1e-2, 1e3)];
    // The simulation: a one-point study of the cli with `[outputs.density]` (the engine's
    // histograms on these bins, checkpointed and merged exactly like every study).
    let (density_study, est) = simulate_study_with(
        ctx,
        "fig7",
        ScenarioArgs {
            alpha: Some(alpha),
            lambda: Some(16.0),
            scheme: Some(Scheme::Proposed.name(PAPER_K)),
            thresholds_db: Some(vec![0.0]),
            drops: Some(drops),
            seed: Some(ctx.seed),
            ..ScenarioArgs::default()
        },
        Vec::new(),
        &[],
        Some(DensityOutput {
            bins,
            signal: [ranges[0].0, ranges[0].1],
            interference: [ranges[1].0, ranges[1].1],
            sir: [ranges[2].0, ranges[2].1],
        }),
    )?;
    let est = est.first().ok_or("fig7: the study returned no point")?;
    let hist = est
        .histograms()
        .ok_or("fig7: the study's simulation holds no histograms")?;
    // The exact route has no densities: the conditional-Gamma route is the most accurate one that
    // does; the paper's Lemmas are drawn beside it.
    let best = Analysis::ConditionalGamma;
    let power_unit = format!("m^−{alpha}");
    let quantities = [
        (
            Quantity::Signal,
            "signal",
            "signal power S",
            power_unit.as_str(),
        ),
        (
            Quantity::Interference,
            "interference",
            "interference power I",
            power_unit.as_str(),
        ),
        (Quantity::Sir, "sir", "SIR", ""),
    ];
    let mut rows = Vec::new();
    let mut panels = Vec::new();
    let mut fails = Failures::new();
    let mut body = String::from(
        "![fig7](fig7/fig7.png)\n\nPlotted as x·f(x) on a logarithmic x axis (the density of ln x); `pdf.csv` holds f(x) and x·f(x) for every variant. Powers are normalised (transmit power 1, path gain d^−α), so S and I are in m^−α.\n\n| quantity | ∫|f_sim − f_anal| dx, conditional Gamma | same, paper's Lemmas |\n|---|---|---|\n",
    );
    let p = Progress::new("fig7", "analysis densities", 3 * bins as u64);
    for (qi, (q, name, title, unit)) in quantities.iter().enumerate() {
        let sim = hist[qi].density();
        let mut curves: Vec<(Analysis, Vec<f64>)> = Vec::new();
        for a in [best, Analysis::PAPER] {
            let vals: Result<Vec<f64>, _> =
                sim.iter().map(|&(x, _)| net.density(a, *q, x)).collect();
            match vals {
                Ok(v) => curves.push((a, v)),
                Err(e) => fails.push((a.name(), format!("{name} density"), e.to_string())),
            }
        }
        p.set(((qi + 1) * bins) as u64);
        let l1 = |a: &[f64]| -> f64 {
            sim.iter()
                .enumerate()
                .map(|(k, &(_, s))| {
                    (s - a[k]).abs() * (hist[qi].edges()[k + 1] - hist[qi].edges()[k])
                })
                .sum()
        };
        let l1_of = |v: Analysis| {
            curves
                .iter()
                .find(|c| c.0 == v)
                .map_or("left out".to_string(), |c| format!("{:.3}", l1(&c.1)))
        };
        let _ = writeln!(
            body,
            "| {name} | {} | {} |",
            l1_of(best),
            l1_of(Analysis::PAPER)
        );
        for &(x, s) in &sim {
            rows.push(vec![
                (*name).to_string(),
                "simulation".into(),
                f(x),
                f(s),
                f(x * s),
            ]);
        }
        for (a, v) in &curves {
            for (k, &(x, _)) in sim.iter().enumerate() {
                rows.push(vec![
                    (*name).to_string(),
                    a.name(),
                    f(x),
                    f(v[k]),
                    f(x * v[k]),
                ]);
            }
        }
        let x_axis = if unit.is_empty() {
            Axis::dimensionless(title)
        } else {
            Axis::new(title, unit)
        }
        .log()
        .range(ranges[qi].0, ranges[qi].1);
        let src = |variant: &str| {
            Source::new(
                "pdf.csv",
                &[("quantity", name), ("variant", variant)],
                &["x", "x_density"],
            )
        };
        let mut panel = Panel::new(
            format!("Density of {}", if *name == "sir" { "SIR" } else { title }),
            x_axis,
            Axis::dimensionless("x · f(x)"),
        );
        for (a, v) in &curves {
            let style = if *a == Analysis::PAPER {
                Style::dashed(3)
            } else {
                Style::solid(1)
            };
            panel.series.push(
                Series::new(
                    if *a == Analysis::PAPER {
                        "paper's Lemmas 1–2 as printed".to_string()
                    } else {
                        legend_name(*a)
                    },
                    sim.iter().zip(v).map(|(&(x, _), d)| (x, x * d)).collect(),
                    style,
                )
                .with_source(src(&a.name())),
            );
        }
        panel.series.push(
            Series::new(
                "simulation",
                sim.iter().map(|&(x, s)| (x, x * s)).collect(),
                Style::markers(0, Marker::Disc),
            )
            .with_source(src("simulation")),
        );
        panels.push(Chart::D2(panel));
    }
    p.finish();
    body.push_str(&failures_md(&fails));
    let _ = writeln!(
        body,
        "\nThe simulated histograms ran as a study of the cli (`uavcomp study`, `[outputs.density]`, checkpointed, resumed by a rerun): `{density_study}`."
    );
    write_csv(
        &dir.join("pdf.csv"),
        &["quantity", "variant", "x", "density", "x_density"],
        rows,
    )?;
    let caption = format!(
        "α = {alpha}, λ = 16 /km², k = 4, {drops} drops. Each panel shows x·f(x) over a logarithmic x: the density of ln x (area under a curve = 1 per unit of ln x). S and I are normalised received powers (transmit power 1), in m^−α."
    );
    ctx.render(&Figure::row(panels, (600, 470), Some(&caption)), "fig7")?;
    write_meta(
        &dir,
        &Meta {
            fig: "fig7",
            run_id: &ctx.run_id,
            parameters: serde_json::json!({"network": net, "bins": bins, "histogram_ranges": ranges, "variants": [best.name(), Analysis::PAPER.name()]}),
            seed: ctx.seed,
            drops,
            analysis_variant: &best.name(),
            elapsed_s: t0.elapsed().as_secs_f64(),
            crate_version: env!("CARGO_PKG_VERSION"),
        },
    )?;
    Ok(JobReport {
        fig: "fig7",
        title: format!("Densities of S, I and SIR (α = {alpha}, λ = 16 /km²)"),
        body,
    })
}

/// Coverage of every variant at one α: (variant, curve); failures recorded.
fn all_coverage(
    net: &Network,
    th: &[f64],
    at: &str,
    fails: &mut Failures,
) -> Vec<(Analysis, Vec<f64>, Option<f64>)> {
    let results: Vec<(Analysis, JobResult<Vec<f64>>, Option<f64>)> = Analysis::all()
        .par_iter()
        .map(|&a| (a, coverage_curve(net, a, th), net.ergodic_rate(a).ok()))
        .collect();
    let mut out = Vec::new();
    for (a, c, r) in results {
        match c {
            Ok(c) => out.push((a, c, r)),
            Err(e) => fails.push((a.name(), at.to_string(), e.to_string())),
        }
    }
    out
}

pub fn fig8(ctx: &Ctx) -> JobResult<JobReport> {
    let t0 = Instant::now();
    let dir = ctx.dir("fig8");
    let th = thresholds_db();
    let drops = ctx.drops(50_000, 1_000_000);
    let lambda_cov = 16.0;
    let mut cov_rows = Vec::new();
    let mut cov = Panel::new(
        format!("Coverage probability (λ = {lambda_cov} /km²)"),
        Axis::new("SIR threshold θ", "dB"),
        Axis::dimensionless("coverage probability P(SIR > θ)").range(0.0, 1.02),
    );
    let mut fails = Failures::new();
    let mut body = String::from(
        "![fig8](fig8/fig8.png)\n\nAgainst the simulation (λ = 16 /km²), every analysis variant: max |coverage error| over −10…20 dB, and the ergodic rate's relative error. `coverage.csv` holds every variant (column `variant`).\n\n| variant | coverage, α = 2.4 | coverage, α = 2.8 | rate, α = 2.4 | rate, α = 2.8 |\n|---|---|---|---|---|\n",
    );
    // variant → (coverage error, rate error) per α
    let mut table: Vec<(String, [Option<f64>; 2], [Option<f64>; 2])> = Analysis::all()
        .iter()
        .map(|a| (a.name(), [None; 2], [None; 2]))
        .collect();
    let mut best_name = String::new();
    let mut markers = Vec::new();
    let cov_alphas = [2.4, 2.8];
    // The simulation: a study of the cli (α axis; λ, k = 4, the thresholds, drops, seed fixed).
    let (cov_study, cov_est) = simulate_study(
        ctx,
        "fig8-coverage",
        ScenarioArgs {
            lambda: Some(lambda_cov),
            scheme: Some("proposed".into()),
            thresholds_db: Some(th.clone()),
            drops: Some(drops),
            seed: Some(ctx.seed),
            ..ScenarioArgs::default()
        },
        vec![("alpha", floats(&cov_alphas))],
    )?;
    for (ai, alpha) in cov_alphas.into_iter().enumerate() {
        let net = network(alpha, lambda_cov)?;
        let est = &cov_est[ai];
        let best = net.best_analysis();
        best_name = best.name();
        let sim = est.coverage()?;
        let sim_rate = est.rate()?.nats;
        let curves = all_coverage(&net, &th, &format!("α = {alpha}"), &mut fails);
        for c in &sim {
            cov_rows.push(vec![
                f(alpha),
                f(lambda_cov),
                f(c.threshold_db),
                "simulation".into(),
                f(c.p),
                f(c.ci95),
            ]);
        }
        for (a, curve, rate) in &curves {
            for (k, &t) in th.iter().enumerate() {
                cov_rows.push(vec![
                    f(alpha),
                    f(lambda_cov),
                    f(t),
                    a.name(),
                    f(curve[k]),
                    String::new(),
                ]);
            }
            if let Some(row) = table.iter_mut().find(|r| r.0 == a.name()) {
                row.1[ai] = Some(
                    sim.iter()
                        .zip(curve)
                        .map(|(c, v)| (c.p - v).abs())
                        .fold(0.0, f64::max),
                );
                row.2[ai] = rate.map(|r| ((r - sim_rate) / sim_rate).abs());
            }
        }
        let src = |variant: &str| {
            Source::new(
                "coverage.csv",
                &[("alpha", &f(alpha)), ("variant", variant)],
                &["threshold_db", "coverage"],
            )
        };
        for (a, curve, _) in &curves {
            if *a != best && *a != Analysis::PAPER {
                continue;
            }
            let style = if *a == Analysis::PAPER {
                Style::dashed(ai)
            } else {
                Style::solid(ai)
            };
            cov.series.push(
                Series::new(
                    format!("α = {alpha}: {}", legend_name(*a)),
                    th.iter().copied().zip(curve.iter().copied()).collect(),
                    style,
                )
                .with_source(src(&a.name())),
            );
        }
        markers.push(
            Series::new(
                format!("α = {alpha}: simulation (95 % CI)"),
                sim.iter().map(|c| (c.threshold_db, c.p)).collect(),
                Style::markers(
                    ai,
                    if ai == 0 {
                        Marker::Disc
                    } else {
                        Marker::Square
                    },
                ),
            )
            .with_errors(sim.iter().map(|c| (c.p - c.ci95, c.p + c.ci95)).collect())
            .with_source(src("simulation")),
        );
    }
    cov.series.extend(markers);
    let cell = |v: Option<f64>, pct: bool| match v {
        None => "left out".to_string(),
        Some(x) if pct => format!("{:.2} %", 100.0 * x),
        Some(x) => format!("{x:.4}"),
    };
    for (name, e, r) in &table {
        let _ = writeln!(
            body,
            "| {name} | {} | {} | {} | {} |",
            cell(e[0], false),
            cell(e[1], false),
            cell(r[0], true),
            cell(r[1], true)
        );
    }
    write_csv(
        &dir.join("coverage.csv"),
        &[
            "alpha",
            "lambda_per_km2",
            "threshold_db",
            "variant",
            "coverage",
            "ci95",
        ],
        cov_rows,
    )?;
    let (rate, rate_md, rate_drops, alphas, lambdas) = fig8_rate(ctx, &mut fails)?;
    body.push_str(&rate_md);
    let _ = writeln!(body, "Coverage: `{cov_study}`.");
    body.push_str(&failures_md(&fails));
    let caption = "Markers: simulation with 95 % confidence intervals; solid: the exact analysis; dashed: the paper's Theorem 3 as printed (Lemmas 1 and 2 literal). Disk of 3 km, k = 4, m = 2.";
    ctx.render(
        &Figure::row(
            vec![Chart::D2(cov), Chart::D2(rate)],
            (680, 520),
            Some(caption),
        ),
        "fig8",
    )?;
    write_meta(
        &dir,
        &Meta {
            fig: "fig8",
            run_id: &ctx.run_id,
            parameters: serde_json::json!({"alphas_coverage": [2.4, 2.8], "lambda_coverage_per_km2": lambda_cov, "alphas_rate": alphas, "lambdas_per_km2": lambdas, "thresholds_db": th, "rate_drops": rate_drops, "variants_plotted": [best_name.clone(), Analysis::PAPER.name()]}),
            seed: ctx.seed,
            drops,
            analysis_variant: &best_name,
            elapsed_s: t0.elapsed().as_secs_f64(),
            crate_version: env!("CARGO_PKG_VERSION"),
        },
    )?;
    Ok(JobReport {
        fig: "fig8",
        title: "Coverage and ergodic rate: analysis against simulation".into(),
        body,
    })
}

/// Fig. 8's right panel: ergodic rate against α for three densities (simulation, exact analysis,
/// paper's Theorem 3), `rate.csv`, and the report's line.
fn fig8_rate(
    ctx: &Ctx,
    fails: &mut Failures,
) -> JobResult<(Panel, String, u64, Vec<f64>, [f64; 3])> {
    let dir = ctx.dir("fig8");
    // α = 2.2, 2.4, …, 4.0 computed from integers so that the values are the decimals printed.
    let alphas: Vec<f64> = (0..10).map(|i| f64::from(22 + 2 * i) / 10.0).collect();
    let lambdas = [8.0, 16.0, 32.0];
    let rate_drops = ctx.drops(20_000, 1_000_000);
    // Simulations in order (each uses the pool), then the analysis of every grid point in
    // parallel: results are collected in grid order, so the output does not depend on threads.
    let grid: Vec<(usize, f64, f64)> = lambdas
        .iter()
        .enumerate()
        .flat_map(|(li, &lam)| alphas.iter().map(move |&a| (li, lam, a)))
        .collect();
    // The simulation: a study of the cli, λ × α in the grid's order (λ slowest).
    let (rate_study, rate_est) = simulate_study(
        ctx,
        "fig8-rate",
        ScenarioArgs {
            scheme: Some("proposed".into()),
            thresholds_db: Some(vec![0.0]),
            drops: Some(rate_drops),
            seed: Some(ctx.seed + 100),
            ..ScenarioArgs::default()
        },
        vec![("lambda", floats(&lambdas)), ("alpha", floats(&alphas))],
    )?;
    let sims = rate_est
        .iter()
        .map(uavcomp::montecarlo::Estimate::rate)
        .collect::<Result<Vec<_>, _>>()?;
    let p = Progress::new("fig8", "rate analysis", grid.len() as u64);
    let done = std::sync::atomic::AtomicU64::new(0);
    let anal: Vec<(Analysis, Vec<Result<f64, String>>)> = {
        let per_point: Vec<JobResult<(Analysis, Result<f64, String>, Result<f64, String>)>> = grid
            .par_iter()
            .map(|&(_, lam, alpha)| {
                let net = network(alpha, lam)?;
                let best = net.best_analysis();
                let a = net.ergodic_rate(best).map_err(|e| e.to_string());
                let pa = net.ergodic_rate(Analysis::PAPER).map_err(|e| e.to_string());
                p.set(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
                Ok((best, a, pa))
            })
            .collect();
        let mut best = Vec::new();
        let mut paper = Vec::new();
        let mut best_variant = Analysis::Exact;
        for r in per_point {
            let (b, a, pa) = r.map_err(|e| e.to_string())?;
            best_variant = b;
            best.push(a);
            paper.push(pa);
        }
        vec![(best_variant, best), (Analysis::PAPER, paper)]
    };
    p.finish();
    let mut panel = Panel::new(
        "Ergodic rate of the proposed scheme",
        Axis::dimensionless("path-loss exponent α").range(2.1, 4.1),
        Axis::new("ergodic rate", "nats/s/Hz"),
    );
    let mut rows = Vec::new();
    let mut rel: Vec<Vec<f64>> = vec![Vec::new(); 2];
    let mut markers = Vec::new();
    for (li, &lam) in lambdas.iter().enumerate() {
        let idx: Vec<usize> = (0..grid.len()).filter(|&g| grid[g].0 == li).collect();
        for &g in &idx {
            let r = sims[g];
            rows.push(vec![
                f(grid[g].2),
                f(lam),
                "simulation".into(),
                f(r.nats),
                f(r.ci95),
            ]);
        }
        let src = |variant: &str| {
            Source::new(
                "rate.csv",
                &[("lambda_per_km2", &f(lam)), ("variant", variant)],
                &["alpha", "rate_nats"],
            )
        };
        for (vi, (a, vals)) in anal.iter().enumerate() {
            let mut pts = Vec::new();
            for &g in &idx {
                match &vals[g] {
                    Ok(v) => {
                        rows.push(vec![f(grid[g].2), f(lam), a.name(), f(*v), String::new()]);
                        pts.push((grid[g].2, *v));
                        rel[vi].push(((v - sims[g].nats) / sims[g].nats).abs());
                    }
                    Err(e) => fails.push((
                        a.name(),
                        format!("rate, α = {}, λ = {lam} /km²", grid[g].2),
                        e.clone(),
                    )),
                }
            }
            let style = if *a == Analysis::PAPER {
                Style::dashed(li + 2)
            } else {
                Style::solid(li + 2)
            };
            if !pts.is_empty() {
                panel.series.push(
                    Series::new(format!("λ = {lam} /km²: {}", legend_name(*a)), pts, style)
                        .with_source(src(&a.name())),
                );
            }
        }
        let marker = [Marker::Disc, Marker::Square, Marker::Triangle][li];
        markers.push(
            Series::new(
                format!("λ = {lam} /km²: simulation (95 % CI)"),
                idx.iter().map(|&g| (grid[g].2, sims[g].nats)).collect(),
                Style::markers(li + 2, marker),
            )
            .with_errors(
                idx.iter()
                    .map(|&g| (sims[g].nats - sims[g].ci95, sims[g].nats + sims[g].ci95))
                    .collect(),
            )
            .with_source(src("simulation")),
        );
    }
    panel.series.extend(markers);
    write_csv(
        &dir.join("rate.csv"),
        &["alpha", "lambda_per_km2", "variant", "rate_nats", "ci95"],
        rows,
    )?;
    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    let md = format!(
        "\nErgodic rate, max relative error over α ∈ [2.2, 4] and λ ∈ {{8, 16, 32}} /km²: {} {:.2} %, the paper's Theorem 3 as printed {:.1} %.\n\nThe simulations ran as studies of the cli (`uavcomp study`, checkpointed, resumed by a rerun): `{rate_study}` (rate).\n",
        anal[0].0.name(),
        100.0 * max(&rel[0]),
        100.0 * max(&rel[1])
    );
    Ok((panel, md, rate_drops, alphas, lambdas))
}

pub fn fig9(ctx: &Ctx) -> JobResult<JobReport> {
    let t0 = Instant::now();
    let dir = ctx.dir("fig9");
    let th = thresholds_db();
    let drops = ctx.drops(50_000, 1_000_000);
    let lambda = 16.0;
    let mut rows = Vec::new();
    let p_axis = || Axis::dimensionless("coverage probability P(SIR > θ)").range(0.0, 1.02);
    let t_axis = || Axis::new("SIR threshold θ", "dB");
    let mut left = Panel::new("Proposed vs without CoMP", t_axis(), p_axis());
    let mut strongest = Panel::new(
        "vs conventional CoMP: n strongest (α = 3)",
        t_axis(),
        p_axis(),
    );
    let mut nearest = Panel::new(
        "vs conventional CoMP: n nearest in 3D (α = 3)",
        t_axis(),
        p_axis(),
    );
    let mut all = vec![Scheme::Proposed, Scheme::WithoutComp];
    all.extend((1..=4).map(|n| Scheme::Conventional { n }));
    all.extend((1..=4).map(|n| Scheme::Nearest3d { n }));
    let mut at3 = Vec::new();
    let mut studies = Vec::new();
    for (ai, alpha) in [2.0, 3.0].into_iter().enumerate() {
        let schemes = if alpha == 3.0 {
            all.clone()
        } else {
            all[..2].to_vec()
        };
        // The simulation: a study of the cli per α with a scheme axis whose schemes share their
        // drops (`common_drops`: one engine run applies every scheme to each drop, as the
        // figure compares schemes).
        let (study, est) = simulate_schemes(
            ctx,
            &format!("fig9-alpha{alpha}"),
            ScenarioArgs {
                alpha: Some(alpha),
                lambda: Some(lambda),
                thresholds_db: Some(th.clone()),
                drops: Some(drops),
                seed: Some(ctx.seed + 10 + ai as u64),
                ..ScenarioArgs::default()
            },
            &schemes.iter().map(|s| s.name(PAPER_K)).collect::<Vec<_>>(),
        )?;
        studies.push(study);
        for (s, e) in schemes.iter().zip(&est) {
            let cov = e.coverage()?;
            for c in &cov {
                rows.push(vec![
                    e.name(),
                    f(alpha),
                    f(lambda),
                    f(c.threshold_db),
                    f(c.p),
                    f(c.ci95),
                ]);
            }
            let pts: Vec<(f64, f64)> = cov.iter().map(|c| (c.threshold_db, c.p)).collect();
            let src = Source::new(
                "coverage.csv",
                &[("scheme", &e.name()), ("alpha", &f(alpha))],
                &["threshold_db", "coverage"],
            );
            let series = |label: String, style: Style| {
                Series::new(label, pts.clone(), style).with_source(src.clone())
            };
            match s {
                Scheme::Proposed => {
                    left.series.push(series(
                        format!("proposed, α = {alpha}"),
                        Style::solid(ai).with_marker(Marker::Disc),
                    ));
                    if alpha == 3.0 {
                        let st = Style::solid(0).with_marker(Marker::Disc).with_width(3);
                        strongest
                            .series
                            .push(series("proposed (4 nearest horizontally)".into(), st));
                        nearest
                            .series
                            .push(series("proposed (4 nearest horizontally)".into(), st));
                    }
                }
                Scheme::WithoutComp => left.series.push(series(
                    format!("without CoMP, α = {alpha}"),
                    Style::dashed(ai).with_marker(Marker::Square),
                )),
                Scheme::Conventional { n } => strongest.series.push(series(
                    format!("n = {n} strongest"),
                    Style::dashed(*n).with_marker(Marker::Triangle),
                )),
                Scheme::Nearest3d { n } => nearest.series.push(series(
                    format!("n = {n} nearest in 3D"),
                    Style::dashed(*n).with_marker(Marker::Diamond),
                )),
                Scheme::DelaunayTriangle => {}
            }
        }
        if alpha == 3.0 {
            at3 = schemes
                .iter()
                .zip(&est)
                .map(|(_, e)| Ok((e.name(), e.coverage()?)))
                .collect::<JobResult<Vec<_>>>()?;
        }
    }
    write_csv(
        &dir.join("coverage.csv"),
        &[
            "scheme",
            "alpha",
            "lambda_per_km2",
            "threshold_db",
            "coverage",
            "ci95",
        ],
        rows,
    )?;
    let caption = "Right two panels: the paper's \"conventional CoMP\" read two ways — the n UAVs of strongest instantaneous received power, and the n nearest in 3D (its \"nearest neighbor criterion\"). λ = 16 /km², k = 4, m = 2.";
    ctx.render(
        &Figure::row(
            vec![Chart::D2(left), Chart::D2(strongest), Chart::D2(nearest)],
            (600, 500),
            Some(caption),
        ),
        "fig9",
    )?;
    write_meta(
        &dir,
        &Meta {
            fig: "fig9",
            run_id: &ctx.run_id,
            parameters: serde_json::json!({"alphas": [2.0, 3.0], "lambda_per_km2": lambda, "schemes": all.iter().map(|s| s.name(PAPER_K)).collect::<Vec<_>>(), "thresholds_db": th}),
            seed: ctx.seed,
            drops,
            analysis_variant: "none (simulation only)",
            elapsed_s: t0.elapsed().as_secs_f64(),
            crate_version: env!("CARGO_PKG_VERSION"),
        },
    )?;
    Ok(JobReport {
        fig: "fig9",
        title: "Comparison with the baselines (λ = 16 /km²)".into(),
        body: format!(
            "![fig9](fig9/fig9.png)\n\n{}\nThe simulations ran as studies of the cli (checkpointed, resumed by a rerun): {}.\n",
            fig9_table(&at3),
            studies
                .iter()
                .map(|s| format!("`{s}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    })
}

/// At α = 3: coverage at 0 and 4 dB of the proposed scheme and both readings of n = 4, and the
/// largest gap to each over all thresholds.
fn fig9_table(at3: &[(String, Vec<uavcomp::montecarlo::CoverageEstimate>)]) -> String {
    let get = |name: &str| at3.iter().find(|s| s.0 == name).map(|s| &s.1);
    let at = |c: &[uavcomp::montecarlo::CoverageEstimate], db: f64| {
        c.iter()
            .find(|p| p.threshold_db == db)
            .map_or("—".into(), |p| format!("{:.3}", p.p))
    };
    let mut s = String::from(
        "At α = 3, coverage of the proposed scheme against conventional CoMP with n = 4, read as the 4 strongest or the 4 nearest in 3D:\n\n| scheme | 0 dB | 4 dB | max gap to proposed |\n|---|---|---|---|\n",
    );
    let prop = get("proposed");
    for name in [
        "proposed",
        "nearest3d4",
        "conventional4",
        "conventional3",
        "nearest3d3",
    ] {
        if let (Some(c), Some(p)) = (get(name), prop) {
            let gap = c
                .iter()
                .zip(p)
                .map(|(a, b)| (a.p - b.p).abs())
                .fold(0.0, f64::max);
            let _ = writeln!(
                s,
                "| {name} | {} | {} | {} |",
                at(c, 0.0),
                at(c, 4.0),
                h(gap, 2)
            );
        }
    }
    s
}
