//! glTF 2.0: `.gltf` (JSON, its buffers in files beside it or embedded as `data:` URIs) and
//! `.glb` (binary). The gltf crate parses and validates the document and splits the GLB; the
//! container's sizes are checked here first (a message with the byte offset), buffers are read
//! with the size caps, and accessors with checked arithmetic (`accessor.rs`).
//!
//! The default scene (else the first, else every root node) is walked from its roots with each
//! node's transform composed in f64; every mesh primitive in a triangle mode (triangles,
//! strips, fans; points and lines are left out with a note) becomes triangles with its
//! node's transform applied to POSITION and NORMAL (by the inverse transpose), a mirroring
//! transform's triangles turned so their front stays front. COLOR_0 (times the material's
//! diffuse colour, as the spec's base colour is) gives vertex colours. Materials map to the
//! lecture's constants (`material.rs`). Sparse accessors and morph targets are refused;
//! textures are not read (a note).

mod accessor;
mod material;
#[cfg(test)]
mod tests;

use std::path::Path;

use base64::Engine as _;
use glam::{DMat3, DMat4, DVec3, Vec3};
use gltf::mesh::Mode;
use gltf::{Document, Semantic};

use self::accessor::Buffers;
use super::{LoadNote, MeshError, RawMesh};
use crate::appearance::Material;
use crate::input::{MAX_MODEL_BYTES, References, read_file_limited, resolve_reference};

/// The most triangles (and vertices) the instances of a glTF scene may add up to: about what a
/// file at the size cap holds without instancing.
const MAX_TRIANGLES: usize = 100_000_000;
const MAX_VERTICES: usize = 100_000_000;

pub(super) fn load_gltf(path: &Path, references: References) -> Result<RawMesh, MeshError> {
    let bytes =
        read_file_limited(path, MAX_MODEL_BYTES, "a glTF file").map_err(MeshError::io(path))?;
    parse_gltf(path, &bytes, &|uri| read_buffer_file(path, uri, references))
}

/// An external buffer: a path relative to the glTF file's folder (or absolute),
/// percent-decoded, in that folder or below unless `references` says anywhere; a regular file.
fn read_buffer_file(gltf: &Path, uri: &str, references: References) -> Result<Vec<u8>, String> {
    let decoded = percent_decode(uri)?;
    let file = resolve_reference(gltf, Path::new(&decoded), references)
        .map_err(|why| format!("buffer uri {uri:?} {why}"))?;
    read_file_limited(&file, MAX_MODEL_BYTES, "a glTF buffer")
        .map_err(|e| format!("{}: cannot read: {e}", file.display()))
}

/// `%20` and the like as bytes, the result UTF-8.
fn percent_decode(uri: &str) -> Result<String, String> {
    let mut pieces = uri.split('%');
    let mut out = pieces.next().unwrap_or_default().as_bytes().to_vec();
    // Each piece after a '%' starts with the two hex digits of a byte.
    for piece in pieces {
        let byte = piece
            .get(..2)
            .and_then(|h| u8::from_str_radix(h, 16).ok())
            .ok_or_else(|| format!("buffer uri {uri:?}: '%' is not followed by two hex digits"))?;
        out.push(byte);
        out.extend_from_slice(&piece.as_bytes()[2..]);
    }
    String::from_utf8(out).map_err(|_| format!("buffer uri {uri:?} is not UTF-8 once decoded"))
}

