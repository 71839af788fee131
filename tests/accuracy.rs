//! The f64 references (src/reference) against the renderer on lavapipe, validation on, and
//! against values worked out by hand: the exact ray cast is what every mode approximates, the
//! f64 pipeline is the renderer without its float32 rounding.

mod common;

use common::*;
use gouraud::reference::{self, RasterOptions};
use gouraud::render::{self, PreparedScene, RgbImage};
use gouraud::scene::{Scene, ShadingMode};
use gouraud::vk::Gpu;

const SPHERE: &str = r#"
ambient = [0.5, 0.5, 0.5]
[output]
width = 96
height = 96
[camera]
eye = [0.0, 0.0, 3.0]
target = [0.0, 0.0, 0.0]
fovy = 50.0
[shading]
mode = "smooth"
normals = "vertex"
[[light]]
position = [0.0, 2.0, 0.0]
space = "camera"
color = [0.0, 1.0, 0.0]
[[object]]
shape = "sphere"
stacks = 16
slices = 32
material = { ka = [0.5, 0.5, 0.0], kd = [0.5, 0.5, 0.0], ks = [0.7, 0.7, 0.0], shininess = 40.0 }
"#;

fn scene(toml: &str) -> Scene {
    let dir = write_scene(toml, &[]);
    Scene::from_file(&dir.scene).unwrap()
}

/// Renders each prepared scene on one validating device; fails on any validation message.
fn gpu_images(prepared: &[&PreparedScene]) -> (Vec<RgbImage>, u32) {
    let gpu = Gpu::new(&validating()).unwrap();
    let bits = gpu.info().limits.sub_pixel_precision_bits;
    let images = prepared
        .iter()
        .map(|p| render::render_prepared(&gpu, p).unwrap())
        .collect();
    let log = gpu.validation_log().clone();
    drop(gpu);
    render::check_log(&log).unwrap();
    (images, bits)
}

const PLANE: &str = r#"
[output]
width = 80
height = 64
[camera]
eye = [0.3, 2.0, 2.5]
target = [0.0, 0.0, 0.0]
fovy = 55.0
[shading]
mode = "smooth"
normals = "vertex"
[[light]]
position = [0.2, 0.6, 0.3]
color = [1.0, 0.9, 0.8]
[[object]]
shape = "plane"
rotate = [0.0, 20.0, 0.0]
scale = [1.3, 1.0, 0.9]
material = { ka = [0.1, 0.1, 0.1], kd = [0.4, 0.5, 0.6], ks = [0.8, 0.8, 0.8], shininess = 30.0 }
"#;

fn prepare_modes(s: &Scene) -> Vec<PreparedScene> {
    [
        ShadingMode::Flat,
        ShadingMode::Smooth,
        ShadingMode::Fragment,
    ]
    .into_iter()
    .map(|mode| {
        let mut s = s.clone();
        s.shading.mode = mode;
        render::prepare(&s).unwrap()
    })
    .collect()
}

/// The worst error allowed between the renderer and its own pipeline in f64: float32
/// rounding moves a colour by at most one 8-bit level, and never moves a triangle edge
/// across a pixel centre (the f64 pipeline snaps to the device's sub-pixel grid).
#[track_caller]
fn assert_float32_only(gpu: &RgbImage, f64_pipeline: &RgbImage, what: &str) {
    let s = reference::compare(gpu, f64_pipeline, None);
    assert!(
        s.max_err <= 1.0 / 255.0 && s.over_1 == 0.0,
        "{what}: the renderer is off its f64 pipeline by more than one level: {s:?}"
    );
}

#[test]
fn the_gpu_is_its_f64_pipeline_within_one_level_in_every_mode() {
    let sphere = scene(SPHERE);
    let mut plane = scene(PLANE);
    // Mirrored, seen from both sides, with the extras: the winding flip, two-sided lighting,
    // Blinn's half vector and a spot light with attenuation go through the f64 model too.
    plane.objects[0].scale.x = -1.3;
    plane.shading.cull = gouraud::scene::Cull::None;
    plane.shading.two_sided = true;
    plane.shading.specular = gouraud::scene::SpecularModel::Blinn;
    plane.camera.eye.y = -2.0;
    plane.lights.push(gouraud::scene::Light {
        kind: gouraud::scene::LightKind::Spot {
            cutoff_deg: 40.0,
            exponent: 2.0,
        },
        position: glam::DVec3::new(0.0, -1.5, 0.5),
        direction: glam::DVec3::NEG_Y,
        space: gouraud::scene::LightSpace::World,
        color: glam::DVec3::new(0.3, 0.6, 0.9),
        attenuation: glam::DVec3::new(1.0, 0.2, 0.1),
    });
    let mut prepared = prepare_modes(&sphere);
    prepared.extend(prepare_modes(&plane));
    assert!(prepared[5].plan.variant.extended && prepared[5].plan.variant.per_fragment);
    let (images, bits) = gpu_images(&prepared.iter().collect::<Vec<_>>());
    for (p, img) in prepared.iter().zip(&images) {
        let f64_image = reference::render_f64(
            p,
            RasterOptions {
                subpixel_bits: Some(bits),
            },
        );
        assert_float32_only(img, &f64_image.to_rgb8(), &p.plan.variant_name());
        // Not an empty picture compared with an empty picture.
        let covered = f64_image.covered.iter().filter(|c| **c).count();
        assert!(
            covered > 1000,
            "{}: {covered} pixels",
            p.plan.variant_name()
        );
    }
}

