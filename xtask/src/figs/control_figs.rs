//! Figs. 3–6: the communication graph, formation control, admissible sets, swarm tracking.

use crate::common::{Ctx, JobReport, JobResult, Meta, f, write_csv, write_meta};
use crate::plot::{self, Labeled3, Panel, PlotResult, Series, Style, Traj3d, color};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::time::Instant;
use uavcomp::control::{AgentSample, Graph};
use uavcomp::scenarios::{formation_case_study, tracking_case_study};

fn meta(dir: &Path, fig: &str, ctx: &Ctx, t0: Instant, params: serde_json::Value) -> JobResult<()> {
    write_meta(
        dir,
        &Meta {
            fig,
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

/// Error panels: one series per (agent, axis).
fn error_panels(samples: &[AgentSample], include_leader: bool, what: &str) -> Vec<Panel> {
    let axes = ["x", "y", "z"];
    let agents: Vec<usize> = {
        let mut v: Vec<usize> = samples.iter().map(|s| s.uav).collect();
        v.sort_unstable();
        v.dedup();
        v.into_iter().filter(|&a| include_leader || a > 0).collect()
    };
    let mk = |vel: bool| {
        let mut series = Vec::new();
        for &a in &agents {
            for (k, ax) in axes.iter().enumerate() {
                let pts = samples
                    .iter()
                    .filter(|s| s.uav == a)
                    .map(|s| (s.t, if vel { s.ev[k] } else { s.ex[k] }))
                    .collect();
                let name = if a == 0 {
                    "leader".to_string()
                } else {
                    format!("UAV {a}")
                };
                series.push(Series {
                    label: format!("{name} {ax}"),
                    points: pts,
                    style: Style::Thin,
                    color: 3 * a + k,
                });
            }
        }
        Panel {
            title: format!(
                "{what}: {} errors",
                if vel { "velocity" } else { "position" }
            ),
            x_label: "t (s)".into(),
            y_label: if vel {
                "velocity error (m/s)".into()
            } else {
                "position error (m)".into()
            },
            series,
            ..Panel::default()
        }
    };
    vec![mk(false), mk(true)]
}

fn trajectories(samples: &[AgentSample], title: &str, extra: Option<Labeled3>) -> Traj3d {
    let mut t = Traj3d {
        title: title.into(),
        ..Traj3d::default()
    };
    let n = samples.iter().map(|s| s.uav).max().unwrap_or(0);
    for a in 0..=n {
        let pts: Vec<(f64, f64, f64)> = samples
            .iter()
            .filter(|s| s.uav == a)
            .map(|s| (s.x[0], s.x[1], s.x[2]))
            .collect();
        let last = pts.last().copied();
        t.lines.push((
            if a == 0 {
                "leader".into()
            } else {
                format!("UAV {a}")
            },
            pts,
            a,
        ));
        if let Some(p) = last {
            t.points.push((String::new(), vec![p], a));
        }
    }
    if let Some(line) = extra {
        t.lines.push(line);
    }
    t.points.retain(|p| !p.1.is_empty());
    t
}

fn render_errors_and_3d(stem: &Path, panels: &[Panel], traj: &Traj3d) -> JobResult<()> {
    let draw = |root: &DrawingArea<BitMapBackend, Shift>| -> PlotResult {
        let (l, r) = root.split_horizontally(980);
        let rows = l.split_evenly((2, 1));
        for (a, p) in rows.iter().zip(panels) {
            plot::draw_panel(a, p)?;
        }
        plot::draw_traj3d(&r, traj)
    };
    let draw_svg = |root: &DrawingArea<SVGBackend, Shift>| -> PlotResult {
        let (l, r) = root.split_horizontally(980);
        let rows = l.split_evenly((2, 1));
        for (a, p) in rows.iter().zip(panels) {
            plot::draw_panel(a, p)?;
        }
        plot::draw_traj3d(&r, traj)
    };
    plot::render(stem, (1580, 820), &draw, &draw_svg).map_err(|e| e.to_string().into())
}

pub fn fig3(ctx: &Ctx) -> JobResult<JobReport> {
    let t0 = Instant::now();
    let dir = ctx.dir("fig3")?;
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
        root: &DrawingArea<DB, Shift>,
        pos: &[(f64, f64)],
        names: &[&str],
        edges: &[(usize, usize, f64)],
    ) -> PlotResult
    where
        DB::ErrorType: 'static,
    {
        let mut ch = ChartBuilder::on(root)
            .caption(
                "Case-study communication graph (Fig. 3)",
                ("sans-serif", 18),
            )
            .margin(20)
            .build_cartesian_2d(-1.5..1.5, -0.5..1.4)?;
        for &(s, t, w) in edges {
            let (p, q) = (pos[s], pos[t]);
            let c = if s == 0 { color(1) } else { color(0) };
            ch.draw_series(std::iter::once(PathElement::new(
                vec![p, q],
                c.stroke_width(3),
            )))?;
            // Arrow head near the receiver.
            let (dx, dy) = (q.0 - p.0, q.1 - p.1);
            let l = (dx * dx + dy * dy).sqrt();
            let (ux, uy) = (dx / l, dy / l);
            let tip = (q.0 - 0.12 * ux, q.1 - 0.12 * uy);
            let base = (tip.0 - 0.08 * ux, tip.1 - 0.08 * uy);
            let side = (-uy * 0.04, ux * 0.04);
            ch.draw_series(std::iter::once(Polygon::new(
                vec![
                    tip,
                    (base.0 + side.0, base.1 + side.1),
                    (base.0 - side.0, base.1 - side.1),
                ],
                c.filled(),
            )))?;
            let mid = (
                0.5 * (p.0 + q.0) + 0.06 * -uy,
                0.5 * (p.1 + q.1) + 0.06 * ux,
            );
            let label = if s == 0 {
                format!("b = {w}")
            } else {
                format!("a{t}{s} = {w}")
            };
            ch.draw_series(std::iter::once(Text::new(
                label,
                mid,
                ("sans-serif", 15).into_font().color(&c),
            )))?;
        }
        for (k, &p) in pos.iter().enumerate() {
            ch.draw_series(std::iter::once(Circle::new(
                p,
                26,
                if k == 0 {
                    color(1).filled()
                } else {
                    color(0).filled()
                },
            )))?;
            ch.draw_series(std::iter::once(Text::new(
                names[k].to_string(),
                (p.0 - 0.12, p.1 - 0.17),
                ("sans-serif", 16),
            )))?;
        }
        Ok(())
    }
    plot::render(
        &dir.join("fig3"),
        (800, 560),
        &|r| draw(r, &pos, &names, &edges),
        &|r| draw(r, &pos, &names, &edges),
    )
    .map_err(|e| e.to_string())?;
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
    let dir = ctx.dir("fig4")?;
    let study = formation_case_study(ctx.seed, 1.0)?;
    write_csv(
        &dir.join("formation.csv"),
        &AGENT_HEADER,
        agent_rows(&study.run.samples),
    )?;
    let panels = error_panels(&study.run.samples, false, "Formation");
    let traj = trajectories(
        &study.run.samples,
        "3D trajectories (m)",
        Some((
            "static UE".into(),
            vec![(0.0, 0.0, 0.0), (0.0, 0.0, 1.0)],
            6,
        )),
    );
    render_errors_and_3d(&dir.join("fig4"), &panels, &traj)?;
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
            "![fig4](fig4/fig4.png)\n\n| quantity | paper | ours |\n|---|---|---|\n| gain c used | c ≥ 0.002 (0.002 / 0.02 / 0.1) | same schedule |\n| Theorem 1 bound on c | — | c > {:.3} (errata E8) |\n| velocity errors < 0.1 m/s after | ≈ 500 s | {:.0} s |\n",
            t1.c_min, study.velocity_settling_s
        ),
    })
}