/// Checks a GLB container's sizes against the file (the crate's own errors carry no offset):
/// the bytes the file declares, without the trailing rest.
fn check_glb(bytes: &[u8]) -> Result<&[u8], String> {
    let u32_at = |at: usize| -> Result<u32, String> {
        bytes
            .get(at..at + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .ok_or_else(|| {
                format!(
                    "at byte {at}: truncated: the GLB ends ({} bytes) inside its headers",
                    bytes.len()
                )
            })
    };
    let version = u32_at(4)?;
    if version != 2 {
        return Err(format!(
            "GLB version {version}: gouraud reads glTF 2.0 (version 2) only"
        ));
    }
    let length = u32_at(8)? as usize;
    if length > bytes.len() {
        return Err(format!(
            "at byte {}: truncated: the GLB header says {length} bytes, the file has {}",
            bytes.len(),
            bytes.len()
        ));
    }
    let mut at = 12;
    while at < length {
        let chunk = u32_at(at)? as usize;
        let end = at.checked_add(8).and_then(|a| a.checked_add(chunk));
        let Some(end) = end.filter(|&end| end <= length) else {
            return Err(format!(
                "at byte {at}: truncated: a chunk of {chunk} bytes runs past the GLB's end \
                 ({length} bytes)"
            ));
        };
        // Chunks start on 4-byte boundaries.
        at = end.next_multiple_of(4);
    }
    Ok(&bytes[..length])
}

/// A message for a gltf crate error: validation errors one per path (the first few).
fn describe(e: gltf::Error) -> String {
    match e {
        gltf::Error::Validation(errors) => {
            let shown: Vec<String> = errors
                .iter()
                .take(5)
                .map(|(path, error)| format!("{}: {error}", path.as_str()))
                .collect();
            let more = errors.len().saturating_sub(shown.len());
            let tail = if more > 0 {
                format!(" (and {more} more)")
            } else {
                String::new()
            };
            format!("is not valid glTF 2.0: {}{tail}", shown.join("; "))
        }
        other => format!("cannot parse as glTF 2.0: {other}"),
    }
}

/// The mesh of a glTF or GLB file held in `bytes`; `external` reads a buffer named by a
/// relative URI.
pub(super) fn parse_gltf(
    path: &Path,
    bytes: &[u8],
    external: &dyn Fn(&str) -> Result<Vec<u8>, String>,
) -> Result<RawMesh, MeshError> {
    let fail = |m: String| MeshError::invalid(path, None, m);
    let bytes = if bytes.starts_with(b"glTF") {
        check_glb(bytes).map_err(fail)?
    } else {
        bytes
    };
    let unchecked =
        gltf::Gltf::from_slice_without_validation(bytes).map_err(|e| fail(describe(e)))?;
    let root = unchecked.document.into_json();
    check_version(&root.asset).map_err(fail)?;
    check_before_validation(&root).map_err(fail)?;
    let document = gltf::Document::from_json(root).map_err(|e| fail(describe(e)))?;
    let buffers = read_buffers(&document, unchecked.blob.as_deref(), external).map_err(fail)?;
    let mut out = Builder::default();
    if document.textures().len() > 0 {
        out.raw.notes.push(LoadNote::note(format!(
            "{}: its {} textures are not read (gouraud lights with the materials' factors and \
             the vertex colours)",
            path.display(),
            document.textures().len()
        )));
    }
    let instances = instances(&document).map_err(fail)?;
    check_instance_counts(&instances).map_err(fail)?;
    for (node, transform) in instances {
        let Some(mesh) = node.mesh() else { continue };
        for primitive in mesh.primitives() {
            let what = format!("mesh {} primitive {}", mesh.index(), primitive.index());
            out.primitive(&primitive, &transform, &buffers)
                .map_err(|m| fail(format!("{what}: {m}")))?;
        }
    }
    out.finish(path)
}

/// `asset.version` (and `minVersion`) must be 2.x: a glTF 1.0 file (or a 3.0 one) is another
/// format, which gltf-json would read wrongly or half.
fn check_version(asset: &gltf::json::Asset) -> Result<(), String> {
    for (key, version) in [
        ("version", Some(&asset.version)),
        ("minVersion", asset.min_version.as_ref()),
    ] {
        let Some(version) = version else { continue };
        let major = version.split('.').next().unwrap_or_default();
        if major != "2" || !version.contains('.') {
            return Err(format!(
                "asset.{key} {version:?}: gouraud reads glTF 2.x only"
            ));
        }
    }
    Ok(())
}

/// The vertices and triangles the instances add up to, from the accessors' counts, before any
/// accessor is read: a small file naming a large mesh many times is refused at once.
fn check_instance_counts(instances: &[(gltf::Node<'_>, DMat4)]) -> Result<(), String> {
    let (mut vertices, mut triangles) = (0u64, 0u64);
    for (node, _) in instances {
        let Some(mesh) = node.mesh() else { continue };
        for primitive in mesh.primitives() {
            let Some(position) = primitive.get(&Semantic::Positions) else {
                continue;
            };
            let corners = primitive.indices().map_or(position.count(), |a| a.count()) as u64;
            let new_triangles = match primitive.mode() {
                Mode::Triangles => corners / 3,
                Mode::TriangleStrip | Mode::TriangleFan => corners.saturating_sub(2),
                _ => continue,
            };
            vertices += position.count() as u64;
            triangles += new_triangles;
        }
    }
    if vertices > MAX_VERTICES as u64 || triangles > MAX_TRIANGLES as u64 {
        return Err(format!(
            "the scene's instances hold {triangles} triangles and {vertices} vertices, over \
             gouraud's limit of {MAX_TRIANGLES} triangles or {MAX_VERTICES} vertices for a glTF \
             file (checked before anything is read)"
        ));
    }
    Ok(())
}

/// What gltf-json's validation takes for granted: it indexes each primitive's POSITION
/// accessor before checking the index (and panics on one past the accessors; found by the
/// fuzz target).
fn check_before_validation(root: &gltf::json::Root) -> Result<(), String> {
    use gltf::json::validation::Checked;
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            let position = primitive
                .attributes
                .get(&Checked::Valid(Semantic::Positions));
            if let Some(index) = position
                && index.value() >= root.accessors.len()
            {
                return Err(format!(
                    "mesh {m} primitive {p}: POSITION names accessor {}, of {} accessors",
                    index.value(),
                    root.accessors.len()
                ));
            }
        }
    }
    Ok(())
}

/// Each buffer's bytes: the GLB's BIN chunk, a `data:` URI, or a file.
fn read_buffers(
    document: &Document,
    blob: Option<&[u8]>,
    external: &dyn Fn(&str) -> Result<Vec<u8>, String>,
) -> Result<Buffers, String> {
    let mut out = Vec::new();
    for buffer in document.buffers() {
        let data = match buffer.source() {
            gltf::buffer::Source::Bin => blob
                .ok_or_else(|| {
                    format!(
                        "buffer {} is the GLB's BIN chunk, which it has not",
                        buffer.index()
                    )
                })?
                .to_vec(),
            gltf::buffer::Source::Uri(uri) => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    let (_, data) = rest.split_once(";base64,").ok_or_else(|| {
                        format!("buffer {}: a data: URI that is not base64", buffer.index())
                    })?;
                    base64::engine::general_purpose::STANDARD
                        .decode(data)
                        .map_err(|e| format!("buffer {}: its base64 data: {e}", buffer.index()))?
                } else if uri.contains(':') {
                    return Err(format!(
                        "buffer {} uri {uri:?}: only paths relative to the glTF file and data: \
                         URIs are read",
                        buffer.index()
                    ));
                } else {
                    external(uri)?
                }
            }
        };
        // The GLB's BIN chunk may carry up to 3 bytes of padding past byteLength (the
        // spec); anything else holds exactly its byteLength.
        let padding = match buffer.source() {
            gltf::buffer::Source::Bin => 3,
            gltf::buffer::Source::Uri(_) => 0,
        };
        if data.len() < buffer.length() || data.len() > buffer.length() + padding {
            return Err(format!(
                "buffer {} holds {} bytes, its byteLength says {}",
                buffer.index(),
                data.len(),
                buffer.length()
            ));
        }
        out.push(data);
    }
    Ok(out)
}

