//! Garland–Heckbert error quadrics (Garland & Heckbert 1997, "Surface simplification using
//! quadric error metrics", §3–4), in f64 on re-centred, diagonal-scaled positions.
//!
//! A quadric stores `E(x) = xᵀAx + 2bᵀx + c` for a sum of weighted squared plane distances,
//! plus the total weight, so that `E(x) / weight` is a mean squared distance (this is what
//! [`crate::DecimateStats::max_error`] reports, as a fraction of the bounding-box diagonal).

/// A symmetric quadric: `a = [a00, a01, a02, a11, a12, a22]`, `b`, `c`, and the summed weight.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Quadric {
    pub a: [f64; 6],
    pub b: [f64; 3],
    pub c: f64,
    pub weight: f64,
}

impl Quadric {
    /// `weight · (n·x + d)²` for the plane `n·x + d = 0` (`n` unit length).
    #[inline]
    pub fn plane(n: [f64; 3], d: f64, weight: f64) -> Quadric {
        let w = weight;
        Quadric {
            a: [
                w * n[0] * n[0],
                w * n[0] * n[1],
                w * n[0] * n[2],
                w * n[1] * n[1],
                w * n[1] * n[2],
                w * n[2] * n[2],
            ],
            b: [w * d * n[0], w * d * n[1], w * d * n[2]],
            c: w * d * d,
            weight: w,
        }
    }

    #[inline]
    pub fn add(&mut self, o: &Quadric) {
        for k in 0..6 {
            self.a[k] += o.a[k];
        }
        for k in 0..3 {
            self.b[k] += o.b[k];
        }
        self.c += o.c;
        self.weight += o.weight;
    }

    #[inline]
    pub fn sum(&self, o: &Quadric) -> Quadric {
        let mut q = *self;
        q.add(o);
        q
    }

    /// `A·x` for the symmetric matrix part.
    #[inline]
    pub fn mul_a(&self, x: [f64; 3]) -> [f64; 3] {
        let a = &self.a;
        [
            a[0] * x[0] + a[1] * x[1] + a[2] * x[2],
            a[1] * x[0] + a[3] * x[1] + a[4] * x[2],
            a[2] * x[0] + a[4] * x[1] + a[5] * x[2],
        ]
    }

    /// `E(x)`, clamped at 0 (round-off can make a sum of squares slightly negative).
    #[inline]
    pub fn eval(&self, x: [f64; 3]) -> f64 {
        let ax = self.mul_a(x);
        let e = x[0] * (ax[0] + 2.0 * self.b[0])
            + x[1] * (ax[1] + 2.0 * self.b[1])
            + x[2] * (ax[2] + 2.0 * self.b[2])
            + self.c;
        e.max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plane_quadric_measures_squared_distance() {
        let q = Quadric::plane([0.0, 0.0, 1.0], -2.0, 3.0);
        assert!((q.eval([5.0, -1.0, 5.0]) - 3.0 * 9.0).abs() < 1e-12);
        assert_eq!(q.eval([1.0, 1.0, 2.0]), 0.0);
    }

    #[test]
    fn sum_of_three_planes_vanishes_at_their_corner() {
        let mut q = Quadric::plane([1.0, 0.0, 0.0], -1.0, 1.0);
        q.add(&Quadric::plane([0.0, 1.0, 0.0], -2.0, 1.0));
        q.add(&Quadric::plane([0.0, 0.0, 1.0], -3.0, 1.0));
        assert!(q.eval([1.0, 2.0, 3.0]) < 1e-24);
        assert!((q.eval([0.0, 0.0, 0.0]) - 14.0).abs() < 1e-12);
        assert_eq!(q.weight, 3.0);
    }
}
