//! What the log-log plots (the report's, the sweep's) share: their series' colours, a font for
//! their text (plotters' ab_glyph backend takes a TrueType file found at run time,
//! GOURAUD_FONT or one of the system's, `gouraud::platform::fonts`, so that no system font
//! library is linked) and the whole decades around the values.

use std::path::Path;

use plotters::prelude::{BitMapBackend, DrawingArea, IntoDrawingArea, RGBColor, WHITE};
use plotters::style::FontStyle;

/// The colours of the plots' series.
pub const PLOT_BLUE: RGBColor = RGBColor(44, 123, 182);
pub const PLOT_ORANGE: RGBColor = RGBColor(214, 96, 39);
pub const PLOT_GREEN: RGBColor = RGBColor(26, 152, 80);

/// A plot's whole picture, to split into charts.
pub type Area<'a> = DrawingArea<BitMapBackend<'a>, plotters::coord::Shift>;

/// Draws a plot of `size` pixels on white with `draw` and writes it to `path` as a PNG.
pub fn write_plot(
    path: &Path,
    (w, h): (u32, u32),
    draw: impl FnOnce(&Area) -> Result<(), Box<dyn std::error::Error>>,
) -> anyhow::Result<()> {
    let mut buffer = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
        root.fill(&WHITE)
            .map_err(Into::into)
            .and_then(|()| draw(&root))
            .and_then(|()| Ok(root.present()?))
            .map_err(|e| anyhow::anyhow!("{}: cannot draw the plot: {e}", path.display()))?;
    }
    let image = gouraud::render::RgbImage::from_raw(w, h, buffer).expect("3 bytes per pixel");
    Ok(gouraud::output::write_png(&image, path)?)
}

/// Registers a TrueType font as plotters' "sans-serif" (once per process): the first of
/// `gouraud::platform::fonts::candidates` that reads and parses. False when none does, and
/// the caller draws without text (saying why with `platform::fonts::searched`).
pub fn register_font() -> bool {
    static REGISTERED: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *REGISTERED.get_or_init(|| {
        gouraud::platform::fonts::candidates()
            .into_iter()
            .any(|path| {
                std::fs::read(&path).is_ok_and(|bytes| {
                    // plotters keeps the font for the life of the process.
                    let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                    plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok()
                })
            })
    })
}

/// The whole decades around `values` (their positive, finite ones): an axis range for a log
/// scale; 1e-3..1 when there is none.
pub fn decade_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return (1e-3, 1.0);
    }
    let (a, b) = (lo.log10().floor(), hi.log10().ceil());
    (10f64.powf(a), 10f64.powf(b.max(a + 1.0)))
}

#[cfg(test)]
mod tests {
    #[test]
    fn decades_around_the_values() {
        assert_eq!(super::decade_range([0.02, 0.5].into_iter()), (0.01, 1.0));
        assert_eq!(super::decade_range([3.0].into_iter()), (1.0, 10.0));
        assert_eq!(
            super::decade_range([0.0, f64::NAN].into_iter()),
            (1e-3, 1.0)
        );
    }
}
