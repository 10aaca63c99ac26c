//! Figs. 7–9: densities of S, I, SIR; coverage and rate against the analysis; scheme
//! comparison.

use crate::common::Progress;
use crate::common::{
    Ctx, JobReport, JobResult, Meta, db_to_lin, f, thresholds_db, write_csv, write_meta,
};
use crate::plot::{self, Panel, Series, Style};
use rayon::prelude::*;
use std::fmt::Write as _;
use std::time::Instant;
use uavcomp::montecarlo::{Estimate, RunConfig, Scheme, run};
use uavcomp::stochgeo::{Analysis, Network, Quantity};

fn network(alpha: f64, lambda: f64) -> JobResult<Network> {
    Ok(Network::builder()
        .alpha(alpha)
        .density_per_km2(lambda)
        .build()?)
}

fn simulate(fig: &str, what: &str, cfg: &RunConfig) -> JobResult<Vec<Estimate>> {
    let p = Progress::new(fig, what, cfg.drops());
    let out = run(cfg, &|d, _| p.set(d))?;
    p.finish();
    Ok(out)
}

fn coverage_curve(net: &Network, a: Analysis, th: &[f64]) -> JobResult<Vec<f64>> {
    let lin: Vec<f64> = th.iter().map(|&t| db_to_lin(t)).collect();
    Ok(net.coverage_probability(a, &lin)?)
}

pub fn fig7(ctx: &Ctx) -> JobResult<JobReport> {
    let t0 = Instant::now();
    let dir = ctx.dir("fig7")?;
    let net = network(2.8, 16.0)?;
    let drops = ctx.drops(100_000, 1_000_000);
    let bins = 36;
    let cfg = RunConfig::new(
        net.clone(),
        vec![Scheme::Proposed { k: 4 }],
        vec![0.0],
        drops,
        ctx.seed,
    )?
    .with_histograms([(1e-8, 1e-4, bins), (1e-8, 1e-5, bins), (1e-2, 1e3, bins)])?;
    let est = &simulate("fig7", "S, I, SIR densities", &cfg)?[0];
    let hist = est.histograms().expect("requested");
    // The exact route has no densities: the conditional-Gamma route is the most accurate one that does.
    let best = Analysis::ConditionalGamma;
    let quantities = [
        (Quantity::Signal, "signal", "S (W)"),
        (Quantity::Interference, "interference", "I (W)"),
        (Quantity::Sir, "sir", "SIR"),
    ];
    let mut rows = Vec::new();
    let mut panels = Vec::new();
    let mut body = String::from(
        "![fig7](fig7/fig7.png)\n\nPlotted as x·f(x) on a logarithmic x axis (the density of ln x); the CSV holds f(x).\n\n| quantity | ∫|f_sim − f_anal| dx, conditional Gamma | same, paper's Lemmas |\n|---|---|---|\n",
    );
    let p = Progress::new("fig7", "analysis densities", 3 * bins as u64);
    for (qi, (q, name, label)) in quantities.iter().enumerate() {
        let sim = hist[qi].density();
        let mut anal = Vec::new();
        let mut paper = Vec::new();
        for (k, &(x, _)) in sim.iter().enumerate() {
            anal.push(net.density(best, *q, x)?);
            paper.push(net.density(Analysis::PAPER, *q, x).unwrap_or(f64::NAN));
            p.set((qi * bins + k + 1) as u64);
        }
        let l1 = |a: &[f64]| -> f64 {
            sim.iter()
                .enumerate()
                .map(|(k, &(_, s))| {
                    (s - a[k]).abs() * (hist[qi].edges()[k + 1] - hist[qi].edges()[k])
                })
                .sum()
        };
        let _ = writeln!(body, "| {name} | {:.3} | {:.3} |", l1(&anal), l1(&paper));
        for (k, &(x, s)) in sim.iter().enumerate() {
            rows.push(vec![(*name).to_string(), f(x), f(s), f(anal[k])]);
        }
        panels.push(Panel {
            title: format!("density of {label}"),
            x_label: label.to_string(),
            y_label: "x · f(x)".into(),
            log_x: true,
            series: vec![
                Series {
                    label: "Sim.".into(),
                    points: sim.iter().map(|&(x, s)| (x, x * s)).collect(),
                    style: Style::Markers,
                    color: 0,
                },
                Series {
                    label: "Anal. (conditional Gamma)".into(),
                    points: sim
                        .iter()
                        .zip(&anal)
                        .map(|(&(x, _), a)| (x, x * a))
                        .collect(),
                    style: Style::Line,
                    color: 1,
                },
                Series {
                    label: "Anal. (paper's Lemmas)".into(),
                    points: sim
                        .iter()
                        .zip(&paper)
                        .map(|(&(x, _), a)| (x, x * a))
                        .collect(),
                    style: Style::Thin,
                    color: 2,
                },
            ],
            ..Panel::default()
        });
    }
    p.finish();
    write_csv(
        &dir.join("pdf.csv"),
        &["quantity", "x", "sim_density", "analysis_density"],
        rows,
    )?;
    plot::render_panels(&dir.join("fig7"), &panels, (620, 480)).map_err(|e| e.to_string())?;
    write_meta(
        &dir,
        &Meta {
            fig: "fig7",
            parameters: serde_json::json!({"network": net, "bins": bins}),
            seed: ctx.seed,
            drops,
            analysis_variant: &best.name(),
            elapsed_s: t0.elapsed().as_secs_f64(),
            crate_version: env!("CARGO_PKG_VERSION"),
        },
    )?;
    Ok(JobReport {
        fig: "fig7",
        title: "Densities of S, I and SIR (α = 2.8, λ = 16 /km²)".into(),
        body,
    })
}

