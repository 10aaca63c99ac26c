//! The crate's error type: every variant names the path or folder it concerns.

use std::path::PathBuf;

/// Errors of output writing.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An I/O operation failed on `path`.
    #[error("cannot {op} {}: {source}", path.display())]
    Io {
        /// What was being done ("create", "write", "rename … to", …).
        op: String,
        /// The path concerned.
        path: PathBuf,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// Another live run owns the output folder.
    #[error(
        "output folder {} is in use by another run ({holder}); wait for it to finish or choose another output folder",
        dir.display()
    )]
    Busy {
        /// The folder.
        dir: PathBuf,
        /// Who holds it (run id, process id, command), as written in its lock file.
        holder: String,
    },
    /// The folder holds files that no uavcomp run wrote.
    #[error(
        "output folder {} is not empty and was not written by a uavcomp run (no lock file, no REPORT.md): choose an empty or new folder",
        dir.display()
    )]
    Foreign {
        /// The folder.
        dir: PathBuf,
    },
    /// Writing was closed by [`crate::interrupt`] (Ctrl-C or SIGTERM).
    #[error("the run was interrupted: not writing {}", path.display())]
    Interrupted {
        /// The file that was not written.
        path: PathBuf,
    },
    /// A CSV record could not be encoded.
    #[error("cannot encode CSV for {}: {source}", path.display())]
    Csv {
        /// The file.
        path: PathBuf,
        /// The encoder's error.
        #[source]
        source: csv::Error,
    },
    /// A value could not be encoded as JSON.
    #[error("cannot encode JSON for {}: {source}", path.display())]
    Json {
        /// The file.
        path: PathBuf,
        /// The encoder's error.
        #[source]
        source: serde_json::Error,
    },
    /// A figure could not be drawn, or breaks a rule the plot layer enforces.
    #[error("plot {}: {message}", path.display())]
    Plot {
        /// The figure's stem (without extension).
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
}

/// `Result` with this crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// An [`Error::Io`] for `op` on `path`.
    pub(crate) fn io(op: &str, path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            op: op.to_string(),
            path: path.into(),
            source,
        }
    }
}
