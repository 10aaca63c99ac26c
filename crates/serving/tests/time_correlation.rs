//! The simulated links over time against the model they implement: the fading the tracking
//! leader sees has the model's autocorrelation ρ^{2j} (ρ = J₀(2π f_D Δt)) at three lags, and a
//! user at rest sees held links.
#![allow(missing_docs)]

use montecarlo::stats::Mean;
use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use stochgeo::{Channel, Environment, Network};
use uavcomp_serving::links::SPEED_OF_LIGHT;
use uavcomp_serving::{Fading, Motion, ServingConfig, Strategy, simulate_drop};

/// The leader's serving power gain along the simulated trajectories: with the user at the
/// speed that makes 2π f_D Δt = 0.5 (J₀(0.5) = 0.938469807240813, mpmath), its autocorrelation
/// at lags 1, 5 and 20 output steps is ρ^{2j} = J₀(0.5)^{2j} within 4σ — estimated as the mean
/// over drops of Σ_t (X_t − μ)(X_{t+j} − μ)/σ² with the gain law's exact μ = NΩ, σ² = NΩ²/m —
/// for m = 2 (the paper's) and m = 0.7 with 3 antennas (shape 2.1).
#[test]
fn leader_fading_autocorrelation_matches_the_model_at_three_lags() {
    let (fc, dt) = (2e9, 0.02);
    let speed = 0.5 * SPEED_OF_LIGHT / (std::f64::consts::TAU * fc * dt);
    let rho2: f64 = 0.938_469_807_240_813_f64.powi(2);
    let lags = [1usize, 5, 20];
    let nets = [
        (Network::builder().disk(1000.0).build().unwrap(), 2.0, 1.0),
        (
            Network::builder()
                .disk(1000.0)
                .nakagami(0.7, 1.0)
                .channel(Channel::paper().with_antennas(3))
                .build()
                .unwrap(),
            0.7,
            3.0,
        ),
    ];
    for (net, m, antennas) in nets {
        let cfg = ServingConfig::builder(net)
            .motion(Motion::Straight { speed })
            .horizon(4.0)
            .output_interval(dt)
            .fading(Fading::GaussMarkov { carrier_hz: fc })
            .build()
            .unwrap();
        let r2 = cfg.power_correlation().unwrap();
        assert!((r2 - rho2).abs() < 1e-14, "{r2} vs {rho2}");
        let (mu, var) = (antennas, antennas / m);
        let mut acf = vec![Mean::default(); lags.len()];
        let mut rng = ChaCha8Rng::seed_from_u64(31);
        for _ in 0..600 {
            let d = simulate_drop(&cfg, 0, &mut rng).unwrap();
            let x = &d.leader_gain;
            assert_eq!(x.len(), cfg.times().len());
            for (a, &j) in acf.iter_mut().zip(&lags) {
                let n = x.len() - j;
                let s: f64 = (0..n).map(|t| (x[t] - mu) * (x[t + j] - mu)).sum();
                a.add(s / (n as f64 * var));
            }
        }
        for (a, &j) in acf.iter().zip(&lags) {
            let (got, ci) = a.estimate("acf").unwrap();
            let want = rho2.powi(j as i32);
            assert!(
                (got - want).abs() < 4.0 * ci / 1.96,
                "m = {m}, N = {antennas}, lag {j}: {got} ± {ci} vs {want}"
            );
        }
    }
}

/// A user at rest sees held links (ρ = J₀(0) = 1, no displacement for the blockage): with
/// correlated fading and spatially consistent states every strategy's SINR is the same at
/// every output time after the first (bit for bit), and the first — the engine's drop, whose
/// path gains come from u = λπr² rather than from positions — equal to rounding, for the
/// paper's channel and an urban LoS/NLoS channel.
#[test]
fn a_user_at_rest_sees_held_links() {
    let nets = [
        Network::builder().build().unwrap(),
        Network::builder()
            .disk(1500.0)
            .channel(Channel::environment(Environment::Urban))
            .build()
            .unwrap(),
    ];
    for net in nets {
        let cfg = ServingConfig::builder(net)
            .motion(Motion::Static)
            .horizon(2.0)
            .output_interval(0.25)
            .build()
            .unwrap();
        assert_eq!(cfg.power_correlation(), Some(1.0));
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        for _ in 0..30 {
            let d = simulate_drop(&cfg, 0, &mut rng).unwrap();
            for s in Strategy::ALL {
                let x = &d.sir[s as usize];
                assert!(x[1..].iter().all(|v| v == &x[1]), "{s:?}: {x:?}");
                assert!((x[0] - x[1]).abs() <= 1e-12 * x[1], "{s:?}: {x:?}");
            }
        }
    }
}
