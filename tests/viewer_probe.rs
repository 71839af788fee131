//! The viewer's probe mark under Xvfb (tests/xvfb has the harness): a scripted click
//! (`--click`) probes a surface point; the view then turns, the window is resized and the
//! split changes, and the mark is still on that point: `gouraud probe` of the final view at
//! the mark's pixel finds the same point of the world (worked out here from each view's
//! camera in f64). A click on the panel probes nothing.

mod common;
mod xvfb;

use std::path::Path;
use std::process::Command;

use common::write_scene;
use glam::DVec3;
use xvfb::*;

/// A sphere of radius 1 at (-0.6, 0, 0), the eye at `EYE`, `WIDTH` x `HEIGHT`.
const SCENE: &str = r#"
ambient = [0.2, 0.2, 0.2]
[output]
width = WIDTH
height = HEIGHT
background = [0.3, 0.25, 0.2]
[camera]
eye = EYE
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

const EYE: DVec3 = DVec3::new(0.0, 0.5, 4.0);
const CENTRE: DVec3 = DVec3::new(-0.6, 0.0, 0.0);

/// The eye turned by `deg` about +y through the target (the origin), right-handed.
fn turned(deg: f64) -> DVec3 {
    let (s, c) = deg.to_radians().sin_cos();
    DVec3::new(EYE.x * c + EYE.z * s, EYE.y, -EYE.x * s + EYE.z * c)
}

fn scene(eye: DVec3, width: u32, height: u32) -> String {
    SCENE
        .replace("EYE", &format!("[{:?}, {:?}, {:?}]", eye.x, eye.y, eye.z))
        .replace("WIDTH", &width.to_string())
        .replace("HEIGHT", &height.to_string())
}

/// The world point `gouraud probe` finds at `pixel` of the view from `eye` at `width` x
/// `height`: its eye-space `fragment_position` taken back through the camera (a right-handed
/// look-at, as the scene format's camera is), or None on the background.
fn world_point_at(dir: &Path, eye: DVec3, size: (u32, u32), pixel: (u32, u32)) -> Option<DVec3> {
    let path = dir.join(format!("probe-{}-{}.toml", pixel.0, pixel.1));
    std::fs::write(&path, scene(eye, size.0, size.1)).unwrap();
    let out = Command::new(RENDER)
        .arg("probe")
        .arg(&path)
        .args(["--pixel", &format!("{},{}", pixel.0, pixel.1), "--json"])
        .env("GOURAUD_VALIDATION", "1")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let json = json.as_array().map_or(&json, |a| &a[0]);
    let p = json["fragment_position"].as_array()?;
    let p = DVec3::new(
        p[0].as_f64().unwrap(),
        p[1].as_f64().unwrap(),
        p[2].as_f64().unwrap(),
    );
    // Eye space: x along s = f × up, y along u = s × f, the eye looking down -z along f.
    let f = (DVec3::ZERO - eye).normalize();
    let s = f.cross(DVec3::Y).normalize();
    let u = s.cross(f);
    Some(eye + s * p.x + u * p.y - f * p.z)
}

/// The marks the viewer printed at the end: (pane, x, y) in the pane's pixels.
fn marks(stderr: &str) -> Vec<(usize, f64, f64)> {
    stderr
        .lines()
        .filter_map(|l| l.strip_prefix("gouraud-view: probe mark in pane "))
        .map(|rest| {
            let (pane, rest) = rest.split_once(' ').unwrap();
            let at = rest
                .split_once(" at (")
                .unwrap_or_else(|| panic!("the mark is out of view: {rest}"))
                .1
                .trim_end_matches(')');
            let (x, y) = at.split_once(", ").unwrap();
            (
                pane.parse().unwrap(),
                x.parse().unwrap(),
                y.parse().unwrap(),
            )
        })
        .collect()
}

