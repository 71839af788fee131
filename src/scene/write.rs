//! A scene written back as a scene file (docs/scene-format.md) that the scene parser reads to
//! the same `Scene` and `gouraud render` draws identically: every value written, numbers in
//! Rust's shortest round-trip form, mesh paths absolute (they were resolved when the scene was
//! read, and the file may be saved elsewhere). The viewer's `s` and `gouraud render
//! --save-scene` write it.

use std::path::{Path, PathBuf};

use glam::DVec3;
use toml::{Table, Value};

use super::{
    Cull, Geometry, LightKind, LightSpace, NormalSource, Projection, Scene, ShadingMode,
    SpecularModel,
};

fn vec3(v: DVec3) -> Value {
    Value::Array(vec![
        Value::Float(v.x),
        Value::Float(v.y),
        Value::Float(v.z),
    ])
}

fn text(s: &str) -> Value {
    Value::String(s.to_string())
}

fn table(entries: Vec<(&str, Value)>) -> Table {
    entries
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect()
}

/// The scene as a scene file, its first line a comment naming `program` and the scene's
/// source.
pub fn scene_to_toml(scene: &Scene, program: &str) -> Result<String, String> {
    let mut doc = Table::new();
    doc.insert("ambient".into(), vec3(scene.ambient));
    if scene.strict {
        doc.insert("strict".into(), Value::Boolean(true));
    }
    if scene.allow_outside {
        doc.insert("allow_outside".into(), Value::Boolean(true));
    }
    let o = &scene.output;
    doc.insert(
        "output".into(),
        Value::Table(table(vec![
            ("width", Value::Integer(o.width.into())),
            ("height", Value::Integer(o.height.into())),
            ("background", vec3(o.background)),
        ])),
    );
    let c = &scene.camera;
    let mut camera = table(vec![
        ("eye", vec3(c.eye)),
        ("target", vec3(c.target)),
        ("up", vec3(c.up)),
        ("near", Value::Float(c.near)),
        ("far", Value::Float(c.far)),
    ]);
    match c.projection {
        Projection::Perspective { fovy_deg } => {
            camera.insert("projection".into(), text("perspective"));
            camera.insert("fovy".into(), Value::Float(fovy_deg));
        }
        Projection::Orthographic { height } => {
            camera.insert("projection".into(), text("orthographic"));
            camera.insert("ortho_height".into(), Value::Float(height));
        }
    }
    doc.insert("camera".into(), Value::Table(camera));
    let s = &scene.shading;
    doc.insert(
        "shading".into(),
        Value::Table(table(vec![
            ("mode", text(mode_name(s.mode))),
            (
                "normals",
                text(match s.normals {
                    NormalSource::Face => "face",
                    NormalSource::Vertex => "vertex",
                    NormalSource::File => "file",
                }),
            ),
            ("crease_angle", Value::Float(s.crease_angle_deg)),
            (
                "cull",
                text(match s.cull {
                    Cull::Back => "back",
                    Cull::None => "none",
                }),
            ),
            (
                "terms",
                Value::Array(s.terms.names().into_iter().map(text).collect()),
            ),
            (
                "specular",
                text(match s.specular {
                    SpecularModel::Phong => "phong",
                    SpecularModel::Blinn => "blinn",
                }),
            ),
            ("two_sided", Value::Boolean(s.two_sided)),
        ])),
    );
    if !scene.lights.is_empty() {
        let lights = scene.lights.iter().map(|l| {
            let mut t = table(vec![
                (
                    "space",
                    text(match l.space {
                        LightSpace::World => "world",
                        LightSpace::Camera => "camera",
                    }),
                ),
                ("color", vec3(l.color)),
            ]);
            // A directional light has neither a position nor a distance to attenuate by.
            if l.kind != LightKind::Directional {
                t.insert("position".into(), vec3(l.position));
                t.insert("attenuation".into(), vec3(l.attenuation));
            }
            match l.kind {
                LightKind::Point => {
                    t.insert("type".into(), text("point"));
                }
                LightKind::Directional => {
                    t.insert("type".into(), text("directional"));
                    t.insert("direction".into(), vec3(l.direction));
                }
                LightKind::Spot {
                    cutoff_deg,
                    exponent,
                } => {
                    t.insert("type".into(), text("spot"));
                    t.insert("direction".into(), vec3(l.direction));
                    t.insert("cutoff".into(), Value::Float(cutoff_deg));
                    t.insert("exponent".into(), Value::Float(exponent));
                }
            }
            Value::Table(t)
        });
        doc.insert("light".into(), Value::Array(lights.collect()));
    }
    let mut objects = Vec::new();
    for object in &scene.objects {
        let mut t = Table::new();
        match &object.geometry {
            Geometry::Mesh(path) => {
                let path = absolute(path)?;
                let path = path
                    .to_str()
                    .ok_or_else(|| format!("{}: the path is not UTF-8", path.display()))?;
                t.insert("mesh".into(), text(path));
            }
            Geometry::Sphere { stacks, slices } => {
                t.insert("shape".into(), text("sphere"));
                t.insert("stacks".into(), Value::Integer((*stacks).into()));
                t.insert("slices".into(), Value::Integer((*slices).into()));
            }
            Geometry::Cube => {
                t.insert("shape".into(), text("cube"));
            }
            Geometry::Plane => {
                t.insert("shape".into(), text("plane"));
            }
        }
        t.insert("translate".into(), vec3(object.translate));
        t.insert("rotate".into(), vec3(object.rotate_deg));
        t.insert("scale".into(), vec3(object.scale));
        let m = &object.material;
        let mut material = Table::new();
        for (key, value) in [("ka", m.ka), ("kd", m.kd), ("ks", m.ks), ("ke", m.ke)] {
            if let Some(v) = value {
                material.insert(key.into(), vec3(v));
            }
        }
        if let Some(n) = m.shininess {
            material.insert("shininess".into(), Value::Float(n));
        }
        if !material.is_empty() {
            t.insert("material".into(), Value::Table(material));
        }
        objects.push(Value::Table(t));
    }
    doc.insert("object".into(), Value::Array(objects));
    let body = toml::to_string(&doc).map_err(|e| e.to_string())?;
    Ok(format!(
        "# Written by {program} from {} (docs/scene-format.md).\n{body}",
        scene.display_name()
    ))
}

/// The scene format's name of a shading mode.
pub fn mode_name(mode: ShadingMode) -> &'static str {
    match mode {
        ShadingMode::Flat => "flat",
        ShadingMode::Smooth => "smooth",
        ShadingMode::Fragment => "fragment",
    }
}

fn absolute(path: &Path) -> Result<PathBuf, String> {
    std::path::absolute(path).map_err(|e| format!("{}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::parse_scene_str;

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
