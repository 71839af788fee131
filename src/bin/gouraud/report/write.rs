//! report.json (one record per run) and report.md (the tables and what they say).

use std::fmt::Write as _;
use std::path::Path;

use gouraud::reference::ErrorStats;

use super::{MODES, Run, Setup, write_atomic};
use crate::Failure;

/// A finite number, or null (JSON has no infinity: an error-free run's PSNR).
fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x:e}")
    } else {
        "null".to_string()
    }
}

fn text(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn stats_json(s: &ErrorStats) -> String {
    format!(
        "{{\"rmse\": {}, \"max_err\": {}, \"psnr\": {}, \"over_1\": {}, \"over_8\": {}, \"peak_err\": {}}}",
        num(s.rmse),
        num(s.max_err),
        num(s.psnr),
        num(s.over_1),
        num(s.over_8),
        s.peak_err.map(num).unwrap_or_else(|| "null".to_string())
    )
}

pub fn json(setup: &Setup, runs: &[Run], path: &Path) -> Result<(), Failure> {
    let mut out = String::new();
    let _ = writeln!(out, "{{");
    let _ = writeln!(out, "  \"scene\": {},", text(&setup.scene));
    let _ = writeln!(out, "  \"device\": {},", text(&setup.device));
    let _ = writeln!(out, "  \"width\": {},", setup.width);
    let _ = writeln!(out, "  \"height\": {},", setup.height);
    let _ = writeln!(out, "  \"frames\": {},", setup.frames);
    let _ = writeln!(
        out,
        "  \"time_source\": {},",
        text(if setup.timestamps {
            "gpu timestamps"
        } else {
            "wall clock"
        })
    );
    let _ = writeln!(
        out,
        "  \"highlight_peak\": {},",
        setup
            .peak
            .map(|(x, y)| format!("[{x}, {y}]"))
            .unwrap_or_else(|| "null".to_string())
    );
    let _ = writeln!(out, "  \"runs\": [");
    for (i, r) in runs.iter().enumerate() {
        let _ = write!(
            out,
            "    {{\"mode\": {}, \"level\": {}, \"tessellation\": {}, \"triangles\": {}, \
             \"vertices\": {}, \"time_s\": {}, \"gpu_time_s\": {}, \"wall_time_s\": {}, \
             \"rmse\": {}, \"max_err\": {}, \"psnr\": {}, \"over_1\": {}, \"over_8\": {}, \
             \"peak_err\": {}, \"interior\": {}, \"discretisation\": {}, \"float32\": {}, \
             \"heat_map\": {}, \"image\": {}}}",
            text(r.mode),
            r.level,
            text(&r.tessellation),
            r.triangles,
            r.vertices,
            num(r.time_s),
            r.gpu_time_s.map(num).unwrap_or_else(|| "null".to_string()),
            num(r.wall_time_s),
            num(r.total.rmse),
            num(r.total.max_err),
            num(r.total.psnr),
            num(r.total.over_1),
            num(r.total.over_8),
            r.total
                .peak_err
                .map(num)
                .unwrap_or_else(|| "null".to_string()),
            stats_json(&r.interior),
            stats_json(&r.discretisation),
            stats_json(&r.float32),
            text(&r.heat_map),
            text(&r.image),
        );
        let _ = writeln!(out, "{}", if i + 1 < runs.len() { "," } else { "" });
    }
    let _ = writeln!(out, "  ]");
    let _ = writeln!(out, "}}");
    write_atomic(path, out.as_bytes())
}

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

/// An error target: its name, the measure, the bound.
type Target = (&'static str, fn(&Run) -> f64, f64);

/// The cheapest run of `mode` (by time) whose `metric` is at most `target`.
fn cheapest<'a>(
    runs: &'a [Run],
    mode: &str,
    metric: fn(&Run) -> f64,
    target: f64,
) -> Option<&'a Run> {
    runs.iter()
        .filter(|r| r.mode == mode && metric(r) <= target)
        .min_by(|a, b| a.time_s.total_cmp(&b.time_s))
}

