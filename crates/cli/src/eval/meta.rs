//! `uavcomp eval --meta`: the meta distribution of the scenario's scheme — the simulated
//! moments M_b(θ) and F̄(θ, x) = P(P_s(θ | Φ) > x) with their intervals
//! (`montecarlo::run_meta`), and the analytic moments, the beta approximation and the
//! Gil–Pelaez inversion where the analysis answers (`stochgeo::meta`); where it does not,
//! the notes say why. Every number in the output is finite: an infinite mean local delay
//! is `null` with `reliable: false`.

use crate::error::finite;
use crate::scenario::Scenario;
use crate::{Error, Result};
use serde::Serialize;
use uavcomp::montecarlo::{META_ORDERS, MetaConfig, check_reliabilities, run_meta};
use uavcomp::stochgeo::meta::{MetaAnalysis, beta_approximation};
use uavcomp::stochgeo::{MAX_THRESHOLD, MIN_THRESHOLD};

/// The default reliabilities x of `--meta` (dimensionless).
pub const DEFAULT_RELIABILITIES: [f64; 11] =
    [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.99];

/// A simulated moment M_b(θ).
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct SimMoment {
    /// θ (dB).
    pub threshold_db: f64,
    /// The order b.
    pub b: i32,
    /// M_b (dimensionless); `null` where infinite (a served drop with P_s = 0, b = −1).
    pub value: Option<f64>,
    /// Half-width of its 95 % interval; `null` with `value`.
    pub ci95: Option<f64>,
    /// Whether the interval is credible (b = −1: not when one drop dominates the sample).
    pub reliable: bool,
}

/// One simulated point of F̄(θ, x).
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct SimMetaPoint {
    /// The reliability x.
    pub reliability: f64,
    /// F̄(θ, x), the fraction of drops with P_s > x.
    pub p: f64,
    /// Half-width of the Wilson 95 % interval (pointwise).
    pub ci95: f64,
}

/// The simulated F̄(θ, ·) at one threshold.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct SimCurve {
    /// θ (dB).
    pub threshold_db: f64,
    /// The DKW half-width of a 95 % band simultaneous over every x.
    pub band95: f64,
    /// F̄ at each reliability.
    pub points: Vec<SimMetaPoint>,
}

/// The simulation side of `--meta`.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct MetaSim {
    /// Drops.
    pub drops: u64,
    /// The moments, threshold-major, for each requested order.
    pub moments: Vec<SimMoment>,
    /// F̄(θ, x) per threshold.
    pub distribution: Vec<SimCurve>,
    /// M_1 − (the coverage drawn on the same drops) per threshold, with its 95 % half-width:
    /// zero in expectation (the check of the per-drop fading average).
    pub m1_minus_coverage: Vec<[f64; 2]>,
    /// The largest per-drop error estimate of P_s.
    pub worst_drop_error: f64,
}

/// An analytic moment.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct AnMoment {
    /// θ (dB).
    pub threshold_db: f64,
    /// The order b.
    pub b: i32,
    /// M_b (dimensionless).
    pub value: f64,
}

/// An analytic value of F̄(θ, x).
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct AnMetaPoint {
    /// θ (dB).
    pub threshold_db: f64,
    /// The reliability x.
    pub reliability: f64,
    /// F̄(θ, x).
    pub value: f64,
}

/// The analysis side of `--meta`: what the analysis answers (the notes name the rest).
#[derive(Serialize, Debug, Clone, PartialEq, Default)]
pub struct MetaAn {
    /// The moments it gives.
    pub moments: Vec<AnMoment>,
    /// The beta approximation from M_1, M_2 (an approximation, no error bound).
    pub beta: Vec<AnMetaPoint>,
    /// The Gil–Pelaez inversion of the imaginary moments (Rayleigh, k = 1; `--gil-pelaez`
    /// only, empty otherwise).
    pub gil_pelaez: Vec<AnMetaPoint>,
}

/// `--meta`'s result.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct MetaOut {
    /// The reliabilities x.
    pub reliabilities: Vec<f64>,
    /// The moment orders b.
    pub orders: Vec<i32>,
    /// The simulation.
    pub simulation: MetaSim,
    /// The analysis; `null` where it answers nothing (the notes say why).
    pub analysis: Option<MetaAn>,
}

