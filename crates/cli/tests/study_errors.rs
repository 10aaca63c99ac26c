//! A variant that fails at one point is recorded there (typed, in `meta.json`, its cells empty)
//! instead of aborting the study: the other points and variants are computed, and the record is
//! part of the byte-identical final files (shards, merge order).

mod common;

use common::{run_options, scratch, study_from};
use std::path::Path;
use uavcomp_cli::study::{Shard, merge, part_files, run_study};

/// Point 1 has Hmin = 0.1 m < 1e-3 · Hmax: the paper's moment route refuses it (`Unsupported`),
/// the exact route (k = 1, closed form) answers. 2 chunks per point.
const ERROR_STUDY: &str = r#"
[fixed]
radius = 1500.0
drops = 4146
seed = 3
scheme = "without"
thresholds_db = [-5.0, 0.0, 5.0]

[[axis]]
name = "hmin"
values = [50.0, 0.1]

[outputs]
analysis = ["paper", "exact"]
plots = false
"#;

fn run(dir: &Path, shards: u64) -> std::path::PathBuf {
    let s = study_from(dir, ERROR_STUDY).unwrap();
    let out = dir.join("out");
    for i in 0..shards {
        let shard = Shard {
            index: i,
            count: shards,
        };
        run_study(&s, &run_options(&out, shard, 1)).unwrap();
    }
    if shards > 1 {
        let mut files = part_files(&out.join("parts")).unwrap();
        files.reverse();
        merge(&files, &out).unwrap();
    }
    out
}

#[test]
fn a_failing_variant_is_recorded_at_its_point_and_the_study_completes() {
    let out = run(&scratch("errors-1"), 1);
    let mut r = csv::Reader::from_path(out.join("coverage.csv")).unwrap();
    let head = r.headers().unwrap().clone();
    let col = |n: &str| head.iter().position(|h| h == n).unwrap();
    let rows: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 2 * 3);
    for row in &rows {
        let point = &row[col("point")];
        let paper = &row[col("analysis_paper_coverage")];
        let exact: f64 = row[col("analysis_exact_coverage")].parse().unwrap();
        assert!((0.0..=1.0).contains(&exact));
        assert_eq!(
            row[col("analysis_paper_variant")],
            uavcomp::stochgeo::Analysis::PAPER.name()
        );
        if point == "1" {
            assert_eq!(paper, "", "point 1's paper cell must be empty");
        } else {
            let p: f64 = paper.parse().unwrap();
            assert!((0.0..=1.0).contains(&p));
        }
        // The simulation is there for both points.
        assert!(row[col("sim_coverage")].parse::<f64>().is_ok());
    }
    let mut r = csv::Reader::from_path(out.join("rate.csv")).unwrap();
    let head = r.headers().unwrap().clone();
    let rate: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
    let c = head
        .iter()
        .position(|h| h == "analysis_paper_rate_nats")
        .unwrap();
    assert_eq!(rate[1][c], *"");
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("meta.json")).unwrap()).unwrap();
    let errors = meta["analysis_errors"].as_array().expect("analysis_errors");
    assert_eq!(errors.len(), 1, "{errors:?}");
    let e = &errors[0];
    assert_eq!(e["point"], 1);
    assert_eq!(e["analysis"], "paper");
    assert_eq!(e["kind"], "unsupported");
    let msg = e["message"].as_str().unwrap();
    assert!(
        msg.contains("point 1") && msg.contains("hmin=0.1") && msg.contains("Hmin"),
        "{msg}"
    );
}

#[test]
fn the_error_record_is_the_same_for_every_shard_layout() {
    let one = run(&scratch("errors-k1"), 1);
    let three = run(&scratch("errors-k3"), 3);
    for f in ["coverage.csv", "rate.csv", "meta.json"] {
        assert_eq!(
            std::fs::read(one.join(f)).unwrap(),
            std::fs::read(three.join(f)).unwrap(),
            "{f}"
        );
    }
}

