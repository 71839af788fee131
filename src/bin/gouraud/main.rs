//! `gouraud`: render a scene file to a PNG, headless, on any Vulkan device.
//!
//! Exit status: 0 success, 1 a failure of the machine (no device, device lost, cannot write),
//! 2 bad input (the scene, a mesh, an option).

mod assemble;
mod bench;
mod chart;
mod check;
mod compare;
mod explain;
mod figure;
mod formats;
mod info;
mod probe;
mod report;
mod shard;
mod source;
mod sweep;
mod turntable;
mod view_flags;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context as _;
use clap::{Parser, Subcommand, ValueEnum};
use gouraud::Settings;
use gouraud::render::{self, Renderer};
use gouraud::scene::{NormalSource, ShadingMode, Terms};
use gouraud::vk::{ColorFormat, Gpu, GpuOptions};

#[derive(Parser)]
#[command(
    name = "gouraud",
    version,
    about = "Per-vertex lighting (ambient, Lambert, Phong) with flat and Gouraud shading, on Vulkan"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Args, Clone)]
struct DeviceArgs {
    /// Enable the Khronos validation layer with synchronization validation; any message
    /// fails the command.
    #[arg(long, env = "GOURAUD_VALIDATION", value_parser = gouraud::settings::validation_switch)]
    validate: bool,
    /// Use the device whose name contains NAME (case-insensitive), or device number NAME as
    /// listed by `gouraud info`.
    #[arg(long, value_name = "NAME")]
    device: Option<String>,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene file, or a model (.obj, .ply, .stl, .gltf, .glb) framed and lit in a
    /// default scene, or with neither the built-in Exercise 1 scene, to a PNG.
    Render {
        /// The scene file (TOML, docs/scene-format.md) or model file; `-`: a model read from
        /// standard input, in the format --format names.
        scene: Option<PathBuf>,
        /// With `-`: the model's format, obj, ply, stl, gltf or glb (standard input has no
        /// extension to tell it by).
        #[arg(long, value_name = "obj|ply|stl|glb")]
        format: Option<String>,
        /// Also write the scene drawn (with the options applied) as a scene file, which
        /// `gouraud render` draws the same: a bare model's default scene, to edit.
        #[arg(long, value_name = "OUT.toml")]
        save_scene: Option<PathBuf>,
        /// Load warnings (a missing MTL, a material no MTL defines) are errors (as
        /// `strict = true` in the scene file).
        #[arg(long)]
        strict: bool,
        /// The files a model names (glTF buffers, OBJ mtllib) may be outside its folder (as
        /// `allow_outside = true` in the scene file); by default only its folder and below.
        #[arg(long)]
        allow_outside: bool,
        /// Output PNG; written atomically (a failed render leaves any existing file as it was);
        /// `-`: to standard output. With --turntable, a pattern with one frame number: %d or %0Nd (e.g.
        /// 'frames/%04d.png').
        #[arg(short, long, default_value = "gouraud.png")]
        output: PathBuf,
        /// Render N frames with the camera orbiting the target about the up axis, frame i at
        /// i * 360 / N degrees; frames in flight, PNG encoding on other threads.
        #[arg(long, value_name = "N", conflicts_with = "explain")]
        turntable: Option<u32>,
        /// With --turntable: render only frames I, I+N, I+2N, ... (one shard of N). "auto":
        /// I and N from a Slurm job array task or a Kubernetes Indexed Job (docs/cluster.md).
        #[arg(long, value_name = "I/N|auto", requires = "turntable")]
        shard: Option<String>,
        /// With --shard auto: N shards, the array or completion index being the shard index
        /// (needed for Kubernetes, and to re-run chosen shards of a Slurm array).
        #[arg(long, value_name = "N", requires = "shard")]
        shard_count: Option<usize>,
        /// With --turntable: the plain loop (one frame at a time, all triangles, encoding on
        /// the main thread): the baseline the batch path is measured against.
        #[arg(long, requires = "turntable")]
        serial: bool,
        /// Override [output] width.
        #[arg(long)]
        width: Option<u32>,
        /// Override [output] height.
        #[arg(long)]
        height: Option<u32>,
        /// Override shading.mode.
        #[arg(long)]
        mode: Option<ModeArg>,
        /// Override shading.normals.
        #[arg(long)]
        normals: Option<NormalsArg>,
        /// Override shading.terms: a comma-separated list of ambient, diffuse, specular
        /// (or "none").
        #[arg(long, value_name = "LIST", value_delimiter = ',')]
        terms: Option<Vec<TermArg>>,
        /// Print what the scene uses and what was left out (terms, lights, attributes,
        /// buffers, the pipeline variant).
        #[arg(long)]
        explain: bool,
        /// Also write each term apart, beside OUT: OUT-stem.ambient.png (with any emission),
        /// and OUT-stem.lightI.diffuse.png / .specular.png for each light. They sum to the
        /// final image wherever nothing clamps.
        #[arg(long)]
        decompose: bool,
        /// Draw overlays into the PNG, a comma-separated list of wireframe, normals, vertices
        /// (each vertex a dot in its lit colour), provoking (flat mode: the vertex whose colour
        /// a triangle takes) and lights (docs/teaching.md). Only where they draw do pixels
        /// change. `vectors` (with --pixel): the lecture's N, V, L, R (H with Blinn) as
        /// arrows at the probed point, with Φ and α.
        #[arg(long, value_name = "LIST", conflicts_with_all = ["turntable", "decompose"])]
        overlay: Option<String>,
        #[command(flatten)]
        figure: Box<figure::FigureArgs>,
        #[command(flatten)]
        camera: view_flags::CameraArgs,
        #[command(flatten)]
        picture: view_flags::PictureArgs,
        #[command(flatten)]
        device: DeviceArgs,
    },
    /// Explain pixels: for each --pixel, the triangle hit, its three vertices with every
    /// light's terms, the barycentric weights and the flat, smooth and per-fragment colours,
    /// and the byte the PNG holds there (docs/teaching.md).
    Probe(probe::ProbeArgs),
    /// Error against run time: sweep the tessellation of the scene's spheres and planes (or a
    /// level-of-detail ladder of its meshes) across flat, smooth and per-fragment shading, and
    /// measure each run's time and its error (RMSE, FLIP) against the exact picture (or the
    /// full mesh shaded per fragment): report.md, report.json, plots, heat maps in DIR.
    Report(report::ReportArgs),
    /// Check a student's own GLSL 330 vertex shader against the lecture, term by term: each
    /// scene (default: a built-in set covering the lecture) drawn with it and with gouraud's
    /// shader, ambient alone, + diffuse, + specular; exit 0 all within the tolerance, 1 a
    /// scene differs, 2 bad input (docs/shaders.md).
    Check(check::CheckArgs),
    /// The worker process of `check` (draws the student's pictures; not for direct use).
    #[command(hide = true)]
    CheckWorker,
    /// A golden-image check: B against the reference A by FLIP, RMSE or max error; exit 0
    /// within the threshold, 1 not, 2 bad input (unreadable, sizes differ).
    Compare(compare::CompareArgs),
    /// Assemble numbered frames (as `render --turntable` writes them) into one animation: an
    /// animated PNG (lossless) or a GIF (256 colours), by the extension of -o.
    Assemble(assemble::AssembleArgs),
    /// Measure load, setup, first frame, steady frames (wall and GPU time), the driver's floor
    /// for the same geometry, PNG encoding and peak memory of a scene.
    Bench {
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
    },
    /// List the model readers: the extensions each takes, what it reads (normals, colours,
    /// materials) and what it leaves out.
    Formats,
    /// List the Vulkan devices, their drivers, and the features gouraud uses.
    Info {
        #[command(flatten)]
        device: DeviceArgs,
    },
}

