//! The exact route's equivalent forms against the original channel, and its refusals.

use super::*;
use crate::channel::{Environment, Noise, Shadowing};
use crate::{Analysis, Channel};

fn urban_with_noise() -> Channel {
    Channel::environment(Environment::Urban).with_noise(Noise::new(20.0, 2e9, 10e6, 7.0).unwrap())
}

fn unsupported_reason(net: &Network) -> String {
    match net.evaluator(Analysis::Exact) {
        Err(Error::Unsupported { route, reason }) => {
            assert_eq!(route, "exact");
            reason
        }
        other => panic!("expected Unsupported, got {other:?}"),
    }
}

/// A handset at h_u: the form has the heights shifted by h_u and the user at ground level, and
/// every link's state probability and path gain agree with the original's at the same UAV.
#[test]
fn the_handset_height_is_a_shift_of_the_heights() {
    for (ch, heights) in [
        (
            Channel::paper(),
            HeightLaw::Uniform {
                min: 50.0,
                max: 300.0,
            },
        ),
        (urban_with_noise(), HeightLaw::Fixed(120.0)),
        (
            urban_with_noise(),
            HeightLaw::tabulated(vec![10.0, 100.0, 200.0], vec![1.0, 3.0, 0.5]).unwrap(),
        ),
    ] {
        let net = Network::builder()
            .heights(heights)
            .channel(ch.with_handset_height(1.5))
            .build()
            .unwrap();
        let form = exact_form(&net).unwrap();
        let f = form.as_ref();
        assert_eq!(f.channel().handset_height(), 0.0);
        let (a, b) = (net.heights().range(), f.heights().range());
        assert!((a.0 - 1.5 - b.0).abs() < 1e-12 && (a.1 - 1.5 - b.1).abs() < 1e-12);
        for &(r, h) in &[(10.0, 60.0), (700.0, 150.0), (2500.0, 290.0)] {
            for xi in 0..net.channel().state_count() {
                let (o, e) = (net.channel(), f.channel());
                assert!(
                    (o.state_probability(xi, r, h) - e.state_probability(xi, r, h - 1.5)).abs()
                        < 1e-12
                );
                let (go, ge) = (
                    o.path_gain(net.alpha(), xi, r * r, h),
                    e.path_gain(f.alpha(), xi, r * r, h - 1.5),
                );
                assert!((go / ge - 1.0).abs() < 1e-12);
            }
        }
    }
    // The paper's channel with a handset analyses as the paper's channel on shifted heights.
    let net = Network::builder()
        .channel(Channel::paper().with_handset_height(1.5))
        .build()
        .unwrap();
    assert!(exact_form(&net).unwrap().channel().is_paper());
}

/// A fixed-height 3GPP scenario becomes power-law states, by hand for UMa-AV at h = 100 m:
/// LoS α = 22/10 = 2.2, η = 28 − 20 log₁₀(4π·1e9/c) = −4.4477832; NLoS α = (46 − 7·2)/10 =
/// 3.2, η = −17.5 + 20 log₁₀(c/3e8) = −17.506011. The form's probabilities and path gains are
/// the scenario's at every r of the disk.
#[test]
fn a_fixed_height_3gpp_scenario_is_a_pair_of_power_laws() {
    let ch = Channel::aerial(AerialScenario::UmaAv).with_handset_height(1.5);
    let net = Network::builder()
        .heights(HeightLaw::Fixed(100.0))
        .channel(ch)
        .build()
        .unwrap();
    let form = exact_form(&net).unwrap();
    let Propagation::LosNlos { los, nlos, .. } = form.channel().propagation() else {
        panic!("not a LoS/NLoS form");
    };
    assert!(
        (los.alpha() - 2.2).abs() < 1e-15
            && (los.excess_loss_db() + 4.447_783_221_883_38).abs() < 1e-12
    );
    assert!(
        (nlos.alpha() - 3.2).abs() < 1e-15
            && (nlos.excess_loss_db() + 17.506_011_035_834_7).abs() < 1e-12
    );
    assert_eq!(*form.heights(), HeightLaw::Fixed(98.5));
    for r in [0.0, 30.0, 81.0, 82.0, 500.0, 2999.0] {
        for xi in 0..2 {
            let (o, e) = (net.channel(), form.channel());
            assert!(
                (o.state_probability(xi, r, 100.0) - e.state_probability(xi, r, 98.5)).abs()
                    < 1e-12,
                "r = {r}"
            );
            let (go, ge) = (
                o.path_gain(2.8, xi, r * r, 100.0),
                e.path_gain(2.8, xi, r * r, 98.5),
            );
            assert!((go / ge - 1.0).abs() < 1e-12, "r = {r}: {go} vs {ge}");
        }
    }
}

/// What the route does not know is refused, naming the option.
#[test]
fn unknown_options_are_refused_by_name() {
    let net =
        |ch: Channel, h: HeightLaw| Network::builder().heights(h).channel(ch).build().unwrap();
    let u = HeightLaw::default();
    let r = unsupported_reason(&net(
        urban_with_noise().with_shadowing(Shadowing::Constant {
            los_db: 4.0,
            nlos_db: 8.0,
        }),
        u.clone(),
    ));
    assert!(r.contains("shadowing"), "{r}");
    let r = unsupported_reason(&net(
        urban_with_noise().with_combining(Combining::NonCoherent),
        u.clone(),
    ));
    assert!(r.contains("non-coherent"), "{r}");
    let r = unsupported_reason(&net(
        urban_with_noise()
            .with_antennas(2)
            .with_interferer_gain(InterfererGain::Projection),
        u.clone(),
    ));
    assert!(
        r.contains("projection") && r.contains("N = 2") && r.contains("m = 2"),
        "{r}"
    );
    let r = unsupported_reason(&net(
        Channel::aerial(AerialScenario::UmiAv),
        HeightLaw::Uniform {
            min: 50.0,
            max: 300.0,
        },
    ));
    assert!(r.contains("fixed height"), "{r}");
    // RMa-AV NLoS at 15 m changes branch at d ≈ 40 m, inside the disk.
    let r = unsupported_reason(&net(
        Channel::aerial(AerialScenario::RmaAv),
        HeightLaw::Fixed(15.0),
    ));
    assert!(r.contains("changes branch"), "{r}");
}

/// Projection gains whose law is Gamma(m, Ω/m) exactly (one antenna, or m = 1 in every state)
/// are analysed, with the numbers of the Gamma law.
#[test]
fn exact_projection_laws_are_analysed_as_the_gamma_law() {
    let build = |ch: Channel| Network::builder().channel(ch).build().unwrap();
    for ch in [
        urban_with_noise(),
        urban_with_noise().with_antennas(4).with_fading_m(1.0, 1.0),
    ] {
        let g = build(ch.clone())
            .coverage_probability(Analysis::Exact, &[1.0])
            .unwrap();
        let p = build(ch.with_interferer_gain(InterfererGain::Projection))
            .coverage_probability(Analysis::Exact, &[1.0])
            .unwrap();
        assert_eq!(g, p);
    }
}
