//! Meshes: triangles ready for upload, from a model file (OBJ + MTL, PLY, STL, glTF 2.0) or a
//! generated shape, with the normals the scene asked for (or none at all when no lit term needs
//! them).

pub mod cache_order;
mod finish;
mod gltf;
mod index;
mod normals;
mod obj;
pub(crate) mod pages;
mod ply;
mod provoking;
mod shapes;
mod stl;
#[cfg(test)]
mod test_support;
mod weld;

use std::path::{Path, PathBuf};

use crate::appearance::{Material, MaterialOverride, NormalSource};
use crate::scene::Geometry;

pub use crate::input::References;
pub use finish::{fill_missing_colors, finish_mesh, finish_mesh_laid_out};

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
    /// The file's (or shape's exact) normal per position, where it gives one per vertex
    /// rather than per corner: every corner takes its position's (a third of the size of
    /// `corner_normals` on a closed mesh). At most one of the two is Some.
    pub position_normals: Option<Vec<[f32; 3]>>,
    /// Per triangle, an index into `materials`.
    pub triangle_materials: Vec<u32>,
    /// At least one.
    pub materials: Vec<Material>,
    /// Per triangle, the OBJ smoothing group its face was in (`s 3`: 3; `s off` and `s 0`:
    /// 0; faces before the first `s`: 0). None when the file has no `s` statement. Generated
    /// vertex normals are shared only within a group; group 0 takes face normals.
    pub smoothing_groups: Option<Vec<u32>>,
    /// Per position, the file's vertex colour (OBJ `v x y z r g b`, PLY red/green/blue, glTF
    /// COLOR_0), linear RGB; `[f32::NAN; 3]` for a vertex written without one. None when the
    /// file has no vertex with a colour. Used as kd and ka per vertex where the scene does not
    /// override them (`render::prepare`).
    pub vertex_colors: Option<Vec<[f32; 3]>>,
    /// What the loader noticed without refusing the file (a missing material library, a
    /// texture not read), in the order found.
    pub notes: Vec<LoadNote>,
}

/// Something a loader noticed that does not stop it. A warning means the model is drawn
/// otherwise than its file intends (a missing MTL: default materials), and `strict = true`
/// (or `--strict`) makes it an error; a note only says what gouraud leaves out by design
/// (glTF textures).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LoadNote {
    /// A warning (an error under strict), not a note.
    pub warning: bool,
    /// Starts with the file's name (and line, where there is one).
    pub message: String,
}

impl LoadNote {
    /// A warning: the model is drawn otherwise than its file intends.
    pub fn warning(message: String) -> LoadNote {
        LoadNote {
            warning: true,
            message,
        }
    }

    /// A note: something left out by design.
    pub fn note(message: String) -> LoadNote {
        LoadNote {
            warning: false,
            message,
        }
    }
}

/// The model file formats gouraud reads, told apart by the file's extension (any case); a
/// file with another extension, or none, is read as OBJ (as it always was).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelFormat {
    /// Wavefront OBJ, with its MTL (`.obj`, and any other extension).
    Obj,
    /// PLY, ASCII or binary (`.ply`).
    Ply,
    /// STL, ASCII or binary (`.stl`).
    Stl,
    /// `.gltf` (JSON, buffers external or embedded) and `.glb` (binary).
    Gltf,
}

impl ModelFormat {
    /// The format a `--format` value names: obj, ply, stl, gltf or glb (any case).
    pub fn from_name(name: &str) -> Option<ModelFormat> {
        match name.to_ascii_lowercase().as_str() {
            "obj" => Some(ModelFormat::Obj),
            "ply" => Some(ModelFormat::Ply),
            "stl" => Some(ModelFormat::Stl),
            "gltf" | "glb" => Some(ModelFormat::Gltf),
            _ => None,
        }
    }

    /// The format `path`'s extension names.
    pub fn of(path: &std::path::Path) -> ModelFormat {
        ModelFormat::named_by(path).unwrap_or(ModelFormat::Obj)
    }

    /// The format `path`'s extension names, if it names one.
    fn named_by(path: &std::path::Path) -> Option<ModelFormat> {
        path.extension()
            .and_then(|e| e.to_str())
            .and_then(ModelFormat::from_name)
    }

    /// Whether the path names a model file (rather than a scene file) by its extension: what
    /// the binaries take as a bare model.
    pub fn is_model_path(path: &std::path::Path) -> bool {
        ModelFormat::named_by(path).is_some()
    }
}

impl RawMesh {
    /// A mesh of one default material (a scene's `material` override is applied later, in
    /// `load_raw_for`), without normals or colours.
    pub(crate) fn single_material(positions: Vec<[f32; 3]>, triangles: Vec<[u32; 3]>) -> RawMesh {
        RawMesh {
            triangle_materials: vec![0; triangles.len()],
            positions,
            triangles,
            materials: vec![Material::default()],
            ..RawMesh::default()
        }
    }