#[test]
fn the_exact_sphere_is_the_formula_worked_at_each_pixel() {
    // Orthographic camera straight down -z at the unit sphere, Lambert only, the light
    // 1e6 away on the axis: at a pixel whose centre is (u, v) in the view, the sphere is hit
    // at z = sqrt(1 - u^2 - v^2), N = (u, v, z), and the colour is kd * z (L = +z to 1e-12).
    let s = scene(
        r#"
[output]
width = 40
height = 40
[camera]
eye = [0.0, 0.0, 5.0]
target = [0.0, 0.0, 0.0]
projection = "orthographic"
ortho_height = 2.5
[shading]
terms = ["diffuse"]
[[light]]
position = [0.0, 0.0, 1e6]
[[object]]
shape = "sphere"
material = { kd = [0.9, 0.6, 0.3] }
"#,
    );
    let p = render::prepare(&s).unwrap();
    let exact = reference::render_exact(&p, &reference::analytic_objects(&s, &p).unwrap());
    let image = exact.to_rgb8();
    let mut inside = 0;
    for y in 0..40u32 {
        for x in 0..40u32 {
            let u = (x as f64 + 0.5) / 40.0 * 2.5 - 1.25;
            let v = 1.25 - (y as f64 + 0.5) / 40.0 * 2.5;
            let r2 = u * u + v * v;
            if r2 > 1.0 {
                assert_eq!(
                    image.get_pixel(x, y).0,
                    [0, 0, 0],
                    "background at ({x}, {y})"
                );
                continue;
            }
            inside += 1;
            let z = (1.0 - r2).sqrt();
            let expect = unorm8(glam::DVec3::new(0.9, 0.6, 0.3) * z);
            assert_close(image.get_pixel(x, y).0, expect, 1, &format!("({x}, {y})"));
        }
    }
    // pi r^2 pixels: r = 1 / 2.5 * 40 = 16 pixels.
    assert!(
        (inside as f64 - std::f64::consts::PI * 256.0).abs() < 30.0,
        "{inside}"
    );
}

/// RMSE (full scale) of each mode against the exact sphere at each tessellation.
fn sphere_errors(levels: &[(u32, u32)]) -> Vec<[reference::ErrorStats; 3]> {
    let mut base = scene(SPHERE);
    let mut prepared = Vec::new();
    for &(stacks, slices) in levels {
        base.objects[0].geometry = gouraud::scene::Geometry::Sphere { stacks, slices };
        prepared.extend(prepare_modes(&base));
    }
    let (images, _) = gpu_images(&prepared.iter().collect::<Vec<_>>());
    let objects = reference::analytic_objects(&base, &prepared[0]).unwrap();
    let exact = reference::render_exact(&prepared[0], &objects);
    let peak = exact.highlight_peak();
    assert!(peak.is_some(), "the scene has a highlight");
    let exact = exact.to_rgb8();
    images
        .chunks_exact(3)
        .map(|modes| std::array::from_fn(|m| reference::compare(&modes[m], &exact, peak)))
        .collect()
}

#[test]
fn error_falls_with_tessellation_and_per_fragment_catches_the_highlight() {
    let levels = [(8, 16), (32, 64), (128, 256)];
    let errors = sphere_errors(&levels);
    for (m, name) in ["flat", "smooth", "fragment"].iter().enumerate() {
        for k in 1..levels.len() {
            assert!(
                errors[k][m].rmse < errors[k - 1][m].rmse,
                "{name}: RMSE at {:?} ({}) not below {:?} ({})",
                levels[k],
                errors[k][m].rmse,
                levels[k - 1],
                errors[k - 1][m].rmse
            );
        }
    }
    for (k, e) in errors.iter().enumerate() {
        let [flat, smooth, fragment] = e;
        assert!(
            fragment.rmse <= smooth.rmse && smooth.rmse < flat.rmse,
            "at {:?}: flat {} smooth {} fragment {}",
            levels[k],
            flat.rmse,
            smooth.rmse,
            fragment.rmse
        );
    }
    // Gouraud at 8x16 misses the highlight's peak by far; per fragment it is within 2
    // levels from 32x64 on.
    assert!(
        errors[0][1].peak_err.unwrap() > 16.0 / 255.0,
        "{:?}",
        errors[0][1]
    );
    assert!(errors[0][2].peak_err.unwrap() < errors[0][1].peak_err.unwrap());
    assert!(
        errors[1][2].peak_err.unwrap() <= 2.0 / 255.0,
        "{:?}",
        errors[1][2]
    );
}

