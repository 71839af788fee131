//! `gouraud-view` in a real X server: each test starts its own Xvfb, runs the viewer on
//! lavapipe with the validation layer on (any message fails it), and compares what it shows
//! (its `--screenshot` file and an X screenshot of the window) with `gouraud render` of the
//! same scene and view.
//!
//! Needs Xvfb (apt-get install xvfb), imagemagick (`import`, for the X screenshot) and the X
//! libraries winit opens at run time (libx11-xcb1 libxcursor1 libxi6 libxrandr2
//! libxkbcommon-x11-0). GOURAUD_SKIP_VIEWER=1 skips the tests that need a display.

mod common;

use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Output, Stdio};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use common::write_scene;
use image::RgbImage;

const VIEWER: &str = env!("CARGO_BIN_EXE_gouraud-view");
const RENDER: &str = env!("CARGO_BIN_EXE_gouraud");
/// Long enough for a debug build with validation on a busy 2-core machine.
const PATIENCE: Duration = Duration::from_secs(120);

/// An Xvfb server on a display it chose itself (`-displayfd`: the server picks a free
/// number and writes it once it accepts connections, so there is nothing to guess or poll).
/// Killed on drop.
struct Xvfb {
    child: Child,
    display: String,
}

impl Xvfb {
    /// None when GOURAUD_SKIP_VIEWER=1; panics with what to install when Xvfb is missing.
    fn start() -> Option<Xvfb> {
        if std::env::var("GOURAUD_SKIP_VIEWER").is_ok_and(|v| v == "1") {
            eprintln!("GOURAUD_SKIP_VIEWER=1: viewer test skipped");
            return None;
        }
        let spawned = Command::new("Xvfb")
            .args([
                "-displayfd",
                "1",
                "-screen",
                "0",
                "1024x768x24",
                "-nolisten",
                "tcp",
            ])
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn();
        let mut child = match spawned {
            Ok(c) => c,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => panic!(
                "Xvfb is not installed, and the viewer tests need an X server: apt-get install \
                 xvfb imagemagick libx11-xcb1 libxcursor1 libxi6 libxrandr2 libxkbcommon-x11-0 \
                 (or set GOURAUD_SKIP_VIEWER=1 to skip them)"
            ),
            Err(e) => panic!("cannot start Xvfb: {e}"),
        };
        let stdout = child.stdout.take().expect("piped");
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            let mut line = String::new();
            let _ = BufReader::new(stdout).read_line(&mut line);
            let _ = tx.send(line);
        });
        let line = rx.recv_timeout(Duration::from_secs(30)).unwrap_or_default();
        let number = line.trim();
        if number.is_empty() || number.parse::<u32>().is_err() {
            let _ = child.kill();
            let _ = child.wait();
            panic!("Xvfb did not report a display number (got {line:?})");
        }
        Some(Xvfb {
            child,
            display: format!(":{number}"),
        })
    }

    /// The whole screen, through imagemagick's `import`.
    fn screenshot(&self, dir: &Path) -> RgbImage {
        let path = dir.join("x-root.png");
        let out = Command::new("import")
            .args(["-display", &self.display, "-window", "root"])
            .arg(&path)
            .output();
        let out = match out {
            Ok(o) => o,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => panic!(
                "imagemagick's `import` is not installed (for the X screenshot): apt-get install \
                 imagemagick (or set GOURAUD_SKIP_VIEWER=1)"
            ),
            Err(e) => panic!("cannot run import: {e}"),
        };
        assert!(
            out.status.success(),
            "import failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        image::open(&path).expect("import's PNG").to_rgb8()
    }

    fn viewer(&self) -> Command {
        let mut cmd = Command::new(VIEWER);
        cmd.env("DISPLAY", &self.display)
            .env_remove("WAYLAND_DISPLAY")
            .env("GOURAUD_VALIDATION", "1");
        cmd
    }
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// A viewer left running (`--hold`), its stderr collected as it comes. Killed on drop if it
/// is still there (a failed test).
struct Running {
    child: Child,
    stdin: Option<ChildStdin>,
    stderr: Arc<Mutex<String>>,
}

impl Running {
    fn spawn(mut cmd: Command) -> Running {
        let mut child = cmd
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start gouraud-view");
        let stdin = child.stdin.take();
        let mut pipe = child.stderr.take().expect("piped");
        let stderr = Arc::new(Mutex::new(String::new()));
        let sink = stderr.clone();
        std::thread::spawn(move || {
            let mut buf = [0u8; 4096];
            while let Ok(n) = pipe.read(&mut buf) {
                if n == 0 {
                    break;
                }
                sink.lock()
                    .unwrap()
                    .push_str(&String::from_utf8_lossy(&buf[..n]));
            }
        });
        Running {
            child,
            stdin,
            stderr,
        }
    }

    fn stderr(&self) -> String {
        self.stderr.lock().unwrap().clone()
    }

    /// Whether a whole line of stderr (one that has ended) contains `needle`.
    fn has_line(&self, needle: &str) -> bool {
        let text = self.stderr();
        let complete = &text[..text.rfind('\n').map_or(0, |i| i + 1)];
        complete.lines().any(|l| l.contains(needle))
    }

    /// Waits until `ready` holds, failing if the viewer exits or the wait is too long.
    fn wait_for(&mut self, what: &str, mut ready: impl FnMut(&Running) -> bool) {
        let deadline = Instant::now() + PATIENCE;
        loop {
            if ready(self) {
                return;
            }
            if let Ok(Some(status)) = self.child.try_wait() {
                std::thread::sleep(Duration::from_millis(200));
                if ready(self) {
                    return;
                }
                panic!(
                    "gouraud-view exited ({status}) before {what}; stderr:\n{}",
                    self.stderr()
                );
            }
            assert!(
                Instant::now() < deadline,
                "timed out waiting for {what}; stderr:\n{}",
                self.stderr()
            );
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// Closes stdin (which ends --hold) and checks a clean exit with a silent validation
    /// layer.
    fn finish(mut self) -> String {
        drop(self.stdin.take());
        let deadline = Instant::now() + PATIENCE;
        let status = loop {
            if let Some(s) = self.child.try_wait().expect("wait") {
                break s;
            }
            assert!(Instant::now() < deadline, "gouraud-view did not exit");
            std::thread::sleep(Duration::from_millis(50));
        };
        std::thread::sleep(Duration::from_millis(100));
        let stderr = self.stderr();
        assert!(
            status.success(),
            "gouraud-view failed ({status}):\n{stderr}"
        );
        assert!(
            !stderr.contains("validation"),
            "validation messages:\n{stderr}"
        );
        stderr
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

fn run_to_end(mut cmd: Command) -> Output {
    let out = cmd.stdin(Stdio::null()).output().expect("run");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "failed ({}):\n{stderr}", out.status);
    assert!(
        !stderr.contains("validation"),
        "validation messages:\n{stderr}"
    );
    out
}

/// `gouraud render` of `scene` at `width` x `height` with extra arguments.
fn reference(scene: &Path, width: u32, height: u32, extra: &[&str], out: &Path) -> RgbImage {
    let mut cmd = Command::new(RENDER);
    cmd.arg("render")
        .arg(scene)
        .args([
            "--width",
            &width.to_string(),
            "--height",
            &height.to_string(),
        ])
        .args(extra)
        .arg("-o")
        .arg(out)
        .env("GOURAUD_VALIDATION", "1");
    run_to_end(cmd);
    image::open(out).expect("reference PNG").to_rgb8()
}

fn load(path: &Path) -> RgbImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8()
}

fn channel_diff(a: &image::Rgb<u8>, b: &image::Rgb<u8>) -> u8 {
    (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap()
}

/// Pixels further than 1/255 apart in some channel, which are not on a silhouette of the
/// reference (a pixel whose 3x3 neighbourhood holds both background and not), and the count
/// of those that are.
fn mismatches(actual: &RgbImage, reference: &RgbImage, background: [u8; 3]) -> (usize, usize) {
    assert_eq!(actual.dimensions(), reference.dimensions(), "image sizes");
    let (w, h) = reference.dimensions();
    let bg = image::Rgb(background);
    let (mut inner, mut silhouette) = (0, 0);
    for y in 0..h {
        for x in 0..w {
            if channel_diff(actual.get_pixel(x, y), reference.get_pixel(x, y)) <= 1 {
                continue;
            }
            let mut saw_bg = false;
            let mut saw_fg = false;
            for ny in y.saturating_sub(1)..=(y + 1).min(h - 1) {
                for nx in x.saturating_sub(1)..=(x + 1).min(w - 1) {
                    if *reference.get_pixel(nx, ny) == bg {
                        saw_bg = true;
                    } else {
                        saw_fg = true;
                    }
                }
            }
            if saw_bg && saw_fg {
                silhouette += 1;
            } else {
                inner += 1;
            }
        }
    }
    (inner, silhouette)
}

/// Within 1/255 but for a few silhouette pixels (at most 0.1% of the image).
#[track_caller]
fn assert_matches(actual: &RgbImage, reference: &RgbImage, background: [u8; 3], what: &str) {
    let (inner, silhouette) = mismatches(actual, reference, background);
    let (w, h) = reference.dimensions();
    let allowed = (w as usize * h as usize) / 1000;
    assert!(
        inner == 0 && silhouette <= allowed,
        "{what}: {inner} pixels differ by more than 1/255 inside, {silhouette} on silhouettes \
         (at most {allowed} allowed)"
    );
}

/// Pixels that are not the background.
fn coverage(img: &RgbImage, background: [u8; 3]) -> usize {
    img.pixels().filter(|p| p.0 != background).count()
}

/// The X screen's top-left `w` x `h` (where the viewer's window is, at --position 0,0).
fn window_area(screen: &RgbImage, w: u32, h: u32) -> RgbImage {
    image::imageops::crop_imm(screen, 0, 0, w, h).to_image()
}

/// Takes X screenshots until the window area matches `expected` (presentation is
/// asynchronous), failing with the last comparison after a while.
fn assert_window_shows(x: &Xvfb, dir: &Path, expected: &RgbImage, background: [u8; 3]) {
    let (w, h) = expected.dimensions();
    let deadline = Instant::now() + Duration::from_secs(20);
    loop {
        let screen = x.screenshot(dir);
        assert_eq!(screen.dimensions(), (1024, 768), "the Xvfb screen");
        let area = window_area(&screen, w, h);
        let (inner, silhouette) = mismatches(&area, expected, background);
        if inner == 0 && silhouette <= (w * h) as usize / 1000 {
            return;
        }
        if Instant::now() > deadline {
            assert_matches(&area, expected, background, "X screenshot of the window");
        }
        std::thread::sleep(Duration::from_millis(250));
    }
}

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

/// The background as the reference drew it (its top-left pixel is background in every scene
/// here), rather than a rounding of 0.1 and 0.2 worked out again.
fn background(reference: &RgbImage) -> [u8; 3] {
    reference.get_pixel(0, 0).0
}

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
    cmd.env(gouraud::render::PASS_TRIANGLES_ENV, "341")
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
