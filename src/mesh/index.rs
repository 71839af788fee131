//! The final vertex and index buffers: one output vertex per distinct (position, normal), or
//! (position, normal, colour) where the mesh has vertex colours.

use std::hash::Hash;

use rayon::prelude::*;
use rustc_hash::FxHashMap;

use super::normals::CornerNormals;
use super::pages::{huge_collect, pieces};
use super::weld::{bits, weld_positions};
use super::{Mesh, RawMesh};

/// Emits one output vertex per distinct (position, normal), in first-use order, and the index
/// buffer in `order`; with vertex colours, per distinct (position, normal, colour). Without
/// colours the key is the welded position the normals made (or a weld of its own) and the
/// normal (`index_welded`), or, where each welded position has one normal, the welded
/// position alone (`index_per_position`, which may take `raw`'s positions and triangles
/// over as the mesh's own: `raw` is not drawn from afterwards).
pub(super) fn index_vertices(raw: &mut RawMesh, order: &[u32], normals: CornerNormals) -> Mesh {
    let Some(colors) = &raw.vertex_colors else {
        let raw_positions = raw.positions.len();
        return match normals {
            CornerNormals::WeldedPositions { welded, normals } => {
                index_per_position(raw, order, &welded, normals)
            }
            // Every position its own welded vertex (no two bit-equal): one normal each.
            CornerNormals::RawPositions { normals } => match weld_positions(raw) {
                (ids, count) if count == raw_positions => {
                    index_per_position(raw, order, &ids, normals)
                }
                (ids, count) => index_welded(raw, order, &ids, count, |c, _| {
                    normals[raw.triangles[c / 3][c % 3] as usize]
                }),
            },
            CornerNormals::Corners { normals, welded } => {
                // A weld of the positions (12-byte keys, freed before indexing) is smaller
                // and faster than a map keyed by position and normal over every vertex.
                let (ids, count) = welded.unwrap_or_else(|| weld_positions(raw));
                index_welded(raw, order, &ids, count, |c, _| normals[c])
            }
            CornerNormals::Triangles { normals } => {
                let (ids, count) = weld_positions(raw);
                index_welded(raw, order, &ids, count, |c, _| normals[c / 3])
            }
        };
    };
    let raw = &*raw;
    let corners = normals.into_per_corner(raw);
    let mut mesh = index_by(raw, order, &corners, |p, n, v| (p, n, bits(colors[v])));
    mesh.colors = Some(mesh_colors(raw, order, &mesh, colors));
    mesh
}

/// `index_welded` where every corner takes the one normal of its welded vertex (`welded`: per
/// raw position; `normals`: per welded vertex): one output vertex per welded vertex used, in
/// first-use order, so no normal is compared. Where that order is the raw one (a shape, a
/// file written in first-use order without duplicates), the raw positions and the normals
/// are the mesh's own, not copied; with the triangles in their raw order (one material), the
/// index buffer is written over them.
fn index_per_position(
    raw: &mut RawMesh,
    order: &[u32],
    welded: &[u32],
    normals: Vec<[f32; 3]>,
) -> Mesh {
    let in_raw_order = order.iter().enumerate().all(|(i, &t)| i == t as usize);
    let identity = |ids: &[u32], len: usize| {
        ids.len() == len && ids.iter().enumerate().all(|(i, &v)| i == v as usize)
    };
    // With the triangles in their raw order (one material), the index buffer is written over
    // them.
    // The triangles' corners as one index list, in the same allocation.
    let mut flat = in_raw_order.then(|| bytemuck::cast_vec(std::mem::take(&mut raw.triangles)));
    if let Some(indices) = flat.take_if(|indices| {
        identity(welded, normals.len()) && numbered_in_first_use_order(indices, raw.positions.len())
    }) {
        // Each vertex is its own number already (a shape's are): nothing to write.
        return indexed(std::mem::take(&mut raw.positions), normals, indices);
    }
    let mut id_of = vec![NONE; normals.len()];
    // Per output vertex, the raw vertex of its first use.
    let mut first_use: Vec<u32> = Vec::with_capacity(normals.len());
    let mut number = |v: u32| {
        let w = welded[v as usize] as usize;
        if id_of[w] == NONE {
            id_of[w] = first_use.len() as u32;
            first_use.push(v);
        }
        id_of[w]
    };
    let indices = match flat {
        Some(mut indices) => {
            for v in &mut indices {
                *v = number(*v);
            }
            indices
        }
        None => {
            let mut indices = Vec::with_capacity(3 * order.len());
            for &t in order {
                indices.extend(raw.triangles[t as usize].map(&mut number));
            }
            indices
        }
    };
    let (positions, normals) =
        if identity(&first_use, raw.positions.len()) && identity(welded, normals.len()) {
            (std::mem::take(&mut raw.positions), normals)
        } else {
            let uses = first_use.par_iter();
            (
                huge_collect(uses.clone().map(|&p| raw.positions[p as usize])),
                huge_collect(uses.map(|&p| normals[welded[p as usize] as usize])),
            )
        };
    indexed(positions, normals, indices)
}

