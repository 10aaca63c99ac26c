//! One drop of the serving scenario over time: the engine's drop of the network around the
//! user's start, the CoMP set of the start as the tracking swarm, the user's motion, the
//! interferer field ([`crate::field`]) and the links over time ([`crate::links`]), and at every
//! output time the SINR of each strategy from the engine's link model and set evaluation.

use control::{AgentSample, UePath, Vec3};
use dynamics::Method;
use montecarlo::{DropSampler, Link, LinkModel, Realisation, Uav, association_set, set_sample};
use rand::Rng;
use serde::Serialize;

use crate::config::{ServingConfig, Strategy, complete_graph};
use crate::error::{Result, invalid};
use crate::field::{DropField, geo};
use crate::links::Fading;
use crate::links::{Blockage, Dynamics, Geo, Links};

/// Everything one drop produces.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DropOutcome {
    /// UAVs in the drop (the network's disk; a following disk's continuation not counted).
    pub uavs: usize,
    /// The user's positions at the output times (m).
    pub ue: Vec<[f64; 2]>,
    /// The user's path length over the horizon (m).
    pub distance: f64,
    /// SINR (linear) per strategy ([`Strategy::ALL`] order) and output time; 0 for a drop with
    /// fewer than k UAVs (an outage), +∞ with no interferer and no noise.
    pub sir: [Vec<f64>; 3],
    /// Coverage conditional on the geometry at each output time, per strategy, time and
    /// threshold: the fraction of `fading_draws` independent draws of the links (states and
    /// fading) covered (empty when none were asked for).
    pub conditional: [Vec<Vec<f64>>; 3],
    /// The tracking leader's serving power gain ‖h‖² at each output time (dimensionless; its
    /// fading process; empty for a short drop).
    pub leader_gain: Vec<f64>,
    /// Handovers per strategy: UAVs replaced in the serving set over the horizon.
    pub handovers: [u64; 3],
    /// Impulses applied by the tracking (0 for the others).
    pub impulses: u64,
    /// Impulsive control effort Σ‖Δv‖²/τ of the tracking swarm (m²/s³; 0 for the others,
    /// whose UAVs do not move).
    pub effort: f64,
    /// Largest horizontal distance between the tracking leader's position and its reference
    /// (the user plus the leader's offset) over the output times (m).
    pub max_leader_error: f64,
    /// The tracking swarm's largest speed over every integrator step and post-impulse state
    /// (m/s): at most the speed limit.
    pub max_speed: f64,
}

/// Where a view takes a UAV's link from: its field link, or the s-th serving link of view v.
#[derive(Clone, Copy, Debug)]
enum Source {
    Field(usize),
    Alt(usize, usize),
}

/// One UAV in a view at one output time: its geometry and link source.
#[derive(Clone, Copy, Debug)]
struct Entry {
    geo: Geo,
    src: Source,
}

/// A strategy's UAVs at one output time: which UAVs the user sees, where, with which links;
/// the field index of each entry; the serving set's entries.
#[derive(Clone, Debug, Default)]
struct Plan {
    entries: Vec<Entry>,
    index: Vec<usize>,
    serving: Vec<usize>,
}

impl Plan {
    fn clear(&mut self) {
        self.entries.clear();
        self.index.clear();
        self.serving.clear();
    }

    fn push(&mut self, i: usize, geo: Geo, src: Source) {
        self.entries.push(Entry { geo, src });
        self.index.push(i);
    }

    /// The realisation of this plan with `links` (path gains from the geometry).
    fn fill(&self, m: &LinkModel, links: &Links, out: &mut Realisation) {
        let lp = m.lambda_pi();
        out.clear();
        for e in &self.entries {
            let link = match e.src {
                Source::Field(i) => links.field_link(i),
                Source::Alt(v, s) => links.alt_link(v, s),
            };
            let (r2, h) = e.geo;
            out.push(Uav {
                u: lp * r2,
                h,
                phi: 0.0,
                link: Link {
                    path_gain: m.path_gain(link.state, r2 + h * h),
                    ..link
                },
            });
        }
    }
}

/// The three strategies' plans and realisations at one output time. With hovering
/// interferers whose serving set is in the disk, re-selection sees what hovering sees and
/// shares its plan.
#[derive(Debug, Default)]
struct Views {
    hover: Plan,
    reselect: Option<Plan>,
    track: Plan,
    real: [Realisation; 3],
}

/// What one drop's loop needs at every output time.
struct DropState {
    field: DropField,
    start: Vec<usize>,
    /// Per field UAV: its position in the start set, if any.
    in_start: Vec<Option<usize>>,
    /// View index of the serving UAVs hovering at their starts (mobile interferers only),
    /// then of the tracking swarm, in [`Links`].
    home_view: Option<usize>,
    track_view: usize,
}

