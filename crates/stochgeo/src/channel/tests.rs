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

/// The GLOBECOM 2014 excess losses: at 2 GHz exactly Table I; at 700 MHz and 5.8 GHz the
/// source's rows; in between linear in f, by hand: urban at 1.35 GHz (t = 0.5 between 0.7 and
/// 2 GHz) η = (0.6 + 1)/2 = 0.8 dB, (17 + 20)/2 = 18.5 dB; dense urban at 3.9 GHz (t = 0.5
/// between 2 and 5.8 GHz) η = 1.7, 24.5 dB.
#[test]
fn frequency_dependent_excess_losses_interpolate_the_globecom_table() {
    for env in Environment::ALL {
        let (_, _, el, en) = env.parameters();
        assert_eq!(env.excess_losses_at(2e9).unwrap(), (el, en), "{env}");
        assert_eq!(
            Channel::environment_at(env, 2e9).unwrap(),
            Channel::environment(env),
            "{env}"
        );
    }
    assert_eq!(
        Environment::Urban.excess_losses_at(0.7e9).unwrap(),
        (0.6, 17.0)
    );
    assert_eq!(
        Environment::HighRiseUrban.excess_losses_at(5.8e9).unwrap(),
        (2.5, 41.0)
    );
    let (l, n) = Environment::Urban.excess_losses_at(1.35e9).unwrap();
    assert!((l - 0.8).abs() < 1e-12 && (n - 18.5).abs() < 1e-12);
    let (l, n) = Environment::DenseUrban.excess_losses_at(3.9e9).unwrap();
    assert!((l - 1.7).abs() < 1e-12 && (n - 24.5).abs() < 1e-12);
    let e = Environment::Urban
        .excess_losses_at(28e9)
        .unwrap_err()
        .to_string();
    assert!(e.contains("5.8e9") && e.contains("GLOBECOM"), "{e}");
}

/// Al-Hourani's elevation-dependent σ at 2 GHz, urban, by hand from `Model_Param.m` as
/// `F02_GenNTNEta.m` combines it: a_LoS = (10.9803651815938 + 10.3902827769131 +
/// 10.6686698980258)/3 = 10.679772618844234, b_LoS = −0.0491637103693624 (the 2 GHz row),
/// a_NLoS = 29.6012893742037 (the 2 GHz row), b_NLoS = mean(−0.0320418533562302,
/// −0.0355936137498955, −0.0373618665829189) = −0.03499911122968153; at θ = 45°: σ_LoS =
/// 1.1688081756, σ_NLoS = 6.1279355494 dB.
#[test]
fn elevation_shadowing_matches_the_authors_simulator_by_hand() {
    let (los, nlos) = Environment::Urban.shadowing_at(2e9).unwrap();
    assert!((los.a_db() - 10.679_772_618_844_234).abs() < 1e-12);
    assert_eq!(los.b_per_deg(), -0.049_163_710_369_362_4);
    assert_eq!(nlos.a_db(), 29.601_289_374_203_7);
    assert!((nlos.b_per_deg() + 0.034_999_111_229_681_53).abs() < 1e-15);
    assert!((los.at_deg(45.0) - 1.168_808_175_620_207_6).abs() < 1e-12);
    assert!((nlos.at_deg(45.0) - 6.127_935_549_384_881).abs() < 1e-12);
    // Through the channel: θ = atan((h − h_u)/r) = 45° at r = 100 m, h = 101.5 m, h_u = 1.5 m.
    let ch = Channel::environment(Environment::Urban)
        .with_shadowing(Shadowing::Elevation { los, nlos })
        .with_handset_height(1.5);
    assert!((ch.shadowing_db(0, 100.0, 101.5) - 1.168_808_175_620_207_6).abs() < 1e-9);
    assert!((ch.shadowing_db(1, 100.0, 101.5) - 6.127_935_549_384_881).abs() < 1e-9);
    assert_eq!(
        Channel::environment(Environment::Urban).shadowing_db(0, 1.0, 1.0),
        0.0
    );
}