/// Whether numbering `corners`' vertices in first-use order gives each its own number and
/// uses all `vertices`: each corner's vertex at most one past the largest before it (the
/// first's 0), the largest `vertices - 1`. On every core: each chunk's largest, then each
/// chunk checked from the largest of those before it (a pass that writes nothing, where
/// numbering them is a pass on one core).
fn numbered_in_first_use_order(corners: &[u32], vertices: usize) -> bool {
    numbered_in_first_use_order_on(corners, vertices, pieces(corners.len()))
}

fn numbered_in_first_use_order_on(corners: &[u32], vertices: usize, threads: usize) -> bool {
    let chunks: Vec<&[u32]> = corners
        .chunks(corners.len().div_ceil(threads).max(1))
        .collect();
    // -1: no vertex yet.
    let largest: Vec<i64> = chunks
        .par_iter()
        .map(|chunk| chunk.iter().max().map_or(-1, |&v| i64::from(v)))
        .collect();
    let mut before = Vec::with_capacity(chunks.len());
    let mut so_far = -1i64;
    for &l in &largest {
        before.push(so_far);
        so_far = so_far.max(l);
    }
    so_far + 1 == vertices as i64
        && chunks.par_iter().zip(before).all(|(chunk, mut so_far)| {
            chunk.iter().all(|&v| {
                let v = i64::from(v);
                let next = v <= so_far + 1;
                so_far = so_far.max(v);
                next
            })
        })
}

