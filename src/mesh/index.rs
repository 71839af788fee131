//! The final vertex and index buffers: one output vertex per distinct (position, normal), or
//! (position, normal, colour) where the mesh has vertex colours.

use std::hash::Hash;

use rustc_hash::FxHashMap;

use super::weld::bits;
use super::{Mesh, RawMesh};

/// Emits one output vertex per distinct (position, normal), in first-use order, and the index
/// buffer in `order`; with vertex colours, per distinct (position, normal, colour).
pub(super) fn index_vertices(raw: &RawMesh, order: &[u32], corners: &[[f32; 3]]) -> Mesh {
    match &raw.vertex_colors {
        None => index_by(raw, order, corners, |p, n, _| (p, n)),
        Some(colors) => {
            let mut mesh = index_by(raw, order, corners, |p, n, v| (p, n, bits(colors[v])));
            mesh.colors = Some(mesh_colors(raw, order, &mesh, colors));
            mesh
        }
    }
}

/// The colour of each output vertex: the colour of a raw vertex it came from (they share it).
fn mesh_colors(raw: &RawMesh, order: &[u32], mesh: &Mesh, colors: &[[f32; 3]]) -> Vec<[f32; 3]> {
    let mut out = vec![[0.0; 3]; mesh.positions.len()];
    let corners = order.iter().flat_map(|&t| raw.triangles[t as usize]);
    for (&id, v) in mesh.indices.iter().zip(corners) {
        out[id as usize] = colors[v as usize];
    }
    out
}

fn index_by<K: Hash + Eq>(
    raw: &RawMesh,
    order: &[u32],
    corners: &[[f32; 3]],
    key_of: impl Fn([u32; 3], [u32; 3], usize) -> K,
) -> Mesh {
    let capacity = raw.positions.len();
    let mut ids: FxHashMap<K, u32> =
        FxHashMap::with_capacity_and_hasher(capacity, Default::default());
    let mut positions = Vec::with_capacity(capacity);
    let mut normals = Vec::with_capacity(capacity);
    let mut indices = Vec::with_capacity(3 * order.len());
    // Per raw position, the normal it last had and that pair's vertex: in a smooth mesh most
    // corners repeat it, and this skips the map (the same id: it came from the map).
    let mut last: Vec<([u32; 3], u32)> = vec![([u32::MAX; 3], u32::MAX); raw.positions.len()];
    for &t in order {
        let t = t as usize;
        for (k, &v) in raw.triangles[t].iter().enumerate() {
            let (p, n) = (raw.positions[v as usize], corners[3 * t + k]);
            let key = bits(n);
            let seen = &mut last[v as usize];
            let id = if seen.1 != u32::MAX && seen.0 == key {
                seen.1
            } else {
                let id = *ids
                    .entry(key_of(bits(p), key, v as usize))
                    .or_insert_with(|| {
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
        colors: None,
        indices,
        groups: Vec::new(),
    }
}
