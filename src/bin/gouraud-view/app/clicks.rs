//! `--click X,Y@F`: a scripted left click, made of the window events a mouse sends (the
//! pointer moves there before frame F, the button goes down and up after it), so that it takes
//! the path a real click takes: the panel sees it first and keeps it if it is over the panel;
//! otherwise the view probes the pixel.

use winit::dpi::PhysicalPosition;
use winit::event::{DeviceId, ElementState, MouseButton, WindowEvent};
use winit::event_loop::ActiveEventLoop;

use super::App;

impl App {
    /// Before the next frame: the pointer moves to each click of that frame.
    pub(super) fn scripted_moves(&mut self, event_loop: &ActiveEventLoop) -> anyhow::Result<()> {
        let next = self.presented + 1;
        while let Some(click) = self.args.click.get(self.clicks_moved).copied()
            && click.frame <= next
        {
            self.clicks_moved += 1;
            let position = PhysicalPosition::new(f64::from(click.x), f64::from(click.y));
            self.window_event_inner(
                event_loop,
                WindowEvent::CursorMoved {
                    device_id: DeviceId::dummy(),
                    position,
                },
            )?;
        }
        Ok(())
    }

    /// After a frame is presented: the clicks whose pointer moved before it.
    pub(super) fn scripted_clicks(&mut self, event_loop: &ActiveEventLoop) -> anyhow::Result<()> {
        while self.clicks_done < self.clicks_moved
            && self.args.click[self.clicks_done].frame <= self.presented
        {
            self.clicks_done += 1;
            for state in [ElementState::Pressed, ElementState::Released] {
                self.window_event_inner(
                    event_loop,
                    WindowEvent::MouseInput {
                        device_id: DeviceId::dummy(),
                        state,
                        button: MouseButton::Left,
                    },
                )?;
            }
        }
        Ok(())
    }
}
