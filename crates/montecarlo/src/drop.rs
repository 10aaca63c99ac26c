//! One drop: the network realisation and the SIR of each scheme on it.

use geometry::{Containing, Point2, Triangulation2, simplex};
use rand::{Rng, RngExt};
use rand_distr::{Distribution, Exp1, Gamma, Poisson};
use stochgeo::{HeightLaw, Network};

use crate::fastmath;
use crate::scheme::{Scheme, Target};

/// Largest mean UAV count per drop λπR² the engine accepts (dimensionless). A drop holds
/// ≈ λπR² UAVs, 40 bytes each in the full drop: 10⁶ is ≈ 40 MB per worker and ≈ 10 ms a drop,
/// 2 200× the paper's 452 — beyond that a run would exhaust memory or time long before it
/// converged.
pub const MAX_MEAN_UAVS: f64 = 1e6;

/// Largest CoMP set size of a scheme (a bound on per-drop work; the paper uses ≤ 4).
pub const MAX_COMP_SIZE: usize = 1024;

/// One UAV of a drop, in the unit-rate coordinates of the analysis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Uav {
    /// u = λπr² (dimensionless), increasing along the drop.
    pub u: f64,
    /// Height (m).
    pub h: f64,
    /// Azimuth (rad).
    pub phi: f64,
    /// d^{−α} (m^{−α}).
    pub path_gain: f64,
    /// Serving amplitude ‖h‖ (Nakagami-m).
    pub amplitude: f64,
    /// Interference power gain |g|² ~ Gamma(m, Ω/m).
    pub interference_gain: f64,
}

/// A full drop (one realisation of the marked PPP): every UAV in the disk, sorted by
/// horizontal distance.
#[derive(Clone, Debug, Default)]
pub(crate) struct Realisation {
    /// The UAVs, nearest (horizontally) first.
    pub(crate) uavs: Vec<Uav>,
    /// Structure-of-arrays work space (d², serving and interference gains) for the batched
    /// transcendental functions.
    buffers: [Vec<f64>; 3],
}

/// Signal power S, interference I and SIR of one scheme on one drop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DropSample {
    /// S = (Σ_{Φ0} d^{−α/2}‖h‖)².
    pub signal: f64,
    /// I = Σ_{∉Φ0} d^{−α}|g|².
    pub interference: f64,
}