pub fn fig5(ctx: &Ctx) -> JobResult<JobReport> {
    let t0 = Instant::now();
    let dir = ctx.dir("fig5")?;
    let study = tracking_case_study(ctx.seed, 0.02)?;
    // Q0: the 10 m disk the leader starts in (Section IV-C); Q from `Eq: C2-thm2` with R0 = 10 m.
    let r0 = 10.0;
    let inputs = uavcomp::control::theorems::Theorem2Inputs {
        r0,
        ..study.theorem2_inputs
    };
    let th = uavcomp::control::theorems::theorem2(&uavcomp::control::Graph::case_study(), &inputs)?;
    let leader: Vec<&AgentSample> = study.run.samples.iter().filter(|s| s.uav == 0).collect();
    write_csv(
        &dir.join("admissible.csv"),
        &["t_s", "ex_m", "ey_m", "ez_m", "norm_m"],
        leader.iter().map(|s| {
            vec![
                f(s.t),
                f(s.ex[0]),
                f(s.ex[1]),
                f(s.ex[2]),
                f(s.ex.iter().map(|e| e * e).sum::<f64>().sqrt()),
            ]
        }),
    )?;
    let max_norm = leader
        .iter()
        .map(|s| s.ex.iter().map(|e| e * e).sum::<f64>().sqrt())
        .fold(0.0, f64::max);
    let circle = |r: f64| {
        (0..=200)
            .map(|k| {
                let a = std::f64::consts::TAU * f64::from(k) / 200.0;
                (r * a.cos(), r * a.sin())
            })
            .collect::<Vec<_>>()
    };
    let rq = th.radius_q;
    // Q0 = {x : B(x, r) ⊂ Q} with r the circumradius of the formation: a Q that keeps the whole
    // formation around every x in Q0 has radius at least R0 + r.
    let p = |o: [f64; 3]| uavcomp::geometry::Point3::new(o[0], o[1], o[2]);
    let o = &study.offsets;
    let r = uavcomp::geometry::simplex::tetrahedron_circumradius(
        &p([0.0; 3]),
        &p(o[0]),
        &p(o[1]),
        &p(o[2]),
    )
    .unwrap_or(f64::NAN);
    let panel = Panel {
        title: "Leader tracking error and the admissible sets".into(),
        x_label: "x error (m)".into(),
        y_label: "y error (m)".into(),
        series: vec![
            Series {
                label: format!("Q0 (R0 = {r0} m)"),
                points: circle(r0),
                style: Style::Line,
                color: 2,
            },
            Series {
                label: format!("Q (R_Q = {rq:.2} m)"),
                points: circle(rq),
                style: Style::Line,
                color: 3,
            },
            Series {
                label: "error trajectory".into(),
                points: leader.iter().map(|s| (s.ex[0], s.ex[1])).collect(),
                style: Style::Thin,
                color: 0,
            },
        ],
        x_range: Some((-1.25 * rq, 1.25 * rq)),
        y_range: Some((-1.25 * rq, 1.25 * rq)),
        ..Panel::default()
    };
    plot::render_panels(&dir.join("fig5"), &[panel], (700, 700)).map_err(|e| e.to_string())?;
    meta(
        &dir,
        "fig5",
        ctx,
        t0,
        serde_json::json!({"r0_m": r0, "radius_q_m": rq, "formation_circumradius_m": r, "theorem2_inputs": inputs}),
    )?;
    Ok(JobReport {
        fig: "fig5",
        title: "Admissible sets Q0 and Q".into(),
        body: format!(
            "![fig5](fig5/fig5.png)\n\nWith R₀ = {r0} m (the leader's initial disk), `Eq: C2-thm2` gives R_Q = {rq:.3} m; the leader's position error never exceeds {max_norm:.3} m. The definition Q₀ = {{x : B(x, r) ⊂ Q}} with r the formation's circumradius ({r:.1} m) asks for a Q of radius ≥ R₀ + r = {:.1} m: `Eq: C2-thm2` bounds the tracking error only and does not include r.\n",
            r0 + r
        ),
    })
}

