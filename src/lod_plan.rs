//! What every job of an LOD batch shares ([`LodPlan`]: budgets, floor, options, output folder
//! and format) and what one job is and returns ([`LodJob`], [`LodDone`]); the names of the
//! files a job writes and the `MSFT_lod` screen coverage of its levels. Used by
//! `lod_files.rs` (mesh files) and `scene_lod_files.rs` (glTF scenes).

use crate::options::out_of_range;
use crate::{sorted_budgets, BudgetError, LodOptions};
use serde_json::Value;
use sidm_qem::DecimateOptions;
use std::path::{Path, PathBuf};

/// Output mesh format of an LOD chain.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LodFormat {
    Obj,
    Gltf,
    Glb,
}

impl LodFormat {
    pub fn ext(self) -> &'static str {
        match self {
            LodFormat::Obj => "obj",
            LodFormat::Gltf => "gltf",
            LodFormat::Glb => "glb",
        }
    }

    /// `obj`, `gltf` or `glb`.
    pub fn parse(name: &str) -> Result<LodFormat, BudgetError> {
        match name {
            "obj" => Ok(LodFormat::Obj),
            "gltf" => Ok(LodFormat::Gltf),
            "glb" => Ok(LodFormat::Glb),
            _ => Err(out_of_range("format", format!("must be obj, gltf or glb, got {name:?}"))),
        }
    }
}

/// What every job of a batch shares.
#[derive(Debug, Clone, PartialEq)]
pub struct LodPlan {
    /// Sorted increasingly, distinct (see [`sorted_budgets`]).
    pub budgets: Vec<f64>,
    /// The decimator's options; its face target is the floor of every level.
    pub floor: DecimateOptions,
    pub opts: LodOptions,
    pub out_dir: PathBuf,
    pub format: LodFormat,
    /// glTF outputs written with EXT_meshopt_compression (a glTF input's scene only).
    pub compress: bool,
}

impl LodPlan {
    /// Check the options (budgets sorted here) before any work; messages name the option.
    pub fn new(
        budgets: &[f64],
        floor: DecimateOptions,
        opts: LodOptions,
        out_dir: &Path,
        format: LodFormat,
    ) -> Result<LodPlan, BudgetError> {
        let budgets = sorted_budgets(budgets)?;
        opts.level(budgets[0]).validate()?;
        floor.validate()?;
        if out_dir.exists() && !out_dir.is_dir() {
            return Err(out_of_range("out_dir", format!("{}: not a directory", out_dir.display())));
        }
        Ok(LodPlan { budgets, floor, opts, out_dir: out_dir.to_path_buf(), format, compress: false })
    }

    /// The file of level `k` (0 = the source) of the input with stem `stem`.
    pub fn level_name(&self, stem: &str, k: usize) -> String {
        format!("{stem}_lod{k}.{}", self.format.ext())
    }

    /// The file with every distinct level (MSFT_lod), for glTF and GLB.
    pub fn lods_name(&self, stem: &str) -> Option<String> {
        (self.format != LodFormat::Obj).then(|| format!("{stem}_lods.{}", self.format.ext()))
    }

    /// The per-level summary.
    pub fn summary_name(stem: &str) -> String {
        format!("{stem}_lod.json")
    }

    /// No output of any job may replace an input of the run (`sidm lod dir --out-dir dir`
    /// run a second time would read `m_lod0.obj` while `m.obj`'s chain replaces it): every
    /// name a job can write (`STEM_lod0..=N`, `STEM_lods`, `STEM_lod.json`) against every
    /// input ([`crate::check_outputs`]).
    pub fn check_outputs(&self, jobs: &[LodJob]) -> Result<(), BudgetError> {
        let mut names: Vec<(String, PathBuf)> = Vec::new();
        for j in jobs {
            let flag = format!("the output of {}:", j.path.display());
            names.extend(self.outputs(&j.stem).into_iter().map(|p| (flag.clone(), p)));
        }
        let inputs: Vec<&Path> = jobs.iter().map(|j| j.path.as_path()).collect();
        let outputs: Vec<(&str, &Path)> = names.iter().map(|(f, p)| (f.as_str(), p.as_path())).collect();
        crate::check_outputs(&inputs, &outputs)
    }

    /// Every file the job of `stem` can write.
    pub fn outputs(&self, stem: &str) -> Vec<PathBuf> {
        (0..=self.budgets.len())
            .map(|k| self.level_name(stem, k))
            .chain(self.lods_name(stem))
            .chain([Self::summary_name(stem)])
            .map(|f| self.out_dir.join(f))
            .collect()
    }
}

/// One input mesh.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LodJob {
    pub path: PathBuf,
    /// Output names start with it (the file stem; `demo` for `demo:`).
    pub stem: String,
}

/// A finished job: its summary (the `_lod.json` object) and what the CLI's table shows.
#[derive(Debug, Clone)]
pub struct LodDone {
    pub summary: Value,
    /// Faces per level (level 0 first) and whether the level is reused.
    pub faces: Vec<(usize, bool)>,
    /// SIDM per level from level 1.
    pub sidm: Vec<f64>,
    pub ms: f64,
}

/// `c_k = 0.5 · sqrt(F_k / F_0)`, the last one at most 0.01 (see the module docs).
pub fn screen_coverage(faces: &[usize]) -> Vec<f64> {
    let f0 = faces[0].max(1) as f64;
    let mut c: Vec<f64> = faces.iter().map(|&f| 0.5 * (f as f64 / f0).sqrt()).collect();
    if let Some(last) = c.last_mut() {
        *last = last.min(0.01);
    }
    c
}
