//! How the mesh stages use the machine: the work they split over rayon's pool, and huge pages
//! for the large arrays they write once.

use rayon::iter::IndexedParallelIterator;

/// Below this many items per piece, a piece costs more than it saves (rayon's `with_min_len`
/// for the per-item loops; the floor of `pieces`).
pub(crate) const MIN_PER_PIECE: usize = 1 << 15;

/// How many pieces to cut `items` items of work into where each piece needs state of its
/// own (a map, a cursor array, a run of the output): one per thread of rayon's pool, and 1
/// for small work. The results never depend on it.
pub(crate) fn pieces(items: usize) -> usize {
    rayon::current_num_threads()
        .min(items / MIN_PER_PIECE)
        .max(1)
}

/// The items of `items`, in order, in a vector backed by transparent huge pages where the
/// kernel gives them on request: for large arrays filled once, on every core.
pub(crate) fn huge_collect<T: Send>(items: impl IndexedParallelIterator<Item = T>) -> Vec<T> {
    let mut out = Vec::with_capacity(items.len());
    huge_pages(out.spare_capacity_mut());
    items.collect_into_vec(&mut out);
    out
}

/// Asks the kernel to back `data` with transparent huge pages where it is configured to do so
/// on request (`madvise` mode, the usual default): a large mesh's arrays are written once,
/// and faulting them in 4 KiB at a time cost a tenth of its load. Call it before the first
/// write. Only advice: the contents and the result are the same either way.
pub(crate) fn huge_pages<T>(data: &mut [T]) {
    #[cfg(target_os = "linux")]
    {
        const HUGE: usize = 2 << 20;
        let bytes = std::mem::size_of_val(data);
        if bytes < 4 * HUGE {
            return;
        }
        let start = (data.as_mut_ptr() as usize).next_multiple_of(HUGE);
        let end = (data.as_mut_ptr() as usize + bytes) / HUGE * HUGE;
        if end <= start {
            return;
        }
        // SAFETY: [start, end) lies within `data`, memory this process owns and maps;
        // MADV_HUGEPAGE changes only how the kernel backs it, never its contents. A failure
        // (a kernel without THP) is harmless and ignored.
        unsafe { libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE) };
    }
    #[cfg(not(target_os = "linux"))]
    let _ = data;
}

/// Hands the heap memory freed by a stage back to the system. glibc keeps freed blocks below
/// its mmap threshold for reuse by the same thread's arena, which the driver's threads do
/// not use; without this they would stay resident. Nothing to do elsewhere.
pub(crate) fn return_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: glibc's malloc_trim takes any pad, is thread-safe and only returns free memory
    // to the system.
    unsafe {
        libc::malloc_trim(0);
    }
}
