//! `uavcomp eval --meta`: the simulated moments and meta distribution beside the analysis
//! where it answers (k = 1, Rayleigh: moments, beta approximation, Gil–Pelaez), the notes
//! where it does not (k = 4: M_1 only), and bad input as exit 2 naming the flag.

mod common;

use common::run_cli;

fn json(args: &[&str]) -> serde_json::Value {
    let (code, out, err) = run_cli(args);
    assert_eq!(code, Some(0), "{args:?}: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}"))
}

/// k = 1, m = 1: every order asked analysed; the analytic M_1 and M_2 within 4σ of the
/// simulated ones (the same disk), the beta curve present and decreasing in x (the
/// Gil–Pelaez curve, `--gil-pelaez`, is checked in stochgeo's tests: slow on a disk).
#[test]
fn eval_meta_gives_simulation_and_analysis_at_k1_rayleigh() {
    let v = json(&[
        "eval",
        "--json",
        "--meta",
        "--k",
        "1",
        "--m",
        "1",
        "--drops",
        "4000",
        "--radius",
        "1000",
        "--thresholds-db",
        "0",
        "--reliabilities",
        "0.1,0.5,0.9",
        "--orders",
        "1,2,3",
    ]);
    let m = &v["meta"];
    let sim = m["simulation"]["moments"].as_array().unwrap();
    assert_eq!(sim.len(), 3, "{m}");
    let an = m["analysis"]["moments"].as_array().unwrap();
    for b in [1, 2] {
        let s = sim.iter().find(|x| x["b"] == b).unwrap();
        let a = an.iter().find(|x| x["b"] == b).unwrap();
        let (sv, ci, av) = (
            s["value"].as_f64().unwrap(),
            s["ci95"].as_f64().unwrap(),
            a["value"].as_f64().unwrap(),
        );
        assert!(
            (sv - av).abs() < 4.0 * ci / 1.96,
            "M_{b}: {sv} ± {ci} vs {av}"
        );
    }
    assert!(an.iter().any(|x| x["b"] == 3), "{m}");
    // The beta approximation decreasing in x and, being an approximation, within 4σ + 0.02
    // of the simulated F̄ (measured: ≤ 0.015 here).
    let beta: Vec<f64> = m["analysis"]["beta"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["value"].as_f64().unwrap())
        .collect();
    assert_eq!(beta.len(), 3, "{m}");
    assert!(beta.windows(2).all(|w| w[0] >= w[1]), "{beta:?}");
    let sim_f = m["simulation"]["distribution"][0]["points"]
        .as_array()
        .unwrap();
    for (b, s) in beta.iter().zip(sim_f) {
        let (p, ci) = (s["p"].as_f64().unwrap(), s["ci95"].as_f64().unwrap());
        assert!(
            (b - p).abs() < 4.0 * ci / 1.96 + 0.02,
            "beta {b} vs simulated {p} ± {ci}"
        );
    }
    let pts = m["simulation"]["distribution"][0]["points"]
        .as_array()
        .unwrap();
    assert_eq!(pts.len(), 3);
}

/// k = 4 (the paper's): the analysis gives M_1 only and the notes say why.
#[test]
fn eval_meta_at_k4_names_what_the_analysis_cannot_give() {
    let v = json(&[
        "eval",
        "--json",
        "--meta",
        "--drops",
        "300",
        "--radius",
        "600",
        "--thresholds-db",
        "0",
        "--orders",
        "1,2",
    ]);
    let an = v["meta"]["analysis"]["moments"].as_array().unwrap();
    assert!(an.iter().all(|x| x["b"] == 1), "{v}");
    assert_eq!(
        v["meta"]["simulation"]["moments"].as_array().unwrap().len(),
        2
    );
    let notes = v["notes"].to_string();
    assert!(
        notes.contains("M_2") && notes.contains("k = 4 > 1"),
        "{notes}"
    );
}

/// Reliabilities outside [0, 1], orders the simulation does not estimate, the conventional
/// scheme and --reliabilities without --meta: exit 2 (bad input) naming the parameter.
#[test]
fn eval_meta_bad_input_is_exit_2_naming_the_parameter() {
    for (args, needle) in [
        (&["--meta", "--reliabilities", "1.5"][..], "reliabilit"),
        (&["--meta", "--reliabilities=-0.1"][..], "reliabilit"),
        (&["--meta", "--orders", "5"][..], "moment order"),
        (&["--meta", "--orders=-2"][..], "moment order"),
        (&["--reliabilities", "0.5"][..], "--meta"),
        (&["--gil-pelaez"][..], "--meta"),
        (&["--meta", "--scheme", "conventional"][..], "conventional"),
    ] {
        let mut all = vec!["eval", "--json", "--drops", "100", "--radius", "600"];
        all.extend_from_slice(args);
        let (code, _, err) = run_cli(&all);
        assert_eq!(code, Some(2), "{all:?}: {err}");
        assert!(err.contains(needle), "{all:?}: {err}");
    }
}
