//! Welding positions by value: corners whose positions are bit-equal f32 (with -0.0 = 0.0)
//! share a vertex, so meshes whose faces do not share vertex indices (UV seams, OBJ exports
//! with per-face vertices) still shade smoothly.
//!
//! The maps hash with FxHash (`rustc-hash` 1.x): keys are bit patterns of the mesh's own
//! floats, not input an attacker picks to collide, and SipHash took a fifth of a large mesh's
//! load time. rustc-hash 2.x hashes these keys worse (docs/performance.md: welding 20 %
//! slower, indexing the benchmark sphere, whose normals equal its positions, 3 to 6 times
//! slower). The maps' output order does not depend on the hasher.

use std::hash::{BuildHasherDefault, Hash};

use rustc_hash::{FxHashMap, FxHasher};

use rayon::prelude::*;

use super::RawMesh;
use super::pages::{huge_collect, huge_pages, pieces};

/// Welds positions by value: the welded vertex of each corner, and how many there are. With
/// smoothing groups, corners weld only within their triangle's group: faces of two groups
/// never share a vertex normal.
pub(super) fn weld(raw: &RawMesh) -> (Vec<u32>, usize) {
    match Welded::new(raw) {
        Welded::Positions(ids, count) => {
            let corners = raw.triangles.iter().flatten().map(|&v| ids[v as usize]);
            (corners.collect(), count)
        }
        Welded::Corners(ids, count) => (ids, count),
    }
}

/// The welded vertex of each corner, held per position where there are no smoothing groups
/// (a third of the size of one per corner), else per corner.
pub(super) enum Welded {
    Positions(Vec<u32>, usize),
    Corners(Vec<u32>, usize),
}

impl Welded {
    pub(super) fn new(raw: &RawMesh) -> Welded {
        match &raw.smoothing_groups {
            None => {
                let (ids, count) = weld_positions(raw);
                Welded::Positions(ids, count)
            }
            Some(groups) => {
                let (ids, count) = weld_in_groups(raw, groups);
                Welded::Corners(ids, count)
            }
        }
    }

    /// The welded vertex of each position and how many there are, where the weld is by
    /// position alone (no smoothing groups).
    pub(super) fn into_positions(self) -> Option<(Vec<u32>, usize)> {
        match self {
            Welded::Positions(ids, count) => Some((ids, count)),
            Welded::Corners(..) => None,
        }
    }

    /// How many welded vertices there are.
    pub(super) fn count(&self) -> usize {
        match self {
            Welded::Positions(_, count) | Welded::Corners(_, count) => *count,
        }
    }

    /// The welded vertex of corner `c` (3 * triangle + k): what `weld` gives for it.
    #[inline]
    pub(super) fn of(&self, raw: &RawMesh, c: usize) -> u32 {
        match self {
            Welded::Positions(ids, _) => ids[raw.triangles[c / 3][c % 3] as usize],
            Welded::Corners(ids, _) => ids[c],
        }
    }
}

/// Per position, its welded vertex (numbered in first-use order over the positions), and how
/// many there are. On several cores the positions are welded in buckets of their key's
/// hash (`weld_bucketed`); the numbering is the same.
pub(super) fn weld_positions(raw: &RawMesh) -> (Vec<u32>, usize) {
    match pieces(raw.positions.len()) {
        1 => weld_in_order(&raw.positions),
        threads => weld_bucketed(&raw.positions, threads),
    }
}

fn weld_in_order(positions: &[[f32; 3]]) -> (Vec<u32>, usize) {
    first_use_numbers(positions.iter().map(|&p| bits(p)))
}

/// Each key's number, numbered in first-use order (equal keys share one), and how many there
/// are.
pub(super) fn first_use_numbers<K: Hash + Eq>(
    keys: impl ExactSizeIterator<Item = K>,
) -> (Vec<u32>, usize) {
    let mut ids: FxHashMap<K, u32> =
        FxHashMap::with_capacity_and_hasher(keys.len(), Default::default());
    let numbers = keys
        .map(|key| {
            let next = ids.len() as u32;
            *ids.entry(key).or_insert(next)
        })
        .collect();
    (numbers, ids.len())
}

