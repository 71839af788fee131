//! Drawing to a window: the surface, the swapchain with its images, views, depth image,
//! framebuffers and per-image semaphores, and the per-frame synchronisation objects.
//!
//! Synchronisation of a frame (the viewer, `src/bin/gouraud-view/`, follows it):
//! 1. Frame slot `f` (of the frame ring, `render::FrameRing`) waits on its own fence: the commands it
//!    submitted last time (two frames ago) are done, so its command buffer, its uniform copy
//!    and its `image_available` semaphore (whose wait that submission consumed) may be reused.
//! 2. `acquire` signals the slot's `image_available` semaphore when the presentation engine
//!    has let go of image `i`. The submission waits on it at COLOR_ATTACHMENT_OUTPUT, the stage
//!    at which the render pass's incoming dependency makes the layout transition and the clear
//!    wait (`vk/pipeline.rs`).
//! 3. The submission signals `render_finished(i)`, a semaphore of the image, not of the frame:
//!    the presentation engine waits on it, and there is no way to know when that wait is done
//!    except that the image is acquired again, which is when the semaphore is next signalled.
//! 4. `present(i)` queues the image. OUT_OF_DATE or SUBOPTIMAL, from either call, asks for a
//!    new swapchain; the caller waits for the device to be idle first, so that no semaphore,
//!    image or framebuffer of the old one is in use when it is destroyed.

use std::sync::Arc;

use ash::{khr, vk};

use super::commands::Recorder;
use super::in_use::{Handle, InUse};
use super::instance::Instance;
use super::memory::{Buffer, COLOR_LAYERS, Image, image_barrier, image_view};
use super::render_pass::{Framebuffer, RenderPass};
use super::target::{OffscreenTarget, record_copy_to_host};
use super::{Gpu, VkError};

/// A window surface. Owned by the `Gpu` made for it (`Gpu::for_window`), which destroys it
/// after the device and before the instance.
pub struct Surface {
    raw: vk::SurfaceKHR,
    loader: khr::surface::Instance,
}

impl Surface {
    /// Takes ownership of a surface created from `instance`.
    pub(crate) fn adopt(instance: &Instance, raw: vk::SurfaceKHR) -> Surface {
        Surface {
            raw,
            loader: khr::surface::Instance::new(&instance.entry, &instance.raw),
        }
    }

    /// The first queue family of `physical` that draws and can present to this surface.
    pub(crate) fn graphics_present_family(
        &self,
        instance: &Instance,
        physical: vk::PhysicalDevice,
        device_name: &str,
    ) -> Result<u32, VkError> {
        // SAFETY: queries on a live instance, one of its physical devices and this surface.
        let families = unsafe {
            instance
                .raw
                .get_physical_device_queue_family_properties(physical)
        };
        let graphics = (0..).zip(&families);
        for (i, _) in graphics.filter(|(_, f)| f.queue_flags.contains(vk::QueueFlags::GRAPHICS)) {
            // SAFETY: as above; `i` is one of the device's queue families.
            let presents = unsafe {
                self.loader
                    .get_physical_device_surface_support(physical, i, self.raw)
            }
            .map_err(|r| VkError::call("vkGetPhysicalDeviceSurfaceSupportKHR", r))?;
            if presents {
                return Ok(i);
            }
        }
        Err(VkError::NoDevice(format!(
            "device '{device_name}' has no queue family that can both draw and present to the \
             window; choose another with --device"
        )))
    }
}

impl Drop for Surface {
    fn drop(&mut self) {
        // SAFETY: the Gpu that owns the surface drops it after the device, and every swapchain
        // made on it holds that Gpu, so none is left.
        unsafe { self.loader.destroy_surface(self.raw, None) };
    }
}

/// A binary semaphore.
pub struct Semaphore {
    handle: Arc<Handle<vk::Semaphore>>,
}

