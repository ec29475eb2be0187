//! The binary's allocator: the system allocator for ordinary blocks; blocks of
//! [`HugePageAlloc::THRESHOLD`] bytes and more mapped directly, 2 MiB aligned,
//! and marked for transparent huge pages before first use (Linux
//! `madvise(MADV_HUGEPAGE)`; elsewhere everything goes to the system allocator).
//!
//! Why: the DEM state of a large system (tens of MB) is read through scattered
//! partner indices, and with 4 KiB pages many of those reads also miss the TLB
//! (the second-level TLB of the CPUs here covers 6 MiB). The system allocator
//! serves large blocks from memory it has touched before (its heap), which
//! then stays on 4 KiB pages whatever is advised, hence the direct mapping. The
//! allocator decides only where memory lives: results are the same bits.
//!
//! Many Linux systems leave huge pages to `madvise` (the default
//! `/sys/kernel/mm/transparent_hugepage/enabled = madvise`), so nothing changes
//! unless the program asks; where huge pages are off the advice is ignored.

use std::alloc::{GlobalAlloc, Layout, System};

/// [`System`], with large blocks on their own huge-page mappings.
#[derive(Debug, Default, Clone, Copy)]
pub struct HugePageAlloc;

impl HugePageAlloc {
    /// Smallest block (bytes) given its own mapping: half a huge page, so that
    /// rounding a block up to whole huge pages at most doubles it (the per-grain
    /// arrays of a 139 k-grain system are 1.1–2.2 MB each).
    pub const THRESHOLD: usize = 1 << 20;
}

/// Huge page size (bytes) on x86_64 and aarch64 Linux.
const HUGE_PAGE: usize = 2 << 20;

/// Whether a block of this layout gets its own mapping.
#[inline]
fn mapped(layout: &Layout) -> bool {
    cfg!(target_os = "linux")
        && layout.size() >= HugePageAlloc::THRESHOLD
        && layout.align() <= HUGE_PAGE
}

/// Offset (bytes) of the next mapped block from the start of its mapping.
///
/// Blocks do not all start at 2 MiB boundaries: element k of every per-grain
/// array would then sit in the same cache set, and a pass reading a dozen such
/// arrays in step would keep evicting its own lines (8-way caches). A multiple
/// of 64 bytes below 64 KiB, different for consecutive blocks, spreads them over
/// the sets of the L1 and L2 caches as the system allocator's heap does.
fn next_offset(align: usize) -> usize {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static BLOCKS: AtomicUsize = AtomicUsize::new(0);
    let k = BLOCKS.fetch_add(1, Ordering::Relaxed);
    // 1024 slots of 64 bytes, visited in a scattered order (odd multiplier).
    let offset = (k.wrapping_mul(617) % 1024) * 64;
    offset / align * align
}

/// Length (bytes) of the mapping of a block of `size` bytes at `offset`.
#[inline]
fn mapping_len(size: usize, offset: usize) -> usize {
    (size + offset).next_multiple_of(HUGE_PAGE)
}

/// A zeroed block of `size` bytes aligned to `align`, inside a 2 MiB-aligned
/// mapping advised for huge pages (at [`next_offset`] from its start), or null.
#[cfg(target_os = "linux")]
fn map(size: usize, align: usize) -> *mut u8 {
    let offset = next_offset(align);
    let len = mapping_len(size, offset);
    // SAFETY: a fresh private anonymous mapping; the parts outside the aligned
    // window are unmapped again, and the advice changes no content.
    unsafe {
        let raw = libc::mmap(
            std::ptr::null_mut(),
            len + HUGE_PAGE,
            libc::PROT_READ | libc::PROT_WRITE,
            libc::MAP_PRIVATE | libc::MAP_ANONYMOUS,
            -1,
            0,
        );
        if raw == libc::MAP_FAILED {
            return std::ptr::null_mut();
        }
        let raw = raw as usize;
        let start = raw.next_multiple_of(HUGE_PAGE);
        if start > raw {
            libc::munmap(raw as *mut libc::c_void, start - raw);
        }
        let tail = raw + len + HUGE_PAGE - (start + len);
        if tail > 0 {
            libc::munmap((start + len) as *mut libc::c_void, tail);
        }
        // A hint: an old kernel or huge pages off leave 4 KiB pages.
        libc::madvise(start as *mut libc::c_void, len, libc::MADV_HUGEPAGE);
        (start + offset) as *mut u8
    }
}

