//! The built `uavcomp` binary under good, bad and random input: exit 0 with finite numbers, or
//! exit 2 with a message naming the problem — never a panic (101), an abort (134), a hang past
//! a bound, or NaN. Plus a study killed mid-run that resumes to the bytes of an uninterrupted one.

mod common;

use common::{Gen, SMALL_STUDY, assert_same_finals, run_bounded, scratch, uavcomp};
use std::fmt::Write as _;
use std::time::{Duration, Instant};

/// The bound of one random run (s).
const RUN_LIMIT: Duration = Duration::from_mins(2);

fn check_finite_json(v: &serde_json::Value, path: &str) {
    match v {
        serde_json::Value::Number(n) => {
            assert!(n.as_f64().is_some_and(f64::is_finite), "{path} = {n}");
        }
        serde_json::Value::Null => assert!(path == ".analysis", "null at {path}"),
        serde_json::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                check_finite_json(x, &format!("{path}[{i}]"));
            }
        }
        serde_json::Value::Object(o) => {
            for (k, x) in o {
                check_finite_json(x, &format!("{path}.{k}"));
            }
        }
        _ => {}
    }
}

/// Exit 0 with a JSON of finite numbers, or exit 2 with an `error:` line and no panic.
fn assert_clean(args: &[String], out: &std::process::Output) -> bool {
    let err = String::from_utf8_lossy(&out.stderr);
    match out.status.code() {
        Some(0) => {
            let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
                panic!(
                    "{args:?}: stdout is not JSON ({e}): {}",
                    String::from_utf8_lossy(&out.stdout)
                )
            });
            check_finite_json(&v, "");
            assert!(
                v["simulation"]["coverage"]
                    .as_array()
                    .is_some_and(|c| !c.is_empty()),
                "{args:?}"
            );
            true
        }
        Some(2) => {
            assert!(
                err.contains("error") && !err.contains("panicked"),
                "{args:?}: {err}"
            );
            false
        }
        c => panic!("{args:?}: exit {c:?}: {err}"),
    }
}

#[test]
fn eval_rejects_bad_input_before_any_work_with_the_parameter_named() {
    let cases: &[(&[&str], &str)] = &[
        // `--variant` is the hidden former name of `--analysis`.
        (
            &["--scheme", "conventional2", "--variant", "paper"],
            "analysis",
        ),
        (&["--scheme", "without", "--analysis", "bogus"], "analysis"),
        (&["--threads", "0"], "threads"),
        (&["--threads", "100000000"], "threads"),
        (&["--alpha", "nan"], "α"),
        (&["--lambda", "inf"], "λ"),
        (&["--m", "0.3"], "Nakagami m"),
        (&["--drops", "0"], "drops"),
        (&["--drops", "10000000000000"], "drops"),
        (&["--seed", "18446744073709551615"], "seed"),
        (&["--thresholds-db", "1e300"], "threshold"),
        (&["--scheme", "delaunay", "--k", "4"], "CoMP set size"),
        // k exists once: a number in the scheme's name that disagrees with --k is an error
        // naming both (the old CLI let --k win silently).
        (&["--scheme", "proposed3", "--k", "2"], "CoMP set size"),
        (&["--scheme", "conventional3", "--k", "2"], "CoMP set size"),
        (&["--variant", "bogus"], "analysis"),
        (&["--scheme", "bogus"], "scheme"),
    ];
    for (args, name) in cases {
        let t0 = Instant::now();
        let out = run_bounded(uavcomp().arg("eval").args(*args), Duration::from_secs(30));
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(name) && err.contains("must be"),
            "{args:?}: {err}"
        );
        // Rejected before any simulation: well under a second of work.
        assert!(
            t0.elapsed() < Duration::from_secs(10),
            "{args:?} took {:?}",
            t0.elapsed()
        );
    }
}

/// log-uniform in [lo, hi], or (one time in sixteen) a hostile value.
fn value(g: &mut Gen, lo: f64, hi: f64) -> String {
    if g.next().is_multiple_of(16) {
        return g
            .pick(&["0", "-1", "nan", "inf", "-inf", "1e308", "1e-308", "x", ""])
            .into();
    }
    format!("{}", lo * (hi / lo).powf(g.unit()))
}

