//! Helpers of the cli tests: the built binary with a time bound, scratch folders, small studies.
#![allow(dead_code, unreachable_pub)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};
use uavcomp_cli::study::{RunOptions, Shard, Study, Task, merge, part_files, run_study};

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

/// Runs the `k` shards of `s` into `out` in reverse order, one thread each, then merges the
/// part files in reverse order (the layout least like the unsharded run's).
pub fn run_shards_reversed(s: &Study, out: &Path, k: u64) {
    for i in (0..k).rev() {
        run_study(s, &run_options(out, Shard { index: i, count: k }, 1)).unwrap();
    }
    let mut files = part_files(&out.join("parts")).unwrap();
    files.reverse();
    merge(&files, out).unwrap();
}

/// The number of work units (chunks) of `s`, over all its points.
pub fn total_units(s: &Study) -> u64 {
    s.points().iter().map(|p| p.units).sum()
}

/// Computes `s` as a partition of its global units into contiguous tasks cut at `cuts` (unit
/// offsets in 1..total; a cut may fall inside a point), writes each task's part into
/// `out/parts`, shuffles the part files deterministically by `order` and merges them into
/// `out`.
pub fn merge_partition(s: &Study, out: &Path, cuts: impl IntoIterator<Item = u64>, order: u64) {
    // Global unit offsets of the points.
    let mut offsets = vec![0u64];
    for p in s.points() {
        offsets.push(offsets.last().unwrap() + p.units);
    }
    let total = *offsets.last().unwrap();
    let mut bounds: Vec<u64> = std::iter::once(0)
        .chain(cuts)
        .chain(std::iter::once(total))
        .collect();
    bounds.dedup();
    let mut files = Vec::new();
    for w in bounds.windows(2) {
        let mut u = w[0];
        // Split w[0]..w[1] at point boundaries: each step ends a task at a point's end or w[1].
        while u < w[1] {
            let point = offsets.iter().rposition(|&o| o <= u).unwrap();
            let end = w[1].min(offsets[point + 1]);
            let t = Task {
                point,
                first: u - offsets[point],
                end: end - offsets[point],
            };
            let part = s.compute(t, &|_| {}).unwrap();
            let f = out.join("parts").join(t.file_name());
            uavcomp_cli::write_atomic(&f, toml::to_string(&part).unwrap().as_bytes()).unwrap();
            files.push(f);
            u = end;
        }
    }
    // A deterministic shuffle from `order`.
    let n = files.len();
    for i in (1..n).rev() {
        let j = (order
            .wrapping_mul(6364136223846793005)
            .wrapping_add(i as u64)
            >> 33) as usize
            % (i + 1);
        files.swap(i, j);
    }
    merge(&files, out).unwrap();
}
