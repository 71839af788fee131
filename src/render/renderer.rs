//! The headless renderer: a prepared scene drawn into one offscreen target and read back
//! through a copy (the frame ring with one slot).

use std::sync::Arc;

use super::RgbImage;
use super::frame_ring::{FrameJob, FrameRing, FrameSink};
use super::gpu_scene::SceneGpu;
use super::offscreen::{OffscreenSink, read_rgb_into, read_rgba_f32, read_rgba8};
use super::overlay::OverlaySet;
use super::overlay_gpu::OverlayGpu;
use super::passes::{FramePasses, PassSplit};
use super::prepare::PreparedScene;
use crate::vk::{ColorFormat, Gpu, OffscreenTarget, ReadPath, VkError};
use ash::vk;

/// One sample per pixel: no multisampling.
const ONE_SAMPLE: vk::SampleCountFlags = vk::SampleCountFlags::TYPE_1;

// Field order is drop order: the ring (waiting for its frame) before the overlays, scene and
// passes its frame used.
/// One picture at a time of one prepared scene, offscreen: the headless renderer.
pub struct Renderer {
    ring: FrameRing<OffscreenSink>,
    /// Only when some overlay was asked for.
    overlays: Option<OverlayGpu>,
    scene: SceneGpu,
    /// One render pass per frame, or parts of one on a CPU device (`PassSplit::Auto`).
    passes: FramePasses,
}

impl Renderer {
    /// A renderer of `prepared` into an 8-bit or float target, with no overlays and one sample.
    pub fn new(
        gpu: &Arc<Gpu>,
        prepared: &PreparedScene,
        format: ColorFormat,
    ) -> Result<Renderer, VkError> {
        Self::make(gpu, prepared, format, false, OverlaySet::NONE, ONE_SAMPLE)
    }

    /// As `new`, with `overlays` drawn over the scene (`render --overlay`); with none, the
    /// same renderer as `new` (no overlay pipeline or buffer is made).
    pub fn with_overlays(
        gpu: &Arc<Gpu>,
        prepared: &PreparedScene,
        format: ColorFormat,
        overlays: OverlaySet,
    ) -> Result<Renderer, VkError> {
        Self::make(gpu, prepared, format, false, overlays, ONE_SAMPLE)
    }

    /// As `with_overlays`, with `samples` samples per pixel (1: no multisampling, the same
    /// renderer as `with_overlays`); the count must be one of `OffscreenTarget::sample_counts`.
    pub fn with_samples(
        gpu: &Arc<Gpu>,
        prepared: &PreparedScene,
        format: ColorFormat,
        overlays: OverlaySet,
        samples: u32,
    ) -> Result<Renderer, VkError> {
        let flags = vk::SampleCountFlags::from_raw(samples);
        if samples.count_ones() != 1 || !OffscreenTarget::sample_counts(gpu).contains(flags) {
            return Err(VkError::Internal(format!(
                "{samples} samples per pixel: the device has {:?}",
                OffscreenTarget::sample_counts(gpu)
            )));
        }
        Self::make(gpu, prepared, format, false, overlays, flags)
    }

    /// As `new`, with timestamps around each frame's render passes (`gpu_time_s`).
    pub fn with_timestamps(
        gpu: &Arc<Gpu>,
        prepared: &PreparedScene,
        format: ColorFormat,
    ) -> Result<Renderer, VkError> {
        Self::make(gpu, prepared, format, true, OverlaySet::NONE, ONE_SAMPLE)
    }

    fn make(
        gpu: &Arc<Gpu>,
        prepared: &PreparedScene,
        format: ColorFormat,
        timestamps: bool,
        overlays: OverlaySet,
        samples: vk::SampleCountFlags,
    ) -> Result<Renderer, VkError> {
        let (width, height) = (prepared.width, prepared.height);
        let sink = OffscreenSink::with_read(gpu, width, height, format, ReadPath::Copy, samples)?;
        let ring = FrameRing::new(gpu, sink, 1, timestamps)?;
        let scene = SceneGpu::new(gpu, prepared, ring.sink().render_pass())?;
        let overlays = (!overlays.is_empty())
            .then(|| OverlayGpu::new(gpu, prepared, &scene, ring.sink().render_pass(), overlays))
            .transpose()?;
        let passes = FramePasses::new_multisampled(
            gpu,
            PassSplit::Auto,
            prepared.triangle_count(),
            format.vk(),
            ring.sink().color_use(),
            samples,
        )?;
        Ok(Renderer {
            ring,
            overlays,
            scene,
            passes,
        })
    }

    /// The render passes the last frame was cut into (`PassSplit::Auto`: more than one only
    /// on a CPU device, for more than `CPU_PASS_TRIANGLES` triangles).
    pub fn render_passes(&self) -> usize {
        self.ring.stats(0).render_passes
    }

    /// The device it draws on.
    pub fn gpu(&self) -> &Arc<Gpu> {
        self.ring.gpu()
    }

    /// The scene on the device.
    pub fn scene(&self) -> &SceneGpu {
        &self.scene
    }

    /// The overlays drawn over it, if any were asked for.
    pub fn overlays(&self) -> Option<&OverlayGpu> {
        self.overlays.as_ref()
    }

    /// Renders one frame of `prepared` (the scene this renderer was made for, with its
    /// current camera) and waits for it. Synchronisation: the frame ring's steps
    /// (`render::frame_ring`); the render pass's outgoing dependency makes the colour writes
    /// visible to the readback copy, a buffer barrier makes the copy visible to the host,
    /// and the fence orders the host's read after all of it.
    pub fn render_frame(&mut self, prepared: &PreparedScene) -> Result<(), VkError> {
        let runs = self.scene.whole_draws();
        let mut job = FrameJob::single(&self.scene, prepared, &self.passes, runs);
        job.panes[0].overlays = self.overlays.as_ref();
        self.ring.submit(job)?;
        self.ring.wait(0)
    }

    /// The device time of the last frame's clear and draws (None without timestamps).
    pub fn gpu_time_s(&self) -> Result<Option<f64>, VkError> {
        self.ring.gpu_time_s(0)
    }

    /// The last frame as 8-bit RGB, row 0 at the top (drops alpha).
    pub fn read_rgb8(&mut self) -> Result<RgbImage, VkError> {
        let mut image = RgbImage::new(0, 0);
        read_rgb_into(self.ring.finish(0)?, &mut image)?;
        Ok(image)
    }

    /// The last frame as 8-bit straight-alpha RGBA, row 0 at the top: alpha 0 where the
    /// background of a `transparent` scene shows.
    pub fn read_rgba8(&mut self) -> Result<image::RgbaImage, VkError> {
        read_rgba8(self.ring.finish(0)?)
    }

    /// The last frame of a Float32 target: unclamped RGBA per pixel, row 0 at the top.
    pub fn read_rgba_f32(&mut self) -> Result<Vec<[f32; 4]>, VkError> {
        read_rgba_f32(self.ring.finish(0)?)
    }
}