/// Release a block made by [`map`] (its mapping starts at the 2 MiB boundary
/// below it: offsets are below 64 KiB).
#[cfg(target_os = "linux")]
fn unmap(p: *mut u8, size: usize) {
    let start = p as usize / HUGE_PAGE * HUGE_PAGE;
    // SAFETY: `p` was returned by `map` for `size` bytes, so its mapping is
    // `mapping_len(size, p - start)` bytes from `start`.
    unsafe {
        libc::munmap(
            start as *mut libc::c_void,
            mapping_len(size, p as usize - start),
        );
    }
}

#[cfg(not(target_os = "linux"))]
fn map(_: usize, _: usize) -> *mut u8 {
    unreachable!("only Linux maps blocks directly")
}

#[cfg(not(target_os = "linux"))]
fn unmap(_: *mut u8, _: usize) {
    unreachable!("only Linux maps blocks directly")
}

// SAFETY: ordinary blocks are `System`'s; a mapped block is a fresh zeroed
// mapping of at least the requested size with at least the requested alignment,
// released by `dealloc` with the same layout (the `GlobalAlloc` contract).
unsafe impl GlobalAlloc for HugePageAlloc {
    #[inline]
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if mapped(&layout) {
            map(layout.size(), layout.align())
        } else {
            unsafe { System.alloc(layout) }
        }
    }

    #[inline]
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        match mapped(&layout) {
            // Anonymous mappings are zero-filled.
            true => unsafe { self.alloc(layout) },
            false => unsafe { System.alloc_zeroed(layout) },
        }
    }

    #[inline]
    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        if mapped(&layout) {
            unmap(p, layout.size())
        } else {
            unsafe { System.dealloc(p, layout) }
        }
    }

    #[inline]
    unsafe fn realloc(&self, p: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY (contract): `new_size` is non-zero and, rounded up to the
        // alignment, does not overflow `isize`.
        let new = unsafe { Layout::from_size_align_unchecked(new_size, layout.align()) };
        match (mapped(&layout), mapped(&new)) {
            (false, false) => unsafe { System.realloc(p, layout, new_size) },
            _ => {
                let q = unsafe { self.alloc(new) };
                if !q.is_null() {
                    // SAFETY: both blocks hold at least the bytes copied, and
                    // they are distinct allocations.
                    unsafe {
                        std::ptr::copy_nonoverlapping(p, q, layout.size().min(new_size));
                        self.dealloc(p, layout);
                    }
                }
                q
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Blocks below, at and above the threshold are zeroed where asked, have
    /// the requested alignment, keep their contents through growing and
    /// shrinking across the threshold, and (on Linux) blocks from the threshold
    /// up lie in their own mapping, less than 64 KiB past a 2 MiB boundary.
    #[test]
    fn blocks_round_trip() {
        let a = HugePageAlloc;
        let t = HugePageAlloc::THRESHOLD;
        let cases = [
            (64, 4096, 8),
            (t / 2 + 3, t + 5, 64),
            (t, t + 100, 4096),
            (t + 12345, 3 * t, 16),
            (t + 7, 64, 64),
        ];
        for (size, grown, align) in cases {
            let layout = Layout::from_size_align(size, align).unwrap();
            let own_mapping = |p: *mut u8, n: usize| {
                !cfg!(target_os = "linux") || n < t || (p as usize % HUGE_PAGE) < (64 << 10)
            };
            unsafe {
                let p = a.alloc_zeroed(layout);
                assert!(!p.is_null() && (p as usize).is_multiple_of(align));
                assert!(own_mapping(p, size), "{size} bytes at {p:?}");
                assert!((0..size).step_by(4093).all(|k| *p.add(k) == 0));
                for k in (0..size).step_by(1000) {
                    *p.add(k) = (k % 251) as u8;
                }
                let q = a.realloc(p, layout, grown);
                assert!(!q.is_null() && (q as usize).is_multiple_of(align));
                assert!(own_mapping(q, grown), "{grown} bytes at {q:?}");
                for k in (0..size.min(grown)).step_by(1000) {
                    assert_eq!(
                        *q.add(k),
                        (k % 251) as u8,
                        "size {size} -> {grown}, byte {k}"
                    );
                }
                *q.add(grown - 1) = 1;
                a.dealloc(q, Layout::from_size_align(grown, align).unwrap());
            }
        }
    }
}
