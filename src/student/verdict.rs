//! The student's pictures against the lecture's, pass by pass (ambient; ambient and diffuse;
//! all three terms), within the tolerance gouraud's own shader meets against its f64
//! reference (docs/accuracy.md): every pixel within one 8-bit level, except at most 0.25%
//! of them.

use crate::reference;
use crate::render::RgbImage;

use super::scenes::TERMS;

/// Levels (of 255) a pixel may differ by.
pub const TOLERANCE_LEVELS: u8 = 1;
/// Share of the pixels that may differ by more (where float32 rounding moves a silhouette
/// or a steep gradient).
pub const TOLERANCE_SHARE: f64 = 0.0025;

/// The tolerance, for a reader.
pub fn tolerance_text() -> String {
    format!(
        "every pixel within {TOLERANCE_LEVELS} level of 255, except at most {}% of them (what \
         gouraud's own shader meets against its f64 reference, docs/accuracy.md)",
        TOLERANCE_SHARE * 100.0
    )
}

/// One pass compared.
#[derive(Clone, Debug, PartialEq)]
pub struct PassResult {
    /// The term the pass adds.
    pub term: &'static str,
    /// The largest channel difference, 0..=255.
    pub max_diff: u8,
    /// The share of pixels beyond `TOLERANCE_LEVELS`.
    pub beyond: f64,
    /// Few enough pixels beyond the tolerance (`TOLERANCE_SHARE`).
    pub within: bool,
}

/// Compares one pass.
pub fn compare_pass(term: &'static str, lecture: &RgbImage, yours: &RgbImage) -> PassResult {
    let stats = reference::compare(yours, lecture, None);
    let max_diff = (stats.max_err * 255.0).round() as u8;
    let beyond = beyond_share(lecture, yours);
    PassResult {
        term,
        max_diff,
        beyond,
        within: beyond <= TOLERANCE_SHARE,
    }
}

fn beyond_share(a: &RgbImage, b: &RgbImage) -> f64 {
    let pixels = a.as_raw().chunks_exact(3).zip(b.as_raw().chunks_exact(3));
    let all = pixels.len();
    let n = pixels
        .filter(|(pa, pb)| (0..3).any(|c| pa[c].abs_diff(pb[c]) > TOLERANCE_LEVELS))
        .count();
    n as f64 / all.max(1) as f64
}

/// What a term's pass says.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TermStatus {
    /// Within the tolerance.
    Ok,
    /// Beyond it.
    Differs,
    /// The scene leaves the term out (shading.terms): nothing of it to check.
    Unused,
}

impl TermStatus {
    /// Its name in the text and JSON.
    pub fn name(self) -> &'static str {
        match self {
            TermStatus::Ok => "ok",
            TermStatus::Differs => "differs",
            TermStatus::Unused => "unused",
        }
    }
}

/// The pixel that differs most (the first in reading order among equals).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Worst {
    /// (x, y), row 0 at the top.
    pub pixel: (u32, u32),
    /// The student's picture there.
    pub yours: [u8; 3],
    /// The lecture's picture there.
    pub lecture: [u8; 3],
}

/// The pixel where `yours` differs most from `lecture`.
pub fn worst_pixel(lecture: &RgbImage, yours: &RgbImage) -> Worst {
    let mut best = (0u8, (0u32, 0u32));
    for (x, y, p) in yours.enumerate_pixels() {
        let q = lecture.get_pixel(x, y);
        let d = (0..3).map(|c| p[c].abs_diff(q[c])).max().unwrap_or(0);
        if d > best.0 {
            best = (d, (x, y));
        }
    }
    let (x, y) = best.1;
    Worst {
        pixel: (x, y),
        yours: yours.get_pixel(x, y).0,
        lecture: lecture.get_pixel(x, y).0,
    }
}

/// A scene's verdict.
#[derive(Clone, Debug)]
pub struct SceneVerdict {
    /// The scene's name.
    pub scene: String,
    /// No pass differs.
    pub pass: bool,
    /// Of the full picture (the last pass).
    pub max_diff: u8,
    /// FLIP's mean over the full picture.
    pub flip_mean: f64,
    /// ambient, diffuse, specular.
    pub terms: [(&'static str, TermStatus); 3],
    /// The first term whose pass differs.
    pub first_difference: Option<&'static str>,
    /// The pixel that differs most in the full picture.
    pub worst: Worst,
    /// Every pass, in order: ambient, + diffuse, + specular.
    pub passes: Vec<PassResult>,
}

/// The verdict of a scene from its passes' pictures: `(term, lecture, yours)` in order, the
/// last the scene itself.
pub fn scene_verdict(
    scene: &str,
    pictures: &[(&'static str, &RgbImage, &RgbImage)],
) -> SceneVerdict {
    let passes: Vec<PassResult> = pictures
        .iter()
        .map(|(term, lecture, yours)| compare_pass(term, lecture, yours))
        .collect();
    let terms = TERMS.map(|t| {
        let status = match passes.iter().find(|p| p.term == t) {
            None => TermStatus::Unused,
            Some(p) if p.within => TermStatus::Ok,
            Some(_) => TermStatus::Differs,
        };
        (t, status)
    });
    let first_difference = passes.iter().find(|p| !p.within).map(|p| p.term);
    let (lecture, yours) = pictures
        .last()
        .map(|(_, l, y)| (*l, *y))
        .expect("a scene has at least one pass");
    SceneVerdict {
        scene: scene.to_string(),
        pass: first_difference.is_none(),
        max_diff: passes.last().map_or(0, |p| p.max_diff),
        flip_mean: reference::flip(lecture, yours).mean(),
        terms,
        first_difference,
        worst: worst_pixel(lecture, yours),
        passes,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tolerance_allows_one_level_everywhere_and_more_on_a_quarter_percent() {
        let lecture = RgbImage::from_pixel(20, 20, image::Rgb([100, 100, 100]));
        let mut yours = RgbImage::from_pixel(20, 20, image::Rgb([101, 99, 100]));
        assert!(compare_pass("ambient", &lecture, &yours).within);
        // 1 pixel of 400 is 0.25%: still within; 2 are not.
        yours.put_pixel(3, 4, image::Rgb([200, 100, 100]));
        let p = compare_pass("ambient", &lecture, &yours);
        assert!(p.within && p.max_diff == 100, "{p:?}");
        yours.put_pixel(5, 6, image::Rgb([100, 100, 140]));
        assert!(!compare_pass("ambient", &lecture, &yours).within);
        let w = worst_pixel(&lecture, &yours);
        assert_eq!(
            (w.pixel, w.yours, w.lecture),
            ((3, 4), [200, 100, 100], [100, 100, 100])
        );
    }

    #[test]
    fn the_verdict_names_the_first_pass_that_differs() {
        let a = RgbImage::from_pixel(8, 8, image::Rgb([10, 10, 10]));
        let b = RgbImage::from_pixel(8, 8, image::Rgb([50, 10, 10]));
        let v = scene_verdict("s", &[("ambient", &a, &a), ("specular", &a, &b)]);
        assert!(!v.pass);
        assert_eq!(v.first_difference, Some("specular"));
        assert_eq!(
            v.terms,
            [
                ("ambient", TermStatus::Ok),
                ("diffuse", TermStatus::Unused),
                ("specular", TermStatus::Differs)
            ]
        );
        assert_eq!(v.max_diff, 40);
    }
}
