//! The frame ring's lifetimes, checked by the validation layer (which reports any object
//! destroyed while a submitted command buffer still uses it) on real frames:
//! - a frame whose hand-over to its sink fails after the submission (a presentation that
//!   fails) keeps everything its commands use until its fence, and is never read;
//! - a failure before the submission (an acquire that fails) submits nothing and leaves the
//!   ring usable;
//! - a scene retired while frames that use it are in flight is freed only after them;
//! - a scene, its render passes or a bare buffer dropped by their owner right after the frame
//!   that uses them was recorded and submitted are kept by that frame until its fence.

mod common;

use std::sync::Arc;

use ash::vk::PipelineStageFlags;
use common::{render_scene, validating, write_scene};
use gouraud::render::{
    self, FrameJob, FramePasses, FrameRing, FrameSink, OffscreenSink, PassSplit, PreparedScene,
    SceneGpu,
};
use gouraud::scene::Scene;
use gouraud::vk::{
    Buffer, ColorFormat, ColorUse, CommandContext, Framebuffer, Gpu, OffscreenTarget, Recorder,
    RenderPass, Semaphore, VkError, types,
};

fn scene(eye: &str) -> Scene {
    let text = format!(
        r#"
[output]
width = 40
height = 32

[camera]
eye = {eye}
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fovy = 40.0

[[light]]
position = [3.0, 4.0, 5.0]
color = [1.0, 1.0, 1.0]

[[object]]
shape = "sphere"
material = {{ ka = [0.2, 0.1, 0.1], kd = [0.7, 0.3, 0.2], ks = [0.5, 0.5, 0.5], shininess = 20.0 }}
"#
    );
    let dir = write_scene(&text, &[]);
    Scene::from_file(&dir.scene).unwrap()
}

/// Where the next call fails: an offscreen sink that fails on purpose in one step.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Fault {
    None,
    /// `acquire` fails: before anything is recorded or submitted.
    Acquire,
    /// `after_submit` fails: after the frame's commands were submitted (as a failing
    /// vkQueuePresentKHR does).
    AfterSubmit,
}

struct FaultySink {
    inner: OffscreenSink,
    fault: Fault,
}

impl FrameSink for FaultySink {
    type Slot = OffscreenTarget;

    fn render_pass(&self) -> &RenderPass {
        self.inner.render_pass()
    }
    fn color_use(&self) -> ColorUse {
        self.inner.color_use()
    }
    fn new_slot(&mut self, gpu: &Arc<Gpu>) -> Result<OffscreenTarget, VkError> {
        self.inner.new_slot(gpu)
    }
    fn acquire(&mut self, slot: &mut OffscreenTarget) -> Result<Option<u32>, VkError> {
        if self.fault == Fault::Acquire {
            self.fault = Fault::None;
            return Err(VkError::Internal("acquire failed on purpose".to_string()));
        }
        self.inner.acquire(slot)
    }
    fn framebuffer<'a>(&'a self, slot: &'a OffscreenTarget, image: u32) -> &'a Framebuffer {
        self.inner.framebuffer(slot, image)
    }
    fn record_after_passes(&self, slot: &OffscreenTarget, image: u32, rec: &mut Recorder) {
        self.inner.record_after_passes(slot, image, rec)
    }
    fn semaphores<'a>(
        &'a self,
        slot: &'a OffscreenTarget,
        image: u32,
    ) -> (Vec<(&'a Semaphore, PipelineStageFlags)>, Vec<&'a Semaphore>) {
        self.inner.semaphores(slot, image)
    }
    fn after_submit(&mut self, slot: &mut OffscreenTarget, image: u32) -> Result<(), VkError> {
        if self.fault == Fault::AfterSubmit {
            self.fault = Fault::None;
            return Err(VkError::Internal(
                "presentation failed on purpose".to_string(),
            ));
        }
        self.inner.after_submit(slot, image)
    }
}

fn job<'a>(
    scene: &'a SceneGpu,
    prepared: &'a PreparedScene,
    passes: &'a FramePasses,
) -> FrameJob<'a> {
    FrameJob::single(scene, prepared, passes, scene.whole_draws())
}

