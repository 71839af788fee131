//! Buffers and images with their memory (gpu-allocator picks the memory type for any layout:
//! lavapipe's single type that is everything, or a discrete GPU's separate device-local and
//! host-visible heaps). Each value shares its handle and allocation with the command buffers that
//! use it (module `in_use`); the last of them to go frees both.

use std::ptr::NonNull;
use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};

use super::in_use::InUse;
use super::{Gpu, VkError};

/// A buffer with its memory, mapped where the memory is host-visible.
pub struct Buffer {
    memory: Arc<BufferMemory>,
    size: vk::DeviceSize,
    /// Its debug name, for messages.
    name: String,
    /// Where the host sees the memory, if it is host-visible (kept here so that `mapped_mut`
    /// needs no exclusive access to `memory`, which frames in flight share).
    mapped: Option<NonNull<u8>>,
}

// SAFETY: `mapped` points into `memory`'s allocation, which the buffer keeps alive; it is
// dereferenced only through `&self` (shared bytes) and `&mut self` (exclusive bytes), as a
// `Box<[u8]>` would be.
unsafe impl Send for Buffer {}
// SAFETY: as above.
unsafe impl Sync for Buffer {}

/// The buffer's handle and memory, shared with the command buffers that use it.
struct BufferMemory {
    raw: vk::Buffer,
    allocation: Option<Allocation>,
    gpu: Arc<Gpu>,
}

impl Buffer {
    /// Creates a buffer of `size` bytes. Refuses sizes beyond maxMemoryAllocationSize with a
    /// message that names the limit (a buffer lives in one allocation).
    pub fn new(
        gpu: &Arc<Gpu>,
        name: &str,
        size: vk::DeviceSize,
        usage: vk::BufferUsageFlags,
        location: MemoryLocation,
    ) -> Result<Buffer, VkError> {
        check_size(gpu, name, size)?;
        let info = vk::BufferCreateInfo::default()
            .size(size.max(1))
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        let device = &gpu.device;
        // SAFETY: valid create info on a live device.
        let raw = unsafe { device.create_buffer(&info, None) }
            .map_err(|r| VkError::call("vkCreateBuffer", r))?;
        let mut memory = BufferMemory {
            raw,
            allocation: None,
            gpu: gpu.clone(),
        };
        // SAFETY: raw is a live buffer.
        let requirements = unsafe { device.get_buffer_memory_requirements(raw) };
        let allocation = allocate(gpu, name, requirements, location, true)?;
        // SAFETY: the allocation satisfies the buffer's requirements and is not bound elsewhere.
        unsafe { device.bind_buffer_memory(raw, allocation.memory(), allocation.offset()) }
            .map_err(|r| VkError::call("vkBindBufferMemory", r))?;
        let mapped = allocation.mapped_ptr().map(|p| p.cast::<u8>());
        memory.allocation = Some(allocation);
        Ok(Buffer {
            memory: Arc::new(memory),
            size,
            name: name.to_string(),
            mapped,
        })
    }

    /// A host-visible buffer of `usage` holding `bytes` (at least 4 bytes long, so that the
    /// buffer of an empty mesh may still be bound).
    pub fn with_data(
        gpu: &Arc<Gpu>,
        name: &str,
        bytes: &[u8],
        usage: vk::BufferUsageFlags,
    ) -> Result<Buffer, VkError> {
        let size = bytes.len().max(4) as u64;
        let mut buffer = Buffer::new(gpu, name, size, usage, MemoryLocation::CpuToGpu)?;
        buffer.write(bytes)?;
        Ok(buffer)
    }

    pub(super) fn raw(&self) -> vk::Buffer {
        self.memory.raw
    }

    /// Keeps the buffer alive for a command buffer that uses it.
    pub(super) fn in_use(&self) -> InUse {
        self.memory.clone()
    }

    /// Its size in bytes.
    pub fn size(&self) -> vk::DeviceSize {
        self.size
    }

    /// The buffer's memory as a byte slice, where the memory is host-visible (always for
    /// CpuToGpu and GpuToCpu; on unified-memory devices for GpuOnly too). gpu-allocator only
    /// maps HOST_COHERENT memory for those locations, so no flush or invalidate is needed.
    pub fn mapped(&self) -> Option<&[u8]> {
        // SAFETY: `mapped` maps the allocation's first `size` bytes (gpu-allocator maps whole
        // blocks persistently), alive as long as `memory`; no `&mut` to them exists while
        // `self` is borrowed.
        self.mapped
            .map(|p| unsafe { std::slice::from_raw_parts(p.as_ptr(), self.size as usize) })
    }

