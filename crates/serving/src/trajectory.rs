//! One drop of the serving scenario over time: the engine's drop of the network around the
//! user's start, the CoMP set of the start as the tracking swarm, the user's motion, and at
//! every output time the SINR of each strategy from the engine's link model and set evaluation.

use control::{UePath, Vec3};
use dynamics::Method;
use montecarlo::{DropSampler, Link, LinkModel, Realisation, Uav, association_set, set_sample};
use rand::{Rng, RngExt};
use serde::Serialize;
use stochgeo::Combining;

use crate::config::{ServingConfig, Strategy, complete_graph};
use crate::error::{Result, invalid};

/// Everything one drop produces.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DropOutcome {
    /// UAVs in the drop.
    pub uavs: usize,
    /// The user's positions at the output times (m).
    pub ue: Vec<[f64; 2]>,
    /// SINR (linear) per strategy ([`Strategy::ALL`] order) and output time; 0 for a drop with
    /// fewer than k UAVs (an outage), +∞ with no interferer and no noise.
    pub sir: [Vec<f64>; 3],
    /// Coverage conditional on the geometry at each output time, per strategy, time and
    /// threshold: the fraction of `fading_draws` independent draws of the links (states and
    /// fading) covered (empty when none were asked for).
    pub conditional: [Vec<Vec<f64>>; 3],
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
}

/// The links of one coherence block: every hovering UAV's link to the user (state and gains;
/// the path gain follows the geometry at each output time), and the tracking swarm's own links
/// from where it flies. A swarm UAV's state comes from the same uniform as its hovering link's,
/// and it shares the hovering link's gains when the two states agree (common random numbers
/// between the strategies); otherwise its gains are drawn for its own state.
///
/// With links independent from block to block (the model here), a time-correlated process
/// replaces [`Block::draw`]: it supplies the uniforms and gains through the link model's
/// `state_of` / `draw_gains`.
#[derive(Clone, Debug, Default)]
struct Block {
    /// The state uniform of each UAV (0 for a one-state channel).
    x: Vec<f64>,
    /// Each UAV's link as it hovers (the path gain is set per output time).
    hover: Vec<Link>,
    /// The swarm's links (index s: the swarm's UAV s).
    track: Vec<Link>,
}

/// Where the UAVs and the user are at one output time: (squared horizontal distance (m²),
/// height (m)) of every hovering UAV and of every swarm UAV to the user.
struct Geometry<'a> {
    hover: &'a [(f64, f64)],
    track: &'a [(f64, f64)],
}

impl Block {
    /// New states and gains for every link at the geometry `g`: the hovering links' uniforms
    /// and gains in UAV order, then the swarm's gains where its state differs.
    fn draw<R: Rng + ?Sized>(
        &mut self,
        m: &LinkModel,
        g: &Geometry<'_>,
        swarm: &[usize],
        rng: &mut R,
    ) {
        self.x.clear();
        self.hover.clear();
        for &(r2, h) in g.hover {
            let x = if m.state_count() > 1 {
                rng.random::<f64>()
            } else {
                0.0
            };
            let state = m.state_of(x, r2.sqrt(), h);
            self.x.push(x);
            self.hover.push(m.draw_state_link(rng, state, r2, h));
        }
        self.track.clear();
        for (s, &i) in swarm.iter().enumerate() {
            let (r2, h) = g.track[s];
            let state = m.state_of(self.x[i], r2.sqrt(), h);
            let link = if state == self.hover[i].state {
                self.hover[i]
            } else {
                m.draw_state_link(rng, state, r2, h)
            };
            self.track.push(link);
        }
    }

    /// The links of the engine's drop at t = 0 (every UAV where it was drawn, the user at the
    /// origin, the swarm not yet moved).
    fn from_drop(drop: &Realisation, swarm: &[usize]) -> Self {
        let hover: Vec<Link> = drop.uavs().iter().map(|u| u.link).collect();
        Self {
            x: Vec::new(),
            track: swarm.iter().map(|&i| hover[i]).collect(),
            hover,
        }
    }
}

/// The realisations the strategies are evaluated on at one output time: the hovering UAVs
/// (hover, re-selection) and the same with the swarm where it flies (tracking).
struct Views {
    hover: Realisation,
    track: Realisation,
}

impl Views {
    /// The views at geometry `g` with the links of block `b` (path gains from the geometry).
    fn update(&mut self, m: &LinkModel, b: &Block, g: &Geometry<'_>, swarm: &[usize]) {
        let lp = m.lambda_pi();
        let uav = |(r2, h): (f64, f64), link: Link| Uav {
            u: lp * r2,
            h,
            phi: 0.0,
            link: Link {
                path_gain: m.path_gain(link.state, r2, h) * link.shadowing,
                ..link
            },
        };
        self.hover.clear();
        for (&geo, &link) in g.hover.iter().zip(&b.hover) {
            self.hover.push(uav(geo, link));
        }
        self.track.clone_from(&self.hover);
        let uavs = self.track.uavs_mut();
        for (s, &i) in swarm.iter().enumerate() {
            uavs[i] = uav(g.track[s], b.track[s]);
        }
    }

    /// At t = 0 both views are the engine's drop itself (the user at the origin, the swarm
    /// where it was drawn).
    fn start(&mut self, drop: &Realisation) {
        self.hover.clone_from(drop);
        self.track.clone_from(drop);
    }

