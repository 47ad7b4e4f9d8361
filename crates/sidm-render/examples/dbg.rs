use sidm_render::*;
fn main() {
    let fine = sidm_mesh::shapes::icosphere(4, 1.0);
    for size in [128u32, 256] {
        for mode in [NormalMode::Face, NormalMode::Interpolated] {
            let o = ImageOptions { render: RenderOptions { width: size, height: size, normals: mode, ..Default::default() }, views: 24 };
            let src = PreparedSource::new(&fine, &o).unwrap();
            for s in 0..4 {
                let e = src.compare(&sidm_mesh::shapes::icosphere(s, 1.0)).unwrap();
                println!("size {size} {mode:?} sub {s}: ssim {:.4} min {:.4} obj {:.4} ndiff {:.4}", e.ssim_mean, e.ssim_min, e.ssim_object_mean, e.normal_diff_mean);
            }
        }
    }
    let o = RenderOptions::default();
    let f = Framing::of(&fine).unwrap();
    let im = render_views(&Scene::new(&sidm_mesh::shapes::icosphere(1, 1.0), &f, NormalMode::Face).unwrap(), &fibonacci_views(1), &o).unwrap();
    im[0].shade_gray().save("/tmp/dbg_s1.png").unwrap();
}
