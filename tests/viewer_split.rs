//! The split view under Xvfb (tests/xvfb has the harness): a strip above the panes names
//! each as the headless `render --split --labels` does (in `--lang`'s language); each pane is
//! the headless `gouraud render` of its mode at the pane's size, byte for byte (each pane is drawn at the
//! origin of a target of its own and copied into place), with the one camera (orbited)
//! and the edits (keys) applied to every pane; the difference pane is |smooth − fragment| × 16
//! of those renders, worked out here; `v` switches split and single view; a bad `--split`
//! exits 2 naming the modes.

mod common;
mod xvfb;

use std::process::Command;

use common::write_scene;
use image::RgbImage;
use xvfb::*;

/// A sphere whose highlight differs between the modes, a cube beside it for flat faces, a
/// light in world space (so that the orbit moves the highlight).
const SCENE: &str = r#"
ambient = [0.2, 0.2, 0.2]
[output]
width = 320
height = 240
background = [0.05, 0.1, 0.15]
[camera]
eye = EYE
target = [0.3, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fovy = 40.0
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
stacks = 12
slices = 16
material = { ka = [0.3, 0.1, 0.1], kd = [0.7, 0.2, 0.2], ks = [0.8, 0.8, 0.8], shininess = 40.0 }
[[object]]
shape = "cube"
translate = [1.6, 0.0, -0.5]
rotate = [15.0, 30.0, 0.0]
scale = [0.5, 0.5, 0.5]
material = { ka = [0.1, 0.1, 0.3], kd = [0.2, 0.3, 0.8], ks = [0.5, 0.5, 0.5], shininess = 20.0 }
"#;

fn scene(eye: [f64; 3]) -> String {
    with_eye(SCENE, eye)
}

/// Columns `x .. x + w` of `image` below the strip: a pane.
fn columns(image: &RgbImage, x: u32, w: u32) -> RgbImage {
    image::imageops::crop_imm(image, x, STRIP, w, image.height() - STRIP).to_image()
}

/// Columns `x .. x + w` of the strip.
fn strip(image: &RgbImage, x: u32, w: u32) -> RgbImage {
    image::imageops::crop_imm(image, x, 0, w, STRIP).to_image()
}

/// Pixels that differ, and the largest difference in a channel.
fn differences(a: &RgbImage, b: &RgbImage) -> (usize, u8) {
    assert_eq!(a.dimensions(), b.dimensions(), "image sizes");
    let mut count = 0;
    let mut largest = 0;
    for (p, q) in a.pixels().zip(b.pixels()) {
        let d = channel_diff(p, q);
        if d > 0 {
            count += 1;
            largest = largest.max(d);
        }
    }
    (count, largest)
}

#[track_caller]
fn assert_same(actual: &RgbImage, expected: &RgbImage, what: &str) {
    let (count, largest) = differences(actual, expected);
    assert!(
        count == 0,
        "{what}: {count} pixels differ (by up to {largest} levels)"
    );
}

/// The pane widths of the viewer's layout, worked out again: pane i spans the columns
/// floor(i W / n) .. floor((i + 1) W / n).
fn pane_columns(width: u32, n: u32) -> Vec<(u32, u32)> {
    (0..n)
        .map(|i| (i * width / n, (i + 1) * width / n - i * width / n))
        .collect()
}

#[test]
fn three_panes_equal_the_headless_renders_of_each_mode_side_by_side() {
    let Some(x) = Xvfb::start() else { return };
    let eye = [0.0, 1.0, 5.0];
    let dir = write_scene(&scene(eye), &[]);
    let path = dir.dir.path();
    let shot = path.join("split.png");
    // 641 columns in three: 213, 214, 214. The orbit turns the one camera of all panes, and
    // the key (3: specular off) re-plans every pane.
    let (w, h) = (641, 240);
    let mut cmd = x.viewer();
    cmd.arg(&dir.scene)
        .args(["--split", "flat,smooth,fragment", "--size", "641x240"])
        .args(["--frames", "4", "--orbit", "40", "--keys", "3"])
        .args(["--position", "0,0", "--hold", "--screenshot"])
        .arg(&shot);
    let mut viewer = Running::spawn(cmd);
    viewer.wait_for("the screenshot", |_| shot.exists());
    let screenshot = load(&shot);
    assert_eq!(screenshot.dimensions(), (w, h));

    // The camera turned by +40 degrees about +y through the target (0.3, 0, 0).
    let (s, c) = 40f64.to_radians().sin_cos();
    let (ox, oz) = (eye[0] - 0.3, eye[2]);
    let turned = [0.3 + ox * c + oz * s, eye[1], -ox * s + oz * c];
    let turned_scene = path.join("turned.toml");
    std::fs::write(&turned_scene, scene(turned)).unwrap();
    let mut expected = RgbImage::new(w, h - STRIP);
    let panes = pane_columns(w, 3);
    assert_eq!(
        panes.iter().map(|p| p.1).collect::<Vec<_>>(),
        [213, 214, 214]
    );
    for ((x0, pw), mode) in panes.into_iter().zip(["flat", "smooth", "fragment"]) {
        let pane = reference(
            &turned_scene,
            pw,
            h - STRIP,
            &["--mode", mode, "--terms", "ambient,diffuse"],
            &path.join(format!("{mode}.png")),
        );
        let bg = background(&pane);
        assert!(
            coverage(&pane, bg) > (pw * h) as usize / 10,
            "{mode}: in view"
        );
        assert_same(&columns(&screenshot, x0, pw), &pane, mode);
        image::imageops::replace(&mut expected, &pane, x0.into(), 0);
    }
    // The modes do differ (the test would not notice a pane drawn in the wrong mode
    // otherwise).
    let flat = load(&path.join("flat.png"));
    let smooth = reference(
        &turned_scene,
        213,
        h - STRIP,
        &[],
        &path.join("smooth213.png"),
    );
    assert!(differences(&flat, &smooth).0 > 1000);

    // The window shows what the screenshot holds (presentation is asynchronous: look until
    // it does).
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(20);
    loop {
        let area = window_area(&x.screenshot(path), w, h);
        let (count, _) = differences(&area, &screenshot);
        if count == 0 {
            break;
        }
        assert!(
            std::time::Instant::now() < deadline,
            "the window differs from the screenshot in {count} pixels"
        );
        std::thread::sleep(std::time::Duration::from_millis(250));
    }
    assert_same(
        &columns(&screenshot, 0, w),
        &expected,
        "the panes side by side",
    );
    viewer.finish();
    // Above each pane its label: the headless figure's strip colour, and its label's white.
    let labels: Vec<RgbImage> = pane_columns(w, 3)
        .into_iter()
        .map(|(x0, pw)| strip(&screenshot, x0, pw))
        .collect();
    for label in &labels {
        let colours: std::collections::HashSet<[u8; 3]> = label.pixels().map(|p| p.0).collect();
        assert!(colours.contains(&gouraud::figure::split::STRIP));
        assert!(
            colours.contains(&gouraud::figure::split::LABEL),
            "white text"
        );
    }
    assert_ne!(labels[0], labels[1], "each pane its own label");
    // The same panes in Catalan: other labels ("sombreig pla" ...), the same panes.
    let ca_shot = path.join("ca.png");
    let mut cmd = x.viewer();
    cmd.arg(&dir.scene)
        .args([
            "--split",
            "flat,smooth,fragment",
            "--size",
            "641x240",
            "--lang",
            "ca",
        ])
        .args([
            "--frames",
            "4",
            "--orbit",
            "40",
            "--keys",
            "3",
            "--screenshot",
        ])
        .arg(&ca_shot);
    run_to_end(cmd);
    let ca = load(&ca_shot);
    assert_same(&columns(&ca, 0, w), &expected, "the panes, in Catalan");
    assert_ne!(strip(&ca, 0, 213), labels[0], "the labels in Catalan");
}

#[test]
fn the_difference_pane_is_sixteen_times_smooth_minus_fragment() {
    let Some(x) = Xvfb::start() else { return };
    let dir = write_scene(&scene([0.5, 1.0, 4.0]), &[]);
    let path = dir.dir.path();
    let shot = path.join("diff.png");
    let mut cmd = x.viewer();
    cmd.arg(&dir.scene)
        .args([
            "--split",
            "smooth,diff",
            "--size",
            "400x240",
            "--frames",
            "2",
        ])
        .arg("--screenshot")
        .arg(&shot);
    run_to_end(cmd);
    let screenshot = load(&shot);
    let smooth = reference(
        &dir.scene,
        200,
        240 - STRIP,
        &["--mode", "smooth"],
        &path.join("s.png"),
    );
    let fragment = reference(
        &dir.scene,
        200,
        240 - STRIP,
        &["--mode", "fragment"],
        &path.join("f.png"),
    );
    assert_same(&columns(&screenshot, 0, 200), &smooth, "the smooth pane");
    let mut diff = RgbImage::new(200, 240 - STRIP);
    let mut differing = 0;
    for (d, (a, b)) in diff
        .pixels_mut()
        .zip(smooth.pixels().zip(fragment.pixels()))
    {
        for c in 0..3 {
            d[c] = (u32::from(a[c].abs_diff(b[c])) * 16).min(255) as u8;
        }
        differing += usize::from(d.0 != [0, 0, 0]);
    }
    assert!(
        differing > 500,
        "smooth and fragment differ somewhere ({differing})"
    );
    assert_same(
        &columns(&screenshot, 200, 200),
        &diff,
        "the difference pane",
    );
}

#[test]
fn v_switches_between_the_split_and_one_view() {
    let Some(x) = Xvfb::start() else { return };
    let dir = write_scene(&scene([0.0, 1.0, 5.0]), &[]);
    let path = dir.dir.path();
    // Started split, v makes it one view in the scene's own mode (smooth).
    let one = path.join("one.png");
    let mut cmd = x.viewer();
    cmd.arg(&dir.scene)
        .args(["--split", "flat,fragment", "--size", "320x240"])
        .args(["--frames", "3", "--keys", "v", "--screenshot"])
        .arg(&one);
    run_to_end(cmd);
    let smooth = reference(&dir.scene, 320, 240, &[], &path.join("smooth.png"));
    assert_same(&load(&one), &smooth, "after v: one view");
    // Without --split, v splits into flat, smooth, fragment.
    let split = path.join("split.png");
    let mut cmd = x.viewer();
    cmd.arg(&dir.scene)
        .args(["--size", "300x200", "--frames", "3", "--keys", "v"])
        .arg("--screenshot")
        .arg(&split);
    run_to_end(cmd);
    let shot = load(&split);
    for ((x0, pw), mode) in pane_columns(300, 3)
        .into_iter()
        .zip(["flat", "smooth", "fragment"])
    {
        let pane = reference(
            &dir.scene,
            pw,
            200 - STRIP,
            &["--mode", mode],
            &path.join(format!("v-{mode}.png")),
        );
        assert_same(&columns(&shot, x0, pw), &pane, mode);
    }
}

#[test]
fn a_bad_split_exits_2_naming_the_modes() {
    for bad in [
        "flat",
        "flat,phong",
        "flat,smooth,fragment,diff",
        "diff,diff",
    ] {
        let out = Command::new(VIEWER)
            .args(["--split", bad])
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{bad}: {stderr}");
        assert!(
            stderr.contains("--split") && stderr.contains("flat, smooth, fragment, diff"),
            "{bad}: {stderr}"
        );
    }
}
