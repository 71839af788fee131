//! `gouraud bench SCENE [--frames N] [--json]`: where the time of one scene goes, measured the
//! way the OpenGL 3.3 peer (`gl33.py bench`) measures it, plus the driver's floor for the
//! same geometry.
//!
//! - load_s: scene file, meshes, normals (everything before the device).
//! - setup_s: instance, device, pipeline, cluster order, upload.
//! - first_frame_s: the first frame (lavapipe compiles the shaders at the first draw).
//! - frame_median_s / frame_min_s: steady frames: record, render, wait, read back (to RGB8
//!   in host memory; no PNG), over N frames.
//! - gpu_median_s: the device time of those frames, from timestamp queries.
//! - floor_median_s (not with `--no-floor`): the same geometry with `shading.terms = []` (the pass-through variant
//!   that only transforms positions, no normals): what the driver needs for the triangles
//!   alone. Lit and floor frames alternate, so that the noise of a shared machine hits both.
//! - encode_s: PNG encoding of the last frame (median of 3, in memory).
//! - peak_rss_bytes: the peak resident set (Linux: VmHWM of /proc/self/status) after the first
//!   frame and `PEAK_FRAMES` more, before the floor scene is loaded (which would count a second
//!   copy of the meshes); null off Linux, where the text says "not measured on this OS".
//! - page_faults_per_frame: the process's minor page faults over the steady frames (lit and
//!   floor together) per frame: near 0 when the driver's per-frame memory stays mapped, in
//!   the thousands when the allocator hands it back and faults it in again every frame
//!   (`platform::memory::fix_allocator_thresholds`); null off Linux.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context as _;

use gouraud::Settings;
use gouraud::platform::memory;
use gouraud::render::{self, BatchOptions, BatchRenderer, PreparedScene};
use gouraud::scene::Terms;
use gouraud::trace::median;
use gouraud::vk::Gpu;

use crate::{DeviceArgs, Failure, bad_input, gpu_options, sweep};

#[derive(clap::Args)]
pub struct BenchArgs {
    /// The scene file (TOML) or a model file; the built-in scene when absent.
    scene: Option<PathBuf>,
    /// Load warnings are errors.
    #[arg(long)]
    strict: bool,
    /// The files a model names (glTF buffers, OBJ mtllib) may be outside its folder (as
    /// `allow_outside = true` in the scene file); by default only its folder and below.
    #[arg(long)]
    allow_outside: bool,
    /// Steady frames to measure (after the first).
    #[arg(long, default_value_t = 20)]
    frames: usize,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
    /// Leave out the pass-through floor (a second load and upload of the scene).
    #[arg(long)]
    no_floor: bool,
    /// How each cost grows with the triangles: the sphere shape at several sizes (see
    /// --sizes) x vertex, file and face normals x smooth and flat, each benchmarked in a
    /// process of its own; prints the table with log-log slopes.
    #[arg(long, conflicts_with = "scene")]
    sweep: bool,
    /// With --sweep: the sphere sizes, STACKSxSLICES,... (default
    /// 64x128,256x512,1024x2048,2048x4096: 16k to 16.8M triangles).
    #[arg(long, requires = "sweep", value_parser = sweep::parse_sizes)]
    sizes: Option<sweep::Sizes>,
    /// With --sweep: the image size (default 1920x1080).
    #[arg(long, requires = "sweep", value_name = "WxH", value_parser = parse_image_size)]
    size: Option<(u32, u32)>,
    /// With --sweep: write scaling.md, scaling.json and scaling.png into DIR.
    #[arg(long, requires = "sweep", value_name = "DIR")]
    out: Option<PathBuf>,
    #[command(flatten)]
    device: DeviceArgs,
}

pub fn run(args: BenchArgs, settings: &Settings) -> Result<(), Failure> {
    if args.frames == 0 {
        return Err(bad_input("--frames 0: must be at least 1"));
    }
    if args.sweep {
        return run_sweep(&args);
    }
    let report = measure(&args, settings)?;
    if args.json {
        // One flat JSON object, the fields in declaration order; absent or non-finite numbers
        // are null.
        let json = serde_json::to_string(&report)
            .expect("a flat struct of numbers and strings serialises");
        println!("{json}");
    } else {
        print!("{}", report.text());
    }
    Ok(())
}

/// `--size WxH`, each side 1..=16384.
fn parse_image_size(s: &str) -> Result<(u32, u32), String> {
    let side = 1..=16384;
    let size = sweep::parse_by(s).filter(|(w, h)| side.contains(w) && side.contains(h));
    size.ok_or_else(|| {
        format!("--size '{s}': expected WIDTHxHEIGHT, each 1..=16384, e.g. 1920x1080")
    })
}

