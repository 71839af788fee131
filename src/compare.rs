//! A golden-image check: a test picture against a reference by FLIP, RMSE or the largest
//! channel error, gated by thresholds stated as wgpu's image tests state them (the FLIP mean,
//! and FLIP's weighted percentiles). `gouraud compare` is this on two PNG files.

use std::path::{Path, PathBuf};

use crate::reference::{self, ErrorStats};
use crate::render::RgbImage;

/// What is measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Metric {
    /// FLIP (perceptual, 0 to 1): its mean, and any percentiles asked for.
    Flip,
    /// Root mean square error over every channel, full scale (1 = 255 levels).
    Rmse,
    /// The largest channel error, in 8-bit levels (0 to 255).
    Max,
}

impl Metric {
    /// Its name on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Metric::Flip => "flip",
            Metric::Rmse => "rmse",
            Metric::Max => "max",
        }
    }
}

/// One condition the pair must meet (wgpu's `ComparisonType`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Check {
    /// The metric's value (FLIP: its mean) is at most this.
    Mean(f64),
    /// FLIP only: the weighted `percentile` (in [0, 1]) of the FLIP map is at most `threshold`.
    Percentile {
        /// Which weighted percentile, in [0, 1] (0.99: all but the worst 1% of the weight).
        percentile: f64,
        /// The most FLIP may be there.
        threshold: f64,
    },
}

/// A check and what was measured for it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CheckResult {
    /// The condition.
    pub check: Check,
    /// What was measured for it (the metric's value, or FLIP's percentile).
    pub value: f64,
    /// `value` is within the check's bound.
    pub passed: bool,
}

/// The comparison of one pair.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// What `value` measures.
    pub metric: Metric,
    /// The pictures' width (both have it).
    pub width: u32,
    /// The pictures' height.
    pub height: u32,
    /// The metric's value: FLIP mean, RMSE (full scale) or max error (levels).
    pub value: f64,
    /// Each check asked for, in order, with its value.
    pub checks: Vec<CheckResult>,
    /// Every check passed.
    pub passed: bool,
    /// RMSE, max and the rest, whatever the metric.
    pub stats: ErrorStats,
    /// The FLIP mean, whatever the metric.
    pub flip_mean: f64,
    /// Where they differ: FLIP's magma map for `Flip`, else the per-channel error map
    /// (`reference::heat_map`).
    pub heat_map: RgbImage,
}

/// Why a pair could not be compared (all bad input: exit status 2).
#[derive(Debug, thiserror::Error)]
pub enum CompareError {
    /// A file that is not a readable PNG (or other image the `image` crate decodes).
    #[error("{}: cannot read the picture: {message}", path.display())]
    Unreadable {
        /// The file.
        path: PathBuf,
        /// The decoder's reason.
        message: String,
    },
    /// The two pictures have different sizes, so no pixel pairs with another.
    #[error(
        "the pictures differ in size: {} is {}x{}, {} is {}x{}",
        a.display(), a_size.0, a_size.1, b.display(), b_size.0, b_size.1
    )]
    SizeMismatch {
        /// The reference.
        a: PathBuf,
        /// Its width and height.
        a_size: (u32, u32),
        /// The test picture.
        b: PathBuf,
        /// Its width and height.
        b_size: (u32, u32),
    },
    /// A check that does not apply to the metric (a percentile of RMSE) or is out of range.
    #[error("{0}")]
    BadCheck(String),
}

