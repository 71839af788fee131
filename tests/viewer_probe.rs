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
        // The marks are drawn there: yellow near the mark and nothing far from it (the
        // triangle within 60 pixels, the vectors 0.22 of the pane's smaller side, 44 to 66
        // pixels, and their labels beyond: 150).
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
                    d < 150.0,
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

/// The centroid of the pixels of `image` within 40 levels of `colour` per channel and within
/// `radius` pixels of `centre`, and their count.
fn centroid(
    image: &image::RgbImage,
    colour: [u8; 3],
    centre: (f64, f64),
    radius: f64,
) -> (usize, f64, f64) {
    let (mut n, mut sx, mut sy) = (0, 0.0, 0.0);
    for (x, y, p) in image.enumerate_pixels() {
        let (fx, fy) = (f64::from(x) + 0.5, f64::from(y) + 0.5);
        if (fx - centre.0).hypot(fy - centre.1) < radius
            && (0..3).all(|c| p[c].abs_diff(colour[c]) <= 40)
        {
            n += 1;
            sx += fx;
            sy += fy;
        }
    }
    (n, sx / n.max(1) as f64, sy / n.max(1) as f64)
}

#[test]
fn the_viewer_draws_the_lectures_vectors_at_the_probe_as_the_headless_figure_does() {
    let Some(x) = Xvfb::start() else { return };
    let dir = write_scene(&scene(EYE, 320, 240), &[]);
    let path = dir.dir.path();
    let shot = path.join("vectors.png");
    let mut cmd = x.viewer();
    cmd.arg(&dir.scene)
        .args(["--frames", "3", "--probe", "110,120", "--screenshot"])
        .arg(&shot);
    let out = run_to_end(cmd);
    let stderr = String::from_utf8_lossy(&out.stderr);
    // The labels: the names and the angles gouraud probe gives at the fragment, to 0.1°.
    let json = Command::new(RENDER)
        .arg("probe")
        .arg(&dir.scene)
        .args(["--pixel", "110,120", "--json"])
        .output()
        .unwrap();
    let json: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    let json = json.as_array().map_or(&json, |a| &a[0]);
    let light = &json["fragment_lights"][0];
    let phi = light["phi_deg"].as_f64().unwrap();
    let alpha = light["alpha_deg"].as_f64().unwrap();
    let expected = format!("vectors in pane 0: N, V, L Φ={phi:.1}°, R α={alpha:.1}°");
    assert!(stderr.contains(&expected), "{expected}\n{stderr}");
    // The arrows: R (orange) where the headless figure draws it (within a pixel, its labels
    // left out by looking only within the arrows' reach of the point).
    let headless = path.join("headless.png");
    let rendered = Command::new(RENDER)
        .arg("render")
        .arg(&dir.scene)
        .args(["--overlay", "vectors", "--pixel", "110,120", "-o"])
        .arg(&headless)
        .env("GOURAUD_VALIDATION", "1")
        .output()
        .unwrap();
    assert!(rendered.status.success());
    let orange = gouraud::figure::vectors::style::R;
    let centre = (110.5, 120.5);
    // An arrow spans 0.22 of 240 pixels: 53.
    let (n, vx, vy) = centroid(&load(&shot), orange, centre, 48.0);
    let (m, hx, hy) = centroid(&load(&headless), orange, centre, 48.0);
    assert!(n > 30 && m > 30, "{n} and {m} orange pixels");
    assert!(
        (vx - hx).hypot(vy - hy) < 2.0,
        "R in the viewer at ({vx:.1}, {vy:.1}), headless at ({hx:.1}, {hy:.1})"
    );
}
