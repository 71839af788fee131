//! Frames into offscreen targets, one per frame slot, read back by the host after the slot's
//! fence: copied into a readback buffer (any device), or read in place from a host-visible
//! linear image where memory is unified (no copy).

use std::sync::Arc;

use ash::vk::SampleCountFlags;

use super::RgbImage;
use super::frame_ring::FrameSink;
use super::pixels::{TexelOrder, texels_to_rgb_into};
use crate::vk::{
    ColorFormat, ColorUse, Framebuffer, Gpu, OffscreenTarget, PassPart, ReadPath, Recorder,
    RenderPass, Texels, VkError,
};

/// Offscreen targets of one size and format, read through one path.
pub struct OffscreenSink {
    render_pass: RenderPass,
    width: u32,
    height: u32,
    format: ColorFormat,
    read: ReadPath,
}

impl OffscreenSink {
    /// `host_read`: read in place where the device allows it (8-bit targets only); else, or
    /// without it, through a copy.
    pub fn new(
        gpu: &Arc<Gpu>,
        width: u32,
        height: u32,
        format: ColorFormat,
        host_read: bool,
    ) -> Result<OffscreenSink, VkError> {
        let read = if host_read
            && format == ColorFormat::Unorm8
            && OffscreenTarget::host_read_supported(gpu)
        {
            ReadPath::HostRead
        } else {
            ReadPath::Copy
        };
        Self::with_read(gpu, width, height, format, read, SampleCountFlags::TYPE_1)
    }

    /// As `new`, read through `read`, with `samples` samples per pixel (resolved before a
    /// copy: more than one only with `ReadPath::Copy`).
    pub(super) fn with_read(
        gpu: &Arc<Gpu>,
        width: u32,
        height: u32,
        format: ColorFormat,
        read: ReadPath,
        samples: SampleCountFlags,
    ) -> Result<OffscreenSink, VkError> {
        Ok(OffscreenSink {
            render_pass: RenderPass::new_multisampled(
                gpu,
                format.vk(),
                gpu.info().depth_format,
                read.color_use(),
                PassPart::Whole,
                samples,
            )?,
            width,
            height,
            format,
            read,
        })
    }

    /// How the frames are read back (copy or in place).
    pub fn read_path(&self) -> ReadPath {
        self.read
    }
}

impl FrameSink for OffscreenSink {
    type Slot = OffscreenTarget;

    fn render_pass(&self) -> &RenderPass {
        &self.render_pass
    }

    fn color_use(&self) -> ColorUse {
        self.read.color_use()
    }

    fn new_slot(&mut self, gpu: &Arc<Gpu>) -> Result<OffscreenTarget, VkError> {
        OffscreenTarget::new(
            gpu,
            &self.render_pass,
            self.width,
            self.height,
            self.format,
            self.read,
        )
    }

    fn acquire(&mut self, _slot: &mut OffscreenTarget) -> Result<Option<u32>, VkError> {
        Ok(Some(0))
    }

    fn framebuffer<'a>(&'a self, slot: &'a OffscreenTarget, _image: u32) -> &'a Framebuffer {
        slot.framebuffer()
    }

    fn record_after_passes(&self, slot: &OffscreenTarget, _image: u32, rec: &mut Recorder) {
        slot.record_readback(rec);
    }
}

/// The texels of an 8-bit target's frame.
fn unorm8_texels(target: &OffscreenTarget) -> Result<Texels<'_>, VkError> {
    if target.format() != ColorFormat::Unorm8 {
        return Err(VkError::internal("an 8-bit read of a float target"));
    }
    target.texels()
}

/// An 8-bit target's frame as RGB into `image` (its buffer reused: no allocation, no page
/// faults, which at small sizes cost as much as the conversion).
pub(crate) fn read_rgb_into(target: &OffscreenTarget, image: &mut RgbImage) -> Result<(), VkError> {
    let texels = unorm8_texels(target)?;
    let extent = target.extent();
    let row = 3 * extent.width as usize;
    let mut pixels = std::mem::replace(image, RgbImage::new(0, 0)).into_raw();
    pixels.resize(row * extent.height as usize, 0);
    match texels.packed() {
        Some(all) => texels_to_rgb_into(all, TexelOrder::Rgba, &mut pixels),
        None => {
            for (y, dst) in pixels.chunks_exact_mut(row).enumerate() {
                texels_to_rgb_into(texels.row(y), TexelOrder::Rgba, dst);
            }
        }
    }
    *image = RgbImage::from_raw(extent.width, extent.height, pixels).expect("3 bytes per pixel");
    Ok(())
}

/// An 8-bit target's frame as straight-alpha RGBA, row 0 at the top. A pixel that only part
/// of its samples cover (multisampling) resolves to premultiplied colour over the
/// transparent clear, (coverage x colour, coverage): its colour is divided by its alpha.
pub(super) fn read_rgba8(target: &OffscreenTarget) -> Result<image::RgbaImage, VkError> {
    let texels = unorm8_texels(target)?;
    let extent = target.extent();
    let mut pixels = Vec::with_capacity(4 * extent.width as usize * extent.height as usize);
    for y in 0..texels.height() {
        pixels.extend_from_slice(texels.row(y));
    }
    super::pixels::unpremultiply(&mut pixels);
    Ok(image::RgbaImage::from_raw(extent.width, extent.height, pixels).expect("4 bytes per pixel"))
}

/// A float target's frame: unclamped RGBA per pixel, row 0 at the top.
pub(super) fn read_rgba_f32(target: &OffscreenTarget) -> Result<Vec<[f32; 4]>, VkError> {
    if target.format() != ColorFormat::Float32 {
        return Err(VkError::internal("a float read of an 8-bit target"));
    }
    let texels = target.texels()?;
    let mut out = Vec::with_capacity(target.extent().width as usize * texels.height());
    for y in 0..texels.height() {
        out.extend(texels.row(y).chunks_exact(16).map(|t| {
            let f = |i: usize| f32::from_le_bytes([t[i], t[i + 1], t[i + 2], t[i + 3]]);
            [f(0), f(4), f(8), f(12)]
        }));
    }
    Ok(out)
}
