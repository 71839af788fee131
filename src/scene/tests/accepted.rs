//! What valid scenes give: every value read, and the defaults of every key left out.

use std::path::{Path, PathBuf};

use glam::DVec3;

use super::{CUBE, FILE, FULL, assert_names, error, parse, with};
use crate::scene::*;

#[test]
fn full_scene_gives_every_value() {
    let s = parse(FULL).unwrap();
    assert_eq!(s.source.as_deref(), Some(Path::new(FILE)));
    assert_eq!(s.ambient, DVec3::new(0.3, 0.25, 0.2));
    assert_eq!(
        s.output,
        Output {
            width: 640,
            height: 480,
            background: DVec3::new(0.1, 0.2, 0.3),
        }
    );
    assert_eq!(
        s.camera,
        Camera {
            eye: DVec3::new(1.0, 2.0, 5.0),
            target: DVec3::new(0.0, 0.5, 0.0),
            up: DVec3::Y,
            projection: Projection::Orthographic { height: 3.5 },
            near: 0.5,
            far: 50.0,
        }
    );
    assert_eq!(
        s.shading,
        Shading {
            mode: ShadingMode::Flat,
            normals: NormalSource::Face,
            crease_angle_deg: 30.0,
            cull: Cull::None,
            terms: Terms {
                ambient: true,
                diffuse: false,
                specular: true,
            },
            specular: SpecularModel::Phong,
            two_sided: false,
        }
    );
    assert_eq!(
        s.lights,
        vec![
            Light::point(
                DVec3::new(0.0, 2.0, 0.0),
                LightSpace::Camera,
                DVec3::new(0.0, 1.5, 0.0),
            ),
            Light::point(DVec3::new(-1.0, -2.0, -3.0), LightSpace::World, DVec3::ONE),
        ]
    );
    assert_eq!(
        s.objects,
        vec![
            Object {
                geometry: Geometry::Mesh(PathBuf::from("scenes/models/thing.obj")),
                translate: DVec3::new(1.0, 0.0, -1.0),
                rotate_deg: DVec3::new(90.0, 45.0, 0.0),
                scale: DVec3::new(2.0, 2.0, -1.0),
                material: MaterialOverride {
                    ka: Some(DVec3::splat(0.2)),
                    kd: Some(DVec3::new(0.8, 0.7, 0.6)),
                    ks: Some(DVec3::ONE),
                    shininess: Some(32.0),
                    ke: None,
                },
            },
            Object {
                geometry: Geometry::Sphere {
                    stacks: 8,
                    slices: 16,
                },
                translate: DVec3::ZERO,
                rotate_deg: DVec3::ZERO,
                scale: DVec3::ONE,
                material: MaterialOverride {
                    kd: Some(DVec3::new(0.5, 0.5, 0.0)),
                    ..MaterialOverride::default()
                },
            },
        ]
    );
    // Keys not given keep the base material's.
    let m = s.objects[1].material.apply(Material::default());
    assert_eq!(m.ks, Material::default().ks);
}

#[test]
fn perspective_takes_fovy() {
    let s = parse(&with("camera", "fovy = 45\northo_height = 9")).unwrap();
    assert_eq!(
        s.camera.projection,
        Projection::Perspective { fovy_deg: 45.0 }
    );
}

#[test]
fn absent_keys_take_the_defaults() {
    let s = parse(CUBE).unwrap();
    assert_eq!(s.ambient, DVec3::splat(0.2));
    assert_eq!(
        s.output,
        Output {
            width: 512,
            height: 512,
            background: DVec3::ZERO,
        }
    );
    assert_eq!(
        s.camera,
        Camera {
            eye: DVec3::new(0.0, 0.0, 3.0),
            target: DVec3::ZERO,
            up: DVec3::Y,
            projection: Projection::Perspective { fovy_deg: 60.0 },
            near: 0.1,
            far: 100.0,
        }
    );
    assert_eq!(
        s.shading,
        Shading {
            mode: ShadingMode::Smooth,
            normals: NormalSource::Vertex,
            crease_angle_deg: 180.0,
            cull: Cull::Back,
            terms: Terms::ALL,
            specular: SpecularModel::Phong,
            two_sided: false,
        }
    );
    assert!(s.lights.is_empty());
    assert_eq!(
        s.objects,
        vec![Object {
            geometry: Geometry::Cube,
            translate: DVec3::ZERO,
            rotate_deg: DVec3::ZERO,
            scale: DVec3::ONE,
            material: MaterialOverride::default(),
        }]
    );
    let sphere = parse("[[object]]\nshape = \"sphere\"").unwrap();
    assert_eq!(
        sphere.objects[0].geometry,
        Geometry::Sphere {
            stacks: 32,
            slices: 64
        }
    );
    let plane = parse("[[object]]\nshape = \"plane\"").unwrap();
    assert_eq!(plane.objects[0].geometry, Geometry::Plane);
}

