//! A tessellated `plane` shape: the same 2 x 2 square in the xz plane, facing +y, cut into
//! n x n cells of two triangles each, for measuring how the error of a plane falls with its
//! tessellation (the built-in shape is one cell).

use crate::mesh::RawMesh;
use crate::scene::Material;

/// n x n cells (n >= 1), each split along the same diagonal as the built-in plane, counter-
/// clockwise seen from +y, with the exact normal +y at every corner.
pub fn plane_grid(n: u32, materials: Vec<Material>) -> RawMesh {
    let n = n.max(1) as usize;
    let side = n + 1;
    let coord = |i: usize| (2.0 * i as f64 / n as f64 - 1.0) as f32;
    let positions = (0..side)
        .flat_map(|iz| (0..side).map(move |ix| [coord(ix), 0.0, coord(iz)]))
        .collect();
    let at = |ix: usize, iz: usize| (iz * side + ix) as u32;
    let mut triangles = Vec::with_capacity(2 * n * n);
    for iz in 0..n {
        for ix in 0..n {
            // The built-in plane's corners, in its order: (-1,-1), (-1,+1), (+1,+1), (+1,-1)
            // in (x, z), triangles [0, 1, 2] and [0, 2, 3].
            let q = [
                at(ix, iz),
                at(ix, iz + 1),
                at(ix + 1, iz + 1),
                at(ix + 1, iz),
            ];
            triangles.push([q[0], q[1], q[2]]);
            triangles.push([q[0], q[2], q[3]]);
        }
    }
    let corner_normals = vec![[0.0, 1.0, 0.0]; 3 * triangles.len()];
    RawMesh {
        triangle_materials: vec![0; triangles.len()],
        positions,
        triangles,
        corner_normals: Some(corner_normals),
        materials,
        ..RawMesh::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_of_one_is_the_built_in_plane() {
        let g = plane_grid(1, vec![Material::default()]);
        let built_in = crate::mesh::load_raw(
            &crate::scene::Geometry::Plane,
            &crate::scene::MaterialOverride::default(),
        )
        .unwrap();
        let corners = |m: &RawMesh| -> Vec<[[f32; 3]; 3]> {
            m.triangles
                .iter()
                .map(|t| t.map(|i| m.positions[i as usize]))
                .collect()
        };
        assert_eq!(corners(&g), corners(&built_in));
    }

    #[test]
    fn grid_counts() {
        let g = plane_grid(4, vec![Material::default()]);
        assert_eq!(g.positions.len(), 25);
        assert_eq!(g.triangles.len(), 32);
    }
}