impl DropSample {
    /// S / I (dimensionless); +∞ exactly when there is no interferer (I = 0), so such a drop
    /// is covered at every finite threshold.
    pub fn sir(&self) -> f64 {
        if self.interference == 0.0 {
            f64::INFINITY
        } else {
            self.signal / self.interference
        }
    }
}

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
        let u_max = net.mean_count();
        // Reachable: `Region::Plane` is a valid network (the analysis' infinite plane), and its
        // λπR² is +∞ (tested below). NaN cannot occur: the builder keeps λ in [1e-12, 1e-2] /m²
        // and a disk's R in [1, 1e6] m, so on a disk λπR² is finite and positive.
        if !u_max.is_finite() {
            return Err(crate::Error::InvalidParameter {
                name: "region radius (m)",
                value: f64::INFINITY,
                valid: "finite: simulate on a disk",
            });
        }
        if u_max > MAX_MEAN_UAVS {
            return Err(crate::Error::InvalidParameter {
                name: "mean UAV count per drop λπR²",
                value: u_max,
                valid: "<= 1e6 (MAX_MEAN_UAVS): lower the density or the radius",
            });
        }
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
        drop.uavs.clear();
        let [d2, amp, int] = &mut drop.buffers;
        d2.clear();
        amp.clear();
        int.clear();
        let inv_lambda_pi = 1.0 / self.lambda_pi;
        let mut u = 0.0;
        loop {
            u += rng.sample::<f64, _>(Exp1);
            if u > self.u_max {
                break;
            }
            let h = self.height(rng);
            let phi = std::f64::consts::TAU * rng.random::<f64>();
            d2.push(u * inv_lambda_pi + h * h);
            amp.push(self.raw_gain(rng));
            int.push(self.raw_gain(rng));
            drop.uavs.push(Uav {
                u,
                h,
                phi,
                path_gain: 0.0,
                amplitude: 0.0,
                interference_gain: 0.0,
            });
        }
        self.finish_path_gains(d2);
        self.finish_gains(amp);
        self.finish_gains(int);
        for (((x, p), a), g) in drop.uavs.iter_mut().zip(&*d2).zip(&*amp).zip(&*int) {
            x.path_gain = *p;
            x.amplitude = a.sqrt();
            x.interference_gain = *g;
        }
    }

    /// Fast path for `Proposed { k }`: k ordered distances, then a PPP on the annulus beyond.
    /// Returns `None` when the disk holds fewer than k UAVs.
    ///
    /// The serving UAVs and the interferer count come from `rng` (the chunk's ChaCha8 stream);
    /// the interferers themselves, when [`fastmath::interference_sum`] applies (uniform or fixed
    /// heights, m ∈ {1, 2}), from the counter-based Philox words of counters
    /// (j, `stream`) — `stream` = (drop within the chunk, chunk) — in the f32 kernel (precision
    /// analysis in docs/performance.md); otherwise the f64 buffers of [`Self::annulus_f64`].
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
        let mut u = 0.0;
        let mut t = 0.0;
        for _ in 0..k {
            u += rng.sample::<f64, _>(Exp1);
            if u > self.u_max {
                return None;
            }
            let h = self.height(rng);
            t += self.path_gain(u, h).sqrt() * self.power_gain(rng).sqrt();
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

impl Samplers {
    /// Whether the all-scheme kernel drop ([`Self::all_schemes_kernel`]) serves `schemes`: the
    /// f32 kernel applies (uniform or fixed heights, m ∈ {1, 2}) and no scheme needs the
    /// UAVs' azimuths (the Delaunay triangle keeps the full ordered drop).
    pub(crate) fn all_schemes_kernel_applies(&self, targets: &[Target]) -> bool {
        self.kernel.is_some()
            && !targets
                .iter()
                .any(|t| matches!(t.scheme, Scheme::DelaunayTriangle))
    }

    /// Every scheme of `schemes` (none the Delaunay triangle; the kernel must apply: see
    /// [`Self::all_schemes_kernel_applies`]) on one drop, common random numbers.
    ///
    /// The drop is built as in [`Self::proposed_fast`]: the K nearest UAVs (K the largest
    /// proposed set, ≥ 1) by the ordered construction in f64 from `rng` (distance, height,
    /// serving and interference gains), then the UAVs beyond u_K as a PPP on the annulus — a
    /// Poisson count from `rng`, then per UAV the Philox words of counters built from `stream`
    /// and the f32 kernel [`fastmath::annulus_fill`] (q, interference term, received power). The
    /// ranked schemes select over both parts in f64 (the annulus in units of d₀^{−α}·Ω/m).
    pub(crate) fn all_schemes_kernel<'a>(
        &self,
        rng: &mut (impl Rng + ?Sized),
        targets: &[Target],
        key: &fastmath::PhiloxKey,
        stream: [u32; 3],
        w: &'a mut KernelWork,
    ) -> &'a [Option<DropSample>] {
        let (h_min, h_span, m2) = self
            .kernel
            .expect("all_schemes_kernel is only called where the kernel applies");
        let k_near = targets
            .iter()
            .map(|t| match t.scheme {
                Scheme::Proposed => t.k,
                _ => 1,
            })
            .max()
            .unwrap_or(1)
            .max(1);
        w.near.clear();
        let mut u = 0.0;
        for _ in 0..k_near {
            u += rng.sample::<f64, _>(Exp1);
            if u > self.u_max {
                break;
            }
            let h = self.height(rng);
            let path = self.path_gain(u, h);
            let amp2 = self.power_gain(rng);
            let g = self.power_gain(rng);
            w.near.push(NearUav {
                d2: u / self.lambda_pi + h * h,
                power: path * amp2,
                term: path * g,
            });
        }
        // The annulus beyond u_K exists only when the ordered construction reached K UAVs
        // (otherwise u_{K'+1} > u_max already: the drop is the K' < K UAVs found).
        let (n_ann, ann_total, c, d0sq) = if w.near.len() == k_near {
            let rest = self.u_max - u;
            let n: f64 = Poisson::new(rest).map_or(0.0, |p| p.sample(rng));
            let (law, d0sq) = fastmath::AnnulusLaw::with_split(
                u,
                rest,
                self.lambda_pi,
                h_min,
                h_span,
                self.half_alpha_split,
                m2,
            );
            // n ≤ λπR² + 10⁴σ ≪ 2³⁰ for λπR² ≤ MAX_MEAN_UAVS (the min is never reached).
            let n = n.min(f64::from(1u32 << 30)) as u32;
            let total = fastmath::annulus_fill(self.arch, &law, key, stream, n, &mut w.ann);
            let c = (-self.half_alpha * d0sq.ln()).exp() * self.scale;
            (n as usize, total, c, d0sq)
        } else {
            (0, 0.0, 0.0, 0.0)
        };
        w.n_ann = n_ann;
        w.ann_scale = (c, d0sq);
        let n_all = w.near.len() + n_ann;
        let near_total = w.near.iter().fold(0.0, |acc, x| acc + x.term);
        let total = near_total + c * ann_total;
        let need =
            |f: fn(&Scheme) -> Option<usize>| targets.iter().map(|t| &t.scheme).filter_map(f).max();
        // Conventional: the largest received powers (ties: the lower index first).
        if let Some(n) = need(|s| match s {
            Scheme::Conventional { n } => Some(*n),
            _ => None,
        }) {
            let near = w.near.iter().map(|x| x.power);
            select(&mut w.power, n, near, &w.ann.power[..n_ann], c, true);
        }
        // Nearest3d: the smallest d² (m²).
        if let Some(n) = need(|s| match s {
            Scheme::Nearest3d { n } => Some(*n),
            _ => None,
        }) {
            let near = w.near.iter().map(|x| x.d2);
            select(&mut w.distance, n, near, &w.ann.q[..n_ann], d0sq, false);
        }
        w.samples.clear();
        for &t in targets {
            let n = t.size();
            let sample = if n > n_all {
                None
            } else {
                match t.scheme {
                    Scheme::Proposed => {
                        let k = t.k;
                        Some(proposed_sample(&w.near[..k], &w.near[k..], c * ann_total))
                    }
                    Scheme::WithoutComp => {
                        Some(proposed_sample(&w.near[..1], &w.near[1..], c * ann_total))
                    }
                    Scheme::Conventional { n } => Some(ranked_sample(w, &w.power[..n], total, c)),
                    Scheme::Nearest3d { n } => Some(ranked_sample(w, &w.distance[..n], total, c)),
                    Scheme::DelaunayTriangle => None,
                }
            };
            w.samples.push(sample);
        }
        &w.samples
    }
}

