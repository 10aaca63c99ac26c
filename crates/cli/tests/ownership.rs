//! A study folder belongs to one study and nothing computed is lost or mixed: its identity is
//! the canonical study (comments and layout never matter, a real change is refused before any
//! work, naming what differs); `merge --out` refuses another study's folder; of two studies
//! started at once into one folder the second refuses at once; a part changed after it was
//! written is named and refused; `merge DIR` takes the study folder, and `plot` on a folder not
//! merged yet says how to merge it. All through the binary, as a person runs it.

mod common;

use common::{SMALL_STUDY, run_bounded, run_cli, scratch, text, uavcomp};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

const LIMIT: Duration = Duration::from_mins(5);

/// A 4-point study with 2 chunks per point (fast: no analysis but the paper's).
const STUDY: &str = r#"
# a comment
[fixed]
radius = 1500.0
drops = 4146
seed = 3
thresholds_db = [-5.0, 0.0]

[[axis]]
name = "alpha"
values = [2.5, 3.5]

[[axis]]
name = "k"
values = [1, 2]

[outputs]
analysis = ["paper"]
plots = false
"#;

/// The same study written differently: other comments, key order, number spellings, integers
/// where the key is a float.
const STUDY_REWRITTEN: &str = r#"
[outputs]
plots = false
analysis = ["paper"]   # the fast one

[fixed]
thresholds_db = [-5, 0.0]
seed = 3
drops = 4146
radius = 1.5e3

[[axis]]
name = "alpha"
values = [2.50, 35e-1]

[[axis]]
name = "k"
values = [1, 2]
"#;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The tables of a study folder.
const TABLES: [&str; 3] = ["coverage.csv", "rate.csv", "meta.json"];

fn tables(dir: &Path) -> Vec<Vec<u8>> {
    TABLES
        .iter()
        .map(|f| std::fs::read(dir.join(f)).unwrap_or_default())
        .collect()
}

/// The part files of a folder with their modification times.
fn part_stamps(out: &Path) -> Vec<(PathBuf, std::time::SystemTime)> {
    common::parts_of(out)
        .into_iter()
        .map(|p| {
            let t = std::fs::metadata(&p).unwrap().modified().unwrap();
            (p, t)
        })
        .collect()
}

/// The clean run of `STUDY`, once per test binary.
fn clean() -> &'static PathBuf {
    static R: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    R.get_or_init(|| {
        let d = scratch("own-clean");
        let plan = write(&d, "plan.toml", STUDY);
        let out = d.join("out");
        let (code, _, err) = run_cli(&["study", s(&plan), "--out", s(&out), "--quiet"]);
        assert_eq!(code, Some(0), "{err}");
        out
    })
}

