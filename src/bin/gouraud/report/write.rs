//! report.md: the tables and what they say.

use std::fmt::Write as _;
use std::path::Path;

use super::{MODES, Metric, ReferenceKind, Run, Setup};
use crate::Failure;

fn levels(x: f64) -> String {
    format!("{:.1}", x * 255.0)
}

fn psnr(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.1}")
    } else {
        "∞".to_string()
    }
}

fn pct(x: f64) -> String {
    format!("{:.2}", x * 100.0)
}

/// The cheapest run of `mode` (by time) whose `metric` is at most `target`.
fn cheapest<'a>(runs: &'a [Run], mode: &str, metric: Metric, target: f64) -> Option<&'a Run> {
    runs.iter()
        .filter(|r| r.mode == mode && metric(r) <= target)
        .min_by(|a, b| a.time_s.total_cmp(&b.time_s))
}

/// Runs timed on more than one device (a merge of shards with --allow-devices).
fn several_devices(runs: &[Run]) -> bool {
    runs.iter().any(|r| r.device != runs[0].device)
}

fn header(out: &mut String, setup: &Setup, runs: &[Run], plot_note: Option<&str>) {
    let time_source = if setup.timestamps {
        "GPU timestamps around the render pass (clear and draws), median"
    } else {
        "wall clock of submit-to-fence (the device has no timestamps), median"
    };
    let _ = writeln!(out, "# gouraud report: error against run time\n");
    let _ = writeln!(out, "- scene: `{}`", setup.scene);
    if several_devices(runs) {
        let _ = writeln!(
            out,
            "- devices: {} (merged shards; each time is labelled with the device that \
             measured it, and times from different devices are not comparable)",
            setup.device
        );
    } else {
        let _ = writeln!(out, "- device: {}", setup.device);
    }
    let _ = writeln!(
        out,
        "- image: {}x{}; {} timed frames per run after one warm-up{}",
        setup.width,
        setup.height,
        setup.frames,
        if setup.quick { " (--quick)" } else { "" }
    );
    let _ = writeln!(out, "- time: {time_source}");
    match setup.reference {
        ReferenceKind::Exact => {
            let _ = writeln!(
                out,
                "- reference: the exact picture (each pixel centre ray-cast to the true \
                 surface, exact normal, same model, clamp and 8-bit rounding); interior: only \
                 the pixels that both the exact surface and the tessellation cover (the \
                 shading without the silhouette){}",
                setup
                    .peak
                    .map(|(x, y)| format!("; peak: at the highlight's peak (pixel {x}, {y})"))
                    .unwrap_or_else(|| " (the scene has no highlight)".to_string())
            );
        }
        ReferenceKind::FullMeshPerFragment => {
            let _ = writeln!(
                out,
                "- reference: a mesh has no exact surface, so the reference is the \
                 full-resolution scene shaded per fragment by the f64 pipeline (computed \
                 once). The ladder simplifies each mesh (meshoptimizer, attribute-aware) to \
                 1/64, 1/16, 1/4 and 1/2 of its triangles. `shading`: the run against its own \
                 level's geometry shaded per fragment in f64, the error of the shading mode \
                 alone; `geometry`: that per-fragment picture against the reference, what the \
                 ladder removed (the same for every mode); interior: only the pixels that both \
                 the reference and the level cover"
            );
        }
    }
    for note in &setup.notes {
        let _ = writeln!(out, "- {note}");
    }
    let _ = writeln!(
        out,
        "- error: in 8-bit levels (of 255) for max and peak, full scale for RMSE; `>1`, `>8`: \
         share of pixels (%) off by more than 1 and 8 levels; FLIP: the mean of NVIDIA's FLIP \
         (a perceptual difference: 0 none, 1 black against white; 67 pixels per degree)"
    );
    let _ = writeln!(
        out,
        "- split: `discr.` is the f64 pipeline (same triangles, same rules, sub-pixel grid of \
         {} bits) against the reference; `f32` the renderer against the f64 pipeline\n",
        setup.subpixel_bits
    );
    let note = plot_note.map(|n| format!(" ({n})")).unwrap_or_default();
    let _ = writeln!(out, "![error against time](error_vs_time.png){note}\n");
}

