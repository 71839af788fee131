//! What the overlays draw, worked out on the CPU from a prepared mesh (object space, once per
//! scene: nothing here depends on the camera): the edges, the vertices of each material
//! group, the faces' centres, the provoking marks, and how long a normal segment is.

use std::collections::HashMap;

use glam::Vec3;

use super::overlay::style;
use super::prepare::PreparedObject;
use crate::mesh::{MaterialGroup, Mesh};

/// One edge to draw, with what decides whether it is seen: the third corner of each face
/// beside it (`c1`, and `c2` where a second face shares it) and how the face winds about it
/// (`+1`: the face's vertex order runs a -> b, `-1`: b -> a; a second face's `0`: none).
/// With back faces culled, the shader draws an edge only when a face beside it faces the
/// eye, by the rasteriser's own test (the winding in the image).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct EdgeInstance {
    pub a: [f32; 3],
    pub b: [f32; 3],
    pub c1: [f32; 4],
    pub c2: [f32; 4],
}

impl EdgeInstance {
    /// As the vertex buffer holds it: a, b, c1, c2 (`EDGE_FLOATS` floats).
    pub(super) fn floats(&self) -> [f32; EDGE_FLOATS] {
        let mut out = [0.0; EDGE_FLOATS];
        out[0..3].copy_from_slice(&self.a);
        out[3..6].copy_from_slice(&self.b);
        out[6..10].copy_from_slice(&self.c1);
        out[10..14].copy_from_slice(&self.c2);
        out
    }
}

/// Floats per edge in the wireframe's instance buffer.
pub(super) const EDGE_FLOATS: usize = 14;

/// Every edge of the mesh once: two vertices at the same position count as one, so an edge
/// between faces that do not share vertices (face normals, creases) is still drawn once.
pub(super) fn edges(mesh: &Mesh) -> Vec<EdgeInstance> {
    // The first vertex at each position stands for all of them.
    let mut first_at: HashMap<[u32; 3], u32> = HashMap::new();
    let canonical: Vec<u32> = mesh
        .positions
        .iter()
        .enumerate()
        .map(|(i, p)| *first_at.entry(p.map(f32::to_bits)).or_insert(i as u32))
        .collect();
    // Per edge (lower index first), in order of first use: the first two faces beside it,
    // as (third corner, winding).
    let mut faces: HashMap<(u32, u32), usize> = HashMap::new();
    let mut edges: Vec<((u32, u32), Vec<(u32, f32)>)> = Vec::new();
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|v| canonical[v as usize]);
        if a == b || b == c || c == a {
            continue;
        }
        for (p, q, r) in [(a, b, c), (b, c, a), (c, a, b)] {
            let (key, winding) = if p < q { ((p, q), 1.0) } else { ((q, p), -1.0) };
            let slot = *faces.entry(key).or_insert_with(|| {
                edges.push((key, Vec::new()));
                edges.len() - 1
            });
            let beside = &mut edges[slot].1;
            if beside.len() < 2 {
                beside.push((r, winding));
            }
        }
    }
    let at = |i: u32| mesh.positions[i as usize];
    let corner = |(r, winding): (u32, f32)| {
        let [x, y, z] = at(r);
        [x, y, z, winding]
    };
    edges
        .into_iter()
        .map(|((a, b), beside)| EdgeInstance {
            a: at(a),
            b: at(b),
            c1: corner(beside[0]),
            c2: beside.get(1).map_or([0.0; 4], |&f| corner(f)),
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
pub(super) fn normal_length(object: &PreparedObject, edges: &[EdgeInstance]) -> f64 {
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
            // The diagonal has a face on each side, winding opposite ways about it; the
            // sides have one.
            let diagonal = e
                .iter()
                .find(|e| e.a[0] != e.b[0] && e.a[1] != e.b[1])
                .unwrap();
            assert_eq!(diagonal.c1[3] * diagonal.c2[3], -1.0, "{diagonal:?}");
            assert_ne!(diagonal.c1[..3], diagonal.c2[..3]);
            let sides = e.iter().filter(|e| e.c2[3] == 0.0).count();
            assert_eq!(sides, 4);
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
        let turn = glam::DMat4::from_rotation_y(0.3) * glam::DMat4::from_scale(glam::DVec3::splat(-2.0));
        assert!(keeps_angles(&turn));
        assert!(!keeps_angles(&glam::DMat4::from_scale(glam::DVec3::new(1.0, 2.0, 1.0))));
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
