//! A vertex's seam kind (meshoptimizer's vertex kinds; the rules are in `seams.rs`):
//! a leaf, so the attribute state can store it without knowing the collapse rules.

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Kind {
    Plain,
    Seam,
    Locked,
}
