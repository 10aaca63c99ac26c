//! The Slurm scripts as written (no cluster needed; `slurm.rs` submits them to a real one): the
//! study copied into its folder when they are written, the tasks reading that copy; each task's
//! threads from `$SLURM_CPUS_PER_TASK`; every path quoted (sbatch's own quoting on `#SBATCH`
//! lines, the shell's in commands); a warning when there are more tasks than units of work; the
//! missing shards listed with the command that submits them, without submitting.

mod common;

use common::{SMALL_STUDY, run_bounded, scratch, text, uavcomp};
use std::path::Path;
use std::time::Duration;

const LIMIT: Duration = Duration::from_mins(5);

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn scripts(plan: &Path, out: &Path, extra: &[&str]) -> (Option<i32>, String, String) {
    let o = run_bounded(
        uavcomp()
            .args([
                "study",
                s(plan),
                "--out",
                s(out),
                "--slurm",
                "--exe",
                "uavcomp",
            ])
            .args(extra),
        LIMIT,
    );
    let (a, b) = text(&o);
    (o.status.code(), a, b)
}

#[test]
fn the_scripts_run_the_folders_copy_of_the_study_with_the_tasks_cpus() {
    let d = scratch("scripts");
    let plan = d.join("plan.toml");
    std::fs::write(&plan, SMALL_STUDY).unwrap();
    let out = d.join("out");
    let (code, stdout, err) = scripts(
        &plan,
        &out,
        &[
            "--shards",
            "5",
            "--threads",
            "3",
            "--time",
            "00:10:00",
            "--partition",
            "debug",
        ],
    );
    assert_eq!(code, Some(0), "{err}");
    let a = std::fs::read_to_string(out.join("slurm/array.sbatch")).unwrap();
    let copy = out.join("study.toml");
    for want in [
        "--array=0-4".to_string(),
        "--cpus-per-task=3".into(),
        "--time=00:10:00".into(),
        "--partition=debug".into(),
        "--shard \"$SLURM_ARRAY_TASK_ID/5\"".into(),
        format!("study '{}' --out '{}'", copy.display(), out.display()),
        format!("#SBATCH --output=\"{}/slurm/shard-%a.out\"", out.display()),
    ] {
        assert!(a.contains(&want), "{want} not in\n{a}");
    }
    // The task's threads come from its allocation, not from the machine that wrote the script.
    let exec = a.lines().find(|l| l.starts_with("exec")).unwrap();
    assert!(!exec.contains("--threads"), "{exec}");
    let m = std::fs::read_to_string(out.join("slurm/merge.sbatch")).unwrap();
    assert!(
        m.contains(&format!(
            "merge --out '{}' '{}/parts'",
            out.display(),
            out.display()
        )),
        "{m}"
    );
    assert!(
        m.contains(&format!(
            "#SBATCH --output=\"{}/slurm/merge.out\"",
            out.display()
        )),
        "{m}"
    );
    // The printed submit line quotes its paths.
    assert!(
        stdout.contains(&format!("'{}'", out.join("slurm/array.sbatch").display())),
        "{stdout}"
    );
    // The copy is the canonical study: editing the plan after submission changes nothing the
    // tasks read, and a task run with the copy is this study.
    let canonical = common::study_from(&d, SMALL_STUDY).unwrap();
    assert_eq!(
        std::fs::read_to_string(&copy).unwrap(),
        canonical.canonical()
    );
    std::fs::write(&plan, SMALL_STUDY.replace("seed = 7", "seed = 8")).unwrap();
    let o = run_bounded(
        uavcomp().env("SLURM_CPUS_PER_TASK", "2").args([
            "study",
            s(&copy),
            "--out",
            s(&out),
            "--shard",
            "0/5",
            "--quiet",
        ]),
        LIMIT,
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o).1);
    // Without --threads: one CPU per task.
    let (code, _, err) = scripts(&copy, &out, &[]);
    assert_eq!(code, Some(0), "{err}");
    let a = std::fs::read_to_string(out.join("slurm/array.sbatch")).unwrap();
    assert!(a.contains("--cpus-per-task=1\n"), "{a}");
    // Bad options are refused.
    for bad in [
        &["--shards", "0"][..],
        &["--time", "soon"],
        &["--partition", "a b"],
        &["--threads", "0"],
    ] {
        let (code, _, err) = scripts(&plan, &d.join("bad"), bad);
        assert_eq!(code, Some(2), "{bad:?}: {err}");
    }
}