fn random_flags(g: &mut Gen) -> Vec<String> {
    let mut a: Vec<String> = vec!["eval".into(), "--json".into()];
    let mut flag = |name: &str, v: String| {
        a.push(format!("--{name}"));
        a.push(v);
    };
    flag("alpha", value(g, 2.1, 6.0));
    flag("lambda", value(g, 0.5, 50.0));
    flag("m", value(g, 0.5, 6.0));
    flag("omega", value(g, 0.1, 10.0));
    flag("hmin", value(g, 1.0, 100.0));
    flag("hmax", value(g, 100.0, 400.0));
    flag("radius", value(g, 1000.0, 4000.0));
    flag("drops", g.pick(&["1", "2", "100", "500", "0", "-3"]).into());
    flag("threads", g.pick(&["1", "2", "0", "5000"]).into());
    flag(
        "seed",
        g.pick(&["0", "1", "9223372036854775807", "-1"]).into(),
    );
    flag(
        "thresholds-db",
        g.pick(&[
            "-10,0,10", "0", "-3.5,2", "5", "-10,0,10", "0", "nan", "1e9", "",
        ])
        .into(),
    );
    let scheme = g.pick(&[
        "proposed",
        "without",
        "proposed2",
        "conventional2",
        "nearest3d1",
        "delaunay",
        "bogus",
    ]);
    flag("scheme", scheme.into());
    if g.next().is_multiple_of(2) {
        flag(
            "analysis",
            g.pick(&[
                "paper",
                "gamma-exact-moments-excluded",
                "gamma-corrected-campbell",
                "bogus",
            ])
            .into(),
        );
    } else if scheme.starts_with("proposed") || scheme == "without" {
        // Never the default `best` (the exact route at k > 1 is legitimately slow), nor
        // conditional-gamma (its bounded work is tested in tests/tests/analysis_bounded.rs and
        // by `conditional_gamma_with_small_heights_finishes`).
        flag("analysis", "paper".into());
    }
    a
}

#[test]
fn random_flags_never_panic_hang_or_print_nan() {
    let mut g = Gen(20240101);
    let mut ok = 0;
    for _ in 0..32 {
        let args = random_flags(&mut g);
        let out = run_bounded(uavcomp().args(&args), RUN_LIMIT);
        ok += usize::from(assert_clean(&args, &out));
    }
    // Both outcomes occur: the generator reaches valid and invalid input.
    assert!((2..32).contains(&ok), "{ok} of 32 runs succeeded");
}

#[test]
fn random_toml_never_panics_hangs_or_prints_nan() {
    let mut g = Gen(7);
    let d = scratch("fuzz-toml");
    let mut ok = 0;
    for i in 0..16 {
        let mut text = String::new();
        for (key, lo, hi) in [
            ("alpha", 2.1, 6.0),
            ("lambda", 0.5, 50.0),
            ("m", 0.5, 6.0),
            ("radius", 1000.0, 4000.0),
        ] {
            if !g.next().is_multiple_of(3) {
                let v = value(&mut g, lo, hi);
                // Numbers as numbers, the rest as they come (strings, empty, junk).
                let v = if v.parse::<f64>().is_ok() && !v.contains("inf") && !v.contains("nan") {
                    v
                } else {
                    format!("\"{v}\"")
                };
                let _ = writeln!(text, "{key} = {v}");
            }
        }
        text.push_str(g.pick(&[
            "drops = 300\n",
            "drops = 0\n",
            "drops = \"many\"\n",
            "bogus_key = 1\n",
            "drops = 200\nthresholds_db = []\n",
            "[table]\n",
        ]));
        text.push_str(g.pick(&[
            "scheme = \"without\"\n",
            "scheme = \"proposed2\"\n",
            "scheme = \"conventional3\"\n",
            "scheme = 4\n",
            "",
            "",
        ]));
        text.push_str("analysis = \"paper\"\n");
        let f = d.join(format!("s{i}.toml"));
        std::fs::write(&f, &text).unwrap();
        let args = vec![
            "eval".to_string(),
            "--json".into(),
            "--config".into(),
            f.display().to_string(),
        ];
        let out = run_bounded(uavcomp().args(&args), RUN_LIMIT);
        ok += usize::from(assert_clean(&[text], &out));
    }
    assert!((2..16).contains(&ok), "{ok} of 16 runs succeeded");
}

