//! `uavcomp plot` and the default plots of `uavcomp study`: files written through the project's
//! plot layer, every drawn point read back from the study's CSV, bad axes refused with exit 2
//! and the valid names listed.

mod common;

use common::{SMALL_STUDY, run_bounded, scratch, uavcomp};
use std::path::{Path, PathBuf};
use std::time::Duration;
use uavcomp_cli::plot::{Output, PlotSpec, figure};

const LIMIT: Duration = Duration::from_mins(5);

/// The small study (8 points: alpha × lambda × k), run by the binary into `name/out`.
fn small_study(name: &str) -> PathBuf {
    let d = scratch(name);
    let plan = d.join("plan.toml");
    std::fs::write(&plan, SMALL_STUDY).unwrap();
    let out = d.join("out");
    let o = run_bounded(
        uavcomp()
            .arg("study")
            .arg(&plan)
            .arg("--out")
            .arg(&out)
            .args(["--quiet", "--threads", "2"]),
        LIMIT,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

fn assert_png_svg(stem: &Path) {
    let png = std::fs::read(stem.with_extension("png")).unwrap();
    assert!(
        png.starts_with(b"\x89PNG\r\n\x1a\n"),
        "{} is not a PNG",
        stem.display()
    );
    let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
    assert!(svg.contains("<svg"), "{} is not an SVG", stem.display());
}

#[test]
fn a_study_writes_its_default_plots_and_plot_draws_any_axis() {
    let out = small_study("plot-files");
    assert_png_svg(&out.join("coverage"));
    assert_png_svg(&out.join("rate"));
    let o = run_bounded(
        uavcomp().arg("plot").arg(&out).args([
            "--y", "rate", "--x", "lambda", "--facet", "k", "--curves", "alpha",
        ]),
        LIMIT,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_png_svg(&out.join("plot-rate-lambda-by-k-per-alpha"));
    let stem = out.join("mine");
    let o = run_bounded(
        uavcomp()
            .arg("plot")
            .arg(&out)
            .args([
                "--x",
                "alpha",
                "--curves",
                "threshold",
                "--at",
                "k=2",
                "--simulation-only",
                "--out",
            ])
            .arg(&stem),
        LIMIT,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_png_svg(&stem);
}

/// Every plotted point is a (x, y) of the CSV rows selected by the panel, curve and held axes;
/// every selected row with a number is plotted; the plot layer's own rules hold.
#[test]
fn plotted_points_are_the_csv_rows() {
    let out = small_study("plot-data");
    let mut spec = PlotSpec::new(Output::Coverage);
    spec.x = Some("lambda".into());
    spec.facet = Some("k".into());
    spec.curves = Some("alpha".into());
    spec.at = vec![("threshold".into(), "0".into())];
    let fig = figure(&out, &spec).unwrap();
    let mut csv = csv::Reader::from_path(out.join("coverage.csv")).unwrap();
    let head = csv.headers().unwrap().clone();
    let col = |n: &str| head.iter().position(|h| h == n).unwrap();
    let rows: Vec<csv::StringRecord> = csv.records().map(Result::unwrap).collect();
    let mut panels = 0;
    for cell in &fig.cells {
        let output::plot::Chart::D2(p) = &cell.chart else {
            continue;
        };
        panels += 1;
        let k = p.title.strip_prefix("k = ").unwrap();
        assert_eq!(
            p.series.len(),
            4,
            "{}: 2 alphas × (analysis, simulation)",
            p.title
        );
        for s in &p.series {
            let alpha = s
                .label
                .strip_prefix("alpha = ")
                .unwrap()
                .split(',')
                .next()
                .unwrap();
            let (ycol, sim) = if s.label.contains("simulation") {
                ("sim_coverage", true)
            } else {
                ("analysis_paper_coverage", false)
            };
            let mut want: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| {
                    r[col("k")] == *k
                        && r[col("alpha")].parse::<f64>().unwrap() == alpha.parse::<f64>().unwrap()
                        && r[col("threshold_db")].parse::<f64>().unwrap() == 0.0
                })
                .map(|r| {
                    (
                        r[col("lambda_per_km2")].parse().unwrap(),
                        r[col(ycol)].parse().unwrap(),
                    )
                })
                .collect();
            want.sort_by(|a, b| a.0.total_cmp(&b.0));
            assert_eq!(want.len(), 2);
            assert_eq!(s.points, want, "{} / {}", p.title, s.label);
            if sim {
                let e = s.errors.as_ref().expect("simulation has CI bars");
                for ((x, y), (lo, hi)) in s.points.iter().zip(e) {
                    let r = rows
                        .iter()
                        .find(|r| {
                            r[col("k")] == *k
                                && r[col("lambda_per_km2")].parse::<f64>().unwrap() == *x
                                && r[col("sim_coverage")].parse::<f64>().unwrap() == *y
                        })
                        .unwrap();
                    let ci: f64 = r[col("sim_coverage_ci95")].parse().unwrap();
                    assert!(ci > 0.0);
                    assert_eq!((*lo, *hi), (y - ci, y + ci));
                }
            }
        }
    }
    assert_eq!(panels, 2);
    let layout = output::plot::render(&fig, &out.join("check")).unwrap();
    assert!(layout.problems().is_empty(), "{:?}", layout.problems());
}

#[test]
fn bad_axes_and_outputs_exit_2_naming_the_valid_ones() {
    let out = small_study("plot-bad");
    let cases: &[(&[&str], &[&str])] = &[
        (&["--x", "beta"], &["'beta'", "alpha, lambda, k, threshold"]),
        (
            &["--facet", "gamma"],
            &["--facet", "alpha, lambda, k, threshold"],
        ),
        (
            &["--y", "rate", "--x", "threshold"],
            &["'threshold'", "alpha, lambda, k"],
        ),
        (&["--y", "sinr"], &["sinr", "coverage, rate"]),
        (&["--x", "k", "--curves", "k"], &["twice"]),
        (&["--at", "k=5"], &["'5'", "1, 2"]),
        (&["--at", "k"], &["AXIS=VALUE"]),
    ];
    for (args, words) in cases {
        let o = run_bounded(uavcomp().arg("plot").arg(&out).args(*args), LIMIT);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        for w in *words {
            assert!(err.contains(w), "{args:?}: '{w}' not in: {err}");
        }
    }
    // Not a study folder: bad input (exit 2) naming the file it needs.
    let o = run_bounded(uavcomp().arg("plot").arg(out.join("nothing")), LIMIT);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("meta.json"), "{err}");
}

/// 4 α × 3 heights on a SINR channel (a link budget), simulation only: a coverage figure of
/// four panels (a curve per height) and a rate figure against α of three panels.
const PANEL_STUDY: &str = r#"
[fixed]
radius = 1500.0
drops = 4096
seed = 5
thresholds_db = [-10.0, -8.0, -6.0, -4.0, -2.0, 0.0, 2.0, 4.0, 6.0, 8.0, 10.0]
[fixed.channel]
tx_power_dbm = 20.0
[[axis]]
name = "alpha"
values = [2.5, 3.0, 3.5, 4.0]
[[axis]]
name = "height"
values = [20.0, 50.0, 100.0]
[outputs]
analysis = []
"#;

fn panel_study() -> &'static PathBuf {
    static R: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    R.get_or_init(|| common::reference_run("plot-panels", PANEL_STUDY))
}

/// The figure rules of `cargo xtask repro`'s smoke test, spelled out on a study figure's
/// layout: no two tick labels overlap, legends clear of the data and of every plot area, each
/// panel keeps most of its width, every labelled series is in a legend.
fn assert_readable(l: &output::plot::Layout, what: &str) {
    assert!(l.problems().is_empty(), "{what}: {:?}", l.problems());
    let ticks: Vec<_> = l.panels.iter().flat_map(|p| &p.ticks).collect();
    assert!(ticks.len() >= 4 * l.panels.len(), "{what}: too few ticks");
    for (i, a) in ticks.iter().enumerate() {
        for b in &ticks[i + 1..] {
            let apart = a.rect[2] < b.rect[0]
                || b.rect[2] < a.rect[0]
                || a.rect[3] < b.rect[1]
                || b.rect[3] < a.rect[1];
            assert!(apart, "{what}: ticks '{}' and '{}' overlap", a.text, b.text);
        }
    }
    for p in &l.panels {
        let width = p.plot_area[2] - p.plot_area[0];
        assert!(width >= 465, "{what} '{}': plot {width} px of 620", p.title);
        if let Some([x0, y0, x1, y1]) = p.legend {
            for s in &p.series {
                assert!(
                    !s.pixels
                        .iter()
                        .any(|&[x, y]| x >= x0 && x <= x1 && y >= y0 && y <= y1),
                    "{what} '{}': legend over '{}'",
                    p.title,
                    s.label
                );
            }
        }
    }
    if l.panels.len() > 1 {
        assert_eq!(l.legends.len(), 1, "{what}: one shared legend");
        assert!(l.panels.iter().all(|p| p.legend.is_none()), "{what}");
    }
}

#[test]
fn study_plots_are_readable_sinr_labelled_with_units_and_every_value_ticked() {
    let out = panel_study();
    assert_png_svg(&out.join("coverage"));
    assert_png_svg(&out.join("rate"));
    // The default coverage figure: a panel per α, a curve per height.
    let mut cov = PlotSpec::new(Output::Coverage);
    cov.facet = Some("alpha".into());
    cov.curves = Some("height".into());
    let fig = figure(out, &cov).unwrap();
    let l = output::plot::render(&fig, &out.join("check-coverage")).unwrap();
    assert_readable(&l, "coverage");
    assert_eq!(l.panels.len(), 4);
    let p = &l.panels[0];
    assert_eq!(p.title, "alpha = 2.5");
    assert_eq!(p.axes[0].label, "SINR threshold θ (dB)");
    assert!(
        p.axes[1].label.contains("P(SINR > θ)"),
        "{}",
        p.axes[1].label
    );
    assert!(
        l.legends[0]
            .entries
            .iter()
            .any(|(e, _)| e == "height = 20 m, simulation (95 % CI)"),
        "{:?}",
        l.legends[0].entries
    );
    // The default rate figure: against α, a panel per height; every α ticked, the last too.
    let mut rate = PlotSpec::new(Output::Rate);
    rate.x = Some("alpha".into());
    rate.facet = Some("height".into());
    let fig = figure(out, &rate).unwrap();
    let l = output::plot::render(&fig, &out.join("check-rate")).unwrap();
    assert_readable(&l, "rate");
    let titles: Vec<&str> = l.panels.iter().map(|p| p.title.as_str()).collect();
    assert_eq!(titles, ["height = 20 m", "height = 50 m", "height = 100 m"]);
    for p in &l.panels {
        let xs: Vec<&str> = p
            .ticks
            .iter()
            .filter(|t| t.axis == "x")
            .map(|t| t.text.as_str())
            .collect();
        assert_eq!(xs, ["2.5", "3", "3.5", "4"], "{}", p.title);
    }
}

#[test]
fn plot_at_names_its_files_after_the_selection() {
    let out = panel_study();
    for h in ["50", "100"] {
        let at = format!("height={h}");
        let o = run_bounded(uavcomp().arg("plot").arg(out).args(["--at", &at]), LIMIT);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert_png_svg(&out.join(format!("plot-coverage-threshold-at-height-{h}")));
    }
}
