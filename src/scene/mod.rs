//! The scene model: what a scene file (docs/scene-format.md) says, validated.
//!
//! Every value here has been checked by the parser: numbers are finite and in range, paths are
//! resolved against the scene file's folder. Later stages never re-validate.
//!
//! The enums a scene file names by string derive `Deserialize`: their variants, lowercased,
//! are the file's names, and an error lists them in the order declared here.

mod check;
mod error;
mod model;
mod parse;
mod raw;
#[cfg(test)]
mod tests;
mod write;

use std::path::{Path, PathBuf};

use glam::DVec3;
use serde::{Deserialize, Serialize};

pub use crate::appearance::{
    Light, LightKind, LightSpace, MAX_LIGHTING_VALUE, Material, MaterialOverride, NormalSource,
};
pub use error::SceneError;
pub(crate) use error::position;
pub use model::{DEFAULT_MARGIN, Fit, Framing, UpAxis, frame, scene_around};
pub use parse::parse_scene_str;
pub use write::{mode_name, scene_to_toml};

/// Which terms of the lecture's model are evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Terms {
    /// I_a * ka (and the emission ke, which goes with it).
    pub ambient: bool,
    /// Lambert's I_f * kd * cos(phi), per light.
    pub diffuse: bool,
    /// Phong's (or Blinn's) I_f * ks * cos^n(alpha), per light.
    pub specular: bool,
}

impl Terms {
    /// The whole model (a scene file's default).
    pub const ALL: Terms = Terms {
        ambient: true,
        diffuse: true,
        specular: true,
    };

    /// No term (a black picture).
    pub const NONE: Terms = Terms {
        ambient: false,
        diffuse: false,
        specular: false,
    };

    /// Whether any term depends on the lights (and so on normals).
    pub fn uses_lights(self) -> bool {
        self.diffuse || self.specular
    }

    /// The names of the enabled terms, in the scene file's spelling.
    pub fn names(self) -> Vec<&'static str> {
        let terms = [
            (self.ambient, "ambient"),
            (self.diffuse, "diffuse"),
            (self.specular, "specular"),
        ];
        terms.into_iter().filter(|t| t.0).map(|t| t.1).collect()
    }
}

/// Where the colour is computed and how it fills a triangle (`shading.mode`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize, Serialize)]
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

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
/// Which triangles are not drawn (`shading.cull`).
pub enum Cull {
    /// Those facing away from the eye (counter-clockwise is the front, as in OpenGL).
    Back,
    /// None: both sides are drawn.
    None,
}

/// How the specular term measures the angle to the highlight.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum SpecularModel {
    /// The lecture's: cos(alpha) = R.V with R = 2N(N.L) - L.
    Phong,
    /// Blinn's half vector: cos(alpha) = N.H with H = normalize(L + V).
    Blinn,
}

/// The scene file's `[shading]` table.
#[derive(Clone, Debug, PartialEq)]
pub struct Shading {
    /// Flat, smooth (Gouraud) or per fragment.
    pub mode: ShadingMode,
    /// Face, vertex or the file's normals.
    pub normals: NormalSource,
    /// Degrees, in [0, 180]. 180 shares every normal at a welded position.
    pub crease_angle_deg: f64,
    /// Back faces culled or not.
    pub cull: Cull,
    /// The terms of the model evaluated (the rest are left out of the shader).
    pub terms: Terms,
    /// Phong's reflection vector or Blinn's half vector.
    pub specular: SpecularModel,
    /// Light the back of a surface with the opposite normal (seen only with cull = "none").
    pub two_sided: bool,
}

/// How the camera maps eye space to the image (gluPerspective or glOrtho).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// gluPerspective.
    Perspective {
        /// Vertical field of view in degrees, in (0, 180).
        fovy_deg: f64,
    },
    /// glOrtho, centred on the view axis.
    Orthographic {
        /// Height of the view volume; its width is height * aspect.
        height: f64,
    },
}

/// The scene file's `[camera]`: gluLookAt's eye, target and up, and the projection.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    /// Where the eye is, in world coordinates.
    pub eye: DVec3,
    /// The point it looks at (never the eye).
    pub target: DVec3,
    /// Which way is up in the picture (not along the view direction).
    pub up: DVec3,
    /// Perspective or orthographic.
    pub projection: Projection,
    /// Distance to the near clipping plane, > 0.
    pub near: f64,
    /// Distance to the far clipping plane, > near.
    pub far: f64,
}

/// The scene file's `[output]`: the picture's size and what shows where nothing is drawn.
#[derive(Clone, Debug, PartialEq)]
pub struct Output {
    /// Pixels across, 1..=16384.
    pub width: u32,
    /// Pixels down, 1..=16384.
    pub height: u32,
    /// Linear RGB of the empty pixels.
    pub background: DVec3,
}

/// What an object is made of: a model file or a built-in shape.
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// A model file, read by its extension (OBJ, PLY, STL, glTF, GLB); absolute or relative
    /// to the working directory, already resolved against the scene file's folder.
    Mesh(PathBuf),
    /// Radius 1, centred, with exact normals.
    Sphere {
        /// Bands from +y to -y, >= 2.
        stacks: u32,
        /// Segments around y, >= 3.
        slices: u32,
    },
    /// Edge 2, centred, faces parallel to the coordinate planes.
    Cube,
    /// 2 x 2 in the xz plane at y = 0, facing +y.
    Plane,
}

/// One `[[object]]`: its geometry placed in the world, M = T Rz Ry Rx S.
#[derive(Clone, Debug, PartialEq)]
pub struct Object {
    /// What is drawn.
    pub geometry: Geometry,
    /// T: where its origin goes.
    pub translate: DVec3,
    /// Degrees about x, then y, then z.
    pub rotate_deg: DVec3,
    /// S: the factor along each axis.
    pub scale: DVec3,
    /// The constants that replace its materials' own.
    pub material: MaterialOverride,
}

/// A scene, every value checked: what a scene file says (or the built-in Exercise 1).
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// The file the scene came from (None for the built-in default scene); errors name it.
    pub source: Option<PathBuf>,
    /// I_a.
    pub ambient: DVec3,
    /// The picture's size and background.
    pub output: Output,
    /// Where it is seen from.
    pub camera: Camera,
    /// How it is lit and shaded.
    pub shading: Shading,
    /// The lights, in the file's order (the shader's).
    pub lights: Vec<Light>,
    /// The objects, in the file's order.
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

    /// The built-in scene rendered when no file is given: the lecture's Exercise 1, kept as an
    /// example file so that the scene a user gets with no argument is one they can read, copy
    /// and edit.
    pub fn builtin_default() -> Scene {
        let text = include_str!("../../examples/exercise-1-yellow-metal.toml");
        let path = Path::new("examples/exercise-1-yellow-metal.toml");
        let mut scene = parse_scene_str(text, path)
            .expect("the built-in scene is valid (checked by a unit test)");
        scene.source = None;
        scene
    }

    /// A name for messages: the file, or `<built-in scene>`.
    pub fn display_name(&self) -> String {
        match &self.source {
            Some(p) => p.display().to_string(),
            None => "<built-in scene>".to_string(),
        }
    }
}