    /// As `mapped`, to write. Writes race with any submitted frame still reading the buffer:
    /// write only what no frame in flight uses (the frame ring writes a slot's uniform copy
    /// after its fence).
    pub fn mapped_mut(&mut self) -> Option<&mut [u8]> {
        // SAFETY: as `mapped`; `&mut self` makes this the only slice of them.
        self.mapped
            .map(|p| unsafe { std::slice::from_raw_parts_mut(p.as_ptr(), self.size as usize) })
    }

    /// Writes `bytes` at the buffer's start, as `mapped_mut` (host-visible memory only).
    pub fn write(&mut self, bytes: &[u8]) -> Result<(), VkError> {
        let name = self.name.clone();
        match self.mapped_mut() {
            Some(m) if bytes.len() <= m.len() => {
                m[..bytes.len()].copy_from_slice(bytes);
                Ok(())
            }
            Some(m) => Err(VkError::Internal(format!(
                "{name}: {} bytes do not fit its {}",
                bytes.len(),
                m.len()
            ))),
            None => Err(VkError::Internal(format!("{name} is not host-visible"))),
        }
    }
}

impl Drop for BufferMemory {
    fn drop(&mut self) {
        // SAFETY: the last owner or command buffer is done with the buffer (module
        // `in_use`).
        unsafe { self.gpu.device.destroy_buffer(self.raw, None) };
        if let Some(a) = self.allocation.take() {
            let _ = self.gpu.allocator().free(a);
        }
    }
}

/// A 2D, single-mip image with one view.
pub struct Image {
    memory: Arc<ImageMemory>,
    extent: vk::Extent2D,
}

/// The image's handles and memory, shared with the command buffers and framebuffers that use
/// it.
struct ImageMemory {
    raw: vk::Image,
    view: vk::ImageView,
    allocation: Option<Allocation>,
    gpu: Arc<Gpu>,
}

impl Image {
    /// An image of `samples` samples per pixel (above one, a multisampled attachment) with one
    /// view, of DEPTH where `usage` makes it a depth attachment and else of COLOR: OPTIMAL and
    /// device-local, or with `host_read`, LINEAR in host-visible memory, which the host may
    /// read (in layout GENERAL) through `mapped` and `subresource_layout`.
    pub fn new(
        gpu: &Arc<Gpu>,
        name: &str,
        extent: vk::Extent2D,
        format: vk::Format,
        usage: vk::ImageUsageFlags,
        samples: vk::SampleCountFlags,
        host_read: bool,
    ) -> Result<Image, VkError> {
        let (tiling, location) = if host_read {
            (vk::ImageTiling::LINEAR, MemoryLocation::GpuToCpu)
        } else {
            (vk::ImageTiling::OPTIMAL, MemoryLocation::GpuOnly)
        };
        let aspect = if usage.contains(vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT) {
            vk::ImageAspectFlags::DEPTH
        } else {
            vk::ImageAspectFlags::COLOR
        };
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(format)
            .extent(extent.into())
            .mip_levels(1)
            .array_layers(1)
            .samples(samples)
            .tiling(tiling)
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        let device = &gpu.device;
        // SAFETY: valid create info on a live device.
        let raw = unsafe { device.create_image(&info, None) }
            .map_err(|r| VkError::call("vkCreateImage", r))?;
        let mut image = ImageMemory {
            raw,
            view: vk::ImageView::null(),
            allocation: None,
            gpu: gpu.clone(),
        };
        // SAFETY: raw is a live image.
        let requirements = unsafe { device.get_image_memory_requirements(raw) };
        check_size(gpu, name, requirements.size)?;
        let allocation = allocate(gpu, name, requirements, location, host_read)?;
        // SAFETY: the allocation satisfies the image's requirements.
        unsafe { device.bind_image_memory(raw, allocation.memory(), allocation.offset()) }
            .map_err(|r| VkError::call("vkBindImageMemory", r))?;
        image.allocation = Some(allocation);
        // SAFETY: the image is live and bound to memory.
        image.view = unsafe { image_view(gpu, raw, format, aspect) }?;
        Ok(Image {
            memory: Arc::new(image),
            extent,
        })
    }

    pub(super) fn raw(&self) -> vk::Image {
        self.memory.raw
    }

    pub(super) fn view(&self) -> vk::ImageView {
        self.memory.view
    }

    /// Keeps the image alive for a command buffer or framebuffer that uses it.
    pub(super) fn in_use(&self) -> InUse {
        self.memory.clone()
    }

    /// Its size in pixels.
    pub fn extent(&self) -> vk::Extent2D {
        self.extent
    }

