//! What the log-log plots (the report's, the sweep's) share: a font for their text (plotters'
//! ab_glyph backend takes a TrueType file found at run time, GOURAUD_FONT or one of the
//! system's, `gouraud::platform::fonts`, so that no system font library is linked) and the
//! whole decades around the values.

use plotters::style::FontStyle;

/// Registers a TrueType font as plotters' "sans-serif" (once per process): the first of
/// `gouraud::platform::fonts::candidates` that reads and parses. False when none does, and
/// the caller draws without text (saying why with `platform::fonts::searched`).
pub fn register_font() -> bool {
    static REGISTERED: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *REGISTERED.get_or_init(|| {
        for path in gouraud::platform::fonts::candidates() {
            if let Ok(bytes) = std::fs::read(&path) {
                // plotters keeps the font for the life of the process.
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                if plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok() {
                    return true;
                }
            }
        }
        false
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