#[derive(Clone, Copy, ValueEnum)]
enum ModeArg {
    Flat,
    Smooth,
    /// Per fragment (Phong shading): the model evaluated at every pixel.
    Fragment,
}

#[derive(Clone, Copy, PartialEq, ValueEnum)]
enum TermArg {
    Ambient,
    Diffuse,
    Specular,
    /// No term (positions only).
    None,
}

#[derive(Clone, Copy, ValueEnum)]
enum NormalsArg {
    Face,
    Vertex,
    File,
}

/// An error with the exit status it calls for.
struct Failure {
    error: anyhow::Error,
    bad_input: bool,
}

impl<E: Into<anyhow::Error>> From<E> for Failure {
    fn from(e: E) -> Self {
        let error = e.into();
        let bad_input = gouraud::is_bad_input_chain(error.chain());
        Failure { error, bad_input }
    }
}

fn bad_input(message: String) -> Failure {
    Failure {
        error: anyhow::anyhow!(message),
        bad_input: true,
    }
}

/// A reader that closes its end early (`gouraud probe ... | head`) ends the process as it ends
/// other Unix tools, by SIGPIPE, instead of making the next `println!` panic (Rust ignores
/// SIGPIPE by default).
#[cfg(unix)]
fn end_quietly_on_a_closed_pipe() {
    // SAFETY: called first in main, before any other thread exists; SIG_DFL is a valid handler.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

/// Elsewhere a closed pipe is an ordinary write error.
#[cfg(not(unix))]
fn end_quietly_on_a_closed_pipe() {}

fn main() -> ExitCode {
    end_quietly_on_a_closed_pipe();
    let cli = Cli::parse();
    let settings = gouraud::Settings::from_vars(|name| std::env::var_os(name));
    match settings.map_err(Failure::from).and_then(|settings| {
        gouraud::trace::trace_stages(settings.trace_stages);
        run(cli, &settings)
    }) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("gouraud: error: {:#}", f.error);
            ExitCode::from(if f.bad_input { 2 } else { 1 })
        }
    }
}

