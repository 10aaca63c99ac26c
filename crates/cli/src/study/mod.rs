//! Studies: fixed parameters plus swept axes → points; each point's work split into units (the
//! engine's chunks, or one unit for an analysis-only point); shard i/K computes a contiguous
//! K-th of all units and writes one part file per (point, unit range); `merge` folds the parts
//! in chunk order, so every K, every shard layout and every merge order give the same bytes.
//!
//! By responsibility: [`plan`] (the file as written, its canonical form), `axes` (axis values,
//! one key per axis, no key both fixed and swept), `design` (points, units, shards), `compute`
//! (one task's analysis and simulation), `parts` (part files with their checksum), `folder`
//! (claiming a study folder, computing a shard into it), `merge` (folding parts) and `tables`
//! (the final CSVs and `meta.json`), `errors` (recorded analysis errors). Nothing here draws:
//! the command layer (`command.rs`) adds the default plots after a merge.

mod axes;
mod compute;
mod design;
mod errors;
mod folder;
mod merge;
mod parts;
pub mod plan;
mod tables;

pub use compute::{AnalysisFailure, AnalysisResult};
pub use design::{Point, Shard, Study, Task};
pub use errors::{ERRORS_SHOWN, RecordedError, THRESHOLD_RANGE, errors_summary, recorded_errors};
pub use folder::{
    RunOptions, STUDY_FILE, ShardRun, claim, compute_shard, missing_shards, run_study,
};
pub use merge::{PointResult, merge, results};
pub use parts::{PARTS_DIR, Part, part_files, read_part, write_part};
pub use plan::{
    Axis, AxisRange, COMMON_DROPS_AXES, DENSITY_QUANTITIES, DensityOutput, MAX_DENSITY_BINS,
    MAX_POINTS, MAX_SHARDS, MAX_STEPS, Outputs, StudyFile,
};
