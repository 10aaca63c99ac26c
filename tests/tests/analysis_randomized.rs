//! The randomized cross-check of the default analysis against the simulation:
//! random scenarios (see `uavcomp_tests::random_network`), fixed seeds, each threshold within
//! 4σ + 0.003 absolute of the simulation. Sized for CI (≈ a minute on one core); the larger
//! sweep is `cargo run --release -p uavcomp-tests --example analysis_sweep`.
#![allow(missing_docs)]

use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use uavcomp_tests::{compare, random_network};

/// The absolute part of the tolerance: the exact route's own accuracy (~1e-6) is far below it;
/// it covers the binomial σ's floor at coverages near 0 and 1.
const ABS_TOL: f64 = 0.003;

#[test]
fn default_analysis_matches_simulation_on_random_scenarios() {
    let th = [-5.0, 0.0, 5.0, 10.0];
    let (mut fails, mut refused) = (Vec::new(), Vec::new());
    for i in 0..8u64 {
        let mut rng = ChaCha8Rng::seed_from_u64(77 + i);
        let net = random_network(&mut rng);
        let c = match compare(&net, &th, 12_000, 500 + i) {
            Ok(c) => c,
            Err(e) => {
                // A typed error is an allowed answer ("cannot reach the stated accuracy"), never
                // a wrong number; the sweep reports how often it happens.
                eprintln!("scenario {i}: typed error: {e}");
                refused.push(i);
                continue;
            }
        };
        eprintln!(
            "scenario {i}: α={:.2} λ={:.1} m={:.2} k={} {:?}: {} worst {:.2}σ ({:.2} s)",
            net.alpha(),
            net.lambda_per_km2(),
            net.fading().m,
            net.k(),
            net.heights(),
            c.analysis,
            c.worst_sigma(),
            c.analysis_seconds
        );
        if !c.within(4.0, ABS_TOL) {
            fails.push((i, c.points.clone()));
        }
    }
    assert!(fails.is_empty(), "{fails:?}");
    assert!(refused.len() <= 4, "too many typed errors: {refused:?}");
}
