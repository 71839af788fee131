//! The viewer's Vulkan side: the device made for the window, the scene on the GPU, and the
//! frame ring (`gouraud::render::FrameRing`, two frames in flight) drawing into the window's
//! swapchain (`SwapchainSink`). Synchronisation is the ring's and the sink's (their module
//! docs); this file adds none of its own.

use std::sync::Arc;

use anyhow::Context as _;
use ash::vk::Extent2D;
use gouraud::render::{
    FrameJob, FramePasses, FrameRing, FrameSink, PassSplit, PreparedScene, RgbImage, SceneGpu,
    SwapchainSink,
};
use gouraud::vk::{Gpu, GpuOptions, ValidationLog, VkError};
use raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use winit::window::Window;

/// Frames recorded ahead of the presentation engine: the CPU records frame n+1 while the
/// device draws frame n.
pub const FRAMES_IN_FLIGHT: usize = 2;

/// What `draw` did.
pub enum Drawn {
    /// Presented; with the image's pixels when a capture was asked for.
    Presented(Option<RgbImage>),
    /// Nothing drawn: the window has no area (minimised) or the swapchain was out of date
    /// (it is recreated on the next call). Try again on the next event.
    Skipped,
}

// Field order is drop order: the ring (each slot waiting for its frame, then the swapchain)
// before the scene and passes its frames used, and last the Gpu (device, surface, instance).
pub struct Gfx {
    ring: FrameRing<SwapchainSink>,
    scene: SceneGpu,
    /// A frame in one render pass, or cut into parts on a CPU device (`PassSplit::Auto`).
    passes: FramePasses,
    gpu: Arc<Gpu>,
}

impl Gfx {
    /// Makes the device for `window` (a queue that can present to it), the swapchain sink
    /// and the frame ring, and uploads `prepared`. The window outlives the Gfx (the viewer
    /// drops the Gfx first).
    pub fn new(
        window: &Window,
        prepared: &PreparedScene,
        options: &GpuOptions,
    ) -> anyhow::Result<Gfx> {
        let display = window
            .display_handle()
            .context("the window has no display handle")?
            .as_raw();
        let handle = window
            .window_handle()
            .context("the window has no window handle")?
            .as_raw();
        let gpu = Gpu::for_window(display, handle, options)?;
        let size = window.inner_size();
        let sink = SwapchainSink::new(
            &gpu,
            Extent2D {
                width: size.width,
                height: size.height,
            },
        )?;
        let ring = FrameRing::new(&gpu, sink, FRAMES_IN_FLIGHT, false)?;
        let scene = SceneGpu::new(&gpu, prepared, ring.sink().render_pass())?;
        let passes = scene_passes(&ring, prepared)?;
        Ok(Gfx {
            ring,
            scene,
            passes,
            gpu,
        })
    }

    pub fn validation_log(&self) -> Arc<ValidationLog> {
        self.gpu.validation_log().clone()
    }

    /// Replaces the scene on the GPU (a new plan: mode, normals, terms, materials, or a
    /// reloaded file). The old scene and passes are retired into the ring, which frees them
    /// once the frames in flight that use them have finished.
    pub fn rebuild_scene(&mut self, prepared: &PreparedScene) -> Result<(), VkError> {
        let scene = SceneGpu::new(&self.gpu, prepared, self.ring.sink().render_pass())?;
        let passes = scene_passes(&self.ring, prepared)?;
        self.ring.retire(std::mem::replace(&mut self.scene, scene));
        self.ring
            .retire(std::mem::replace(&mut self.passes, passes));
        Ok(())
    }

    /// The window's new size: the swapchain is recreated before the next frame (none while
    /// the size is zero).
    pub fn resized(&mut self, width: u32, height: u32) {
        self.ring.sink_mut().resized(Extent2D { width, height });
    }

    /// Blocks until every submitted frame has finished (for the frame time of the last one).
    pub fn wait_frames(&mut self) -> Result<(), VkError> {
        self.ring.wait_all()
    }

    /// The size frames are drawn at: the swapchain's extent, which the surface decides and
    /// which may differ from the window size asked for. None while nothing can be drawn.
    pub fn extent(&mut self) -> Result<Option<Extent2D>, VkError> {
        self.ring.sink_mut().extent()
    }

    /// Draws and presents one frame of `prepared`, whose camera the caller has set for
    /// `extent()`. With `capture`, the presented image is copied out and returned (the frame
    /// is waited on).
    pub fn draw(&mut self, prepared: &PreparedScene, capture: bool) -> anyhow::Result<Drawn> {
        let Some(extent) = self.extent()? else {
            return Ok(Drawn::Skipped);
        };
        if (prepared.width, prepared.height) != (extent.width, extent.height) {
            return Err(VkError::Internal(format!(
                "the scene's camera is set for {}x{}, the swapchain is {}x{}",
                prepared.width, prepared.height, extent.width, extent.height
            ))
            .into());
        }
        if capture {
            self.ring.sink_mut().capture_next_frame();
        }
        let Some(slot) = self.ring.submit(FrameJob::single(
            &self.scene,
            prepared,
            &self.passes,
            self.scene.whole_draws(),
        ))?
        else {
            return Ok(Drawn::Skipped);
        };
        if !capture {
            return Ok(Drawn::Presented(None));
        }
        let format = self.ring.sink().format();
        let image = self.ring.finish(slot)?.take_capture(format)?;
        Ok(Drawn::Presented(image))
    }
}

/// The render passes for `prepared`'s frames in the ring's swapchain images.
fn scene_passes(
    ring: &FrameRing<SwapchainSink>,
    prepared: &PreparedScene,
) -> Result<FramePasses, VkError> {
    FramePasses::new(
        ring.gpu(),
        PassSplit::Auto,
        prepared.triangle_count(),
        ring.sink().format(),
        ring.sink().color_use(),
    )
}
