//! The GIF: 256 colours for the whole animation. One palette, trained (NeuQuant) on pixels
//! from every frame, so that a surface keeps its colour as it turns (a palette per frame
//! would flicker); each pixel is then mapped to its nearest palette entry, without
//! dithering (dither patterns would crawl across the turning surfaces).

use std::borrow::Cow;
use std::io::Write;
use std::path::PathBuf;

use color_quant::NeuQuant;

use super::{Delay, FrameKind, decode_frame};

/// At most this many pixels, spread over all frames, train the palette: enough for a faithful
/// palette, and a bounded cost however long the turntable.
const TRAINING_PIXELS: usize = 1 << 20;

/// A GIF's frame delay, in hundredths of a second (its only unit). Under 2 is refused:
/// browsers show such frames for a tenth of a second instead.
pub fn centiseconds(delay: Delay) -> Result<u16, String> {
    let exact = 100.0 * delay.seconds();
    let centis = exact.round();
    if centis < 2.0 {
        return Err(format!(
            "a GIF cannot show frames faster than 50 per second (asked for {:.1}); write an \
             animated PNG (-o NAME.png) or slow it down",
            1.0 / delay.seconds()
        ));
    }
    if centis != exact {
        eprintln!(
            "gouraud: assemble: a GIF counts in hundredths of a second: {:.2} fps plays as {:.2}",
            1.0 / delay.seconds(),
            100.0 / centis
        );
    }
    Ok(centis.min(u16::MAX as f64) as u16)
}

/// The frame's pixels as RGB, from 8-bit grey or RGB (`palette` refused the rest).
fn rgb_pixels(kind: FrameKind, pixels: &[u8]) -> Vec<[u8; 3]> {
    if kind.color == png::ColorType::Grayscale {
        pixels.iter().map(|&g| [g, g, g]).collect()
    } else {
        pixels.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect()
    }
}

/// Trains the animation's palette on pixels of every frame (every k-th pixel, k odd so that
/// the samples do not line up in columns of an even-width frame).
pub fn palette(frames: &[(usize, PathBuf)], kind: FrameKind) -> Result<NeuQuant, String> {
    if kind.width > u16::MAX as u32 || kind.height > u16::MAX as u32 {
        return Err(format!(
            "a GIF is at most 65535 pixels on a side; the frames are {}x{}",
            kind.width, kind.height
        ));
    }
    // A GIF has no partial transparency.
    if !matches!(kind.color, png::ColorType::Rgb | png::ColorType::Grayscale) {
        return Err(
            "a GIF takes opaque frames (grey or RGB); these have alpha: write an \
                    animated PNG (-o NAME.png) instead"
                .to_string(),
        );
    }
    let total = kind.width as usize * kind.height as usize * frames.len();
    let stride = total.div_ceil(TRAINING_PIXELS) | 1;
    let mut training: Vec<u8> = Vec::with_capacity(4 * total.min(TRAINING_PIXELS + 1));
    let mut pixels = Vec::new();
    let mut next = 0usize;
    for (_, path) in frames {
        decode_frame(path, kind, &mut pixels)?;
        let rgb = rgb_pixels(kind, &pixels);
        while next < rgb.len() {
            let [r, g, b] = rgb[next];
            training.extend_from_slice(&[r, g, b, 255]);
            next += stride;
        }
        next -= rgb.len();
    }
    // Sample factor 1: learn from every training pixel (the stride already bounds the work).
    Ok(NeuQuant::new(1, 256, &training))
}

/// Writes the GIF: the palette, then every frame mapped to it, looping forever.
pub fn write(
    w: &mut dyn Write,
    frames: &[(usize, PathBuf)],
    kind: FrameKind,
    centis: u16,
    palette: &NeuQuant,
    bad_frame: &mut Option<String>,
) -> Result<(), String> {
    let (width, height) = (kind.width as u16, kind.height as u16);
    let mut encoder =
        gif::Encoder::new(w, width, height, &palette.color_map_rgb()).map_err(|e| e.to_string())?;
    encoder
        .set_repeat(gif::Repeat::Infinite)
        .map_err(|e| e.to_string())?;
    let mut pixels = Vec::new();
    let mut indices = Vec::new();
    for (_, path) in frames {
        decode_frame(path, kind, &mut pixels).inspect_err(|e| *bad_frame = Some(e.clone()))?;
        let rgb = rgb_pixels(kind, &pixels);
        indices.clear();
        // Runs of one colour (the background) are common: look each run up once.
        let mut last: Option<([u8; 3], u8)> = None;
        for p in rgb {
            let index = match last {
                Some((colour, index)) if colour == p => index,
                _ => palette.index_of(&[p[0], p[1], p[2], 255]) as u8,
            };
            last = Some((p, index));
            indices.push(index);
        }
        let frame = gif::Frame {
            width,
            height,
            delay: centis,
            buffer: Cow::Borrowed(&indices),
            ..Default::default()
        };
        encoder.write_frame(&frame).map_err(|e| e.to_string())?;
    }
    encoder.into_inner().map_err(|e| e.to_string())?;
    Ok(())
}
