//! The library's typed error. Every variant names the offending item and its
//! value, so that the binary can print it as one line.

use std::fmt;

/// Result alias used across the library.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// What went wrong, with enough context for a one-line message.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A model or solver parameter outside its admissible range.
    #[error("parameter `{name}` = {value} is not allowed: {allowed}")]
    Parameter {
        /// Parameter name as used in files and on the command line (`alpha`, `x_y`, …).
        name: String,
        /// The rejected value (SI).
        value: f64,
        /// What would have been accepted.
        allowed: String,
    },
    /// A required parameter is missing or one does not belong to the law.
    #[error("{0}")]
    Spec(String),
    /// Invalid input data or configuration, already located (`file: line N: …`).
    #[error("{0}")]
    Input(String),
    /// A numerical procedure did not reach its tolerance.
    #[error("{what} did not converge: {detail}")]
    NoConvergence {
        /// The procedure (e.g. "steady cycle at X = 0.012 m").
        what: String,
        /// Why (iterations, last residual).
        detail: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {err}")]
    Io {
        /// The file.
        path: String,
        /// The underlying error (in the message, not chained).
        err: std::io::Error,
    },
    /// Plot rendering failed.
    #[error("plot {path}: {msg}")]
    Plot {
        /// Output file.
        path: String,
        /// Backend message.
        msg: String,
    },
}

impl Error {
    /// Build a [`Error::Parameter`].
    pub fn param(name: &str, value: f64, allowed: impl fmt::Display) -> Self {
        Error::Parameter { name: name.to_string(), value, allowed: allowed.to_string() }
    }

    /// True when the error is the user's input (the binary exits 2), false
    /// when a computation failed to converge or the system failed.
    pub fn is_input_error(&self) -> bool {
        matches!(self, Error::Parameter { .. } | Error::Spec(_) | Error::Input(_) | Error::Io { .. })
    }
}
