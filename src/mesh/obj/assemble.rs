//! The pieces of an OBJ file, read and joined, as one raw mesh.
//!
//! Each model (the faces up to an `o` or `g`, or a `usemtl` that changes the material) has its
//! own copy of the vertices its faces use, in the order they are first used: the layout tobj
//! gave, kept so that meshes (and so every image) stay as they were.

use std::path::Path;

use super::mtl::Libraries;
use super::statements::{Event, Piece};
use crate::appearance::Material;
use crate::input::References;
use crate::mesh::normals::file_normal;
use crate::mesh::{LoadNote, MeshError, RawMesh};

/// The mesh of the pieces, in order, with their indices absolute (`super::join` made them so):
/// the material libraries read, the materials and smoothing groups given to the faces.
pub(super) fn assemble(
    obj: &Path,
    pieces: Vec<Piece>,
    references: References,
) -> Result<RawMesh, MeshError> {
    let mut libraries = Libraries::default();
    let mut notes = Vec::new();
    // The material of each `usemtl`, in order: a library counts from its `mtllib` on.
    let mut chosen: Vec<Option<usize>> = Vec::new();
    let mut unknown: Vec<&str> = Vec::new();
    for (_, event) in pieces.iter().flat_map(|p| &p.events) {
        match event {
            Event::Library { name, line } => {
                notes.extend(libraries.read(obj, *line, name, references)?);
            }
            Event::Material { name, line } => {
                // The material called `name`, if a library read so far defines it.
                let found = libraries.by_name.get(name).copied();
                if found.is_none() && !unknown.contains(&name.as_str()) {
                    unknown.push(name);
                    notes.push(LoadNote::warning(format!(
                        "{}:{line}: usemtl {name}: no material library read so far defines it; \
                         its faces get the default material",
                        obj.display()
                    )));
                }
                chosen.push(found);
            }
            _ => {}
        }
    }
    let mut raw = RawMesh {
        materials: libraries.materials,
        notes,
        ..RawMesh::default()
    };
    // Appended below if some face has no material.
    let default_material = raw.materials.len();
    let mut faces = Faces::new(&pieces, &mut raw);
    let mut chosen = chosen.into_iter();
    for p in &pieces {
        let mut events = p.events.iter().peekable();
        let mut start = 0;
        for (f, &end) in p.face_ends.iter().enumerate() {
            while let Some((_, event)) = events.next_if(|(before, _)| *before as usize <= f) {
                faces.apply(event, &mut chosen);
            }
            faces.add(&p.corners[start..end as usize], default_material);
            start = end as usize;
        }
        // Events after the piece's last face.
        for (_, event) in events {
            faces.apply(event, &mut chosen);
        }
    }
    faces.finish();
    if raw.triangles.is_empty() {
        return Err(MeshError::invalid(obj, None, "has no faces"));
    }
    if raw.triangle_materials.contains(&(default_material as u32)) {
        raw.materials.push(Material::default());
    }
    Ok(raw)
}

/// A mesh vertex no corner has used yet (`vertex_normals`); no `vn` has this index (a file
/// within `MAX_OBJ_BYTES` holds far fewer).
const UNSEEN: u32 = u32::MAX - 1;

/// The faces being added to the mesh, and the state the statements between them set.
struct Faces<'a> {
    raw: &'a mut RawMesh,
    positions: Vec<[f32; 3]>,
    /// Empty unless some vertex has a colour.
    colors: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    /// The `vn` of each corner (`NONE`: none), 3 per triangle.
    corner_normals: Vec<u32>,
    /// Per mesh vertex, the `vn` of its first corner (`NONE`: none), while every corner of
    /// each vertex has the same one (`f 1//1 2//2 3//3`, the usual export): the normals are
    /// then the mesh's per position, a third of the size of per corner.
    vertex_normals: Option<Vec<u32>>,
    smoothing: Option<Vec<u32>>,
    /// The current model's index of each file vertex it uses (u32::MAX: not used yet).
    local: Vec<u32>,
    /// The file vertices the current model uses.
    used: Vec<u32>,
    faces_in_model: usize,
    material: Option<usize>,
    group: u32,
}

