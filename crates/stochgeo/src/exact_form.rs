//! What the exact route knows of a channel, decided once by [`exact_form`]: the network it
//! integrates, equivalent to the given one, or a typed refusal naming the option it does not
//! know yet.
//!
//! * **Handset height** h_u: every link depends on the UAV height h only through h − h_u
//!   (θ = atan((h − h_u)/r), d² = r² + (h − h_u)²) for the single-state and LoS/NLoS channels,
//!   so the network with heights h − h_u and the user at ground level has the same law of
//!   (S, I + σ²) — the route integrates that one.
//! * **3GPP aerial scenarios at a fixed height** h: the LoS probability is a function of r
//!   alone and each state's path loss max_i(a_i + b_i log₁₀d) a single power law wherever one
//!   branch dominates over the disk's distances [h − h_u, √(R² + (h − h_u)²)] (the branches
//!   are straight lines in log₁₀d: one that is largest at both ends is largest in between).
//!   The route integrates the LoS/NLoS channel with P_LoS = [`LosProbability::Aerial`] and the
//!   states α = b/10, η = a. Refused: a height spread (the exponent depends on h), or a branch
//!   change inside the disk.
//! * **MRT interferer gain by projection**: its law is Gamma(m, Ω/m) exactly when N = 1 or
//!   m = 1 in every state (then the route answers as for the Gamma gain); otherwise refused —
//!   the Gamma law is the route's approximation there, measured off by far more than the
//!   route's accuracy (`docs/model.md`, "MRT interferer gain").
//! * Refused: shadowing (a Gauss–Hermite average inside the Laplace functional is not yet
//!   implemented) and non-coherent combining (the serving sum of powers is not yet
//!   implemented).

use std::borrow::Cow;

use crate::channel::{
    AerialScenario, Combining, InterfererGain, LinkState, LosProbability, Propagation,
};
use crate::network::{HeightLaw, Network, TabulatedHeights};
use crate::{Error, Result};

/// The route name of the refusals.
const ROUTE: &str = "exact";

/// The measured coverage error of the Gamma(m, Ω/m) interferer gain against the true MRT
/// projection, the largest over the scenarios of `docs/model.md` ("MRT interferer gain"):
/// the refusal's message quotes it.
pub(crate) const PROJECTION_GAMMA_ERROR: f64 = 0.018;

fn refuse(reason: String) -> Error {
    Error::Unsupported {
        route: ROUTE,
        reason,
    }
}