pub fn fig6(ctx: &Ctx) -> JobResult<JobReport> {
    let t0 = Instant::now();
    let dir = ctx.dir("fig6")?;
    let study = tracking_case_study(ctx.seed, 0.02)?;
    write_csv(
        &dir.join("tracking.csv"),
        &AGENT_HEADER,
        agent_rows(&study.run.samples),
    )?;
    write_csv(
        &dir.join("ue.csv"),
        &["t_s", "x_m", "y_m", "vx_mps", "vy_mps"],
        study
            .run
            .ue
            .iter()
            .map(|(t, p, v)| vec![f(*t), f(p[0]), f(p[1]), f(v[0]), f(v[1])]),
    )?;
    let panels = error_panels(&study.run.samples, true, "Tracking");
    let ue: Vec<(f64, f64, f64)> = study
        .run
        .ue
        .iter()
        .map(|(_, p, _)| (p[0], p[1], 0.0))
        .collect();
    let traj = trajectories(
        &study.run.samples,
        "3D trajectories with the UE path (m)",
        Some(("UE".into(), ue, 6)),
    );
    render_errors_and_3d(&dir.join("fig6"), &panels, &traj)?;
    let t2 = &study.theorem2;
    meta(
        &dir,
        "fig6",
        ctx,
        t0,
        serde_json::json!({"offsets_m": study.offsets, "theorem2": t2, "theorem2_inputs": study.theorem2_inputs, "integrator": "RK4 2 ms", "t_end_s": 40.0}),
    )?;
    let turns = study
        .turn_settling_s
        .iter()
        .map(|s| format!("{s:.2} s"))
        .collect::<Vec<_>>()
        .join(", ");
    Ok(JobReport {
        fig: "fig6",
        title: "Swarm tracking of a mobile UE".into(),
        body: format!(
            "![fig6](fig6/fig6.png)\n\n| quantity | paper | ours (printed form / derived form, errata E9) |\n|---|---|---|\n| η | 23 | {:.3} / {:.3} |\n| β | 0.5 | {:.2} / {:.2} |\n| admissible ρ | ≥ 1.3 | (1, {:.3}) / (1, {:.3}) |\n| velocity errors < 0.1 m/s after | ≈ 30 s | {:.2} s |\n| settling after the turns at 20 s, 25 s | < 2 s | {turns} |\n| impulses applied | — | {} |\n",
            t2.eta_printed,
            t2.eta_derived,
            t2.beta_printed,
            t2.beta_proof,
            t2.rho_max_printed,
            t2.rho_max_derived,
            study.velocity_settling_s,
            study.run.impulses
        ),
    })
}
