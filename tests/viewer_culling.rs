//! The viewer culls as the batch renderer does (under Xvfb, tests/xvfb has the harness): a
//! scene pane without overlays is uploaded in cluster order and, each frame, only the
//! clusters that can reach a pixel are drawn. Culling must change no pixel: every pane of an
//! orbited split equals the headless `gouraud render` (file order, every triangle) at the
//! pane's size byte for byte, while the frame drew well under all of its triangles.

mod common;
mod xvfb;

use common::write_scene;
use image::RgbImage;
use xvfb::*;

/// Two spheres of many clusters each (2 * 150 * 99 = 29,700 triangles, at most 341 a cluster),
/// one mirrored (det < 0: its triangles wind the other way), and a light in world space.
const SCENE: &str = r#"
ambient = [0.2, 0.2, 0.2]
[output]
width = 300
height = 200
background = [0.05, 0.1, 0.15]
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
stacks = 100
slices = 150
translate = [-0.6, 0.0, 0.0]
scale = [0.5, 0.5, 0.5]
material = { ka = [0.3, 0.1, 0.1], kd = [0.7, 0.2, 0.2], ks = [0.8, 0.8, 0.8], shininess = 40.0 }
[[object]]
shape = "sphere"
stacks = 100
slices = 150
translate = [0.6, 0.0, 0.0]
rotate = [20.0, 0.0, 0.0]
scale = [-0.5, 0.45, 0.5]
material = { ka = [0.1, 0.1, 0.3], kd = [0.2, 0.3, 0.8], ks = [0.5, 0.5, 0.5], shininess = 20.0 }
"#;

fn scene(eye: [f64; 3]) -> String {
    SCENE.replace(
        "EYE",
        &format!("[{:?}, {:?}, {:?}]", eye[0], eye[1], eye[2]),
    )
}

/// The labels' strip above a split's panes, in rows (20 points at one pixel per point).
const STRIP: u32 = 20;

/// "T triangles/frame, D drawn after culling" of the viewer's --bench line.
fn bench_triangles(stderr: &str) -> (u64, u64) {
    let line = stderr
        .lines()
        .find(|l| l.contains("bench:"))
        .unwrap_or_else(|| panic!("no bench line in:\n{stderr}"));
    let number_before = |marker: &str| -> u64 {
        let head = &line[..line.find(marker).expect(marker)];
        let word = head.split_whitespace().last().expect("a number");
        word.parse()
            .unwrap_or_else(|_| panic!("{word:?} in {line}"))
    };
    (
        number_before(" triangles/frame"),
        number_before(" drawn after culling"),
    )
}

#[test]
fn culled_panes_equal_the_headless_renders_of_every_triangle() {
    let Some(x) = Xvfb::start() else { return };
    let eye = [0.0, 0.8, 3.0];
    let dir = write_scene(&scene(eye), &[]);
    let path = dir.dir.path();
    let shot = path.join("split.png");
    let (w, h) = (600, 220);
    let mut cmd = x.viewer();
    cmd.arg(&dir.scene)
        .args(["--split", "flat,smooth,fragment", "--size", "600x220"])
        .args(["--frames", "3", "--orbit", "50", "--bench"])
        .args(["--position", "0,0", "--screenshot"])
        .arg(&shot);
    let out = run_to_end(cmd);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let (all, drawn) = bench_triangles(&stderr);
    // Three panes of two spheres; about half of each sphere faces away.
    assert_eq!(all, 3 * 2 * 29_700, "{stderr}");
    assert!(
        drawn > 0 && drawn < all * 4 / 5,
        "{drawn} of {all} drawn:\n{stderr}"
    );
    let screenshot = load(&shot);
    assert_eq!(screenshot.dimensions(), (w, h));

    // The last frame is turned by the whole orbit: +50 degrees about +y through the target.
    let (s, c) = 50f64.to_radians().sin_cos();
    let turned = [eye[2] * s, eye[1], eye[2] * c];
    let turned_scene = path.join("turned.toml");
    std::fs::write(&turned_scene, scene(turned)).unwrap();
    for (i, mode) in ["flat", "smooth", "fragment"].into_iter().enumerate() {
        let (x0, pw) = (i as u32 * w / 3, w / 3);
        let pane = reference(
            &turned_scene,
            pw,
            h - STRIP,
            &["--mode", mode],
            &path.join(format!("{mode}.png")),
        );
        assert!(
            coverage(&pane, background(&pane)) > (pw * h) as usize / 10,
            "{mode}: in view"
        );
        let shown: RgbImage =
            image::imageops::crop_imm(&screenshot, x0, STRIP, pw, h - STRIP).to_image();
        let differing = shown
            .pixels()
            .zip(pane.pixels())
            .filter(|(a, b)| a != b)
            .count();
        assert_eq!(
            differing, 0,
            "{mode}: pixels differing from the headless render"
        );
    }
}
