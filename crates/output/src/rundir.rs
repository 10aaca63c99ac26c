//! One run owns an output folder: lock, run id, INCOMPLETE marker, staged members, report last.

use crate::fsx::{is_leftover, open_gate, write_atomic};
use crate::lock::FolderLock;
use crate::{Error, Result};
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use crate::lock::LOCK_FILE;
/// The marker present while a run is under way or after it was interrupted or killed.
pub const INCOMPLETE_FILE: &str = "INCOMPLETE";
/// The report, written last by a run that ended (completed, failed or interrupted).
pub const REPORT_FILE: &str = "REPORT.md";

/// Identifies one run: its UTC start time to the second and its process id, e.g.
/// `20261214T235501Z-p4242`. Unique on one machine (two processes cannot share a pid at once).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct RunId(String);

impl RunId {
    /// The id of a run starting now in this process.
    pub fn new() -> Self {
        let secs = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_secs());
        Self(format!("{}-p{}", utc_compact(secs), std::process::id()))
    }

    /// The id as text.
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

impl Default for RunId {
    fn default() -> Self {
        Self::new()
    }
}

impl std::fmt::Display for RunId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// `YYYYMMDDThhmmssZ` for seconds since the Unix epoch (proleptic Gregorian, UTC).
fn utc_compact(secs: u64) -> String {
    let (y, mo, d) = civil_from_days((secs / 86_400) as i64);
    let s = secs % 86_400;
    format!(
        "{y:04}{mo:02}{d:02}T{:02}{:02}{:02}Z",
        s / 3600,
        s / 60 % 60,
        s % 60
    )
}

/// `YYYY-MM-DD hh:mm:ss UTC` for now: the human form written in markers and reports.
pub(crate) fn utc_now_human() -> String {
    let secs = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let (y, mo, d) = civil_from_days((secs / 86_400) as i64);
    let s = secs % 86_400;
    format!(
        "{y:04}-{mo:02}-{d:02} {:02}:{:02}:{:02} UTC",
        s / 3600,
        s / 60 % 60,
        s % 60
    )
}

/// Days since 1970-01-01 to (year, month, day): H. Hinnant's `civil_from_days`.
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}

/// An output folder owned by one run.
///
/// [`RunDir::open`] creates the folder, takes its lock (a second run fails with
/// [`Error::Busy`] naming the folder and the owner; the lock of a dead process is taken over and
/// reported), removes what the previous run left (its members, report, marker and any temporary
/// or staging leftovers of a killed run) and writes the `INCOMPLETE` marker. Members (figure
/// folders) are built in [`Stage`]s and renamed into place whole; [`RunDir::finish`] writes
/// `REPORT.md` last and removes the marker. Dropping the value releases the lock.
#[derive(Debug)]
pub struct RunDir {
    root: PathBuf,
    run: RunId,
    lock: std::sync::Mutex<Option<FolderLock>>,
    stale: Option<String>,
}

impl RunDir {
    /// Takes `root` for run `run`. `members` names the entries a run of this kind writes (they
    /// are removed first, so every file left at the end belongs to this run); `command` is shown
    /// to a second run that finds the folder busy.
    ///
    /// # Errors
    /// [`Error::Busy`] if a live run holds the folder; [`Error::Foreign`] if the folder is not
    /// empty and holds neither a lock file nor a report of ours; [`Error::Io`] naming the path.
    pub fn open(root: &Path, run: &RunId, members: &[&str], command: &str) -> Result<Self> {
        std::fs::create_dir_all(root).map_err(|e| Error::io("create the folder", root, e))?;
        let lock_path = root.join(LOCK_FILE);
        let ours = lock_path.exists() || root.join(REPORT_FILE).exists();
        if !ours {
            let mut entries =
                std::fs::read_dir(root).map_err(|e| Error::io("read the folder", root, e))?;
            if entries.next().is_some() {
                return Err(Error::Foreign {
                    dir: root.to_path_buf(),
                });
            }
        }
        let me = format!(
            "run {run}, pid {}, started {}, `{command}`",
            std::process::id(),
            utc_now_human()
        );
        let lock = FolderLock::try_acquire(root, &me)?;
        let stale = lock.stale().map(str::to_string);
        let dir = Self {
            root: root.to_path_buf(),
            run: run.clone(),
            lock: std::sync::Mutex::new(Some(lock)),
            stale,
        };
        dir.clear(members)?;
        write_atomic(
            &root.join(INCOMPLETE_FILE),
            format!(
                "Run {run} started {} and has not finished: the files here are not a complete reproduction.\nREPORT.md is written, and this marker removed, when the run ends.\n",
                utc_now_human()
            )
            .as_bytes(),
        )?;
        Ok(dir)
    }

