//! `sidm-bench`: runs the comparison and writes the JSON report and the Markdown table.
//!
//! ```text
//! sidm-bench [--meshes bunny,fandisk] [--ratios 0.5,0.1,0.02] [--reps 3]
//!            [--tools sidm,sidm-no-flip-guard,sidm-weld,meshlab,meshopt] [--meshes-dir DIR] [--python python3]
//!            [--out-json FILE] [--out-md FILE]
//! ```

use anyhow::{bail, Context, Result};
use clap::Parser;
use sidm_bench::harness::{default_meshes_dir, Config};
use sidm_bench::report::{to_json, to_markdown, utc_now};
use sidm_bench::Tool;
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(name = "sidm-bench", about = "Compare sidm with MeshLab and meshoptimizer")]
struct Cli {
    /// Comma-separated mesh names (files NAME.obj in --meshes-dir).
    #[arg(long, value_delimiter = ',', default_value = "fandisk,bunny,nefertiti,igea,mountain,dragon")]
    meshes: Vec<String>,
    /// Comma-separated fractions of the faces to keep.
    #[arg(long, value_delimiter = ',', default_value = "0.5,0.1,0.02")]
    ratios: Vec<f64>,
    /// Repetitions per decimation (the median time is reported).
    #[arg(long, default_value_t = 3)]
    reps: usize,
    /// Tools: sidm, sidm-no-flip-guard, sidm-weld, meshlab (both settings), meshlab-default,
    /// meshlab-normal-boundary, meshopt.
    #[arg(long, value_delimiter = ',', default_value = "sidm,sidm-no-flip-guard,meshlab,meshopt")]
    tools: Vec<String>,
    /// Directory of the shared meshes.
    #[arg(long)]
    meshes_dir: Option<PathBuf>,
    /// Python interpreter with pymeshlab.
    #[arg(long, default_value = "python3")]
    python: String,
    /// JSON report path.
    #[arg(long)]
    out_json: Option<PathBuf>,
    /// Markdown table path.
    #[arg(long)]
    out_md: Option<PathBuf>,
}

fn parse_tools(names: &[String]) -> Result<Vec<Tool>> {
    let mut tools = Vec::new();
    for n in names {
        match n.as_str() {
            "sidm" => tools.push(Tool::Sidm),
            "sidm-no-flip-guard" => tools.push(Tool::SidmNoFlipGuard),
            "sidm-weld" => tools.push(Tool::SidmWeld),
            "meshlab" => tools.extend([Tool::MeshlabDefault, Tool::MeshlabBest]),
            "meshlab-default" => tools.push(Tool::MeshlabDefault),
            "meshlab-normal-boundary" => tools.push(Tool::MeshlabBest),
            "meshopt" => tools.push(Tool::Meshopt),
            other => bail!("unknown tool {other:?}"),
        }
    }
    tools.dedup();
    Ok(tools)
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    if let Some(r) = cli.ratios.iter().find(|r| !(**r > 0.0 && **r <= 1.0)) {
        bail!("--ratios: {r} is outside (0, 1]");
    }
    if cli.reps == 0 {
        bail!("--reps must be at least 1");
    }
    let config = Config {
        meshes: cli.meshes,
        ratios: cli.ratios,
        reps: cli.reps,
        meshes_dir: cli.meshes_dir.unwrap_or_else(default_meshes_dir),
        tools: parse_tools(&cli.tools)?,
        python: cli.python,
        ..Default::default()
    };
    let report = sidm_bench::run(&config, |line| eprintln!("{line}"))?;
    let date = utc_now();
    let json = serde_json::to_string_pretty(&to_json(&report, &date))?;
    let md = to_markdown(&report, &date);
    match &cli.out_json {
        Some(p) => std::fs::write(p, json).with_context(|| format!("writing {}", p.display()))?,
        None => println!("{json}"),
    }
    match &cli.out_md {
        Some(p) => std::fs::write(p, &md).with_context(|| format!("writing {}", p.display()))?,
        None => print!("{md}"),
    }
    Ok(())
}
