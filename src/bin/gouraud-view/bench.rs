//! `--bench`: the time of each frame of a scripted run (the interval between the starts of
//! consecutive frames, which follow each other without waiting for input), and its median.

use std::time::Duration;

#[derive(Default)]
pub struct FrameTimes {
    times: Vec<Duration>,
}

impl FrameTimes {
    pub fn record(&mut self, time: Duration) {
        self.times.push(time);
    }

    /// The median, the fastest and the slowest frame, in milliseconds (None before two
    /// frames).
    pub fn summary(&self) -> Option<(f64, f64, f64)> {
        if self.times.is_empty() {
            return None;
        }
        let ms: Vec<f64> = self.times.iter().map(|t| t.as_secs_f64() * 1e3).collect();
        let (fastest, slowest) = ms.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &t| {
            (lo.min(t), hi.max(t))
        });
        Some((gouraud::trace::median(&ms), fastest, slowest))
    }

    pub fn count(&self) -> usize {
        self.times.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_and_even_counts() {
        let mut t = FrameTimes::default();
        for ms in [30, 10, 20] {
            t.record(Duration::from_millis(ms));
        }
        assert_eq!(t.summary(), Some((20.0, 10.0, 30.0)));
        t.record(Duration::from_millis(40));
        assert_eq!(t.summary(), Some((25.0, 10.0, 40.0)));
    }
}
