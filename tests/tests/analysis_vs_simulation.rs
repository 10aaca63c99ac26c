//! The analysis (stochgeo) against the simulation (montecarlo): they meet only here.
#![allow(missing_docs)]

use uavcomp::montecarlo::{RunConfig, Scheme, run};
use uavcomp::stochgeo::{Analysis, HeightLaw, Network, Region, SignalFit};

fn db(x: f64) -> f64 {
    10f64.powf(x / 10.0)
}

/// Andrews–Baccelli–Ganti (2011): nearest-BS coverage with Rayleigh fading, α = 4, no noise.
fn abg(g: f64) -> f64 {
    1.0 / (1.0 + g.sqrt() * (std::f64::consts::FRAC_PI_2 - (1.0 / g.sqrt()).atan()))
}

#[test]
fn no_comp_rayleigh_matches_andrews_baccelli_ganti() {
    // λπR² = 3000 UAVs per drop on average; the scale is irrelevant with zero heights.
    let lambda = 1e-4;
    let radius = (3000.0 / (lambda * std::f64::consts::PI)).sqrt();
    let net = Network::builder()
        .density_per_m2(lambda)
        .heights(HeightLaw::Fixed(0.0))
        .alpha(4.0)
        .nakagami(1.0, 1.0)
        .k(1)
        .disk(radius)
        .build()
        .unwrap();
    let th: Vec<f64> = (-10..=20).step_by(5).map(f64::from).collect();
    let drops = 40_000;
    let cfg = RunConfig::new(
        net.clone(),
        vec![Scheme::WithoutComp],
        th.clone(),
        drops,
        11,
    )
    .unwrap();
    let est = &run(&cfg, &|_, _| {}).unwrap()[0];
    // The disk's edge is negligible: the exact route on this disk vs the plane's closed form.
    let lin: Vec<f64> = th.iter().map(|&t| db(t)).collect();
    let exact_disk = net.coverage_probability(Analysis::Exact, &lin).unwrap();
    for (c, (&g, &e)) in est
        .coverage()
        .unwrap()
        .iter()
        .zip(lin.iter().zip(&exact_disk))
    {
        let sigma = (abg(g) * (1.0 - abg(g)) / drops as f64).sqrt();
        assert!(
            (e - abg(g)).abs() < 0.25 * sigma,
            "edge effect at {} dB: {e} vs {}",
            c.threshold_db,
            abg(g)
        );
        assert!(
            (c.p - abg(g)).abs() < 4.0 * sigma,
            "{} dB: sim {} vs ABG {}",
            c.threshold_db,
            c.p,
            abg(g)
        );
    }
}

fn moments_check(net: &Network, with_companion: bool) {
    let mut schemes = vec![Scheme::Proposed];
    if with_companion {
        // A second scheme forces the full-drop path (sorted construction) instead of the fast one.
        schemes.push(Scheme::Conventional { n: 1 });
    }
    let cfg = RunConfig::new(net.clone(), schemes, vec![0.0], 60_000, 5).unwrap();
    let est = &run(&cfg, &|_, _| {}).unwrap()[0];
    let (ms, ses) = est.signal_mean().unwrap();
    let (mi, sei) = est.interference_mean().unwrap();
    let (_, second) = net.signal_moments(SignalFit::ExactMoments).unwrap();
    let (mean_i, _) = net.excluded_interference_moments().unwrap();
    assert!(
        (ms - second).abs() < 4.0 * ses,
        "E[S]: sim {ms} ± {ses} vs exact {second}"
    );
    assert!(
        (mi - mean_i).abs() < 4.0 * sei,
        "E[I]: sim {mi} ± {sei} vs exact {mean_i}"
    );
}

#[test]
fn signal_and_interference_means_match_the_exact_moments() {
    let net = Network::builder().build().unwrap();
    moments_check(&net, false);
    moments_check(&net, true);
    // Fixed height, Rayleigh: E[I] is Campbell's theorem beyond r_k on the disk.
    let fixed = Network::builder()
        .heights(HeightLaw::Fixed(120.0))
        .nakagami(1.0, 1.0)
        .build()
        .unwrap();
    moments_check(&fixed, false);
    moments_check(&fixed.to_builder().k(2).build().unwrap(), true);
}

#[test]
fn coverage_falls_as_the_disk_grows_towards_the_plane() {
    // At α = 2.8 the interference from beyond 3 km is not negligible (the paper analyses the
    // plane but simulates a 3 km disk): coverage decreases with R towards the plane's value.
    let disk = Network::builder().build().unwrap();
    let p = |net: &Network| {
        net.coverage_probability(Analysis::ConditionalGamma, &[1.0])
            .unwrap()[0]
    };
    let r3 = p(&disk);
    let r6 = p(&disk.to_builder().disk(6000.0).build().unwrap());
    let plane = p(&disk.to_builder().region(Region::Plane).build().unwrap());
    eprintln!("P(SIR > 0 dB): R = 3 km {r3:.4}, R = 6 km {r6:.4}, plane {plane:.4}");
    assert!(r3 > r6 && r6 > plane);
}