impl<'a> Faces<'a> {
    fn new(pieces: &[Piece], raw: &'a mut RawMesh) -> Faces<'a> {
        let concat = |part: fn(&Piece) -> &Vec<[f32; 3]>| -> Vec<[f32; 3]> {
            pieces
                .iter()
                .flat_map(|p| part(p).iter().copied())
                .collect()
        };
        let positions = concat(|p| &p.positions);
        let colors = if pieces.iter().any(|p| !p.colors.is_empty()) {
            let mut colors = Vec::with_capacity(positions.len());
            for p in pieces {
                colors.extend_from_slice(&p.colors);
                colors.resize(
                    colors.len() + p.positions.len() - p.colors.len(),
                    [f32::NAN; 3],
                );
            }
            colors
        } else {
            Vec::new()
        };
        // A face of n corners is n - 2 triangles; the last face of a piece ends at its corners'
        // end.
        let triangles: usize = pieces
            .iter()
            .map(|p| p.face_ends.last().map_or(0, |&end| end as usize) - 2 * p.face_ends.len())
            .sum();
        raw.triangles.reserve_exact(triangles);
        raw.triangle_materials.reserve_exact(triangles);
        let local_len = positions.len();
        Faces {
            raw,
            local: vec![u32::MAX; local_len],
            positions,
            colors,
            normals: concat(|p| &p.normals),
            corner_normals: Vec::with_capacity(3 * triangles),
            vertex_normals: Some(Vec::with_capacity(local_len)),
            smoothing: None,
            used: Vec::new(),
            faces_in_model: 0,
            material: None,
            group: 0,
        }
    }

    fn apply(&mut self, event: &Event, chosen: &mut impl Iterator<Item = Option<usize>>) {
        match event {
            Event::NewModel => self.new_model(),
            Event::Material { .. } => {
                let material = chosen.next().flatten();
                if material != self.material {
                    self.new_model();
                }
                self.material = material;
            }
            Event::Smoothing(group) => {
                let triangles = self.raw.triangles.len();
                self.smoothing.get_or_insert_with(|| vec![0; triangles]);
                self.group = *group;
            }
            Event::Library { .. } => {}
        }
    }

    /// Ends the current model, if it has faces: the next one gets its own vertices.
    fn new_model(&mut self) {
        if self.faces_in_model > 0 {
            self.faces_in_model = 0;
            for v in self.used.drain(..) {
                self.local[v as usize] = u32::MAX;
            }
        }
    }

    /// The model's index of file vertex `v`, copied into the mesh on first use.
    fn vertex(&mut self, v: u32) -> u32 {
        let slot = &mut self.local[v as usize];
        if *slot == u32::MAX {
            *slot = self.raw.positions.len() as u32;
            self.raw.positions.push(self.positions[v as usize]);
            if let Some(normals) = &mut self.vertex_normals {
                normals.push(UNSEEN);
            }
            if let Some(&color) = self.colors.get(v as usize) {
                self.raw
                    .vertex_colors
                    .get_or_insert_with(Vec::new)
                    .push(color);
            }
            self.used.push(v);
        }
        *slot
    }

    /// Notes corner `c` of mesh vertex `vertex`: the per-position normals hold while each
    /// vertex's corners share one `vn`.
    fn corner(&mut self, vertex: u32, c: [u32; 2]) {
        self.corner_normals.push(c[1]);
        if let Some(normals) = &mut self.vertex_normals {
            let seen = &mut normals[vertex as usize];
            if *seen == UNSEEN {
                *seen = c[1];
            } else if *seen != c[1] {
                self.vertex_normals = None;
            }
        }
    }

    /// A face, fanned from its first corner.
    fn add(&mut self, face: &[[u32; 2]], default_material: usize) {
        self.faces_in_model += 1;
        let material = self.material.unwrap_or(default_material) as u32;
        let first = self.vertex(face[0][0]);
        let mut previous = self.vertex(face[1][0]);
        for k in 2..face.len() {
            let current = self.vertex(face[k][0]);
            self.raw.triangles.push([first, previous, current]);
            self.raw.triangle_materials.push(material);
            if let Some(groups) = &mut self.smoothing {
                groups.push(self.group);
            }
            for (vertex, c) in [
                (first, face[0]),
                (previous, face[k - 1]),
                (current, face[k]),
            ] {
                self.corner(vertex, c);
            }
            previous = current;
        }
    }

    fn finish(self) {
        let file = &self.normals;
        // The file's normal `n` (`NONE`, zero or not finite: none, NaN).
        let normal = |n: &u32| {
            file.get(*n as usize)
                .map_or([f32::NAN; 3], |&n| file_normal(n))
        };
        let normals: Vec<[f32; 3]> = match &self.vertex_normals {
            Some(per_vertex) => per_vertex.iter().map(normal).collect(),
            None => self.corner_normals.iter().map(normal).collect(),
        };
        // None at all when no corner has one.
        let normals = normals.iter().any(|n| !n[0].is_nan()).then_some(normals);
        if self.vertex_normals.is_some() {
            self.raw.position_normals = normals;
        } else {
            self.raw.corner_normals = normals;
        }
        self.raw.smoothing_groups = self.smoothing;
    }
}