impl DropState {
    /// The plans at one output time: `pos` the field's positions, `swarm` the tracking swarm's
    /// samples, `u` the user; at the start (`inner` = the engine drop's UAV count) the engine's
    /// drop alone, whatever the disk.
    fn plan(
        &self,
        pos: &[[f64; 2]],
        swarm: &[AgentSample],
        u: [f64; 2],
        inner: Option<usize>,
        v: &mut Views,
    ) {
        let f = &self.field;
        v.hover.clear();
        v.track.clear();
        let mut reselect_differs = f.moving() && inner.is_none();
        let sees = |r2: f64| inner.is_some() || f.sees(r2);
        let count = inner.unwrap_or(pos.len());
        for (i, (p, home)) in pos.iter().zip(&f.home).enumerate().take(count) {
            let g = geo(*p, home[2], u);
            match self.in_start[i] {
                None => {
                    if sees(g.0) {
                        v.hover.push(i, g, Source::Field(i));
                        v.track.push(i, g, Source::Field(i));
                    }
                }
                Some(s) => {
                    let (hg, hsrc) = match self.home_view {
                        Some(hv) => (geo([home[0], home[1]], home[2], u), Source::Alt(hv, s)),
                        None => (g, Source::Field(i)),
                    };
                    reselect_differs |= !sees(hg.0);
                    v.hover.serving.push(v.hover.entries.len());
                    v.hover.push(i, hg, hsrc);
                    let a = &swarm[s].x;
                    v.track.serving.push(v.track.entries.len());
                    v.track.push(
                        i,
                        geo([a[0], a[1]], a[2], u),
                        Source::Alt(self.track_view, s),
                    );
                }
            }
        }
        // The serving sets in start order (entries are in field order).
        for plan in [&mut v.hover, &mut v.track] {
            let mut by_start: Vec<usize> = plan.serving.clone();
            by_start.sort_by_key(|&e| self.in_start[plan.index[e]]);
            plan.serving = by_start;
        }
        v.reselect = reselect_differs.then(|| {
            let mut r = Plan::default();
            for (i, (p, home)) in pos.iter().zip(&f.home).enumerate() {
                let g = geo(*p, home[2], u);
                if sees(g.0) {
                    r.push(i, g, Source::Field(i));
                }
            }
            r
        });
    }

    /// The geometry of every link at one output time for [`Links::update`]: the field's, and
    /// each view's serving UAVs'.
    fn link_geometry(
        &self,
        pos: &[[f64; 2]],
        swarm: &[AgentSample],
        u: [f64; 2],
        field: &mut Vec<Geo>,
        alts: &mut Vec<Vec<Geo>>,
    ) {
        let home = &self.field.home;
        field.clear();
        field.extend(pos.iter().zip(home).map(|(p, q)| geo(*p, q[2], u)));
        alts.clear();
        if self.home_view.is_some() {
            alts.push(
                self.start
                    .iter()
                    .map(|&i| geo([home[i][0], home[i][1]], home[i][2], u))
                    .collect(),
            );
        }
        alts.push(
            swarm
                .iter()
                .map(|a| geo([a.x[0], a.x[1]], a.x[2], u))
                .collect(),
        );
    }
}

/// The SINR of each strategy at one output time: the start set hovering, the association's
/// current set (`reselect`, entries of the re-selection view), the start set where it flies.
fn sinr(noise: f64, v: &Views, reselect: Option<&[usize]>, work: &mut Vec<usize>) -> [f64; 3] {
    [
        set_sample(&v.real[0], &v.hover.serving, noise, work).sir(),
        reselect.map_or(0.0, |set| set_sample(&v.real[1], set, noise, work).sir()),
        set_sample(&v.real[2], &v.track.serving, noise, work).sir(),
    ]
}

impl Views {
    /// Fills the three realisations of the current plans with `links`.
    fn fill(&mut self, m: &LinkModel, links: &Links) {
        self.hover.fill(m, links, &mut self.real[0]);
        match &self.reselect {
            Some(p) => p.fill(m, links, &mut self.real[1]),
            None => {
                let [hover, reselect, _] = &mut self.real;
                reselect.clone_from(hover);
            }
        }
        self.track.fill(m, links, &mut self.real[2]);
    }

    fn reselect_plan(&self) -> &Plan {
        self.reselect.as_ref().unwrap_or(&self.hover)
    }
}

