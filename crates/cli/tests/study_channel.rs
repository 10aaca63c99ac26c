//! Channel keys as study axes (`channel.<key>`): each point is the scenario whose `[channel]`
//! table holds that key's value beside the `[fixed.channel]` keys, and the CSVs' `channel`
//! column names each point's channel.

mod common;

use common::{run_options, scratch, study_from};
use uavcomp_cli::study::{Shard, run_study};

const COMMON: &str = "
[fixed]
radius = 1500.0
drops = 4096
seed = 11
thresholds_db = [-5.0, 0.0, 5.0]
[fixed.channel]
tx_power_dbm = 20.0
[outputs]
analysis = []
plots = false
";

/// A sweep over `channel.environment`: every point equals the study with that environment in
/// `[fixed.channel]` (network and simulated estimate, bit for bit), the environments differ,
/// and `coverage.csv` names each point's channel.
#[test]
fn a_channel_key_axis_sweeps_like_fixed_channels() {
    let dir = scratch("channel-axis");
    let envs = ["suburban", "high-rise-urban"];
    let swept = study_from(
        &dir,
        &format!(
            "{COMMON}\n[[axis]]\nname = \"channel.environment\"\nvalues = [\"{}\", \"{}\"]\n",
            envs[0], envs[1]
        ),
    )
    .unwrap();
    assert_eq!(swept.points().len(), 2);
    let out = dir.join("swept");
    run_study(&swept, &run_options(&out, Shard::ALL, 1)).unwrap();
    let a = uavcomp_cli::study::results(&out).unwrap().1;
    for (i, env) in envs.into_iter().enumerate() {
        let fixed_text = COMMON.replace(
            "tx_power_dbm = 20.0",
            &format!("tx_power_dbm = 20.0\nenvironment = \"{env}\""),
        );
        let d = dir.join(format!("fixed-{env}"));
        std::fs::create_dir_all(&d).unwrap();
        let fixed = study_from(&d, &fixed_text).unwrap();
        assert_eq!(
            swept.points()[i].scenario.network(),
            fixed.points()[0].scenario.network(),
            "{env}"
        );
        assert_eq!(
            swept.points()[i].scenario.params(),
            fixed.points()[0].scenario.params(),
            "{env}"
        );
        run_study(&fixed, &run_options(&d.join("out"), Shard::ALL, 1)).unwrap();
        let b = uavcomp_cli::study::results(&d.join("out")).unwrap().1;
        assert_eq!(a[i].1, b[0].1, "{env}: simulation");
    }
    // Suburban and high-rise urban LoS probabilities differ by far more than the noise.
    let cov = |i: usize| a[i].1.as_ref().unwrap().coverage().unwrap()[1];
    let (x, y) = (cov(0), cov(1));
    assert!(
        (x.p - y.p).abs() > 4.0 * (x.ci95 + y.ci95) / 1.96,
        "{x:?} {y:?}"
    );
    let mut r = csv::Reader::from_path(out.join("coverage.csv")).unwrap();
    let head = r.headers().unwrap().clone();
    let col = head.iter().position(|x| x == "channel").unwrap();
    let mut seen: Vec<String> = r
        .records()
        .map(|row| row.unwrap()[col].to_string())
        .collect();
    seen.dedup();
    assert_eq!(
        seen,
        [
            "environment=suburban;tx_power_dbm=20.0",
            "environment=high-rise-urban;tx_power_dbm=20.0"
        ]
    );
}

/// Axis names outside the scenario's keys and `channel.<key>`, unknown channel keys, and a
/// whole-table `channel` axis beside a `channel.<key>` one are typed errors before any work.
#[test]
fn bad_channel_axes_are_typed_errors() {
    let dir = scratch("channel-axis-errors");
    let with_axes = |axes: &str| {
        study_from(&dir, &format!("{COMMON}\n{axes}"))
            .map(|_| ())
            .unwrap_err()
            .to_string()
    };
    let e = with_axes("[[axis]]\nname = \"channel.bogus\"\nvalues = [1.0]\n");
    assert!(e.contains("bogus"), "{e}");
    let e = with_axes("[[axis]]\nname = \"network.alpha\"\nvalues = [3.0]\n");
    assert!(
        e.contains("network.alpha") && e.contains("channel.<key>"),
        "{e}"
    );
    let no_fixed_channel = COMMON.replace("[fixed.channel]\ntx_power_dbm = 20.0\n", "");
    let e = study_from(
        &dir,
        &format!(
            "{no_fixed_channel}\n[[axis]]\nname = \"channel.tx_power_dbm\"\nvalues = [10.0]\n\
             [[axis]]\nname = \"channel\"\nvalues = [{{environment = \"urban\"}}]\n"
        ),
    )
    .map(|_| ())
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("channel.tx_power_dbm") && e.contains("not together"),
        "{e}"
    );
    // A whole-table axis beside [fixed.channel] keys would drop them: refused, naming them.
    let e = with_axes("[[axis]]\nname = \"channel\"\nvalues = [{environment = \"urban\"}]\n");
    assert!(
        e.contains("[fixed.channel] sets tx_power_dbm = 20.0")
            && e.contains("put the fixed keys into each"),
        "{e}"
    );
    let e = with_axes("[[axis]]\nname = \"channel.environment\"\nvalues = [\"moon\"]\n");
    assert!(e.contains("point 0") && e.contains("moon"), "{e}");
}
