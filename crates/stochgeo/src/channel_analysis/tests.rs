//! Unit tests of `channel_analysis` (a sibling file: the module itself holds no test code).

use super::coverage::rate_top;
use super::*;
use crate::Analysis;

/// The channel route forced onto the paper's channel against `exact.rs`'s route
/// (`Network::exact_coverage_curve`), which folds heights into one step density and uses
/// other grids: an independent implementation of the same law.
#[test]
fn paper_channel_through_the_channel_route_matches_exact_rs() {
    for (k, m) in [(1usize, 2.0), (4, 2.0), (2, 1.5)] {
        let net = Network::builder()
            .k(k)
            .nakagami(m, 1.0)
            .disk(1500.0)
            .build()
            .unwrap();
        let th = [0.1, 1.0, 4.0];
        let a = Prepared::new(&net).unwrap().coverage_curve(&th).unwrap();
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
    use crate::channel::{Channel, Environment, LosProbability, Noise};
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
    let got = net.channel_coverage(&th).unwrap();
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
/// U(50, 300) m, noise; before cell masses the grid self-check refused them): the
/// conditional coverage on the default grids against grids four times finer, at small,
/// middle and large u_k (all-NLoS serving sets dominate there in the denser environments).
#[test]
fn figure_scenarios_converge_under_grid_refinement() {
    use crate::channel::{Channel, Environment, Noise};
    let noise = Noise::new(20.0, 2e9, 10e6, 7.0).unwrap();
    for env in Environment::ALL {
        let net = Network::builder()
            .density_per_km2(16.0)
            .heights(HeightLaw::default())
            .channel(Channel::environment(env).with_noise(noise))
            .build()
            .unwrap();
        let mut p = Prepared::new(&net).unwrap();
        let th = [0.1, 1.0, 10.0];
        for u in [0.5, 3.0, 30.0] {
            p.t_grid = T_GRID;
            let a = p.conditional_coverage(u, &th).unwrap();
            p.t_grid = 4 * T_GRID;
            let b = p.conditional_coverage(u, &th).unwrap();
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
/// single state: through the state split (pure pieces on their own grids, the mixed piece
/// by binomial spectra) the channel route must give `exact.rs`'s coverage.
#[test]
fn identical_link_states_reproduce_the_single_state_exact_route() {
    use crate::channel::{Channel, Environment, LosProbability};
    for (k, m) in [(3usize, 2.0), (2, 1.5)] {
        let paper = Network::builder()
            .k(k)
            .alpha(3.0)
            .nakagami(m, 1.0)
            .disk(1500.0)
            .build()
            .unwrap();
        let st = LinkState::new(3.0, 0.0, m).unwrap();
        let split = paper
            .to_builder()
            .channel(Channel::los_nlos(
                LosProbability::environment(Environment::DenseUrban),
                st,
                st,
            ))
            .build()
            .unwrap();
        let th = [0.1, 1.0, 4.0];
        let a = split.channel_coverage(&th).unwrap();
        let b = paper.exact_coverage_curve(&th).unwrap();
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

/// Where the interference is concentrated about its mean (m = 10, α = 2.2, λ = 100 /km²:
/// sd/mean ≲ 0.1 at large u_k) the channel route's former unchecked 26-term Euler sum on 6
/// points per unit of ln y was ~1e-2 off (docs/reproduction.md); with the toolkit's checked
/// inversion and lattice rule a LoS/NLoS channel of two identical states reproduces the
/// paper channel's exact route there too.
#[test]
fn concentrated_interference_through_the_state_split_matches_the_exact_route() {
    use crate::channel::{Channel, Environment, LosProbability};
    let paper = Network::builder()
        .k(2)
        .alpha(2.2)
        .nakagami(10.0, 1.0)
        .density_per_km2(100.0)
        .disk(600.0)
        .heights(HeightLaw::Fixed(60.0))
        .build()
        .unwrap();
    let st = LinkState::new(2.2, 0.0, 10.0).unwrap();
    let split = paper
        .to_builder()
        .channel(Channel::los_nlos(
            LosProbability::environment(Environment::Urban),
            st,
            st,
        ))
        .build()
        .unwrap();
    let th = [0.3, 1.0, 3.0];
    let a = split.channel_coverage(&th).unwrap();
    let b = paper.exact_coverage_curve(&th).unwrap();
    for i in 0..th.len() {
        assert!(
            (a[i] - b[i]).abs() < 2e-5,
            "γ = {}: {} vs {}",
            th[i],
            a[i],
            b[i]
        );
    }
}

/// The Gamma routes refuse a non-default channel with the typed `Unsupported` error that
/// names the route (they are not extended, see `docs/model.md`).
#[test]
fn gamma_routes_refuse_a_channel_with_unsupported() {
    use crate::channel::{Channel, Environment};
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

/// A strongest-association network with a height spread (the scenario of the former
/// 1–2 % disagreement: high-rise, U(83, 281) m).
fn strongest_spread(env: crate::channel::Environment, heights: HeightLaw) -> Network {
    use crate::channel::{Association, Channel};
    Network::builder()
        .disk(1000.0)
        .k(1)
        .heights(heights)
        .channel(Channel::environment(env).with_association(Association::StrongestAverage))
        .build()
        .unwrap()
}

/// Λ_ξ(G > g) by nested adaptive quadrature in (h, r) (no ln w panels, no height pieces):
/// f_H(h)·2πλ r P_ξ(r, h) over r < min(R, √(w* − h²)).
fn count_reference(net: &Network, xi: usize, g: f64) -> f64 {
    let st = States::new(net);
    let law = st.laws[xi];
    let ws = (law.excess_gain() / g).powf(2.0 / law.alpha());
    let radius = net.radius();
    let (hmin, hmax) = net.heights().range();
    let outer = |h: f64| {
        let r_top = (ws - h * h).max(0.0).sqrt().min(radius);
        if r_top <= 0.0 {
            return 0.0;
        }
        let f =
            |r: f64| 2.0 * std::f64::consts::PI * net.lambda() * r * States::prob(net, xi, r, h);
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
    use crate::channel::Environment;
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
        let p = Prepared::new(&net).unwrap();
        for v in [0.3, 1.0, 3.0, 20.0] {
            let g = p.gain_for_count(v).unwrap();
            let want: f64 = (0..2).map(|xi| count_reference(&net, xi, g)).sum();
            let got = p.count_stronger(g);
            // 1.4e-4 measured (high-rise, v = 0.3): the ln w panels across the square-root
            // edge of P_LoS at r = 0; far below the Monte Carlo tolerances.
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
            let kth = p.kth_strongest(g).unwrap();
            let got_los: f64 = kth.iter().filter(|s| s.state == 0).map(|s| s.w).sum();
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
/// power Ω·Σ_{j>k} G_j, each E_v[·] over v_k ~ Gamma(k, 1) of the route's conditional laws,
/// within 4σ of 40 000 drops. High-rise urban on a 1 km disk has Λ_LoS ≈ 1.5 LoS UAVs and
/// NLoS gains ~30 dB down, so the k-th strongest turns from LoS to NLoS at v = Λ_LoS: the
/// route's conditioning nodes must split there (adaptive quadrature of the same E_v agreed
/// with the split nodes to 1e-8; the unsplit ones were 5–7σ off: asserted below).
#[test]
fn strongest_order_statistics_match_a_direct_ppp_of_powers() {
    use crate::channel::Environment;
    use rand::{RngExt, SeedableRng};
    let (hmin, hmax) = (83.0, 281.0);
    let net = strongest_spread(
        Environment::HighRiseUrban,
        HeightLaw::Uniform {
            min: hmin,
            max: hmax,
        },
    );
    let st = States::new(&net);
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
            let is_los = rng.random::<f64>() < States::prob(&net, 0, r, h);
            let law = st.laws[usize::from(!is_los)];
            gains.push((law.path_gain(r * r + h * h), is_los));
        }
        gains.sort_by(|a, b| b.0.total_cmp(&a.0));
        for k in 1..=kmax.min(gains.len()) {
            los[k - 1].push(f64::from(u8::from(gains[k - 1].1)));
            interf[k - 1].push(gains[k..].iter().map(|x| x.0).sum::<f64>());
        }
    }
    let omega = net.fading().omega;
    let p = Prepared::new(&net).unwrap();
    let mut unsplit_z = 0.0f64;
    for k in 1..=kmax {
        let lgk = ln_gamma(k as f64);
        let dens = |v: f64| ((k as f64 - 1.0) * v.ln() - v - lgk).exp();
        // E_v over the route's conditioning nodes (split at the breakpoints), and over the
        // same graded panels unsplit (the former route).
        let e_v = |nodes: &[(f64, f64)]| {
            nodes.iter().fold((0.0, 0.0), |(el, ei), &(v, w)| {
                let g = p.gain_for_count(v).unwrap();
                let kth = p.kth_strongest(g).unwrap();
                let los: f64 = kth.iter().filter(|s| s.state == 0).map(|s| s.w).sum();
                let nodes = p.nodes_by_state(|xi| (p.w_star(xi, g), f64::INFINITY));
                let i: f64 = omega * nodes.iter().map(|n| n.2 * n.3).sum::<f64>();
                (el + w * dens(v) * los, ei + w * dens(v) * i)
            })
        };
        let (e_los, e_i) = e_v(&p.u_nodes());
        let kf = k as f64;
        let u_top = (kf + 12.0 * kf.sqrt() + 20.0).min(net.mean_count());
        let gl = GaussLegendre::new(U_POINTS);
        let edge = |i: usize| u_top * (i as f64 / U_PANELS as f64).powi(3);
        let unsplit: Vec<(f64, f64)> = (0..U_PANELS)
            .flat_map(|q| gl.on(edge(q), edge(q + 1)).collect::<Vec<_>>())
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
    // The test catches the former route: its unsplit nodes put P(LoS) 5–7σ off.
    assert!(unsplit_z > 4.0, "unsplit nodes only {unsplit_z:.2}σ off");
}

/// The strongest association with a height spread is analysed now (it was refused while
/// the cause of the disagreement was unknown), and still answers for a fixed height.
#[test]
fn strongest_association_with_a_height_spread_is_analysed() {
    use crate::channel::Environment;
    for hl in [
        HeightLaw::Uniform {
            min: 83.0,
            max: 120.0,
        },
        HeightLaw::Fixed(150.0),
    ] {
        assert!(
            strongest_spread(Environment::HighRiseUrban, hl)
                .evaluator(Analysis::Exact)
                .is_ok()
        );
    }
}

/// The channel rate against an independent threshold integral of the same coverage:
/// R = ∫ P(SINR > e^v)·σ(v) dv (x = e^v, σ the logistic function) on unit 8-point
/// panels of v from −20 (the part below is at most ln(1 + e^{−20}) < 3e-9) to the
/// route's top, where the small-x behaviour of P (a power of x) is smooth in v. Scenarios
/// from a small rate (weak transmitter, high-rise) to a large one (N = 8, suburban LoS).
#[test]
fn channel_rate_matches_a_log_threshold_integral() {
    use crate::channel::{Association, Channel, Environment, Noise};
    let cases = [
        (
            Environment::HighRiseUrban,
            1usize,
            1usize,
            None,
            Association::NearestHorizontal,
        ),
        (
            Environment::DenseUrban,
            2,
            2,
            Some(-10.0),
            Association::NearestHorizontal,
        ),
        (
            Environment::Urban,
            1,
            1,
            Some(20.0),
            Association::StrongestAverage,
        ),
        (
            Environment::Suburban,
            4,
            8,
            Some(30.0),
            Association::NearestHorizontal,
        ),
    ];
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
        let got = net.channel_ergodic_rate().unwrap();
        let top = rate_top(&net);
        let gl = GaussLegendre::new(8);
        let v_lo = -20.0;
        let panels = (f64::from(top) - v_lo).ceil() as usize;
        let nodes: Vec<(f64, f64)> = (0..panels)
            .flat_map(|i| {
                let a = v_lo + i as f64;
                gl.on(a, a + 1.0).collect::<Vec<_>>()
            })
            .collect();
        let th: Vec<f64> = nodes.iter().map(|&(v, _)| v.exp()).collect();
        let p = Prepared::new(&net).unwrap().coverage_curve(&th).unwrap();
        let want: f64 = nodes
            .iter()
            .zip(&p)
            .map(|(&(v, w), p)| w * p / (1.0 + (-v).exp()))
            .sum();
        eprintln!("{env} k={k} N={n} {p_dbm:?} {assoc:?}: route {got} vs log-threshold {want}");
        assert!(
            (got - want).abs() < 2e-5,
            "{env}, k = {k}, N = {n}: {got} vs {want}"
        );
    }
}
