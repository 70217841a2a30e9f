//! Transparent huge pages for the large arrays of a large run (issue "Simulator at the hardware
//! limit", item 4: the cost per attempt at n = 10⁶).
//!
//! At n = 10⁶ an attempt reads a random agent's state, its pending time and its generator state
//! (≈ 500 MB in all), so nearly every access misses the TLB as well as the caches: with 4 KiB
//! pages a core's TLB covers a few MB, and in a virtual machine each miss is a two-level page
//! walk. With 2 MiB pages the same TLB covers gigabytes. Linux gives huge pages to anonymous
//! memory only where it was advised (`/sys/kernel/mm/transparent_hugepage/enabled` is `madvise`
//! on most distributions), so [`HugePages`] is a global allocator that forwards everything to
//! [`System`] and, for every allocation of at least [`HugePages::FROM`] bytes, aligns it to
//! 2 MiB and calls `madvise(MADV_HUGEPAGE)` on it before anything touches it.
//!
//! It changes where memory lies, never a value: outputs are byte-identical with or without it
//! (the binary and `examples/scaling.rs` install it; the tests run on `System`). Where the
//! advice is refused (other systems, THP `never`), the memory is simply used as it is.
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicBool, Ordering};

/// Whether large allocations are advised ([`HugePages::set_enabled`]).
static ENABLED: AtomicBool = AtomicBool::new(true);

/// [`System`], with huge pages advised for large allocations (see the module docs).
#[derive(Debug, Clone, Copy, Default)]
pub struct HugePages;

/// A huge page on x86-64 and aarch64 (with 4 KiB base pages).
const HUGE_PAGE: usize = 2 << 20;

impl HugePages {
    /// Allocations of at least this many bytes are aligned to a huge page and advised (below
    /// it, a huge page would mostly hold other data or nothing).
    pub const FROM: usize = 8 << 20;

    /// Turn the advice on (the default) or off for the allocations made from now on, e.g. for
    /// a side-by-side measurement (`examples/scaling.rs` reads `JAMCHECK_SMALL_PAGES=1`).
    /// Blocks keep the layout they were made with either way.
    pub fn set_enabled(on: bool) {
        ENABLED.store(on, Ordering::Relaxed);
    }

    /// The layout actually asked of [`System`] for `layout`: the same below [`Self::FROM`],
    /// aligned to a huge page from it. It depends on the size and alignment alone, so `alloc`,
    /// `dealloc` and `realloc` agree on it.
    #[inline]
    fn actual(layout: Layout) -> Layout {
        if layout.size() < Self::FROM {
            return layout;
        }
        // The alignment is a power of two ≤ 2 MiB or already larger: both are valid, and the
        // size is far below isize::MAX − 2 MiB for any allocation that can succeed.
        Layout::from_size_align(layout.size(), layout.align().max(HUGE_PAGE)).unwrap_or(layout)
    }

    /// Advise huge pages for the allocation at `p` (no effect on its contents).
    #[inline]
    fn advise(p: *mut u8, size: usize) {
        #[cfg(target_os = "linux")]
        if !p.is_null() {
            // SAFETY: [p, p + size) is one allocation just returned by `System`, aligned to a
            // huge page (so to a page); madvise only gives the kernel a hint about it. Its
            // result is ignored on purpose: refused advice leaves ordinary pages.
            unsafe {
                libc::madvise(p.cast(), size, libc::MADV_HUGEPAGE);
            }
        }
        #[cfg(not(target_os = "linux"))]
        let _ = (p, size);
    }
}

// SAFETY: every block comes from `System` with the layout `actual(layout)`, which meets the
// caller's layout (same size, alignment at least the asked one) and is recomputed identically
// from the caller's layout when the block is freed or resized.
unsafe impl GlobalAlloc for HugePages {
    #[inline]
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let actual = Self::actual(layout);
        // SAFETY: `actual` has the caller's (non-zero) size.
        let p = unsafe { System.alloc(actual) };
        if actual.size() >= Self::FROM && ENABLED.load(Ordering::Relaxed) {
            Self::advise(p, actual.size());
        }
        p
    }

    #[inline]
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if layout.size() < Self::FROM {
            // SAFETY: forwarded unchanged.
            return unsafe { System.alloc_zeroed(layout) };
        }
        // Advised first, then zeroed: the zeroing faults the pages in, as huge ones.
        // SAFETY: as `alloc`; the block is `layout.size()` bytes long.
        unsafe {
            let p = self.alloc(layout);
            if !p.is_null() {
                std::ptr::write_bytes(p, 0, layout.size());
            }
            p
        }
    }

    #[inline]
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` with `layout`, i.e. from `System` with `actual`.
        unsafe { System.dealloc(ptr, Self::actual(layout)) }
    }

    #[inline]
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if layout.size() < Self::FROM && new_size < Self::FROM {
            // SAFETY: forwarded unchanged (both layouts are the caller's own).
            return unsafe { System.realloc(ptr, layout, new_size) };
        }
        // A block that is or becomes large moves to a new, advised block.
        // SAFETY: the caller guarantees a valid layout for `new_size`; the old block holds
        // `layout.size()` initialized bytes, of which the smaller size is copied, and is freed
        // with its own layout.
        unsafe {
            let new_layout = Layout::from_size_align_unchecked(new_size, layout.align());
            let p = self.alloc(new_layout);
            if !p.is_null() {
                std::ptr::copy_nonoverlapping(ptr, p, layout.size().min(new_size));
                self.dealloc(ptr, layout);
            }
            p
        }
    }
}

#[cfg(test)]
mod tests {
    use super::HugePages;
    use std::alloc::{GlobalAlloc, Layout};

    /// Small and large blocks, zeroed or not, grown across the threshold and shrunk back: the
    /// contents survive, large blocks are huge-page aligned, and every block is freed with the
    /// layout it was made with (a mismatch would corrupt the heap and abort under the test).
    #[test]
    fn blocks_keep_their_contents_and_large_ones_are_aligned() {
        let a = HugePages;
        for (size, zeroed) in [
            (24, false),
            (4096, true),
            (HugePages::FROM, true),
            (HugePages::FROM + 3, false),
        ] {
            let layout = Layout::from_size_align(size, 8).unwrap();
            unsafe {
                let p = if zeroed {
                    a.alloc_zeroed(layout)
                } else {
                    a.alloc(layout)
                };
                assert!(!p.is_null());
                if zeroed {
                    assert!((0..size).step_by(4093).all(|k| *p.add(k) == 0));
                }
                if size >= HugePages::FROM {
                    assert_eq!(
                        p as usize % (2 << 20),
                        0,
                        "a large block is huge-page aligned"
                    );
                }
                for k in (0..size).step_by(997) {
                    *p.add(k) = (k % 251) as u8;
                }
                // Across the threshold and back.
                let bigger = size + HugePages::FROM;
                let q = a.realloc(p, layout, bigger);
                assert!(!q.is_null());
                assert!((0..size).step_by(997).all(|k| *q.add(k) == (k % 251) as u8));
                let r = a.realloc(q, Layout::from_size_align(bigger, 8).unwrap(), size);
                assert!((0..size).step_by(997).all(|k| *r.add(k) == (k % 251) as u8));
                a.dealloc(r, layout);
            }
        }
    }
}
