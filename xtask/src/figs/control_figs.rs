//! Figs. 3–6: the communication graph, formation control, admissible sets, swarm tracking.
//!
//! Error plots are small multiples: one panel per axis (x, y, z), one colour per UAV (the same
//! colour in the 3D panel), so no two curves share a style and none hides another's colour.

use crate::common::{Ctx, JobReport, JobResult, Meta, f, h, write_csv, write_meta};
use output::plot::plotters::prelude::*;
use output::plot::{
    self, Axis, Cell, Chart, Figure, Marker, Panel, Panel3, Series, Series3, Source, Style, palette,
};
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use std::path::Path;
use std::time::Instant;
use uavcomp::control::{AgentSample, Graph, UePath, case_study};
use uavcomp::dynamics::Method;
use uavcomp::scenarios::{formation_case_study, tracking_case_study};

fn meta(dir: &Path, fig: &str, ctx: &Ctx, t0: Instant, params: serde_json::Value) -> JobResult<()> {
    write_meta(
        dir,
        &Meta {
            fig,
            run_id: &ctx.run_id,
            parameters: params,
            seed: ctx.seed,
            drops: 0,
            analysis_variant: "none",
            elapsed_s: t0.elapsed().as_secs_f64(),
            crate_version: env!("CARGO_PKG_VERSION"),
        },
    )
}

const AGENT_HEADER: [&str; 14] = [
    "t_s", "uav", "x_m", "y_m", "z_m", "vx_mps", "vy_mps", "vz_mps", "ex_m", "ey_m", "ez_m",
    "evx_mps", "evy_mps", "evz_mps",
];

fn agent_rows(samples: &[AgentSample]) -> impl Iterator<Item = Vec<String>> + '_ {
    samples.iter().map(|s| {
        let mut r = vec![f(s.t), s.uav.to_string()];
        r.extend(
            s.x.iter()
                .chain(&s.v)
                .chain(&s.ex)
                .chain(&s.ev)
                .map(|&v| f(v)),
        );
        r
    })
}

fn agent_name(a: usize) -> String {
    if a == 0 {
        "leader".into()
    } else {
        format!("UAV {a}")
    }
}

fn agents(samples: &[AgentSample], include_leader: bool) -> Vec<usize> {
    let mut v: Vec<usize> = samples.iter().map(|s| s.uav).collect();
    v.sort_unstable();
    v.dedup();
    v.into_iter().filter(|&a| include_leader || a > 0).collect()
}

/// Error panels: rows position / velocity, columns x / y / z; one series per UAV.
fn error_panels(
    samples: &[AgentSample],
    include_leader: bool,
    csv: &str,
    window: Option<(f64, f64)>,
) -> Vec<Panel> {
    let axes = ["x", "y", "z"];
    let list = agents(samples, include_leader);
    let mut out = Vec::new();
    for vel in [false, true] {
        for (k, ax) in axes.iter().enumerate() {
            let (name, unit, col) = if vel {
                ("velocity error", "m/s", format!("ev{ax}_mps"))
            } else {
                ("position error", "m", format!("e{ax}_m"))
            };
            let mut p = Panel::new(
                format!("{name}, {ax} axis"),
                Axis::new("t", "s"),
                Axis::new(&format!("{name} {ax}"), unit),
            );
            if let Some((a, b)) = window {
                p.x = p.x.range(a, b);
            }
            for &a in &list {
                let pts = samples
                    .iter()
                    .filter(|s| s.uav == a && window.is_none_or(|(lo, hi)| s.t >= lo && s.t <= hi))
                    .map(|s| (s.t, if vel { s.ev[k] } else { s.ex[k] }))
                    .collect();
                p.series.push(
                    Series::new(agent_name(a), pts, Style::solid(a).with_width(1))
                        .with_source(Source::new(csv, &[("uav", &a.to_string())], &["t_s", &col])),
                );
            }
            out.push(p);
        }
    }
    out
}

