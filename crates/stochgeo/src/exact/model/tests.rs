//! Unit tests of the exact route's link model (the conditioning rule, the populations, the
//! per-state conditionals) and of the one pipeline behind it, against independent
//! computations: closed Laplace forms, nested adaptive quadrature, a direct PPP of powers,
//! the paper channel's closed-form tables, grid refinement and a threshold integral.

use super::super::{InnerRule, T_GRID, Want};
use super::*;
use crate::Analysis;
use crate::channel::{Channel, Environment, LinkState, LosProbability, Noise};
use crate::network::HeightLaw;
use crate::numerics::GaussLegendre;

/// dB to linear.
fn lin(db: f64) -> f64 {
    10f64.powf(db / 10.0)
}

/// A k = 1 network with every UAV at `h` (m) on a disk of `radius` (m), λ per km².
fn k1(
    env: Environment,
    assoc: Association,
    antennas: usize,
    noise_dbm: Option<f64>,
    (h, radius, lambda): (f64, f64, f64),
) -> Network {
    let mut ch = Channel::environment(env)
        .with_antennas(antennas)
        .with_association(assoc);
    if let Some(p) = noise_dbm {
        ch = ch.with_noise(Noise::new(p, 2e9, 10e6, 7.0).unwrap());
    }
    Network::builder()
        .k(1)
        .heights(HeightLaw::Fixed(h))
        .density_per_km2(lambda)
        .disk(radius)
        .channel(ch)
        .build()
        .unwrap()
}

/// k = 1 at a fixed height, LoS/NLoS with noise and MRT, both associations (including the
/// noise-limited high-rise strongest-association case of `tests/examples/
/// channel_discrepancy.rs`): the exact route against the Laplace-derivative route of
/// `reference::k1_fixed_height_coverage` (nested adaptive quadrature in r, no T grid, no
/// inversion, no conditioning nodes). Measured: ≤ 4.3e-6 (with 6 nodes a panel in the
/// strongest rule: 4.4e-4 at N = 8, 10 dB).
#[test]
fn k1_fixed_height_matches_the_laplace_derivative_route() {
    let th: Vec<f64> = [-5.0, 0.0, 5.0, 10.0].into_iter().map(lin).collect();
    let strongest = Association::StrongestAverage;
    let nearest = Association::NearestHorizontal;
    let cases = [
        k1(
            Environment::HighRiseUrban,
            strongest,
            8,
            Some(10.0),
            (100.0, 2000.0, 1.0),
        ),
        k1(
            Environment::HighRiseUrban,
            strongest,
            1,
            Some(20.0),
            (100.0, 2000.0, 1.0),
        ),
        k1(
            Environment::Urban,
            nearest,
            2,
            Some(20.0),
            (120.0, 1500.0, 8.0),
        ),
    ];
    for net in &cases {
        let got = net.exact_coverage_curve(&th).unwrap();
        let want = crate::reference::k1_fixed_height_coverage(net, &th).unwrap();
        for i in 0..th.len() {
            assert!(
                (got[i] - want[i]).abs() < 1e-5,
                "{:?}, N = {}, γ = {}: exact {} vs reference {}",
                net.channel().association(),
                net.channel().antennas(),
                th[i],
                got[i],
                want[i]
            );
        }
    }
}

/// The paper's channel through the populations (one state, nearest association: the link
/// model's quadrature in w, per-state Ψ tables from nodes) against the same pipeline on the
/// paper channel's closed-form tables (heights folded into one step density, other grids):
/// two routes to the same law.
#[test]
fn paper_channel_through_the_populations_matches_its_closed_form_tables() {
    for (k, m) in [(1usize, 2.0), (4, 2.0), (2, 1.5)] {
        let net = Network::builder()
            .k(k)
            .nakagami(m, 1.0)
            .disk(1500.0)
            .build()
            .unwrap();
        let th = [0.1, 1.0, 4.0];
        let model = Model::through_populations(&net).unwrap();
        let a = model
            .over_nodes(
                Want::Coverage(&th),
                th.len(),
                InnerRule::Best,
                &model.rule().unwrap(),
            )
            .unwrap();
        let b = net.exact_coverage_curve(&th).unwrap();
        for i in 0..th.len() {
            assert!(
                (a[i] - b[i]).abs() < 2e-5,
                "k = {k}, m = {m}, γ = {}: {} vs {}",
                th[i],
                a[i],
                b[i]
            );
        }
    }
}

