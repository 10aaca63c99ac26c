//! One evaluation of every scheme on a drop: the CoMP set each scheme (and the association
//! rule) chooses, then S = (Σ_{Φ0} √(path gain)·‖h‖)² (coherent combining, the paper) or
//! Σ_{Φ0} path gain·‖h‖² (non-coherent) and I + σ² over the rest — for every link model and
//! drop path that builds a [`Realisation`].

use geometry::{Containing, Point2, Triangulation2, simplex};
use stochgeo::{Association, Combining, Network};

use crate::realisation::{DropSample, Realisation};
use crate::scheme::{Scheme, Target};

/// What the evaluation needs of the network: λπ (the drop's u to metres), the normalised noise
/// σ² added to every sample's interference, the association rule of the proposed scheme (and
/// of the one UAV without CoMP), how the set's signals combine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Rules {
    pub(crate) lambda_pi: f64,
    pub(crate) noise: f64,
    pub(crate) association: Association,
    pub(crate) combining: Combining,
}

impl Rules {
    pub(crate) fn of(net: &Network) -> Self {
        Self {
            lambda_pi: net.lambda_pi(),
            noise: net.channel().normalized_noise(),
            association: net.channel().association(),
            combining: net.channel().combining(),
        }
    }
}

/// The signal of the set `set` of `drop` under `combining`: (Σ √(path gain)·‖h‖)² (coherent,
/// folded from 0 in the set's order) or Σ path gain·‖h‖² (non-coherent).
fn signal(drop: &Realisation, set: &[usize], combining: Combining) -> f64 {
    match combining {
        Combining::Coherent => {
            let t = set.iter().fold(0.0, |acc, &i| {
                let l = &drop.uavs[i].link;
                acc + l.path_gain.sqrt() * l.amplitude
            });
            t * t
        }
        Combining::NonCoherent => set.iter().fold(0.0, |acc, &i| {
            let l = &drop.uavs[i].link;
            acc + l.path_gain * l.amplitude * l.amplitude
        }),
    }
}

/// The `n` smallest keys' indices in increasing (key, index) order. The n′ ≤ n smallest are
/// then its first n′ entries, so every scheme ranking by the same key shares one selection.
pub(crate) fn ranked_smallest(keys: &[f64], n: usize, out: &mut Vec<usize>) {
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
struct Rankings {
    /// By instantaneous received power path gain·‖h‖², largest first (`Conventional`).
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
                    .map(|x| -(x.link.path_gain * x.link.amplitude * x.link.amplitude)),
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

/// The `k` UAVs the association rule serves: the k nearest horizontally (in increasing (u,
/// index) order: the first k of an engine drop) or the k largest average received powers
/// (path gains, ties by index; in selection order). `None` with fewer than k UAVs.
pub fn association_set(
    drop: &Realisation,
    association: Association,
    k: usize,
    out: &mut Vec<usize>,
) -> Option<()> {
    let n = drop.uavs.len();
    if n < k || k == 0 {
        return None;
    }
    out.clear();
    match association {
        Association::NearestHorizontal if drop.sorted => out.extend(0..k),
        Association::NearestHorizontal => {
            let keys: Vec<f64> = drop.uavs.iter().map(|x| x.u).collect();
            ranked_smallest(&keys, k, out);
        }
        Association::StrongestAverage => {
            strongest_first(drop, k, out);
            out.truncate(k);
        }
    }
    Some(())
}

/// Every index of `drop` with the `k` ≤ n largest path gains first (ties by the lower index;
/// an O(n) selection, so the order within both parts is the selection's).
fn strongest_first(drop: &Realisation, k: usize, out: &mut Vec<usize>) {
    let n = drop.uavs.len();
    out.clear();
    out.extend(0..n);
    let key = |a: &usize, b: &usize| {
        drop.uavs[*b]
            .link
            .path_gain
            .total_cmp(&drop.uavs[*a].link.path_gain)
            .then(a.cmp(b))
    };
    if k < n {
        out.select_nth_unstable_by(k - 1, key);
    }
}

/// S and I + σ² of the CoMP set `set` (indices into `drop`, distinct) with noise σ² =
/// `noise`: S = (Σ_set √(path gain)·‖h‖)² under coherent `combining`, Σ_set path gain·‖h‖²
/// under non-coherent; I by a direct sum over the complement (exactly +0 when `set` holds
/// every UAV).
pub fn set_sample(
    drop: &Realisation,
    set: &[usize],
    noise: f64,
    combining: Combining,
    sorted: &mut Vec<usize>,
) -> DropSample {
    DropSample {
        signal: signal(drop, set, combining),
        interference: complement_sum(drop, set, sorted) + noise,
    }
}

/// Σ_{∉set} path gain·|g|² (W), folded from +0 in index order.
fn complement_sum(drop: &Realisation, set: &[usize], sorted: &mut Vec<usize>) -> f64 {
    sorted.clear();
    sorted.extend_from_slice(set);
    sorted.sort_unstable();
    let mut next = sorted.iter().copied().peekable();
    let mut sum = 0.0;
    for (i, x) in drop.uavs.iter().enumerate() {
        if next.peek() == Some(&i) {
            next.next();
        } else {
            sum += x.link.path_gain * x.link.interference_gain;
        }
    }
    sum
}

/// Cancellation bound of I = Σ_all − Σ_{Φ0}: below this share of the total the difference is
/// recomputed as a direct sum (2⁻²⁰: the subtraction's relative error is then < 2⁻³²).
pub(crate) const CANCELLATION_SHARE: f64 = 1.0 / 1_048_576.0;

/// I = Σ_{∉Φ0} path gain·|g|² (W). Exactly +0 when Φ0 holds every UAV (SIR = +∞); otherwise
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
    complement_sum(drop, set, sorted)
}

/// The Delaunay triangle containing the origin, from the points inside a growing radius,
/// accepted only when its circumcircle lies inside that radius (so the points outside cannot
/// violate its empty-circle property: it is a triangle of the full triangulation). Needs an
/// engine drop (sorted by horizontal distance).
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

/// Reusable buffers of the per-drop evaluation, so the Monte Carlo loop does not allocate.
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    idx: Vec<usize>,
    sorted: Vec<usize>,
    rankings: Rankings,
    samples: Vec<Option<DropSample>>,
}

