//! `gouraud`: render a scene file to a PNG, headless, on any Vulkan device.
//!
//! Exit status: 0 success, 1 a failure of the machine (no device, device lost, cannot write),
//! 2 bad input (the scene, a mesh, an option).

mod explain;
mod info;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context as _;
use clap::{Parser, Subcommand, ValueEnum};
use gouraud::render::{self, Renderer};
use gouraud::scene::{NormalSource, Scene, ShadingMode, Terms};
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
    /// Enable the Khronos validation layer with synchronization validation (also
    /// GOURAUD_VALIDATION=1); any message fails the command.
    #[arg(long)]
    validate: bool,
    /// Use the device whose name contains NAME (case-insensitive), or device number NAME as
    /// listed by `gouraud info`.
    #[arg(long, value_name = "NAME")]
    device: Option<String>,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene file (or, with none, the built-in Exercise 1 scene) to a PNG.
    Render {
        /// The scene file (TOML, docs/scene-format.md).
        scene: Option<PathBuf>,
        /// Output PNG; written atomically (a failed render leaves any existing file as it was).
        #[arg(short, long, default_value = "gouraud.png")]
        output: PathBuf,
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
        #[arg(long, value_name = "LIST")]
        terms: Option<String>,
        /// Print what the scene uses and what was left out (terms, lights, attributes,
        /// buffers, the pipeline variant).
        #[arg(long)]
        explain: bool,
        #[command(flatten)]
        device: DeviceArgs,
    },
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
        let bad_input = error
            .downcast_ref::<gouraud::Error>()
            .map(|e| e.is_bad_input())
            .or_else(|| {
                error
                    .downcast_ref::<gouraud::vk::VkError>()
                    .map(|e| e.is_bad_input())
            })
            .or_else(|| {
                error
                    .downcast_ref::<gouraud::scene::SceneError>()
                    .map(|_| true)
            })
            .unwrap_or(false);
        Failure { error, bad_input }
    }
}

fn bad_input(message: String) -> Failure {
    Failure {
        error: anyhow::anyhow!(message),
        bad_input: true,
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("gouraud: error: {:#}", f.error);
            ExitCode::from(if f.bad_input { 2 } else { 1 })
        }
    }
}

fn gpu_options(args: &DeviceArgs) -> GpuOptions {
    let env_validate = std::env::var("GOURAUD_VALIDATION").is_ok_and(|v| v == "1");
    GpuOptions {
        validate: args.validate || env_validate,
        device: args.device.clone(),
        no_provoking_vertex_ext: std::env::var("GOURAUD_NO_PROVOKING_VERTEX")
            .is_ok_and(|v| v == "1"),
        ..Default::default()
    }
}

fn parse_terms(list: &str) -> Result<Terms, Failure> {
    let mut terms = Terms {
        ambient: false,
        diffuse: false,
        specular: false,
    };
    if list.trim() == "none" {
        return Ok(terms);
    }
    for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        match name {
            "ambient" => terms.ambient = true,
            "diffuse" => terms.diffuse = true,
            "specular" => terms.specular = true,
            other => {
                return Err(bad_input(format!(
                    "--terms: unknown term '{other}' (expected ambient, diffuse, specular or none)"
                )));
            }
        }
    }
    Ok(terms)
}

fn run(cli: Cli) -> Result<(), Failure> {
    match cli.command {
        Command::Info { device } => info::print(&gpu_options(&device)).map_err(Failure::from),
        Command::Render {
            scene,
            output,
            width,
            height,
            mode,
            normals,
            terms,
            explain,
            device,
        } => {
            let started = Instant::now();
            let mut scene = match &scene {
                Some(path) => Scene::from_file(path)?,
                None => Scene::builtin_default(),
            };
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
                scene.shading.terms = parse_terms(&t)?;
            }

            let prepared = render::prepare(&scene)?;
            let gpu = Gpu::new(&gpu_options(&device))?;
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
                Renderer::new(&gpu, &prepared, ColorFormat::Unorm8).with_context(drawing)?;
            renderer.render_frame().with_context(drawing)?;
            let image = render::RgbImage {
                width: prepared.width,
                height: prepared.height,
                pixels: renderer.read_rgb8()?,
            };
            if explain {
                explain::print(&scene, &prepared, &renderer);
            }
            // Dropped before the check, so that leaks reported at device and instance
            // destruction count too.
            let log = gpu.validation_log().clone();
            drop(renderer);
            drop(gpu);
            render::check_log(&log)?;
            gouraud::output::write_png(&image, &output)
                .with_context(|| format!("rendering {}", scene.display_name()))?;
            eprintln!(
                "gouraud: {} -> {} ({}x{}, {} triangles, {:.0} ms)",
                scene.display_name(),
                output.display(),
                prepared.width,
                prepared.height,
                prepared.triangle_count(),
                started.elapsed().as_secs_f64() * 1e3
            );
            Ok(())
        }
    }
}
