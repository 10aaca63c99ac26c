//! Output files for uavcomp: nothing half-written, nothing from two runs in one folder.
//!
//! * [`write_atomic`] and the writers built on it ([`write_csv`], [`write_json`],
//!   [`plot::render`]) write to a temporary name in the target's folder and rename it into place,
//!   so a reader sees the old file or the new one, never a truncated one.
//! * [`RunDir`] makes one run the owner of an output folder: a lock file (an OS lock released
//!   when the process dies, so a stale lock of a dead run is detected and taken over), a
//!   [`RunId`], an `INCOMPLETE` marker while the run is under way, members written into staging
//!   folders and renamed into place whole, and `REPORT.md` written last.
//! * [`FolderLock`] is that lock alone (an exclusive OS lock on a file in the folder, with the
//!   holder's description), for folders with rules of their own (a study folder).
//! * [`interrupt`] closes every writer at once (for a Ctrl-C / SIGTERM handler) after the writes
//!   under way have finished.
//! * [`num`] formats numbers as a person writes them (ticks, reports) and exactly for CSV.
//! * [`plot`] draws panels with plotters and the bundled DejaVu font (no system fonts), places
//!   legends where they hide no data, and records what it drew where ([`plot::Layout`]), so tests
//!   can check the pictures mechanically.
//!
//! Every I/O error names the path it concerns ([`Error::Io`]).

mod error;
mod fsx;
mod lock;
pub mod num;
pub mod plot;
mod rundir;
mod table;

pub use error::{Error, Result};
pub use fsx::{interrupt, write_atomic, write_atomic_with};
pub use lock::{FolderLock, LOCK_FILE};
pub use rundir::{INCOMPLETE_FILE, REPORT_FILE, RunDir, RunId, Stage};
pub use table::{write_csv, write_json};
