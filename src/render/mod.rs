//! From a scene to pixels: prepare on the CPU, upload, draw, read back.

pub(crate) mod batch;
mod composite;
mod culling;
pub mod decompose;
mod frame_ring;
mod gpu_scene;
pub(crate) mod offscreen;
pub mod overlay;
mod overlay_geometry;
mod overlay_gpu;
mod overlay_plan;
mod packing;
mod passes;
pub(crate) mod pipelines;
pub(crate) mod pixels;
mod prepare;
mod present;
mod renderer;
mod upload;
pub mod vertex_colors;

use std::sync::Arc;

pub use batch::{BatchOptions, BatchRenderer};
pub use composite::{Composite, Layer};
pub use culling::SceneClusters;
pub use frame_ring::{FrameJob, FrameRing, FrameSink, FrameStats, PaneJob};
pub(crate) use gpu_scene::turn as triangle_turn;
pub use gpu_scene::{Draw, FlatMethod, SceneGpu, SceneSizes, UniformSet};
pub use offscreen::OffscreenSink;
pub use overlay::{Overlay, OverlayListError, OverlaySet};
pub use overlay_gpu::OverlayGpu;
pub use passes::{CPU_PASS_TRIANGLES, FramePasses, PaneDraw, PassSplit, PassTarget};
pub(crate) use prepare::unsupported;
pub use prepare::{
    PreparedObject, PreparedScene, check_shape_sizes, model_scene, model_scene_from, prepare,
    prepare_meshes,
};
pub use present::{PresentSlot, SwapchainSink};
pub use renderer::Renderer;

use crate::Error;
use crate::scene::Scene;
use crate::vk::{ColorFormat, Gpu, GpuOptions, ValidationLog};

/// An 8-bit RGB image, row 0 at the top: the `image` crate's own type, so that pixels go
/// to PNG encoding, metrics and callers without a conversion.
pub use image::RgbImage;

/// Renders a scene once on a new device: the whole headless path in one call. With
/// validation on, any message (including those at device and instance destruction, such as
/// leaked objects) is an error.
pub fn render_scene(
    scene: &Scene,
    options: &GpuOptions,
) -> Result<(RgbImage, PreparedScene), Error> {
    let prepared = prepare(scene)?;
    let gpu = Gpu::new(options)?;
    let log = gpu.validation_log().clone();
    let image = render_prepared(&gpu, &prepared);
    drop(gpu);
    check_log(&log)?;
    Ok((image?, prepared))
}

/// Renders a prepared scene on an existing device.
pub fn render_prepared(gpu: &Arc<Gpu>, prepared: &PreparedScene) -> Result<RgbImage, Error> {
    let mut renderer = Renderer::new(gpu, prepared, ColorFormat::Unorm8)?;
    renderer.render_frame(prepared)?;
    Ok(renderer.read_rgb8()?)
}

/// With validation on, any warning or error the layer reported is a failure.
pub fn check_validation(gpu: &Gpu) -> Result<(), Error> {
    check_log(gpu.validation_log())
}

/// As `check_validation`, from a log kept past the device's destruction.
pub fn check_log(log: &ValidationLog) -> Result<(), Error> {
    let messages = log.messages();
    if messages.is_empty() {
        Ok(())
    } else {
        Err(Error::Validation(messages))
    }
}
