//! The Al-Hourani, Kandeepan & Lardner (2014) single-UAV optimum through the design machinery:
//! maximise the coverage radius over the altitude (argmin's Brent on a log-spaced height), and
//! compare the elevation angle atan(h/R) with the independent closed condition of their
//! Eq. (12), solved here by bisection, and with the angles they report.

use stochgeo::{Analysis, Channel, Environment, Network, Noise};
use uavcomp_design::{Objective, Options, Parameter, Problem, Variable, optimize};

/// The optimal elevation θ (degrees) from the first-order condition of the radius, derived
/// independently of the library: with d = R/cos θ and PL = 20 log₁₀ d + A·P_LoS(θ) + const
/// (A = η_LoS − η_NLoS, both exponents 2), R is largest where
/// d/dθ [20 log₁₀ cos θ − A·P_LoS(θ)] = 0, i.e. (θ in degrees)
/// π/(9 ln 10)·tan θ + A·a·b·e^{−b(θ−a)}/(1 + a·e^{−b(θ−a)})² = 0 — their Eq. (12). The left
/// side is negative at small θ and +∞ at 90°: bisection on (0°, 90°), 200 halvings.
fn closed_angle(env: Environment) -> f64 {
    let (a, b, eta_los, eta_nlos) = env.parameters();
    let amp = eta_los - eta_nlos;
    let g = |t: f64| {
        let e = (-b * (t - a)).exp();
        std::f64::consts::PI / (9.0 * std::f64::consts::LN_10) * t.to_radians().tan()
            + amp * a * b * e / (1.0 + a * e).powi(2)
    };
    let (mut lo, mut hi) = (1e-6, 90.0 - 1e-9);
    assert!(g(lo) < 0.0 && g(hi) > 0.0, "{env}: no sign change");
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn single_uav_optimum_reproduces_the_reported_elevation_angles() {
    let noise = Noise::new(30.0, 2e9, 1e6, 0.0).unwrap();
    for env in Environment::ALL {
        let closed = closed_angle(env);
        let reported = env.reported_optimal_elevation_deg();
        // The closed condition and the paper's table agree to their two decimals.
        assert!(
            (closed - reported).abs() < 0.006,
            "{env}: closed {closed}° vs reported {reported}°"
        );
        let base = Network::builder()
            .channel(Channel::environment(env).with_noise(noise))
            .build()
            .unwrap();
        for pl in [100.0, 110.0, 120.0] {
            let h = Variable::new(Parameter::Height, 1.0, 1e4, true).unwrap();
            let p = Problem::new(
                base.clone(),
                Analysis::Exact,
                vec![h],
                Objective::CoverageRadius {
                    max_path_loss_db: pl,
                },
                vec![],
            )
            .unwrap();
            let o = Options {
                tolerance: 1e-9,
                scan_points: Some(33),
                ..Options::default()
            };
            let opt = optimize(&p, &o, None).unwrap();
            let (h, r) = (opt.best.x[0], opt.best.objective);
            let theta = h.atan2(r).to_degrees();
            eprintln!(
                "{env}, {pl} dB: h = {h:.2} m, R = {r:.2} m, θ = {theta:.4}° (closed {closed:.4}°, reported {reported}°), {} evaluations",
                opt.evaluations.len()
            );
            assert!(
                (theta - closed).abs() < 0.005,
                "{env} {pl} dB: {theta} vs {closed}"
            );
            assert!(
                (theta - reported).abs() < 0.01,
                "{env} {pl} dB: {theta} vs {reported}"
            );
            // The radius is the largest: the channel's own radius a little either side is not
            // larger (to the bisection's 1e-9 relative).
            for f in [0.99, 1.01] {
                let rf = base.channel().coverage_radius(h * f, pl).unwrap();
                assert!(rf <= r * (1.0 + 1e-9), "{env}: R({}) = {rf} > {r}", h * f);
            }
        }
    }
}