fn trajectories(samples: &[AgentSample], title: &str, csv: &str) -> Panel3 {
    let mut p = Panel3 {
        title: title.into(),
        axes: [
            Axis::new("x", "m"),
            Axis::new("y", "m"),
            Axis::new("z", "m"),
        ],
        series: Vec::new(),
        view: (0.6, 0.35),
    };
    for a in agents(samples, true) {
        let pts: Vec<[f64; 3]> = samples.iter().filter(|s| s.uav == a).map(|s| s.x).collect();
        let last = pts.last().copied();
        p.series.push(Series3 {
            label: agent_name(a),
            points: pts,
            style: Style::solid(a),
            source: Some(Source::new(
                csv,
                &[("uav", &a.to_string())],
                &["x_m", "y_m", "z_m"],
            )),
        });
        if let Some(q) = last {
            // The final position, unlabelled (the line's legend entry names it).
            p.series.push(Series3 {
                label: String::new(),
                points: vec![q],
                style: Style::markers(a, Marker::Disc),
                source: None,
            });
        }
    }
    p
}

/// A grid of 2D panels (rows × 3) on the left and a 3D panel on the right.
fn errors_and_3d(rows: &[Vec<Panel>], traj: Panel3, caption: &str) -> Figure {
    let (pw, ph) = (440, 330);
    let cols = 3;
    let mut cells = Vec::new();
    for (r, row) in rows.iter().enumerate() {
        for (c, p) in row.iter().enumerate() {
            cells.push(Cell {
                at: ((c as u32) * pw, (r as u32) * ph),
                size: (pw, ph),
                chart: Chart::D2(p.clone()),
            });
        }
    }
    let height = rows.len() as u32 * ph;
    cells.push(Cell {
        at: (cols * pw, 0),
        size: (660, height),
        chart: Chart::D3(traj),
    });
    cells.push(Cell {
        at: (0, height),
        size: (cols * pw + 660, 34),
        chart: Chart::Text(vec![caption.to_string()]),
    });
    Figure {
        size: (cols * pw + 660, height + 34),
        cells,
    }
}

