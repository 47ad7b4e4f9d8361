//! View directions: a Fibonacci (golden-angle) spiral on the unit sphere.
//!
//! ```text
//! for i in 0..k:
//!     y   = 1 - (2 i + 1) / k            // uniform in y => uniform in area
//!     phi = i * pi * (3 - sqrt 5)        // golden angle
//!     dir = (sqrt(1 - y^2) cos phi, y, sqrt(1 - y^2) sin phi)
//! ```
//!
//! `dir` points from the framing centre towards the camera. The spiral's axis is +y
//! (the usual "up" of OBJ scans), so `|y| <= 1 - 1/k` and world +y projected on the
//! image plane is always a valid camera up: `right = normalize(up_world x dir)`,
//! `up = dir x right`. The set is deterministic and depends only on `k`.

/// One camera direction with its image-plane basis (right-handed: `right x up = dir`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// Index in the set (0-based), used as the view label.
    pub index: usize,
    /// Unit vector from the framing centre towards the camera; rays travel along `-dir`.
    pub dir: [f64; 3],
    /// Unit image-plane axis pointing to increasing pixel column.
    pub right: [f64; 3],
    /// Unit image-plane axis pointing to decreasing pixel row (up on screen).
    pub up: [f64; 3],
}

/// `k` views on the Fibonacci spiral (see the module doc). `k = 0` gives none.
pub fn fibonacci_views(k: usize) -> Vec<View> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..k)
        .map(|i| {
            let y = 1.0 - (2 * i + 1) as f64 / k as f64;
            let r = (1.0 - y * y).max(0.0).sqrt();
            let phi = i as f64 * golden;
            view_from_dir(i, [r * phi.cos(), y, r * phi.sin()])
        })
        .collect()
}

/// A view looking along `-dir` (normalised here) with world +y as up, or +z when `dir` is
/// within 1e-6 of the y axis.
pub fn view_from_dir(index: usize, dir: [f64; 3]) -> View {
    let dir = normalize(dir);
    let world_up = if dir[0].abs() < 1e-6 && dir[2].abs() < 1e-6 { [0.0, 0.0, 1.0] } else { [0.0, 1.0, 0.0] };
    let right = normalize(cross(world_up, dir));
    let up = cross(dir, right);
    View { index, dir, right, up }
}

pub(crate) use sidm_mesh::vec3::cross;

pub(crate) fn normalize(a: [f64; 3]) -> [f64; 3] {
    let l = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    if l > 0.0 {
        [a[0] / l, a[1] / l, a[2] / l]
    } else {
        [0.0; 3]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use sidm_mesh::vec3::dot;

    #[test]
    fn bases_are_orthonormal_and_right_handed() {
        for v in fibonacci_views(24).iter().chain(&[view_from_dir(0, [0.0, -2.0, 0.0])]) {
            for (a, b) in [(v.dir, v.right), (v.dir, v.up), (v.right, v.up)] {
                assert!(dot(a, b).abs() < 1e-12);
            }
            for a in [v.dir, v.right, v.up] {
                assert!((dot(a, a) - 1.0).abs() < 1e-12);
            }
            let c = cross(v.right, v.up);
            assert!(dot(c, v.dir) > 1.0 - 1e-12, "view {} not right-handed", v.index);
        }
    }

    #[test]
    fn spiral_covers_the_sphere_evenly() {
        let views = fibonacci_views(24);
        assert_eq!(views.len(), 24);
        // The mean direction of an even covering is near zero, and no two views coincide.
        let mut mean = [0.0; 3];
        for v in &views {
            for (m, d) in mean.iter_mut().zip(v.dir) {
                *m += d / 24.0;
            }
        }
        assert!(dot(mean, mean).sqrt() < 0.05, "mean direction {mean:?}");
        for (i, a) in views.iter().enumerate() {
            for b in &views[i + 1..] {
                assert!(dot(a.dir, b.dir) < 0.95, "views {} and {} nearly coincide", a.index, b.index);
            }
        }
    }
}