/// Positions per bucket of `weld_bucketed`, about: a bucket's map stays in the core's cache.
const BUCKET_POSITIONS: usize = 4096;

/// A position's key and its number, as a bucket of `weld_bucketed` holds it.
type Entry = ([u32; 3], u32);

/// `weld_in_order` on `threads` threads, in cache: each thread sorts its run of the positions
/// into buckets by the hash of their key (a bucket holds its keys in position order), then
/// each thread welds its own buckets one at a time with a map small enough to stay in cache,
/// noting per position the first position with its key (a large map's cache misses were
/// most of the time). One pass in order then numbers the first positions of each key, as the
/// map in order would.
fn weld_bucketed(positions: &[[f32; 3]], threads: usize) -> (Vec<u32>, usize) {
    use std::hash::BuildHasher;
    use std::sync::atomic::{AtomicU32, Ordering::Relaxed};
    let hasher = BuildHasherDefault::<FxHasher>::default();
    let buckets = (positions.len() / BUCKET_POSITIONS).next_power_of_two();
    // Bits of the hash that neither a map's bucket index (its low bits) nor its tag (its top
    // seven) uses: the keys of one bucket still spread over its map.
    let bucket_of = |key: &[u32; 3]| (hasher.hash_one(key) >> 32) as usize & (buckets - 1);
    let (entries, spans) = into_buckets(positions, threads, buckets, &bucket_of);
    let mut bucket_entries: Vec<&[Entry]> = Vec::with_capacity(buckets);
    let mut rest = &entries[..];
    for len in spans {
        let (bucket, others) = rest.split_at(len);
        bucket_entries.push(bucket);
        rest = others;
    }
    // Each position its own first until its bucket finds an earlier one with its key.
    let first: Vec<AtomicU32> = huge_collect(
        (0..positions.len() as u32)
            .into_par_iter()
            .map(AtomicU32::new),
    );
    // Each thread's buckets: consecutive, about as many keys each.
    let largest = bucket_entries.iter().map(|b| b.len()).max().unwrap_or(0);
    let mut shares: Vec<&[&[Entry]]> = Vec::with_capacity(threads);
    let mut rest = &bucket_entries[..];
    let mut taken = 0;
    for k in 1..=threads {
        let target = positions.len() * k / threads;
        let mut end = 0;
        while end < rest.len() && taken < target {
            taken += rest[end].len();
            end += 1;
        }
        let (mine, others) = rest.split_at(if k == threads { rest.len() } else { end });
        shares.push(mine);
        rest = others;
    }
    // Made here, not by the threads: glibc keeps what a thread's arena freed resident.
    let maps: Vec<_> = (0..threads)
        .map(|_| FxHashMap::<[u32; 3], u32>::with_capacity_and_hasher(largest, Default::default()))
        .collect();
    shares
        .into_par_iter()
        .zip(maps)
        .for_each(|(share, mut map)| {
            for bucket in share {
                map.clear();
                for &(key, i) in *bucket {
                    let f = *map.entry(key).or_insert(i);
                    if f != i {
                        // Written by the one thread of its bucket, only where it is not its own
                        // first: a store per position missed the cache.
                        first[i as usize].store(f, Relaxed);
                    }
                }
            }
        });
    drop(entries);
    let mut ids: Vec<u32> = Vec::with_capacity(positions.len());
    let mut count = 0u32;
    for (i, f) in first.iter().enumerate() {
        let f = f.load(Relaxed) as usize;
        ids.push(if f == i {
            count += 1;
            count - 1
        } else {
            ids[f]
        });
    }
    (ids, count as usize)
}