/// The CoMP set `target` chooses on an engine drop (indices into `drop`; for the strongest
/// association in selection order), `None` where the drop cannot serve it. `rankings` must
/// have been prepared for a target list containing `target`.
fn select<'a>(
    drop: &Realisation,
    target: Target,
    rules: &Rules,
    idx: &'a mut Vec<usize>,
    rankings: &'a Rankings,
) -> Option<&'a [usize]> {
    let n = target.size();
    if drop.uavs.len() < n || n == 0 {
        return None;
    }
    Some(match target.scheme {
        Scheme::Proposed | Scheme::WithoutComp => {
            if rules.association == Association::StrongestAverage {
                strongest_first(drop, n, idx);
                &idx[..n]
            } else {
                association_set(drop, rules.association, n, idx)?;
                idx
            }
        }
        Scheme::Conventional { n } => &rankings.power[..n],
        Scheme::Nearest3d { n } => &rankings.distance[..n],
        Scheme::DelaunayTriangle => {
            delaunay_set(drop, rules.lambda_pi, idx)?;
            idx
        }
    })
}

/// The CoMP set of `target` on the drop last passed to [`evaluate_all`] with `scratch` (whose
/// rankings it prepared; `target` one of its targets): the set the drop's sample was
/// computed on, `None` where the drop cannot serve it.
pub(crate) fn chosen_set<'a>(
    drop: &Realisation,
    target: Target,
    rules: &Rules,
    scratch: &'a mut Scratch,
) -> Option<&'a [usize]> {
    let Scratch { idx, rankings, .. } = scratch;
    select(drop, target, rules, idx, rankings)
}

