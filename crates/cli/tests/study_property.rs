//! Nothing computed is lost or mixed, whatever happens to a study folder: random study files
//! (axes, ranges, channels, densities, scheme groups), random kills, shards, concurrent starts
//! of another study, and random damage to the parts (truncation, a flipped byte, a duplicated,
//! missing or foreign part). Every outcome of finishing the study is either the byte-identical
//! result of a clean run or a refusal naming the cause; after the named file is removed, the
//! study finishes with the clean bytes; and the parts in the folder always belong to one study.

mod common;

use common::{Gen, run_bounded, scratch, text, uavcomp};
use proptest::prelude::*;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::Duration;

const LIMIT: Duration = Duration::from_mins(3);

/// A random small study: 1–2 axes of 2 values, 1–4 chunks per point, sometimes densities, a
/// scheme group, the paper's analysis, the default plots.
fn random_study(g: &mut Gen) -> String {
    let drops = g.pick(&["100", "4146", "8242", "12338"]);
    let mut t = format!(
        "[fixed]\nradius = 1500.0\ndrops = {drops}\nseed = {}\nthresholds_db = [{}]\n",
        1 + g.below(1000),
        g.pick(&["0.0", "-5.0, 5.0", "-200.0, 0.0"])
    );
    let axes = [
        "name = \"alpha\"\nvalues = [2.5, 3.5]",
        "name = \"lambda\"\nrange = { from = 8.0, to = 32.0, steps = 3, log = true }",
        "name = \"k\"\nvalues = [1, 2]",
        "name = \"channel.environment\"\nvalues = [\"suburban\", \"urban\"]",
        "name = \"height\"\nvalues = [50.0, 120.0]",
        "name = \"scheme\"\nvalues = [\"proposed2\", \"without\"]\ncommon_drops = true",
    ];
    let first = g.below(axes.len() as u64) as usize;
    let mut chosen = vec![first];
    if g.below(2) == 0 {
        let second = g.below(axes.len() as u64) as usize;
        // k and scheme both size the CoMP set; one of them per study.
        if second != first
            && !(axes[first].contains("\"k\"") && axes[second].contains("scheme"))
            && !(axes[second].contains("\"k\"") && axes[first].contains("scheme"))
        {
            chosen.push(second);
        }
    }
    for i in chosen {
        let _ = write!(t, "\n[[axis]]\n{}\n", axes[i]);
    }
    t.push_str("\n[outputs]\nanalysis = [\"paper\"]\n");
    let _ = writeln!(t, "plots = {}", g.below(4) == 0);
    if g.below(3) == 0 {
        t.push_str("[outputs.density]\nbins = 3\nsignal = [1e-9, 1e-3]\ninterference = [1e-10, 1e-3]\nsir = [1e-2, 1e3]\n");
    }
    t
}

fn study_cmd(plan: &Path, out: &Path, extra: &[&str]) -> std::process::Command {
    let mut c = uavcomp();
    c.arg("study")
        .arg(plan)
        .arg("--out")
        .arg(out)
        .args(["--quiet", "--threads", "1"])
        .args(extra);
    c
}

/// The final files of `out` (tables, plots), by name.
fn finals(out: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(out)
        .unwrap()
        .filter_map(Result::ok)
        .filter(|e| e.path().is_file())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| !n.starts_with('.') && n != "study.toml")
        .map(|n| {
            let b = std::fs::read(out.join(&n)).unwrap();
            (n, b)
        })
        .collect();
    v.sort();
    v
}

/// The study ids of every part in `out`.
fn part_ids(out: &Path) -> Vec<String> {
    common::parts_of(out)
        .iter()
        .filter_map(|p| uavcomp_cli::study::read_part(p).ok())
        .map(|p| p.study_id)
        .collect()
}

/// Every part in `out` is of the study that owns it (its `study.toml`), or one of the foreign
/// parts the test itself copied in: no run of another study wrote into it.
fn assert_one_owner(out: &Path, foreign: &Path) {
    let Ok(owner) = std::fs::read_to_string(out.join("study.toml")) else {
        assert!(common::parts_of(out).is_empty(), "parts without an owner");
        return;
    };
    let owner = uavcomp_cli::fnv1a64(owner.as_bytes());
    let foreign = &part_ids(foreign)[0];
    for id in part_ids(out) {
        assert!(
            id == owner || id == *foreign,
            "a part of study {id} in a folder of {owner}"
        );
    }
}

