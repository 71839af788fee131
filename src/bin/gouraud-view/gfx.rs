//! The viewer's Vulkan side: the device made for the window, the render pass, the frames in
//! flight, the swapchain and the scene on the GPU, and drawing one frame.
//!
//! Synchronisation per frame is described in `gouraud::vk::swapchain` (module docs); in short:
//! wait on the frame slot's fence, rewrite that slot's uniform copy, acquire (signals the
//! slot's `image_available`), submit waiting on it at COLOR_ATTACHMENT_OUTPUT and signalling
//! the image's `render_finished`, present waiting on that.

use std::sync::Arc;

use anyhow::Context as _;
use ash::{khr, vk};
use gouraud::render::pixels::{TexelOrder, texels_to_image};
use gouraud::render::{FramePasses, PassSplit, PreparedScene, RgbImage, SceneGpu};
use gouraud::vk::{
    Acquired, Buffer, ColorUse, CommandContext, FRAMES_IN_FLIGHT, Gpu, GpuOptions, Instance,
    RenderPass, Semaphore, Swapchain, ValidationLog, VkError,
};
use gpu_allocator::MemoryLocation;
use raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use winit::window::Window;

/// What one frame slot owns: its command buffer with its fence, and the semaphore the
/// acquire of its image signals.
struct FrameSlot {
    commands: CommandContext,
    image_available: Semaphore,
}

/// What `draw` did.
pub enum Drawn {
    /// Presented; with the image's pixels when a capture was asked for.
    Presented(Option<RgbImage>),
    /// Nothing drawn: the window has no area (minimised) or the swapchain was out of date
    /// (it is recreated on the next call). Try again on the next event.
    Skipped,
}

// Field order is drop order, after `Drop::drop` has waited for the device: the scene's
// pipeline and buffers, the swapchain (framebuffers of the render pass), the frame slots, the
// render passes, and last the Gpu (device, surface, instance).
pub struct Gfx {
    scene: SceneGpu,
    /// A frame in `render_pass`, or cut into parts on a CPU device (`PassSplit::Auto`).
    passes: FramePasses,
    swapchain: Option<Swapchain>,
    frames: Vec<FrameSlot>,
    render_pass: RenderPass,
    format: vk::Format,
    /// The slot the next frame uses.
    next_slot: usize,
    /// The swapchain must be recreated before the next frame (resize, out of date,
    /// suboptimal).
    stale: bool,
    window_size: vk::Extent2D,
    gpu: Arc<Gpu>,
}

impl Drop for Gfx {
    fn drop(&mut self) {
        // Nothing may be destroyed while a frame or a presentation still uses it.
        self.gpu.wait_idle();
    }
}

