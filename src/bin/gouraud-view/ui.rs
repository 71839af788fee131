//! egui in the window: its context, the winit events it is fed, and one UI frame run and
//! tessellated for the device (`gfx::UiFrame`).

use winit::event::WindowEvent;
use winit::window::Window;

use crate::gfx::UiFrame;

pub struct Ui {
    pub ctx: egui::Context,
    state: egui_winit::State,
    /// egui asked to be run again (an animation, a hover that changes a widget).
    pub wants_repaint: bool,
    /// The last UI frame and what it showed: drawn again as it is while nothing it shows
    /// changed, no input came and egui asked for no new run (a turntable, a benchmark).
    last: Option<(UiKey, UiFrame)>,
    /// UI frames run so far (each one's `UiFrame::generation`).
    runs: u64,
}

/// Everything a UI frame shows besides egui's own state (compared, not hashed).
#[derive(Clone, PartialEq)]
pub struct UiKey {
    pub scene: gouraud::scene::Scene,
    pub panel_shown: bool,
    pub text: Vec<String>,
    pub images: Vec<(crate::panes::PaneRect, egui::TextureId)>,
}

impl Ui {
    pub fn new(window: &Window) -> Ui {
        let ctx = egui::Context::default();
        // Text and widgets as in egui's light theme are hard to read over a dark scene.
        ctx.set_visuals(egui::Visuals::dark());
        let state = egui_winit::State::new(
            ctx.clone(),
            egui::ViewportId::ROOT,
            window,
            Some(window.scale_factor() as f32),
            None,
            None,
        );
        Ui {
            ctx,
            state,
            wants_repaint: true,
            last: None,
            runs: 0,
        }
    }

    /// Feeds `event` to egui; true when egui takes it (a click or drag on the panel, typing
    /// into one of its fields), so that the view must not act on it too.
    pub fn on_event(&mut self, window: &Window, event: &WindowEvent) -> bool {
        let response = self.state.on_window_event(window, event);
        self.wants_repaint |= response.repaint;
        response.consumed
    }

    /// The last UI frame, if it can be drawn again for `key`: the same things shown, no
    /// input since, and no run asked for by egui.
    pub fn reusable(&self, key: &UiKey) -> Option<&UiFrame> {
        let (last_key, frame) = self.last.as_ref()?;
        let quiet = !self.wants_repaint && self.state.egui_input().events.is_empty();
        (quiet && last_key == key).then_some(frame)
    }

    /// The frame `run` made last.
    pub fn last_frame(&self) -> Option<&UiFrame> {
        self.last.as_ref().map(|(_, f)| f)
    }

    /// Runs one UI frame for `key`: `build` adds the widgets (and whatever it paints); the
    /// result is tessellated for `gfx::Gfx::draw` (`last_frame`), and the texture changes it
    /// needs first are returned.
    pub fn run(
        &mut self,
        window: &Window,
        key: UiKey,
        build: impl FnMut(&mut egui::Ui),
    ) -> egui::TexturesDelta {
        let input = self.state.take_egui_input(window);
        let output = self.ctx.run_ui(input, build);
        self.state
            .handle_platform_output(window, output.platform_output);
        self.wants_repaint = output
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .is_some_and(|v| v.repaint_delay.is_zero());
        let mut primitives = self.ctx.tessellate(output.shapes, output.pixels_per_point);
        gouraud::vk::UiRenderer::prepare_primitives(&mut primitives);
        self.runs += 1;
        let frame = UiFrame {
            generation: self.runs,
            primitives,
            pixels_per_point: output.pixels_per_point,
        };
        self.last = Some((key, frame));
        output.textures_delta
    }
}
