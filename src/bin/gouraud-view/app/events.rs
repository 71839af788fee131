//! Window events: the mouse turns, pans and zooms the view, keys act through the key map,
//! and the UI (when it runs) sees every event first and keeps those that are its own (a drag
//! on the panel, typing into one of its fields). A scripted click (`--click`) is made of the
//! events a mouse sends, so that it takes the path a real click takes.

use winit::application::ApplicationHandler;
use winit::dpi::PhysicalPosition;
use winit::event::{DeviceId, ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow};
use winit::keyboard::ModifiersState;
use winit::window::WindowId;

use super::screen::Screen;
use super::{App, UserEvent};
use crate::keys;

/// Degrees of orbit per pixel of mouse drag.
const DEG_PER_PIXEL: f64 = 0.4;
/// A press and release this close (pixels) is a click, not a drag.
const CLICK_SLOP: f64 = 3.0;

#[derive(Clone, Copy, PartialEq)]
pub enum Drag {
    Orbit,
    Pan,
}

/// The mouse: where it is, what its buttons drag, and the modifiers held.
#[derive(Default)]
pub struct Mouse {
    cursor: Option<PhysicalPosition<f64>>,
    drag: Option<Drag>,
    /// Where the left button went down (a release near it is a click: a probe).
    pressed_at: Option<PhysicalPosition<f64>>,
    modifiers: ModifiersState,
}

impl Mouse {
    /// The pointer moved to `position`: what it drags, and by how many pixels.
    fn moved(&mut self, position: PhysicalPosition<f64>) -> Option<(Drag, f64, f64)> {
        let last = self.cursor.replace(position)?;
        Some((self.drag?, position.x - last.x, position.y - last.y))
    }

    /// A button went down or up: where it clicked, when a left click that does not move (a
    /// press and release within a few pixels) ends here.
    fn button(
        &mut self,
        state: ElementState,
        button: MouseButton,
    ) -> Option<PhysicalPosition<f64>> {
        let shift = self.modifiers.shift_key();
        let clicked = match (state, button, self.cursor) {
            (ElementState::Pressed, MouseButton::Left, at) => {
                self.pressed_at = at;
                None
            }
            (ElementState::Released, MouseButton::Left, Some(now)) => self
                .pressed_at
                .take()
                .filter(|at| {
                    (now.x - at.x).abs() <= CLICK_SLOP && (now.y - at.y).abs() <= CLICK_SLOP
                })
                .filter(|_| !shift)
                .map(|_| now),
            _ => None,
        };
        self.drag = match (state, button) {
            (ElementState::Released, _) => None,
            (ElementState::Pressed, MouseButton::Left) if !shift => Some(Drag::Orbit),
            (ElementState::Pressed, MouseButton::Left | MouseButton::Right)
            | (ElementState::Pressed, MouseButton::Middle) => Some(Drag::Pan),
            (ElementState::Pressed, _) => self.drag,
        };
        clicked
    }
}

impl App {
    fn mouse_moved(&mut self, position: PhysicalPosition<f64>) {
        let Some((drag, dx, dy)) = self.mouse.moved(position) else {
            return;
        };
        let camera = &mut self.stage.view.camera;
        match drag {
            // The object follows the mouse: dragging right turns it right (the eye goes
            // left), dragging down tips its top towards the viewer (the eye goes up).
            Drag::Orbit => camera.orbit(-dx * DEG_PER_PIXEL, dy * DEG_PER_PIXEL),
            Drag::Pan => {
                let height = self
                    .screen
                    .as_ref()
                    .map_or(1, |s| s.window.inner_size().height);
                camera.pan_pixels(dx, dy, height);
            }
        }
        self.redraw = true;
    }

    /// Before a frame: the pointer moves to each scripted click of that frame.
    pub(super) fn scripted_moves(&mut self, event_loop: &ActiveEventLoop) -> anyhow::Result<()> {
        while let Some(position) = self.script.next_move() {
            let moved = WindowEvent::CursorMoved {
                device_id: DeviceId::dummy(),
                position,
            };
            self.window_event_inner(event_loop, moved)?;
        }
        Ok(())
    }

