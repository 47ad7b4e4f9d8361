//! glibc malloc parameters for the two kinds of runs (Linux with glibc only; elsewhere
//! these do nothing). Both were measured on this project's 2-core box, medians of 3–5
//! interleaved runs of the same command.
//!
//! ```text
//! plain decimation (simplify --faces/--ratio):  fixed mmap threshold, 256 KB
//!     the parallel phase frees its parts' arrays before the second phase's are built;
//!     by default glibc raises its mmap threshold after each large free (up to 32 MB) and
//!     the blocks freed by the rayon workers stay in their arenas.
//!     dragon --ratio 0.1 (3 interleaved runs each): peak RSS 191–202 MB by default,
//!     132–135 MB fixed, wall 1.45–1.51 s against 1.52–1.59 s (page faults).
//! everything else (budget loop, lod, compare, saliency, render):  top pad 64 MB
//!     every saliency pass allocates and frees arrays of the mesh's size; with a 64 MB
//!     pad the heap keeps them instead of returning and faulting them in again.
//!     nefertiti --budget 0.05: 1.50 s → 1.40 s wall, system time 0.28 → 0.11 s, `init`
//!     (the source's first saliency pass) 223 → 120 ms; peak RSS 115 → 130 MB.
//!     The fixed mmap threshold would cost it 0.7 s of page faults (1.5 → 2.2 s).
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
    }
}
