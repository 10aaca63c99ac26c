//! Input the binary must refuse or read as its help says, each with a message that names the
//! value as given, the valid set and the file: a key swept twice or both fixed and swept,
//! unknown names, too many points, missing units, `--shard 0/1`, `--shards` without `--slurm`,
//! an empty plan, a one-step range that ignores its end, repeated axis values, missing files,
//! negative numbers on every numeric flag.

mod common;

use common::{run_cli, scratch};
use std::path::{Path, PathBuf};

/// A one-point study without simulation cost worth the name (analysis only, fast route).
const BASE: &str = r"
[fixed]
radius = 1500.0
drops = 100
seed = 1
thresholds_db = [0.0]
[outputs]
analysis = []
plots = false
";

fn plan(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `uavcomp study PLAN --out DIR/out-NAME --quiet` for `text`: (exit code, stdout, stderr).
fn study(dir: &Path, name: &str, text: &str) -> (Option<i32>, String, String) {
    let p = plan(dir, &format!("{name}.toml"), text);
    let out = dir.join(format!("out-{name}"));
    run_cli(&["study", s(&p), "--out", s(&out), "--quiet"])
}

/// Asserts exit 2 with every one of `words` in the message.
fn refused(r: &(Option<i32>, String, String), words: &[&str]) {
    assert_eq!(r.0, Some(2), "{}", r.2);
    for w in words {
        assert!(r.2.contains(w), "'{w}' not in: {}", r.2);
    }
}

#[test]
fn a_key_swept_twice_or_both_fixed_and_swept_is_refused_naming_both() {
    let d = scratch("input-keys");
    let axis =
        |name: &str, values: &str| format!("\n[[axis]]\nname = \"{name}\"\nvalues = {values}\n");
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "twice",
            format!(
                "{BASE}{}{}",
                axis("alpha", "[2.5, 3.0]"),
                axis("alpha", "[4.0]")
            ),
            vec!["axes 1 and 2", "alpha", "twice.toml"],
        ),
        (
            "fixed",
            format!(
                "{}{}",
                BASE.replace("seed = 1", "seed = 1\nalpha = 3.0"),
                axis("alpha", "[2.5, 3.5]")
            ),
            vec!["axis alpha", "[fixed] sets alpha = 3.0", "fixed.toml"],
        ),
        (
            "channel-key",
            format!(
                "{BASE}\n[fixed.channel]\nenvironment = \"urban\"\n{}",
                axis("channel.environment", "[\"suburban\", \"urban\"]")
            ),
            vec![
                "axis channel.environment",
                "[fixed.channel] sets environment = \"urban\"",
            ],
        ),
        (
            "channel-table",
            format!(
                "{BASE}\n[fixed.channel]\ntx_power_dbm = 20.0\n{}",
                axis("channel", "[{ environment = \"urban\" }, {}]")
            ),
            vec!["axis channel", "[fixed.channel] sets tx_power_dbm = 20.0"],
        ),
        (
            "alias",
            format!(
                "{}{}",
                BASE.replace("seed = 1", "seed = 1\nanalysis = \"paper\""),
                axis("variant", "[\"paper\", \"exact\"]")
            ),
            vec!["axis analysis", "[fixed] sets analysis"],
        ),
    ];
    for (name, text, words) in cases {
        let r = study(&d, name, &text);
        refused(&r, &words);
        assert!(
            !d.join(format!("out-{name}")).join("parts").exists(),
            "{name}: work done"
        );
    }
}

#[test]
fn messages_name_the_value_as_given_the_valid_set_and_the_file() {
    let d = scratch("input-messages");
    let r = study(
        &d,
        "jungle",
        &BASE.replace(
            "[outputs]",
            "[fixed.channel]\nenvironment = \"jungle\"\n[outputs]",
        ),
    );
    refused(
        &r,
        &[
            "'jungle'",
            "suburban, urban, dense-urban, high-rise-urban",
            "jungle.toml",
            "channel.environment",
        ],
    );
    // 11 × 9091 = 100 001 points: the count itself, not "more".
    let r = study(
        &d,
        "many",
        &format!(
            "{BASE}\n[[axis]]\nname = \"alpha\"\nrange = {{ from = 2.1, to = 5.0, steps = 11 }}\n\n[[axis]]\nname = \"omega\"\nrange = {{ from = 1.0, to = 2.0, steps = 9091 }}\n"
        ),
    );
    refused(&r, &["100001", "11 × 9091", "<= 100000", "many.toml"]);
    let r = study(
        &d,
        "scheme",
        &BASE.replace("seed = 1", "seed = 1\nscheme = \"bogus\""),
    );
    refused(
        &r,
        &["'bogus'", "proposed, proposed<k>, without", "scheme.toml"],
    );
    // Units not computed yet: the merge names the point and the folder it looked in.
    let p = plan(
        &d,
        "half.toml",
        &(BASE.replace("drops = 100", "drops = 8192")
            + "\n[[axis]]\nname = \"alpha\"\nvalues = [2.5, 3.5]\n"),
    );
    let out = d.join("out-half");
    common::run_shards(&p, &out, &["0/2"]);
    let r = run_cli(&["merge", s(&out.join("parts"))]);
    refused(
        &r,
        &[
            "point 1 (alpha=3.5)",
            "units 0..2 missing",
            s(&out.join("parts")),
        ],
    );
}