/// Compares `test` with `reference` (same size) by `metric` and evaluates `checks`; with no
/// checks the pair must be identical by the metric (`Mean(0)`).
pub fn compare_images(
    reference: &RgbImage,
    test: &RgbImage,
    metric: Metric,
    checks: &[Check],
) -> Result<Outcome, CompareError> {
    if reference.dimensions() != test.dimensions() {
        return Err(CompareError::SizeMismatch {
            a: PathBuf::from("the reference"),
            a_size: reference.dimensions(),
            b: PathBuf::from("the test picture"),
            b_size: test.dimensions(),
        });
    }
    for check in checks {
        let bad = |m: String| Err(CompareError::BadCheck(m));
        match *check {
            Check::Mean(t) if t.is_nan() || t < 0.0 => {
                return bad(format!("threshold {t}: must be >= 0"));
            }
            Check::Percentile { .. } if metric != Metric::Flip => {
                return bad(format!(
                    "a percentile threshold needs --metric flip (not {})",
                    metric.name()
                ));
            }
            Check::Percentile {
                percentile,
                threshold,
            } if !(0.0..=1.0).contains(&percentile) || threshold.is_nan() || threshold < 0.0 => {
                return bad(format!(
                    "percentile {percentile}:{threshold}: the percentile must be in [0, 1] and \
                     the threshold >= 0"
                ));
            }
            _ => {}
        }
    }
    let stats = reference::compare(test, reference, None);
    let flip = reference::flip(reference, test);
    let flip_mean = flip.mean();
    let value = match metric {
        Metric::Flip => flip_mean,
        Metric::Rmse => stats.rmse,
        Metric::Max => (stats.max_err * 255.0).round(),
    };
    let default = [Check::Mean(0.0)];
    let checks: Vec<CheckResult> = if checks.is_empty() {
        &default[..]
    } else {
        checks
    }
    .iter()
    .map(|&check| {
        let (measured, limit) = match check {
            Check::Mean(t) => (value, t),
            Check::Percentile {
                percentile,
                threshold,
            } => (flip.weighted_percentile(percentile), threshold),
        };
        CheckResult {
            check,
            value: measured,
            passed: measured <= limit,
        }
    })
    .collect();
    let heat_map = match metric {
        Metric::Flip => flip.heat_map(),
        Metric::Rmse | Metric::Max => reference::heat_map(test, reference),
    };
    Ok(Outcome {
        metric,
        width: reference.width(),
        height: reference.height(),
        value,
        passed: checks.iter().all(|c| c.passed),
        checks,
        stats,
        flip_mean,
        heat_map,
    })
}

/// The largest picture `gouraud compare` reads, each side: the largest `gouraud render` writes
/// (`scene::MAX_SIZE`). Memory grows with the picture: the decoded picture (up to 8 bytes a
/// pixel for 16-bit RGBA, converted to 3), and FLIP's planes (docs/reliability.md).
pub const MAX_SIDE: u32 = 16384;

/// What a picture may take to decode: 16-bit RGBA at `MAX_SIDE` square, and a little over.
const MAX_DECODE_BYTES: u64 = (MAX_SIDE as u64) * (MAX_SIDE as u64) * 8 + (64 << 20);

/// Reads a picture as 8-bit RGB, up to `MAX_SIDE` pixels a side (its size read from its
/// header before any pixel is decoded). An alpha channel that is opaque everywhere is dropped;
/// a picture with a transparent pixel is refused, as its colours alone would not say what it
/// shows. 16-bit channels are rounded to 8 bits.
pub fn read_rgb(path: &Path) -> Result<RgbImage, CompareError> {
    use image::ImageDecoder as _;
    let fail = |message: String| CompareError::Unreadable {
        path: path.to_path_buf(),
        message,
    };
    let mut reader = image::ImageReader::open(path)
        .map_err(|e| fail(e.to_string()))?
        .with_guessed_format()
        .map_err(|e| fail(e.to_string()))?;
    let mut limits = image::Limits::no_limits();
    limits.max_alloc = Some(MAX_DECODE_BYTES);
    reader.limits(limits);
    let decoder = reader.into_decoder().map_err(|e| fail(e.to_string()))?;
    let (width, height) = decoder.dimensions();
    if width > MAX_SIDE || height > MAX_SIDE {
        return Err(fail(format!(
            "is {width}x{height}: gouraud compare reads pictures of at most {MAX_SIDE}x{MAX_SIDE} \
             pixels (the largest gouraud render writes)"
        )));
    }
    let picture = image::DynamicImage::from_decoder(decoder).map_err(|e| fail(e.to_string()))?;
    if let Some((x, y, alpha)) = first_transparent(&picture) {
        return Err(fail(format!(
            "has transparent pixels (alpha {alpha} at {x},{y}): gouraud compare compares opaque \
             pictures (flatten it onto its background first)"
        )));
    }
    Ok(picture.into_rgb8())
}

