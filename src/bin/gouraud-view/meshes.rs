//! The meshes of the scene as read or generated once: an edit re-plans the scene from these
//! (normals, materials, terms, mode) and never reads a file again; only a reload does, into a
//! new cache that replaces this one once the whole scene has loaded.

use gouraud::mesh::{self, RawMesh};
use gouraud::render;
use gouraud::scene::{Geometry, MaterialOverride, Scene};

#[derive(Default)]
pub struct MeshCache {
    /// Each geometry as loaded, before any object's material override.
    entries: Vec<(Geometry, RawMesh)>,
    /// Files read so far (for the tests' and the user's peace of mind: edits read none).
    pub files_read: usize,
}

impl MeshCache {
    /// The scene's meshes, one per object, with the objects' material overrides applied, as
    /// `render::prepare_meshes` takes them. A geometry not seen yet is loaded (a file read, a
    /// shape generated, after the shapes' sizes are checked); geometries no object uses any
    /// more are forgotten (an edited sphere's old tessellation).
    pub fn raws(&mut self, scene: &Scene) -> Result<Vec<RawMesh>, gouraud::Error> {
        render::check_shape_sizes(scene)?;
        let mut raws = Vec::with_capacity(scene.objects.len());
        for object in &scene.objects {
            let index = match self.entries.iter().position(|(g, _)| *g == object.geometry) {
                Some(i) => i,
                None => {
                    let raw = mesh::load_raw_for(
                        &object.geometry,
                        &MaterialOverride::default(),
                        mesh::FileNormals::Keep,
                        scene.references(),
                    )?;
                    if matches!(object.geometry, Geometry::Mesh(_)) {
                        self.files_read += 1;
                    }
                    self.entries.push((object.geometry.clone(), raw));
                    self.entries.len() - 1
                }
            };
            let mut raw = self.entries[index].1.clone();
            for m in &mut raw.materials {
                *m = object.material.apply(*m);
            }
            raws.push(raw);
        }
        self.entries
            .retain(|(g, _)| scene.objects.iter().any(|o| o.geometry == *g));
        Ok(raws)
    }

    /// A mesh read from its file elsewhere (a bare model, loaded once to be framed), as
    /// `raws` would have read it.
    pub fn insert_read(&mut self, geometry: Geometry, raw: RawMesh) {
        self.files_read += 1;
        self.entries.push((geometry, raw));
    }

    /// The materials of the object's mesh as the file (or shape) gives them, before the
    /// object's override: what the panel shows for a key the override leaves alone.
    pub fn base_materials(&self, geometry: &Geometry) -> Option<&[gouraud::scene::Material]> {
        self.entries
            .iter()
            .find(|(g, _)| g == geometry)
            .map(|(_, r)| r.materials.as_slice())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edits_reuse_the_loaded_meshes_and_apply_the_overrides() {
        let dir = tempfile::tempdir().unwrap();
        let obj = dir.path().join("t.obj");
        std::fs::write(&obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
        let mut scene = Scene::builtin_default();
        scene.objects[0].geometry = Geometry::Mesh(obj.clone());
        let mut cache = MeshCache::default();
        let first = cache.raws(&scene).unwrap();
        assert_eq!(cache.files_read, 1);
        // The file goes: an edit still has its mesh.
        std::fs::remove_file(&obj).unwrap();
        scene.objects[0].material.kd = Some(glam::DVec3::new(0.1, 0.2, 0.3));
        let second = cache.raws(&scene).unwrap();
        assert_eq!(cache.files_read, 1);
        assert_eq!(second[0].positions, first[0].positions);
        assert_eq!(second[0].materials[0].kd, glam::DVec3::new(0.1, 0.2, 0.3));
        // A sphere edited to another tessellation is generated; the old one forgotten.
        scene.objects[0].geometry = Geometry::Sphere {
            stacks: 4,
            slices: 5,
        };
        let sphere = cache.raws(&scene).unwrap();
        assert_eq!(sphere[0].triangles.len(), 2 * 5 * 3);
        assert_eq!(cache.entries.len(), 1);
    }
}
