//! Frames into a window's swapchain (the viewer's sink). Synchronisation of a frame, on top of
//! the frame ring's (`render::frame_ring`) and the swapchain's (`vk::Swapchain` module docs):
//! `acquire` signals the slot's `image_available` semaphore, which the submission waits on at
//! COLOR_ATTACHMENT_OUTPUT (the stage of the render pass's layout transition and clear); the
//! submission signals the image's `render_finished` semaphore, which presentation waits on.
//! A screenshot is a copy of the presented image into a buffer the slot owns, read after the
//! slot's fence: a failed presentation can never free it while the copy may still run.

use std::sync::Arc;

use ash::vk::{
    BufferUsageFlags, Extent2D, Format, Offset2D, PipelineStageFlags, Rect2D, SampleCountFlags,
};
use gpu_allocator::MemoryLocation;

use super::RgbImage;
use super::frame_ring::FrameSink;
use super::pixels::{TexelOrder, texels_to_image};
use crate::vk::{
    Acquired, Buffer, ColorUse, Framebuffer, Gpu, OffscreenTarget, PassPart, Recorder, RenderPass,
    Semaphore, Swapchain, VkError,
};

/// What one frame slot owns for presentation.
pub struct PresentSlot {
    /// Signalled by the acquire of this slot's image, waited on by its submission.
    image_available: Semaphore,
    /// The screenshot of this slot's frame, where one was asked for.
    capture: Option<(Buffer, Extent2D)>,
}

/// The window's swapchain, recreated when the window changes.
// Field order is drop order: the swapchain (its framebuffers) before the render pass.
pub struct SwapchainSink {
    swapchain: Option<Swapchain>,
    render_pass: RenderPass,
    /// Finishes a frame composed of panes drawn offscreen (loads their copies, presents).
    closing_pass: RenderPass,
    format: Format,
    /// The swapchain must be recreated before the next frame (resize, out of date,
    /// suboptimal).
    stale: bool,
    window_size: Extent2D,
    /// Copy the next frame's image out (a screenshot).
    capture_next: bool,
    gpu: Arc<Gpu>,
}

impl SwapchainSink {
    /// For `gpu`'s window surface (`Gpu::for_window`), whose window is `window_size` now.
    pub fn new(gpu: &Arc<Gpu>, window_size: Extent2D) -> Result<SwapchainSink, VkError> {
        let format = Swapchain::choose_format(gpu)?;
        let depth = gpu.info().depth_format;
        let render_pass = RenderPass::new(gpu, format, depth, ColorUse::Present)?;
        let closing_pass = RenderPass::new_multisampled(
            gpu,
            format,
            depth,
            ColorUse::Present,
            PassPart::Closing,
            SampleCountFlags::TYPE_1,
        )?;
        Ok(SwapchainSink {
            swapchain: None,
            render_pass,
            closing_pass,
            format,
            stale: true,
            window_size,
            capture_next: false,
            gpu: gpu.clone(),
        })
    }

    /// The swapchain images' format.
    pub fn format(&self) -> Format {
        self.format
    }

    /// Whether frames can be composed of panes drawn offscreen (the images take copies).
    pub fn composable(&self) -> bool {
        self.swapchain.as_ref().is_some_and(|s| s.composable)
    }

    /// The window's new size: the swapchain is recreated before the next frame (none while
    /// the size is zero).
    pub fn resized(&mut self, size: Extent2D) {
        self.window_size = size;
        self.stale = true;
    }

    /// The size frames are drawn at: the swapchain's extent, which the surface decides and
    /// which may differ from the window size asked for. None while nothing can be drawn.
    pub fn extent(&mut self) -> Result<Option<Extent2D>, VkError> {
        self.ensure_swapchain()?;
        Ok(self.swapchain.as_ref().map(|s| s.extent))
    }

    /// Copy the next frame drawn out of its image, for `PresentSlot::take_capture` once it
    /// has finished. Where the surface does not allow copying its images, that frame fails.
    pub fn capture_next_frame(&mut self) {
        self.capture_next = true;
    }

