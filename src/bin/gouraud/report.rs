//! `gouraud report`: error against run time. Two kinds of sweep, each across flat, smooth and
//! per-fragment shading:
//!
//! - a scene of spheres and planes (`shapes`): their tessellation, against the exact picture
//!   (src/reference: a ray cast of the true surfaces);
//! - a scene with a mesh (an OBJ, or a cube) (`ladder`): a level-of-detail ladder of each mesh
//!   (1/64 ... full), against the full mesh shaded per fragment in f64 (there is no exact
//!   surface), with the shading's error apart from the geometry the ladder removes.
//!
//! Each run is rendered and timed (GPU timestamps, median over repeated frames, and wall
//! time) and measured: RMSE and the rest per channel, FLIP perceptually, split into
//! discretisation (the f64 pipeline against the reference) and float32 (the renderer against
//! the f64 pipeline). Writes report.md, report.json, a log-log plot and heat maps per run into
//! the output folder. `--shard I/N` runs a share of the sweep into a shard file, `--merge`
//! gathers the shards into the same report (merge.rs).

mod json;
mod ladder;
mod merge;
mod plot;
mod shapes;
mod timing;
mod write;

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context as _;
use gouraud::reference::{ErrorStats, RasterOptions};
use gouraud::render::{PreparedScene, RgbImage};
use gouraud::scene::{Geometry, Scene, ShadingMode};
use gouraud::vk::{Gpu, TimestampQueries};

use super::{DeviceArgs, Failure, bad_input, gpu_options};

#[derive(clap::Args)]
pub struct ReportArgs {
    /// The scene file (TOML), or a model (.obj, .ply, .stl, .gltf, .glb) in its default scene.
    /// Spheres and planes only: their tessellation is swept; with a mesh (a model or a cube):
    /// a level-of-detail ladder of each mesh. Default: the built-in Exercise 1 scene.
    #[arg(conflicts_with = "merge")]
    scene: Option<PathBuf>,
    /// Load warnings (a missing MTL, an unknown material) are errors.
    #[arg(long, conflicts_with = "merge")]
    strict: bool,
    /// The files a model names (glTF buffers, OBJ mtllib) may be outside its folder (as
    /// `allow_outside = true` in the scene file); by default only its folder and below.
    #[arg(long, conflicts_with = "merge")]
    allow_outside: bool,

    /// The folder to write report.md, report.json, error_vs_time.png and the heat maps to
    /// (created if missing); with --shard, the shard file and its pictures; with --merge, the
    /// merged report (default: the merged folder).
    #[arg(long, value_name = "DIR", required_unless_present = "merge")]
    out: Option<PathBuf>,
    /// A short sweep (spheres to 64x128, planes to 16x16, a mesh's whole ladder; 128x128
    /// pixels, 5 frames).
    #[arg(long, conflicts_with = "merge")]
    quick: bool,
    /// Image width (default 256; 128 with --quick).
    #[arg(long, conflicts_with = "merge")]
    width: Option<u32>,
    /// Image height (default 256; 128 with --quick).
    #[arg(long, conflicts_with = "merge")]
    height: Option<u32>,
    /// Timed frames per run, after one untimed warm-up frame (default 15; 5 with --quick).
    #[arg(long, conflicts_with = "merge")]
    frames: Option<u32>,
    /// Run only runs I, I+N, I+2N, ... of the sweep and write DIR/shard-I-of-N.json (and
    /// their pictures) for `--merge`. "auto": I and N from a Slurm job array task or a
    /// Kubernetes Indexed Job (docs/cluster.md).
    #[arg(long, value_name = "I/N|auto", conflicts_with = "merge")]
    shard: Option<String>,
    /// With --shard auto: N shards, the array or completion index being the shard index.
    #[arg(long, value_name = "N", requires = "shard")]
    shard_count: Option<usize>,
    /// Gather the shard files in DIR (every one of a sweep, from one scene, gouraud version
    /// and device) into report.md, report.json, the plot and the heat maps.
    #[arg(long, value_name = "DIR")]
    merge: Option<PathBuf>,
    /// With --merge: accept shards timed on different devices (each run's time is then
    /// labelled with its device).
    #[arg(long, requires = "merge")]
    allow_devices: bool,
    #[command(flatten)]
    device: DeviceArgs,
}

