//! Unit tests of `channel` (a sibling file: the module itself holds no test code).

use super::*;

#[test]
fn sigmoid_limits_and_table_interpolation() {
    let p = LosProbability::environment(Environment::Urban);
    // θ = a: 1/(1 + a).
    assert!((p.at_angle_deg(9.61) - 1.0 / 10.61).abs() < 1e-15);
    assert!(p.at_angle_deg(90.0) > 0.99 && p.at_angle_deg(0.0) < 0.2);
    let t = LosProbability::Table {
        angles_deg: vec![0.0, 30.0, 90.0],
        probability: vec![0.0, 0.6, 1.0],
    };
    t.validate().unwrap();
    assert!((t.at_angle_deg(15.0) - 0.3).abs() < 1e-15);
    assert!((t.at_angle_deg(60.0) - 0.8).abs() < 1e-15);
    // θ = 45° at r = h.
    assert!((t.at(100.0, 100.0) - (0.6 + 0.4 * 0.25)).abs() < 1e-12);
    let bad = LosProbability::Table {
        angles_deg: vec![0.0, 0.0],
        probability: vec![0.0, 1.0],
    };
    assert!(bad.validate().is_err());
}

/// The link budget against hand arithmetic: −174 + 70 + 7 = −97 dBm at 10 MHz, NF 7 dB;
/// FSPL(1 m) at 2 GHz = 20 log₁₀(4π·2e9/c) = 38.468 dB.
#[test]
fn noise_budget() {
    let n = Noise::new(30.0, 2e9, 10e6, 7.0).unwrap();
    assert!((n.noise_power_dbm() + 97.0).abs() < 1e-12);
    assert!((n.reference_loss_db() - 38.4683).abs() < 1e-3);
    let want = 10f64.powf((-97.0 - 30.0 + n.reference_loss_db()) / 10.0);
    assert!((n.normalized_power() / want - 1.0).abs() < 1e-12);
    assert!(Noise::new(30.0, -1.0, 1e6, 7.0).is_err());
    let e = Noise::new(30.0, 2e9, 0.0, 7.0).unwrap_err().to_string();
    assert!(e.contains("bandwidth"), "{e}");
}

#[test]
fn validation_names_the_parameter() {
    let e = Channel::paper()
        .with_antennas(0)
        .validate()
        .unwrap_err()
        .to_string();
    assert!(e.contains("antennas"), "{e}");
    // α = 2 (the presets) is fine on a disk, not on the plane (the network's check).
    let ch = Channel::environment(Environment::Urban);
    assert!(ch.validate().is_ok());
    let on = |r: crate::Region| {
        crate::Network::builder()
            .region(r)
            .channel(ch.clone())
            .build()
    };
    assert!(on(crate::Region::Disk { radius: 1e3 }).is_ok());
    let e = on(crate::Region::Plane).unwrap_err().to_string();
    assert!(e.contains("infinite plane"), "{e}");
    assert_eq!(ch.states(2.8, 2.0).len(), 2);
    assert_eq!(Channel::paper().states(2.8, 2.0)[0].alpha(), 2.8);
    let p = ch.state_probability(0, 100.0, 100.0);
    assert!(p > 0.0 && p < 1.0);
    assert!((ch.state_probability(1, 100.0, 100.0) - (1.0 - p)).abs() < 1e-15);
    assert_eq!(Channel::paper().state_probability(0, 1.0, 1.0), 1.0);
    assert_eq!(Channel::paper().state_probability(1, 1.0, 1.0), 0.0);
    assert!(LinkState::new(2.0, -51.0, 1.0).is_err());
    assert!(LinkState::new(2.0, -4.45, 1.0).is_ok());
    assert!("urban".parse::<Environment>().unwrap() == Environment::Urban);
    assert!("rural".parse::<Environment>().is_err());
    assert_eq!(
        "strongest".parse::<Association>().unwrap(),
        Association::StrongestAverage
    );
}

#[test]
fn serde_round_trip_validates() {
    let ch = Channel::environment(Environment::DenseUrban)
        .with_noise(Noise::new(20.0, 2e9, 1e6, 5.0).unwrap())
        .with_antennas(3);
    let s = serde_json::to_string(&ch).unwrap();
    let back: Channel = serde_json::from_str(&s).unwrap();
    assert_eq!(back, ch);
    let bad = s.replace("\"bandwidth_hz\":1000000.0", "\"bandwidth_hz\":-1.0");
    assert!(serde_json::from_str::<Channel>(&bad).is_err());
}

/// Independent check against the literature: Al-Hourani, Kandeepan & Lardner (2014) show
/// that the altitude maximising the single-UAV, noise-limited coverage radius sits at an
/// elevation angle θ_opt = atan(h/R) that depends on the environment only (their Eq. (12)
/// and Fig. 3), and report θ_opt = 20.34°, 42.44°, 54.62°, 75.52° for suburban, urban, dense
/// urban and high-rise urban. Here the radius comes from the mean path loss
/// ([`Channel::coverage_radius`], bisection) and the altitude from a golden-section search,
/// for two maximum path losses (the angle must not depend on it) at 2 GHz. Tolerance
/// 0.01° (the reported angles have two decimals; we get them to ~0.001°).
#[test]
fn optimal_elevation_angle_matches_al_hourani_2014() {
    let noise = Noise::new(30.0, 2e9, 1e6, 0.0).unwrap();
    for env in Environment::ALL {
        let ch = Channel::environment(env).with_noise(noise);
        for pl_max in [100.0, 110.0] {
            let (h, r) = ch.optimal_altitude(pl_max).unwrap();
            let theta = h.atan2(r).to_degrees();
            let want = env.reported_optimal_elevation_deg();
            eprintln!("{env}: PL {pl_max} dB: h = {h:.1} m, R = {r:.1} m, θ = {theta:.3}°");
            assert!(
                (theta - want).abs() < 0.01,
                "{env}, {pl_max} dB: {theta} vs {want}"
            );
            // The radius really is the largest: a finer scan around h cannot beat it.
            for f in [0.9, 0.97, 1.03, 1.1] {
                assert!(ch.coverage_radius(h * f, pl_max).unwrap() <= r * (1.0 + 1e-9));
            }
        }
    }
}
