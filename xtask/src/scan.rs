//! `cargo xtask scan-corners`: how long the exact analysis takes over the corners of its accepted
//! domain, so that the slowest corners are found by measurement, not by guessing.
//!
//! The grid crosses the ends of every axis the exact route accepts at the paper's channel —
//! k ∈ {1, 4, 16} (its limit is 16), m ∈ {0.5, 2, 100} (0.5 is the model's floor, 100 the route's
//! ceiling), α ∈ {2.05, 4, 8}, λ ∈ {1, 100, 10⁴} /km², heights U(0, 300) m (Hmin = 0) and a fixed
//! 100 m — on the paper's 3 km disk; `--random N` adds N scenarios drawn log-uniformly over the
//! same box (heights U(Hmin, Hmin + spread) with Hmin from 0 to 200 m). Each scenario times one
//! 16-threshold coverage curve (−10…20 dB, the criterion bench's thresholds) on a one-thread pool,
//! and with `--rate` one ergodic rate. A typed error is recorded as such (its message in the
//! table), never as a time.
//!
//! Outputs (written atomically) in `--out`: `scan.csv` (one row per scenario) and `scan.md`
//! (summary, the slowest rows, every error), the table `docs/performance.md` quotes. Times are
//! wall-clock seconds of this process on an otherwise unknown machine: the report records the
//! load average at the start and the end, and only runs on an idle machine compare with targets.

use output::num::shortest;
use rand::{RngExt, SeedableRng};
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;
use uavcomp::stochgeo::{Analysis, HeightLaw, Network};

/// The flags of `cargo xtask scan-corners`.
#[derive(clap::Args)]
pub struct ScanArgs {
    /// Random scenarios drawn over the accepted domain, beside the corner grid.
    #[arg(long, default_value_t = 40)]
    random: usize,
    /// Seed of the random scenarios.
    #[arg(long, default_value_t = 101)]
    seed: u64,
    /// Leave out the corner grid (random scenarios only).
    #[arg(long)]
    no_grid: bool,
    /// Also time one ergodic rate per scenario.
    #[arg(long)]
    rate: bool,
    /// The per-curve target in seconds: rows above it are flagged in the report.
    #[arg(long, default_value_t = 2.0)]
    target_s: f64,
    /// Rows of the slowest-first table in scan.md.
    #[arg(long, default_value_t = 20)]
    show: usize,
    /// Output folder (scan.csv, scan.md).
    #[arg(long, default_value = "target/scan-corners")]
    out: PathBuf,
}

/// One scenario of the scan (SI units: λ per m² inside, heights in m).
#[derive(Clone, Debug)]
struct Scenario {
    k: usize,
    m: f64,
    alpha: f64,
    lambda_per_km2: f64,
    hmin: f64,
    hmax: f64,
    origin: &'static str,
}

impl Scenario {
    fn heights(&self) -> HeightLaw {
        if self.hmin == self.hmax {
            HeightLaw::Fixed(self.hmin)
        } else {
            HeightLaw::Uniform {
                min: self.hmin,
                max: self.hmax,
            }
        }
    }

    fn flags(&self) -> String {
        format!(
            "--k {} --m {} --alpha {} --lambda {} --hmin {} --hmax {}",
            self.k,
            shortest(self.m),
            shortest(self.alpha),
            shortest(self.lambda_per_km2),
            shortest(self.hmin),
            shortest(self.hmax)
        )
    }
}

/// What one scenario measured.
struct Row {
    scenario: Scenario,
    /// Curve seconds, or the typed error's message.
    curve: Result<f64, String>,
    /// Rate seconds (with `--rate`).
    rate: Option<Result<f64, String>>,
}

const RADIUS_M: f64 = 3000.0;

fn grid() -> Vec<Scenario> {
    let mut out = Vec::new();
    for k in [1, 4, 16] {
        for m in [0.5, 2.0, 100.0] {
            for alpha in [2.05, 4.0, 8.0] {
                for lambda_per_km2 in [1.0, 100.0, 1e4] {
                    for (hmin, hmax) in [(0.0, 300.0), (100.0, 100.0)] {
                        out.push(Scenario {
                            k,
                            m,
                            alpha,
                            lambda_per_km2,
                            hmin,
                            hmax,
                            origin: "grid",
                        });
                    }
                }
            }
        }
    }
    out
}

fn log_uniform(rng: &mut impl RngExt, lo: f64, hi: f64) -> f64 {
    (lo.ln() + rng.random::<f64>() * (hi.ln() - lo.ln())).exp()
}

