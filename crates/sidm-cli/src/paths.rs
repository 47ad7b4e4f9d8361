//! Output paths that must not replace an input, or each other: the facade's check
//! ([`sidm::check_outputs`]) as a usage error (exit 2).

use crate::error::CliError;
use std::path::Path;

/// Refuse outputs (`(flag, path)`, the flag naming it in the message: `"OUT"`,
/// `"--report"`, ...) that name an input file or another output.
pub fn check_outputs(inputs: &[&Path], outputs: &[(&str, &Path)]) -> Result<(), CliError> {
    sidm::check_outputs(inputs, outputs).map_err(|e| CliError::Usage(e.to_string()))
}