/// A measure of a run: what a chart plots, what an error target of report.md bounds.
pub type Metric = fn(&Run) -> f64;

pub const MODES: [(ShadingMode, &str); 3] = [
    (ShadingMode::Flat, "flat"),
    (ShadingMode::Smooth, "smooth"),
    (ShadingMode::Fragment, "fragment"),
];

/// One rendering of the sweep and what was measured (a record of report.json).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Run {
    pub mode: String,
    pub level: usize,
    /// The tessellation of each analytic object ("sphere 32x64, plane 16x16"), or the mesh
    /// ladder's level ("1/16").
    pub tessellation: String,
    pub triangles: usize,
    pub vertices: usize,
    /// Median GPU time of the frame's render pass where the device has timestamps, else the
    /// median wall time.
    pub time_s: f64,
    pub gpu_time_s: Option<f64>,
    pub wall_time_s: f64,
    /// The device that timed it.
    pub device: String,
    /// The renderer against the reference (the exact picture, or the full mesh per fragment).
    #[serde(flatten)]
    pub total: ErrorStats,
    /// The mean FLIP of the renderer against the reference.
    pub flip_mean: f64,
    /// The same over the pixels that both the reference and this run's geometry cover: the
    /// shading's error without the silhouette's.
    pub interior: ErrorStats,
    /// The f64 pipeline against the reference.
    pub discretisation: ErrorStats,
    /// The renderer against the f64 pipeline.
    pub float32: ErrorStats,
    /// Meshes: the renderer against this level's geometry shaded per fragment in f64 (the
    /// shading's own error).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub shading: Option<ErrorStats>,
    /// Meshes: this level's geometry shaded per fragment in f64 against the reference (what
    /// the ladder removed; the same for every mode).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub geometry: Option<ErrorStats>,
    /// Relative to the output folder: the per-channel heat map, FLIP's map, the picture.
    pub heat_map: String,
    pub flip_map: String,
    pub image: String,
}

/// What the reference of a report is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReferenceKind {
    /// The exact picture of spheres and planes.
    Exact,
    /// The full-resolution meshes shaded per fragment by the f64 pipeline.
    FullMeshPerFragment,
}

/// What the report says about where and how it was made.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Setup {
    pub scene: String,
    pub device: String,
    pub width: u32,
    pub height: u32,
    pub frames: u32,
    pub timestamps: bool,
    pub quick: bool,
    pub reference: ReferenceKind,
    pub peak: Option<(u32, u32)>,
    pub subpixel_bits: u32,
    /// What the sweep left out and why (a mesh too small for a level, say).
    pub notes: Vec<String>,
}

/// One run of the sweep to make: its level and mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RunSpec {
    pub level: usize,
    pub mode: usize,
}

/// The pictures a run leaves (the per-channel heat map, FLIP's map, the picture), each with
/// its path relative to the output folder (as its `Run` names it).
pub type RunImages = [(String, RgbImage); 3];

/// What every run is rendered and timed with.
pub struct Bench<'a> {
    pub gpu: &'a std::sync::Arc<Gpu>,
    /// The device has timestamps (the renderer times each frame's passes with them).
    pub timestamps: bool,
    pub frames: u32,
    /// The f64 pipeline's rasterisation rules: the device's sub-pixel grid.
    pub raster: RasterOptions,
    pub device: String,
}

/// The sweep of one scene (spheres and planes, or a ladder of its meshes): its levels, its
/// reference, and how to make each run.
trait Sweep {
    fn levels(&self) -> usize;
    /// Makes the reference: the picture to write, its kind, its highlight's peak (the exact
    /// picture's) and what the sweep left out.
    fn reference(&mut self, bench: &Bench) -> MadeReference;
    fn run(&mut self, spec: RunSpec, bench: &Bench) -> Result<(Run, RunImages), Failure>;
}

type MadeReference = (RgbImage, ReferenceKind, Option<(u32, u32)>, Vec<String>);