/// `--size WxH`, each side 1..=16384.
fn parse_image_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("--size '{s}': expected WIDTHxHEIGHT, each 1..=16384, e.g. 1920x1080");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let side = |v: &str| match v.trim().parse::<u32>() {
        Ok(n) if (1..=16384).contains(&n) => Ok(n),
        _ => Err(bad()),
    };
    Ok((side(w)?, side(h)?))
}

/// `gouraud bench --sweep`: the scaling table, printed (or its JSON), and written to `out`.
fn run_sweep(
    sizes: Option<sweep::Sizes>,
    size: Option<(u32, u32)>,
    frames: usize,
    out: Option<&std::path::Path>,
    json: bool,
) -> Result<(), Failure> {
    let sizes = sizes.map_or_else(|| sweep::DEFAULT_SIZES.to_vec(), |s| s.0);
    let work = tempfile::tempdir().context("cannot make a folder for the sweep's scenes")?;
    let result = sweep::run(
        &sizes,
        size.unwrap_or((1920, 1080)),
        frames.min(5),
        work.path(),
    )?;
    if json {
        println!(
            "{}",
            serde_json::to_string(&result).context("the sweep as JSON")?
        );
    } else {
        print!("{}", sweep::markdown(&result));
    }
    if let Some(dir) = out {
        for path in sweep::write(&result, dir)? {
            eprintln!("gouraud: wrote {}", path.display());
        }
    }
    Ok(())
}

/// `render -o -`: the PNG (RGBA where given) to standard output, encoded whole first, so a
/// failed encoding writes nothing.
fn write_png_to_stdout(
    image: &render::RgbImage,
    rgba: Option<&image::RgbaImage>,
) -> anyhow::Result<()> {
    use std::io::Write as _;
    let mut bytes = Vec::new();
    match rgba {
        Some(rgba) => gouraud::output::encode_png_rgba(rgba, &mut bytes),
        None => gouraud::output::encode_png(image, &mut bytes),
    }
    .context("encoding the PNG")?;
    let mut out = std::io::stdout().lock();
    out.write_all(&bytes)
        .and_then(|()| out.flush())
        .context("writing the PNG to standard output")
}

fn gpu_options(args: &DeviceArgs, settings: &Settings) -> GpuOptions {
    settings.gpu_options(args.validate, args.device.clone())
}