impl Semaphore {
    /// A new, unsignalled semaphore.
    pub fn new(gpu: &Arc<Gpu>) -> Result<Semaphore, VkError> {
        // SAFETY: valid create info on a live device.
        let raw = unsafe {
            gpu.device
                .create_semaphore(&vk::SemaphoreCreateInfo::default(), None)
        }
        .map_err(|r| VkError::call("vkCreateSemaphore", r))?;
        Ok(Semaphore {
            handle: Arc::new(Handle::new(gpu, raw)),
        })
    }

    pub(super) fn raw(&self) -> vk::Semaphore {
        self.handle.raw
    }

    /// Keeps the semaphore alive for a submission that waits on or signals it. A
    /// presentation that waits on it is not tracked: the swapchain's owner waits for the
    /// device to be idle before dropping the semaphores it presents with.
    pub(super) fn in_use(&self) -> InUse {
        self.handle.clone()
    }
}

/// The result of `Swapchain::acquire`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Acquired {
    /// Image `index` is ours once the semaphore given to `acquire` is signalled. `suboptimal`:
    /// it can still be drawn and presented, but the swapchain should be recreated after.
    Image {
        /// Which of the swapchain's images.
        index: u32,
        /// The swapchain no longer matches the surface exactly.
        suboptimal: bool,
    },
    /// The swapchain no longer matches the surface (a resize): nothing was acquired and the
    /// semaphore is not signalled; recreate and try again.
    OutOfDate,
}

// Field order is drop order: framebuffers before the views and the depth image they use.
// `Drop` destroys the views, then the swapchain (which owns its images).
/// The window's swapchain: its images with their views, framebuffers and one depth image,
/// and a semaphore per image that its presentation waits on.
pub struct Swapchain {
    framebuffers: Vec<Framebuffer>,
    depth: Image,
    views: Vec<vk::ImageView>,
    images: Vec<vk::Image>,
    render_finished: Vec<Semaphore>,
    raw: vk::SwapchainKHR,
    loader: khr::swapchain::Device,
    /// The images' format (B8G8R8A8_UNORM, `choose_format`).
    pub format: vk::Format,
    /// The images' size (the window's, in pixels).
    pub extent: vk::Extent2D,
    /// The images allow TRANSFER_SRC, so `record_copy` may be used.
    pub copyable: bool,
    /// The images allow TRANSFER_DST, so `record_copy_in` may be used.
    pub composable: bool,
    gpu: Arc<Gpu>,
}

impl Swapchain {
    /// The colour format the viewer draws in: UNORM, as the offscreen target, so that a
    /// window shows the bytes a headless render writes to its PNG (an _SRGB format would
    /// encode them again and brighten the image). BGRA is what X11 and most surfaces offer.
    pub fn choose_format(gpu: &Gpu) -> Result<vk::Format, VkError> {
        let surface = window_surface(gpu)?;
        // SAFETY: queries on the Gpu's physical device and its surface.
        let formats = unsafe {
            surface
                .loader
                .get_physical_device_surface_formats(gpu.physical, surface.raw)
        }
        .map_err(|r| VkError::call("vkGetPhysicalDeviceSurfaceFormatsKHR", r))?;
        let unorm = [vk::Format::B8G8R8A8_UNORM, vk::Format::R8G8B8A8_UNORM];
        unorm
            .into_iter()
            .find(|want| {
                formats.iter().any(|f| {
                    f.format == *want && f.color_space == vk::ColorSpaceKHR::SRGB_NONLINEAR
                })
            })
            .ok_or_else(|| {
                VkError::NoDevice(format!(
                    "the window surface offers no 8-bit UNORM colour format (it offers {:?})",
                    formats.iter().map(|f| f.format).collect::<Vec<_>>()
                ))
            })
    }