/// Simulates one drop (`rng` is the drop's stream: the engine's drop of the network, then the
/// motion, the field's continuation and walks, the blockage's start, then the links at every
/// later update). `fading_draws` > 0 adds the coverage conditional on the geometry by that
/// many extra independent draws of the links per output time (common to the three
/// strategies).
///
/// # Errors
/// A network the engine cannot sample; a tracking simulation that fails (not expected for a
/// validated configuration).
pub fn simulate_drop<R: Rng + ?Sized>(
    cfg: &ServingConfig,
    fading_draws: usize,
    rng: &mut R,
) -> Result<DropOutcome> {
    let net = cfg.network();
    let k = net.k();
    let sampler = DropSampler::new(net)?;
    let model = sampler.link_model();
    let mut drop = Realisation::new();
    sampler.drop(rng, &mut drop);
    let n = drop.uavs().len();
    let path = cfg.motion().path(cfg.horizon(), rng)?;
    let times = cfg.times();
    let nt = times.len();
    let mut out = DropOutcome {
        uavs: n,
        ue: times.iter().map(|&t| path.state(t).0).collect(),
        distance: path.speed() * cfg.horizon(),
        sir: [vec![0.0; nt], vec![0.0; nt], vec![0.0; nt]],
        conditional: [vec![], vec![], vec![]],
        leader_gain: vec![],
        handovers: [0; 3],
        impulses: 0,
        effort: 0.0,
        max_leader_error: 0.0,
        max_speed: 0.0,
    };
    // The swarm: the CoMP set of the start by the network's association, leader = its first.
    let mut start = Vec::with_capacity(k);
    if association_set(&drop, model.association(), k, &mut start).is_none() {
        if fading_draws > 0 {
            let th = cfg.thresholds_db().len();
            out.conditional = std::array::from_fn(|_| vec![vec![0.0; th]; nt]);
        }
        return Ok(out);
    }
    // At t = 0 every strategy sees the engine's drop itself.
    let at_start = drop.clone();
    let field = DropField::new(
        cfg.field(),
        cfg.interferers(),
        net.radius(),
        cfg.horizon(),
        model,
        &path,
        &mut drop,
        rng,
    )?;
    let p: Vec<Vec3> = start.iter().map(|&i| field.home[i]).collect();
    let run = fly_swarm(cfg, &path, &p)?;
    if run.samples.len() != nt * k {
        return Err(invalid(
            "recorded tracking samples",
            run.samples.len() as f64,
            "one per agent and output time",
        ));
    }
    out.impulses = run.impulses as u64;
    out.effort = run.impulse_effort;
    out.max_speed = run.max_speed;
    let mut in_start = vec![None; field.len()];
    for (s, &i) in start.iter().enumerate() {
        in_start[i] = Some(s);
    }
    let home_view = field.moving().then_some(0);
    let d = DropState {
        start: start.clone(),
        in_start,
        home_view,
        track_view: usize::from(field.moving()),
        field,
    };
    let dynamics = Dynamics {
        rho2: cfg.power_correlation(),
        distance: match cfg.blockage() {
            Blockage::Independent => None,
            Blockage::Exponential { distance } => Some(distance),
        },
    };
    let drop_links: Vec<Link> = drop.uavs().iter().map(|x| x.link).collect();
    let start_geo: Vec<Geo> = d
        .field
        .home
        .iter()
        .map(|q| (q[0] * q[0] + q[1] * q[1], q[2]))
        .collect();
    let view_sets: Vec<&[usize]> = (0..=usize::from(d.field.moving()))
        .map(|_| start.as_slice())
        .collect();
    let mut links = Links::from_drop(model, &drop_links, &start_geo, &view_sets, &dynamics, rng);
    let thr: Vec<f64> = cfg
        .thresholds_db()
        .iter()
        .map(|d| 10f64.powf(d / 10.0))
        .collect();
    let noise = model.noise();
    let mut views = Views::default();
    let mut reselect: Vec<usize> = start.clone();
    let mut is_reselect = vec![false; d.field.len()];
    for &i in &start {
        is_reselect[i] = true;
    }
    let (mut next, mut work, mut compact) = (Vec::with_capacity(k), Vec::new(), Vec::new());
    let (mut pos, mut field_geo, mut alt_geo) = (Vec::new(), Vec::new(), Vec::new());
    if fading_draws > 0 {
        out.conditional = std::array::from_fn(|_| Vec::with_capacity(nt));
    }
    let mut block = 0u64;
    let mut last_update = out.ue[0];
    for (j, &t) in times.iter().enumerate() {
        let u = out.ue[j];
        let swarm = &run.samples[j * k..(j + 1) * k];
        d.field.positions(t, &mut pos);
        d.link_geometry(&pos, swarm, u, &mut field_geo, &mut alt_geo);
        let due = match cfg.fading() {
            Fading::Block { coherence } => {
                let b = (t / coherence + 1e-9).floor() as u64;
                let due = b != block;
                block = b;
                due
            }
            Fading::GaussMarkov { .. } => j > 0,
        };
        if due {
            let moved = (u[0] - last_update[0]).hypot(u[1] - last_update[1]);
            links.update(model, &field_geo, &alt_geo, moved, &dynamics, rng)?;
            last_update = u;
        }
        let (g, _) = path.state(t);
        let lead = &swarm[0];
        let e = (lead.x[0] - g[0] - p[0][0]).hypot(lead.x[1] - g[1] - p[0][1]);
        out.max_leader_error = out.max_leader_error.max(e);
        out.leader_gain
            .push(links.alt_serving_gain(d.track_view, 0));
        d.plan(&pos, swarm, u, (t == 0.0).then_some(n), &mut views);
        if t == 0.0 {
            // The engine's drop itself (its links and path gains, bit for bit), as the plans
            // order it: the field's first n UAVs in drop order, the rest beyond the disk.
            for r in &mut views.real {
                r.clone_from(&at_start);
            }
        } else {
            views.fill(model, &links);
        }
        // Re-selection among the UAVs the user sees: fewer than k is an outage at this time
        // (the set is kept for the handover count), as for a short drop.
        let plan = views.reselect_plan();
        let served = association_set(&views.real[1], model.association(), k, &mut compact);
        if served.is_some() {
            next.clear();
            next.extend(compact.iter().map(|&e| plan.index[e]));
            if j > 0 {
                out.handovers[Strategy::Reselect.index()] +=
                    next.iter().filter(|&&i| !is_reselect[i]).count() as u64;
            }
            for &i in &reselect {
                is_reselect[i] = false;
            }
            std::mem::swap(&mut reselect, &mut next);
            for &i in &reselect {
                is_reselect[i] = true;
            }
        }
        let x = sinr(
            noise,
            &views,
            served.map(|()| compact.as_slice()),
            &mut work,
        );
        for s in 0..3 {
            out.sir[s][j] = x[s];
        }
        if fading_draws > 0 {
            let set = served.map(|()| compact.as_slice());
            let cov = conditional_coverage(
                model,
                &links,
                &mut views,
                &field_geo,
                &alt_geo,
                set,
                &thr,
                fading_draws,
                rng,
            )?;
            for (s, c) in cov.into_iter().enumerate() {
                out.conditional[s].push(c);
            }
        }
    }
    Ok(out)
}

