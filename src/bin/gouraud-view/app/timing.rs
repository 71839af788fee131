//! The frame times: each frame's (the interval between the starts of frames that follow each
//! other without waiting for input, or from a start to its fence when the viewer goes idle),
//! smoothed for the title and the panel, and for `--bench` their median and spread.

use std::time::{Duration, Instant};

use crate::panes::Panes;

/// How often the frame time in the title is refreshed.
const TITLE_EVERY: Duration = Duration::from_millis(250);

pub struct Timing {
    /// Every frame's time, for `--bench`.
    times: Vec<Duration>,
    /// When the last frame started, if its time has not been counted yet.
    pub unmeasured: Option<Instant>,
    /// Smoothed frame time.
    frame_ms: Option<f64>,
    /// The frame time the panel shows, refreshed as often as the title's.
    pub panel_ms: Option<f64>,
    title_at: Instant,
}

impl Timing {
    pub fn new() -> Timing {
        Timing {
            times: Vec::new(),
            unmeasured: None,
            frame_ms: None,
            panel_ms: None,
            title_at: Instant::now(),
        }
    }

    /// A frame starts now; back to back with the previous one, whose time is the interval.
    /// True when the title is due for a new figure.
    pub fn frame_started(&mut self) -> bool {
        let now = Instant::now();
        let previous = self.unmeasured.replace(now);
        previous.is_some_and(|previous| self.record(now - previous))
    }

    /// Counts a frame's time; true when the title is due for a new figure.
    pub fn record(&mut self, time: Duration) -> bool {
        self.times.push(time);
        let ms = time.as_secs_f64() * 1e3;
        self.frame_ms = Some(self.frame_ms.map_or(ms, |old| 0.75 * old + 0.25 * ms));
        self.title_at.elapsed() >= TITLE_EVERY
    }

    /// The frame time the title shows now (the panel's is refreshed with it).
    pub fn titled(&mut self) -> Option<f64> {
        self.panel_ms = self.frame_ms;
        self.title_at = Instant::now();
        self.frame_ms
    }

    /// The median, the fastest and the slowest frame, in milliseconds (None before the
    /// first).
    fn summary(&self) -> Option<(f64, f64, f64)> {
        if self.times.is_empty() {
            return None;
        }
        let ms: Vec<f64> = self.times.iter().map(|t| t.as_secs_f64() * 1e3).collect();
        let fastest = ms.iter().copied().fold(f64::INFINITY, f64::min);
        let slowest = ms.iter().copied().fold(0.0, f64::max);
        Some((gouraud::trace::median(&ms), fastest, slowest))
    }

    /// `--bench`'s line: the frame times, and what each frame drew (`drawn`: the triangles
    /// the last frame submitted after culling, the clusters' padding included).
    pub fn print_bench(&self, panes: &Panes, drawn: usize, panel_shown: bool) {
        let size = panes
            .panes
            .iter()
            .map(|p| format!("{}x{} {}", p.rect.width, p.rect.height, p.mode.name()))
            .collect::<Vec<_>>()
            .join(", ");
        match self.summary() {
            Some((median, min, max)) => eprintln!(
                "gouraud-view: bench: {} frames timed, median {median:.2} ms/frame ({:.1} \
                 frames/s), min {min:.2}, max {max:.2}; {} triangles/frame ({drawn} drawn in \
                 the last frame after culling, padding included); panes: {size}; panel {}",
                self.times.len(),
                1e3 / median,
                panes.frame_triangles(),
                if panel_shown { "shown" } else { "hidden" }
            ),
            None => eprintln!("gouraud-view: bench: too few frames to time"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_and_even_counts() {
        let mut t = Timing::new();
        for ms in [30, 10, 20] {
            t.record(Duration::from_millis(ms));
        }
        assert_eq!(t.summary(), Some((20.0, 10.0, 30.0)));
        t.record(Duration::from_millis(40));
        assert_eq!(t.summary(), Some((25.0, 10.0, 40.0)));
    }
}