pub fn fig3(ctx: &Ctx) -> JobResult<JobReport> {
    let t0 = Instant::now();
    let dir = ctx.dir("fig3");
    let g = Graph::case_study();
    let a = g.adjacency();
    // Layout: leader on top, followers 2 — 1 — 3 in a row.
    let pos = [(0.0, 1.0), (0.0, 0.0), (-1.0, 0.0), (1.0, 0.0)];
    let names = ["Leader", "UAV 1", "UAV 2", "UAV 3"];
    let mut edges = Vec::new();
    for i in 0..3 {
        for j in 0..3 {
            if a[(i, j)] > 0.0 {
                edges.push((j + 1, i + 1, a[(i, j)]));
            }
        }
        if g.pinning()[i] > 0.0 {
            edges.push((0, i + 1, g.pinning()[i]));
        }
    }
    write_csv(
        &dir.join("edges.csv"),
        &["from", "to", "weight", "kind"],
        edges.iter().map(|&(s, t, w)| {
            vec![
                s.to_string(),
                t.to_string(),
                f(w),
                if s == 0 {
                    "pinning b_i".into()
                } else {
                    "a_ij".to_string()
                },
            ]
        }),
    )?;
    fn draw<DB: DrawingBackend>(
        root: &DrawingArea<DB, output::plot::plotters::coord::Shift>,
        pos: &[(f64, f64)],
        names: &[&str],
        edges: &[(usize, usize, f64)],
    ) -> Result<(), String>
    where
        DB::ErrorType: 'static,
    {
        let e = |x: output::plot::plotters::drawing::DrawingAreaErrorKind<DB::ErrorType>| {
            format!("{x:?}")
        };
        let mut ch = ChartBuilder::on(root)
            .caption(
                "Case-study communication graph (Fig. 3)",
                ("sans-serif", 18),
            )
            .margin(20)
            .build_cartesian_2d(-1.5..1.5, -0.5..1.4)
            .map_err(e)?;
        let col = |i: usize| {
            let c = palette(i);
            RGBColor(c.0, c.1, c.2)
        };
        // Edges that run in both directions are drawn side by side, each label on its own side.
        for &(s, t, w) in edges {
            let (p, q) = (pos[s], pos[t]);
            let c = if s == 0 { col(1) } else { col(0) };
            let (dx, dy) = (q.0 - p.0, q.1 - p.1);
            let l = (dx * dx + dy * dy).sqrt();
            let (ux, uy) = (dx / l, dy / l);
            let off = (-uy * 0.035, ux * 0.035);
            let (p, q) = ((p.0 + off.0, p.1 + off.1), (q.0 + off.0, q.1 + off.1));
            ch.draw_series(std::iter::once(PathElement::new(
                vec![p, q],
                c.stroke_width(3),
            )))
            .map_err(e)?;
            let tip = (q.0 - 0.13 * ux, q.1 - 0.13 * uy);
            let base = (tip.0 - 0.08 * ux, tip.1 - 0.08 * uy);
            let side = (-uy * 0.04, ux * 0.04);
            ch.draw_series(std::iter::once(Polygon::new(
                vec![
                    tip,
                    (base.0 + side.0, base.1 + side.1),
                    (base.0 - side.0, base.1 - side.1),
                ],
                c.filled(),
            )))
            .map_err(e)?;
            let mid = (
                0.5 * (p.0 + q.0) + 0.09 * -uy - 0.08,
                0.5 * (p.1 + q.1) + 0.09 * ux + 0.03,
            );
            let label = if s == 0 {
                format!("b{t} = {}", output::num::human(w, 4))
            } else {
                format!("a{t}{s} = {}", output::num::human(w, 4))
            };
            ch.draw_series(std::iter::once(Text::new(
                label,
                mid,
                ("sans-serif", 15).into_font().color(&c),
            )))
            .map_err(e)?;
        }
        for (k, &p) in pos.iter().enumerate() {
            ch.draw_series(std::iter::once(Circle::new(
                p,
                26,
                if k == 0 {
                    col(1).filled()
                } else {
                    col(0).filled()
                },
            )))
            .map_err(e)?;
            // The leader's name above its node (its edges leave downwards), the others below.
            let at = if k == 0 {
                (p.0 - 0.1, p.1 + 0.2)
            } else {
                (p.0 - 0.1, p.1 - 0.14)
            };
            ch.draw_series(std::iter::once(Text::new(
                names[k].to_string(),
                at,
                ("sans-serif", 16),
            )))
            .map_err(e)?;
        }
        Ok(())
    }
    plot::render_custom(
        &dir.join("fig3"),
        (800, 560),
        &|r| draw(r, &pos, &names, &edges),
        &|r| draw(r, &pos, &names, &edges),
    )?;
    meta(
        &dir,
        "fig3",
        ctx,
        t0,
        serde_json::json!({"laplacian": g.laplacian().row_iter().map(|r| r.iter().copied().collect::<Vec<_>>()).collect::<Vec<_>>(), "pinning": g.pinning()}),
    )?;
    Ok(JobReport { fig: "fig3", title: "Communication graph of the case studies".into(), body: "![fig3](fig3/fig3.png)\n\nL = [[1.5, −0.5, −1], [−0.5, 0.5, 0], [−1, 0, 1]], B = Diag{1, 0, 1}, as printed.\n".into() })
}

