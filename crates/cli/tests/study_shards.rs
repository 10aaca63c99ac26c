//! Sharding is exact: every K, every shard layout and every partition of the units give the
//! bytes of the unsharded run — written once, for the three kinds of study (plain points, a
//! scheme group on common drops, densities).

mod common;

use common::{
    DENSITY_FINAL, DENSITY_STUDY, FINAL, GROUP_FINAL, GROUP_STUDY, SMALL_STUDY, assert_same_files,
    merge_folder, merge_partition, reference_run, run_options, run_shards_reversed, scratch,
    study_from, total_units,
};
use proptest::prelude::*;
use std::path::PathBuf;
use std::sync::OnceLock;
use uavcomp_cli::study::{Shard, Study, compute_shard, part_files};

/// A study of the tests: its name, text, final files and number of units.
struct Kind {
    name: &'static str,
    text: &'static str,
    finals: &'static [&'static str],
    units: u64,
}

const KINDS: [Kind; 3] = [
    Kind {
        name: "small",
        text: SMALL_STUDY,
        finals: &FINAL,
        units: 16,
    },
    Kind {
        name: "group",
        text: GROUP_STUDY,
        finals: &GROUP_FINAL,
        units: 10,
    },
    Kind {
        name: "density",
        text: DENSITY_STUDY,
        finals: &DENSITY_FINAL,
        units: 6,
    },
];

/// Each kind's unsharded run, computed once.
fn reference(k: usize) -> &'static PathBuf {
    static R: [OnceLock<PathBuf>; 3] = [OnceLock::new(), OnceLock::new(), OnceLock::new()];
    R[k].get_or_init(|| reference_run(&format!("{}-reference", KINDS[k].name), KINDS[k].text))
}

fn study(k: usize, name: &str) -> (Study, PathBuf) {
    let d = scratch(&format!("{}-{name}", KINDS[k].name));
    (study_from(&d, KINDS[k].text).unwrap(), d.join("out"))
}

#[test]
fn points_are_the_product_of_the_axes_and_validated_up_front() {
    let d = scratch("points");
    let s = study_from(&d, SMALL_STUDY).unwrap();
    assert_eq!(s.points().len(), 8);
    assert_eq!(s.total_units(), 16);
    let p = s.points()[3].scenario.params();
    assert_eq!((p.alpha, p.lambda_per_km2, p.k), (2.5, 16.0, 2));
    // A range's end points are exactly the values written (no exp(ln 8) = 7.999…).
    assert_eq!(s.points()[0].scenario.params().lambda_per_km2, 8.0);
    // A bad value on any axis fails before work, naming the point and the file.
    let plan = d.join("bad.toml");
    std::fs::write(&plan, SMALL_STUDY.replace("[2.5, 3.5]", "[2.5, -1.0]")).unwrap();
    let e = Study::from_file(&plan).unwrap_err().to_string();
    assert!(
        e.contains("alpha=-1") && e.contains('α') && e.contains("bad.toml"),
        "{e}"
    );
}

#[test]
fn every_shard_count_gives_the_unsharded_bytes() {
    for (k, kind) in KINDS.iter().enumerate() {
        let reference = reference(k);
        for count in [1u64, 2, 3, 7] {
            let (s, out) = study(k, &format!("k{count}"));
            assert_eq!(total_units(&s), kind.units);
            run_shards_reversed(&s, &out, count);
            assert_same_files(reference, &out, kind.finals);
        }
    }
}

#[test]
fn a_shard_never_merges_and_a_resumed_set_of_shards_gives_the_same_bytes() {
    for (k, kind) in KINDS.iter().enumerate() {
        let reference = reference(k);
        let (s, out) = study(k, "resume");
        // Shard 1/3 alone (no merge, even as the last one to finish), then the other two.
        compute_shard(&s, &run_options(&out, Shard { index: 1, count: 3 }, 2)).unwrap();
        assert!(!out.join("coverage.csv").exists());
        for i in [0, 2] {
            compute_shard(&s, &run_options(&out, Shard { index: i, count: 3 }, 2)).unwrap();
        }
        assert!(!out.join("coverage.csv").exists());
        merge_folder(&out).unwrap();
        assert_same_files(reference, &out, kind.finals);
        // The whole study's command after losing the first part recomputes that part only.
        let first = part_files(&out.join("parts")).unwrap().remove(0);
        std::fs::remove_file(&first).unwrap();
        common::run_whole(&s, &out, 2);
        assert_same_files(reference, &out, kind.finals);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 4, ..ProptestConfig::default() })]

    /// Any partition of the units into contiguous tasks (cut anywhere, also inside a point)
    /// gives the unsharded bytes.
    #[test]
    fn any_partition_gives_the_same_bytes(
        k in 0usize..3,
        cuts in proptest::collection::btree_set(1u64..16, 0..8),
    ) {
        let reference = reference(k);
        let (s, out) = study(k, &format!("partition-{}", cuts.iter().map(u64::to_string).collect::<Vec<_>>().join("_")));
        merge_partition(&s, &out, cuts);
        for f in KINDS[k].finals {
            prop_assert_eq!(std::fs::read(reference.join(f)).unwrap(), std::fs::read(out.join(f)).unwrap(), "{}", f);
        }
    }
}
