//! The flags people bring from model viewers (f3d's names where they fit): the camera of a
//! bare model's default scene (`--up`, `--azimuth`, `--elevation`, `--zoom`, `--fit`,
//! `--margin`), the background (`--background`, `--transparent`) and anti-aliasing
//! (`--msaa`). Each value is checked by clap's parser, so a bad one exits 2 naming its flag.

use glam::DVec3;
use gouraud::scene::{DEFAULT_MARGIN, Fit, Framing, Scene, UpAxis};
use gouraud::vk::{Gpu, OffscreenTarget};

use crate::{Failure, bad_input};

/// The camera of a bare model's default scene (docs/scene-format.md, "A bare model").
#[derive(clap::Args, Clone, Debug, Default)]
pub struct CameraArgs {
    /// A bare model: the model's axis that points up in the picture (scans and CAD are often
    /// z-up); it is seen from +z with y up, from -y with z up (Blender's front view).
    #[arg(long, value_name = "x|y|z|-x|-y|-z", value_parser = parse_up, allow_hyphen_values = true)]
    up: Option<UpAxis>,
    /// A bare model: degrees about the up axis from the front, positive towards the right.
    #[arg(long, value_name = "DEG", value_parser = number, allow_hyphen_values = true)]
    azimuth: Option<f64>,
    /// A bare model: degrees above the horizontal, between -90 and 90 (default atan(1/4),
    /// about 14: a little above).
    #[arg(long, value_name = "DEG", value_parser = parse_elevation, allow_hyphen_values = true)]
    elevation: Option<f64>,
    /// A bare model: the camera's distance divided by F (2: twice as close), after the fit.
    #[arg(long, value_name = "F", value_parser = parse_zoom, allow_hyphen_values = true)]
    zoom: Option<f64>,
    /// A bare model: fit its bounding sphere to the view's height (the default: the same
    /// size from every direction), or its bounding box as the camera sees it to the view's
    /// width or height, whichever is reached first (f3d's framing: the picture filled).
    #[arg(long, value_name = "sphere|box")]
    fit: Option<FitArg>,
    /// A bare model: the fraction of the view left free on each side by the fit, in
    /// [0, 0.5) (default 0.05).
    #[arg(long, value_name = "M", value_parser = parse_margin, allow_hyphen_values = true)]
    margin: Option<f64>,
    /// The background colour: R,G,B each in 0..1 (as the scene file's [output] background),
    /// or #rrggbb.
    #[arg(long, value_name = "R,G,B|#rrggbb", value_parser = parse_background)]
    background: Option<DVec3>,
}

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum FitArg {
    Sphere,
    Box,
}

impl CameraArgs {
    /// The framing asked for, None where no camera flag was given (the scene's camera stays
    /// as it is, bit for bit).
    fn framing(&self) -> Option<(Framing, &'static str)> {
        let named = [
            (self.up.is_some(), "--up"),
            (self.azimuth.is_some(), "--azimuth"),
            (self.elevation.is_some(), "--elevation"),
            (self.zoom.is_some(), "--zoom"),
            (self.fit.is_some(), "--fit"),
            (self.margin.is_some(), "--margin"),
        ];
        let (_, first) = named.into_iter().find(|(given, _)| *given)?;
        Some((
            Framing {
                up: self.up.unwrap_or(UpAxis::Y),
                azimuth_deg: self.azimuth.unwrap_or(0.0),
                elevation_deg: self.elevation,
                fit: match self.fit {
                    Some(FitArg::Box) => Fit::Box,
                    Some(FitArg::Sphere) | None => Fit::Sphere,
                },
                margin: self.margin.unwrap_or(DEFAULT_MARGIN),
                zoom: self.zoom.unwrap_or(1.0),
            },
            first,
        ))
    }

    /// Applies the flags to `scene` (its output size final): the camera where the scene is a
    /// bare model's, whose drawn positions lie in `bounds`; a camera flag on a scene file is
    /// refused (its [camera] says where the camera is).
    pub fn apply(&self, scene: &mut Scene, bounds: Option<(DVec3, DVec3)>) -> Result<(), Failure> {
        if let Some(colour) = self.background {
            scene.output.background = colour;
        }
        let Some((framing, flag)) = self.framing() else {
            return Ok(());
        };
        let Some((lo, hi)) = bounds else {
            return Err(bad_input(format!(
                "{flag}: frames a bare model (MODEL.obj, .ply, .stl, .gltf, .glb); a scene \
                 file's [camera] says where its camera is"
            )));
        };
        gouraud::scene::frame(scene, lo, hi, &framing);
        Ok(())
    }
}

