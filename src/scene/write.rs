//! A scene written back as a scene file (docs/scene-format.md) that the scene parser reads to
//! the same `Scene` and `gouraud render` draws identically: every value written, numbers in
//! Rust's shortest round-trip form, mesh paths absolute (they were resolved when the scene was
//! read, and the file may be saved elsewhere). The viewer's `s` and `gouraud render
//! --save-scene` write it.

use glam::DVec3;
use serde::Serialize;

use super::{
    Cull, Geometry, Light, LightKind, LightSpace, MaterialOverride, NormalSource, Object,
    Projection, Scene, ShadingMode, SpecularModel,
};

/// The scene as a scene file, its first line a comment naming `program` and the scene's
/// source.
pub fn scene_to_toml(scene: &Scene, program: &str) -> Result<String, String> {
    let file = File {
        ambient: scene.ambient.to_array(),
        strict: scene.strict.then_some(true),
        allow_outside: scene.allow_outside.then_some(true),
        output: FileOutput {
            width: scene.output.width,
            height: scene.output.height,
            background: scene.output.background.to_array(),
        },
        camera: camera(scene),
        shading: shading(scene),
        light: scene.lights.iter().map(light).collect(),
        object: scene.objects.iter().map(object).collect::<Result<_, _>>()?,
    };
    let body = toml::to_string(&file).map_err(|e| e.to_string())?;
    Ok(format!(
        "# Written by {program} from {} (docs/scene-format.md).\n{body}",
        scene.display_name()
    ))
}

// The scene format's tables, as written: every value the scene holds, optional keys only
// where they are set (the toml crate leaves out a key whose value is None).

#[derive(Serialize)]
struct File {
    ambient: [f64; 3],
    strict: Option<bool>,
    allow_outside: Option<bool>,
    output: FileOutput,
    camera: FileCamera,
    shading: FileShading,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    light: Vec<FileLight>,
    object: Vec<FileObject>,
}

#[derive(Serialize)]
struct FileOutput {
    width: u32,
    height: u32,
    background: [f64; 3],
}

#[derive(Serialize)]
struct FileCamera {
    eye: [f64; 3],
    target: [f64; 3],
    up: [f64; 3],
    near: f64,
    far: f64,
    projection: &'static str,
    fovy: Option<f64>,
    ortho_height: Option<f64>,
}

#[derive(Serialize)]
struct FileShading {
    mode: ShadingMode,
    normals: NormalSource,
    crease_angle: f64,
    cull: Cull,
    terms: Vec<&'static str>,
    specular: SpecularModel,
    two_sided: bool,
}

#[derive(Serialize)]
struct FileLight {
    space: LightSpace,
    color: [f64; 3],
    #[serde(rename = "type")]
    kind: &'static str,
    /// A directional light has neither a position nor a distance to attenuate by.
    position: Option<[f64; 3]>,
    attenuation: Option<[f64; 3]>,
    direction: Option<[f64; 3]>,
    cutoff: Option<f64>,
    exponent: Option<f64>,
}

#[derive(Serialize)]
struct FileObject {
    mesh: Option<String>,
    shape: Option<&'static str>,
    stacks: Option<u32>,
    slices: Option<u32>,
    translate: [f64; 3],
    rotate: [f64; 3],
    scale: [f64; 3],
    /// None where the object overrides no constant.
    material: Option<FileMaterial>,
}

#[derive(Serialize)]
struct FileMaterial {
    ka: Option<[f64; 3]>,
    kd: Option<[f64; 3]>,
    ks: Option<[f64; 3]>,
    ke: Option<[f64; 3]>,
    shininess: Option<f64>,
}

fn camera(scene: &Scene) -> FileCamera {
    let c = &scene.camera;
    let (projection, fovy, ortho_height) = match c.projection {
        Projection::Perspective { fovy_deg } => ("perspective", Some(fovy_deg), None),
        Projection::Orthographic { height } => ("orthographic", None, Some(height)),
    };
    FileCamera {
        eye: c.eye.to_array(),
        target: c.target.to_array(),
        up: c.up.to_array(),
        near: c.near,
        far: c.far,
        projection,
        fovy,
        ortho_height,
    }
}

fn shading(scene: &Scene) -> FileShading {
    let s = &scene.shading;
    FileShading {
        mode: s.mode,
        normals: s.normals,
        crease_angle: s.crease_angle_deg,
        cull: s.cull,
        terms: s.terms.names(),
        specular: s.specular,
        two_sided: s.two_sided,
    }
}

fn light(l: &Light) -> FileLight {
    let placed = (l.kind != LightKind::Directional).then_some(());
    let aimed = (l.kind != LightKind::Point).then_some(l.direction.to_array());
    let (kind, cutoff, exponent) = match l.kind {
        LightKind::Point => ("point", None, None),
        LightKind::Directional => ("directional", None, None),
        LightKind::Spot {
            cutoff_deg,
            exponent,
        } => ("spot", Some(cutoff_deg), Some(exponent)),
    };
    FileLight {
        space: l.space,
        color: l.color.to_array(),
        kind,
        position: placed.map(|()| l.position.to_array()),
        attenuation: placed.map(|()| l.attenuation.to_array()),
        direction: aimed,
        cutoff,
        exponent,
    }
}

