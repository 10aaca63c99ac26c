//! The link model's draws against independent computations: the default laws keep the draws
//! of the Gamma model bit for bit, the MRT projection gains follow the projection law (KS
//! tests against exact CDFs and against a direct simulation of channel vectors), shadowing
//! has its state's log-normal spread, and a handset above ground enters the geometry.

use super::*;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use stochgeo::numerics::gamma_p;
use stochgeo::{AerialScenario, Environment, Shadowing};

/// Draws per distribution test.
const N: usize = 20_000;

/// The KS statistic's critical value at level 1e-3 (c(α) = √(−ln(α/2)/2) = 1.9495): one
/// sample of size n against a CDF, or two samples of sizes n and m.
fn ks_critical(n: usize, m: Option<usize>) -> f64 {
    let c = (-(0.5e-3f64).ln() / 2.0).sqrt();
    match m {
        None => c / (n as f64).sqrt(),
        Some(m) => c * ((n + m) as f64 / (n * m) as f64).sqrt(),
    }
}

/// sup |F_n − F| of a sample against a CDF.
fn ks_one(mut x: Vec<f64>, cdf: impl Fn(f64) -> f64) -> f64 {
    x.sort_by(f64::total_cmp);
    let n = x.len() as f64;
    x.iter().enumerate().fold(0.0, |d: f64, (i, &v)| {
        let f = cdf(v);
        d.max((f - i as f64 / n).abs())
            .max(((i + 1) as f64 / n - f).abs())
    })
}

/// sup |F_n − G_m| of two samples.
fn ks_two(mut a: Vec<f64>, mut b: Vec<f64>) -> f64 {
    a.sort_by(f64::total_cmp);
    b.sort_by(f64::total_cmp);
    let (mut i, mut j, mut d) = (0, 0, 0.0f64);
    while i < a.len() && j < b.len() {
        let v = a[i].min(b[j]);
        while i < a.len() && a[i] <= v {
            i += 1;
        }
        while j < b.len() && b[j] <= v {
            j += 1;
        }
        d = d.max((i as f64 / a.len() as f64 - j as f64 / b.len() as f64).abs());
    }
    d
}

fn model(ch: Channel, heights: HeightLaw) -> LinkModel {
    let net = Network::builder()
        .channel(ch)
        .heights(heights)
        .build()
        .unwrap();
    LinkModel::new(&net).unwrap()
}

/// With the defaults the link model draws exactly what the Gamma model drew: the state's
/// uniform, ‖h‖² ~ Gamma(N·m, Ω/m), |g|² ~ Gamma(m, Ω/m), in that order — re-drawn here by
/// hand from the same stream, compared bit for bit.
#[test]
fn the_default_laws_keep_the_draws_of_the_gamma_model() {
    let ch = Channel::environment(Environment::Urban).with_antennas(4);
    let lm = model(ch, HeightLaw::default());
    let (mut a, mut b) = (ChaCha8Rng::seed_from_u64(7), ChaCha8Rng::seed_from_u64(7));
    let p = stochgeo::LosProbability::environment(Environment::Urban);
    for i in 0..2000 {
        let (r, h) = (10.0 + f64::from(i), 50.0 + f64::from(i % 250));
        let link = lm.draw_link(&mut a, r * r, h);
        let x: f64 = b.random();
        let state = usize::from(x >= p.at(r, h));
        let m = if state == 0 { 2.0 } else { 1.0 };
        let serving: f64 = Gamma::new(4.0 * m, 1.0 / m).unwrap().sample(&mut b);
        let g: f64 = Gamma::new(m, 1.0 / m).unwrap().sample(&mut b);
        let eta: f64 = if state == 0 { 1.0 } else { 20.0 };
        assert_eq!(link.state, state);
        assert_eq!(link.amplitude, serving.sqrt());
        assert_eq!(link.interference_gain, g);
        let state_law = stochgeo::LinkState::new(2.0, eta, m).unwrap();
        assert_eq!(link.path_gain, state_law.path_gain(r * r + h * h));
        assert_eq!(link.shadowing, 1.0);
    }
}

