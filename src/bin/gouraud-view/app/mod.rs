//! The viewer's state and its frames: the working scene and its panes, the window and its
//! device, the UI, the scripted run (`--frames`, `--keys`, `--orbit`, `--screenshot`), and
//! what a key does. Window events are read in `input.rs`; the UI's frame is `ui_frame.rs`,
//! a probe `probe.rs`.

mod clicks;
mod probe;

pub use probe::ArrowMark;
mod ui_frame;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::Context as _;
use gouraud::lang::{Lang, Texts};
use gouraud::render::{self, OverlaySet, RgbImage};
use gouraud::scene::{Camera, Scene};
use gouraud::vk::{GpuOptions, ValidationLog};
use winit::dpi::{PhysicalPosition, PhysicalSize};
use winit::event_loop::{ActiveEventLoop, EventLoopProxy};
use winit::keyboard::ModifiersState;
use winit::window::Window;

use crate::bench::FrameTimes;
use crate::gfx::{Drawn, Gfx};
use crate::keys::{self, Action};
use crate::meshes::MeshCache;
use crate::panel;

use crate::panes::{PaneMode, Panes, default_split, student_split};
use crate::source::{Source, Watch};
use crate::student::StudentPane;
use crate::ui::Ui;
use crate::view::View;
use crate::{Args, Failure};

/// How often the scene's files are checked for changes.
pub const RELOAD_POLL: Duration = Duration::from_millis(500);
/// How often the frame time in the title is refreshed.
const TITLE_EVERY: Duration = Duration::from_millis(250);

#[derive(Debug)]
pub enum UserEvent {
    /// Standard input reached its end (ends a --hold).
    StdinClosed,
}

#[derive(Clone, Copy, PartialEq)]
pub enum Drag {
    Orbit,
    Pan,
}

pub struct App {
    pub args: Args,
    options: GpuOptions,
    source: Source,
    watch: Watch,
    pub view: View,
    meshes: MeshCache,
    pub panes: Panes,
    /// What the split view shows (`--split`, or flat, smooth, fragment).
    split_modes: Vec<PaneMode>,
    split_on: bool,
    /// `--shader`: the student's pane (the split view is then the lecture's, the student's
    /// and their difference).
    pub student: Option<StudentPane>,
    pub panel_shown: bool,
    overlays: OverlaySet,
    /// What the panel, the key help and the probe write, in `--lang`'s language.
    pub texts: Texts,
    /// The last pixel probed (a click, `--probe`).
    probed: Option<probe::Probed>,
    // Dropped (explicitly, in `finish`) before the window.
    pub gfx: Option<Gfx>,
    pub ui: Option<Ui>,
    pub window: Option<Window>,
    log: Option<Arc<ValidationLog>>,
    failure: Option<Failure>,
    proxy: EventLoopProxy<UserEvent>,
    pub cursor: Option<PhysicalPosition<f64>>,
    pub drag: Option<Drag>,
    /// Where the left button went down (a release near it is a click: a probe).
    pub pressed_at: Option<PhysicalPosition<f64>>,
    pub modifiers: ModifiersState,
    /// Something changed: draw a frame.
    pub redraw: bool,
    /// Frames presented so far.
    presented: u64,
    /// The next presented frame is saved here.
    capture_to: Option<PathBuf>,
    started: Instant,
    /// When the last frame started, if its time has not been counted yet.
    pub unmeasured_frame: Option<Instant>,
    /// Smoothed frame time.
    frame_ms: Option<f64>,
    /// The frame time the panel shows, refreshed as often as the title's.
    panel_ms: Option<f64>,
    bench: FrameTimes,
    title_at: Instant,
    pub next_poll: Instant,
    /// --hold: the scripted frames are done and the window stays.
    pub holding: bool,
    pub stdin_closed: bool,
    /// How many of --keys have been pressed.
    keys_pressed: usize,
    /// How many of --click (in frame order) have moved the pointer, and clicked.
    clicks_moved: usize,
    clicks_done: usize,
}

