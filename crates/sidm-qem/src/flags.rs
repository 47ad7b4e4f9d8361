//! Per-vertex flags of the collapse loop, and the "no index" sentinel. A leaf: every pass
//! reads them, none of them owns them.

use crate::placement::Pinned;

/// No vertex, face or corner (`u32::MAX`).
pub(crate) const NONE: u32 = u32::MAX;
/// Vertex flags.
pub(crate) const ALIVE: u8 = 1;
pub(crate) const BORDER: u8 = 2;
pub(crate) const FROZEN: u8 = 4;
pub(crate) const NON_MANIFOLD: u8 = 8;
/// Within `source_flips::GUARDED_RINGS` rings of a border of the source, or merged with
/// such a vertex (only with the source-flip guard).
pub(crate) const NEAR: u8 = 16;

/// Which endpoint of an edge with flags `fu`, `fv` may not move (a frozen one).
#[inline]
pub(crate) fn pinned(fu: u8, fv: u8) -> Pinned {
    match (fu & FROZEN != 0, fv & FROZEN != 0) {
        (true, false) => Pinned::U,
        (false, true) => Pinned::V,
        _ => Pinned::None,
    }
}