fn sweep_of(scene: &Scene, quick: bool) -> Result<Box<dyn Sweep>, Failure> {
    let meshes = scene
        .objects
        .iter()
        .any(|o| matches!(o.geometry, Geometry::Mesh(_) | Geometry::Cube));
    Ok(if meshes {
        Box::new(ladder::Ladder::new(scene)?)
    } else {
        Box::new(shapes::Shapes::new(scene, quick)?)
    })
}

/// What a run's picture is measured against.
struct Against<'a> {
    /// The reference picture, and its highlight's peak (the exact picture's).
    reference: &'a RgbImage,
    peak: Option<(u32, u32)>,
    /// The f64 pipeline's picture of the run's own triangles.
    f64_image: &'a RgbImage,
    /// The pixels the reference covers, and those the run's geometry covers.
    coverage: [&'a [bool]; 2],
}

/// The record and pictures of run `spec`: `image`, timed as `times`, measured against
/// `against` (a mesh's shading and geometry split is the ladder's to add).
fn measured(
    spec: RunSpec,
    bench: &Bench,
    prepared: &PreparedScene,
    tessellation: String,
    image: RgbImage,
    times: timing::Times,
    against: Against,
) -> (Run, RunImages) {
    let Against {
        reference,
        peak,
        f64_image,
        coverage: [a, b],
    } = against;
    let both: Vec<bool> = a.iter().zip(b).map(|(a, b)| *a && *b).collect();
    let flip = gouraud::reference::flip(reference, &image);
    // The file names of the run's pictures.
    let stem = format!("{}_{}", MODES[spec.mode].1, spec.level);
    let run = Run {
        mode: MODES[spec.mode].1.to_string(),
        level: spec.level,
        tessellation,
        triangles: prepared.triangle_count(),
        vertices: prepared.vertex_count(),
        time_s: times.gpu.unwrap_or(times.wall),
        gpu_time_s: times.gpu,
        wall_time_s: times.wall,
        device: bench.device.clone(),
        total: gouraud::reference::compare(&image, reference, peak),
        flip_mean: flip.mean(),
        interior: gouraud::reference::compare_where(&image, reference, peak, Some(&both)),
        discretisation: gouraud::reference::compare(f64_image, reference, peak),
        float32: gouraud::reference::compare(&image, f64_image, None),
        shading: None,
        geometry: None,
        heat_map: format!("heat/{stem}.png"),
        flip_map: format!("heat/flip_{stem}.png"),
        image: format!("render/{stem}.png"),
    };
    let images = [
        (
            run.heat_map.clone(),
            gouraud::reference::heat_map(&image, reference),
        ),
        (run.flip_map.clone(), flip.heat_map()),
        (run.image.clone(), image),
    ];
    (run, images)
}

