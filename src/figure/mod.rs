//! Figures for slides, drawn on the CPU over and around renders: the lecture's vectors at a
//! probed point (`vectors`), panes side by side with a strip of labels above them (`split`),
//! and the bitmap text both label with (`text`).

pub mod split;
pub mod text;
pub mod vectors;

use crate::probe::{self, PixelError};
use crate::render::overlay::{self, OverlayListError, OverlaySet};
use crate::render::{PreparedScene, RgbImage};

/// What drawing the vectors at a pixel did, for the user.
#[derive(Clone, Debug, PartialEq)]
pub enum VectorsDrawn {
    /// The vectors were drawn; their names.
    Drawn(Vec<String>),
    /// No surface covers the pixel's centre.
    Background,
    /// The scene is unlit: no normal, no light.
    Unlit,
}

/// Draws the vectors of the lecture's model at `pixel` of `image` (the render of `prepared`),
/// at the point `at` of the triangle the pixel shows.
pub fn draw_vectors_at_pixel(
    prepared: &PreparedScene,
    image: &mut RgbImage,
    pixel: (u32, u32),
    at: vectors::At,
) -> Result<VectorsDrawn, PixelError> {
    let probe = probe::probe_pixels(prepared, image, &[pixel])?.remove(0);
    let Some(surface) = &probe.surface else {
        return Ok(VectorsDrawn::Background);
    };
    let Some((point, vectors)) = vectors::vectors(surface, at, prepared.options.blinn) else {
        return Ok(VectorsDrawn::Unlit);
    };
    vectors::draw(image, &prepared.projection, point, &vectors);
    Ok(VectorsDrawn::Drawn(
        vectors.into_iter().map(|v| v.name).collect(),
    ))
}

/// The name `--overlay` takes for the vectors figure, beside the device's overlays.
pub const VECTORS: &str = "vectors";

/// A `render --overlay` list: the overlays drawn on the device, and whether the vectors
/// figure is asked for (drawn on the CPU after them). The error names every allowed name.
pub fn parse_overlay_list(list: &str) -> Result<(OverlaySet, bool), String> {
    let allowed = || format!("{}, {VECTORS}", overlay::allowed_names());
    let names: Vec<&str> = list
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .collect();
    let vectors = names.contains(&VECTORS);
    let rest: Vec<&str> = names.into_iter().filter(|&n| n != VECTORS).collect();
    if rest.is_empty() {
        return if vectors {
            Ok((OverlaySet::NONE, true))
        } else {
            Err(format!(
                "no overlay named (allowed: a comma-separated list of {})",
                allowed()
            ))
        };
    }
    match OverlaySet::parse(&rest.join(",")) {
        Ok(set) => Ok((set, vectors)),
        Err(OverlayListError::Unknown(name)) => {
            Err(format!("unknown overlay '{name}' (allowed: {})", allowed()))
        }
        Err(e) => Err(e.to_string()),
    }
}
