//! The channel keys of the literature's models — the 3GPP TR 36.777 environments, shadowing,
//! the handset height, the combining and the interferer-gain law — through the one definition
//! of a channel's keys (`ChannelArgs`, shared by flags, the TOML `[channel]` table, study axes
//! and Python): each valid value builds the model's option, each bad one is a typed error
//! naming the key, the value and the valid set.

mod common;

use common::{run_cli, scratch, study_from};
use uavcomp::stochgeo::{
    AerialScenario, Channel, Combining, ElevationSigma, Environment, InterfererGain, Propagation,
    Shadowing,
};
use uavcomp_cli::channel_args::ChannelArgs;

/// The channel of a `[channel]` TOML table.
fn channel(toml_text: &str) -> uavcomp_cli::Result<Channel> {
    let args: ChannelArgs = toml::from_str(toml_text).expect("the table parses");
    args.channel()
}

fn error(toml_text: &str) -> String {
    match channel(toml_text) {
        Ok(c) => panic!("{toml_text}: accepted as {c:?}"),
        Err(e) => e.to_string(),
    }
}

fn assert_names(message: &str, words: &[&str]) {
    for w in words {
        assert!(message.contains(w), "'{w}' not in: {message}");
    }
}

/// Every 3GPP scenario by name, with its m keys; Al-Hourani's names unchanged.
#[test]
fn environments_name_al_hourani_and_3gpp_scenarios() {
    for s in AerialScenario::ALL {
        let ch = channel(&format!("environment = \"{s}\"")).unwrap();
        assert_eq!(ch, Channel::aerial(s));
        let ch = channel(&format!("environment = \"{s}\"\nm_los = 3.0\nm_nlos = 1.5")).unwrap();
        assert_eq!(ch, Channel::aerial(s).with_fading_m(3.0, 1.5));
    }
    assert_eq!(
        channel("environment = \"urban\"").unwrap(),
        Channel::environment(Environment::Urban)
    );
    let e = error("environment = \"uma\"");
    assert_names(
        &e,
        &[
            "channel.environment",
            "'uma'",
            "urban",
            "uma-av",
            "umi-av",
            "rma-av",
        ],
    );
    let e = error("environment = \"umi-av\"\nalpha_los = 2.5");
    assert_names(&e, &["channel.alpha_los", "2.5", "umi-av", "Al-Hourani"]);
}

/// Shadowing: on takes σ from the environment's source (the GLOBECOM 2014 fits at the
/// carrier, TR 36.777 Table B-3), `shadowing_db` a constant σ; off, or σ without a place to
/// go, is refused.
#[test]
fn shadowing_keys_select_the_sources_sigma_or_a_constant() {
    let (los, nlos) = Environment::Urban.shadowing_at(2e9).unwrap();
    assert_eq!(
        channel("environment = \"urban\"\nshadowing = \"on\"").unwrap(),
        Channel::environment(Environment::Urban).with_shadowing(Shadowing::Elevation { los, nlos })
    );
    let (l58, n58) = Environment::Urban.shadowing_at(5.8e9).unwrap();
    let at58 = channel("environment = \"urban\"\nshadowing = \"on\"\nfrequency_ghz = 5.8").unwrap();
    assert_eq!(
        at58.shadowing(),
        Shadowing::Elevation {
            los: l58,
            nlos: n58
        }
    );
    assert_ne!(l58, los, "the fit follows the carrier");
    assert_eq!(
        channel("environment = \"uma-av\"\nshadowing = \"on\"")
            .unwrap()
            .shadowing(),
        Shadowing::Aerial
    );
    assert_eq!(
        channel("shadowing_db = 4.0").unwrap(),
        Channel::paper().with_shadowing(Shadowing::Constant {
            los_db: 4.0,
            nlos_db: 4.0
        })
    );
    assert_eq!(
        channel("environment = \"suburban\"\nshadowing_db = 3.0\nshadowing_nlos_db = 8.0")
            .unwrap()
            .shadowing(),
        Shadowing::Constant {
            los_db: 3.0,
            nlos_db: 8.0
        }
    );
    assert!(channel("shadowing = \"off\"").unwrap().is_paper());
    for (text, words) in [
        (
            "shadowing = \"yes\"",
            vec!["channel.shadowing", "'yes'", "on or off"],
        ),
        (
            "shadowing = \"on\"",
            vec!["channel.shadowing", "single-state", "shadowing_db"],
        ),
        (
            "shadowing = \"off\"\nshadowing_db = 3.0",
            vec!["channel.shadowing_db", "3", "off"],
        ),
        ("shadowing_db = 61.0", vec!["shadowing", "61", "[0, 60] dB"]),
        ("shadowing_db = -1.0", vec!["shadowing", "-1", "[0, 60] dB"]),
        (
            "environment = \"urban\"\nshadowing_nlos_db = 6.0",
            vec!["channel.shadowing_nlos_db", "6", "shadowing_db"],
        ),
        (
            "shadowing_db = 2.0\nshadowing_nlos_db = 6.0",
            vec!["channel.shadowing_nlos_db", "LoS/NLoS"],
        ),
        (
            "environment = \"urban\"\nshadowing = \"on\"\nfrequency_ghz = 28.0",
            vec!["channel.shadowing", "frequency", "2.8e10"],
        ),
    ] {
        assert_names(&error(text), &words);
    }
    // A fit built by hand equals the key's (one source of the numbers).
    let fit = ElevationSigma::new(los.a_db(), los.b_per_deg()).unwrap();
    assert_eq!(fit, los);
}