fn object(o: &Object) -> Result<FileObject, String> {
    let (mesh, shape, stacks, slices) = match &o.geometry {
        Geometry::Mesh(path) => {
            let path = std::path::absolute(path).map_err(|e| format!("{}: {e}", path.display()))?;
            let text = path
                .to_str()
                .ok_or_else(|| format!("{}: the path is not UTF-8", path.display()))?;
            (Some(text.to_string()), None, None, None)
        }
        Geometry::Sphere { stacks, slices } => (None, Some("sphere"), Some(*stacks), Some(*slices)),
        Geometry::Cube => (None, Some("cube"), None, None),
        Geometry::Plane => (None, Some("plane"), None, None),
    };
    let m = &o.material;
    let v = |v: Option<DVec3>| v.map(|d| d.to_array());
    Ok(FileObject {
        mesh,
        shape,
        stacks,
        slices,
        translate: o.translate.to_array(),
        rotate: o.rotate_deg.to_array(),
        scale: o.scale.to_array(),
        material: (*m != MaterialOverride::default()).then(|| FileMaterial {
            ka: v(m.ka),
            kd: v(m.kd),
            ks: v(m.ks),
            ke: v(m.ke),
            shininess: m.shininess,
        }),
    })
}

/// The scene format's name of a shading mode.
pub fn mode_name(mode: ShadingMode) -> &'static str {
    match mode {
        ShadingMode::Flat => "flat",
        ShadingMode::Smooth => "smooth",
        ShadingMode::Fragment => "fragment",
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::parse_scene_str;
    use std::path::Path;

    /// Parses `text` as if it were the file `dir/scene.toml`.
    fn parse(text: &str, dir: &Path) -> Scene {
        parse_scene_str(text, &dir.join("scene.toml")).unwrap_or_else(|e| panic!("{e}\n{text}"))
    }

    /// Saving and reading back gives the same scene, but for `source` (the file read).
    fn assert_round_trip(scene: &Scene, dir: &Path) {
        let text = scene_to_toml(scene, "a test").unwrap();
        let mut back = parse(&text, dir);
        back.source = scene.source.clone();
        assert_eq!(&back, scene, "{text}");
    }

    #[test]
    fn the_builtin_scene_round_trips() {
        let dir = tempfile::tempdir().unwrap();
        assert_round_trip(&Scene::builtin_default(), dir.path());
    }

    #[test]
    fn every_key_and_awkward_numbers_round_trip() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(
            dir.path().join("m.obj"),
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        )
        .unwrap();
        let text = r#"
ambient = [0.1, 0.30000000000000004, 1e-7]
[output]
width = 33
height = 17
background = [0.0, 0.5, 1.0]
[camera]
eye = [0.1, 0.2, 3.3333333333333335]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
projection = "orthographic"
ortho_height = 2.5
near = 1e-5
far = 1e5
[shading]
mode = "fragment"
normals = "file"
crease_angle = 33.3
cull = "none"
terms = ["diffuse", "specular"]
specular = "blinn"
two_sided = true
[[light]]
type = "spot"
position = [1.0, 2.0, 3.0]
direction = [0.0, -1.0, 0.0]
cutoff = 30.0
exponent = 2.0
attenuation = [1.0, 0.5, 0.25]
space = "camera"
color = [1.0, 0.5, 1e15]
[[light]]
type = "directional"
direction = [0.0, 0.0, -1.0]
color = [0.2, 0.2, 0.2]
[[light]]
position = [-1.0, 0.0, 0.0]
[[object]]
mesh = "m.obj"
material = { kd = [0.8, 0.1, 0.1], shininess = 10000.0 }
[[object]]
shape = "sphere"
stacks = 7
slices = 9
translate = [1.5, -2.0, 0.25]
rotate = [10.0, 20.0, 30.0]
scale = [1.0, -2.0, 0.5]
material = { ka = [0.2, 0.2, 0.2], kd = [0.1, 0.2, 0.3], ks = [0.9, 0.9, 0.9], shininess = 0.0, ke = [0.0, 0.1, 0.0] }
[[object]]
shape = "cube"
[[object]]
shape = "plane"
"#;
        let scene = parse(text, dir.path());
        assert_round_trip(&scene, dir.path());
        // Read from another folder, the mesh is still found: its path is absolute.
        let other = tempfile::tempdir().unwrap();
        let saved = scene_to_toml(&scene, "a test").unwrap();
        let back = parse(&saved, other.path());
        assert_eq!(back.objects[0].geometry, scene.objects[0].geometry);
    }
}
