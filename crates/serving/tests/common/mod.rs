//! What several test files share.

use stochgeo::{Association, Channel, Environment, Network, Noise};

/// Two Al-Hourani environments: urban with 4 antennas and noise (k = 3), high-rise urban with
/// the strongest association (k = 2), both on a 1.5 km disk.
pub(crate) fn al_hourani_networks() -> [Network; 2] {
    let noise = Noise::new(30.0, 2e9, 10e6, 7.0).unwrap();
    [
        Network::builder()
            .k(3)
            .disk(1500.0)
            .channel(
                Channel::environment(Environment::Urban)
                    .with_antennas(4)
                    .with_noise(noise),
            )
            .build()
            .unwrap(),
        Network::builder()
            .k(2)
            .disk(1500.0)
            .channel(
                Channel::environment(Environment::HighRiseUrban)
                    .with_association(Association::StrongestAverage),
            )
            .build()
            .unwrap(),
    ]
}
