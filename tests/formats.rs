//! The models people have (issue 13): one mesh written as OBJ, PLY (ascii, binary LE and BE),
//! STL (ascii, binary), glTF (embedded and external buffer) and GLB renders the same PNG;
//! vertex colours stand for kd and ka; smoothing groups hold; a bare model renders framed,
//! its default scene saved and drawn again the same; truncated binary files are bad input
//! naming the file and the byte.

mod common;

#[path = "common/models.rs"]
mod models;

use std::path::Path;

use common::{gouraud, stderr, validating};
use glam::DVec3;
use gouraud::render::{self, RgbImage};
use gouraud::scene::Scene;
use models::Model;

/// Writes `files` into `dir` and renders `toml` (as `dir/scene.toml`) with validation.
fn render_in(dir: &Path, toml: &str, files: &[(String, Vec<u8>)]) -> RgbImage {
    for (name, bytes) in files {
        std::fs::write(dir.join(name), bytes).unwrap();
    }
    let path = dir.join("scene.toml");
    std::fs::write(&path, toml).unwrap();
    let scene = Scene::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
    let (image, _) =
        render::render_scene(&scene, &validating()).unwrap_or_else(|e| panic!("{toml}\n{e}"));
    image
}

fn scene(mesh: &str, mode: &str, normals: &str, material: &str) -> String {
    format!(
        "[output]\nwidth = 96\nheight = 96\n[camera]\neye = [0.4, 0.9, 2.8]\n\
         [shading]\nmode = \"{mode}\"\nnormals = \"{normals}\"\n\
         [[light]]\nposition = [2.0, 3.0, 4.0]\n\
         [[object]]\nmesh = \"{mesh}\"\nrotate = [0.0, 25.0, 0.0]\nmaterial = {{ {material} }}\n"
    )
}

/// The largest channel difference between two images of the same size.
fn max_difference(a: &RgbImage, b: &RgbImage) -> u8 {
    assert_eq!(a.dimensions(), b.dimensions());
    a.pixels()
        .zip(b.pixels())
        .flat_map(|(p, q)| (0..3).map(move |c| p.0[c].abs_diff(q.0[c])))
        .max()
        .unwrap_or(0)
}

fn lit_pixels(img: &RgbImage) -> usize {
    img.pixels().filter(|p| p.0 != [0, 0, 0]).count()
}

#[test]
fn one_mesh_in_every_format_renders_the_same_png() {
    let model = Model::sphere(6, 10);
    let dir = tempfile::tempdir().unwrap();
    let material = "ks = [0.4, 0.4, 0.4], shininess = 20.0";
    for (mode, normals) in [
        ("flat", "face"),
        ("smooth", "face"),
        ("smooth", "vertex"),
        ("fragment", "vertex"),
    ] {
        let mut first: Option<(String, RgbImage)> = None;
        for (name, files) in model.all_formats() {
            let img = render_in(dir.path(), &scene(&name, mode, normals, material), &files);
            match &first {
                None => {
                    assert!(lit_pixels(&img) > 2000, "{name}: {}", lit_pixels(&img));
                    first = Some((name, img));
                }
                // Every reader welds by value, so even vertex normals agree bit for bit.
                Some((first_name, want)) => assert!(
                    img == *want,
                    "{mode} {normals}: {name} renders otherwise than {first_name} (max \
                     difference {})",
                    max_difference(&img, want)
                ),
            }
        }
    }
    // The file's normals: OBJ vn, PLY nx ny nz and glTF NORMAL the same; STL's facet normals
    // are face normals (within rounding: normalised again from their f32).
    let obj_faces = render_in(dir.path(), &scene("m.obj", "smooth", "face", material), &[]);
    let obj_file = render_in(dir.path(), &scene("m.obj", "smooth", "file", material), &[]);
    assert!(
        max_difference(&obj_file, &obj_faces) > 8,
        "vn differ from faces"
    );
    for (name, files) in model.all_formats() {
        let img = render_in(
            dir.path(),
            &scene(&name, "smooth", "file", material),
            &files,
        );
        if name.ends_with(".stl") {
            let d = max_difference(&img, &obj_faces);
            assert!(d <= 1, "{name}: facet normals {d} levels off face normals");
        } else {
            assert!(img == obj_file, "{name}: file normals");
        }
    }
}

