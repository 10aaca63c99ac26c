//! Scheme groups (`common_drops` on the scheme axis): the points that differ only in their
//! scheme are one engine run on common drops. Each member's estimate is the direct multi-scheme
//! engine run's; every shard count, every partition of the units and every merge order give
//! the unsharded bytes; a resumed run too; `common_drops` elsewhere is refused.

mod common;

use common::{
    assert_same_files, merge_partition, reference_run, run_options, run_shards_reversed, scratch,
    study_from, total_units,
};
use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use uavcomp::montecarlo::{RunConfig, Scheme};
use uavcomp_cli::study::{Shard, Study, merge, part_files, results, run_study};

/// 2 α × 3 schemes on common drops (3 chunks: 2 · 4096 + 50 drops), the paper's analysis
/// (none for nearest3d2), densities on 4 bins.
const GROUP_STUDY: &str = r#"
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

const FINAL: [&str; 9] = [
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

fn study(dir: &Path) -> Study {
    study_from(dir, GROUP_STUDY).unwrap()
}

fn reference() -> &'static PathBuf {
    static R: OnceLock<PathBuf> = OnceLock::new();
    R.get_or_init(|| reference_run("group-reference", GROUP_STUDY))
}

#[test]
fn a_group_is_one_engine_run_on_common_drops() {
    let d = scratch("group-structure");
    let s = study(&d);
    // Each α's first scheme owns the 3 chunks; the other two are one analysis unit each.
    let units: Vec<u64> = s.points().iter().map(|p| p.units).collect();
    assert_eq!(units, [3, 1, 1, 3, 1, 1]);
    let by: Vec<(usize, usize)> = s.points().iter().map(|p| p.simulated_by).collect();
    assert_eq!(by, [(0, 0), (0, 1), (0, 2), (3, 0), (3, 1), (3, 2)]);
    let (_, res) = results(reference()).unwrap();
    for (leader, alpha) in [(0usize, 2.5), (3, 3.5)] {
        // The engine run directly: every scheme on the same drops, in the axis' order.
        let base = s.points()[leader].scenario.run_config();
        assert_eq!(base.network().alpha(), alpha);
        // Each member on its own network: proposed2 and nearest3d2 at k = 2, without at k = 1.
        let net = |k: usize| base.network().to_builder().k(k).build().unwrap();
        let cfg = RunConfig::common_drops(
            vec![
                (net(2), Scheme::Proposed),
                (net(1), Scheme::WithoutComp),
                (net(2), Scheme::Nearest3d { n: 2 }),
            ],
            vec![-5.0, 0.0, 5.0],
            8242,
            5,
        )
        .unwrap()
        .with_histograms([(1e-9, 1e-3, 4), (1e-10, 1e-3, 4), (1e-2, 1e3, 4)])
        .unwrap();
        let direct = uavcomp::montecarlo::run(&cfg, &|_, _| {}).unwrap();
        for (j, e) in direct.iter().enumerate() {
            let (analysis, est) = &res[leader + j];
            assert_eq!(est.as_ref().unwrap(), e, "point {}", leader + j);
            // Members keep their own analysis (nearest3d has none).
            assert_eq!(analysis.len(), usize::from(j < 2), "point {}", leader + j);
        }
        // Common drops: every scheme saw the same drops, the same short drops.
        assert!(direct.iter().all(|e| e.drops() == 8242));
    }
}

#[test]
fn every_shard_count_gives_the_unsharded_bytes() {
    let reference = reference();
    for k in [1u64, 2, 3, 7] {
        let d = scratch(&format!("group-k{k}"));
        let s = study(&d);
        let out = d.join("out");
        run_shards_reversed(&s, &out, k);
        assert_same_files(reference, &out, &FINAL);
    }
}

#[test]
fn a_resumed_group_study_gives_the_same_bytes() {
    let reference = reference();
    let d = scratch("group-resume");
    let s = study(&d);
    let out = d.join("out");
    // Shard 1/3 alone, then the other two: a resumed set of shards; then the whole study's
    // own command after losing the group leader's part.
    run_study(&s, &run_options(&out, Shard { index: 1, count: 3 }, 2)).unwrap();
    assert!(!out.join("coverage.csv").exists());
    for i in [0, 2] {
        run_study(&s, &run_options(&out, Shard { index: i, count: 3 }, 2)).unwrap();
    }
    merge(&part_files(&out.join("parts")).unwrap(), &out).unwrap();
    assert_same_files(reference, &out, &FINAL);
    let d = scratch("group-resume-all");
    let s = study(&d);
    let out = d.join("out");
    run_study(&s, &run_options(&out, Shard::ALL, 2)).unwrap();
    let first = part_files(&out.join("parts")).unwrap().remove(0);
    assert!(first.to_string_lossy().contains("p000000-"));
    std::fs::remove_file(&first).unwrap();
    run_study(&s, &run_options(&out, Shard::ALL, 2)).unwrap();
    assert_same_files(reference, &out, &FINAL);
}

#[test]
fn common_drops_is_refused_off_the_scheme_axes() {
    let d = scratch("group-bad");
    let text = GROUP_STUDY.replace(
        "values = [2.5, 3.5]",
        "values = [2.5, 3.5]\ncommon_drops = true",
    );
    let e = study_from(&d, &text).unwrap_err();
    assert_eq!(e.exit_code(), 2);
    let e = e.to_string();
    assert!(
        e.contains("axis alpha: common_drops") && e.contains("scheme, k"),
        "{e}"
    );
    // Unused, the key is not in the canonical form (old studies keep their identity).
    let s = study_from(&d, common::SMALL_STUDY).unwrap();
    assert!(!toml::to_string(s.file()).unwrap().contains("common_drops"));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

    /// Any partition of the 10 units into contiguous tasks, merged in any order, gives the
    /// unsharded bytes.
    #[test]
    fn any_partition_and_merge_order_gives_the_same_bytes(
        cuts in proptest::collection::btree_set(1u64..10, 0..7),
        order in any::<u64>(),
    ) {
        let reference = reference();
        let d = scratch(&format!("group-partition-{order:x}"));
        let s = study(&d);
        let out = d.join("out");
        prop_assert_eq!(total_units(&s), 10);
        merge_partition(&s, &out, cuts, order);
        for f in FINAL {
            prop_assert_eq!(std::fs::read(reference.join(f)).unwrap(), std::fs::read(out.join(f)).unwrap(), "{}", f);
        }
    }
}
