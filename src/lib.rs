//! gouraud: an explicit Vulkan renderer for the classic empirical lighting models.
//!
//! Data flow (docs/ARCHITECTURE.md): `scene` (TOML) -> `mesh` (OBJ/shapes, normals) ->
//! `lighting` (plan, f64 matrices, uniform blocks) -> `render` (upload, draw) on `vk` (ash) ->
//! `output` (PNG); `probe` explains a pixel's colour in the lecture's terms; `student` runs a
//! student's own vertex shader on the same path and compares it with the lecture's
//! (`gouraud check`).
//!
//! # The front door
//!
//! What a program embedding gouraud needs is re-exported here: load a scene ([`Scene`], or
//! [`model_scene`] for a bare model file), render it to an image ([`render_scene`], or
//! [`prepare`] and [`render_prepared`] on a [`Gpu`] of your own), explain a pixel
//! ([`probe_pixels`]), compare two images ([`compare_images`]) and write a PNG
//! ([`write_png`]). Any Vulkan 1.1 device works; on a machine without a GPU, Mesa's lavapipe.
//!
//! ```
//! use gouraud::{Check, GpuOptions, Metric, Scene, compare_images, probe_pixels, render_scene};
//!
//! // The lecture's Exercise 1 (a scene file would be `Scene::from_file(path)?`).
//! let mut scene = Scene::builtin_default();
//! scene.output.width = 64;
//! scene.output.height = 64;
//! // With the validation layer on, any message it reports is an error.
//! let options = GpuOptions { validate: true, ..GpuOptions::default() };
//! let (image, prepared) = render_scene(&scene, &options)?;
//! assert_eq!(image.dimensions(), (64, 64));
//!
//! // The centre pixel, explained: the surface hit and the colour the model gives it.
//! let probe = &probe_pixels(&prepared, &image, &[(32, 32)])?[0];
//! assert!(probe.surface.is_some());
//! assert_eq!(probe.rgb8, image.get_pixel(32, 32).0);
//!
//! // The same scene again is the same picture, by FLIP.
//! let (again, _) = render_scene(&scene, &options)?;
//! let outcome = compare_images(&image, &again, Metric::Flip, &[Check::Mean(0.0)])?;
//! assert!(outcome.passed);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

#![warn(missing_docs)]

pub mod appearance;
pub mod compare;
mod error;
pub mod figure;
pub(crate) mod input;
pub mod lang;
pub mod lighting;
pub mod mesh;
pub mod output;
pub mod platform;
pub mod probe;
pub mod reference;
pub mod render;
pub mod scene;
pub mod settings;
pub mod shaders;
pub mod source;
pub mod student;
pub mod trace;
pub mod vk;

pub use error::{Error, is_bad_input_chain};
pub use settings::Settings;

pub use compare::{Check, Metric, Outcome, compare_files, compare_images};
pub use output::write_png;
pub use probe::{PixelProbe, probe_pixels, render_and_probe};
pub use render::{
    PreparedScene, Renderer, RgbImage, model_scene, prepare, render_prepared, render_scene,
};
pub use scene::Scene;
pub use vk::{Gpu, GpuOptions};
