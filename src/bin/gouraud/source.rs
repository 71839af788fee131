//! Where a command's scene comes from: a scene file (TOML), a bare model file (OBJ, PLY, STL,
//! glTF: drawn in `gouraud::scene::model_scene`, the viewer's default scene, framed around
//! it), or the built-in Exercise 1 scene. A model is told from a scene by its extension; `-`
//! is a model read from standard input, its format named by `--format`.

use std::path::Path;

use glam::DVec3;
use gouraud::mesh::{ModelFormat, RawMesh, References};
use gouraud::render::{self, PreparedScene};
use gouraud::scene::Scene;

use crate::{Failure, bad_input};

/// A scene, with the model's mesh when it is a bare model's (loaded once, to frame it).
pub struct Loaded {
    pub scene: Scene,
    raw: Option<RawMesh>,
    /// A bare model's: the box of the positions its faces use (what its camera frames).
    pub bounds: Option<(DVec3, DVec3)>,
    /// The model came from standard input: no file holds it.
    pub from_stdin: bool,
}

/// The name a model read from standard input has in messages.
pub const STDIN_NAME: &str = "<stdin>";

impl Loaded {
    /// `allow_outside`: `--allow-outside`, for a model's files (a scene file may say so too).
    pub fn read(path: Option<&Path>, allow_outside: bool) -> Result<Loaded, gouraud::Error> {
        let references = if allow_outside {
            References::Anywhere
        } else {
            References::Confined
        };
        let mut loaded = match path {
            Some(p) if ModelFormat::is_model_path(p) => {
                let (scene, raw) = render::model_scene(p, references)?;
                Self::model(scene, raw, false)
            }
            Some(p) => Loaded {
                scene: Scene::from_file(p)?,
                raw: None,
                bounds: None,
                from_stdin: false,
            },
            None => Loaded {
                scene: Scene::builtin_default(),
                raw: None,
                bounds: None,
                from_stdin: false,
            },
        };
        loaded.scene.allow_outside |= allow_outside;
        Ok(loaded)
    }

    /// As `read`, where `-` is a model read from standard input in `format` (`--format`,
    /// which only `-` takes: a file's extension says its format).
    pub fn open(
        path: Option<&Path>,
        format: Option<&str>,
        allow_outside: bool,
    ) -> Result<Loaded, Failure> {
        let stdin = path.is_some_and(|p| p.as_os_str() == "-");
        match (stdin, format) {
            (true, None) => Err(bad_input(
                "-: a model read from standard input needs --format obj|ply|stl|glb (it has \
                 no file name to tell it by)"
                    .to_string(),
            )),
            (true, Some(name)) => {
                let format = ModelFormat::from_name(name).ok_or_else(|| {
                    bad_input(format!(
                        "--format {name:?}: expected obj, ply, stl, gltf or glb"
                    ))
                })?;
                let (scene, raw) = render::model_scene_from(
                    Box::new(std::io::stdin()),
                    format,
                    Path::new(STDIN_NAME),
                )?;
                Ok(Self::model(scene, raw, true))
            }
            (false, Some(_)) => Err(bad_input(
                "--format: only for a model read from standard input ('-'); a file's extension \
                 says its format"
                    .to_string(),
            )),
            (false, None) => Ok(Self::read(path, allow_outside)?),
        }
    }

    fn model(scene: Scene, raw: RawMesh, from_stdin: bool) -> Loaded {
        Loaded {
            bounds: raw.drawn_bounds(),
            scene,
            raw: Some(raw),
            from_stdin,
        }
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