pub fn run(args: ReportArgs, settings: &gouraud::Settings) -> Result<(), Failure> {
    if let Some(dir) = &args.merge {
        let out = args.out.clone().unwrap_or_else(|| dir.clone());
        return merge::merge(dir, &out, args.allow_devices);
    }
    let started = Instant::now();
    let out = args
        .out
        .clone()
        .expect("clap requires --out without --merge");
    // The shard is checked before anything is read or written.
    let shard = match &args.shard {
        Some(s) => Some(super::shard::resolve(s, args.shard_count).map_err(bad_input)?),
        None => None,
    };
    let mut scene = crate::source::load(args.scene.as_deref(), args.allow_outside)?.scene;
    scene.strict |= args.strict;
    // The size and frames default by --quick.
    let side = if args.quick { 128 } else { 256 };
    let width = crate::check_side("--width", args.width.unwrap_or(side))?;
    let height = crate::check_side("--height", args.height.unwrap_or(side))?;
    let frames = args.frames.unwrap_or(if args.quick { 5 } else { 15 });
    if frames == 0 {
        return Err(bad_input("--frames 0: at least one frame is timed"));
    }
    scene.output.width = width;
    scene.output.height = height;
    // Identity for a shard: read before the sweep, so that a scene edited meanwhile is caught.
    let identity = shard.map(|_| json::SceneIdentity::of(&scene)).transpose()?;

    // Bad input is found before the device starts or anything is written.
    let mut sweep = sweep_of(&scene, args.quick)?;
    let plan: Vec<RunSpec> = (0..sweep.levels())
        .flat_map(|level| (0..MODES.len()).map(move |mode| RunSpec { level, mode }))
        .collect();
    if let Some(shard) = shard {
        super::shard::check_fits(shard, plan.len(), "runs").map_err(bad_input)?;
    }
    let gpu = Gpu::new(&gpu_options(&args.device, settings))?;
    let subpixel_bits = gpu.info().limits.sub_pixel_precision_bits;
    let bench = Bench {
        gpu: &gpu,
        timestamps: TimestampQueries::new(&gpu, 2)?.is_some(),
        frames,
        raster: RasterOptions {
            subpixel_bits: Some(subpixel_bits),
        },
        device: format!("{} ({})", gpu.info().name, gpu.info().driver_info),
    };
    let (index, count) = shard.unwrap_or((0, 1));
    let mine: Vec<(usize, RunSpec)> = plan
        .iter()
        .copied()
        .enumerate()
        .skip(index)
        .step_by(count)
        .collect();

    std::fs::create_dir_all(out.join("heat"))
        .and_then(|()| std::fs::create_dir_all(out.join("render")))
        .with_context(|| format!("{}: cannot create the folder", out.display()))?;
    let (reference_picture, reference, peak, notes) = sweep.reference(&bench);
    let setup = Setup {
        scene: scene.display_name(),
        device: bench.device.clone(),
        width,
        height,
        frames,
        timestamps: bench.timestamps,
        quick: args.quick,
        reference,
        peak,
        subpixel_bits,
        notes,
    };
    gouraud::output::write_png(&reference_picture, &out.join(reference_name(reference)))?;
    drop(reference_picture);

    let runs = make_runs(sweep.as_mut(), &mine, &bench, &out)?;
    drop(sweep);
    crate::finish(gpu)?;

    if let (Some((index, count)), Some(identity)) = (shard, identity) {
        let path = merge::write_shard(&out, index, count, &identity, &setup, plan.len(), &runs)?;
        eprintln!(
            "gouraud: shard {index}/{count} of the report of {} ({} of {} runs) in {} ({:.0} s)",
            setup.scene,
            runs.len(),
            plan.len(),
            path.display(),
            started.elapsed().as_secs_f64()
        );
        return Ok(());
    }
    let runs: Vec<Run> = runs.into_iter().map(|(_, r)| r).collect();
    write_report(&setup, &runs, &out)?;
    eprintln!(
        "gouraud: report of {} ({} runs, {}x{}) in {} ({:.0} s)",
        setup.scene,
        runs.len(),
        setup.width,
        setup.height,
        out.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

/// Makes the runs `mine` (each with its place in the sweep), their pictures written into
/// `out` as the sweep goes, so that memory holds a few images, not all of them.
fn make_runs(
    sweep: &mut dyn Sweep,
    mine: &[(usize, RunSpec)],
    bench: &Bench,
    out: &Path,
) -> Result<Vec<(usize, Run)>, Failure> {
    let progress = crate::progress_bar(mine.len(), "{bar:30} {pos}/{len} {elapsed_precise} {msg}");
    let mut runs = Vec::with_capacity(mine.len());
    for &(k, spec) in mine {
        progress.set_message(format!("{}, level {}", MODES[spec.mode].1, spec.level));
        let (run, images) = sweep.run(spec, bench)?;
        for (path, image) in &images {
            gouraud::output::write_png(image, &out.join(path))?;
        }
        runs.push((k, run));
        progress.inc(1);
    }
    progress.finish_and_clear();
    Ok(runs)
}

/// The reference picture's file name.
fn reference_name(kind: ReferenceKind) -> &'static str {
    match kind {
        ReferenceKind::Exact => "exact.png",
        ReferenceKind::FullMeshPerFragment => "reference.png",
    }
}

/// The plot, report.json and report.md of a whole sweep (run here, or merged from shards).
fn write_report(setup: &Setup, runs: &[Run], out: &Path) -> Result<(), Failure> {
    let plot_note = plot::error_vs_time(setup, runs, &out.join("error_vs_time.png"))?;
    json::write_report(setup, runs, &out.join("report.json"))?;
    write::markdown(setup, runs, plot_note.as_deref(), &out.join("report.md"))
}
