//! Flat shading without tripled vertices: flat shading uploads about one vertex per triangle
//! (each triangle's last vertex carries its face's normal, the other corners share any vertex
//! at their position). That it draws the picture of one vertex per distinct position and
//! normal is shown on the meshes themselves (`mesh::provoking`'s tests: every corner's
//! position, colour and the last corner's normal, bit for bit); here, the counts the `gouraud`
//! binary reports, with the validation layer on.

mod common;
#[path = "common/models.rs"]
mod models;

use std::path::Path;
use std::process::{Command, Output};

use common::stderr;
use models::Model;

/// Runs `gouraud` in `cwd` with validation on.
fn gouraud_in(args: &[&str], cwd: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_gouraud"))
        .args(args)
        .current_dir(cwd)
        .env("GOURAUD_VALIDATION", "1")
        .output()
        .expect("run gouraud")
}

/// Renders `scene` (with `extra` arguments); returns its `--explain` text.
fn explain(scene: &Path, extra: &[&str], out: &Path) -> String {
    let png = out.join("out.png");
    let mut args = vec![
        "render".to_string(),
        scene.display().to_string(),
        "--explain".to_string(),
        "-o".to_string(),
        png.display().to_string(),
    ];
    args.extend(extra.iter().map(|s| s.to_string()));
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let run = gouraud_in(&args, out);
    assert!(
        run.status.success(),
        "{} {extra:?}: {}",
        scene.display(),
        stderr(&run)
    );
    assert!(
        !stderr(&run).contains("validation"),
        "{}: {}",
        scene.display(),
        stderr(&run)
    );
    String::from_utf8_lossy(&run.stdout).into_owned()
}

/// The `vertices: N uploaded` figure of an `--explain` text.
fn uploaded_vertices(explain: &str) -> u64 {
    let line = explain
        .lines()
        .find(|l| l.starts_with("vertices: "))
        .unwrap_or_else(|| panic!("no vertices line in:\n{explain}"));
    line["vertices: ".len()..]
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

fn triangles(explain: &str) -> u64 {
    let line = explain
        .lines()
        .find(|l| l.starts_with("geometry: "))
        .unwrap();
    let words: Vec<&str> = line.split_whitespace().collect();
    let at = words
        .iter()
        .position(|w| w.starts_with("triangles"))
        .unwrap();
    words[at - 1].parse().unwrap()
}

#[test]
fn a_large_face_normal_sphere_uploads_about_one_vertex_per_triangle() {
    let dir = tempfile::tempdir().unwrap();
    let scene = dir.path().join("sphere.toml");
    std::fs::write(
        &scene,
        r#"
[output]
width = 640
height = 480
[camera]
eye = [0.3, 0.5, 2.6]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fovy = 50.0
[shading]
mode = "flat"
normals = "face"
[[light]]
position = [3.0, 3.0, 3.0]
color = [0.8, 0.8, 0.8]
[[light]]
position = [-2.0, 0.5, 1.0]
color = [0.3, 0.3, 0.9]
[[object]]
shape = "sphere"
stacks = 256
slices = 512
material = { ka = [0.2, 0.2, 0.2], kd = [0.7, 0.5, 0.3], ks = [0.6, 0.6, 0.6], shininess = 30.0 }
"#,
    )
    .unwrap();
    let new_explain = explain(&scene, &[], dir.path());
    let t = triangles(&new_explain);
    assert_eq!(t, 2 * 512 * 255);
    let v_new = uploaded_vertices(&new_explain);
    // Provoking: one per triangle, and a few for positions that are never a last corner.
    assert!(
        v_new >= t && (v_new as f64) <= 1.05 * t as f64,
        "{v_new} vertices for {t} triangles:\n{new_explain}"
    );
    assert!(new_explain.contains("flat shading reads each triangle's last vertex only"));
}

/// A file whose faces share no vertex (STL), and one with vertex colours as kd (OBJ, whose
/// colours differ per position): the corners share vertices of the same position and colour.
#[test]
fn files_without_shared_vertices_and_with_vertex_colours_share_by_position() {
    let dir = tempfile::tempdir().unwrap();
    let model = Model::sphere(24, 40);
    std::fs::write(dir.path().join("ball.stl"), model.stl_binary()).unwrap();
    std::fs::write(
        dir.path().join("painted.obj"),
        model.clone().with_colors().obj(),
    )
    .unwrap();
    for (file, normals) in [
        ("ball.stl", "file"),
        ("ball.stl", "face"),
        ("painted.obj", "face"),
    ] {
        let path = dir.path().join(file);
        let extra = [
            "--mode",
            "flat",
            "--normals",
            normals,
            "--width",
            "200",
            "--height",
            "150",
        ];
        let new_explain = explain(&path, &extra, dir.path());
        let t = triangles(&new_explain) as f64;
        let v_new = uploaded_vertices(&new_explain) as f64;
        assert!(v_new <= 1.1 * t, "{file}: {v_new} for {t}\n{new_explain}");
    }
}
