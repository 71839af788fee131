//! The viewer tests' harness: an Xvfb server per test, the viewer run in it (to its end, or
//! held open while the test looks), `gouraud render` for the reference pictures, and image
//! comparisons. Shared by tests/viewer.rs and tests/viewer_panel.rs.
#![allow(dead_code)]

use std::io::{BufRead, BufReader, Read};
use std::path::Path;
use std::process::{Child, ChildStdin, Command, Output, Stdio};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use image::RgbImage;

pub const VIEWER: &str = env!("CARGO_BIN_EXE_gouraud-view");
pub const RENDER: &str = env!("CARGO_BIN_EXE_gouraud");
/// Long enough for a debug build with validation on a busy 2-core machine.
pub const PATIENCE: Duration = Duration::from_secs(120);
/// The labels' strip above a split's panes, in rows (20 points at one pixel per point).
pub const STRIP: u32 = 20;

/// `scene` with its `EYE` placeholder replaced by `eye`, written as a TOML array.
pub fn with_eye(scene: &str, eye: [f64; 3]) -> String {
    scene.replace(
        "EYE",
        &format!("[{:?}, {:?}, {:?}]", eye[0], eye[1], eye[2]),
    )
}

/// An Xvfb server on a display it chose itself (`-displayfd`: the server picks a free
/// number and writes it once it accepts connections, so there is nothing to guess or poll).
/// Killed on drop.
pub struct Xvfb {
    child: Child,
    pub display: String,
}

impl Xvfb {
    /// None when GOURAUD_SKIP_VIEWER=1; panics with what to install when Xvfb is missing.
    pub fn start() -> Option<Xvfb> {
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
    pub fn screenshot(&self, dir: &Path) -> RgbImage {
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

    pub fn viewer(&self) -> Command {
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
pub struct Running {
    child: Child,
    stdin: Option<ChildStdin>,
    stderr: Arc<Mutex<String>>,
}

impl Running {
    pub fn spawn(mut cmd: Command) -> Running {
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

    pub fn stderr(&self) -> String {
        self.stderr.lock().unwrap().clone()
    }

    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// Kills it (SIGKILL: no teardown runs) and reaps it.
    pub fn kill(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    /// Whether a whole line of stderr (one that has ended) contains `needle`.
    pub fn has_line(&self, needle: &str) -> bool {
        let text = self.stderr();
        let complete = &text[..text.rfind('\n').map_or(0, |i| i + 1)];
        complete.lines().any(|l| l.contains(needle))
    }

    /// Waits until `ready` holds, failing if the viewer exits or the wait is too long.
    pub fn wait_for(&mut self, what: &str, mut ready: impl FnMut(&Running) -> bool) {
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
    pub fn finish(mut self) -> String {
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

pub fn run_to_end(mut cmd: Command) -> Output {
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
pub fn reference(scene: &Path, width: u32, height: u32, extra: &[&str], out: &Path) -> RgbImage {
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

pub fn load(path: &Path) -> RgbImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8()
}

pub fn channel_diff(a: &image::Rgb<u8>, b: &image::Rgb<u8>) -> u8 {
    (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap()
}

/// Pixels further than 1/255 apart in some channel, which are not on a silhouette of the
/// reference (a pixel whose 3x3 neighbourhood holds both background and not), and the count
/// of those that are.
pub fn mismatches(actual: &RgbImage, reference: &RgbImage, background: [u8; 3]) -> (usize, usize) {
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
pub fn assert_matches(actual: &RgbImage, reference: &RgbImage, background: [u8; 3], what: &str) {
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
pub fn coverage(img: &RgbImage, background: [u8; 3]) -> usize {
    img.pixels().filter(|p| p.0 != background).count()
}

/// The X screen's top-left `w` x `h` (where the viewer's window is, at --position 0,0).
pub fn window_area(screen: &RgbImage, w: u32, h: u32) -> RgbImage {
    image::imageops::crop_imm(screen, 0, 0, w, h).to_image()
}

/// Takes X screenshots until the window area matches `expected` (presentation is
/// asynchronous), failing with the last comparison after a while.
pub fn assert_window_shows(x: &Xvfb, dir: &Path, expected: &RgbImage, background: [u8; 3]) {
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

/// The background as the reference drew it (its top-left pixel is background in every scene
/// here), rather than a rounding of 0.1 and 0.2 worked out again.
pub fn background(reference: &RgbImage) -> [u8; 3] {
    reference.get_pixel(0, 0).0
}
