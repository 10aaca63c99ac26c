//! The randomized cross-check of the meta distribution's second moment: over 60 random
//! scenarios (α, density, disk, heights from zero to high, integer m, threshold) the analytic
//! M_2 (`stochgeo::meta::MetaAnalysis`, the closed k = 1 form) within 4σ of the simulated one
//! (`run_meta`) and the analytic M_1 within 4σ too. The analysis answers M_2 at k = 1 with an
//! integer m on the paper's channel; at k > 1 it refuses with a typed `Unsupported`, which
//! the check asserts on the same scenarios with k = 2.

use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use stochgeo::meta::MetaAnalysis;
use stochgeo::{HeightLaw, Network};
use uavcomp_montecarlo::{MetaConfig, RunConfig, Scheme, run_meta};

#[test]
fn second_moment_of_the_analysis_matches_the_simulation_over_random_scenarios() {
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let (mut answered, mut worst_z) = (0, 0.0f64);
    for case in 0..60u64 {
        let alpha = rng.random_range(2.5..5.0);
        let m = f64::from(rng.random_range(1..=3u32));
        let density = rng.random_range(0.5..20.0);
        let heights = match case % 3 {
            0 => HeightLaw::Fixed(0.0),
            1 => HeightLaw::Fixed(rng.random_range(0.5..200.0)),
            _ => {
                let lo = rng.random_range(0.0..100.0);
                HeightLaw::Uniform {
                    min: lo,
                    max: lo + rng.random_range(1.0..200.0),
                }
            }
        };
        let th_db = rng.random_range(-10.0..10.0);
        let net = Network::builder()
            .k(1)
            .alpha(alpha)
            .nakagami(m, 1.0)
            .density_per_km2(density)
            .heights(heights)
            .disk(rng.random_range(400.0..1500.0))
            .build()
            .unwrap();
        let an = MetaAnalysis::new(&net).unwrap();
        let theta = 10f64.powf(th_db / 10.0);
        let want = an.moments(&[theta], &[1, 2]).unwrap();
        let run =
            RunConfig::new(net.clone(), vec![Scheme::Proposed], vec![th_db], 3000, case).unwrap();
        let est = run_meta(&MetaConfig::new(run, vec![0.5]).unwrap(), &|_, _| {}).unwrap();
        let got = est[0].moments().unwrap();
        for (b, w) in [(1, want[0][0]), (2, want[1][0])] {
            let g = got.iter().find(|x| x.b == b).unwrap();
            let sigma = (g.ci95 / 1.96).max(1e-9);
            let z = (g.value - w) / sigma;
            worst_z = worst_z.max(z.abs());
            assert!(
                z.abs() < 4.0,
                "case {case} (α = {alpha:.2}, m = {m}, θ = {th_db:.1} dB): M_{b} {} ± {} vs analysis {w}",
                g.value,
                g.ci95
            );
        }
        answered += 1;
        // k = 2: the analysis refuses M_2 (the copies share the inner serving UAV).
        let net2 = net.to_builder().k(2).build().unwrap();
        let e = MetaAnalysis::new(&net2).unwrap().moments(&[theta], &[2]);
        assert!(
            matches!(e, Err(stochgeo::Error::Unsupported { .. })),
            "case {case}: {e:?}"
        );
    }
    eprintln!("analysis answered M_2 in {answered} of 60 scenarios; worst |z| = {worst_z:.2}");
}
