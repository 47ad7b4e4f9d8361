//! The CLI's error contract (SPEC §6): bad input or usage → exit 2, anything else → 1,
//! always one line on stderr.

use sidm::BudgetError;
use sidm_qem::QemError;
use std::fmt;
use std::path::Path;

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

impl CliError {
    /// The facade's error as the CLI's, for `file` when given: options out of range are
    /// usage errors named by their flag, input that cannot be measured or decimated is bad
    /// input, the rest (a failed write, a mesh too large for the decimator) exit 1.
    pub fn from_facade(e: BudgetError, file: Option<&Path>) -> CliError {
        let message = facade_message(&e);
        let named = || match file {
            Some(f) => format!("{}: {message}", f.display()),
            None => message.clone(),
        };
        match facade_kind(&e) {
            Kind::Usage if matches!(e, BudgetError::BadOption(_) | BudgetError::OutOfRange { .. }) => {
                CliError::Usage(message)
            }
            Kind::Usage => CliError::Usage(named()),
            Kind::Input => CliError::Input(named()),
            Kind::Other => CliError::Other(anyhow::anyhow!("{}", named())),
        }
    }
}

enum Kind {
    Usage,
    Input,
    Other,
}

/// Which exit code a facade error gets: 2 for usage and bad input, 1 for the rest.
fn facade_kind(e: &BudgetError) -> Kind {
    match e {
        BudgetError::File { inner, .. } => facade_kind(inner),
        BudgetError::BadOption(_) | BudgetError::OutOfRange { .. } => Kind::Usage,
        BudgetError::Qem(q) => qem_kind(q),
        BudgetError::Io(sidm_io::IoError::Write { .. }) => Kind::Other,
        BudgetError::DegenerateSource
        | BudgetError::Mesh(_)
        | BudgetError::Io(_)
        | BudgetError::Saliency(_)
        | BudgetError::Render(_)
        | BudgetError::Spatial(_) => Kind::Input,
    }
}

/// The decimator's errors: option errors are usage, an invalid mesh is bad input, a mesh
/// beyond the decimator's 32-bit corner ids (a resource limit) and a replay of the wrong
/// records (a bug) exit 1.
fn qem_kind(e: &QemError) -> Kind {
    match e {
        QemError::ZeroTarget | QemError::BadRatio(_) | QemError::BadOption { .. } => Kind::Usage,
        QemError::IndexOutOfRange { .. } | QemError::NonFinite(_) | QemError::BadAttribute { .. } => {
            Kind::Input
        }
        QemError::TooLarge(_) | QemError::ReplayMismatch { .. } => Kind::Other,
    }
}

/// The facade's message with the CLI's words: an option named by its flag, the degenerate
/// source's way out.
pub fn facade_message(e: &BudgetError) -> String {
    match e {
        BudgetError::File { path, inner } => format!("{}: {}", path.display(), facade_message(inner)),
        BudgetError::OutOfRange { option, why } => format!("{} {why}", flag(option)),
        BudgetError::DegenerateSource => format!("{e}; use --faces or --ratio instead"),
        e => e.to_string(),
    }
}

/// The flag that sets a facade option (the names of [`BudgetError::OutOfRange`]).
fn flag(option: &str) -> &str {
    match option {
        "budget" => "--budget",
        "image_budget" => "--image-budget",
        "max_error" => "--max-error",
        "batch" => "--batch",
        "resolution" => "--resolution",
        "bins" => "--bins",
        "faces" => "--faces",
        "ratio" => "--ratio",
        "budgets" => "--budgets",
        "format" => "--format",
        "out_dir" => "--out-dir",
        "compress" => "--compress",
        other => other,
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