    /// Creates a swapchain of `format` images (from `choose_format`) for the Gpu's surface,
    /// with a depth image and one framebuffer of `render_pass` per image. `wanted` is the
    /// window's size, used where the surface leaves the extent to the swapchain (Wayland);
    /// elsewhere the surface's current extent wins, so `extent` may differ from it. Returns
    /// None when the surface has no area (a minimised window): draw nothing until a resize.
    /// `old` is the swapchain being replaced; the caller has waited for the device to be idle
    /// and drops `old` after this returns.
    pub fn new(
        gpu: &Arc<Gpu>,
        render_pass: &RenderPass,
        format: vk::Format,
        wanted: vk::Extent2D,
        old: Option<&Swapchain>,
    ) -> Result<Option<Swapchain>, VkError> {
        let Some(info) = surface_info(gpu, window_surface(gpu)?, wanted)? else {
            return Ok(None);
        };
        let info = info
            .image_format(format)
            .image_color_space(vk::ColorSpaceKHR::SRGB_NONLINEAR)
            .image_array_layers(1)
            .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
            .clipped(true)
            .old_swapchain(old.map_or(vk::SwapchainKHR::null(), |o| o.raw));
        let extent = info.image_extent;
        let depth = Image::new(
            gpu,
            "swapchain depth",
            extent,
            gpu.info().depth_format,
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
            vk::SampleCountFlags::TYPE_1,
            false,
        )?;
        let loader = khr::swapchain::Device::new(&gpu.instance.raw, &gpu.device);
        // SAFETY: the surface was checked to be presentable from the Gpu's queue family
        // (Gpu::for_window); the old swapchain, if any, is idle.
        let raw = unsafe { loader.create_swapchain(&info, None) }
            .map_err(|r| VkError::call("vkCreateSwapchainKHR", r))?;
        // From here on `swapchain` owns every handle, so an error destroys what was made.
        let mut swapchain = Swapchain {
            framebuffers: Vec::new(),
            depth,
            views: Vec::new(),
            images: Vec::new(),
            render_finished: Vec::new(),
            raw,
            loader,
            format,
            extent,
            copyable: info.image_usage.contains(vk::ImageUsageFlags::TRANSFER_SRC),
            composable: info.image_usage.contains(vk::ImageUsageFlags::TRANSFER_DST),
            gpu: gpu.clone(),
        };
        swapchain.add_images(render_pass)?;
        Ok(Some(swapchain))
    }

    /// A view, a framebuffer (with the depth image) and a render-finished semaphore per
    /// swapchain image.
    fn add_images(&mut self, render_pass: &RenderPass) -> Result<(), VkError> {
        let gpu = &self.gpu;
        // SAFETY: a live swapchain.
        let images = unsafe { self.loader.get_swapchain_images(self.raw) }
            .map_err(|r| VkError::call("vkGetSwapchainImagesKHR", r))?;
        for &image in &images {
            // SAFETY: the image belongs to the live swapchain.
            let view = unsafe { image_view(gpu, image, self.format, vk::ImageAspectFlags::COLOR) }?;
            self.views.push(view);
            self.framebuffers.push(Framebuffer::new(
                gpu,
                render_pass,
                &[view, self.depth.view()],
                // The swapchain's own views and images outlive its frames: its owner waits
                // for the device to be idle before dropping or recreating it.
                vec![self.depth.in_use()],
                self.extent,
            )?);
            self.render_finished.push(Semaphore::new(gpu)?);
        }
        self.images = images;
        Ok(())
    }

    /// Asks for the next image; `signal` is signalled when it may be drawn into. Never blocks
    /// for long with FIFO and `image_count` > frames in flight.
    pub fn acquire(&self, signal: &Semaphore) -> Result<Acquired, VkError> {
        // SAFETY: `signal` is unsignalled with no pending operation: the caller waited for
        // the fence of the submission that last waited on it.
        match unsafe {
            self.loader
                .acquire_next_image(self.raw, u64::MAX, signal.raw(), vk::Fence::null())
        } {
            Ok((index, suboptimal)) => Ok(Acquired::Image { index, suboptimal }),
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(Acquired::OutOfDate),
            Err(r) => Err(VkError::call("vkAcquireNextImageKHR", r)),
        }
    }