/// The handset height, the combining and the interferer gain by name, and their refusals.
#[test]
fn handset_combining_and_interferer_gain_keys() {
    let ch = channel(
        "environment = \"urban\"\nhandset_height_m = 1.5\ncombining = \"non-coherent\"\n\
         interferer_gain = \"projection\"\nantennas = 4",
    )
    .unwrap();
    assert_eq!(
        ch,
        Channel::environment(Environment::Urban)
            .with_handset_height(1.5)
            .with_combining(Combining::NonCoherent)
            .with_interferer_gain(InterfererGain::Projection)
            .with_antennas(4)
    );
    assert!(
        channel("combining = \"coherent\"\ninterferer_gain = \"gamma\"")
            .unwrap()
            .is_paper()
    );
    assert!(matches!(
        channel("environment = \"umi-av\"\nhandset_height_m = 10.0")
            .unwrap()
            .propagation(),
        Propagation::Aerial { .. }
    ));
    for (text, words) in [
        (
            "combining = \"joint\"",
            vec!["channel.combining", "'joint'", "coherent, non-coherent"],
        ),
        (
            "interferer_gain = \"rayleigh\"",
            vec!["channel.interferer_gain", "'rayleigh'", "gamma, projection"],
        ),
        (
            "handset_height_m = -1.0",
            vec!["handset height", "-1", "[0, 100] m"],
        ),
        (
            "handset_height_m = 150.0",
            vec!["handset height", "150", "[0, 100] m"],
        ),
        (
            "environment = \"umi-av\"\nhandset_height_m = 12.0",
            vec!["handset height", "12", "10 m (UMi-AV)"],
        ),
    ] {
        assert_names(&error(text), &words);
    }
}

/// The flags reach the same keys (clap's names): a bad value exits 2 with the key's error; a
/// 3GPP scenario with a handset and non-coherent CoMP is simulated, the analysis' refusal noted.
#[test]
fn flags_reach_the_keys() {
    for (flag, value, words) in [
        ("--combining", "joint", vec!["channel.combining", "joint"]),
        (
            "--interferer-gain",
            "x",
            vec!["channel.interferer_gain", "'x'"],
        ),
        ("--shadowing", "maybe", vec!["channel.shadowing", "'maybe'"]),
        ("--shadowing-db", "70", vec!["shadowing", "70"]),
        ("--handset-height-m", "-2", vec!["handset height", "-2"]),
        (
            "--environment",
            "rma",
            vec!["channel.environment", "rma-av"],
        ),
    ] {
        let (code, _, err) = run_cli(&["eval", flag, value, "--drops", "50"]);
        assert_eq!(code, Some(2), "{flag} {value}: {err}");
        assert_names(&err, &words);
    }
    let (code, out, err) = run_cli(&[
        "eval",
        "--environment",
        "uma-av",
        "--height",
        "100",
        "--radius",
        "1000",
        "--handset-height-m",
        "1.5",
        "--combining",
        "non-coherent",
        "--drops",
        "200",
    ]);
    assert_eq!(code, Some(0), "{out}\n{err}");
    // The simulation answers; the analysis' refusal is a note naming the option.
    assert!(out.contains("simulation"), "{out}");
    assert!(
        format!("{out}{err}").contains("non-coherent combining"),
        "{out}\n{err}"
    );
}

/// The new keys as study axes: `channel.combining` and `channel.handset_height_m` sweep the
/// network's channel like the same key in `[fixed.channel]`.
#[test]
fn new_keys_sweep_as_study_axes() {
    let dir = scratch("channel-keys-axes");
    let text = "
[fixed]
radius = 1500.0
drops = 256
seed = 3
thresholds_db = [0.0]
[fixed.channel]
environment = \"urban\"
[[axis]]
name = \"channel.combining\"
values = [\"coherent\", \"non-coherent\"]
[[axis]]
name = \"channel.handset_height_m\"
values = [0.0, 1.5]
[outputs]
analysis = []
plots = false
";
    let study = study_from(&dir, text).unwrap();
    let channels: Vec<Channel> = study
        .points()
        .iter()
        .map(|p| p.scenario.network().channel().clone())
        .collect();
    assert_eq!(channels.len(), 4);
    let urban = Channel::environment(Environment::Urban);
    for c in [Combining::Coherent, Combining::NonCoherent] {
        for h in [0.0, 1.5] {
            let want = urban.clone().with_combining(c).with_handset_height(h);
            assert!(channels.contains(&want), "{want:?} not among {channels:?}");
        }
    }
    let bad = text.replace("\"non-coherent\"", "\"incoherent\"");
    let d = scratch("channel-keys-axes-bad");
    let e = study_from(&d, &bad).unwrap_err().to_string();
    assert_names(&e, &["combining", "'incoherent'"]);
}