/// CDF of Gamma(k, θ) for integer k: 1 − e^{−x/θ} Σ_{j<k} (x/θ)^j/j!.
fn gamma_cdf_integer(k: u32, theta: f64, x: f64) -> f64 {
    let y = x / theta;
    let (mut term, mut sum) = (1.0, 1.0);
    for j in 1..k {
        term *= y / f64::from(j);
        sum += term;
    }
    1.0 - (-y).exp() * sum
}

/// The projection gain drawn directly from channel vectors, independently of the engine: the
/// interferer's channel h and its own user's channel g as N complex entries (power Gamma(m, 1/m)
/// as a sum of m exponentials −ln U/m, phase uniform), the beam w = g/‖g‖ normalised
/// explicitly, the gain |Σ h_n·conj(w_n)|² by complex products (m integer).
fn direct_projection(rng: &mut ChaCha8Rng, n: usize, m: u32) -> f64 {
    let entry = |rng: &mut ChaCha8Rng| {
        let p: f64 = (0..m)
            .map(|_| -(1.0 - rng.random::<f64>()).ln())
            .sum::<f64>()
            / f64::from(m);
        let phi = std::f64::consts::TAU * rng.random::<f64>();
        (p.sqrt() * phi.cos(), p.sqrt() * phi.sin())
    };
    let h: Vec<(f64, f64)> = (0..n).map(|_| entry(rng)).collect();
    let g: Vec<(f64, f64)> = (0..n).map(|_| entry(rng)).collect();
    let norm = g
        .iter()
        .map(|(re, im)| re * re + im * im)
        .sum::<f64>()
        .sqrt();
    let (mut re, mut im) = (0.0, 0.0);
    for ((hr, hi), (gr, gi)) in h.iter().zip(&g) {
        let (wr, wi) = (gr / norm, -gi / norm);
        re += hr * wr - hi * wi;
        im += hr * wi + hi * wr;
    }
    re * re + im * im
}

/// The simulated MRT interferer gain against the projection law, KS at level 1e-3 for
/// N = 1, 2, 8 and m = 1, 2 (Ω = 1): where the law is Gamma(m, 1/m) exactly (N = 1, or m = 1:
/// the projection of a circularly symmetric Gaussian vector on an independent unit vector is
/// CN(0, 1)) against that CDF; otherwise against a direct simulation of the vectors. The
/// serving gain ‖h‖² against Gamma(N·m, 1/m), and the second moment against its closed form
/// E|hᴴw|⁴ = 2 − (1 − 1/m)(m + 1)/(N·m + 1) (fourth moment of a sum with independent uniform
/// phases, E Σ p_n² of the Dirichlet(m, …, m) beam powers) within 4σ. The Gamma law itself is
/// rejected at N = 8, m = 2, so the test can fail.
#[test]
fn projection_gains_follow_the_projection_law() {
    for n_ant in [1usize, 2, 8] {
        for m in [1u32, 2] {
            let ch = Channel::environment(Environment::Urban)
                .with_fading_m(f64::from(m), f64::from(m))
                .with_antennas(n_ant)
                .with_interferer_gain(InterfererGain::Projection);
            let lm = model(ch, HeightLaw::default());
            let mut rng = ChaCha8Rng::seed_from_u64(100 + n_ant as u64 * 10 + u64::from(m));
            let (serving, gains): (Vec<f64>, Vec<f64>) =
                (0..N).map(|_| lm.draw_gains(&mut rng, 0)).unzip();
            let label = format!("N = {n_ant}, m = {m}");
            let k = u32::try_from(n_ant).unwrap() * m;
            let d = ks_one(serving, |x| gamma_cdf_integer(k, 1.0 / f64::from(m), x));
            assert!(d < ks_critical(N, None), "serving {label}: D = {d}");
            let d = if n_ant == 1 || m == 1 {
                let d = ks_one(gains.clone(), |x| {
                    gamma_cdf_integer(m, 1.0 / f64::from(m), x)
                });
                assert!(d < ks_critical(N, None), "{label}: D = {d}");
                d
            } else {
                let mut r2 = ChaCha8Rng::seed_from_u64(900 + n_ant as u64);
                let direct: Vec<f64> = (0..N)
                    .map(|_| direct_projection(&mut r2, n_ant, m))
                    .collect();
                let d = ks_two(gains.clone(), direct.clone());
                assert!(d < ks_critical(N, Some(N)), "{label}: D = {d}");
                if n_ant == 8 {
                    let gamma: Vec<f64> = (0..N)
                        .map(|_| Gamma::new(2.0, 0.5).unwrap().sample(&mut r2))
                        .collect();
                    let dg = ks_two(gamma, direct);
                    assert!(
                        dg > 3.0 * ks_critical(N, Some(N)),
                        "Gamma(2) not rejected: {dg}"
                    );
                }
                d
            };
            let mf = f64::from(m);
            let want = 2.0 - (1.0 - 1.0 / mf) * (mf + 1.0) / (n_ant as f64 * mf + 1.0);
            let sq: Vec<f64> = gains.iter().map(|g| g * g).collect();
            let mean = sq.iter().sum::<f64>() / N as f64;
            let var = sq.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / (N - 1) as f64;
            let z = (mean - want) / (var / N as f64).sqrt();
            assert!(
                z.abs() < 4.0,
                "{label}: E g² = {mean} vs {want} (z = {z}, D = {d})"
            );
        }
    }
}

