//! What evaluating a popped edge yields: a validated collapse, or why it was refused.

/// A validated collapse, ready to apply.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Candidate {
    pub kept: u32,
    pub removed: u32,
    pub position: [f64; 3],
    pub priority: f64,
    pub error: f64,
}

/// Why a popped collapse was refused.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Reject {
    /// An endpoint is non-manifold, or both are frozen: the edge is never collapsed.
    Frozen,
    Link,
    NormalTurn,
    Fold,
    Quality,
    Seam,
    UvFlip,
    Skin,
}

impl crate::Rejections {
    /// Count one refusal.
    pub(crate) fn count(&mut self, r: Reject) {
        match r {
            Reject::Frozen => self.frozen += 1,
            Reject::Link => self.link += 1,
            Reject::NormalTurn => self.normal_turn += 1,
            Reject::Fold => self.fold += 1,
            Reject::Quality => self.quality += 1,
            Reject::Seam => self.seam += 1,
            Reject::UvFlip => self.uv_flip += 1,
            Reject::Skin => self.skin += 1,
        }
    }
}
