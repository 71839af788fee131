//! `gouraud-view` in a real X server: each test starts its own Xvfb, runs the viewer on
//! lavapipe with the validation layer on (any message fails it), and compares what it shows
//! (its `--screenshot` file and an X screenshot of the window) with `gouraud render` of the
//! same scene and view.
//!
//! Needs Xvfb (apt-get install xvfb), imagemagick (`import`, for the X screenshot) and the X
//! libraries winit opens at run time (libx11-xcb1 libxcursor1 libxi6 libxrandr2
//! libxkbcommon-x11-0). GOURAUD_SKIP_VIEWER=1 skips the tests that need a display.

mod common;

mod xvfb;

use std::path::PathBuf;
use std::process::Command;

use common::write_scene;
use xvfb::*;

/// Asymmetric on purpose (a turned cube, a sphere to one side, a light in world space), so
/// that a turn of the camera changes the image.
const ORBIT_SCENE: &str = r#"
ambient = [0.3, 0.3, 0.3]
[output]
width = 320
height = 240
background = [0.1, 0.1, 0.2]
[camera]
eye = EYE
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fovy = 45.0
near = 0.5
far = 50.0
[shading]
mode = "smooth"
normals = "vertex"
[[light]]
position = [3.0, 4.0, 5.0]
space = "world"
color = [1.0, 1.0, 1.0]
[[object]]
shape = "cube"
rotate = [20.0, 30.0, 0.0]
scale = [0.8, 0.8, 0.8]
material = { ka = [0.3, 0.1, 0.1], kd = [0.7, 0.2, 0.2], ks = [0.6, 0.6, 0.6], shininess = 30.0 }
[[object]]
shape = "sphere"
translate = [1.7, 0.3, 0.0]
scale = [0.6, 0.6, 0.6]
material = { ka = [0.1, 0.1, 0.3], kd = [0.2, 0.3, 0.8], ks = [0.8, 0.8, 0.8], shininess = 50.0 }
"#;

fn orbit_scene(eye: [f64; 3]) -> String {
    ORBIT_SCENE.replace(
        "EYE",
        &format!("[{:?}, {:?}, {:?}]", eye[0], eye[1], eye[2]),
    )
}

#[test]
fn screenshot_and_window_equal_gouraud_render_of_the_orbited_view() {
    let Some(x) = Xvfb::start() else { return };
    let eye = [0.5, 1.5, 5.0];
    let dir = write_scene(&orbit_scene(eye), &[]);
    let path = dir.dir.path();
    let shot = path.join("shot.png");

    let mut cmd = x.viewer();
    cmd.arg(&dir.scene)
        .args(["--frames", "8", "--orbit", "60", "--size", "320x240"])
        .args(["--position", "0,0", "--hold", "--screenshot"])
        .arg(&shot);
    let mut viewer = Running::spawn(cmd);
    viewer.wait_for("the screenshot", |_| shot.exists());
    let screenshot = load(&shot);
    let (w, h) = screenshot.dimensions();

    // The same view worked out here: the eye turned by +60 degrees about +y through the
    // target (right-handed: x' = x cos + z sin, z' = -x sin + z cos).
    let (s, c) = 60f64.to_radians().sin_cos();
    let turned = [eye[0] * c + eye[2] * s, eye[1], -eye[0] * s + eye[2] * c];
    std::fs::write(path.join("turned.toml"), orbit_scene(turned)).unwrap();
    let expected = reference(&path.join("turned.toml"), w, h, &[], &path.join("ref.png"));
    let bg = background(&expected);
    assert!(
        coverage(&expected, bg) > (w * h) as usize / 10,
        "the objects are in view"
    );

    assert_matches(&screenshot, &expected, bg, "--screenshot");
    assert_window_shows(&x, path, &expected, bg);
    viewer.finish();

    // The same frames cut into render passes of one cluster (341 triangles) each, as
    // lavapipe's large frames are: the same image.
    let cut_shot = path.join("cut.png");
    let mut cmd = x.viewer();
    cmd.env("GOURAUD_PASS_TRIANGLES", "341")
        .arg(&dir.scene)
        .args(["--frames", "8", "--orbit", "60", "--size", "320x240"])
        .args(["--position", "0,0", "--screenshot"])
        .arg(&cut_shot);
    let out = run_to_end(cmd);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_matches(
        &load(&cut_shot),
        &expected,
        bg,
        "frames cut into render passes",
    );

    // The orbit changed the image: the unturned view is far from it.
    let unturned = reference(&dir.scene, w, h, &[], &path.join("unturned.png"));
    let (inner, _) = mismatches(&screenshot, &unturned, bg);
    assert!(
        inner > (w * h) as usize / 20,
        "only {inner} pixels changed by the orbit"
    );
}

