//! The decimators under comparison and what a run of one returns.

use serde::Serialize;
use sidm_mesh::Mesh;

/// Untimed calls before a job's timed repetitions, for every tool (MeshLab's script too).
/// Two threads idle for a second (while MeshLab ran) took sidm's first two fandisk calls
/// from ~9 to 15–19 ms; one thread was not affected.
pub const WARMUP: usize = 1;

/// A decimator and its setting.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Tool {
    /// `sidm_qem::decimate` with default options.
    Sidm,
    /// `sidm_qem::decimate` without the source-flip guard (`source_flip_guard: false`).
    SidmNoFlipGuard,
    /// `sidm_qem::decimate` welding coincident positions of plain meshes too
    /// (`weld: Weld::Always`).
    SidmWeld,
    /// MeshLab's quadric edge collapse with its default parameters.
    MeshlabDefault,
    /// MeshLab with `preservenormal=True, preserveboundary=True` (its most accurate
    /// setting on these meshes, SPEC §7).
    MeshlabBest,
    /// `meshopt::simplify` with no error limit.
    Meshopt,
}

impl Tool {
    pub fn name(self) -> &'static str {
        match self {
            Tool::Sidm => "sidm",
            Tool::SidmNoFlipGuard => "sidm-no-flip-guard",
            Tool::SidmWeld => "sidm-weld",
            Tool::MeshlabDefault => "meshlab-default",
            Tool::MeshlabBest => "meshlab-normal-boundary",
            Tool::Meshopt => "meshopt",
        }
    }

    pub fn is_meshlab(self) -> bool {
        matches!(self, Tool::MeshlabDefault | Tool::MeshlabBest)
    }
}

/// One decimation: the output (of the last repetition) and the time of every repetition.
#[derive(Debug, Clone)]
pub struct Outcome {
    pub mesh: Mesh,
    /// Decimation time alone, milliseconds, one per repetition.
    pub times_ms: Vec<f64>,
    /// UV-flipped faces counted exactly from the tool's own correspondence (`uv_flips.rs`),
    /// when it gives one.
    pub uv_flipped: Option<usize>,
}

/// Median of `xs` (mean of the two middle values for an even count; NaN if empty).
pub fn median(xs: &[f64]) -> f64 {
    if xs.is_empty() {
        return f64::NAN;
    }
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn medians() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
        assert!(median(&[]).is_nan());
    }
}
