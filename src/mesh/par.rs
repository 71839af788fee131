//! Splitting independent work over the machine's cores with `std::thread::scope`, so that the
//! result never depends on how the work was split: each thread writes its own disjoint run of
//! the output, computed exactly as one thread would compute it.

/// At most this many threads: the work split here is memory-bound beyond a few cores, and a
/// shared machine's other work needs the rest.
const MAX_THREADS: usize = 8;

/// Below this many items per thread, a thread costs more than it saves.
pub(crate) const MIN_PER_THREAD: usize = 1 << 15;

/// The threads to split `items` items over: 1 for small work.
pub(crate) fn threads_for(items: usize) -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    cores.min(MAX_THREADS).min(items / MIN_PER_THREAD).max(1)
}

/// Calls `f(first, chunk)` on consecutive chunks of `out` (`first`: the index of the chunk's
/// first item in `out`), one chunk per thread, and returns once all are done.
pub(crate) fn for_chunks<T: Send>(out: &mut [T], f: impl Fn(usize, &mut [T]) + Sync) {
    for_chunks_of(out, 1, f);
}

/// As `for_chunks`, with every chunk's length a multiple of `unit` (but the last's, when
/// `out`'s is not).
pub(crate) fn for_chunks_of<T: Send>(
    out: &mut [T],
    unit: usize,
    f: impl Fn(usize, &mut [T]) + Sync,
) {
    let threads = threads_for(out.len() / unit);
    if threads == 1 {
        f(0, out);
        return;
    }
    let per = (out.len() / unit).div_ceil(threads) * unit;
    std::thread::scope(|s| {
        let f = &f;
        let mut chunks = out.chunks_mut(per).enumerate();
        // The first chunk runs on this thread.
        let (_, first) = chunks.next().expect("at least one chunk");
        for (i, chunk) in chunks {
            s.spawn(move || f(i * per, chunk));
        }
        f(0, first);
    });
}

/// `f(k, item)` for the k-th of a few large pieces of work, one thread each (the first on
/// this thread), their results in order.
pub(crate) fn map_each<I: Send, R: Send>(
    items: impl IntoIterator<Item = I>,
    f: impl Fn(usize, I) -> R + Sync,
) -> Vec<R> {
    let f = &f;
    let mut items = items.into_iter().enumerate();
    let Some((_, first)) = items.next() else {
        return Vec::new();
    };
    std::thread::scope(|s| {
        let others: Vec<_> = items.map(|(k, item)| s.spawn(move || f(k, item))).collect();
        let mut out = Vec::with_capacity(others.len() + 1);
        out.push(f(0, first));
        out.extend(
            others
                .into_iter()
                .map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e))),
        );
        out
    })
}

/// A vector of `len` items, each `f(i)`, filled in parallel (no zeroing pass first: each item
/// is written once, by the thread that computes it).
pub(crate) fn collect<T: Send>(len: usize, f: impl Fn(usize) -> T + Sync) -> Vec<T> {
    let mut out: Vec<T> = Vec::with_capacity(len);
    huge_pages(out.spare_capacity_mut());
    for_chunks(&mut out.spare_capacity_mut()[..len], |first, chunk| {
        for (i, slot) in chunk.iter_mut().enumerate() {
            slot.write(f(first + i));
        }
    });
    // SAFETY: `for_chunks` returned, so every one of the first `len` slots was written above
    // (the chunks cover the slice exactly; a panicking thread propagates out of the scope
    // before this line).
    unsafe { out.set_len(len) };
    out
}

/// `collect` with three items per call: `f(t)` gives items 3t, 3t + 1 and 3t + 2 (a
/// triangle's corners), for t in 0..triangles.
pub(crate) fn collect_triples<T: Send>(
    triangles: usize,
    f: impl Fn(usize) -> [T; 3] + Sync,
) -> Vec<T> {
    let len = 3 * triangles;
    let mut out: Vec<T> = Vec::with_capacity(len);
    huge_pages(out.spare_capacity_mut());
    for_chunks_of(&mut out.spare_capacity_mut()[..len], 3, |first, chunk| {
        for (i, slots) in chunk.chunks_exact_mut(3).enumerate() {
            for (slot, item) in slots.iter_mut().zip(f(first / 3 + i)) {
                slot.write(item);
            }
        }
    });
    // SAFETY: as in `collect`: the chunks, each a multiple of 3 long, cover the first `len`
    // slots, and each slot was written above.
    unsafe { out.set_len(len) };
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
        // SAFETY: the declaration matches glibc's `int madvise(void *addr, size_t len, int
        // advice)`.
        unsafe extern "C" {
            fn madvise(
                addr: *mut std::ffi::c_void,
                len: usize,
                advice: std::ffi::c_int,
            ) -> std::ffi::c_int;
        }
        const MADV_HUGEPAGE: std::ffi::c_int = 14;
        // SAFETY: [start, end) lies within `data`, memory this process owns and maps;
        // MADV_HUGEPAGE changes only how the kernel backs it, never its contents. A failure
        // (a kernel without THP) is harmless and ignored.
        unsafe { madvise(start as *mut std::ffi::c_void, end - start, MADV_HUGEPAGE) };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn collect_fills_every_item_in_order() {
        for len in [0, 1, 5, MIN_PER_THREAD - 1, 3 * MIN_PER_THREAD + 7] {
            let v = collect(len, |i| 3 * i as u64 + 1);
            assert_eq!(v.len(), len);
            assert!(v.iter().enumerate().all(|(i, &x)| x == 3 * i as u64 + 1));
        }
    }

    #[test]
    fn collect_triples_fills_every_item_in_order() {
        for triangles in [0, 1, MIN_PER_THREAD + 1, 2 * MIN_PER_THREAD + 5] {
            let v = collect_triples(triangles, |t| [3 * t, 3 * t + 1, 3 * t + 2]);
            assert_eq!(v.len(), 3 * triangles);
            assert!(v.iter().enumerate().all(|(i, &x)| x == i));
        }
    }

    #[test]
    fn for_chunks_covers_the_slice_once() {
        let mut v = vec![0u32; 4 * MIN_PER_THREAD + 3];
        for_chunks(&mut v, |first, chunk| {
            for (i, x) in chunk.iter_mut().enumerate() {
                *x += (first + i) as u32;
            }
        });
        assert!(v.iter().enumerate().all(|(i, &x)| x == i as u32));
    }
}