    /// After a frame is presented: the scripted clicks whose pointer moved before it.
    pub(super) fn scripted_clicks(&mut self, event_loop: &ActiveEventLoop) -> anyhow::Result<()> {
        while self.script.next_click() {
            for state in [ElementState::Pressed, ElementState::Released] {
                let click = WindowEvent::MouseInput {
                    device_id: DeviceId::dummy(),
                    state,
                    button: MouseButton::Left,
                };
                self.window_event_inner(event_loop, click)?;
            }
        }
        Ok(())
    }

    /// Whether the UI takes `event` (it sees every event while it runs).
    fn ui_takes(&mut self, event: &WindowEvent) -> bool {
        // A redraw is the viewer's own request: egui-winit would take it for a reason to run
        // egui again, every frame.
        if !self.ui_active() || matches!(event, WindowEvent::RedrawRequested) {
            return false;
        }
        let Some(screen) = self.screen.as_mut() else {
            return false;
        };
        let ui = &mut screen.ui;
        let taken = ui.on_event(&screen.window, event);
        self.redraw |= ui.wants_repaint;
        // Only the panel's own input is kept from the view; without the panel, nothing is.
        self.panel_shown
            && match event {
                // A number being typed into the panel.
                WindowEvent::KeyboardInput { .. } => ui.ctx.egui_wants_keyboard_input(),
                WindowEvent::MouseInput {
                    state: ElementState::Pressed,
                    ..
                }
                | WindowEvent::MouseWheel { .. } => taken || ui.ctx.is_pointer_over_egui(),
                _ => false,
            }
    }

    fn window_event_inner(
        &mut self,
        event_loop: &ActiveEventLoop,
        event: WindowEvent,
    ) -> anyhow::Result<()> {
        if self.ui_takes(&event) {
            return Ok(());
        }
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                if let Some(screen) = self.screen.as_mut() {
                    screen.gfx.resized(size.width, size.height);
                }
                self.redraw = true;
            }
            WindowEvent::RedrawRequested => self.frame(event_loop)?,
            WindowEvent::ModifiersChanged(m) => self.mouse.modifiers = m.state(),
            WindowEvent::KeyboardInput { event, .. } if event.state == ElementState::Pressed => {
                if let Some(action) = keys::action_for(&event.logical_key) {
                    self.key(event_loop, action)?;
                }
            }
            WindowEvent::MouseInput { state, button, .. } => {
                if let Some(at) = self.mouse.button(state, button) {
                    self.probe_at(at.x, at.y)?;
                }
            }
            WindowEvent::CursorMoved { position, .. } => self.mouse_moved(position),
            WindowEvent::CursorLeft { .. } => self.mouse.cursor = None,
            WindowEvent::MouseWheel { delta, .. } => {
                let notches = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y as f64,
                    MouseScrollDelta::PixelDelta(p) => p.y / 40.0,
                };
                // Wheel up (away from the user) comes closer.
                self.stage.view.camera.zoom_by(0.9f64.powf(notches));
                self.redraw = true;
            }
            _ => {}
        }
        Ok(())
    }
}

impl ApplicationHandler<UserEvent> for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.screen.is_some() {
            return;
        }
        let (args, shown) = (self.script.args(), self.panel_shown);
        match Screen::open(event_loop, args, shown, &self.stage, &self.options) {
            Ok(screen) => {
                self.screen = Some(screen);
                self.script.started(&self.proxy);
            }
            Err(e) => self.fail(event_loop, e.into()),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        if let Err(e) = self.window_event_inner(event_loop, event) {
            self.fail(event_loop, e.into());
        }
    }

    fn user_event(&mut self, event_loop: &ActiveEventLoop, event: UserEvent) {
        let UserEvent::StdinClosed = event;
        if self.script.stdin_closed() {
            event_loop.exit();
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        if self.stage.poll_due()
            && let Err(e) = self.poll_reload()
        {
            self.fail(event_loop, e.into());
            return;
        }
        let Some(screen) = &mut self.screen else {
            return;
        };
        if self.script.continuous() || std::mem::take(&mut self.redraw) {
            screen.window.request_redraw();
            event_loop.set_control_flow(ControlFlow::Poll);
            return;
        }
        // Idle: the last frame's time is from its start to its fence.
        if let Some(start) = self.timing.unmeasured.take() {
            if let Err(e) = screen.gfx.wait_frames() {
                self.fail(event_loop, e.into());
                return;
            }
            self.timing.record(start.elapsed());
            self.update_title();
        }
        event_loop.set_control_flow(ControlFlow::WaitUntil(self.stage.next_poll));
    }
}
