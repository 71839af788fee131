//! `gouraud probe` as a user runs it, validation on: `rgb8` is the PNG's own pixel (every
//! pixel of a small scene), and the numbers agree with the lecture's model worked here in
//! f64 from the scene's definition (gluLookAt, the model matrix, the normal matrix, a ray
//! through the pixel centre), never with the code under test.

mod common;

use common::*;
use glam::{DMat3, DMat4, DVec3, DVec4};
use serde_json::Value;

fn probe_json(dir: &std::path::Path, scene: &str, pixels: &[(u32, u32)]) -> Vec<Value> {
    let mut args = vec!["probe".to_string(), scene.to_string(), "--json".to_string()];
    for (x, y) in pixels {
        args.push("--pixel".into());
        args.push(format!("{x},{y}"));
    }
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = gouraud(&args, dir);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: {l}")))
        .collect();
    assert_eq!(lines.len(), pixels.len(), "one JSON object per pixel");
    lines
}

fn render_png(dir: &std::path::Path, scene: &str) -> image::RgbImage {
    let out = gouraud(&["render", scene, "-o", "out.png"], dir);
    assert!(out.status.success(), "{}", stderr(&out));
    let img = image::open(dir.join("out.png")).unwrap().to_rgb8();
    std::fs::remove_file(dir.join("out.png")).unwrap();
    img
}

fn v3(v: &Value) -> DVec3 {
    let a = v.as_array().unwrap_or_else(|| panic!("not an array: {v}"));
    DVec3::new(
        a[0].as_f64().unwrap(),
        a[1].as_f64().unwrap(),
        a[2].as_f64().unwrap(),
    )
}

fn rgb8(v: &Value) -> [u8; 3] {
    let a = v.as_array().unwrap();
    [0, 1, 2].map(|i| a[i].as_u64().unwrap() as u8)
}

#[track_caller]
fn close(got: DVec3, want: DVec3, tol: f64, what: &str) {
    assert!(
        (got - want).abs().max_element() <= tol,
        "{what}: got {got:?}, want {want:?} (tolerance {tol})"
    );
}