fn static_cstr(p: &'static *const std::ffi::c_char) -> &'static std::ffi::CStr {
    // SAFETY: ash-window returns pointers to its static, NUL-terminated extension names.
    unsafe { std::ffi::CStr::from_ptr(*p) }
}

impl Gfx {
    /// Makes the device for `window` (a queue that can present to it), the render pass and
    /// the frame slots, and uploads `prepared`.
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
        let extensions: Vec<&'static std::ffi::CStr> =
            ash_window::enumerate_required_extensions(display)
                .map_err(|result| VkError::Call {
                    what: "ash_window::enumerate_required_extensions",
                    result,
                })?
                .iter()
                .map(static_cstr)
                .collect();
        let instance = Instance::new(options.validate, &extensions)?;
        // SAFETY: the window outlives the surface: the viewer drops Gfx (and with it the last
        // Arc<Gpu>, which owns the surface) before the window.
        let surface = unsafe {
            ash_window::create_surface(instance.entry(), instance.raw(), display, handle, None)
        }
        .map_err(|result| VkError::Call {
            what: "vkCreate*SurfaceKHR",
            result,
        })?;
        let mut options = options.clone();
        options.device_extensions.push(khr::swapchain::NAME);
        let gpu = Gpu::with_surface(instance, surface, &options)?;

        let format = Swapchain::choose_format(&gpu)?;
        let render_pass = RenderPass::new(&gpu, format, gpu.info.depth_format, ColorUse::Present)?;
        let mut frames = Vec::with_capacity(FRAMES_IN_FLIGHT);
        for _ in 0..FRAMES_IN_FLIGHT {
            frames.push(FrameSlot {
                commands: CommandContext::new(&gpu)?,
                image_available: Semaphore::new(&gpu)?,
            });
        }
        let scene = SceneGpu::new(
            &gpu,
            prepared,
            &render_pass,
            &mut frames[0].commands,
            FRAMES_IN_FLIGHT,
        )?;
        let passes = scene_passes(&gpu, prepared, format)?;
        let size = window.inner_size();
        Ok(Gfx {
            scene,
            passes,
            swapchain: None,
            frames,
            render_pass,
            format,
            next_slot: 0,
            stale: true,
            window_size: vk::Extent2D {
                width: size.width,
                height: size.height,
            },
            gpu,
        })
    }

    pub fn validation_log(&self) -> Arc<ValidationLog> {
        self.gpu.validation_log().clone()
    }

    /// Replaces the scene on the GPU (a new plan: mode, normals, terms, materials, or a
    /// reloaded file). Waits for the device first: the old pipeline and buffers may be in use
    /// by both frames in flight.
    pub fn rebuild_scene(&mut self, prepared: &PreparedScene) -> Result<(), VkError> {
        self.gpu.wait_idle();
        let scene = SceneGpu::new(
            &self.gpu,
            prepared,
            &self.render_pass,
            &mut self.frames[0].commands,
            FRAMES_IN_FLIGHT,
        )?;
        self.scene = scene;
        self.passes = scene_passes(&self.gpu, prepared, self.format)?;
        Ok(())
    }

    /// The window's new size: the swapchain is recreated before the next frame (none while
    /// the size is zero).
    pub fn resized(&mut self, width: u32, height: u32) {
        self.window_size = vk::Extent2D { width, height };
        self.stale = true;
    }

    /// Blocks until every submitted frame has finished (for the frame time of the last one).
    pub fn wait_frames(&mut self) -> Result<(), VkError> {
        for frame in &mut self.frames {
            frame.commands.wait()?;
        }
        Ok(())
    }

    /// The size frames are drawn at: the swapchain's extent, which the surface decides and
    /// which may differ from the window size asked for. None while nothing can be drawn.
    pub fn extent(&mut self) -> Result<Option<vk::Extent2D>, VkError> {
        self.ensure_swapchain()?;
        Ok(self.swapchain.as_ref().map(|s| s.extent))
    }

    fn ensure_swapchain(&mut self) -> Result<(), VkError> {
        if !self.stale && self.swapchain.is_some() {
            return Ok(());
        }
        if self.window_size.width == 0 || self.window_size.height == 0 {
            // Minimised: keep the old swapchain (if any) unused until a real size arrives.
            return Ok(());
        }
        // The old swapchain's images, framebuffers and semaphores may be in use by frames in
        // flight and by presentation: wait, then replace it.
        self.gpu.wait_idle();
        let new = Swapchain::new(
            &self.gpu,
            &self.render_pass,
            self.format,
            self.window_size,
            self.swapchain.as_ref(),
        )?;
        self.swapchain = new;
        self.stale = false;
        Ok(())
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
        let swapchain = self.swapchain.as_ref().expect("extent() made it");
        if capture && !swapchain.copyable {
            anyhow::bail!("this window surface does not allow copying its images (screenshots)");
        }
        let slot_index = self.next_slot;
        let slot = &mut self.frames[slot_index];
        // 1. The slot's previous frame is done: its command buffer, uniform copy and
        //    semaphore are free.
        slot.commands.wait()?;
        // 2. Camera-dependent state into this slot's uniform copy, before acquiring: a failure
        //    here leaves no image acquired and no semaphore signalled.
        self.scene.update_uniforms(slot_index, prepared)?;
        // 3. Acquire: the semaphore is signalled when the image may be written.
        let (index, suboptimal) = match swapchain.acquire(slot.image_available.raw)? {
            Acquired::Image { index, suboptimal } => (index, suboptimal),
            Acquired::OutOfDate => {
                self.stale = true;
                return Ok(Drawn::Skipped);
            }
        };
        let readback = if capture {
            Some(Buffer::new(
                &self.gpu,
                "screenshot",
                swapchain.copy_size(),
                vk::BufferUsageFlags::TRANSFER_DST,
                MemoryLocation::GpuToCpu,
            )?)
        } else {
            None
        };
        // 4. Record: the render pass (its incoming dependency waits, at
        //    COLOR_ATTACHMENT_OUTPUT, for the acquire semaphore below), then the copy.
        let cmd = slot.commands.begin()?;
        let b = prepared.background;
        self.passes.record(
            &self.gpu.device,
            cmd,
            &self.render_pass,
            swapchain.framebuffer(index),
            [b.x as f32, b.y as f32, b.z as f32, 1.0],
            &self.scene,
            slot_index,
            self.scene.whole_draws(),
        );
        if let Some(buffer) = &readback {
            swapchain.record_copy(cmd, index, buffer);
        }
        // 5. Submit: wait for the image at the stage that first writes it; signal the image's
        //    present semaphore and the slot's fence.
        slot.commands.submit(
            &[(
                slot.image_available.raw,
                vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT,
            )],
            &[swapchain.render_finished(index)],
        )?;
        // 6. Present, waiting on the present semaphore.
        let recreate = swapchain.present(index)?;
        self.stale |= recreate || suboptimal;
        self.next_slot = (slot_index + 1) % FRAMES_IN_FLIGHT;

        let Some(buffer) = readback else {
            return Ok(Drawn::Presented(None));
        };
        // The copy is read once its frame is done (the fence; the buffer barrier made the
        // copy visible to the host).
        self.frames[slot_index].commands.wait()?;
        let texels = buffer
            .mapped()
            .ok_or_else(|| VkError::Internal("screenshot buffer is not host-visible".into()))?;
        Ok(Drawn::Presented(Some(to_rgb(texels, extent, self.format))))
    }
}

/// Begins the render pass on image `index` (clear to the background, depth to the far
/// plane) with the viewport and scissor on the whole image.
/// The render passes for `prepared`'s frames in swapchain images of `format`.
fn scene_passes(
    gpu: &Arc<Gpu>,
    prepared: &PreparedScene,
    format: vk::Format,
) -> Result<FramePasses, VkError> {
    FramePasses::new(
        gpu,
        PassSplit::Auto,
        prepared.triangle_count(),
        format,
        ColorUse::Present,
    )
}

/// Swapchain texels (4 bytes, `format`'s channel order) to RGB8.
fn to_rgb(texels: &[u8], extent: vk::Extent2D, format: vk::Format) -> RgbImage {
    let order = if format == vk::Format::B8G8R8A8_UNORM {
        TexelOrder::Bgra
    } else {
        TexelOrder::Rgba
    };
    texels_to_image(texels, order, extent.width, extent.height)
}
