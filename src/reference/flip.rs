//! FLIP (LDR-FLIP: Andersson et al., "FLIP: A Difference Evaluator for Alternating Images",
//! 2020), the perceptual difference renderers compare pictures with, through the `nv-flip`
//! crate: NVIDIA's own C++ code, compiled by cc. 8-bit sRGB inputs; the observer at 67 pixels
//! per degree (0.7 m from a 0.7 m wide 4K screen, FLIP's default). `tests/flip.rs` checks the
//! means against the Python reference (`flip-evaluator`).

use crate::render::RgbImage;

/// FLIP's default observer: pixels per degree of visual angle.
pub const PIXELS_PER_DEGREE: f32 = nv_flip::DEFAULT_PIXELS_PER_DEGREE;

/// The per-pixel FLIP error of a test picture against a reference, each in [0, 1].
#[derive(Clone, Debug, PartialEq)]
pub struct FlipMap {
    /// Pixels across.
    pub width: u32,
    /// Pixels down.
    pub height: u32,
    /// Row by row from the top: FLIP at each pixel.
    pub values: Vec<f32>,
}

/// FLIP of `test` against `reference` (same size: the caller checks).
pub fn flip(reference: &RgbImage, test: &RgbImage) -> FlipMap {
    assert_eq!(
        reference.dimensions(),
        test.dimensions(),
        "FLIP compares pictures of the same size"
    );
    let (w, h) = reference.dimensions();
    let map = nv_flip::flip(
        nv_flip::FlipImageRgb8::with_data(w, h, reference.as_raw()),
        nv_flip::FlipImageRgb8::with_data(w, h, test.as_raw()),
        PIXELS_PER_DEGREE,
    );
    FlipMap {
        width: w,
        height: h,
        values: map.to_vec(),
    }
}

impl FlipMap {
    /// The mean error: FLIP's single-number summary (its authors' recommendation).
    pub fn mean(&self) -> f64 {
        if self.values.is_empty() {
            return 0.0;
        }
        self.values.iter().map(|&v| f64::from(v)).sum::<f64>() / self.values.len() as f64
    }

    /// FLIP's weighted percentile (its pool's `getPercentile(p, true)`, as wgpu's image tests
    /// use it): the smallest error e such that the errors up to e sum to more than p times the
    /// total error. 0 for an error-free map.
    pub fn weighted_percentile(&self, p: f64) -> f64 {
        let mut sorted: Vec<f64> = self.values.iter().map(|&v| f64::from(v)).collect();
        sorted.sort_by(f64::total_cmp);
        let total: f64 = sorted.iter().sum();
        let mut running = 0.0;
        for v in &sorted {
            running += v;
            if running > p * total {
                return *v;
            }
        }
        0.0
    }

    /// The map in FLIP's magma colours (black: none, through purple and orange to pale yellow
    /// at 1), as FLIP's own tools show it.
    pub fn heat_map(&self) -> RgbImage {
        let map = nv_flip::FlipImageFloat::with_data(self.width, self.height, &self.values);
        let colours = map.apply_color_lut(&nv_flip::magma_lut());
        RgbImage::from_raw(self.width, self.height, colours.to_vec()).expect("3 bytes per pixel")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn uniform(w: u32, h: u32, c: [u8; 3]) -> RgbImage {
        RgbImage::from_pixel(w, h, image::Rgb(c))
    }

    #[test]
    fn identical_pictures_have_no_error() {
        let a = uniform(16, 8, [40, 90, 200]);
        let m = flip(&a, &a);
        assert_eq!(m.values.len(), 128);
        assert_eq!(m.mean(), 0.0);
        assert_eq!(m.weighted_percentile(0.99), 0.0);
        assert!(
            m.heat_map()
                .pixels()
                .all(|p| p.0 == m.heat_map().get_pixel(0, 0).0)
        );
    }

    #[test]
    fn black_against_white_is_the_largest_error() {
        // Uniform fields: no edges, only colour difference, which FLIP maps to ~1 for black
        // against white.
        let m = flip(&uniform(8, 8, [0, 0, 0]), &uniform(8, 8, [255, 255, 255]));
        assert!(m.mean() > 0.9, "{}", m.mean());
        let small = flip(
            &uniform(8, 8, [100, 100, 100]),
            &uniform(8, 8, [102, 100, 100]),
        );
        assert!(
            small.mean() < 0.05 && small.mean() > 0.0,
            "{}",
            small.mean()
        );
    }

    #[test]
    fn weighted_percentile_by_hand() {
        // Errors 0, 0.1, 0.2, 0.7 (total 1): the running sums 0, 0.1, 0.3, 1.0 pass 0.25 at
        // 0.2 and 0.5 at 0.7.
        let m = FlipMap {
            width: 4,
            height: 1,
            values: vec![0.7, 0.0, 0.2, 0.1],
        };
        assert_eq!(m.weighted_percentile(0.25), 0.2f32 as f64);
        assert_eq!(m.weighted_percentile(0.5), 0.7f32 as f64);
        assert!((m.mean() - 0.25).abs() < 1e-7);
    }
}
