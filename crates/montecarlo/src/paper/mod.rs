//! The paper channel's drop paths: the same law as [`crate::LinkModel::drop`] (one link state
//! with the network's α and Nakagami m, no noise, one antenna, nearest association), drawn
//! faster. The runner chooses them when the network's channel is the paper's.
//!
//! * [`Samplers::full_drop`]: the ordered drop whose RNG loop only fills buffers; path gains
//!   and fading gains are finished over whole buffers by the vectorised [`crate::fastmath`]
//!   (integer m ≤ 8: Gamma(m) as −ln Π U);
//! * [`Samplers::proposed_fast`]: the proposed scheme alone — the k nearest by the ordered
//!   construction, the interferers beyond them as a PPP on the annulus (same law, no sorting),
//!   through the counter-based f32 kernel where it applies (`fastmath::kernel`);
//! * the all-scheme kernel drop of `kernel_drop.rs`.

use rand::{Rng, RngExt};
use rand_distr::{Distribution, Gamma, Poisson};
use stochgeo::{HeightLaw, Network};

use crate::fastmath;
use crate::realisation::{DropSample, Link, Realisation, Uav, check_mean_count, ordered_points};

mod kernel_drop;

pub(crate) use kernel_drop::KernelWork;

/// Samplers prepared once per run.
#[derive(Clone, Debug)]
pub(crate) struct Samplers {
    lambda_pi: f64,
    half_alpha: f64,
    u_max: f64,
    heights: HeightLaw,
    /// Integer m ≤ 8: Gamma(m) as −ln Π U (exact, cheaper than Marsaglia–Tsang).
    int_m: Option<u32>,
    gamma: Gamma<f64>,
    scale: f64,
    alpha4: bool,
    /// The interferer heights (min, span) (m) and m = 2 (else 1) when the counter-based f32
    /// kernel applies (uniform or fixed heights, m ∈ {1, 2}); `None`: the f64 route.
    kernel: Option<(f64, f64, bool)>,
    /// α/2 split for the f32 kernel's exponent (depends on α only: computed once per run).
    half_alpha_split: fastmath::HalfAlphaSplit,
    /// The instruction set the batched ln/exp run on (detected once).
    arch: pulp::Arch,
}

impl Samplers {
    pub(crate) fn new(net: &Network) -> crate::Result<Self> {
        let f = net.fading();
        let u_max = check_mean_count(net)?;
        let gamma = Gamma::new(f.m, 1.0).map_err(|_| crate::Error::InvalidParameter {
            name: "Nakagami m",
            value: f.m,
            valid: "finite and > 0",
        })?;
        let int_m = (f.m.fract() == 0.0 && f.m <= 8.0).then_some(f.m as u32);
        Ok(Self {
            lambda_pi: net.lambda_pi(),
            half_alpha: net.alpha() / 2.0,
            u_max,
            heights: net.heights().clone(),
            int_m,
            gamma,
            scale: f.omega / f.m,
            alpha4: net.alpha() == 4.0,
            kernel: match (net.heights(), int_m) {
                (&HeightLaw::Uniform { min, max }, Some(m @ (1 | 2))) => {
                    Some((min, max - min, m == 2))
                }
                (&HeightLaw::Fixed(h), Some(m @ (1 | 2))) => Some((h, 0.0, m == 2)),
                _ => None,
            },
            half_alpha_split: fastmath::HalfAlphaSplit::new(net.alpha()),
            arch: pulp::Arch::new(),
        })
    }

