//! Keeps freed heap memory in the process instead of handing it back to the kernel at once.
//!
//! A front construction allocates and frees a few MB of short-lived buffers. With glibc's
//! defaults the freed top of the heap is returned to the kernel (trimmed) at the end of every
//! construction and faulted in again, page by page, by the next one: on one core that was ~15 %
//! of a 40 kPa front (`docs/front.md`, "Fifth round"). glibc's own adaptive limits stop at
//! 32 MB for its mmap threshold and twice that for trimming; we set those values once, up front.
//! Memory is still returned above 64 MB of free heap, and blocks of 32 MB and more still come
//! from (and go back to) mmap. Other C libraries (musl, macOS, Windows) are left as they are.

/// Sets the limits once per process; later calls do nothing.
pub fn keep_freed_memory() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(set_limits);
}

#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn set_limits() {
    // glibc <malloc.h>: int mallopt(int param, int value).
    extern "C" {
        fn mallopt(param: i32, value: i32) -> i32;
    }
    const M_TRIM_THRESHOLD: i32 = -1;
    const M_MMAP_THRESHOLD: i32 = -3;
    const MMAP_THRESHOLD: i32 = 32 << 20;
    const TRIM_THRESHOLD: i32 = 64 << 20;
    // SAFETY: mallopt only changes two tuning parameters of the allocator; it is thread-safe in
    // glibc (it takes the arena locks) and has no preconditions. A refusal (return 0) only
    // leaves the defaults in place.
    unsafe {
        mallopt(M_MMAP_THRESHOLD, MMAP_THRESHOLD);
        mallopt(M_TRIM_THRESHOLD, TRIM_THRESHOLD);
    }
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
fn set_limits() {}