/// k = 1, Rayleigh in both states (m = 1), fixed height, LoS/NLoS with different α and η,
/// noise: P(SINR > γ | r, ξ) = e^{−κσ²}·e^{−Ψ(κ)} with κ = γ/(Ω G_ξ) exactly, and Ψ by
/// adaptive quadrature of its definition (no table, no grid, no inversion).
#[test]
fn rayleigh_los_nlos_with_noise_matches_the_closed_laplace_route() {
    let los = LinkState::new(2.5, 1.0, 1.0).unwrap();
    let nlos = LinkState::new(3.5, 20.0, 1.0).unwrap();
    let prob = LosProbability::environment(Environment::Urban);
    let ch = Channel::los_nlos(prob.clone(), los, nlos)
        .with_noise(Noise::new(10.0, 2e9, 10e6, 7.0).unwrap());
    let h = 100.0;
    let radius = 1000.0;
    let net = Network::builder()
        .k(1)
        .nakagami(1.0, 1.0)
        .heights(HeightLaw::Fixed(h))
        .disk(radius)
        .channel(ch.clone())
        .build()
        .unwrap();
    let sigma2 = ch.normalized_noise();
    let lp = net.lambda_pi();
    let pil = std::f64::consts::PI * net.lambda();
    let th = [0.1, 1.0, 5.0];
    let got = net.exact_coverage_curve(&th).unwrap();
    let psi = |s: f64, w0: f64| {
        let f = |x: f64| {
            let w = x.exp();
            let pl = prob.at((w - h * h).max(0.0).sqrt(), h);
            let term = |st: &LinkState| {
                let z = s * st.path_gain(w);
                z / (1.0 + z)
            };
            pil * w * (pl * term(&los) + (1.0 - pl) * term(&nlos))
        };
        crate::numerics::integrate(
            "psi",
            f,
            w0.ln(),
            (radius * radius + h * h).ln(),
            1e-12,
            0.0,
        )
        .unwrap()
    };
    for (&g, &p) in th.iter().zip(&got) {
        let f = |u: f64| {
            let r2 = u / lp;
            let w0 = r2 + h * h;
            let pl = prob.at(r2.sqrt(), h);
            let cond = |st: &LinkState| {
                let kappa = g / st.path_gain(w0);
                (-kappa * sigma2 - psi(kappa, w0)).exp()
            };
            (-u).exp() * (pl * cond(&los) + (1.0 - pl) * cond(&nlos))
        };
        let want = crate::numerics::integrate("t", f, 0.0, net.mean_count(), 1e-10, 0.0).unwrap();
        assert!((p - want).abs() < 2e-5, "γ = {g}: {p} vs {want}");
    }
}

/// The extension figure's scenarios (3 km disk, λ = 16 /km², k = 4 nearest, heights
/// U(50, 300) m, noise): the conditional coverage from the default first T grid against a
/// first grid four times finer, at small, middle and large u_k (all-NLoS serving sets
/// dominate there in the denser environments), in every environment.
#[test]
fn figure_scenarios_converge_under_grid_refinement() {
    let noise = Noise::new(20.0, 2e9, 10e6, 7.0).unwrap();
    for env in Environment::ALL {
        let net = Network::builder()
            .density_per_km2(16.0)
            .heights(HeightLaw::default())
            .channel(Channel::environment(env).with_noise(noise))
            .build()
            .unwrap();
        let model = Model::new(&net).unwrap();
        let tabs = model.tables();
        let th = [0.1, 1.0, 10.0];
        for u in [0.5, 3.0, 30.0] {
            let cond = model.conditional(u, false).unwrap();
            let want = Want::Coverage(&th);
            let a = model.node_from(want, &tabs, &cond, T_GRID).unwrap();
            let b = model.node_from(want, &tabs, &cond, 4 * T_GRID).unwrap();
            for i in 0..th.len() {
                assert!(
                    (a[i] - b[i]).abs() < 1e-6,
                    "{env}, u = {u}, γ = {}: {} vs {}",
                    th[i],
                    a[i],
                    b[i]
                );
            }
        }
    }
}