/// A 1.5 m handset in the channel's geometry, against the direct calculation: urban, r = 200
/// m, h = 101.5 m: θ = atan(100/200) = 26.565051177°, P_LoS = 1/(1 + 9.61·e^{−0.16(θ − 9.61)})
/// = 0.61064017675; LoS path gain 10^{−0.1}/(200² + 100²) = 1.5886564694e-5 m⁻².
#[test]
fn a_handset_above_ground_enters_angle_and_distance() {
    let ch = Channel::environment(Environment::Urban).with_handset_height(1.5);
    assert!((ch.state_probability(0, 200.0, 101.5) - 0.610_640_176_746_366).abs() < 1e-12);
    let g = ch.path_gain(2.8, 0, 200.0 * 200.0, 101.5);
    assert!((g / 1.588_656_469_448_563e-5 - 1.0).abs() < 1e-12);
    // 3GPP: d_2D = r and h_UT = h for the probability, d_3D to the handset for the loss.
    let a = Channel::aerial(AerialScenario::UmaAv).with_handset_height(1.5);
    assert_eq!(
        a.state_probability(0, 500.0, 50.0),
        AerialScenario::UmaAv.los_probability(500.0, 50.0)
    );
    let d3 = 500f64.hypot(48.5);
    let want = 10f64.powf(-AerialScenario::UmaAv.path_loss_db(false, d3, 50.0) / 10.0);
    assert!((a.path_gain(2.8, 1, 500.0 * 500.0, 50.0) / want - 1.0).abs() < 1e-12);
    assert_eq!(a.states(2.8, 2.0).len(), 0);
    assert_eq!(a.state_count(), 2);
}

/// Every new option's range is checked with the parameter's name.
#[test]
fn new_options_are_validated() {
    let urban = Channel::environment(Environment::Urban);
    let msg = |c: &Channel| c.validate().unwrap_err().to_string();
    let e = msg(&urban.clone().with_shadowing(Shadowing::Aerial));
    assert!(e.contains("3GPP"), "{e}");
    let e = msg(&urban.clone().with_shadowing(Shadowing::Constant {
        los_db: 4.0,
        nlos_db: 61.0,
    }));
    assert!(e.contains("NLoS") && e.contains("[0, 60]"), "{e}");
    let e = msg(&urban.clone().with_handset_height(101.0));
    assert!(
        e.contains("handset height") && e.contains("[0, 100]"),
        "{e}"
    );
    let uma = Channel::aerial(AerialScenario::UmaAv);
    let e = msg(&uma.clone().with_handset_height(30.0));
    assert!(e.contains("25 m (UMa-AV)"), "{e}");
    let e = msg(&uma.clone().with_fading_m(0.4, 1.0));
    assert!(e.contains("Nakagami m"), "{e}");
    assert!(ElevationSigma::new(10.0, 0.1).is_err());
    // The checks that need the network: heights, the disk.
    let net = |c: Channel, h: crate::HeightLaw, r: f64| {
        crate::Network::builder()
            .channel(c)
            .heights(h)
            .disk(r)
            .build()
    };
    let fixed = crate::HeightLaw::Fixed(100.0);
    assert!(net(uma.clone(), fixed.clone(), 3000.0).is_ok());
    let e = net(uma.clone(), fixed.clone(), 5000.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("disk radius") && e.contains("4000 m"), "{e}");
    let e = net(
        uma.clone(),
        crate::HeightLaw::Uniform {
            min: 20.0,
            max: 300.0,
        },
        3000.0,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("UMa-AV") && e.contains("= 20"), "{e}");
    let e = net(
        urban.with_handset_height(60.0),
        crate::HeightLaw::default(),
        3000.0,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("Hmin") && e.contains("handset"), "{e}");
    assert!(
        crate::Network::builder()
            .channel(uma)
            .heights(fixed)
            .region(crate::Region::Plane)
            .build()
            .is_err()
    );
}

/// The new options serialise only where set: an Al-Hourani channel's JSON is the one it had
/// before they existed, and a channel with every option round-trips through validation.
#[test]
fn new_options_serialise_only_when_set() {
    let urban = Channel::environment(Environment::Urban);
    let json = serde_json::to_string(&urban).unwrap();
    for key in [
        "shadowing",
        "combining",
        "interferer_gain",
        "handset_height",
    ] {
        assert!(!json.contains(key), "{json}");
    }
    let all = Channel::aerial(AerialScenario::RmaAv)
        .with_shadowing(Shadowing::Aerial)
        .with_combining(Combining::NonCoherent)
        .with_interferer_gain(InterfererGain::Projection)
        .with_handset_height(1.5)
        .with_fading_m(3.0, 1.5);
    let back: Channel = serde_json::from_str(&serde_json::to_string(&all).unwrap()).unwrap();
    assert_eq!(back, all);
    assert!(back.validate().is_ok());
}