    /// The SINR of each strategy: the start set hovering, the association's current set among
    /// the hovering UAVs (`reselect`, recomputed into `next`), the start set where it flies.
    fn sinr(
        &self,
        (noise, combining): (f64, Combining),
        start: &[usize],
        reselect: &[usize],
        work: &mut Vec<usize>,
    ) -> [f64; 3] {
        [
            set_sample(&self.hover, start, noise, combining, work).sir(),
            set_sample(&self.hover, reselect, noise, combining, work).sir(),
            set_sample(&self.track, start, noise, combining, work).sir(),
        ]
    }
}

/// Simulates one drop (`rng` is the drop's stream: the engine's drop of the network, then the
/// motion, then the links of every later coherence block). `fading_draws` > 0 adds the coverage
/// conditional on the geometry by that many extra draws of the links per output time (common
/// to the three strategies).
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
    let lp = model.lambda_pi();
    // Positions (m) around the user's start, the origin.
    let pos: Vec<Vec3> = drop
        .uavs()
        .iter()
        .map(|x| {
            let r = (x.u / lp).sqrt();
            [r * x.phi.cos(), r * x.phi.sin(), x.h]
        })
        .collect();
    let path = cfg.motion().path(cfg.horizon(), rng)?;
    let times = cfg.times();
    let ue: Vec<[f64; 2]> = times.iter().map(|&t| path.state(t).0).collect();
    let n = pos.len();
    let nt = times.len();
    let mut out = DropOutcome {
        uavs: n,
        ue,
        sir: [vec![0.0; nt], vec![0.0; nt], vec![0.0; nt]],
        conditional: [vec![], vec![], vec![]],
        handovers: [0; 3],
        impulses: 0,
        effort: 0.0,
        max_leader_error: 0.0,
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
    let p: Vec<Vec3> = start.iter().map(|&i| pos[i]).collect();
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
    let thr: Vec<f64> = cfg
        .thresholds_db()
        .iter()
        .map(|d| 10f64.powf(d / 10.0))
        .collect();
    let noise = (model.noise(), model.combining());
    let mut block = Block::from_drop(&drop, &start);
    let mut extra = Block::default();
    let mut current = 0u64;
    let mut views = Views {
        hover: Realisation::new(),
        track: Realisation::new(),
    };
    let mut reselect = start.clone();
    let mut is_reselect = vec![false; n];
    for &i in &start {
        is_reselect[i] = true;
    }
    let (mut next, mut work) = (Vec::with_capacity(k), Vec::new());
    let mut hover_geo = vec![(0.0, 0.0); n];
    let mut track_geo = vec![(0.0, 0.0); k];
    if fading_draws > 0 {
        out.conditional = std::array::from_fn(|_| Vec::with_capacity(nt));
    }
    for (j, &t) in times.iter().enumerate() {
        let u = out.ue[j];
        for (g, q) in hover_geo.iter_mut().zip(&pos) {
            *g = ((q[0] - u[0]).powi(2) + (q[1] - u[1]).powi(2), q[2]);
        }
        let samples = &run.samples[j * k..(j + 1) * k];
        for (g, a) in track_geo.iter_mut().zip(samples) {
            *g = ((a.x[0] - u[0]).powi(2) + (a.x[1] - u[1]).powi(2), a.x[2]);
        }
        let geo = Geometry {
            hover: &hover_geo,
            track: &track_geo,
        };
        // A new coherence block redraws every link (the first block is the engine's drop).
        let b = (t / cfg.coherence() + 1e-9).floor() as u64;
        if b != current {
            block.draw(model, &geo, &start, rng);
            current = b;
        }
        let (g, _) = path.state(t);
        let lead = &samples[0];
        let e = (lead.x[0] - g[0] - p[0][0]).hypot(lead.x[1] - g[1] - p[0][1]);
        out.max_leader_error = out.max_leader_error.max(e);
        if t == 0.0 {
            views.start(&drop);
        } else {
            views.update(model, &block, &geo, &start);
        }
        association_set(&views.hover, model.association(), k, &mut next).ok_or_else(|| {
            invalid(
                "UAVs at an output time",
                n as f64,
                "at least k, as at the start",
            )
        })?;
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
        let x = views.sinr(noise, &start, &reselect, &mut work);
        for s in 0..3 {
            out.sir[s][j] = x[s];
        }
        if fading_draws > 0 {
            let mut cov = [
                vec![0u64; thr.len()],
                vec![0u64; thr.len()],
                vec![0u64; thr.len()],
            ];
            let mut alt = Views {
                hover: Realisation::new(),
                track: Realisation::new(),
            };
            for _ in 0..fading_draws {
                extra.draw(model, &geo, &start, rng);
                alt.update(model, &extra, &geo, &start);
                let x = alt.sinr(noise, &start, &reselect, &mut work);
                for s in 0..3 {
                    for (c, &g) in cov[s].iter_mut().zip(&thr) {
                        *c += u64::from(x[s] > g);
                    }
                }
            }
            for s in 0..3 {
                out.conditional[s].push(
                    cov[s]
                        .iter()
                        .map(|&c| c as f64 / fading_draws as f64)
                        .collect(),
                );
            }
        }
    }
    Ok(out)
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