fn random(n: usize, seed: u64) -> Vec<Scenario> {
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let m = log_uniform(&mut rng, 0.5, 100.0);
            let hmin = if rng.random::<f64>() < 0.3 {
                0.0
            } else {
                log_uniform(&mut rng, 0.1, 200.0)
            };
            let hmax = if rng.random::<f64>() < 0.2 {
                hmin.max(1.0)
            } else {
                hmin + log_uniform(&mut rng, 1.0, 500.0)
            };
            Scenario {
                k: log_uniform(&mut rng, 1.0, 16.999).floor() as usize,
                m: (m * 100.0).round() / 100.0,
                alpha: 2.05 + rng.random::<f64>() * 5.95,
                lambda_per_km2: log_uniform(&mut rng, 1.0, 1e4),
                hmin,
                hmax,
                origin: "random",
            }
        })
        .collect()
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "unknown".into())
}

fn measure(s: &Scenario, rate: bool, pool: &rayon::ThreadPool) -> Row {
    let thresholds: Vec<f64> = (0..16)
        .map(|i| 10f64.powf((-10.0 + 2.0 * f64::from(i)) / 10.0))
        .collect();
    let net = Network::builder()
        .k(s.k)
        .nakagami(s.m, 1.0)
        .alpha(s.alpha)
        .density_per_km2(s.lambda_per_km2)
        .heights(s.heights())
        .disk(RADIUS_M)
        .build();
    let net = match net {
        Ok(n) => n,
        Err(e) => {
            return Row {
                scenario: s.clone(),
                curve: Err(format!("network refused: {e}")),
                rate: None,
            };
        }
    };
    let timed = |f: &(dyn Fn() -> Result<(), String> + Sync)| -> Result<f64, String> {
        let t0 = Instant::now();
        pool.install(f)?;
        Ok(t0.elapsed().as_secs_f64())
    };
    let curve = timed(&|| {
        let ev = net.evaluator(Analysis::Exact).map_err(|e| e.to_string())?;
        ev.coverage(&thresholds)
            .map(drop)
            .map_err(|e| e.to_string())
    });
    let rate = rate.then(|| {
        timed(&|| {
            let ev = net.evaluator(Analysis::Exact).map_err(|e| e.to_string())?;
            ev.ergodic_rate().map(drop).map_err(|e| e.to_string())
        })
    });
    Row {
        scenario: s.clone(),
        curve,
        rate,
    }
}

fn csv_text(rows: &[Row]) -> String {
    let mut out = String::from(
        "origin,k,m,alpha,lambda_per_km2,hmin_m,hmax_m,radius_m,curve_s,rate_s,error\n",
    );
    for r in rows {
        let s = &r.scenario;
        let secs = |x: &Result<f64, String>| x.as_ref().map(|t| format!("{t:.4}")).ok();
        let err = r
            .curve
            .as_ref()
            .err()
            .or(r.rate.as_ref().and_then(|x| x.as_ref().err()))
            .map(|e| format!("\"{}\"", e.replace('"', "'")))
            .unwrap_or_default();
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{RADIUS_M},{},{},{err}",
            s.origin,
            s.k,
            s.m,
            s.alpha,
            s.lambda_per_km2,
            s.hmin,
            s.hmax,
            secs(&r.curve).unwrap_or_default(),
            r.rate.as_ref().and_then(secs).unwrap_or_default(),
        );
    }
    out
}

fn quantile(sorted: &[f64], q: f64) -> f64 {
    let i = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[i]
}

fn report(a: &ScanArgs, rows: &[Row], loads: (&str, &str), wall_s: f64) -> String {
    let mut times: Vec<f64> = rows.iter().filter_map(|r| r.curve.clone().ok()).collect();
    times.sort_by(f64::total_cmp);
    let errors: Vec<&Row> = rows.iter().filter(|r| r.curve.is_err()).collect();
    let mut md = format!(
        "# Exact-route corner scan\n\n`cargo xtask scan-corners --random {} --seed {}{}{}`: {} scenarios ({} on the corner grid), \
         one thread, 16-threshold coverage curve (−10…20 dB){}; disk radius {RADIUS_M} m, paper's channel. \
         Load average {} at the start, {} at the end; {:.0} s in all.\n\n",
        a.random,
        a.seed,
        if a.no_grid { " --no-grid" } else { "" },
        if a.rate { " --rate" } else { "" },
        rows.len(),
        rows.iter().filter(|r| r.scenario.origin == "grid").count(),
        if a.rate { " and one ergodic rate" } else { "" },
        loads.0,
        loads.1,
        wall_s,
    );
    if times.is_empty() {
        md.push_str("No scenario answered.\n");
    } else {
        let above = times.iter().filter(|&&t| t > a.target_s).count();
        let _ = writeln!(
            md,
            "Curves answered: {} of {}; median {:.2} s, 90 % within {:.2} s, slowest {:.2} s; {above} above the {} s target; typed errors: {}.\n",
            times.len(),
            rows.len(),
            quantile(&times, 0.5),
            quantile(&times, 0.9),
            times[times.len() - 1],
            a.target_s,
            errors.len()
        );
    }
    let mut ok: Vec<&Row> = rows.iter().filter(|r| r.curve.is_ok()).collect();
    ok.sort_by(|x, y| {
        y.curve
            .as_ref()
            .unwrap()
            .total_cmp(x.curve.as_ref().unwrap())
    });
    md.push_str(
        "| scenario (`uavcomp eval` flags) | origin | curve (s) | rate (s) |\n|---|---|---|---|\n",
    );
    for r in ok.iter().take(a.show) {
        let t = *r.curve.as_ref().unwrap();
        let flag = if t > a.target_s { " **above**" } else { "" };
        let rate = match &r.rate {
            None => "—".to_string(),
            Some(Ok(t)) => format!("{t:.2}"),
            Some(Err(e)) => format!("error: {e}"),
        };
        let _ = writeln!(
            md,
            "| `{}` | {} | {t:.2}{flag} | {rate} |",
            r.scenario.flags(),
            r.scenario.origin
        );
    }
    if !errors.is_empty() {
        md.push_str("\nTyped errors (the route refusing what it cannot certify):\n\n");
        for r in errors {
            let _ = writeln!(
                md,
                "- `{}`: {}",
                r.scenario.flags(),
                r.curve.as_ref().unwrap_err()
            );
        }
    }
    md
}

