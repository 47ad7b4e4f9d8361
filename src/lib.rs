//! sidm: perceptually budgeted mesh decimation (the facade).
//!
//! One call does what `sidm simplify` does between reading and writing: [`simplify`]
//! cleans the mesh (SPEC §1), decimates it to a face count or ratio, or to the largest
//! reduction within a SIDM and/or image budget, and returns the mesh, the vertex map and
//! the `--report` JSON ([`report`]). The file formats are re-exported as [`io`].
//!
//! ```no_run
//! let mesh = sidm::io::read_mesh(std::path::Path::new("bunny.obj")).unwrap();
//! let opts = sidm::Options { budget: Some(0.05), ..Default::default() };
//! let out = sidm::simplify(&mesh, &opts).unwrap();
//! sidm::io::write_mesh(std::path::Path::new("bunny_lod.obj"), &out.mesh).unwrap();
//! println!("{}", out.report["sidm"]);
//! ```
//!
//! The crates underneath know nothing of each other's purpose: `sidm-qem` decimates and
//! calls a [`sidm_qem::StopRule`] at checkpoints, `sidm-saliency` computes SIDM. This crate
//! joins them: [`SidmEvaluator`] re-evaluates SIDM incrementally on the decimator's state,
//! and [`simplify_to_budget`] is the SPEC §5 loop (checkpoints, patience, rollback and
//! bisection by replay, a from-scratch check of the output), with SIDM and/or the image
//! error of `sidm-render` (issue 8) as its budgets. [`lod_chain`] runs the same loop once
//! per budget of an increasing list, each level continuing from the previous one (issue 6).
//! [`simplify_scene`] and [`lod_scene`] do either for every mesh of a glTF scene (issue 20).
//!
//! ```no_run
//! use sidm::{simplify_to_budget, BudgetOptions, DecimateOptions};
//! let mesh = sidm::shapes::demo();
//! let floor = DecimateOptions { ratio: sidm::DEFAULT_FLOOR_RATIO, ..Default::default() };
//! let opts = BudgetOptions { budget: Some(0.05), ..Default::default() };
//! let r = simplify_to_budget(&mesh, &floor, &opts, &mut |_| {}).unwrap();
//! assert!(r.sidm.unwrap() <= 0.05);
//! ```

mod budget;
mod checkpoint;
pub mod density;
mod error;
mod evaluator;
mod inputs;
mod lod;
pub mod lod_files;
mod lod_plan;
mod measures;
mod options;
mod output_paths;
mod pipeline;
pub mod report;
mod scene;
mod scene_lod_files;
mod search;
mod simplify;

pub use budget::{simplify_to_budget, BudgetResult};
pub use checkpoint::ms;
pub use checkpoint::{BudgetStop, BudgetTimes, Checkpoint, CheckpointKind, Values};
pub use error::BudgetError;
pub use evaluator::{CurvatureState, Evaluation, Link, SidmEvaluator, ESTIMATE_MODE};
pub use lod::{lod_chain, sorted_budgets, LodChain, LodLevel, LodOptions};
pub use lod_files::{lod_batch_json, lod_jobs, run_lod_job, run_lod_jobs};
pub use lod_plan::{LodDone, LodFormat, LodJob, LodPlan};
pub use options::{BudgetOptions, Estimates, DEFAULT_FLOOR_RATIO, DEFAULT_MAX_ERROR};
pub use output_paths::check_outputs;
pub use scene::{
    lod_scene, simplify_scene, MeshChain, MeshOutcome, SceneLevel, SceneOptions, SceneResult, SceneTarget,
};
pub use sidm_io as io;
pub use sidm_mesh::{shapes, Mesh};
pub use sidm_qem::{
    decimate, decimate_owned, Control, DecimateOptions, Decimator, StateView, StopRule, TargetOnly,
};
pub use sidm_saliency::CurvatureKind;
pub use simplify::{simplify, simplify_owned, Options, Simplified};
