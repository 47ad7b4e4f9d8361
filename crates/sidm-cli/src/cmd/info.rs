//! `sidm info FILE [--json]`: counts, bbox, borders, non-manifold elements, components.

use crate::error::CliError;
use crate::load::{load_mesh, print_stdout};
use serde_json::json;
use sidm_mesh::MeshInfo;
use std::path::PathBuf;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Input mesh (.obj, .ply, .gltf, .glb)
    pub input: PathBuf,
    /// Print one JSON object instead of text
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: Args) -> Result<(), CliError> {
    let loaded = load_mesh(&args.input)?;
    let i = MeshInfo::new(&loaded.mesh, &loaded.clean);
    if args.json {
        print_stdout(&(serde_json::to_string_pretty(&to_json(&args.input, &i))? + "\n"))?;
    } else {
        print_stdout(&to_text(&args.input, &i))?;
    }
    Ok(())
}

pub fn to_json(path: &std::path::Path, i: &MeshInfo) -> serde_json::Value {
    json!({
        "file": path.display().to_string(),
        "vertices": i.vertices,
        "faces": i.faces,
        "used_vertices": i.used_vertices,
        "edges": i.edges,
        "degenerate_faces": i.degenerate_faces,
        "dropped_faces": i.dropped_faces,
        "repeated_index_faces": i.repeated_index_faces,
        "duplicate_faces": i.duplicate_faces,
        "unreferenced_vertices": i.unreferenced_vertices,
        "boundary_edges": i.boundary_edges,
        "boundary_loops": i.boundary_loops,
        "non_manifold_edges": i.non_manifold_edges,
        "non_manifold_vertices": i.non_manifold_vertices,
        "components": i.components,
        "euler_characteristic": i.euler_characteristic,
        "bbox_min": i.bbox_min,
        "bbox_max": i.bbox_max,
        "diagonal": i.diagonal,
        "has_uv": i.has_uv,
        "has_normals": i.has_normals,
    })
}

fn to_text(path: &std::path::Path, i: &MeshInfo) -> String {
    let yn = |b: bool| if b { "yes" } else { "no" };
    format!(
        "file                  {}\n\
         vertices              {} ({} used, {} unreferenced)\n\
         faces                 {} ({} zero-area kept; dropped on load: {} repeated-index, {} duplicate)\n\
         edges                 {}\n\
         boundary              {} edges in {} loops\n\
         non-manifold          {} edges, {} vertices\n\
         components            {}\n\
         euler characteristic  {}\n\
         bbox                  [{:.6}, {:.6}, {:.6}] .. [{:.6}, {:.6}, {:.6}]\n\
         diagonal              {:.6}\n\
         uv / normals          {} / {}\n",
        path.display(),
        i.vertices,
        i.used_vertices,
        i.unreferenced_vertices,
        i.faces,
        i.degenerate_faces,
        i.repeated_index_faces,
        i.duplicate_faces,
        i.edges,
        i.boundary_edges,
        i.boundary_loops,
        i.non_manifold_edges,
        i.non_manifold_vertices,
        i.components,
        i.euler_characteristic,
        i.bbox_min[0],
        i.bbox_min[1],
        i.bbox_min[2],
        i.bbox_max[0],
        i.bbox_max[1],
        i.bbox_max[2],
        i.diagonal,
        yn(i.has_uv),
        yn(i.has_normals),
    )
}
