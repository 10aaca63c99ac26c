//! `[outputs.density]`: the simulated histograms of S, I and the SIR and the analysis densities
//! at the bin centres (`density.csv`, `density.png|svg`). The histogram counts are the engine's
//! own (a direct whole run gives the same integers), the analysis cells are the model's
//! density at the bin centre, the intervals are Wilson's; a resumed run recomputes only what is
//! missing. (Shard layouts and partitions: `study_shards.rs`.)

mod common;

use common::{
    DENSITY_FINAL as FINAL, DENSITY_STUDY, assert_same_files, reference_run, run_whole, scratch,
    study_from,
};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use uavcomp::stochgeo::{Analysis, HeightLaw, Network, Quantity};
use uavcomp_cli::plot::{Output, PlotSpec, figure};
use uavcomp_cli::study::{Study, part_files};

fn study(dir: &Path) -> Study {
    study_from(dir, DENSITY_STUDY).unwrap()
}

fn reference() -> &'static PathBuf {
    static R: OnceLock<PathBuf> = OnceLock::new();
    R.get_or_init(|| reference_run("density-reference", DENSITY_STUDY))
}

type Rows = (csv::StringRecord, Vec<csv::StringRecord>);

fn read_csv(path: &Path) -> Rows {
    let mut r = csv::Reader::from_path(path).unwrap();
    let head = r.headers().unwrap().clone();
    (head, r.records().map(Result::unwrap).collect())
}

/// The Wilson 95 % half-width from its definition: the two roots p of
/// (p̂ − p)² = z² p (1 − p) / n, half their distance (independent of the closed form).
fn wilson_roots_half_width(count: u64, n: u64) -> f64 {
    let z: f64 = 1.959_963_984_540_054;
    let (nf, ph) = (n as f64, count as f64 / n as f64);
    // (1 + z²/n) p² − (2p̂ + z²/n) p + p̂² = 0
    let a = 1.0 + z * z / nf;
    let b = -(2.0 * ph + z * z / nf);
    let c = ph * ph;
    (b * b - 4.0 * a * c).sqrt() / (2.0 * a)
}