pub fn fig8(ctx: &Ctx) -> JobResult<JobReport> {
    let t0 = Instant::now();
    let dir = ctx.dir("fig8")?;
    let th = thresholds_db();
    let drops = ctx.drops(50_000, 1_000_000);
    let mut cov_rows = Vec::new();
    let mut cov_series = Vec::new();
    let mut body = String::from(
        "![fig8](fig8/fig8.png)\n\nAgainst the simulation (λ = 16 /km²), every analysis variant: max |coverage error| over −10…20 dB, and the ergodic rate's relative error.\n\n| variant | coverage, α = 2.4 | coverage, α = 2.8 | rate, α = 2.4 | rate, α = 2.8 |\n|---|---|---|---|---|\n",
    );
    // (name, coverage errors per α, rate relative errors per α)
    let mut variant_err: Vec<(String, Vec<f64>, Vec<f64>)> = Analysis::all()
        .iter()
        .map(|a| (a.name(), Vec::new(), Vec::new()))
        .collect();
    let mut best_name = String::new();
    for (ai, alpha) in [2.4, 2.8].into_iter().enumerate() {
        let net = network(alpha, 16.0)?;
        let cfg = RunConfig::new(
            net.clone(),
            vec![Scheme::Proposed { k: 4 }],
            th.clone(),
            drops,
            ctx.seed + ai as u64,
        )?;
        let est = &simulate("fig8", &format!("coverage α = {alpha}"), &cfg)?[0];
        let best = net.best_analysis();
        best_name = best.name();
        let anal = coverage_curve(&net, best, &th)?;
        let cov = est.coverage()?;
        for (k, c) in cov.iter().enumerate() {
            cov_rows.push(vec![
                f(alpha),
                f(16.0),
                f(c.threshold_db),
                f(c.p),
                f(c.ci95),
                f(anal[k]),
            ]);
        }
        let sim_rate = est.rate()?.nats;
        let curves: Vec<(Vec<f64>, f64)> = variant_err
            .par_iter()
            .map(|(name, _, _)| {
                let a = Analysis::parse(name).expect("own name");
                let c = coverage_curve(&net, a, &th).unwrap_or_else(|_| vec![f64::NAN; th.len()]);
                (c, net.ergodic_rate(a).unwrap_or(f64::NAN))
            })
            .collect();
        for ((_, errs, rates), (curve, rate)) in variant_err.iter_mut().zip(&curves) {
            errs.push(
                cov.iter()
                    .zip(curve)
                    .map(|(c, a)| (c.p - a).abs())
                    .fold(0.0, f64::max),
            );
            rates.push(((rate - sim_rate) / sim_rate).abs());
        }
        cov_series.push(Series {
            label: format!("Sim. α = {alpha}"),
            points: cov.iter().map(|c| (c.threshold_db, c.p)).collect(),
            style: Style::Markers,
            color: ai,
        });
        cov_series.push(Series {
            label: format!("Anal. α = {alpha}"),
            points: th.iter().copied().zip(anal).collect(),
            style: Style::Line,
            color: ai,
        });
    }
    for (name, e, r) in &variant_err {
        let _ = writeln!(
            body,
            "| {name} | {:.4} | {:.4} | {:.2} % | {:.2} % |",
            e[0],
            e[1],
            100.0 * r[0],
            100.0 * r[1]
        );
    }
    write_csv(
        &dir.join("coverage.csv"),
        &[
            "alpha",
            "lambda_per_km2",
            "threshold_db",
            "sim",
            "sim_ci95",
            "analysis",
        ],
        cov_rows,
    )?;

    // Ergodic rate vs α for several λ.
    let alphas: Vec<f64> = (0..10).map(|i| 2.2 + 0.2 * f64::from(i)).collect();
    let lambdas = [8.0, 16.0, 32.0];
    let rate_drops = ctx.drops(20_000, 1_000_000);
    let mut rate_rows = Vec::new();
    let mut rate_series = Vec::new();
    let mut rel = Vec::new();
    let mut paper_rel = Vec::new();
    // Simulations in order (each uses the pool), then the analysis of every grid point in
    // parallel: results are collected in grid order, so the output does not depend on threads.
    let grid: Vec<(usize, usize, f64, f64)> = lambdas
        .iter()
        .enumerate()
        .flat_map(|(li, &lam)| {
            alphas
                .iter()
                .enumerate()
                .map(move |(k, &a)| (li, k, lam, a))
        })
        .collect();
    let mut sims = Vec::new();
    for &(li, k, lam, alpha) in &grid {
        let net = network(alpha, lam)?;
        let cfg = RunConfig::new(
            net,
            vec![Scheme::Proposed { k: 4 }],
            vec![0.0],
            rate_drops,
            ctx.seed + 100 + (li * 100 + k) as u64,
        )?;
        sims.push(simulate("fig8", &format!("rate α = {alpha:.1}, λ = {lam}"), &cfg)?[0].rate()?);
    }
    let p = Progress::new("fig8", "rate analysis", grid.len() as u64);
    let done = std::sync::atomic::AtomicU64::new(0);
    let anal: Vec<JobResult<(f64, f64)>> = grid
        .par_iter()
        .map(|&(_, _, lam, alpha)| {
            let net = network(alpha, lam)?;
            let a = net.ergodic_rate(net.best_analysis())?;
            let pa = net.ergodic_rate(Analysis::PAPER).unwrap_or(f64::NAN);
            p.set(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
            Ok((a, pa))
        })
        .collect();
    p.finish();
    for (li, &lam) in lambdas.iter().enumerate() {
        let mut sim_pts = Vec::new();
        let mut anal_pts = Vec::new();
        for (gi, &(gl, _, _, alpha)) in grid.iter().enumerate() {
            if gl != li {
                continue;
            }
            let r = sims[gi];
            let (a, pa) = match &anal[gi] {
                Ok(v) => *v,
                Err(e) => return Err(e.to_string().into()),
            };
            rel.push(((a - r.nats) / r.nats).abs());
            paper_rel.push(((pa - r.nats) / r.nats).abs());
            rate_rows.push(vec![f(alpha), f(lam), f(r.nats), f(r.ci95), f(a)]);
            sim_pts.push((alpha, r.nats));
            anal_pts.push((alpha, a));
        }
        rate_series.push(Series {
            label: format!("Sim. λ = {lam} /km²"),
            points: sim_pts,
            style: Style::Markers,
            color: li + 2,
        });
        rate_series.push(Series {
            label: format!("Anal. λ = {lam} /km²"),
            points: anal_pts,
            style: Style::Line,
            color: li + 2,
        });
    }
    write_csv(
        &dir.join("rate.csv"),
        &[
            "alpha",
            "lambda_per_km2",
            "sim_nats",
            "sim_ci95",
            "analysis_nats",
        ],
        rate_rows,
    )?;
    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    let _ = writeln!(
        body,
        "\nErgodic rate, max relative error over α ∈ [2.2, 4.0] and λ ∈ {{8, 16, 32}} /km²: {} {:.2} %, paper's Lemmas {:.1} %.\n",
        best_name,
        100.0 * max(&rel),
        100.0 * max(&paper_rel)
    );
    let panels = [
        Panel {
            title: "Coverage probability (λ = 16 /km²)".into(),
            x_label: "SIR threshold (dB)".into(),
            y_label: "coverage probability".into(),
            series: cov_series,
            y_range: Some((0.0, 1.02)),
            ..Panel::default()
        },
        Panel {
            title: "Ergodic rate".into(),
            x_label: "path-loss exponent α".into(),
            y_label: "ergodic rate (nats/s/Hz)".into(),
            series: rate_series,
            // The rates rise with α: the upper-left corner is the empty one.
            legend: plot::Corner::UpperLeft,
            ..Panel::default()
        },
    ];
    plot::render_panels(&dir.join("fig8"), &panels, (680, 500)).map_err(|e| e.to_string())?;
    write_meta(
        &dir,
        &Meta {
            fig: "fig8",
            parameters: serde_json::json!({"alphas_coverage": [2.4, 2.8], "alphas_rate": alphas, "lambdas_per_km2": lambdas, "thresholds_db": th, "rate_drops": rate_drops}),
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

pub fn fig9(ctx: &Ctx) -> JobResult<JobReport> {
    let t0 = Instant::now();
    let dir = ctx.dir("fig9")?;
    let th = thresholds_db();
    let drops = ctx.drops(50_000, 1_000_000);
    let mut rows = Vec::new();
    let mut left = Vec::new();
    let mut right = Vec::new();
    let mut gap = String::new();
    let all = vec![
        Scheme::Proposed { k: 4 },
        Scheme::WithoutComp,
        Scheme::Conventional { n: 1 },
        Scheme::Conventional { n: 2 },
        Scheme::Conventional { n: 3 },
        Scheme::Conventional { n: 4 },
    ];
    for (ai, alpha) in [2.0, 3.0].into_iter().enumerate() {
        let net = network(alpha, 16.0)?;
        let schemes = if alpha == 3.0 {
            all.clone()
        } else {
            all[..2].to_vec()
        };
        let cfg = RunConfig::new(
            net,
            schemes.clone(),
            th.clone(),
            drops,
            ctx.seed + 10 + ai as u64,
        )?;
        let est = simulate("fig9", &format!("schemes α = {alpha}"), &cfg)?;
        for (s, e) in schemes.iter().zip(&est) {
            let cov = e.coverage()?;
            for c in &cov {
                rows.push(vec![
                    s.name(),
                    f(alpha),
                    f(16.0),
                    f(c.threshold_db),
                    f(c.p),
                    f(c.ci95),
                ]);
            }
            let pts: Vec<(f64, f64)> = cov.iter().map(|c| (c.threshold_db, c.p)).collect();
            match s {
                Scheme::Proposed { .. } | Scheme::WithoutComp => {
                    let label = format!(
                        "{} α = {alpha}",
                        if matches!(s, Scheme::WithoutComp) {
                            "w/o"
                        } else {
                            "Prop."
                        }
                    );
                    left.push(Series {
                        label,
                        points: pts.clone(),
                        style: if matches!(s, Scheme::WithoutComp) {
                            Style::Thin
                        } else {
                            Style::Line
                        },
                        color: ai,
                    });
                    if alpha == 3.0 && matches!(s, Scheme::Proposed { .. }) {
                        right.push(Series {
                            label: "Prop.".into(),
                            points: pts,
                            style: Style::Line,
                            color: 0,
                        });
                    }
                }
                Scheme::Conventional { n } => right.push(Series {
                    label: format!("Conv. n = {n}"),
                    points: pts,
                    style: Style::Markers,
                    color: *n,
                }),
                _ => {}
            }
        }
        if alpha == 3.0 {
            let p0 = est[0].coverage()?;
            let c4 = est[5].coverage()?;
            let d = p0
                .iter()
                .zip(&c4)
                .map(|(a, b)| (b.p - a.p).abs())
                .fold(0.0, f64::max);
            let _ = write!(
                gap,
                "At α = 3 the proposed scheme is within {d:.3} (max over thresholds) of conventional CoMP with n = 4."
            );
        }
    }
    write_csv(
        &dir.join("coverage.csv"),
        &[
            "scheme",
            "alpha",
            "lambda_per_km2",
            "threshold_db",
            "sim",
            "sim_ci95",
        ],
        rows,
    )?;
    let panels = [
        Panel {
            title: "Proposed vs without CoMP".into(),
            x_label: "SIR threshold (dB)".into(),
            y_label: "coverage probability".into(),
            series: left,
            y_range: Some((0.0, 1.02)),
            ..Panel::default()
        },
        Panel {
            title: "Proposed vs conventional CoMP (α = 3)".into(),
            x_label: "SIR threshold (dB)".into(),
            y_label: "coverage probability".into(),
            series: right,
            y_range: Some((0.0, 1.02)),
            ..Panel::default()
        },
    ];
    plot::render_panels(&dir.join("fig9"), &panels, (680, 500)).map_err(|e| e.to_string())?;
    write_meta(
        &dir,
        &Meta {
            fig: "fig9",
            parameters: serde_json::json!({"alphas": [2.0, 3.0], "lambda_per_km2": 16.0, "schemes": all.iter().map(Scheme::name).collect::<Vec<_>>(), "thresholds_db": th}),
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
        body: format!("![fig9](fig9/fig9.png)\n\n{gap}\n"),
    })
}