/// Two link states with identical parameters behind an Al-Hourani P_LoS are the paper's
/// single state: through the populations and per-state tables the route must give the
/// paper channel's coverage.
#[test]
fn identical_link_states_reproduce_the_single_state_route() {
    for (k, m) in [(3usize, 2.0), (2, 1.5)] {
        let paper = Network::builder()
            .k(k)
            .alpha(3.0)
            .nakagami(m, 1.0)
            .disk(1500.0)
            .build()
            .unwrap();
        assert_split_matches(&paper, Environment::DenseUrban, &[0.1, 1.0, 4.0]);
    }
}

/// The paper network `paper` and the same network with a LoS/NLoS channel of two states
/// equal to its single one (P_LoS of `env`): coverage within 2e-5 at `th`.
fn assert_split_matches(paper: &Network, env: Environment, th: &[f64]) {
    let st = LinkState::new(paper.alpha(), 0.0, paper.fading().m).unwrap();
    let split = paper
        .to_builder()
        .channel(Channel::los_nlos(LosProbability::environment(env), st, st))
        .build()
        .unwrap();
    let a = split.exact_coverage_curve(th).unwrap();
    let b = paper.exact_coverage_curve(th).unwrap();
    for i in 0..th.len() {
        assert!(
            (a[i] - b[i]).abs() < 2e-5,
            "k = {}, m = {}, γ = {}: {} vs {}",
            paper.k(),
            paper.fading().m,
            th[i],
            a[i],
            b[i]
        );
    }
}

/// Where the interference is concentrated about its mean (m = 10, α = 2.2, λ = 100 /km²:
/// sd/mean ≲ 0.1 at large u_k) an unchecked 26-term Euler sum on 6 points per unit of ln y
/// was ~1e-2 off (docs/reproduction.md); with the checked inversion and the lattice rule a
/// LoS/NLoS channel of two identical states reproduces the paper channel's route there too.
#[test]
fn concentrated_interference_through_the_state_split_matches_the_single_state_route() {
    let paper = Network::builder()
        .k(2)
        .alpha(2.2)
        .nakagami(10.0, 1.0)
        .density_per_km2(100.0)
        .disk(600.0)
        .heights(HeightLaw::Fixed(60.0))
        .build()
        .unwrap();
    assert_split_matches(&paper, Environment::Urban, &[0.3, 1.0, 3.0]);
}

/// The Gamma routes refuse a non-default channel with the typed `Unsupported` error that
/// names the route (they are not extended, see `docs/model.md`); the exact route answers.
#[test]
fn gamma_routes_refuse_a_channel_with_unsupported() {
    let net = Network::builder()
        .disk(1000.0)
        .channel(Channel::environment(Environment::Urban))
        .build()
        .unwrap();
    for a in [Analysis::ConditionalGamma, Analysis::PAPER] {
        match net.evaluator(a) {
            Err(Error::Unsupported { route, reason }) => {
                assert!(reason.contains("exact route only"), "{route}: {reason}");
            }
            other => panic!("{a:?}: {:?}", other.map(|_| ())),
        }
    }
    assert!(net.evaluator(Analysis::Exact).is_ok());
}

/// A strongest-association network on a 1 km disk with k = 1 and the height law `heights`.
fn strongest_spread(env: Environment, heights: HeightLaw) -> Network {
    Network::builder()
        .disk(1000.0)
        .k(1)
        .heights(heights)
        .channel(Channel::environment(env).with_association(Association::StrongestAverage))
        .build()
        .unwrap()
}

