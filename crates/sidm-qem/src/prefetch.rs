//! Cache prefetch hints for the collapse loop's software pipeline (`decimator.rs`) and the
//! structures it walks (`heap.rs`, `corner_lists.rs`). Hints only: no result depends on them.

/// Hint the cache to fetch the line at `p` (no-op off x86-64).
#[inline(always)]
pub(crate) fn prefetch_ptr(p: *const u8) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: prefetching is a hint; it never faults, even on an invalid or dangling
    // address, and reads nothing the program can observe.
    #[allow(unused_unsafe)]
    unsafe {
        use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        _mm_prefetch::<_MM_HINT_T0>(p as *const i8);
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}

/// Hint the cache to fetch the line holding `x` (no-op off x86-64).
#[inline(always)]
pub(crate) fn prefetch<T>(x: &T) {
    prefetch_ptr(x as *const T as *const u8);
}