/// The nodes to draw with their world transforms: the default scene's (else the first
/// scene's, else every node no other names as a child), depth first. A node reached twice (a
/// cycle or two parents, which glTF forbids) is an error.
fn instances(document: &Document) -> Result<Vec<(gltf::Node<'_>, DMat4)>, String> {
    let roots: Vec<gltf::Node> = match document
        .default_scene()
        .or_else(|| document.scenes().next())
    {
        Some(scene) => scene.nodes().collect(),
        None => {
            let mut child = vec![false; document.nodes().len()];
            for n in document.nodes() {
                for c in n.children() {
                    child[c.index()] = true;
                }
            }
            document.nodes().filter(|n| !child[n.index()]).collect()
        }
    };
    let mut seen = vec![false; document.nodes().len()];
    let mut stack: Vec<(gltf::Node, DMat4)> = roots
        .into_iter()
        .rev()
        .map(|n| (n, DMat4::IDENTITY))
        .collect();
    let mut out = Vec::new();
    while let Some((node, parent)) = stack.pop() {
        if std::mem::replace(&mut seen[node.index()], true) {
            return Err(format!(
                "node {} is reached twice from the scene's roots (a node has one parent at most)",
                node.index()
            ));
        }
        let m = node.transform().matrix();
        let local = DMat4::from_cols_array_2d(&m.map(|c| c.map(f64::from)));
        let world = parent * local;
        let children: Vec<gltf::Node> = node.children().collect();
        for c in children.into_iter().rev() {
            stack.push((c, world));
        }
        out.push((node, world));
    }
    Ok(out)
}