/// g with Λ(G > g) = v (the route's own root search on its own bracket).
fn gain_for_count(p: &Populations, v: f64) -> f64 {
    log_gain_for_count(p, v, log_gain_bracket(p)).unwrap().exp()
}

/// The k-th strongest's LoS probability at the k-th strongest gain g (the route's
/// conditional: the weight of state 0 in its serving mixture).
fn kth_los(model: &Model<'_>, p: &Populations, g: f64) -> f64 {
    let cond = model.strongest(p, g).unwrap();
    cond.kth[0].iter().map(|s| s.1).sum()
}

/// The model's populations (a link-model network).
fn populations<'m>(model: &'m Model<'_>) -> &'m Populations {
    match &model.kind {
        Kind::Channel(p) => p,
        Kind::Paper => panic!("the paper channel has no populations"),
    }
}

/// Λ_ξ(G > g) by nested adaptive quadrature in (h, r) (no ln w panels, no height pieces):
/// f_H(h)·2πλ r P_ξ(r, h) over r < min(R, √(w* − h²)).
fn count_reference(net: &Network, xi: usize, g: f64) -> f64 {
    let law = net.channel().states(net.alpha(), net.fading().m)[xi];
    let ws = (law.excess_gain() / g).powf(2.0 / law.alpha());
    let radius = net.radius();
    let (hmin, hmax) = net.heights().range();
    let outer = |h: f64| {
        let r_top = (ws - h * h).max(0.0).sqrt().min(radius);
        if r_top <= 0.0 {
            return 0.0;
        }
        let f = |r: f64| {
            2.0 * std::f64::consts::PI
                * net.lambda()
                * r
                * net.channel().state_probability(xi, r, h)
        };
        net.heights().pdf(h) * crate::numerics::integrate("r", f, 0.0, r_top, 1e-10, 1e-13).unwrap()
    };
    crate::numerics::integrate("h", outer, hmin, hmax, 1e-11, 0.0).unwrap()
}

/// The law of the mean received powers with a height spread against nested adaptive
/// quadrature: the count Λ(G > g) (relative 3e-4) and the k-th strongest's LoS probability
/// dΛ_LoS/d ln g / dΛ/d ln g (central differences of the reference, 1e-4), for gains at
/// conditioning counts v = 0.3 … 20, in two environments and for a uniform and a tabulated
/// height law.
#[test]
fn strongest_power_law_with_a_height_spread_matches_adaptive_quadrature() {
    let tab = HeightLaw::tabulated(vec![60.0, 150.0, 300.0], vec![1.0, 3.0, 0.5]).unwrap();
    for (env, hl) in [
        (
            Environment::HighRiseUrban,
            HeightLaw::Uniform {
                min: 83.0,
                max: 281.0,
            },
        ),
        (
            Environment::Suburban,
            HeightLaw::Uniform {
                min: 40.0,
                max: 120.0,
            },
        ),
        (Environment::DenseUrban, tab),
    ] {
        let net = strongest_spread(env, hl);
        let model = Model::new(&net).unwrap();
        let p = populations(&model);
        for v in [0.3, 1.0, 3.0, 20.0] {
            let g = gain_for_count(p, v);
            let want: f64 = (0..2).map(|xi| count_reference(&net, xi, g)).sum();
            let got = count_stronger(p, g);
            assert!(
                (got / want - 1.0).abs() < 3e-4,
                "{env}, v = {v}: Λ {got} vs {want}"
            );
            let d: f64 = 1e-3;
            let dl = |xi: usize| {
                count_reference(&net, xi, g * (-d).exp()) - count_reference(&net, xi, g * d.exp())
            };
            let (d0, d1) = (dl(0), dl(1));
            let want_los = d0 / (d0 + d1);
            let got_los = kth_los(&model, p, g);
            assert!(
                (got_los - want_los).abs() < 1e-4,
                "{env}, v = {v}: P(LoS) {got_los} vs {want_los}"
            );
        }
    }
}

