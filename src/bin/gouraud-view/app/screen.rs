//! The window and what draws into it: its device, the panes on it and the frames (`Gfx`), and
//! egui (`Ui`).

use anyhow::Context as _;
use gouraud::render::OverlaySet;
use gouraud::vk::GpuOptions;
use winit::event_loop::ActiveEventLoop;
use winit::window::{Window, WindowAttributes};

use crate::gfx::Gfx;
use crate::panes::Panes;
use crate::ui::Ui;

// Field order is drop order: the Vulkan objects (waiting for the device) and with them the
// surface, then the window the surface was made for.
pub struct Screen {
    pub gfx: Gfx,
    pub ui: Ui,
    pub window: Window,
}

impl Screen {
    /// Opens the window and makes its device, with `panes` and `overlays` uploaded.
    pub fn open(
        event_loop: &ActiveEventLoop,
        attributes: WindowAttributes,
        panes: &Panes,
        overlays: OverlaySet,
        options: &GpuOptions,
    ) -> anyhow::Result<Screen> {
        let window = event_loop
            .create_window(attributes)
            .context("cannot create the window")?;
        let gfx = Gfx::new(&window, panes, overlays, options)?;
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
