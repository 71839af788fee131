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
output = { width = 300, height = 200, background = [0.05, 0.1, 0.15] }
camera = { eye = EYE, target = [0.0, 0.0, 0.0], up = [0.0, 1.0, 0.0], fovy = 45.0, near = 0.5, far = 50.0 }
shading = { normals = "vertex" }
light = [{ position = [2.0, 3.0, 4.0], space = "world", color = [1.0, 1.0, 1.0] }]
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
    with_eye(SCENE, eye)
}

/// "T triangles/frame (D drawn in the last frame after culling, ...)" of the --bench line.
fn bench_triangles(stderr: &str) -> (u64, u64) {
    let line = stderr
        .lines()
        .find(|l| l.contains("bench:"))
        .unwrap_or_else(|| panic!("no bench line in:\n{stderr}"));
    let number_before = |marker: &str| -> u64 {
        let head = &line[..line.find(marker).expect(marker)];
        let word = head.split_whitespace().last().expect("a number");
        let word = word.trim_start_matches('(');
        word.parse()
            .unwrap_or_else(|_| panic!("{word:?} in {line}"))
    };
    (
        number_before(" triangles/frame"),
        number_before(" drawn in the last frame"),
    )
}

/// Runs the viewer on the scene seen from `eye` turned by 50 degrees (`args`: the layout),
/// and checks that the view's columns `x0 + k * pane` (k = 0 .. modes) below row `top`
/// equal the headless render of each mode at the pane's size. Returns the --bench line's
/// triangles: all of them and those drawn.
fn run(
    x: &Xvfb,
    eye: [f64; 3],
    args: &[&str],
    modes: &[&str],
    pane: (u32, u32),
    top: u32,
) -> (u64, u64) {
    let dir = write_scene(&scene(eye), &[]);
    let path = dir.dir.path();
    let shot = path.join("shot.png");
    let mut cmd = x.viewer();
    cmd.arg(&dir.scene)
        .args(args)
        .args(["--frames", "3", "--orbit", "50", "--bench"])
        .args(["--position", "0,0", "--screenshot"])
        .arg(&shot);
    let out = run_to_end(cmd);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let triangles = bench_triangles(&stderr);
    assert_eq!(triangles.0, modes.len() as u64 * 2 * 29_700, "{stderr}");
    let screenshot = load(&shot);

    // The last frame is turned by the whole orbit: +50 degrees about +y through the target.
    let (s, c) = 50f64.to_radians().sin_cos();
    let turned = [eye[0] * c + eye[2] * s, eye[1], -eye[0] * s + eye[2] * c];
    let turned_scene = path.join("turned.toml");
    std::fs::write(&turned_scene, scene(turned)).unwrap();
    let (pw, ph) = pane;
    for (i, mode) in modes.iter().enumerate() {
        let expected = reference(
            &turned_scene,
            pw,
            ph,
            &["--mode", mode],
            &path.join(format!("{mode}.png")),
        );
        assert!(
            coverage(&expected, background(&expected)) > (pw * ph) as usize / 10,
            "{mode}: in view"
        );
        let shown: RgbImage =
            image::imageops::crop_imm(&screenshot, i as u32 * pw, top, pw, ph).to_image();
        let differing = shown
            .pixels()
            .zip(expected.pixels())
            .filter(|(a, b)| a != b)
            .count();
        assert_eq!(
            differing, 0,
            "{mode} from {eye:?}: pixels unlike the headless render"
        );
    }
    triangles
}

#[test]
fn culled_panes_equal_the_headless_renders_of_every_triangle() {
    let Some(x) = Xvfb::start() else { return };
    let split = ["--split", "flat,smooth,fragment", "--size", "600x220"];
    let modes = ["flat", "smooth", "fragment"];
    // Both spheres in every pane: about half of each faces away.
    let (all, far) = run(&x, [0.0, 0.8, 3.0], &split, &modes, (200, 200), STRIP);
    assert!(far > 0 && far < all * 4 / 5, "{far} of {all} drawn");
    // Closer, the spheres cross the panes' sides: clusters outside a pane's view volume are
    // left out besides.
    let (_, near) = run(&x, [0.0, 0.2, 1.3], &split, &modes, (200, 200), STRIP);
    assert!(near < far * 4 / 5, "{near} drawn close up, {far} further");
    // A single view beside the panel: the view's columns alone.
    let single = ["--panel", "--size", "620x200"];
    let (all, drawn) = run(&x, [0.0, 0.8, 3.0], &single, &["smooth"], (300, 200), 0);
    assert!(
        drawn < all * 4 / 5,
        "{drawn} of {all} drawn beside the panel"
    );
    // The wireframe on (the panes uploaded in file order, every triangle drawn) and off
    // again (back in cluster order, culled).
    let keys = [
        "--keys",
        "44",
        "--size",
        "600x220",
        "--split",
        "flat,smooth,fragment",
    ];
    let (_, again) = run(&x, [0.0, 0.8, 3.0], &keys, &modes, (200, 200), STRIP);
    assert_eq!(again, far, "culled as before the wireframe");
}