/// The triangles of `corners` drawn as `mode`, in the spec's orders: strip i is
/// (i, i+1+i%2, i+2-i%2), fan i is (i+1, i+2, 0).
fn triangles(mode: Mode, corners: &[u32]) -> Vec<[u32; 3]> {
    let n = corners.len();
    match mode {
        // Whole threes; a partial one at the end is left out.
        Mode::Triangles => bytemuck::cast_slice(&corners[..n - n % 3]).to_vec(),
        Mode::TriangleStrip => (0..n.saturating_sub(2))
            .map(|i| [corners[i], corners[i + 1 + i % 2], corners[i + 2 - i % 2]])
            .collect(),
        _ => (1..n.saturating_sub(1))
            .map(|i| [corners[i], corners[i + 1], corners[0]])
            .collect(),
    }
}

/// The mesh being put together from the primitives: its positions, triangles, materials and
/// notes, and what becomes its normals and colours.
#[derive(Default)]
struct Builder {
    raw: RawMesh,
    /// Per vertex while building (NaN where a primitive has none).
    normals: Vec<[f32; 3]>,
    any_normal: bool,
    colors: Vec<[f32; 3]>,
    any_color: bool,
    /// glTF material index (None: no material) -> index into `raw.materials`.
    material_ids: Vec<(Option<usize>, u32)>,
    /// Primitives left out for their mode, counted for one note.
    skipped_modes: usize,
}

impl Builder {
    fn material(&mut self, m: &gltf::Material) -> Result<u32, String> {
        if let Some(&(_, id)) = self.material_ids.iter().find(|(i, _)| *i == m.index()) {
            return Ok(id);
        }
        let material = match m.index() {
            // No material: the scene format's default, as for an OBJ face without usemtl.
            None => Material::default(),
            Some(_) => material::lecture_material(m)?,
        };
        let id = self.raw.materials.len() as u32;
        self.raw.materials.push(material);
        self.material_ids.push((m.index(), id));
        Ok(id)
    }

