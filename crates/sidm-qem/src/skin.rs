//! Skin influences through a collapse (glTF `JOINTS_n` / `WEIGHTS_n`): joint indices
//! cannot be interpolated, so the two wedges' influence sets are merged.
//!
//! ```text
//! merge(k, r, t):   influences = {(joint, (1-t)·w)} of k ∪ {(joint, t·w)} of r over every
//!                   set, equal joints summed; sorted by weight (ties: lower joint first);
//!                   the first 4·sets kept, renormalised to sum 1, written back set by set
//!                   (unused slots: joint 0, weight 0)
//! dominant(x):      the joint of x's largest weight (ties: lower joint), None if no weight
//! a collapse never merges wedges whose dominant joints differ (seams.rs): the merged
//! vertex would follow neither bone as the source did
//! ```

/// Influences per set (glTF: four joints and four weights per `JOINTS_n` / `WEIGHTS_n`).
pub(crate) const PER_SET: usize = 4;

/// Where the skin sets sit in a wedge value: `(joints offset, weights offset)` per set.
#[derive(Debug, Clone, Default, PartialEq)]
pub(crate) struct SkinLayout {
    pub sets: Vec<(usize, usize)>,
}

impl SkinLayout {
    pub fn is_empty(&self) -> bool {
        self.sets.is_empty()
    }

    /// Every `(joint, weight)` of wedge value `x` with a positive weight.
    fn influences(&self, x: &[f64], scale: f64, out: &mut Vec<(f64, f64)>) {
        for &(j, w) in &self.sets {
            for i in 0..PER_SET {
                let weight = x[w + i] * scale;
                if weight > 0.0 {
                    match out.iter_mut().find(|e| e.0 == x[j + i]) {
                        Some(e) => e.1 += weight,
                        None => out.push((x[j + i], weight)),
                    }
                }
            }
        }
    }

    /// The joint of `x`'s largest weight (ties: the lower joint); None without weight.
    pub fn dominant(&self, x: &[f64]) -> Option<f64> {
        let mut all = Vec::with_capacity(PER_SET * self.sets.len());
        self.influences(x, 1.0, &mut all);
        all.into_iter().reduce(|a, b| if b.1 > a.1 || (b.1 == a.1 && b.0 < a.0) { b } else { a }).map(|e| e.0)
    }

    /// Write the merged influences of `k` and `r` at edge parameter `t` into `out` (a copy
    /// of `k`'s value whose skin channels are replaced).
    pub fn merge(&self, k: &[f64], r: &[f64], t: f64, out: &mut [f64]) {
        let mut all = Vec::with_capacity(2 * PER_SET * self.sets.len());
        self.influences(k, 1.0 - t, &mut all);
        self.influences(r, t, &mut all);
        all.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.total_cmp(&b.0)));
        all.truncate(PER_SET * self.sets.len());
        let sum: f64 = all.iter().map(|e| e.1).sum();
        for (s, &(j, w)) in self.sets.iter().enumerate() {
            for i in 0..PER_SET {
                let (joint, weight) = all.get(s * PER_SET + i).copied().unwrap_or((0.0, 0.0));
                out[j + i] = joint;
                out[w + i] = if sum > 0.0 { weight / sum } else { 0.0 };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ONE: SkinLayout = SkinLayout { sets: Vec::new() };

    fn layout() -> SkinLayout {
        SkinLayout { sets: vec![(0, 4)] }
    }

    #[test]
    fn dominant_joint_breaks_ties_low() {
        let l = layout();
        assert_eq!(l.dominant(&[3.0, 1.0, 0.0, 0.0, 0.5, 0.5, 0.0, 0.0]), Some(1.0));
        assert_eq!(l.dominant(&[3.0, 1.0, 0.0, 0.0, 0.7, 0.3, 0.0, 0.0]), Some(3.0));
        assert_eq!(l.dominant(&[0.0; 8]), None);
        assert!(ONE.is_empty());
    }

    #[test]
    fn merge_takes_the_union_blends_and_renormalises() {
        let l = layout();
        let k = [1.0, 2.0, 0.0, 0.0, 0.75, 0.25, 0.0, 0.0];
        let r = [2.0, 5.0, 6.0, 7.0, 0.4, 0.3, 0.2, 0.1];
        let mut out = k;
        l.merge(&k, &r, 0.5, &mut out);
        // joint 1: 0.375, joint 2: 0.125 + 0.2 = 0.325, 5: 0.15, 6: 0.1, 7: 0.05 -> top 4,
        // renormalised over 0.95.
        assert_eq!(&out[..4], &[1.0, 2.0, 5.0, 6.0]);
        let w = [0.375, 0.325, 0.15, 0.1].map(|x| x / 0.95);
        for i in 0..4 {
            assert!((out[4 + i] - w[i]).abs() < 1e-12, "{out:?}");
        }
        assert!((out[4..].iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn merge_at_an_end_is_that_end() {
        let l = layout();
        let k = [1.0, 2.0, 0.0, 0.0, 0.75, 0.25, 0.0, 0.0];
        let r = [3.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
        let mut out = k;
        l.merge(&k, &r, 0.0, &mut out);
        assert_eq!(out, k);
        l.merge(&k, &r, 1.0, &mut out);
        assert_eq!(out, r);
    }
}
