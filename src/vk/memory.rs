//! Buffers and images with their memory (gpu-allocator picks the memory type for any layout:
//! lavapipe's single type that is everything, or a discrete GPU's separate device-local and
//! host-visible heaps). Each value owns its handle and allocation and frees both on Drop.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};

use super::{Gpu, VkError};

pub struct Buffer {
    raw: vk::Buffer,
    size: vk::DeviceSize,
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
        let limit = gpu.max_allocation_size();
        if size > limit {
            return Err(VkError::TooLarge {
                what: name.to_string(),
                bytes: size,
                limit,
            });
        }
        let info = vk::BufferCreateInfo::default()
            .size(size.max(1))
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: valid create info on a live device.
        let raw = unsafe { gpu.device.create_buffer(&info, None) }
            .map_err(|r| VkError::call("vkCreateBuffer", r))?;
        let mut buffer = Buffer {
            raw,
            size,
            allocation: None,
            gpu: gpu.clone(),
        };
        // SAFETY: raw is a live buffer.
        let requirements = unsafe { gpu.device.get_buffer_memory_requirements(raw) };
        let allocation = allocate(gpu, name, requirements, location, true)?;
        // SAFETY: the allocation satisfies the buffer's requirements and is not bound elsewhere.
        unsafe {
            gpu.device
                .bind_buffer_memory(raw, allocation.memory(), allocation.offset())
        }
        .map_err(|r| VkError::call("vkBindBufferMemory", r))?;
        buffer.allocation = Some(allocation);
        Ok(buffer)
    }

    pub(super) fn raw(&self) -> vk::Buffer {
        self.raw
    }

    /// Its size in bytes.
    pub fn size(&self) -> vk::DeviceSize {
        self.size
    }

    /// The buffer's memory as a byte slice, where the memory is host-visible (always for
    /// CpuToGpu and GpuToCpu; on unified-memory devices for GpuOnly too). gpu-allocator only
    /// maps HOST_COHERENT memory for those locations, so no flush or invalidate is needed.
    pub fn mapped(&self) -> Option<&[u8]> {
        let a = self.allocation.as_ref()?;
        a.mapped_slice().map(|s| &s[..self.size as usize])
    }

    pub fn mapped_mut(&mut self) -> Option<&mut [u8]> {
        let size = self.size as usize;
        let a = self.allocation.as_mut()?;
        a.mapped_slice_mut().map(|s| &mut s[..size])
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        // SAFETY: the owner guarantees the GPU no longer uses the buffer (frames are waited
        // on before their resources go).
        unsafe { self.gpu.device.destroy_buffer(self.raw, None) };
        if let Some(a) = self.allocation.take() {
            let _ = self.gpu.allocator().free(a);
        }
    }
}

/// A 2D, single-mip image with one view.
pub struct Image {
    raw: vk::Image,
    view: vk::ImageView,
    format: vk::Format,
    extent: vk::Extent2D,
    allocation: Option<Allocation>,
    gpu: Arc<Gpu>,
}

impl Image {
    pub fn new(
        gpu: &Arc<Gpu>,
        name: &str,
        extent: vk::Extent2D,
        format: vk::Format,
        usage: vk::ImageUsageFlags,
        aspect: vk::ImageAspectFlags,
    ) -> Result<Image, VkError> {
        Image::new_multisampled(
            gpu,
            name,
            extent,
            format,
            usage,
            aspect,
            vk::SampleCountFlags::TYPE_1,
        )
    }

    /// A device-local image of `samples` samples per pixel (a multisampled attachment).
    pub fn new_multisampled(
        gpu: &Arc<Gpu>,
        name: &str,
        extent: vk::Extent2D,
        format: vk::Format,
        usage: vk::ImageUsageFlags,
        aspect: vk::ImageAspectFlags,
        samples: vk::SampleCountFlags,
    ) -> Result<Image, VkError> {
        Image::with_tiling(
            gpu,
            name,
            extent,
            format,
            usage,
            aspect,
            vk::ImageTiling::OPTIMAL,
            MemoryLocation::GpuOnly,
            samples,
        )
    }

    /// A LINEAR image in host-visible memory, which the host may read (in layout GENERAL)
    /// through `mapped` and `subresource_layout`.
    pub fn new_host_linear(
        gpu: &Arc<Gpu>,
        name: &str,
        extent: vk::Extent2D,
        format: vk::Format,
        usage: vk::ImageUsageFlags,
    ) -> Result<Image, VkError> {
        Image::with_tiling(
            gpu,
            name,
            extent,
            format,
            usage,
            vk::ImageAspectFlags::COLOR,
            vk::ImageTiling::LINEAR,
            MemoryLocation::GpuToCpu,
            vk::SampleCountFlags::TYPE_1,
        )
    }

