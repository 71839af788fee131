//! What the overlays draw, worked out on the CPU from a prepared mesh (object space, once per
//! scene: nothing here depends on the camera): the edges, the vertices of each material
//! group, the faces' centres, the provoking marks, and how long a normal segment is.

use std::collections::HashMap;

use glam::{DVec3, Vec3};

use super::overlay::style;
use super::prepare::PreparedObject;
use crate::mesh::{MaterialGroup, Mesh};

/// Every edge of the mesh once, as pairs of vertex indices (flattened, a line list): two
/// vertices at the same position count as one, so an edge between faces that do not share
/// vertices (face normals, creases) is still drawn once.
pub(super) fn edges(mesh: &Mesh) -> Vec<u32> {
    // The first vertex at each position stands for all of them.
    let mut first_at: HashMap<[u32; 3], u32> = HashMap::new();
    let canonical: Vec<u32> = mesh
        .positions
        .iter()
        .enumerate()
        .map(|(i, p)| *first_at.entry(p.map(f32::to_bits)).or_insert(i as u32))
        .collect();
    let mut pairs: Vec<(u32, u32)> = mesh
        .indices
        .chunks_exact(3)
        .flat_map(|t| {
            let [a, b, c] = [t[0], t[1], t[2]].map(|v| canonical[v as usize]);
            [(a, b), (b, c), (c, a)]
        })
        .filter(|(a, b)| a != b)
        .map(|(a, b)| (a.min(b), a.max(b)))
        .collect();
    pairs.sort_unstable();
    pairs.dedup();
    pairs.into_iter().flat_map(|(a, b)| [a, b]).collect()
}

/// The vertices a material group's triangles use, each once, in index order.
pub(super) fn group_vertices(mesh: &Mesh, group: &MaterialGroup) -> Vec<u32> {
    let range = group.first_index as usize..(group.first_index + group.index_count) as usize;
    let mut vertices = mesh.indices[range].to_vec();
    vertices.sort_unstable();
    vertices.dedup();
    vertices
}

/// Per triangle, its centre and its normal (the first corner's: with face normals every
/// corner carries the face's).
pub(super) fn face_centres(mesh: &Mesh, normals: &[[f32; 3]]) -> (Vec<[f32; 3]>, Vec<[f32; 3]>) {
    mesh.indices
        .chunks_exact(3)
        .map(|t| {
            let p = |i: u32| Vec3::from_array(mesh.positions[i as usize]);
            let centre = (p(t[0]) + p(t[1]) + p(t[2])) / 3.0;
            (centre.to_array(), normals[t[0] as usize])
        })
        .unzip()
}

/// Per triangle, where its provoking mark goes: `PROVOKING_TOWARDS_CENTRE` of the way from
/// its last vertex (the one flat shading takes, OpenGL's convention) to its centre.
pub(super) fn provoking_marks(mesh: &Mesh) -> Vec<[f32; 3]> {
    mesh.indices
        .chunks_exact(3)
        .map(|t| {
            let p = |i: u32| Vec3::from_array(mesh.positions[i as usize]);
            let last = p(t[2]);
            let centre = (p(t[0]) + p(t[1]) + last) / 3.0;
            last.lerp(centre, style::PROVOKING_TOWARDS_CENTRE)
                .to_array()
        })
        .collect()
}

/// How long the object's normal segments are, in eye units (the view is rigid, so world
/// units too): `NORMAL_LENGTH` of the object's size (its largest half-extent times its
/// largest scale), or one median edge where that is shorter. `edges` as `edges` gives them.
pub(super) fn normal_length(object: &PreparedObject, edges: &[u32]) -> f64 {
    let m = object.model;
    let scale = [m.x_axis, m.y_axis, m.z_axis]
        .iter()
        .map(|c| c.truncate().length())
        .fold(0.0f64, f64::max);
    let size = object.extent.length() * scale;
    let positions = &object.mesh.positions;
    let p = |i: u32| Vec3::from_array(positions[i as usize]).as_dvec3();
    let mut lengths: Vec<f64> = edges
        .chunks_exact(2)
        .map(|e| DVec3::distance(p(e[0]), p(e[1])))
        .collect();
    let by_size = style::NORMAL_LENGTH * size;
    if lengths.is_empty() {
        return by_size;
    }
    let middle = lengths.len() / 2;
    let (_, median, _) = lengths.select_nth_unstable_by(middle, f64::total_cmp);
    by_size.min(*median * scale)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Material;

    fn square(shared: bool) -> Mesh {
        // Two triangles of the unit square, sharing the diagonal's vertices or not.
        let (positions, indices) = if shared {
            (
                vec![
                    [0.0, 0.0, 0.0],
                    [1.0, 0.0, 0.0],
                    [1.0, 1.0, 0.0],
                    [0.0, 1.0, 0.0],
                ],
                vec![0, 1, 2, 0, 2, 3],
            )
        } else {
            (
                vec![
                    [0.0, 0.0, 0.0],
                    [1.0, 0.0, 0.0],
                    [1.0, 1.0, 0.0],
                    [0.0, 0.0, 0.0],
                    [1.0, 1.0, 0.0],
                    [0.0, 1.0, 0.0],
                ],
                vec![0, 1, 2, 3, 4, 5],
            )
        };
        Mesh {
            positions,
            normals: None,
            indices,
            groups: vec![MaterialGroup {
                first_index: 0,
                index_count: 6,
                material: Material::default(),
            }],
        }
    }

    #[test]
    fn a_square_has_five_edges_however_its_vertices_are_shared() {
        for shared in [true, false] {
            let mesh = square(shared);
            let e = edges(&mesh);
            assert_eq!(e.len(), 10, "{shared}: {e:?}");
            let mut as_points: Vec<[[u32; 3]; 2]> = e
                .chunks_exact(2)
                .map(|p| {
                    let q = |i: u32| mesh.positions[i as usize].map(|c| c as u32);
                    let mut pair = [q(p[0]), q(p[1])];
                    pair.sort();
                    pair
                })
                .collect();
            as_points.sort();
            let z = |x, y| [x, y, 0];
            assert_eq!(
                as_points,
                vec![
                    [z(0, 0), z(0, 1)],
                    [z(0, 0), z(1, 0)],
                    [z(0, 0), z(1, 1)],
                    [z(0, 1), z(1, 1)],
                    [z(1, 0), z(1, 1)],
                ]
            );
        }
    }

    #[test]
    fn marks_lie_inside_each_triangle_next_to_its_last_vertex() {
        let mesh = square(true);
        let marks = provoking_marks(&mesh);
        // Triangle (0, 1, 2): last vertex (1, 1), centre (2/3, 1/3); 0.3 of the way.
        let expect = [1.0 - 0.3 / 3.0, 1.0 - 0.3 * 2.0 / 3.0, 0.0];
        for (got, want) in marks[0].iter().zip(expect) {
            assert!((got - want).abs() < 1e-6, "{marks:?}");
        }
        assert_eq!(group_vertices(&mesh, &mesh.groups[0]), vec![0, 1, 2, 3]);
        let (centres, normals) = face_centres(&mesh, &[[0.0, 0.0, 1.0]; 4]);
        assert_eq!(centres.len(), 2);
        assert!((centres[1][0] - 1.0 / 3.0).abs() < 1e-6);
        assert_eq!(normals[1], [0.0, 0.0, 1.0]);
    }
}
