//! How a user gets Vulkan on each system, for the messages of a machine without it, and where
//! the loader lies when the system's library search does not find it.
//!
//! Linux: the distribution's loader and Mesa's drivers (lavapipe draws on the CPU). macOS: the
//! Vulkan SDK (its loader in /usr/local/lib, MoltenVK) or Homebrew's vulkan-loader and
//! molten-vk, whose /opt/homebrew/lib is not searched by dlopen: it is tried by name.
//! Windows: the loader (vulkan-1.dll) comes with every GPU vendor's driver.

/// How to install a loader with a driver (the end of the "no Vulkan loader" message).
#[cfg(target_os = "linux")]
pub const INSTALL_LOADER: &str = "install one with a driver, e.g. on Debian or Ubuntu: apt-get install libvulkan1 \
     mesa-vulkan-drivers";
/// How to install a driver (the end of the "no usable Vulkan device" message).
#[cfg(target_os = "linux")]
pub const INSTALL_DRIVER: &str = "for a CPU renderer install mesa-vulkan-drivers (lavapipe)";
/// How to install the validation layer.
#[cfg(target_os = "linux")]
pub const INSTALL_VALIDATION: &str = "apt-get install vulkan-validationlayers";

/// How to install a loader with a driver (the end of the "no Vulkan loader" message).
#[cfg(target_os = "macos")]
pub const INSTALL_LOADER: &str = "install the Vulkan SDK (vulkan.lunarg.com, with MoltenVK) or \
     Homebrew's: brew install vulkan-loader molten-vk";
/// How to install a driver (the end of the "no usable Vulkan device" message).
#[cfg(target_os = "macos")]
pub const INSTALL_DRIVER: &str = "install MoltenVK (the Vulkan SDK, or brew install molten-vk)";
/// How to install the validation layer.
#[cfg(target_os = "macos")]
pub const INSTALL_VALIDATION: &str =
    "install the Vulkan SDK, or brew install vulkan-validationlayers";

/// How to install a loader with a driver (the end of the "no Vulkan loader" message).
#[cfg(not(any(target_os = "linux", target_os = "macos")))]
pub const INSTALL_LOADER: &str = "install the GPU vendor's driver (it brings vulkan-1.dll) or the Vulkan SDK \
     (vulkan.lunarg.com)";
/// How to install a driver (the end of the "no usable Vulkan device" message).
#[cfg(not(any(target_os = "linux", target_os = "macos")))]
pub const INSTALL_DRIVER: &str = "install the GPU vendor's current driver";
/// How to install the validation layer.
#[cfg(not(any(target_os = "linux", target_os = "macos")))]
pub const INSTALL_VALIDATION: &str = "install the Vulkan SDK (vulkan.lunarg.com)";

/// Loader libraries tried, in order, when the system's search finds none: Homebrew's on Apple
/// silicon and on Intel Macs. None elsewhere.
#[cfg(target_os = "macos")]
pub const LOADER_FALLBACKS: &[&str] = &[
    "/opt/homebrew/lib/libvulkan.1.dylib",
    "/usr/local/lib/libvulkan.1.dylib",
];

/// Loader libraries tried, in order, when the system's search finds none: Homebrew's on Apple
/// silicon and on Intel Macs. None elsewhere.
#[cfg(not(target_os = "macos"))]
pub const LOADER_FALLBACKS: &[&str] = &[];