    /// Queues image `index` for presentation once its `render_finished` semaphore is
    /// signalled. Returns true when the swapchain should be recreated (out of date or
    /// suboptimal).
    pub fn present(&self, index: u32) -> Result<bool, VkError> {
        let wait = [self.render_finished(index).raw()];
        let swapchains = [self.raw];
        let indices = [index];
        let info = vk::PresentInfoKHR::default()
            .wait_semaphores(&wait)
            .swapchains(&swapchains)
            .image_indices(&indices);
        // SAFETY: the image was acquired and a submission that signals `wait` was queued.
        match unsafe { self.loader.queue_present(self.gpu.queue, &info) } {
            Ok(suboptimal) => Ok(suboptimal),
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(true),
            Err(r) => Err(VkError::call("vkQueuePresentKHR", r)),
        }
    }

    /// The semaphore the frame drawing image `index` signals and its presentation waits on.
    pub fn render_finished(&self, index: u32) -> &Semaphore {
        &self.render_finished[index as usize]
    }

    /// The framebuffer of image `index` (made for the render pass the swapchain was made with).
    pub fn framebuffer(&self, index: u32) -> &Framebuffer {
        &self.framebuffers[index as usize]
    }

    /// Bytes of a copy of one image made by `record_copy`: tightly packed 4-byte texels in
    /// `format`'s channel order, row 0 at the top.
    pub fn copy_size(&self) -> u64 {
        self.extent.width as u64 * self.extent.height as u64 * 4
    }

    /// Records, after a render pass of `ColorUse::Present` on image `index`: copy the image
    /// into `buffer` (at least `copy_size` bytes, TRANSFER_DST), then give the image back to
    /// presentation. Synchronisation: the pass's outgoing dependency names TRANSFER, so the
    /// first barrier (PRESENT_SRC -> TRANSFER_SRC) waits for the colour writes and the final
    /// layout transition; the second (back to PRESENT_SRC) is ordered after the copy's read,
    /// and the present semaphore signalled at the end of the submission covers it; a buffer
    /// barrier makes the copy visible to the host after the frame's fence.
    pub fn record_copy(&self, rec: &mut Recorder, index: u32, buffer: &Buffer) {
        let image = self.images[index as usize];
        let barrier = |from, to| {
            image_barrier(
                image,
                vk::ImageAspectFlags::COLOR,
                (from, to),
                vk::AccessFlags::empty(),
                vk::AccessFlags::empty(),
            )
        };
        let to_transfer = barrier(
            vk::ImageLayout::PRESENT_SRC_KHR,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
        )
        .dst_access_mask(vk::AccessFlags::TRANSFER_READ);
        let to_present = barrier(
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            vk::ImageLayout::PRESENT_SRC_KHR,
        );
        // SAFETY: recording outside a render pass into a command buffer in the recording
        // state; the image is the one the pass just drew, in PRESENT_SRC_KHR.
        unsafe {
            rec.image_barriers(
                vk::PipelineStageFlags::TRANSFER,
                vk::PipelineStageFlags::TRANSFER,
                &[to_transfer],
            )
        };
        record_copy_to_host(rec, image, self.extent, buffer);
        // SAFETY: as above; the copy's read happens-before this transition (TRANSFER stage).
        unsafe {
            rec.image_barriers(
                vk::PipelineStageFlags::TRANSFER,
                vk::PipelineStageFlags::BOTTOM_OF_PIPE,
                &[to_present],
            )
        };
    }

