//! Where an analysis cannot give a number, the simulation is still given and the gap says why:
//! a threshold outside the analysis' range (−50 … +60 dB; the simulation takes ±200 dB) leaves
//! only that threshold's analysis cell empty, in `eval` and in a study; a valid scenario the
//! analysis cannot evaluate gives `eval`'s simulation with the analysis' reason, exit 0.
//! (`--variant` is the former name of `--analysis`, still accepted.)

mod common;

use common::{run_cli, scratch};

fn json(args: &[&str]) -> serde_json::Value {
    let (code, out, err) = run_cli(args);
    assert_eq!(code, Some(0), "{args:?}: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}"))
}

#[test]
fn eval_keeps_the_thresholds_the_analysis_can_evaluate() {
    let v = json(&[
        "eval",
        "--json",
        "--drops",
        "500",
        "--variant",
        "paper",
        "--thresholds-db=-200,0,100",
    ]);
    let an = &v["analysis"]["coverage"];
    assert_eq!(an.as_array().unwrap().len(), 1, "{v}");
    assert_eq!(an[0]["threshold_db"], 0.0);
    assert!(v["analysis"]["ergodic_rate_nats"].as_f64().is_some(), "{v}");
    assert_eq!(v["simulation"]["coverage"].as_array().unwrap().len(), 3);
    // At −200 dB every drop is covered; at +100 dB none is (the simulation's own range).
    assert_eq!(v["simulation"]["coverage"][0]["p"], 1.0);
    let notes = v["notes"].to_string();
    assert!(
        notes.contains("-200, 100 dB") && notes.contains("-50 … 60 dB"),
        "{notes}"
    );
    // The same analysis at 0 dB alone: the same number (the other thresholds do not change it).
    let alone = json(&[
        "eval",
        "--json",
        "--drops",
        "500",
        "--variant",
        "paper",
        "--thresholds-db",
        "0",
    ]);
    assert_eq!(alone["analysis"]["coverage"][0]["p"], an[0]["p"]);
}

#[test]
fn eval_of_a_scenario_the_analysis_cannot_evaluate_prints_the_simulation_and_the_reason() {
    for (args, reason) in [
        (
            &["--environment", "urban", "--variant", "conditional-gamma"][..],
            "conditional-gamma cannot evaluate this network",
        ),
        (
            &["--environment", "urban", "--variant", "paper"][..],
            "cannot evaluate this network",
        ),
    ] {
        let mut a = vec!["eval", "--json", "--drops", "500"];
        a.extend(args);
        let v = json(&a);
        assert!(v["analysis"].is_null(), "{v}");
        assert_eq!(v["simulation"]["drops"], 500);
        let notes = v["notes"].to_string();
        assert!(
            notes.contains(reason) && notes.contains("not computed"),
            "{notes}"
        );
        // The table form says the same.
        let table: Vec<&str> = a.iter().copied().filter(|x| *x != "--json").collect();
        let (code, out, err) = run_cli(&table);
        assert_eq!(code, Some(0), "{err}");
        assert!(out.contains(reason), "{out}");
    }
}

#[test]
fn a_study_leaves_only_the_cells_outside_the_analysis_range_empty() {
    let d = scratch("gaps-study");
    let plan = d.join("plan.toml");
    std::fs::write(
        &plan,
        r#"
[fixed]
radius = 1500.0
drops = 500
thresholds_db = [-200.0, 0.0]
[[axis]]
name = "k"
values = [1, 2]
[outputs]
analysis = ["paper"]
plots = false
"#,
    )
    .unwrap();
    let out = d.join("out");
    let (code, _, err) = run_cli(&[
        "study",
        plan.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("threshold-range"), "{err}");
    let mut r = csv::Reader::from_path(out.join("coverage.csv")).unwrap();
    let head = r.headers().unwrap().clone();
    let col = |n: &str| head.iter().position(|h| h == n).unwrap();
    let rows: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 4);
    for row in &rows {
        let cell = &row[col("analysis_paper_coverage")];
        match &row[col("threshold_db")] {
            "-200" => assert_eq!(cell, "", "{row:?}"),
            _ => assert!(
                cell.parse::<f64>().is_ok_and(|p| (0.0..=1.0).contains(&p)),
                "{row:?}"
            ),
        }
        assert!(row[col("sim_coverage")].parse::<f64>().is_ok());
    }
    let mut r = csv::Reader::from_path(out.join("rate.csv")).unwrap();
    let head = r.headers().unwrap().clone();
    let c = head
        .iter()
        .position(|h| h == "analysis_paper_rate_nats")
        .unwrap();
    for row in r.records().map(Result::unwrap) {
        assert!(row[c].parse::<f64>().is_ok(), "{row:?}");
    }
    let errors = uavcomp_cli::study::recorded_errors(&out).unwrap();
    assert_eq!(errors.len(), 2, "{errors:?}");
    assert!(
        errors
            .iter()
            .all(|e| e.kind == "threshold-range" && e.message.contains("-200"))
    );
}
