//! The Vulkan backend, written directly on ash. Every handle is owned by one Rust value whose
//! Drop destroys it; every owner holds an `Arc<Gpu>`, so the device and instance go last.

mod commands;
mod device;
mod instance;
mod memory;
mod pipeline;
mod swapchain;
mod target;
mod timestamps;

use ash::vk;

pub use commands::CommandContext;
pub use device::{ALLOCATION_CAP_ENV, DeviceInfo, Gpu, GpuOptions, enumerate_devices};
pub use instance::{Instance, LOADER_ENV, ValidationLog};
pub use memory::{Buffer, Image, subresource_range};
pub use pipeline::{
    ColorUse, DEPTH_CLEAR, DEPTH_COMPARE, DescriptorSet, Framebuffer, PassPart, Pipeline,
    PipelineLayout, RasterState, RenderPass,
};
pub use swapchain::{Acquired, FRAMES_IN_FLIGHT, Semaphore, Surface, Swapchain};
pub use target::{ColorFormat, HostReadTarget, OffscreenTarget};
pub use timestamps::TimestampQueries;

/// What can go wrong in the backend.
#[derive(Debug, thiserror::Error)]
pub enum VkError {
    #[error(
        "no Vulkan loader found ({0}); install one with a driver, e.g. on Debian or Ubuntu: \
         apt-get install libvulkan1 mesa-vulkan-drivers"
    )]
    NoLoader(String),
    #[error(
        "no usable Vulkan device: {0}; for a CPU renderer install mesa-vulkan-drivers (lavapipe)"
    )]
    NoDevice(String),
    #[error("no Vulkan device matches '{wanted}'; available: {available}")]
    DeviceNotFound { wanted: String, available: String },
    #[error(
        "validation requested but VK_LAYER_KHRONOS_validation is not installed; \
         apt-get install vulkan-validationlayers"
    )]
    NoValidationLayer,
    #[error("{what} failed: {result}")]
    Call {
        what: &'static str,
        result: vk::Result,
    },
    #[error("the Vulkan device was lost during {what}")]
    DeviceLost { what: &'static str },
    #[error("memory allocation failed: {0}")]
    Allocation(String),
    #[error(
        "{what} needs {bytes} bytes in one allocation, beyond the limit of {limit} bytes (the \
         device's maxMemoryAllocationSize, or GOURAUD_MAX_ALLOCATION where lower): draw fewer \
         triangles or a smaller image"
    )]
    TooLarge {
        what: String,
        bytes: u64,
        limit: u64,
    },
    #[error(
        "image size {width}x{height} is not drawable: each side must be 1..={max} \
         (the device's maxImageDimension2D)"
    )]
    ImageSize { width: u32, height: u32, max: u32 },
    /// An environment variable gouraud reads holds a value it cannot use.
    #[error("{name}={value}: {message}")]
    Environment {
        name: &'static str,
        value: String,
        message: String,
    },
    #[error("internal error: {0}")]
    Internal(String),
}

impl VkError {
    pub(crate) fn call(what: &'static str, result: vk::Result) -> VkError {
        if result == vk::Result::ERROR_DEVICE_LOST {
            VkError::DeviceLost { what }
        } else {
            VkError::Call { what, result }
        }
    }

    /// Errors caused by what the user asked for (a size, a device name), not by the machine.
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            VkError::DeviceNotFound { .. }
                | VkError::ImageSize { .. }
                | VkError::TooLarge { .. }
                | VkError::Environment { .. }
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lost_device_is_named_and_is_a_machine_failure() {
        let e = VkError::call("vkWaitForFences", vk::Result::ERROR_DEVICE_LOST);
        assert!(
            matches!(
                e,
                VkError::DeviceLost {
                    what: "vkWaitForFences"
                }
            ),
            "{e:?}"
        );
        assert_eq!(
            e.to_string(),
            "the Vulkan device was lost during vkWaitForFences"
        );
        assert!(!e.is_bad_input());
        assert!(!crate::Error::from(e).is_bad_input());
        // Other failures keep their result code.
        let e = VkError::call("vkQueueSubmit", vk::Result::ERROR_OUT_OF_DEVICE_MEMORY);
        assert!(matches!(e, VkError::Call { .. }), "{e:?}");
        assert_eq!(
            e.to_string(),
            "vkQueueSubmit failed: A device memory allocation has failed"
        );
        assert!(!e.is_bad_input());
    }
}
