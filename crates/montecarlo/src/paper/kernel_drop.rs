//! The all-scheme kernel drop of the paper's channel: every scheme but the Delaunay triangle on
//! one drop, the K nearest UAVs in f64 and the annulus beyond them from the counter-based f32
//! kernel (`fastmath::kernel`), the ranked schemes selected over both parts.

use rand::Rng;
use rand_distr::{Distribution, Poisson};

use super::Samplers;
use crate::evaluate::CANCELLATION_SHARE;
use crate::fastmath;
use crate::realisation::{DropSample, ordered_points};
use crate::scheme::{Scheme, Target};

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
        let near = &mut w.near;
        let (_, u) = ordered_points(rng, self.u_max, k_near, |rng, u| {
            let h = self.height(rng);
            let path = self.path_gain(u, h);
            let amp2 = self.power_gain(rng);
            let g = self.power_gain(rng);
            near.push(NearUav {
                d2: u / self.lambda_pi + h * h,
                power: path * amp2,
                term: path * g,
            });
        });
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

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand::rngs::ChaCha8Rng;
    use stochgeo::Network;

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
}