    /// The memory of a host-visible image (None otherwise), from its start.
    pub fn mapped(&self) -> Option<&[u8]> {
        self.memory.allocation.as_ref()?.mapped_slice()
    }

    /// Where the colour texels of a LINEAR image lie in its memory.
    pub fn subresource_layout(&self) -> vk::SubresourceLayout {
        let sub = vk::ImageSubresource::default().aspect_mask(vk::ImageAspectFlags::COLOR);
        // SAFETY: a query on a live image.
        unsafe {
            self.memory
                .gpu
                .device
                .get_image_subresource_layout(self.memory.raw, sub)
        }
    }
}

impl Drop for ImageMemory {
    fn drop(&mut self) {
        // SAFETY: the last owner, framebuffer or command buffer is done with the image
        // (module `in_use`); the view goes first (null where its creation failed, which
        // vkDestroyImageView accepts).
        unsafe {
            self.gpu.device.destroy_image_view(self.view, None);
            self.gpu.device.destroy_image(self.raw, None);
        }
        if let Some(a) = self.allocation.take() {
            let _ = self.gpu.allocator().free(a);
        }
    }
}

/// The one colour layer of a single-mip image, as copies name it.
pub(super) const COLOR_LAYERS: vk::ImageSubresourceLayers = vk::ImageSubresourceLayers {
    aspect_mask: vk::ImageAspectFlags::COLOR,
    mip_level: 0,
    base_array_layer: 0,
    layer_count: 1,
};

/// A layout transition of the whole of `image` (its `aspect`), with the accesses it orders.
pub(super) fn image_barrier(
    image: vk::Image,
    aspect: vk::ImageAspectFlags,
    (from, to): (vk::ImageLayout, vk::ImageLayout),
    src: vk::AccessFlags,
    dst: vk::AccessFlags,
) -> vk::ImageMemoryBarrier<'static> {
    vk::ImageMemoryBarrier::default()
        .src_access_mask(src)
        .dst_access_mask(dst)
        .old_layout(from)
        .new_layout(to)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .image(image)
        .subresource_range(subresource_range(aspect))
}

fn subresource_range(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange::default()
        .aspect_mask(aspect)
        .level_count(1)
        .layer_count(1)
}

/// A 2D view of the whole of `image` (its `aspect`) in `format`.
///
/// # Safety
///
/// `image` is a live image of `gpu`'s device, bound to memory (or a swapchain's).
pub(super) unsafe fn image_view(
    gpu: &Gpu,
    image: vk::Image,
    format: vk::Format,
    aspect: vk::ImageAspectFlags,
) -> Result<vk::ImageView, VkError> {
    let info = vk::ImageViewCreateInfo::default()
        .image(image)
        .view_type(vk::ImageViewType::TYPE_2D)
        .format(format)
        .subresource_range(subresource_range(aspect));
    // SAFETY: the caller's contract.
    unsafe { gpu.device.create_image_view(&info, None) }
        .map_err(|r| VkError::call("vkCreateImageView", r))
}

impl Gpu {
    /// The distance between the regions of a dynamic uniform buffer for blocks of `size`
    /// bytes: `size` rounded up to minUniformBufferOffsetAlignment (at least std140's 16).
    pub fn uniform_stride(&self, size: usize) -> usize {
        let align = self
            .info()
            .limits
            .min_uniform_buffer_offset_alignment
            .max(16) as usize;
        size.div_ceil(align) * align
    }

    /// The largest single allocation (maxMemoryAllocationSize, never more than the largest
    /// heap).
    pub fn max_allocation_size(&self) -> vk::DeviceSize {
        self.info().max_allocation_size
    }
}

/// Refuses `bytes` for `name` beyond the device's largest single allocation.
fn check_size(gpu: &Gpu, name: &str, bytes: vk::DeviceSize) -> Result<(), VkError> {
    let limit = gpu.max_allocation_size();
    if bytes > limit {
        return Err(VkError::TooLarge {
            what: name.to_string(),
            bytes,
            limit,
        });
    }
    Ok(())
}

/// Memory for a buffer or image from the allocator, which picks the memory type.
fn allocate(
    gpu: &Gpu,
    name: &str,
    requirements: vk::MemoryRequirements,
    location: MemoryLocation,
    linear: bool,
) -> Result<Allocation, VkError> {
    gpu.allocator()
        .allocate(&AllocationCreateDesc {
            name,
            requirements,
            location,
            linear,
            allocation_scheme: AllocationScheme::GpuAllocatorManaged,
        })
        .map_err(|source| VkError::Allocation {
            what: name.to_string(),
            bytes: requirements.size,
            source,
        })
}
