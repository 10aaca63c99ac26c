//! The speed of a design (see docs/performance.md, "design"): a one-variable height
//! optimisation and a two-variable (height, λ) design under a coverage constraint, both with an
//! Al-Hourani LoS/NLoS channel and noise (the exact channel route), on one thread.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::time::Duration;
use stochgeo::{Analysis, Channel, Environment, Network, Noise};
use uavcomp_design::{Constraint, Objective, Options, Parameter, Problem, Variable, optimize};

/// Urban, k = 1, λ = 4 /km², the link budget at `p_dbm` dBm (2 GHz, 10 MHz, NF 7 dB).
fn urban(p_dbm: f64) -> Network {
    Network::builder()
        .k(1)
        .density_per_km2(4.0)
        .channel(
            Channel::environment(Environment::Urban)
                .with_noise(Noise::new(p_dbm, 2e9, 10e6, 7.0).unwrap()),
        )
        .build()
        .unwrap()
}

fn bench(c: &mut Criterion) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let height = Problem::new(
        urban(20.0),
        Analysis::Exact,
        vec![Variable::new(Parameter::Height, 10.0, 600.0, false).unwrap()],
        Objective::Coverage { threshold_db: 0.0 },
        vec![],
    )
    .unwrap();
    // The design of the environments test: the least density for which some height gives
    // P(SINR > 0 dB) >= 0.36 at 0 dBm.
    let design = Problem::new(
        urban(0.0),
        Analysis::Exact,
        vec![
            Variable::new(Parameter::Height, 20.0, 400.0, false).unwrap(),
            Variable::new(Parameter::Lambda, 0.5, 16.0, true).unwrap(),
        ],
        Objective::MinimiseLambda,
        vec![Constraint::Coverage {
            threshold_db: 0.0,
            at_least: 0.36,
        }],
    )
    .unwrap();
    let mut g = c.benchmark_group("design");
    g.sample_size(10).warm_up_time(Duration::from_secs(1));
    g.measurement_time(Duration::from_secs(20));
    g.bench_function("height_urban_1_thread", |b| {
        b.iter(|| pool.install(|| optimize(&height, &Options::default(), None).unwrap()));
    });
    g.measurement_time(Duration::from_mins(2));
    g.bench_function("height_lambda_constrained_urban_1_thread", |b| {
        b.iter(|| pool.install(|| optimize(&design, &Options::default(), None).unwrap()));
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
