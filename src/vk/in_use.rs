//! Shared ownership of Vulkan objects between their owner and the command buffers that use
//! them. Each object's handles live in an `Arc`; the `Recorder` takes a clone of it for every
//! command that names the object and its `CommandContext` holds the clones until the
//! submission's fence has signalled. So an owner may drop an object at any time, even right
//! after a frame that uses it was submitted: the handle is destroyed when the last frame that
//! uses it has finished (and the memory freed then), never earlier.
//!
//! Why reference counts rather than `unsafe fn` recording methods with a written contract (as
//! wgpu-hal has): wgpu-hal sits under a tracker (wgpu-core) that keeps every resource alive per
//! submission, and here nothing does. The renderers, the upload path, the student renderer, the
//! viewer's UI and embedding programs all record through `Recorder`, so a contract would be
//! spread over every one of them; one atomic increment per object per command (a few hundred a
//! frame) costs nothing next to the commands themselves.

use std::any::Any;
use std::sync::Arc;

use ash::vk;

use super::Gpu;

/// A clone that keeps an object (and what it names) alive while a command buffer uses it.
pub(super) type InUse = Arc<dyn Any + Send + Sync>;

/// A Vulkan handle the device destroys.
pub(super) trait Destroy: Copy + Send + Sync + 'static {
    /// # Safety
    /// No submitted command that uses the handle is still executing; the handle was made by
    /// `device` (or is null, which every vkDestroy* accepts).
    unsafe fn destroy(self, device: &ash::Device);
}

/// One handle and the device that destroys it when this value goes.
pub(super) struct Handle<T: Destroy> {
    pub(super) raw: T,
    gpu: Arc<Gpu>,
}

impl<T: Destroy> Handle<T> {
    pub(super) fn new(gpu: &Arc<Gpu>, raw: T) -> Handle<T> {
        Handle {
            raw,
            gpu: gpu.clone(),
        }
    }
}

impl<T: Destroy> Drop for Handle<T> {
    fn drop(&mut self) {
        // SAFETY: a command buffer that uses the object holds the `Arc` around this value
        // until its fence has signalled, so this runs only after every such submission.
        unsafe { self.raw.destroy(&self.gpu.device) }
    }
}

macro_rules! destroy_with {
    ($($handle:ty => $destroy:ident),* $(,)?) => {$(
        impl Destroy for $handle {
            unsafe fn destroy(self, device: &ash::Device) {
                // SAFETY: as the trait requires of the caller.
                unsafe { device.$destroy(self, None) }
            }
        }
    )*};
}

destroy_with!(
    vk::Pipeline => destroy_pipeline,
    vk::PipelineLayout => destroy_pipeline_layout,
    vk::DescriptorSetLayout => destroy_descriptor_set_layout,
    vk::DescriptorPool => destroy_descriptor_pool,
    vk::RenderPass => destroy_render_pass,
    vk::Framebuffer => destroy_framebuffer,
    vk::QueryPool => destroy_query_pool,
    vk::Semaphore => destroy_semaphore,
);
