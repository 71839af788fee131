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
#[path = "../common/failure.rs"]
mod failure;
mod figure;
mod formats;
mod info;
mod probe;
mod render;
mod report;
mod shard;
mod source;
mod sweep;
mod turntable;
mod view_flags;

use failure::{Failure, bad_input};
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use gouraud::Settings;
use gouraud::render::BatchOptions;
use gouraud::vk::GpuOptions;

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

#[derive(clap::Args, Clone, serde::Serialize, serde::Deserialize)]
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
    Render(render::RenderArgs),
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
    Bench(bench::BenchArgs),
    /// List the model readers: the extensions each takes, what it reads (normals, colours,
    /// materials) and what it leaves out.
    Formats,
    /// List the Vulkan devices, their drivers, and the features gouraud uses.
    Info {
        #[command(flatten)]
        device: DeviceArgs,
    },
}

/// `--width` or `--height`: 1 to 16384 pixels.
fn check_side(flag: &str, v: u32) -> Result<u32, Failure> {
    if (1..=16384).contains(&v) {
        Ok(v)
    } else {
        Err(bad_input(format!("{flag} {v}: must be in 1..=16384")))
    }
}

/// The texts of `items` joined by `separator`.
fn joined<T: std::fmt::Display>(items: impl IntoIterator<Item = T>, separator: &str) -> String {
    let texts: Vec<String> = items.into_iter().map(|item| item.to_string()).collect();
    texts.join(separator)
}

/// A progress bar of `len` steps, drawn by indicatif's `template`.
fn progress_bar(len: usize, template: &str) -> indicatif::ProgressBar {
    let style = indicatif::ProgressStyle::with_template(template)
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
    indicatif::ProgressBar::new(len as u64).with_style(style)
}

fn main() -> ExitCode {
    gouraud::platform::memory::fix_allocator_thresholds();
    // A reader that closes its end early (`gouraud probe ... | head`) ends the process as it
    // ends other Unix tools, by SIGPIPE, instead of making the next `println!` panic (Rust
    // ignores SIGPIPE by default); elsewhere a closed pipe is an ordinary write error.
    // SAFETY: before any other thread exists; SIG_DFL is a valid handler.
    #[cfg(unix)]
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    let settings = gouraud::Settings::from_vars(|name| std::env::var_os(name));
    match settings.map_err(Failure::from).and_then(|settings| {
        gouraud::trace::trace_stages(settings.trace_stages);
        run(cli, &settings)
    }) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => f.report("gouraud"),
    }
}

/// Drops the device, then fails on any validation message: dropped before the check, so that
/// leaks reported at device and instance destruction count too.
fn finish(gpu: std::sync::Arc<gouraud::Gpu>) -> Result<(), gouraud::Error> {
    let log = gpu.validation_log().clone();
    drop(gpu);
    gouraud::render::check_log(&log)
}

/// The batch renderer's options as the settings choose them (`GOURAUD_NO_CULL`,
/// `GOURAUD_NO_HOST_READ`), with `frames_in_flight`.
fn batch_options(settings: &Settings, frames_in_flight: usize) -> BatchOptions {
    BatchOptions {
        frames_in_flight,
        cull_clusters: !settings.no_cull,
        host_read: !settings.no_host_read,
        ..BatchOptions::default()
    }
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
        Command::Bench(args) => bench::run(args, settings),
        Command::Render(args) => render::run(args, settings),
    }
}