#[test]
fn vertex_colours_render_the_same_in_obj_ply_and_gltf() {
    let model = Model::sphere(6, 10).with_colors();
    let dir = tempfile::tempdir().unwrap();
    let material = "ks = [0.4, 0.4, 0.4], shininess = 20.0";
    for mode in ["flat", "smooth", "fragment"] {
        let mut first: Option<(String, RgbImage)> = None;
        for (name, files) in model.all_formats() {
            if name.ends_with(".stl") {
                continue;
            }
            let img = render_in(dir.path(), &scene(&name, mode, "vertex", material), &files);
            match &first {
                None => first = Some((name, img)),
                Some((first_name, want)) => {
                    assert!(img == *want, "{mode}: {name} otherwise than {first_name}")
                }
            }
        }
        // The colours count: without them the picture differs.
        let plain = Model::sphere(6, 10);
        let img = render_in(
            dir.path(),
            &scene("plain.ply", mode, "vertex", material),
            &[("plain.ply".to_string(), plain.ply("ascii"))],
        );
        assert!(max_difference(&img, &first.unwrap().1) > 30, "{mode}");
    }
}

/// An OBJ quad (two triangles) with the same colour `c` at every vertex, and an MTL whose
/// Ka and Kd are `c`: the colours are the material per vertex, so both draw the same.
#[test]
fn a_vertex_colour_is_kd_and_ka_unless_the_scene_gives_them() {
    let dir = tempfile::tempdir().unwrap();
    let c = [0.75f32, 0.5, 0.25];
    let quad = |colour: bool| {
        let mut s = String::new();
        for p in [[-1, -1], [1, -1], [1, 1], [-1, 1]] {
            s += &format!("v {} {} 0", p[0], p[1]);
            if colour {
                s += &format!(" {} {} {}", c[0], c[1], c[2]);
            }
            s += "\n";
        }
        s + "f 1 2 3 4\n"
    };
    let mtl = |ka: [f32; 3], kd: [f32; 3]| {
        format!(
            "newmtl m\nKa {} {} {}\nKd {} {} {}\n",
            ka[0], ka[1], ka[2], kd[0], kd[1], kd[2]
        )
    };
    let files = |obj: String, mtl: String| {
        vec![
            ("q.obj".to_string(), obj.into_bytes()),
            ("m.mtl".to_string(), mtl.into_bytes()),
        ]
    };
    let with_mtl = |obj: String| format!("mtllib m.mtl\nusemtl m\n{obj}");
    let scene = |material: &str, mode: &str| {
        format!(
            "ambient = [0.3, 0.3, 0.3]\n[output]\nwidth = 48\nheight = 48\n\
             [shading]\nmode = \"{mode}\"\n[[light]]\nposition = [1.0, 2.0, 3.0]\n\
             [[object]]\nmesh = \"q.obj\"\nmaterial = {{ {material} }}\n"
        )
    };
    let gold = [0.9f32, 0.8, 0.1];
    for mode in ["flat", "smooth", "fragment"] {
        // Colours as kd and ka: the MTL (with other constants) loses to them.
        let coloured = render_in(
            dir.path(),
            &scene("ks = [0.0, 0.0, 0.0]", mode),
            &files(with_mtl(quad(true)), mtl([0.1; 3], [0.1; 3])),
        );
        let by_mtl = render_in(
            dir.path(),
            &scene("ks = [0.0, 0.0, 0.0]", mode),
            &files(with_mtl(quad(false)), mtl(c, c)),
        );
        assert!(lit_pixels(&by_mtl) > 500, "{}", lit_pixels(&by_mtl));
        assert!(coloured == by_mtl, "{mode}: colours as kd and ka");
        // The scene gives kd: the colours are ka only.
        let coloured = render_in(
            dir.path(),
            &scene("kd = [0.9, 0.8, 0.1]", mode),
            &files(with_mtl(quad(true)), mtl([0.1; 3], [0.1; 3])),
        );
        let by_mtl = render_in(
            dir.path(),
            &scene("kd = [0.9, 0.8, 0.1]", mode),
            &files(with_mtl(quad(false)), mtl(c, gold)),
        );
        assert!(coloured == by_mtl, "{mode}: colours as ka");
        // ka and kd given: the colours stand for nothing, and are not uploaded.
        let both = "ka = [0.2, 0.2, 0.2], kd = [0.9, 0.8, 0.1]";
        let coloured = render_in(
            dir.path(),
            &scene(both, mode),
            &files(with_mtl(quad(true)), mtl([0.1; 3], [0.1; 3])),
        );
        let plain = render_in(
            dir.path(),
            &scene(both, mode),
            &files(with_mtl(quad(false)), mtl([0.1; 3], [0.1; 3])),
        );
        assert!(coloured == plain, "{mode}: colours unused");
    }
}

