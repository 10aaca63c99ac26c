//! What a study prints and writes for a person: a one-line summary on success, progress named
//! by what runs (the study, or shard i/K only for a shard), table numbers as the shortest exact
//! text (exponent notation where shorter), log ranges that print as the decimals intended.

mod common;

use common::{run_bounded, scratch, text, uavcomp};
use std::time::Duration;

const LIMIT: Duration = Duration::from_mins(5);

/// λ on a log range 1 … 100 in 3 steps (1, 10, 100 per km²), R = 3000 m, thresholds up to
/// 30 dB (small coverages and intervals).
const STUDY: &str = r#"
[fixed]
drops = 8192
seed = 2
thresholds_db = [0.0, 15.0, 30.0]
[[axis]]
name = "lambda"
range = { from = 1.0, to = 100.0, steps = 3, log = true }
[outputs]
analysis = ["paper"]
plots = false
"#;

#[test]
fn tables_hold_the_shortest_exact_numbers_and_log_ranges_print_as_intended() {
    let d = scratch("output-numbers");
    let plan = d.join("plan.toml");
    std::fs::write(&plan, STUDY).unwrap();
    let out = d.join("out");
    let o = run_bounded(
        uavcomp()
            .arg("study")
            .arg(&plan)
            .arg("--out")
            .arg(&out)
            .arg("--quiet"),
        LIMIT,
    );
    assert!(o.status.success(), "{}", text(&o).1);
    let mut r = csv::Reader::from_path(out.join("coverage.csv")).unwrap();
    let head = r.headers().unwrap().clone();
    let rows: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
    let lambda = head.iter().position(|h| h == "lambda_per_km2").unwrap();
    let lambdas: std::collections::BTreeSet<&str> = rows.iter().map(|r| &r[lambda]).collect();
    assert_eq!(lambdas, ["1", "10", "100"].into_iter().collect());
    let mut exponent = 0;
    for row in &rows {
        for (h, cell) in head.iter().zip(row) {
            let Ok(x) = cell.parse::<f64>() else { continue };
            if h == "point" || h == "seed" || h.ends_with("drops") || h == "k" {
                continue;
            }
            // Exact, and no longer than either notation of the same double (whole numbers
            // positional: a radius of 3000 m reads 3000).
            assert_eq!(cell.parse::<f64>().unwrap(), x);
            let whole = x.fract() == 0.0 && x.abs() < 1e16;
            assert!(
                cell.len() <= format!("{x}").len()
                    && (whole || cell.len() <= format!("{x:e}").len()),
                "{h} = {cell}"
            );
            assert!(!whole || !cell.contains('e'), "{h} = {cell}");
            exponent += usize::from(cell.contains('e'));
        }
    }
    assert!(exponent > 0, "no small number in the tables: {rows:?}");
}

#[test]
fn progress_names_the_study_or_the_shard_and_success_prints_one_line() {
    let d = scratch("output-progress");
    let plan = d.join("plan.toml");
    std::fs::write(&plan, STUDY).unwrap();
    let study = common::study_from(&d, STUDY).unwrap();
    let out = d.join("out");
    let o = run_bounded(
        uavcomp().arg("study").arg(&plan).arg("--out").arg(&out),
        LIMIT,
    );
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stderr}");
    assert!(
        stderr.contains(&format!("study {}: ", study.id())),
        "{stderr}"
    );
    assert!(!stderr.contains("shard"), "{stderr}");
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), 1, "{stdout}");
    assert!(
        lines[0].starts_with(&format!(
            "study {}: 3 points, 6 units (6 computed, 0 from earlier parts)",
            study.id()
        )) && lines[0].contains("coverage.csv, rate.csv, meta.json"),
        "{stdout}"
    );
    // A shard says so.
    let out2 = d.join("out2");
    let o = run_bounded(
        uavcomp()
            .arg("study")
            .arg(&plan)
            .arg("--out")
            .arg(&out2)
            .args(["--shard", "1/2"]),
        LIMIT,
    );
    let (stdout, stderr) = text(&o);
    assert!(o.status.success(), "{stderr}");
    assert!(stderr.contains("shard 1/2: "), "{stderr}");
    assert!(stdout.starts_with("shard 1/2 of study"), "{stdout}");
}
