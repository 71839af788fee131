//! Text drawn into an image on the CPU, for the labels of headless figures: the 8x8
//! public-domain bitmap glyphs of `font8x8` (ASCII, Latin-1 for the lecture's Catalan and
//! Spanish, Greek for Φ and α), each font pixel a `scale` x `scale` square, with a one-pixel
//! dark outline so that a label reads on any surface. A bitmap font needs no font file at
//! run time and draws the same bytes on every machine.

use font8x8::UnicodeFonts as _;
use image::{Rgb, RgbImage};

/// Pixels per glyph side at scale 1.
pub const GLYPH: u32 = 8;

/// The outline around every glyph pixel.
pub const OUTLINE: [u8; 3] = [0, 0, 0];

/// The glyph of `c`, rows top to bottom, bit 0 the leftmost pixel; '?' for a character the
/// fonts lack.
fn glyph(c: char) -> [u8; 8] {
    font8x8::BASIC_FONTS
        .get(c)
        .or_else(|| font8x8::LATIN_FONTS.get(c))
        .or_else(|| font8x8::GREEK_FONTS.get(c))
        .or_else(|| font8x8::BASIC_FONTS.get('?'))
        .unwrap_or([0; 8])
}

/// The size `text` takes at `scale`, outline included (one line).
pub fn size(text: &str, scale: u32) -> (u32, u32) {
    let chars = text.chars().count() as u32;
    (chars * GLYPH * scale + 2, GLYPH * scale + 2)
}

/// Draws `text` with its outline, the box of `size` at (x, y) (its top-left corner, which
/// may lie outside the image: what falls outside is clipped).
pub fn draw(image: &mut RgbImage, x: i64, y: i64, text: &str, color: [u8; 3], scale: u32) {
    let mut on = Vec::new();
    for (k, c) in text.chars().enumerate() {
        let rows = glyph(c);
        for (row, bits) in rows.iter().enumerate() {
            for col in 0..8 {
                if bits >> col & 1 == 1 {
                    on.push((
                        k as i64 * (GLYPH * scale) as i64 + col * scale as i64,
                        row as i64 * scale as i64,
                    ));
                }
            }
        }
    }
    let s = scale as i64;
    // The outline first, then the glyphs over it.
    for (reach, fill) in [(1, OUTLINE), (0, color)] {
        for &(gx, gy) in &on {
            for py in gy - reach..gy + s + reach {
                for px in gx - reach..gx + s + reach {
                    put(image, x + 1 + px, y + 1 + py, fill);
                }
            }
        }
    }
}

/// Sets one pixel where it lies inside the image.
pub fn put(image: &mut RgbImage, x: i64, y: i64, color: [u8; 3]) {
    if x >= 0 && y >= 0 && (x as u64) < image.width() as u64 && (y as u64) < image.height() as u64 {
        image.put_pixel(x as u32, y as u32, Rgb(color));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lectures_letters_and_symbols_have_glyphs() {
        let question = glyph('?');
        for c in "NVLRHΦα°=.0123456789àèéíòóúçl·".chars() {
            assert_ne!(glyph(c), question, "{c}");
            assert_ne!(glyph(c), [0; 8], "{c}");
        }
        assert_eq!(glyph('\u{4e00}'), question);
    }

    #[test]
    fn text_stays_inside_its_box_and_is_clipped_at_the_edges() {
        let mut image = RgbImage::new(40, 20);
        let (w, h) = size("N", 2);
        assert_eq!((w, h), (18, 18));
        draw(&mut image, 3, 1, "N", [0, 255, 255], 2);
        for (x, y, p) in image.enumerate_pixels() {
            if p.0 != [0, 0, 0] {
                assert!(
                    (3..3 + w).contains(&x) && (1..1 + h).contains(&y),
                    "{x},{y}"
                );
            }
        }
        assert!(image.pixels().any(|p| p.0 == [0, 255, 255]));
        // Partly or wholly outside: no panic.
        draw(&mut image, -10, -5, "Φα", [255, 0, 0], 1);
        draw(&mut image, 1000, 1000, "x", [255, 0, 0], 1);
    }
}
