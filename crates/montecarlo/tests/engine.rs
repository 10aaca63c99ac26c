//! Engine tests: determinism across thread counts, ordering of schemes, estimator sanity.
#![allow(missing_docs)]

use stochgeo::Network;
use uavcomp_montecarlo::{RunConfig, Scheme, run};

fn run_with_threads(cfg: &RunConfig, threads: usize) -> String {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let out = pool.install(|| run(cfg, &|_, _| {})).unwrap();
    serde_json::to_string(&out).unwrap()
}

#[test]
fn byte_identical_for_1_2_8_threads() {
    let net = Network::builder().build().unwrap();
    for schemes in [
        vec![Scheme::Proposed { k: 4 }],
        vec![
            Scheme::Proposed { k: 4 },
            Scheme::Conventional { n: 2 },
            Scheme::DelaunayTriangle,
        ],
    ] {
        let cfg = RunConfig::new(
            net.clone(),
            schemes,
            vec![-5.0, 0.0, 5.0],
            3 * 4096 + 17,
            42,
        )
        .unwrap()
        .with_histograms([(1e-12, 1e-4, 20), (1e-12, 1e-4, 20), (1e-3, 1e3, 20)])
        .unwrap();
        let a = run_with_threads(&cfg, 1);
        assert_eq!(a, run_with_threads(&cfg, 2));
        assert_eq!(a, run_with_threads(&cfg, 8));
    }
}

#[test]
fn coverage_decreases_and_comp_beats_no_comp_on_common_drops() {
    let net = Network::builder().build().unwrap();
    let th: Vec<f64> = (-10..=20).step_by(5).map(f64::from).collect();
    let schemes = vec![
        Scheme::Proposed { k: 4 },
        Scheme::WithoutComp,
        Scheme::Conventional { n: 4 },
        Scheme::Nearest3d { n: 4 },
        Scheme::DelaunayTriangle,
    ];
    let cfg = RunConfig::new(net, schemes, th, 20_000, 7).unwrap();
    let out = run(&cfg, &|_, _| {}).unwrap();
    for e in &out {
        assert_eq!(e.drops(), 20_000);
        let c = e.coverage().unwrap();
        assert!(c.windows(2).all(|w| w[1].p <= w[0].p));
    }
    let (prop, without) = (out[0].coverage().unwrap(), out[1].coverage().unwrap());
    for (p, w) in prop.iter().zip(&without) {
        // Strictly better wherever the no-CoMP scheme still covers anyone.
        assert!(
            p.p > w.p || (w.p == 0.0 && p.p >= 0.0),
            "{} dB: proposed {} vs without {}",
            p.threshold_db,
            p.p,
            w.p
        );
    }
    // Conventional n = 4 picks the four strongest links: it can only beat the proposed scheme.
    for (c, p) in out[2].coverage().unwrap().iter().zip(&prop) {
        assert!(c.p >= p.p);
    }
}

#[test]
fn scheme_names_round_trip_and_bad_config_is_an_error() {
    for s in [
        Scheme::Proposed { k: 4 },
        Scheme::Proposed { k: 2 },
        Scheme::WithoutComp,
        Scheme::Conventional { n: 3 },
        Scheme::Nearest3d { n: 1 },
        Scheme::DelaunayTriangle,
    ] {
        assert_eq!(Scheme::parse(&s.name()), Some(s));
    }
    assert_eq!(Scheme::parse("conventional0"), None);
    let net = Network::builder().build().unwrap();
    assert!(RunConfig::new(net.clone(), vec![], vec![0.0], 10, 1).is_err());
    assert!(
        RunConfig::new(
            net.clone(),
            vec![Scheme::WithoutComp],
            vec![f64::NAN],
            10,
            1
        )
        .is_err()
    );
    let plane = net
        .to_builder()
        .region(stochgeo::Region::Plane)
        .build()
        .unwrap();
    assert!(RunConfig::new(plane, vec![Scheme::WithoutComp], vec![0.0], 10, 1).is_err());
}