    fn ensure_swapchain(&mut self) -> Result<(), VkError> {
        // Minimised: keep the old swapchain (if any) unused until a real size arrives.
        let minimised = self.window_size.width == 0 || self.window_size.height == 0;
        if minimised || (!self.stale && self.swapchain.is_some()) {
            return Ok(());
        }
        // The old swapchain's images, framebuffers and semaphores may be in use by frames in
        // flight and by presentation (whose end no fence reports): wait, then replace it.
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

    /// The swapchain of the image `acquire` gave.
    fn acquired(&self) -> &Swapchain {
        self.swapchain
            .as_ref()
            .expect("acquire gave an image of it")
    }
}

impl PresentSlot {
    /// The screenshot of this slot's finished frame, if one was asked for (once).
    pub fn take_capture(&mut self, format: Format) -> Result<Option<RgbImage>, VkError> {
        let Some((buffer, extent)) = self.capture.take() else {
            return Ok(None);
        };
        let texels = buffer
            .mapped()
            .ok_or_else(|| VkError::internal("screenshot buffer is not host-visible"))?;
        let order = if format == Format::B8G8R8A8_UNORM {
            TexelOrder::Bgra
        } else {
            TexelOrder::Rgba
        };
        Ok(Some(texels_to_image(
            texels,
            order,
            extent.width,
            extent.height,
        )))
    }
}

impl FrameSink for SwapchainSink {
    type Slot = PresentSlot;

    fn render_pass(&self) -> &RenderPass {
        &self.render_pass
    }

    fn color_use(&self) -> ColorUse {
        ColorUse::Present
    }

    fn new_slot(&mut self, gpu: &Arc<Gpu>) -> Result<PresentSlot, VkError> {
        Ok(PresentSlot {
            image_available: Semaphore::new(gpu)?,
            capture: None,
        })
    }

    fn acquire(&mut self, slot: &mut PresentSlot) -> Result<Option<u32>, VkError> {
        // The slot's previous frame has finished: its screenshot, if unread, goes.
        slot.capture = None;
        self.ensure_swapchain()?;
        let Some(swapchain) = &self.swapchain else {
            return Ok(None);
        };
        if self.capture_next && !swapchain.copyable {
            return Err(VkError::NoDevice(
                "this window surface does not allow copying its images (screenshots)".to_string(),
            ));
        }
        let Acquired::Image { index, suboptimal } = swapchain.acquire(&slot.image_available)?
        else {
            // Out of date.
            self.stale = true;
            return Ok(None);
        };
        self.stale |= suboptimal;
        if std::mem::take(&mut self.capture_next) {
            let buffer = Buffer::new(
                &self.gpu,
                "screenshot",
                swapchain.copy_size(),
                BufferUsageFlags::TRANSFER_DST,
                MemoryLocation::GpuToCpu,
            )?;
            slot.capture = Some((buffer, swapchain.extent));
        }
        Ok(Some(index))
    }

    fn framebuffer<'a>(&'a self, _slot: &'a PresentSlot, image: u32) -> &'a Framebuffer {
        self.acquired().framebuffer(image)
    }

    fn record_after_passes(&self, slot: &PresentSlot, image: u32, rec: &mut Recorder) {
        if let (Some((buffer, _)), Some(swapchain)) = (&slot.capture, &self.swapchain) {
            swapchain.record_copy(rec, image, buffer);
        }
    }

    fn semaphores<'a>(
        &'a self,
        slot: &'a PresentSlot,
        image: u32,
    ) -> (Vec<(&'a Semaphore, PipelineStageFlags)>, Vec<&'a Semaphore>) {
        (
            // The render pass writes the image at COLOR_ATTACHMENT_OUTPUT; a composed
            // frame's copies write it at TRANSFER first.
            vec![(
                &slot.image_available,
                PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT | PipelineStageFlags::TRANSFER,
            )],
            vec![self.acquired().render_finished(image)],
        )
    }

    fn record_composite(
        &self,
        _slot: &PresentSlot,
        image: u32,
        rec: &mut Recorder,
        panes: &[(&OffscreenTarget, Rect2D, Offset2D)],
    ) -> Result<(), VkError> {
        self.acquired().record_copy_in(rec, image, panes)
    }

    fn closing_pass(&self) -> Option<&RenderPass> {
        Some(&self.closing_pass)
    }

    fn after_submit(&mut self, _slot: &mut PresentSlot, image: u32) -> Result<(), VkError> {
        self.stale |= self.acquired().present(image)?;
        Ok(())
    }
}

impl Drop for SwapchainSink {
    fn drop(&mut self) {
        // Presentation may still wait on the swapchain's semaphores, which no fence reports.
        self.gpu.wait_idle();
    }
}
