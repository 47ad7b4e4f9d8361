//! The CLI's error contract (SPEC §6): bad input or usage → exit 2, anything else → 1,
//! always one line on stderr.

use std::fmt;

#[derive(Debug)]
pub enum CliError {
    /// Wrong arguments (exit 2).
    Usage(String),
    /// A file that cannot be read or is not a valid mesh, or an output path that cannot be
    /// written (exit 2). The message names the file (and line, for text formats).
    Input(String),
    /// Any other failure (exit 1).
    Other(anyhow::Error),
}

impl CliError {
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::Usage(_) | CliError::Input(_) => 2,
            CliError::Other(_) => 1,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Usage(m) | CliError::Input(m) => f.write_str(m),
            // `{:#}` prints the whole context chain on one line.
            CliError::Other(e) => write!(f, "{e:#}"),
        }
    }
}

impl From<sidm_io::IoError> for CliError {
    /// Unreadable or invalid input and output paths that cannot be written to (a
    /// directory, a missing folder) are exit 2; a write that fails on the way (disk full,
    /// I/O error) is exit 1.
    fn from(e: sidm_io::IoError) -> Self {
        match e {
            sidm_io::IoError::Write { .. } => CliError::Other(e.into()),
            e => CliError::Input(e.to_string()),
        }
    }
}

impl From<anyhow::Error> for CliError {
    fn from(e: anyhow::Error) -> Self {
        CliError::Other(e)
    }
}

impl From<serde_json::Error> for CliError {
    fn from(e: serde_json::Error) -> Self {
        CliError::Other(e.into())
    }
}
