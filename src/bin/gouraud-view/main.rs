//! `gouraud-view`: the interactive viewer. The same scene preparation, pipelines and colours
//! as `gouraud render`, drawn into a window (winit + ash-window + a UNORM swapchain) that the
//! mouse turns and the keys reconfigure; scriptable (`--frames`, `--screenshot`, `--orbit`)
//! for tests. docs/viewer.md has the usage and the key map.
//!
//! Exit status: 0 success, 1 a failure of the machine (no display, no Vulkan, any validation
//! message with `--validate`), 2 bad input (the scene, a mesh, an option).

mod camera;
mod gfx;
mod keys;
mod source;
mod view;

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::Context as _;
use clap::{CommandFactory, FromArgMatches, Parser};
use gouraud::render::{self, PreparedScene, RgbImage};
use gouraud::scene::Camera;
use gouraud::vk::{GpuOptions, ValidationListener, ValidationLog};
use winit::application::ApplicationHandler;
use winit::dpi::{PhysicalPosition, PhysicalSize};
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop, EventLoopProxy};
use winit::keyboard::ModifiersState;
use winit::window::{Window, WindowId};

use crate::gfx::{Drawn, Gfx};
use crate::keys::Action;
use crate::source::{Source, Watch};
use crate::view::View;

/// How often the scene's files are checked for changes.
const RELOAD_POLL: Duration = Duration::from_millis(500);
/// How often the frame time in the title is refreshed.
const TITLE_EVERY: Duration = Duration::from_millis(250);
/// Degrees of orbit per pixel of mouse drag.
const DEG_PER_PIXEL: f64 = 0.4;

#[derive(Parser)]
#[command(
    name = "gouraud-view",
    version,
    about = "Interactive viewer: per-vertex lighting (ambient, Lambert, Phong), flat and Gouraud \
             shading, on Vulkan. Press h in the window for the key map."
)]
struct Args {
    /// A scene file (TOML, docs/scene-format.md) or a bare OBJ (shown in a default scene
    /// around it); none: the built-in Exercise 1 scene. Reloaded when it changes on disk.
    scene: Option<PathBuf>,
    /// Draw N frames, then exit (or, with --hold, keep the window open): for scripts and
    /// tests.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    frames: Option<u64>,
    /// Write the last frame presented (a copy of the swapchain image) to this PNG. Without
    /// --frames, implies --frames 1.
    #[arg(long, value_name = "OUT.png")]
    screenshot: Option<PathBuf>,
    /// Turn the camera about the vertical axis (the camera's up) through the target,
    /// right-handed: with --frames, by DEG in total (frame i of N at i*DEG/N, so the last
    /// frame is turned by exactly DEG); without, continuously at DEG per second.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    orbit: Option<f64>,
    /// Window size in pixels (default: the scene's [output] size). The surface may give the
    /// swapchain another size; frames and screenshots have the swapchain's.
    #[arg(long, value_name = "WxH", value_parser = parse_size)]
    size: Option<(u32, u32)>,
    /// Window position on the screen (a window manager may ignore it; Xvfb has none).
    #[arg(long, value_name = "X,Y", value_parser = parse_position, allow_hyphen_values = true)]
    position: Option<(i32, i32)>,
    /// With --frames: after half of them, resize the window to WxH (exercises swapchain
    /// recreation; the screenshot then has the new size).
    #[arg(long, value_name = "WxH", value_parser = parse_size, requires = "frames")]
    resize: Option<(u32, u32)>,
    /// With --frames: press these keys, one before each frame from the first (each
    /// character a key of the key map, e.g. "fnn3": flat, normals twice, specular off).
    #[arg(long, value_name = "KEYS", requires = "frames")]
    keys: Option<String>,
    /// With --frames: after the last frame keep the window open, showing it, until standard
    /// input is closed or the window is (scripts take an X screenshot meanwhile).
    #[arg(long)]
    hold: bool,
    /// Enable the Khronos validation layer with synchronization validation (also
    /// GOURAUD_VALIDATION=1); any message makes the exit status 1.
    #[arg(long)]
    validate: bool,
    /// Use the device whose name contains NAME (case-insensitive), or device number NAME as
    /// listed by `gouraud info`.
    #[arg(long, value_name = "NAME")]
    device: Option<String>,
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

fn main() -> ExitCode {
    // The key map is part of --help too.
    let matches = Args::command().after_help(keys::help()).get_matches();
    let args = match Args::from_arg_matches(&matches) {
        Ok(a) => a,
        Err(e) => e.exit(),
    };
    match run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("gouraud-view: error: {:#}", f.error);
            ExitCode::from(if f.bad_input { 2 } else { 1 })
        }
    }
}

