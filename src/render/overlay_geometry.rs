//! What the overlays draw, worked out on the CPU from a prepared mesh (object space, once per
//! scene: nothing here depends on the camera): the edges, the vertices of each material
//! group, the faces' centres, the provoking marks, and how long a normal segment is.

use std::collections::HashMap;

use glam::Vec3;

use super::overlay::style;
use super::prepare::PreparedObject;
use crate::mesh::{MaterialGroup, Mesh};

/// One edge to draw, with the normals of the faces beside it (object space, each
/// cross(b - a, c - a) of its triangle in the mesh's order: the side it is drawn from; `f2`
/// zero where only one face has the edge). With back faces culled, the shader draws an edge
/// only when a face beside it faces the eye.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Edge {
    pub a: [f32; 3],
    pub b: [f32; 3],
    pub f1: [f32; 3],
    pub f2: [f32; 3],
}

impl Edge {
    /// As the line list holds it: two vertices, each its end and the two face normals
    /// (`EDGE_VERTEX_FLOATS` floats each).
    pub(super) fn vertices(&self) -> [[f32; EDGE_VERTEX_FLOATS]; 2] {
        let vertex = |end: [f32; 3]| bytemuck::cast([end, self.f1, self.f2]);
        [vertex(self.a), vertex(self.b)]
    }
}

/// Floats per vertex of the wireframe's line list.
pub(super) const EDGE_VERTEX_FLOATS: usize = 9;

/// Every edge of the mesh once: two vertices at the same position count as one, so an edge
/// between faces that do not share vertices (face normals, creases) is still drawn once.
/// Degenerate triangles (two corners at one position) add no edge.
pub(super) fn edges(mesh: &Mesh) -> Vec<Edge> {
    // The first vertex at each position stands for all of them.
    let mut first_at: HashMap<[u32; 3], u32> = HashMap::new();
    let canonical: Vec<u32> = mesh
        .positions
        .iter()
        .enumerate()
        .map(|(i, p)| *first_at.entry(p.map(f32::to_bits)).or_insert(i as u32))
        .collect();
    let at = |i: u32| Vec3::from_array(mesh.positions[i as usize]);
    // Per edge (lower index first), in order of first use: the first two faces beside it.
    let mut slots: HashMap<(u32, u32), usize> = HashMap::new();
    let mut edges: Vec<((u32, u32), Vec<Vec3>)> = Vec::new();
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|v| canonical[v as usize]);
        if a == b || b == c || c == a {
            continue;
        }
        let face = (at(t[1]) - at(t[0])).cross(at(t[2]) - at(t[0]));
        for (p, q) in [(a, b), (b, c), (c, a)] {
            let key = (p.min(q), p.max(q));
            let slot = *slots.entry(key).or_insert_with(|| {
                edges.push((key, Vec::new()));
                edges.len() - 1
            });
            let beside = &mut edges[slot].1;
            if beside.len() < 2 {
                beside.push(face);
            }
        }
    }
    edges
        .into_iter()
        .map(|((a, b), beside)| Edge {
            a: at(a).to_array(),
            b: at(b).to_array(),
            f1: beside[0].to_array(),
            f2: beside.get(1).map_or([0.0; 3], |f| f.to_array()),
        })
        .collect()
}

/// The vertices a material group's triangles use, each once, in index order.
pub(super) fn group_vertices(mesh: &Mesh, group: &MaterialGroup) -> Vec<u32> {
    let range = group.first_index as usize..(group.first_index + group.index_count) as usize;
    let mut vertices = mesh.indices[range].to_vec();
    vertices.sort_unstable();
    vertices.dedup();
    vertices
}

/// Per triangle, its centre and its normal (the last corner's: with face normals every
/// corner carries the face's, and in the provoking layout the last one does).
pub(super) fn face_centres(mesh: &Mesh, normals: &[[f32; 3]]) -> (Vec<[f32; 3]>, Vec<[f32; 3]>) {
    mesh.indices
        .chunks_exact(3)
        .map(|t| {
            let p = |i: u32| Vec3::from_array(mesh.positions[i as usize]);
            let centre = (p(t[0]) + p(t[1]) + p(t[2])) / 3.0;
            (centre.to_array(), normals[t[2] as usize])
        })
        .unzip()
}

/// Per triangle, its corners in the mesh's order (the last is the one flat shading takes):
/// the provoking mark's shader puts the mark `PROVOKING_TOWARDS_CENTRE` of the way from the
/// last corner to the centre, and tells the triangle's facing from the three.
pub(super) fn triangle_corners(mesh: &Mesh) -> Vec<[[f32; 3]; 3]> {
    mesh.indices
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]].map(|i| mesh.positions[i as usize]))
        .collect()
}

