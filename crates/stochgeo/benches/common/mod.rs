//! The named scenarios of the exact analysis' speed targets (docs/performance.md, "Exact
//! analysis: targets"), shared by `benches/targets.rs` and `examples/exact_profile.rs`.

use uavcomp_stochgeo::{Association, Channel, Environment, HeightLaw, Network, Noise};

/// The scenario names, in the benches' order.
pub(crate) const NAMES: [&str; 5] = [
    "paper_k4",
    "urban_noise_k4",
    "urban_noise_8ant_strongest_k4",
    "urban_noise_4ant_strongest_k2",
    "high_rise_noise_limited_k1",
];

/// 16 thresholds, −10…20 dB (linear).
pub(crate) fn thresholds() -> Vec<f64> {
    (0..16)
        .map(|i| 10f64.powf((-10.0 + 2.0 * f64::from(i)) / 10.0))
        .collect()
}

/// The channel figure's urban scenario: λ = 16 /km², k nearest or strongest, 3 km disk,
/// heights U(50, 300) m, 20 dBm at 2 GHz, 10 MHz, NF 7 dB; with `antennas`.
fn urban(antennas: usize, association: Association, k: usize) -> Network {
    let noise = Noise::new(20.0, 2e9, 10e6, 7.0).expect("noise");
    Network::builder()
        .k(k)
        .channel(
            Channel::environment(Environment::Urban)
                .with_noise(noise)
                .with_antennas(antennas)
                .with_association(association),
        )
        .build()
        .expect("network")
}

/// The network of scenario `name` (one of [`NAMES`]): `paper_k4` the paper's network at
/// k = 4; `high_rise_noise_limited_k1` noise-limited high-rise urban, strongest association,
/// 8 antennas, every UAV at 100 m, λ = 1 /km² on a 2 km disk, 10 dBm, k = 1 (the scenario of
/// `tests/examples/channel_discrepancy.rs`); the others [`urban`].
///
/// # Panics
/// On an unknown name.
pub(crate) fn scenario(name: &str) -> Network {
    match name {
        "paper_k4" => Network::builder().build().expect("network"),
        "urban_noise_k4" => urban(1, Association::NearestHorizontal, 4),
        "urban_noise_8ant_strongest_k4" => urban(8, Association::StrongestAverage, 4),
        "urban_noise_4ant_strongest_k2" => urban(4, Association::StrongestAverage, 2),
        "high_rise_noise_limited_k1" => Network::builder()
            .k(1)
            .heights(HeightLaw::Fixed(100.0))
            .density_per_km2(1.0)
            .disk(2000.0)
            .channel(
                Channel::environment(Environment::HighRiseUrban)
                    .with_noise(Noise::new(10.0, 2e9, 10e6, 7.0).expect("noise"))
                    .with_antennas(8)
                    .with_association(Association::StrongestAverage),
            )
            .build()
            .expect("network"),
        other => panic!("unknown scenario {other}"),
    }
}
