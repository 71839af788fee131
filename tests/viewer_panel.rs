//! The panel, saving and the benchmark under Xvfb (tests/xvfb has the harness): the panel
//! sits beside the view (the window opens at the scene's size plus the panel) and `u` hides
//! it; the keys work with it shown; `s`
//! writes the edited scene, which the scene parser reads and `gouraud render` draws as the
//! viewer showed it; `--bench` prints the median frame time. (The panel's widgets themselves
//! are clicked in the viewer's unit tests, src/bin/gouraud-view/panel.rs.)

mod common;
mod xvfb;

use common::write_scene;
use gouraud::scene::{LightSpace, Scene, ShadingMode};
use image::RgbImage;
use xvfb::*;

const SCENE: &str = r#"
ambient = [0.2, 0.2, 0.2]
[output]
width = 320
height = 240
background = [0.3, 0.25, 0.2]
[camera]
eye = [0.0, 0.5, 4.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fovy = 45.0
near = 0.5
far = 50.0
[shading]
normals = "vertex"
[[light]]
position = [2.0, 3.0, 4.0]
space = "world"
color = [1.0, 1.0, 1.0]
[[object]]
shape = "sphere"
stacks = 10
slices = 14
translate = [-0.6, 0.0, 0.0]
material = { ka = [0.3, 0.1, 0.1], kd = [0.7, 0.2, 0.2], ks = [0.8, 0.8, 0.8], shininess = 40.0 }
"#;

fn columns(image: &RgbImage, x: u32, w: u32) -> RgbImage {
    image::imageops::crop_imm(image, x, 0, w, image.height()).to_image()
}

/// The panel's width in pixels at one pixel per point (docs/viewer.md).
const PANEL: u32 = 320;

#[test]
fn the_first_launch_with_the_panel_shows_the_whole_scene_beside_it() {
    let Some(x) = Xvfb::start() else { return };
    let dir = write_scene(SCENE, &[]);
    let path = dir.dir.path();
    // No --size: the window opens at the scene's 320x240 plus the panel.
    let shown = path.join("shown.png");
    let mut cmd = x.viewer();
    cmd.arg(&dir.scene)
        .args(["--panel", "--frames", "2", "--screenshot"])
        .arg(&shown);
    let out = run_to_end(cmd);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let shot = load(&shown);
    assert_eq!(
        shot.dimensions(),
        (320 + PANEL, 240),
        "the scene's size plus the panel"
    );
    let expected = reference(&dir.scene, 320, 240, &[], &path.join("ref.png"));
    // The view is gouraud render's picture at the scene's size, byte for byte.
    assert_eq!(
        columns(&shot, 0, 320),
        expected,
        "the view beside the panel"
    );
    let panel = columns(&shot, 320, PANEL);
    let distinct: std::collections::HashSet<[u8; 3]> = panel.pixels().map(|p| p.0).collect();
    assert!(
        distinct.len() > 20,
        "the panel shows text and widgets ({} colours)",
        distinct.len()
    );
}

#[test]
fn the_panel_takes_its_columns_only_and_u_gives_them_back_while_the_keys_still_work() {
    let Some(x) = Xvfb::start() else { return };
    let dir = write_scene(SCENE, &[]);
    let path = dir.dir.path();
    // With the panel, in a 640x360 window: the view is the 320 columns left of it, and the
    // key 3 (specular off) still acts.
    let shown = path.join("shown.png");
    let mut cmd = x.viewer();
    cmd.arg(&dir.scene)
        .args([
            "--panel", "--size", "640x360", "--frames", "3", "--keys", "3",
        ])
        .arg("--screenshot")
        .arg(&shown);
    run_to_end(cmd);
    let shot = load(&shown);
    let unlit = ["--terms", "ambient,diffuse"];
    let expected = reference(&dir.scene, 640 - PANEL, 360, &unlit, &path.join("ref.png"));
    assert_eq!(
        columns(&shot, 0, 640 - PANEL),
        expected,
        "the view left of the panel"
    );
    // u hides it: the whole window is the view again.
    let hidden = path.join("hidden.png");
    let mut cmd = x.viewer();
    cmd.arg(&dir.scene)
        .args([
            "--panel", "--size", "640x360", "--frames", "4", "--keys", "3u",
        ])
        .arg("--screenshot")
        .arg(&hidden);
    run_to_end(cmd);
    let whole = reference(&dir.scene, 640, 360, &unlit, &path.join("whole.png"));
    assert_eq!(load(&hidden), whole, "u: no panel");
}

#[test]
fn s_saves_the_edited_scene_which_gouraud_render_draws_as_the_viewer_did() {
    let Some(x) = Xvfb::start() else { return };
    let dir = write_scene(SCENE, &[]);
    let path = dir.dir.path();
    let shot = path.join("edited.png");
    // f: flat; 3: specular off; m: the matte preset; c: the light into camera space (kept
    // in place); an orbit of 30 degrees; then s saves, with the panel shown beside the
    // 300x200 view (it is not part of the scene, nor of its size).
    let mut cmd = x.viewer();
    cmd.arg(&dir.scene)
        .args(["--panel", "--size", "620x200", "--orbit", "30"])
        .args(["--frames", "6", "--keys", "f3mcs", "--screenshot"])
        .arg(&shot)
        .current_dir(path);
    let out = run_to_end(cmd);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let saved = path.join("gouraud-view-001.toml");
    assert!(
        stderr.contains("saved the scene to gouraud-view-001.toml"),
        "{stderr}"
    );
    // The scene parser reads it, with the edits in it.
    let scene = Scene::from_file(&saved).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(scene.shading.mode, ShadingMode::Flat);
    assert!(!scene.shading.terms.specular && scene.shading.terms.diffuse);
    assert_eq!(scene.lights[0].space, LightSpace::Camera);
    assert_eq!(
        scene.objects[0].material.kd,
        Some(glam::DVec3::new(0.8, 0.8, 0.8))
    );
    assert_eq!((scene.output.width, scene.output.height), (300, 200));
    // Saved after key 5 (before frame 5), the orbit then was 5/6 of 30 degrees; the
    // screenshot (frame 6) is turned by 30. Rendering the saved scene turned by the
    // remaining 5 degrees is the screenshot.
    let camera = &scene.camera;
    let (s, c) = 5f64.to_radians().sin_cos();
    let e = camera.eye - camera.target;
    let turned = glam::DVec3::new(e.x * c + e.z * s, e.y, -e.x * s + e.z * c) + camera.target;
    let text = std::fs::read_to_string(&saved).unwrap();
    let eye_line = text
        .lines()
        .find(|l| l.starts_with("eye = "))
        .expect("an eye line");
    let turned_text = text.replace(
        eye_line,
        &format!("eye = [{:?}, {:?}, {:?}]", turned.x, turned.y, turned.z),
    );
    std::fs::write(path.join("turned.toml"), turned_text).unwrap();
    let expected = reference(
        &path.join("turned.toml"),
        300,
        200,
        &[],
        &path.join("r.png"),
    );
    assert_matches(
        &columns(&load(&shot), 0, 300),
        &expected,
        background(&expected),
        "the saved scene",
    );
    // And the saved scene itself renders without error as it is.
    let _ = reference(&saved, 300, 200, &[], &path.join("saved.png"));
}

#[test]
fn bench_prints_the_median_frame_time() {
    let Some(x) = Xvfb::start() else { return };
    let dir = write_scene(SCENE, &[]);
    let mut cmd = x.viewer();
    cmd.arg(&dir.scene)
        .args(["--split", "flat,smooth,fragment", "--panel", "--bench"])
        .args(["--frames", "6", "--size", "620x200"]);
    let out = run_to_end(cmd);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let line = stderr
        .lines()
        .find(|l| l.contains("bench:"))
        .unwrap_or_else(|| panic!("no bench line: {stderr}"));
    assert!(
        line.contains("5 frames timed")
            && line.contains("median")
            && line.contains("panel shown")
            && line.contains("100x180 flat"),
        "{line}"
    );
}

#[test]
fn overlays_from_the_option_and_the_keys_draw_as_gouraud_render_does() {
    let Some(x) = Xvfb::start() else { return };
    let dir = write_scene(SCENE, &[]);
    let path = dir.dir.path();
    let expected = reference(
        &dir.scene,
        320,
        240,
        &["--overlay", "wireframe,vertices"],
        &path.join("ref.png"),
    );
    let plain = reference(&dir.scene, 320, 240, &[], &path.join("plain.png"));
    assert!(
        expected
            .pixels()
            .zip(plain.pixels())
            .filter(|(a, b)| a != b)
            .count()
            > 500,
        "the overlays draw something"
    );
    // --overlay, and the keys 4 (wireframe) and 6 (vertices) after 4 was pressed twice.
    for (args, what) in [
        (vec!["--overlay", "wireframe,vertices"], "--overlay"),
        (vec!["--keys", "4446"], "keys 4 4 4 6"),
    ] {
        let shot = path.join("overlay.png");
        let mut cmd = x.viewer();
        cmd.arg(&dir.scene)
            .args(["--size", "320x240", "--frames", "5"])
            .args(&args)
            .arg("--screenshot")
            .arg(&shot);
        run_to_end(cmd);
        assert_eq!(load(&shot), expected, "{what}");
    }
}

#[test]
fn a_probe_in_the_viewer_says_what_gouraud_probe_says_and_marks_the_triangle() {
    let Some(x) = Xvfb::start() else { return };
    let dir = write_scene(SCENE, &[]);
    let path = dir.dir.path();
    let shot = path.join("probed.png");
    // A pixel on the sphere, left of its centre.
    let (px, py) = (110, 120);
    let mut cmd = x.viewer();
    cmd.arg(&dir.scene)
        .args(["--size", "320x240", "--frames", "3", "--probe", "110,120"])
        .arg("--screenshot")
        .arg(&shot);
    let out = run_to_end(cmd);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let cli = std::process::Command::new(RENDER)
        .arg("probe")
        .arg(&dir.scene)
        .args(["--pixel", &format!("{px},{py}")])
        .env("GOURAUD_VALIDATION", "1")
        .output()
        .unwrap();
    assert!(
        cli.status.success(),
        "{}",
        String::from_utf8_lossy(&cli.stderr)
    );
    let cli_text = String::from_utf8_lossy(&cli.stdout);
    assert!(cli_text.contains("triangle"), "a surface: {cli_text}");
    assert!(
        stderr.contains(cli_text.trim_end()),
        "the viewer's probe is gouraud probe's:\n{stderr}\n---\n{cli_text}"
    );
    // The mark: yellow pixels (the triangle's edges and vertices), only near the pixel (the
    // triangle within 60 pixels; the lecture's vectors, 53 pixels long here, and their
    // labels within 150; tests/viewer_probe.rs checks them).
    let img = load(&shot);
    let plain = reference(&dir.scene, 320, 240, &[], &path.join("plain.png"));
    let mut changed = 0;
    for (x0, y0, p) in img.enumerate_pixels() {
        if *p != *plain.get_pixel(x0, y0) {
            changed += 1;
            let (dx, dy) = (x0 as i32 - px, y0 as i32 - py);
            assert!(
                dx.abs() < 150 && dy.abs() < 150,
                "a mark far from the probed pixel at ({x0}, {y0})"
            );
        }
    }
    let yellow = img
        .pixels()
        .filter(|p| p[0] > 200 && p[1] > 180 && p[2] < 80)
        .count();
    assert!(
        changed > 20 && yellow > 10,
        "{changed} pixels changed, {yellow} yellow"
    );
}