/// The positions' keys and numbers bucket by bucket (each bucket's in position order), and
/// each bucket's length: each of `threads` runs of the positions, on a thread of its own,
/// counts its keys per bucket and then places them in its own slice of each bucket.
fn into_buckets(
    positions: &[[f32; 3]],
    threads: usize,
    buckets: usize,
    bucket_of: &(impl Fn(&[u32; 3]) -> usize + Sync),
) -> (Vec<Entry>, Vec<usize>) {
    let run_size = positions.len().div_ceil(threads).max(1);
    let runs: Vec<&[[f32; 3]]> = positions.chunks(run_size).collect();
    // Per run, per bucket: its keys. Made here, not by the threads: glibc keeps what a
    // thread's arena freed resident.
    let mut counts: Vec<Vec<u32>> = runs.iter().map(|_| vec![0; buckets]).collect();
    runs.par_iter().zip(&mut counts).for_each(|(run, counts)| {
        for &p in *run {
            counts[bucket_of(&bits(p))] += 1;
        }
    });
    let mut entries = Vec::with_capacity(positions.len());
    // Touched once, scattered: huge pages spare most of the page faults.
    huge_pages(entries.spare_capacity_mut());
    entries.resize(positions.len(), ([0u32; 3], 0u32));
    // Bucket by bucket, each run's part of it: every part its own slice.
    let mut parts: Vec<Vec<&mut [Entry]>> =
        runs.iter().map(|_| Vec::with_capacity(buckets)).collect();
    let mut spans = Vec::with_capacity(buckets);
    let mut rest = &mut entries[..];
    for b in 0..buckets {
        spans.push(counts.iter().map(|c| c[b] as usize).sum());
        for (part, counts) in parts.iter_mut().zip(&counts) {
            let (mine, others) = std::mem::take(&mut rest).split_at_mut(counts[b] as usize);
            part.push(mine);
            rest = others;
        }
    }
    runs.into_par_iter()
        .zip(parts)
        .enumerate()
        .for_each(|(k, (run, mut part))| {
            let mut next = vec![0usize; part.len()];
            for (i, &p) in run.iter().enumerate() {
                let key = bits(p);
                let b = bucket_of(&key);
                part[b][next[b]] = (key, (k * run_size + i) as u32);
                next[b] += 1;
            }
        });
    (entries, spans)
}

fn weld_in_groups(raw: &RawMesh, groups: &[u32]) -> (Vec<u32>, usize) {
    let mut ids: FxHashMap<([u32; 3], u32), u32> =
        FxHashMap::with_capacity_and_hasher(raw.positions.len(), Default::default());
    let mut corner_vertex = Vec::with_capacity(3 * raw.triangles.len());
    for (tri, &group) in raw.triangles.iter().zip(groups) {
        for &v in tri {
            let next = ids.len() as u32;
            corner_vertex.push(
                *ids.entry((bits(raw.positions[v as usize]), group))
                    .or_insert(next),
            );
        }
    }
    (corner_vertex, ids.len())
}

/// A hashable key for a vector: its bit pattern, with -0.0 the same as 0.0.
pub(super) fn bits(v: [f32; 3]) -> [u32; 3] {
    v.map(|x| if x == 0.0 { 0 } else { x.to_bits() })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bucketed_weld_numbers_as_the_weld_in_order() {
        let mut state = 0x853c_49e6_748f_ea9bu64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for distinct in [1, 3, 50, 5_000, 1 << 20] {
            // Few values (-0.0 beside 0.0): keys repeat under other positions.
            let values = [0.0f32, -0.0, 1.0, 2.5, -7.0, 1e-30];
            let positions: Vec<[f32; 3]> = (0..100_000)
                .map(|_| {
                    let r = next() % distinct;
                    [
                        values[(r % 6) as usize],
                        (r / 6) as f32,
                        values[(next() % 2) as usize],
                    ]
                })
                .collect();
            let want = weld_in_order(&positions);
            for threads in [2, 3, 5] {
                assert_eq!(
                    weld_bucketed(&positions, threads),
                    want,
                    "{distinct} {threads}"
                );
            }
        }
    }
}
