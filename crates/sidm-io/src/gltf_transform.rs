//! Node transforms of glTF 2.0 (§3.5.3): 4x4 column-major matrices in f64, TRS composed as
//! `T * R * S`, normals transformed by the cofactor (inverse-transpose up to scale).
//!
//! ```text
//! local(node)  = matrix | T * R(q normalized) * S
//! world(node)  = world(parent) * local(node)
//! normal(M)    = cofactor(M3x3) * n, normalized;  det(M3x3) < 0 -> winding flips
//! stretch(M)   = largest singular value of M3x3 (how far M moves two points apart at most)
//! ```

/// Column-major: `m[col][row]`.
pub type M4 = [[f64; 4]; 4];

pub(crate) fn identity() -> M4 {
    let mut m = [[0.0; 4]; 4];
    for (i, c) in m.iter_mut().enumerate() {
        c[i] = 1.0;
    }
    m
}

pub(crate) fn mul(a: &M4, b: &M4) -> M4 {
    let mut m = [[0.0; 4]; 4];
    for (c, col) in m.iter_mut().enumerate() {
        for (r, x) in col.iter_mut().enumerate() {
            *x = (0..4).map(|k| a[k][r] * b[c][k]).sum();
        }
    }
    m
}

/// The node's local matrix; TRS composed in f64 (T * R * S).
pub(crate) fn local(t: gltf::scene::Transform) -> M4 {
    match t {
        gltf::scene::Transform::Matrix { matrix } => matrix.map(|c| c.map(|x| x as f64)),
        gltf::scene::Transform::Decomposed { translation: tr, rotation: q, scale: s } => {
            let [x, y, z, w] = q.map(|v| v as f64);
            let n = (x * x + y * y + z * z + w * w).sqrt();
            let (x, y, z, w) = if n > 0.0 { (x / n, y / n, z / n, w / n) } else { (0.0, 0.0, 0.0, 1.0) };
            let r = [
                [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y + z * w), 2.0 * (x * z - y * w)],
                [2.0 * (x * y - z * w), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z + x * w)],
                [2.0 * (x * z + y * w), 2.0 * (y * z - x * w), 1.0 - 2.0 * (x * x + y * y)],
            ];
            let mut m = identity();
            for c in 0..3 {
                for row in 0..3 {
                    m[c][row] = r[c][row] * s[c] as f64;
                }
                m[3][c] = tr[c] as f64;
            }
            m
        }
    }
}

pub(crate) fn transform_point(m: &M4, p: [f64; 3]) -> [f64; 3] {
    let mut o = [0.0; 3];
    for (r, x) in o.iter_mut().enumerate() {
        *x = m[0][r] * p[0] + m[1][r] * p[1] + m[2][r] * p[2] + m[3][r];
    }
    o
}

pub(crate) fn det3(m: &M4) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[2][1] * m[1][2]) - m[1][0] * (m[0][1] * m[2][2] - m[2][1] * m[0][2])
        + m[2][0] * (m[0][1] * m[1][2] - m[1][1] * m[0][2])
}

/// Cofactor matrix of the upper 3x3 (= det * inverse-transpose; the scale is normalized away).
pub(crate) fn normal_matrix(m: &M4) -> [[f64; 3]; 3] {
    let a = |c: usize, r: usize| m[c][r];
    let mut n = [[0.0; 3]; 3]; // n[row][col]
    for (r, row) in n.iter_mut().enumerate() {
        for (c, x) in row.iter_mut().enumerate() {
            let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
            let (c1, c2) = ((c + 1) % 3, (c + 2) % 3);
            *x = a(c1, r1) * a(c2, r2) - a(c2, r1) * a(c1, r2);
        }
    }
    n
}

pub(crate) fn transform_normal(n: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    let o = [0, 1, 2].map(|r| n[r][0] * v[0] + n[r][1] * v[1] + n[r][2] * v[2]);
    let len = (o[0] * o[0] + o[1] * o[1] + o[2] * o[2]).sqrt();
    if len > 0.0 {
        o.map(|x| x / len)
    } else {
        o
    }
}

/// The largest singular value of the upper 3x3: the square root of the largest eigenvalue
/// of `MᵀM`, by power iteration (60 steps from (1, 1, 1) and the axes, the best kept).
pub(crate) fn stretch(m: &M4) -> f64 {
    let a = |c: usize, r: usize| m[c][r];
    let mut ata = [[0.0; 3]; 3];
    for (i, row) in ata.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = (0..3).map(|r| a(i, r) * a(j, r)).sum();
        }
    }
    let mut best: f64 = 0.0;
    for start in [[1.0, 1.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] {
        let mut v: [f64; 3] = start;
        let mut lambda = 0.0;
        for _ in 0..60 {
            let w = [0, 1, 2].map(|i| (0..3).map(|j| ata[i][j] * v[j]).sum::<f64>());
            let len = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
            if len.is_nan() || len <= 0.0 {
                break;
            }
            lambda = len;
            v = w.map(|x| x / len);
        }
        best = best.max(lambda);
    }
    best.sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trs_and_normals() {
        // rotation of 90 degrees about z, scale 2, translation (1, 0, 0)
        let h = std::f32::consts::FRAC_1_SQRT_2;
        let m = local(gltf::scene::Transform::Decomposed {
            translation: [1.0, 0.0, 0.0],
            rotation: [0.0, 0.0, h, h],
            scale: [2.0, 2.0, 2.0],
        });
        let p = transform_point(&m, [1.0, 0.0, 0.0]);
        assert!((p[0] - 1.0).abs() < 1e-6 && (p[1] - 2.0).abs() < 1e-6 && p[2].abs() < 1e-12, "{p:?}");
        let n = transform_normal(&normal_matrix(&m), [1.0, 0.0, 0.0]);
        assert!(n[0].abs() < 1e-6 && (n[1] - 1.0).abs() < 1e-6, "{n:?}");
        assert!((stretch(&m) - 2.0).abs() < 1e-6);
        // a mirror has a negative determinant, non-uniform scale keeps normals perpendicular
        let mut s = identity();
        s[0][0] = -1.0;
        assert!(det3(&s) < 0.0);
        s[0][0] = 4.0;
        let n = transform_normal(&normal_matrix(&s), [1.0, 1.0, 0.0]);
        let t = transform_point(&s, [1.0, -1.0, 0.0]); // a tangent stays perpendicular
        assert!((n[0] * t[0] + n[1] * t[1]).abs() < 1e-12);
        assert!((stretch(&s) - 4.0).abs() < 1e-9);
    }
}
