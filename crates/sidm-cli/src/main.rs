//! `sidm`: perceptually budgeted mesh decimation, command-line front end (SPEC §6).
//!
//! Exit codes: 0 success, 2 bad input or usage (one line on stderr), 1 any other failure.

mod alloc;
mod cmd;
mod error;
mod load;
mod paths;

use clap::{Parser, Subcommand};
use error::CliError;
use std::process::ExitCode;

/// Perceptually budgeted mesh decimation.
///
/// Input formats by extension: .obj, .ply (ascii/binary), .gltf/.glb.
/// `demo:` as an input path names the built-in procedural demo mesh.
#[derive(Parser, Debug)]
#[command(name = "sidm", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Counts, bounding box, borders, non-manifold elements, components
    Info(cmd::info::Args),
    /// Quadric edge-collapse decimation to a face count, a ratio, a perceptual budget or an error bound
    Simplify(cmd::flags::Args),
    /// Per-vertex Lee mesh saliency (text, one value per input vertex; or a heat-map PLY)
    Saliency(cmd::saliency::Args),
    /// SIDM between a source and a simplified mesh (salient information entropy)
    Compare(cmd::compare::Args),
    /// LOD chains: one level per SIDM budget, in one decimation pass; files or directories in parallel
    Lod(cmd::lod::Args),
    /// Contact sheet (PNG) of a mesh and its LODs, labelled with faces, SIDM, image error
    Render(cmd::render::Args),
}

fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Info(a) => cmd::info::run(a),
        Command::Simplify(a) => cmd::simplify::run(a),
        Command::Render(a) => cmd::render::run(a),
        Command::Lod(a) => cmd::lod::run(a),
        Command::Saliency(a) => cmd::saliency::run(a),
        Command::Compare(a) => cmd::compare::run(a),
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion)
                || matches!(e.kind(), ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand)
            {
                let _ = e.print();
                return if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                    ExitCode::from(2)
                } else {
                    ExitCode::SUCCESS
                };
            }
            // One clear line: clap's first line, without the usage block.
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("usage error").trim_start_matches("error: ");
            eprintln!("sidm: usage error: {first} (see `sidm --help`)");
            return ExitCode::from(2);
        }
    };
    match &cli.command {
        Command::Simplify(a) if !a.searched() => alloc::for_decimation(),
        _ => alloc::for_saliency(),
    }
    // A panic is a bug, never the answer to bad input; still, report it on one line.
    std::panic::set_hook(Box::new(|info| {
        let msg = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "panic".into());
        let loc = info.location().map(|l| format!(" at {}:{}", l.file(), l.line())).unwrap_or_default();
        eprintln!("sidm: internal error: {msg}{loc}");
    }));
    match std::panic::catch_unwind(|| run(cli)) {
        Ok(Ok(())) => ExitCode::SUCCESS,
        Ok(Err(e)) => {
            eprintln!("sidm: error: {e}");
            ExitCode::from(e.exit_code() as u8)
        }
        Err(_) => ExitCode::from(1),
    }
}
