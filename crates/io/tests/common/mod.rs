//! What the io integration tests share: an allocation watch (the largest single allocation this
//! test binary made, so hostile sizes can be shown never to be allocated) and the shared data set.

#![allow(
    dead_code,
    reason = "each test binary uses its own part of this module"
)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Watch;

/// The largest single allocation so far (reset it with `store(0, …)` before a case).
pub static LARGEST_ALLOCATION: AtomicUsize = AtomicUsize::new(0);

#[allow(
    unsafe_code,
    reason = "a global allocator must be an unsafe impl; it only forwards to System"
)]
// SAFETY: every method forwards to `System` with the caller's arguments unchanged.
unsafe impl GlobalAlloc for Watch {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LARGEST_ALLOCATION.fetch_max(layout.size(), Ordering::Relaxed);
        // SAFETY: forwarded unchanged; the caller upholds `GlobalAlloc::alloc`'s contract.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System` through `alloc` with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LARGEST_ALLOCATION.fetch_max(new_size, Ordering::Relaxed);
        // SAFETY: forwarded unchanged; the caller upholds `GlobalAlloc::realloc`'s contract.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Watch = Watch;

/// The shared data folder (NIMBUS_SHARED_DATA), or `None` after printing that `test` is skipped.
pub fn shared(test: &str) -> Option<PathBuf> {
    match std::env::var_os("NIMBUS_SHARED_DATA") {
        Some(dir) => Some(PathBuf::from(dir)),
        None => {
            {
                // straight to the terminal: the test harness captures eprintln!, and a skip must show
                use std::io::Write as _;
                let _ = writeln!(
                    std::io::stderr(),
                    "NIMBUS_SHARED_DATA unset: skipped {test}"
                );
            }
            None
        }
    }
}
