//! The Vulkan backend, written directly on ash. Every handle is owned by one Rust value whose
//! Drop destroys it, and no handle leaves this module: the render layer records commands
//! through `Recorder`, whose methods take the owners of what they use. Every owner holds an
//! `Arc<Gpu>`, so the device and instance go last.

mod commands;
mod device;
mod error;
mod in_use;
mod instance;
mod memory;
mod pipeline;
pub(crate) mod portability;
mod render_pass;
mod swapchain;
mod target;
mod timestamps;
mod ui;

pub use commands::{CommandContext, Recorder};
pub use device::{DeviceInfo, Gpu, GpuOptions, enumerate_devices};
pub use error::VkError;
pub use instance::{Instance, ValidationListener, ValidationLog};
pub use memory::{Buffer, Image};
pub use pipeline::{
    DepthMode, DescriptorSet, Pipeline, PipelineDesc, PipelineLayout, PushConstants,
    UniformBinding, VERTEX_AND_FRAGMENT, VertexAttribute, VertexBufferLayout,
};
pub use render_pass::{ColorUse, DEPTH_CLEAR, DEPTH_COMPARE, Framebuffer, PassPart, RenderPass};
pub use swapchain::{Acquired, Semaphore, Surface, Swapchain};
pub use target::{ColorFormat, OffscreenTarget, ReadPath, Texels, sample_count_list};
pub use timestamps::TimestampQueries;
pub use ui::{UiRenderer, exact_image_mesh};

/// The plain Vulkan types (formats, flags, stages, extents) the backend's API speaks in.
/// Handles are never among them.
pub use ash::vk as types;