    /// The file's normals per corner where they were per position: for code that reads them
    /// per corner only.
    pub fn expand_position_normals(&mut self) {
        if let Some(normals) = self.position_normals.take() {
            self.corner_normals = Some(
                self.triangles
                    .iter()
                    .flatten()
                    .map(|&v| normals[v as usize])
                    .collect(),
            );
        }
    }

    /// The box of the positions its triangles use (an OBJ may define others); None without
    /// triangles.
    pub fn drawn_bounds(&self) -> Option<(glam::DVec3, glam::DVec3)> {
        let mut lo = glam::DVec3::splat(f64::INFINITY);
        let mut hi = glam::DVec3::splat(f64::NEG_INFINITY);
        for &v in self.triangles.iter().flatten() {
            let p = glam::Vec3::from_array(self.positions[v as usize]).as_dvec3();
            lo = lo.min(p);
            hi = hi.max(p);
        }
        (lo.is_finite() && hi.is_finite()).then_some((lo, hi))
    }
}

/// A run of the index buffer drawn with one material.
#[derive(Clone, Debug, PartialEq)]
pub struct MaterialGroup {
    /// Its first index in `Mesh::indices`.
    pub first_index: u32,
    /// Its indices: three per triangle.
    pub index_count: u32,
    /// The constants its triangles are lit with.
    pub material: Material,
}

/// An indexed triangle list in object space. Front faces are counter-clockwise. Triangles are
/// grouped by material (one draw per group); within the mesh, the last index of each triangle
/// is the vertex whose colour `flat` shading shows.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Object-space positions, finite.
    pub positions: Vec<[f32; 3]>,
    /// Unit-length, finite normals, one per position; None when they were not asked for.
    pub normals: Option<Vec<[f32; 3]>>,
    /// The vertex colours, one per position, when the raw mesh had them (`render::prepare`
    /// keeps them only where they stand for kd or ka): finite, in 0..=1e15.
    pub colors: Option<Vec<[f32; 3]>>,
    /// Three per triangle, each < the number of positions.
    pub indices: Vec<u32>,
    /// The runs of `indices` by material, in order, covering them all.
    pub groups: Vec<MaterialGroup>,
}

impl Mesh {
    /// The triangles it holds.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
}

/// How the vertices of a lit mesh are shared between its triangles' corners.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum VertexLayout {
    /// One vertex per distinct (position, normal) over all the corners (and colour, with
    /// vertex colours): every corner's vertex has the corner's own normal.
    #[default]
    PerCorner,
    /// For flat shading, which reads one vertex per triangle, its last: every triangle's
    /// normal is the one of its last corner's vertex; its other corners' vertices have their
    /// position and colour, but maybe another triangle's normal. About one vertex per
    /// triangle on a closed mesh with face normals, where the per-corner layout has three.
    Provoking,
}

/// What normals the mesh must carry.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalOptions {
    /// Face, vertex or the file's normals.
    pub source: NormalSource,
    /// Degrees in [0, 180]: with generated normals, two faces at a welded position share a
    /// normal only if their normals differ by at most this angle.
    pub crease_angle_deg: f64,
}

/// Bad or unreadable mesh input. Always names the file, and the line where one is known.
#[derive(Debug, thiserror::Error)]
pub enum MeshError {
    /// The file's content is wrong (a bad number, an index out of range, a size beyond its
    /// cap).
    #[error("{}{}: {message}", file.display(), line.map(|l| format!(":{l}")).unwrap_or_default())]
    Invalid {
        /// The model file (or the MTL, or glTF buffer, that is wrong).
        file: PathBuf,
        /// The 1-based line of a text format, where known.
        line: Option<usize>,
        /// What is wrong.
        message: String,
    },
    /// The file cannot be read.
    #[error("{}: cannot read: {message}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// The system's reason.
        message: String,
    },
    /// A built-in shape that cannot be made as asked (a sphere too finely cut).
    #[error("{what}: {message}")]
    Shape {
        /// The shape, as the scene names it.
        what: String,
        /// What is wrong.
        message: String,
    },
    /// A file a scene names, with the scene file and key: `s.toml: object[0].mesh = "x.obj"`.
    #[error("{what}: {message}")]
    Reference {
        /// The scene file and key.
        what: String,
        /// What is wrong with the file it names (missing, outside its folder).
        message: String,
    },
    /// Memory the machine would not give: a failure of the machine (exit 1), not bad input.
    #[error("{what}: cannot allocate {bytes} bytes of memory ({reason})")]
    Memory {
        /// What the memory was for.
        what: String,
        /// How much was asked for.
        bytes: u64,
        /// The allocator's reason.
        reason: String,
    },
    /// A load warning (`LoadNote`) under `strict = true` or `--strict`.
    #[error("{message} (an error with strict = true or --strict)")]
    Strict {
        /// The warning's message.
        message: String,
    },
}