const SPHERE: &str = r#"
ambient = [0.3, 0.3, 0.3]
[output]
width = 24
height = 20
background = [0.1, 0.2, 0.3]
[camera]
eye = [0.4, 0.5, 3.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fovy = 45.0
[shading]
mode = "MODE"
[[light]]
position = [2.0, 2.0, 3.0]
color = [1.0, 0.9, 0.8]
[[object]]
shape = "sphere"
stacks = 6
slices = 8
material = { ka = [0.3, 0.2, 0.1], kd = [0.6, 0.5, 0.2], ks = [0.6, 0.6, 0.6], shininess = 8.0 }
"#;

#[test]
fn rgb8_is_the_png_pixel_at_every_pixel_of_a_small_scene() {
    for mode in ["smooth", "flat", "fragment"] {
        let dir = write_scene(&SPHERE.replace("MODE", mode), &[]);
        let root = dir.dir.path();
        let png = render_png(root, "scene.toml");
        let pixels: Vec<(u32, u32)> = (0..20).flat_map(|y| (0..24).map(move |x| (x, y))).collect();
        let probes = probe_json(root, "scene.toml", &pixels);
        let mut hits = 0;
        let mut off = 0;
        for (p, &(x, y)) in probes.iter().zip(&pixels) {
            assert_eq!(p["pixel"], serde_json::json!([x, y]));
            assert_eq!(p["mode"], mode);
            let stored = rgb8(&p["rgb8"]);
            assert_eq!(stored, png.get_pixel(x, y).0, "{mode}: pixel {x},{y}");
            if p["background"] == true {
                assert!(p["triangle"].is_null() && p["object"].is_null());
                assert_eq!(p["vertices"].as_array().unwrap().len(), 0);
                assert_eq!(v3(&p["drawn"]), DVec3::new(0.1, 0.2, 0.3));
            } else {
                hits += 1;
                assert_eq!(p["object"], 0);
                assert_eq!(p["vertices"].as_array().unwrap().len(), 3);
                let key = mode;
                assert_eq!(v3(&p["drawn"]), v3(&p[key]));
            }
            // The f64 reconstruction predicts the byte up to float32 rounding; where it picks
            // another triangle than the device (at an edge) or the device's rounding crosses
            // a half step, it is one off, rarely more.
            let predicted = unorm8(v3(&p["drawn"]));
            if (0..3).any(|c| predicted[c].abs_diff(stored[c]) > 1) {
                off += 1;
            }
        }
        assert!(
            hits > 100,
            "{mode}: the sphere covers the middle ({hits} pixels)"
        );
        assert!(
            off <= pixels.len() / 50,
            "{mode}: {off} of {} pixels more than one level off the reconstruction",
            pixels.len()
        );
    }
}

/// gluLookAt, written here from its definition.
fn look_at(eye: DVec3, target: DVec3, up: DVec3) -> DMat4 {
    let f = (target - eye).normalize();
    let s = f.cross(up).normalize();
    let u = s.cross(f);
    DMat4::from_cols(
        DVec4::new(s.x, u.x, -f.x, 0.0),
        DVec4::new(s.y, u.y, -f.y, 0.0),
        DVec4::new(s.z, u.z, -f.z, 0.0),
        DVec4::new(-s.dot(eye), -u.dot(eye), f.dot(eye), 1.0),
    )
}

/// One triangle with a normal of its own at each corner (the OBJ's vn), moved, turned and
/// stretched, under two lights (one in world space, one in camera space).
const TRIANGLE_OBJ: &str = "v -1 -1 0\nv 1 -1 0\nv 0 1 0\n\
                            vn -0.5 -0.5 1\nvn 0.5 -0.5 1\nvn 0 0.5 1\n\
                            f 1//1 2//2 3//3\n";
const TRIANGLE: &str = r#"
ambient = [0.3, 0.3, 0.3]
[output]
width = 160
height = 120
background = [0.0, 0.0, 0.0]
[camera]
eye = [0.5, 0.8, 4.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fovy = 45.0
[shading]
mode = "smooth"
normals = "file"
[[light]]
position = [2.0, 3.0, 4.0]
color = [1.0, 0.9, 0.8]
[[light]]
position = [-3.0, 1.0, 2.0]
space = "camera"
color = [0.3, 0.4, 0.5]
[[object]]
mesh = "tri.obj"
translate = [0.25, 0.0, -0.5]
rotate = [0.0, 20.0, 0.0]
scale = [1.5, 1.0, 1.0]
material = { ka = [0.2, 0.2, 0.2], kd = [0.6, 0.4, 0.3], ks = [0.5, 0.5, 0.5], shininess = 12.0 }
"#;

/// What the test knows of the triangle scene, in eye space.
struct Known {
    positions: [DVec3; 3],
    normals: [DVec3; 3],
    lights: [RefLight; 2],
    material: RefMaterial,
    ambient: DVec3,
    /// Eye-space direction through pixel (x, y)'s centre.
    ray: Box<dyn Fn(u32, u32) -> DVec3>,
    project: Box<dyn Fn(DVec3) -> (f64, f64)>,
}

fn known() -> Known {
    let view = look_at(DVec3::new(0.5, 0.8, 4.0), DVec3::ZERO, DVec3::Y);
    let model = DMat4::from_translation(DVec3::new(0.25, 0.0, -0.5))
        * DMat4::from_rotation_y(20f64.to_radians())
        * DMat4::from_scale(DVec3::new(1.5, 1.0, 1.0));
    let mv = view * model;
    let normal_matrix = DMat3::from_mat4(mv).inverse().transpose();
    let object = [
        DVec3::new(-1.0, -1.0, 0.0),
        DVec3::new(1.0, -1.0, 0.0),
        DVec3::new(0.0, 1.0, 0.0),
    ];
    let file_normals = [
        DVec3::new(-0.5, -0.5, 1.0),
        DVec3::new(0.5, -0.5, 1.0),
        DVec3::new(0.0, 0.5, 1.0),
    ];
    let positions = object.map(|p| (mv * DVec4::from((p, 1.0))).truncate());
    let normals = file_normals.map(|n| (normal_matrix * n).normalize());
    let world_light = (view * DVec4::new(2.0, 3.0, 4.0, 1.0)).truncate();
    let (w, h) = (160.0, 120.0);
    let t = (45f64.to_radians() / 2.0).tan();
    Known {
        positions,
        normals,
        lights: [
            RefLight {
                position: world_light,
                color: DVec3::new(1.0, 0.9, 0.8),
            },
            RefLight {
                position: DVec3::new(-3.0, 1.0, 2.0),
                color: DVec3::new(0.3, 0.4, 0.5),
            },
        ],
        material: RefMaterial {
            ka: DVec3::splat(0.2),
            kd: DVec3::new(0.6, 0.4, 0.3),
            ks: DVec3::splat(0.5),
            n: 12.0,
        },
        ambient: DVec3::splat(0.3),
        // Row 0 at the top: y in the image grows downwards, eye-space y upwards.
        ray: Box::new(move |x, y| {
            let nx = (x as f64 + 0.5) / w * 2.0 - 1.0;
            let ny = (y as f64 + 0.5) / h * 2.0 - 1.0;
            DVec3::new(nx * t * w / h, -ny * t, -1.0)
        }),
        project: Box::new(move |p: DVec3| {
            let nx = p.x / (-p.z * t * w / h);
            let ny = -p.y / (-p.z * t);
            ((nx + 1.0) / 2.0 * w, (ny + 1.0) / 2.0 * h)
        }),
    }
}

#[test]
fn the_numbers_agree_with_the_lectures_model_worked_in_f64() {
    let dir = write_scene(TRIANGLE, &[("tri.obj", TRIANGLE_OBJ)]);
    let root = dir.dir.path();
    let k = known();
    // Pixels near the centre and near each corner of the triangle, as projected here.
    let targets = [
        [1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0],
        [0.7, 0.15, 0.15],
        [0.15, 0.7, 0.15],
        [0.15, 0.15, 0.7],
    ];
    let pixels: Vec<(u32, u32)> = targets
        .iter()
        .map(|w| {
            let p = k.positions[0] * w[0] + k.positions[1] * w[1] + k.positions[2] * w[2];
            let (x, y) = (k.project)(p);
            (x as u32, y as u32)
        })
        .collect();
    let png = render_png(root, "scene.toml");
    let probes = probe_json(root, "scene.toml", &pixels);
    // Float32 rounding of the uploaded positions and normals (OBJ values, the normalised
    // normals) and of the transforms: a few 1e-7 relative; 1e-5 leaves room.
    let tol = 1e-5;
    for (p, &(x, y)) in probes.iter().zip(&pixels) {
        assert_eq!(p["background"], false, "pixel {x},{y} hits the triangle");
        assert_eq!(
            (p["object"].as_u64(), p["triangle"].as_u64()),
            (Some(0), Some(0))
        );
        assert_eq!(p["front_facing"], true);
        let vertices = p["vertices"].as_array().unwrap();
        let mut colours = [DVec3::ZERO; 3];
        for (i, v) in vertices.iter().enumerate() {
            let (pos, n) = (k.positions[i], k.normals[i]);
            close(v3(&v["position"]), pos, tol, "eye-space position");
            close(v3(&v["normal"]), n, tol, "eye-space normal");
            let view = (-pos).normalize();
            let mut colour = k.ambient * k.material.ka;
            let lights = v["lights"].as_array().unwrap();
            assert_eq!(lights.len(), 2);
            for (j, l) in lights.iter().enumerate() {
                assert_eq!(l["light"], j);
                let light = k.lights[j];
                let ld = (light.position - pos).normalize();
                let ndl = n.dot(ld);
                let r = 2.0 * n * ndl - ld;
                let rv = r.dot(view);
                close(v3(&l["l"]), ld, tol, "L");
                close(v3(&l["r"]), r, tol, "R");
                let f = |key: &str| l[key].as_f64().unwrap();
                assert!(
                    (f("n_dot_l") - ndl).abs() < tol,
                    "N.L {} vs {ndl}",
                    f("n_dot_l")
                );
                assert!(
                    (f("r_dot_v") - rv).abs() < tol,
                    "R.V {} vs {rv}",
                    f("r_dot_v")
                );
                let diffuse = light.color * k.material.kd * ndl.max(0.0);
                let specular = if ndl > 0.0 {
                    light.color * k.material.ks * rv.max(0.0).powf(k.material.n)
                } else {
                    DVec3::ZERO
                };
                close(v3(&l["diffuse"]), diffuse, tol, "diffuse");
                close(v3(&l["specular"]), specular, tol, "specular");
                colour += diffuse + specular;
            }
            // And the same from the shared f64 formula of tests/common.
            let lecture = phong(pos, n, k.ambient, k.material, &k.lights);
            close(colour, lecture, 1e-12, "the two f64 evaluations");
            close(v3(&v["colour"]), colour, tol, "vertex colour");
            colours[i] = colour;
        }
        // The pixel centre's ray meets the triangle's plane at X; X's barycentric
        // coordinates are the perspective-correct weights.
        let d = (k.ray)(x, y);
        let [a, b, c] = k.positions;
        let normal = (b - a).cross(c - a);
        let hit = d * (a.dot(normal) / d.dot(normal));
        let area = |p: DVec3, q: DVec3, r: DVec3| (q - p).cross(r - p).dot(normal);
        let total = area(a, b, c);
        let w = [
            area(hit, b, c) / total,
            area(a, hit, c) / total,
            area(a, b, hit) / total,
        ];
        let got: Vec<f64> = p["barycentric"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        // The rasteriser snaps vertices to 1/256 pixel (the device's sub-pixel grid): for a
        // triangle ~100 pixels across, weights move by ~1e-4 at most.
        for i in 0..3 {
            assert!((got[i] - w[i]).abs() < 3e-4, "weights {got:?} vs {w:?}");
        }
        let smooth = colours[0] * got[0] + colours[1] * got[1] + colours[2] * got[2];
        close(v3(&p["smooth"]), smooth, tol, "smooth");
        close(v3(&p["flat"]), colours[2], tol, "flat: the last vertex's");
        let point = a * got[0] + b * got[1] + c * got[2];
        let n = k.normals[0] * got[0] + k.normals[1] * got[1] + k.normals[2] * got[2];
        close(v3(&p["fragment_position"]), point, tol, "interpolated P");
        let fragment = phong(point, n, k.ambient, k.material, &k.lights);
        close(v3(&p["fragment"]), fragment, tol, "fragment");
        let stored = rgb8(&p["rgb8"]);
        assert_eq!(stored, png.get_pixel(x, y).0);
        assert_close(stored, unorm8(smooth), 1, "the PNG holds the smooth colour");
    }
    // The four pixels differ in colour: the probe is not reading one pixel four times.
    let smooth: Vec<[u8; 3]> = probes.iter().map(|p| rgb8(&p["rgb8"])).collect();
    assert!(smooth.windows(2).any(|w| w[0] != w[1]), "{smooth:?}");
}

#[test]
fn the_text_output_names_the_lectures_quantities() {
    let dir = write_scene(TRIANGLE, &[("tri.obj", TRIANGLE_OBJ)]);
    let out = gouraud(
        &["probe", "scene.toml", "--pixel", "80,60", "--pixel", "0,0"],
        dir.dir.path(),
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8(out.stdout).unwrap();
    for needle in [
        "pixel 80,60: object 0, triangle 0 (front face)",
        "vertex 2, the last",
        "light 1: L = ",
        "N.L = ",
        "R.V = ",
        "barycentric (perspective-correct)",
        "flat     (vertex 2's colour)",
        "PNG (smooth mode): rgb8 = ",
        "pixel 0,0: background (0.000000, 0.000000, 0.000000)",
    ] {
        assert!(text.contains(needle), "{needle:?} in:\n{text}");
    }
}

#[test]
fn bad_pixels_are_bad_input_naming_the_option_and_what_is_allowed() {
    let dir = write_scene(TRIANGLE, &[("tri.obj", TRIANGLE_OBJ)]);
    let root = dir.dir.path();
    let cases: [(&[&str], &[&str]); 6] = [
        (
            &["--pixel", "160,5"],
            &[
                "--pixel",
                "160,5",
                "160x120",
                "x in 0..=159",
                "y in 0..=119",
            ],
        ),
        (
            &["--pixel", "3,120"],
            &["--pixel", "outside", "y in 0..=119"],
        ),
        (&["--pixel", "3"], &["--pixel", "'3'", "X,Y"]),
        (&["--pixel", "a,b"], &["--pixel", "X,Y"]),
        (&["--pixel", "-1,2"], &["--pixel", "X,Y"]),
        (
            &["--pixel", "1,2", "--pixel", "1,2,3"],
            &["--pixel", "'1,2,3'", "X,Y"],
        ),
    ];
    for (args, needles) in cases {
        let mut all = vec!["probe", "scene.toml"];
        all.extend_from_slice(args);
        let out = gouraud(&all, root);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        let message = stderr(&out);
        for needle in needles {
            assert!(
                message.contains(needle),
                "{args:?}: {needle:?} in {message}"
            );
        }
        assert!(out.stdout.is_empty(), "{args:?}: nothing printed");
    }
    // No --pixel at all: clap's usage error, also 2.
    let out = gouraud(&["probe", "scene.toml"], root);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("--pixel"), "{}", stderr(&out));
    // Nothing written beside the scene.
    let mut names: Vec<String> = std::fs::read_dir(root)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["scene.toml", "tri.obj"]);
}

#[test]
fn the_probes_triangles_are_the_f64_rasterisers_pixel_for_pixel() {
    // The library: `visible_fragments` covers exactly the pixels `render_f64` draws, and the
    // probe's colour of the scene's mode is render_f64's own, in every mode and with the
    // extras (a spot light with attenuation, Blinn, two-sided lighting of back faces).
    let extras = SPHERE
        .replace(
            "[shading]\n",
            "[shading]\ncull = \"none\"\ntwo_sided = true\nspecular = \"blinn\"\n",
        )
        .replace(
            "position = [2.0, 2.0, 3.0]",
            "position = [2.0, 2.0, 3.0]\ntype = \"spot\"\ndirection = [-2.0, -2.0, -3.0]\n\
             cutoff = 30.0\nexponent = 2.0\nattenuation = [1.0, 0.1, 0.0]",
        )
        // A plane turned away from the eye: its back faces show, lit from behind.
        .replace(
            "shape = \"sphere\"\nstacks = 6\nslices = 8",
            "shape = \"plane\"\nrotate = [-100.0, 20.0, 0.0]",
        );
    assert!(extras.contains("plane") && extras.contains("blinn"));
    for mode in ["smooth", "flat", "fragment"] {
        for text in [SPHERE, &extras] {
            let text = text.replace("MODE", mode);
            let scene = gouraud::scene::parse_scene_str(&text, std::path::Path::new("sphere.toml"))
                .unwrap_or_else(|e| panic!("{e}"));
            let prepared = gouraud::render::prepare(&scene).unwrap();
            let options = gouraud::reference::RasterOptions::default();
            let reference = gouraud::reference::render_f64(&prepared, options);
            let pixels: Vec<(u32, u32)> =
                (0..20).flat_map(|y| (0..24).map(move |x| (x, y))).collect();
            let fragments = gouraud::reference::visible_fragments(&prepared, options, &pixels);
            let image = reference.to_rgb8();
            let probes = gouraud::probe::probe_pixels(&prepared, &image, &pixels).unwrap();
            let mut backs = 0;
            for ((f, p), i) in fragments.iter().zip(&probes).zip(0..) {
                assert_eq!(f.is_some(), reference.covered[i], "pixel {:?}", pixels[i]);
                let w = f.map(|f| f.barycentric.iter().sum::<f64>()).unwrap_or(1.0);
                assert!((w - 1.0).abs() < 1e-12, "weights sum to 1: {w}");
                close(
                    p.drawn(),
                    reference.color[i],
                    1e-12,
                    "the reference's colour",
                );
                backs += p.surface.as_ref().is_some_and(|s| !s.front_facing) as usize;
            }
            if text.contains("two_sided") {
                assert!(backs > 0, "{mode}: some back face is probed");
            }
        }
    }
}
