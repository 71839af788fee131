//! `gouraud report`: error against run time. Sweeps the tessellation of a scene's spheres and
//! planes across flat, smooth and per-fragment shading; for each run, renders and times it
//! (GPU timestamps, median over repeated frames, and wall time) and measures its error
//! against the exact picture (src/reference: a ray cast of the true surfaces), split into
//! discretisation (the f64 pipeline against the exact picture) and float32 (the renderer
//! against the f64 pipeline). Writes report.md, report.json, a log-log plot and a heat map
//! per run into the output folder.

mod plot;
mod write;

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context as _;
use gouraud::mesh;
use gouraud::reference::{self, ErrorStats, RasterOptions};
use gouraud::render::{self, PreparedScene, Renderer, RgbImage};
use gouraud::scene::{Geometry, Scene, ShadingMode};
use gouraud::vk::{ColorFormat, Gpu, TimestampQueries};
use indicatif::{ProgressBar, ProgressStyle};

use super::{DeviceArgs, Failure, bad_input, gpu_options};

#[derive(clap::Args)]
pub struct ReportArgs {
    /// The scene file (TOML); its spheres and planes are re-tessellated at each level.
    /// Default: the built-in Exercise 1 scene.
    scene: Option<PathBuf>,
    /// The folder to write report.md, report.json, error_vs_time.png and the heat maps to
    /// (created if missing).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// A short sweep (spheres to 64x128, planes to 16x16, 128x128 pixels, 5 frames).
    #[arg(long)]
    quick: bool,
    /// Image width (default 256; 128 with --quick).
    #[arg(long)]
    width: Option<u32>,
    /// Image height (default 256; 128 with --quick).
    #[arg(long)]
    height: Option<u32>,
    /// Timed frames per run, after one untimed warm-up frame (default 15; 5 with --quick).
    #[arg(long)]
    frames: Option<u32>,
    #[command(flatten)]
    device: DeviceArgs,
}

/// Spheres from 4x8 to 512x1024 stacks x slices.
const SPHERE_LEVELS: [(u32, u32); 8] = [
    (4, 8),
    (8, 16),
    (16, 32),
    (32, 64),
    (64, 128),
    (128, 256),
    (256, 512),
    (512, 1024),
];
/// Plane grids from 1x1 to 256x256 cells.
const PLANE_LEVELS: [u32; 9] = [1, 2, 4, 8, 16, 32, 64, 128, 256];
const QUICK_LEVELS: usize = 5;

pub const MODES: [(ShadingMode, &str); 3] = [
    (ShadingMode::Flat, "flat"),
    (ShadingMode::Smooth, "smooth"),
    (ShadingMode::Fragment, "fragment"),
];

/// One rendering of the sweep and what was measured.
pub struct Run {
    pub mode: &'static str,
    pub level: usize,
    /// The tessellation of each analytic object, e.g. "sphere 32x64, plane 16x16".
    pub tessellation: String,
    pub triangles: usize,
    pub vertices: usize,
    /// Median GPU time of the frame's render pass where the device has timestamps, else the
    /// median wall time.
    pub time_s: f64,
    pub gpu_time_s: Option<f64>,
    pub wall_time_s: f64,
    /// The renderer against the exact picture.
    pub total: ErrorStats,
    /// The same over the pixels that both the exact picture and the tessellation cover: the
    /// shading's error without the silhouette's.
    pub interior: ErrorStats,
    /// The f64 pipeline against the exact picture.
    pub discretisation: ErrorStats,
    /// The renderer against the f64 pipeline.
    pub float32: ErrorStats,
    /// Relative to the output folder.
    pub heat_map: String,
    pub image: String,
}

/// What the report says about where and how it was made.
pub struct Setup {
    pub scene: String,
    pub device: String,
    pub width: u32,
    pub height: u32,
    pub frames: u32,
    pub timestamps: bool,
    pub quick: bool,
    pub peak: Option<(u32, u32)>,
    pub subpixel_bits: u32,
}

