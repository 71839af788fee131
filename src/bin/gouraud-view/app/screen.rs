//! The window and what draws into it: its device, the panes on it and the frames (`Gfx`), and
//! egui (`Ui`).

use std::path::Path;

use anyhow::Context as _;
use gouraud::render::RgbImage;
use gouraud::vk::GpuOptions;
use winit::dpi::{PhysicalPosition, PhysicalSize};
use winit::event_loop::ActiveEventLoop;
use winit::window::Window;

use super::stage::Stage;
use crate::Args;
use crate::gfx::Gfx;
use crate::panel::PANEL_WIDTH;
use crate::panes::pixels;
use crate::ui::Ui;

// Field order is drop order: the Vulkan objects (waiting for the device) and with them the
// surface, then the window the surface was made for.
pub struct Screen {
    pub gfx: Gfx,
    pub ui: Ui,
    pub window: Window,
}

impl Screen {
    /// Opens the window (titled, at `--position`, and `--size` or else sized for the view at
    /// the scene's size, the panel beside it where it is `shown`) and makes its device, with
    /// the stage's panes and overlays uploaded.
    pub fn open(
        event_loop: &ActiveEventLoop,
        args: &Args,
        shown: bool,
        stage: &Stage,
        options: &GpuOptions,
    ) -> anyhow::Result<Screen> {
        let (width, height) = args.size.unwrap_or_else(|| {
            let ppp = event_loop
                .primary_monitor()
                .map_or(1.0, |m| m.scale_factor());
            let panel = if shown { pixels(PANEL_WIDTH, ppp) } else { 0 };
            let output = &stage.view.scene.output;
            (output.width + panel, output.height)
        });
        let mut attributes = Window::default_attributes()
            .with_title(stage.view.title(None))
            .with_inner_size(PhysicalSize::new(width, height));
        if let Some((x, y)) = args.position {
            attributes = attributes.with_position(PhysicalPosition::new(x, y));
        }
        let window = event_loop
            .create_window(attributes)
            .context("cannot create the window")?;
        let gfx = Gfx::new(&window, &stage.panes, stage.overlays, options)?;
        Ok(Screen {
            gfx,
            ui: Ui::new(&window),
            window,
        })
    }
}

/// The device of the window, once there is one.
pub fn gfx(screen: &mut Option<Screen>) -> Option<&mut Gfx> {
    screen.as_mut().map(|s| &mut s.gfx)
}

/// Writes a presented frame to `path` (`--screenshot`, the p key).
pub fn save_image(image: &RgbImage, path: &Path) -> anyhow::Result<()> {
    gouraud::output::write_png(image, path)?;
    eprintln!(
        "gouraud-view: screenshot {} ({}x{})",
        path.display(),
        image.width(),
        image.height()
    );
    Ok(())
}
