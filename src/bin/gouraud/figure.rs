//! `render --overlay vectors --pixel X,Y [--at POINT]`: the options checked before anything
//! is drawn, and the figure drawn over the render (`gouraud::figure`).

use gouraud::figure::{self, VectorsDrawn, vectors::At};
use gouraud::probe;
use gouraud::render::{PreparedScene, RgbImage};

use crate::{Failure, bad_input};

/// The vectors figure asked for: where.
pub struct VectorsArgs {
    pixel: (u32, u32),
    at: At,
}

/// `--pixel X,Y`.
pub fn parse_pixel(text: &str) -> Result<(u32, u32), String> {
    probe::parse_pixel(text).map_err(|e| e.to_string())
}

/// `--at fragment|0|1|2`.
pub fn parse_at(text: &str) -> Result<At, String> {
    At::parse(text).ok_or_else(|| {
        format!("'{text}': expected fragment, or a vertex of the triangle: 0, 1 or 2")
    })
}

impl VectorsArgs {
    /// None where the list names no `vectors`; --pixel is needed with it and refused
    /// without it.
    pub fn check(wanted: bool, pixel: Option<(u32, u32)>, at: At) -> Result<Option<Self>, Failure> {
        match (wanted, pixel) {
            (false, None) => Ok(None),
            (false, Some(_)) => Err(bad_input(
                "--pixel: only with --overlay vectors (the point the vectors are drawn at)".into(),
            )),
            (true, None) => Err(bad_input(
                "--overlay vectors: needs --pixel X,Y (the point to draw the vectors at)".into(),
            )),
            (true, Some(pixel)) => Ok(Some(VectorsArgs { pixel, at })),
        }
    }

    /// Draws the vectors over `image`, saying on stderr what was drawn or why nothing was.
    pub fn draw(&self, prepared: &PreparedScene, image: &mut RgbImage) -> Result<(), Failure> {
        let (x, y) = self.pixel;
        let drawn = figure::draw_vectors_at_pixel(prepared, image, self.pixel, self.at)
            .map_err(|e| bad_input(format!("--pixel: {e}")))?;
        match drawn {
            VectorsDrawn::Drawn(names) => {
                eprintln!("gouraud: vectors at pixel {x},{y}: {}", names.join(", "))
            }
            VectorsDrawn::Background => eprintln!(
                "gouraud: vectors: not drawn: no surface covers pixel {x},{y} (the background)"
            ),
            VectorsDrawn::Unlit => {
                eprintln!("gouraud: vectors: not drawn: the scene is unlit (no normal, no light)")
            }
        }
        Ok(())
    }
}
