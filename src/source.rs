//! What a scene comes from: a scene file (TOML), a bare model file (OBJ, PLY, STL, glTF: shown
//! in `scene::model_scene`, a default scene framed around it), a model read from standard
//! input, or the built-in Exercise 1 scene. Both binaries load their scene through this; a
//! model is told from a scene file by its extension.

use std::path::PathBuf;

use glam::DVec3;

use crate::Error;
use crate::mesh::{ModelFormat, RawMesh, References};
use crate::render::{self, PreparedScene};
use crate::scene::{Geometry, Scene};

/// The name a model read from standard input has in messages (and in its scene).
pub const STDIN_NAME: &str = "<stdin>";

/// What a scene comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum Source {
    /// The built-in Exercise 1 scene.
    Builtin,
    /// A scene file (TOML).
    SceneFile(PathBuf),
    /// A bare model file, shown in a default scene framed around it.
    Model(PathBuf),
    /// A model read from standard input, in the format named (it has no file name to tell
    /// it by).
    Stdin(ModelFormat),
}

/// A scene as loaded, with the model's mesh when it is a bare model's (read once, to frame
/// it, and not read again to draw it).
pub struct Loaded {
    /// The scene.
    pub scene: Scene,
    /// A bare model's mesh, as read.
    pub model: Option<RawMesh>,
}

impl Source {
    /// The file `path` names, a model or a scene file by its extension; without one, the
    /// built-in scene.
    pub fn from_path(path: Option<PathBuf>) -> Source {
        match path {
            None => Source::Builtin,
            Some(p) if ModelFormat::is_model_path(&p) => Source::Model(p),
            Some(p) => Source::SceneFile(p),
        }
    }

    /// Loads the scene (and a bare model's mesh). `allow_outside`: a model's files (glTF
    /// buffers, OBJ mtllib) may be outside its folder (`--allow-outside`; a scene file may
    /// say so itself).
    pub fn load(&self, allow_outside: bool) -> Result<Loaded, Error> {
        let references = if allow_outside {
            References::Anywhere
        } else {
            References::Confined
        };
        let (mut scene, model) = match self {
            Source::Builtin => (Scene::builtin_default(), None),
            Source::SceneFile(path) => (Scene::from_file(path)?, None),
            Source::Model(path) => {
                let (scene, raw) = render::model_scene(path, references)?;
                (scene, Some(raw))
            }
            Source::Stdin(format) => {
                let name = std::path::Path::new(STDIN_NAME);
                let reader = Box::new(std::io::stdin());
                let (scene, raw) = render::model_scene_from(reader, *format, name)?;
                return Ok(Loaded {
                    scene,
                    model: Some(raw),
                });
            }
        };
        scene.allow_outside |= allow_outside;
        Ok(Loaded { scene, model })
    }

    /// The files the scene is made of, for a viewer to watch: the scene or model file, then
    /// every mesh file that `scene` (this source's, as loaded) names, each once.
    pub fn files(&self, scene: Option<&Scene>) -> Vec<PathBuf> {
        let mut paths = match self {
            Source::SceneFile(p) | Source::Model(p) => vec![p.clone()],
            Source::Builtin | Source::Stdin(_) => vec![],
        };
        for object in scene.iter().flat_map(|s| &s.objects) {
            if let Geometry::Mesh(p) = &object.geometry
                && !paths.contains(p)
            {
                paths.push(p.clone());
            }
        }
        paths
    }
}

impl Loaded {
    /// A bare model's: the box of the positions its faces use (what its camera frames).
    pub fn bounds(&self) -> Option<(DVec3, DVec3)> {
        self.model.as_ref().and_then(RawMesh::drawn_bounds)
    }

    /// `render::prepare` of the scene as it is now (options applied), a bare model's mesh
    /// not read again.
    pub fn prepare(&mut self) -> Result<PreparedScene, Error> {
        match self.model.take() {
            Some(raw) => render::prepare_meshes(&self.scene, vec![raw]),
            None => render::prepare(&self.scene),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_path_is_a_model_or_a_scene_by_its_extension_and_each_file_is_watched_once() {
        assert_eq!(Source::from_path(None), Source::Builtin);
        let model = PathBuf::from("m.OBJ");
        assert_eq!(Source::from_path(Some(model.clone())), Source::Model(model));
        let file = PathBuf::from("s.toml");
        let source = Source::from_path(Some(file.clone()));
        assert_eq!(source, Source::SceneFile(file.clone()));
        let mut scene = Scene::builtin_default();
        scene.objects[0].geometry = Geometry::Mesh("a.obj".into());
        scene.objects.push(scene.objects[0].clone());
        assert_eq!(source.files(Some(&scene)), [file, PathBuf::from("a.obj")]);
        assert_eq!(
            Source::Builtin.files(Some(&scene)),
            [PathBuf::from("a.obj")]
        );
        assert!(Source::Stdin(ModelFormat::Ply).files(None).is_empty());
    }
}
