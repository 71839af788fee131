//! The vertices of a flat-shaded mesh: flat shading reads one vertex per triangle, its last
//! (OpenGL's provoking vertex), so only that corner needs the triangle's normal. Where every
//! triangle's three corners carry one normal (face normals; file or generated normals that are
//! faceted), the two other corners take any vertex at their position, and a closed mesh needs
//! about one vertex per triangle instead of three.
//!
//! The triangles keep their order and their corners' order, and every corner's vertex has the
//! corner's position (bit for bit, with -0.0 = 0.0 as in `index`) and colour: the last corner's
//! vertex also has its normal, so the image is the one the per-corner layout gives, byte for
//! byte (tests/flat_layout.rs). The same guarantee as meshoptimizer's
//! `generateProvokingIndexBuffer`, without its reordering: that rotates triangles to make each
//! provoking vertex its own, which would move the flat colour to another corner.

use super::weld::{bits, first_use_numbers};
use super::{Mesh, RawMesh};

/// No vertex yet.
const NONE: u32 = u32::MAX;

/// Whether each triangle's three corner normals are one (bit for bit): then the last corner's
/// normal is the triangle's, and the other corners' need not be kept.
pub(super) fn is_faceted(corners: &[[f32; 3]]) -> bool {
    corners.chunks_exact(3).all(|c| {
        let last = bits(c[2]);
        bits(c[0]) == last && bits(c[1]) == last
    })
}

/// The mesh of `raw` with `order`'s triangles and the faceted normals `normal_of(corner)`
/// (corner: 3 * raw triangle + k),
/// laid out for flat shading: a vertex per distinct (position, normal, colour) at the last
/// corners, where consecutive uses share one; each other corner takes the first vertex made at
/// its position (and colour), or a new one with its triangle's normal.
pub(super) fn index_provoking(
    raw: &RawMesh,
    order: &[u32],
    normal_of: impl Fn(usize) -> [f32; 3],
) -> Mesh {
    let colors = raw.vertex_colors.as_deref();
    let (place, places) = places(raw);
    let mut out = Mesh {
        positions: Vec::with_capacity(order.len()),
        normals: None,
        colors: colors.map(|_| Vec::with_capacity(order.len())),
        indices: vec![0u32; 3 * order.len()],
        groups: Vec::new(),
    };
    let mut normals = Vec::with_capacity(order.len());
    // A new vertex with raw vertex `v`'s position and colour and normal `n`.
    let mut push = |v: u32, n: [f32; 3]| {
        out.positions.push(raw.positions[v as usize]);
        normals.push(n);
        if let (Some(dst), Some(c)) = (&mut out.colors, colors) {
            dst.push(c[v as usize]);
        }
        out.positions.len() as u32 - 1
    };
    // Per place: the first vertex made there, and the normal and vertex of its last
    // provoking use (neighbouring triangles of one plane share it).
    let mut first = vec![NONE; places];
    let mut last: Vec<([u32; 3], u32)> = vec![([0; 3], NONE); places];
    for (i, &t) in order.iter().enumerate() {
        let t = t as usize;
        let v = raw.triangles[t][2];
        let n = normal_of(3 * t + 2);
        let at = place[v as usize] as usize;
        let id = match last[at] {
            (key, id) if id != NONE && key == bits(n) => id,
            _ => {
                let id = push(v, n);
                last[at] = (bits(n), id);
                if first[at] == NONE {
                    first[at] = id;
                }
                id
            }
        };
        out.indices[3 * i + 2] = id;
    }
    drop(last);
    for (i, &t) in order.iter().enumerate() {
        let t = t as usize;
        for k in 0..2 {
            let v = raw.triangles[t][k];
            let at = place[v as usize] as usize;
            if first[at] == NONE {
                first[at] = push(v, normal_of(3 * t + k));
            }
            out.indices[3 * i + k] = first[at];
        }
    }
    Mesh {
        normals: Some(normals),
        ..out
    }
}

/// Per raw vertex, its place: the raw vertices of one position (and colour) share one, so
/// that a mesh whose faces do not share vertices (STL, OBJ exports with per-face vertices)
/// shares them here. And how many places there are.
fn places(raw: &RawMesh) -> (Vec<u32>, usize) {
    let colors = raw.vertex_colors.as_deref();
    let color = |v: usize| colors.map_or([0; 3], |c| bits(c[v]));
    let keys = raw.positions.iter().enumerate();
    first_use_numbers(keys.map(|(v, &p)| (bits(p), color(v))))
}

