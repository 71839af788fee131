//! Welding positions by value: corners whose positions are bit-equal f32 (with -0.0 = 0.0)
//! share a vertex, so meshes whose faces do not share vertex indices (UV seams, OBJ exports
//! with per-face vertices) still shade smoothly.
//!
//! The maps hash with FxHash (`rustc-hash` 1.x): keys are bit patterns of the mesh's own
//! floats, not input an attacker picks to collide, and SipHash took a fifth of a large mesh's
//! load time. rustc-hash 2.x hashes these keys worse (docs/performance.md: welding 20 %
//! slower, indexing the benchmark sphere, whose normals equal its positions, 3 to 6 times
//! slower). The maps' output order does not depend on the hasher.

use std::hash::BuildHasherDefault;

use rustc_hash::{FxHashMap, FxHasher};

use super::{RawMesh, par};

/// Welds positions by value: the welded vertex of each corner, and how many there are. With
/// smoothing groups, corners weld only within their triangle's group: faces of two groups
/// never share a vertex normal.
pub(super) fn weld(raw: &RawMesh) -> (Vec<u32>, usize) {
    if let Some(groups) = &raw.smoothing_groups {
        return weld_in_groups(raw, groups);
    }
    let (position_ids, count) = weld_positions(raw);
    let corner_vertex = raw
        .triangles
        .iter()
        .flatten()
        .map(|&v| position_ids[v as usize])
        .collect();
    (corner_vertex, count)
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
/// many there are. On several cores each thread welds the positions whose key hashes to it
/// (`weld_partitioned`); the numbering is the same.
pub(super) fn weld_positions(raw: &RawMesh) -> (Vec<u32>, usize) {
    match par::threads_for(raw.positions.len()) {
        1 => weld_in_order(&raw.positions),
        threads => weld_partitioned(&raw.positions, threads),
    }
}

fn weld_in_order(positions: &[[f32; 3]]) -> (Vec<u32>, usize) {
    let mut ids: FxHashMap<[u32; 3], u32> =
        FxHashMap::with_capacity_and_hasher(positions.len(), Default::default());
    let position_ids: Vec<u32> = positions
        .iter()
        .map(|&p| {
            let next = ids.len() as u32;
            *ids.entry(bits(p)).or_insert(next)
        })
        .collect();
    (position_ids, ids.len())
}

/// `weld_in_order` on `threads` threads: thread k keeps a map of the keys whose hash is k
/// modulo `threads` (a bit neither the map's bucket index nor its tag uses) and notes, per
/// position of its keys, the first position with that key; one pass in order then numbers
/// the first positions of each key, as the map in order would.
fn weld_partitioned(positions: &[[f32; 3]], threads: usize) -> (Vec<u32>, usize) {
    use std::hash::BuildHasher;
    use std::sync::atomic::{AtomicU32, Ordering::Relaxed};
    let hasher = BuildHasherDefault::<FxHasher>::default();
    let part = |key: &[u32; 3]| (hasher.hash_one(key) >> 32) as usize % threads;
    let first: Vec<AtomicU32> = par::collect(positions.len(), |_| AtomicU32::new(0));
    // Made here, not by the threads: glibc keeps what a thread's arena freed resident.
    let expected = positions.len() / threads + positions.len() / 16;
    let maps = (0..threads).map(|_| {
        FxHashMap::<[u32; 3], u32>::with_capacity_and_hasher(expected, Default::default())
    });
    std::thread::scope(|s| {
        for (k, mut map) in maps.enumerate() {
            let first = &first;
            s.spawn(move || {
                for (i, &p) in positions.iter().enumerate() {
                    let key = bits(p);
                    if part(&key) == k {
                        // Each position is written by the one thread of its key.
                        first[i].store(*map.entry(key).or_insert(i as u32), Relaxed);
                    }
                }
            });
        }
    });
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
    fn the_partitioned_weld_numbers_as_the_weld_in_order() {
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
                    weld_partitioned(&positions, threads),
                    want,
                    "{distinct} {threads}"
                );
            }
        }
    }
}
