//! Offscreen targets: a colour and a depth attachment with their framebuffer, and the way the
//! host reads the colour back: a copy into a host-visible buffer, or, where memory is unified
//! (lavapipe, integrated GPUs), straight from a host-visible LINEAR colour image.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::commands::Recorder;
use super::memory::{Buffer, COLOR_LAYERS, Image};
use super::render_pass::{ColorUse, Framebuffer, RenderPass};
use super::{Gpu, VkError};

/// The colour formats an offscreen target can have.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColorFormat {
    /// R8G8B8A8_UNORM: clamps like OpenGL's default framebuffer. What PNGs are made from.
    Unorm8,
    /// R32G32B32A32_SFLOAT: the unclamped colours, to check that no NaN or Inf is produced.
    Float32,
    /// B8G8R8A8_UNORM: the byte order of most window surfaces (a split view's panes, drawn
    /// offscreen and copied into the swapchain image).
    Bgra8,
}

impl ColorFormat {
    /// The Vulkan format.
    pub fn vk(self) -> vk::Format {
        match self {
            ColorFormat::Unorm8 => vk::Format::R8G8B8A8_UNORM,
            ColorFormat::Float32 => vk::Format::R32G32B32A32_SFLOAT,
            ColorFormat::Bgra8 => vk::Format::B8G8R8A8_UNORM,
        }
    }

    /// The 8-bit format of `format` (a swapchain's), if it is one of these.
    pub fn of_8bit(format: vk::Format) -> Option<ColorFormat> {
        [ColorFormat::Unorm8, ColorFormat::Bgra8]
            .into_iter()
            .find(|f| f.vk() == format)
    }
    /// Bytes per texel.
    pub fn bytes_per_pixel(self) -> u64 {
        match self {
            ColorFormat::Unorm8 | ColorFormat::Bgra8 => 4,
            ColorFormat::Float32 => 16,
        }
    }
}

/// How the host gets a target's colour.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ReadPath {
    /// The colour image (optimal tiling, device-local) is copied into a host-visible buffer
    /// after the render pass: any device.
    Copy,
    /// The colour image is LINEAR in host-visible memory and read in place (layout GENERAL):
    /// no copy, where `OffscreenTarget::host_read_supported`.
    HostRead,
    /// The colour is copied on the device (into a swapchain image: a split view's pane);
    /// the host reads nothing, so there is no readback buffer.
    Transfer,
}

impl ReadPath {
    /// How the colour attachment leaves the frame's last render pass.
    pub fn color_use(self) -> ColorUse {
        match self {
            ReadPath::Copy | ReadPath::Transfer => ColorUse::Readback,
            ReadPath::HostRead => ColorUse::HostRead,
        }
    }
}

/// The rows of a frame's colour, as the host sees them after the frame's fence: `height`
/// rows of `row_bytes` bytes (tightly packed texels), `row_pitch` bytes apart, row 0 at the
/// top.
pub struct Texels<'a> {
    data: &'a [u8],
    row_pitch: usize,
    row_bytes: usize,
    height: usize,
}

impl<'a> Texels<'a> {
    /// Row `y` (0 at the top), tightly packed: width * bytes per texel.
    pub fn row(&self, y: usize) -> &'a [u8] {
        &self.data[y * self.row_pitch..y * self.row_pitch + self.row_bytes]
    }

    /// Rows in the image.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Every texel, tightly packed, where the rows are (the copy path); None otherwise.
    pub fn packed(&self) -> Option<&'a [u8]> {
        (self.row_pitch == self.row_bytes).then(|| &self.data[..self.row_bytes * self.height])
    }
}

enum Reader {
    /// Nothing for the host (`ReadPath::Transfer`).
    None,
    Buffer(Buffer),
    /// Where the texels of the LINEAR colour image lie in its memory.
    Linear(vk::SubresourceLayout),
}

/// The framebuffer keeps its images (the depth and, with multisampling, the samples the
/// colour is resolved from) as long as it or a frame drawing into it lives.
pub struct OffscreenTarget {
    framebuffer: Framebuffer,
    /// The frame's colour, single-sampled: what is read (with multisampling, the resolve) or
    /// copied on the device.
    pub(super) color: Image,
    reader: Reader,
    format: ColorFormat,
}

