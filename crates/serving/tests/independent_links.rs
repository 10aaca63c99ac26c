//! With every time correlation switched off — fading and states redrawn independently every
//! coherence interval, the interferers on the disk centred at the user's start, hovering —
//! the serving simulation is the independent-links model, bit for bit: the drops' outcomes equal
//! those recorded from that model (`tests/data/independent_links.txt`: 3 channels × 3 motions ×
//! 4 seeds, SINR, conditional coverage, handovers, impulses, effort and leader error as f64
//! bits).
#![allow(missing_docs)]

use rand::SeedableRng;
use rand::rngs::ChaCha8Rng;
use std::fmt::Write as _;
use stochgeo::Network;
use uavcomp_serving::{Blockage, Fading, Field, Interferers, Motion, ServingConfig, simulate_drop};

mod common;

/// The paper's network (k = 4) and the two Al-Hourani environments.
fn networks() -> Vec<Network> {
    let mut v = vec![Network::builder().build().unwrap()];
    v.extend(common::al_hourani_networks());
    v
}

#[test]
fn independent_links_reproduce_the_recorded_outcomes() {
    let motions = [
        Motion::Zigzag { speed: 10.0 },
        Motion::Straight { speed: 30.0 },
        Motion::RandomWaypoint {
            speed: 15.0,
            radius: 300.0,
        },
    ];
    let want = include_str!("data/independent_links.txt");
    let mut lines = want.lines();
    let mut checked = 0;
    for (ni, net) in networks().into_iter().enumerate() {
        for (mi, m) in motions.iter().enumerate() {
            let cfg = ServingConfig::builder(net.clone())
                .motion(*m)
                .horizon(5.0)
                .output_interval(0.5)
                .fading(Fading::Block { coherence: 1.0 })
                .blockage(Blockage::Independent)
                .field(Field::StartDisk)
                .interferers(Interferers::Hover)
                .thresholds_db(vec![-5.0, 0.0, 5.0])
                .build()
                .unwrap();
            for seed in 0..4u64 {
                let draws = if seed == 0 { 3 } else { 0 };
                let d = simulate_drop(&cfg, draws, &mut ChaCha8Rng::seed_from_u64(seed)).unwrap();
                let mut got = format!(
                    "{ni} {mi} {seed} {} {} {} {} {:016x} {:016x}",
                    d.uavs,
                    d.handovers[0],
                    d.handovers[1],
                    d.impulses,
                    d.effort.to_bits(),
                    d.max_leader_error.to_bits()
                );
                for s in &d.sir {
                    for x in s {
                        write!(got, " {:016x}", x.to_bits()).unwrap();
                    }
                }
                for s in &d.conditional {
                    for row in s {
                        for x in row {
                            write!(got, " {:016x}", x.to_bits()).unwrap();
                        }
                    }
                }
                assert_eq!(
                    got,
                    lines.next().unwrap(),
                    "network {ni}, motion {mi}, seed {seed}"
                );
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 36);
    assert!(lines.next().is_none());
}
