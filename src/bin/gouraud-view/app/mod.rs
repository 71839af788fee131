//! The viewer: the state each of its jobs holds, in a file of its own (`stage.rs` the scene
//! being viewed and its edits, `screen.rs` the window and its device, `script.rs` the
//! scripted run, `timing.rs` the frame times, `probe.rs` the probed pixel), the window's
//! events (`events.rs`) and the UI's part of a frame (`ui_frame.rs`). Here: what holds them
//! together, a frame, and what a key does.

mod events;
mod probe;
mod screen;
mod script;
mod stage;
mod timing;
mod ui_frame;

pub use probe::ArrowMark;

use std::path::PathBuf;

use anyhow::Context as _;
use gouraud::lang::{Lang, Texts};
use gouraud::render;
use gouraud::scene::{Camera, Scene};
use gouraud::vk::GpuOptions;
use winit::event_loop::{ActiveEventLoop, EventLoopProxy};

use crate::gfx::Drawn;
use crate::keys::{self, Action};
use crate::meshes::MeshCache;
use crate::panel;
use crate::student::StudentPane;
use crate::{Args, Failure};
use events::Mouse;
use gouraud::source::Source;
use probe::Probed;
use screen::{Screen, gfx, save_image};
use script::Script;
use stage::Stage;
use timing::Timing;

#[derive(Debug)]
pub enum UserEvent {
    /// Standard input reached its end (ends a --hold).
    StdinClosed,
}

/// The viewer: each job's state, and what the window shows and does between them.
pub struct App {
    stage: Stage,
    script: Script,
    timing: Timing,
    mouse: Mouse,
    /// The window, from the event loop's start (dropped first in `finish`).
    screen: Option<Screen>,
    /// The last pixel probed (a click, `--probe`).
    probed: Option<Probed>,
    panel_shown: bool,
    /// What the panel, the key help and the probe write, in `--lang`'s language.
    texts: Texts,
    options: GpuOptions,
    failure: Option<Failure>,
    proxy: EventLoopProxy<UserEvent>,
    /// Something changed: draw a frame.
    redraw: bool,
    /// The next presented frame is saved here.
    capture_to: Option<PathBuf>,
}

impl App {
    pub fn new(
        args: Args,
        options: GpuOptions,
        source: Source,
        scene: Scene,
        meshes: MeshCache,
        proxy: EventLoopProxy<UserEvent>,
    ) -> Result<App, Failure> {
        let lang = args
            .lang
            .unwrap_or_else(|| Lang::from_locale_env(|name| std::env::var(name).ok()));
        let panel_shown = args.panel || (!args.no_panel && args.frames.is_none());
        Ok(App {
            stage: Stage::new(&args, source, scene, meshes)?,
            script: Script::new(args),
            timing: Timing::new(),
            mouse: Mouse::default(),
            screen: None,
            probed: None,
            panel_shown,
            texts: Texts::new(lang),
            options,
            failure: None,
            proxy,
            redraw: true,
            capture_to: None,
        })
    }

