//! The scripted run (`--frames`, `--keys`, `--click`, `--probe`, `--orbit`, `--resize`,
//! `--screenshot`, `--hold`): what is due before and after each frame, counted in frames
//! presented, so that a skipped frame does nothing twice.
//!
//! A `--click X,Y@F` is made of the window events a mouse sends (the pointer moves there
//! before frame F, the button goes down and up after it), so that it takes the path a real
//! click takes: the panel sees it first and keeps it if it is over the panel; otherwise the
//! view probes the pixel.

use std::path::PathBuf;
use std::time::Instant;

use winit::dpi::{PhysicalPosition, PhysicalSize};
use winit::event_loop::EventLoopProxy;

use super::UserEvent;

use crate::Args;

pub struct Script {
    /// The command line (`--frames` None: an interactive run), its clicks in frame order.
    args: Args,
    started: Instant,
    /// Frames presented so far.
    pub presented: u64,
    /// How many of `--keys` have been pressed.
    keys_pressed: usize,
    /// How many of the clicks have moved the pointer, and clicked.
    clicks_moved: usize,
    clicks_done: usize,
    /// --hold: the scripted frames are done and the window stays.
    holding: bool,
    stdin_closed: bool,
}

impl Script {
    pub fn new(mut args: Args) -> Script {
        args.click.sort_by_key(|c| c.frame);
        Script {
            args,
            started: Instant::now(),
            presented: 0,
            keys_pressed: 0,
            clicks_moved: 0,
            clicks_done: 0,
            holding: false,
            stdin_closed: false,
        }
    }

    pub fn args(&self) -> &Args {
        &self.args
    }

    /// The window is open: with `--hold`, a thread tells the event loop when standard input
    /// is closed; without `--frames`, the user is told of the key map.
    pub fn started(&self, proxy: &EventLoopProxy<UserEvent>) {
        if self.args.hold {
            let proxy = proxy.clone();
            std::thread::spawn(move || {
                let _ = std::io::copy(&mut std::io::stdin(), &mut std::io::sink());
                let _ = proxy.send_event(UserEvent::StdinClosed);
            });
        }
        if self.args.frames.is_none() {
            eprintln!("gouraud-view: press h (or ?) in the window for the key map");
        }
    }

    /// Whether frames follow each other without waiting for input.
    pub fn continuous(&self) -> bool {
        if self.holding {
            return false;
        }
        match self.args.frames {
            Some(n) => self.presented < n,
            None => self.args.orbit.is_some(),
        }
    }

    /// Whether the next frame presented is the script's last.
    fn last_is_next(&self) -> bool {
        self.args.frames == Some(self.presented + 1)
    }

    /// The degrees the scripted orbit adds to the camera's yaw in the next frame.
    pub fn orbit_yaw(&self) -> f64 {
        match (self.args.orbit, self.args.frames) {
            (None, _) => 0.0,
            (Some(deg), Some(n)) => deg * ((self.presented + 1).min(n) as f64) / n as f64,
            (Some(deg_per_s), None) => deg_per_s * self.started.elapsed().as_secs_f64(),
        }
    }

    /// The next key of `--keys` to press before the next frame: key k just before frame k.
    pub fn next_key(&mut self) -> Option<char> {
        let key = self.args.keys.as_ref()?.chars().nth(self.keys_pressed)?;
        if self.keys_pressed as u64 > self.presented {
            return None;
        }
        self.keys_pressed += 1;
        Some(key)
    }

    /// Where the pointer moves before the next frame: to each click of that frame in turn.
    pub fn next_move(&mut self) -> Option<PhysicalPosition<f64>> {
        let next = self.presented + 1;
        let click = self
            .args
            .click
            .get(self.clicks_moved)
            .filter(|c| c.frame <= next)?;
        self.clicks_moved += 1;
        Some(PhysicalPosition::new(click.x, click.y).cast())
    }

    /// After a frame is presented: whether a click whose pointer moved before it is due now
    /// (each one once).
    pub fn next_click(&mut self) -> bool {
        let due = self.clicks_done < self.clicks_moved
            && self.args.click[self.clicks_done].frame <= self.presented;
        self.clicks_done += usize::from(due);
        due
    }

    /// `--probe`'s pixel, before the last frame.
    pub fn probe(&self) -> Option<(f64, f64)> {
        let (x, y) = self.args.probe.filter(|_| self.last_is_next())?;
        Some((f64::from(x), f64::from(y)))
    }

    /// `--screenshot`'s file, for the last frame.
    pub fn screenshot(&self) -> Option<PathBuf> {
        self.args.screenshot.clone().filter(|_| self.last_is_next())
    }

    /// `--resize`'s size, once half the frames are presented.
    pub fn resize_now(&self) -> Option<PhysicalSize<u32>> {
        let n = self.args.frames?;
        let (w, h) = self.args.resize.filter(|_| self.presented == n / 2)?;
        Some(PhysicalSize::new(w, h))
    }

    /// Whether every scripted frame is presented.
    pub fn done(&self) -> bool {
        self.args.frames.is_some_and(|n| self.presented >= n)
    }

    /// The script is done: true when the viewer ends now, false when `--hold` keeps the
    /// window until standard input is closed.
    pub fn end(&mut self) -> bool {
        self.holding = self.args.hold && !self.stdin_closed;
        !self.holding
    }

    /// Standard input was closed: true when that ends a `--hold`.
    pub fn stdin_closed(&mut self) -> bool {
        self.stdin_closed = true;
        self.holding
    }
}
