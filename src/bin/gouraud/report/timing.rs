//! One run rendered and timed: a warm-up frame, then the median of the timed ones.

use std::time::Instant;

use gouraud::render::{PreparedScene, Renderer, RgbImage};
use gouraud::trace::median;
use gouraud::vk::ColorFormat;

use super::Bench;
use crate::Failure;

pub struct Times {
    pub gpu: Option<f64>,
    pub wall: f64,
}

/// One warm-up frame (lavapipe compiles shaders at the first draw), then `bench.frames` timed
/// ones (wall clock, and GPU timestamps where the device has them); the picture of the last.
pub fn render_timed(bench: &Bench, prepared: &PreparedScene) -> Result<(RgbImage, Times), Failure> {
    let mut renderer = Renderer::with_timestamps(bench.gpu, prepared, ColorFormat::Unorm8)?;
    renderer.render_frame(prepared)?;
    let (mut gpu_times, mut wall_times) = (Vec::new(), Vec::new());
    for _ in 0..bench.frames {
        let t = Instant::now();
        renderer.render_frame(prepared)?;
        wall_times.push(t.elapsed().as_secs_f64());
        if let Some(g) = renderer.gpu_time_s()? {
            gpu_times.push(g);
        }
    }
    let image = renderer.read_rgb8()?;
    Ok((
        image,
        Times {
            gpu: (!gpu_times.is_empty()).then(|| median(&gpu_times)),
            wall: median(&wall_times),
        },
    ))
}