/// Evaluates `target` on an engine drop. `None` if the drop holds too few UAVs for it (or, for
/// the Delaunay scheme, if the user is outside the hull). `rankings` must have been prepared
/// for a target list containing `target`.
fn evaluate(
    drop: &Realisation,
    target: Target,
    rules: &Rules,
    total_interference: f64,
    scratch: &mut Scratch,
) -> Option<DropSample> {
    let n = target.size();
    if drop.uavs.len() < n || n == 0 {
        return None;
    }
    let Scratch {
        idx,
        sorted,
        rankings,
        ..
    } = scratch;
    let associated = matches!(target.scheme, Scheme::Proposed | Scheme::WithoutComp);
    if associated && rules.association == Association::StrongestAverage {
        // The k strongest and the rest, each summed in the selection's order.
        strongest_first(drop, n, idx);
        let signal = match rules.combining {
            Combining::Coherent => {
                let t: f64 = idx[..n]
                    .iter()
                    .map(|&i| drop.uavs[i].link.path_gain.sqrt() * drop.uavs[i].link.amplitude)
                    .sum();
                t * t
            }
            Combining::NonCoherent => signal(drop, &idx[..n], rules.combining),
        };
        let i: f64 = idx[n..]
            .iter()
            .map(|&i| drop.uavs[i].link.path_gain * drop.uavs[i].link.interference_gain)
            .sum();
        return Some(DropSample {
            signal,
            interference: i + rules.noise,
        });
    }
    let set = select(drop, target, rules, idx, rankings)?;
    let mut t = 0.0;
    let mut own = 0.0;
    for &i in set {
        let l = &drop.uavs[i].link;
        t += l.path_gain.sqrt() * l.amplitude;
        own += l.path_gain * l.interference_gain;
    }
    let interference = interference_beyond(drop, set, total_interference, own, sorted);
    Some(DropSample {
        signal: match rules.combining {
            Combining::Coherent => t * t,
            Combining::NonCoherent => signal(drop, set, rules.combining),
        },
        interference: if rules.noise > 0.0 {
            interference + rules.noise
        } else {
            interference
        },
    })
}

