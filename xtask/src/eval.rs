//! `cargo xtask eval`: one scenario, analysis beside simulation.

use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::time::Instant;
use uavcomp::montecarlo::{RunConfig, Scheme, run};
use uavcomp::stochgeo::{Analysis, HeightLaw, Network};

/// Command-line flags; each overrides the same key of `--config`.
#[derive(clap::Args, Debug, Default)]
pub struct EvalArgs {
    /// Path-loss exponent α.
    #[arg(long)]
    alpha: Option<f64>,
    /// UAV density λ (per km²).
    #[arg(long)]
    lambda: Option<f64>,
    /// Nakagami m.
    #[arg(long)]
    m: Option<f64>,
    /// Nakagami spread Ω.
    #[arg(long)]
    omega: Option<f64>,
    /// Minimum UAV height (m).
    #[arg(long)]
    hmin: Option<f64>,
    /// Maximum UAV height (m).
    #[arg(long)]
    hmax: Option<f64>,
    /// Disk radius (m).
    #[arg(long)]
    radius: Option<f64>,
    /// Scheme: proposed, without, conventional1..4, nearest3d1..4, delaunay (or proposedK).
    #[arg(long)]
    scheme: Option<String>,
    /// Monte Carlo drops.
    #[arg(long)]
    drops: Option<u64>,
    /// Seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Threads of the simulation.
    #[arg(long)]
    threads: Option<usize>,
    /// Thresholds in dB, comma separated.
    #[arg(
        long = "thresholds-db",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    thresholds_db: Option<Vec<f64>>,
    /// Analysis variant (default: the most accurate available); `paper` = as printed.
    #[arg(long)]
    variant: Option<String>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
    /// TOML file with any of the keys above (alpha, lambda, m, omega, hmin, hmax, radius,
    /// scheme, drops, seed, threads, thresholds_db, variant).
    #[arg(long)]
    config: Option<PathBuf>,
}

#[derive(Deserialize, Default, Debug)]
#[serde(deny_unknown_fields)]
struct Scenario {
    alpha: Option<f64>,
    lambda: Option<f64>,
    m: Option<f64>,
    omega: Option<f64>,
    hmin: Option<f64>,
    hmax: Option<f64>,
    radius: Option<f64>,
    scheme: Option<String>,
    drops: Option<u64>,
    seed: Option<u64>,
    threads: Option<usize>,
    thresholds_db: Option<Vec<f64>>,
    variant: Option<String>,
}

#[derive(Serialize)]
struct AnalysisPoint {
    threshold_db: f64,
    p: f64,
}

#[derive(Serialize)]
struct AnalysisOut {
    variant: String,
    coverage: Vec<AnalysisPoint>,
    ergodic_rate_nats: f64,
}

#[derive(Serialize)]
struct SimPoint {
    threshold_db: f64,
    p: f64,
    ci95: f64,
}

#[derive(Serialize)]
struct SimOut {
    scheme: String,
    coverage: Vec<SimPoint>,
    /// `None` (null) where the engine gives no rate (see `montecarlo::Estimate::rate`).
    ergodic_rate_nats: Option<f64>,
    ci95: Option<f64>,
    drops: u64,
    short_drops: u64,
    elapsed_s: f64,
    drops_per_s: f64,
}

#[derive(Serialize)]
struct Out {
    analysis: Option<AnalysisOut>,
    simulation: SimOut,
}

fn fail(msg: &str) -> ! {
    eprintln!("error: {msg}");
    std::process::exit(2);
}

