//! `gouraud bench --sweep`: how each cost grows with the triangles. The built-in sphere shape
//! at four sizes (16k to 16.8M triangles) × vertex, file and face normals × smooth and flat,
//! each measured by `gouraud bench --no-floor` in a process of its own (so that each peak
//! memory is its own), printed as a table with the slope of every column on a log-log scale
//! (1 is linear), and, with `--out DIR`, written as scaling.md, scaling.json and a plot.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{Context as _, bail};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::bench::Report;
use crate::chart::{PLOT_BLUE, PLOT_GREEN, PLOT_ORANGE, decade_range, register_font};

/// The default sizes: (stacks, slices), 2 * slices * (stacks - 1) triangles.
pub const DEFAULT_SIZES: [(u32, u32); 4] = [(64, 128), (256, 512), (1024, 2048), (2048, 4096)];

const NORMALS: [&str; 3] = ["vertex", "file", "face"];
const MODES: [&str; 2] = ["smooth", "flat"];

/// What the sweep keeps of one `gouraud bench --json` (read from it by name), with the
/// normals and mode its scene was made with.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Row {
    pub triangles: u64,
    #[serde(default)]
    pub normals: String,
    #[serde(default)]
    pub mode: String,
    pub load_s: f64,
    pub setup_s: f64,
    pub first_frame_s: f64,
    pub frame_median_s: f64,
    pub peak_rss_bytes: Option<u64>,
    pub vertices: u64,
    pub uploaded_bytes: u64,
    pub width: u32,
    pub height: u32,
}

/// The sweep's rows, with the device and the date it ran on (scaling.json).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Sweep {
    pub device: String,
    pub date: String,
    /// The peak of a 16x16 frame of a cube: what the driver holds whatever the scene.
    pub baseline_peak_bytes: Option<u64>,
    pub rows: Vec<Row>,
}

/// The sphere sizes of a sweep: (stacks, slices) each.
#[derive(Clone, Debug, PartialEq)]
pub struct Sizes(pub Vec<(u32, u32)>);

/// `AxB` (or `AXB`): two whole numbers.
pub fn parse_by(text: &str) -> Option<(u32, u32)> {
    let (a, b) = text.split_once(['x', 'X'])?;
    Some((a.trim().parse().ok()?, b.trim().parse().ok()?))
}

/// Parses `--sizes 16x32,64x128` (stacks x slices).
pub fn parse_sizes(text: &str) -> Result<Sizes, String> {
    text.split(',')
        .map(|item| {
            let size = parse_by(item).filter(|&(stacks, slices)| stacks >= 2 && slices >= 3);
            size.ok_or_else(|| {
                format!(
                    "--sizes '{item}': expected STACKSxSLICES with 2 <= stacks and 3 <= \
                     slices, e.g. --sizes 64x128,256x512"
                )
            })
        })
        .collect::<Result<_, _>>()
        .map(Sizes)
}

fn scene_text(stacks: u32, slices: u32, normals: &str, mode: &str, size: (u32, u32)) -> String {
    format!(
        r#"# gouraud bench --sweep: the sphere shape at {stacks}x{slices}
[output]
width = {w}
height = {h}

[camera]
eye = [0.0, 0.3, 2.8]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fovy = 50.0

[shading]
mode = "{mode}"
normals = "{normals}"

[[light]]
position = [3.0, 3.0, 3.0]
color = [0.8, 0.8, 0.8]

[[light]]
position = [-3.0, 1.0, 2.0]
color = [0.3, 0.3, 0.8]

[[object]]
shape = "sphere"
stacks = {stacks}
slices = {slices}
material = {{ ka = [0.2, 0.2, 0.2], kd = [0.7, 0.5, 0.3], ks = [0.6, 0.6, 0.6], shininess = 30.0 }}
"#,
        w = size.0,
        h = size.1,
    )
}