/// One of the K nearest UAVs of a kernel drop (f64, absolute units).
#[derive(Clone, Copy, Debug)]
pub(crate) struct NearUav {
    /// d² (m²).
    d2: f64,
    /// Received power d^{−α}‖h‖² (W per unit transmit power).
    power: f64,
    /// Interference term d^{−α}|g|² (W per unit transmit power).
    term: f64,
}

/// Reusable buffers of [`Samplers::all_schemes_kernel`].
#[derive(Debug, Default)]
pub(crate) struct KernelWork {
    near: Vec<NearUav>,
    ann: fastmath::AnnulusBuffers,
    /// UAVs in the annulus this drop (the buffers are padded beyond).
    n_ann: usize,
    /// The annulus' units this drop: d₀^{−α}·Ω/m (powers and terms) and d₀² (m², q).
    ann_scale: (f64, f64),
    /// The selections: (key in absolute units, index: near i as i, annulus j as K + j).
    power: Vec<(f64, usize)>,
    distance: Vec<(f64, usize)>,
    samples: Vec<Option<DropSample>>,
}

/// The proposed set's sample: signal from `set`, interference from `rest` and the annulus (W).
fn proposed_sample(set: &[NearUav], rest: &[NearUav], annulus: f64) -> DropSample {
    let t = set.iter().fold(0.0, |acc, x| acc + x.power.sqrt());
    DropSample {
        signal: t * t,
        interference: rest.iter().fold(0.0, |acc, x| acc + x.term) + annulus,
    }
}

