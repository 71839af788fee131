//! The offscreen target: a colour and a depth attachment, the render pass and framebuffer that
//! draw into them, and the host-visible buffer the colour image is copied to.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::memory::{Buffer, Image, subresource_range};
use super::pipeline::{ColorUse, Framebuffer, RenderPass};
use super::{Gpu, VkError};

/// The colour formats an offscreen target can have.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColorFormat {
    /// R8G8B8A8_UNORM: clamps like OpenGL's default framebuffer. What PNGs are made from.
    Unorm8,
    /// R32G32B32A32_SFLOAT: the unclamped colours, to check that no NaN or Inf is produced.
    Float32,
}

impl ColorFormat {
    pub fn vk(self) -> vk::Format {
        match self {
            ColorFormat::Unorm8 => vk::Format::R8G8B8A8_UNORM,
            ColorFormat::Float32 => vk::Format::R32G32B32A32_SFLOAT,
        }
    }
    pub fn bytes_per_pixel(self) -> u64 {
        match self {
            ColorFormat::Unorm8 => 4,
            ColorFormat::Float32 => 16,
        }
    }
}

// Field order is drop order: framebuffer before the views it uses and the render pass.
pub struct OffscreenTarget {
    pub framebuffer: Framebuffer,
    pub render_pass: RenderPass,
    pub color: Image,
    pub depth: Image,
    pub readback: Buffer,
    pub format: ColorFormat,
    pub extent: vk::Extent2D,
}

impl OffscreenTarget {
    pub fn new(
        gpu: &Arc<Gpu>,
        width: u32,
        height: u32,
        format: ColorFormat,
    ) -> Result<OffscreenTarget, VkError> {
        let max = gpu.info.limits.max_image_dimension2_d;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(VkError::ImageSize { width, height, max });
        }
        let extent = vk::Extent2D { width, height };
        let color = Image::new(
            gpu,
            "colour target",
            extent,
            format.vk(),
            vk::ImageUsageFlags::COLOR_ATTACHMENT | vk::ImageUsageFlags::TRANSFER_SRC,
            vk::ImageAspectFlags::COLOR,
        )?;
        let depth = Image::new(
            gpu,
            "depth target",
            extent,
            gpu.info.depth_format,
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
            vk::ImageAspectFlags::DEPTH,
        )?;
        let render_pass =
            RenderPass::new(gpu, format.vk(), gpu.info.depth_format, ColorUse::Readback)?;
        let framebuffer = Framebuffer::new(gpu, &render_pass, &[color.view, depth.view], extent)?;
        let readback = Buffer::new(
            gpu,
            "readback",
            width as u64 * height as u64 * format.bytes_per_pixel(),
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        )?;
        Ok(OffscreenTarget {
            framebuffer,
            render_pass,
            color,
            depth,
            readback,
            format,
            extent,
        })
    }

    /// Records, after the render pass: copy the colour image (already in
    /// TRANSFER_SRC_OPTIMAL, made visible to transfers by the pass's outgoing dependency) into
    /// the readback buffer, then make the copy's writes visible to the host.
    pub fn record_readback(&self, device: &ash::Device, cmd: vk::CommandBuffer) {
        record_copy_to_host(device, cmd, self.color.raw, self.extent, self.readback.raw);
    }

    /// The pixels of the last frame, row 0 at the top, as tightly packed texels of the
    /// target's format. Call only after the frame's fence has been waited on.
    pub fn pixels(&self) -> Result<&[u8], VkError> {
        self.readback
            .mapped()
            .ok_or_else(|| VkError::Internal("readback buffer is not host-visible".to_string()))
    }

    pub fn subresource_range() -> vk::ImageSubresourceRange {
        subresource_range(vk::ImageAspectFlags::COLOR)
    }
}

