//! Fig. 2: a Poisson–Delaunay triangulation of UAV projections, UEs with their CoMP sets, and
//! the 3D positions of one set.

use crate::common::{Ctx, JobReport, JobResult, Meta, f, write_csv, write_meta};
use output::plot::{
    Axis, BLACK_RGB, Cell, Chart, Figure, GREY, Marker, Panel, Panel3, Series, Series3, Source,
    Style,
};
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use std::time::Instant;
use uavcomp::geometry::{Containing, Point2, Point3, Triangulation2, select};
use uavcomp::stochgeo::{HeightLaw, Network, sampling};

/// A UE, its Delaunay triangle (if inside the hull) and its four nearest UAVs.
type UeSet = (Point2, Option<[usize; 3]>, Vec<usize>);

const R_UAV: f64 = 1200.0;
const R_UE: f64 = 700.0;

pub fn run(ctx: &Ctx) -> JobResult<JobReport> {
    let t0 = Instant::now();
    let dir = ctx.dir("fig2");
    let mut rng = ChaCha8Rng::seed_from_u64(ctx.seed ^ 0x0f16_0002);
    let uav_net = Network::builder()
        .density_per_km2(16.0)
        .disk(R_UAV)
        .build()?;
    let ue_net = Network::builder()
        .density_per_km2(4.0)
        .heights(HeightLaw::Fixed(0.0))
        .disk(R_UE)
        .build()?;
    let uavs = sampling::sample_disk(&uav_net, &mut rng)?;
    let ues = sampling::sample_disk(&ue_net, &mut rng)?;
    let proj: Vec<Point2> = uavs.iter().map(|u| Point2::new(u.x, u.y)).collect();
    let p3: Vec<Point3> = uavs.iter().map(|u| Point3::new(u.x, u.y, u.h)).collect();
    let tri = Triangulation2::new(&proj)?;
    let mut sets = Vec::new();
    for u in &ues {
        let q = Point2::new(u.x, u.y);
        let cell = match tri.containing(q) {
            Containing::Triangle(t) => Some(tri.triangles()[t]),
            Containing::OutsideConvexHull => None,
        };
        let near = select::k_nearest_horizontal(&p3, q, 4)?;
        sets.push((q, cell, near));
    }
    write_csv(
        &dir.join("uavs.csv"),
        &["id", "x_m", "y_m", "h_m"],
        uavs.iter()
            .enumerate()
            .map(|(i, u)| vec![i.to_string(), f(u.x), f(u.y), f(u.h)]),
    )?;
    write_csv(
        &dir.join("ues.csv"),
        &[
            "id",
            "x_m",
            "y_m",
            "triangle_a",
            "triangle_b",
            "triangle_c",
            "nearest1",
            "nearest2",
            "nearest3",
            "nearest4",
        ],
        sets.iter().enumerate().map(|(i, (q, cell, near))| {
            let mut r = vec![i.to_string(), f(q.x), f(q.y)];
            r.extend((0..3).map(|k| cell.map_or(String::new(), |c| c[k].to_string())));
            r.extend(near.iter().map(ToString::to_string));
            r
        }),
    )?;
    write_csv(
        &dir.join("triangles.csv"),
        &["a", "b", "c"],
        tri.triangles()
            .iter()
            .map(|t| t.iter().map(ToString::to_string).collect()),
    )?;

    let (left, right) = panels(&proj, &p3, &tri, &sets);
    let fig = Figure {
        size: (1460, 700),
        cells: vec![
            Cell {
                at: (0, 0),
                size: (800, 700),
                chart: Chart::D2(left),
            },
            Cell {
                at: (800, 0),
                size: (660, 700),
                chart: Chart::D3(right),
            },
        ],
    };
    ctx.render(&fig, "fig2")?;
    write_meta(
        &dir,
        &Meta {
            fig: "fig2",
            run_id: &ctx.run_id,
            parameters: serde_json::json!({"uav_density_per_km2": 16.0, "ue_density_per_km2": 4.0, "uav_disk_radius_m": R_UAV, "ue_disk_radius_m": R_UE, "heights_m": [50, 300]}),
            seed: ctx.seed,
            drops: 1,
            analysis_variant: "none",
            elapsed_s: t0.elapsed().as_secs_f64(),
            crate_version: env!("CARGO_PKG_VERSION"),
        },
    )?;
    let inside = sets.iter().filter(|s| s.1.is_some()).count();
    let agree = sets
        .iter()
        .filter(|s| s.1.is_some_and(|c| c.iter().all(|v| s.2.contains(v))))
        .count();
    Ok(JobReport {
        fig: "fig2",
        title: "Poisson–Delaunay triangulation and CoMP sets".into(),
        body: format!(
            "![fig2](fig2/fig2.png)\n\n{} UAVs (λ = 16 /km², disk of {} m), {} UEs. {} UEs lie inside the hull; for {} of them the three vertices of their Delaunay triangle are among their four nearest UAVs (the proposed CoMP set).\n",
            uavs.len(),
            R_UAV,
            ues.len(),
            inside,
            agree
        ),
    })
}

