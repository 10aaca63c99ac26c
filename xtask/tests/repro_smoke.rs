//! `cargo xtask repro` and `eval` end to end on a tiny budget: every promised file exists and
//! parses, CSVs are identical for any --jobs, bad input exits with code 2.
#![allow(missing_docs)]

use std::path::{Path, PathBuf};
use std::process::Command;

fn xtask() -> Command {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
}

fn out_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn header(path: &Path) -> Vec<String> {
    let mut r = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let h: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    let n = r.records().collect::<Result<Vec<_>, _>>().unwrap().len();
    assert!(n > 0, "{} has no rows", path.display());
    h
}

/// Reads a CSV as rows of (column → text).
fn rows(path: &Path) -> Vec<std::collections::HashMap<String, String>> {
    csv::Reader::from_path(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .deserialize()
        .map(Result::unwrap)
        .collect()
}

/// The rules every rendered figure keeps, checked from the layout each figure recorded (its own
/// pixel coordinates): within a panel every labelled series has its own (colour, line, marker);
/// every axis has a title and a unit (or is declared dimensionless); no legend box comes near a
/// drawn data pixel of its panel; every plotted series of figs 4–9 and of the serving and
/// claims extensions names its CSV rows, and the plotted numbers are in them.
fn check_figures(out: &Path) {
    use output::plot::{Layout, Unit};
    // (job folder, figure stem): the paper's figures, then the extensions' figures.
    let figures = ["fig2", "fig4", "fig5", "fig6", "fig7", "fig8", "fig9"]
        .map(|f| (f, f))
        .into_iter()
        .chain([
            ("serving", "serving_time"),
            ("serving", "serving_speed"),
            ("serving", "serving_links"),
            ("claims", "coverage_vs_k"),
            ("channel", "channel"),
            ("design", "design"),
        ]);
    for (fig, stem) in figures {
        let path = out.join(fig).join(format!("{stem}.layout.json"));
        let l: Layout = serde_json::from_str(&std::fs::read_to_string(&path).unwrap())
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(!l.panels.is_empty(), "{fig}: no panels");
        // The layer's own verdict, then the same rules spelled out independently.
        assert!(l.problems().is_empty(), "{fig}: {:?}", l.problems());
        for p in &l.panels {
            let labelled: Vec<_> = p.series.iter().filter(|s| !s.label.is_empty()).collect();
            let styles: std::collections::HashSet<_> = labelled
                .iter()
                .map(|s| (s.style.color, s.style.line, s.style.marker))
                .collect();
            assert_eq!(
                styles.len(),
                labelled.len(),
                "{fig} '{}': styles repeat",
                p.title
            );
            for a in &p.axes {
                assert!(
                    !a.title.trim().is_empty(),
                    "{fig} '{}': untitled axis",
                    p.title
                );
                match &a.unit {
                    Unit::Of(u) => assert!(
                        !u.trim().is_empty() && a.label.ends_with(&format!("({u})")),
                        "{fig} '{}': axis '{}'",
                        p.title,
                        a.label
                    ),
                    Unit::None => {}
                }
            }
            if let Some([x0, y0, x1, y1]) = p.legend {
                for s in &p.series {
                    for &[x, y] in &s.pixels {
                        assert!(
                            !(x >= x0 && x <= x1 && y >= y0 && y <= y1),
                            "{fig} '{}': legend over '{}' at ({x}, {y})",
                            p.title,
                            s.label
                        );
                    }
                }
            }
            for s in &labelled {
                let Some(src) = &s.source else {
                    // fig2 draws a geometry, not a table.
                    assert!(
                        fig == "fig2",
                        "{fig} '{}': series '{}' names no CSV",
                        p.title,
                        s.label
                    );
                    continue;
                };
                let table: Vec<Vec<f64>> = rows(&out.join(fig).join(&src.file))
                    .into_iter()
                    .filter(|r| src.filter.iter().all(|(c, v)| r[c] == *v))
                    .map(|r| src.columns.iter().map(|c| r[c].parse().unwrap()).collect())
                    .collect();
                assert!(
                    !table.is_empty(),
                    "{fig} '{}': no rows for {src:?}",
                    s.label
                );
                let close =
                    |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1e-300);
                for point in &s.data {
                    // Compare the trailing coordinates the source names (a radius line names y only).
                    let tail = &point[point.len() - src.columns.len()..];
                    assert!(
                        table
                            .iter()
                            .any(|row| row.iter().zip(tail).all(|(a, b)| close(*a, *b))),
                        "{fig} '{}': point {point:?} of '{}' is not in {}",
                        p.title,
                        s.label,
                        src.file
                    );
                }
            }
        }
    }
}

