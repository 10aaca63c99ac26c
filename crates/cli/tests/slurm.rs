//! A real Slurm (one node, started here as root): a small study submitted as a 4-task array
//! plus the merge job into a folder whose name holds a space gives the bytes of the local run
//! (and a resubmission reruns only the merge); then the 60-point study of
//! `docs/studies/alpha-lambda-k.toml` likewise. `#[ignore]`d on dev machines (it needs
//! root and installs packages); `.ci/run` runs it with `--ignored` and it fails, with the
//! reason, if Slurm cannot start. The binary is `$UAVCOMP_CLI` when set (`.ci/run`: the
//! `cargo install`ed one, which the submitted scripts then run on the node), else the test build.

mod common;

use common::{SMALL_STUDY, assert_same_finals, run_bounded, scratch, uavcomp};
use std::path::Path;
use std::time::Duration;
use uavcomp_cli::slurm::local::Cluster;

#[test]
#[ignore = "needs root and Debian's slurm-wlm/munge (installed if absent); run by .ci/run"]
fn a_four_task_array_and_its_merge_give_the_local_bytes() {
    let d = scratch("slurm");
    let cluster =
        Cluster::start(&d.join("cluster")).unwrap_or_else(|e| panic!("Slurm did not start: {e}"));
    let plan = d.join("plan.toml");
    std::fs::write(&plan, SMALL_STUDY).unwrap();
    let local = d.join("local");
    run_locally(&plan, &local, 1, Duration::from_mins(5));

    // A space in the folder's name: the scripts' quoting (sbatch's on #SBATCH lines, the
    // shell's in commands) is what a cluster reads.
    let out = d.join("slurm out");
    let ids = submit_four_shards(&cluster, &plan, &out, "00:10:00");
    cluster.wait_jobs(&ids, Duration::from_mins(10)).unwrap();
    let merge_log = std::fs::read_to_string(out.join("slurm/merge.out")).unwrap_or_default();
    assert!(
        out.join("coverage.csv").exists(),
        "merge produced nothing; merge.out: {merge_log}"
    );
    assert_same_finals(&local, &out);

    // Resume: with every part present, no shard is resubmitted; only the merge runs again.
    let o = run_bounded(
        uavcomp()
            .env("SLURM_CONF", cluster.conf())
            .arg("study")
            .arg(&plan)
            .arg("--out")
            .arg(&out)
            .args([
                "--slurm",
                "--submit",
                "--resume",
                "--shards",
                "4",
                "--threads",
                "1",
            ]),
        Duration::from_mins(1),
    );
    let text = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(
        o.status.success() && text.contains("array job none"),
        "{text}"
    );
    let merge_id = text.rsplit(' ').next().unwrap_or("").trim().to_string();
    cluster
        .wait_jobs(&[merge_id], Duration::from_mins(2))
        .unwrap();
    assert_same_finals(&local, &out);

    // The 3-axis study of docs/studies (α × λ × k = 60 points, two
    // analyses and 10⁵ drops each) run locally and as a 4-task array gives the same bytes.
    let big = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../docs/studies/alpha-lambda-k.toml"
    );
    let local = d.join("local-60");
    run_locally(Path::new(big), &local, 2, Duration::from_mins(20));
    let out = d.join("slurm-60");
    let ids = submit_four_shards(&cluster, Path::new(big), &out, "00:40:00");
    cluster.wait_jobs(&ids, Duration::from_mins(40)).unwrap();
    assert_same_finals(&local, &out);
    drop(cluster);
}

/// `uavcomp study PLAN --out OUT --threads N --quiet`, which must succeed within `limit`.
fn run_locally(plan: &Path, out: &Path, threads: usize, limit: Duration) {
    let o = run_bounded(
        uavcomp()
            .arg("study")
            .arg(plan)
            .arg("--out")
            .arg(out)
            .args(["--threads", &threads.to_string(), "--quiet"]),
        limit,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Submits PLAN as a 4-task array (one CPU each) plus its merge job; returns the job ids read
/// from "array job <id> (shards 0,1,2,3), merge job <id>".
fn submit_four_shards(cluster: &Cluster, plan: &Path, out: &Path, time: &str) -> Vec<String> {
    let o = run_bounded(
        uavcomp()
            .env("SLURM_CONF", cluster.conf())
            .arg("study")
            .arg(plan)
            .arg("--out")
            .arg(out)
            .args([
                "--slurm",
                "--submit",
                "--shards",
                "4",
                "--threads",
                "1",
                "--time",
                time,
            ]),
        Duration::from_mins(1),
    );
    let text = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(
        o.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let ids: Vec<String> = text
        .split(|c: char| !c.is_ascii_digit() && c != ',')
        .filter(|w| !w.is_empty() && !w.contains(','))
        .map(String::from)
        .collect();
    assert!(text.contains("shards 0,1,2,3") && ids.len() >= 2, "{text}");
    ids
}