impl App {
    pub fn new(
        mut args: Args,
        options: GpuOptions,
        source: Source,
        scene: Scene,
        mut meshes: MeshCache,
        proxy: EventLoopProxy<UserEvent>,
    ) -> Result<App, Failure> {
        args.click.sort_by_key(|c| c.frame);
        let lang = args
            .lang
            .unwrap_or_else(|| Lang::from_locale_env(|name| std::env::var(name).ok()));
        let texts = Texts::new(lang);
        let split_modes = args.split.clone().map_or_else(default_split, |s| s.0);
        let split_on = args.split.is_some() || args.shader.is_some();
        let student = args.shader.clone().map(|vertex| {
            StudentPane::new(
                vertex,
                args.frag.clone(),
                Duration::from_secs_f64(args.shader_timeout),
                options.validate,
                args.device.clone(),
            )
        });
        let panel_shown = if args.panel {
            true
        } else if args.no_panel {
            false
        } else {
            args.frames.is_none()
        };
        let modes = modes_for(split_on, &split_modes, student.is_some(), &scene);
        let panes = Panes::prepare(&scene, &modes, &mut meshes, 0)?;
        let watch = Watch::new(&source, Some(&scene));
        let overlays = args.overlay.unwrap_or_default();
        Ok(App {
            args,
            options,
            source,
            watch,
            view: View::new(scene),
            meshes,
            panes,
            split_modes,
            split_on,
            student,
            panel_shown,
            overlays,
            texts,
            probed: None,
            gfx: None,
            ui: None,
            window: None,
            log: None,
            failure: None,
            proxy,
            cursor: None,
            drag: None,
            pressed_at: None,
            modifiers: ModifiersState::empty(),
            redraw: true,
            presented: 0,
            capture_to: None,
            started: Instant::now(),
            unmeasured_frame: None,
            frame_ms: None,
            panel_ms: None,
            bench: FrameTimes::default(),
            title_at: Instant::now(),
            next_poll: Instant::now() + RELOAD_POLL,
            holding: false,
            stdin_closed: false,
            keys_pressed: 0,
            clicks_moved: 0,
            clicks_done: 0,
        })
    }

    /// Teardown in order: the Vulkan objects (waiting for the device) and with them the
    /// surface, then the window the surface was made for. The log outlives both, so that
    /// messages from destruction count too.
    pub fn finish(
        mut self,
        looped: Result<(), winit::error::EventLoopError>,
    ) -> Result<(), Failure> {
        let log = self.log.take();
        drop(self.gfx.take());
        drop(self.ui.take());
        drop(self.window.take());
        let student = self.student.take().map(StudentPane::finish);
        if let Some(failure) = self.failure.take() {
            return Err(failure);
        }
        student.transpose()?;
        looped.context("the window's event loop failed")?;
        if let Some(log) = log {
            render::check_log(&log)?;
        }
        Ok(())
    }

    pub fn fail(&mut self, event_loop: &ActiveEventLoop, failure: Failure) {
        if self.failure.is_none() {
            self.failure = Some(failure);
        }
        event_loop.exit();
    }

    fn scripted_frames(&self) -> Option<u64> {
        self.args.frames
    }

    /// Whether frames follow each other without waiting for input.
    pub fn continuous(&self) -> bool {
        if self.holding {
            return false;
        }
        match self.scripted_frames() {
            Some(n) => self.presented < n,
            None => self.args.orbit.is_some(),
        }
    }

    /// Whether egui runs this frame: for the panel, and to show a difference pane.
    pub fn ui_active(&self) -> bool {
        self.panel_shown
            || self.probed.is_some()
            || self.panes.is_split()
            || self.panes.panes.iter().any(|p| !p.mode.is_drawn())
    }

