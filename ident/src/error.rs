//! The error type of the identification crate.

use furuta_model::ModelError;
use thiserror::Error;

/// Everything that can go wrong while reading logs or fitting parameters.
///
/// How a fit *ended* (converged, iteration limit, not identifiable) is a
/// `FitStatus`, not an error.
#[derive(Debug, Error)]
pub enum IdentError {
    /// A problem at a place in a log file.
    #[error("{file}: line {line}, column {column}: {message}")]
    Log {
        /// The file as given.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column (the field number for CSV cells).
        column: usize,
        /// What is wrong there and, where it helps, what to do.
        message: String,
    },
    /// A problem with a log file as a whole (too short, not uniformly sampled, …).
    #[error("{file}: {message}")]
    LogFile {
        /// The file as given.
        file: String,
        /// What is wrong.
        message: String,
    },
    /// A file that could not be read or written.
    #[error("{file}: {error}")]
    Io {
        /// The file as given.
        file: String,
        /// The operating system's error (shown in the message, not chained, so
        /// it is printed once).
        error: std::io::Error,
    },
    /// An option or setting that cannot be used.
    #[error("invalid option `{name}`: {message}")]
    InvalidOption {
        /// The option's name, as on the command line.
        name: String,
        /// Why it is rejected.
        message: String,
    },
    /// A numerical solver could not produce a result.
    #[error("{stage}: {message}")]
    Solver {
        /// The stage that failed (`least squares`, `consistent least squares`, `output error`).
        stage: &'static str,
        /// What happened.
        message: String,
    },
    /// An error of the model (invalid parameters, integration failure).
    #[error(transparent)]
    Model(#[from] ModelError),
}