/// The probe's f64 numbers for a coloured mesh: each vertex's colour and material, and the
/// colour the PNG holds, in every mode.
#[test]
fn the_probe_reads_the_vertex_colours() {
    let model = Model::sphere(6, 10).with_colors();
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.ply"), model.ply("binary_little_endian")).unwrap();
    for mode in ["flat", "smooth", "fragment"] {
        let toml = scene(
            "m.ply",
            mode,
            "vertex",
            "ks = [0.4, 0.4, 0.4], shininess = 20.0",
        );
        let path = dir.path().join("scene.toml");
        std::fs::write(&path, toml).unwrap();
        let scene = Scene::from_file(&path).unwrap();
        let prepared = render::prepare(&scene).unwrap();
        assert!(prepared.plan.vertex_colors);
        let gpu = gouraud::vk::Gpu::new(&validating()).unwrap();
        let pixels: Vec<(u32, u32)> = (20..76)
            .step_by(7)
            .flat_map(|y| (20..76).step_by(7).map(move |x| (x, y)))
            .collect();
        let probes = gouraud::probe::render_and_probe(&gpu, &prepared, &pixels).unwrap();
        let mut surfaces = 0;
        for p in &probes {
            let Some(s) = &p.surface else { continue };
            surfaces += 1;
            let mesh = &prepared.objects[0].mesh;
            for v in &s.vertices {
                let c = v.vertex_color.expect("a coloured vertex");
                let uploaded = mesh.colors.as_ref().unwrap()[v.index as usize];
                assert_eq!(c, DVec3::from(uploaded.map(f64::from)));
                assert_eq!((v.material.kd, v.material.ka), (c, c));
                // Ia * ka with the default Ia, no emission.
                assert_eq!(v.constant, 0.2 * c);
            }
            let want = match mode {
                "flat" => s.flat,
                "smooth" => s.smooth,
                _ => s.fragment,
            };
            common::assert_close(
                p.rgb8,
                common::unorm8(want),
                1,
                &format!("{mode} {:?}", p.pixel),
            );
        }
        assert!(surfaces > 20, "{mode}: {surfaces} pixels on the sphere");
    }
}

/// A cube of six quads (OBJ), in the smoothing groups `groups` gives each face.
fn cube_obj(groups: impl Fn(usize) -> Option<&'static str>) -> String {
    let mut s = String::new();
    for i in 0..8 {
        let c = |bit: usize| if i & bit != 0 { 1 } else { -1 };
        s += &format!("v {} {} {}\n", c(1), c(2), c(4));
    }
    // Counter-clockwise from outside (vertex i: x = bit 0, y = bit 1, z = bit 2).
    let faces = [
        [1, 3, 7, 5],
        [0, 4, 6, 2],
        [2, 6, 7, 3],
        [0, 1, 5, 4],
        [4, 5, 7, 6],
        [0, 2, 3, 1],
    ];
    for (k, f) in faces.iter().enumerate() {
        if let Some(g) = groups(k) {
            s += &format!("s {g}\n");
        }
        s += &format!("f {} {} {} {}\n", f[0] + 1, f[1] + 1, f[2] + 1, f[3] + 1);
    }
    s
}

#[test]
fn smoothing_groups_hold_under_vertex_normals() {
    let dir = tempfile::tempdir().unwrap();
    let scene = |normals: &str| {
        format!(
            "[output]\nwidth = 64\nheight = 64\n[camera]\neye = [2.5, 3.0, 4.0]\n\
             [shading]\nnormals = \"{normals}\"\n[[light]]\nposition = [3.0, 5.0, 4.0]\n\
             [[object]]\nmesh = \"cube.obj\"\n\
             material = {{ ks = [0.5, 0.5, 0.5], shininess = 10.0 }}\n"
        )
    };
    let draw = |obj: String, normals: &str| {
        render_in(
            dir.path(),
            &scene(normals),
            &[("cube.obj".to_string(), obj.into_bytes())],
        )
    };
    let plain_face = draw(cube_obj(|_| None), "face");
    let plain_vertex = draw(cube_obj(|_| None), "vertex");
    assert!(max_difference(&plain_face, &plain_vertex) > 20);
    const GROUPS: [&str; 6] = ["1", "2", "3", "4", "5", "6"];
    // Six groups: face normals. Every face `s off` (or `s 0`): face normals.
    assert!(draw(cube_obj(|k| Some(GROUPS[k])), "vertex") == plain_face);
    assert!(draw(cube_obj(|_| Some("off")), "vertex") == plain_face);
    assert!(draw(cube_obj(|k| (k == 0).then_some("0")), "vertex") == plain_face);
    // One group: the vertex normals of a file without `s` lines, bit for bit.
    assert!(draw(cube_obj(|k| (k == 0).then_some("1")), "vertex") == plain_vertex);
    // Two groups: neither.
    let two = draw(cube_obj(|k| Some(if k < 2 { "1" } else { "2" })), "vertex");
    assert!(two != plain_face && two != plain_vertex);
}

