//! A steady frame keeps its memory mapped: with `platform::memory::fix_allocator_thresholds`
//! (the first call of both binaries' `main`), the driver's per-frame memory is reused from one
//! frame to the next instead of being handed back to the system and faulted in again, whatever
//! the process allocated and freed before. One test in a process of its own, so that no other
//! test's allocations run beside it.

mod common;

use common::{validating, write_scene};
use gouraud::platform::memory::{fix_allocator_thresholds, minor_faults};
use gouraud::render::{self, BatchOptions, BatchRenderer, PassSplit};
use gouraud::scene::Scene;
use gouraud::vk::Gpu;

/// A 1080p sphere of 250 x 500, lit per vertex. Measured in this test (debug build, validation
/// on, 6 runs each, the machine shared with builds): without the call 4,781, 4,781, 4,664,
/// 1,081, 1,081 and 0 faults a frame; with it 0 to 5, or about 600 in a third of the runs (the
/// same ~600 with validation off and with glibc's mmap threshold fixed as well: steps of ~480
/// pages, 2 MB, whose source is not the heap's trimming and was not found). The bound lies
/// between the two modes.
const SCENE: &str = r#"
[output]
width = 1920
height = 1080
[camera]
eye = [0.0, 1.2, 4.9]
[[light]]
position = [5.0, 5.0, 3.0]
[[object]]
shape = "sphere"
stacks = 250
slices = 500
"#;

#[test]
fn steady_frames_do_not_fault_their_memory_back_in() {
    if !cfg!(all(target_os = "linux", target_env = "gnu")) {
        return;
    }
    // As `main` does, before anything is allocated.
    fix_allocator_thresholds();
    let dir = write_scene(SCENE, &[]);
    let scene = Scene::from_file(&dir.scene).unwrap();
    let gpu = Gpu::new(&validating()).unwrap();
    let log = gpu.validation_log().clone();
    let mut prepared = render::prepare(&scene).unwrap();
    let mut batch = BatchRenderer::new(
        &gpu,
        &mut prepared,
        BatchOptions {
            frames_in_flight: 1,
            cull_clusters: true,
            timestamps: false,
            host_read: true,
            pass_split: PassSplit::Never,
        },
    )
    .unwrap();
    let mut image = None;
    let mut frame = |image: &mut Option<render::RgbImage>| {
        batch.submit(0, &prepared).unwrap();
        match image {
            Some(image) => batch.finish_into(0, image).unwrap(),
            None => *image = Some(batch.finish(0).unwrap()),
        }
    };
    // The first frames compile the pipelines and grow the driver's pools.
    for _ in 0..3 {
        frame(&mut image);
    }
    let frames = 8;
    let before = minor_faults().unwrap();
    for _ in 0..frames {
        frame(&mut image);
    }
    let per_frame = (minor_faults().unwrap() - before) as f64 / frames as f64;
    drop(batch);
    drop(gpu);
    render::check_log(&log).unwrap();
    assert!(per_frame < 2000.0, "{per_frame} page faults a steady frame");
}
