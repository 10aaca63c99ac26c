//! The `height` key (m): every UAV at one height, the same scenario as Hmin = Hmax = height;
//! refused beside `hmin` / `hmax`, or negative / non-finite; sweepable as a study axis.

mod common;

use common::{scratch, uavcomp};
use uavcomp_cli::Error;
use uavcomp_cli::ScenarioArgs;
use uavcomp_cli::study::{RunOptions, Shard, Study, StudyFile, run_study};

fn study(text: &str) -> uavcomp_cli::Result<Study> {
    let file: StudyFile = toml::from_str(text).unwrap();
    Study::new(file, std::path::Path::new("test.toml"))
}

#[test]
fn a_height_is_the_scenario_with_hmin_equal_to_hmax() {
    for h in [0.0, 20.0, 120.5, 1000.0] {
        let by_height = ScenarioArgs {
            height: Some(h),
            ..ScenarioArgs::default()
        }
        .resolve()
        .unwrap();
        let by_range = ScenarioArgs {
            hmin: Some(h),
            hmax: Some(h),
            ..ScenarioArgs::default()
        }
        .resolve()
        .unwrap();
        assert_eq!(by_height.network(), by_range.network(), "height {h} m");
        assert_eq!(by_height.params(), by_range.params(), "height {h} m");
        assert_eq!(
            by_height.run_config().network(),
            by_range.run_config().network(),
            "height {h} m"
        );
        assert_eq!(by_height.params().hmin_m, h);
        assert_eq!(by_height.params().hmax_m, h);
    }
}

#[test]
fn a_height_beside_hmin_or_hmax_or_out_of_range_is_a_typed_error() {
    let bad = [
        (Some(100.0), Some(50.0), None, "hmin = 50"),
        (Some(100.0), None, Some(300.0), "hmax = 300"),
        (Some(100.0), Some(100.0), Some(100.0), "hmin = 100"),
        (Some(-1.0), None, None, "-1"),
        (Some(f64::NAN), None, None, "NaN"),
        (Some(f64::INFINITY), None, None, "inf"),
    ];
    for (height, hmin, hmax, named) in bad {
        let e = ScenarioArgs {
            height,
            hmin,
            hmax,
            ..ScenarioArgs::default()
        }
        .resolve()
        .unwrap_err();
        let msg = e.to_string();
        assert!(matches!(e, Error::Invalid { .. }), "{msg}");
        assert!(
            msg.contains("height") && msg.contains(named),
            "{height:?} {hmin:?} {hmax:?}: {msg}"
        );
    }
    // In a study: a `[fixed]` hmin with a `height` axis is refused before any work, naming the
    // point.
    let e = study(
        r#"
[fixed]
hmin = 10.0
[[axis]]
name = "height"
values = [50.0, 100.0]
"#,
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("point 0") && e.contains("height=50") && e.contains("hmin = 10"),
        "{e}"
    );
}

#[test]
fn plan_files_parse_height_and_the_binary_refuses_height_with_hmin() {
    let s = study(
        "
[fixed]
height = 80.0
drops = 10
",
    )
    .unwrap();
    let p = s.points()[0].scenario.params();
    assert_eq!((p.hmin_m, p.hmax_m), (80.0, 80.0));
    // The flag: clap refuses the combination (exit 2), the value is named otherwise.
    let out = uavcomp()
        .args(["eval", "--height", "80", "--hmin", "10", "--drops", "10"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = uavcomp()
        .args(["eval", "--height=-5", "--drops", "10"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("height") && err.contains("-5"), "{err}");
}

/// A sweep over `height`: each point is the Hmin = Hmax scenario, and its simulated coverage is
/// bit for bit that of the same study written with `hmin` and `hmax` axes held equal (the same
/// network, seed and chunks).
#[test]
fn a_height_axis_sweeps_like_hmin_equal_to_hmax() {
    let heights = "[30.0, 150.0, 600.0]";
    let common = r#"
[fixed]
radius = 1500.0
drops = 4146
seed = 5
thresholds_db = [-5.0, 0.0, 5.0]
[outputs]
analysis = ["best"]
plots = false
"#;
    let by_height = study(&format!(
        "{common}\n[[axis]]\nname = \"height\"\nvalues = {heights}\n"
    ))
    .unwrap();
    assert_eq!(by_height.points().len(), 3);
    let dir = scratch("height-axis");
    let run = |s: &Study, name: &str| {
        let out = dir.join(name);
        run_study(
            s,
            &RunOptions {
                out: out.clone(),
                shard: Shard::ALL,
                threads: 1,
                quiet: true,
            },
        )
        .unwrap();
        uavcomp_cli::study::results(&out).unwrap().1
    };
    let a = run(&by_height, "height");
    for (i, h) in [30.0, 150.0, 600.0].into_iter().enumerate() {
        let fixed = study(&format!(
            "{}\nhmin = {h:?}\nhmax = {h:?}\n{}",
            &common[..common.find("[outputs]").unwrap()],
            &common[common.find("[outputs]").unwrap()..]
        ))
        .unwrap();
        assert_eq!(
            by_height.points()[i].scenario.network(),
            fixed.points()[0].scenario.network(),
            "height {h} m"
        );
        let b = run(&fixed, &format!("hmin-hmax-{i}"));
        let (ea, eb) = (a[i].1.as_ref().unwrap(), b[0].1.as_ref().unwrap());
        assert_eq!(ea, eb, "height {h} m: simulation");
        assert_eq!(a[i].0, b[0].0, "height {h} m: analysis");
        // Fixed heights move coverage: the sweep is not a constant.
        assert!(ea.coverage().unwrap()[1].p > 0.0);
    }
    let cov = |i: usize| a[i].1.as_ref().unwrap().coverage().unwrap()[1];
    let (lo, hi) = (cov(0), cov(2));
    assert!(
        (lo.p - hi.p).abs() > 4.0 * (lo.ci95 + hi.ci95) / 1.96,
        "30 m vs 600 m: {lo:?} {hi:?}"
    );
    // The CSV's parameter columns hold the height as Hmin = Hmax.
    let mut r = csv::Reader::from_path(dir.join("height").join("coverage.csv")).unwrap();
    let head = r.headers().unwrap().clone();
    let col = |n: &str| head.iter().position(|x| x == n).unwrap();
    for row in r.records().map(Result::unwrap) {
        assert_eq!(row[col("hmin_m")], row[col("hmax_m")]);
    }
}

/// Every example study of `docs/studies` parses and validates (all points resolved), and the
/// height example sweeps one height per point.
#[test]
fn the_example_studies_are_valid() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/studies");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            let s = Study::from_file(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
            assert!(!s.points().is_empty(), "{}", p.display());
            n += 1;
        }
    }
    assert!(n >= 4, "{n} example studies");
    let s = Study::from_file(&dir.join("height-urban.toml")).unwrap();
    let hs: Vec<f64> = s
        .points()
        .iter()
        .map(|p| {
            let q = p.scenario.params();
            assert_eq!(q.hmin_m, q.hmax_m);
            q.hmin_m
        })
        .collect();
    assert_eq!(hs, [20.0, 40.0, 70.0, 100.0, 200.0, 400.0, 700.0, 1000.0]);
    assert!(!s.points()[0].scenario.network().channel().is_paper());
}
