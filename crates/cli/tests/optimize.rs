//! `uavcomp optimize`: bad plans refused with exit 2 before any folder exists; the files of a
//! run, identical for 1 and 2 threads; an infeasible target is an answer (exit 0); the optimum's
//! scenario is the design's network and `eval` gives its analysis value bit for bit.

mod common;

use common::{run_bounded, scratch, uavcomp};
use std::path::Path;
use std::time::Duration;
use uavcomp_cli::optimize::{Plan, PlanFile};

const LIMIT: Duration = Duration::from_mins(10);

/// A (height, λ) design at the paper's channel with k = 1 and m = 2 (the closed k = 1 form:
/// fast): the largest area spectral efficiency whose coverage at 0 dB stays ≥ `target`.
fn ase_plan(target: f64) -> String {
    format!(
        r#"
[fixed]
k = 1
drops = 6000
seed = 3

[[variable]]
name = "height"
bounds = [10.0, 300.0]

[[variable]]
name = "lambda"
bounds = [2.0, 40.0]

[objective]
maximise = "area_spectral_efficiency"

[[constraint]]
quantity = "coverage"
threshold_db = 0.0
at_least = {target}

[optimizer]
max_iterations = 40

[verify]
curve_points = 7
"#
    )
}

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

#[test]
fn bad_plans_exit_2_before_any_work() {
    let d = scratch("optimize-bad");
    let ok_head = "[fixed]\nk = 1\n";
    let var = "[[variable]]\nname = \"height\"\nbounds = [10.0, 300.0]\n";
    let obj = "[objective]\nmaximise = \"coverage\"\nthreshold_db = 0.0\n";
    let cases: Vec<(String, &str)> = vec![
        (
            format!("{ok_head}[[variable]]\nname = \"heigth\"\nbounds = [1.0, 2.0]\n{obj}"),
            "'heigth'",
        ),
        (
            format!("{ok_head}[[variable]]\nname = \"height\"\nbounds = [300.0, 10.0]\n{obj}"),
            "lo < hi",
        ),
        (
            format!("{ok_head}[[variable]]\nname = \"height\"\nbounds = [10.0, 10.0]\n{obj}"),
            "lo < hi",
        ),
        (
            format!("{ok_head}[[variable]]\nname = \"height\"\nbounds = [10.0]\n{obj}"),
            "[lo, hi]",
        ),
        (
            format!("{ok_head}[[variable]]\nname = \"height\"\nbounds = [10.0, 2e6]\n{obj}"),
            "height",
        ),
        (
            format!("{ok_head}[[variable]]\nname = \"k\"\nbounds = [1.0, 20.0]\n{obj}"),
            "analysis 'exact' cannot evaluate",
        ),
        (
            format!("{ok_head}{var}[objective]\nmaximise = \"coverage\"\n"),
            "without threshold_db",
        ),
        (
            format!("{ok_head}{var}[objective]\nmaximise = \"rate\"\nminimise = \"lambda\"\n"),
            "exactly one of",
        ),
        (
            format!("{ok_head}{var}[objective]\nmaximise = \"rate\"\nthreshold_db = 0.0\n"),
            "does not use it",
        ),
        (
            format!("{ok_head}{var}[objective]\nmaximise = \"happiness\"\n"),
            "'happiness'",
        ),
        (
            format!(
                "{ok_head}{var}[objective]\nmaximise = \"reliability\"\nthreshold_db = 0.0\nreliability = 0.9\n"
            ),
            "not implemented yet",
        ),
        (
            format!("{ok_head}{var}[objective]\nminimise = \"lambda\"\n"),
            "without the variable lambda",
        ),
        (
            format!("{ok_head}thresholds_db = [0.0]\n{var}{obj}"),
            "thresholds_db",
        ),
        (
            format!("[fixed]\nscheme = \"delaunay\"\n{var}{obj}"),
            "scheme",
        ),
        (format!("[fixed]\nhmin = 20.0\n{var}{obj}"), "height"),
        (
            format!("{ok_head}{var}{obj}[[constraint]]\nquantity = \"coverage\"\nat_least = 0.9\n"),
            "without threshold_db",
        ),
        (
            format!("{ok_head}{var}{obj}[[constraint]]\nquantity = \"rate\"\nat_least = -1.0\n"),
            "at_least",
        ),
        (
            format!("{ok_head}{var}{obj}[optimizer]\nmethod = \"simplex\"\n"),
            "'simplex'",
        ),
        (
            format!("{ok_head}{var}{obj}[optimizer]\nscan_points = 100\n"),
            "scan_points",
        ),
        (
            format!("{ok_head}{var}{obj}[verify]\ncurve_points = 1\n"),
            "curve_points",
        ),
        (
            format!("{ok_head}{var}{obj}[verify]\nsensitivity = 0.0\n"),
            "sensitivity",
        ),
        (format!("{ok_head}{var}{obj}[extra]\nx = 1\n"), "extra"),
    ];
    for (i, (text, want)) in cases.iter().enumerate() {
        let plan = write(&d, &format!("bad{i}.toml"), text);
        let out = d.join(format!("out{i}"));
        let o = run_bounded(
            uavcomp()
                .args(["optimize"])
                .arg(&plan)
                .arg("--out")
                .arg(&out),
            LIMIT,
        );
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "case {i}: {err}");
        assert!(err.contains(want), "case {i}: wanted '{want}' in: {err}");
        assert!(
            !out.exists(),
            "case {i}: the folder was created before the refusal"
        );
    }
}