    /// Removes the previous run's members, report, marker and temporary leftovers.
    fn clear(&self, members: &[&str]) -> Result<()> {
        let entries = std::fs::read_dir(&self.root)
            .map_err(|e| Error::io("read the folder", &self.root, e))?;
        for entry in entries {
            let entry = entry.map_err(|e| Error::io("read the folder", &self.root, e))?;
            let name = entry.file_name().to_string_lossy().into_owned();
            let owned = members.contains(&name.as_str())
                || name == REPORT_FILE
                || name == INCOMPLETE_FILE
                || is_leftover(&name);
            if owned {
                remove_any(&entry.path())?;
            }
        }
        Ok(())
    }

    /// The folder.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// This run's id.
    pub fn run(&self) -> &RunId {
        &self.run
    }

    /// The description in the lock file of a dead run whose lock this run took over, if any.
    pub fn stale_lock(&self) -> Option<&str> {
        self.stale.as_deref()
    }

    /// Starts member `name` (a figure folder): an empty staging folder `.NAME.partial-RUN`.
    ///
    /// # Errors
    /// [`Error::Io`] naming the path.
    pub fn stage(&self, name: &str) -> Result<Stage> {
        let path = self.root.join(format!(".{name}.partial-{}", self.run));
        if path.exists() {
            remove_any(&path)?;
        }
        std::fs::create_dir_all(&path).map_err(|e| Error::io("create the folder", &path, e))?;
        Ok(Stage {
            root: self.root.clone(),
            name: name.to_string(),
            run: self.run.clone(),
            path,
            committed: false,
        })
    }

    /// Ends the run: writes `REPORT.md` (which should name [`RunDir::run`]) last, then removes
    /// the `INCOMPLETE` marker and releases the lock (the folder may then be taken by another
    /// run; this value should not stage anything more).
    ///
    /// # Errors
    /// [`Error::Io`] naming the path; [`Error::Interrupted`] if an interrupt came first.
    pub fn finish(&self, report: &str) -> Result<()> {
        write_atomic(&self.root.join(REPORT_FILE), report.as_bytes())?;
        let _open = open_gate(&self.root)?;
        let marker = self.root.join(INCOMPLETE_FILE);
        std::fs::remove_file(&marker).map_err(|e| Error::io("remove", &marker, e))?;
        self.release();
        Ok(())
    }

    /// Records an interruption (call after [`crate::interrupt::close`], from the same thread):
    /// the marker says so, and `report` (which should say so too) becomes `REPORT.md`. Members
    /// already renamed into place are complete; those under way are removed.
    ///
    /// # Errors
    /// [`Error::Io`] naming the path.
    pub fn interrupted(&self, report: &str, signal: &str) -> Result<()> {
        if let Ok(entries) = std::fs::read_dir(&self.root) {
            for entry in entries.flatten() {
                let name = entry.file_name().to_string_lossy().into_owned();
                if is_leftover(&name) {
                    let _ = remove_any(&entry.path());
                }
            }
        }
        write_atomic(
            &self.root.join(INCOMPLETE_FILE),
            format!(
                "Run {} was interrupted ({signal}) at {}: the figures present are complete, the others are missing. See REPORT.md.\n",
                self.run,
                utc_now_human()
            )
            .as_bytes(),
        )?;
        write_atomic(&self.root.join(REPORT_FILE), report.as_bytes())
    }

    /// Releases the lock (its description cleared, so the next run does not report a stale
    /// lock).
    fn release(&self) {
        self.lock
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
            .take();
    }
}