/// Runs the scan and writes `scan.csv` and `scan.md`; exit code 2 on bad flags or I/O errors.
pub fn scan(a: &ScanArgs) {
    if !(a.target_s.is_finite() && a.target_s > 0.0) {
        crate::fail(&format!(
            "--target-s must be a positive number of seconds, got {}",
            a.target_s
        ));
    }
    let mut scenarios = if a.no_grid { Vec::new() } else { grid() };
    scenarios.extend(random(a.random, a.seed));
    if scenarios.is_empty() {
        crate::fail("nothing to scan: --no-grid with --random 0");
    }
    if let Err(e) = std::fs::create_dir_all(&a.out) {
        crate::fail(&format!("cannot create {}: {e}", a.out.display()));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap_or_else(|e| crate::fail(&format!("cannot start a one-thread pool: {e}")));
    let load_start = load_average();
    let t0 = Instant::now();
    let progress =
        crate::common::Progress::new("scan-corners", "scenarios", scenarios.len() as u64);
    let mut rows = Vec::with_capacity(scenarios.len());
    for (i, s) in scenarios.iter().enumerate() {
        rows.push(measure(s, a.rate, &pool));
        progress.set(i as u64 + 1);
    }
    progress.finish();
    let md = report(
        a,
        &rows,
        (&load_start, &load_average()),
        t0.elapsed().as_secs_f64(),
    );
    for (name, text) in [("scan.csv", csv_text(&rows)), ("scan.md", md.clone())] {
        let path = a.out.join(name);
        if let Err(e) = output::write_atomic(&path, text.as_bytes()) {
            crate::fail(&format!("cannot write {}: {e}", path.display()));
        }
    }
    println!("{md}");
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every scenario the scan times is one the exact route accepts as input: the network builds
    /// and k, m lie within the route's limits (a scan outside the domain would time refusals).
    #[test]
    fn every_scenario_lies_in_the_exact_routes_domain() {
        let all: Vec<Scenario> = grid().into_iter().chain(random(500, 101)).collect();
        assert_eq!(all.len(), 162 + 500);
        for s in &all {
            assert!((1..=uavcomp::stochgeo::MAX_EXACT_K).contains(&s.k), "{s:?}");
            assert!(
                (0.5..=uavcomp::stochgeo::MAX_EXACT_M).contains(&s.m),
                "{s:?}"
            );
            assert!((1.0..=1e4).contains(&s.lambda_per_km2), "{s:?}");
            assert!(s.alpha > 2.0 && s.alpha <= 8.0, "{s:?}");
            assert!(0.0 <= s.hmin && s.hmin <= s.hmax, "{s:?}");
            Network::builder()
                .k(s.k)
                .nakagami(s.m, 1.0)
                .alpha(s.alpha)
                .density_per_km2(s.lambda_per_km2)
                .heights(s.heights())
                .disk(RADIUS_M)
                .build()
                .unwrap_or_else(|e| panic!("{s:?}: {e}"));
        }
        // The random draws reach the ends of the box, not only its middle.
        let r = random(500, 101);
        assert!(r.iter().any(|s| s.k == 16) && r.iter().any(|s| s.k == 1));
        assert!(r.iter().any(|s| s.hmin == 0.0) && r.iter().any(|s| s.hmin == s.hmax));
        assert!(r.iter().any(|s| s.lambda_per_km2 > 5e3) && r.iter().any(|s| s.m < 0.6));
    }
}
