//! Where a command's scene comes from: a scene file (TOML), a bare model file (OBJ, PLY, STL,
//! glTF: drawn in `gouraud::scene::model_scene`, the viewer's default scene, framed around
//! it), or the built-in Exercise 1 scene. A model is told from a scene by its extension.

use std::path::Path;

use gouraud::mesh::{ModelFormat, RawMesh};
use gouraud::render::{self, PreparedScene};
use gouraud::scene::Scene;

/// A scene, with the model's mesh when it is a bare model's (loaded once, to frame it).
pub struct Loaded {
    pub scene: Scene,
    raw: Option<RawMesh>,
}

impl Loaded {
    pub fn read(path: Option<&Path>) -> Result<Loaded, gouraud::Error> {
        Ok(match path {
            Some(p) if ModelFormat::is_model_path(p) => {
                let (scene, raw) = render::model_scene(p)?;
                Loaded {
                    scene,
                    raw: Some(raw),
                }
            }
            Some(p) => Loaded {
                scene: Scene::from_file(p)?,
                raw: None,
            },
            None => Loaded {
                scene: Scene::builtin_default(),
                raw: None,
            },
        })
    }

    /// `render::prepare` of the scene as it is now (options applied), the model's mesh not
    /// read again; the load notes printed.
    pub fn prepare(&mut self) -> Result<PreparedScene, gouraud::Error> {
        let prepared = match self.raw.take() {
            Some(raw) => render::prepare_meshes(&self.scene, vec![raw])?,
            None => render::prepare(&self.scene)?,
        };
        print_notes(&prepared);
        Ok(prepared)
    }
}

/// The loaders' warnings and notes, on stderr.
pub fn print_notes(prepared: &PreparedScene) {
    for n in &prepared.notes {
        let kind = if n.warning { "warning" } else { "note" };
        eprintln!("gouraud: {kind}: {}", n.message);
    }
}
