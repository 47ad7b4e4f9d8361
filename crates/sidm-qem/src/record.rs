//! The record of one collapse (or one pruned part): what a stop rule is shown and what
//! [`crate::Decimator::replay`] re-applies. A leaf, so the state can store records without
//! knowing the stop-rule hook.

/// One performed collapse: enough to replay it exactly ([`crate::Decimator::replay`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CollapseRecord {
    /// The surviving vertex (original index), moved to `position`.
    pub kept: u32,
    /// The removed vertex (original index); its faces now use `kept`.
    pub removed: u32,
    /// New position of `kept`, in source units.
    pub position: [f64; 3],
    /// The faces (original index) deleted by the collapse: two for an interior edge, one
    /// (and `u32::MAX`) for a border edge.
    pub faces_removed: [u32; 2],
}