/// The `n` best keys over the near UAVs (absolute units) and the annulus (`ann[j]·scale`), into
/// `out` as (key, index) in order, best first; ties by the lower index. `largest`: the
/// largest keys are best (else the smallest). A block of 16 annulus keys is skipped when its
/// best cannot enter (the same decision as testing each key).
fn select(
    out: &mut Vec<(f64, usize)>,
    n: usize,
    near: impl Iterator<Item = f64>,
    ann: &[f32],
    scale: f64,
    largest: bool,
) {
    out.clear();
    // Strictly better: a later index with an equal key never displaces an earlier one.
    let better = |a: f64, b: f64| if largest { a > b } else { a < b };
    let offer = |out: &mut Vec<(f64, usize)>, key: f64, idx: usize| {
        if out.len() == n {
            if !better(key, out[n - 1].0) {
                return;
            }
            out.pop();
        }
        let at = out.partition_point(|&(k, _)| !better(key, k));
        out.insert(at, (key, idx));
    };
    let mut k_near = 0;
    for (i, key) in near.enumerate() {
        offer(out, key, i);
        k_near = i + 1;
    }
    for (b, block) in ann.chunks(fastmath::LANES).enumerate() {
        if out.len() == n {
            let best = if largest {
                block.iter().fold(0.0f32, |m, &x| m.max(x))
            } else {
                block.iter().fold(f32::INFINITY, |m, &x| m.min(x))
            };
            if !better(f64::from(best) * scale, out[n - 1].0) {
                continue;
            }
        }
        for (i, &x) in block.iter().enumerate() {
            offer(out, f64::from(x) * scale, k_near + b * fastmath::LANES + i);
        }
    }
}

