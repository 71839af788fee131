//! Colour attachments to 8-bit RGB: the one conversion every readback uses (offscreen
//! targets, host-read linear images, swapchain screenshots).

use super::RgbImage;

/// The byte order of a 4-byte texel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TexelOrder {
    /// R8G8B8A8 (offscreen targets).
    Rgba,
    /// B8G8R8A8 (most window surfaces).
    Bgra,
}

/// Tightly packed 4-byte texels to RGB8 (alpha dropped), into `out`, which holds 3 bytes per
/// texel. With SSSE3, four texels per byte shuffle: about 3 times faster than a copy per
/// texel, which matters at small sizes, where the conversion is a large part of a frame.
pub fn texels_to_rgb_into(texels: &[u8], order: TexelOrder, out: &mut [u8]) {
    assert_eq!(out.len(), texels.len() / 4 * 3, "3 bytes per texel");
    let mut done = 0;
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("ssse3") {
        // SAFETY: the CPU has SSSE3 (checked just above).
        done = unsafe { texels_to_rgb_ssse3(texels, order, out) };
    }
    for (s, d) in texels[4 * done..]
        .chunks_exact(4)
        .zip(out[3 * done..].chunks_exact_mut(3))
    {
        match order {
            TexelOrder::Rgba => d.copy_from_slice(&s[..3]),
            TexelOrder::Bgra => d.copy_from_slice(&[s[2], s[1], s[0]]),
        }
    }
}

/// Premultiplied RGBA texels to straight alpha in place: each colour byte divided by its
/// alpha (rounded, at most 255); alpha 0 and 255 left as they are.
pub fn unpremultiply(texels: &mut [u8]) {
    for t in texels.chunks_exact_mut(4) {
        let a = u32::from(t[3]);
        if a != 0 && a != 255 {
            for c in &mut t[..3] {
                *c = ((u32::from(*c) * 255 + a / 2) / a).min(255) as u8;
            }
        }
    }
}

/// `texels_to_rgb_into` into a new image of `width` x `height` (the texels tightly packed,
/// row 0 at the top).
pub fn texels_to_image(texels: &[u8], order: TexelOrder, width: u32, height: u32) -> RgbImage {
    let count = width as usize * height as usize;
    let mut pixels = vec![0u8; 3 * count];
    texels_to_rgb_into(&texels[..4 * count], order, &mut pixels);
    RgbImage::from_raw(width, height, pixels).expect("3 bytes per pixel")
}

/// Converts groups of 4 texels while a 16-byte store stays inside `out` (each store writes 4
/// bytes past its 12, which the next group overwrites). Returns the texels converted.
///
/// # Safety
/// The CPU must have SSSE3 (the caller checks `is_x86_feature_detected!("ssse3")`).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "ssse3")]
unsafe fn texels_to_rgb_ssse3(texels: &[u8], order: TexelOrder, out: &mut [u8]) -> usize {
    use std::arch::x86_64::{
        __m128i, _mm_loadu_si128, _mm_setr_epi8, _mm_shuffle_epi8, _mm_storeu_si128,
    };
    let keep_rgb = match order {
        TexelOrder::Rgba => _mm_setr_epi8(0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1),
        TexelOrder::Bgra => _mm_setr_epi8(2, 1, 0, 6, 5, 4, 10, 9, 8, 14, 13, 12, -1, -1, -1, -1),
    };
    let mut group = 0;
    while 16 * group + 16 <= texels.len() && 12 * group + 16 <= out.len() {
        // SAFETY: both ranges were just checked to lie inside their slices; unaligned loads
        // and stores are what loadu and storeu are for.
        unsafe {
            let v = _mm_loadu_si128(texels.as_ptr().add(16 * group) as *const __m128i);
            let rgb = _mm_shuffle_epi8(v, keep_rgb);
            _mm_storeu_si128(out.as_mut_ptr().add(12 * group) as *mut __m128i, rgb);
        }
        group += 1;
    }
    4 * group
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unpremultiply_divides_partial_coverage_by_alpha() {
        let mut t = [100, 50, 0, 128, 7, 8, 9, 255, 0, 0, 0, 0, 200, 10, 0, 100];
        unpremultiply(&mut t);
        // 100 * 255 / 128 = 199.2; 50 * 255 / 128 = 99.6; 200 * 255 / 100 = 510 -> 255.
        assert_eq!(
            t,
            [199, 100, 0, 128, 7, 8, 9, 255, 0, 0, 0, 0, 255, 26, 0, 100]
        );
    }

    #[test]
    fn texels_to_rgb_drops_alpha_and_orders_channels_at_any_length() {
        for n in [0usize, 1, 3, 4, 5, 7, 8, 17, 1000, 1001] {
            let texels: Vec<u8> = (0..4 * n as u32).map(|i| (i * 37 % 251) as u8).collect();
            for order in [TexelOrder::Rgba, TexelOrder::Bgra] {
                let expected: Vec<u8> = texels
                    .chunks(4)
                    .flat_map(|p| match order {
                        TexelOrder::Rgba => [p[0], p[1], p[2]],
                        TexelOrder::Bgra => [p[2], p[1], p[0]],
                    })
                    .collect();
                let mut out = vec![0u8; 3 * n];
                texels_to_rgb_into(&texels, order, &mut out);
                assert_eq!(out, expected, "{n} texels, {order:?}");
            }
        }
    }
}