#[test]
fn empty_tables_take_the_defaults() {
    let text = format!("[output]\n[camera]\n[shading]\n{CUBE}\n[object.material]\n");
    let s = parse(&text).unwrap();
    assert_eq!(s, parse(CUBE).unwrap());
}

#[test]
fn ambient_may_stand_in_shading() {
    let s = parse(&with(
        "shading",
        "mode = \"flat\"\nambient = [0.5, 0.5, 0.5]",
    ))
    .unwrap();
    assert_eq!(s.ambient, DVec3::splat(0.5));
    let e = error(&format!(
        "ambient = [0.1, 0.1, 0.1]\n{}",
        with("shading", "ambient = [0.5, 0.5, 0.5]")
    ));
    assert_names(&e, "shading.ambient", Some(3));
}

#[test]
fn strict_is_a_top_level_key_or_stands_in_shading() {
    assert!(!parse(CUBE).unwrap().strict);
    assert!(parse(&format!("strict = true\n{CUBE}")).unwrap().strict);
    assert!(parse(&with("shading", "strict = true")).unwrap().strict);
    let e = error(&format!(
        "strict = false\n{}",
        with("shading", "strict = true")
    ));
    assert_names(&e, "shading.strict", Some(3));
    let e = error(&format!("strict = 1\n{CUBE}"));
    assert_names(&e, "strict", Some(1));
}

#[test]
fn mesh_paths_resolve_against_the_scene_folder() {
    let text = "[[object]]\nmesh = \"m/x.obj\"";
    let at = |file: &str| match parse_scene_str(text, Path::new(file)).unwrap().objects[0]
        .geometry
        .clone()
    {
        Geometry::Mesh(p) => p,
        other => panic!("{other:?}"),
    };
    assert_eq!(at("scenes/a.toml"), Path::new("scenes/m/x.obj"));
    assert_eq!(at("/abs/dir/a.toml"), Path::new("/abs/dir/m/x.obj"));
    assert_eq!(at("a.toml"), Path::new("m/x.obj"));
    let absolute = parse("[[object]]\nmesh = \"/data/x.obj\"").unwrap();
    assert_eq!(
        absolute.objects[0].geometry,
        Geometry::Mesh(PathBuf::from("/data/x.obj"))
    );
}

#[test]
fn the_example_scene_parses() {
    let text = include_str!("../../../examples/exercise-1-yellow-metal.toml");
    let s = parse_scene_str(text, Path::new("examples/exercise-1-yellow-metal.toml")).unwrap();
    assert_eq!(s.ambient, DVec3::splat(0.5));
    assert_eq!(
        s.camera.projection,
        Projection::Perspective { fovy_deg: 50.0 }
    );
    assert_eq!(s.lights[0].space, LightSpace::Camera);
    assert_eq!(s.objects[0].material.shininess, Some(40.0));
}

#[test]
fn the_peers_scenes_parse_if_present() {
    let Ok(dir) = std::fs::read_dir(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/peers/scenes"
    )) else {
        return;
    };
    for entry in dir.flatten() {
        let path = entry.path();
        if path.extension().is_some_and(|e| e == "toml") {
            Scene::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
        }
    }
}

#[test]
fn builtin_scene_parses() {
    let s = Scene::builtin_default();
    assert_eq!(s.lights.len(), 1);
    assert_eq!(s.objects.len(), 1);
}