    /// The camera for the next frame: the orbit camera, plus the scripted orbit.
    pub fn frame_camera(&self) -> Camera {
        let extra = match (self.args.orbit, self.scripted_frames()) {
            (None, _) => 0.0,
            (Some(deg), Some(n)) => deg * ((self.presented + 1).min(n) as f64) / n as f64,
            (Some(deg_per_s), None) => deg_per_s * self.started.elapsed().as_secs_f64(),
        };
        self.view.camera.camera_with_yaw(extra)
    }

    /// The columns of a `width`-pixel window the view (its panes) takes: all but the
    /// panel's, at least one.
    pub fn view_width(&self, width: u32) -> u32 {
        if self.panel_shown {
            let ppp = self.window.as_ref().map_or(1.0, Window::scale_factor);
            width.saturating_sub(panel::panel_pixels(ppp)).max(1)
        } else {
            width
        }
    }

    pub fn start(&mut self, event_loop: &ActiveEventLoop) -> anyhow::Result<()> {
        // The view at the scene's size, the panel beside it.
        let ppp = event_loop
            .primary_monitor()
            .map_or(1.0, |m| m.scale_factor());
        let panel = if self.panel_shown {
            panel::panel_pixels(ppp)
        } else {
            0
        };
        let (w, h) = self.args.size.unwrap_or((
            self.view.scene.output.width + panel,
            self.view.scene.output.height,
        ));
        let mut attributes = Window::default_attributes()
            .with_title(self.view.title(None))
            .with_inner_size(PhysicalSize::new(w, h));
        if let Some((x, y)) = self.args.position {
            attributes = attributes.with_position(PhysicalPosition::new(x, y));
        }
        let window = event_loop
            .create_window(attributes)
            .context("cannot create the window")?;
        let gfx = Gfx::new(&window, &self.panes, self.overlays, &self.options)?;
        self.log = Some(gfx.validation_log());
        self.gfx = Some(gfx);
        self.ui = Some(Ui::new(&window));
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
    pub fn frame(&mut self, event_loop: &ActiveEventLoop) -> anyhow::Result<()> {
        let Some(gfx) = self.gfx.as_mut() else {
            return Ok(());
        };
        let Some(extent) = gfx.extent()? else {
            // Minimised: nothing to draw until the window has an area again.
            return Ok(());
        };
        self.scripted_moves(event_loop)?;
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
            if let Some(action) = keys::script_action(key) {
                self.key(event_loop, action)?;
            }
        }
        if let Some((x, y)) = self.args.probe
            && self.scripted_frames() == Some(self.presented + 1)
            && self.probed.is_none()
        {
            // As a click there, once the panes are laid out for this frame.
            if self.set_camera(self.view_width(extent.width), extent.height) {
                self.probe_at(f64::from(x), f64::from(y))?;
            }
        }
        if !self.set_camera(self.view_width(extent.width), extent.height) {
            return Ok(());
        }
        let with_ui = self.ui_active();
        if with_ui && !self.run_ui(event_loop)? {
            // The panel changed what is drawn: draw it all again.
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
        let ui = with_ui
            .then(|| self.ui.as_ref().and_then(|u| u.last_frame()))
            .flatten();
        match gfx.draw(&self.panes, ui, self.capture_to.is_some())? {
            Drawn::Skipped => self.redraw = true,
            Drawn::Presented(image) => {
                self.presented += 1;
                if let (Some(image), Some(path)) = (image, self.capture_to.take()) {
                    self.save_image(&image, &path)?;
                }
                self.scripted_clicks(event_loop)?;
                self.after_scripted_frame(event_loop);
            }
        }
        Ok(())
    }

    /// Sets every pane's camera for a `width` x `height` frame. False when the matrices
    /// cannot hold the view (an extreme zoom): it is reset and drawn on the next round.
    fn set_camera(&mut self, width: u32, height: u32) -> bool {
        let camera = self.frame_camera();
        // A split's panes start below their labels' strip.
        let top = if self.panes.is_split() {
            let ppp = self.window.as_ref().map_or(1.0, Window::scale_factor);
            crate::panes::strip_pixels(ppp)
        } else {
            0
        };
        if let Err(e) = self.panes.set_camera(&camera, width, height, top) {
            eprintln!("gouraud-view: {e}; the view is reset");
            self.view.camera.reset();
            self.redraw = true;
            return false;
        }
        true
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
            if self.args.bench {
                self.print_bench();
            }
            self.print_probe_marks();
            if self.args.hold && !self.stdin_closed {
                self.holding = true;
            } else {
                event_loop.exit();
            }
        }
    }