#[test]
fn density_rows_are_the_engines_histogram_and_the_models_density() {
    let out = reference();
    let d = scratch("density-check");
    let s = study(&d);
    let (head, rows) = read_csv(&out.join("density.csv"));
    let col = |n: &str| {
        head.iter()
            .position(|h| h == n)
            .unwrap_or_else(|| panic!("no column {n} in {head:?}"))
    };
    assert_eq!(rows.len(), 2 * 3 * 6);
    let quantities = [
        ("signal", Quantity::Signal),
        ("interference", Quantity::Interference),
        ("sir", Quantity::Sir),
    ];
    for (p, alpha) in [2.5, 3.5].into_iter().enumerate() {
        // The engine run directly on the point's configuration: the same integers.
        let cfg = s.points()[p].scenario.run_config();
        assert!(cfg.histograms().is_some());
        let est = &uavcomp::montecarlo::run(cfg, &|_, _| {}).unwrap()[0];
        let hist = est.histograms().unwrap();
        // The model built here from the study's values.
        let net = Network::builder()
            .alpha(alpha)
            .density_per_km2(16.0)
            .nakagami(2.0, 1.0)
            .heights(HeightLaw::Uniform {
                min: 50.0,
                max: 300.0,
            })
            .disk(1500.0)
            .k(2)
            .build()
            .unwrap();
        for (qi, (qname, q)) in quantities.iter().enumerate() {
            let mine: Vec<&csv::StringRecord> = rows
                .iter()
                .filter(|r| r[col("point")] == *p.to_string() && &r[col("quantity")] == *qname)
                .collect();
            assert_eq!(mine.len(), 6, "point {p} {qname}");
            let mut inside = 0;
            for (b, r) in mine.iter().enumerate() {
                let num = |c: &str| r[col(c)].parse::<f64>().unwrap();
                assert_eq!(r[col("bin")], *b.to_string());
                let (lo, hi, x) = (num("x_lo"), num("x_hi"), num("x"));
                assert_eq!(lo, hist[qi].edges()[b]);
                assert_eq!(hi, hist[qi].edges()[b + 1]);
                assert!((x - (lo * hi).sqrt()).abs() <= 1e-15 * x);
                let count: u64 = r[col("sim_count")].parse().unwrap();
                let total: u64 = r[col("sim_total")].parse().unwrap();
                assert_eq!(count, hist[qi].counts()[b], "point {p} {qname} bin {b}");
                assert_eq!(total, hist[qi].total());
                inside += count;
                let w = hi - lo;
                let f = num("sim_density");
                let want = count as f64 / (total as f64 * w);
                assert!(
                    (f - want).abs() <= 1e-12 * want.max(1e-300),
                    "{f} vs {want}"
                );
                let ci = num("sim_density_ci95");
                let want_ci = wilson_roots_half_width(count, total) / w;
                assert!(
                    (ci - want_ci).abs() <= 1e-9 * want_ci,
                    "{ci} vs {want_ci} (count {count} of {total})"
                );
                // The paper's Lemmas: the model's density at the bin centre.
                assert_eq!(r[col("analysis_paper_variant")], Analysis::PAPER.name());
                let a = num("analysis_paper_density");
                let want_a = net.density(Analysis::PAPER, *q, x).unwrap();
                assert!(
                    (a - want_a).abs() <= 1e-12 * want_a.abs().max(1e-300),
                    "{a} vs {want_a}"
                );
                // The exact route has no density: its cell is empty, its variant named.
                assert_eq!(r[col("analysis_exact_variant")], *"exact");
                assert_eq!(r[col("analysis_exact_density")], *"");
            }
            assert!(inside <= hist[qi].total());
            // The bins do hold samples (a study that histogrammed nothing would pass the rest).
            assert!(inside > 0, "point {p} {qname}: every count is 0");
        }
    }
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("meta.json")).unwrap()).unwrap();
    let notes = meta["density_notes"].as_array().expect("density_notes");
    assert_eq!(notes.len(), 2, "{notes:?}");
    assert!(notes.iter().all(|n| n["variant"] == "exact"));
    assert!(
        meta["files"]
            .as_array()
            .unwrap()
            .iter()
            .any(|f| f == "density.csv")
    );
}

#[test]
fn a_resumed_run_recomputes_only_missing_parts_and_gives_the_same_bytes() {
    let reference = reference();
    let d = scratch("density-resume");
    let s = study(&d);
    let out = d.join("out");
    // A run that lost its second point's part (killed before writing it): the same command
    // recomputes that part only.
    run_whole(&s, &out, 2);
    let mut before = part_files(&out.join("parts")).unwrap();
    assert_eq!(before.len(), 2);
    std::fs::remove_file(before.pop().unwrap()).unwrap();
    std::fs::remove_file(out.join("density.csv")).unwrap();
    let stamp: Vec<_> = before
        .iter()
        .map(|f| std::fs::metadata(f).unwrap().modified().unwrap())
        .collect();
    std::thread::sleep(std::time::Duration::from_millis(20));
    run_whole(&s, &out, 2);
    assert_eq!(part_files(&out.join("parts")).unwrap().len(), 2);
    for (f, t) in before.iter().zip(&stamp) {
        assert_eq!(
            std::fs::metadata(f).unwrap().modified().unwrap(),
            *t,
            "{} was recomputed",
            f.display()
        );
    }
    assert_same_files(reference, &out, &FINAL);
}

#[test]
fn bad_density_tables_are_refused_before_any_work() {
    let d = scratch("density-bad");
    let cases = [
        ("bins = 6", "bins = 0", "outputs.density.bins"),
        ("bins = 6", "bins = 1001", "1 ..= 1000"),
        (
            "sir = [1e-2, 1e3]",
            "sir = [10.0, 1.0]",
            "outputs.density.sir",
        ),
        (
            "signal = [1e-9, 1e-3]",
            "signal = [0.0, 1e-3]",
            "outputs.density.signal",
        ),
        ("bins = 6", "bins = 6\nbinz = 3", "binz"),
    ];
    for (from, to, word) in cases {
        let e = study_from(&d, &DENSITY_STUDY.replace(from, to))
            .unwrap_err()
            .to_string();
        assert!(e.contains(word), "{to}: '{word}' not in: {e}");
    }
    // Without the table, the study's canonical form (its identity) does not mention densities.
    let plain = common::SMALL_STUDY;
    let s = study_from(&d, plain).unwrap();
    assert!(!toml::to_string(s.file()).unwrap().contains("density"));
}