/// The network the exact route integrates for `net` (borrowed when it needs no change), or
/// [`Error::Unsupported`] naming the option the route does not know.
///
/// # Errors
/// [`Error::Unsupported`] for shadowing, non-coherent combining, projection interferer gains
/// with N > 1 and some m ≠ 1, a 3GPP scenario with a height spread, at the handset's height,
/// or whose path loss changes branch inside the disk; the builder's error if the equivalent
/// network is invalid (not expected: it is built from a valid one).
pub(crate) fn exact_form(net: &Network) -> Result<Cow<'_, Network>> {
    let ch = net.channel();
    if !ch.shadowing().is_none() {
        return Err(refuse(format!(
            "shadowing ({:?}) is not yet in the exact route (a Gauss-Hermite average inside the Laplace functional); simulate it, or analyse without shadowing",
            ch.shadowing()
        )));
    }
    if ch.combining() == Combining::NonCoherent {
        return Err(refuse(
            "non-coherent combining (S = sum of G|h|^2) is not yet in the exact route, which integrates the coherent amplitude sum; simulate it".into(),
        ));
    }
    let mut out = ch.clone();
    if ch.interferer_gain() == InterfererGain::Projection {
        let n = ch.antennas();
        let ms: Vec<f64> = (0..ch.state_count())
            .map(|xi| ch.state_m(xi, net.fading().m))
            .collect();
        if let Some(&m) = ms.iter().find(|&&m| m != 1.0).filter(|_| n > 1) {
            return Err(refuse(format!(
                "interferer gain 'projection' with N = {n} antennas and Nakagami m = {m}: its law is Gamma(m, Omega/m) only for N = 1 or m = 1, and the exact route's Gamma interferers are measured off the true projection by up to {PROJECTION_GAMMA_ERROR} in coverage (docs/model.md, MRT interferer gain), far above its accuracy; simulate it, or use interferer gain 'gamma'"
            )));
        }
        // N = 1 or m = 1 in every state: the projection law is Gamma(m, Ω/m) exactly.
        out = out.with_interferer_gain(InterfererGain::Gamma);
    }
    let h_u = ch.handset_height();
    let mut heights = net.heights().clone();
    if let Propagation::Aerial {
        scenario,
        m_los,
        m_nlos,
    } = *ch.propagation()
    {
        let HeightLaw::Fixed(h) = *net.heights() else {
            return Err(refuse(format!(
                "the 3GPP {scenario} path loss has an exponent that depends on the UAV height; the exact route integrates height-independent power laws per state: use a fixed height (heights {:?})",
                net.heights()
            )));
        };
        let dh = h - h_u;
        if dh <= 0.0 {
            return Err(refuse(format!(
                "the UAVs fly at the handset's height (h = {h} m = h_u): 3GPP {scenario} at zero height difference"
            )));
        }
        let d_max = net.radius().hypot(dh);
        let state = |los: bool, m: f64| aerial_state(scenario, los, h, dh, d_max, m);
        out = out.with_propagation(Propagation::LosNlos {
            probability: LosProbability::Aerial {
                scenario,
                uav_height_m: h,
                height_above_user_m: dh,
            },
            los: state(true, m_los)?,
            nlos: state(false, m_nlos)?,
        });
        heights = HeightLaw::Fixed(h);
    }
    if h_u > 0.0 {
        heights = shifted(&heights, h_u)?;
        out = out.with_handset_height(0.0);
    }
    if out == *ch {
        return Ok(Cow::Borrowed(net));
    }
    Ok(Cow::Owned(
        net.to_builder().heights(heights).channel(out).build()?,
    ))
}

/// The power-law state of a 3GPP scenario at the fixed UAV height h (m), Δh = h − h_u above the
/// handset, on distances d ∈ [Δh, d_max]: the branch of [`AerialScenario::branches`] largest
/// at both ends, as α = b/10 and η = a.
fn aerial_state(
    scenario: AerialScenario,
    los: bool,
    h: f64,
    dh: f64,
    d_max: f64,
    m: f64,
) -> Result<LinkState> {
    let (branches, n) = scenario.branches(los, h);
    let top = |d: f64| {
        (0..n)
            .max_by(|&i, &j| branches[i].loss_db(d).total_cmp(&branches[j].loss_db(d)))
            .unwrap_or(0)
    };
    let (near, far) = (top(dh), top(d_max));
    if near != far {
        return Err(refuse(format!(
            "the 3GPP {scenario} {} path loss at h = {h} m changes branch between d = {dh} m and {d_max:.1} m (the maximum of two power laws is not one power law); simulate it",
            if los { "LoS" } else { "NLoS" }
        )));
    }
    let b = branches[near];
    LinkState::new(b.slope_db / 10.0, b.intercept_db, m)
}

/// The height law shifted down by the handset height `h_u` (m): the law of h − h_u.
fn shifted(heights: &HeightLaw, h_u: f64) -> Result<HeightLaw> {
    Ok(match heights {
        HeightLaw::Fixed(h) => HeightLaw::Fixed(h - h_u),
        HeightLaw::Uniform { min, max } => HeightLaw::Uniform {
            min: min - h_u,
            max: max - h_u,
        },
        HeightLaw::Tabulated(t) => HeightLaw::Tabulated(TabulatedHeights::new(
            t.heights().iter().map(|h| h - h_u).collect(),
            t.density().to_vec(),
        )?),
    })
}

#[cfg(test)]
mod tests;