fn run(mut args: Args) -> Result<(), Failure> {
    if args.screenshot.is_some() && args.frames.is_none() {
        args.frames = Some(1);
    }
    if args.hold && args.frames.is_none() {
        return Err(Failure {
            error: anyhow::anyhow!("--hold needs --frames (or --screenshot)"),
            bad_input: true,
        });
    }
    if let Some(keys) = &args.keys
        && let Some(bad) = keys.chars().find(|c| script_action(*c).is_none())
    {
        return Err(Failure {
            error: anyhow::anyhow!(
                "--keys: '{bad}' is not a key of the key map (gouraud-view --help, or h in the \
                 window)"
            ),
            bad_input: true,
        });
    }
    let env_validate = std::env::var("GOURAUD_VALIDATION").is_ok_and(|v| v == "1");
    let options = GpuOptions {
        validate: args.validate || env_validate,
        device: args.device.clone(),
        no_provoking_vertex_ext: std::env::var("GOURAUD_NO_PROVOKING_VERTEX")
            .is_ok_and(|v| v == "1"),
        force_staging: std::env::var("GOURAUD_FORCE_STAGING").is_ok_and(|v| v == "1"),
        validation_listener: ValidationListener::stderr(),
    };
    let source = Source::from_arg(args.scene.clone());
    let (scene, prepared) = source.load()?;
    let watch = Watch::new(&source, Some(&scene));

    let event_loop = EventLoop::<UserEvent>::with_user_event()
        .build()
        .context("cannot open the display (is DISPLAY or WAYLAND_DISPLAY set?)")?;
    let mut app = App {
        proxy: event_loop.create_proxy(),
        args,
        options,
        source,
        watch,
        view: View::new(scene),
        prepared,
        gfx: None,
        window: None,
        log: None,
        failure: None,
        cursor: None,
        drag: None,
        modifiers: ModifiersState::empty(),
        redraw: true,
        presented: 0,
        capture_to: None,
        started: Instant::now(),
        unmeasured_frame: None,
        frame_ms: None,
        title_at: Instant::now(),
        next_poll: Instant::now() + RELOAD_POLL,
        holding: false,
        stdin_closed: false,
        keys_pressed: 0,
    };
    let looped = event_loop.run_app(&mut app);
    // Teardown in order: the Vulkan objects (waiting for the device) and with them the
    // surface, then the window the surface was made for. The log outlives both, so that
    // messages from destruction count too.
    let log = app.log.take();
    drop(app.gfx.take());
    drop(app.window.take());
    if let Some(failure) = app.failure.take() {
        return Err(failure);
    }
    looped.context("the window's event loop failed")?;
    if let Some(log) = log {
        render::check_log(&log)?;
    }
    Ok(())
}

#[derive(Debug)]
enum UserEvent {
    /// Standard input reached its end (ends a --hold).
    StdinClosed,
}

#[derive(Clone, Copy, PartialEq)]
enum Drag {
    Orbit,
    Pan,
}

struct App {
    args: Args,
    options: GpuOptions,
    source: Source,
    watch: Watch,
    view: View,
    prepared: PreparedScene,
    // Dropped (explicitly, in `run`) before the window.
    gfx: Option<Gfx>,
    window: Option<Window>,
    log: Option<Arc<ValidationLog>>,
    failure: Option<Failure>,
    proxy: EventLoopProxy<UserEvent>,
    cursor: Option<PhysicalPosition<f64>>,
    drag: Option<Drag>,
    modifiers: ModifiersState,
    /// Something changed: draw a frame.
    redraw: bool,
    /// Frames presented so far.
    presented: u64,
    /// The next presented frame is saved here.
    capture_to: Option<PathBuf>,
    started: Instant,
    /// When the last frame started, if its time has not been counted yet.
    unmeasured_frame: Option<Instant>,
    /// Smoothed frame time.
    frame_ms: Option<f64>,
    title_at: Instant,
    next_poll: Instant,
    /// --hold: the scripted frames are done and the window stays.
    holding: bool,
    stdin_closed: bool,
    /// How many of --keys have been pressed.
    keys_pressed: usize,
}

