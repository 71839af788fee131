//! The final vertex and index buffers: one output vertex per distinct (position, normal), or
//! (position, normal, colour) where the mesh has vertex colours.

use std::hash::Hash;

use rustc_hash::FxHashMap;

use super::normals::CornerNormals;
use super::weld::{bits, weld_positions};
use super::{Mesh, RawMesh};

/// Emits one output vertex per distinct (position, normal), in first-use order, and the index
/// buffer in `order`; with vertex colours, per distinct (position, normal, colour). Without
/// colours the key is the welded position the normals made (or a weld of its own) and the
/// normal (`index_welded`).
pub(super) fn index_vertices(raw: &RawMesh, order: &[u32], normals: CornerNormals) -> Mesh {
    let Some(colors) = &raw.vertex_colors else {
        return match normals {
            CornerNormals::PerCorner { normals, welded } => {
                // A weld of the positions (12-byte keys, freed before indexing) is smaller and
                // faster than a map keyed by position and normal over every vertex.
                let (ids, count) = welded.unwrap_or_else(|| weld_positions(raw));
                index_welded(raw, order, &ids, count, |c, _| normals[c])
            }
            CornerNormals::PerPosition { welded, normals } => {
                let count = normals.len();
                index_welded(raw, order, &welded, count, |_, w| normals[w as usize])
            }
        };
    };
    let corners = normals.into_per_corner(raw);
    let mut mesh = index_by(raw, order, &corners, |p, n, v| (p, n, bits(colors[v])));
    mesh.colors = Some(mesh_colors(raw, order, &mesh, colors));
    mesh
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

/// No vertex yet.
const NONE: u32 = u32::MAX;

/// `index_by` where the positions are welded already (`position_ids`: per raw position, its
/// welded vertex; bit-equal positions with -0.0 = 0.0 share one, as `bits` keys them), with
/// `normal_of(corner, welded vertex)` the corner's normal: a
/// (position, normal) key is then a (welded vertex, normal) one, and the first normal used at
/// each welded vertex needs no hash map, only the other normals there (face normals at a
/// vertex normal's cancelled sum, creases) do. The same vertices, in the same first-use order,
/// as `index_by`: 4 bytes per welded vertex instead of a map entry (~30 bytes) and a `last`
/// slot (16 bytes) per position.
fn index_welded(
    raw: &RawMesh,
    order: &[u32],
    position_ids: &[u32],
    welded: usize,
    normal_of: impl Fn(usize, u32) -> [f32; 3],
) -> Mesh {
    let mut first = vec![NONE; welded];
    let mut others: FxHashMap<(u32, [u32; 3]), u32> = FxHashMap::default();
    let mut positions: Vec<[f32; 3]> = Vec::with_capacity(welded);
    let mut normals: Vec<[f32; 3]> = Vec::with_capacity(welded);
    let mut indices = Vec::with_capacity(3 * order.len());
    for &t in order {
        let t = t as usize;
        for (k, &v) in raw.triangles[t].iter().enumerate() {
            let w = position_ids[v as usize];
            let (p, n) = (raw.positions[v as usize], normal_of(3 * t + k, w));
            let f = first[w as usize];
            let id = if f != NONE && bits(normals[f as usize]) == bits(n) {
                f
            } else {
                let next = positions.len() as u32;
                let id = if f == NONE {
                    first[w as usize] = next;
                    next
                } else {
                    *others.entry((w, bits(n))).or_insert(next)
                };
                if id == next {
                    positions.push(p);
                    normals.push(n);
                }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::test_support::raw;
    use crate::mesh::weld::Welded;

    /// A small generator of the tests' own (xorshift), so that the meshes are the same each run.
    fn next(state: &mut u64) -> u64 {
        *state ^= *state << 13;
        *state ^= *state >> 7;
        *state ^= *state << 17;
        *state
    }

    #[test]
    fn the_welded_index_gives_the_map_index_vertex_for_vertex() {
        let mut state = 0x9e37_79b9_7f4a_7c15;
        for round in 0..40 {
            // Few distinct values, so that positions repeat under other indices (welded),
            // with -0.0 beside 0.0, and normals repeat or differ at one position.
            let values = [0.0f32, -0.0, 1.0, 2.5];
            let positions: Vec<[f32; 3]> = (0..30)
                .map(|_| std::array::from_fn(|_| values[(next(&mut state) % 4) as usize]))
                .collect();
            let triangles: Vec<[u32; 3]> = (0..60)
                .map(|_| std::array::from_fn(|_| (next(&mut state) % 30) as u32))
                .collect();
            let mesh = raw(&positions, &triangles);
            let normals = [[0.0f32, 0.0, 1.0], [0.0, -0.0, 1.0], [1.0, 0.0, 0.0]];
            let corners: Vec<[f32; 3]> = (0..3 * triangles.len())
                .map(|_| normals[(next(&mut state) % 3) as usize])
                .collect();
            let mut order: Vec<u32> = (0..triangles.len() as u32).collect();
            if round % 2 == 1 {
                order.reverse();
            }
            let (ids, count) = Welded::new(&mesh).into_positions().unwrap();
            let welded = index_welded(&mesh, &order, &ids, count, |c, _| corners[c]);
            let mapped = index_by(&mesh, &order, &corners, |p, n, _| (p, n));
            assert_eq!(welded.indices, mapped.indices, "round {round}");
            let bit = |v: &[[f32; 3]]| v.iter().map(|a| a.map(f32::to_bits)).collect::<Vec<_>>();
            assert_eq!(
                bit(&welded.positions),
                bit(&mapped.positions),
                "round {round}"
            );
            assert_eq!(
                bit(welded.normals.as_ref().unwrap()),
                bit(mapped.normals.as_ref().unwrap()),
                "round {round}"
            );
        }
    }
}