/// Φ(x), the standard normal CDF, from the regularized incomplete gamma:
/// erf(y) = P(1/2, y²).
fn normal_cdf(x: f64) -> f64 {
    0.5 * (1.0 + x.signum() * gamma_p(0.5, x * x / 2.0))
}

/// Shadowing's simulated spread: X = −10 log₁₀(factor) per link is N(0, σ_ξ²) with the
/// state's σ — constant (4 and 8 dB), Al-Hourani's σ(θ) and the 3GPP σ(h) at a geometry —
/// by KS against the normal CDF and the sample standard deviation within 4 standard errors
/// (σ/√(2n)); the link's path gain is the geometric one times the factor.
#[test]
fn shadowing_has_the_states_log_normal_spread() {
    let (los, nlos) = Environment::Urban.shadowing_at(2e9).unwrap();
    let cases = [
        (
            Channel::environment(Environment::Urban).with_shadowing(Shadowing::Constant {
                los_db: 4.0,
                nlos_db: 8.0,
            }),
            HeightLaw::default(),
            (300.0, 100.0),
        ),
        (
            Channel::environment(Environment::Urban)
                .with_shadowing(Shadowing::Elevation { los, nlos }),
            HeightLaw::default(),
            (100.0, 100.0),
        ),
        (
            Channel::aerial(AerialScenario::UmaAv).with_shadowing(Shadowing::Aerial),
            HeightLaw::Fixed(60.0),
            (400.0, 60.0),
        ),
    ];
    for (ci, (ch, heights, (r, h))) in cases.into_iter().enumerate() {
        let lm = model(ch.clone(), heights);
        let mut rng = ChaCha8Rng::seed_from_u64(40 + ci as u64);
        for state in 0..2 {
            let sigma = ch.shadowing_db(state, r, h);
            assert!(sigma > 0.5, "case {ci}: σ = {sigma}");
            let x: Vec<f64> = (0..N)
                .map(|_| {
                    let link = lm.draw_state_link(&mut rng, state, r * r, h);
                    let geo = lm.path_gain(state, r * r, h);
                    assert!((link.path_gain / (geo * link.shadowing) - 1.0).abs() < 1e-15);
                    -10.0 * link.shadowing.log10()
                })
                .collect();
            let mean = x.iter().sum::<f64>() / N as f64;
            let sd = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (N - 1) as f64).sqrt();
            assert!(
                mean.abs() < 4.0 * sigma / (N as f64).sqrt(),
                "case {ci}/{state}: mean {mean}"
            );
            assert!(
                (sd - sigma).abs() < 4.0 * sigma / (2.0 * N as f64).sqrt(),
                "case {ci}/{state}: sd {sd} vs σ {sigma}"
            );
            let d = ks_one(x, |v| normal_cdf(v / sigma));
            assert!(d < ks_critical(N, None), "case {ci}/{state}: D = {d}");
        }
    }
}

