//! The branches a discrete GPU takes, forced on lavapipe: every example scene renders to the
//! same bytes whichever way it goes.
//! - Staging uploads (`GpuOptions::force_staging`): device-local memory that the host cannot
//!   map is filled through staging buffers and a copy (lavapipe's memory is host-visible, so
//!   the direct path runs otherwise).
//! - Flat shading by rotated indices instead of VK_EXT_provoking_vertex
//!   (`no_provoking_vertex_ext`).
//!
//! The other two (the readback copy instead of a host-readable target, one render pass
//! instead of the CPU device's cut) are forced in `tests/bench.rs`
//! (`culled_batch_frames_equal_plain_frames_from_many_directions`, `a_frame_cut_into_...`).

mod common;

use std::path::PathBuf;

use common::{render_scene, validating};
use gouraud::scene::{Scene, ShadingMode};
use gouraud::vk::GpuOptions;

/// Every scene of `examples/` (the lecture's) and `examples/extreme/`, with each a smaller
/// output where it is large, so the suite stays quick.
fn examples() -> Vec<(PathBuf, Scene)> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut out = Vec::new();
    for dir in [root.clone(), root.join("extreme")] {
        let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
        paths.sort();
        for path in paths {
            let mut scene = Scene::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
            let (w, h) = (scene.output.width, scene.output.height);
            if w * h > 160 * 160 {
                let s = (160.0 / w.max(h) as f64).min(1.0);
                scene.output.width = ((w as f64 * s).round() as u32).max(1);
                scene.output.height = ((h as f64 * s).round() as u32).max(1);
            }
            out.push((path, scene));
        }
    }
    assert!(out.len() > 40, "only {} examples found", out.len());
    out
}

#[test]
fn staging_uploads_give_the_same_bytes_as_direct_writes() {
    let staged = GpuOptions {
        force_staging: true,
        ..validating()
    };
    for (path, scene) in examples() {
        // Scenes the renderer refuses (by design) are the robustness tests' business.
        if gouraud::render::prepare(&scene).is_err() {
            continue;
        }
        let direct = render_scene(&scene, &validating());
        let through_staging = render_scene(&scene, &staged);
        assert!(
            direct == through_staging,
            "{}: the staged upload changed the image",
            path.display()
        );
    }
}

#[test]
fn rotated_indices_give_the_same_bytes_as_the_provoking_vertex_extension() {
    let rotated = GpuOptions {
        no_provoking_vertex_ext: true,
        ..validating()
    };
    let mut flat_scenes = 0;
    for (path, mut scene) in examples() {
        // Every example drawn flat, whatever its own mode.
        scene.shading.mode = ShadingMode::Flat;
        if gouraud::render::prepare(&scene).is_err() {
            continue;
        }
        flat_scenes += 1;
        let extension = render_scene(&scene, &validating());
        let by_rotation = render_scene(&scene, &rotated);
        assert!(
            extension == by_rotation,
            "{}: rotated indices changed the flat image",
            path.display()
        );
    }
    assert!(flat_scenes > 30, "only {flat_scenes} scenes drawn flat");
}