#[test]
fn per_fragment_shading_of_a_plane_is_exact() {
    // A plane's geometry and normal are exact at any tessellation, and the perspective-
    // correct eye position is too, so per-fragment shading is the exact picture up to float32
    // and the coverage of the plane's own edges; Gouraud on the one-cell plane loses the
    // highlight, which lies inside a triangle.
    let s = scene(PLANE);
    let prepared = prepare_modes(&s);
    let (images, _) = gpu_images(&prepared.iter().collect::<Vec<_>>());
    let exact = reference::render_exact(
        &prepared[0],
        &reference::analytic_objects(&s, &prepared[0]).unwrap(),
    );
    let peak = exact.highlight_peak();
    let exact = exact.to_rgb8();
    let fragment = reference::compare(&images[2], &exact, peak);
    let smooth = reference::compare(&images[1], &exact, peak);
    assert!(fragment.peak_err.unwrap() <= 1.0 / 255.0, "{fragment:?}");
    assert!(fragment.max_err <= 1.0 / 255.0, "{fragment:?}");
    assert!(smooth.peak_err.unwrap() > 32.0 / 255.0, "{smooth:?}");
}

#[test]
fn the_report_sweeps_every_mode_and_writes_its_files() {
    let dir = write_scene(
        r#"
[output]
width = 512
height = 512
[camera]
eye = [0.0, 1.5, 3.0]
target = [0.0, 0.0, 0.0]
[[light]]
position = [1.0, 2.0, 2.0]
[[object]]
shape = "sphere"
translate = [0.0, 0.5, 0.0]
material = { ks = [0.5, 0.5, 0.5], shininess = 20.0 }
[[object]]
shape = "plane"
scale = [2.0, 1.0, 2.0]
material = { ks = [0.5, 0.5, 0.5], shininess = 20.0 }
"#,
        &[],
    );
    let out = dir.dir.path().join("report");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_gouraud"))
        .args([
            "report", "--quick", "--width", "48", "--height", "40", "--frames", "2",
        ])
        .arg(&dir.scene)
        .arg("--out")
        .arg(&out)
        .env("GOURAUD_VALIDATION", "1")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");

    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(json["reference"], "exact");
    let records = json["runs"].as_array().unwrap();
    // --quick: 5 levels (spheres 4x8 .. 64x128, planes 1x1 .. 16x16) x 3 modes.
    assert_eq!(records.len(), 15, "{json}");
    let number = |r: &serde_json::Value, key: &str| {
        r[key]
            .as_f64()
            .unwrap_or_else(|| panic!("no number {key} in {r}"))
    };
    for mode in ["flat", "smooth", "fragment"] {
        let of_mode: Vec<&serde_json::Value> =
            records.iter().filter(|r| r["mode"] == mode).collect();
        assert_eq!(of_mode.len(), 5);
        for key in ["rmse", "flip_mean"] {
            let first = number(of_mode[0], key);
            let last = number(of_mode[4], key);
            assert!(
                last < first,
                "{mode}: the finest tessellation is no better by {key}: {first} -> {last}"
            );
        }
    }
    for r in records {
        let time = number(r, "time_s");
        assert!(time > 0.0 && time < 10.0, "{r}");
        let flip = number(r, "flip_mean");
        assert!(flip > 0.0 && flip < 1.0, "{r}");
        for key in ["heat_map", "flip_map", "image"] {
            let png = out.join(r[key].as_str().unwrap());
            let img = image::open(&png).unwrap_or_else(|e| panic!("{}: {e}", png.display()));
            assert_eq!((img.width(), img.height()), (48, 40));
        }
    }
    assert_eq!(records[14]["tessellation"], "sphere 64x128, plane 16x16");
    let plot = image::open(out.join("error_vs_time.png")).unwrap();
    assert!(plot.width() > 500);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    for part in [
        "## flat",
        "## smooth",
        "## fragment",
        "## The better buy",
        "| sphere 4x8, plane 1x1 |",
        "| FLIP <= 0.05 |",
    ] {
        assert!(md.contains(part), "report.md lacks {part}");
    }
}

#[test]
fn the_report_refuses_a_scene_with_nothing_to_report_on() {
    // No mesh and no shape: nothing to sweep (the scene parser refuses it already).
    let dir = write_scene("[camera]\neye = [0.0, 0.0, 3.0]\n", &[]);
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_gouraud"))
        .args(["report", "--quick"])
        .arg(&dir.scene)
        .arg("--out")
        .arg(dir.dir.path().join("out"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("scene.toml") && stderr.contains("no [[object]]"),
        "{stderr}"
    );
    assert!(
        !dir.dir.path().join("out").exists(),
        "nothing written on bad input"
    );
}

#[test]
fn the_report_refuses_a_sphere_it_cannot_cast() {
    // A zero scale has no inverse to cast the exact picture with (ambient only, so the
    // renderer itself would draw it).
    let dir = write_scene(
        "[shading]\nterms = [\"ambient\"]\n[[object]]\nshape = \"sphere\"\nscale = [1.0, 0.0, 1.0]\n",
        &[],
    );
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_gouraud"))
        .args(["report", "--quick"])
        .arg(&dir.scene)
        .arg("--out")
        .arg(dir.dir.path().join("out"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("scene.toml") && stderr.contains("object[0]: its transform is singular"),
        "{stderr}"
    );
    assert!(!dir.dir.path().join("out").exists());
}