/// The order statistics of the PPP of mean received powers against a direct Monte Carlo of
/// it (positions on the disk, uniform heights, independent link states, sorted by path
/// gain): for k = 1, 2, 3 the k-th strongest's LoS probability and the mean interference
/// power Ω·Σ_{j>k} G_j, each E_v[·] over the route's conditioning rule of its conditional
/// laws, within 4σ of 40 000 drops. High-rise urban on a 1 km disk has Λ_LoS ≈ 1.5 LoS UAVs
/// and NLoS gains ~30 dB down, so the k-th strongest turns from LoS to NLoS at v = Λ_LoS:
/// the rule must split there — the same graded panels unsplit (nodes placed in v) put
/// P(LoS) 5–7σ off (asserted below, so that the test can tell the two apart).
#[test]
fn strongest_order_statistics_match_a_direct_ppp_of_powers() {
    use rand::{RngExt, SeedableRng};
    let (hmin, hmax) = (83.0, 281.0);
    let net = strongest_spread(
        Environment::HighRiseUrban,
        HeightLaw::Uniform {
            min: hmin,
            max: hmax,
        },
    );
    let laws = net.channel().states(net.alpha(), net.fading().m);
    let drops = 40_000usize;
    let kmax = 3;
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(77);
    let (mut los, mut interf) = (vec![Vec::new(); kmax], vec![Vec::new(); kmax]);
    let (lp, top) = (net.lambda_pi(), net.mean_count());
    let mut gains: Vec<(f64, bool)> = Vec::new();
    for _ in 0..drops {
        gains.clear();
        let mut u = 0.0;
        loop {
            u += -(1.0 - rng.random::<f64>()).ln();
            if u > top {
                break;
            }
            let r = (u / lp).sqrt();
            let h = rng.random_range(hmin..hmax);
            let is_los = rng.random::<f64>() < net.channel().state_probability(0, r, h);
            let law = laws[usize::from(!is_los)];
            gains.push((law.path_gain(r * r + h * h), is_los));
        }
        gains.sort_by(|a, b| b.0.total_cmp(&a.0));
        for k in 1..=kmax.min(gains.len()) {
            los[k - 1].push(f64::from(u8::from(gains[k - 1].1)));
            interf[k - 1].push(gains[k..].iter().map(|x| x.0).sum::<f64>());
        }
    }
    let mut unsplit_z = 0.0f64;
    for k in 1..=kmax {
        let net_k = net.to_builder().k(k).build().unwrap();
        let model = Model::new(&net_k).unwrap();
        let p = populations(&model);
        // E_v of (P(LoS), E[I]) over nodes (g, weight × Gamma(k) density).
        let e_v = |nodes: &[(f64, f64)]| {
            nodes.iter().fold((0.0, 0.0), |(el, ei), &(g, w)| {
                // The route skips the nodes of no weight (no UAV of any state at g).
                if w.abs() <= super::super::NEGLIGIBLE_U_WEIGHT {
                    return (el, ei);
                }
                let cond = model.strongest(p, g).unwrap();
                let l: f64 = cond.kth[0].iter().map(|s| s.1).sum();
                let (i, _) = model.interference_moments(&cond.interference).unwrap();
                (el + w * l, ei + w * i)
            })
        };
        let (e_los, e_i) = e_v(&model.rule().unwrap());
        // The same expectation on graded panels in v, not split at the kinks.
        let kf = k as f64;
        let lgk = ln_gamma(kf);
        let u_top = (kf + 12.0 * kf.sqrt() + 20.0).min(net.mean_count());
        let gl = GaussLegendre::new(6);
        let edge = |i: usize| u_top * (i as f64 / 8.0).powi(3);
        let unsplit: Vec<(f64, f64)> = (0..8)
            .flat_map(|q| gl.on(edge(q), edge(q + 1)).collect::<Vec<_>>())
            .map(|(v, w)| {
                let dens = crate::distance::unit_gamma_density(kf, lgk, v);
                (gain_for_count(p, v), w * dens)
            })
            .collect();
        let (old_los, _) = e_v(&unsplit);
        unsplit_z = unsplit_z.max(
            (old_los - los[k - 1].iter().sum::<f64>() / drops as f64).abs()
                / (e_los * (1.0 - e_los) / drops as f64).sqrt(),
        );
        for (what, xs, want) in [
            ("P(LoS)", &los[k - 1], e_los),
            ("E[I]", &interf[k - 1], e_i),
        ] {
            let n = xs.len() as f64;
            let mean = xs.iter().sum::<f64>() / n;
            let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
            let z = (mean - want) / (var / n).sqrt();
            assert!(
                z.abs() < 4.0,
                "k = {k}, {what}: MC {mean} vs route {want} (z = {z:.2})"
            );
        }
    }
    assert!(unsplit_z > 4.0, "unsplit nodes only {unsplit_z:.2}σ off");
}

