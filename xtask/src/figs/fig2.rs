//! Fig. 2: a Poisson–Delaunay triangulation of UAV projections, UEs with their CoMP sets, and
//! the 3D positions of one set.

use crate::common::{Ctx, JobReport, JobResult, Meta, f, write_csv, write_meta};
use crate::plot::{self, PlotResult, Traj3d, color};
use plotters::coord::Shift;
use plotters::prelude::*;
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
    let dir = ctx.dir("fig2")?;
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

    // Right panel: the UE nearest the centre and its four serving UAVs in 3D.
    let centre = sets
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.0.coords.norm().total_cmp(&b.1.0.coords.norm()))
        .map_or(0, |(i, _)| i);
    let mut traj = Traj3d {
        title: "CoMP set of one UE (m)".into(),
        ..Traj3d::default()
    };
    if let Some((q, _, near)) = sets.get(centre) {
        let v: Vec<(f64, f64, f64)> = near.iter().map(|&i| (p3[i].x, p3[i].y, p3[i].z)).collect();
        for a in 0..4 {
            for b in a + 1..4 {
                traj.lines.push((
                    if a + b == 1 {
                        "tetrahedron".into()
                    } else {
                        String::new()
                    },
                    vec![v[a], v[b]],
                    0,
                ));
            }
            traj.lines.push((
                if a == 0 {
                    "links to UE".into()
                } else {
                    String::new()
                },
                vec![v[a], (q.x, q.y, 0.0)],
                7,
            ));
        }
        traj.points.push(("serving UAVs".into(), v, 1));
        traj.points.push(("UE".into(), vec![(q.x, q.y, 0.0)], 2));
        traj.lines.retain(|l| !l.1.is_empty());
    }
    plot::render(
        &dir.join("fig2"),
        (1400, 640),
        &|root| {
            let (l, r) = root.split_horizontally(760);
            left(&l, &proj, &tri, &sets)?;
            plot::draw_traj3d(&r, &traj)
        },
        &|root| {
            let (l, r) = root.split_horizontally(760);
            left(&l, &proj, &tri, &sets)?;
            plot::draw_traj3d(&r, &traj)
        },
    )
    .map_err(|e| e.to_string())?;
    write_meta(
        &dir,
        &Meta {
            fig: "fig2",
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

fn left<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    proj: &[Point2],
    tri: &Triangulation2,
    sets: &[UeSet],
) -> PlotResult
where
    DB::ErrorType: 'static,
{
    let r = R_UAV * 1.02;
    let mut ch = ChartBuilder::on(area)
        .caption(
            "UAV projections, Delaunay triangles and CoMP sets",
            ("sans-serif", 17),
        )
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(56)
        .build_cartesian_2d(-r..r, -r..r)?;
    ch.configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style(("sans-serif", 12))
        .disable_mesh()
        .draw()?;
    let grey = RGBColor(190, 190, 190);
    ch.draw_series(tri.edges().into_iter().map(|(a, b)| {
        PathElement::new(
            vec![(proj[a].x, proj[a].y), (proj[b].x, proj[b].y)],
            grey.stroke_width(1),
        )
    }))?;
    let blue = color(0);
    for (q, cell, near) in sets {
        if let Some(c) = cell {
            let pts: Vec<(f64, f64)> = c
                .iter()
                .chain(std::iter::once(&c[0]))
                .map(|&i| (proj[i].x, proj[i].y))
                .collect();
            ch.draw_series(std::iter::once(PathElement::new(pts, blue.stroke_width(2))))?;
        }
        ch.draw_series(near.iter().map(|&i| {
            PathElement::new(
                vec![(q.x, q.y), (proj[i].x, proj[i].y)],
                color(2).mix(0.6).stroke_width(1),
            )
        }))?;
    }
    ch.draw_series(
        proj.iter()
            .map(|p| Circle::new((p.x, p.y), 4, color(1).stroke_width(2))),
    )?
    .label("UAV (projection)")
    .legend(|(x, y)| Circle::new((x + 9, y), 4, color(1).stroke_width(2)));
    ch.draw_series(sets.iter().map(|(q, _, _)| {
        Rectangle::new(
            [(q.x - 22.0, q.y - 22.0), (q.x + 22.0, q.y + 22.0)],
            BLACK.filled(),
        )
    }))?
    .label("UE")
    .legend(|(x, y)| Rectangle::new([(x + 5, y - 4), (x + 13, y + 4)], BLACK.filled()));
    ch.draw_series(std::iter::once(PathElement::new(
        vec![(0.0, 0.0), (0.0, 0.0)],
        blue.stroke_width(2),
    )))?
    .label("Delaunay triangle of a UE")
    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], blue.stroke_width(2)));
    ch.draw_series(std::iter::once(PathElement::new(
        vec![(0.0, 0.0), (0.0, 0.0)],
        color(2).stroke_width(1),
    )))?
    .label("link to the 4 nearest")
    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color(2).stroke_width(1)));
    ch.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 12))
        .position(SeriesLabelPosition::LowerRight)
        .draw()?;
    Ok(())
}
