//! How far one 8-bit picture is from another: RMSE, max error, PSNR, the share of pixels off
//! by more than 1 and 8 levels, the error at one chosen pixel (the highlight's peak), and a
//! heat map of the per-pixel error.

use crate::render::RgbImage;

/// Errors in units of full scale (1 = 255 levels), over every channel of every pixel.
/// In JSON an infinite PSNR (identical pictures) is `null`, as JSON has no infinity.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ErrorStats {
    /// Root mean square error.
    pub rmse: f64,
    /// The largest error of any channel.
    pub max_err: f64,
    /// 20 log10(1 / rmse) in dB; infinite for identical pictures.
    #[serde(with = "infinite_as_null")]
    pub psnr: f64,
    /// Share of pixels whose largest channel error is more than 1/255.
    pub over_1: f64,
    /// Share of pixels whose largest channel error is more than 8/255.
    pub over_8: f64,
    /// The largest channel error at `peak` (None when no peak was given).
    pub peak_err: Option<f64>,
}

/// An f64 that is `null` in JSON when it is not finite (and infinite when read back).
mod infinite_as_null {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
        if x.is_finite() {
            s.serialize_f64(*x)
        } else {
            s.serialize_none()
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
    }
}

/// `a` against `b` (same size), with the error at pixel `peak` reported apart.
pub fn compare(a: &RgbImage, b: &RgbImage, peak: Option<(u32, u32)>) -> ErrorStats {
    compare_where(a, b, peak, None)
}

/// `compare` over the pixels where `mask` is true only (all of them for None): e.g. those
/// both pictures cover, which leaves out the silhouette and measures the shading alone.
pub fn compare_where(
    a: &RgbImage,
    b: &RgbImage,
    peak: Option<(u32, u32)>,
    mask: Option<&[bool]>,
) -> ErrorStats {
    assert_eq!(
        (a.width(), a.height()),
        (b.width(), b.height()),
        "compared images must have the same size"
    );
    let mut sum_sq = 0u64;
    let mut max = 0u8;
    let (mut over_1, mut over_8) = (0usize, 0usize);
    let mut counted = 0usize;
    for (i, (pa, pb)) in a
        .as_raw()
        .chunks_exact(3)
        .zip(b.as_raw().chunks_exact(3))
        .enumerate()
    {
        if mask.is_some_and(|m| !m[i]) {
            continue;
        }
        counted += 1;
        let mut worst = 0u8;
        for c in 0..3 {
            let d = pa[c].abs_diff(pb[c]);
            sum_sq += u64::from(d) * u64::from(d);
            worst = worst.max(d);
        }
        max = max.max(worst);
        over_1 += usize::from(worst > 1);
        over_8 += usize::from(worst > 8);
    }
    let pixels = counted.max(1);
    let rmse = (sum_sq as f64 / (3 * pixels) as f64).sqrt() / 255.0;
    let peak_err = peak.map(|(x, y)| {
        let (pa, pb) = (a.get_pixel(x, y).0, b.get_pixel(x, y).0);
        (0..3).map(|c| pa[c].abs_diff(pb[c])).max().unwrap_or(0) as f64 / 255.0
    });
    ErrorStats {
        rmse,
        max_err: max as f64 / 255.0,
        psnr: if rmse > 0.0 {
            -20.0 * rmse.log10()
        } else {
            f64::INFINITY
        },
        over_1: over_1 as f64 / pixels as f64,
        over_8: over_8 as f64 / pixels as f64,
        peak_err,
    }
}

/// The largest channel error per pixel as a colour: black for none, then dark blue (1 level)
/// through cyan, green, yellow and red to white (255 levels), on a log2 scale.
pub fn heat_map(a: &RgbImage, b: &RgbImage) -> RgbImage {
    let ramp: [[f64; 3]; 6] = [
        [0.0, 0.0, 0.5],
        [0.0, 0.6, 1.0],
        [0.0, 0.9, 0.2],
        [1.0, 0.9, 0.0],
        [1.0, 0.1, 0.0],
        [1.0, 1.0, 1.0],
    ];
    let pixels = a
        .as_raw()
        .chunks_exact(3)
        .zip(b.as_raw().chunks_exact(3))
        .flat_map(|(pa, pb)| {
            let d = (0..3).map(|c| pa[c].abs_diff(pb[c])).max().unwrap_or(0);
            if d == 0 {
                return [0, 0, 0];
            }
            // log2(1) = 0 .. log2(255), spread over the ramp's 5 segments.
            let t = (d as f64).log2() / 255f64.log2() * (ramp.len() - 1) as f64;
            let i = (t.floor() as usize).min(ramp.len() - 2);
            let f = (t - i as f64).clamp(0.0, 1.0);
            let c: [f64; 3] =
                std::array::from_fn(|k| ramp[i][k] + (ramp[i + 1][k] - ramp[i][k]) * f);
            c.map(|x| (x * 255.0).round() as u8)
        })
        .collect();
    RgbImage::from_raw(a.width(), a.height(), pixels).expect("3 bytes per pixel")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(pixels: Vec<u8>) -> RgbImage {
        RgbImage::from_raw(pixels.len() as u32 / 3, 1, pixels).expect("3 bytes per pixel")
    }

    #[test]
    fn stats_by_hand() {
        // Two pixels: one off by (3, 0, 0), one by (0, 0, 12).
        let a = image(vec![10, 20, 30, 40, 50, 60]);
        let b = image(vec![13, 20, 30, 40, 50, 72]);
        let s = compare(&a, &b, Some((1, 0)));
        let rmse = ((9.0 + 144.0) / 6.0f64).sqrt() / 255.0;
        assert!((s.rmse - rmse).abs() < 1e-15);
        assert_eq!(s.max_err, 12.0 / 255.0);
        assert!((s.psnr - (-20.0 * rmse.log10())).abs() < 1e-12);
        assert_eq!((s.over_1, s.over_8), (1.0, 0.5));
        assert_eq!(s.peak_err, Some(12.0 / 255.0));
        let same = compare(&a, &a, None);
        assert_eq!((same.rmse, same.psnr), (0.0, f64::INFINITY));
        // Only the second pixel: off by 12 in one channel of three.
        let masked = compare_where(&a, &b, None, Some(&[false, true]));
        assert!((masked.rmse - (144.0 / 3.0f64).sqrt() / 255.0).abs() < 1e-15);
        assert_eq!((masked.over_1, masked.over_8), (1.0, 1.0));
    }

    #[test]
    fn heat_map_is_black_where_equal_and_white_at_full_scale() {
        let a = image(vec![0, 0, 0, 0, 0, 0]);
        let b = image(vec![0, 0, 0, 255, 0, 0]);
        assert_eq!(heat_map(&a, &b).into_raw(), vec![0, 0, 0, 255, 255, 255]);
    }
}