pub fn fig4(ctx: &Ctx) -> JobResult<JobReport> {
    let t0 = Instant::now();
    let dir = ctx.dir("fig4");
    let study = formation_case_study(ctx.seed, 1.0)?;
    write_csv(
        &dir.join("formation.csv"),
        &AGENT_HEADER,
        agent_rows(&study.run.samples),
    )?;
    write_csv(
        &dir.join("ue.csv"),
        &["x_m", "y_m", "z_m"],
        [vec![f(0.0), f(0.0), f(0.0)]],
    )?;
    let panels = error_panels(&study.run.samples, false, "formation.csv", None);
    let mut traj = trajectories(&study.run.samples, "3D trajectories", "formation.csv");
    traj.series.push(Series3 {
        label: "static UE".into(),
        points: vec![[0.0, 0.0, 0.0]],
        style: Style::markers(7, Marker::Cross).with_color(output::plot::BLACK_RGB),
        source: Some(Source::new("ue.csv", &[], &["x_m", "y_m", "z_m"])),
    });
    let fig = errors_and_3d(
        &[panels[..3].to_vec(), panels[3..].to_vec()],
        traj,
        "Formation control of a static UE (Section IV-B): errors of the followers relative to their slots around the leader, one colour per UAV throughout.",
    );
    ctx.render(&fig, "fig4")?;
    let t1 = &study.theorem1;
    meta(
        &dir,
        "fig4",
        ctx,
        t0,
        serde_json::json!({"offsets_m": study.offsets, "theorem1": t1, "integrator": "RK45 rtol 1e-8", "t_end_s": 800.0}),
    )?;
    Ok(JobReport {
        fig: "fig4",
        title: "Formation control of a static UE".into(),
        body: format!(
            "![fig4](fig4/fig4.png)\n\n| quantity | paper | ours |\n|---|---|---|\n| gain c used | c ≥ 0.002 (0.002 / 0.02 / 0.1) | same schedule |\n| Theorem 1 bound on c | — | c > {} (errata E8) |\n| velocity errors < 0.1 m/s after | ≈ 500 s | {} s |\n",
            h(t1.c_min, 3),
            h(study.velocity_settling_s.round(), 4)
        ),
    })
}

/// The tracking case study run again with R₀ = `r0` (no impulse while every agent is within R₀
/// of its target), from the same formation and initial state as `tracking_case_study(seed, ..)`.
fn tracking_with_r0(
    seed: u64,
    offsets: &[[f64; 3]],
    r0: f64,
) -> JobResult<uavcomp::control::TrackingRun> {
    let tr = case_study::tracking_builder(offsets.to_vec())
        .r0(r0)
        .build()?;
    // The facade's initial-state stream (scenarios.rs: `seed ^ 0x7ac`).
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x7ac);
    let init = case_study::tracking_initial(offsets, &mut rng);
    Ok(tr.simulate(&init, 40.0, 0.02, &Method::Rk4 { dt: 0.002 })?)
}