impl Reader {
    /// How a target whose colour image is `color` is read back through `read`: a buffer to
    /// copy into, or the image's own mapped memory (checked to hold every row).
    fn new(
        gpu: &Arc<Gpu>,
        read: ReadPath,
        color: &Image,
        format: ColorFormat,
    ) -> Result<Reader, VkError> {
        let vk::Extent2D { width, height } = color.extent();
        Ok(match read {
            ReadPath::Transfer => Reader::None,
            ReadPath::Copy => Reader::Buffer(Buffer::new(
                gpu,
                "readback",
                width as u64 * height as u64 * format.bytes_per_pixel(),
                vk::BufferUsageFlags::TRANSFER_DST,
                MemoryLocation::GpuToCpu,
            )?),
            ReadPath::HostRead => {
                let layout = color.subresource_layout();
                let row = width as u64 * format.bytes_per_pixel();
                // Unmapped, it holds no byte.
                let mapped = color.mapped().map_or(0, |m| m.len() as u64);
                if layout.row_pitch < row
                    || layout.offset + layout.row_pitch * (height as u64 - 1) + row > mapped
                {
                    return Err(VkError::internal(
                        "the host-read colour image is not mapped as expected",
                    ));
                }
                Reader::Linear(layout)
            }
        })
    }
}

