//! `sidm.lod`'s batch (what `sidm lod ... --json` does, through [`sidm::lod_files`], so the
//! files and summaries are the CLI's; its inputs as `sidm lod` lists and checks them),
//! and the size of the thread pool (a Dask worker uses its own share of the cores).

use crate::error::to_py;
use crate::simplify::{check_target, curvature, estimates, DecimationArgs};
use pyo3::prelude::*;
use sidm::{lod_batch_json, lod_jobs, run_lod_jobs, LodFormat, LodJob, LodOptions, LodPlan};
use std::path::PathBuf;
use std::time::Instant;

/// The keyword options of `sidm.lod`.
#[derive(FromPyObject)]
#[pyo3(from_item_all)]
pub struct LodArgs {
    target_faces: Option<usize>,
    ratio: Option<f64>,
    batch: f64,
    patience: usize,
    resolution: Option<usize>,
    max_error: f64,
    estimates: String,
    curvature: String,
    bins: Option<usize>,
}

impl LodArgs {
    fn plan(
        &self,
        decimation: &DecimationArgs,
        budgets: &[f64],
        out_dir: &std::path::Path,
        format: &str,
    ) -> PyResult<LodPlan> {
        check_target(self.target_faces, self.ratio)?;
        let floor = sidm::DecimateOptions {
            target_faces: self.target_faces,
            ratio: self.ratio.unwrap_or(sidm::DEFAULT_FLOOR_RATIO),
            ..decimation.options()
        };
        let opts = LodOptions {
            batch: self.batch,
            patience: self.patience,
            resolution: self.resolution,
            curvature: curvature(&self.curvature)?,
            bins: self.bins,
            max_error: Some(self.max_error),
            estimates: estimates(&self.estimates)?,
            ..Default::default()
        };
        let format = LodFormat::parse(format).map_err(to_py)?;
        LodPlan::new(budgets, floor, opts, out_dir, format).map_err(to_py)
    }
}

/// A batch of LOD chains as `sidm lod INPUTS --json` runs it, checked before any work
/// (options, inputs, no output naming an input).
#[pyclass(name = "LodBatch", module = "sidm", frozen)]
pub struct LodBatch {
    plan: LodPlan,
    jobs: Vec<LodJob>,
}

#[pymethods]
impl LodBatch {
    #[new]
    fn new(
        inputs: Vec<PathBuf>,
        budgets: Vec<f64>,
        out_dir: PathBuf,
        format: &str,
        options: LodArgs,
        decimation: DecimationArgs,
    ) -> PyResult<Self> {
        let plan = options.plan(&decimation, &budgets, &out_dir, format)?;
        let jobs = lod_jobs(&inputs).map_err(to_py)?;
        plan.check_outputs(&jobs).map_err(to_py)?;
        Ok(LodBatch { plan, jobs })
    }

    /// The input files in the order `sidm lod` runs them (a directory's sorted by name).
    #[getter]
    fn inputs(&self) -> Vec<PathBuf> {
        self.jobs.iter().map(|j| j.path.clone()).collect()
    }

    /// Run every job (in parallel); the `sidm lod --json` object as JSON text. A lone
    /// input's failure is raised; with several, failures are listed.
    fn run(&self, py: Python<'_>) -> PyResult<String> {
        let t0 = Instant::now();
        let results = py.detach(|| run_lod_jobs(&self.jobs, &self.plan, &|_, _, _| {}));
        if let [Err(e)] = results.as_slice() {
            return Err(to_py(e));
        }
        let v = lod_batch_json(&self.jobs, &results, t0.elapsed().as_secs_f64() * 1e3);
        serde_json::to_string(&v).map_err(to_py)
    }
}

/// Size the thread pool before any work: `threads` threads (≥ 1). False when the pool was
/// already running (its size then stays).
#[pyfunction]
pub fn set_threads(threads: usize) -> bool {
    rayon::ThreadPoolBuilder::new().num_threads(threads.max(1)).build_global().is_ok()
}
