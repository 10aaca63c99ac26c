//! Helpers of the cli tests: the built binary with a time bound, scratch folders, small studies.
#![allow(dead_code, unreachable_pub)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};
use uavcomp_cli::study::{RunOptions, Shard, Study, run_study};

/// The `uavcomp` binary built for these tests.
pub fn uavcomp() -> Command {
    Command::new(env!("CARGO_BIN_EXE_uavcomp"))
}

/// The binary under test where the installed program matters (the Slurm test): `$UAVCOMP_CLI`
/// if set (`.ci/run` sets it to the `cargo install`ed binary), else the one built for these
/// tests. A set but missing path is an error, never a silent fallback.
pub fn uavcomp_installed() -> Command {
    match std::env::var_os("UAVCOMP_CLI") {
        Some(p) => {
            let p = PathBuf::from(p);
            assert!(p.is_file(), "UAVCOMP_CLI = {} is not a file", p.display());
            eprintln!("testing the installed binary {}", p.display());
            Command::new(p)
        }
        None => uavcomp(),
    }
}

/// A fresh scratch folder under the target's tmp dir.
pub fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("cli")
        .join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `cmd` to completion within `limit` (killed and reported past it).
pub fn run_bounded(cmd: &mut Command, limit: Duration) -> Output {
    let what = format!("{cmd:?}");
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let t0 = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            return child.wait_with_output().unwrap();
        }
        if t0.elapsed() > limit {
            let _ = child.kill();
            let out = child.wait_with_output().unwrap();
            panic!(
                "{what} still running after {limit:?} (killed); stderr: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// A small 3-axis study: 2 × 2 × 2 = 8 points of 2 chunks each (4096 + 50 drops), the paper's
/// analysis (fast) and simulation with rate.
pub const SMALL_STUDY: &str = r#"
[fixed]
radius = 1500.0
drops = 4146
seed = 7
thresholds_db = [-5.0, 0.0, 5.0]

[[axis]]
name = "alpha"
values = [2.5, 3.5]

[[axis]]
name = "lambda"
range = { from = 8.0, to = 16.0, steps = 2, log = true }

[[axis]]
name = "k"
values = [1, 2]

[outputs]
analysis = ["paper"]
"#;

/// The final files of a study folder (the default plots included: they are drawn from the
/// CSVs, so they too must be the same bytes for any shard layout).
pub const FINAL: [&str; 7] = [
    "coverage.csv",
    "rate.csv",
    "meta.json",
    "coverage.png",
    "coverage.svg",
    "rate.png",
    "rate.svg",
];

/// Asserts that `a` and `b` hold byte-identical [`FINAL`] files.
pub fn assert_same_finals(a: &Path, b: &Path) {
    assert_same_files(a, b, &FINAL);
}

/// Asserts that each of `files` exists in `a` and has the same bytes in `b`.
pub fn assert_same_files(a: &Path, b: &Path, files: &[&str]) {
    for f in files {
        let x =
            std::fs::read(a.join(f)).unwrap_or_else(|_| panic!("{f} missing in {}", a.display()));
        assert!(
            x == std::fs::read(b.join(f)).unwrap_or_default(),
            "{f} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

/// Writes `text` as `plan.toml` in `dir` and reads it as a study (the way the binary does).
pub fn study_from(dir: &Path, text: &str) -> uavcomp_cli::Result<Study> {
    let plan = dir.join("plan.toml");
    std::fs::write(&plan, text).unwrap();
    Study::from_file(&plan)
}

/// Quiet run options: output folder `out`, one shard, `threads` worker threads.
pub fn run_options(out: &Path, shard: Shard, threads: usize) -> RunOptions {
    RunOptions {
        out: out.into(),
        shard,
        threads,
        quiet: true,
    }
}

/// The unsharded two-thread run of `text` in the scratch folder `name`: its output folder.
/// Callers keep it in a `OnceLock`, so each test binary computes its reference once.
pub fn reference_run(name: &str, text: &str) -> PathBuf {
    let d = scratch(name);
    let s = study_from(&d, text).unwrap();
    run_study(&s, &run_options(&d.join("out"), Shard::ALL, 2)).unwrap();
    d.join("out")
}