#[test]
fn flags_and_plans_do_what_their_help_says_or_are_refused() {
    let d = scratch("input-flags");
    let p = plan(&d, "plan.toml", BASE);
    // --shard 0/1 computes the whole study's parts and does not merge ("no merge").
    let out = d.join("out-shard01");
    let (code, stdout, err) = run_cli(&[
        "study",
        s(&p),
        "--out",
        s(&out),
        "--shard",
        "0/1",
        "--quiet",
    ]);
    assert_eq!(code, Some(0), "{err}");
    assert!(!out.join("coverage.csv").exists(), "--shard 0/1 merged");
    assert!(!common::parts_of(&out).is_empty());
    assert!(
        stdout.contains("shard 0/1") && stdout.contains("uavcomp merge"),
        "{stdout}"
    );
    // --shards without --slurm: refused, not silently ignored.
    let out = d.join("out-shards");
    let r = run_cli(&["study", s(&p), "--out", s(&out), "--shards", "4"]);
    refused(&r, &["--slurm"]);
    assert!(!out.exists());
    // An empty plan (or comments only) is refused, not a default 200 000-drop study.
    for (name, text) in [("empty", ""), ("comments", "# nothing yet\n\n")] {
        let r = study(&d, name, text);
        refused(&r, &["empty", &format!("{name}.toml")]);
    }
    // A one-step range cannot reach `to`: refused (one value is from = to).
    let range = |from: f64, to: f64| {
        format!(
            "{BASE}\n[[axis]]\nname = \"alpha\"\nrange = {{ from = {from:?}, to = {to:?}, steps = 1 }}\n"
        )
    };
    let r = study(&d, "one-step", &range(2.5, 4.0));
    refused(&r, &["from = 2.5, to = 4, steps = 1", "one-step.toml"]);
    let r = study(&d, "one-value", &range(2.5, 2.5));
    assert_eq!(r.0, Some(0), "{}", r.2);
    // Repeated values (also as written differently) would be repeated points: refused.
    for (name, values) in [("repeat", "[2.5, 3.0, 2.5]"), ("respelled", "[3, 3.0]")] {
        let r = study(
            &d,
            name,
            &format!("{BASE}\n[[axis]]\nname = \"alpha\"\nvalues = {values}\n"),
        );
        refused(&r, &["axis alpha", "twice", "each value once"]);
    }
}

#[test]
fn missing_input_files_are_bad_input_naming_the_path() {
    let d = scratch("input-missing");
    let missing = d.join("nonexistent.toml");
    let r = run_cli(&["eval", "--config", s(&missing)]);
    refused(&r, &[s(&missing)]);
    let r = run_cli(&["study", s(&missing), "--out", s(&d.join("out"))]);
    refused(&r, &[s(&missing)]);
    let r = run_cli(&["merge", s(&d.join("no-such-folder"))]);
    refused(&r, &["no-such-folder"]);
}

#[test]
fn negative_numbers_parse_for_every_numeric_flag() {
    // Each numeric flag of `eval` with -3 reaches the value's own check (a range error naming
    // the flag or the key, or for counts the value refused as a count), never clap's
    // "unexpected argument".
    let flags = [
        "alpha",
        "lambda",
        "m",
        "omega",
        "hmin",
        "hmax",
        "height",
        "radius",
        "k",
        "drops",
        "seed",
        "thresholds-db",
        "threads",
        "m-los",
        "m-nlos",
        "alpha-los",
        "alpha-nlos",
        "tx-power-dbm",
        "frequency-ghz",
        "bandwidth-mhz",
        "noise-figure-db",
        "antennas",
    ];
    for f in flags {
        let flag = format!("--{f}");
        let mut args = vec!["eval", flag.as_str(), "-3"];
        if f != "drops" {
            args.extend(["--drops", "50"]);
        }
        if f.ends_with("-los") || f.ends_with("-nlos") {
            args.extend(["--environment", "urban"]);
        }
        let (code, _, err) = run_cli(&args);
        assert!(!err.contains("unexpected argument"), "{f}: {err}");
        if f == "tx-power-dbm" || f == "thresholds-db" {
            // Valid values: the run goes on (a threshold of -3 dB, a transmit power of -3 dBm).
            assert_eq!(code, Some(0), "{f}: {err}");
        } else {
            assert_eq!(code, Some(2), "{f}: {err}");
            assert!(err.contains("-3"), "{f}: {err}");
        }
    }
}