    /// One power gain Gamma(m, Ω/m) (scalar route, for the k serving links).
    #[inline]
    fn power_gain<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        let r = self.raw_gain(rng);
        let g = if self.int_m.is_some() { -r.ln() } else { r };
        g * self.scale
    }

    #[inline]
    fn path_gain(&self, u: f64, h: f64) -> f64 {
        let d2 = u / self.lambda_pi + h * h;
        if self.alpha4 {
            1.0 / (d2 * d2)
        } else {
            (-self.half_alpha * d2.ln()).exp()
        }
    }

    #[inline]
    fn height<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        match &self.heights {
            HeightLaw::Uniform { min, max } => min + (max - min) * rng.random::<f64>(),
            other => other.sample(rng),
        }
    }

    /// Γ(m, 1) before its final transform: for integer m the product Π U of m uniforms on
    /// (0, 1] (the gain is −ln of it, taken later in a batch), otherwise the Gamma sample.
    #[inline]
    fn raw_gain<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        match self.int_m {
            Some(m) => {
                let mut prod = 1.0;
                for _ in 0..m {
                    // (0, 1]: avoids ln 0.
                    prod *= 1.0 - rng.random::<f64>();
                }
                prod
            }
            None => self.gamma.sample(rng),
        }
    }

    /// Turns a buffer of [`Self::raw_gain`]s into power gains Gamma(m, Ω/m), in place.
    fn finish_gains(&self, g: &mut [f64]) {
        if self.int_m.is_some() {
            fastmath::ln_in_place(self.arch, g);
            let c = -self.scale;
            for x in g.iter_mut() {
                *x *= c;
            }
        } else {
            for x in g.iter_mut() {
                *x *= self.scale;
            }
        }
    }

    /// Turns a buffer of squared 3D distances d² (m²) into path gains d^{−α}, in place.
    fn finish_path_gains(&self, d2: &mut [f64]) {
        if self.alpha4 {
            for x in d2.iter_mut() {
                *x = 1.0 / (*x * *x);
            }
        } else {
            fastmath::ln_in_place(self.arch, d2);
            fastmath::exp_scaled_in_place(self.arch, d2, -self.half_alpha);
        }
    }

    /// The full drop, by the ordered construction u_n = Σ E_i (an exact PPP on the disk).
    ///
    /// The exponential spacings come from the ziggurat (no logarithm); path gains and fading
    /// gains are finished over whole buffers by the vectorised [`crate::fastmath`].
    pub(crate) fn full_drop<R: Rng + ?Sized>(&self, rng: &mut R, drop: &mut Realisation) {
        drop.clear();
        let Realisation { uavs, buffers, .. } = drop;
        let [d2, amp, int] = buffers;
        d2.clear();
        amp.clear();
        int.clear();
        let inv_lambda_pi = 1.0 / self.lambda_pi;
        ordered_points(rng, self.u_max, usize::MAX, |rng, u| {
            let h = self.height(rng);
            let phi = std::f64::consts::TAU * rng.random::<f64>();
            d2.push(u * inv_lambda_pi + h * h);
            amp.push(self.raw_gain(rng));
            int.push(self.raw_gain(rng));
            uavs.push(Uav {
                u,
                h,
                phi,
                link: Link::default(),
            });
        });
        self.finish_path_gains(d2);
        self.finish_gains(amp);
        self.finish_gains(int);
        for (((x, p), a), g) in uavs.iter_mut().zip(&*d2).zip(&*amp).zip(&*int) {
            x.link = Link {
                state: 0,
                path_gain: *p,
                amplitude: a.sqrt(),
                interference_gain: *g,
                shadowing: 1.0,
            };
        }
    }

    /// Fast path for the proposed scheme alone: k ordered distances, then a PPP on the annulus beyond.
    /// Returns `None` when the disk holds fewer than k UAVs.
    ///
    /// The serving UAVs and the interferer count come from `rng` (the chunk's ChaCha8 stream);
    /// the interferers themselves, when [`fastmath::interference_sum`] applies (uniform or fixed
    /// heights, m ∈ {1, 2}), from the counter-based Philox words of counters
    /// (j, `stream`) — `stream` = (drop within the chunk, chunk) — in the f32 kernel (precision
    /// analysis in `fastmath::kernel`); otherwise the f64 buffers of [`Self::annulus_f64`].
    pub(crate) fn proposed_fast<R: Rng + ?Sized>(
        &self,
        rng: &mut R,
        k: usize,
        key: &fastmath::PhiloxKey,
        stream: [u32; 3],
        buf: &mut FastBuffers,
    ) -> Option<DropSample> {
        let sv = self.proposed_serving(rng, k)?;
        Some(match self.kernel {
            Some(kernel) => self.proposed_kernel_sample(FastKernel(kernel), &sv, key, stream),
            None => DropSample {
                signal: sv.t * sv.t,
                interference: self.annulus_f64(rng, sv.u, sv.rest, sv.n as usize, buf),
            },
        })
    }

    /// The f32 kernel of the fast path, when it applies (uniform or fixed heights, m ∈ {1, 2}):
    /// a drop is then [`Self::proposed_serving`] (the chunk's ChaCha8 stream, in drop order)
    /// followed by [`Self::proposed_kernel_sample`] (counter-based: in any order).
    pub(crate) fn fast_kernel(&self) -> Option<FastKernel> {
        self.kernel.map(FastKernel)
    }

    /// The part of a fast-path drop drawn from `rng` (the chunk's ChaCha8 stream): the k
    /// serving UAVs and the interferer count. `None` when the disk holds fewer than k UAVs.
    pub(crate) fn proposed_serving<R: Rng + ?Sized>(
        &self,
        rng: &mut R,
        k: usize,
    ) -> Option<Serving> {
        let mut t = 0.0;
        let (made, u) = ordered_points(rng, self.u_max, k, |rng, u| {
            let h = self.height(rng);
            t += self.path_gain(u, h).sqrt() * self.power_gain(rng).sqrt();
        });
        if made < k {
            return None;
        }
        let rest = self.u_max - u;
        let n: f64 = Poisson::new(rest).map_or(0.0, |p| p.sample(rng));
        Some(Serving { t, u, rest, n })
    }

    /// The drop's sample from its serving part `sv` and the f32 kernel over its interferers,
    /// the Philox words of counters (j, `stream`): a function of (`sv`, `stream`) alone.
    pub(crate) fn proposed_kernel_sample(
        &self,
        FastKernel((h_min, h_span, m2)): FastKernel,
        sv: &Serving,
        key: &fastmath::PhiloxKey,
        stream: [u32; 3],
    ) -> DropSample {
        let (law, d0sq) = fastmath::AnnulusLaw::with_split(
            sv.u,
            sv.rest,
            self.lambda_pi,
            h_min,
            h_span,
            self.half_alpha_split,
            m2,
        );
        // n ≤ λπR² + 10⁴σ ≪ 2³¹ for λπR² ≤ MAX_MEAN_UAVS (the min is never reached).
        let n = sv.n.min(f64::from(u32::MAX / 2)) as u32;
        let sum = fastmath::interference_sum(self.arch, &law, key, stream, n);
        DropSample {
            signal: sv.t * sv.t,
            interference: sum * (-self.half_alpha * d0sq.ln()).exp() * self.scale,
        }
    }

    /// I of `n` interferers on the annulus u ∈ (u_k, u_k + rest] from `rng`, in f64 (any height
    /// law and m): the RNG loop fills two buffers, [`crate::fastmath`] finishes them.
    fn annulus_f64<R: Rng + ?Sized>(
        &self,
        rng: &mut R,
        u: f64,
        rest: f64,
        n: usize,
        buf: &mut FastBuffers,
    ) -> f64 {
        let FastBuffers { d2, gain } = buf;
        let inv_lambda_pi = 1.0 / self.lambda_pi;
        // Every entry is overwritten below: resizing is all the buffers need.
        d2.resize(n, 0.0);
        gain.resize(n, 0.0);
        for (d2, g) in d2.iter_mut().zip(gain.iter_mut()) {
            let (v, h) = match self.heights {
                // Position and height from one 64-bit draw, 32 bits each: a grid of 2⁻³² of
                // the annulus and of the height band (< 1e−6 m at R = 3 km).
                HeightLaw::Uniform { min, max } => {
                    let w = rng.next_u64();
                    (
                        u + rest * unit_from_u32((w >> 32) as u32),
                        min + (max - min) * unit_from_u32(w as u32),
                    )
                }
                _ => (u + rest * rng.random::<f64>(), self.height(rng)),
            };
            *d2 = v * inv_lambda_pi + h * h;
            *g = self.raw_gain(rng);
        }
        self.finish_path_gains(d2);
        self.finish_gains(gain);
        // Folded from +0: an empty `sum()` of f64 is −0.0, whose SIR would be −∞.
        d2.iter()
            .zip(gain.iter())
            .fold(0.0, |acc, (p, g)| acc + p * g)
    }
}