#[test]
fn repro_writes_every_file_and_is_independent_of_jobs() {
    let out = out_dir("repro_all");
    let st = xtask()
        .args([
            "repro", "--drops", "4096", "--jobs", "2", "--layout", "--out",
        ])
        .arg(&out)
        .status()
        .unwrap();
    assert!(st.success());
    check_figures(&out);
    let agent = "t_s,uav,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,ex_m,ey_m,ez_m,evx_mps,evy_mps,evz_mps";
    let expect: &[(&str, &str)] = &[
        ("fig4/formation.csv", agent),
        ("fig6/tracking.csv", agent),
        ("fig6/ue.csv", "t_s,x_m,y_m,z_m,vx_mps,vy_mps"),
        ("fig6/error_norms.csv", "t_s,uav,ex_norm_m,ev_norm_mps"),
        ("fig5/admissible.csv", "t_s,ex_m,ey_m,ez_m,norm_m"),
        ("fig5/sets.csv", "set,radius_m,x_m,y_m"),
        ("fig7/pdf.csv", "quantity,variant,x,density,x_density"),
        (
            "fig8/coverage.csv",
            "alpha,lambda_per_km2,threshold_db,variant,coverage,ci95",
        ),
        (
            "fig8/rate.csv",
            "alpha,lambda_per_km2,variant,rate_nats,ci95",
        ),
        (
            "fig9/coverage.csv",
            "scheme,alpha,lambda_per_km2,threshold_db,coverage,ci95",
        ),
    ];
    for (file, h) in expect {
        assert_eq!(header(&out.join(file)).join(","), *h, "{file}");
    }
    for fig in [
        "fig2", "fig3", "fig4", "fig5", "fig6", "fig7", "fig8", "fig9",
    ] {
        let meta: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(fig).join("meta.json")).unwrap(),
        )
        .unwrap();
        for key in [
            "run_id",
            "parameters",
            "seed",
            "drops",
            "analysis_variant",
            "elapsed_s",
            "crate_version",
        ] {
            assert!(meta.get(key).is_some(), "{fig}/meta.json lacks {key}");
        }
        for ext in ["png", "svg"] {
            let p = out.join(fig).join(format!("{fig}.{ext}"));
            assert!(
                std::fs::metadata(&p).is_ok_and(|m| m.len() > 1000),
                "{}",
                p.display()
            );
        }
    }
    let report = std::fs::read_to_string(out.join("REPORT.md")).unwrap();
    assert!(report.contains("fig9/fig9.png") && report.contains("errata"));
    assert!(!report.contains("NaN"), "the report prints NaN");
    // The paper's Theorem 3 as printed is in the CSVs beside the exact route and the simulation.
    for file in ["fig8/coverage.csv", "fig8/rate.csv", "fig7/pdf.csv"] {
        let variants: std::collections::BTreeSet<String> = csv::Reader::from_path(out.join(file))
            .unwrap()
            .deserialize::<std::collections::HashMap<String, String>>()
            .map(|r| r.unwrap()["variant"].clone())
            .collect();
        assert!(
            variants.contains("gamma-literal-literal") && variants.contains("simulation"),
            "{file}: {variants:?}"
        );
    }
    let schemes: std::collections::BTreeSet<String> =
        csv::Reader::from_path(out.join("fig9/coverage.csv"))
            .unwrap()
            .records()
            .map(|r| r.unwrap()[0].to_string())
            .collect();
    assert_eq!(
        schemes.into_iter().collect::<Vec<_>>(),
        [
            "conventional1",
            "conventional2",
            "conventional3",
            "conventional4",
            "nearest3d1",
            "nearest3d2",
            "nearest3d3",
            "nearest3d4",
            "proposed",
            "without"
        ]
    );

    // Same seed, one job at a time: identical CSVs.
    let out1 = out_dir("repro_jobs1");
    let st = xtask()
        .args([
            "repro", "--drops", "4096", "--jobs", "1", "--fig", "fig9", "--fig", "fig7", "--fig",
            "fig6", "--out",
        ])
        .arg(&out1)
        .status()
        .unwrap();
    assert!(st.success());
    for file in ["fig9/coverage.csv", "fig7/pdf.csv", "fig6/tracking.csv"] {
        assert_eq!(
            std::fs::read(out.join(file)).unwrap(),
            std::fs::read(out1.join(file)).unwrap(),
            "{file}"
        );
    }
}

#[test]
fn eval_prints_the_promised_json_and_rejects_bad_input() {
    let o = xtask()
        .args([
            "eval",
            "--alpha",
            "2.8",
            "--lambda",
            "16",
            "--m",
            "2",
            "--scheme",
            "proposed",
            "--drops",
            "5000",
            "--seed",
            "1",
            "--threads",
            "1",
            "--thresholds-db",
            "-10,-5,0,5,10",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["analysis"]["coverage"].as_array().unwrap().len(), 5);
    assert!(v["analysis"]["ergodic_rate_nats"].as_f64().unwrap() > 0.0);
    for key in [
        "coverage",
        "ergodic_rate_nats",
        "ci95",
        "drops",
        "elapsed_s",
        "drops_per_s",
    ] {
        assert!(v["simulation"].get(key).is_some(), "simulation.{key}");
    }
    assert!(v["simulation"]["coverage"][2]["ci95"].as_f64().unwrap() > 0.0);
    // A scheme the analysis does not cover: analysis is null.
    let o = xtask()
        .args([
            "eval",
            "--scheme",
            "conventional2",
            "--drops",
            "2000",
            "--json",
        ])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["analysis"].is_null());
    // From a TOML file.
    let cfg = Path::new(env!("CARGO_TARGET_TMPDIR")).join("scenario.toml");
    std::fs::write(
        &cfg,
        "alpha = 3.0\nlambda = 8.0\nscheme = \"without\"\ndrops = 3000\nthresholds_db = [0.0]\n",
    )
    .unwrap();
    let o = xtask()
        .args(["eval", "--json", "--config"])
        .arg(&cfg)
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["simulation"]["coverage"].as_array().unwrap().len(), 1);
    assert_eq!(v["analysis"]["variant"], "exact");
    // Bad values and flags: exit code 2 with a message, never a panic.
    for args in [
        &["eval", "--m", "0.3"][..],
        &["eval", "--scheme", "bogus"],
        &["eval", "--alpha", "x"],
        &["eval", "--hmin", "400"],
        &["repro", "--fig", "fig1"],
        &["eval", "--drops", "0"],
    ] {
        let o = xtask().args(args).output().unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            !err.contains("panicked") && !err.trim().is_empty(),
            "{args:?}: {err}"
        );
    }
}