pub fn fig5(ctx: &Ctx) -> JobResult<JobReport> {
    let t0 = Instant::now();
    let dir = ctx.dir("fig5");
    let base = tracking_case_study(ctx.seed, 0.02)?;
    // Q0: the 10 m disk the leader starts in (Section IV-C); the run below uses it as R0, and Q
    // follows from `Eq: C2-thm2` with the sup norms of that same run.
    let r0 = 10.0;
    let run = tracking_with_r0(ctx.seed, &base.offsets, r0)?;
    // Sup norms over the integrator's steps, as for the base run.
    let inputs = uavcomp::control::theorems::Theorem2Inputs {
        r0,
        f_followers: run.sup_f_followers,
        f_leader: run.sup_f_leader,
        ..base.theorem2_inputs
    };
    let th = uavcomp::control::theorems::theorem2(&Graph::case_study(), &inputs)?;
    let leader: Vec<&AgentSample> = run.samples.iter().filter(|s| s.uav == 0).collect();
    let norm = |s: &AgentSample| s.ex.iter().map(|e| e * e).sum::<f64>().sqrt();
    write_csv(
        &dir.join("admissible.csv"),
        &["t_s", "ex_m", "ey_m", "ez_m", "norm_m"],
        leader
            .iter()
            .map(|s| vec![f(s.t), f(s.ex[0]), f(s.ex[1]), f(s.ex[2]), f(norm(s))]),
    )?;
    let max_norm = leader.iter().map(|s| norm(s)).fold(0.0, f64::max);
    let rq = th.radius_q;
    let n = 240;
    let circle = |r: f64| -> Vec<(f64, f64)> {
        (0..=n)
            .map(|k| {
                let a = std::f64::consts::TAU * f64::from(k) / f64::from(n);
                (r * a.cos(), r * a.sin())
            })
            .collect()
    };
    let mut set_rows = Vec::new();
    for (name, r) in [("Q0", r0), ("Q", rq)] {
        for (x, y) in circle(r) {
            set_rows.push(vec![name.to_string(), f(r), f(x), f(y)]);
        }
    }
    write_csv(
        &dir.join("sets.csv"),
        &["set", "radius_m", "x_m", "y_m"],
        set_rows,
    )?;
    // Q0 = {x : B(x, r) ⊂ Q} with r the circumradius of the formation: a Q that keeps the whole
    // formation around every x in Q0 has radius at least R0 + r.
    let p = |o: [f64; 3]| uavcomp::geometry::Point3::new(o[0], o[1], o[2]);
    let o = &base.offsets;
    let circ = uavcomp::geometry::simplex::tetrahedron_circumradius(
        &p([0.0; 3]),
        &p(o[0]),
        &p(o[1]),
        &p(o[2]),
    );
    let q0_label = format!("Q₀: R₀ = {} m", h(r0, 4));
    let q_label = format!("Q: R_Q = {} m", h(rq, 4));
    let sets =
        |p: Panel| {
            p.with(
                Series::new(q0_label.clone(), circle(r0), Style::solid(2))
                    .with_source(Source::new("sets.csv", &[("set", "Q0")], &["x_m", "y_m"])),
            )
            .with(
                Series::new(q_label.clone(), circle(rq), Style::dashed(3))
                    .with_source(Source::new("sets.csv", &[("set", "Q")], &["x_m", "y_m"])),
            )
        };
    let lim = 1.35 * rq;
    let plane = sets(Panel::new(
        "Leader's tracking error in the plane",
        // The plot area is ≈ 1.45 times wider than tall (820 × 600 px cell): the same scale on
        // both axes keeps the circles round and leaves the upper-right corner to the legend.
        Axis::new("x error", "m").range(-1.45 * lim, 1.45 * lim),
        Axis::new("y error", "m").range(-lim, lim),
    ))
    .with(
        Series::new(
            "leader's error (R₀ = 10 m run)",
            leader.iter().map(|s| (s.ex[0], s.ex[1])).collect(),
            Style::solid(0).with_width(1),
        )
        .with_source(Source::new("admissible.csv", &[], &["ex_m", "ey_m"])),
    );
    let radial = Panel::new(
        "Distance from the target against the radii",
        Axis::new("t", "s"),
        Axis::new("‖leader's position error‖", "m").range(0.0, 1.15 * rq.max(max_norm)),
    )
    .with(
        Series::new(
            q0_label.clone(),
            vec![(0.0, r0), (40.0, r0)],
            Style::solid(2),
        )
        .with_source(Source::new("sets.csv", &[("set", "Q0")], &["radius_m"])),
    )
    .with(
        Series::new(
            q_label.clone(),
            vec![(0.0, rq), (40.0, rq)],
            Style::dashed(3),
        )
        .with_source(Source::new("sets.csv", &[("set", "Q")], &["radius_m"])),
    )
    .with(
        Series::new(
            "‖error‖ (R₀ = 10 m run)",
            leader.iter().map(|s| (s.t, norm(s))).collect(),
            Style::solid(0).with_width(1),
        )
        .with_source(Source::new("admissible.csv", &[], &["t_s", "norm_m"])),
    );
    let caption = format!(
        "One run with R₀ = {} m (no impulse while every UAV is within R₀ of its target); R_Q from Eq. C2-thm2 with that run's bounds. Q₀ solid green, Q dashed orange.",
        h(r0, 4)
    );
    // The plane panel is wider, with the x range widened to match, so the circles stay round.
    let fig = Figure {
        size: (1460, 634),
        cells: vec![
            Cell {
                at: (0, 0),
                size: (820, 600),
                chart: Chart::D2(plane),
            },
            Cell {
                at: (820, 0),
                size: (640, 600),
                chart: Chart::D2(radial),
            },
            Cell {
                at: (0, 600),
                size: (1460, 34),
                chart: Chart::Text(vec![caption]),
            },
        ],
    };
    ctx.render(&fig, "fig5")?;
    meta(
        &dir,
        "fig5",
        ctx,
        t0,
        serde_json::json!({"r0_m": r0, "radius_q_m": rq, "formation_circumradius_m": circ, "theorem2_inputs": inputs, "impulses": run.impulses}),
    )?;
    let circ_text = circ.map_or(
        "The formation's circumradius could not be computed (degenerate formation).".to_string(),
        |r| format!(
            "The definition Q₀ = {{x : B(x, r) ⊂ Q}} with r the formation's circumradius ({} m) asks for a Q of radius ≥ R₀ + r = {} m: `Eq: C2-thm2` bounds the tracking error only and does not include r.",
            h(r, 3),
            h(r0 + r, 3)
        ),
    );
    Ok(JobReport {
        fig: "fig5",
        title: "Admissible sets Q0 and Q".into(),
        body: format!(
            "![fig5](fig5/fig5.png)\n\nOne run with R₀ = {} m (the leader's initial disk; no impulse while every UAV is within R₀): `Eq: C2-thm2` with that run's bounds gives R_Q = {} m, and the leader's position error never exceeds {} m ({} impulses applied). {circ_text}\n",
            h(r0, 4),
            h(rq, 4),
            h(max_norm, 4),
            run.impulses
        ),
    })
}