#[test]
fn resize_midway_recreates_the_swapchain_and_draws_at_the_new_size() {
    let Some(x) = Xvfb::start() else { return };
    let dir = write_scene(&orbit_scene([0.0, 1.0, 5.0]), &[]);
    let shot = dir.dir.path().join("resized.png");
    let mut cmd = x.viewer();
    cmd.arg(&dir.scene)
        .args(["--frames", "16", "--size", "320x240", "--resize", "200x150"])
        .arg("--screenshot")
        .arg(&shot);
    run_to_end(cmd);
    let screenshot = load(&shot);
    assert_eq!(screenshot.dimensions(), (200, 150));
    let expected = reference(&dir.scene, 200, 150, &[], &dir.dir.path().join("ref.png"));
    assert_matches(
        &screenshot,
        &expected,
        background(&expected),
        "after the resize",
    );
}

#[test]
fn keys_switch_mode_normals_and_terms_as_the_render_options_do() {
    let Some(x) = Xvfb::start() else { return };
    let dir = write_scene(&orbit_scene([0.5, 1.5, 5.0]), &[]);
    let path = dir.dir.path();
    let shot = path.join("keys.png");
    // f: flat; n, n: vertex -> file -> face normals; 3: specular off. Each rebuilds the
    // scene's plan and pipeline with frames in flight.
    // p: the screenshot key, in the current folder.
    let mut cmd = x.viewer();
    cmd.arg(&dir.scene)
        .args(["--frames", "6", "--keys", "fnn3p", "--size", "320x240"])
        .arg("--screenshot")
        .arg(&shot)
        .current_dir(path);
    run_to_end(cmd);
    let screenshot = load(&shot);
    assert_eq!(
        load(&path.join("gouraud-view-001.png")),
        screenshot,
        "the p key's file"
    );
    let expected = reference(
        &dir.scene,
        320,
        240,
        &[
            "--mode",
            "flat",
            "--normals",
            "face",
            "--terms",
            "ambient,diffuse",
        ],
        &path.join("ref.png"),
    );
    let bg = background(&expected);
    assert_matches(&screenshot, &expected, bg, "after f n n 3");
    let smooth = reference(&dir.scene, 320, 240, &[], &path.join("smooth.png"));
    let (inner, _) = mismatches(&screenshot, &smooth, bg);
    assert!(inner > 1000, "the keys changed the image ({inner} pixels)");
}