/// The first pixel that is not opaque, and its alpha as a fraction of full.
fn first_transparent(picture: &image::DynamicImage) -> Option<(u32, u32, String)> {
    use image::DynamicImage as D;
    match picture {
        D::ImageLumaA8(i) => first_not_opaque(i),
        D::ImageRgba8(i) => first_not_opaque(i),
        D::ImageLumaA16(i) => first_not_opaque(i),
        D::ImageRgba16(i) => first_not_opaque(i),
        D::ImageRgba32F(i) => first_not_opaque(i),
        _ => None,
    }
}

/// `first_transparent` of one pixel type: its alpha below the type's full value (255, 65535,
/// 1.0).
fn first_not_opaque<P: image::Pixel<Subpixel: std::fmt::Display>>(
    picture: &image::ImageBuffer<P, Vec<P::Subpixel>>,
) -> Option<(u32, u32, String)> {
    let full = <P::Subpixel as image::Primitive>::DEFAULT_MAX_VALUE;
    picture
        .enumerate_pixels()
        .find(|(_, _, p)| p.alpha() != full)
        .map(|(x, y, p)| (x, y, format!("{} of {full}", p.alpha())))
}

/// `compare_images` on two files: `reference` (the golden picture) and `test`.
pub fn compare_files(
    reference: &Path,
    test: &Path,
    metric: Metric,
    checks: &[Check],
) -> Result<Outcome, CompareError> {
    let (a, b) = (read_rgb(reference)?, read_rgb(test)?);
    if a.dimensions() != b.dimensions() {
        return Err(CompareError::SizeMismatch {
            a: reference.to_path_buf(),
            a_size: a.dimensions(),
            b: test.to_path_buf(),
            b_size: b.dimensions(),
        });
    }
    compare_images(&a, &b, metric, checks)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn image(w: u32, h: u32, f: impl Fn(u32, u32) -> [u8; 3]) -> RgbImage {
        RgbImage::from_fn(w, h, |x, y| image::Rgb(f(x, y)))
    }

    #[test]
    fn identical_pictures_pass_with_no_threshold() {
        let a = image(8, 8, |x, y| [x as u8 * 30, y as u8 * 30, 7]);
        for metric in [Metric::Flip, Metric::Rmse, Metric::Max] {
            let o = compare_images(&a, &a, metric, &[]).unwrap();
            assert!(o.passed && o.value == 0.0, "{metric:?}");
        }
    }

    #[test]
    fn thresholds_gate_by_the_metric() {
        // One pixel of 64 off by 12 levels in red: max 12, RMSE sqrt(144 / 192) / 255.
        let a = image(8, 8, |_, _| [100, 100, 100]);
        let b = image(8, 8, |x, y| {
            if (x, y) == (3, 4) {
                [112, 100, 100]
            } else {
                [100; 3]
            }
        });
        let max = compare_images(&a, &b, Metric::Max, &[Check::Mean(12.0)]).unwrap();
        assert!(max.passed && max.value == 12.0);
        assert!(
            !compare_images(&a, &b, Metric::Max, &[Check::Mean(11.0)])
                .unwrap()
                .passed
        );
        let rmse = compare_images(&a, &b, Metric::Rmse, &[Check::Mean(1.0)]).unwrap();
        assert!((rmse.value - (144.0f64 / 192.0).sqrt() / 255.0).abs() < 1e-15);
        let flip = compare_images(
            &a,
            &b,
            Metric::Flip,
            &[
                Check::Mean(1.0),
                Check::Percentile {
                    percentile: 0.99,
                    threshold: 0.0,
                },
            ],
        )
        .unwrap();
        // The mean passes, the 99th percentile (the one bright pixel) does not.
        assert!(flip.checks[0].passed && !flip.checks[1].passed && !flip.passed);
        assert!(flip.value > 0.0 && flip.value < 0.05);
    }

    #[test]
    fn bad_input_is_refused() {
        let a = image(4, 3, |_, _| [0; 3]);
        let b = image(3, 4, |_, _| [0; 3]);
        let e = compare_images(&a, &b, Metric::Flip, &[]).unwrap_err();
        assert!(
            e.to_string().contains("4x3") && e.to_string().contains("3x4"),
            "{e}"
        );
        let pct = Check::Percentile {
            percentile: 0.5,
            threshold: 0.1,
        };
        assert!(compare_images(&a, &a, Metric::Rmse, &[pct]).is_err());
        assert!(compare_images(&a, &a, Metric::Flip, &[Check::Mean(-1.0)]).is_err());
    }
}
