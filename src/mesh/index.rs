//! The final vertex and index buffers: one output vertex per distinct (position, normal).

use rustc_hash::FxHashMap;

use super::weld::bits;
use super::{Mesh, RawMesh};

/// Emits one output vertex per distinct (position, normal), in first-use order, and the index
/// buffer in `order`.
pub(super) fn index_vertices(raw: &RawMesh, order: &[usize], corners: &[[f32; 3]]) -> Mesh {
    let capacity = raw.positions.len();
    let mut ids: FxHashMap<([u32; 3], [u32; 3]), u32> =
        FxHashMap::with_capacity_and_hasher(capacity, Default::default());
    let mut positions = Vec::with_capacity(capacity);
    let mut normals = Vec::with_capacity(capacity);
    let mut indices = Vec::with_capacity(3 * order.len());
    // Per raw position, the normal it last had and that pair's vertex: in a smooth mesh most
    // corners repeat it, and this skips the map (the same id: it came from the map).
    let mut last: Vec<([u32; 3], u32)> = vec![([u32::MAX; 3], u32::MAX); raw.positions.len()];
    for &t in order {
        for (k, &v) in raw.triangles[t].iter().enumerate() {
            let (p, n) = (raw.positions[v as usize], corners[3 * t + k]);
            let key = bits(n);
            let seen = &mut last[v as usize];
            let id = if seen.1 != u32::MAX && seen.0 == key {
                seen.1
            } else {
                let id = *ids.entry((bits(p), key)).or_insert_with(|| {
                    positions.push(p);
                    normals.push(n);
                    positions.len() as u32 - 1
                });
                *seen = (key, id);
                id
            };
            indices.push(id);
        }
    }
    Mesh {
        positions,
        normals: Some(normals),
        indices,
        groups: Vec::new(),
    }
}