#[test]
fn a_killed_study_resumes_to_the_bytes_of_an_uninterrupted_run() {
    let d = scratch("resume");
    let plan = d.join("plan.toml");
    std::fs::write(&plan, SMALL_STUDY).unwrap();
    let study = |out: &std::path::Path| {
        let mut c = uavcomp();
        c.arg("study")
            .arg(&plan)
            .arg("--out")
            .arg(out)
            .args(["--threads", "1", "--quiet"]);
        c
    };
    let whole = d.join("whole");
    let o = run_bounded(&mut study(&whole), Duration::from_mins(5));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let killed = d.join("killed");
    let mut child = study(&killed).spawn().unwrap();
    let parts = killed.join("parts");
    let t0 = Instant::now();
    let count = || {
        std::fs::read_dir(&parts).map_or(0, |r| {
            r.filter_map(Result::ok)
                .filter(|e| e.path().extension().is_some_and(|x| x == "toml"))
                .count()
        })
    };
    while count() < 2 {
        assert!(t0.elapsed() < Duration::from_mins(5), "no part after 300 s");
        assert!(
            child.try_wait().unwrap().is_none(),
            "finished before it could be killed"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!killed.join("coverage.csv").exists());
    let before: Vec<_> = std::fs::read_dir(&parts)
        .unwrap()
        .filter_map(Result::ok)
        .filter(|e| e.path().extension().is_some_and(|x| x == "toml"))
        .map(|e| (e.path(), e.metadata().unwrap().modified().unwrap()))
        .collect();
    assert!(before.len() < 8, "all parts were done before the kill");
    let o = run_bounded(&mut study(&killed), Duration::from_mins(5));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // The parts finished before the kill were not recomputed.
    for (p, t) in before {
        assert_eq!(
            std::fs::metadata(&p).unwrap().modified().unwrap(),
            t,
            "{} recomputed",
            p.display()
        );
    }
    assert_same_finals(&whole, &killed);
    // Rerunning a finished study computes nothing and changes no byte.
    let o = run_bounded(&mut study(&killed), Duration::from_mins(1));
    assert!(o.status.success());
    assert_same_finals(&whole, &killed);
}

/// Found by the fuzz test above: the conditional-Gamma analysis with α = 4.95, λ = 1.5 /km²,
/// m = 4.14, Hmin = 2.4 m, k = 2 ran for minutes. The cause: the conditional Gamma fits are
/// degenerate there (signal shape ≈ 6e-4 as r_k grows, interference shape → 0 at the disk's
/// edge), and each `Eq: CP` rule then ran to its 20 000-node budget. Now the route's
/// constructor probes the fits and refuses with a typed error naming the shapes, at once; the
/// scenario is valid, so `eval` prints the simulation and the analysis' reason (exit 0);
/// `RUN_LIMIT` is the hang guard.
#[test]
fn conditional_gamma_with_small_heights_finishes() {
    let args: Vec<String> = [
        "eval",
        "--json",
        "--alpha",
        "4.951188162323891",
        "--lambda",
        "1.524414378747311",
        "--m",
        "4.142354229451672",
        "--omega",
        "2.797706660990674",
        "--hmin",
        "2.3965650696333007",
        "--hmax",
        "117.88997851221478",
        "--radius",
        "1038.794907631404",
        "--drops",
        "500",
        "--scheme",
        "proposed2",
        "--analysis",
        "conditional-gamma",
    ]
    .map(String::from)
    .to_vec();
    let out = run_bounded(uavcomp().args(&args), RUN_LIMIT);
    assert!(assert_clean(&args, &out), "expected the simulation");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["analysis"].is_null(), "{v}");
    let notes = v["notes"].to_string();
    assert!(
        notes.contains("conditional-gamma cannot evaluate this network") && notes.contains("ν = "),
        "{notes}"
    );
}