#[test]
fn a_tasks_threads_default_to_its_slurm_allocation() {
    let d = scratch("scripts-cpus");
    let plan = d.join("plan.toml");
    std::fs::write(&plan, SMALL_STUDY).unwrap();
    for (v, words) in [
        ("many", &["SLURM_CPUS_PER_TASK", "'many'"][..]),
        ("5000", &["threads", "5000"][..]),
    ] {
        let o = run_bounded(
            uavcomp().env("SLURM_CPUS_PER_TASK", v).args([
                "study",
                s(&plan),
                "--out",
                s(&d.join("out")),
                "--shard",
                "0/4",
            ]),
            LIMIT,
        );
        let err = text(&o).1;
        assert_eq!(o.status.code(), Some(2), "{v}: {err}");
        for w in words {
            assert!(err.contains(w), "{v}: {w} not in {err}");
        }
    }
    // --threads wins over the variable.
    let o = run_bounded(
        uavcomp()
            .env("SLURM_CPUS_PER_TASK", "many")
            .args([
                "study",
                s(&plan),
                "--out",
                s(&d.join("out")),
                "--shard",
                "0/4",
            ])
            .args(["--threads", "1", "--quiet"]),
        LIMIT,
    );
    assert_eq!(o.status.code(), Some(0), "{}", text(&o).1);
}

#[test]
fn paths_with_spaces_quotes_and_percent_signs_are_quoted_for_sbatch_and_the_shell() {
    let d = scratch("scripts-quoting");
    let plan = d.join("plan.toml");
    std::fs::write(&plan, SMALL_STUDY).unwrap();
    let out = d.join("a b'c%d\"e");
    let (code, stdout, err) = scripts(&plan, &out, &[]);
    assert_eq!(code, Some(0), "{err}");
    let a = std::fs::read_to_string(out.join("slurm/array.sbatch")).unwrap();
    let sbatch_dir = out
        .display()
        .to_string()
        .replace('"', "\\\"")
        .replace('%', "%%");
    assert!(
        a.contains(&format!(
            "#SBATCH --output=\"{sbatch_dir}/slurm/shard-%a.out\""
        )),
        "{a}"
    );
    let shell_dir = out.display().to_string().replace('\'', "'\\''");
    assert!(a.contains(&format!("--out '{shell_dir}'")), "{a}");
    assert!(
        stdout.contains(&format!("'{shell_dir}/slurm/array.sbatch'")),
        "{stdout}"
    );
}

#[test]
fn more_shards_than_units_warn_and_resume_lists_the_missing_shards_without_submitting() {
    let d = scratch("scripts-resume");
    let plan = d.join("plan.toml");
    std::fs::write(&plan, SMALL_STUDY).unwrap();
    let out = d.join("out");
    // 8 points × 2 chunks = 16 units.
    let (code, _, err) = scripts(&plan, &out, &["--shards", "100"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(
        err.contains("warning") && err.contains("16 units") && err.contains("84"),
        "{err}"
    );
    let (_, _, err) = scripts(&plan, &out, &["--shards", "16"]);
    assert!(!err.contains("warning"), "{err}");
    // Shards 0 and 2 of 4 done by hand; --resume without --submit names 1 and 3.
    for i in ["0/4", "2/4"] {
        let o = run_bounded(
            uavcomp().args(["study", s(&plan), "--out", s(&out), "--shard", i, "--quiet"]),
            LIMIT,
        );
        assert_eq!(o.status.code(), Some(0), "{}", text(&o).1);
    }
    let (code, stdout, err) = scripts(&plan, &out, &["--shards", "4", "--resume"]);
    assert_eq!(code, Some(0), "{err}");
    assert!(stdout.contains("missing shards: 1,3 (of 4)"), "{stdout}");
    assert!(
        stdout.contains("sbatch --parsable --array=1,3 '"),
        "{stdout}"
    );
}
