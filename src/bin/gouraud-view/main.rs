//! `gouraud-view`: the interactive viewer. The same scene preparation, pipelines and colours
//! as `gouraud render`, drawn into a window (winit + ash-window + a UNORM swapchain) that the
//! mouse turns and the keys reconfigure; scriptable (`--frames`, `--screenshot`, `--orbit`)
//! for tests. docs/viewer.md has the usage and the key map.
//!
//! Exit status: 0 success, 1 a failure of the machine (no display, no Vulkan, any validation
//! message with `--validate`), 2 bad input (the scene, a mesh, an option).

mod app;
mod camera;
#[path = "../common/failure.rs"]
mod failure;
mod gfx;
mod keys;
mod meshes;
mod paint;
mod panel;
mod panes;
mod source;
mod student;
mod ui;
mod ui_layer;
mod view;

use failure::{Failure, bad_input};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::Context as _;
use clap::{CommandFactory, FromArgMatches, Parser};
use gouraud::lang::{Lang, Texts};
use gouraud::render::OverlaySet;
use winit::event_loop::EventLoop;

use crate::app::{App, UserEvent};
use crate::panes::{PaneMode, parse_split};

use gouraud::source::Source;

#[derive(Parser)]
#[command(
    name = "gouraud-view",
    version,
    about = "Interactive viewer: per-vertex lighting (ambient, Lambert, Phong), flat and Gouraud \
             shading, on Vulkan. Press h in the window for the key map."
)]
pub struct Args {
    /// A scene file (TOML, docs/scene-format.md) or a bare OBJ (shown in a default scene
    /// around it); none: the built-in Exercise 1 scene. Reloaded when it changes on disk.
    pub scene: Option<PathBuf>,
    /// Draw N frames, then exit (or, with --hold, keep the window open): for scripts and
    /// tests.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    pub frames: Option<u64>,
    /// Write the last frame presented (a copy of the swapchain image) to this PNG. Without
    /// --frames, implies --frames 1.
    #[arg(long, value_name = "OUT.png")]
    pub screenshot: Option<PathBuf>,
    /// Turn the camera about the vertical axis (the camera's up) through the target,
    /// right-handed: with --frames, by DEG in total (frame i of N at i*DEG/N, so the last
    /// frame is turned by exactly DEG); without, continuously at DEG per second.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub orbit: Option<f64>,
    /// Window size in pixels (default: the scene's `[output]` size). The surface may give the
    /// swapchain another size; frames and screenshots have the swapchain's.
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// Window position on the screen (a window manager may ignore it; Xvfb has none).
    #[arg(long, value_name = "X,Y", value_parser = parse_position, allow_hyphen_values = true)]
    pub position: Option<(i32, i32)>,
    /// With --frames: after half of them, resize the window to WxH (exercises swapchain
    /// recreation; the screenshot then has the new size).
    #[arg(long, value_name = "WxH", value_parser = parse_size, requires = "frames")]
    pub resize: Option<(u32, u32)>,
    /// With --frames: press these keys, one before each frame from the first (each
    /// character a key of the key map, e.g. "fnn3": flat, normals twice, specular off).
    #[arg(long, value_name = "KEYS", requires = "frames")]
    pub keys: Option<String>,
    /// With --frames: after the last frame keep the window open, showing it, until standard
    /// input is closed or the window is (scripts take an X screenshot meanwhile).
    #[arg(long)]
    pub hold: bool,
    /// Split the window into two or three panes side by side, each the same scene, camera
    /// and lights in one of flat, smooth, fragment, or diff (|smooth − fragment| × 16 per
    /// channel), e.g. flat,smooth,fragment. The v key switches between this and one view.
    #[arg(long, value_name = "MODES", value_parser = split_arg, conflicts_with = "shader")]
    pub split: Option<SplitModes>,
    /// A student's GLSL 330 vertex shader (the course's interface, docs/shaders.md): three
    /// panes, the lecture's, the student's and |lecture − student| × 16, reloaded when the
    /// file changes; what is wrong with it shows in the panel. The v key switches between
    /// this and one view.
    #[arg(long, value_name = "STUDENT.vert")]
    pub shader: Option<PathBuf>,
    /// The student's fragment shader (default: FragColor = vec4(fcolor, 1.0)).
    #[arg(long, value_name = "STUDENT.frag", requires = "shader")]
    pub frag: Option<PathBuf>,
    /// Seconds a frame of the student's shader may take before its process is stopped (the
    /// pane then says so until the file changes).
    #[arg(long, value_name = "S", default_value_t = 10.0, requires = "shader")]
    pub shader_timeout: f64,
    /// The process that draws the student's pane (not for direct use).
    #[arg(long, hide = true)]
    pub student_worker: bool,
    /// Overlays from the start: a comma-separated list of wireframe, normals, vertices,
    /// provoking, lights (the keys 4 to 8 toggle them).
    #[arg(long, value_name = "LIST", value_parser = OverlaySet::parse)]
    pub overlay: Option<OverlaySet>,
    /// With --frames: before the last frame, probe pixel X,Y of the window (as a click
    /// there does): its numbers go to the panel and standard error, its triangle is marked.
    #[arg(long, value_name = "X,Y", value_parser = parse_position, requires = "frames")]
    pub probe: Option<(i32, i32)>,
    /// With --frames: a left click at window pixel X,Y as the mouse makes one (the panel, if
    /// shown, sees it first): the pointer moves there before frame F and clicks after it, so
    /// frame F+1 shows what it did (F: 1 if not given). May be given more than once.
    #[arg(long, value_name = "X,Y[@F]", value_parser = parse_click, requires = "frames")]
    pub click: Vec<ScriptedClick>,
    /// Show the panel from the start (the default without --frames; u toggles it).
    #[arg(long, conflicts_with = "no_panel")]
    pub panel: bool,
    /// Hide the panel from the start (the default with --frames, so that a screenshot shows
    /// only the scene; u toggles it).
    #[arg(long)]
    pub no_panel: bool,
    /// With --frames: print the median frame time (and the spread) at the end, for
    /// measurements.
    #[arg(long, requires = "frames")]
    pub bench: bool,
    /// The language of the panel, the key help and the probe's text: en, ca (the lecture's:
    /// llum ambient, reflexió difosa, especular, focus, sombreig pla / de Gouraud) or es.
    /// Default: from LC_ALL, LC_MESSAGES or LANG; English otherwise.
    #[arg(long, value_name = "en|ca|es", value_parser = Lang::parse)]
    pub lang: Option<Lang>,
    /// Enable the Khronos validation layer with synchronization validation; any message
    /// makes the exit status 1.
    #[arg(long, env = "GOURAUD_VALIDATION", value_parser = gouraud::settings::validation_switch)]
    pub validate: bool,
    /// Use the device whose name contains NAME (case-insensitive), or device number NAME as
    /// listed by `gouraud info`.
    #[arg(long, value_name = "NAME")]
    pub device: Option<String>,
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("'{s}': expected WIDTHxHEIGHT, e.g. 640x480"))?;
    let side = |v: &str| match v.trim().parse::<u32>() {
        Ok(n) if (1..=16384).contains(&n) => Ok(n),
        _ => Err(format!(
            "'{s}': each side must be a whole number in 1..=16384"
        )),
    };
    Ok((side(w)?, side(h)?))
}

