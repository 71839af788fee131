//! Meshes: triangles ready for upload, from an OBJ (+MTL) or a generated shape, with the normals
//! the scene asked for (or none at all when no lit term needs them).

pub mod cache_order;
mod finish;
mod index;
mod normals;
mod obj;
mod shapes;
#[cfg(test)]
mod test_support;
mod weld;

use std::path::PathBuf;

use crate::scene::{Geometry, Material, MaterialOverride, NormalSource};

pub use finish::finish_mesh;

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
    /// Per triangle, the OBJ smoothing group its face was in (`s 3`: 3; `s off` and `s 0`:
    /// 0; faces before the first `s`: 0). None when the file has no `s` statement. Read, not
    /// yet used.
    pub smoothing_groups: Option<Vec<u32>>,
    /// Per position, the OBJ vertex colour (`v x y z r g b`); `[f32::NAN; 3]` for a vertex
    /// written without one. None when the file has no vertex with a colour. Read, not yet
    /// used.
    pub vertex_colors: Option<Vec<[f32; 3]>>,
}

/// A run of the index buffer drawn with one material.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialGroup {
    pub first_index: u32,
    pub index_count: u32,
    pub material: Material,
}

/// An indexed triangle list in object space. Front faces are counter-clockwise. Triangles are
/// grouped by material (one draw per group); within the mesh, the last index of each triangle
/// is the vertex whose colour `flat` shading shows.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    pub positions: Vec<[f32; 3]>,
    /// Unit-length, finite normals, one per position; None when they were not asked for.
    pub normals: Option<Vec<[f32; 3]>>,
    pub indices: Vec<u32>,
    pub groups: Vec<MaterialGroup>,
}

impl Mesh {
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
}

/// What normals the mesh must carry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalOptions {
    pub source: NormalSource,
    /// Degrees in [0, 180]: with generated normals, two faces at a welded position share a
    /// normal only if their normals differ by at most this angle.
    pub crease_angle_deg: f64,
}

/// Bad or unreadable mesh input. Always names the file, and the line where one is known.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    #[error("{}{}: {message}", file.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
    Invalid {
        file: PathBuf,
        line: Option<usize>,
        message: String,
    },
    #[error("{}: cannot read: {message}", file.display())]
    Io { file: PathBuf, message: String },
    #[error("{what}: {message}")]
    Shape { what: String, message: String },
}

/// Loads or generates an object's geometry, with its `material` override applied to every
/// material, before any normal is computed: the caller decides from the materials whether
/// normals are needed at all.
pub fn load_raw(geometry: &Geometry, material: &MaterialOverride) -> Result<RawMesh, MeshError> {
    let mut raw = match geometry {
        Geometry::Mesh(path) => obj::load_obj(path)?,
        Geometry::Sphere { stacks, slices } => shapes::sphere(*stacks, *slices)?,
        Geometry::Cube => shapes::cube(),
        Geometry::Plane => shapes::plane(),
    };
    for m in &mut raw.materials {
        *m = material.apply(*m);
    }
    Ok(raw)
}

/// `load_raw` then `finish_mesh`. `normals` None: positions only (an ambient-only scene never
/// needs normals, and they are neither computed nor uploaded).
pub fn build_mesh(
    geometry: &Geometry,
    material: &MaterialOverride,
    normals: Option<NormalOptions>,
) -> Result<Mesh, MeshError> {
    finish_mesh(load_raw(geometry, material)?, normals)
}
