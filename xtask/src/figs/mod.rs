//! One job per figure of the paper.

mod channel_figs;
mod claims_figs;
mod control_figs;
mod design_figs;
mod fig2;
mod serving_figs;
mod serving_links;
mod sir_figs;

use crate::common::{Ctx, JobReport, JobResult};

/// A figure job.
pub struct Job {
    pub name: &'static str,
    pub what: &'static str,
    pub run: fn(&Ctx) -> JobResult<JobReport>,
}

pub const JOBS: &[Job] = &[
    Job {
        name: "fig2",
        what: "Poisson–Delaunay triangulation of UAV projections with UEs and their CoMP sets",
        run: fig2::run,
    },
    Job {
        name: "fig3",
        what: "case-study communication graph",
        run: control_figs::fig3,
    },
    Job {
        name: "fig4",
        what: "formation control: errors vs time, 3D trajectories",
        run: control_figs::fig4,
    },
    Job {
        name: "fig5",
        what: "admissible sets Q0, Q with a tracking-error trajectory",
        run: control_figs::fig5,
    },
    Job {
        name: "fig6",
        what: "swarm tracking: errors vs time, 3D trajectories",
        run: control_figs::fig6,
    },
    Job {
        name: "fig7",
        what: "densities of S, I, SIR: analysis vs simulation",
        run: sir_figs::fig7,
    },
    Job {
        name: "fig8",
        what: "coverage vs threshold; ergodic rate vs alpha",
        run: sir_figs::fig8,
    },
    Job {
        name: "fig9",
        what: "proposed vs without CoMP and vs conventional CoMP",
        run: sir_figs::fig9,
    },
    Job {
        name: "serving",
        what: "extension: the tracking swarm serving a moving user (SIR, coverage and paired differences over time, vs speed, vs τ; outages, messages vs R₀, the model's switches)",
        run: serving_figs::serving,
    },
    Job {
        name: "claims",
        what: "extension: the paper's untested claims (coverage vs k, Delaunay set, settling vs speed, noisy formation)",
        run: claims_figs::claims,
    },
    Job {
        name: "channel",
        what: "extension: LoS/NLoS environments with noise, coverage vs threshold and height",
        run: channel_figs::channel,
    },
    Job {
        name: "design",
        what: "extension: the coverage-optimal UAV altitude per environment vs density, beside the single-UAV optimum (uavcomp optimize)",
        run: design_figs::design,
    },
];
