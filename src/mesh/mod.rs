//! Meshes: triangles ready for upload, from an OBJ (+MTL) or a generated shape, with the normals
//! the scene asked for (or none at all when no lit term needs them).

pub mod cache_order;
mod normals;
mod obj;
mod obj_fast;
mod shapes;

use std::path::PathBuf;

use crate::scene::{Geometry, Material, MaterialOverride, NormalSource};

pub use normals::{RawMesh, finish_mesh};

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