/// The heights (min, span) (m) and m = 2 (else 1) of the fast path's f32 kernel
/// ([`Samplers::fast_kernel`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct FastKernel((f64, f64, bool));

/// The serving part of one fast-path drop ([`Samplers::proposed_serving`]).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Serving {
    /// Σ √(path gain · power gain) over the k serving UAVs (√W: S = t²).
    t: f64,
    /// u_k = λπ r_k² of the k-th serving UAV (dimensionless).
    u: f64,
    /// λπR² − u_k: the annulus' mean UAV count (dimensionless).
    rest: f64,
    /// The interferer count, Poisson(rest) (an integer, as f64).
    n: f64,
}

/// A uniform on (0, 1) from 32 random bits: the midpoints (j + ½)·2⁻³², never 0 or 1.
#[inline]
fn unit_from_u32(x: u32) -> f64 {
    (f64::from(x) + 0.5) * (1.0 / 4_294_967_296.0)
}

/// Reusable buffers of the fast path (d² then path gains; Gamma gains).
#[derive(Debug, Default)]
pub(crate) struct FastBuffers {
    d2: Vec<f64>,
    gain: Vec<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::ChaCha8Rng;

    #[test]
    fn samplers_refuse_the_infinite_plane_by_the_region_radius() {
        let plane = Network::builder()
            .region(stochgeo::Region::Plane)
            .build()
            .unwrap();
        match Samplers::new(&plane) {
            Err(crate::Error::InvalidParameter { name, value, .. }) => {
                assert_eq!((name, value), ("region radius (m)", f64::INFINITY));
            }
            other => panic!("{other:?}"),
        }
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let sim = crate::simulate_drop(&plane, &[crate::Scheme::WithoutComp], &mut rng);
        assert!(sim.is_err());
    }
}
