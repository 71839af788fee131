//! A split figure for slides (`render --split flat,smooth,fragment|diff`): the panes side by
//! side with no gap, each the picture `gouraud render --mode M` draws at the pane's size (the
//! difference pane: |smooth − fragment| × `DIFF_SCALE` of those two pictures), and with
//! `--labels` a strip above the panes naming each, never over them.

use image::{Rgb, RgbImage};

use super::text;
use crate::scene::ShadingMode;

/// The difference pane shows |smooth − fragment| of the two 8-bit pictures times this, per
/// channel, clamped to 255 (the viewer's difference pane too): one level shows as 16.
pub const DIFF_SCALE: u16 = 16;

/// What one pane shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pane {
    /// The picture drawn in this shading mode.
    Shading(ShadingMode),
    /// |smooth − fragment| × DIFF_SCALE.
    Diff,
}

impl Pane {
    /// The name `--split` takes.
    pub fn name(self) -> &'static str {
        match self {
            Pane::Shading(mode) => crate::scene::mode_name(mode),
            Pane::Diff => "diff",
        }
    }

    /// The message (`lang`) its label in the strip is.
    pub fn label_id(self) -> &'static str {
        match self {
            Pane::Shading(ShadingMode::Flat) => "mode-flat",
            Pane::Shading(ShadingMode::Smooth) => "mode-smooth",
            Pane::Shading(ShadingMode::Fragment) => "mode-fragment",
            Pane::Diff => "mode-diff",
        }
    }

    /// The shading modes the pane's picture is made from.
    pub fn modes(self) -> &'static [ShadingMode] {
        match self {
            Pane::Shading(ShadingMode::Flat) => &[ShadingMode::Flat],
            Pane::Shading(ShadingMode::Smooth) => &[ShadingMode::Smooth],
            Pane::Shading(ShadingMode::Fragment) => &[ShadingMode::Fragment],
            Pane::Diff => &[ShadingMode::Smooth, ShadingMode::Fragment],
        }
    }
}

/// `--split`: one to four of flat, smooth, fragment, diff, comma-separated, each at most once.
pub fn parse_split(list: &str) -> Result<Vec<Pane>, String> {
    let usage = || {
        format!(
            "'{list}': expected one to four of flat, smooth, fragment, diff, separated by \
             commas, each at most once (e.g. flat,smooth,fragment)"
        )
    };
    let mut panes = Vec::new();
    for name in list.split(',') {
        let pane = match name.trim() {
            "flat" => Pane::Shading(ShadingMode::Flat),
            "smooth" => Pane::Shading(ShadingMode::Smooth),
            "fragment" => Pane::Shading(ShadingMode::Fragment),
            "diff" => Pane::Diff,
            _ => return Err(usage()),
        };
        if panes.contains(&pane) {
            return Err(usage());
        }
        panes.push(pane);
    }
    Ok(panes)
}

/// |a − b| × DIFF_SCALE per channel, clamped to 255 (same sizes).
pub fn difference(smooth: &RgbImage, fragment: &RgbImage) -> RgbImage {
    let mut out = RgbImage::new(smooth.width(), smooth.height());
    for ((o, a), b) in out.pixels_mut().zip(smooth.pixels()).zip(fragment.pixels()) {
        *o = Rgb([0, 1, 2].map(|c| (u16::from(a[c].abs_diff(b[c])) * DIFF_SCALE).min(255) as u8));
    }
    out
}

/// The labels' strip: its background and text colours.
pub const STRIP: [u8; 3] = [32, 32, 32];
/// The labels' text colour.
pub const LABEL: [u8; 3] = [255, 255, 255];

/// The strip's height for panes `height` pixels high: the text and 4 pixels above and below.
pub fn strip_height(width: u32, height: u32) -> u32 {
    text::size("", super::vectors::label_scale(width, height)).1 + 8
}

/// The panes (each the same size) side by side; with labels (one per pane), a strip above
/// them with each label centred over its pane (cut to the pane's width).
pub fn side_by_side(panes: &[RgbImage], labels: Option<&[String]>) -> RgbImage {
    let (w, h) = panes.first().map_or((0, 0), |p| p.dimensions());
    let strip = labels.map_or(0, |_| strip_height(w, h));
    let mut out = RgbImage::from_pixel(w * panes.len() as u32, h + strip, Rgb(STRIP));
    for (i, pane) in panes.iter().enumerate() {
        image::imageops::replace(&mut out, pane, i64::from(w) * i as i64, i64::from(strip));
    }
    if let Some(labels) = labels {
        let scale = super::vectors::label_scale(w, h);
        for (i, label) in labels.iter().enumerate() {
            let mut label = label.clone();
            while !label.is_empty() && text::size(&label, scale).0 > w {
                label.pop();
            }
            let mut strip_image = RgbImage::from_pixel(w, strip, Rgb(STRIP));
            let (tw, th) = text::size(&label, scale);
            text::draw(
                &mut strip_image,
                i64::from((w - tw) / 2),
                i64::from((strip - th) / 2),
                &label,
                LABEL,
                scale,
            );
            image::imageops::replace(&mut out, &strip_image, i64::from(w) * i as i64, 0);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_parse_and_are_refused_with_the_names_allowed() {
        assert_eq!(
            parse_split("flat, smooth,diff"),
            Ok(vec![
                Pane::Shading(ShadingMode::Flat),
                Pane::Shading(ShadingMode::Smooth),
                Pane::Diff
            ])
        );
        for bad in ["flat,flat", "gouraud", "", "flat,,smooth"] {
            let e = parse_split(bad).unwrap_err();
            assert!(e.contains("flat, smooth, fragment, diff"), "{e}");
        }
    }

    #[test]
    fn the_difference_is_scaled_and_clamped() {
        let a = RgbImage::from_pixel(1, 1, Rgb([10, 200, 0]));
        let b = RgbImage::from_pixel(1, 1, Rgb([11, 100, 0]));
        assert_eq!(difference(&a, &b).get_pixel(0, 0).0, [16, 255, 0]);
    }

    #[test]
    fn labels_go_in_a_strip_above_the_panes_which_keep_their_pixels() {
        let panes = [
            RgbImage::from_pixel(40, 30, Rgb([1, 2, 3])),
            RgbImage::from_pixel(40, 30, Rgb([4, 5, 6])),
        ];
        let plain = side_by_side(&panes, None);
        assert_eq!(plain.dimensions(), (80, 30));
        let labelled = side_by_side(&panes, Some(&["flat".into(), "a very long label".into()]));
        let strip = strip_height(40, 30);
        assert_eq!(labelled.dimensions(), (80, 30 + strip));
        for (x, y, p) in labelled.enumerate_pixels() {
            if y >= strip {
                assert_eq!(p, plain.get_pixel(x, y - strip));
            } else if x < 40 {
                assert!([STRIP, LABEL, text::OUTLINE].contains(&p.0));
            }
        }
        assert!(
            labelled
                .enumerate_pixels()
                .any(|(_, y, p)| y < strip && p.0 == LABEL)
        );
    }
}