impl MeshError {
    /// `MeshError::Invalid` in the file `path`, at `line` where known.
    pub(crate) fn invalid(
        path: &Path,
        line: Option<usize>,
        message: impl Into<String>,
    ) -> MeshError {
        MeshError::Invalid {
            file: path.to_path_buf(),
            line,
            message: message.into(),
        }
    }

    /// `MeshError::Shape` of `what` (a shape as the scene names it, or "mesh").
    pub(crate) fn shape(what: &str, message: String) -> MeshError {
        MeshError::Shape {
            what: what.to_string(),
            message,
        }
    }

    /// `MeshError::Io` for the file `path`, from the reader's message.
    pub(crate) fn io(path: &Path) -> impl Fn(String) -> MeshError + '_ {
        |message| MeshError::Io {
            file: path.to_path_buf(),
            message,
        }
    }
}

/// Moves `at` past the ASCII whitespace there, adding the line breaks it passes to `line`: how
/// the PLY and STL text readers reach their next word.
fn skip_whitespace(bytes: &[u8], at: &mut usize, line: &mut usize) {
    while let Some(&b) = bytes.get(*at).filter(|b| b.is_ascii_whitespace()) {
        *line += usize::from(b == b'\n');
        *at += 1;
    }
}

/// Whether a raw mesh keeps the normals its file (or shape) gives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileNormals {
    /// Kept: the scene reads them (`normals = "file"`), or may come to (a viewer that
    /// re-plans an edited scene from the meshes it loaded).
    Keep,
    /// Left out: the scene generates its normals (`vertex`, `face`) or needs none. A shape
    /// never makes them, a file's are freed as soon as it is read: on the built-in sphere
    /// they are the largest array, three per triangle.
    Skip,
}

/// Loads or generates an object's geometry, with its `material` override applied to every
/// material, before any normal is computed: the caller decides from the materials whether
/// normals are needed at all. The files a model names must be in its folder
/// (`References::Confined`).
pub fn load_raw(geometry: &Geometry, material: &MaterialOverride) -> Result<RawMesh, MeshError> {
    load_raw_for(geometry, material, FileNormals::Keep, References::Confined)
}

/// `load_raw`, with or without the file's normals, and with the files the model names
/// confined to its folder or not.
pub fn load_raw_for(
    geometry: &Geometry,
    material: &MaterialOverride,
    file_normals: FileNormals,
    references: References,
) -> Result<RawMesh, MeshError> {
    let with_normals = file_normals == FileNormals::Keep;
    let mut raw = match geometry {
        Geometry::Mesh(path) => match ModelFormat::of(path) {
            ModelFormat::Obj => obj::load_obj_with(path, references)?,
            ModelFormat::Ply => ply::load_ply(path)?,
            ModelFormat::Stl => stl::load_stl(path)?,
            ModelFormat::Gltf => gltf::load_gltf(path, references)?,
        },
        Geometry::Sphere { stacks, slices } => shapes::sphere_with(*stacks, *slices, with_normals)?,
        Geometry::Cube => shapes::cube(),
        Geometry::Plane => shapes::plane(),
    };
    if !with_normals {
        raw.corner_normals = None;
        raw.position_normals = None;
    }
    for m in &mut raw.materials {
        *m = material.apply(*m);
    }
    Ok(raw)
}

/// A model of `format` read from a stream (standard input: `gouraud render - --format ply`),
/// named `name` in messages, with the same caps as a file of that format. An OBJ's material
/// libraries are looked for beside `name`; a glTF file cannot name external buffers (there
/// is no folder to find them in): a GLB, or buffers embedded as data URIs, can be read.
pub fn load_raw_from(
    reader: Box<dyn std::io::Read + Send>,
    format: ModelFormat,
    name: &std::path::Path,
) -> Result<RawMesh, MeshError> {
    use crate::input::{LimitedReader, MAX_MODEL_BYTES};
    if format == ModelFormat::Obj {
        return obj::load_obj_from(reader, name);
    }
    let what = match format {
        ModelFormat::Ply => "a PLY file",
        ModelFormat::Stl => "an STL file",
        _ => "a glTF file",
    };
    let mut bytes = Vec::new();
    LimitedReader::from_reader(reader, MAX_MODEL_BYTES, what)
        .read_into(&mut bytes, usize::MAX)
        .map_err(MeshError::io(name))?;
    match format {
        ModelFormat::Ply => ply::parse_ply(name, &bytes),
        ModelFormat::Stl => stl::parse_stl(name, &bytes),
        _ => gltf::parse_gltf(name, &bytes, &|uri| {
            Err(format!(
                "names the external buffer {uri:?}, which a model read from standard input \
                 cannot (embed it, or write a .glb)"
            ))
        }),
    }
}
