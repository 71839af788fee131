//! gouraud against OpenGL 3.3 on the same Mesa (shared/peers/gl33.py, run beside us, never
//! copied): the same scene files must give the same pixels to within 1/255, but for a handful
//! of silhouette pixels, for flat and smooth, both projections and both light spaces.
//!
//! Needs python3 with moderngl, numpy and pillow (`pip install moderngl glcontext numpy
//! pillow`) and the peer folder (GOURAUD_PEER_DIR, default ../shared/peers). Without them the
//! test says so and passes, unless GOURAUD_REQUIRE_PEER=1 (as in CI), where it fails.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::*;

fn peer_dir() -> PathBuf {
    std::env::var_os("GOURAUD_PEER_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/peers"))
}

fn peer_available(dir: &Path) -> Result<(), String> {
    if !dir.join("gl33.py").exists() {
        return Err(format!("no peer at {}", dir.display()));
    }
    let ok = Command::new("python3")
        .args(["-c", "import moderngl, numpy, PIL"])
        .status()
        .map(|s| s.success())
        .unwrap_or(false);
    if ok {
        Ok(())
    } else {
        Err("python3 lacks moderngl/numpy/pillow".to_string())
    }
}

const BASE: &str = r#"
ambient = [0.2, 0.2, 0.2]
[output]
width = 256
height = 256
background = [0.1, 0.1, 0.2]
[camera]
eye = [0.0, 0.8, 3.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fovy = 50.0
ortho_height = 2.6
PROJECTION
[shading]
mode = "MODE"
normals = "NORMALS"
cull = "back"
[[light]]
position = [2.0, 2.0, 2.0]
space = "world"
color = [1.0, 1.0, 1.0]
[[light]]
position = [-1.5, 0.5, 0.0]
space = "camera"
color = [0.6, 0.4, 1.0]
[[object]]
mesh = "sphere.obj"
rotate = [0.0, 15.0, 0.0]
material = { ka = [0.2, 0.2, 0.2], kd = [0.7, 0.5, 0.3], ks = [0.9, 0.9, 0.9], shininess = 50.0 }
[[object]]
mesh = "cube.obj"
translate = [1.3, -0.6, -0.8]
rotate = [20.0, 30.0, 0.0]
scale = [0.4, 0.4, 0.4]
material = { ka = [0.3, 0.3, 0.1], kd = [0.2, 0.6, 0.8], ks = [0.5, 0.5, 0.5], shininess = 8.0 }
"#;

/// (pixels off by more than 1 level, pixels in all, max difference).
fn compare(ours: &gouraud::render::RgbImage, theirs: &image::RgbImage) -> (usize, usize, u8) {
    let mut off = 0;
    let mut max = 0;
    for (a, b) in ours
        .as_raw()
        .chunks_exact(3)
        .zip(theirs.as_raw().chunks_exact(3))
    {
        let d = (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap();
        max = max.max(d);
        if d > 1 {
            off += 1;
        }
    }
    (off, ours.as_raw().len() / 3, max)
}

#[test]
fn renders_agree_with_opengl_33_on_the_same_mesa() {
    let peer = peer_dir();
    if let Err(why) = peer_available(&peer) {
        if std::env::var("GOURAUD_REQUIRE_PEER").is_ok_and(|v| v == "1") {
            panic!("the OpenGL 3.3 peer is required (GOURAUD_REQUIRE_PEER=1): {why}");
        }
        eprintln!("SKIPPED: OpenGL 3.3 peer not available: {why}");
        return;
    }
    let work = tempfile::tempdir().unwrap();
    let make_mesh = |kind: &str, path: &Path, extra: &[&str]| {
        let ok = Command::new("python3")
            .arg(peer.join("make_mesh.py"))
            .arg(kind)
            .arg(path)
            .args(extra)
            .status()
            .unwrap()
            .success();
        assert!(ok, "make_mesh.py {kind}");
    };
    let sphere_16x32 = ["--stacks", "16", "--slices", "32"];
    make_mesh("sphere", &work.path().join("sphere.obj"), &sphere_16x32);
    make_mesh("cube", &work.path().join("cube.obj"), &[]);
    std::fs::create_dir_all(work.path().join("meshes")).unwrap();
    make_mesh(
        "sphere",
        &work.path().join("meshes/sphere_16x32.obj"),
        &sphere_16x32,
    );

    let mut scenes = Vec::new();
    for (mode, normals, projection) in [
        ("smooth", "file", "perspective"),
        ("flat", "file", "perspective"),
        ("smooth", "face", "perspective"),
        ("flat", "face", "orthographic"),
        ("smooth", "file", "orthographic"),
    ] {
        let text = BASE
            .replace("MODE", mode)
            .replace("NORMALS", normals)
            .replace("PROJECTION", &format!("projection = \"{projection}\""));
        let path = work
            .path()
            .join(format!("{mode}-{normals}-{projection}.toml"));
        std::fs::write(&path, &text).unwrap();
        scenes.push(path);
    }
    // And the peer's own scene file, as it is.
    let own = work.path().join("c_full_smooth.toml");
    std::fs::copy(peer.join("scenes/c_full_smooth.toml"), &own).unwrap();
    scenes.push(own);

    let mut report = Vec::new();
    for scene_path in &scenes {
        let theirs_path = scene_path.with_extension("gl33.png");
        let out = Command::new("python3")
            .arg(peer.join("gl33.py"))
            .arg("render")
            .arg(scene_path)
            .arg(&theirs_path)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "gl33.py: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let theirs = image::open(&theirs_path).unwrap().to_rgb8();
        let ours = render_file(scene_path, &validating());
        let (off, total, max) = compare(&ours, &theirs);
        let name = scene_path.file_name().unwrap().to_string_lossy();
        report.push(format!(
            "{name}: {off} of {total} pixels off by > 1/255 (max {max})"
        ));
        // A handful: silhouette pixels whose coverage differs between the two fill rules
        // and depth formats (24-bit fixed point there, 32-bit float here).
        assert!(off <= 20, "{}", report.join("\n"));
    }
    eprintln!("{}", report.join("\n"));
}