/// The files of a run, the same bits for 1 and 2 threads (only `run` in optimum.json differs),
/// and `eval` of `optimum.toml` gives the analysis's value at the optimum bit for bit.
#[test]
fn a_run_writes_its_files_identically_for_any_thread_count() {
    let d = scratch("optimize-run");
    let plan = write(&d, "ase.toml", &ase_plan(0.35));
    let mut outs = Vec::new();
    for threads in ["1", "2"] {
        let out = d.join(format!("out-{threads}"));
        let o = run_bounded(
            uavcomp()
                .args(["optimize", "--quiet", "--threads", threads])
                .arg(&plan)
                .arg("--out")
                .arg(&out),
            LIMIT,
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(
            stdout.starts_with("maximise area spectral efficiency"),
            "{stdout}"
        );
        outs.push(out);
    }
    for f in [
        "evaluations.csv",
        "curves.csv",
        "sensitivity.csv",
        "optimum.toml",
        "curve-height.png",
        "curve-height.svg",
        "curve-lambda.png",
        "REPORT.md",
    ] {
        assert!(outs[1].join(f).is_file(), "{f} missing");
        if f != "REPORT.md" {
            assert_eq!(
                std::fs::read(outs[0].join(f)).unwrap(),
                std::fs::read(outs[1].join(f)).unwrap(),
                "{f} differs between 1 and 2 threads"
            );
        }
    }
    let (mut a, mut b) = (
        json(&outs[0].join("optimum.json")),
        json(&outs[1].join("optimum.json")),
    );
    assert_eq!(a["run"]["threads"], 1);
    let report = std::fs::read_to_string(outs[1].join("REPORT.md")).unwrap();
    assert!(
        report.contains(b["run"]["run_id"].as_str().unwrap()),
        "{report}"
    );
    a.as_object_mut().unwrap().remove("run");
    b.as_object_mut().unwrap().remove("run");
    assert_eq!(a, b);
    assert_eq!(a["feasible"], true);
    assert_eq!(a["optimizer"]["method"], "nelder-mead");
    let cov = a["constraints"][0]["value"].as_f64().unwrap();
    // The target is active: the density rises until the coverage meets it.
    assert!((0.35..0.351).contains(&cov), "{cov}");
    // The Monte Carlo check: the constraint's coverage within 4σ of the simulation.
    let q = &a["simulation"]["quantities"];
    for q in q.as_array().unwrap() {
        assert!(q["z"].as_f64().unwrap().abs() < 4.0, "{q}");
    }
    // eval of the optimum's scenario: the same network, the same analysis bits.
    let o = run_bounded(
        uavcomp()
            .args(["eval", "--json", "--drops", "1", "--config"])
            .arg(outs[0].join("optimum.toml")),
        LIMIT,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let e: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let p = e["analysis"]["coverage"][0]["p"].as_f64().unwrap();
    assert_eq!(p.to_bits(), cov.to_bits(), "eval {p} vs optimum {cov}");
}

/// A target no design meets: exit 0, infeasible, the best value reached; a rerun into the
/// folder replaces the run, a foreign folder is refused.
#[test]
fn an_infeasible_target_is_an_answer() {
    let d = scratch("optimize-infeasible");
    let plan = write(&d, "ase.toml", &ase_plan(0.999));
    let out = d.join("out");
    for _ in 0..2 {
        let o = run_bounded(
            uavcomp()
                .args(["optimize", "--quiet"])
                .arg(&plan)
                .arg("--out")
                .arg(&out),
            LIMIT,
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(String::from_utf8_lossy(&o.stdout).starts_with("infeasible:"));
    }
    let r = json(&out.join("optimum.json"));
    assert_eq!(r["feasible"], false);
    assert_eq!(r["constraints"][0]["met"], false);
    let best = r["constraints"][0]["value"].as_f64().unwrap();
    assert!(best < 0.999 && best > 0.3, "{best}");
    assert!(
        std::fs::read_to_string(out.join("REPORT.md"))
            .unwrap()
            .contains("infeasible")
    );
    let foreign = d.join("foreign");
    std::fs::create_dir_all(&foreign).unwrap();
    std::fs::write(foreign.join("notes.txt"), "mine").unwrap();
    let o = run_bounded(
        uavcomp()
            .args(["optimize", "--quiet"])
            .arg(&plan)
            .arg("--out")
            .arg(&foreign),
        LIMIT,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not empty"));
}

/// The optimum's scenario resolves to the design's network, over random design points of
/// every parameter: one mapping of variables onto the model, not two that drift.
#[test]
fn design_points_and_scenarios_are_the_same_network() {
    let plans = [
        r#"
[fixed]
radius = 2000.0
[[variable]]
name = "height"
bounds = [0.0, 500.0]
[[variable]]
name = "lambda"
bounds = [0.5, 80.0]
[[variable]]
name = "alpha"
bounds = [2.1, 5.0]
[[variable]]
name = "k"
bounds = [1.0, 6.0]
[objective]
maximise = "coverage"
threshold_db = 0.0
"#,
        r#"
[fixed]
hmin = 5.0
[fixed.channel]
environment = "suburban"
frequency_ghz = 3.5
bandwidth_mhz = 20.0
[[variable]]
name = "hmin"
bounds = [10.0, 60.0]
[[variable]]
name = "hmax"
bounds = [60.0, 400.0]
[[variable]]
name = "tx_power_dbm"
bounds = [-10.0, 40.0]
[[variable]]
name = "channel.antennas"
bounds = [1.0, 4.0]
[[variable]]
name = "k"
bounds = [1.0, 3.0]
[objective]
minimise = "tx_power_dbm"
[[constraint]]
quantity = "coverage"
threshold_db = -3.0
at_least = 0.5
"#,
    ];
    let mut seed = 17u64;
    let mut uniform = || {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for text in plans {
        let file: PlanFile = toml::from_str(text).unwrap();
        let plan = Plan::new(file).unwrap();
        let p = plan.problem();
        for _ in 0..50 {
            let x: Vec<f64> = p.variables().iter().map(|v| v.at(uniform())).collect();
            let from_scenario = plan.scenario_at(&x).unwrap().resolve().unwrap();
            assert_eq!(
                from_scenario.network(),
                &p.network_at(&x).unwrap(),
                "at {}",
                p.describe(&x)
            );
        }
    }
}