impl OffscreenTarget {
    /// Whether the device can render R8G8B8A8_UNORM into a LINEAR image and has memory that
    /// is device-local and host-visible at once (so rendering into it is no slower than into
    /// an optimal image).
    pub fn host_read_supported(gpu: &Gpu) -> bool {
        let (raw, physical) = (&gpu.instance.raw, gpu.physical);
        // SAFETY: queries on a live physical device.
        let (format, memory) = unsafe {
            (
                raw.get_physical_device_format_properties(physical, ColorFormat::Unorm8.vk()),
                raw.get_physical_device_memory_properties(physical),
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

    /// The sample counts a target can have on this device: those both its colour and its
    /// depth attachments support (`framebufferColorSampleCounts` and
    /// `framebufferDepthSampleCounts`).
    pub fn sample_counts(gpu: &Gpu) -> vk::SampleCountFlags {
        let limits = &gpu.info().limits;
        limits.framebuffer_color_sample_counts & limits.framebuffer_depth_sample_counts
    }

    /// The sample counts of `sample_counts` as numbers, ascending (1, 2, 4, ...).
    pub fn sample_count_list(gpu: &Gpu) -> Vec<u32> {
        sample_count_list(&gpu.info().limits)
    }

    /// A target of `width` x `height` in `format` for frames of `render_pass` (whose colour
    /// use must be `read.color_use()`), read back through `read` (`HostRead` only for
    /// `Unorm8` and where supported). With a multisampled render pass, the colour and depth
    /// are multisampled and the colour read is their resolve.
    pub fn new(
        gpu: &Arc<Gpu>,
        render_pass: &RenderPass,
        width: u32,
        height: u32,
        format: ColorFormat,
        read: ReadPath,
    ) -> Result<OffscreenTarget, VkError> {
        let max = gpu.info().limits.max_image_dimension2_d;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(VkError::ImageSize { width, height, max });
        }
        let extent = vk::Extent2D { width, height };
        let host_read = read == ReadPath::HostRead;
        if host_read && (format != ColorFormat::Unorm8 || !Self::host_read_supported(gpu)) {
            return Err(VkError::internal(
                "a host-read target on a device or format without it",
            ));
        }
        let (name, copied) = if host_read {
            ("colour target (host-read)", vk::ImageUsageFlags::empty())
        } else {
            ("colour target", vk::ImageUsageFlags::TRANSFER_SRC)
        };
        let attachment = vk::ImageUsageFlags::COLOR_ATTACHMENT;
        let one = vk::SampleCountFlags::TYPE_1;
        let color = Image::new(
            gpu,
            name,
            extent,
            format.vk(),
            attachment | copied,
            one,
            host_read,
        )?;
        let samples = render_pass.samples();
        let depth = Image::new(
            gpu,
            "depth target",
            extent,
            gpu.info().depth_format,
            vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
            samples,
            false,
        )?;
        let multisampled = (samples != one)
            .then(|| {
                Image::new(
                    gpu,
                    "colour samples",
                    extent,
                    format.vk(),
                    attachment,
                    samples,
                    false,
                )
            })
            .transpose()?;
        let reader = Reader::new(gpu, read, &color, format)?;
        let images = match &multisampled {
            None => vec![&color, &depth],
            Some(samples) => vec![samples, &depth, &color],
        };
        let views: Vec<vk::ImageView> = images.iter().map(|i| i.view()).collect();
        let attachments = images.iter().map(|i| i.in_use()).collect();
        let framebuffer = Framebuffer::new(gpu, render_pass, &views, attachments, extent)?;
        Ok(OffscreenTarget {
            framebuffer,
            color,
            reader,
            format,
        })
    }

    /// What the frame draws into (colour, depth and any resolve).
    pub fn framebuffer(&self) -> &Framebuffer {
        &self.framebuffer
    }

    /// The colour format.
    pub fn format(&self) -> ColorFormat {
        self.format
    }

    /// Its size in pixels.
    pub fn extent(&self) -> vk::Extent2D {
        self.color.extent()
    }

    /// Records, after the frame's last render pass: on the copy path, copy the colour image
    /// (already in TRANSFER_SRC_OPTIMAL, made visible to transfers by the pass's outgoing
    /// dependency) into the readback buffer and make the copy visible to the host; on the
    /// host-read path nothing (the pass's outgoing dependency made the writes visible to host
    /// reads).
    pub fn record_readback(&self, rec: &mut Recorder) {
        if let Reader::Buffer(buffer) = &self.reader {
            rec.uses(self.color.in_use());
            record_copy_to_host(rec, self.color.raw(), self.color.extent(), buffer);
        }
    }

    /// The last frame's texels. Call only after the frame's fence has been waited on.
    pub fn texels(&self) -> Result<Texels<'_>, VkError> {
        let extent = self.color.extent();
        let row_bytes = extent.width as usize * self.format.bytes_per_pixel() as usize;
        let height = extent.height as usize;
        match &self.reader {
            Reader::None => Err(VkError::internal(
                "a target copied on the device has nothing for the host",
            )),
            Reader::Buffer(buffer) => Ok(Texels {
                data: buffer
                    .mapped()
                    .ok_or_else(|| VkError::internal("readback buffer is not host-visible"))?,
                row_pitch: row_bytes,
                row_bytes,
                height,
            }),
            Reader::Linear(layout) => {
                let memory = self
                    .color
                    .mapped()
                    .ok_or_else(|| VkError::internal("host-read image is not mapped"))?;
                Ok(Texels {
                    data: &memory[layout.offset as usize..],
                    row_pitch: layout.row_pitch as usize,
                    row_bytes,
                    height,
                })
            }
        }
    }
}

/// The sample counts an offscreen target can have on a device of `limits` (its colour and
/// depth attachments both), as numbers, ascending (1, 2, 4, ...).
pub fn sample_count_list(limits: &vk::PhysicalDeviceLimits) -> Vec<u32> {
    let flags =
        (limits.framebuffer_color_sample_counts & limits.framebuffer_depth_sample_counts).as_raw();
    (0..7)
        .map(|i| 1u32 << i)
        .filter(|n| flags & n != 0)
        .collect()
}

/// Records: copy the whole of `image` (one colour layer of `extent`, in TRANSFER_SRC_OPTIMAL
/// and made visible to transfers by the caller) into `buffer`, tightly packed, row 0 at the
/// top; then make the copy's writes visible to host reads after the submission's fence.
pub(super) fn record_copy_to_host(
    rec: &mut Recorder,
    image: vk::Image,
    extent: vk::Extent2D,
    buffer: &Buffer,
) {
    let region = vk::BufferImageCopy::default()
        .image_subresource(COLOR_LAYERS)
        .image_extent(extent.into());
    let to_host = vk::BufferMemoryBarrier::default()
        .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
        .dst_access_mask(vk::AccessFlags::HOST_READ)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .buffer(buffer.raw())
        .offset(0)
        .size(vk::WHOLE_SIZE);
    rec.uses(buffer.in_use());
    // SAFETY: recording outside a render pass; the caller guarantees the image's layout and
    // that the buffer holds the whole image, and keeps the image (`Recorder::uses`).
    unsafe {
        let device = rec.device;
        device.cmd_copy_image_to_buffer(
            rec.cmd,
            image,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            buffer.raw(),
            &[region],
        );
        device.cmd_pipeline_barrier(
            rec.cmd,
            vk::PipelineStageFlags::TRANSFER,
            vk::PipelineStageFlags::HOST,
            vk::DependencyFlags::empty(),
            &[],
            &[to_host],
            &[],
        );
    }
}
