//! Software prefetch for large systems: hints that bring cache lines in before they are read.
//!
//! At n = 10⁶ every attempt belongs to an agent whose state (its `Agent` record, pending
//! attempt, generator and Δⁱ) was last touched about n events ago, so each of those reads is a
//! miss to memory, and they used to be taken one after the other. The calendar's current day is
//! sorted, so the engine knows the attempts of the next events and requests their agents' state
//! several events ahead (their records, generators, and their neighbours' dynamics lines, whose
//! slopes a success changes, with the queued times of those neighbours' crossings), so that
//! many of these misses are in flight at once. The other events (hold expiries, which change
//! an input too, and crossings) come from a queue that tells only its next one: its agent's
//! state is requested, in stages, over the few events before it is due.
//!
//! Only from 2¹⁶ attempt slots on (`sim::queue`), where the data is beyond a core's
//! caches. A prefetch changes no value, so no output depends on it.

/// Request the cache lines of `*value` (all of them, for a value larger than one line).
#[inline(always)]
pub(crate) fn prefetch<T>(value: &T) {
    #[cfg(target_arch = "x86_64")]
    {
        use core::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
        let base = (value as *const T).cast::<i8>();
        let mut offset = 0;
        while offset < core::mem::size_of::<T>().max(1) {
            // SAFETY: PREFETCHT0 is only a hint to the cache: it loads nothing into the
            // program, cannot fault (not even on an invalid address) and has no visible effect
            // on memory. The address is inside (or one line past the start of) `*value`, and
            // SSE, which provides the instruction, is part of the x86-64 baseline.
            unsafe { _mm_prefetch::<_MM_HINT_T0>(base.wrapping_add(offset)) };
            offset += 64;
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = value;
}