fn parse_position(s: &str) -> Result<(i32, i32), String> {
    let (x, y) = s
        .split_once(',')
        .ok_or_else(|| format!("'{s}': expected X,Y, e.g. 0,0"))?;
    let coord = |v: &str| {
        v.trim()
            .parse::<i32>()
            .map_err(|_| format!("'{s}': X and Y must be whole numbers"))
    };
    Ok((coord(x)?, coord(y)?))
}

/// `--click X,Y[@F]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScriptedClick {
    pub x: i32,
    pub y: i32,
    /// The frame (from 1) before which the pointer moves there; the click follows it.
    pub frame: u64,
}

fn parse_click(s: &str) -> Result<ScriptedClick, String> {
    // Without @F: frame 1.
    let (at, frame) = s.split_once('@').unwrap_or((s, "1"));
    let frame = frame
        .trim()
        .parse::<u64>()
        .ok()
        .filter(|f| *f >= 1)
        .ok_or_else(|| format!("'{s}': the frame after @ must be a whole number >= 1"))?;
    let (x, y) = parse_position(at)?;
    Ok(ScriptedClick { x, y, frame })
}

/// The panes of `--split`.
#[derive(Clone, Debug)]
pub struct SplitModes(pub Vec<PaneMode>);

fn split_arg(s: &str) -> Result<SplitModes, String> {
    parse_split(s).map(SplitModes)
}