pub fn fig6(ctx: &Ctx) -> JobResult<JobReport> {
    let t0 = Instant::now();
    let dir = ctx.dir("fig6");
    let study = tracking_case_study(ctx.seed, 0.02)?;
    let samples = &study.run.samples;
    write_csv(
        &dir.join("tracking.csv"),
        &AGENT_HEADER,
        agent_rows(samples),
    )?;
    write_csv(
        &dir.join("ue.csv"),
        &["t_s", "x_m", "y_m", "z_m", "vx_mps", "vy_mps"],
        study
            .run
            .ue
            .iter()
            .map(|(t, p, v)| vec![f(*t), f(p[0]), f(p[1]), f(0.0), f(v[0]), f(v[1])]),
    )?;
    let nrm = |v: &[f64; 3]| v.iter().map(|e| e * e).sum::<f64>().sqrt();
    write_csv(
        &dir.join("error_norms.csv"),
        &["t_s", "uav", "ex_norm_m", "ev_norm_mps"],
        samples
            .iter()
            .map(|s| vec![f(s.t), s.uav.to_string(), f(nrm(&s.ex)), f(nrm(&s.ev))]),
    )?;
    let panels = error_panels(samples, true, "tracking.csv", None);
    // Zooms: the first seconds and each turn, on the velocity-error norm (the settling measure).
    let turns = UePath::case_study().turns().to_vec();
    let mut windows = vec![("start".to_string(), 0.0, 3.0)];
    windows.extend(
        turns
            .iter()
            .map(|&t| (format!("turn at {} s", h(t, 3)), t - 0.5, t + 3.0)),
    );
    let zooms: Vec<Panel> = windows
        .iter()
        .map(|(name, a, b)| {
            let mut p = Panel::new(
                format!("zoom: {name}"),
                Axis::new("t", "s").range(*a, *b),
                Axis::new("‖velocity error‖", "m/s"),
            );
            for u in agents(samples, true) {
                p.series.push(
                    Series::new(
                        agent_name(u),
                        samples
                            .iter()
                            .filter(|s| s.uav == u && s.t >= *a && s.t <= *b)
                            .map(|s| (s.t, nrm(&s.ev)))
                            .collect(),
                        Style::solid(u).with_width(1),
                    )
                    .with_source(Source::new(
                        "error_norms.csv",
                        &[("uav", &u.to_string())],
                        &["t_s", "ev_norm_mps"],
                    )),
                );
            }
            p
        })
        .collect();
    let mut traj = trajectories(samples, "3D trajectories with the UE path", "tracking.csv");
    traj.series.push(Series3 {
        label: "UE (ground)".into(),
        points: study
            .run
            .ue
            .iter()
            .map(|(_, p, _)| [p[0], p[1], 0.0])
            .collect(),
        style: Style::dashed(7).with_color(output::plot::BLACK_RGB),
        source: Some(Source::new("ue.csv", &[], &["x_m", "y_m", "z_m"])),
    });
    let fig = errors_and_3d(
        &[panels[..3].to_vec(), panels[3..].to_vec(), zooms],
        traj,
        "Swarm tracking of a zigzag UE (Section IV-C): errors relative to the moving targets, one colour per UAV; bottom row zooms on the start and the turns.",
    );
    ctx.render(&fig, "fig6")?;
    let t2 = &study.theorem2;
    meta(
        &dir,
        "fig6",
        ctx,
        t0,
        serde_json::json!({"offsets_m": study.offsets, "theorem2": t2, "theorem2_inputs": study.theorem2_inputs, "theorem2_along": study.theorem2_along, "speed_limited_impulses": study.run.speed_limited_impulses, "max_speed_mps": study.run.max_speed, "integrator": "RK4 2 ms", "t_end_s": 40.0, "turns_s": turns}),
    )?;
    let turns_md = study
        .turn_settling_s
        .iter()
        .map(|s| format!("{} s", h(*s, 3)))
        .collect::<Vec<_>>()
        .join(", ");
    Ok(JobReport {
        fig: "fig6",
        title: "Swarm tracking of a mobile UE".into(),
        body: format!(
            "![fig6](fig6/fig6.png)\n\n| quantity | paper | ours (printed form / derived form, errata E9, E10) |\n|---|---|---|\n| η | 23 | {} / {} |\n| β | 0.5 | {} / {} |\n| admissible ρ | ≥ 1.3 | (1, {}) / (1, {}) |\n| smallest ℓ_k for which `Eq: C2-thm1` can hold | — | {} / {} |\n| acting impulses with ℓ_k below it (smallest ℓ_k = {}) | — | {} / {} of {} |\n| error radius where the speed limit cannot bind (R_Q = {} m) | — | {} m |\n| velocity errors < 0.1 m/s after | ≈ 30 s | {} s |\n| settling after the turns at 20 s, 25 s | < 2 s | {turns_md} |\n| impulses applied (cut by the speed limit) | — | {} ({}) |\n| largest UAV speed at any step (limit 20 m/s) | — | {} m/s |\n",
            h(t2.eta_printed, 4),
            h(t2.eta_derived, 4),
            h(t2.beta_printed, 3),
            h(t2.beta_proof, 3),
            h(t2.rho_max_printed, 4),
            h(t2.rho_max_derived, 4),
            h(t2.ell_critical_printed, 3),
            h(t2.ell_critical_derived, 3),
            h(study.theorem2_along.min_ell, 3),
            study.theorem2_along.failing_printed,
            study.theorem2_along.failing_derived,
            study.theorem2_along.acting,
            h(t2.radius_q, 3),
            h(t2.saturation_free_radius, 3),
            h(study.velocity_settling_s, 3),
            study.run.impulses,
            study.run.speed_limited_impulses,
            h(study.run.max_speed, 4)
        ),
    })
}