/// A 1.5 m handset against the direct geometry: every drawn link's path gain is
/// 10^{−η_ξ/10}·(r² + (h − 1.5)²)^{−α_ξ/2}, and the LoS frequency is P_LoS(atan((h − 1.5)/r))
/// within 4σ (binomial), at a geometry where the handset moves P_LoS visibly (r = 20 m,
/// h = 11.5 m: θ = 26.6° with the handset, 29.9° without; P_LoS 0.611 against 0.728).
#[test]
fn a_handset_above_ground_enters_the_drawn_links() {
    let ch = Channel::environment(Environment::Urban).with_handset_height(1.5);
    let lm = model(
        ch,
        HeightLaw::Uniform {
            min: 10.0,
            max: 300.0,
        },
    );
    let (r, h) = (20.0, 11.5);
    let p = stochgeo::LosProbability::environment(Environment::Urban).at(r, h - 1.5);
    let p_ground = stochgeo::LosProbability::environment(Environment::Urban).at(r, h);
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut los = 0usize;
    for _ in 0..N {
        let link = lm.draw_link(&mut rng, r * r, h);
        let eta: f64 = if link.state == 0 { 1.0 } else { 20.0 };
        let want = 10f64.powf(-eta / 10.0) / (r * r + (h - 1.5) * (h - 1.5));
        assert!((link.path_gain / want - 1.0).abs() < 1e-14);
        los += usize::from(link.state == 0);
    }
    let sd = (p * (1.0 - p) / N as f64).sqrt();
    let f = los as f64 / N as f64;
    assert!((f - p).abs() < 4.0 * sd, "LoS frequency {f} vs {p}");
    assert!(
        (p_ground - p).abs() > 8.0 * sd,
        "the geometry must tell the handset apart"
    );
}

/// The continued drop leaves the drop's own points untouched and adds a PPP on the annulus:
/// the added count has the Poisson mean and variance u_to − λπR² within 4σ, every added point
/// lies in the annulus, and the drop stays sorted by u.
#[test]
fn drop_beyond_adds_a_poisson_annulus_and_keeps_the_drop() {
    let net = Network::builder().disk(500.0).build().unwrap();
    let m = LinkModel::new(&net).unwrap();
    let u_max = net.mean_count();
    let u_to = 4.0 * u_max;
    let (mut rng, mut again) = (ChaCha8Rng::seed_from_u64(5), ChaCha8Rng::seed_from_u64(5));
    let (mut d, mut plain) = (Realisation::new(), Realisation::new());
    let runs = 2000;
    let (mut s, mut s2) = (0.0, 0.0);
    for _ in 0..runs {
        m.drop(&mut rng, &mut d);
        m.drop(&mut again, &mut plain);
        let n0 = d.uavs().len();
        assert_eq!(d.uavs(), plain.uavs());
        m.drop_beyond(&mut rng, u_to, &mut d).unwrap();
        m.drop_beyond(&mut again, u_to, &mut plain).unwrap();
        let added = &d.uavs()[n0..];
        assert!(added.iter().all(|x| x.u > u_max && x.u <= u_to));
        assert!(d.uavs().windows(2).all(|w| w[0].u <= w[1].u) && d.sorted);
        let c = added.len() as f64;
        s += c;
        s2 += c * c;
    }
    let mean = s / f64::from(runs);
    let var = s2 / f64::from(runs) - mean * mean;
    let lam = u_to - u_max;
    let sigma = (lam / f64::from(runs)).sqrt();
    assert!((mean - lam).abs() < 4.0 * sigma, "{mean} vs {lam}");
    assert!((var / lam - 1.0).abs() < 0.15, "variance {var} vs {lam}");
    assert!(m.drop_beyond(&mut rng, f64::NAN, &mut d).is_err());
    assert!(m.drop_beyond(&mut rng, 2e6, &mut d).is_err());
    let n = d.uavs().len();
    m.drop_beyond(&mut rng, 0.5 * u_max, &mut d).unwrap();
    assert_eq!(d.uavs().len(), n);
}