    /// Teardown in order: the window with its Vulkan objects (waiting for the device), then
    /// the student's worker. The log outlives the device, so that messages from destruction
    /// count too.
    pub fn finish(
        mut self,
        looped: Result<(), winit::error::EventLoopError>,
    ) -> Result<(), Failure> {
        let log = self
            .screen
            .as_ref()
            .map(|s| s.gfx.gpu.validation_log().clone());
        drop(self.screen.take());
        let student = self.stage.student.take().map(StudentPane::finish);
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

    /// Ends the event loop with `failure` (the first one seen is the one reported).
    fn fail(&mut self, event_loop: &ActiveEventLoop, failure: Failure) {
        self.failure.get_or_insert(failure);
        event_loop.exit();
    }

    /// Whether egui runs this frame: for the panel, and to show a difference pane.
    fn ui_active(&self) -> bool {
        let panes = &self.stage.panes;
        self.panel_shown
            || self.probed.is_some()
            || panes.is_split()
            || panes.panes.iter().any(|p| !p.mode.is_drawn())
    }

    /// The camera for the next frame: the orbit camera, plus the scripted orbit.
    fn frame_camera(&self) -> Camera {
        let extra = self.script.orbit_yaw();
        self.stage.view.camera.camera_with_yaw(extra)
    }

    fn pixels_per_point(&self) -> f64 {
        self.screen
            .as_ref()
            .map_or(1.0, |s| s.window.scale_factor())
    }

    /// The columns of a `width`-pixel window the view (its panes) takes: all but the
    /// panel's, at least one.
    fn view_width(&self, width: u32) -> u32 {
        if self.panel_shown {
            let panel = crate::panes::pixels(panel::PANEL_WIDTH, self.pixels_per_point());
            width.saturating_sub(panel).max(1)
        } else {
            width
        }
    }

    /// Draws one frame if there is anything to draw on.
    fn frame(&mut self, event_loop: &ActiveEventLoop) -> anyhow::Result<()> {
        let Some(screen) = self.screen.as_mut() else {
            return Ok(());
        };
        let Some(extent) = screen.gfx.extent()? else {
            // Minimised: nothing to draw until the window has an area again.
            return Ok(());
        };
        self.scripted_moves(event_loop)?;
        while let Some(key) = self.script.next_key() {
            if let Some(action) = keys::script_action(key) {
                self.key(event_loop, action)?;
            }
        }
        let width = self.view_width(extent.width);
        if let Some((x, y)) = self.script.probe()
            && self.probed.is_none()
            && self.set_camera(width, extent.height)
        {
            // As a click there, once the panes are laid out for this frame.
            self.probe_at(x, y)?;
        }
        if !self.set_camera(width, extent.height) {
            return Ok(());
        }
        let with_ui = self.ui_active();
        if with_ui && !self.run_ui(event_loop)? {
            // The panel changed what is drawn: draw it all again.
            self.redraw = true;
            return Ok(());
        }
        if let Some(path) = self.script.screenshot() {
            self.capture_to = Some(path);
        }
        if self.timing.frame_started() {
            self.update_title();
        }
        let screen = self.screen.as_mut().expect("checked above");
        let ui = with_ui.then(|| screen.ui.last_frame()).flatten();
        let capture = self.capture_to.is_some();
        match screen.gfx.draw(&self.stage.panes, ui, capture)? {
            Drawn::Skipped => self.redraw = true,
            Drawn::Presented(image) => {
                self.script.presented += 1;
                if let (Some(image), Some(path)) = (image, self.capture_to.take()) {
                    save_image(&image, &path)?;
                }
                self.scripted_clicks(event_loop)?;
                self.after_scripted_frame(event_loop);
            }
        }
        Ok(())
    }

    /// Sets every pane's camera for a `width` x `height` frame (`Stage::set_camera`); false
    /// when it was reset instead, to be drawn on the next round.
    fn set_camera(&mut self, width: u32, height: u32) -> bool {
        let (camera, ppp) = (self.frame_camera(), self.pixels_per_point());
        let set = self.stage.set_camera(&camera, width, height, ppp);
        self.redraw |= !set;
        set
    }

    fn after_scripted_frame(&mut self, event_loop: &ActiveEventLoop) {
        if let Some(size) = self.script.resize_now()
            && let Some(screen) = &self.screen
        {
            let _ = screen.window.request_inner_size(size);
        }
        if !self.script.done() {
            return;
        }
        if self.script.args().bench {
            let drawn = self.screen.as_ref().map_or(0, |s| s.gfx.drawn_triangles);
            let panes = &self.stage.panes;
            self.timing.print_bench(panes, drawn, self.panel_shown);
        }
        if let Some(probed) = &self.probed {
            probed.print_marks(&self.stage.panes);
        }
        if self.script.end() {
            event_loop.exit();
        }
    }

    fn update_title(&mut self) {
        let ms = self.timing.titled();
        if let Some(screen) = &self.screen {
            screen.window.set_title(&self.stage.view.title(ms));
        }
    }

    /// Probes the window's pixel (x, y) (`Probed::new`) and marks it.
    fn probe_at(&mut self, x: f64, y: f64) -> anyhow::Result<()> {
        let Some(screen) = &self.screen else {
            return Ok(());
        };
        let gpu = &screen.gfx.gpu;
        if let Some(probed) = Probed::new(gpu, &self.stage.panes, &self.texts, x, y)? {
            self.probed = Some(probed);
            self.redraw = true;
        }
        Ok(())
    }

    /// The student's pane and the scene's files: read again where they changed.
    fn poll_reload(&mut self) -> anyhow::Result<()> {
        self.redraw |= self.stage.student.as_mut().is_some_and(StudentPane::poll);
        if self.stage.reload(gfx(&mut self.screen))? {
            self.redraw = true;
            self.update_title();
        }
        Ok(())
    }

    fn key(&mut self, event_loop: &ActiveEventLoop, action: Action) -> anyhow::Result<()> {
        match action {
            Action::Quit => event_loop.exit(),
            Action::Help => print!("{}", keys::help(&self.texts)),
            Action::Screenshot => self.capture_to = Some(next_free_path("png")),
            Action::SaveScene => self.stage.save_scene(self.frame_camera()),
            Action::TogglePanel => self.panel_shown = !self.panel_shown,
            scene => self.stage.act(scene, gfx(&mut self.screen))?,
        }
        self.redraw = true;
        self.update_title();
        Ok(())
    }
}

/// The first `gouraud-view-NNN.EXT` in the current folder that does not exist yet.
fn next_free_path(extension: &str) -> PathBuf {
    (1..)
        .map(|n| PathBuf::from(format!("gouraud-view-{n:03}.{extension}")))
        .find(|p| !p.exists())
        .expect("some number is free")
}
