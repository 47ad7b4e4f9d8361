//! Issue 19: coincident positions are one vertex for topology (`DecimateOptions::weld`), so a
//! seam an exporter split (OBJ repeats positions where the UV changes) never opens.

use sidm_mesh::{shapes, weld_coincident, welded_geometry, Mesh, Topology, Wedges};
use sidm_qem::{decimate, DecimateOptions, Weld};

/// A height field whose faces right of x = 0.5 use copies of the middle column's vertices
/// (as an OBJ exporter writes a UV seam), UVs per vertex with the copies shifted by 0.5.
fn split_height_field() -> (Mesh, usize) {
    let n = 16;
    let mut m = shapes::height_field(n, n, 1.0, |x, y| 0.1 * (6.0 * x).sin() * (4.0 * y).cos());
    let mid: Vec<u32> =
        (0..m.positions.len() as u32).filter(|&v| m.positions[v as usize][0] == 0.5).collect();
    let mut copy = vec![u32::MAX; m.positions.len()];
    for &v in &mid {
        copy[v as usize] = m.positions.len() as u32;
        let p = m.positions[v as usize];
        m.positions.push(p);
    }
    let right: Vec<bool> =
        m.faces.iter().map(|t| t.iter().map(|&v| m.positions[v as usize][0]).sum::<f64>() > 1.5).collect();
    for (t, &r) in m.faces.iter_mut().zip(&right) {
        if r {
            *t = t.map(|v| if copy[v as usize] != u32::MAX { copy[v as usize] } else { v });
        }
    }
    let first_copy = copy.len();
    let values = (0..m.positions.len())
        .map(|v| {
            let p = m.positions[v];
            [p[0] + if v >= first_copy { 0.5 } else { 0.0 }, p[1]]
        })
        .collect();
    let corners = m.faces.clone();
    m.uv = Some(Wedges { values, corners });
    (m, mid.len())
}

fn welded_border_loops(m: &Mesh) -> usize {
    let (m, _) = welded_geometry(m);
    Topology::new(&m).boundary_loops(&m).len()
}

#[test]
fn issue_19_a_split_seam_stays_closed() {
    let (input, seam) = split_height_field();
    assert_eq!(welded_border_loops(&input), 1);
    let opts = DecimateOptions { ratio: 0.15, ..Default::default() };
    let out = decimate(&input, &opts).unwrap();
    assert_eq!(out.stats.welded_vertices, seam);
    assert_eq!(welded_border_loops(&out.mesh), 1, "the seam opened");
    // One vertex per position in the output.
    let mut faces = out.mesh.faces.clone();
    assert_eq!(weld_coincident(&out.mesh.positions, &mut faces).merged_vertices, 0);
    assert!(out.mesh.faces.len() <= input.faces.len() / 4, "{} faces", out.mesh.faces.len());
    let unwelded = decimate(&input, &DecimateOptions { weld: Weld::Never, ..opts }).unwrap();
    eprintln!("unwelded: {} welded border loops", welded_border_loops(&unwelded.mesh));
    assert_eq!(unwelded.stats.welded_vertices, 0);
}

#[test]
fn issue_19_plain_meshes_are_not_welded_by_default() {
    let (mut input, seam) = split_height_field();
    input.uv = None;
    let out = decimate(&input, &DecimateOptions { ratio: 0.3, ..Default::default() }).unwrap();
    assert_eq!(out.stats.welded_vertices, 0);
    let always =
        decimate(&input, &DecimateOptions { ratio: 0.3, weld: Weld::Always, ..Default::default() }).unwrap();
    assert_eq!(always.stats.welded_vertices, seam);
}