#[test]
fn comments_and_layout_never_matter_and_a_real_change_is_refused_before_any_work() {
    let d = scratch("own-identity");
    let plan = write(&d, "plan.toml", STUDY);
    let out = d.join("out");
    // Half the work, as a killed run leaves it.
    common::run_shards(&plan, &out, &["0/2"]);
    let before = part_stamps(&out);
    assert!(!before.is_empty());
    // The same study rewritten (comments, order, spellings): it resumes and finishes with the
    // bytes of a clean run, the parts already there untouched.
    let rewritten = write(&d, "plan.toml", STUDY_REWRITTEN);
    let (code, _, err) = run_cli(&["study", s(&rewritten), "--out", s(&out), "--quiet"]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(tables(&out), tables(clean()));
    for (p, t) in &before {
        assert_eq!(std::fs::metadata(p).unwrap().modified().unwrap(), *t);
    }
    // A real change (the drops): refused before any work, naming the key and both values.
    let changed = write(
        &d,
        "plan.toml",
        &STUDY.replace("drops = 4146", "drops = 5000"),
    );
    let stamps = part_stamps(&out);
    let t0 = Instant::now();
    let (code, _, err) = run_cli(&["study", s(&changed), "--out", s(&out), "--quiet"]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("fixed.drops") && err.contains("5000") && err.contains("4146"),
        "{err}"
    );
    assert!(
        err.contains(s(&out)) && err.contains("nothing was computed"),
        "{err}"
    );
    assert_eq!(part_stamps(&out), stamps, "parts were written or removed");
    assert_eq!(tables(&out), tables(clean()));
    assert!(t0.elapsed() < Duration::from_secs(30));
}

#[test]
fn merge_out_refuses_a_folder_of_another_study() {
    let d = scratch("own-merge-out");
    let b = d.join("b");
    let plan = write(&d, "a.toml", STUDY);
    let (code, _, err) = run_cli(&["study", s(&plan), "--out", s(&b), "--quiet"]);
    assert_eq!(code, Some(0), "{err}");
    let held = tables(&b);
    // Another study's parts, merged into b.
    let other = write(&d, "other.toml", &STUDY.replace("seed = 3", "seed = 4"));
    let c = d.join("c");
    common::run_shards(&other, &c, &["0/2", "1/2"]);
    let (code, _, err) = run_cli(&["merge", s(&c.join("parts")), "--out", s(&b)]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("another study") && err.contains("seed"),
        "{err}"
    );
    assert_eq!(tables(&b), held, "b's results were overwritten");
    // Into its own folder the merge is fine.
    let (code, out, err) = run_cli(&["merge", s(&c)]);
    assert_eq!(code, Some(0), "{err}");
    assert!(out.contains("merged") && out.contains(s(&c)), "{out}");
}

#[test]
fn of_two_studies_started_at_once_into_one_folder_the_second_refuses_at_once() {
    let d = scratch("own-race");
    let out = d.join("out");
    let a = write(&d, "a.toml", STUDY);
    let b = write(&d, "b.toml", &STUDY.replace("seed = 3", "seed = 9"));
    let start = |plan: &Path| {
        let t0 = Instant::now();
        let child = uavcomp()
            .args([
                "study",
                s(plan),
                "--out",
                s(&out),
                "--quiet",
                "--threads",
                "1",
            ])
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        (child, t0)
    };
    let runs = [start(&a), start(&b)];
    let mut done = Vec::new();
    for (child, t0) in runs {
        let o = child.wait_with_output().unwrap();
        done.push((o.status.code(), t0.elapsed(), text(&o).1));
    }
    let winners: Vec<usize> = (0..2).filter(|&i| done[i].0 == Some(0)).collect();
    assert_eq!(winners.len(), 1, "{done:?}");
    let (w, l) = (winners[0], 1 - winners[0]);
    assert_eq!(done[l].0, Some(2), "{done:?}");
    assert!(
        done[l].2.contains("another study") || done[l].2.contains("in use"),
        "{}",
        done[l].2
    );
    // At once: the loser refused before it computed anything. (Its wall time is not compared
    // with the winner's: a study this small finishes within the same few milliseconds, and the
    // children are waited for one after the other.)
    assert!(
        done[l].2.contains("nothing was computed") || done[l].2.contains("in use"),
        "{}",
        done[l].2
    );
    // Nothing of the loser in the folder: its parts, tables and identity are the winner's.
    let plan = if w == 0 {
        STUDY
    } else {
        &STUDY.replace("seed = 3", "seed = 9")
    };
    let id_of = |text: &str| {
        let dd = scratch(&format!("own-race-id-{}", text.len()));
        common::study_from(&dd, text).unwrap().id().to_string()
    };
    let winner_id = id_of(plan);
    for p in common::parts_of(&out) {
        let part = uavcomp_cli::study::read_part(&p).unwrap();
        assert_eq!(part.study_id, winner_id, "{}", p.display());
    }
    if w == 0 {
        assert_eq!(tables(&out), tables(clean()));
    }
}

/// Changes byte `at` of `path` (to another hex digit or another digit).
fn flip(path: &Path, at: usize) {
    let mut b = std::fs::read(path).unwrap();
    b[at] = match b[at] {
        b'0' => b'1',
        b'f' => b'e',
        c if c.is_ascii_digit() || (b'a'..=b'f').contains(&c) => b'0',
        c => c ^ 1,
    };
    std::fs::write(path, b).unwrap();
}

#[test]
fn a_part_changed_after_it_was_written_is_named_and_refused() {
    let d = scratch("own-corrupt");
    let plan = write(&d, "plan.toml", STUDY);
    let out = d.join("out");
    common::run_shards(&plan, &out, &["0/2", "1/2"]);
    let parts = common::parts_of(&out);
    let victim = &parts[1];
    let original = std::fs::read(victim).unwrap();
    let text = String::from_utf8(original.clone()).unwrap();
    // One hex digit of the checksum, then one digit of a number in the body.
    let in_sum = text.find("fnv1a64:").unwrap() + "fnv1a64:".len() + 3;
    let in_body = text.find("nats").map_or(text.len() / 2, |i| i + 10);
    let in_body = in_body + text[in_body..].find(|c: char| c.is_ascii_digit()).unwrap();
    for at in [in_sum, in_body] {
        flip(victim, at);
        let (code, _, err) = run_cli(&["merge", s(&out.join("parts"))]);
        assert_eq!(code, Some(2), "byte {at}: {err}");
        assert!(
            err.contains(s(victim)) && err.contains("checksum"),
            "byte {at}: {err}"
        );
        assert!(!out.join("coverage.csv").exists(), "merged a corrupt part");
        // A rerun of the study refuses it too, before computing anything.
        let (code, _, err) = run_cli(&["study", s(&plan), "--out", s(&out), "--quiet"]);
        assert_eq!(code, Some(2), "{err}");
        assert!(err.contains(s(victim)), "{err}");
        std::fs::write(victim, &original).unwrap();
    }
    let (code, _, err) = run_cli(&["merge", s(&out)]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(tables(&out), tables(clean()));
}

#[test]
fn merge_takes_the_study_folder_and_plot_says_to_merge_first() {
    let d = scratch("own-merge-dir");
    let plan = write(&d, "plan.toml", SMALL_STUDY);
    let out = d.join("out");
    common::run_shards(&plan, &out, &["0/2", "1/2"]);
    let (code, _, err) = run_cli(&["plot", s(&out)]);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains(&format!("run `uavcomp merge {}`", out.display())),
        "{err}"
    );
    let o = run_bounded(uavcomp().args(["merge", s(&out)]), LIMIT);
    let (stdout, err) = text(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(
        stdout.contains("merged") && stdout.contains("points"),
        "{stdout}"
    );
    for f in common::FINAL {
        assert!(out.join(f).exists(), "{f}");
    }
    let (code, _, err) = run_cli(&["plot", s(&out), "--y", "rate"]);
    assert_eq!(code, Some(0), "{err}");
}