impl App {
    fn fail(&mut self, event_loop: &ActiveEventLoop, failure: Failure) {
        if self.failure.is_none() {
            self.failure = Some(failure);
        }
        event_loop.exit();
    }

    fn scripted_frames(&self) -> Option<u64> {
        self.args.frames
    }

    /// Whether frames follow each other without waiting for input.
    fn continuous(&self) -> bool {
        if self.holding {
            return false;
        }
        match self.scripted_frames() {
            Some(n) => self.presented < n,
            None => self.args.orbit.is_some(),
        }
    }

    /// The camera for the next frame: the orbit camera, plus the scripted orbit.
    fn frame_camera(&self) -> Camera {
        let extra = match (self.args.orbit, self.scripted_frames()) {
            (None, _) => 0.0,
            (Some(deg), Some(n)) => deg * ((self.presented + 1).min(n) as f64) / n as f64,
            (Some(deg_per_s), None) => deg_per_s * self.started.elapsed().as_secs_f64(),
        };
        self.view.camera.camera_with_yaw(extra)
    }

    fn start(&mut self, event_loop: &ActiveEventLoop) -> anyhow::Result<()> {
        let (w, h) = self
            .args
            .size
            .unwrap_or((self.view.scene.output.width, self.view.scene.output.height));
        let mut attributes = Window::default_attributes()
            .with_title(self.view.title(None))
            .with_inner_size(PhysicalSize::new(w, h));
        if let Some((x, y)) = self.args.position {
            attributes = attributes.with_position(PhysicalPosition::new(x, y));
        }
        let window = event_loop
            .create_window(attributes)
            .context("cannot create the window")?;
        let gfx = Gfx::new(&window, &self.prepared, &self.options)?;
        self.log = Some(gfx.validation_log());
        self.gfx = Some(gfx);
        self.window = Some(window);
        if self.args.hold {
            let proxy = self.proxy.clone();
            std::thread::spawn(move || {
                let _ = std::io::copy(&mut std::io::stdin(), &mut std::io::sink());
                let _ = proxy.send_event(UserEvent::StdinClosed);
            });
        }
        if self.scripted_frames().is_none() {
            eprintln!("gouraud-view: press h (or ?) in the window for the key map");
        }
        Ok(())
    }

    /// Draws one frame if there is anything to draw on.
    fn frame(&mut self, event_loop: &ActiveEventLoop) -> anyhow::Result<()> {
        let Some(gfx) = self.gfx.as_mut() else {
            return Ok(());
        };
        let Some(extent) = gfx.extent()? else {
            // Minimised: nothing to draw until the window has an area again.
            return Ok(());
        };
        // Scripted keys: key k just before frame k (counted in presented frames, so a
        // skipped frame does not press it twice).
        while let Some(key) = self
            .args
            .keys
            .as_ref()
            .and_then(|k| k.chars().nth(self.keys_pressed))
            && self.keys_pressed as u64 <= self.presented
        {
            self.keys_pressed += 1;
            if let Some(action) = script_action(key) {
                self.key(event_loop, action)?;
            }
        }
        let camera = self.frame_camera();
        if let Err(e) = self
            .prepared
            .set_camera(&camera, extent.width, extent.height)
        {
            // A view the matrices cannot hold (an extreme zoom): back to the scene's.
            eprintln!("gouraud-view: {e}; the view is reset");
            self.view.camera.reset();
            self.redraw = true;
            return Ok(());
        }
        let last_scripted = self.scripted_frames() == Some(self.presented + 1);
        if last_scripted && let Some(path) = &self.args.screenshot {
            self.capture_to = Some(path.clone());
        }
        let now = Instant::now();
        if let Some(previous) = self.unmeasured_frame.replace(now) {
            // Back to back with the previous frame: the interval is its time.
            self.record_frame_time(now - previous);
        }
        let gfx = self.gfx.as_mut().expect("checked above");
        match gfx.draw(&self.prepared, self.capture_to.is_some())? {
            Drawn::Skipped => self.redraw = true,
            Drawn::Presented(image) => {
                self.presented += 1;
                if let (Some(image), Some(path)) = (image, self.capture_to.take()) {
                    self.save(&image, &path)?;
                }
                self.after_scripted_frame(event_loop);
            }
        }
        Ok(())
    }

