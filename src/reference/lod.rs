//! Levels of detail of a mesh, for the report's ladder: meshoptimizer's simplifier (through the
//! `meshopt` crate) removes triangles while keeping the surface's shape and, weighted in its
//! error, its normals (attribute-aware), so that a coarse level still shades like the model.
//!
//! A level keeps a subset of the mesh's own vertices, unmoved: its positions are the file's,
//! so the level's geometry is exactly what simplification removed. The normals are chosen
//! afterwards by `mesh::finish_mesh` as the scene asks (face or vertex normals are computed for
//! the level's triangles; file normals are the file's own, at each corner the one of the
//! vertex's original corners that faces most like the new triangle, which keeps creases).

use glam::DVec3;

use crate::mesh::RawMesh;

/// The ladder's levels: the fraction of the triangles kept (1/64 ... full).
pub const LADDER: [(u32, &str); 5] = [
    (64, "1/64"),
    (16, "1/16"),
    (4, "1/4"),
    (2, "1/2"),
    (1, "full"),
];

/// How much a difference in normal (unit vectors) counts against one in position (relative to
/// the mesh's extent) in the simplifier's error: meshoptimizer's suggested order for normals.
const NORMAL_WEIGHT: f32 = 0.5;

/// `raw` simplified to about `target` triangles (at least 1; the simplifier may stop above it
/// where the topology does not allow more collapses). Each material keeps its own triangles;
/// with several materials the borders between them are locked, so that no crack opens there.
pub fn simplify(raw: &RawMesh, target: usize) -> RawMesh {
    if raw.position_normals.is_some() {
        // The levels choose their normals per corner.
        let mut expanded = raw.clone();
        expanded.expand_position_normals();
        return simplify(&expanded, target);
    }
    let total = raw.triangles.len();
    if target >= total || total == 0 {
        return raw.clone();
    }
    let attributes = vertex_normals(raw);
    let positions: &[u8] = bytemuck::cast_slice(&raw.positions);
    let adapter = meshopt::VertexDataAdapter::new(positions, 12, 0).expect("12-byte positions");
    let locks = vec![false; raw.positions.len()];
    let materials = raw.materials.len();
    let options = if materials > 1 {
        meshopt::SimplifyOptions::LockBorder
    } else {
        meshopt::SimplifyOptions::None
    };
    let mut triangles = Vec::new();
    let mut triangle_materials = Vec::new();
    for material in 0..materials as u32 {
        let group: Vec<usize> = (0..total)
            .filter(|&t| raw.triangle_materials[t] == material)
            .collect();
        if group.is_empty() {
            continue;
        }
        let indices: Vec<u32> = group.iter().flat_map(|&t| raw.triangles[t]).collect();
        // The group's share of the target, rounded, at least one triangle.
        let share = ((group.len() * target) as f64 / total as f64)
            .round()
            .max(1.0) as usize;
        let kept = meshopt::simplify_with_attributes_and_locks(
            &indices,
            &adapter,
            bytemuck::cast_slice(&attributes),
            &[NORMAL_WEIGHT; 3],
            12,
            &locks,
            share * 3,
            1.0,
            options,
            None,
        );
        triangles.extend(kept.chunks_exact(3).map(|t| [t[0], t[1], t[2]]));
        triangle_materials.resize(triangles.len(), material);
    }
    let corner_normals = raw
        .corner_normals
        .as_ref()
        .map(|normals| choose_corner_normals(raw, normals, &triangles));
    // A level's triangles are new: the file's smoothing groups (per triangle) are not carried
    // over. Its vertices are the mesh's own, so they keep their colours.
    compact(RawMesh {
        positions: raw.positions.clone(),
        triangles,
        corner_normals,
        triangle_materials,
        materials: raw.materials.clone(),
        vertex_colors: raw.vertex_colors.clone(),
        ..RawMesh::default()
    })
}