/// `gouraud bench --sweep`: the scaling table, printed (or its JSON), and written to `--out`.
fn run_sweep(args: &BenchArgs) -> Result<(), Failure> {
    let sizes = args
        .sizes
        .as_ref()
        .map_or(&sweep::DEFAULT_SIZES[..], |s| s.0.as_slice());
    let work = tempfile::tempdir().context("cannot make a folder for the sweep's scenes")?;
    let image = args.size.unwrap_or((1920, 1080));
    let result = sweep::run(sizes, image, args.frames.min(5), work.path())?;
    if args.json {
        let json = serde_json::to_string(&result).context("the sweep as JSON")?;
        println!("{json}");
    } else {
        print!("{}", sweep::markdown(&result));
    }
    if let Some(dir) = &args.out {
        for path in sweep::write(&result, dir)? {
            eprintln!("gouraud: wrote {}", path.display());
        }
    }
    Ok(())
}

#[derive(serde::Serialize, serde::Deserialize)]
pub struct Report {
    pub scene: String,
    pub device: String,
    pub variant: String,
    /// None with `--no-floor`.
    pub floor_variant: Option<String>,
    pub frames: usize,
    pub load_s: f64,
    pub setup_s: f64,
    pub first_frame_s: f64,
    pub frame_median_s: f64,
    pub frame_min_s: f64,
    pub gpu_median_s: Option<f64>,
    pub floor_median_s: Option<f64>,
    pub floor_min_s: Option<f64>,
    pub encode_s: f64,
    pub peak_rss_bytes: Option<u64>,
    pub page_faults_per_frame: Option<f64>,
    pub triangles: usize,
    pub drawn_triangles: usize,
    pub vertices: usize,
    /// Bytes of the scene's vertex and index buffers on the device.
    pub uploaded_bytes: u64,
    pub width: u32,
    pub height: u32,
}

/// Lit frames drawn after the first before the peak memory is read.
const PEAK_FRAMES: usize = 3;

fn batch(
    gpu: &std::sync::Arc<Gpu>,
    prepared: &mut PreparedScene,
    settings: &Settings,
) -> anyhow::Result<BatchRenderer> {
    let options = BatchOptions {
        timestamps: true,
        ..crate::batch_options(settings, 1)
    };
    Ok(BatchRenderer::new(gpu, prepared, options)?)
}

/// Measures the scene `args` name (`args.frames` at least 1).
fn measure(args: &BenchArgs, settings: &Settings) -> anyhow::Result<Report> {
    let frames = args.frames;
    let t = Instant::now();
    let mut loaded = crate::source::load(args.scene.as_deref(), args.allow_outside)?;
    loaded.scene.strict |= args.strict;
    let scene = loaded.scene.clone();
    let mut prepared = crate::source::prepare(&mut loaded)?;
    let load_s = t.elapsed().as_secs_f64();
    trace_memory(settings, "loaded");
    let triangles = prepared.triangle_count();

    let t = Instant::now();
    let gpu = Gpu::new(&gpu_options(&args.device, settings))?;
    trace_memory(settings, "device");
    let device = gpu.info().name.clone();
    let mut lit = batch(&gpu, &mut prepared, settings)?;
    let setup_s = t.elapsed().as_secs_f64();
    trace_memory(settings, "uploaded");

    let vertices = lit.uploaded_vertices();
    let sizes = lit.scene_sizes();
    let uploaded_bytes =
        sizes.positions + sizes.normals.unwrap_or(0) + sizes.colors.unwrap_or(0) + sizes.indices;

    let t = Instant::now();
    lit.submit(0, &prepared)?;
    let mut image = lit.finish(0)?;
    let first_frame_s = t.elapsed().as_secs_f64();
    trace_memory(settings, "first frame");
    // The peak of steady frames too, which may hold more driver memory than the first.
    for _ in 0..PEAK_FRAMES {
        lit.submit(0, &prepared)?;
        lit.finish_into(0, &mut image)?;
    }
    // The process's peak resident set, in bytes; None where it is not measured (off Linux).
    let peak_rss_bytes = memory::peak_resident_kib().map(|kib| kib * 1024);
    trace_memory(settings, "steady frames");

    let mut floor = (!args.no_floor)
        .then(|| floor_renderer(&gpu, &scene, settings))
        .transpose()?;

    let (mut lit_times, mut gpu_times, mut floor_times) = (vec![], vec![], vec![]);
    let faults_before = memory::minor_faults();
    for _ in 0..frames {
        let t = Instant::now();
        lit.submit(0, &prepared)?;
        lit.finish_into(0, &mut image)?;
        lit_times.push(t.elapsed().as_secs_f64());
        if let Some(g) = lit.gpu_time_s(0)? {
            gpu_times.push(g);
        }
        if let Some((renderer, floor_prepared, floor_image)) = &mut floor {
            let t = Instant::now();
            renderer.submit(0, floor_prepared)?;
            renderer.finish_into(0, floor_image)?;
            floor_times.push(t.elapsed().as_secs_f64());
        }
    }
    let steady_frames = (lit_times.len() + floor_times.len()) as f64;
    let page_faults_per_frame = faults_before
        .zip(memory::minor_faults())
        .map(|(before, after)| after.saturating_sub(before) as f64 / steady_frames);
    let drawn_triangles = lit.drawn_triangles(0);

    let encode_s = encode_seconds(&image)?;

    let floor_variant = floor.map(|(_, floor_prepared, _)| floor_prepared.plan.variant_name());
    drop(lit);
    crate::finish(gpu)?;
    Ok(Report {
        scene: scene.display_name(),
        device,
        variant: prepared.plan.variant_name(),
        floor_variant,
        frames,
        load_s,
        setup_s,
        first_frame_s,
        frame_median_s: median(&lit_times),
        frame_min_s: lit_times.iter().copied().fold(f64::INFINITY, f64::min),
        gpu_median_s: (!gpu_times.is_empty()).then(|| median(&gpu_times)),
        floor_median_s: (!floor_times.is_empty()).then(|| median(&floor_times)),
        floor_min_s: (!floor_times.is_empty())
            .then(|| floor_times.iter().copied().fold(f64::INFINITY, f64::min)),
        encode_s,
        peak_rss_bytes,
        page_faults_per_frame,
        triangles,
        drawn_triangles,
        vertices,
        uploaded_bytes,
        width: prepared.width,
        height: prepared.height,
    })
}