    fn after_scripted_frame(&mut self, event_loop: &ActiveEventLoop) {
        let Some(n) = self.scripted_frames() else {
            return;
        };
        if let Some((w, h)) = self.args.resize
            && self.presented == n / 2
            && let Some(window) = &self.window
        {
            let _ = window.request_inner_size(PhysicalSize::new(w, h));
        }
        if self.presented >= n {
            if self.args.hold && !self.stdin_closed {
                self.holding = true;
            } else {
                event_loop.exit();
            }
        }
    }

    fn save(&self, image: &RgbImage, path: &Path) -> anyhow::Result<()> {
        gouraud::output::write_png(image, path)?;
        eprintln!(
            "gouraud-view: screenshot {} ({}x{})",
            path.display(),
            image.width(),
            image.height()
        );
        Ok(())
    }

    fn record_frame_time(&mut self, time: Duration) {
        let ms = time.as_secs_f64() * 1e3;
        self.frame_ms = Some(match self.frame_ms {
            Some(old) => 0.75 * old + 0.25 * ms,
            None => ms,
        });
        if self.title_at.elapsed() >= TITLE_EVERY {
            self.update_title();
        }
    }

    fn update_title(&mut self) {
        if let Some(window) = &self.window {
            window.set_title(&self.view.title(self.frame_ms));
        }
        self.title_at = Instant::now();
    }

    /// Prepares the working scene again (a new plan) and uploads it. A change the scene
    /// cannot take (e.g. lighting an object with a zero scale) is undone, with its reason.
    fn rebuild(&mut self, before: View) -> anyhow::Result<()> {
        match render::prepare(&self.view.scene) {
            Ok(prepared) => {
                if let Some(gfx) = self.gfx.as_mut() {
                    gfx.rebuild_scene(&prepared)?;
                }
                self.prepared = prepared;
            }
            Err(e) => {
                eprintln!("gouraud-view: cannot show that: {e}");
                self.view = before;
            }
        }
        Ok(())
    }

    fn poll_reload(&mut self) -> anyhow::Result<()> {
        if !self.watch.changed() {
            return Ok(());
        }
        match self.source.load() {
            Err(e) => eprintln!("gouraud-view: reload failed, keeping the last good scene: {e}"),
            Ok((scene, prepared)) => {
                if let Some(gfx) = self.gfx.as_mut() {
                    gfx.rebuild_scene(&prepared)?;
                }
                self.prepared = prepared;
                self.view.replace(scene);
                self.watch = Watch::new(&self.source, Some(&self.view.loaded));
                eprintln!("gouraud-view: reloaded {}", self.view.loaded.display_name());
                self.redraw = true;
                self.update_title();
            }
        }
        Ok(())
    }

    fn key(&mut self, event_loop: &ActiveEventLoop, action: Action) -> anyhow::Result<()> {
        let before = self.view.clone();
        match action {
            Action::Quit => event_loop.exit(),
            Action::Help => print!("{}", keys::help()),
            Action::ResetView => self.view.camera.reset(),
            Action::Screenshot => self.capture_to = Some(next_screenshot_path()),
            Action::NextLight => self.view.select_next_light(),
            Action::ToggleLightSpace => {
                if !self.view.toggle_light_space() {
                    eprintln!("gouraud-view: the scene has no light");
                }
                self.view.sync_lights(&mut self.prepared);
            }
            Action::MoveLight(steps) => {
                if !self.view.move_light(steps) {
                    eprintln!("gouraud-view: the scene has no light");
                }
                self.view.sync_lights(&mut self.prepared);
            }
            Action::ToggleMode => {
                self.view.toggle_mode();
                self.rebuild(before)?;
            }
            Action::CycleNormals => {
                self.view.cycle_normals();
                self.rebuild(before)?;
            }
            Action::ToggleTerm(t) => {
                self.view.toggle_term(t);
                self.rebuild(before)?;
            }
            Action::CyclePreset => {
                self.view.cycle_preset();
                self.rebuild(before)?;
            }
        }
        self.redraw = true;
        self.update_title();
        Ok(())
    }