/// A ring of `slots` over a faulty sink, the scene on the device and its passes.
fn ring(
    gpu: &Arc<Gpu>,
    prepared: &PreparedScene,
    slots: usize,
) -> (FrameRing<FaultySink>, SceneGpu, FramePasses) {
    let inner = OffscreenSink::new(
        gpu,
        prepared.width,
        prepared.height,
        ColorFormat::Unorm8,
        false,
    )
    .unwrap();
    let ring = FrameRing::new(
        gpu,
        FaultySink {
            inner,
            fault: Fault::None,
        },
        slots,
        false,
    )
    .unwrap();
    let scene = SceneGpu::new(gpu, prepared, ring.sink().render_pass()).unwrap();
    let passes = FramePasses::new(
        gpu,
        PassSplit::Never,
        prepared.triangle_count(),
        ColorFormat::Unorm8.vk(),
        ring.sink().color_use(),
    )
    .unwrap();
    (ring, scene, passes)
}

#[test]
fn a_frame_whose_hand_over_fails_keeps_what_it_uses_until_its_fence_and_is_never_read() {
    let gpu = Gpu::new(&validating()).unwrap();
    let log = gpu.validation_log().clone();
    let prepared = render::prepare(&scene("[0.0, 0.5, 3.0]")).unwrap();
    let (mut ring, scene, passes) = ring(&gpu, &prepared, 2);
    ring.sink_mut().fault = Fault::AfterSubmit;
    let slot = ring.next_slot();
    let err = ring.submit(job(&scene, &prepared, &passes)).unwrap_err();
    assert!(err.to_string().contains("on purpose"), "{err}");
    assert!(
        ring.is_pending(slot),
        "the frame was submitted before the failure"
    );
    // Its readback is never read.
    let read = ring.finish(slot).map(|_| ()).unwrap_err();
    assert!(read.to_string().contains("not read"), "{read}");
    // Dropped at once after the failure, with another frame in flight: the slot's target
    // and readback buffer, the scene and its uniform copy go only after their fences (the
    // validation layer reports any object destroyed while a submission uses it).
    ring.sink_mut().fault = Fault::AfterSubmit;
    let _ = ring.submit(job(&scene, &prepared, &passes));
    drop(ring);
    drop(scene);
    drop(passes);
    drop(gpu);
    assert_eq!(log.messages(), Vec::<String>::new());
}

#[test]
fn a_failure_before_the_submission_submits_nothing_and_the_ring_goes_on() {
    let gpu = Gpu::new(&validating()).unwrap();
    let log = gpu.validation_log().clone();
    let scene_a = scene("[0.0, 0.5, 3.0]");
    let expected = render_scene(&scene_a, &validating());
    let prepared = render::prepare(&scene_a).unwrap();
    let (mut ring, scene, passes) = ring(&gpu, &prepared, 1);
    ring.sink_mut().fault = Fault::Acquire;
    assert!(ring.submit(job(&scene, &prepared, &passes)).is_err());
    assert!(!ring.is_pending(0), "nothing was submitted");
    assert!(ring.finish(0).is_err(), "no frame to read");
    // The next frame draws as if nothing had happened.
    let slot = ring
        .submit(job(&scene, &prepared, &passes))
        .unwrap()
        .unwrap();
    assert!(
        read(&mut ring, slot) == expected,
        "the frame after the failure differs"
    );
    drop((ring, scene, passes, gpu));
    assert_eq!(log.messages(), Vec::<String>::new());
}

/// The colour of a finished frame, as RGB.
fn read(ring: &mut FrameRing<FaultySink>, slot: usize) -> render::RgbImage {
    let target = ring.finish(slot).unwrap();
    let texels = target.texels().unwrap();
    let extent = target.extent();
    let mut image = render::RgbImage::new(extent.width, extent.height);
    for (y, row) in image.rows_mut().enumerate() {
        for (px, texel) in row.zip(texels.row(y).chunks_exact(4)) {
            px.0 = [texel[0], texel[1], texel[2]];
        }
    }
    image
}