/// The pass-through floor of `scene` (`shading.terms = []`: positions only), set up and
/// drawn once (its own first frame compiles its shaders; not measured).
fn floor_renderer(
    gpu: &std::sync::Arc<Gpu>,
    scene: &gouraud::Scene,
    settings: &Settings,
) -> anyhow::Result<(BatchRenderer, PreparedScene, render::RgbImage)> {
    let mut floor_scene = scene.clone();
    floor_scene.shading.terms = Terms::NONE;
    let mut prepared = render::prepare(&floor_scene)?;
    let mut renderer = batch(gpu, &mut prepared, settings)?;
    renderer.submit(0, &prepared)?;
    let image = renderer.finish(0)?;
    Ok((renderer, prepared, image))
}

/// PNG encoding of `image` in memory: the median of 3.
fn encode_seconds(image: &render::RgbImage) -> anyhow::Result<f64> {
    let mut times = Vec::new();
    for _ in 0..3 {
        let t = Instant::now();
        let mut png = Vec::with_capacity(image.as_raw().len() / 4);
        gouraud::output::encode_png(image, &mut png)?;
        times.push(t.elapsed().as_secs_f64());
    }
    Ok(median(&times))
}

/// With GOURAUD_TRACE_MEMORY=1, prints the resident set now and at its peak so far; with 2,
/// also the largest mappings and glibc's arenas (driver threads allocate from their own).
fn trace_memory(settings: &Settings, stage: &str) {
    let level = settings.trace_memory;
    if level == 0 {
        return;
    }
    eprintln!(
        "memory after {stage}: {} resident, {} peak",
        memory::mib_or_not_measured(memory::resident_kib(), 1),
        memory::mib_or_not_measured(memory::peak_resident_kib(), 1)
    );
    if level == 2 {
        for (kib, mapping) in memory::largest_mappings(8).unwrap_or_default() {
            eprintln!("  {kib:>8} kB  {mapping}");
        }
        memory::print_allocator_stats();
    }
}

impl Report {
    pub fn text(&self) -> String {
        let ms = |s: f64| format!("{:10.3} ms", s * 1e3);
        let mut out = String::new();
        let mut line = |k: &str, v: String| out.push_str(&format!("{k:<16}{v}\n"));
        line("scene", self.scene.clone());
        line("device", self.device.clone());
        line(
            "size",
            format!(
                "{}x{}, {} triangles ({} submitted after culling), {} vertices, {:.1} MiB \
                 uploaded",
                self.width,
                self.height,
                self.triangles,
                self.drawn_triangles,
                self.vertices,
                self.uploaded_bytes as f64 / (1024.0 * 1024.0)
            ),
        );
        let floor = self.floor_variant.as_ref().map(|f| format!(" (floor {f})"));
        let floor = floor.unwrap_or_default();
        line("variant", format!("{}{floor}", self.variant));
        line("load", ms(self.load_s));
        line("setup", ms(self.setup_s));
        line("first frame", ms(self.first_frame_s));
        line(
            "frame",
            format!(
                "{} median, {} min over {} frames",
                ms(self.frame_median_s).trim(),
                ms(self.frame_min_s).trim(),
                self.frames
            ),
        );
        if let Some(g) = self.gpu_median_s {
            line("gpu", format!("{} median (timestamps)", ms(g).trim()));
        }
        if let Some(floor) = self.floor_median_s {
            line(
                "floor",
                format!(
                    "{} median (pass-through shader; lit/floor = {:.2})",
                    ms(floor).trim(),
                    self.frame_median_s / floor
                ),
            );
        }
        line("png encode", ms(self.encode_s));
        let peak_kib = self.peak_rss_bytes.map(|b| b / 1024);
        line("peak memory", memory::mib_or_not_measured(peak_kib, 1));
        line(
            "page faults",
            match self.page_faults_per_frame {
                Some(f) => format!("{f:.0} per steady frame"),
                None => memory::NOT_MEASURED.to_string(),
            },
        );
        out
    }
}
