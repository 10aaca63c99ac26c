//! The cli tests' one set of helpers: the binary under test with a time bound, scratch folders,
//! the small studies the tests share (with their final files), runs, shard layouts and
//! partitions of a study's units.
#![allow(dead_code, unreachable_pub)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};
use uavcomp_cli::study::{
    PARTS_DIR, RunOptions, Shard, Study, Task, compute_shard, part_files, write_part,
};

/// The binary under test: `$UAVCOMP_CLI` if set (`.ci/run` sets it to the `cargo install`ed
/// binary for the Slurm test; set it to another build to run these tests against that one),
/// else the one built for these tests. A set but missing path is an error, never a silent
/// fallback.
pub fn uavcomp() -> Command {
    match std::env::var_os("UAVCOMP_CLI") {
        Some(p) => {
            let p = PathBuf::from(p);
            assert!(p.is_file(), "UAVCOMP_CLI = {} is not a file", p.display());
            Command::new(p)
        }
        None => Command::new(env!("CARGO_BIN_EXE_uavcomp")),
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

/// stdout and stderr of a finished command, as text.
pub fn text(o: &Output) -> (String, String) {
    (
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// Runs `uavcomp ARGS` within 5 minutes: (exit code, stdout, stderr).
pub fn run_cli(args: &[&str]) -> (Option<i32>, String, String) {
    let o = run_bounded(uavcomp().args(args), Duration::from_mins(5));
    let (out, err) = text(&o);
    (o.status.code(), out, err)
}

/// `uavcomp study PLAN --out OUT --shard i/K --quiet` for each of `shards` ("0/2", …), each of
/// which must succeed.
pub fn run_shards(plan: &Path, out: &Path, shards: &[&str]) {
    for shard in shards {
        let o = run_bounded(
            uavcomp()
                .arg("study")
                .arg(plan)
                .arg("--out")
                .arg(out)
                .args(["--shard", shard, "--quiet"]),
            Duration::from_mins(5),
        );
        assert!(o.status.success(), "shard {shard}: {}", text(&o).1);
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

/// 2 α × 3 schemes on common drops (3 chunks: 2 · 4096 + 50 drops), the paper's analysis
/// (none for nearest3d2), densities on 4 bins.
pub const GROUP_STUDY: &str = r#"
[fixed]
radius = 1500.0
drops = 8242
seed = 5
thresholds_db = [-5.0, 0.0, 5.0]

[[axis]]
name = "alpha"
values = [2.5, 3.5]

[[axis]]
name = "scheme"
values = ["proposed2", "without", "nearest3d2"]
common_drops = true

[outputs]
analysis = ["paper"]

[outputs.density]
bins = 4
signal = [1e-9, 1e-3]
interference = [1e-10, 1e-3]
sir = [1e-2, 1e3]
"#;

/// The final files of [`GROUP_STUDY`].
pub const GROUP_FINAL: [&str; 9] = [
    "coverage.csv",
    "rate.csv",
    "density.csv",
    "meta.json",
    "coverage.png",
    "coverage.svg",
    "rate.png",
    "rate.svg",
    "density.png",
];

/// 2 points (α) of 3 chunks each (2 · 4096 + 50 drops), densities on 6 bins per quantity, the
/// paper's analysis (has densities) and the exact route (has none: empty cells and a note).
pub const DENSITY_STUDY: &str = r#"
[fixed]
radius = 1500.0
drops = 8242
seed = 11
scheme = "proposed2"
thresholds_db = [-5.0, 0.0, 5.0]

[[axis]]
name = "alpha"
values = [2.5, 3.5]

[outputs]
analysis = ["paper", "exact"]
rate = false

[outputs.density]
bins = 6
signal = [1e-9, 1e-3]
interference = [1e-10, 1e-3]
sir = [1e-2, 1e3]
"#;

/// The final files of [`DENSITY_STUDY`].
pub const DENSITY_FINAL: [&str; 7] = [
    "coverage.csv",
    "density.csv",
    "meta.json",
    "coverage.png",
    "coverage.svg",
    "density.png",
    "density.svg",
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

/// The whole study `s` into `out` as `uavcomp study` runs it (merged, default plots).
pub fn run_whole(s: &Study, out: &Path, threads: usize) {
    uavcomp_cli::command::run(s, &run_options(out, Shard::ALL, threads), false).unwrap();
}

/// `uavcomp merge OUT` (tables and default plots).
pub fn merge_folder(out: &Path) -> uavcomp_cli::Result<Study> {
    uavcomp_cli::command::merge_command(&[out.to_path_buf()], None).map(|(s, _, _)| s)
}

/// The unsharded two-thread run of `text` in the scratch folder `name`: its output folder.
/// Callers keep it in a `OnceLock`, so each test binary computes its reference once.
pub fn reference_run(name: &str, text: &str) -> PathBuf {
    let d = scratch(name);
    let s = study_from(&d, text).unwrap();
    run_whole(&s, &d.join("out"), 2);
    d.join("out")
}

/// Runs the `k` shards of `s` into `out` in reverse order, one thread each, then merges the
/// folder (the layout least like the unsharded run's).
pub fn run_shards_reversed(s: &Study, out: &Path, k: u64) {
    for i in (0..k).rev() {
        compute_shard(s, &run_options(out, Shard { index: i, count: k }, 1)).unwrap();
    }
    merge_folder(out).unwrap();
}

/// The number of work units (chunks) of `s`, over all its points.
pub fn total_units(s: &Study) -> u64 {
    s.points().iter().map(|p| p.units).sum()
}

/// Computes `s` as a partition of its global units into contiguous tasks cut at `cuts` (unit
/// offsets in 1..total; a cut may fall inside a point), writes each task's part into
/// `out/parts` (claiming `out` first, as a shard does), and merges the folder.
pub fn merge_partition(s: &Study, out: &Path, cuts: impl IntoIterator<Item = u64>) {
    uavcomp_cli::study::claim(s, out).unwrap();
    for t in partition(s, cuts) {
        let part = s.compute(t, &|_| {}).unwrap();
        write_part(&out.join(PARTS_DIR).join(t.file_name()), &part).unwrap();
    }
    merge_folder(out).unwrap();
}

/// The tasks of a partition of the global units of `s` cut at `cuts` (and at point ends).
pub fn partition(s: &Study, cuts: impl IntoIterator<Item = u64>) -> Vec<Task> {
    let mut offsets = vec![0u64];
    for p in s.points() {
        offsets.push(offsets.last().unwrap() + p.units);
    }
    let total = *offsets.last().unwrap();
    let mut bounds: Vec<u64> = std::iter::once(0)
        .chain(cuts.into_iter().filter(|&c| c > 0 && c < total))
        .chain(std::iter::once(total))
        .collect();
    bounds.sort_unstable();
    bounds.dedup();
    let mut tasks = Vec::new();
    for w in bounds.windows(2) {
        let mut u = w[0];
        // Split w[0]..w[1] at point boundaries: each step ends a task at a point's end or w[1].
        while u < w[1] {
            let point = offsets.iter().rposition(|&o| o <= u).unwrap();
            let end = w[1].min(offsets[point + 1]);
            tasks.push(Task {
                point,
                first: u - offsets[point],
                end: end - offsets[point],
            });
            u = end;
        }
    }
    tasks
}

/// The part files of `out`.
pub fn parts_of(out: &Path) -> Vec<PathBuf> {
    part_files(&out.join(PARTS_DIR)).unwrap()
}

/// A small deterministic generator (SplitMix64) so every run of a test throws the same values.
pub struct Gen(pub u64);

impl Gen {
    /// The next 64 random bits.
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// One of `xs`.
    pub fn pick<'a>(&mut self, xs: &[&'a str]) -> &'a str {
        xs[(self.next() % xs.len() as u64) as usize]
    }

    /// A number in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// An integer in `0..n`.
    pub fn below(&mut self, n: u64) -> u64 {
        self.next() % n.max(1)
    }
}
