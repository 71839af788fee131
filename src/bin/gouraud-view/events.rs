//! Window events: the mouse turns, pans and zooms the view, keys act through the key map,
//! and the UI (when it runs) sees every event first and keeps those that are its own (a drag
//! on the panel, typing into one of its fields).

use std::time::Instant;

use winit::application::ApplicationHandler;
use winit::dpi::PhysicalPosition;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow};
use winit::window::WindowId;

use crate::app::{App, Drag, RELOAD_POLL, UserEvent};
use crate::keys;

/// Degrees of orbit per pixel of mouse drag.
const DEG_PER_PIXEL: f64 = 0.4;
/// A press and release this close (pixels) is a click, not a drag.
const CLICK_SLOP: f64 = 3.0;

impl App {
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

    /// Whether the UI takes `event` (it sees every event while it runs).
    fn ui_takes(&mut self, event: &WindowEvent) -> bool {
        // A redraw is the viewer's own request: egui-winit would take it for a reason to run
        // egui again, every frame.
        if !self.ui_active() || matches!(event, WindowEvent::RedrawRequested) {
            return false;
        }
        let (Some(ui), Some(window)) = (self.ui.as_mut(), self.window.as_ref()) else {
            return false;
        };
        let taken = ui.on_event(window, event);
        if ui.wants_repaint {
            self.redraw = true;
        }
        // Only the panel's own input is kept from the view; without the panel, nothing is.
        self.panel_shown
            && match event {
                WindowEvent::KeyboardInput { .. } => ui.wants_keyboard(),
                WindowEvent::MouseInput {
                    state: ElementState::Pressed,
                    ..
                }
                | WindowEvent::MouseWheel { .. } => taken || ui.pointer_over_ui(),
                _ => false,
            }
    }

    pub(crate) fn window_event_inner(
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
                // A left click that does not move (a press and release within a few pixels)
                // probes the pixel under it.
                match (state, button, self.cursor) {
                    (ElementState::Pressed, MouseButton::Left, at) => self.pressed_at = at,
                    (ElementState::Released, MouseButton::Left, Some(now)) => {
                        if let Some(at) = self.pressed_at.take()
                            && (now.x - at.x).abs() <= CLICK_SLOP
                            && (now.y - at.y).abs() <= CLICK_SLOP
                            && !self.modifiers.shift_key()
                        {
                            self.probe_at(now.x, now.y)?;
                        }
                    }
                    _ => {}
                }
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
