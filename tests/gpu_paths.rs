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
use std::sync::Mutex;

use common::{render_scene, validating};
use gouraud::scene::{Scene, ShadingMode};
use gouraud::vk::GpuOptions;

/// The tests of this file make their devices one test at a time: once (2026-12-21), with all
/// three at once on three threads, the process died with SIGSEGV inside no test's assertion;
/// it did not come back in later runs, alone or in the suite, and was not diagnosed.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

fn one_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    // A failed test poisons the lock; the next still runs.
    ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner())
}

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
    let _serial = one_at_a_time();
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
    let _serial = one_at_a_time();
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

/// Every example with the largest allocation lowered to 3,100 bytes (258 vertices or 774
/// indices a buffer, so that blocks and the batch renderer's clusters of 1,023 indices do not
/// line up), at 24x24 so that its image still fits: meshes are cut into blocks of buffers,
/// and each picture is the one a single buffer gives, byte for byte, flat or smooth, with
/// the provoking-vertex extension or rotated indices; and the batch renderer (cluster order,
/// culling, frames cut into passes) cuts the same way.
#[test]
fn meshes_beyond_the_allocation_limit_draw_the_same_bytes_from_several_buffers() {
    let _serial = one_at_a_time();
    use gouraud::render::{BatchOptions, BatchRenderer, PassSplit, Renderer};
    use gouraud::vk::{ColorFormat, Gpu};
    let limited = |no_ext| GpuOptions {
        max_allocation: Some(3100),
        no_provoking_vertex_ext: no_ext,
        ..validating()
    };
    let (gpu_whole, gpu_cut, gpu_cut_rotated) = (
        Gpu::new(&validating()).unwrap(),
        Gpu::new(&limited(false)).unwrap(),
        Gpu::new(&limited(true)).unwrap(),
    );
    let mut cut_scenes = 0;
    for (path, mut scene) in examples() {
        scene.output.width = 24;
        scene.output.height = 24;
        for mode in [ShadingMode::Smooth, ShadingMode::Flat] {
            scene.shading.mode = mode;
            let Ok(prepared) = gouraud::render::prepare(&scene) else {
                continue;
            };
            let render = |gpu| {
                let mut r = Renderer::new(gpu, &prepared, ColorFormat::Unorm8).unwrap();
                r.render_frame(&prepared).unwrap();
                (r.read_rgb8().unwrap(), r.scene().sizes().blocks)
            };
            let (whole, one) = render(&gpu_whole);
            assert_eq!(one, 1);
            let (cut, blocks) = render(&gpu_cut);
            let (cut_rotated, _) = render(&gpu_cut_rotated);
            if blocks > 1 {
                cut_scenes += 1;
            }
            let what = format!("{} ({mode:?}, {blocks} blocks)", path.display());
            assert!(whole == cut, "{what}: cutting changed the picture");
            assert!(whole == cut_rotated, "{what}: cutting with rotated indices");
            // The batch renderer: cluster order (padding, border copies), culling and
            // frames cut into passes of one cluster, on top of the blocks.
            let mut batch_prepared = gouraud::render::prepare(&scene).unwrap();
            let mut batch = BatchRenderer::new(
                &gpu_cut,
                &mut batch_prepared,
                BatchOptions {
                    frames_in_flight: 2,
                    cull_clusters: true,
                    timestamps: false,
                    host_read: true,
                    pass_split: PassSplit::Triangles(341),
                },
            )
            .unwrap();
            batch.submit(0, &batch_prepared).unwrap();
            assert!(
                batch.finish(0).unwrap() == whole,
                "{what}: the batch renderer"
            );
        }
    }
    assert!(
        cut_scenes > 10,
        "only {cut_scenes} scenes were cut into blocks"
    );
    for gpu in [gpu_whole, gpu_cut, gpu_cut_rotated] {
        assert_eq!(gpu.validation_messages(), Vec::<String>::new());
    }
}