    /// Records, outside any render pass, the composition of image `index` from offscreen
    /// `panes` (each in TRANSFER_SRC_OPTIMAL, its colour writes made visible to transfers by
    /// its render pass's outgoing dependency), each one's region (the whole of a pane's
    /// target, the panel's part of a layer) copied to its offset; then leaves
    /// the image in COLOR_ATTACHMENT_OPTIMAL and the depth image in
    /// DEPTH_STENCIL_ATTACHMENT_OPTIMAL for a `PassPart::Closing` pass that loads both (the
    /// viewer's UI). Synchronisation: the submission waits for the image's acquire at
    /// TRANSFER (and COLOR_ATTACHMENT_OUTPUT); the first barrier orders the copies' writes
    /// after it and after every earlier use of the depth image; the last makes the copies
    /// visible to the closing pass's loads.
    pub fn record_copy_in(
        &self,
        rec: &mut Recorder,
        index: u32,
        panes: &[(&OffscreenTarget, vk::Rect2D, vk::Offset2D)],
    ) -> Result<(), VkError> {
        if !self.composable {
            return Err(VkError::internal(
                "the window surface does not allow copies into its images",
            ));
        }
        let image = self.images[index as usize];
        let color = |from, to, src, dst| {
            image_barrier(image, vk::ImageAspectFlags::COLOR, (from, to), src, dst)
        };
        let to_transfer = color(
            vk::ImageLayout::UNDEFINED,
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            vk::AccessFlags::empty(),
            vk::AccessFlags::TRANSFER_WRITE,
        );
        let depth_writes = vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE;
        let depth_stages = vk::PipelineStageFlags::EARLY_FRAGMENT_TESTS
            | vk::PipelineStageFlags::LATE_FRAGMENT_TESTS;
        let depth = image_barrier(
            self.depth.raw(),
            vk::ImageAspectFlags::DEPTH,
            (
                vk::ImageLayout::UNDEFINED,
                vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
            ),
            depth_writes,
            depth_writes | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_READ,
        );
        let to_attachment = color(
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
            vk::AccessFlags::TRANSFER_WRITE,
            vk::AccessFlags::COLOR_ATTACHMENT_READ | vk::AccessFlags::COLOR_ATTACHMENT_WRITE,
        );
        let regions: Vec<(vk::Image, vk::ImageCopy)> = panes
            .iter()
            .map(|(target, from, to)| {
                rec.uses(target.color.in_use());
                (target.color.raw(), pane_copy(*from, *to))
            })
            .collect();
        // SAFETY: recording outside a render pass; the image was acquired for this frame and
        // the submission waits for it at TRANSFER; each pane's image is in
        // TRANSFER_SRC_OPTIMAL; each region lies inside its target and, at its offset, inside
        // this image (the caller lays them out within the extent); every image outlives the
        // submission.
        unsafe {
            // From the acquire semaphore's wait stages (the image) and the depth tests (the
            // depth image's earlier frames).
            rec.image_barriers(
                vk::PipelineStageFlags::TRANSFER
                    | vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT
                    | depth_stages,
                vk::PipelineStageFlags::TRANSFER | depth_stages,
                &[to_transfer, depth],
            );
            for (source, region) in &regions {
                rec.device.cmd_copy_image(
                    rec.cmd,
                    *source,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    image,
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                    &[*region],
                );
            }
            rec.image_barriers(
                vk::PipelineStageFlags::TRANSFER,
                vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT,
                &[to_attachment],
            );
        }
        Ok(())
    }
}

impl Drop for Swapchain {
    fn drop(&mut self) {
        // SAFETY: the owner waited for the device to be idle (no frame, no presentation wait
        // uses these). The views go before the swapchain that owns their images. A
        // framebuffer a frame slot still names (held until that slot's next wait) is
        // destroyed after its views: Vulkan only forbids using it then, and nothing will.
        self.framebuffers.clear();
        // SAFETY: as above; the views were made from this swapchain's images by this device.
        unsafe {
            for view in self.views.drain(..) {
                self.gpu.device.destroy_image_view(view, None);
            }
            self.loader.destroy_swapchain(self.raw, None);
        }
    }
}