    fn print_bench(&self) {
        let size = self
            .panes
            .panes
            .iter()
            .map(|p| format!("{}x{} {}", p.rect.width, p.rect.height, p.mode.name()))
            .collect::<Vec<_>>()
            .join(", ");
        match self.bench.summary() {
            Some((median, min, max)) => eprintln!(
                "gouraud-view: bench: {} frames timed, median {median:.2} ms/frame ({:.1} \
                 frames/s), min {min:.2}, max {max:.2}; {} triangles/frame; panes: {size}; \
                 panel {}",
                self.bench.count(),
                1e3 / median,
                self.panes.frame_triangles(),
                if self.panel_shown { "shown" } else { "hidden" }
            ),
            None => eprintln!("gouraud-view: bench: too few frames to time"),
        }
    }

    fn save_image(&self, image: &RgbImage, path: &Path) -> anyhow::Result<()> {
        gouraud::output::write_png(image, path)?;
        eprintln!(
            "gouraud-view: screenshot {} ({}x{})",
            path.display(),
            image.width(),
            image.height()
        );
        Ok(())
    }

    pub fn record_frame_time(&mut self, time: Duration) {
        self.bench.record(time);
        let ms = time.as_secs_f64() * 1e3;
        self.frame_ms = Some(match self.frame_ms {
            Some(old) => 0.75 * old + 0.25 * ms,
            None => ms,
        });
        if self.title_at.elapsed() >= TITLE_EVERY {
            self.update_title();
        }
    }

    pub fn update_title(&mut self) {
        if let Some(window) = &self.window {
            window.set_title(&self.view.title(self.frame_ms));
        }
        self.panel_ms = self.frame_ms;
        self.title_at = Instant::now();
    }

    /// The panes the window shows now.
    fn pane_modes(&self) -> Vec<PaneMode> {
        modes_for(
            self.split_on,
            &self.split_modes,
            self.student.is_some(),
            &self.view.scene,
        )
    }

    /// Prepares the working scene again (a new plan, from the cached meshes) and uploads it.
    /// A change the scene cannot take (e.g. lighting an object with a zero scale) is undone,
    /// with its reason.
    fn rebuild(&mut self, before: View) -> anyhow::Result<()> {
        let generation = self.panes.generation + 1;
        let modes = self.pane_modes();
        match Panes::prepare(&self.view.scene, &modes, &mut self.meshes, generation) {
            Ok(panes) => {
                if let Some(gfx) = self.gfx.as_mut() {
                    gfx.rebuild(&panes, self.overlays)?;
                }
                self.panes = panes;
            }
            Err(e) => {
                eprintln!("gouraud-view: cannot show that: {e}");
                self.view = before;
            }
        }
        Ok(())
    }