#[test]
fn a_bare_obj_is_framed_by_the_default_camera() {
    let Some(x) = Xvfb::start() else { return };
    // A 2 x 4 x 2 box far from the origin: the default scene must look at its centre.
    let (cx, cy, cz) = (10.0, -5.0, 3.0);
    let mut obj = String::new();
    for (px, py, pz) in [
        (-1.0, -2.0, -1.0),
        (1.0, -2.0, -1.0),
        (1.0, 2.0, -1.0),
        (-1.0, 2.0, -1.0),
        (-1.0, -2.0, 1.0),
        (1.0, -2.0, 1.0),
        (1.0, 2.0, 1.0),
        (-1.0, 2.0, 1.0),
    ] {
        obj.push_str(&format!("v {} {} {}\n", cx + px, cy + py, cz + pz));
    }
    obj.push_str("f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 4 8 7 3\nf 1 5 8 4\nf 2 3 7 6\n");
    let dir = write_scene("", &[("box.obj", &obj)]);
    let shot = dir.dir.path().join("box.png");
    let mut cmd = x.viewer();
    cmd.arg(dir.dir.path().join("box.obj"))
        .args(["--frames", "2", "--size", "400x300", "--screenshot"])
        .arg(&shot);
    run_to_end(cmd);
    let img = load(&shot);
    let (mut x0, mut x1, mut y0, mut y1) = (u32::MAX, 0, u32::MAX, 0);
    for (x, y, p) in img.enumerate_pixels() {
        if p.0 != [0, 0, 0] {
            (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
        }
    }
    assert!(x0 <= x1, "the box is visible");
    let centre = ((x0 + x1) as f64 / 2.0, (y0 + y1) as f64 / 2.0);
    assert!(
        (centre.0 - 200.0).abs() < 20.0 && (centre.1 - 150.0).abs() < 20.0,
        "the box is centred: its pixels span x {x0}..{x1}, y {y0}..{y1}"
    );
    // Its bounding sphere (radius sqrt(6)) fills 90% of the 45 degree view: the 4-high box
    // spans well over half of the height and stays inside the image.
    let height = (y1 - y0) as f64 / 300.0;
    assert!(
        (0.5..0.95).contains(&height) && y0 > 0 && y1 < 299,
        "box height {height}"
    );
}

#[test]
fn a_scene_file_that_turns_invalid_keeps_the_last_good_scene_then_reloads() {
    let Some(x) = Xvfb::start() else { return };
    let green = orbit_scene([0.5, 1.5, 5.0]);
    let dir = write_scene(&green, &[]);
    let path = dir.dir.path();
    let first = path.join("first.png");
    let mut cmd = x.viewer();
    cmd.arg(&dir.scene)
        .args([
            "--frames",
            "2",
            "--size",
            "320x240",
            "--position",
            "0,0",
            "--hold",
        ])
        .arg("--screenshot")
        .arg(&first);
    let mut viewer = Running::spawn(cmd);
    viewer.wait_for("the first frame", |_| first.exists());
    let first_img = load(&first);
    let bg = background(&first_img);

    std::fs::write(&dir.scene, green.replace("fovy = 45.0", "fovy = 'wide'")).unwrap();
    viewer.wait_for("the reload error", |v| {
        v.has_line("reload failed, keeping the last good scene")
    });
    let message = viewer.stderr();
    assert!(
        message.contains("scene.toml") && message.contains("fovy"),
        "the error names the file and the key: {message}"
    );
    assert_window_shows(&x, path, &first_img, bg);

    let red_light = green.replace("color = [1.0, 1.0, 1.0]", "color = [1.0, 0.2, 0.2]");
    std::fs::write(&dir.scene, &red_light).unwrap();
    viewer.wait_for("the reload", |v| v.has_line("reloaded"));
    let expected = reference(&dir.scene, 320, 240, &[], &path.join("red.png"));
    let (inner, _) = mismatches(&expected, &first_img, bg);
    assert!(inner > 1000, "the new light changes the image");
    assert_window_shows(&x, path, &expected, bg);
    viewer.finish();
}

#[test]
fn bad_input_exits_2_naming_the_problem_without_a_display() {
    let dir = tempfile::tempdir().unwrap();
    let missing: PathBuf = dir.path().join("missing.toml");
    for (args, must_name) in [
        (vec![missing.to_str().unwrap().to_string()], "missing.toml"),
        (
            vec!["--frames".into(), "2".into(), "--keys".into(), "fz".into()],
            "'z'",
        ),
        (vec!["--size".into(), "0x10".into()], "--size"),
        (vec!["--hold".into()], "--hold"),
    ] {
        let out = Command::new(VIEWER)
            .args(&args)
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(
            stderr.contains(must_name),
            "{args:?} names {must_name}: {stderr}"
        );
    }
    // A good scene with no display to show it on is the machine's failure: status 1.
    let out = Command::new(VIEWER)
        .args(["--frames", "1"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("DISPLAY"), "{stderr}");
}
