//! The cli crate's error type: every failure is a value with a message that names what went wrong.

use std::path::PathBuf;

/// Errors of the `uavcomp` command and its library.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A parameter (flag, TOML key, study axis) is outside its domain.
    #[error("invalid {name} = {value}: must be {valid}")]
    Invalid {
        /// Parameter name (flag or key), with its unit.
        name: String,
        /// The offending value as given.
        value: String,
        /// The valid range, in words.
        valid: String,
    },
    /// A TOML or JSON document could not be read into the expected structure.
    #[error("{}: {message}", path.display())]
    Parse {
        /// The file (or `--flags` for command-line values).
        path: PathBuf,
        /// The parser's message (names the key).
        message: String,
    },
    /// The network model rejected a parameter.
    #[error(transparent)]
    Model(#[from] uavcomp::stochgeo::Error),
    /// The Monte Carlo engine rejected its configuration.
    #[error(transparent)]
    Engine(#[from] uavcomp::montecarlo::Error),
    /// An analysis route failed for this network.
    #[error("analysis {variant}: {source}")]
    Analysis {
        /// The variant's name.
        variant: String,
        /// Why.
        source: uavcomp::stochgeo::Error,
    },
    /// A design problem was refused, or its optimisation failed (`uavcomp optimize`).
    #[error(transparent)]
    Design(#[from] design::Error),
    /// A computed number is NaN or infinite: it is never printed or written.
    #[error("{what} is not finite ({value}) at {context}")]
    NonFinite {
        /// Which output.
        what: String,
        /// The value obtained.
        value: f64,
        /// Where (the scenario's parameters).
        context: String,
    },
    /// Partial results do not fit together (other study, overlap, gaps), or a study folder
    /// belongs to another study.
    #[error("{0}")]
    Parts(String),
    /// An input file (a study, a scenario) cannot be read: bad input, exit 2.
    #[error("cannot read {}: {source}", path.display())]
    Input {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A part file that is not what it was when written (checksum, content or name).
    #[error("{}: {reason}", path.display())]
    CorruptPart {
        /// The part file.
        path: PathBuf,
        /// What is wrong, and what to do.
        reason: String,
    },
    /// An error with where it happened: the file, the point.
    #[error("{context}: {source}")]
    Context {
        /// Where (a file's path, `point 3 (alpha=2.5)`).
        context: String,
        /// The error.
        source: Box<Error>,
    },
    /// Writing outputs failed (a busy folder, I/O), from the `output` crate.
    #[error(transparent)]
    Output(#[from] output::Error),
    /// An I/O operation failed on `path`.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// Slurm (or the local one-node cluster) failed.
    #[error("slurm: {0}")]
    Slurm(String),
}

impl Error {
    /// The process exit code: 2 for bad input (parameters, files that do not parse, results that
    /// cannot be represented), 1 for environment failures (I/O, Slurm).
    pub fn exit_code(&self) -> i32 {
        match self {
            Self::Io { .. }
            | Self::Slurm(_)
            | Self::Output(output::Error::Io { .. } | output::Error::Interrupted { .. }) => 1,
            Self::Context { source, .. } => source.exit_code(),
            _ => 2,
        }
    }

    /// The same error with `context` (a point, a key) in front of its message.
    pub fn context(self, context: impl Into<String>) -> Self {
        Self::Context {
            context: context.into(),
            source: Box::new(self),
        }
    }

    /// The same error naming the file it concerns, unless its message already starts with it.
    pub fn in_file(self, path: &std::path::Path) -> Self {
        let shown = path.display().to_string();
        if self.to_string().starts_with(&shown) {
            self
        } else {
            self.context(shown)
        }
    }

    /// The innermost error (below every [`Error::Context`]).
    pub fn root(&self) -> &Self {
        match self {
            Self::Context { source, .. } => source.root(),
            other => other,
        }
    }

    /// An [`Error::Input`] naming the path.
    pub fn input(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Input {
            path: path.into(),
            source,
        }
    }

    /// An [`Error::Invalid`] from displayable parts.
    pub fn invalid(
        name: impl Into<String>,
        value: impl std::fmt::Display,
        valid: impl Into<String>,
    ) -> Self {
        Self::Invalid {
            name: name.into(),
            value: value.to_string(),
            valid: valid.into(),
        }
    }

    /// An [`Error::Io`] naming the path.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            source,
        }
    }
}

/// Result alias of the cli crate.
pub type Result<T> = std::result::Result<T, Error>;

/// `x` if finite, else [`Error::NonFinite`] naming `what` and `context`.
///
/// # Errors
/// NaN or ±∞.
pub fn finite(what: &str, x: f64, context: &str) -> Result<f64> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(Error::NonFinite {
            what: what.into(),
            value: x,
            context: context.into(),
        })
    }
}