/// Every target on one engine drop (common random numbers): one sample per target, `None`
/// where the drop cannot serve it.
pub(crate) fn evaluate_all<'a>(
    drop: &Realisation,
    targets: &[Target],
    rules: &Rules,
    scratch: &'a mut Scratch,
) -> &'a [Option<DropSample>] {
    let total = drop.uavs.iter().fold(0.0, |acc, x| {
        acc + x.link.path_gain * x.link.interference_gain
    });
    let mut rankings = std::mem::take(&mut scratch.rankings);
    rankings.prepare(drop, targets, rules.lambda_pi);
    scratch.rankings = rankings;
    let mut samples = std::mem::take(&mut scratch.samples);
    samples.clear();
    for &t in targets {
        samples.push(evaluate(drop, t, rules, total, scratch));
    }
    scratch.samples = samples;
    &scratch.samples
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::realisation::Uav;
    use rand::SeedableRng;
    use rand::rngs::ChaCha8Rng;

    /// Independent check of the shared rankings: every ranked scheme against a full sort of the
    /// drop by its key and a direct sum over the chosen set and its complement.
    #[test]
    fn shared_rankings_match_a_full_sort_per_scheme() {
        let net = Network::builder().build().unwrap();
        let model = crate::LinkModel::new(&net).unwrap();
        let rules = Rules::of(&net);
        let schemes: Vec<Scheme> = (1..=4)
            .map(|n| Scheme::Conventional { n })
            .chain((1..=4).map(|n| Scheme::Nearest3d { n }))
            .collect();
        let targets = Target::all_of(&schemes, net.k());
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut drop = Realisation::default();
        let mut scratch = Scratch::default();
        for _ in 0..50 {
            model.drop(&mut rng, &mut drop);
            let got = evaluate_all(&drop, &targets, &rules, &mut scratch).to_vec();
            for (target, g) in targets.iter().zip(&got) {
                let sc = &target.scheme;
                let n = target.size();
                let key = |x: &Uav| match sc {
                    Scheme::Conventional { .. } => {
                        -(x.link.path_gain * x.link.amplitude * x.link.amplitude)
                    }
                    _ => x.u / rules.lambda_pi + x.h * x.h,
                };
                let mut order: Vec<usize> = (0..drop.uavs.len()).collect();
                order.sort_by(|&a, &b| key(&drop.uavs[a]).total_cmp(&key(&drop.uavs[b])));
                let chosen = &order[..n];
                let t: f64 = chosen
                    .iter()
                    .map(|&i| drop.uavs[i].link.path_gain.sqrt() * drop.uavs[i].link.amplitude)
                    .sum();
                let i: f64 = order[n..]
                    .iter()
                    .map(|&i| drop.uavs[i].link.path_gain * drop.uavs[i].link.interference_gain)
                    .sum();
                let g = g.unwrap();
                assert!(((g.signal - t * t) / (t * t)).abs() < 1e-12, "{sc:?}");
                assert!(((g.interference - i) / i).abs() < 1e-9, "{sc:?}");
                // And alone: the same bits as within the shared list.
                let alone = evaluate_all(&drop, &[*target], &rules, &mut scratch)[0].unwrap();
                assert_eq!(alone, g, "{sc:?}");
            }
        }
    }

    /// Non-coherent combining: S = Σ_set path gain·‖h‖² (powers add) for every scheme and
    /// both association rules, against a direct sum over the set the coherent evaluation of
    /// the same drop chose; I + σ² unchanged; `set_sample` agrees.
    #[test]
    fn non_coherent_combining_adds_powers() {
        use stochgeo::{Channel, Environment, Noise};
        for assoc in [
            Association::NearestHorizontal,
            Association::StrongestAverage,
        ] {
            let ch = Channel::environment(Environment::Urban)
                .with_antennas(2)
                .with_noise(Noise::new(20.0, 2e9, 10e6, 7.0).unwrap())
                .with_association(assoc);
            let coherent = Network::builder().channel(ch.clone()).build().unwrap();
            let non = Network::builder()
                .channel(ch.with_combining(Combining::NonCoherent))
                .build()
                .unwrap();
            let model = crate::LinkModel::new(&coherent).unwrap();
            let schemes = [
                Scheme::Proposed,
                Scheme::WithoutComp,
                Scheme::Conventional { n: 3 },
                Scheme::Nearest3d { n: 2 },
            ];
            let targets = Target::all_of(&schemes, coherent.k());
            let (rc, rn) = (Rules::of(&coherent), Rules::of(&non));
            let mut rng = ChaCha8Rng::seed_from_u64(11);
            let mut drop = Realisation::default();
            let (mut scratch, mut set, mut sorted) = (Scratch::default(), Vec::new(), Vec::new());
            for _ in 0..30 {
                model.drop(&mut rng, &mut drop);
                let c = evaluate_all(&drop, &targets, &rc, &mut scratch).to_vec();
                let n = evaluate_all(&drop, &targets, &rn, &mut scratch).to_vec();
                for (t, (c, n)) in targets.iter().zip(c.iter().zip(&n)) {
                    let (c, n) = (c.unwrap(), n.unwrap());
                    assert_eq!(c.interference, n.interference);
                    // The set: the UAVs whose amplitudes make the coherent signal.
                    let chosen: Vec<usize> = match t.scheme {
                        Scheme::Proposed | Scheme::WithoutComp => {
                            association_set(&drop, assoc, t.size(), &mut set).unwrap();
                            set.clone()
                        }
                        _ => {
                            let mut r = Rankings::default();
                            r.prepare(&drop, &[*t], rc.lambda_pi);
                            match t.scheme {
                                Scheme::Conventional { n } => r.power[..n].to_vec(),
                                Scheme::Nearest3d { n } => r.distance[..n].to_vec(),
                                _ => unreachable!(),
                            }
                        }
                    };
                    let link = |i: &usize| drop.uavs[*i].link;
                    let amp: f64 = chosen
                        .iter()
                        .map(|i| link(i).path_gain.sqrt() * link(i).amplitude)
                        .sum();
                    let pow: f64 = chosen
                        .iter()
                        .map(|i| link(i).path_gain * link(i).amplitude * link(i).amplitude)
                        .sum();
                    assert!(
                        (c.signal / (amp * amp) - 1.0).abs() < 1e-12,
                        "{:?}",
                        t.scheme
                    );
                    assert!((n.signal / pow - 1.0).abs() < 1e-12, "{:?}", t.scheme);
                    assert!(n.signal < c.signal || chosen.len() == 1, "{:?}", t.scheme);
                    let direct = set_sample(
                        &drop,
                        &chosen,
                        rn.noise,
                        Combining::NonCoherent,
                        &mut sorted,
                    );
                    assert!((direct.signal / pow - 1.0).abs() < 1e-12);
                    assert!((direct.interference / n.interference - 1.0).abs() < 1e-9);
                }
            }
        }
    }
}