/// The exact route against `drops` simulated drops of the proposed scheme, within 4σ at every
/// threshold (σ from the exact value, floored at one count).
fn assert_exact_matches_simulation(net: Network, th: Vec<f64>, drops: u64, seed: u64) {
    let lin: Vec<f64> = th.iter().map(|&t| db(t)).collect();
    let t0 = std::time::Instant::now();
    let exact = net.coverage_probability(Analysis::Exact, &lin).unwrap();
    eprintln!("exact curve in {:.2} s", t0.elapsed().as_secs_f64());
    let cfg = RunConfig::new(net, vec![Scheme::Proposed], th, drops, seed).unwrap();
    let est = &run(&cfg, &|_, _| {}).unwrap()[0];
    let n = drops as f64;
    for (c, e) in est.coverage().unwrap().iter().zip(&exact) {
        let sigma = (e.max(1.0 / n) * (1.0 - e) / n).sqrt();
        eprintln!(
            "{} dB: sim {:.5} exact {e:.5} ({:.1}σ)",
            c.threshold_db,
            c.p,
            (c.p - e) / sigma
        );
        assert!(
            (c.p - e).abs() < 4.0 * sigma,
            "{} dB: sim {} vs exact {e}",
            c.threshold_db,
            c.p
        );
    }
}

#[test]
fn exact_route_matches_simulation_for_the_proposed_scheme() {
    // k = 4, m = 2 (the paper's setting), 200 000 drops.
    let th: Vec<f64> = (-10..=20).step_by(5).map(f64::from).collect();
    assert_exact_matches_simulation(Network::builder().build().unwrap(), th, 200_000, 21);
}

#[test]
fn exact_route_with_non_integer_fading_matches_simulation() {
    // m = 1.5 (no closed form for the Laplace derivatives), k = 2, α = 3.2.
    let net = Network::builder()
        .nakagami(1.5, 1.0)
        .k(2)
        .alpha(3.2)
        .build()
        .unwrap();
    assert_exact_matches_simulation(net, vec![-5.0, 0.0, 5.0, 10.0], 100_000, 23);
}

#[test]
fn sparse_network_without_comp_matches_the_exact_route_with_outages_and_empty_drops() {
    // λ = 0.1 /km² on the 3 km disk: P(N = 0) ≈ 0.06 (outage) and P(N = 1) ≈ 0.17 (no
    // interferer: covered at every threshold). The old engine's fast path counted the latter as
    // not covered (I = −0.0) and left the former out; both sides now follow docs/model.md.
    let net = Network::builder()
        .density_per_km2(0.1)
        .k(1)
        .build()
        .unwrap();
    let th = vec![-10.0, 0.0, 5.0, 20.0];
    let lin: Vec<f64> = th.iter().map(|&t| db(t)).collect();
    let exact = net.coverage_probability(Analysis::Exact, &lin).unwrap();
    let drops = 40_000;
    let cfg = RunConfig::new(net, vec![Scheme::WithoutComp], th, drops, 31).unwrap();
    let est = &run(&cfg, &|_, _| {}).unwrap()[0];
    let n = drops as f64;
    for (c, e) in est.coverage().unwrap().iter().zip(&exact) {
        let sigma = (e * (1.0 - e) / n).sqrt().max(1.0 / n);
        assert!(
            (c.p - e).abs() < 4.0 * sigma,
            "{} dB: sim {} vs exact {e} ({:.1}σ)",
            c.threshold_db,
            c.p,
            (c.p - e) / sigma
        );
    }
}

/// k exists once, in the network: the proposed scheme simulates the network's k, which the
/// exact analysis of the same network confirms within 4σ at k = 1, 2 and 6 (the old engine's
/// scheme carried its own k, and front ends passed the default 4 whatever the network said).
#[test]
fn the_proposed_scheme_simulates_the_networks_k() {
    let th = vec![-5.0, 0.0, 5.0];
    let lin: Vec<f64> = th.iter().map(|&t| db(t)).collect();
    let drops = 20_000;
    for (i, k) in [1usize, 2, 6].into_iter().enumerate() {
        let net = Network::builder().k(k).build().unwrap();
        let exact = net.coverage_probability(Analysis::Exact, &lin).unwrap();
        let cfg = RunConfig::new(
            net,
            vec![Scheme::Proposed],
            th.clone(),
            drops,
            70 + i as u64,
        )
        .unwrap();
        let est = &run(&cfg, &|_, _| {}).unwrap()[0];
        assert_eq!(est.set_size(), k);
        for (c, &a) in est.coverage().unwrap().iter().zip(&exact) {
            let sigma = (a.max(1e-4) * (1.0 - a).max(1e-4) / drops as f64).sqrt();
            assert!(
                (c.p - a).abs() < 4.0 * sigma,
                "k = {k}, {} dB: simulation {} vs exact {a}",
                c.threshold_db,
                c.p
            );
        }
    }
}
