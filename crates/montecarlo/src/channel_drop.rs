//! Drops for a non-default [`stochgeo::Channel`]: LoS/NLoS link states, N-antenna MRT, noise
//! and the strongest-average association (`docs/model.md`, "Channels").
//!
//! One drop: the exact ordered PPP on the disk (u_n = Σ E_i, as the full drop of `drop.rs`);
//! per UAV a height, an azimuth, a link state (LoS with probability P_LoS(atan(h/r)),
//! independently of everything else), the path gain 10^{−η_ξ/10}d^{−α_ξ}, a serving amplitude
//! ‖h‖ with ‖h‖² ~ Gamma(N·m_ξ, Ω/m_ξ) (MRT over N antennas) and an interference gain
//! ~ Gamma(m_ξ, Ω/m_ξ). Every scheme is then evaluated by `drop.rs`'s `evaluate_all` on these
//! gains, except `Proposed` and `WithoutComp` under the strongest association, which take the
//! k largest path gains (the average received powers: E‖h‖² = NΩ for every UAV). With noise,
//! the `interference` of a sample is I + σ² (normalised noise), so its SIR is the SINR.

use crate::drop::{DropSample, Realisation, Samplers, Scratch, Uav, evaluate_all};
use crate::scheme::{Scheme, Target};
use crate::{Error, Estimate, Result};
use rand::{Rng, RngExt};
use rand_distr::{Distribution, Exp1, Gamma};
use stochgeo::{Association, LinkState, Network, Propagation};

/// Per-state samplers.
#[derive(Clone, Debug)]
struct StateSampler {
    state: LinkState,
    serving: Gamma<f64>,
    interference: Gamma<f64>,
}

/// Samplers of a channel drop, prepared once per run.
#[derive(Clone, Debug)]
pub(crate) struct ChannelSamplers {
    base: Samplers,
    net: Network,
    lambda_pi: f64,
    u_max: f64,
    states: Vec<StateSampler>,
    noise: f64,
    association: Association,
}