/// The copy of `from` (a rectangle of a pane's target) to `to` in a swapchain image.
fn pane_copy(from: vk::Rect2D, to: vk::Offset2D) -> vk::ImageCopy {
    let offset = |o: vk::Offset2D| vk::Offset3D::default().x(o.x).y(o.y);
    vk::ImageCopy {
        src_subresource: COLOR_LAYERS,
        src_offset: offset(from.offset),
        dst_subresource: COLOR_LAYERS,
        dst_offset: offset(to),
        extent: from.extent.into(),
    }
}

/// What a swapchain is made of for the surface as it is now: the surface, the extent (the
/// surface's, or `wanted` where the surface leaves it to the swapchain), image count, usage,
/// transform, alpha and present mode; None where the surface has no area.
fn surface_info(
    gpu: &Gpu,
    surface: &Surface,
    wanted: vk::Extent2D,
) -> Result<Option<vk::SwapchainCreateInfoKHR<'static>>, VkError> {
    let (loader, physical) = (&surface.loader, gpu.physical);
    // SAFETY: queries on the Gpu's physical device and its surface, just before creation
    // so that the extent matches the window as it is now.
    let caps = unsafe { loader.get_physical_device_surface_capabilities(physical, surface.raw) }
        .map_err(|r| VkError::call("vkGetPhysicalDeviceSurfaceCapabilitiesKHR", r))?;
    // FIFO is the one mode every device has; it is not throttled on Xvfb.
    // SAFETY: as above.
    let modes = unsafe { loader.get_physical_device_surface_present_modes(physical, surface.raw) }
        .map_err(|r| VkError::call("vkGetPhysicalDeviceSurfacePresentModesKHR", r))?;
    let present_mode = if modes.contains(&vk::PresentModeKHR::FIFO) {
        vk::PresentModeKHR::FIFO
    } else {
        *modes.first().ok_or_else(|| {
            VkError::NoDevice("the window surface has no present mode".to_string())
        })?
    };
    let extent = if caps.current_extent.width == u32::MAX {
        vk::Extent2D {
            width: wanted
                .width
                .clamp(caps.min_image_extent.width, caps.max_image_extent.width),
            height: wanted
                .height
                .clamp(caps.min_image_extent.height, caps.max_image_extent.height),
        }
    } else {
        caps.current_extent
    };
    if extent.width == 0 || extent.height == 0 {
        return Ok(None);
    }
    let mut image_count = caps.min_image_count + 1;
    if caps.max_image_count > 0 {
        image_count = image_count.min(caps.max_image_count);
    }
    // Copied out (a screenshot), and panes drawn offscreen copied in (a split view), where
    // the surface allows it.
    let usage = vk::ImageUsageFlags::COLOR_ATTACHMENT
        | (caps.supported_usage_flags
            & (vk::ImageUsageFlags::TRANSFER_SRC | vk::ImageUsageFlags::TRANSFER_DST));
    let composite_alpha = [
        vk::CompositeAlphaFlagsKHR::OPAQUE,
        vk::CompositeAlphaFlagsKHR::INHERIT,
        vk::CompositeAlphaFlagsKHR::PRE_MULTIPLIED,
        vk::CompositeAlphaFlagsKHR::POST_MULTIPLIED,
    ]
    .into_iter()
    .find(|a| caps.supported_composite_alpha.contains(*a))
    .unwrap_or(vk::CompositeAlphaFlagsKHR::OPAQUE);
    Ok(Some(
        vk::SwapchainCreateInfoKHR::default()
            .surface(surface.raw)
            .min_image_count(image_count)
            .image_extent(extent)
            .image_usage(usage)
            .pre_transform(caps.current_transform)
            .composite_alpha(composite_alpha)
            .present_mode(present_mode),
    ))
}

fn window_surface(gpu: &Gpu) -> Result<&Surface, VkError> {
    gpu.surface
        .as_ref()
        .ok_or_else(|| VkError::internal("a swapchain needs a Gpu made with Gpu::for_window"))
}
