//! Welding positions by value: corners whose positions are bit-equal f32 (with -0.0 = 0.0)
//! share a vertex, so meshes whose faces do not share vertex indices (UV seams, OBJ exports
//! with per-face vertices) still shade smoothly.
//!
//! The maps hash with FxHash (`rustc-hash` 1.x): keys are bit patterns of the mesh's own
//! floats, not input an attacker picks to collide, and SipHash took a fifth of a large mesh's
//! load time. rustc-hash 2.x hashes these keys worse (docs/performance.md: welding 20 %
//! slower, indexing the benchmark sphere, whose normals equal its positions, 3 to 6 times
//! slower). The maps' output order does not depend on the hasher.

use rustc_hash::FxHashMap;

use super::RawMesh;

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
/// many there are.
pub(super) fn weld_positions(raw: &RawMesh) -> (Vec<u32>, usize) {
    let mut ids: FxHashMap<[u32; 3], u32> =
        FxHashMap::with_capacity_and_hasher(raw.positions.len(), Default::default());
    let position_ids: Vec<u32> = raw
        .positions
        .iter()
        .map(|&p| {
            let next = ids.len() as u32;
            *ids.entry(bits(p)).or_insert(next)
        })
        .collect();
    (position_ids, ids.len())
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