    fn primitive(
        &mut self,
        primitive: &gltf::Primitive,
        transform: &DMat4,
        buffers: &Buffers,
    ) -> Result<(), String> {
        let mode = primitive.mode();
        if !matches!(
            mode,
            Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
        ) {
            self.skipped_modes += 1;
            return Ok(());
        }
        if primitive.morph_targets().len() > 0 {
            return Err("has morph targets, which gouraud does not read".to_string());
        }
        let Some(position) = primitive.get(&Semantic::Positions) else {
            // The spec: a primitive without positions is not drawn.
            return Ok(());
        };
        let positions = accessor::vec3(&position, buffers, false)?;
        let count = positions.len();
        let read_same = |semantic: Semantic, rgba: bool| -> Result<Option<Vec<[f32; 3]>>, String> {
            let Some(a) = primitive.get(&semantic) else {
                return Ok(None);
            };
            let values = accessor::vec3(&a, buffers, rgba)?;
            if values.len() != count {
                return Err(format!(
                    "{semantic:?} has {} elements, POSITION {count}",
                    values.len()
                ));
            }
            Ok(Some(values))
        };
        let normals = read_same(Semantic::Normals, false)?;
        let colors = read_same(Semantic::Colors(0), true)?;
        // COLOR_0 is 0..1 by the spec; a float one is checked (it multiplies the kd).
        if let Some(c) = &colors
            && let Some(bad) = c
                .iter()
                .find(|c| !c.iter().all(|x| (0.0..=1.0).contains(x)))
        {
            return Err(format!("COLOR_0 {bad:?} is outside 0..1"));
        }
        let material = self.material(&primitive.material())?;
        let kd = self.raw.materials[material as usize].kd;
        let corners: Vec<u32> = match primitive.indices() {
            Some(a) => accessor::indices(&a, buffers)?,
            None => (0..count as u32).collect(),
        };
        if let Some(&bad) = corners.iter().find(|&&i| i as usize >= count) {
            return Err(format!("index {bad} out of range ({count} vertices)"));
        }
        // Instances multiply a mesh, but `check_instance_counts` capped what they add up to
        // (from the same accessors' counts) before any was read.
        let triangles = triangles(mode, &corners);
        let base = self.raw.positions.len() as u32;
        self.add_vertices(transform, positions, normals, colors, kd)?;
        let mirrored = DMat3::from_mat4(*transform).determinant() < 0.0;
        self.raw.triangles.extend(triangles.into_iter().map(|t| {
            let [a, b, c] = t.map(|i| base + i);
            if mirrored { [b, a, c] } else { [a, b, c] }
        }));
        self.raw
            .triangle_materials
            .resize(self.raw.triangles.len(), material);
        Ok(())
    }

    /// The primitive's vertices in world space (NaN where it gives no normal or colour, for
    /// `finish` to tell), its colours multiplied by the material's `kd`.
    fn add_vertices(
        &mut self,
        transform: &DMat4,
        positions: Vec<[f32; 3]>,
        normals: Option<Vec<[f32; 3]>>,
        colors: Option<Vec<[f32; 3]>>,
        kd: DVec3,
    ) -> Result<(), String> {
        let normal_matrix = DMat3::from_mat4(*transform).inverse().transpose();
        for p in positions {
            let world = transform.transform_point3(Vec3::from_array(p).as_dvec3());
            let p = world.as_vec3().to_array();
            if !p.iter().all(|c| c.is_finite()) {
                return Err(format!(
                    "a position is not finite once its node's transform is applied: {p:?}"
                ));
            }
            self.raw.positions.push(p);
        }
        match normals {
            Some(n) => {
                self.any_normal = true;
                self.normals.extend(n.into_iter().map(|n| {
                    let v = normal_matrix * Vec3::from_array(n).as_dvec3();
                    v.try_normalize()
                        .map_or([f32::NAN; 3], |v| v.as_vec3().to_array())
                }));
            }
            None => self.normals.resize(self.raw.positions.len(), [f32::NAN; 3]),
        }
        match colors {
            // COLOR_0 multiplies the base colour; kd is the spec's diffuse part of it.
            Some(c) => {
                self.any_color = true;
                self.colors.extend(c.into_iter().map(|c| {
                    let c = Vec3::from_array(c).as_dvec3() * kd;
                    c.as_vec3().to_array()
                }));
            }
            None => self.colors.resize(self.raw.positions.len(), [f32::NAN; 3]),
        }
        Ok(())
    }

    fn finish(mut self, path: &Path) -> Result<RawMesh, MeshError> {
        if self.skipped_modes > 0 {
            self.raw.notes.push(LoadNote::note(format!(
                "{}: {} primitives of points or lines are left out (gouraud draws triangles)",
                path.display(),
                self.skipped_modes
            )));
        }
        if self.raw.triangles.is_empty() {
            return Err(MeshError::invalid(
                path,
                None,
                "has no triangles in its scene",
            ));
        }
        // One normal per vertex (NaN where a primitive gives none), each corner its vertex's.
        Ok(RawMesh {
            position_normals: self.any_normal.then_some(self.normals),
            vertex_colors: self.any_color.then_some(self.colors),
            ..self.raw
        })
    }
}