/// `--transparent` and `--msaa`: how the picture is made (`render` only).
#[derive(clap::Args, Clone, Debug, Default)]
pub struct PictureArgs {
    /// Write an RGBA PNG whose background has alpha 0 (surfaces alpha 255; with --msaa, the
    /// edges' alpha is their coverage), for slides over any colour.
    #[arg(long, conflicts_with_all = ["background", "turntable", "decompose"])]
    pub transparent: bool,
    /// Anti-aliasing: N samples per pixel (1, 2, 4 or 8; default 1, off: the lecture's
    /// pixels are exact at each pixel centre). Refused where the device lacks the count.
    #[arg(long, value_name = "N", value_parser = parse_msaa, conflicts_with_all = ["turntable", "decompose"])]
    pub msaa: Option<u32>,
}

impl PictureArgs {
    /// The samples per pixel, checked against what the device supports.
    pub fn samples(&self, gpu: &Gpu) -> Result<u32, Failure> {
        let samples = self.msaa.unwrap_or(1);
        let supported = OffscreenTarget::sample_count_list(gpu);
        if supported.contains(&samples) {
            Ok(samples)
        } else {
            Err(bad_input(format!(
                "--msaa {samples}: the device {} supports {} samples per pixel (its \
                 framebuffer colour and depth sample counts)",
                gpu.info().name,
                crate::joined(supported, ", ")
            )))
        }
    }
}

fn parse_up(s: &str) -> Result<UpAxis, String> {
    Ok(match s.trim().to_ascii_lowercase().as_str() {
        "x" | "+x" => UpAxis::X,
        "y" | "+y" => UpAxis::Y,
        "z" | "+z" => UpAxis::Z,
        "-x" => UpAxis::NegX,
        "-y" => UpAxis::NegY,
        "-z" => UpAxis::NegZ,
        _ => return Err("expected x, y, z, -x, -y or -z".to_string()),
    })
}

fn number(s: &str) -> Result<f64, String> {
    let v = s.trim().parse::<f64>().ok().filter(|v| v.is_finite());
    v.ok_or_else(|| "expected a finite number".to_string())
}

/// A finite number that `ok` accepts; `range` says which otherwise.
fn number_where(s: &str, ok: impl Fn(f64) -> bool, range: &str) -> Result<f64, String> {
    let v = number(s)?;
    if ok(v) { Ok(v) } else { Err(range.to_string()) }
}

fn parse_elevation(s: &str) -> Result<f64, String> {
    let range = "must lie strictly between -90 and 90 (straight above or below, the picture \
                 has no up direction)";
    number_where(s, |v| v.abs() < 90.0, range)
}

fn parse_zoom(s: &str) -> Result<f64, String> {
    let range = "must be above 0 (and at most 1e6)";
    number_where(s, |v| v > 0.0 && v <= 1e6, range)
}

fn parse_margin(s: &str) -> Result<f64, String> {
    let range = "must be in [0, 0.5): the fraction of the view left free on each side";
    number_where(s, |v| (0.0..0.5).contains(&v), range)
}

fn parse_msaa(s: &str) -> Result<u32, String> {
    match s.trim() {
        n @ ("1" | "2" | "4" | "8") => Ok(n.parse().expect("a digit")),
        _ => Err("expected 1, 2, 4 or 8 samples per pixel".to_string()),
    }
}

/// `R,G,B` (each 0..1) or `#rrggbb`.
fn parse_background(s: &str) -> Result<DVec3, String> {
    let s = s.trim();
    if let Some(hex) = s.strip_prefix('#') {
        let byte = |i: usize| {
            hex.get(i..i + 2)
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .map(|b| f64::from(b) / 255.0)
        };
        return match (hex.len(), byte(0), byte(2), byte(4)) {
            (6, Some(r), Some(g), Some(b)) => Ok(DVec3::new(r, g, b)),
            _ => Err("expected #rrggbb, six hexadecimal digits".to_string()),
        };
    }
    let channel = |p: &str| p.trim().parse().ok().filter(|v| (0.0..=1.0).contains(v));
    let rgb: Option<Vec<f64>> = s.split(',').map(channel).collect();
    match rgb.as_deref() {
        Some(&[r, g, b]) => Ok(DVec3::new(r, g, b)),
        _ => Err("expected R,G,B, each in 0..1 (or #rrggbb for bytes)".to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn backgrounds_read_as_people_write_them() {
        assert_eq!(
            parse_background("#ff8000").unwrap(),
            DVec3::new(1.0, 128.0 / 255.0, 0.0)
        );
        assert_eq!(
            parse_background("0.5, 0, 1").unwrap(),
            DVec3::new(0.5, 0.0, 1.0)
        );
        for bad in ["255,128,0", "#ff80", "#gg0000", "1,2", "0,0,0,0", "nan,0,0"] {
            assert!(parse_background(bad).is_err(), "{bad}");
        }
    }
}