#[test]
fn a_bare_model_renders_framed_and_its_saved_scene_draws_the_same() {
    let dir = tempfile::tempdir().unwrap();
    let model = Model::sphere(8, 12).with_colors();
    // Far from the origin and small: the default scene frames it whatever its place.
    let mut moved = model.clone();
    for p in &mut moved.positions {
        *p = [p[0] * 0.01 + 50.0, p[1] * 0.01 - 7.0, p[2] * 0.01];
    }
    let mut images = Vec::new();
    for (name, files) in moved.all_formats() {
        for (file, bytes) in &files {
            std::fs::write(dir.path().join(file), bytes).unwrap();
        }
        let png = format!("{name}.png");
        let saved = format!("{name}.toml");
        let out = gouraud(
            &["render", &name, "-o", &png, "--save-scene", &saved],
            dir.path(),
        );
        assert!(out.status.success(), "{name}: {}", stderr(&out));
        let img = image::open(dir.path().join(&png)).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (800, 600));
        // Framed: the bounding sphere fills 90% of the view's height, centred.
        let lit: Vec<(u32, u32)> = img
            .enumerate_pixels()
            .filter(|(_, _, p)| p.0 != [0, 0, 0])
            .map(|(x, y, _)| (x, y))
            .collect();
        assert!(lit.len() > 50_000, "{name}: {} lit pixels", lit.len());
        let (xs, ys): (Vec<u32>, Vec<u32>) = lit.iter().copied().unzip();
        let middle = |v: &[u32]| (v.iter().min().unwrap() + v.iter().max().unwrap()) / 2;
        assert!(
            middle(&xs).abs_diff(400) < 20 && middle(&ys).abs_diff(300) < 40,
            "{name}"
        );
        // The saved scene draws the same picture.
        let again = gouraud(&["render", &saved, "-o", "again.png"], dir.path());
        assert!(again.status.success(), "{name}: {}", stderr(&again));
        let img2 = image::open(dir.path().join("again.png")).unwrap().to_rgb8();
        assert!(img == img2, "{name}: the saved scene draws otherwise");
        if !name.ends_with(".stl") {
            images.push((name, img));
        }
    }
    // --mode, --normals and --terms apply to a bare model too.
    let out = gouraud(
        &[
            "render",
            "le.ply",
            "-o",
            "flat.png",
            "--mode",
            "flat",
            "--normals",
            "face",
            "--terms",
            "ambient",
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let flat = image::open(dir.path().join("flat.png")).unwrap().to_rgb8();
    assert!(flat != images[0].1);
    // The probe and the bench take a bare model as well.
    let out = gouraud(&["probe", "m.glb", "--pixel", "400,300"], dir.path());
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(String::from_utf8_lossy(&out.stdout).contains("vertex colour"));
}

#[test]
fn a_truncated_binary_file_is_bad_input_naming_it_and_the_byte() {
    let dir = tempfile::tempdir().unwrap();
    let model = Model::sphere(4, 6);
    let cases = [
        (
            "cut.ply",
            model.ply("binary_little_endian"),
            "cut.ply: at byte ",
        ),
        ("cut.stl", model.stl_binary(), "cut.stl: at byte "),
        ("cut.glb", model.glb(), "cut.glb: at byte "),
    ];
    for (name, bytes, needle) in cases {
        // Cut in the last few bytes: the headers are whole, an element or chunk is not.
        std::fs::write(dir.path().join(name), &bytes[..bytes.len() - 7]).unwrap();
        let out = gouraud(&["render", name, "-o", "x.png"], dir.path());
        let msg = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{name}: {msg}");
        assert!(
            msg.contains(needle) && msg.contains("truncated") || msg.contains("past the end"),
            "{name}: {msg}"
        );
        assert!(msg.contains(needle), "{name}: {msg}");
        assert!(!msg.contains("panicked"), "{name}: {msg}");
        assert!(!dir.path().join("x.png").exists());
    }
}
