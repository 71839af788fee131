//! Endurance: many frames in one process, with the camera moving every frame and the renderer
//! rebuilt now and then, must keep memory flat, every frame right, and the validation layer
//! silent. `cargo test` runs a short form; the long one (docs/reliability.md):
//!
//!     GOURAUD_ENDURANCE_FRAMES=10000 cargo test --test endurance -- --nocapture

mod common;

use std::time::Instant;

use common::validating;
use gouraud::render::{self, Renderer};
use gouraud::scene::{Scene, parse_scene_str};
use gouraud::vk::{ColorFormat, Gpu};

const SIZE: u32 = 64;

fn scene(eye: &str) -> Scene {
    let text = format!(
        "ambient = [0.3, 0.3, 0.3]\n[output]\nwidth = {SIZE}\nheight = {SIZE}\n\
         [camera]\neye = {eye}\n[[light]]\nposition = [2.0, 2.0, 2.0]\n\
         [[light]]\nposition = [-2.0, 0.0, 1.0]\ncolor = [0.2, 0.2, 1.0]\nspace = \"camera\"\n\
         [[object]]\nshape = \"sphere\"\nstacks = 16\nslices = 32\n\
         material = {{ kd = [0.7, 0.5, 0.2], ks = [0.5, 0.5, 0.5], shininess = 20.0 }}\n\
         [[object]]\nshape = \"cube\"\ntranslate = [0.0, -1.5, 0.0]\nscale = [2.0, 0.1, 2.0]\n"
    );
    parse_scene_str(&text, std::path::Path::new("endurance.toml")).expect("scene")
}

/// The process's resident set in KiB (VmRSS of /proc/self/status).
fn rss_kib() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .expect("VmRSS in /proc/self/status")
}

fn env_count(name: &str, default: usize) -> usize {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Renders frame `i` (alternating views) and checks it against its view's image.
fn frame(
    i: usize,
    renderer: &mut Renderer,
    prepared: &mut render::PreparedScene,
    cameras: &[Scene; 2],
    expected: &[gouraud::render::RgbImage],
) {
    let view = i % 2;
    prepared
        .set_camera(&cameras[view].camera, SIZE, SIZE)
        .unwrap();
    renderer.render_frame(prepared).unwrap();
    let pixels = renderer.read_rgb8().unwrap();
    assert!(
        pixels == expected[view],
        "frame {i} differs from its view's image"
    );
}

#[test]
fn many_frames_keep_memory_flat_every_frame_right_and_validation_silent() {
    let frames = env_count("GOURAUD_ENDURANCE_FRAMES", 1000);
    let rebuilds = env_count("GOURAUD_ENDURANCE_REBUILDS", (frames / 10).max(30));
    let warm_up = 50.min(frames / 2);

    // Two camera positions, each with its image from a fresh device: frame i must equal
    // the image of its camera exactly.
    let cameras = [scene("[0.0, 0.5, 3.0]"), scene("[2.5, 1.0, 1.5]")];
    let expected: Vec<_> = cameras
        .iter()
        .map(|s| common::render_scene(s, &validating()))
        .collect();
    assert_ne!(expected[0], expected[1], "the two views must differ");

    let gpu = Gpu::new(&validating()).unwrap();
    let mut prepared = render::prepare(&cameras[0]).unwrap();
    let mut renderer = Renderer::new(&gpu, &prepared, ColorFormat::Unorm8).unwrap();

    // Phase 1: one renderer, the camera moving every frame (uniforms rewritten, command
    // buffer re-recorded, fence reused).
    let mut rss_warm = 0;
    let mut samples = Vec::new();
    let started = Instant::now();
    for i in 0..frames {
        frame(i, &mut renderer, &mut prepared, &cameras, &expected);
        if i + 1 == warm_up {
            rss_warm = rss_kib();
        }
        if (i + 1) % (frames / 10).max(1) == 0 {
            samples.push((i + 1, rss_kib()));
        }
    }
    let frames_time = started.elapsed();
    let rss_frames = rss_kib();

    // Phase 2: the renderer rebuilt (pipeline, buffers, target, command pool destroyed and
    // created again), two frames each.
    let rebuild_warm_up = 5.min(rebuilds);
    let mut rss_rebuild_warm = rss_frames;
    let started = Instant::now();
    for r in 0..rebuilds {
        if r == rebuild_warm_up {
            // The first rebuilds still grow the driver's and the layer's caches.
            rss_rebuild_warm = rss_kib();
        }
        drop(renderer);
        renderer = Renderer::new(&gpu, &prepared, ColorFormat::Unorm8).unwrap();
        frame(2 * r, &mut renderer, &mut prepared, &cameras, &expected);
        frame(2 * r + 1, &mut renderer, &mut prepared, &cameras, &expected);
    }
    let rebuild_time = started.elapsed();
    let rss_rebuilds = rss_kib();

    let log = gpu.validation_log().clone();
    drop(renderer);
    drop(gpu);
    // Any message, including a leaked object reported at device destruction, fails.
    render::check_log(&log).unwrap_or_else(|e| panic!("{e}"));

    let frame_growth = rss_frames as i64 - rss_warm as i64;
    let rebuild_growth = rss_rebuilds as i64 - rss_rebuild_warm as i64;
    let measured_rebuilds = rebuilds - rebuild_warm_up;
    eprintln!(
        "endurance: {frames} frames of {SIZE}x{SIZE} in {:.1} s ({:.2} ms/frame); VmRSS after \
         {warm_up} frames {rss_warm} KiB, after all {rss_frames} KiB ({frame_growth:+} KiB); \
         samples (frame, KiB) {samples:?}; {rebuilds} rebuilds in {:.1} s, VmRSS after \
         {rebuild_warm_up} {rss_rebuild_warm} KiB, after all {rss_rebuilds} KiB \
         ({rebuild_growth:+} KiB)",
        frames_time.as_secs_f64(),
        frames_time.as_secs_f64() * 1e3 / frames.max(1) as f64,
        rebuild_time.as_secs_f64(),
    );
    // Frames allocate nothing that lives past them: measured +0 KiB over 10,000 frames.
    // 512 KiB is page-level noise; a leak of 64 bytes a frame would pass 300 frames but not
    // the long run (10,000 frames: 625 KiB).
    assert!(
        frame_growth <= 512,
        "VmRSS grew by {frame_growth} KiB over {} frames; samples {samples:?}",
        frames - warm_up
    );
    // A rebuild frees every Vulkan object it made (the layer reports any left at device
    // destruction, failing the check above) and all its host memory. The layer itself
    // (1.3.239) keeps about 4.6 KiB per rebuild (measured: flat without it), so each rebuild
    // is allowed 8 KiB over 1 MiB of noise: the long run (1,000 rebuilds) catches a leak of
    // a few KiB per rebuild, the short one a leak of a target or mesh (40 KiB or more).
    let bound = 1024 + 8 * measured_rebuilds as i64;
    assert!(
        rebuild_growth <= bound,
        "VmRSS grew by {rebuild_growth} KiB over {measured_rebuilds} rebuilds (bound {bound} KiB)"
    );
}