impl ChannelSamplers {
    pub(crate) fn new(net: &Network) -> Result<Self> {
        let base = Samplers::new(net)?;
        let ch = net.channel();
        let f = net.fading();
        let n = ch.antennas() as f64;
        let laws = match ch.propagation() {
            Propagation::Single => vec![LinkState::new(net.alpha(), 0.0, f.m)?],
            Propagation::LosNlos { los, nlos, .. } => vec![*los, *nlos],
        };
        let gamma = |shape: f64, scale: f64| {
            Gamma::new(shape, scale).map_err(|_| Error::InvalidParameter {
                name: "Gamma fading law (shape N·m, scale Ω/m)",
                value: shape,
                valid: "shape > 0 and scale > 0",
            })
        };
        let states = laws
            .into_iter()
            .map(|s| {
                Ok(StateSampler {
                    state: s,
                    serving: gamma(n * s.m(), f.omega / s.m())?,
                    interference: gamma(s.m(), f.omega / s.m())?,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(Self {
            base,
            net: net.clone(),
            lambda_pi: net.lambda_pi(),
            u_max: net.mean_count(),
            states,
            noise: ch.normalized_noise(),
            association: ch.association(),
        })
    }

    fn state_of<R: Rng + ?Sized>(&self, rng: &mut R, r: f64, h: f64) -> usize {
        match self.net.channel().propagation() {
            Propagation::Single => 0,
            Propagation::LosNlos { probability, .. } => {
                usize::from(rng.random::<f64>() >= probability.at(r, h))
            }
        }
    }

    /// Fills `drop` with one realisation (nearest horizontally first).
    pub(crate) fn drop<R: Rng + ?Sized>(&self, rng: &mut R, drop: &mut Realisation) {
        drop.uavs.clear();
        let mut u = 0.0;
        // Bounded: each step adds an Exp(1) and the loop ends past λπR² (finite on a disk).
        loop {
            u += rng.sample::<f64, _>(Exp1);
            if u > self.u_max {
                break;
            }
            let h = self.net.heights().sample(rng);
            let phi = std::f64::consts::TAU * rng.random::<f64>();
            let r2 = u / self.lambda_pi;
            let xi = self.state_of(rng, r2.sqrt(), h);
            let st = &self.states[xi];
            let serving = st.serving.sample(rng);
            let interference_gain = st.interference.sample(rng);
            drop.uavs.push(Uav {
                u,
                h,
                phi,
                path_gain: st.state.path_gain(r2 + h * h),
                amplitude: serving.sqrt(),
                interference_gain,
            });
        }
    }

    /// Evaluates every scheme on a drop, appending to `out`.
    pub(crate) fn evaluate(
        &self,
        drop: &Realisation,
        targets: &[Target],
        scratch: &mut Scratch,
        idx: &mut Vec<usize>,
        out: &mut Vec<Option<DropSample>>,
    ) {
        out.clear();
        out.extend_from_slice(evaluate_all(&self.base, drop, targets, scratch));
        if self.association == Association::StrongestAverage {
            for (o, t) in out.iter_mut().zip(targets) {
                if !matches!(t.scheme, Scheme::Proposed | Scheme::WithoutComp) {
                    continue;
                }
                *o = strongest(drop, t.size(), idx);
            }
        }
        for s in out.iter_mut().flatten() {
            s.interference += self.noise;
        }
    }
}

/// S and I when the k largest path gains serve; `None` for fewer than k UAVs.
fn strongest(drop: &Realisation, k: usize, idx: &mut Vec<usize>) -> Option<DropSample> {
    let n = drop.uavs.len();
    if n < k || k == 0 {
        return None;
    }
    idx.clear();
    idx.extend(0..n);
    let key = |a: &usize, b: &usize| {
        drop.uavs[*b]
            .path_gain
            .total_cmp(&drop.uavs[*a].path_gain)
            .then(a.cmp(b))
    };
    if k < n {
        idx.select_nth_unstable_by(k - 1, key);
    }
    let t: f64 = idx[..k]
        .iter()
        .map(|&i| drop.uavs[i].path_gain.sqrt() * drop.uavs[i].amplitude)
        .sum();
    let i: f64 = idx[k..]
        .iter()
        .map(|&i| drop.uavs[i].path_gain * drop.uavs[i].interference_gain)
        .sum();
    Some(DropSample {
        signal: t * t,
        interference: i,
    })
}

/// Per-worker buffers of the channel path, reused over the chunks a worker folds.
#[derive(Default)]
pub(crate) struct ChannelWork {
    drop: Realisation,
    scratch: Scratch,
    idx: Vec<usize>,
    out: Vec<Option<DropSample>>,
}

impl ChannelSamplers {
    /// Adds `n` drops drawn from `rng` to `est` (one estimate per scheme): the channel's branch
    /// of the runner's chunk loop, so chunks, streams and the exact merge are the runner's.
    pub(crate) fn add_drops<R: Rng + ?Sized>(
        &self,
        rng: &mut R,
        n: u64,
        targets: &[Target],
        est: &mut [Estimate],
        w: &mut ChannelWork,
    ) {
        for _ in 0..n {
            self.drop(rng, &mut w.drop);
            self.evaluate(&w.drop, targets, &mut w.scratch, &mut w.idx, &mut w.out);
            for (e, x) in est.iter_mut().zip(w.out.iter().copied()) {
                e.add(x);
            }
        }
    }
}

/// [`crate::simulate_drop`] for a non-default channel.
///
/// # Errors
/// A network on the infinite plane.
pub(crate) fn simulate_drop<R: Rng + ?Sized>(
    net: &Network,
    schemes: &[Scheme],
    rng: &mut R,
) -> Result<Vec<Option<DropSample>>> {
    let s = ChannelSamplers::new(net)?;
    let mut d = Realisation::default();
    s.drop(rng, &mut d);
    let mut out = Vec::new();
    s.evaluate(
        &d,
        &Target::all_of(schemes, net.k()),
        &mut Scratch::default(),
        &mut Vec::new(),
        &mut out,
    );
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::ChaCha8Rng;
    use stochgeo::{Channel, Environment, Noise};

    /// The strongest selection against a full sort by path gain, and the noise added once.
    #[test]
    fn strongest_selection_matches_a_full_sort() {
        let ch = Channel::environment(Environment::Urban)
            .with_antennas(3)
            .with_association(Association::StrongestAverage)
            .with_noise(Noise::new(30.0, 2e9, 10e6, 7.0).unwrap());
        let net = Network::builder().disk(800.0).channel(ch).build().unwrap();
        let s = ChannelSamplers::new(&net).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let mut drop = Realisation::default();
        let (mut scratch, mut idx, mut out) = (Scratch::default(), Vec::new(), Vec::new());
        for _ in 0..30 {
            s.drop(&mut rng, &mut drop);
            s.evaluate(
                &drop,
                &[Target {
                    scheme: Scheme::Proposed,
                    k: 3,
                }],
                &mut scratch,
                &mut idx,
                &mut out,
            );
            let mut order: Vec<usize> = (0..drop.uavs.len()).collect();
            order.sort_by(|&a, &b| drop.uavs[b].path_gain.total_cmp(&drop.uavs[a].path_gain));
            let t: f64 = order[..3]
                .iter()
                .map(|&i| drop.uavs[i].path_gain.sqrt() * drop.uavs[i].amplitude)
                .sum();
            let i: f64 = order[3..]
                .iter()
                .map(|&i| drop.uavs[i].path_gain * drop.uavs[i].interference_gain)
                .sum();
            let got = out[0].unwrap();
            assert!((got.signal / (t * t) - 1.0).abs() < 1e-12);
            let want = i + net.channel().normalized_noise();
            assert!((got.interference / want - 1.0).abs() < 1e-12);
        }
    }
}
