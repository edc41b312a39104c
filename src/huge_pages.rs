//! A global allocator that puts large blocks on transparent huge pages.
//!
//! The pair passes read each neighbour's data at indices near, but not next to, the particle's
//! own (Morton order), so at 100k particles (about 36 MB of particle data and neighbour lists)
//! their loads range over more 4 KiB pages than the TLB holds. Where the kernel leaves THP to
//! `madvise` (the default of many distributions, and of these VMs), blocks of 2 MiB or more are
//! aligned to 2 MiB, rounded up to whole 2 MiB pages and advised MADV_HUGEPAGE, so one TLB
//! entry covers 512 times as much. Smaller blocks go to the system allocator unchanged. Where
//! THP is off the advice is ignored and only the alignment remains.

use std::alloc::{GlobalAlloc, Layout, System};

/// Blocks of at least this many bytes go on huge pages (and the huge page size).
pub const HUGE: usize = 2 << 20;

/// The allocator: `#[global_allocator] static A: HugePages = HugePages;` in a binary.
pub struct HugePages;

fn huge_layout(layout: Layout) -> Option<Layout> {
    if layout.size() < HUGE {
        return None;
    }
    let size = layout.size().div_ceil(HUGE) * HUGE;
    Layout::from_size_align(size, layout.align().max(HUGE)).ok()
}

#[cfg(target_os = "linux")]
fn advise(p: *mut u8, size: usize) {
    // SAFETY: p..p+size is a block just allocated for us; madvise only changes how the kernel
    // backs it, and a failure (THP unavailable) leaves ordinary pages.
    unsafe {
        libc::madvise(p.cast(), size, libc::MADV_HUGEPAGE);
    }
}

#[cfg(not(target_os = "linux"))]
fn advise(_p: *mut u8, _size: usize) {}

/// A block from `get` for `layout`, or for its huge-page layout (then advised).
fn place(layout: Layout, get: impl Fn(Layout) -> *mut u8) -> *mut u8 {
    match huge_layout(layout) {
        Some(big) => {
            let p = get(big);
            if !p.is_null() {
                advise(p, big.size());
            }
            p
        }
        None => get(layout),
    }
}

// SAFETY: every block is allocated and freed by System with one layout, the same for both.
unsafe impl GlobalAlloc for HugePages {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: place hands System a layout of non-zero size (the caller's, or a larger one)
        place(layout, |l| unsafe { System.alloc(l) })
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as in alloc
        place(layout, |l| unsafe { System.alloc_zeroed(l) })
    }

    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        // SAFETY: p came from alloc with the layout huge_layout gives for this one
        unsafe { System.dealloc(p, huge_layout(layout).unwrap_or(layout)) }
    }

    unsafe fn realloc(&self, p: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: the caller's contract; new_size with layout's align is a valid layout
        let new = unsafe { Layout::from_size_align_unchecked(new_size, layout.align()) };
        if huge_layout(layout).is_none() && huge_layout(new).is_none() {
            // SAFETY: both small: System's own block, resized by System
            return unsafe { System.realloc(p, layout, new_size) };
        }
        // SAFETY: a fresh block of the new layout, the old contents copied, the old block freed
        unsafe {
            let q = self.alloc(new);
            if !q.is_null() {
                std::ptr::copy_nonoverlapping(p, q, layout.size().min(new_size));
                self.dealloc(p, layout);
            }
            q
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn large_blocks_are_huge_page_aligned_and_keep_their_contents_through_realloc() {
        let a = HugePages;
        let small = Layout::from_size_align(4096, 8).unwrap();
        // SAFETY: each block is used within its layout and freed with the layout it has then
        unsafe {
            let p = a.alloc(small);
            assert!(!p.is_null());
            for k in 0..4096 {
                *p.add(k) = (k % 251) as u8;
            }
            // small -> large: moved onto an aligned block, contents kept
            let q = a.realloc(p, small, 3 * HUGE + 5);
            assert!(!q.is_null());
            assert_eq!(q as usize % HUGE, 0, "large block not 2 MiB aligned");
            assert!((0..4096).all(|k| *q.add(k) == (k % 251) as u8));
            *q.add(3 * HUGE + 4) = 7;
            let large = Layout::from_size_align(3 * HUGE + 5, 8).unwrap();
            // large -> small: back to an ordinary block, the leading contents kept
            let r = a.realloc(q, large, 100);
            assert!((0..100).all(|k| *r.add(k) == (k % 251) as u8));
            a.dealloc(r, Layout::from_size_align(100, 8).unwrap());

            let z = a.alloc_zeroed(large);
            assert_eq!(z as usize % HUGE, 0);
            assert!((0..large.size()).step_by(4093).all(|k| *z.add(k) == 0));
            a.dealloc(z, large);
        }
    }

    #[test]
    fn only_blocks_of_at_least_a_huge_page_are_rounded() {
        assert_eq!(
            huge_layout(Layout::from_size_align(HUGE - 1, 8).unwrap()),
            None
        );
        let l = huge_layout(Layout::from_size_align(HUGE + 1, 64).unwrap()).unwrap();
        assert_eq!((l.size(), l.align()), (2 * HUGE, HUGE));
    }
}
