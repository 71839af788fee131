//! Shared test support: scenes written to real files, rendered on lavapipe with the validation
//! layer on (any message fails the test), and an independent f64 evaluation of the lecture's
//! formula to compare pixels with.
#![allow(dead_code)]

pub mod lab;

use std::path::{Path, PathBuf};

use glam::DVec3;
use gouraud::render::{self, RgbImage};
use gouraud::scene::Scene;
use gouraud::vk::GpuOptions;

/// A scene folder on disk: the scene file plus any meshes it names.
pub struct SceneDir {
    pub dir: tempfile::TempDir,
    pub scene: PathBuf,
}

pub fn write_scene(toml: &str, files: &[(&str, &str)]) -> SceneDir {
    let dir = tempfile::tempdir().expect("temp dir");
    for (name, text) in files {
        let path = dir.path().join(name);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).unwrap();
        }
        std::fs::write(path, text).unwrap();
    }
    let scene = dir.path().join("scene.toml");
    std::fs::write(&scene, toml).unwrap();
    SceneDir { dir, scene }
}

pub fn validating() -> GpuOptions {
    GpuOptions {
        validate: true,
        ..Default::default()
    }
}

/// Parses and renders a scene file with validation; panics with the error otherwise.
pub fn render_file(path: &Path, options: &GpuOptions) -> RgbImage {
    let scene = Scene::from_file(path).unwrap_or_else(|e| panic!("scene: {e}"));
    render_scene(&scene, options)
}

pub fn render_scene(scene: &Scene, options: &GpuOptions) -> RgbImage {
    let (image, _) = render::render_scene(scene, options).unwrap_or_else(|e| panic!("render: {e}"));
    image
}

pub fn render_toml(toml: &str, files: &[(&str, &str)]) -> RgbImage {
    let dir = write_scene(toml, files);
    render_file(&dir.scene, &validating())
}

/// The 8-bit value a linear colour is stored as in a UNORM target: clamp, then round.
pub fn unorm8(c: DVec3) -> [u8; 3] {
    let q = |x: f64| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
    [q(c.x), q(c.y), q(c.z)]
}

/// Asserts each channel is within `tol` of the expected 8-bit value.
#[track_caller]
pub fn assert_close(actual: [u8; 3], expected: [u8; 3], tol: u8, what: &str) {
    for c in 0..3 {
        let d = (actual[c] as i32 - expected[c] as i32).unsigned_abs();
        assert!(
            d <= tol as u32,
            "{what}: got {actual:?}, expected {expected:?} (tolerance {tol})"
        );
    }
}

/// A light as the f64 reference sees it: eye-space position and colour.
#[derive(Clone, Copy)]
pub struct RefLight {
    pub position: DVec3,
    pub color: DVec3,
}

#[derive(Clone, Copy)]
pub struct RefMaterial {
    pub ka: DVec3,
    pub kd: DVec3,
    pub ks: DVec3,
    pub n: f64,
}

/// The lecture's model at an eye-space point P with unit normal N, written out here in f64
/// from the spec, independently of the shader:
///   Ia*ka + sum If*kd*max(N.L,0) + sum [N.L>0] If*ks*max(R.V,0)^n,  R = 2N(N.L) - L, V = -P/|P|.
pub fn phong(p: DVec3, n: DVec3, ia: DVec3, m: RefMaterial, lights: &[RefLight]) -> DVec3 {
    let n = n.normalize();
    let v = (-p).normalize();
    let mut c = ia * m.ka;
    for l in lights {
        let ld = (l.position - p).normalize();
        let ndl = n.dot(ld);
        c += l.color * m.kd * ndl.max(0.0);
        if ndl > 0.0 {
            let r = 2.0 * n * ndl - ld;
            let rv = r.dot(v).max(0.0);
            let s = if m.n == 0.0 { 1.0 } else { rv.powf(m.n) };
            c += l.color * m.ks * s;
        }
    }
    c
}

/// Pixel is the background colour.
pub fn is_background(img: &RgbImage, x: u32, y: u32, bg: [u8; 3]) -> bool {
    img.get_pixel(x, y).0 == bg
}

/// Runs the `gouraud` binary in `cwd` with the validation layer on.
pub fn gouraud(args: &[&str], cwd: &Path) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_gouraud"))
        .args(args)
        .current_dir(cwd)
        .env("GOURAUD_VALIDATION", "1")
        .output()
        .expect("run gouraud")
}

pub fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
