//! Sharding is exact: every K, every shard layout and every merge order give the bytes of the
//! unsharded run (library level, on one small study).

mod common;

use common::{
    SMALL_STUDY, assert_same_finals, merge_partition, reference_run, run_options, scratch,
    study_from, total_units,
};
use proptest::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use uavcomp_cli::study::{RunOptions, Shard, Study, merge, part_files, run_study};

fn study(dir: &Path) -> Study {
    study_from(dir, SMALL_STUDY).unwrap()
}

fn opts(out: &Path, shard: Shard) -> RunOptions {
    run_options(out, shard, 2)
}

/// The unsharded run's folder, computed once.
fn reference() -> &'static PathBuf {
    static R: OnceLock<PathBuf> = OnceLock::new();
    R.get_or_init(|| reference_run("reference", SMALL_STUDY))
}

#[test]
fn points_are_the_product_of_the_axes_and_validated_up_front() {
    let d = scratch("points");
    let s = study(&d);
    assert_eq!(s.points().len(), 8);
    assert_eq!(s.total_units(), 16);
    let p = s.points()[3].scenario.params();
    assert_eq!((p.alpha, p.lambda_per_km2, p.k), (2.5, 16.0, 2));
    // A range's end points are exactly the values written (no exp(ln 8) = 7.999…).
    assert_eq!(s.points()[0].scenario.params().lambda_per_km2, 8.0);
    // A bad value on any axis fails before work, naming the point.
    let plan = d.join("bad.toml");
    std::fs::write(&plan, SMALL_STUDY.replace("[2.5, 3.5]", "[2.5, -1.0]")).unwrap();
    let e = Study::from_file(&plan).unwrap_err().to_string();
    assert!(e.contains("alpha=-1") && e.contains('α'), "{e}");
}

#[test]
fn every_shard_count_gives_the_unsharded_bytes() {
    let reference = reference();
    let rows = std::fs::read_to_string(reference.join("coverage.csv")).unwrap();
    assert_eq!(rows.lines().count(), 1 + 8 * 3);
    assert!(rows.starts_with("point,alpha,lambda_per_km2,"));
    for k in [1u64, 2, 3, 7] {
        let d = scratch(&format!("k{k}"));
        let s = study(&d);
        let out = d.join("out");
        // Shards in reverse order, then the merge of the files in reverse order.
        for i in (0..k).rev() {
            run_study(&s, &opts(&out, Shard { index: i, count: k })).unwrap();
        }
        // Shard 0/1 is the whole study and merges itself; a true shard must not.
        assert_eq!(out.join("coverage.csv").exists(), k == 1, "K = {k}");
        let mut files = part_files(&out.join("parts")).unwrap();
        files.reverse();
        merge(&files, &out).unwrap();
        assert_same_finals(reference, &out);
    }
}

#[test]
fn merge_refuses_gaps_and_parts_of_another_study() {
    let d = scratch("gaps");
    let s = study(&d);
    let out = d.join("out");
    run_study(&s, &opts(&out, Shard { index: 0, count: 3 })).unwrap();
    let e = merge(&part_files(&out.join("parts")).unwrap(), &out).unwrap_err();
    assert!(e.to_string().contains("missing"), "{e}");
    assert_eq!(e.exit_code(), 2);
    // Another study into the same folder is refused.
    let plan = d.join("other.toml");
    std::fs::write(&plan, SMALL_STUDY.replace("seed = 7", "seed = 8")).unwrap();
    let other = Study::from_file(&plan).unwrap();
    let e = run_study(&other, &opts(&out, Shard::ALL)).unwrap_err();
    assert!(
        e.to_string().contains("another study") || e.to_string().contains("belongs to study"),
        "{e}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

    /// Any partition of the 16 units into contiguous tasks (cut anywhere, also inside a
    /// point), merged in any order, gives the unsharded bytes.
    #[test]
    fn any_partition_and_merge_order_gives_the_same_bytes(
        cuts in proptest::collection::btree_set(1u64..16, 0..8),
        order in any::<u64>(),
    ) {
        let reference = reference();
        let d = scratch(&format!("partition-{order:x}"));
        let s = study(&d);
        let out = d.join("out");
        prop_assert_eq!(total_units(&s), 16);
        merge_partition(&s, &out, cuts, order);
        for f in common::FINAL {
            prop_assert_eq!(std::fs::read(reference.join(f)).unwrap(), std::fs::read(out.join(f)).unwrap(), "{}", f);
        }
    }
}
