//! Where the scene comes from (a scene file, a bare OBJ, or the built-in scene), loading it,
//! and noticing when its files change on disk.

use std::path::{Path, PathBuf};
use std::time::SystemTime;

use crate::meshes::MeshCache;
use gouraud::mesh::References;
use gouraud::scene::{Geometry, Scene};

pub enum Source {
    Builtin,
    SceneFile(PathBuf),
    /// A bare model (OBJ, PLY, STL, glTF), shown in a default scene framed around it.
    Model(PathBuf),
}

impl Source {
    pub fn from_arg(arg: Option<PathBuf>) -> Source {
        match arg {
            None => Source::Builtin,
            Some(p) if gouraud::mesh::ModelFormat::is_model_path(&p) => Source::Model(p),
            Some(p) => Source::SceneFile(p),
        }
    }

    /// The scene, with its meshes read (or generated) into a new cache: everything an edit
    /// re-plans from.
    pub fn load(&self) -> Result<(Scene, MeshCache), gouraud::Error> {
        let mut meshes = MeshCache::default();
        let scene = match self {
            Source::Builtin => Scene::builtin_default(),
            Source::SceneFile(path) => Scene::from_file(path)?,
            Source::Model(path) => return scene_around_model(path),
        };
        print_notes(&meshes.raws(&scene)?);
        Ok((scene, meshes))
    }
}

/// The loaders' warnings and notes (a missing MTL, textures not read), once per load.
fn print_notes(raws: &[gouraud::mesh::RawMesh]) {
    for n in raws.iter().flat_map(|r| &r.notes) {
        let kind = if n.warning { "warning" } else { "note" };
        eprintln!("gouraud-view: {kind}: {}", n.message);
    }
}

/// The model's default scene, the one `gouraud render MODEL` draws (`render::model_scene`:
/// framed by the positions its faces use, its files confined to its folder); the mesh is
/// loaded once, into the cache.
pub fn scene_around_model(path: &Path) -> Result<(Scene, MeshCache), gouraud::Error> {
    let (scene, raw) = gouraud::render::model_scene(path, References::Confined)?;
    print_notes(std::slice::from_ref(&raw));
    let mut meshes = MeshCache::default();
    meshes.insert_read(scene.objects[0].geometry.clone(), raw);
    Ok((scene, meshes))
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
    /// Watches the scene file itself (or the bare OBJ) and every OBJ the scene names.
    pub fn new(source: &Source, scene: Option<&Scene>) -> Watch {
        let mut paths = match source {
            Source::Builtin => vec![],
            Source::SceneFile(p) | Source::Model(p) => vec![p.clone()],
        };
        if let Some(scene) = scene {
            for object in &scene.objects {
                if let Geometry::Mesh(p) = &object.geometry
                    && !paths.contains(p)
                {
                    paths.push(p.clone());
                }
            }
        }
        Watch {
            files: paths.into_iter().map(|p| (p.clone(), stamp(&p))).collect(),
        }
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
            if now != *last {
                *last = now;
                changed = true;
            }
        }
        changed
    }
}
