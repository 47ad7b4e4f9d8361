//! glibc malloc parameters for the two kinds of runs (Linux with glibc only; elsewhere
//! these do nothing). Both are measured in docs/decisions/132-parallel-phase-memory.md.
//!
//! ```text
//! plain decimation (simplify --faces/--ratio):  fixed mmap threshold, 256 KB
//!     the parallel phase frees its parts' arrays before the second phase's are built;
//!     by default glibc raises its mmap threshold after each large free (up to 32 MB) and
//!     the blocks freed by the rayon workers stay in their arenas: a higher peak RSS.
//! everything else (budget loop, lod, compare, saliency, render):  top pad 64 MB, no mmap
//!     every saliency pass allocates and frees arrays of the mesh's size; with a 64 MB
//!     pad the heap keeps them instead of returning and faulting them in again;
//!     the fixed mmap threshold would cost those passes their page faults. Arrays above
//!     glibc's largest mmap threshold (32 MB: a large mesh's sums, its decimator
//!     snapshots) were mapped and faulted in afresh at every checkpoint: with mmap off
//!     they come from the heap too (docs/decisions/040-budget-loop-no-mmap.md).
//! ```

/// For `simplify` without a budget.
pub fn for_decimation() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only sets an allocator parameter; it runs in main before any thread
    // exists and changes nothing about memory already allocated.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 256 * 1024);
    }
}

/// For every other command.
pub fn for_saliency() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: as in `for_decimation`.
    unsafe {
        libc::mallopt(libc::M_TOP_PAD, 64 << 20);
        libc::mallopt(libc::M_MMAP_MAX, 0);
    }
}