/// Runs `gouraud bench SCENE --json --frames N --no-floor` in a child process.
fn bench_child<T: DeserializeOwned>(scene: &Path, frames: usize) -> anyhow::Result<T> {
    let exe = std::env::current_exe().context("cannot find the gouraud executable")?;
    let out = Command::new(exe)
        .args(["bench", "--json", "--no-floor", "--frames"])
        .arg(frames.to_string())
        .arg(scene)
        .output()
        .context("cannot run gouraud bench")?;
    if !out.status.success() {
        bail!(
            "gouraud bench {} failed: {}",
            scene.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        );
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().last().unwrap_or_default();
    serde_json::from_str(line).with_context(|| format!("gouraud bench printed '{line}'"))
}

/// Runs the sweep: every size × normals × mode, at `image` pixels, `frames` steady frames each.
pub fn run(
    sizes: &[(u32, u32)],
    image: (u32, u32),
    frames: usize,
    work: &Path,
) -> anyhow::Result<Sweep> {
    let total = sizes.len() * NORMALS.len() * MODES.len() + 1;
    let progress = crate::progress_bar(total, "{bar:40} {pos}/{len} benches, eta {eta} {msg}");
    let baseline = work.join("baseline.toml");
    std::fs::write(
        &baseline,
        scene_text(2, 3, "vertex", "smooth", (16, 16)).replace(
            "shape = \"sphere\"\nstacks = 2\nslices = 3",
            "shape = \"cube\"",
        ),
    )?;
    let base: Report = bench_child(&baseline, 1)?;
    progress.inc(1);
    let mut rows = Vec::new();
    for &(stacks, slices) in sizes {
        for normals in NORMALS {
            for mode in MODES {
                progress.set_message(format!("{stacks}x{slices} {normals} {mode}"));
                let path = work.join(format!("sphere-{stacks}x{slices}-{normals}-{mode}.toml"));
                std::fs::write(&path, scene_text(stacks, slices, normals, mode, image))?;
                rows.push(Row {
                    normals: normals.to_string(),
                    mode: mode.to_string(),
                    ..bench_child(&path, frames)?
                });
                progress.inc(1);
            }
        }
    }
    progress.finish_and_clear();
    Ok(Sweep {
        device: base.device,
        // Now, from the system clock.
        date: utc_date(
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs()),
        ),
        baseline_peak_bytes: base.peak_rss_bytes,
        rows,
    })
}

/// The least-squares slope of log(y) against log(x): 1 for a cost linear in x.
pub fn log_log_slope(points: &[(f64, f64)]) -> Option<f64> {
    let logs: Vec<(f64, f64)> = points
        .iter()
        .filter(|(x, y)| *x > 0.0 && *y > 0.0 && x.is_finite() && y.is_finite())
        .map(|(x, y)| (x.ln(), y.ln()))
        .collect();
    let n = logs.len() as f64;
    let (mx, my) = logs
        .iter()
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + x / n, b + y / n));
    let (sxy, sxx) = logs.iter().fold((0.0, 0.0), |(a, b), (x, y)| {
        (a + (x - mx) * (y - my), b + (x - mx) * (x - mx))
    });
    // None for fewer than two sizes (one point is its own mean: sxx is 0).
    (sxx > 0.0).then(|| sxy / sxx)
}