/// A unit normal per position for the simplifier's attribute error: the file's corner normals
/// averaged where it has them, else the area-weighted face normals. (The level's own normals
/// are chosen afterwards; these only steer which collapses look worst.)
fn vertex_normals(raw: &RawMesh) -> Vec<[f32; 3]> {
    let mut sums = vec![DVec3::ZERO; raw.positions.len()];
    let p = |i: u32| DVec3::from(raw.positions[i as usize].map(f64::from));
    for (t, tri) in raw.triangles.iter().enumerate() {
        let face = (p(tri[1]) - p(tri[0])).cross(p(tri[2]) - p(tri[0]));
        for (k, &v) in tri.iter().enumerate() {
            let file = raw
                .corner_normals
                .as_ref()
                .map(|n| DVec3::from(n[3 * t + k].map(f64::from)))
                .filter(|n| n.is_finite());
            sums[v as usize] += file.unwrap_or(face);
        }
    }
    sums.iter()
        .map(|s| s.normalize_or_zero().as_vec3().to_array())
        .collect()
}

/// For each corner of the simplified `triangles`, the file normal of one of its vertex's
/// original corners: the one most aligned with the new triangle's face normal.
fn choose_corner_normals(
    raw: &RawMesh,
    normals: &[[f32; 3]],
    triangles: &[[u32; 3]],
) -> Vec<[f32; 3]> {
    // The original corners of each position, as a compressed list.
    let mut start = vec![0usize; raw.positions.len() + 1];
    for &v in raw.triangles.iter().flatten() {
        start[v as usize + 1] += 1;
    }
    for i in 0..raw.positions.len() {
        start[i + 1] += start[i];
    }
    let mut fill = start.clone();
    let mut corners_of = vec![0usize; 3 * raw.triangles.len()];
    for (c, &v) in raw.triangles.iter().flatten().enumerate() {
        corners_of[fill[v as usize]] = c;
        fill[v as usize] += 1;
    }
    let p = |i: u32| DVec3::from(raw.positions[i as usize].map(f64::from));
    let mut out = Vec::with_capacity(3 * triangles.len());
    for tri in triangles {
        let face = (p(tri[1]) - p(tri[0])).cross(p(tri[2]) - p(tri[0]));
        for &v in tri {
            let candidates = &corners_of[start[v as usize]..start[v as usize + 1]];
            let best = candidates
                .iter()
                .map(|&c| normals[c])
                .max_by(|a, b| {
                    let dot = |n: &[f32; 3]| {
                        let d = DVec3::from(n.map(f64::from)).dot(face);
                        if d.is_nan() { f64::NEG_INFINITY } else { d }
                    };
                    dot(a).total_cmp(&dot(b))
                })
                .unwrap_or([f32::NAN; 3]);
            out.push(best);
        }
    }
    out
}

