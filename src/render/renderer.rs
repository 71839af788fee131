//! The headless renderer: a prepared scene drawn into an offscreen target and read back.

use std::sync::Arc;

use ash::vk;

use super::RgbImage;
use super::gpu_scene::SceneGpu;
use super::passes::{FramePasses, PassSplit};
use super::pixels::{TexelOrder, texels_to_image};
use super::prepare::PreparedScene;
use crate::vk::{
    ColorFormat, ColorUse, CommandContext, Gpu, OffscreenTarget, TimestampQueries, VkError,
};

// Field order is drop order: the scene's pipeline and buffers, then the target, then the
// command buffer (waited on in its Drop), then the last reference to the device.
pub struct Renderer {
    pub scene: SceneGpu,
    /// One render pass per frame, or parts of one on a CPU device (`PassSplit::Auto`).
    passes: FramePasses,
    /// The render passes of the last frame.
    last_passes: usize,
    pub target: OffscreenTarget,
    commands: CommandContext,
    background: [f32; 4],
    gpu: Arc<Gpu>,
}

impl Renderer {
    pub fn new(
        gpu: &Arc<Gpu>,
        prepared: &PreparedScene,
        format: ColorFormat,
    ) -> Result<Renderer, VkError> {
        let mut commands = CommandContext::new(gpu)?;
        let target = OffscreenTarget::new(gpu, prepared.width, prepared.height, format)?;
        let scene = SceneGpu::new(gpu, prepared, &target.render_pass, &mut commands, 1)?;
        let passes = FramePasses::new(
            gpu,
            PassSplit::Auto,
            prepared.triangle_count(),
            format.vk(),
            ColorUse::Readback,
        )?;
        let b = prepared.background;
        Ok(Renderer {
            scene,
            passes,
            last_passes: 0,
            target,
            commands,
            background: [b.x as f32, b.y as f32, b.z as f32, 1.0],
            gpu: gpu.clone(),
        })
    }

    /// Moves the camera (after `prepared.set_camera`): rewrites the uniform blocks. Frames
    /// are waited on as they are rendered, so none is in flight here.
    pub fn update_camera(&mut self, prepared: &PreparedScene) -> Result<(), VkError> {
        self.scene.update_uniforms(0, prepared)
    }

    /// The render passes the last frame was cut into (`PassSplit::Auto`: more than one only
    /// on a CPU device, for more than `CPU_PASS_TRIANGLES` triangles).
    pub fn render_passes(&self) -> usize {
        self.last_passes
    }

    pub fn gpu(&self) -> &Arc<Gpu> {
        &self.gpu
    }

    /// Records and submits one frame (clear, draw, copy to the readback buffer) and waits for
    /// it. Synchronisation, in order: the render pass's incoming dependency orders this
    /// frame's clears after the previous frame's copy and depth writes; its outgoing one makes
    /// the colour writes visible to the copy; a buffer barrier makes the copy visible to the
    /// host; the fence wait orders the host read after all of it.
    pub fn render_frame(&mut self) -> Result<(), VkError> {
        self.frame(None)
    }

    /// `render_frame`, with timestamp 0 written before the render pass begins and timestamp 1
    /// once its every command has finished (before the readback copy): `queries.elapsed_s(0,
    /// 1)` is then the GPU time of the clear and the draws. `queries` holds at least 2.
    pub fn render_frame_timed(&mut self, queries: &TimestampQueries) -> Result<(), VkError> {
        self.frame(Some(queries))
    }

    fn frame(&mut self, queries: Option<&TimestampQueries>) -> Result<(), VkError> {
        let device = &self.gpu.device;
        let cmd = self.commands.begin()?;
        if let Some(q) = queries {
            q.record_reset(cmd);
            q.record_write(cmd, vk::PipelineStageFlags::TOP_OF_PIPE, 0);
        }
        (_, self.last_passes) = self.passes.record(
            device,
            cmd,
            &self.target.render_pass,
            &self.target.framebuffer,
            self.background,
            &self.scene,
            0,
            self.scene.whole_draws(),
        );
        if let Some(q) = queries {
            q.record_write(cmd, vk::PipelineStageFlags::BOTTOM_OF_PIPE, 1);
        }
        self.target.record_readback(device, cmd);
        self.commands.submit(&[], &[])?;
        self.commands.wait()
    }

    /// The last frame as 8-bit RGB, row 0 at the top (drops alpha).
    pub fn read_rgb8(&self) -> Result<RgbImage, VkError> {
        if self.target.format != ColorFormat::Unorm8 {
            return Err(VkError::Internal("read_rgb8 on a float target".to_string()));
        }
        let extent = self.target.extent;
        Ok(texels_to_image(
            self.target.pixels()?,
            TexelOrder::Rgba,
            extent.width,
            extent.height,
        ))
    }

    /// The last frame of a Float32 target: unclamped RGBA per pixel, row 0 at the top.
    pub fn read_rgba_f32(&self) -> Result<Vec<[f32; 4]>, VkError> {
        if self.target.format != ColorFormat::Float32 {
            return Err(VkError::Internal(
                "read_rgba_f32 on an 8-bit target".to_string(),
            ));
        }
        let px = self.target.pixels()?;
        Ok(px
            .chunks_exact(16)
            .map(|t| {
                let f = |i: usize| f32::from_le_bytes([t[i], t[i + 1], t[i + 2], t[i + 3]]);
                [f(0), f(4), f(8), f(12)]
            })
            .collect())
    }
}