    pub(super) fn raw(&self) -> vk::Image {
        self.raw
    }

    pub(super) fn view(&self) -> vk::ImageView {
        self.view
    }

    pub fn format(&self) -> vk::Format {
        self.format
    }

    pub fn extent(&self) -> vk::Extent2D {
        self.extent
    }

    /// The memory of a host-visible image (None otherwise), from its start.
    pub fn mapped(&self) -> Option<&[u8]> {
        self.allocation.as_ref()?.mapped_slice()
    }

    /// Where the colour texels of a LINEAR image lie in its memory.
    pub fn subresource_layout(&self) -> vk::SubresourceLayout {
        let sub = vk::ImageSubresource {
            aspect_mask: vk::ImageAspectFlags::COLOR,
            mip_level: 0,
            array_layer: 0,
        };
        // SAFETY: a query on a live image.
        unsafe { self.gpu.device.get_image_subresource_layout(self.raw, sub) }
    }

    #[allow(clippy::too_many_arguments)]
    fn with_tiling(
        gpu: &Arc<Gpu>,
        name: &str,
        extent: vk::Extent2D,
        format: vk::Format,
        usage: vk::ImageUsageFlags,
        aspect: vk::ImageAspectFlags,
        tiling: vk::ImageTiling,
        location: MemoryLocation,
        samples: vk::SampleCountFlags,
    ) -> Result<Image, VkError> {
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(format)
            .extent(vk::Extent3D {
                width: extent.width,
                height: extent.height,
                depth: 1,
            })
            .mip_levels(1)
            .array_layers(1)
            .samples(samples)
            .tiling(tiling)
            .usage(usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: valid create info on a live device.
        let raw = unsafe { gpu.device.create_image(&info, None) }
            .map_err(|r| VkError::call("vkCreateImage", r))?;
        let mut image = Image {
            raw,
            view: vk::ImageView::null(),
            format,
            extent,
            allocation: None,
            gpu: gpu.clone(),
        };
        // SAFETY: raw is a live image.
        let requirements = unsafe { gpu.device.get_image_memory_requirements(raw) };
        if requirements.size > gpu.max_allocation_size() {
            return Err(VkError::TooLarge {
                what: name.to_string(),
                bytes: requirements.size,
                limit: gpu.max_allocation_size(),
            });
        }
        let linear = tiling == vk::ImageTiling::LINEAR;
        let allocation = allocate(gpu, name, requirements, location, linear)?;
        // SAFETY: the allocation satisfies the image's requirements.
        unsafe {
            gpu.device
                .bind_image_memory(raw, allocation.memory(), allocation.offset())
        }
        .map_err(|r| VkError::call("vkBindImageMemory", r))?;
        image.allocation = Some(allocation);
        let view_info = vk::ImageViewCreateInfo::default()
            .image(raw)
            .view_type(vk::ImageViewType::TYPE_2D)
            .format(format)
            .subresource_range(subresource_range(aspect));
        // SAFETY: the image is live and bound to memory.
        image.view = unsafe { gpu.device.create_image_view(&view_info, None) }
            .map_err(|r| VkError::call("vkCreateImageView", r))?;
        Ok(image)
    }
}

impl Drop for Image {
    fn drop(&mut self) {
        // SAFETY: the owner guarantees the GPU is done with the image; the view goes first.
        unsafe {
            if self.view != vk::ImageView::null() {
                self.gpu.device.destroy_image_view(self.view, None);
            }
            self.gpu.device.destroy_image(self.raw, None);
        }
        if let Some(a) = self.allocation.take() {
            let _ = self.gpu.allocator().free(a);
        }
    }
}

pub(super) fn subresource_range(aspect: vk::ImageAspectFlags) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange {
        aspect_mask: aspect,
        base_mip_level: 0,
        level_count: 1,
        base_array_layer: 0,
        layer_count: 1,
    }
}

impl Gpu {
    /// The largest single allocation (maxMemoryAllocationSize, never more than the largest
    /// heap).
    pub fn max_allocation_size(&self) -> vk::DeviceSize {
        self.info().max_allocation_size
    }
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