/// Checks `--reliabilities` and `--orders` before any work: x in [0, 1], b one of the
/// simulated orders 1, 2, 3, 4, −1.
///
/// # Errors
/// [`Error::Invalid`] naming the flag and the order; the engine's error naming a reliability
/// outside [0, 1].
pub fn check_meta_input(reliabilities: &[f64], orders: &[i32]) -> Result<()> {
    check_reliabilities(reliabilities)?;
    if orders.is_empty() {
        return Err(Error::invalid(
            "moment orders (--orders)",
            "none",
            "one or more of 1, 2, 3, 4, -1",
        ));
    }
    for &b in orders {
        if !META_ORDERS.contains(&b) {
            return Err(Error::invalid(
                "moment order b (--orders)",
                b,
                "one of 1, 2, 3, 4, -1 (the orders the simulation estimates)",
            ));
        }
    }
    Ok(())
}

/// The meta distribution of `sc` at `reliabilities` with moments of `orders` (checked by
/// [`check_meta_input`]), the analytic Gil–Pelaez curve only if `gil_pelaez`; reasons for
/// what the analysis does not give go to `notes`.
///
/// # Errors
/// The engine's refusal (e.g. the conventional scheme, whose set depends on the fading); a
/// per-drop P_s that misses its accuracy; non-finite simulated values.
pub fn meta(
    sc: &Scenario,
    reliabilities: &[f64],
    orders: &[i32],
    gil_pelaez: bool,
    notes: &mut Vec<String>,
) -> Result<MetaOut> {
    let ctx = sc.context();
    let cfg = MetaConfig::new(sc.run_config().clone(), reliabilities.to_vec())?;
    let est = run_meta(&cfg, &|_, _| {})?.swap_remove(0);
    let mut moments = Vec::new();
    for m in est.moments()? {
        if !orders.contains(&m.b) {
            continue;
        }
        let what = format!("simulated M_{} at {} dB", m.b, m.threshold_db);
        let (value, ci95) = if m.value.is_infinite() {
            notes.push(format!(
                "{what}: infinite (a served drop has P_s = 0: the mean local delay diverges)"
            ));
            (None, None)
        } else {
            (
                Some(finite(&what, m.value, &ctx)?),
                Some(finite(&what, m.ci95, &ctx)?),
            )
        };
        if !m.reliable && value.is_some() {
            notes.push(format!(
                "{what}: not reliable (one drop holds more than 1 % of the sum of 1/P_s: a heavy tail, the mean local delay may be infinite)"
            ));
        }
        moments.push(SimMoment {
            threshold_db: m.threshold_db,
            b: m.b,
            value,
            ci95,
            reliable: m.reliable,
        });
    }
    let mut distribution = Vec::new();
    for c in est.distribution()? {
        let mut points = Vec::new();
        for (&x, p) in c.reliabilities.iter().zip(&c.points) {
            let what = format!(
                "simulated meta distribution at {} dB, x = {x}",
                c.threshold_db
            );
            points.push(SimMetaPoint {
                reliability: x,
                p: finite(&what, p.p, &ctx)?,
                ci95: finite(&what, p.ci95, &ctx)?,
            });
        }
        distribution.push(SimCurve {
            threshold_db: c.threshold_db,
            band95: c.band95,
            points,
        });
    }
    let mut gaps = Vec::new();
    for (d, ci) in est.coverage_gap()? {
        gaps.push([
            finite("M_1 − coverage", d, &ctx)?,
            finite("M_1 − coverage", ci, &ctx)?,
        ]);
    }
    let simulation = MetaSim {
        drops: est.drops(),
        moments,
        distribution,
        m1_minus_coverage: gaps,
        worst_drop_error: est.worst_drop_error(),
    };
    let analysis = analyse(sc, reliabilities, orders, gil_pelaez, notes);
    Ok(MetaOut {
        reliabilities: reliabilities.to_vec(),
        orders: orders.to_vec(),
        simulation,
        analysis,
    })
}