/// `uavcomp study` ends with exit code 0 (the study finished) and prints what `meta.json`
/// recorded on stderr: the count and each error with its point's parameters; a study without
/// errors prints no such summary.
#[test]
fn the_binary_prints_the_recorded_errors_at_the_end_and_exits_0() {
    let dir = scratch("errors-binary");
    let plan = dir.join("plan.toml");
    std::fs::write(&plan, ERROR_STUDY).unwrap();
    let out = common::run_bounded(
        common::uavcomp()
            .arg("study")
            .arg(&plan)
            .arg("--out")
            .arg(dir.join("out"))
            .args(["--threads", "1", "--quiet"]),
        std::time::Duration::from_mins(5),
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    let recorded = uavcomp_cli::study::recorded_errors(&dir.join("out")).unwrap();
    assert_eq!(recorded.len(), 1);
    assert!(
        err.contains("1 analysis error recorded at 1 point"),
        "{err}"
    );
    // The point, its resolved parameters (Hmin 0.1 m, the scheme) and the route's message.
    let line = err
        .lines()
        .find(|l| l.trim_start().starts_with("point 1 ("))
        .unwrap_or_else(|| panic!("no line for point 1: {err}"));
    assert!(
        line.contains("heights 0.1–300 m")
            && line.contains("scheme without")
            && line.contains("analysis paper")
            && line.contains("unsupported")
            && line.contains(&recorded[0].message),
        "{line}"
    );
    // Without failures: no summary.
    let clean = ERROR_STUDY.replace("[50.0, 0.1]", "[50.0, 60.0]");
    std::fs::write(&plan, clean).unwrap();
    let out = common::run_bounded(
        common::uavcomp()
            .arg("study")
            .arg(&plan)
            .arg("--out")
            .arg(dir.join("clean"))
            .args(["--threads", "1", "--quiet"]),
        std::time::Duration::from_mins(5),
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(!err.contains("analysis error"), "{err}");
}

/// `uavcomp merge` of a sharded run prints the same summary as `uavcomp study` (a Slurm merge
/// job's log is where the errors are read), exit code 0.
#[test]
fn the_merge_binary_prints_the_recorded_errors_too() {
    let dir = scratch("errors-merge-binary");
    let plan = dir.join("plan.toml");
    std::fs::write(&plan, ERROR_STUDY).unwrap();
    let out_dir = dir.join("out");
    for i in 0..2 {
        let out = common::run_bounded(
            common::uavcomp()
                .arg("study")
                .arg(&plan)
                .arg("--out")
                .arg(&out_dir)
                .args(["--shard", &format!("{i}/2"), "--threads", "1", "--quiet"]),
            std::time::Duration::from_mins(5),
        );
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{err}");
        // A shard has no meta.json yet: no summary before the merge.
        assert!(!err.contains("analysis error"), "{err}");
    }
    let out = common::run_bounded(
        common::uavcomp().arg("merge").arg(out_dir.join("parts")),
        std::time::Duration::from_mins(2),
    );
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(
        err.contains("1 analysis error recorded at 1 point"),
        "{err}"
    );
    assert_eq!(
        uavcomp_cli::study::recorded_errors(&out_dir).unwrap().len(),
        1
    );
}

/// The summary spells out the first `ERRORS_SHOWN` errors and counts the rest.
#[test]
fn the_summary_shows_the_first_errors_and_counts_the_rest() {
    use uavcomp_cli::study::{ERRORS_SHOWN, RecordedError, errors_summary};
    let dir = scratch("errors-summary");
    let s = study_from(&dir, ERROR_STUDY).unwrap();
    assert_eq!(errors_summary(&s, &[]), None);
    let n = ERRORS_SHOWN + 2;
    let errors: Vec<RecordedError> = (0..n)
        .map(|i| RecordedError {
            point: i % 2,
            analysis: format!("a{i}"),
            variant: "v".into(),
            kind: "budget".into(),
            message: format!("message {i}"),
        })
        .collect();
    let text = errors_summary(&s, &errors).unwrap();
    assert!(
        text.starts_with(&format!("{n} analysis errors recorded at 2 points")),
        "{text}"
    );
    assert_eq!(text.lines().count(), 1 + ERRORS_SHOWN + 1, "{text}");
    assert!(text.contains("message 0") && !text.contains(&format!("message {}", n - 1)));
    assert!(text.ends_with("… and 2 more"), "{text}");
}
