//! Exact merging and sharding: estimates of any partition of a run's chunks, merged in any
//! order, are bit-identical to the whole run; serialised estimates round-trip and are validated.
#![allow(missing_docs)]

use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use stochgeo::Network;
use uavcomp_montecarlo::{Estimate, RunConfig, Scheme, n_chunks, run, run_chunks};

fn config() -> RunConfig {
    // Several schemes (the full drop path), densities, and a last chunk that is not full; a
    // 1 km disk (≈ 50 UAVs a drop) keeps the test quick.
    RunConfig::new(
        Network::builder().disk(1000.0).build().unwrap(),
        vec![
            Scheme::Proposed,
            Scheme::Conventional { n: 2 },
            Scheme::DelaunayTriangle,
        ],
        vec![-5.0, 0.0, 5.0, 10.0],
        4 * 4096 + 123,
        9,
    )
    .unwrap()
    .with_histograms([(1e-12, 1e-4, 16), (1e-12, 1e-4, 16), (1e-3, 1e3, 16)])
    .unwrap()
}

fn json(e: &[Estimate]) -> String {
    serde_json::to_string(e).unwrap()
}

fn merge_all(mut parts: Vec<Vec<Estimate>>, rng: &mut ChaCha8Rng) -> Vec<Estimate> {
    // Merge a random pair until one is left: random grouping and random order.
    while parts.len() > 1 {
        let a = parts.swap_remove(rng.random_range(0..parts.len()));
        let i = rng.random_range(0..parts.len());
        for (x, y) in parts[i].iter_mut().zip(&a) {
            x.merge(y).unwrap();
        }
    }
    parts.pop().unwrap()
}

#[test]
fn any_partition_and_merge_order_gives_the_bits_of_the_whole_run() {
    let cfg = config();
    let n = n_chunks(&cfg);
    assert_eq!(n, 5);
    let whole = json(&run(&cfg, &|_, _| {}).unwrap());
    let singles: Vec<Vec<Estimate>> = (0..n)
        .map(|c| run_chunks(&cfg, c..c + 1, &|_, _| {}).unwrap())
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for trial in 0..20 {
        // Random cut points: contiguous shards as run_chunks computes them …
        let mut cuts: Vec<u64> = (1..n).filter(|_| rng.random::<bool>()).collect();
        cuts.insert(0, 0);
        cuts.push(n);
        if trial < 6 {
            let shards: Vec<Vec<Estimate>> = cuts
                .windows(2)
                .map(|w| run_chunks(&cfg, w[0]..w[1], &|_, _| {}).unwrap())
                .collect();
            assert_eq!(json(&merge_all(shards, &mut rng)), whole, "trial {trial}");
        }
        // … and arbitrary subsets of single chunks, through JSON (as shard files would).
        let parts: Vec<Vec<Estimate>> = singles
            .iter()
            .map(|p| serde_json::from_str(&json(p)).unwrap())
            .collect();
        assert_eq!(json(&merge_all(parts, &mut rng)), whole, "trial {trial}");
    }
    // The empty range is the identity.
    let mut e = run_chunks(&cfg, 3..3, &|_, _| {}).unwrap();
    assert_eq!(e[0].drops(), 0);
    assert!(e[0].coverage().is_err() && e[0].rate().is_err());
    for (x, y) in e.iter_mut().zip(&run(&cfg, &|_, _| {}).unwrap()) {
        x.merge(y).unwrap();
    }
    assert_eq!(json(&e), whole);
    // Out of range.
    #[allow(clippy::reversed_empty_ranges)]
    let ranges = [0..n + 1, 5..4];
    for r in ranges {
        let msg = run_chunks(&cfg, r, &|_, _| {}).unwrap_err().to_string();
        assert!(msg.contains("0..5"), "{msg}");
    }
}

