//! Flat shading without tripled vertices (issue 15): flat shading uploads about one vertex per
//! triangle (each triangle's last vertex carries its face's normal, the other corners share
//! any vertex at their position), and draws byte for byte the image of the per-corner layout
//! gouraud uploaded before (`GOURAUD_FLAT_LAYOUT=per-corner`).
//!
//! Every image here is rendered twice by the `gouraud` binary, once in each layout, with the
//! validation layer on, and the two PNG files are compared byte for byte.

mod common;
#[path = "common/models.rs"]
mod models;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::stderr;
use models::Model;

/// Runs `gouraud` in `cwd` with validation on, in the given flat layout (None: the default).
fn gouraud_in(layout: Option<&str>, args: &[&str], cwd: &Path) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_gouraud"));
    command
        .args(args)
        .current_dir(cwd)
        .env("GOURAUD_VALIDATION", "1")
        .env_remove("GOURAUD_FLAT_LAYOUT");
    if let Some(layout) = layout {
        command.env("GOURAUD_FLAT_LAYOUT", layout);
    }
    command.output().expect("run gouraud")
}

/// Renders `scene` (with `extra` arguments) in both layouts into `out`; returns the two PNGs'
/// bytes and the `--explain` text of each.
fn both_layouts(scene: &Path, extra: &[&str], out: &Path) -> [(Vec<u8>, String); 2] {
    [None, Some("per-corner")].map(|layout| {
        let png = out.join(format!("{}.png", layout.unwrap_or("provoking")));
        let mut args = vec![
            "render".to_string(),
            scene.display().to_string(),
            "--explain".to_string(),
            "-o".to_string(),
            png.display().to_string(),
        ];
        args.extend(extra.iter().map(|s| s.to_string()));
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let run = gouraud_in(layout, &args, out);
        assert!(
            run.status.success(),
            "{} {extra:?} ({layout:?}): {}",
            scene.display(),
            stderr(&run)
        );
        assert!(
            !stderr(&run).contains("validation"),
            "{}: {}",
            scene.display(),
            stderr(&run)
        );
        let explain = String::from_utf8_lossy(&run.stdout).into_owned();
        (std::fs::read(&png).unwrap(), explain)
    })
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

fn example_scenes() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(&root)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    scenes.sort();
    assert!(scenes.len() >= 20, "examples found: {scenes:?}");
    scenes
}

#[test]
fn every_example_in_flat_shading_draws_the_same_png_in_both_layouts() {
    let dir = tempfile::tempdir().unwrap();
    let mut compacted = 0;
    for scene in example_scenes() {
        // Each example in flat shading with its own normals, and with face normals.
        for normals in [None, Some("face")] {
            let mut extra = vec!["--mode", "flat", "--width", "160", "--height", "120"];
            if let Some(n) = normals {
                extra.extend(["--normals", n]);
            }
            let [(new, new_explain), (old, old_explain)] = both_layouts(&scene, &extra, dir.path());
            assert!(
                new == old,
                "{} {extra:?}: the provoking layout's PNG differs from the per-corner one's",
                scene.display()
            );
            let (fewer, before) = (
                uploaded_vertices(&new_explain),
                uploaded_vertices(&old_explain),
            );
            assert!(fewer <= before, "{}: {fewer} > {before}", scene.display());
            if fewer < before {
                compacted += 1;
            }
        }
    }
    // Every example with face normals, at least, is laid out anew.
    assert!(
        compacted >= 20,
        "{compacted} renders uploaded fewer vertices"
    );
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
    let [(new, new_explain), (old, old_explain)] = both_layouts(&scene, &[], dir.path());
    assert!(new == old, "the sphere's PNGs differ between the layouts");
    let t = triangles(&new_explain);
    assert_eq!(t, 2 * 512 * 255);
    let (v_new, v_old) = (
        uploaded_vertices(&new_explain),
        uploaded_vertices(&old_explain),
    );
    // Per corner: a vertex per distinct (position, face normal), 3 per triangle but where
    // a quad's two triangles round to one normal.
    assert!(v_old as f64 > 2.9 * t as f64, "{old_explain}");
    // Provoking: one per triangle, and a few for positions that are never a last corner.
    assert!(
        v_new >= t && (v_new as f64) <= 1.05 * t as f64,
        "{v_new} vertices for {t} triangles:\n{new_explain}"
    );
    assert!(new_explain.contains("flat shading reads each triangle's last vertex only"));
    // And the frames of a flat turntable (the batch renderer, its clusters) as well.
    for layout in [None, Some("per-corner")] {
        let pattern = format!("{}-%d.png", layout.unwrap_or("provoking"));
        let run = gouraud_in(
            layout,
            &[
                "render",
                "sphere.toml",
                "--turntable",
                "3",
                "--width",
                "200",
                "--height",
                "150",
                "-o",
                &pattern,
            ],
            dir.path(),
        );
        assert!(run.status.success(), "{}", stderr(&run));
        assert!(!stderr(&run).contains("validation"), "{}", stderr(&run));
    }
    for i in 0..3 {
        let a = std::fs::read(dir.path().join(format!("provoking-{i}.png"))).unwrap();
        let b = std::fs::read(dir.path().join(format!("per-corner-{i}.png"))).unwrap();
        assert!(a == b, "turntable frame {i} differs between the layouts");
    }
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
        let [(new, new_explain), (old, old_explain)] = both_layouts(&path, &extra, dir.path());
        assert!(new == old, "{file} {normals}: the PNGs differ");
        let t = triangles(&new_explain) as f64;
        let (v_new, v_old) = (
            uploaded_vertices(&new_explain) as f64,
            uploaded_vertices(&old_explain) as f64,
        );
        assert!(v_old > 2.5 * t, "{file}: {v_old} for {t}\n{old_explain}");
        assert!(v_new <= 1.1 * t, "{file}: {v_new} for {t}\n{new_explain}");
    }
}
