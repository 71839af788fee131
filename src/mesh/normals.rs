//! STUB (being written): normal generation and the final indexed mesh.
use super::{Mesh, MeshError, NormalOptions};
use crate::scene::Material;

/// Triangles as loaded or generated, before normals are chosen and vertices are indexed.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RawMesh {
    /// Object-space positions.
    pub positions: Vec<[f32; 3]>,
    /// Counter-clockwise triangles, indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
    /// The file's (or shape's exact) normal at each corner, 3 per triangle, in triangle order;
    /// a corner the file gives no normal for holds `[f32::NAN; 3]`. None: no normals at all.
    pub corner_normals: Option<Vec<[f32; 3]>>,
    /// Per triangle, an index into `materials`.
    pub triangle_materials: Vec<u32>,
    /// At least one.
    pub materials: Vec<Material>,
}

pub fn finish_mesh(_raw: RawMesh, _normals: Option<NormalOptions>) -> Result<Mesh, MeshError> {
    todo!()
}