/// Drops the positions no triangle uses, keeping the order of the rest.
fn compact(mut raw: RawMesh) -> RawMesh {
    let mut remap = vec![u32::MAX; raw.positions.len()];
    let mut positions = Vec::new();
    let mut colors = Vec::new();
    for v in raw.triangles.iter_mut().flatten() {
        let slot = &mut remap[*v as usize];
        if *slot == u32::MAX {
            *slot = positions.len() as u32;
            positions.push(raw.positions[*v as usize]);
            if let Some(c) = &raw.vertex_colors {
                colors.push(c[*v as usize]);
            }
        }
        *v = *slot;
    }
    raw.positions = positions;
    raw.vertex_colors = raw.vertex_colors.is_some().then_some(colors);
    raw
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Material;

    /// An n x n grid of quads on a bumpy height field: a mesh with room to simplify.
    fn bumpy_grid(n: usize) -> RawMesh {
        let mut positions = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let (x, z) = (i as f32 / n as f32, j as f32 / n as f32);
                positions.push([x, 0.1 * (6.0 * x).sin() * (5.0 * z).cos(), z]);
            }
        }
        let at = |i: usize, j: usize| (j * (n + 1) + i) as u32;
        let mut triangles = Vec::new();
        for j in 0..n {
            for i in 0..n {
                triangles.push([at(i, j), at(i, j + 1), at(i + 1, j + 1)]);
                triangles.push([at(i, j), at(i + 1, j + 1), at(i + 1, j)]);
            }
        }
        RawMesh {
            triangle_materials: vec![0; triangles.len()],
            positions,
            triangles,
            corner_normals: None,
            position_normals: None,
            materials: vec![Material::default()],
            ..RawMesh::default()
        }
    }

    #[test]
    fn simplifies_towards_the_target_with_the_mesh_own_vertices() {
        let raw = bumpy_grid(32);
        let level = simplify(&raw, raw.triangles.len() / 16);
        let n = level.triangles.len();
        assert!(n < raw.triangles.len() / 8 && n > 0, "{n}");
        // Every kept vertex is one of the original positions, bit for bit.
        for p in &level.positions {
            assert!(raw.positions.contains(p), "{p:?}");
        }
        // No position is left unused.
        let mut used = vec![false; level.positions.len()];
        level
            .triangles
            .iter()
            .flatten()
            .for_each(|&v| used[v as usize] = true);
        assert!(used.iter().all(|u| *u));
        assert_eq!(level.triangle_materials.len(), n);
    }

    #[test]
    fn each_material_keeps_its_own_triangles() {
        // The grid's left half in material 0, its right half in material 1.
        let mut raw = bumpy_grid(32);
        raw.materials.push(Material::default());
        for (t, tri) in raw.triangles.iter().enumerate() {
            let left = tri.iter().all(|&v| raw.positions[v as usize][0] <= 0.5);
            raw.triangle_materials[t] = u32::from(!left);
        }
        let level = simplify(&raw, raw.triangles.len() / 8);
        assert!(level.triangles.len() < raw.triangles.len() / 4);
        // No crack between them: the edges on the border x = 0.5 are the same on both sides.
        let border = |material: u32| {
            let mut edges = Vec::new();
            for (tri, &m) in level.triangles.iter().zip(&level.triangle_materials) {
                for k in 0..3 {
                    let (a, b) = (
                        level.positions[tri[k] as usize],
                        level.positions[tri[(k + 1) % 3] as usize],
                    );
                    if m == material && a[0] == 0.5 && b[0] == 0.5 {
                        edges.push(if a[2] < b[2] {
                            (a[2], b[2])
                        } else {
                            (b[2], a[2])
                        });
                    }
                }
            }
            edges.sort_by(|x, y| x.partial_cmp(y).unwrap());
            edges
        };
        // Every one of the 32 segments of the original border is an edge on both sides (the
        // border's vertices are locked; collapses inside may add slivers along it).
        let segments: Vec<(f32, f32)> = (0..32)
            .map(|i| (i as f32 / 32.0, (i + 1) as f32 / 32.0))
            .collect();
        for side in [border(0), border(1)] {
            for s in &segments {
                assert!(side.contains(s), "{s:?} missing from {side:?}");
            }
        }
        assert!(level.triangle_materials.contains(&0) && level.triangle_materials.contains(&1));
    }

    #[test]
    fn the_full_level_is_the_mesh() {
        let raw = bumpy_grid(4);
        assert_eq!(simplify(&raw, raw.triangles.len()), raw);
    }

    #[test]
    fn file_normals_follow_the_corner_that_faces_the_same_way() {
        // A flat grid whose file normals are +y, except a decoy -y at the first corner of
        // every second triangle (a vertex that has one also has a +y corner in the triangle
        // before): the chosen normals are the ones facing like the triangles.
        let mut raw = bumpy_grid(16);
        for p in &mut raw.positions {
            p[1] = 0.0;
        }
        let normals: Vec<[f32; 3]> = (0..3 * raw.triangles.len())
            .map(|c| {
                if c % 6 == 3 {
                    [0.0, -1.0, 0.0]
                } else {
                    [0.0, 1.0, 0.0]
                }
            })
            .collect();
        raw.corner_normals = Some(normals);
        let level = simplify(&raw, 32);
        let chosen = level.corner_normals.unwrap();
        assert_eq!(chosen.len(), 3 * level.triangles.len());
        // Counter-clockwise seen from +y: the faces point up, and so does every chosen normal.
        assert!(chosen.iter().all(|n| *n == [0.0, 1.0, 0.0]), "{chosen:?}");
    }
}