pub fn run(args: ReportArgs) -> Result<(), Failure> {
    let started = Instant::now();
    let mut scene = match &args.scene {
        Some(path) => Scene::from_file(path)?,
        None => Scene::builtin_default(),
    };
    let side = if args.quick { 128 } else { 256 };
    let (width, height) = (args.width.unwrap_or(side), args.height.unwrap_or(side));
    for (flag, v) in [("--width", width), ("--height", height)] {
        if !(1..=16384).contains(&v) {
            return Err(bad_input(format!("{flag} {v}: must be in 1..=16384")));
        }
    }
    let frames = args.frames.unwrap_or(if args.quick { 5 } else { 15 });
    if frames == 0 {
        return Err(bad_input(
            "--frames 0: at least one frame is timed".to_string(),
        ));
    }
    scene.output.width = width;
    scene.output.height = height;

    let spheres = scene
        .objects
        .iter()
        .any(|o| matches!(o.geometry, Geometry::Sphere { .. }));
    let planes = scene
        .objects
        .iter()
        .any(|o| matches!(o.geometry, Geometry::Plane));
    let cap = |n: usize| if args.quick { n.min(QUICK_LEVELS) } else { n };
    let sphere_levels = cap(SPHERE_LEVELS.len());
    let plane_levels = cap(PLANE_LEVELS.len());
    let levels = match (spheres, planes) {
        (true, true) => sphere_levels.max(plane_levels),
        (true, false) => sphere_levels,
        (false, true) => plane_levels,
        (false, false) => 0,
    };

    // The exact picture does not depend on the tessellation or the mode: cast it once.
    let base = render::prepare(&scene)?;
    let objects = reference::analytic_objects(&scene, &base)
        .map_err(|e| bad_input(format!("{}: {e}", scene.display_name())))?;
    if levels == 0 {
        return Err(bad_input(format!(
            "{}: no sphere or plane to tessellate",
            scene.display_name()
        )));
    }
    let exact = reference::render_exact(&base, &objects);
    let peak = exact.highlight_peak();
    let exact_rgb = exact.to_rgb8();

    std::fs::create_dir_all(args.out.join("heat"))
        .and_then(|()| std::fs::create_dir_all(args.out.join("render")))
        .with_context(|| format!("{}: cannot create the folder", args.out.display()))
        .map_err(|e| Failure {
            error: e,
            bad_input: false,
        })?;

    let gpu = Gpu::new(&gpu_options(&args.device))?;
    let log = gpu.validation_log().clone();
    let queries = TimestampQueries::new(&gpu, 2)?;
    let subpixel_bits = gpu.info.limits.sub_pixel_precision_bits;
    let setup = Setup {
        scene: scene.display_name(),
        device: format!("{} ({})", gpu.info.name, gpu.info.driver_info),
        width,
        height,
        frames,
        timestamps: queries.is_some(),
        quick: args.quick,
        peak,
        subpixel_bits,
    };

    let progress = ProgressBar::new((levels * MODES.len()) as u64);
    progress.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} {elapsed_precise} {msg}")
            .expect("a valid template"),
    );
    let mut runs = Vec::new();
    let mut images = vec![(args.out.join("exact.png"), exact_rgb.clone())];
    for level in 0..levels {
        let (tessellated, tessellation) = tessellate(
            &scene,
            level.min(sphere_levels - 1),
            level.min(plane_levels - 1),
        );
        for (mode, name) in MODES {
            progress.set_message(format!("{name}, {tessellation}"));
            let mut s = tessellated.clone();
            s.shading.mode = mode;
            let prepared = prepare_tessellated(&s, level.min(plane_levels - 1))?;
            let (image, times) = render_timed(&gpu, &prepared, queries.as_ref(), frames)?;
            let f64_reference = reference::render_f64(
                &prepared,
                RasterOptions {
                    subpixel_bits: Some(subpixel_bits),
                },
            );
            let both: Vec<bool> = f64_reference
                .covered
                .iter()
                .zip(&exact.covered)
                .map(|(a, b)| *a && *b)
                .collect();
            let f64_image = f64_reference.to_rgb8();
            let stem = format!("{name}_{level}");
            let run = Run {
                mode: name,
                level,
                tessellation: tessellation.clone(),
                triangles: prepared.triangle_count(),
                vertices: prepared
                    .objects
                    .iter()
                    .map(|o| o.mesh.positions.len())
                    .sum(),
                time_s: times.gpu.unwrap_or(times.wall),
                gpu_time_s: times.gpu,
                wall_time_s: times.wall,
                total: reference::compare(&image, &exact_rgb, peak),
                interior: reference::compare_where(&image, &exact_rgb, peak, Some(&both)),
                discretisation: reference::compare(&f64_image, &exact_rgb, peak),
                float32: reference::compare(&image, &f64_image, None),
                heat_map: format!("heat/{stem}.png"),
                image: format!("render/{stem}.png"),
            };
            images.push((
                args.out.join(&run.heat_map),
                reference::heat_map(&image, &exact_rgb),
            ));
            images.push((args.out.join(&run.image), image));
            runs.push(run);
            progress.inc(1);
            // Written as the sweep goes, so that memory holds a few images, not all of them.
            for (path, image) in images.drain(..) {
                gouraud::output::write_png(&image, &path)?;
            }
        }
    }
    progress.finish_and_clear();
    drop(queries);
    drop(gpu);
    render::check_log(&log)?;

    let plot_note = plot::error_vs_time(&runs, &args.out.join("error_vs_time.png"))?;
    write::json(&setup, &runs, &args.out.join("report.json"))?;
    write::markdown(
        &setup,
        &runs,
        plot_note.as_deref(),
        &args.out.join("report.md"),
    )?;
    eprintln!(
        "gouraud: report of {} ({} runs, {}x{}) in {} ({:.0} s)",
        setup.scene,
        runs.len(),
        width,
        height,
        args.out.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

/// The scene with every sphere at sphere level `s` (planes are re-meshed after `prepare`,
/// see `prepare_tessellated`), and a description of the tessellation.
fn tessellate(scene: &Scene, s: usize, p: usize) -> (Scene, String) {
    let mut out = scene.clone();
    let mut parts = Vec::new();
    let (stacks, slices) = SPHERE_LEVELS[s];
    let n = PLANE_LEVELS[p];
    for object in &mut out.objects {
        match object.geometry {
            Geometry::Sphere { .. } => {
                object.geometry = Geometry::Sphere { stacks, slices };
                parts.push(format!("sphere {stacks}x{slices}"));
            }
            Geometry::Plane => parts.push(format!("plane {n}x{n}")),
            _ => {}
        }
    }
    parts.dedup();
    (out, parts.join(", "))
}

/// `prepare`, then every plane replaced by the n x n grid of plane level `p` (same
/// material, same normals option).
fn prepare_tessellated(scene: &Scene, p: usize) -> Result<PreparedScene, Failure> {
    let mut prepared = render::prepare(scene)?;
    let n = PLANE_LEVELS[p];
    let normals = prepared.plan.normals;
    for object in &mut prepared.objects {
        let source = &scene.objects[object.index];
        if source.geometry == Geometry::Plane && n > 1 {
            let materials = mesh::load_raw(&Geometry::Plane, &source.material)?.materials;
            object.mesh = mesh::finish_mesh(reference::grid::plane_grid(n, materials), normals)?;
        }
    }
    Ok(prepared)
}

struct Times {
    gpu: Option<f64>,
    wall: f64,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

/// One warm-up frame (lavapipe compiles shaders at the first draw), then `frames` timed ones.
fn render_timed(
    gpu: &std::sync::Arc<Gpu>,
    prepared: &PreparedScene,
    queries: Option<&TimestampQueries>,
    frames: u32,
) -> Result<(RgbImage, Times), Failure> {
    let mut renderer = Renderer::new(gpu, prepared, ColorFormat::Unorm8)?;
    renderer.render_frame()?;
    let (mut gpu_times, mut wall_times) = (Vec::new(), Vec::new());
    for _ in 0..frames {
        let t = Instant::now();
        match queries {
            Some(q) => {
                renderer.render_frame_timed(q)?;
                wall_times.push(t.elapsed().as_secs_f64());
                gpu_times.push(q.elapsed_s(0, 1)?);
            }
            None => {
                renderer.render_frame()?;
                wall_times.push(t.elapsed().as_secs_f64());
            }
        }
    }
    let image = renderer.read_rgb8()?;
    Ok((
        image,
        Times {
            gpu: (!gpu_times.is_empty()).then(|| median(gpu_times)),
            wall: median(wall_times),
        },
    ))
}

/// Writes `bytes` to `path` atomically (a machine failure when it cannot).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    gouraud::output::write_atomic(path, bytes).map_err(|e| Failure {
        error: e.into(),
        bad_input: false,
    })
}
