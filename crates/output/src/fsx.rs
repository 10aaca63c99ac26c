//! Atomic file writes and the write gate that an interrupt closes.

use crate::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{OnceLock, RwLock, RwLockReadGuard};
use std::thread::ThreadId;

/// `true` once [`interrupt::close`] ran. Writers hold the read side for the whole
/// write-and-rename, so closing waits for the writes under way and no new one starts.
static GATE: RwLock<bool> = RwLock::new(false);
/// The thread that closed the gate: it alone may still write (the interrupted run's report).
static CLOSER: OnceLock<ThreadId> = OnceLock::new();
/// Makes temporary names unique within the process.
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// Holds the gate open for one write; `Err(Interrupted)` once it is closed.
pub(crate) fn open_gate(path: &Path) -> Result<RwLockReadGuard<'static, bool>> {
    let g = GATE
        .read()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    if *g && CLOSER.get() != Some(&std::thread::current().id()) {
        return Err(Error::Interrupted {
            path: path.to_path_buf(),
        });
    }
    Ok(g)
}

/// The temporary name beside `path`: `.NAME.tmp-PID-N` (hidden, same folder, so the rename is
/// atomic; [`crate::RunDir`] removes leftovers of killed runs).
pub(crate) fn temp_name(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "file".into(), |n| n.to_string_lossy().into_owned());
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    path.with_file_name(format!(".{name}.tmp-{}-{n}", std::process::id()))
}

/// Whether a file name is one of our temporary or staging names (left by a killed run).
pub(crate) fn is_leftover(name: &str) -> bool {
    name.starts_with('.')
        && (name.contains(".tmp-") || name.contains(".partial-") || name.contains(".old-"))
}

/// Writes `bytes` to `path` atomically: a temporary file in the same folder, flushed to disk,
/// then renamed over `path`. Readers see the old content or the new, never a part.
///
/// # Errors
/// [`Error::Io`] naming the path; [`Error::Interrupted`] after [`interrupt::close`].
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Like [`write_atomic`], with the content produced by `fill` writing into a buffered file.
///
/// # Errors
/// [`Error::Io`] naming the path; [`Error::Interrupted`] after [`interrupt::close`].
pub fn write_atomic_with(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<()> {
    let _open = open_gate(path)?;
    let tmp = temp_name(path);
    let result = (|| {
        let file = std::fs::File::create(&tmp).map_err(|e| Error::io("create", &tmp, e))?;
        let mut w = std::io::BufWriter::new(file);
        fill(&mut w).map_err(|e| Error::io("write", path, e))?;
        let file = w
            .into_inner()
            .map_err(|e| Error::io("write", path, e.into_error()))?;
        file.sync_all().map_err(|e| Error::io("write", path, e))?;
        std::fs::rename(&tmp, path).map_err(|e| Error::io("rename a temporary file to", path, e))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Closing every writer of the process at once, for a Ctrl-C / SIGTERM handler.
pub mod interrupt {
    use super::{CLOSER, GATE};

    /// Waits for the writes under way to finish, then makes every later write of another thread
    /// fail with [`crate::Error::Interrupted`]. The calling thread may still write (the
    /// interrupted run's report and marker). Idempotent.
    pub fn close() {
        let mut g = GATE
            .write()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        let _ = CLOSER.set(std::thread::current().id());
        *g = true;
    }

    /// Whether [`close`] has run.
    pub fn is_closed() -> bool {
        *GATE
            .read()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }
}
