//! How the binaries ask glibc to keep freed memory (included by each binary with
//! `#[path]`): the analysis reads every frame into fresh buffers of a few MB (frame
//! bodies, rows, bonds) and frees them a batch later. By default glibc serves such
//! blocks with mmap, or returns a thread arena's free top to the kernel
//! (MADV_DONTNEED), so every frame's buffers are new pages and each page costs a fault
//! and a zeroing: 72k faults and 30% of the CPU of the bare sweep of an L = 160
//! lattice of 40 frames (docs/bench-analyze.md). Keeping freed blocks in the heap
//! (mmap only above 32 MB, the most glibc allows; no trimming) reuses the same pages
//! for the next frames. Peak memory is what the largest batch needs, as before; the
//! process keeps it until it exits. Only the binaries do this (a library must not set
//! its host's allocator policy: the Python module does not).

/// Set glibc's malloc to keep freed memory for reuse (a no-op elsewhere).
pub fn keep_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: mallopt only sets two parameters of glibc's allocator; called first in
    // main, before any thread runs. A refused value leaves glibc's default (the
    // return value only says whether it was taken).
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 32 << 20);
        libc::mallopt(libc::M_TRIM_THRESHOLD, i32::MAX);
    }
}