#[cfg(test)]
mod tests {
    use super::super::test_support::*;
    use super::*;
    use crate::appearance::NormalSource;
    use crate::mesh::{VertexLayout, finish_mesh, finish_mesh_laid_out, shapes};

    /// Every corner as the per-corner layout has it: position bits, and the last corner's
    /// normal, equal in the provoking layout.
    fn assert_same_flat_mesh(per_corner: &Mesh, provoking: &Mesh) {
        assert_eq!(per_corner.indices.len(), provoking.indices.len());
        assert_eq!(per_corner.groups, provoking.groups);
        assert_well_formed(provoking);
        for (c, (&a, &b)) in per_corner
            .indices
            .iter()
            .zip(&provoking.indices)
            .enumerate()
        {
            let (a, b) = (a as usize, b as usize);
            assert_eq!(
                bits(per_corner.positions[a]),
                bits(provoking.positions[b]),
                "corner {c}"
            );
            if let (Some(ca), Some(cb)) = (&per_corner.colors, &provoking.colors) {
                assert_eq!(bits(ca[a]), bits(cb[b]), "corner {c}'s colour");
            }
            if c % 3 == 2 {
                let n = |m: &Mesh, i: usize| bits(m.normals.as_ref().unwrap()[i]);
                assert_eq!(n(per_corner, a), n(provoking, b), "corner {c}'s normal");
            }
        }
    }

    #[test]
    fn a_face_normal_sphere_has_one_vertex_per_triangle_and_the_same_last_corners() {
        let sphere = shapes::sphere(40, 64).unwrap();
        let face = options(NormalSource::Face, 0.0);
        let per_corner = finish_mesh(sphere.clone(), face).unwrap();
        let (provoking, layout) =
            finish_mesh_laid_out(sphere.clone(), face, VertexLayout::Provoking).unwrap();
        assert_eq!(layout, VertexLayout::Provoking);
        assert_same_flat_mesh(&per_corner, &provoking);
        let t = provoking.triangle_count();
        // Per corner: 3 per triangle, but where a quad's two triangles round to one normal.
        assert!(per_corner.positions.len() as f64 > 2.9 * t as f64);
        let v = provoking.positions.len();
        assert!(v >= t && v as f64 <= 1.05 * t as f64, "{v} for {t}");
    }

    #[test]
    fn a_cube_shares_its_faces_vertices_and_coloured_corners_keep_their_colour() {
        let face = options(NormalSource::Face, 0.0);
        let cube = shapes::cube();
        let per_corner = finish_mesh(cube.clone(), face).unwrap();
        let (provoking, _) = finish_mesh_laid_out(cube, face, VertexLayout::Provoking).unwrap();
        assert_same_flat_mesh(&per_corner, &provoking);
        // Per corner: 4 per face; provoking: one per triangle, and one for a corner of the
        // cube that is no triangle's last.
        assert_eq!(per_corner.positions.len(), 24);
        assert_eq!(provoking.positions.len(), 13);

        let mut painted = shapes::sphere(6, 9).unwrap();
        let colors = (0..painted.positions.len())
            .map(|v| [v as f32 / 64.0, 0.5, 1.0 - v as f32 / 64.0])
            .collect();
        painted.vertex_colors = Some(colors);
        let per_corner = finish_mesh(painted.clone(), face).unwrap();
        let (provoking, _) = finish_mesh_laid_out(painted, face, VertexLayout::Provoking).unwrap();
        assert_same_flat_mesh(&per_corner, &provoking);
    }

    #[test]
    fn smooth_normals_keep_the_per_corner_layout() {
        let sphere = shapes::sphere(8, 12).unwrap();
        for opts in [vertex(180.0), options(NormalSource::File, 180.0)] {
            let per_corner = finish_mesh(sphere.clone(), opts).unwrap();
            let (mesh, layout) =
                finish_mesh_laid_out(sphere.clone(), opts, VertexLayout::Provoking).unwrap();
            assert_eq!(layout, VertexLayout::PerCorner);
            assert_eq!(mesh, per_corner);
        }
        // Without normals (ambient only) there is nothing to lay out.
        let (_, layout) = finish_mesh_laid_out(sphere, None, VertexLayout::Provoking).unwrap();
        assert_eq!(layout, VertexLayout::PerCorner);
    }

    #[test]
    fn faceted_means_three_equal_corner_normals() {
        let a = [0.0, 0.0, 1.0];
        let b = [0.0, 1.0, 0.0];
        assert!(is_faceted(&[a, a, a, b, b, b]));
        assert!(is_faceted(&[[0.0, -0.0, 1.0], a, a]));
        assert!(!is_faceted(&[a, a, b]));
        assert!(!is_faceted(&[b, a, a]));
    }
}
