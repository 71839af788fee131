//! The scene parser's unit tests: what valid scenes give (`accepted`), and how invalid ones
//! are refused (`refused`; tests/scene_errors.rs has every message word for word).

mod accepted;
mod refused;

use std::path::Path;

use super::{Scene, SceneError, parse_scene_str};

pub(super) const FILE: &str = "scenes/a.toml";

/// The smallest valid scene: one object, everything else defaulted.
pub(super) const CUBE: &str = "[[object]]\nshape = \"cube\"\n";

pub(super) fn parse(text: &str) -> Result<Scene, SceneError> {
    parse_scene_str(text, Path::new(FILE))
}

pub(super) fn error(text: &str) -> SceneError {
    match parse(text) {
        Ok(_) => panic!("accepted an invalid scene:\n{text}"),
        Err(e) => e,
    }
}

/// A scene with `table` holding `line`, and a cube.
pub(super) fn with(table: &str, line: &str) -> String {
    format!("[{table}]\n{line}\n\n{CUBE}")
}

/// Asserts the error names `key` (and `line`, 1-based, when given).
#[track_caller]
pub(super) fn assert_names(e: &SceneError, key: &str, line: Option<usize>) {
    assert_eq!(e.key(), Some(key), "{e}");
    if line.is_some() {
        assert_eq!(e.line(), line, "{e}");
    }
}

const FULL: &str = r#"
ambient = [0.3, 0.25, 0.2]

[output]
width = 640
height = 480
background = [0.1, 0.2, 0.3]

[camera]
eye = [1.0, 2.0, 5.0]
target = [0.0, 0.5, 0.0]
up = [0, 1, 0]
projection = "orthographic"
fovy = 45
ortho_height = 3.5
near = 0.5
far = 50.0

[shading]
mode = "flat"
normals = "face"
crease_angle = 30.0
cull = "none"
terms = ["specular", "ambient"]

[[light]]
position = [0.0, 2.0, 0.0]
space = "camera"
color = [0.0, 1.5, 0.0]

[[light]]
position = [-1, -2, -3]

[[object]]
mesh = "models/thing.obj"
translate = [1.0, 0.0, -1.0]
rotate = [90.0, 45.0, 0.0]
scale = [2.0, 2.0, -1.0]
material = { ka = [0.2, 0.2, 0.2], kd = [0.8, 0.7, 0.6], ks = [1.0, 1.0, 1.0], shininess = 32 }

[[object]]
shape = "sphere"
stacks = 8
slices = 16
material = { kd = [0.5, 0.5, 0.0] }
"#;