#[test]
fn merging_different_estimates_is_an_error() {
    let net = Network::builder().build().unwrap();
    let est = |schemes: Vec<Scheme>, th: Vec<f64>, net: &Network| {
        let cfg = RunConfig::new(net.clone(), schemes, th, 100, 1).unwrap();
        run(&cfg, &|_, _| {}).unwrap().remove(0)
    };
    let p = Scheme::Proposed;
    let base = est(vec![p], vec![0.0], &net);
    let mut a = base.clone();
    // The same scheme on a network of another k is another estimate.
    let k2 = est(vec![p], vec![0.0], &net.to_builder().k(2).build().unwrap());
    let msg = a.merge(&k2).unwrap_err().to_string();
    assert!(msg.contains("schemes (proposed vs proposed2)"), "{msg}");
    for (other, what) in [
        (est(vec![Scheme::WithoutComp], vec![0.0], &net), "schemes"),
        (est(vec![p], vec![1.0], &net), "thresholds"),
        (est(vec![p], vec![0.0, 1.0], &net), "thresholds"),
        (
            est(
                vec![p],
                vec![0.0],
                &net.to_builder().disk(500.0).build().unwrap(),
            ),
            "networks",
        ),
    ] {
        let msg = a.merge(&other).unwrap_err().to_string();
        assert!(msg.contains(what), "{msg}");
        assert_eq!(a, base, "nothing merged on error");
    }
    let cfg = RunConfig::new(net, vec![p], vec![0.0], 100, 1)
        .unwrap()
        .with_histograms([(1e-12, 1e-4, 4), (1e-12, 1e-4, 4), (1e-3, 1e3, 4)])
        .unwrap();
    let h = run(&cfg, &|_, _| {}).unwrap().remove(0);
    assert!(a.merge(&h).unwrap_err().to_string().contains("histograms"));
}

#[test]
fn deserialisation_checks_every_invariant() {
    let cfg = RunConfig::new(
        Network::builder().build().unwrap(),
        vec![Scheme::Proposed],
        vec![0.0, 5.0],
        500,
        2,
    )
    .unwrap()
    .with_histograms([(1e-12, 1e-4, 4), (1e-12, 1e-4, 4), (1e-3, 1e3, 4)])
    .unwrap();
    let e = run(&cfg, &|_, _| {}).unwrap().remove(0);
    let text = serde_json::to_string(&e).unwrap();
    let back: Estimate = serde_json::from_str(&text).unwrap();
    assert_eq!(back, e);
    assert_eq!(back.rate().unwrap(), e.rate().unwrap());
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let tamper = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut w = v.clone();
        f(&mut w);
        serde_json::from_value::<Estimate>(w)
    };
    type Tamper = Box<dyn Fn(&mut serde_json::Value)>;
    let bad: Vec<(&str, Tamper)> = vec![
        (
            "count length",
            Box::new(|w| w["covered"] = serde_json::json!([1])),
        ),
        (
            "more covered than drops",
            Box::new(|w| w["covered"][0] = 501.into()),
        ),
        (
            "coverage rising with γ",
            Box::new(|w| {
                w["covered"][0] = 10.into();
                w["covered"][1] = 20.into();
            }),
        ),
        ("short > drops", Box::new(|w| w["short_drops"] = 501.into())),
        (
            "threshold",
            Box::new(|w| w["thresholds_db"][1] = 1e9.into()),
        ),
        (
            "probability",
            Box::new(|w| w["interference_free_probability"] = 2.0.into()),
        ),
        ("sum", Box::new(|w| w["sums"]["rate"] = "xyz".into())),
        (
            "histogram total",
            Box::new(|w| w["histograms"][0]["counts"][0] = 10_000.into()),
        ),
        (
            "histogram edges",
            Box::new(|w| w["histograms"][1]["edges"][2] = (-1.0).into()),
        ),
        ("unknown field", Box::new(|w| w["extra"] = 1.into())),
    ];
    for (what, f) in &bad {
        assert!(tamper(f.as_ref()).is_err(), "{what} accepted");
    }
}
