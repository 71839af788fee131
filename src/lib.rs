//! gouraud: an explicit Vulkan renderer for the classic empirical lighting models.
//!
//! Data flow (docs/ARCHITECTURE.md): `scene` (TOML) -> `mesh` (OBJ/shapes, normals) ->
//! `lighting` (plan, f64 matrices, uniform blocks) -> `render` (upload, draw) on `vk` (ash) ->
//! `output` (PNG);
//! `probe` explains a pixel's colour in the lecture's terms.

pub mod compare;
mod error;
pub mod input;
pub mod lighting;
pub mod mesh;
pub mod output;
pub mod probe;
pub mod reference;
pub mod render;
pub mod scene;
pub mod settings;
pub mod shaders;
pub mod trace;
pub mod vk;

pub use error::{Error, is_bad_input_chain};
pub use settings::Settings;