#[test]
fn the_probe_mark_stays_on_its_point_across_orbit_resize_and_split_and_a_panel_click_probes_nothing()
 {
    let Some(x) = Xvfb::start() else { return };
    let dir = write_scene(&scene(EYE, 320, 240), &[]);
    let path = dir.dir.path();
    // Two panes (smooth, fragment) of 160x220 below their 20-row labels strip, left of the
    // 320-pixel panel. Frame 1 (turned by 3 of the 30 degrees) is probed at window pixel
    // (60, 120), pane 0's (60, 100); the window grows to 720x300 after frame 5 (panes of
    // 200x280); with v before frame 7 the view becomes one pane of 400x300 (second run only); after frame 8 a click on the panel, right of its heading.
    for (keys, panes) in [("rrrrrr", 2), ("rrrrrrv", 1)] {
        let shot = path.join(format!("{keys}.png"));
        let mut cmd = x.viewer();
        cmd.arg(&dir.scene)
            .args(["--split", "smooth,fragment", "--panel", "--size", "640x240"])
            .args(["--frames", "10", "--orbit", "30", "--resize", "720x300"])
            .args(["--click", "60,120@1", "--click", "650,12@8", "--keys", keys])
            .arg("--screenshot")
            .arg(&shot);
        let out = run_to_end(cmd);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{stderr}");
        assert_eq!(
            stderr.matches("gouraud-view: probe of pane").count(),
            1,
            "one probe, none from the click on the panel:\n{stderr}"
        );
        let probed = world_point_at(path, turned(3.0), (160, 220), (60, 100))
            .expect("the click hits the sphere");
        assert!(
            ((probed - CENTRE).length() - 1.0).abs() < 0.05,
            "the probed point {probed} lies on the sphere"
        );
        let marks = marks(&stderr);
        assert_eq!(marks.len(), panes, "{stderr}");
        let width = 400 / panes as u32;
        // A split's panes start below the strip.
        let (top, height) = if panes > 1 { (20, 280) } else { (0, 300) };
        for &(pane, mx, my) in &marks {
            let pixel = (mx.floor() as u32, my.floor() as u32);
            // The mark moved with the view: not where the click was.
            assert!((mx - 60.5).hypot(my - 100.5) > 10.0, "({mx}, {my})");
            let found = world_point_at(path, turned(30.0), (width, height), pixel)
                .unwrap_or_else(|| panic!("pane {pane}: the mark ({mx}, {my}) is on the sphere"));
            // Within half a pixel's rounding on the surface (a pixel is ~0.01 there).
            assert!(
                (found - probed).length() < 0.03,
                "{keys}: pane {pane}'s mark at ({mx}, {my}) shows {found}, the probe was at \
                 {probed}"
            );
        }
        // The marks are drawn there: yellow near the mark and nothing far from it.
        let img = load(&shot);
        let (mx, my) = (marks[0].1, marks[0].2);
        let plain = reference(
            &path.join(format!("probe-{}-{}.toml", mx as u32, my as u32)),
            width,
            height,
            &[],
            &path.join(format!("plain-{keys}.png")),
        );
        let mut yellow = 0;
        for (x0, y0, p) in plain.enumerate_pixels() {
            let shown = img.get_pixel(x0, y0 + top);
            if shown != p {
                let d = (f64::from(x0) - mx).hypot(f64::from(y0) - my);
                assert!(
                    d < 60.0,
                    "{keys}: a mark far from the point at ({x0}, {y0})"
                );
                if shown[0] > 200 && shown[1] > 180 && shown[2] < 80 {
                    yellow += 1;
                }
            }
        }
        assert!(yellow > 10, "{keys}: {yellow} yellow pixels");
    }
}

#[test]
fn in_catalan_the_key_help_and_the_probe_use_the_lectures_terms() {
    // --help needs no display.
    let out = Command::new(VIEWER)
        .args(["--lang", "ca", "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8_lossy(&out.stdout);
    for term in [
        "llum ambient",
        "reflexió difosa",
        "especular",
        "focus",
        "sombreig: de Gouraud -> pla",
        "per cara",
        "per vèrtex",
    ] {
        assert!(help.contains(term), "{term}:\n{help}");
    }
    let Some(x) = Xvfb::start() else { return };
    let dir = write_scene(&scene(EYE, 320, 240), &[]);
    // h prints the key map in the window's language; the probe is gouraud probe's in Catalan.
    let mut cmd = x.viewer();
    cmd.arg(&dir.scene)
        .args(["--lang", "ca", "--frames", "2", "--keys", "h"])
        .args(["--probe", "110,120"]);
    let out = run_to_end(cmd);
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stdout.contains("gouraud-view: ratolí i tecles")
            && stdout.contains("reflexió difosa (Lambert) sí/no"),
        "{stdout}"
    );
    let cli = Command::new(RENDER)
        .arg("probe")
        .arg(&dir.scene)
        .args(["--pixel", "110,120", "--lang", "ca"])
        .env("GOURAUD_VALIDATION", "1")
        .output()
        .unwrap();
    let cli = String::from_utf8_lossy(&cli.stdout);
    assert!(
        cli.contains("llum ambient") && cli.contains("focus 0"),
        "{cli}"
    );
    assert!(stderr.contains(cli.trim_end()), "{stderr}\n---\n{cli}");
}
