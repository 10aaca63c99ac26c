//! `cargo xtask scan-corners`: the exact route's time per 16-threshold curve (−10…20 dB, one
//! thread) at the corners of its accepted domain — k, Nakagami m, Hmin, α and λ each at its
//! ends — so that the slowest corners are found by a scan, not guessed. Prints a Markdown
//! table, slowest first, for docs/performance.md. Wall times: run it on an idle machine (the
//! table says the load average before and after).

use std::time::Instant;
use uavcomp::stochgeo::{Analysis, HeightLaw, Network};

/// The levels of each parameter; `--full` adds the middle levels.
#[derive(clap::Args, Clone)]
pub struct ScanArgs {
    /// Also scan the middle levels (k = 4, m = 2, Hmin = 10 m, α = 4, λ = 100 /km²): 243
    /// corners instead of 32.
    #[arg(long)]
    full: bool,
    /// Evaluate only the corners whose index (in the printed order of the scan) is in
    /// [from, to): for splitting a scan over several runs.
    #[arg(long, default_value_t = 0)]
    from: usize,
    /// See `--from`.
    #[arg(long, default_value_t = usize::MAX)]
    to: usize,
}

/// One corner: (k, m, Hmin (m), α, λ (per km²)); heights U(Hmin, 300 m), 3 km disk.
type Corner = (usize, f64, f64, f64, f64);

fn corners(full: bool) -> Vec<Corner> {
    let (ks, ms, hs, alphas, lambdas): (&[usize], &[f64], &[f64], &[f64], &[f64]) = if full {
        (
            &[1, 4, 16],
            &[0.5, 2.0, 100.0],
            &[0.0, 10.0, 50.0],
            &[2.2, 4.0, 8.0],
            &[1.0, 100.0, 1e4],
        )
    } else {
        (
            &[1, 16],
            &[0.5, 100.0],
            &[0.0, 50.0],
            &[2.2, 8.0],
            &[1.0, 1e4],
        )
    };
    let mut out = Vec::new();
    for &k in ks {
        for &m in ms {
            for &h in hs {
                for &a in alphas {
                    for &l in lambdas {
                        out.push((k, m, h, a, l));
                    }
                }
            }
        }
    }
    out
}

fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next().map(str::to_owned))
        .unwrap_or_else(|| "unknown".into())
}

pub fn scan(a: &ScanArgs) {
    let th: Vec<f64> = (0..16)
        .map(|i| 10f64.powf((-10.0 + 2.0 * f64::from(i)) / 10.0))
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a one-thread pool");
    let load_before = load();
    let mut rows: Vec<(f64, String)> = Vec::new();
    let all = corners(a.full);
    let end = a.to.min(all.len());
    for (i, &(k, m, h, alpha, l)) in all.iter().enumerate().take(end).skip(a.from) {
        let net = Network::builder()
            .k(k)
            .nakagami(m, 1.0)
            .heights(HeightLaw::Uniform { min: h, max: 300.0 })
            .alpha(alpha)
            .density_per_km2(l)
            .build();
        let t0 = Instant::now();
        let outcome = net.map_err(|e| e.to_string()).and_then(|n| {
            let ev = n.evaluator(Analysis::Exact).map_err(|e| e.to_string())?;
            pool.install(|| ev.coverage(&th)).map_err(|e| e.to_string())
        });
        let secs = t0.elapsed().as_secs_f64();
        let what = match outcome {
            Ok(p) => format!("ok (P at 0 dB {:.6})", p[5]),
            Err(e) => format!("error: {e}"),
        };
        eprintln!("{i}: k = {k}, m = {m}, Hmin = {h}, α = {alpha}, λ = {l}: {secs:.3} s, {what}");
        rows.push((
            secs,
            format!("| {i} | {k} | {m} | {h} | {alpha} | {l} | {secs:.3} | {what} |"),
        ));
    }
    rows.sort_by(|x, y| y.0.total_cmp(&x.0));
    println!(
        "Exact route, 16-threshold curve (−10…20 dB), one thread; heights U(Hmin, 300 m), \
         3 km disk; load average {load_before} before, {} after.\n",
        load()
    );
    println!("| corner | k | m | Hmin (m) | α | λ (/km²) | curve (s) | result |");
    println!("|---|---|---|---|---|---|---|---|");
    for (_, r) in &rows {
        println!("{r}");
    }
    if let Some((worst, _)) = rows.first() {
        let over = rows.iter().filter(|r| r.0 > 2.0).count();
        println!(
            "\nslowest {worst:.3} s; {over} of {} corners above the 2 s target",
            rows.len()
        );
    }
}