/// One thing that happens to the folder before the study is finished (`kind` 0..7: a killed
/// run, a shard, a concurrent start of another study, damage to a part, nothing).
fn event(kind: u64, g: &mut Gen, plan: &Path, other: &Path, foreign: &Path, out: &Path) -> String {
    match kind {
        0 => {
            // A run killed after a random delay (it may also have finished by then).
            let mut child = study_cmd(plan, out, &[])
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .unwrap();
            std::thread::sleep(Duration::from_millis(g.below(300)));
            let _ = child.kill();
            let _ = child.wait();
            "killed run".into()
        }
        1 => {
            let k = 1 + g.below(4);
            let i = g.below(k);
            let shard = format!("{i}/{k}");
            let o = run_bounded(&mut study_cmd(plan, out, &["--shard", &shard]), LIMIT);
            assert!(
                matches!(o.status.code(), Some(0 | 2)),
                "shard {shard}: {}",
                text(&o).1
            );
            format!("shard {shard}")
        }
        2 => {
            // This study and another one started at once: at most one of them owns the folder.
            let a = study_cmd(plan, out, &[])
                .stdout(Stdio::null())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap();
            let b = study_cmd(other, out, &[])
                .stdout(Stdio::null())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap();
            let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
            assert!(
                !(a.status.success() && b.status.success()),
                "two studies both finished in one folder"
            );
            assert_one_owner(out, foreign);
            "concurrent start of another study".into()
        }
        3..=5 => {
            let parts = common::parts_of(out);
            if parts.is_empty() {
                return "no part to damage".into();
            }
            let victim = &parts[g.below(parts.len() as u64) as usize];
            let mut bytes = std::fs::read(victim).unwrap();
            match g.below(5) {
                0 => {
                    bytes.truncate(g.below(bytes.len() as u64) as usize);
                    std::fs::write(victim, &bytes).unwrap();
                    format!("truncated {}", victim.display())
                }
                1 => {
                    let at = g.below(bytes.len() as u64) as usize;
                    bytes[at] ^= 1 << g.below(7);
                    std::fs::write(victim, &bytes).unwrap();
                    format!("flipped a bit of {}", victim.display())
                }
                2 => {
                    let copy = victim.with_file_name("p999999-u000000000000-000000000001.toml");
                    std::fs::write(&copy, &bytes).unwrap();
                    format!("copied {} to {}", victim.display(), copy.display())
                }
                3 => {
                    std::fs::remove_file(victim).unwrap();
                    format!("removed {}", victim.display())
                }
                _ => {
                    // A part of another study under a name of this one's.
                    let theirs = common::parts_of(foreign);
                    let src = &theirs[g.below(theirs.len() as u64) as usize];
                    std::fs::copy(src, victim.with_file_name(src.file_name().unwrap())).unwrap();
                    format!("copied foreign {}", src.display())
                }
            }
        }
        _ => "nothing".into(),
    }
}

/// Finishes the study in `out`: the clean bytes, or a refusal naming a file or the other study;
/// after removing a named part (or starting over in a folder another study owns), the clean
/// bytes. At most a few rounds.
fn finish(plan: &Path, out: &Path, clean: &[(String, Vec<u8>)], history: &[String]) {
    for _ in 0..6 {
        let o = run_bounded(&mut study_cmd(plan, out, &[]), LIMIT);
        let err = text(&o).1;
        match o.status.code() {
            Some(0) => {
                assert!(finals(out) == clean, "{history:?}: not the clean bytes");
                return;
            }
            Some(2) => {
                // A named part file (damaged, misnamed, another study's): removing it lets the
                // study go on. Else the folder is another study's: nothing of ours may be in it.
                match common::parts_of(out)
                    .into_iter()
                    .find(|p| err.contains(p.to_str().unwrap()))
                {
                    Some(named) => std::fs::remove_file(named).unwrap(),
                    None => {
                        assert!(err.contains("another study"), "{history:?}: {err}");
                        assert_one_owner(out, foreign());
                        std::fs::remove_dir_all(out).unwrap();
                    }
                }
            }
            c => panic!("{history:?}: exit {c:?}: {err}"),
        }
    }
    panic!("{history:?}: not finished after 6 rounds");
}

/// A foreign study's folder (parts to copy from), computed once.
fn foreign() -> &'static PathBuf {
    static F: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    F.get_or_init(|| {
        let d = scratch("property-foreign");
        let plan = d.join("plan.toml");
        std::fs::write(&plan, common::SMALL_STUDY).unwrap();
        let out = d.join("out");
        let o = run_bounded(&mut study_cmd(&plan, &out, &[]), LIMIT);
        assert!(o.status.success(), "{}", text(&o).1);
        out
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 16, ..ProptestConfig::default() })]

    #[test]
    fn every_outcome_is_the_clean_result_or_a_refusal_naming_the_cause(seed in any::<u64>()) {
        let mut g = Gen(seed);
        let d = scratch(&format!("property-{seed:016x}"));
        let text_of_study = random_study(&mut g);
        let plan = d.join("plan.toml");
        std::fs::write(&plan, &text_of_study).unwrap();
        let other = d.join("other.toml");
        std::fs::write(&other, text_of_study.replace("[fixed]\n", "[fixed]\nm = 3.0\n")).unwrap();
        // The clean run.
        let clean_out = d.join("clean");
        let o = run_bounded(&mut study_cmd(&plan, &clean_out, &[]), LIMIT);
        prop_assert!(o.status.success(), "{}: {}", text_of_study, text(&o).1);
        let clean = finals(&clean_out);
        // The folder things happen to.
        let out = d.join("out");
        let mut history = vec![text_of_study.clone()];
        // First some work (a killed run or a shard), then up to three random events.
        let first = g.below(2);
        history.push(event(first, &mut g, &plan, &other, foreign(), &out));
        for _ in 0..=g.below(3) {
            let kind = g.below(7);
            history.push(event(kind, &mut g, &plan, &other, foreign(), &out));
        }
        finish(&plan, &out, &clean, &history);
        let _ = std::fs::remove_dir_all(&d);
    }
}
