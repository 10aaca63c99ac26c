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

/// `schemes` on `net`, the proposed scheme also at k = 2 when `with_k2`, on common drops.
fn members(net: &Network, schemes: &[Scheme], with_k2: bool) -> Vec<(Network, Scheme)> {
    let mut m: Vec<(Network, Scheme)> = schemes.iter().map(|&s| (net.clone(), s)).collect();
    if with_k2 {
        m.push((net.to_builder().k(2).build().unwrap(), Scheme::Proposed));
    }
    m
}

#[test]
fn byte_identical_for_1_2_8_threads() {
    let net = Network::builder().build().unwrap();
    for (schemes, with_k2) in [
        (vec![Scheme::Proposed], false),
        (
            vec![
                Scheme::Proposed,
                Scheme::Conventional { n: 2 },
                Scheme::DelaunayTriangle,
            ],
            false,
        ),
        // The all-scheme kernel drop (no Delaunay triangle): Fig. 9's schemes and more.
        (
            vec![
                Scheme::Proposed,
                Scheme::WithoutComp,
                Scheme::Conventional { n: 1 },
                Scheme::Conventional { n: 4 },
                Scheme::Nearest3d { n: 3 },
            ],
            true,
        ),
    ] {
        let cfg = RunConfig::common_drops(
            members(&net, &schemes, with_k2),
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
        Scheme::Proposed,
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
    for k in [2, 4] {
        for s in [
            Scheme::Proposed,
            Scheme::WithoutComp,
            Scheme::Conventional { n: 3 },
            Scheme::Nearest3d { n: 1 },
            Scheme::DelaunayTriangle,
        ] {
            assert_eq!(Scheme::parse_for(&s.name(k), k).unwrap(), s);
        }
    }
    assert!(Scheme::parse_for("conventional0", 4).is_err());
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

/// λ = 0.1 /km² on the 3 km disk: μ = λπR² ≈ 2.83 UAVs a drop, so P(N = 0) ≈ 0.059 (short for
/// every scheme) and P(N = 1) ≈ 0.167 (no interferer for the scheme without CoMP).
fn sparse() -> Network {
    Network::builder().density_per_km2(0.1).build().unwrap()
}

/// |a − b| within 4σ of binomial proportions (σ from the pooled p, floored at one count).
fn within_4_sigma(a: f64, na: u64, b: f64, nb: u64, what: &str) {
    let p = (a * na as f64 + b * nb as f64) / (na + nb) as f64;
    let p = p.clamp(1.0 / (na + nb) as f64, 1.0 - 1.0 / (na + nb) as f64);
    let sigma = (p * (1.0 - p) * (1.0 / na as f64 + 1.0 / nb as f64)).sqrt();
    assert!(
        (a - b).abs() < 4.0 * sigma,
        "{what}: {a} vs {b} (σ = {sigma:.2e})"
    );
}

#[test]
fn sparse_network_fast_path_agrees_with_the_full_drop_and_the_poisson_law() {
    // Fails on the old engine: the fast path's empty interference sum was −0.0 (SIR = −∞, not
    // covered) and short drops were left out of the coverage denominator.
    let net = sparse();
    let th = vec![-10.0, 0.0, 5.0, 200.0];
    let drops = 40_000;
    let fast = &run(
        &RunConfig::new(net.clone(), vec![Scheme::WithoutComp], th.clone(), drops, 3).unwrap(),
        &|_, _| {},
    )
    .unwrap()[0];
    // A second scheme takes the all-scheme kernel drop for the same law, the Delaunay triangle
    // as a third the full ordered drop.
    let kernel = &run(
        &RunConfig::new(
            net.clone(),
            vec![Scheme::WithoutComp, Scheme::Nearest3d { n: 1 }],
            th.clone(),
            drops,
            5,
        )
        .unwrap(),
        &|_, _| {},
    )
    .unwrap()[0];
    let full = &run(
        &RunConfig::new(
            net.clone(),
            vec![
                Scheme::WithoutComp,
                Scheme::Nearest3d { n: 1 },
                Scheme::DelaunayTriangle,
            ],
            th.clone(),
            drops,
            4,
        )
        .unwrap(),
        &|_, _| {},
    )
    .unwrap()[0];
    for e in [fast, kernel, full] {
        assert_eq!(e.drops(), drops);
        // Short drops: N = 0, P = e^{−μ}.
        let (short, _) = e.short_fraction().unwrap();
        within_4_sigma(
            short,
            drops,
            net.at_most_probability(0),
            u64::MAX / 2,
            "P(N = 0)",
        );
        // No interferer: N = 1; such drops are covered even at 200 dB, and only they.
        let p_one = net.at_most_probability(1) - net.at_most_probability(0);
        let free = e.interference_free_drops() as f64 / drops as f64;
        within_4_sigma(free, drops, p_one, u64::MAX / 2, "P(N = 1)");
        let cov = e.coverage().unwrap();
        assert_eq!(e.covered()[3], e.interference_free_drops());
        assert!(cov.windows(2).all(|w| w[1].p <= w[0].p));
        assert!(cov.iter().all(|c| c.p.is_finite() && c.ci95.is_finite()));
        // P(N <= 1) ≈ 0.23 > 1e-6: no rate, a typed error instead of +inf or NaN.
        let err = e.rate().unwrap_err().to_string();
        assert!(err.contains("P(N <= 1)"), "{err}");
    }
    for other in [kernel, full] {
        for (a, b) in fast
            .coverage()
            .unwrap()
            .iter()
            .zip(other.coverage().unwrap())
        {
            within_4_sigma(a.p, drops, b.p, drops, &format!("{} dB", a.threshold_db));
        }
    }
}

/// The all-scheme kernel drop (the annulus beyond the K nearest from Philox words in f32, the
/// ranked schemes selected over both parts) against the full ordered drop (every UAV in f64
/// from ChaCha8, rankings by sort): every scheme's coverage within 4σ, on the paper's network
/// and on a sparse one (drops with fewer UAVs than the largest set), for m = 2 and m = 1.
#[test]
fn kernel_drop_agrees_with_the_full_ordered_drop_for_every_scheme() {
    let schemes = vec![
        Scheme::Proposed,
        Scheme::WithoutComp,
        Scheme::Conventional { n: 1 },
        Scheme::Conventional { n: 2 },
        Scheme::Conventional { n: 4 },
        Scheme::Nearest3d { n: 1 },
        Scheme::Nearest3d { n: 4 },
    ];
    let th = vec![-5.0, 0.0, 5.0, 10.0];
    let paper = Network::builder().build().unwrap();
    let rayleigh = paper.to_builder().nakagami(1.0, 1.0).build().unwrap();
    let sparse = Network::builder().density_per_km2(0.3).build().unwrap();
    let drops = 30_000;
    for net in [paper, rayleigh, sparse] {
        let kernel = run(
            &RunConfig::common_drops(members(&net, &schemes, true), th.clone(), drops, 21).unwrap(),
            &|_, _| {},
        )
        .unwrap();
        let mut with_delaunay = members(&net, &schemes, true);
        with_delaunay.push((net.clone(), Scheme::DelaunayTriangle));
        let full = run(
            &RunConfig::common_drops(with_delaunay, th.clone(), drops, 22).unwrap(),
            &|_, _| {},
        )
        .unwrap();
        for (k, f) in kernel.iter().zip(&full) {
            assert_eq!(k.drops(), drops);
            for (a, b) in k.coverage().unwrap().iter().zip(f.coverage().unwrap()) {
                within_4_sigma(
                    a.p,
                    drops,
                    b.p,
                    drops,
                    &format!("{} at {} dB", k.name(), a.threshold_db),
                );
            }
        }
    }
}

#[test]
fn all_short_drops_give_errors_or_finite_numbers_never_nan() {
    // λ = 0.001 /km²: μ ≈ 0.028, nearly every drop holds fewer than 4 UAVs.
    let net = Network::builder().density_per_km2(0.001).build().unwrap();
    for schemes in [
        vec![Scheme::Proposed],
        vec![Scheme::Proposed, Scheme::DelaunayTriangle],
    ] {
        let cfg = RunConfig::new(net.clone(), schemes, vec![0.0], 5_000, 1).unwrap();
        for e in run(&cfg, &|_, _| {}).unwrap() {
            let c = e.coverage().unwrap()[0];
            assert!(
                c.p.is_finite() && c.ci95.is_finite() && c.p <= 1e-3,
                "{c:?}"
            );
            assert!(e.short_drops() >= 4_990);
            assert!(e.rate().is_err());
            if e.served_drops() < 2 {
                assert!(e.signal_mean().is_err() && e.interference_mean().is_err());
            }
        }
    }
}

#[test]
fn bounds_are_typed_errors_naming_the_limit() {
    let net = Network::builder().build().unwrap();
    let new = |net: Network, th: Vec<f64>, drops: u64| {
        RunConfig::new(net, vec![Scheme::Proposed], th, drops, 1)
    };
    // R = 1e6 m (the model's largest disk) at 16 /km² is ≈ 5e7 UAVs a drop: a valid network
    // that the engine refuses to simulate.
    let huge = net.to_builder().disk(1e6).build().unwrap();
    let msg = new(huge, vec![0.0], 10).unwrap_err().to_string();
    assert!(
        msg.contains("MAX_MEAN_UAVS") && msg.contains("1e6"),
        "{msg}"
    );
    for t in [f64::NAN, f64::INFINITY, 200.5, -1e9] {
        let msg = new(net.clone(), vec![t], 10).unwrap_err().to_string();
        assert!(msg.contains("threshold") && msg.contains("200"), "{msg}");
    }
    assert!(new(net.clone(), vec![-200.0, 200.0], 10).is_ok());
    assert!(new(net.clone(), vec![0.0; 10_001], 10).is_err());
    assert!(new(net.clone(), vec![0.0], 0).is_err());
    assert!(new(net.clone(), vec![0.0], (1 << 53) + 1).is_err());
    let cfg = new(net.clone(), vec![0.0], 10).unwrap();
    for bins in [
        [(0.0, 1.0, 10), (1e-3, 1.0, 10), (1e-3, 1.0, 10)],
        [(1e-3, 1.0, 10), (1.0, 1.0, 10), (1e-3, 1.0, 10)],
        [(1e-3, 1.0, 10), (1e-3, 1.0, 10), (1e-3, 1.0, 0)],
        [(1e-3, f64::NAN, 10), (1e-3, 1.0, 10), (1e-3, 1.0, 10)],
    ] {
        assert!(cfg.clone().with_histograms(bins).is_err(), "{bins:?}");
    }
    let big_n = RunConfig::new(
        net,
        vec![Scheme::Conventional { n: 1025 }],
        vec![0.0],
        10,
        1,
    );
    assert!(big_n.unwrap_err().to_string().contains("MAX_COMP_SIZE"));
    assert_eq!(
        Scheme::parse_for("nearest3d2", 4).unwrap(),
        Scheme::Nearest3d { n: 2 }
    );
    assert!(Scheme::parse_for("nearest3d0", 4).is_err());
    assert_eq!(Scheme::Conventional { n: 3 }.to_string(), "conventional3");
}

/// A common-drops run takes networks that differ only in k; anything else is refused, and each
/// member's estimate carries its own k (the proposed scheme's set size).
#[test]
fn common_drops_members_differ_only_in_k() {
    let net = Network::builder().build().unwrap();
    let k2 = net.to_builder().k(2).build().unwrap();
    let cfg = RunConfig::common_drops(
        vec![
            (net.clone(), Scheme::Proposed),
            (k2.clone(), Scheme::Proposed),
        ],
        vec![0.0],
        100,
        1,
    )
    .unwrap();
    assert_eq!(cfg.comp_sizes(), [4, 2]);
    let out = run(&cfg, &|_, _| {}).unwrap();
    assert_eq!(
        out.iter()
            .map(|e| (e.set_size(), e.name()))
            .collect::<Vec<_>>(),
        [(4, "proposed".to_string()), (2, "proposed2".to_string())]
    );
    // Another α is another drop law: not on common drops.
    let other = k2.to_builder().alpha(3.0).build().unwrap();
    let e = RunConfig::common_drops(
        vec![(net, Scheme::Proposed), (other, Scheme::Proposed)],
        vec![0.0],
        100,
        1,
    )
    .unwrap_err();
    assert!(e.to_string().contains("differ only in k"), "{e}");
}