/// `--lang` or the locale's: what `Args::lang` will be, found before clap parses (the key
/// map in `--help` is written in it).
fn lang_of(args: &[std::ffi::OsString]) -> Lang {
    let given = args.iter().enumerate().find_map(|(i, a)| {
        let a = a.to_str()?;
        match a.strip_prefix("--lang") {
            Some("") => args.get(i + 1)?.to_str().and_then(|v| Lang::parse(v).ok()),
            Some(rest) => Lang::parse(rest.strip_prefix('=')?).ok(),
            None => None,
        }
    });
    given.unwrap_or_else(|| Lang::from_locale_env(|name| std::env::var(name).ok()))
}

fn main() -> ExitCode {
    gouraud::platform::memory::fix_allocator_thresholds();
    // The key map is part of --help too, in the language asked for.
    let argv: Vec<std::ffi::OsString> = std::env::args_os().collect();
    let help = keys::help(&Texts::new(lang_of(&argv)));
    let matches = Args::command().after_help(help).get_matches_from(argv);
    let args = Args::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    match run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => f.report("gouraud-view"),
    }
}

fn run(mut args: Args) -> Result<(), Failure> {
    if args.student_worker {
        let settings = gouraud::Settings::from_vars(|name| std::env::var_os(name))?;
        return student::worker(&settings);
    }
    // Refused here, not where the pane makes its Duration (which panics past ~1.8e19 s).
    if Duration::try_from_secs_f64(args.shader_timeout).map_or(true, |d| d.is_zero()) {
        return Err(bad_input(format!(
            "--shader-timeout {}: must be a number of seconds above 0 and below 1e19",
            args.shader_timeout
        )));
    }
    if args.screenshot.is_some() && args.frames.is_none() {
        args.frames = Some(1);
    }
    if args.hold && args.frames.is_none() {
        return Err(bad_input("--hold needs --frames (or --screenshot)"));
    }
    if let Some(keys) = &args.keys
        && let Some(bad) = keys.chars().find(|c| keys::script_action(*c).is_none())
    {
        return Err(bad_input(format!(
            "--keys: '{bad}' is not a key of the key map (gouraud-view --help, or h in the \
             window)"
        )));
    }
    let settings = gouraud::Settings::from_vars(|name| std::env::var_os(name))?;
    gouraud::trace::trace_stages(settings.trace_stages);
    let options = settings.gpu_options(args.validate, args.device.clone());
    let source = Source::from_path(args.scene.clone());
    // A bad scene or mesh is reported before any window opens.
    let (scene, meshes) = source::load(&source)?;
    let event_loop = EventLoop::<UserEvent>::with_user_event()
        .build()
        .context(gouraud::platform::display::NO_DISPLAY)?;
    let mut app = App::new(
        args,
        options,
        source,
        scene,
        meshes,
        event_loop.create_proxy(),
    )?;
    let looped = event_loop.run_app(&mut app);
    app.finish(looped)
}
