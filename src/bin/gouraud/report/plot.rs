//! The log-log plot of error against run time, one line per shading mode, one point per
//! tessellation or level of the ladder (labelled on the points): RMSE against the reference,
//! RMSE of the interior (shapes) or of the shading alone (meshes), and the FLIP mean. Text
//! needs a font (`gouraud::platform::fonts`: GOURAUD_FONT, or one of the system's); without one the plot
//! is drawn without text and report.md says so.

use std::path::Path;

use plotters::prelude::*;

use super::{MODES, Metric, ReferenceKind, Run, Setup};
use crate::Failure;
use crate::chart::{PLOT_BLUE, PLOT_GREEN, PLOT_ORANGE};

/// A chart: its measure, its caption and its y axis' description.
type Chart<'a> = (Metric, &'a str, &'a str);

/// Flat, smooth and fragment's (MODES' order).
const COLORS: [RGBColor; 3] = [PLOT_ORANGE, PLOT_BLUE, PLOT_GREEN];

/// One log-log chart of `metric` against time on `area`.
fn panel(
    area: &crate::chart::Area,
    runs: &[Run],
    metric: Metric,
    caption: &str,
    y_desc: &str,
    with_text: bool,
    labels: bool,
) -> Result<(), Box<dyn std::error::Error>> {
    let (x0, x1) = crate::chart::decade_range(runs.iter().map(|r| r.time_s));
    // An error-free run has RMSE 0, which a log axis cannot show: it sits on the floor.
    let (y0, y1) = crate::chart::decade_range(runs.iter().map(metric));
    let mut builder = ChartBuilder::on(area);
    builder.margin(20);
    if with_text {
        builder
            .caption(caption, ("sans-serif", 20))
            .x_label_area_size(45)
            .y_label_area_size(70);
    }
    let mut chart = builder.build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())?;
    if with_text {
        chart
            .configure_mesh()
            .x_desc("time per frame (s)")
            .y_desc(y_desc)
            .label_style(("sans-serif", 15))
            .draw()?;
    } else {
        // Decade grid lines only: the x axis' first, then the y axis'.
        let decades = |from: f64, to: f64| {
            std::iter::successors(Some(from), |v| Some(v * 10.0))
                .take_while(move |v| *v <= to * 1.0001)
        };
        let verticals = decades(x0, x1).map(|x| [(x, y0), (x, y1)]);
        for line in verticals.chain(decades(y0, y1).map(|y| [(x0, y), (x1, y)])) {
            chart.draw_series(LineSeries::new(line, BLACK.mix(0.2)))?;
        }
    }
    for ((_, mode), color) in MODES.iter().zip(COLORS) {
        let points: Vec<(f64, f64)> = runs
            .iter()
            .filter(|r| r.mode == *mode)
            .map(|r| (r.time_s, metric(r).max(y0)))
            .collect();
        let series = chart.draw_series(LineSeries::new(
            points.clone(),
            ShapeStyle::from(color).stroke_width(2),
        ))?;
        if with_text {
            series.label(*mode).legend(move |(x, y)| {
                PathElement::new([(x, y), (x + 20, y)], color.stroke_width(3))
            });
        }
        chart.draw_series(
            points
                .iter()
                .map(|p| Circle::new(*p, 4, ShapeStyle::from(color).filled())),
        )?;
        if with_text && labels {
            // The level beside each point, a little above and to the right.
            let names = runs
                .iter()
                .filter(|r| r.mode == *mode)
                .map(|r| &r.tessellation);
            chart.draw_series(points.iter().zip(names).map(|(p, name)| {
                EmptyElement::at(*p)
                    + Text::new(
                        name.clone(),
                        (6, -14),
                        ("sans-serif", 12).into_font().color(&color),
                    )
            }))?;
        }
    }
    if with_text {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerLeft)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .label_font(("sans-serif", 16))
            .draw()?;
    }
    Ok(())
}

/// Draws the plot to `path`: RMSE over the whole picture (left), over the interior (shapes)
/// or of the shading alone (meshes) (middle), and the FLIP mean (right); Some(note) when it
/// had to leave the text out.
pub fn error_vs_time(setup: &Setup, runs: &[Run], path: &Path) -> Result<Option<String>, Failure> {
    let with_text = crate::chart::register_font();
    let mesh = setup.reference == ReferenceKind::FullMeshPerFragment;
    crate::chart::write_plot(path, (1800, 600), |root| {
        let panels = root.split_evenly((1, 3));
        let (reference, whole) = if mesh {
            (
                "RMSE against the full mesh per fragment",
                "whole picture (outline included)",
            )
        } else {
            (
                "RMSE against the exact picture",
                "whole picture (silhouette included)",
            )
        };
        let middle: (Metric, &str) = if mesh {
            (
                |r| r.shading.map_or(r.total.rmse, |s| s.rmse),
                "shading alone (against its own level per fragment)",
            )
        } else {
            (|r| r.interior.rmse, "interior (pixels both pictures cover)")
        };
        let charts: [Chart; 3] = [
            (|r| r.total.rmse, whole, reference),
            (middle.0, middle.1, "RMSE of the shading"),
            (
                |r| r.flip_mean,
                "perceptual: FLIP mean",
                "mean FLIP against the reference",
            ),
        ];
        for (area, (metric, caption, y_desc)) in panels.iter().zip(charts) {
            // Points labelled for a ladder only: its levels are few and short ("1/16"); a
            // sphere sweep's labels would crowd.
            panel(area, runs, metric, caption, y_desc, with_text, mesh)?;
        }
        Ok(())
    })?;
    Ok((!with_text).then(|| {
        format!(
            "no font was found ({}), so the plot has no text: left RMSE of the whole picture, middle \
             RMSE of the {}, right the FLIP mean; x is time per frame, y the error, both log10 \
             with grid lines at each decade; orange flat, blue smooth, green fragment; set \
             GOURAUD_FONT to a .ttf file for labels",
            gouraud::platform::fonts::searched(),
            if mesh { "shading alone" } else { "interior" }
        )
    }))
}