/// One column of the table: its name and its value in a row.
type Column = (&'static str, fn(&Row) -> Option<f64>);

/// The columns the slopes are given for.
const COLUMNS: [Column; 5] = [
    ("load", |r| Some(r.load_s)),
    ("setup", |r| Some(r.setup_s)),
    ("load+setup", |r| Some(r.load_s + r.setup_s)),
    ("frame", |r| Some(r.frame_median_s)),
    ("peak memory", |r| r.peak_rss_bytes.map(|b| b as f64)),
];

/// The peak memory budget of a row: twice the uploaded bytes, plus the frame's attachments
/// (colour and depth, 4 bytes each per pixel), plus the driver's baseline.
pub fn budget_bytes(row: &Row, baseline: u64) -> u64 {
    2 * row.uploaded_bytes + 8 * u64::from(row.width) * u64::from(row.height) + baseline
}

/// The table (Markdown) and the slopes of every series from its second size on.
pub fn markdown(sweep: &Sweep) -> String {
    let mib = |b: u64| {
        let m = b as f64 / (1024.0 * 1024.0);
        let decimals = if m >= 10.0 { 0 } else { 2 };
        format!("{m:.decimals$} MiB")
    };
    let ms = |s: f64| {
        if s >= 1.0 {
            format!("{s:.2} s")
        } else {
            format!("{:.1} ms", s * 1e3)
        }
    };
    let baseline = sweep.baseline_peak_bytes.unwrap_or(0);
    let mut out = format!(
        "Device: {}; {}; driver baseline (a 16x16 cube) {}.\n\n\
         | triangles | normals | mode | load | setup | load+setup | first frame | frame | \
         peak memory | budget | vertices uploaded | mesh bytes |\n\
         |---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
        sweep.device,
        sweep.date,
        mib(baseline)
    );
    for r in &sweep.rows {
        out.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            r.triangles,
            r.normals,
            r.mode,
            ms(r.load_s),
            ms(r.setup_s),
            ms(r.load_s + r.setup_s),
            ms(r.first_frame_s),
            ms(r.frame_median_s),
            r.peak_rss_bytes.map(mib).unwrap_or_else(|| "-".into()),
            mib(budget_bytes(r, baseline)),
            r.vertices,
            mib(r.uploaded_bytes),
        ));
    }
    out.push_str(
        "\nSlopes on a log-log scale (least squares over the sizes from the second on; 1 is \
         linear):\n\n| normals | mode |",
    );
    let names = COLUMNS.map(|(name, _)| format!(" {name} |")).concat();
    let rule = "---:|".repeat(COLUMNS.len());
    out.push_str(&format!("{names}\n|---|---|{rule}\n"));
    for normals in NORMALS {
        for mode in MODES {
            let series: Vec<&Row> = sweep
                .rows
                .iter()
                .filter(|r| r.normals == normals && r.mode == mode)
                .collect();
            if series.len() < 3 {
                continue;
            }
            out.push_str(&format!("| {normals} | {mode} |"));
            for (_, value) in COLUMNS {
                let points: Vec<(f64, f64)> = series[1..]
                    .iter()
                    .filter_map(|r| value(r).map(|v| (r.triangles as f64, v)))
                    .collect();
                let slope = log_log_slope(&points).map_or("-".to_string(), |s| format!("{s:.2}"));
                out.push_str(&format!(" {slope} |"));
            }
            out.push('\n');
        }
    }
    out
}

/// Writes scaling.md, scaling.json and scaling.png into `dir`.
pub fn write(sweep: &Sweep, dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create", dir.display()))?;
    let [md, json, png] = ["scaling.md", "scaling.json", "scaling.png"].map(|name| dir.join(name));
    gouraud::output::write_atomic(&md, markdown(sweep).as_bytes())?;
    gouraud::output::write_atomic(&json, serde_json::to_string_pretty(sweep)?.as_bytes())?;
    plot(sweep, &png)?;
    Ok(vec![md, json, png])
}

/// Each cost against the triangles, log-log, one line per normals × mode.
fn plot(sweep: &Sweep, path: &Path) -> anyhow::Result<()> {
    use plotters::prelude::*;
    let with_text = register_font();
    if !with_text {
        eprintln!(
            "{}: no font was found ({}), so the plot has no text; set GOURAUD_FONT to a .ttf \
             file for labels",
            path.display(),
            gouraud::platform::fonts::searched()
        );
    }
    crate::chart::write_plot(path, (1500, 420), |root| {
        let panels = root.split_evenly((1, 4));
        let columns: [Column; 4] = [
            ("load + setup (s)", |r| Some(r.load_s + r.setup_s)),
            ("frame (s)", |r| Some(r.frame_median_s)),
            ("peak memory (MiB)", |r| {
                r.peak_rss_bytes.map(|b| b as f64 / 1048576.0)
            }),
            ("vertices uploaded", |r| Some(r.vertices as f64)),
        ];
        // Vertex, file and face normals' (NORMALS' order).
        let colours = [PLOT_BLUE, PLOT_ORANGE, PLOT_GREEN];
        let x_range = decade_range(sweep.rows.iter().map(|r| r.triangles as f64));
        for (panel, (name, value)) in panels.iter().zip(columns) {
            let y_range = decade_range(sweep.rows.iter().filter_map(value));
            let mut chart = ChartBuilder::on(panel)
                .margin(12)
                .caption(if with_text { name } else { "" }, ("sans-serif", 16))
                .x_label_area_size(if with_text { 32 } else { 4 })
                .y_label_area_size(if with_text { 52 } else { 4 })
                .build_cartesian_2d(
                    (x_range.0..x_range.1).log_scale(),
                    (y_range.0..y_range.1).log_scale(),
                )?;
            let mut mesh = chart.configure_mesh();
            if !with_text {
                mesh.disable_x_axis().disable_y_axis();
            }
            mesh.x_desc(if with_text { "triangles" } else { "" })
                .draw()?;
            for (i, normals) in NORMALS.iter().enumerate() {
                for (j, mode) in MODES.iter().enumerate() {
                    let style = colours[i].stroke_width(if j == 0 { 2 } else { 1 });
                    let points: Vec<(f64, f64)> = sweep
                        .rows
                        .iter()
                        .filter(|r| r.normals == *normals && r.mode == *mode)
                        .filter_map(|r| value(r).map(|v| (r.triangles as f64, v)))
                        .collect();
                    let series = chart.draw_series(LineSeries::new(points, style))?;
                    if with_text {
                        series
                            .label(format!("{normals} normals, {mode}"))
                            .legend(move |(x, y)| {
                                PathElement::new(vec![(x, y), (x + 16, y)], style)
                            });
                    }
                }
            }
            if with_text && name.starts_with("load") {
                chart
                    .configure_series_labels()
                    .position(SeriesLabelPosition::UpperLeft)
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .label_font(("sans-serif", 12))
                    .draw()?;
            }
        }
        Ok(())
    })
}