/// Per vertex, how far its faces may turn from its normal: sin of the largest angle between
/// its normal and the normal of a triangle that uses it (`NEVER_CULLED` where that angle is
/// 90 degrees or more, or the vertex has no triangle). Seen along a direction d (unit,
/// towards the eye), a vertex with N.d < -sin(angle) has every one of its triangles facing
/// away: with back faces culled it belongs to no triangle drawn, and its dot is dropped.
/// The bound holds in eye space where the model is a similarity (angles kept); the caller
/// culls only then.
pub(super) fn vertex_cones(mesh: &Mesh, normals: &[[f32; 3]]) -> Vec<f32> {
    let mut min_cos = vec![f64::INFINITY; mesh.positions.len()];
    for t in mesh.indices.chunks_exact(3) {
        let p = |i: u32| Vec3::from_array(mesh.positions[i as usize]).as_dvec3();
        let Some(face) = (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0])).try_normalize() else {
            continue;
        };
        for &v in t {
            let n = Vec3::from_array(normals[v as usize]).as_dvec3();
            let c = &mut min_cos[v as usize];
            *c = c.min(n.dot(face));
        }
    }
    min_cos
        .into_iter()
        .map(|c| {
            if c.is_finite() && c > 0.0 {
                // A margin for the shader's float32 normal and direction.
                ((1.0 - c * c).max(0.0).sqrt() + 1e-3) as f32
            } else {
                NEVER_CULLED
            }
        })
        .collect()
}

/// A cone no direction falls outside: the vertex is always drawn.
pub(super) const NEVER_CULLED: f32 = 2.0;

/// Whether a model matrix keeps angles (a rotation, a uniform scale, a mirror, a
/// translation): then `vertex_cones` bounds hold after it.
pub(super) fn keeps_angles(model: &glam::DMat4) -> bool {
    let m = glam::DMat3::from_mat4(*model);
    let (x, y, z) = (m.x_axis, m.y_axis, m.z_axis);
    let scale = x.length_squared();
    let tol = 1e-9 * scale;
    (y.length_squared() - scale).abs() <= tol
        && (z.length_squared() - scale).abs() <= tol
        && x.dot(y).abs() <= tol
        && y.dot(z).abs() <= tol
        && z.dot(x).abs() <= tol
        && scale > 0.0
}

/// How long the object's normal segments are, in eye units (the view is rigid, so world
/// units too): `NORMAL_LENGTH` of the object's size (its largest half-extent times its
/// largest scale), or one median edge where that is shorter. `edges` as `edges` gives them.
pub(super) fn normal_length(object: &PreparedObject, edges: &[Edge]) -> f64 {
    let m = object.model;
    let scale = [m.x_axis, m.y_axis, m.z_axis]
        .iter()
        .map(|c| c.truncate().length())
        .fold(0.0f64, f64::max);
    let size = object.extent.length() * scale;
    let p = |v: [f32; 3]| Vec3::from_array(v).as_dvec3();
    let mut lengths: Vec<f64> = edges.iter().map(|e| p(e.a).distance(p(e.b))).collect();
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
            colors: None,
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
            assert_eq!(e.len(), 5, "{shared}: {e:?}");
            let mut as_points: Vec<[[u32; 3]; 2]> = e
                .iter()
                .map(|e| {
                    let mut pair = [e.a, e.b].map(|p| p.map(|c| c as u32));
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
            // The diagonal has a face on each side, both facing +z (counter-clockwise seen
            // from +z); the sides have one.
            let diagonal = e
                .iter()
                .find(|e| e.a[0] != e.b[0] && e.a[1] != e.b[1])
                .unwrap();
            assert!(diagonal.f1[2] > 0.0 && diagonal.f2[2] > 0.0, "{diagonal:?}");
            let sides = e.iter().filter(|e| e.f2 == [0.0; 3]).count();
            assert_eq!(sides, 4);
            assert!(e.iter().all(|e| e.f1[2] > 0.0));
        }
    }

    #[test]
    fn cones_bound_the_faces_about_each_vertex() {
        let mesh = square(true);
        // Normals tilted 30 degrees from the faces' +z at vertex 0, straight at the others.
        let tilt = 30f32.to_radians();
        let mut normals = vec![[0.0, 0.0, 1.0]; 4];
        normals[0] = [tilt.sin(), 0.0, tilt.cos()];
        let cones = vertex_cones(&mesh, &normals);
        assert!((cones[0] - 0.5).abs() < 2e-3, "{cones:?}");
        assert!(cones[1] < 2e-3, "{cones:?}");
        // A normal against its faces: never culled.
        normals[2] = [0.0, 0.0, -1.0];
        assert_eq!(vertex_cones(&mesh, &normals)[2], NEVER_CULLED);
        let turn =
            glam::DMat4::from_rotation_y(0.3) * glam::DMat4::from_scale(glam::DVec3::splat(-2.0));
        assert!(keeps_angles(&turn));
        assert!(!keeps_angles(&glam::DMat4::from_scale(glam::DVec3::new(
            1.0, 2.0, 1.0
        ))));
    }

    #[test]
    fn corners_keep_the_mesh_order_and_groups_their_vertices() {
        let mesh = square(true);
        let corners = triangle_corners(&mesh);
        assert_eq!(
            corners[0],
            [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]]
        );
        assert_eq!(corners[1][2], [0.0, 1.0, 0.0]);
        assert_eq!(group_vertices(&mesh, &mesh.groups[0]), vec![0, 1, 2, 3]);
        let (centres, normals) = face_centres(&mesh, &[[0.0, 0.0, 1.0]; 4]);
        assert_eq!(centres.len(), 2);
        assert!((centres[1][0] - 1.0 / 3.0).abs() < 1e-6);
        assert_eq!(normals[1], [0.0, 0.0, 1.0]);
    }
}
