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
    let bits = gpu.info.limits.sub_pixel_precision_bits;
    let images = prepared
        .iter()
        .map(|p| render::render_prepared(&gpu, p).unwrap())
        .collect();
    let log = gpu.validation_log().clone();
    drop(gpu);
    render::check_log(&log).unwrap();
    (images, bits)
}

#[test]
fn probe() {
    let mut s = scene(SPHERE);
    let mut prepared = Vec::new();
    for mode in [ShadingMode::Flat, ShadingMode::Smooth, ShadingMode::Fragment] {
        s.shading.mode = mode;
        prepared.push(render::prepare(&s).unwrap());
    }
    let refs: Vec<&PreparedScene> = prepared.iter().collect();
    let (images, bits) = gpu_images(&refs);
    let exact_objects = reference::analytic_objects(&s, &prepared[0]).unwrap();
    let exact = reference::render_exact(&prepared[0], &exact_objects);
    let peak = exact.highlight_peak();
    for (p, img) in prepared.iter().zip(&images) {
        let f64img = reference::render_f64(p, RasterOptions { subpixel_bits: Some(bits) });
        let s32 = reference::compare(img, &f64img.to_rgb8(), peak);
        let disc = reference::compare(&f64img.to_rgb8(), &exact.to_rgb8(), peak);
        let total = reference::compare(img, &exact.to_rgb8(), peak);
        eprintln!("{:?}\n  f32 {s32:?}\n  disc {disc:?}\n  total {total:?}", p.plan.variant);
    }
}
