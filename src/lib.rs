//! gouraud: an explicit Vulkan renderer for the classic empirical lighting models.

pub mod mesh;
pub mod scene;