/// A mesh of lit vertices without colours, its groups still to come.
fn indexed(positions: Vec<[f32; 3]>, normals: Vec<[f32; 3]>, indices: Vec<u32>) -> Mesh {
    Mesh {
        positions,
        normals: Some(normals),
        colors: None,
        indices,
        groups: Vec::new(),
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
    indexed(positions, normals, indices)
}

/// No vertex yet.
const NONE: u32 = u32::MAX;

/// The vertices of one welded position searched one by one before a map: a smooth mesh has
/// one, a faceted one as many as faces meet there (about 6).
const CHAIN: u8 = 16;

/// `index_by` where the positions are welded already (`position_ids`: per raw position, its
/// welded vertex; bit-equal positions with -0.0 = 0.0 share one, as `bits` keys them), with
/// `normal_of(corner, welded vertex)` the corner's normal: a (position, normal) key is then a
/// (welded vertex, normal) one. The vertices made at each welded vertex form a chain (the
/// last made, and per vertex the one made before it there), searched for the corner's
/// normal; only past `CHAIN` vertices at one position (a fan of many faces with face
/// normals) does a hash map hold the rest. The same vertices, in the same first-use order, as
/// `index_by`, with 9 bytes per welded vertex and 4 per output vertex instead of a map entry
/// (~30 bytes) per output vertex and a `last` slot (16 bytes) per position.
fn index_welded(
    raw: &RawMesh,
    order: &[u32],
    position_ids: &[u32],
    welded: usize,
    normal_of: impl Fn(usize, u32) -> [f32; 3],
) -> Mesh {
    let mut last = vec![NONE; welded];
    let mut chained = vec![0u8; welded];
    let mut before: Vec<u32> = Vec::with_capacity(welded);
    let mut others: FxHashMap<(u32, [u32; 3]), u32> = FxHashMap::default();
    let mut positions: Vec<[f32; 3]> = Vec::with_capacity(welded);
    let mut normals: Vec<[f32; 3]> = Vec::with_capacity(welded);
    let mut indices = Vec::with_capacity(3 * order.len());
    for &t in order {
        let t = t as usize;
        for (k, &v) in raw.triangles[t].iter().enumerate() {
            let w = position_ids[v as usize] as usize;
            let n = normal_of(3 * t + k, w as u32);
            let key = bits(n);
            let mut id = last[w];
            while id != NONE && bits(normals[id as usize]) != key {
                id = before[id as usize];
            }
            if id == NONE && chained[w] == CHAIN {
                id = others.get(&(w as u32, key)).copied().unwrap_or(NONE);
            }
            if id == NONE {
                id = positions.len() as u32;
                positions.push(raw.positions[v as usize]);
                normals.push(n);
                if chained[w] < CHAIN {
                    before.push(last[w]);
                    last[w] = id;
                    chained[w] += 1;
                } else {
                    before.push(NONE);
                    others.insert((w as u32, key), id);
                }
            }
            indices.push(id);
        }
    }
    indexed(positions, normals, indices)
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
    fn first_use_order_is_told_on_any_number_of_threads() {
        // What numbering in first-use order says: every vertex its own number, all used.
        let naive = |corners: &[u32], vertices: usize| {
            let mut next = 0u32;
            corners.iter().all(|&v| {
                next += u32::from(v == next);
                v < next
            }) && next as usize == vertices
        };
        let mut state = 0x2545_f491_4f6c_dd1d;
        for round in 0..400 {
            let len = 1 + (next(&mut state) % 90) as usize;
            // Mostly in first-use order, with a jump, a gap or an unused vertex now and then.
            let mut corners = Vec::with_capacity(len);
            let mut largest = -1i64;
            for _ in 0..len {
                let v = match next(&mut state) % 8 {
                    0 => largest + 1 + (next(&mut state) % 3) as i64,
                    1..=3 => largest + 1,
                    _ => (next(&mut state) % (largest + 2) as u64) as i64,
                };
                largest = largest.max(v);
                corners.push(v as u32);
            }
            let vertices = (largest + 1 + i64::from(round % 5 == 0)) as usize;
            let want = naive(&corners, vertices);
            for threads in [1, 2, 3, 7] {
                assert_eq!(
                    numbered_in_first_use_order_on(&corners, vertices, threads),
                    want,
                    "{corners:?} {vertices} on {threads}"
                );
            }
        }
    }

    #[test]
    fn the_welded_index_gives_the_map_index_vertex_for_vertex() {
        let mut state = 0x9e37_79b9_7f4a_7c15;
        for round in 0..60 {
            // Few distinct values, so that positions repeat under other indices (welded),
            // with -0.0 beside 0.0, and normals repeat or differ at one position: from the
            // 40th round on, a few positions with many normals each (past `CHAIN`).
            let values = [0.0f32, -0.0, 1.0, 2.5];
            let (used, palette) = if round < 40 {
                (4, 3)
            } else {
                (2, 3 * CHAIN as u64)
            };
            let positions: Vec<[f32; 3]> = (0..30)
                .map(|_| std::array::from_fn(|_| values[(next(&mut state) % used) as usize]))
                .collect();
            let triangles: Vec<[u32; 3]> = (0..200)
                .map(|_| std::array::from_fn(|_| (next(&mut state) % 30) as u32))
                .collect();
            let mesh = raw(&positions, &triangles);
            let mut normals = vec![[0.0f32, 0.0, 1.0], [0.0, -0.0, 1.0], [1.0, 0.0, 0.0]];
            normals.extend((3..palette).map(|i| [i as f32, 1.0, 0.0]));
            let corners: Vec<[f32; 3]> = (0..3 * triangles.len())
                .map(|_| normals[(next(&mut state) % palette) as usize])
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

    #[test]
    fn the_per_position_index_is_the_welded_index() {
        let mut state = 0x2545_f491_4f6c_dd1d;
        let sphere = crate::mesh::shapes::sphere(9, 13).unwrap();
        for round in 0..30 {
            // Rounds 0 and 1: a shape, unique positions in first-use order (its own arrays
            // reused); then random meshes with welded positions and unused ones.
            let mesh = if round < 2 {
                sphere.clone()
            } else {
                let values = [0.0f32, -0.0, 1.0, 2.5];
                let positions: Vec<[f32; 3]> = (0..40)
                    .map(|_| std::array::from_fn(|_| values[(next(&mut state) % 4) as usize]))
                    .collect();
                let triangles: Vec<[u32; 3]> = (0..50)
                    .map(|_| std::array::from_fn(|_| (next(&mut state) % 40) as u32))
                    .collect();
                raw(&positions, &triangles)
            };
            let (ids, count) = Welded::new(&mesh).into_positions().unwrap();
            let normals: Vec<[f32; 3]> = (0..count).map(|w| [w as f32, 1.0, -0.0]).collect();
            let mut order: Vec<u32> = (0..mesh.triangles.len() as u32).collect();
            if round % 2 == 1 {
                order.reverse();
            }
            let want = index_welded(&mesh, &order, &ids, count, |_, w| normals[w as usize]);
            let got = index_per_position(&mut mesh.clone(), &order, &ids, normals.clone());
            assert_eq!(got.indices, want.indices, "round {round}");
            let bit = |v: &[[f32; 3]]| v.iter().map(|a| a.map(f32::to_bits)).collect::<Vec<_>>();
            assert_eq!(bit(&got.positions), bit(&want.positions), "round {round}");
            assert_eq!(
                bit(got.normals.as_ref().unwrap()),
                bit(want.normals.as_ref().unwrap()),
                "round {round}"
            );
        }
    }
}