/// A ranked scheme's sample: signal from the selected set, interference Σ_all − Σ_set, recomputed
/// directly over the complement when the subtraction cancels (see [`CANCELLATION_SHARE`]).
fn ranked_sample(w: &KernelWork, set: &[(f64, usize)], total: f64, c: f64) -> DropSample {
    let n_near = w.near.len();
    let term = |i: usize| {
        if i < n_near {
            w.near[i].term
        } else {
            c * f64::from(w.ann.term[i - n_near])
        }
    };
    let power = |i: usize| {
        if i < n_near {
            w.near[i].power
        } else {
            c * f64::from(w.ann.power[i - n_near])
        }
    };
    let mut t = 0.0;
    let mut own = 0.0;
    for &(_, i) in set {
        t += power(i).sqrt();
        own += term(i);
    }
    let n_all = n_near + w.n_ann;
    let interference = if set.len() >= n_all {
        0.0
    } else if total - own > total * CANCELLATION_SHARE {
        total - own
    } else {
        let mut chosen: Vec<usize> = set.iter().map(|&(_, i)| i).collect();
        chosen.sort_unstable();
        let mut next = chosen.iter().copied().peekable();
        let mut sum = 0.0;
        for i in 0..n_all {
            if next.peek() == Some(&i) {
                next.next();
            } else {
                sum += term(i);
            }
        }
        sum
    };
    DropSample {
        signal: t * t,
        interference,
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

/// The `n` smallest keys' indices in increasing (key, index) order. The n′ ≤ n smallest are
/// then its first n′ entries, so every scheme ranking by the same key shares one selection.
fn ranked_smallest(keys: &[f64], n: usize, out: &mut Vec<usize>) {
    out.clear();
    out.extend(0..keys.len());
    let by_key = |a: &usize, b: &usize| keys[*a].total_cmp(&keys[*b]).then(a.cmp(b));
    if n < out.len() {
        out.select_nth_unstable_by(n - 1, by_key);
        out.truncate(n);
    }
    out.sort_unstable_by(by_key);
}

/// Per-drop rankings shared by the schemes (empty when no scheme needs them).
#[derive(Debug, Default)]
pub(crate) struct Rankings {
    /// By instantaneous received power d^{−α}‖h‖², largest first (`Conventional`).
    power: Vec<usize>,
    /// By 3D distance, nearest first (`Nearest3d`).
    distance: Vec<usize>,
    /// Work space for the keys being ranked.
    keys: Vec<f64>,
}

impl Rankings {
    /// Ranks the drop's UAVs as far as the schemes need: one O(n) selection per key for all
    /// of `Conventional { 1..=n }` (and of `Nearest3d`), instead of one per scheme.
    fn prepare(&mut self, drop: &Realisation, targets: &[Target], lambda_pi: f64) {
        let need =
            |f: fn(&Scheme) -> Option<usize>| targets.iter().map(|t| &t.scheme).filter_map(f).max();
        let keys = &mut self.keys;
        self.power.clear();
        self.distance.clear();
        if let Some(n) = need(|s| match s {
            Scheme::Conventional { n } => Some(*n),
            _ => None,
        }) {
            keys.clear();
            keys.extend(
                drop.uavs
                    .iter()
                    .map(|x| -(x.path_gain * x.amplitude * x.amplitude)),
            );
            ranked_smallest(keys, n, &mut self.power);
        }
        if let Some(n) = need(|s| match s {
            Scheme::Nearest3d { n } => Some(*n),
            _ => None,
        }) {
            keys.clear();
            keys.extend(drop.uavs.iter().map(|x| x.u / lambda_pi + x.h * x.h));
            ranked_smallest(keys, n, &mut self.distance);
        }
    }
}

/// Evaluates `scheme` on a full drop. `None` if the drop holds too few UAVs for it (or, for the
/// Delaunay scheme, if the user is outside the hull). `rankings` must have been prepared for a
/// scheme list containing `scheme`.
fn evaluate(
    drop: &Realisation,
    target: Target,
    lambda_pi: f64,
    total_interference: f64,
    rankings: &Rankings,
    scratch: &mut Vec<usize>,
    sorted: &mut Vec<usize>,
) -> Option<DropSample> {
    let n = target.size();
    if drop.uavs.len() < n || n == 0 {
        return None;
    }
    let set: &[usize] = match target.scheme {
        Scheme::Proposed => {
            scratch.clear();
            scratch.extend(0..n);
            scratch
        }
        Scheme::WithoutComp => {
            scratch.clear();
            scratch.push(0);
            scratch
        }
        Scheme::Conventional { n } => &rankings.power[..n],
        Scheme::Nearest3d { n } => &rankings.distance[..n],
        Scheme::DelaunayTriangle => {
            delaunay_set(drop, lambda_pi, scratch)?;
            scratch
        }
    };
    let mut t = 0.0;
    let mut own = 0.0;
    for &i in set {
        let x = &drop.uavs[i];
        t += x.path_gain.sqrt() * x.amplitude;
        own += x.path_gain * x.interference_gain;
    }
    Some(DropSample {
        signal: t * t,
        interference: interference_beyond(drop, set, total_interference, own, sorted),
    })
}

/// Cancellation bound of I = Σ_all − Σ_{Φ0}: below this share of the total the difference is
/// recomputed as a direct sum (2⁻²⁰: the subtraction's relative error is then < 2⁻³²).
const CANCELLATION_SHARE: f64 = 1.0 / 1_048_576.0;

/// I = Σ_{∉Φ0} d^{−α}|g|² (W). Exactly +0 when Φ0 holds every UAV (SIR = +∞); otherwise
/// Σ_all − Σ_{Φ0} (the serving UAVs' interference gains are never used, so this is the sum over
/// the complement to rounding), recomputed directly over the complement when the subtraction
/// cancels (so that I > 0 whenever an interferer exists).
fn interference_beyond(
    drop: &Realisation,
    set: &[usize],
    total: f64,
    own: f64,
    sorted: &mut Vec<usize>,
) -> f64 {
    if set.len() >= drop.uavs.len() {
        return 0.0;
    }
    let diff = total - own;
    if diff > total * CANCELLATION_SHARE {
        return diff;
    }
    sorted.clear();
    sorted.extend_from_slice(set);
    sorted.sort_unstable();
    let mut next = sorted.iter().copied().peekable();
    let mut sum = 0.0;
    for (i, x) in drop.uavs.iter().enumerate() {
        if next.peek() == Some(&i) {
            next.next();
        } else {
            sum += x.path_gain * x.interference_gain;
        }
    }
    sum
}

/// The Delaunay triangle containing the origin, from the points inside a growing radius,
/// accepted only when its circumcircle lies inside that radius (so the points outside cannot
/// violate its empty-circle property: it is a triangle of the full triangulation).
fn delaunay_set(drop: &Realisation, lambda_pi: f64, out: &mut Vec<usize>) -> Option<()> {
    let mut m = 32.min(drop.uavs.len());
    loop {
        let pts: Vec<Point2> = drop.uavs[..m]
            .iter()
            .map(|x| {
                let r = (x.u / lambda_pi).sqrt();
                Point2::new(r * x.phi.cos(), r * x.phi.sin())
            })
            .collect();
        let radius = (drop.uavs[m - 1].u / lambda_pi).sqrt();
        if let Ok(t) = Triangulation2::new(&pts)
            && let Containing::Triangle(ti) = t.containing(Point2::origin())
        {
            let [a, b, c] = t.triangles()[ti];
            if let Some(cc) = simplex::triangle_circumcenter(&pts[a], &pts[b], &pts[c]) {
                let rc = (cc - pts[a]).norm();
                if cc.coords.norm() + rc < radius || m == drop.uavs.len() {
                    out.clear();
                    out.extend([a, b, c]);
                    return Some(());
                }
            }
        }
        if m == drop.uavs.len() {
            return None;
        }
        m = (2 * m).min(drop.uavs.len());
    }
}

/// Simulates one drop of `net` and evaluates every scheme on it (common random numbers; the
/// proposed scheme at the network's k). Entries are `None` for a scheme the drop cannot serve
/// (too few UAVs).
///
/// # Errors
/// A network on the infinite plane.
pub fn simulate_drop<R: Rng + ?Sized>(
    net: &Network,
    schemes: &[Scheme],
    rng: &mut R,
) -> crate::Result<Vec<Option<DropSample>>> {
    // channel (Issue 12): a non-default channel is sampled by channel_drop.rs.
    if !net.channel().is_paper() {
        return crate::channel_drop::simulate_drop(net, schemes, rng);
    }
    let s = Samplers::new(net)?;
    let mut d = Realisation::default();
    s.full_drop(rng, &mut d);
    let targets = Target::all_of(schemes, net.k());
    Ok(evaluate_all(&s, &d, &targets, &mut Scratch::default()).to_vec())
}

/// Reusable buffers of the per-drop evaluation, so the Monte Carlo loop does not allocate.
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    idx: Vec<usize>,
    sorted: Vec<usize>,
    rankings: Rankings,
    samples: Vec<Option<DropSample>>,
}

pub(crate) fn evaluate_all<'a>(
    s: &Samplers,
    d: &Realisation,
    targets: &[Target],
    scratch: &'a mut Scratch,
) -> &'a [Option<DropSample>] {
    let total = d
        .uavs
        .iter()
        .fold(0.0, |acc, x| acc + x.path_gain * x.interference_gain);
    scratch.rankings.prepare(d, targets, s.lambda_pi);
    scratch.samples.clear();
    for &t in targets {
        let x = evaluate(
            d,
            t,
            s.lambda_pi,
            total,
            &scratch.rankings,
            &mut scratch.idx,
            &mut scratch.sorted,
        );
        scratch.samples.push(x);
    }
    &scratch.samples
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
        assert!(simulate_drop(&plane, &[Scheme::WithoutComp], &mut rng).is_err());
    }

    /// Independent check of the kernel drop's selections: every scheme against a full sort of
    /// all its UAVs (near and annulus, in absolute units) by the scheme's key and direct sums
    /// over the chosen set and its complement (a dense and a sparse network: short drops).
    #[test]
    fn kernel_drop_selections_match_a_full_sort_per_scheme() {
        for net in [
            Network::builder().build().unwrap(),
            Network::builder().density_per_km2(0.5).build().unwrap(),
        ] {
            let s = Samplers::new(&net).unwrap();
            let schemes: Vec<Scheme> = (1..=4)
                .map(|n| Scheme::Conventional { n })
                .chain((1..=4).map(|n| Scheme::Nearest3d { n }))
                .chain([Scheme::Proposed, Scheme::WithoutComp])
                .collect();
            let targets = Target::all_of(&schemes, 3);
            let key = fastmath::PhiloxKey::from_seed(5);
            let mut rng = ChaCha8Rng::seed_from_u64(4);
            let mut w = KernelWork::default();
            for d in 0..200u32 {
                let got = s
                    .all_schemes_kernel(&mut rng, &targets, &key, [d, 0, 0], &mut w)
                    .to_vec();
                let (c, d0sq) = w.ann_scale;
                // (power, term, d²) of every UAV, near first.
                let mut all: Vec<(f64, f64, f64)> =
                    w.near.iter().map(|x| (x.power, x.term, x.d2)).collect();
                all.extend((0..w.n_ann).map(|j| {
                    (
                        c * f64::from(w.ann.power[j]),
                        c * f64::from(w.ann.term[j]),
                        d0sq * f64::from(w.ann.q[j]),
                    )
                }));
                for (t, g) in targets.iter().zip(&got) {
                    let sc = &t.scheme;
                    let n = t.size();
                    let mut order: Vec<usize> = (0..all.len()).collect();
                    match sc {
                        Scheme::Conventional { .. } => {
                            order.sort_by(|&a, &b| all[b].0.total_cmp(&all[a].0));
                        }
                        Scheme::Nearest3d { .. } => {
                            order.sort_by(|&a, &b| all[a].2.total_cmp(&all[b].2));
                        }
                        // The near UAVs are in order of horizontal distance.
                        _ => {}
                    }
                    if n > all.len() {
                        assert_eq!(*g, None, "{sc:?}");
                        continue;
                    }
                    let t: f64 = order[..n].iter().map(|&i| all[i].0.sqrt()).sum();
                    let i: f64 = order[n..].iter().map(|&i| all[i].1).sum();
                    let g = g.unwrap();
                    assert!(((g.signal - t * t) / (t * t)).abs() < 1e-12, "{sc:?}");
                    if i == 0.0 {
                        assert_eq!(g.interference, 0.0, "{sc:?}");
                    } else {
                        assert!(((g.interference - i) / i).abs() < 1e-9, "{sc:?}");
                    }
                }
            }
        }
    }

    /// Independent check of the shared rankings: every ranked scheme against a full sort of the
    /// drop by its key and a direct sum over the chosen set and its complement.
    #[test]
    fn shared_rankings_match_a_full_sort_per_scheme() {
        let net = Network::builder().build().unwrap();
        let s = Samplers::new(&net).unwrap();
        let schemes: Vec<Scheme> = (1..=4)
            .map(|n| Scheme::Conventional { n })
            .chain((1..=4).map(|n| Scheme::Nearest3d { n }))
            .collect();
        let targets = Target::all_of(&schemes, net.k());
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut drop = Realisation::default();
        let mut scratch = Scratch::default();
        for _ in 0..50 {
            s.full_drop(&mut rng, &mut drop);
            let got = evaluate_all(&s, &drop, &targets, &mut scratch).to_vec();
            for (target, g) in targets.iter().zip(&got) {
                let sc = &target.scheme;
                let n = target.size();
                let key = |x: &Uav| match sc {
                    Scheme::Conventional { .. } => -(x.path_gain * x.amplitude * x.amplitude),
                    _ => x.u / s.lambda_pi + x.h * x.h,
                };
                let mut order: Vec<usize> = (0..drop.uavs.len()).collect();
                order.sort_by(|&a, &b| key(&drop.uavs[a]).total_cmp(&key(&drop.uavs[b])));
                let chosen = &order[..n];
                let t: f64 = chosen
                    .iter()
                    .map(|&i| drop.uavs[i].path_gain.sqrt() * drop.uavs[i].amplitude)
                    .sum();
                let i: f64 = order[n..]
                    .iter()
                    .map(|&i| drop.uavs[i].path_gain * drop.uavs[i].interference_gain)
                    .sum();
                let g = g.unwrap();
                assert!(((g.signal - t * t) / (t * t)).abs() < 1e-12, "{sc:?}");
                assert!(((g.interference - i) / i).abs() < 1e-9, "{sc:?}");
                // And alone: the same bits as within the shared list.
                let alone = evaluate_all(&s, &drop, &[*target], &mut scratch)[0].unwrap();
                assert_eq!(alone, g, "{sc:?}");
            }
        }
    }
}