pub fn eval(a: &EvalArgs) {
    let file: Scenario = match &a.config {
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .unwrap_or_else(|e| fail(&format!("cannot read {}: {e}", p.display())));
            toml::from_str(&text).unwrap_or_else(|e| fail(&format!("{}: {e}", p.display())))
        }
        None => Scenario::default(),
    };
    let alpha = a.alpha.or(file.alpha).unwrap_or(2.8);
    let lambda = a.lambda.or(file.lambda).unwrap_or(16.0);
    let m = a.m.or(file.m).unwrap_or(2.0);
    let omega = a.omega.or(file.omega).unwrap_or(1.0);
    let hmin = a.hmin.or(file.hmin).unwrap_or(50.0);
    let hmax = a.hmax.or(file.hmax).unwrap_or(300.0);
    let radius = a.radius.or(file.radius).unwrap_or(3000.0);
    let scheme_name = a
        .scheme
        .clone()
        .or(file.scheme)
        .unwrap_or_else(|| "proposed".into());
    let drops = a.drops.or(file.drops).unwrap_or(200_000);
    let seed = a.seed.or(file.seed).unwrap_or(1);
    let threads = a.threads.or(file.threads).unwrap_or(1);
    let thresholds = a
        .thresholds_db
        .clone()
        .or(file.thresholds_db)
        .unwrap_or_else(|| vec![-10.0, -5.0, 0.0, 5.0, 10.0]);
    let variant = a.variant.clone().or(file.variant);
    let Some(scheme) = Scheme::parse(&scheme_name) else {
        fail(&format!(
            "unknown scheme '{scheme_name}': use proposed, without, conventional1..4, nearest3d1..4, delaunay"
        ));
    };
    if threads == 0 {
        fail("--threads must be >= 1");
    }
    if drops == 0 {
        fail("--drops must be >= 1");
    }
    let heights = if hmin == hmax {
        HeightLaw::Fixed(hmin)
    } else {
        HeightLaw::Uniform {
            min: hmin,
            max: hmax,
        }
    };
    let k = match scheme {
        Scheme::Proposed { k } => k,
        _ => 1,
    };
    let net = Network::builder()
        .alpha(alpha)
        .density_per_km2(lambda)
        .nakagami(m, omega)
        .heights(heights)
        .disk(radius)
        .comp_size(k)
        .build()
        .unwrap_or_else(|e| fail(&e.to_string()));
    let analysis_covers = matches!(scheme, Scheme::Proposed { .. } | Scheme::WithoutComp);
    let chosen = match &variant {
        Some(v) => Analysis::parse(v).unwrap_or_else(|| {
            fail(&format!(
                "unknown variant '{v}': use paper, {}",
                Analysis::all()
                    .iter()
                    .map(Analysis::name)
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        }),
        None => net.best_analysis(),
    };
    let cfg = RunConfig::new(net.clone(), vec![scheme], thresholds.clone(), drops, seed)
        .unwrap_or_else(|e| fail(&e.to_string()));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap_or_else(|e| fail(&e.to_string()));
    let t0 = Instant::now();
    let est = pool
        .install(|| run(&cfg, &|_, _| {}))
        .unwrap_or_else(|e| fail(&e.to_string()));
    let elapsed = t0.elapsed().as_secs_f64();
    let e = &est[0];
    let analysis = if analysis_covers {
        let lin: Vec<f64> = thresholds.iter().map(|t| 10f64.powf(t / 10.0)).collect();
        let cov = net
            .coverage_probability(chosen, &lin)
            .unwrap_or_else(|e| fail(&format!("analysis {}: {e}", chosen.name())));
        let rate = net
            .ergodic_rate(chosen)
            .unwrap_or_else(|e| fail(&format!("analysis {}: {e}", chosen.name())));
        Some(AnalysisOut {
            variant: chosen.name(),
            coverage: thresholds
                .iter()
                .zip(cov)
                .map(|(&t, p)| AnalysisPoint { threshold_db: t, p })
                .collect(),
            ergodic_rate_nats: rate,
        })
    } else {
        None
    };
    let r = e.rate();
    if let Err(err) = &r {
        eprintln!("note: simulation: {err}");
    }
    let r = r.ok();
    let out = Out {
        analysis,
        simulation: SimOut {
            scheme: scheme.name(),
            coverage: e
                .coverage()
                .unwrap_or_else(|e| fail(&e.to_string()))
                .into_iter()
                .map(|c| SimPoint {
                    threshold_db: c.threshold_db,
                    p: c.p,
                    ci95: c.ci95,
                })
                .collect(),
            ergodic_rate_nats: r.map(|r| r.nats),
            ci95: r.map(|r| r.ci95),
            drops: e.drops(),
            short_drops: e.short_drops(),
            elapsed_s: elapsed,
            drops_per_s: drops as f64 / elapsed,
        },
    };
    if a.json {
        println!("{}", serde_json::to_string(&out).expect("serialisable"));
        return;
    }
    println!(
        "scheme {} | α = {alpha}, λ = {lambda} /km², m = {m}, Ω = {omega}, heights {hmin}–{hmax} m, R = {radius} m",
        out.simulation.scheme
    );
    println!(
        "{:>10} {:>18} {:>12}",
        "γ (dB)",
        "simulation ± 95%",
        out.analysis
            .as_ref()
            .map_or("—".to_string(), |x| x.variant.clone())
    );
    for (i, s) in out.simulation.coverage.iter().enumerate() {
        let an = out
            .analysis
            .as_ref()
            .map_or("—".into(), |x| format!("{:.4}", x.coverage[i].p));
        println!(
            "{:>10.1} {:>10.4} ± {:.4} {:>12}",
            s.threshold_db, s.p, s.ci95, an
        );
    }
    println!(
        "ergodic rate: simulation {}, analysis {}",
        match (out.simulation.ergodic_rate_nats, out.simulation.ci95) {
            (Some(r), Some(c)) => format!("{r:.4} ± {c:.4} nats"),
            _ => "—".into(),
        },
        out.analysis
            .as_ref()
            .map_or("—".into(), |x| format!("{:.4} nats", x.ergodic_rate_nats))
    );
    println!(
        "{} drops ({} short) in {:.2} s: {:.0} drops/s",
        out.simulation.drops, out.simulation.short_drops, elapsed, out.simulation.drops_per_s
    );
}