#[test]
fn analysis_only_densities_have_no_simulation_columns() {
    let d = scratch("density-analysis-only");
    let text = DENSITY_STUDY.replace("rate = false", "rate = false\nsimulation = false");
    let s = study_from(&d, &text).unwrap();
    assert_eq!(s.total_units(), 2);
    let out = d.join("out");
    run_whole(&s, &out, 1);
    let (head, rows) = read_csv(&out.join("density.csv"));
    assert!(!head.iter().any(|h| h.starts_with("sim_")), "{head:?}");
    assert_eq!(rows.len(), 2 * 3 * 6);
    // The analysis cells are those of the simulating study (same bins, same model).
    let (rhead, rrows) = read_csv(&reference().join("density.csv"));
    let c = |h: &csv::StringRecord| {
        h.iter()
            .position(|x| x == "analysis_paper_density")
            .unwrap()
    };
    for (a, b) in rows.iter().zip(&rrows) {
        assert_eq!(a[c(&head)], b[c(&rhead)]);
    }
}

#[test]
fn the_density_plot_draws_the_csv_rows() {
    let out = reference();
    let mut spec = PlotSpec::new(Output::Density);
    spec.curves = Some("alpha".into());
    let fig = figure(out, &spec).unwrap();
    let (head, rows) = read_csv(&out.join("density.csv"));
    let col = |n: &str| head.iter().position(|h| h == n).unwrap();
    let mut panels = 0;
    for cell in &fig.cells {
        let output::plot::Chart::D2(p) = &cell.chart else {
            continue;
        };
        panels += 1;
        let q = p.title.strip_prefix("quantity = ").unwrap();
        // 2 α × (paper, simulation); the exact route has no density, hence no curve.
        assert_eq!(p.series.len(), 4, "{}", p.title);
        for s in &p.series {
            let alpha: f64 = s
                .label
                .strip_prefix("alpha = ")
                .unwrap()
                .split(',')
                .next()
                .unwrap()
                .parse()
                .unwrap();
            let sim = s.label.contains("simulation");
            let ycol = if sim {
                "sim_density"
            } else {
                "analysis_paper_density"
            };
            let mine: Vec<&csv::StringRecord> = rows
                .iter()
                .filter(|r| {
                    &r[col("quantity")] == q && r[col("alpha")].parse::<f64>().unwrap() == alpha
                })
                .collect();
            let want: Vec<(f64, f64)> = mine
                .iter()
                .map(|r| {
                    let x: f64 = r[col("x")].parse().unwrap();
                    (x, x * r[col(ycol)].parse::<f64>().unwrap())
                })
                .collect();
            assert_eq!(s.points, want, "{} / {}", p.title, s.label);
            if sim {
                let e = s.errors.as_ref().unwrap();
                for ((r, (x, y)), (lo, hi)) in mine.iter().zip(&s.points).zip(e) {
                    let ci = x * r[col("sim_density_ci95")].parse::<f64>().unwrap();
                    assert_eq!((*lo, *hi), (y - ci, y + ci));
                }
            }
        }
    }
    assert_eq!(panels, 3);
    let layout = output::plot::render(&fig, &out.join("density-check")).unwrap();
    assert!(layout.problems().is_empty(), "{:?}", layout.problems());
    // A density plot needs densities; its x is the bin centre.
    let small = scratch("density-plot-bad");
    let s = study_from(&small, common::SMALL_STUDY).unwrap();
    let o = small.join("out");
    run_whole(&s, &o, 2);
    let e = figure(&o, &PlotSpec::new(Output::Density)).unwrap_err();
    assert!(e.to_string().contains("outputs.density"), "{e}");
    let mut bad = PlotSpec::new(Output::Density);
    bad.x = Some("alpha".into());
    let e = figure(out, &bad).unwrap_err();
    assert!(e.to_string().contains("bin centres"), "{e}");
}