/// Records: copy the whole of `image` (one colour layer of `extent`, in TRANSFER_SRC_OPTIMAL
/// and made visible to transfers by the caller) into `buffer`, tightly packed, row 0 at the
/// top; then make the copy's writes visible to host reads after the submission's fence.
pub(crate) fn record_copy_to_host(
    device: &ash::Device,
    cmd: vk::CommandBuffer,
    image: vk::Image,
    extent: vk::Extent2D,
    buffer: vk::Buffer,
) {
    let region = vk::BufferImageCopy {
        buffer_offset: 0,
        buffer_row_length: 0,
        buffer_image_height: 0,
        image_subresource: vk::ImageSubresourceLayers {
            aspect_mask: vk::ImageAspectFlags::COLOR,
            mip_level: 0,
            base_array_layer: 0,
            layer_count: 1,
        },
        image_offset: vk::Offset3D::default(),
        image_extent: vk::Extent3D {
            width: extent.width,
            height: extent.height,
            depth: 1,
        },
    };
    let to_host = vk::BufferMemoryBarrier::default()
        .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
        .dst_access_mask(vk::AccessFlags::HOST_READ)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .buffer(buffer)
        .offset(0)
        .size(vk::WHOLE_SIZE);
    // SAFETY: recording into a command buffer in the recording state; the caller guarantees
    // the image's layout and that the buffer holds the whole image.
    unsafe {
        device.cmd_copy_image_to_buffer(
            cmd,
            image,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            buffer,
            &[region],
        );
        device.cmd_pipeline_barrier(
            cmd,
            vk::PipelineStageFlags::TRANSFER,
            vk::PipelineStageFlags::HOST,
            vk::DependencyFlags::empty(),
            &[],
            &[to_host],
            &[],
        );
    }
}

/// An offscreen target whose colour image the host reads directly: a LINEAR image in
/// host-visible memory, left in layout GENERAL by the render pass, whose outgoing
/// dependency makes the colour writes visible to host reads; no copy to a buffer. Only
/// where that memory is also device-local (unified memory: lavapipe, integrated GPUs), so
/// that rendering into it is no slower than into an optimal image.
// Field order is drop order: framebuffer before the views it uses and the render pass.
pub struct HostReadTarget {
    pub framebuffer: Framebuffer,
    pub render_pass: RenderPass,
    pub color: Image,
    pub depth: Image,
    pub extent: vk::Extent2D,
    layout: vk::SubresourceLayout,
}

impl HostReadTarget {
    /// Whether the device can render R8G8B8A8_UNORM into a LINEAR image and has memory that
    /// is device-local and host-visible at once.
    pub fn supported(gpu: &Gpu) -> bool {
        // SAFETY: queries on a live physical device.
        let (format, memory) = unsafe {
            (
                gpu.instance
                    .raw
                    .get_physical_device_format_properties(gpu.physical, ColorFormat::Unorm8.vk()),
                gpu.instance
                    .raw
                    .get_physical_device_memory_properties(gpu.physical),
            )
        };
        let unified = vk::MemoryPropertyFlags::DEVICE_LOCAL
            | vk::MemoryPropertyFlags::HOST_VISIBLE
            | vk::MemoryPropertyFlags::HOST_COHERENT;
        format
            .linear_tiling_features
            .contains(vk::FormatFeatureFlags::COLOR_ATTACHMENT)
            && memory.memory_types[..memory.memory_type_count as usize]
                .iter()
                .any(|t| t.property_flags.contains(unified))
    }

    pub fn new(gpu: &Arc<Gpu>, width: u32, height: u32) -> Result<HostReadTarget, VkError> {
        let max = gpu.info.limits.max_image_dimension2_d;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(VkError::ImageSize { width, height, max });
        }
        let extent = vk::Extent2D { width, height };
        let format = ColorFormat::Unorm8.vk();
        let color = Image::new_host_linear(
            gpu,
            "colour target (host-read)",
            extent,
            format,
            vk::ImageUsageFlags::COLOR_ATTACHMENT,
        )?;
        let layout = color.subresource_layout();
        if color.mapped().is_none()
            || layout.row_pitch < width as u64 * 4
            || (layout.offset + layout.row_pitch * (height as u64 - 1) + width as u64 * 4)
                > color.mapped().map_or(0, |m| m.len() as u64)
        {
            return Err(VkError::Internal(
                "the host-read colour image is not mapped as expected".to_string(),
            ));
        }
        let depth = Image::new(
            gpu,
            "depth target",
            extent,
            gpu.info.depth_format,
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
            vk::ImageAspectFlags::DEPTH,
        )?;
        let render_pass = RenderPass::new(gpu, format, gpu.info.depth_format, ColorUse::HostRead)?;
        let framebuffer = Framebuffer::new(gpu, &render_pass, &[color.view, depth.view], extent)?;
        Ok(HostReadTarget {
            framebuffer,
            render_pass,
            color,
            depth,
            extent,
            layout,
        })
    }

    /// Row `y` of the last frame (RGBA8, row 0 at the top). Call only after the frame's
    /// fence has been waited on.
    pub fn row(&self, y: u32) -> &[u8] {
        let memory = self.color.mapped().expect("checked in new");
        let start = (self.layout.offset + self.layout.row_pitch * y as u64) as usize;
        &memory[start..start + self.extent.width as usize * 4]
    }
}