fn mode_tables(out: &mut String, setup: &Setup, runs: &[Run]) {
    let devices = several_devices(runs);
    let mesh = setup.reference == ReferenceKind::FullMeshPerFragment;
    for (_, mode) in MODES {
        let _ = writeln!(out, "## {mode}\n");
        let first = if mesh { "level" } else { "tessellation" };
        let middle = if mesh {
            "interior RMSE | shading RMSE | shading max | geometry RMSE"
        } else {
            "peak | interior RMSE | interior max | discr. RMSE"
        };
        let device = if devices { " device |" } else { "" };
        let _ = writeln!(
            out,
            "| {first} | triangles | time (ms) |{device} RMSE | FLIP | max | PSNR (dB) | >1 (%) | >8 (%) | {middle} | f32 RMSE | f32 max | heat maps |"
        );
        let _ = writeln!(
            out,
            "|---|---:|---:|{}---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|",
            if devices { "---|" } else { "" }
        );
        for r in runs.iter().filter(|r| r.mode == mode) {
            let middle = if mesh {
                let shading = r.shading.unwrap_or(r.total);
                let geometry = r.geometry.unwrap_or(r.total);
                format!(
                    "{:.5} | {:.5} | {} | {:.5}",
                    r.interior.rmse,
                    shading.rmse,
                    levels(shading.max_err),
                    geometry.rmse
                )
            } else {
                format!(
                    "{} | {:.5} | {} | {:.5}",
                    r.total.peak_err.map_or("-".to_string(), levels),
                    r.interior.rmse,
                    levels(r.interior.max_err),
                    r.discretisation.rmse
                )
            };
            let device = devices.then(|| format!(" {} |", r.device));
            let device = device.unwrap_or_default();
            let _ = writeln!(
                out,
                "| {} | {} | {:.3} |{device} {:.5} | {:.4} | {} | {} | {} | {} | {middle} | {:.6} | {} | [levels]({}) [FLIP]({}) |",
                r.tessellation,
                r.triangles,
                r.time_s * 1e3,
                r.total.rmse,
                r.flip_mean,
                levels(r.total.max_err),
                psnr(r.total.psnr),
                pct(r.total.over_1),
                pct(r.total.over_8),
                r.float32.rmse,
                levels(r.float32.max_err),
                r.heat_map,
                r.flip_map
            );
        }
        let _ = writeln!(out);
    }
}

fn better_buy(out: &mut String, setup: &Setup, runs: &[Run]) {
    let _ = writeln!(out, "## The better buy\n");
    let _ = writeln!(
        out,
        "The cheapest run of each mode that reaches an error target (time in ms, with its \
         {}); `-`: no run of the sweep reaches it.\n",
        if setup.reference == ReferenceKind::Exact {
            "tessellation"
        } else {
            "level"
        }
    );
    let _ = writeln!(out, "| target | flat | smooth | fragment | best |");
    let _ = writeln!(out, "|---|---|---|---|---|");
    let mut measures: Vec<(&str, Metric, &[f64])> = vec![
        ("RMSE", |r| r.total.rmse, &[0.02, 0.01, 0.005, 0.002, 0.001]),
        ("interior RMSE", |r| r.interior.rmse, &[0.005, 0.001]),
        ("FLIP", |r| r.flip_mean, &[0.1, 0.05, 0.02, 0.01]),
    ];
    if setup.reference == ReferenceKind::FullMeshPerFragment {
        let shading: Metric = |r| r.shading.map_or(f64::INFINITY, |s| s.rmse);
        measures.push(("shading RMSE", shading, &[0.005, 0.001]));
    }
    let mut targets: Vec<(String, Metric, f64)> = measures
        .into_iter()
        .flat_map(|(name, metric, bounds)| {
            bounds
                .iter()
                .map(move |&b| (format!("{name} <= {b}"), metric, b))
        })
        .collect();
    if setup.peak.is_some() {
        let peak: Metric = |r| r.total.peak_err.unwrap_or(f64::INFINITY);
        for (name, levels) in [("peak <= 8 levels", 8.0), ("peak <= 1 level", 1.0)] {
            targets.push((name.to_string(), peak, levels / 255.0));
        }
    }
    for (name, metric, target) in targets {
        let cells = MODES.map(|(_, m)| cheapest(runs, m, metric, target));
        let best = cells
            .iter()
            .flatten()
            .min_by(|a, b| a.time_s.total_cmp(&b.time_s))
            .map_or("-", |r| r.mode.as_str());
        let [flat, smooth, fragment] = cells.map(|r| match r {
            Some(r) => format!("{:.3} ({})", r.time_s * 1e3, r.tessellation),
            None => "-".to_string(),
        });
        let _ = writeln!(out, "| {name} | {flat} | {smooth} | {fragment} | {best} |");
    }
    let _ = writeln!(out);
}

pub fn markdown(
    setup: &Setup,
    runs: &[Run],
    plot_note: Option<&str>,
    path: &Path,
) -> Result<(), Failure> {
    let mut out = String::new();
    header(&mut out, setup, runs, plot_note);
    mode_tables(&mut out, setup, runs);
    better_buy(&mut out, setup, runs);
    let closing = match setup.reference {
        ReferenceKind::Exact => {
            "The error floor of every mode on a sphere is its silhouette: the tessellated \
             sphere is inscribed in the true one, so a ring of pixels is background in one \
             picture and surface in the other; it shrinks with the tessellation, whatever the \
             shading (the interior columns leave it out). A plane's outline is exact at any \
             tessellation."
        }
        ReferenceKind::FullMeshPerFragment => {
            "The geometry column is a floor that no shading mode lowers: it is what \
             simplification removed (the outline and the shape of the surface), and only \
             more triangles restore it; the shading columns measure what each mode does \
             with the triangles it has. At the full level the geometry is the reference's, \
             so fragment's error there is float32 alone."
        }
    };
    let _ = writeln!(out, "{closing}");
    Ok(gouraud::output::write_atomic(path, out.as_bytes())?)
}
