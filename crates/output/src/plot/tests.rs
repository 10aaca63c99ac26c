use super::*;
use plotters::prelude::*;

fn panel() -> Panel {
    let xs: Vec<f64> = (0..20).map(f64::from).collect();
    Panel::new(
        "test",
        Axis::new("time", "s"),
        Axis::dimensionless("probability").range(0.0, 1.0),
    )
    .with(Series::new(
        "rising",
        xs.iter().map(|&x| (x, x / 20.0)).collect(),
        Style::solid(0),
    ))
    .with(
        Series::new(
            "falling",
            xs.iter().map(|&x| (x, 1.0 - x / 20.0)).collect(),
            Style::markers(1, Marker::Disc),
        )
        .with_errors(
            xs.iter()
                .map(|&x| (0.95 - x / 20.0, 1.0 - x / 20.0 + 0.05))
                .collect(),
        ),
    )
}

#[test]
fn legends_avoid_the_data_and_layouts_check() {
    let dir = std::env::temp_dir().join(format!("uavcomp-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let fig = Figure::row(vec![Chart::D2(panel())], (500, 400), Some("a caption"));
    let l = render(&fig, &dir.join("t")).unwrap();
    assert!(l.problems().is_empty(), "{:?}", l.problems());
    let p = &l.panels[0];
    let [x0, y0, x1, y1] = p.legend.unwrap();
    assert!(x1 > x0 && y1 > y0);
    assert!(p.series.iter().all(|s| !s.pixels.is_empty()));
    assert!(std::fs::metadata(dir.join("t.png")).unwrap().len() > 1000);
    assert!(
        std::fs::read_to_string(dir.join("t.svg"))
            .unwrap()
            .contains("<svg")
    );
    // Same style twice: refused with the series named.
    let mut bad = panel();
    bad.series[1].style = bad.series[0].style;
    let e = render(
        &Figure::row(vec![Chart::D2(bad)], (500, 400), None),
        &dir.join("bad"),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("'rising' and 'falling'"), "{e}");
    // A doctored layout with the legend over a point is reported.
    let mut l2 = l.clone();
    let px = l2.panels[0].series[0].pixels[3];
    l2.panels[0].legend = Some([px[0] - 2, px[1] - 2, px[0] + 2, px[1] + 2]);
    assert!(l2.problems().iter().any(|m| m.contains("covers")));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_full_panel_moves_the_legend_beside_it() {
    // Points everywhere: no corner is free.
    let mut pts = Vec::new();
    for i in 0..40 {
        for j in 0..40 {
            pts.push((f64::from(i), f64::from(j)));
        }
    }
    let p = Panel::new("full", Axis::new("x", "m"), Axis::new("y", "m")).with(Series::new(
        "grid",
        pts,
        Style::markers(2, Marker::Square),
    ));
    let mut buf = vec![0u8; 500 * 400 * 3];
    init_fonts();
    let root = BitMapBackend::with_buffer(&mut buf, (500, 400)).into_drawing_area();
    let l = draw_panel(&root, &p).unwrap();
    let leg = l.legend.unwrap();
    assert!(leg[0] > l.plot_area[2], "{leg:?} {:?}", l.plot_area);
    assert!(
        Layout {
            size: (500, 400),
            panels: vec![l],
            legends: Vec::new(),
        }
        .problems()
        .is_empty()
    );
}

/// Two panels of many labelled series: one legend cell beside them, none inside; every
/// series listed; tick labels apart; a doctored layout with two overlapping tick labels or an
/// unlisted series is reported.
#[test]
fn a_grid_shares_one_legend_and_tick_labels_never_overlap() {
    let dir = std::env::temp_dir().join(format!("uavcomp-plot-grid-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let panel = |t: &str| {
        let mut p = Panel::new(
            t,
            Axis::new("SIR threshold θ", "dB").with_ticks((-10..=10).map(f64::from).collect()),
            Axis::dimensionless("coverage").range(0.0, 1.0),
        );
        for c in 0..6 {
            let pts = (-10..=10)
                .map(|x| (f64::from(x), 0.5 + 0.4 * (f64::from(x + c) * 0.3).sin()))
                .collect();
            p = p.with(Series::new(
                format!("a rather long legend entry, curve {c}"),
                pts,
                Style::solid(c as usize),
            ));
        }
        Chart::D2(p)
    };
    let fig = Figure::grid(
        vec![panel("one"), panel("two")],
        3,
        (620, 440),
        Some("caption"),
    );
    let l = render(&fig, &dir.join("grid")).unwrap();
    assert!(l.problems().is_empty(), "{:?}", l.problems());
    assert_eq!(l.legends.len(), 1);
    assert_eq!(l.legends[0].entries.len(), 6);
    assert!(l.panels.iter().all(|p| p.legend.is_none()));
    assert!(
        l.panels
            .iter()
            .all(|p| p.plot_area[2] - p.plot_area[0] > 465)
    );
    let xs: Vec<_> = l.panels[0].ticks.iter().filter(|t| t.axis == "x").collect();
    assert!(xs.len() >= 5 && xs.last().unwrap().text == "10", "{xs:?}");
    let mut bad = l.clone();
    let t = bad.panels[0].ticks[1].clone();
    bad.panels[0].ticks[0].rect = t.rect;
    assert!(
        bad.problems().iter().any(|m| m.contains("overlap")),
        "{:?}",
        bad.problems()
    );
    let mut bad = l;
    bad.legends.clear();
    assert!(bad.problems().iter().any(|m| m.contains("in no legend")));
    let _ = std::fs::remove_dir_all(&dir);
}

/// A legend too wide to sit beside a panel in 30 % of its width goes below the plot.
#[test]
fn a_wide_legend_goes_below_the_plot() {
    let mut pts = Vec::new();
    for i in 0..30 {
        for j in 0..30 {
            pts.push((f64::from(i), f64::from(j)));
        }
    }
    let p = Panel::new("full", Axis::new("x", "m"), Axis::new("y", "m")).with(Series::new(
        "a legend entry far too long to fit beside a panel of five hundred pixels",
        pts,
        Style::markers(2, Marker::Square),
    ));
    let mut buf = vec![0u8; 500 * 400 * 3];
    init_fonts();
    let root = BitMapBackend::with_buffer(&mut buf, (500, 400)).into_drawing_area();
    let l = draw_panel(&root, &p).unwrap();
    let leg = l.legend.unwrap();
    assert!(leg[1] > l.plot_area[3], "{leg:?} {:?}", l.plot_area);
    assert!(l.plot_area[2] - l.plot_area[0] > 350);
}
