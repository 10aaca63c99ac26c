//! Scheme groups (`common_drops` on the scheme axis): the points that differ only in their
//! scheme are one engine run on common drops. Each member's estimate is the direct multi-scheme
//! engine run's; `common_drops` elsewhere is refused. (Shard layouts and partitions:
//! `study_shards.rs`, for every kind of study.)

mod common;

use common::{GROUP_STUDY, reference_run, scratch, study_from};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use uavcomp::montecarlo::{RunConfig, Scheme};
use uavcomp_cli::study::{Study, results};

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
        e.contains("axis alpha: common_drops")
            && e.contains("scheme, k")
            && e.contains("plan.toml"),
        "{e}"
    );
    // Unused, the key is not in the canonical form (old studies keep their identity).
    let s = study_from(&d, common::SMALL_STUDY).unwrap();
    assert!(!toml::to_string(s.file()).unwrap().contains("common_drops"));
}