/// Gap-separated segments (a NaN point between consecutive segments) as one series.
fn segments(segs: impl Iterator<Item = [(f64, f64); 2]>) -> Vec<(f64, f64)> {
    let mut v = Vec::new();
    for [a, b] in segs {
        v.extend([a, b, (f64::NAN, f64::NAN)]);
    }
    v
}

/// Left: projections, Delaunay edges, the UEs' triangles and 4-nearest links. Right: the CoMP
/// set of the UE nearest the centre in 3D.
fn panels(proj: &[Point2], p3: &[Point3], tri: &Triangulation2, sets: &[UeSet]) -> (Panel, Panel3) {
    let r = R_UAV * 1.02;
    let xy = |i: usize| (proj[i].x, proj[i].y);
    let mut left = Panel::new(
        "UAV projections, Delaunay triangles and CoMP sets",
        Axis::new("x", "m").range(-r, r),
        Axis::new("y", "m").range(-r, r),
    );
    left.series.push(Series::new(
        "Delaunay edges",
        segments(tri.edges().into_iter().map(|(a, b)| [xy(a), xy(b)])),
        Style::solid(7).with_color(GREY).with_width(1),
    ));
    left.series.push(Series::new(
        "Delaunay triangle of a UE",
        segments(sets.iter().filter_map(|s| s.1).flat_map(|c| {
            [
                [xy(c[0]), xy(c[1])],
                [xy(c[1]), xy(c[2])],
                [xy(c[2]), xy(c[0])],
            ]
        })),
        Style::solid(0),
    ));
    left.series.push(Series::new(
        "link to the 4 nearest (CoMP set)",
        segments(sets.iter().flat_map(|(q, _, near)| {
            near.iter()
                .map(move |&i| [(q.x, q.y), (proj[i].x, proj[i].y)])
        })),
        Style::solid(2).with_width(1),
    ));
    left.series.push(
        Series::new(
            "UAV (projection)",
            proj.iter().map(|p| (p.x, p.y)).collect(),
            Style::markers(1, Marker::Circle),
        )
        .with_source(Source::new("uavs.csv", &[], &["x_m", "y_m"])),
    );
    left.series.push(
        Series::new(
            "UE",
            sets.iter().map(|(q, _, _)| (q.x, q.y)).collect(),
            Style::markers(7, Marker::Square).with_color(BLACK_RGB),
        )
        .with_source(Source::new("ues.csv", &[], &["x_m", "y_m"])),
    );
    let mut right = Panel3 {
        title: "CoMP set of one UE".into(),
        axes: [
            Axis::new("x", "m"),
            Axis::new("y", "m"),
            Axis::new("height", "m"),
        ],
        series: Vec::new(),
        view: (0.6, 0.35),
    };
    let centre = sets
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.0.coords.norm().total_cmp(&b.1.0.coords.norm()))
        .map(|(i, _)| i);
    if let Some((q, _, near)) = centre.and_then(|i| sets.get(i)) {
        let v: Vec<[f64; 3]> = near.iter().map(|&i| [p3[i].x, p3[i].y, p3[i].z]).collect();
        let ue = [q.x, q.y, 0.0];
        let nan = [f64::NAN; 3];
        let mut tet = Vec::new();
        let mut links = Vec::new();
        for a in 0..v.len() {
            for b in a + 1..v.len() {
                tet.extend([v[a], v[b], nan]);
            }
            links.extend([v[a], ue, nan]);
        }
        right.series.push(Series3 {
            label: "tetrahedron of the 4 UAVs".into(),
            points: tet,
            style: Style::solid(0),
            source: None,
        });
        right.series.push(Series3 {
            label: "links to the UE".into(),
            points: links,
            style: Style::dashed(2),
            source: None,
        });
        right.series.push(Series3 {
            label: "serving UAVs".into(),
            points: v,
            style: Style::markers(1, Marker::Disc),
            source: None,
        });
        right.series.push(Series3 {
            label: "UE".into(),
            points: vec![ue],
            style: Style::markers(7, Marker::Square).with_color(BLACK_RGB),
            source: None,
        });
    }
    (left, right)
}