/// The analytic side: each order, the beta approximation and (if `gil_pelaez`) the
/// Gil–Pelaez inversion where the analysis gives them; each refusal's reason to `notes`.
fn analyse(
    sc: &Scenario,
    reliabilities: &[f64],
    orders: &[i32],
    gil_pelaez: bool,
    notes: &mut Vec<String>,
) -> Option<MetaAn> {
    if !sc.has_analysis() {
        notes.push(format!(
            "no meta-distribution analysis for scheme {}",
            sc.params().scheme
        ));
        return None;
    }
    let an = match MetaAnalysis::new(sc.network()) {
        Ok(a) => a,
        Err(e) => {
            notes.push(format!("meta-distribution analysis not computed: {e}"));
            return None;
        }
    };
    let (th_db, th): (Vec<f64>, Vec<f64>) = sc
        .thresholds_db()
        .iter()
        .map(|&db| (db, 10f64.powf(db / 10.0)))
        .filter(|&(_, g)| (MIN_THRESHOLD..=MAX_THRESHOLD).contains(&g))
        .unzip();
    if th.len() < sc.thresholds_db().len() {
        notes.push(
            "meta-distribution analysis: thresholds outside -50 … 60 dB have no analytic value"
                .into(),
        );
    }
    if th.is_empty() {
        return None;
    }
    let mut out = MetaAn::default();
    let mut m12: [Option<Vec<f64>>; 2] = [None, None];
    let mut want: Vec<i32> = orders.to_vec();
    for b in [1, 2] {
        if !want.contains(&b) {
            want.push(b); // the beta approximation needs both
        }
    }
    for b in want {
        match an.moments(&th, &[b]) {
            Ok(v) => {
                let v = v.into_iter().next().unwrap_or_default();
                let bad = v.iter().any(|x| !x.is_finite());
                if bad {
                    notes.push(format!("analytic M_{b}: not finite, not reported"));
                    continue;
                }
                if b == 1 || b == 2 {
                    m12[(b - 1) as usize] = Some(v.clone());
                }
                if orders.contains(&b) {
                    out.moments
                        .extend(th_db.iter().zip(&v).map(|(&db, &value)| AnMoment {
                            threshold_db: db,
                            b,
                            value,
                        }));
                }
            }
            Err(e) => {
                if orders.contains(&b) || b == 2 {
                    notes.push(format!("analytic M_{b} not computed: {e}"));
                }
            }
        }
    }
    if let [Some(m1), Some(m2)] = &m12 {
        for ((&db, &a), &b) in th_db.iter().zip(m1).zip(m2) {
            match beta_approximation(a, b, reliabilities) {
                Ok(v) => out
                    .beta
                    .extend(reliabilities.iter().zip(v).map(|(&x, value)| AnMetaPoint {
                        threshold_db: db,
                        reliability: x,
                        value,
                    })),
                Err(e) => notes.push(format!("beta approximation at {db} dB: {e}")),
            }
        }
    }
    if !gil_pelaez {
        return Some(out);
    }
    for (&db, &g) in th_db.iter().zip(&th) {
        match an.gil_pelaez(g, reliabilities) {
            Ok(v) => out.gil_pelaez.extend(v.into_iter().map(|p| AnMetaPoint {
                threshold_db: db,
                reliability: p.reliability,
                value: p.value,
            })),
            Err(e @ uavcomp::stochgeo::Error::Unsupported { .. }) => {
                notes.push(format!("Gil–Pelaez meta distribution not computed: {e}"));
                break;
            }
            Err(e) => {
                notes.push(format!(
                    "Gil–Pelaez meta distribution at {db} dB not computed: {e}"
                ));
            }
        }
    }
    Some(out)
}

/// Prints `m` as two tables: the moments (simulation ± 95 %, analysis) and F̄(θ, x).
pub fn print(m: &MetaOut) {
    let fmt = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.4}"));
    println!("meta distribution ({} drops)", m.simulation.drops);
    println!(
        "{:>10} {:>4} {:>20} {:>10}",
        "θ (dB)", "b", "simulation ± 95%", "analysis"
    );
    for s in &m.simulation.moments {
        let an = m.analysis.as_ref().and_then(|a| {
            a.moments
                .iter()
                .find(|x| x.b == s.b && x.threshold_db == s.threshold_db)
                .map(|x| x.value)
        });
        let flag = if s.reliable { "" } else { " (unreliable)" };
        println!(
            "{:>10.1} {:>4} {:>10} ± {:<7} {:>10}{flag}",
            s.threshold_db,
            s.b,
            fmt(s.value),
            fmt(s.ci95),
            fmt(an)
        );
    }
    println!("{:>10} {:>6} {:>20}", "θ (dB)", "x", "P(P_s > x) ± 95%");
    for c in &m.simulation.distribution {
        for p in &c.points {
            println!(
                "{:>10.1} {:>6.2} {:>10.4} ± {:.4}",
                c.threshold_db, p.reliability, p.p, p.ci95
            );
        }
    }
}