    pub fn poll_reload(&mut self) -> anyhow::Result<()> {
        if let Some(student) = self.student.as_mut()
            && student.poll()
        {
            self.redraw = true;
        }
        if !self.watch.changed() {
            return Ok(());
        }
        let loaded = self.source.load().and_then(|(scene, mut meshes)| {
            let modes = modes_for(
                self.split_on,
                &self.split_modes,
                self.student.is_some(),
                &scene,
            );
            let panes = Panes::prepare(&scene, &modes, &mut meshes, self.panes.generation + 1)?;
            Ok((scene, meshes, panes))
        });
        match loaded {
            Err(e) => eprintln!("gouraud-view: reload failed, keeping the last good scene: {e}"),
            Ok((scene, meshes, panes)) => {
                if let Some(gfx) = self.gfx.as_mut() {
                    gfx.rebuild(&panes, self.overlays)?;
                }
                self.panes = panes;
                self.meshes = meshes;
                self.view.replace(scene);
                self.watch = Watch::new(&self.source, Some(&self.view.loaded));
                if let Some(student) = self.student.as_mut() {
                    student.scene_reloaded();
                }
                eprintln!("gouraud-view: reloaded {}", self.view.loaded.display_name());
                self.redraw = true;
                self.update_title();
            }
        }
        Ok(())
    }

    pub fn key(&mut self, event_loop: &ActiveEventLoop, action: Action) -> anyhow::Result<()> {
        let before = self.view.clone();
        match action {
            Action::Quit => event_loop.exit(),
            Action::Help => print!("{}", keys::help(&self.texts)),
            Action::ResetView => self.view.camera.reset(),
            Action::Screenshot => self.capture_to = Some(next_free_path("png")),
            Action::SaveScene => self.save_scene(),
            Action::TogglePanel => self.panel_shown = !self.panel_shown,
            Action::ToggleOverlay(overlay) => {
                self.overlays.toggle(overlay);
                self.apply_overlays()?;
            }
            Action::ToggleSplit => {
                self.split_on = !self.split_on;
                self.rebuild(before)?;
            }
            Action::NextLight => self.view.select_next_light(),
            Action::ToggleLightSpace => {
                if !self.view.toggle_light_space() {
                    eprintln!("gouraud-view: the scene has no light");
                }
                self.panes.sync_lights(&self.view.scene);
            }
            Action::MoveLight(steps) => {
                if !self.view.move_light(steps) {
                    eprintln!("gouraud-view: the scene has no light");
                }
                self.panes.sync_lights(&self.view.scene);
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

    fn apply_overlays(&mut self) -> anyhow::Result<()> {
        if let Some(gfx) = self.gfx.as_mut() {
            gfx.set_overlays(&self.panes, self.overlays)?;
        }
        Ok(())
    }

    /// Writes the working scene, as seen now (the camera turned and zoomed, the window's
    /// size), to the next free `gouraud-view-NNN.toml`. A failure is reported, not fatal.
    fn save_scene(&self) {
        let mut scene = self.view.scene.clone();
        scene.camera = self.frame_camera();
        let height = self
            .panes
            .panes
            .first()
            .map_or(0, |p| p.rect.y + p.rect.height);
        let width: u32 = self.panes.panes.iter().map(|p| p.rect.width).sum();
        if width > 0 && height > 0 {
            (scene.output.width, scene.output.height) = (width, height);
        }
        let path = next_free_path("toml");
        match crate::save::save_scene(&scene, &path) {
            Ok(()) => eprintln!("gouraud-view: saved the scene to {}", path.display()),
            Err(e) => eprintln!("gouraud-view: cannot save the scene: {e:#}"),
        }
    }
}

/// The panes for `scene`: the split's (with a student's shader: the lecture's in the
/// scene's mode, the student's, their difference), or one view in the scene's mode.
fn modes_for(
    split_on: bool,
    split_modes: &[PaneMode],
    student: bool,
    scene: &Scene,
) -> Vec<PaneMode> {
    match (split_on, student) {
        (true, true) => student_split(scene.shading.mode),
        (true, false) => split_modes.to_vec(),
        (false, _) => vec![PaneMode::Shading(scene.shading.mode)],
    }
}

/// The first `gouraud-view-NNN.EXT` in the current folder that does not exist yet.
fn next_free_path(extension: &str) -> PathBuf {
    (1..)
        .map(|n| PathBuf::from(format!("gouraud-view-{n:03}.{extension}")))
        .find(|p| !p.exists())
        .expect("some number is free")
}
