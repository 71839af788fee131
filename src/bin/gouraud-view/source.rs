//! The scene's source (`gouraud::source`: a scene file, a bare model, or the built-in scene),
//! loaded into the viewer's mesh cache, and noticing when its files change on disk.

use std::path::{Path, PathBuf};
use std::time::SystemTime;

use crate::meshes::MeshCache;
use gouraud::scene::Scene;
use gouraud::source::Source;

/// The scene of `source`, with its meshes read (or generated) into a new cache: everything an
/// edit re-plans from. A bare model's mesh, read once to frame it, goes into the cache.
pub fn load(source: &Source) -> Result<(Scene, MeshCache), gouraud::Error> {
    let loaded = source.load(false)?;
    let mut meshes = MeshCache::default();
    match loaded.model {
        Some(raw) => {
            print_notes(std::slice::from_ref(&raw));
            meshes.insert_read(loaded.scene.objects[0].geometry.clone(), raw);
        }
        None => print_notes(&meshes.raws(&loaded.scene)?),
    }
    Ok((loaded.scene, meshes))
}

/// The loaders' warnings and notes (a missing MTL, textures not read), once per load.
fn print_notes(raws: &[gouraud::mesh::RawMesh]) {
    for n in raws.iter().flat_map(|r| &r.notes) {
        let kind = if n.warning { "warning" } else { "note" };
        eprintln!("gouraud-view: {kind}: {}", n.message);
    }
}

/// The files a scene is made of, and the state (modification time, length) each had when
/// last looked at.
pub struct Watch {
    files: Vec<(PathBuf, Option<(SystemTime, u64)>)>,
}

fn stamp(path: &Path) -> Option<(SystemTime, u64)> {
    let meta = std::fs::metadata(path).ok()?;
    Some((meta.modified().ok()?, meta.len()))
}

impl Watch {
    /// Watches the scene file itself (or the bare model) and every mesh file the scene names.
    pub fn new(source: &Source, scene: &Scene) -> Watch {
        Watch::files(source.files(Some(scene)))
    }

    /// Watches `paths` (the student's shader files).
    pub fn files(paths: Vec<PathBuf>) -> Watch {
        Watch {
            files: paths.into_iter().map(|p| (p.clone(), stamp(&p))).collect(),
        }
    }

    /// Whether any file changed (or appeared, or went) since the last call; records the new
    /// states.
    pub fn changed(&mut self) -> bool {
        let mut changed = false;
        for (path, last) in &mut self.files {
            let now = stamp(path);
            changed |= now != *last;
            *last = now;
        }
        changed
    }
}