/// Seconds since the Unix epoch as `YYYY-MM-DD HH:MM UTC`.
fn utc_date(secs: u64) -> String {
    let (days, rem) = (secs / 86_400, secs % 86_400);
    // Days since 1970-01-01 to a civil date (Howard Hinnant's algorithm).
    let z = days as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02} UTC",
        rem / 3600,
        (rem % 3600) / 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slopes_of_power_laws() {
        let linear: Vec<(f64, f64)> = [1e3, 1e4, 1e5].iter().map(|&x| (x, 3.0 * x)).collect();
        assert!((log_log_slope(&linear).unwrap() - 1.0).abs() < 1e-12);
        let nlogn: Vec<(f64, f64)> = [1e5f64, 1e6, 1e7]
            .iter()
            .map(|&x| (x, x * x.ln()))
            .collect();
        let s = log_log_slope(&nlogn).unwrap();
        assert!(s > 1.0 && s < 1.1, "{s}");
        let square: Vec<(f64, f64)> = [2.0, 4.0, 8.0].iter().map(|&x| (x, x * x)).collect();
        assert!((log_log_slope(&square).unwrap() - 2.0).abs() < 1e-12);
        assert_eq!(log_log_slope(&[(1.0, 1.0)]), None);
        assert_eq!(log_log_slope(&[(12345.0, 0.37)]), None);
        assert_eq!(log_log_slope(&[]), None);
    }

    #[test]
    fn sizes_parse_and_refuse_with_the_option_named() {
        assert_eq!(
            parse_sizes("16x32, 64X128").unwrap(),
            Sizes(vec![(16, 32), (64, 128)])
        );
        for bad in ["16", "1x8", "8x2", "ax3", ""] {
            let e = parse_sizes(bad).unwrap_err();
            assert!(e.starts_with("--sizes"), "{e}");
        }
    }

    #[test]
    fn the_sphere_of_each_default_size_has_the_issue_s_triangles() {
        let triangles: Vec<u64> = DEFAULT_SIZES
            .iter()
            .map(|&(st, sl)| 2 * u64::from(sl) * (u64::from(st) - 1))
            .collect();
        assert_eq!(triangles, [16_128, 261_120, 4_190_208, 16_769_024]);
    }

    #[test]
    fn dates_from_the_epoch() {
        // Expected values from Python's datetime.fromtimestamp(s, UTC).
        assert_eq!(utc_date(0), "1970-01-01 00:00 UTC");
        assert_eq!(utc_date(951_782_400), "2000-02-29 00:00 UTC");
        assert_eq!(utc_date(1_797_450_540), "2026-12-16 19:49 UTC");
        assert_eq!(utc_date(4_102_444_799), "2099-12-31 23:59 UTC");
    }
}