/// A member of a [`RunDir`] under construction; [`Stage::commit`] renames it into place whole.
/// Dropped without a commit, it is removed.
#[derive(Debug)]
pub struct Stage {
    root: PathBuf,
    name: String,
    run: RunId,
    path: PathBuf,
    committed: bool,
}

impl Stage {
    /// The staging folder to write the member's files into.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The member's final path (where [`Stage::commit`] puts it).
    pub fn final_path(&self) -> PathBuf {
        self.root.join(&self.name)
    }

    /// Renames the staging folder to its final name, replacing any previous member whole.
    ///
    /// # Errors
    /// [`Error::Io`] naming the path; [`Error::Interrupted`] after an interrupt.
    pub fn commit(mut self) -> Result<PathBuf> {
        let target = self.final_path();
        let _open = open_gate(&target)?;
        if target.exists() {
            let old = self.root.join(format!(".{}.old-{}", self.name, self.run));
            std::fs::rename(&target, &old)
                .map_err(|e| Error::io("move the previous member aside:", &target, e))?;
            remove_any(&old)?;
        }
        std::fs::rename(&self.path, &target)
            .map_err(|e| Error::io("rename the staging folder to", &target, e))?;
        self.committed = true;
        Ok(target)
    }
}

impl Drop for Stage {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.path);
        }
    }
}

fn remove_any(path: &Path) -> Result<()> {
    let r = if path.is_dir() {
        std::fs::remove_dir_all(path)
    } else {
        std::fs::remove_file(path)
    };
    r.map_err(|e| Error::io("remove", path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("uavcomp-output-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn civil_dates() {
        assert_eq!(civil_from_days(0), (1970, 1, 1));
        assert_eq!(civil_from_days(19_723), (2024, 1, 1));
        assert_eq!(civil_from_days(11_016), (2000, 2, 29));
        assert_eq!(utc_compact(86_399), "19700101T235959Z");
    }

    #[test]
    fn a_second_run_is_refused_and_a_released_folder_is_taken_cleanly() {
        let d = scratch("busy");
        let a = RunDir::open(&d, &RunId("run-a".into()), &["fig"], "first").unwrap();
        assert!(a.stale_lock().is_none());
        assert!(d.join(INCOMPLETE_FILE).exists());
        let err = RunDir::open(&d, &RunId("run-b".into()), &["fig"], "second").unwrap_err();
        let msg = err.to_string();
        assert!(matches!(err, Error::Busy { .. }), "{msg}");
        assert!(
            msg.contains(&d.display().to_string()) && msg.contains("run-a"),
            "{msg}"
        );
        let s = a.stage("fig").unwrap();
        std::fs::write(s.path().join("x.csv"), "a").unwrap();
        s.commit().unwrap();
        a.finish("report of run-a").unwrap();
        assert!(!d.join(INCOMPLETE_FILE).exists());
        // Released normally: no stale lock; the old member is removed at the start.
        let b = RunDir::open(&d, &RunId("run-b".into()), &["fig"], "second").unwrap();
        assert!(b.stale_lock().is_none());
        assert!(!d.join("fig").exists() && !d.join(REPORT_FILE).exists());
        // A lock left by a dead owner (its description still there, the OS lock gone).
        drop(b);
        std::fs::write(d.join(LOCK_FILE), "run dead-run, pid 1").unwrap();
        let c = RunDir::open(&d, &RunId("run-c".into()), &["fig"], "third").unwrap();
        assert_eq!(c.stale_lock(), Some("run dead-run, pid 1"));
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_foreign_folder_is_refused_and_uncommitted_stages_vanish() {
        let d = scratch("foreign");
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("notes.txt"), "mine").unwrap();
        let err = RunDir::open(&d, &RunId("r".into()), &[], "x").unwrap_err();
        assert!(matches!(err, Error::Foreign { .. }), "{err}");
        std::fs::remove_file(d.join("notes.txt")).unwrap();
        let r = RunDir::open(&d, &RunId("r".into()), &["fig"], "x").unwrap();
        let s = r.stage("fig").unwrap();
        let p = s.path().to_path_buf();
        assert!(p.exists());
        drop(s);
        assert!(!p.exists() && !d.join("fig").exists());
        let _ = std::fs::remove_dir_all(&d);
    }
}