fn run(cli: Cli, settings: &Settings) -> Result<(), Failure> {
    match cli.command {
        Command::Info { device } => {
            info::print(&gpu_options(&device, settings)).map_err(Failure::from)
        }
        Command::Formats => {
            print!("{}", formats::text());
            Ok(())
        }
        Command::Report(args) => report::run(args, settings),
        Command::Compare(args) => compare::run(args),
        Command::Check(args) => check::run(args, settings),
        Command::CheckWorker => check::worker(settings),
        Command::Assemble(args) => assemble::run(args),
        Command::Probe(args) => probe::run(args, settings),
        Command::Bench {
            scene,
            strict,
            allow_outside,
            frames,
            json,
            no_floor,
            sweep,
            sizes,
            size,
            out,
            device,
        } => {
            if frames == 0 {
                return Err(bad_input("--frames 0: must be at least 1".to_string()));
            }
            if sweep {
                return run_sweep(sizes, size, frames, out.as_deref(), json);
            }
            let options = bench::BenchOptions {
                frames,
                strict,
                allow_outside,
                floor: !no_floor,
                settings,
            };
            let report = bench::run(scene.as_deref(), options, &gpu_options(&device, settings))?;
            if json {
                println!("{}", report.json());
            } else {
                print!("{}", report.text());
            }
            Ok(())
        }
        Command::Render {
            scene,
            format,
            save_scene,
            strict,
            allow_outside,
            output,
            turntable,
            shard,
            shard_count,
            serial,
            width,
            height,
            mode,
            normals,
            terms,
            explain,
            decompose,
            overlay,
            figure,
            camera,
            picture,
            device,
        } => {
            let started = Instant::now();
            let to_stdout = output.as_os_str() == "-";
            if to_stdout {
                for (given, flag) in [
                    (turntable.is_some(), "--turntable"),
                    (decompose, "--decompose"),
                    (explain, "--explain"),
                ] {
                    if given {
                        return Err(bad_input(format!(
                            "-o - and {flag}: standard output takes one PNG and nothing else"
                        )));
                    }
                }
            }
            let (overlays, vectors) = match &overlay {
                Some(list) => gouraud::figure::parse_overlay_list(list)
                    .map_err(|e| bad_input(format!("--overlay {list:?}: {e}")))?,
                None => (render::OverlaySet::NONE, false),
            };
            let vectors = figure::VectorsArgs::check(vectors, figure.pixel, figure.at)?;
            if vectors.is_some() && picture.transparent {
                return Err(bad_input(
                    "--overlay vectors and --transparent: the figure is drawn on an opaque \
                     picture"
                        .into(),
                ));
            }
            // A turntable's pattern and shard are checked before anything is read or written.
            let turntable = match turntable {
                Some(0) => return Err(bad_input("--turntable 0: needs at least 1 frame".into())),
                Some(n) => {
                    let text = output.to_string_lossy().into_owned();
                    let pattern = turntable::Pattern::parse(&text).map_err(bad_input)?;
                    let shard = match &shard {
                        Some(s) => shard::resolve(s, shard_count)
                            .and_then(|s| shard::check_fits(s, n as usize, "frames"))
                            .map_err(bad_input)?,
                        None => (0, 1),
                    };
                    Some((n as usize, pattern, text, shard))
                }
                None => None,
            };
            let mut loaded =
                source::Loaded::open(scene.as_deref(), format.as_deref(), allow_outside)?;
            if loaded.from_stdin {
                for (given, flag) in [
                    (turntable.is_some(), "--turntable"),
                    (decompose, "--decompose"),
                    (save_scene.is_some(), "--save-scene"),
                ] {
                    if given {
                        return Err(bad_input(format!(
                            "{flag}: needs the model in a file (it reads it again, or names \
                             it); it came from standard input"
                        )));
                    }
                }
            }
            let bounds = loaded.bounds;
            let scene = &mut loaded.scene;
            scene.strict |= strict;
            for (flag, value) in [("--width", width), ("--height", height)] {
                if let Some(v) = value
                    && !(1..=16384).contains(&v)
                {
                    return Err(bad_input(format!("{flag} {v}: must be in 1..=16384")));
                }
            }
            if let Some(w) = width {
                scene.output.width = w;
            }
            if let Some(h) = height {
                scene.output.height = h;
            }
            if let Some(m) = mode {
                scene.shading.mode = match m {
                    ModeArg::Flat => ShadingMode::Flat,
                    ModeArg::Smooth => ShadingMode::Smooth,
                    ModeArg::Fragment => ShadingMode::Fragment,
                };
            }
            if let Some(n) = normals {
                scene.shading.normals = match n {
                    NormalsArg::Face => NormalSource::Face,
                    NormalsArg::Vertex => NormalSource::Vertex,
                    NormalsArg::File => NormalSource::File,
                };
            }
            if let Some(t) = terms {
                scene.shading.terms = Terms {
                    ambient: t.contains(&TermArg::Ambient),
                    diffuse: t.contains(&TermArg::Diffuse),
                    specular: t.contains(&TermArg::Specular),
                };
            }
            // After the size: a box fit depends on the aspect.
            camera.apply(scene, bounds)?;

            let scene = scene.clone();
            let saved_scene = match &save_scene {
                Some(path) => Some((
                    path,
                    gouraud::scene::scene_to_toml(&scene, "gouraud render")
                        .map_err(|e| bad_input(format!("--save-scene {}: {e}", path.display())))?,
                )),
                None => None,
            };
            if let Some((frames, pattern, text, shard)) = turntable {
                if let Some((path, text)) = &saved_scene {
                    gouraud::output::write_atomic(path, text.as_bytes())?;
                }
                return turntable::run(turntable::TurntableArgs {
                    scene: &scene,
                    frames,
                    shard,
                    pattern: &pattern,
                    pattern_text: &text,
                    serial,
                    gpu: gpu_options(&device, settings),
                    settings,
                })
                .map_err(Failure::from);
            }
            if figure.split.is_some() && (picture.transparent || loaded.from_stdin) {
                return Err(bad_input(
                    "--split: not with --transparent, nor with a model from standard input \
                     (each pane reads it)"
                        .into(),
                ));
            }
            let mut prepared = loaded.prepare()?;
            prepared.transparent = picture.transparent;
            let gpu = Gpu::new(&gpu_options(&device, settings))?;
            let samples = picture.samples(&gpu)?;
            if let Some(figure::Panes(panes)) = &figure.split {
                let labels = figure
                    .labels
                    .then(|| gouraud::lang::Texts::new(figure::lang_or_locale(figure.lang)));
                let image = figure::render_split(&scene, panes, labels.as_ref(), |p| {
                    Renderer::with_samples(&gpu, p, ColorFormat::Unorm8, overlays, samples)
                })?;
                let log = gpu.validation_log().clone();
                drop(gpu);
                render::check_log(&log)?;
                if to_stdout {
                    write_png_to_stdout(&image, None)?;
                } else {
                    gouraud::output::write_png(&image, &output)?;
                }
                eprintln!(
                    "gouraud: {} -> {} ({} panes of {}x{}, {}x{})",
                    scene.display_name(),
                    output.display(),
                    panes.len(),
                    prepared.width,
                    prepared.height,
                    image.width(),
                    image.height()
                );
                return Ok(());
            }
            let drawing = || {
                format!(
                    "drawing {} ({}x{}, {} triangles)",
                    scene.display_name(),
                    prepared.width,
                    prepared.height,
                    prepared.triangle_count()
                )
            };
            let mut renderer =
                Renderer::with_samples(&gpu, &prepared, ColorFormat::Unorm8, overlays, samples)
                    .with_context(drawing)?;
            renderer.render_frame(&prepared).with_context(drawing)?;
            let rgba = if picture.transparent {
                Some(renderer.read_rgba8()?)
            } else {
                None
            };
            let mut image = match rgba {
                Some(_) => render::RgbImage::new(0, 0),
                None => renderer.read_rgb8()?,
            };
            if let Some(v) = &vectors {
                v.draw(&prepared, &mut image)?;
            }
            if explain {
                explain::print(&scene, &prepared, &renderer);
            }
            drop(renderer);
            // Every image is made before any is written: a failure writes nothing.
            let mut images = vec![(output.clone(), image)];
            if decompose {
                for part in render::decompose::parts(&scene) {
                    let prepared = render::prepare(&part.scene)?;
                    let image = render::render_prepared(&gpu, &prepared)?;
                    images.push((render::decompose::part_path(&output, &part.name), image));
                }
            }
            // Dropped before the check, so that leaks reported at device and instance
            // destruction count too.
            let log = gpu.validation_log().clone();
            drop(gpu);
            render::check_log(&log)?;
            let rendering = || format!("rendering {}", scene.display_name());
            if to_stdout {
                write_png_to_stdout(&images[0].1, rgba.as_ref()).with_context(rendering)?;
            } else if let Some(rgba) = &rgba {
                gouraud::output::write_png_rgba(rgba, &output).with_context(rendering)?;
            } else {
                // All or nothing: with --decompose a disk that fills leaves none of the set.
                gouraud::output::write_pngs(&images).with_context(rendering)?;
            }
            if let Some((path, text)) = &saved_scene {
                gouraud::output::write_atomic(path, text.as_bytes())?;
                eprintln!("gouraud: wrote {}", path.display());
            }
            for (path, _) in &images[1..] {
                eprintln!("gouraud: wrote {}", path.display());
            }
            eprintln!(
                "gouraud: {} -> {} ({}x{}, {} triangles, {:.0} ms)",
                scene.display_name(),
                if to_stdout {
                    "standard output".into()
                } else {
                    output.display().to_string()
                },
                prepared.width,
                prepared.height,
                prepared.triangle_count(),
                started.elapsed().as_secs_f64() * 1e3
            );
            Ok(())
        }
    }
}