#[test]
fn a_scene_and_its_passes_dropped_right_after_their_frame_is_submitted_outlive_it() {
    let gpu = Gpu::new(&validating()).unwrap();
    let log = gpu.validation_log().clone();
    let scene_a = scene("[0.0, 0.5, 3.0]");
    let expected = render_scene(&scene_a, &validating());
    let prepared = render::prepare(&scene_a).unwrap();
    let (mut ring, scene, passes) = ring(&gpu, &prepared, 2);
    let slot = ring
        .submit(job(&scene, &prepared, &passes))
        .unwrap()
        .unwrap();
    assert!(ring.is_pending(slot), "the frame is in flight");
    // Its pipelines, vertex and index buffers, descriptor sets and render passes lose their
    // owners while the device may still run the frame (the validation layer reports any
    // object destroyed while a submission uses it).
    drop(scene);
    drop(passes);
    assert!(
        read(&mut ring, slot) == expected,
        "the frame drew the whole scene"
    );
    drop((ring, gpu));
    assert_eq!(log.messages(), Vec::<String>::new());
}

#[test]
fn buffers_dropped_right_after_a_recorded_copy_is_submitted_outlive_it() {
    let gpu = Gpu::new(&validating()).unwrap();
    let log = gpu.validation_log().clone();
    // Long enough to be still running when the buffers lose their owners. Measured with the
    // recorder's references taken out: with a 1 MiB copy nothing was reported in 4 of 6 runs
    // (the copy had finished before the drop); with 256 MiB the early free crashed lavapipe's
    // copy in 6 of 6.
    let size = 256 << 20;
    let buffer = |name, usage| {
        Buffer::new(
            &gpu,
            name,
            size,
            usage,
            gpu_allocator::MemoryLocation::GpuOnly,
        )
        .unwrap()
    };
    let src = buffer("source", types::BufferUsageFlags::TRANSFER_SRC);
    let dst = buffer("destination", types::BufferUsageFlags::TRANSFER_DST);
    let mut commands = CommandContext::new(&gpu).unwrap();
    {
        let mut rec = commands.begin().unwrap();
        rec.copy_buffer(&src, &dst, size);
    }
    commands.submit(&[], &[]).unwrap();
    drop(src);
    drop(dst);
    assert!(commands.is_pending());
    commands.wait().unwrap();
    drop((commands, gpu));
    assert_eq!(log.messages(), Vec::<String>::new());
}

#[test]
fn a_scene_retired_while_its_frames_are_in_flight_outlives_them() {
    let gpu = Gpu::new(&validating()).unwrap();
    let log = gpu.validation_log().clone();
    let (scene_a, scene_b) = (scene("[0.0, 0.5, 3.0]"), scene("[2.0, 1.5, 2.0]"));
    let (want_a, want_b) = (
        render_scene(&scene_a, &validating()),
        render_scene(&scene_b, &validating()),
    );
    let prepared_a = render::prepare(&scene_a).unwrap();
    let prepared_b = render::prepare(&scene_b).unwrap();
    let (mut ring, first, passes) = ring(&gpu, &prepared_a, 2);
    // Frame 1 draws scene A and stays in flight while A is retired and B replaces it.
    let slot_a = ring
        .submit(job(&first, &prepared_a, &passes))
        .unwrap()
        .unwrap();
    let second = SceneGpu::new(&gpu, &prepared_b, ring.sink().render_pass()).unwrap();
    ring.retire(first);
    let slot_b = ring
        .submit(job(&second, &prepared_b, &passes))
        .unwrap()
        .unwrap();
    assert_ne!(slot_a, slot_b);
    assert!(read(&mut ring, slot_a) == want_a, "scene A's frame");
    assert!(read(&mut ring, slot_b) == want_b, "scene B's frame");
    // Slot A again: its fence waited, what was retired into it is freed; B is drawn on.
    ring.submit(job(&second, &prepared_b, &passes)).unwrap();
    drop((ring, second, passes, gpu));
    assert_eq!(log.messages(), Vec::<String>::new());
}
