//! References for gouraud's pictures, computed on the CPU in f64 (docs/accuracy.md):
//!
//! - `exact`: the true surface, ray-cast through each pixel centre and lit with its exact
//!   normal: what every shading mode approximates (spheres and planes only).
//! - `raster`: the renderer's own pipeline (same triangles, same per-vertex or per-fragment
//!   lighting, same rasterisation rules) in f64: the renderer minus its float32 rounding.
//!
//! So the renderer's error against `exact` splits into discretisation (`raster` against
//! `exact`) and float32 (the renderer against `raster`). `metrics` measures the differences
//! per channel, `flip` perceptually (NVIDIA's FLIP).
//!
//! A mesh has no exact surface: its reference is `raster` of the full-resolution mesh shaded
//! per fragment, and `lod` makes the coarser levels the report measures against it.

pub(crate) mod exact;
pub mod flip;
pub mod grid;
pub mod lod;
pub(crate) mod metrics;
pub mod model;
pub(crate) mod raster;

use glam::DVec3;

pub use exact::{AnalyticObject, Surface, analytic_objects, render_exact};
pub use flip::{FlipMap, flip};
pub use metrics::{ErrorStats, compare, compare_where, heat_map};
pub use raster::{Fragment, RasterOptions, render_f64, visible_fragments};

use crate::render::RgbImage;

/// The reference cannot be made for this scene.
#[derive(Debug, thiserror::Error)]
pub enum ReferenceError {
    /// The ray caster cannot intersect an object exactly: it is a mesh or a cube (only
    /// spheres and planes are analytic), or its transform is singular.
    #[error("no exact reference: {0}")]
    NotAnalytic(String),
}

/// A reference picture: unclamped linear colours (the background where nothing is drawn).
#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    /// Pixels across.
    pub width: u32,
    /// Pixels down.
    pub height: u32,
    /// Row by row from the top: the linear colour at each pixel centre, unclamped.
    pub color: Vec<DVec3>,
    /// A surface was drawn at the pixel.
    pub covered: Vec<bool>,
    /// The largest channel of the specular term at the pixel (the exact reference only).
    pub specular: Vec<f64>,
}

impl Reference {
    /// A `width` x `height` picture of `background`, nothing covered.
    pub fn new(width: u32, height: u32, background: DVec3) -> Reference {
        let n = width as usize * height as usize;
        Reference {
            width,
            height,
            color: vec![background; n],
            covered: vec![false; n],
            specular: vec![0.0; n],
        }
    }

    /// Sets pixel (`x`, `y`) (row 0 at the top) to a surface's colour and specular part.
    pub fn set(&mut self, x: usize, y: usize, color: DVec3, specular: f64) {
        let i = y * self.width as usize + x;
        self.color[i] = color;
        self.covered[i] = true;
        self.specular[i] = specular;
    }

    /// As the renderer stores it: each channel clamped to [0, 1] and rounded to 8 bits.
    pub fn to_rgb8(&self) -> RgbImage {
        RgbImage::from_raw(
            self.width,
            self.height,
            self.color
                .iter()
                .flat_map(|c| [c.x, c.y, c.z].map(model::unorm8))
                .collect(),
        )
        .expect("3 bytes per pixel")
    }

    /// The pixel where the specular term is largest: the highlight's peak (None without one).
    pub fn highlight_peak(&self) -> Option<(u32, u32)> {
        let (i, s) = self
            .specular
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))?;
        (*s > 0.0).then(|| (i as u32 % self.width, i as u32 / self.width))
    }
}
