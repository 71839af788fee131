//! The scene model: what a scene file (docs/scene-format.md) says, validated.
//!
//! Every value here has been checked by the parser: numbers are finite and in range, paths are
//! resolved against the scene file's folder. Later stages never re-validate.
//!
//! The enums a scene file names by string derive `Deserialize`: their variants, lowercased,
//! are the file's names, and an error lists them in the order declared here.

mod check;
mod default;
mod error;
mod model;
mod parse;
mod raw;
#[cfg(test)]
mod tests;
mod write;

use std::path::{Path, PathBuf};

use glam::DVec3;
use serde::Deserialize;

pub use crate::appearance::{
    Light, LightKind, LightSpace, MAX_LIGHTING_VALUE, Material, MaterialOverride, NormalSource,
};
pub use error::SceneError;
pub use model::{DEFAULT_MARGIN, Fit, Framing, UpAxis, frame, model_scene};
pub use parse::parse_scene_str;
pub use write::{mode_name, scene_to_toml};

/// Which terms of the lecture's model are evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Terms {
    pub ambient: bool,
    pub diffuse: bool,
    pub specular: bool,
}

impl Terms {
    pub const ALL: Terms = Terms {
        ambient: true,
        diffuse: true,
        specular: true,
    };

    /// Whether any term depends on the lights (and so on normals).
    pub fn uses_lights(self) -> bool {
        self.diffuse || self.specular
    }

    /// The names of the enabled terms, in the scene file's spelling.
    pub fn names(self) -> Vec<&'static str> {
        let mut out = Vec::new();
        if self.ambient {
            out.push("ambient");
        }
        if self.diffuse {
            out.push("diffuse");
        }
        if self.specular {
            out.push("specular");
        }
        out
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ShadingMode {
    /// One colour per triangle: the colour lit at its LAST vertex (OpenGL's provoking vertex).
    Flat,
    /// Gouraud: the vertex colours interpolated perspective-correctly.
    Smooth,
    /// Per fragment (Phong shading): the same model evaluated at every fragment, with the
    /// eye-space position and normal interpolated perspective-correctly and the normal
    /// renormalised. Without a lit term it is the same picture as `Smooth`.
    Fragment,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Cull {
    Back,
    None,
}

/// How the specular term measures the angle to the highlight.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SpecularModel {
    /// The lecture's: cos(alpha) = R.V with R = 2N(N.L) - L.
    Phong,
    /// Blinn's half vector: cos(alpha) = N.H with H = normalize(L + V).
    Blinn,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Shading {
    pub mode: ShadingMode,
    pub normals: NormalSource,
    /// Degrees, in [0, 180]. 180 shares every normal at a welded position.
    pub crease_angle_deg: f64,
    pub cull: Cull,
    pub terms: Terms,
    pub specular: SpecularModel,
    /// Light the back of a surface with the opposite normal (seen only with cull = "none").
    pub two_sided: bool,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Vertical field of view in degrees, in (0, 180).
    Perspective { fovy_deg: f64 },
    /// Height of the view volume; its width is height * aspect.
    Orthographic { height: f64 },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    pub eye: DVec3,
    pub target: DVec3,
    pub up: DVec3,
    pub projection: Projection,
    pub near: f64,
    pub far: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Output {
    pub width: u32,
    pub height: u32,
    pub background: DVec3,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// An OBJ file (absolute or relative to the working directory; already resolved against the
    /// scene file's folder).
    Mesh(PathBuf),
    /// Radius 1, centred; `stacks` >= 2 bands from +y to -y, `slices` >= 3 around y.
    Sphere { stacks: u32, slices: u32 },
    /// Edge 2, centred, faces parallel to the coordinate planes.
    Cube,
    /// 2 x 2 in the xz plane at y = 0, facing +y.
    Plane,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    pub geometry: Geometry,
    pub translate: DVec3,
    /// Degrees about x, then y, then z.
    pub rotate_deg: DVec3,
    pub scale: DVec3,
    pub material: MaterialOverride,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The file the scene came from (None for the built-in default scene); errors name it.
    pub source: Option<PathBuf>,
    /// I_a.
    pub ambient: DVec3,
    pub output: Output,
    pub camera: Camera,
    pub shading: Shading,
    pub lights: Vec<Light>,
    pub objects: Vec<Object>,
    /// Load warnings (a missing MTL, a material no MTL defines) are errors (the top-level
    /// key `strict = true`, or `--strict`).
    pub strict: bool,
    /// The files a model names (glTF buffers, OBJ `mtllib`) may be outside its folder (the
    /// top-level key `allow_outside = true`, or `--allow-outside`); by default they must be
    /// in it or below (`mesh::References`).
    pub allow_outside: bool,
}

impl Scene {
    /// Where the files its models name may be.
    pub fn references(&self) -> crate::mesh::References {
        if self.allow_outside {
            crate::mesh::References::Anywhere
        } else {
            crate::mesh::References::Confined
        }
    }
}

impl Scene {
    /// Reads and validates a scene file. Relative mesh paths resolve against its folder.
    pub fn from_file(path: &Path) -> Result<Scene, SceneError> {
        let io = |message: String| SceneError::Io {
            file: path.to_path_buf(),
            message,
        };
        let bytes = crate::input::read_limited(path, crate::input::MAX_SCENE_BYTES, "a scene file")
            .map_err(io)?;
        let text = String::from_utf8(bytes).map_err(|e| {
            io(format!(
                "is not UTF-8 text (invalid at byte offset {})",
                e.utf8_error().valid_up_to()
            ))
        })?;
        parse_scene_str(&text, path)
    }

    /// The built-in scene rendered when no file is given: the lecture's Exercise 1.
    pub fn builtin_default() -> Scene {
        default::exercise_1()
    }

    /// A name for messages: the file, or `<built-in scene>`.
    pub fn display_name(&self) -> String {
        match &self.source {
            Some(p) => p.display().to_string(),
            None => "<built-in scene>".to_string(),
        }
    }
}