pub fn markdown(
    setup: &Setup,
    runs: &[Run],
    plot_note: Option<&str>,
    path: &Path,
) -> Result<(), Failure> {
    let mut out = String::new();
    let time_source = if setup.timestamps {
        "GPU timestamps around the render pass (clear and draws), median"
    } else {
        "wall clock of submit-to-fence (the device has no timestamps), median"
    };
    let _ = writeln!(out, "# gouraud report: error against run time\n");
    let _ = writeln!(out, "- scene: `{}`", setup.scene);
    let _ = writeln!(out, "- device: {}", setup.device);
    let _ = writeln!(
        out,
        "- image: {}x{}; {} timed frames per run after one warm-up{}",
        setup.width,
        setup.height,
        setup.frames,
        if setup.quick { " (--quick)" } else { "" }
    );
    let _ = writeln!(out, "- time: {time_source}");
    let _ = writeln!(
        out,
        "- error: against the exact picture (each pixel centre ray-cast to the true surface, \
         exact normal, same model, clamp and 8-bit rounding), in 8-bit levels (of 255) for \
         max and peak, full scale for RMSE; `>1`, `>8`: share of pixels (%) off by more than \
         1 and 8 levels; peak: at the highlight's peak; interior: only the pixels that both \
         the exact surface and the tessellation cover (the shading without the silhouette){}",
        setup
            .peak
            .map(|(x, y)| format!(" (pixel {x}, {y})"))
            .unwrap_or_else(|| " (the scene has no highlight)".to_string())
    );
    let _ = writeln!(
        out,
        "- split: `discr.` is the f64 pipeline (same triangles, same rules, sub-pixel grid of \
         {} bits) against the exact picture; `f32` the renderer against the f64 pipeline\n",
        setup.subpixel_bits
    );
    match plot_note {
        None => {
            let _ = writeln!(out, "![error against time](error_vs_time.png)\n");
        }
        Some(note) => {
            let _ = writeln!(out, "![error against time](error_vs_time.png) ({note})\n");
        }
    }
    for (_, mode) in MODES {
        let _ = writeln!(out, "## {mode}\n");
        let _ = writeln!(
            out,
            "| tessellation | triangles | time (ms) | RMSE | max | PSNR (dB) | >1 (%) | >8 (%) | peak | interior RMSE | interior max | discr. RMSE | f32 RMSE | f32 max | heat map |"
        );
        let _ = writeln!(
            out,
            "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|"
        );
        for r in runs.iter().filter(|r| r.mode == mode) {
            let _ = writeln!(
                out,
                "| {} | {} | {:.3} | {:.5} | {} | {} | {} | {} | {} | {:.5} | {} | {:.5} | {:.6} | {} | [png]({}) |",
                r.tessellation,
                r.triangles,
                r.time_s * 1e3,
                r.total.rmse,
                levels(r.total.max_err),
                psnr(r.total.psnr),
                pct(r.total.over_1),
                pct(r.total.over_8),
                r.total
                    .peak_err
                    .map(levels)
                    .unwrap_or_else(|| "-".to_string()),
                r.interior.rmse,
                levels(r.interior.max_err),
                r.discretisation.rmse,
                r.float32.rmse,
                levels(r.float32.max_err),
                r.heat_map
            );
        }
        let _ = writeln!(out);
    }

    let _ = writeln!(out, "## The better buy\n");
    let _ = writeln!(
        out,
        "The cheapest run of each mode that reaches an error target (time in ms, with its \
         tessellation); `-`: no run of the sweep reaches it.\n"
    );
    let _ = writeln!(out, "| target | flat | smooth | fragment | best |");
    let _ = writeln!(out, "|---|---|---|---|---|");
    let targets: [Target; 9] = [
        ("RMSE <= 0.02", |r| r.total.rmse, 0.02),
        ("RMSE <= 0.01", |r| r.total.rmse, 0.01),
        ("RMSE <= 0.005", |r| r.total.rmse, 0.005),
        ("RMSE <= 0.002", |r| r.total.rmse, 0.002),
        ("RMSE <= 0.001", |r| r.total.rmse, 0.001),
        ("interior RMSE <= 0.005", |r| r.interior.rmse, 0.005),
        ("interior RMSE <= 0.001", |r| r.interior.rmse, 0.001),
        (
            "peak <= 8 levels",
            |r| r.total.peak_err.unwrap_or(0.0),
            8.0 / 255.0,
        ),
        (
            "peak <= 1 level",
            |r| r.total.peak_err.unwrap_or(0.0),
            1.0 / 255.0,
        ),
    ];
    for (name, metric, target) in targets {
        let cells: Vec<Option<&Run>> = MODES
            .iter()
            .map(|(_, m)| cheapest(runs, m, metric, target))
            .collect();
        let best = cells
            .iter()
            .flatten()
            .min_by(|a, b| a.time_s.total_cmp(&b.time_s))
            .map(|r| r.mode)
            .unwrap_or("-");
        let cell = |r: &Option<&Run>| match r {
            Some(r) => format!("{:.3} ({})", r.time_s * 1e3, r.tessellation),
            None => "-".to_string(),
        };
        let _ = writeln!(
            out,
            "| {name} | {} | {} | {} | {best} |",
            cell(&cells[0]),
            cell(&cells[1]),
            cell(&cells[2])
        );
    }
    let _ = writeln!(
        out,
        "\nThe error floor of every mode on a sphere is its silhouette: the tessellated sphere \
         is inscribed in the true one, so a ring of pixels is background in one picture and \
         surface in the other; it shrinks with the tessellation, whatever the shading (the \
         interior columns leave it out). A plane's outline is exact at any tessellation."
    );
    write_atomic(path, out.as_bytes())
}
