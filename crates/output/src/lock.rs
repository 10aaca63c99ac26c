//! An exclusive advisory lock on a folder: the OS lock (`flock`) on one file inside it, which
//! the OS drops when the holding process dies, so a dead holder never blocks the folder. The file
//! holds the holder's description while the lock is held, for the message of whoever is refused.

use crate::{Error, Result};
use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The lock file inside a locked folder (hidden; its content is the holder's description).
pub const LOCK_FILE: &str = ".uavcomp-lock";

/// How often [`FolderLock::acquire_within`] retries.
const POLL: Duration = Duration::from_millis(20);

/// An exclusive lock on a folder, held until dropped or [`FolderLock::release`]d.
#[derive(Debug)]
pub struct FolderLock {
    file: File,
    path: PathBuf,
    stale: Option<String>,
}

impl FolderLock {
    /// Takes the lock of `dir` (which must exist) at once, writing `holder` (who holds it, shown
    /// to anyone refused) into the lock file.
    ///
    /// # Errors
    /// [`Error::Busy`] naming the folder and the holder's description if a live process holds
    /// it; [`Error::Io`] naming the lock file.
    pub fn try_acquire(dir: &Path, holder: &str) -> Result<Self> {
        let path = dir.join(LOCK_FILE);
        let mut file = open(&path)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => return Err(busy(dir, &mut file)),
            Err(TryLockError::Error(e)) => return Err(Error::io("lock", &path, e)),
        }
        Self::hold(file, path, holder)
    }

    /// Takes the lock of `dir`, waiting at most `timeout` for a holder to release it (for short
    /// critical sections that several processes enter at once, e.g. the tasks of a job array).
    ///
    /// # Errors
    /// As [`Self::try_acquire`], [`Error::Busy`] once `timeout` has passed.
    pub fn acquire_within(dir: &Path, holder: &str, timeout: Duration) -> Result<Self> {
        let path = dir.join(LOCK_FILE);
        let mut file = open(&path)?;
        let t0 = Instant::now();
        loop {
            match file.try_lock() {
                Ok(()) => return Self::hold(file, path, holder),
                Err(TryLockError::WouldBlock) if t0.elapsed() < timeout => {
                    std::thread::sleep(POLL);
                }
                Err(TryLockError::WouldBlock) => return Err(busy(dir, &mut file)),
                Err(TryLockError::Error(e)) => return Err(Error::io("lock", &path, e)),
            }
        }
    }

    /// Writes `holder` into the (now locked) file and remembers what a dead holder left there.
    fn hold(mut file: File, path: PathBuf, holder: &str) -> Result<Self> {
        let mut previous = String::new();
        let _ = file.read_to_string(&mut previous);
        let stale = Some(previous.trim().to_string()).filter(|s| !s.is_empty());
        (|| {
            file.set_len(0)?;
            file.rewind()?;
            file.write_all(holder.as_bytes())?;
            file.sync_all()
        })()
        .map_err(|e| Error::io("write the lock file", &path, e))?;
        Ok(Self { file, path, stale })
    }

    /// The description a holder that died left in the lock file (its lock was taken over), if
    /// any. A holder that released the lock normally leaves none.
    pub fn stale(&self) -> Option<&str> {
        self.stale.as_deref()
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Clears the description and releases the lock (as dropping does).
    pub fn release(self) {}
}

impl Drop for FolderLock {
    /// A holder that lets go (normally or by unwinding) clears its description first, so only
    /// a process that died leaves one behind ([`FolderLock::stale`]).
    fn drop(&mut self) {
        let _ = self.file.set_len(0);
        let _ = self.file.unlock();
    }
}

fn open(path: &Path) -> Result<File> {
    OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
        .map_err(|e| Error::io("open the lock file", path, e))
}

fn busy(dir: &Path, file: &mut File) -> Error {
    let mut holder = String::new();
    let _ = file.read_to_string(&mut holder);
    let holder = holder.trim();
    Error::Busy {
        dir: dir.to_path_buf(),
        holder: if holder.is_empty() {
            "a run that is just starting".into()
        } else {
            holder.to_string()
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_held_lock_refuses_names_its_holder_and_is_free_after_release() {
        let d = std::env::temp_dir().join(format!("uavcomp-lock-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        let a = FolderLock::try_acquire(&d, "holder A").unwrap();
        let e = FolderLock::try_acquire(&d, "holder B").unwrap_err();
        assert!(
            matches!(&e, Error::Busy { holder, .. } if holder == "holder A"),
            "{e}"
        );
        let t0 = Instant::now();
        let e = FolderLock::acquire_within(&d, "B", Duration::from_millis(100)).unwrap_err();
        assert!(matches!(e, Error::Busy { .. }) && t0.elapsed() >= Duration::from_millis(100));
        a.release();
        let b = FolderLock::acquire_within(&d, "B", Duration::from_secs(5)).unwrap();
        assert!(b.stale().is_none());
        drop(b);
        let _ = std::fs::remove_dir_all(&d);
    }
}