/// The fraction of `draws` independent draws of the links at this geometry under which each
/// strategy is covered, per threshold (`thr` linear), with the re-selection set `reselect`.
#[allow(clippy::too_many_arguments)]
fn conditional_coverage<R: Rng + ?Sized>(
    model: &LinkModel,
    links: &Links,
    views: &mut Views,
    field_geo: &[Geo],
    alt_geo: &[Vec<Geo>],
    reselect: Option<&[usize]>,
    thr: &[f64],
    draws: usize,
    rng: &mut R,
) -> Result<[Vec<f64>; 3]> {
    let mut cov = [
        vec![0u64; thr.len()],
        vec![0u64; thr.len()],
        vec![0u64; thr.len()],
    ];
    let mut extra = links.clone();
    let mut work = Vec::new();
    for _ in 0..draws {
        extra.fresh(model, field_geo, alt_geo, rng)?;
        views.fill(model, &extra);
        let x = sinr(model.noise(), views, reselect, &mut work);
        for s in 0..3 {
            for (c, &g) in cov[s].iter_mut().zip(thr) {
                *c += u64::from(x[s] > g);
            }
        }
    }
    Ok(cov.map(|c| c.iter().map(|&c| c as f64 / draws as f64).collect()))
}

/// The tracking of the swarm whose start positions are `p` (m; leader first): its recorded
/// run at the output times.
fn fly_swarm(cfg: &ServingConfig, path: &UePath, p: &[Vec3]) -> Result<control::TrackingRun> {
    let k = p.len();
    let offsets: Vec<Vec3> = p[1..]
        .iter()
        .map(|q| [q[0] - p[0][0], q[1] - p[0][1], q[2] - p[0][2]])
        .collect();
    let followers = if k > 1 {
        Some((complete_graph(k - 1)?, offsets))
    } else {
        None
    };
    let tracking = cfg.tracking(path.clone(), p[0], followers)?;
    let init: Vec<(Vec3, Vec3)> = p.iter().map(|q| (*q, [0.0; 3])).collect();
    Ok(tracking.simulate(
        &init,
        cfg.horizon(),
        cfg.output_interval(),
        &Method::Rk4 {
            dt: cfg.tau().min(0.05),
        },
    )?)
}