    fn mouse_moved(&mut self, position: PhysicalPosition<f64>) {
        let last = self.cursor.replace(position);
        let (Some(drag), Some(last)) = (self.drag, last) else {
            return;
        };
        let (dx, dy) = (position.x - last.x, position.y - last.y);
        match drag {
            // The object follows the mouse: dragging right turns it right (the eye goes
            // left), dragging down tips its top towards the viewer (the eye goes up).
            Drag::Orbit => self
                .view
                .camera
                .orbit(-dx * DEG_PER_PIXEL, dy * DEG_PER_PIXEL),
            Drag::Pan => {
                let height = self.window.as_ref().map_or(1, |w| w.inner_size().height);
                self.view.camera.pan_pixels(dx, dy, height);
            }
        }
        self.redraw = true;
    }

    fn window_event_inner(
        &mut self,
        event_loop: &ActiveEventLoop,
        event: WindowEvent,
    ) -> anyhow::Result<()> {
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                if let Some(gfx) = self.gfx.as_mut() {
                    gfx.resized(size.width, size.height);
                }
                self.redraw = true;
            }
            WindowEvent::RedrawRequested => self.frame(event_loop)?,
            WindowEvent::ModifiersChanged(m) => self.modifiers = m.state(),
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                if let Some(action) = keys::action_for(&event.logical_key) {
                    self.key(event_loop, action)?;
                }
            }
            WindowEvent::MouseInput { state, button, .. } => {
                self.drag = match (state, button) {
                    (ElementState::Released, _) => None,
                    (ElementState::Pressed, MouseButton::Left) if !self.modifiers.shift_key() => {
                        Some(Drag::Orbit)
                    }
                    (ElementState::Pressed, MouseButton::Left | MouseButton::Right)
                    | (ElementState::Pressed, MouseButton::Middle) => Some(Drag::Pan),
                    (ElementState::Pressed, _) => self.drag,
                };
            }
            WindowEvent::CursorMoved { position, .. } => self.mouse_moved(position),
            WindowEvent::CursorLeft { .. } => self.cursor = None,
            WindowEvent::MouseWheel { delta, .. } => {
                let notches = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y as f64,
                    MouseScrollDelta::PixelDelta(p) => p.y / 40.0,
                };
                // Wheel up (away from the user) comes closer.
                self.view.camera.zoom_by(0.9f64.powf(notches));
                self.redraw = true;
            }
            _ => {}
        }
        Ok(())
    }
}

fn script_action(key: char) -> Option<Action> {
    keys::action_for(&winit::keyboard::Key::Character(
        key.to_string().as_str().into(),
    ))
}

/// The first `gouraud-view-NNN.png` in the current folder that does not exist yet.
fn next_screenshot_path() -> PathBuf {
    (1..)
        .map(|n| PathBuf::from(format!("gouraud-view-{n:03}.png")))
        .find(|p| !p.exists())
        .expect("some number is free")
}

impl ApplicationHandler<UserEvent> for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_some() {
            return;
        }
        if let Err(e) = self.start(event_loop) {
            self.fail(event_loop, e.into());
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        if let Err(e) = self.window_event_inner(event_loop, event) {
            self.fail(event_loop, e.into());
        }
    }

    fn user_event(&mut self, event_loop: &ActiveEventLoop, event: UserEvent) {
        match event {
            UserEvent::StdinClosed => {
                self.stdin_closed = true;
                if self.holding {
                    event_loop.exit();
                }
            }
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        let now = Instant::now();
        if now >= self.next_poll {
            self.next_poll = now + RELOAD_POLL;
            if let Err(e) = self.poll_reload() {
                self.fail(event_loop, e.into());
                return;
            }
        }
        let Some(window) = &self.window else {
            return;
        };
        if self.continuous() || std::mem::take(&mut self.redraw) {
            window.request_redraw();
            event_loop.set_control_flow(ControlFlow::Poll);
            return;
        }
        // Idle: the last frame's time is from its start to its fence.
        if let Some(start) = self.unmeasured_frame.take() {
            if let Some(gfx) = self.gfx.as_mut()
                && let Err(e) = gfx.wait_frames()
            {
                self.fail(event_loop, e.into());
                return;
            }
            self.record_frame_time(start.elapsed());
            self.update_title();
        }
        event_loop.set_control_flow(ControlFlow::WaitUntil(self.next_poll));
    }
}