/// The strongest association with a height spread is analysed, and with a fixed height.
#[test]
fn strongest_association_with_a_height_spread_is_analysed() {
    for hl in [
        HeightLaw::Uniform {
            min: 83.0,
            max: 120.0,
        },
        HeightLaw::Fixed(150.0),
    ] {
        let net = strongest_spread(Environment::HighRiseUrban, hl);
        let ev = net.evaluator(Analysis::Exact).unwrap();
        let p = ev.coverage(&[1.0]).unwrap()[0];
        assert!(p > 0.0 && p < 1.0, "{p}");
    }
}

/// The exact rate truncated at x_max = e¹⁴ − 1 against an independent threshold integral of
/// the same route's coverage: E[ln(1 + min(SINR, x_max))] = ∫_{−∞}^{14} P(SINR > e^v)·σ(v) dv
/// (σ the logistic function) on unit 8-point panels of v from −20 (the part below is at most
/// ln(1 + e^{−20}) < 3e-9), where the small-x behaviour of P (a power of x) is smooth in v.
/// Scenarios from a small rate (high-rise, no noise) to a large one (N = 8, suburban, 30 dBm),
/// both associations: the rate's kernels (SIR and SINR), its y grid and its truncation
/// brackets are not used by the coverage.
#[test]
fn channel_rate_matches_a_log_threshold_integral() {
    let nearest = Association::NearestHorizontal;
    let cases = [
        (Environment::HighRiseUrban, 1usize, 1usize, None, nearest),
        (Environment::DenseUrban, 2, 2, Some(-10.0), nearest),
        (
            Environment::Urban,
            1,
            1,
            Some(20.0),
            Association::StrongestAverage,
        ),
        (Environment::Suburban, 4, 8, Some(30.0), nearest),
    ];
    let x_top = 14.0;
    for (env, k, n, p_dbm, assoc) in cases {
        let mut ch = Channel::environment(env)
            .with_antennas(n)
            .with_association(assoc);
        if let Some(p) = p_dbm {
            ch = ch.with_noise(Noise::new(p, 2e9, 10e6, 7.0).unwrap());
        }
        let net = Network::builder()
            .k(k)
            .disk(1500.0)
            .channel(ch)
            .build()
            .unwrap();
        let (got, _) = net.exact_rate_truncated(f64::exp_m1(x_top)).unwrap();
        let gl = GaussLegendre::new(8);
        let v_lo = -20.0;
        let panels = (x_top - v_lo) as usize;
        let nodes: Vec<(f64, f64)> = (0..panels)
            .flat_map(|i| {
                let a = v_lo + i as f64;
                gl.on(a, a + 1.0).collect::<Vec<_>>()
            })
            .collect();
        let th: Vec<f64> = nodes.iter().map(|&(v, _)| v.exp()).collect();
        let p = net.exact_coverage_curve(&th).unwrap();
        let want: f64 = nodes
            .iter()
            .zip(&p)
            .map(|(&(v, w), p)| w * p / (1.0 + (-v).exp()))
            .sum();
        assert!(
            (got - want).abs() < 2e-5,
            "{env}, k = {k}, N = {n}, {assoc:?}: rate {got} vs threshold integral {want}"
        );
    }
}
