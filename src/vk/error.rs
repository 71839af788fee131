//! What can go wrong in the backend, typed the way wgpu-hal maps Vulkan's results: running out
//! of host memory, out of device memory and losing the device are kept apart (a caller may
//! retry smaller after the first two, never after the third), allocator errors keep their
//! type, and what the user asked for (a size, a device name) is told apart from the machine.

use ash::vk;

/// A failure of the Vulkan backend; `is_bad_input` tells the user's part from the machine's.
#[derive(Debug, thiserror::Error)]
pub enum VkError {
    /// No loader library could be loaded; the message says how to install one on this system
    /// (`platform::vulkan`).
    #[error("no Vulkan loader found ({0}); {hint}", hint = crate::platform::vulkan::INSTALL_LOADER)]
    NoLoader(String),
    /// No device that can draw here: no driver, no device with Vulkan 1.1, a graphics queue
    /// and a depth format (the message lists the devices there are), or none that can present
    /// to the window.
    #[error("no usable Vulkan device: {0}; {hint}", hint = crate::platform::vulkan::INSTALL_DRIVER)]
    NoDevice(String),
    /// `--device` names no device.
    #[error("no Vulkan device matches '{wanted}'; available: {available}")]
    DeviceNotFound {
        /// The name or number asked for.
        wanted: String,
        /// The devices there are, as `gouraud info` lists them.
        available: String,
    },
    /// Validation was asked for and the Khronos layer is not installed.
    #[error(
        "validation requested but VK_LAYER_KHRONOS_validation is not installed; {hint}",
        hint = crate::platform::vulkan::INSTALL_VALIDATION
    )]
    NoValidationLayer,
    /// Any other failing call, with its result code.
    #[error("{what} failed: {result}")]
    Call {
        /// The Vulkan function that failed.
        what: &'static str,
        /// Its result code.
        result: vk::Result,
    },
    /// VK_ERROR_DEVICE_LOST: nothing more can be drawn with this device.
    #[error("the Vulkan device was lost during {what}")]
    DeviceLost {
        /// The call that reported it.
        what: &'static str,
    },
    /// VK_ERROR_OUT_OF_HOST_MEMORY.
    #[error("{what} ran out of host memory")]
    OutOfHostMemory {
        /// The call that reported it.
        what: &'static str,
    },
    /// VK_ERROR_OUT_OF_DEVICE_MEMORY: a smaller image or fewer triangles may fit.
    #[error("{what} ran out of device memory")]
    OutOfDeviceMemory {
        /// The call that reported it.
        what: &'static str,
    },
    /// The memory allocator could not place `what` (`bytes` bytes).
    #[error("memory allocation failed: {what} ({bytes} bytes): {source}")]
    Allocation {
        /// The buffer or image (its debug name).
        what: String,
        /// Its size.
        bytes: u64,
        /// gpu-allocator's reason.
        #[source]
        source: gpu_allocator::AllocationError,
    },
    /// A buffer or image larger than one allocation may be: the scene is too big for the
    /// device, which is bad input.
    #[error(
        "{what} needs {bytes} bytes in one allocation, beyond the limit of {limit} bytes (the \
         device's maxMemoryAllocationSize, or GOURAUD_MAX_ALLOCATION where lower): draw fewer \
         triangles or a smaller image"
    )]
    TooLarge {
        /// The buffer or image (its debug name).
        what: String,
        /// The size it needs.
        bytes: u64,
        /// The largest allocation allowed.
        limit: u64,
    },
    /// An output size the device cannot draw (bad input).
    #[error(
        "image size {width}x{height} is not drawable: each side must be 1..={max} \
         (the device's maxImageDimension2D)"
    )]
    ImageSize {
        /// The width asked for.
        width: u32,
        /// The height asked for.
        height: u32,
        /// The device's maxImageDimension2D.
        max: u32,
    },
    /// A Vulkan portability implementation (MoltenVK) lacks a feature or limit that gouraud
    /// needs (`vk::portability`): named as in the specification, with what needed it.
    #[error(
        "the Vulkan device '{device}' implements the portability subset without {missing}; \
         gouraud cannot draw with it"
    )]
    PortabilitySubset {
        /// The device's name.
        device: String,
        /// The feature or limit, with what needed it.
        missing: String,
    },
    /// A broken invariant of gouraud itself (never the user's input): a bug to report.
    #[error("internal error: {0}")]
    Internal(String),
}

impl VkError {
    /// The error for a failed call: device loss and the two out-of-memory results get their
    /// own variants, anything else keeps its result code.
    pub(crate) fn call(what: &'static str, result: vk::Result) -> VkError {
        match result {
            vk::Result::ERROR_DEVICE_LOST => VkError::DeviceLost { what },
            vk::Result::ERROR_OUT_OF_HOST_MEMORY => VkError::OutOfHostMemory { what },
            vk::Result::ERROR_OUT_OF_DEVICE_MEMORY => VkError::OutOfDeviceMemory { what },
            _ => VkError::Call { what, result },
        }
    }

    /// A broken invariant (`Internal`) described by `message`.
    pub(crate) fn internal(message: &str) -> VkError {
        VkError::Internal(message.to_string())
    }

    /// Errors caused by what the user asked for (a size, a device name), not by the machine.
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            VkError::DeviceNotFound { .. } | VkError::ImageSize { .. } | VkError::TooLarge { .. }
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
    }

    #[test]
    fn out_of_memory_results_are_told_apart_and_other_results_keep_their_code() {
        let e = VkError::call("vkQueueSubmit", vk::Result::ERROR_OUT_OF_DEVICE_MEMORY);
        assert!(
            matches!(
                e,
                VkError::OutOfDeviceMemory {
                    what: "vkQueueSubmit"
                }
            ),
            "{e:?}"
        );
        assert_eq!(e.to_string(), "vkQueueSubmit ran out of device memory");
        let e = VkError::call("vkCreateBuffer", vk::Result::ERROR_OUT_OF_HOST_MEMORY);
        assert!(matches!(e, VkError::OutOfHostMemory { .. }), "{e:?}");
        assert!(!e.is_bad_input());
        let e = VkError::call("vkCreateFence", vk::Result::ERROR_INITIALIZATION_FAILED);
        assert!(
            matches!(
                e,
                VkError::Call {
                    result: vk::Result::ERROR_INITIALIZATION_FAILED,
                    ..
                }
            ),
            "{e:?}"
        );
        assert_eq!(
            e.to_string(),
            "vkCreateFence failed: Initialization of an object has failed"
        );
    }

    #[test]
    fn allocator_errors_keep_their_type() {
        let e = VkError::Allocation {
            what: "positions".to_string(),
            bytes: 12,
            source: gpu_allocator::AllocationError::OutOfMemory,
        };
        let source = std::error::Error::source(&e).expect("the allocator's error");
        assert!(matches!(
            source.downcast_ref::<gpu_allocator::AllocationError>(),
            Some(gpu_allocator::AllocationError::OutOfMemory)
        ));
        assert!(
            e.to_string()
                .starts_with("memory allocation failed: positions (12 bytes): ")
        );
        assert!(!e.is_bad_input());
    }
}
