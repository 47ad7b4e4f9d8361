//! Contact sheet of OBJ meshes framed on the first one (the source):
//! `cargo run --release -p sidm-render --example contact_sheet -- OUT.png SOURCE.obj [OTHER.obj ...]`
//! Each row is labelled with the file name and face count; the other meshes also get their
//! image error against the source (1 - mean SSIM over 24 views, in percent).

use sidm_mesh::Mesh;
use sidm_render::*;
use std::path::Path;

fn load(path: &str) -> Mesh {
    let opts = tobj::LoadOptions { triangulate: true, ..Default::default() };
    let (models, _) = tobj::load_obj(path, &opts).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut m = Mesh::default();
    for model in models {
        let base = m.positions.len() as u32;
        m.positions.extend(model.mesh.positions.chunks(3).map(|p| [p[0], p[1], p[2]]));
        m.faces.extend(model.mesh.indices.chunks(3).map(|f| [base + f[0], base + f[1], base + f[2]]));
    }
    sidm_mesh::clean(m).unwrap_or_else(|e| panic!("{path}: {e}")).0
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 2 {
        eprintln!("usage: contact_sheet OUT.png SOURCE.obj [OTHER.obj ...]");
        std::process::exit(2);
    }
    let meshes: Vec<Mesh> = args[1..].iter().map(|p| load(p)).collect();
    let source = PreparedSource::new(&meshes[0], &ImageOptions::default()).expect("renderable source");
    let rows: Vec<(&Mesh, String)> = meshes
        .iter()
        .zip(&args[1..])
        .enumerate()
        .map(|(k, (m, path))| {
            let name =
                Path::new(path).file_stem().map_or(String::new(), |s| s.to_string_lossy().into_owned());
            let mut label = format!("{name} {} faces", m.faces.len());
            if k > 0 {
                let e = source.compare(m).expect("renderable mesh");
                label += &format!(" image error {:.2}%", 100.0 * e.error());
            }
            (m, label)
        })
        .collect();
    let sheet =
        contact_sheet(&rows, source.framing(), &orbit_views(4), &SheetOptions::default()).expect("sheet");
    save_png(&sheet, Path::new(&args[0])).expect("writable output");
}
