//! Render passes and framebuffers. A classic render pass (not dynamic rendering) so that the
//! validation layer's synchronization checks see the attachments
//! (shared/notes/vulkan-here.md).

use std::sync::Arc;

use ash::vk;

use super::in_use::{Handle, InUse};
use super::{Gpu, VkError};

/// The depth convention, shared by every render loop that uses these pipelines: reverse-Z.
/// The projection (`lighting::camera::vulkan_projection`) maps the near plane to depth 1
/// and the far plane to 0, the depth buffer is cleared to `DEPTH_CLEAR` (the far plane) and a
/// fragment passes if it is `DEPTH_COMPARE` (nearer than) what is stored: OpenGL's LESS
/// against a far-plane clear, with float depth's precision spread evenly over distance (a
/// near of 1e-5 with a far of 1e5 keeps ~7 significant digits of depth at every distance).
pub const DEPTH_CLEAR: f32 = 0.0;
/// See `DEPTH_CLEAR`.
pub const DEPTH_COMPARE: vk::CompareOp = vk::CompareOp::GREATER;

/// What happens to the colour attachment after the pass.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColorUse {
    /// Copied to a buffer: final layout TRANSFER_SRC_OPTIMAL.
    Readback,
    /// Presented to a window: final layout PRESENT_SRC_KHR. A viewer may copy the image out
    /// (a screenshot) before presenting it, so transfers wait for the pass too.
    Present,
    /// Read by the host straight from a linear image (unified memory): final layout GENERAL,
    /// the colour writes made visible to host reads by the pass's outgoing dependency.
    HostRead,
}

/// Which part of a frame a render pass draws. A frame is one `Whole` pass, or, where the
/// driver's memory for the triangles of one pass grows with their count (a CPU device bins
/// every triangle of a pass before it rasterises any), an `Opening` pass, any number of
/// `Middle` passes and a `Closing` one, each continuing from the attachments the last left.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PassPart {
    /// Clears, draws, hands the colour to its use; depth is not kept.
    Whole,
    /// Clears and keeps colour and depth for the next part.
    Opening,
    /// Loads and keeps colour and depth.
    Middle,
    /// Loads, draws, hands the colour to its use; depth is not kept.
    Closing,
}

impl ColorUse {
    /// The layout the colour image ends in, and the stage and access of its next use.
    fn next_use(self) -> (vk::ImageLayout, vk::PipelineStageFlags, vk::AccessFlags) {
        match self {
            ColorUse::Readback => (
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                vk::PipelineStageFlags::TRANSFER,
                vk::AccessFlags::TRANSFER_READ,
            ),
            // Presentation itself waits on a semaphore, which needs no stage here; the
            // transfer stage is named so that a screenshot's barrier (PRESENT_SRC ->
            // TRANSFER_SRC, src stage TRANSFER) chains after the writes and the transition.
            ColorUse::Present => (
                vk::ImageLayout::PRESENT_SRC_KHR,
                vk::PipelineStageFlags::TRANSFER,
                vk::AccessFlags::TRANSFER_READ,
            ),
            ColorUse::HostRead => (
                vk::ImageLayout::GENERAL,
                vk::PipelineStageFlags::HOST,
                vk::AccessFlags::HOST_READ,
            ),
        }
    }
}

/// A render pass of one subpass (colour, reverse-Z depth, and a resolve when multisampled).
pub struct RenderPass {
    handle: Arc<Handle<vk::RenderPass>>,
    samples: vk::SampleCountFlags,
}

impl RenderPass {
    /// The whole frame in one pass.
    pub fn new(
        gpu: &Arc<Gpu>,
        color_format: vk::Format,
        depth_format: vk::Format,
        color_use: ColorUse,
    ) -> Result<RenderPass, VkError> {
        Self::new_multisampled(
            gpu,
            color_format,
            depth_format,
            color_use,
            PassPart::Whole,
            vk::SampleCountFlags::TYPE_1,
        )
    }

    /// One part of a frame (see `PassPart`). Every part is compatible with every other for the
    /// same formats and samples (they differ only in load/store operations, layouts and
    /// dependencies), so one pipeline and one framebuffer serve all of them.
    ///
    /// With `samples` samples per pixel above one, the colour and depth
    /// attachments are multisampled and a third, single-sampled attachment receives the
    /// colour resolved (the mean of each pixel's samples) at the end of every part: the
    /// resolve is what goes to `color_use`, the multisampled colour is kept between parts
    /// and dropped after the last. Every part resolves so that all parts stay compatible
    /// (the same attachments); only the last part's resolve is read.
    pub fn new_multisampled(
        gpu: &Arc<Gpu>,
        color_format: vk::Format,
        depth_format: vk::Format,
        color_use: ColorUse,
        part: PassPart,
        samples: vk::SampleCountFlags,
    ) -> Result<RenderPass, VkError> {
        let multisampled = samples != vk::SampleCountFlags::TYPE_1;
        let (use_layout, after_stage, after_access) = color_use.next_use();
        let attachments = attachments(color_format, depth_format, samples, part, use_layout);
        let reference = |attachment, layout| vk::AttachmentReference { attachment, layout };
        let color_ref = [reference(0, vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)];
        let depth_ref = reference(1, vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL);
        let resolve_ref = [reference(2, vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)];
        let mut subpass = vk::SubpassDescription::default()
            .pipeline_bind_point(vk::PipelineBindPoint::GRAPHICS)
            .color_attachments(&color_ref)
            .depth_stencil_attachment(&depth_ref);
        if multisampled {
            subpass = subpass.resolve_attachments(&resolve_ref);
        }
        let subpasses = [subpass];
        let dependencies = dependencies(after_stage, after_access);
        let info = vk::RenderPassCreateInfo::default()
            .attachments(&attachments)
            .subpasses(&subpasses)
            .dependencies(&dependencies);
        // SAFETY: valid create info on a live device.
        let raw = unsafe { gpu.device.create_render_pass(&info, None) }
            .map_err(|r| VkError::call("vkCreateRenderPass", r))?;
        Ok(RenderPass {
            handle: Arc::new(Handle::new(gpu, raw)),
            samples,
        })
    }

    pub(super) fn raw(&self) -> vk::RenderPass {
        self.handle.raw
    }

    /// Keeps the pass alive for a command buffer that begins it.
    pub(super) fn in_use(&self) -> InUse {
        self.handle.clone()
    }

    /// Samples per pixel of its colour and depth attachments (and of every pipeline made
    /// for it).
    pub fn samples(&self) -> vk::SampleCountFlags {
        self.samples
    }
}

/// The colour and depth attachments of a part (and the resolve where multisampled): cleared
/// by the part that opens, kept for the next part by one that does not close.
fn attachments(
    color_format: vk::Format,
    depth_format: vk::Format,
    samples: vk::SampleCountFlags,
    part: PassPart,
    use_layout: vk::ImageLayout,
) -> Vec<vk::AttachmentDescription> {
    let multisampled = samples != vk::SampleCountFlags::TYPE_1;
    let opens = matches!(part, PassPart::Whole | PassPart::Opening);
    let closes = matches!(part, PassPart::Whole | PassPart::Closing);
    let (load, initial_color, initial_depth) = if opens {
        (
            vk::AttachmentLoadOp::CLEAR,
            vk::ImageLayout::UNDEFINED,
            vk::ImageLayout::UNDEFINED,
        )
    } else {
        (
            vk::AttachmentLoadOp::LOAD,
            vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
            vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
        )
    };
    // Depth (and, multisampled, the colour's samples) is kept only for a next part.
    let (final_color, kept_store) = if closes {
        (use_layout, vk::AttachmentStoreOp::DONT_CARE)
    } else {
        (
            vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
            vk::AttachmentStoreOp::STORE,
        )
    };
    // Multisampled, the colour attachment is the samples, which stay in the attachment
    // layout and are not needed after the last part; its resolve takes the final layout.
    let (sample_store, sample_final) = if multisampled {
        (kept_store, vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL)
    } else {
        (vk::AttachmentStoreOp::STORE, final_color)
    };
    let color = vk::AttachmentDescription::default()
        .format(color_format)
        .samples(samples)
        .load_op(load)
        .store_op(sample_store)
        .stencil_load_op(vk::AttachmentLoadOp::DONT_CARE)
        .stencil_store_op(vk::AttachmentStoreOp::DONT_CARE)
        .initial_layout(initial_color)
        .final_layout(sample_final);
    let depth = color
        .format(depth_format)
        .store_op(kept_store)
        .initial_layout(initial_depth)
        .final_layout(vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL);
    let mut attachments = vec![color, depth];
    if multisampled {
        // Written whole by the resolve: its earlier contents are not needed. It starts in
        // the colour's initial layout.
        attachments.push(
            color
                .samples(vk::SampleCountFlags::TYPE_1)
                .load_op(vk::AttachmentLoadOp::DONT_CARE)
                .store_op(vk::AttachmentStoreOp::STORE)
                .final_layout(final_color),
        );
    }
    attachments
}

/// The pass's two dependencies, on the colour image's previous use and on its next
/// (`after_stage`, `after_access`).
fn dependencies(
    after_stage: vk::PipelineStageFlags,
    after_access: vk::AccessFlags,
) -> [vk::SubpassDependency; 2] {
    let attachment_writes =
        vk::AccessFlags::COLOR_ATTACHMENT_WRITE | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE;
    let attachment_stages = vk::PipelineStageFlags::COLOR_ATTACHMENT_OUTPUT
        | vk::PipelineStageFlags::EARLY_FRAGMENT_TESTS
        | vk::PipelineStageFlags::LATE_FRAGMENT_TESTS;
    let attachment_access = attachment_writes
        | vk::AccessFlags::COLOR_ATTACHMENT_READ
        | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_READ;
    // One set of dependencies serves every part: render passes are compatible (one
    // pipeline, one framebuffer) only if their dependencies are identical.
    //
    // Before: the previous use of the colour image (a copy out, the presentation engine's
    // read, signalled by the acquire semaphore at COLOR_ATTACHMENT_OUTPUT, or the host's
    // read) must finish before this pass's layout transition and clear write it (WAR);
    // the previous frame's or part's colour and depth writes are complete and visible
    // before this pass clears, or loads, tests and blends over them (WAW, RAW).
    let before = vk::SubpassDependency::default()
        .src_subpass(vk::SUBPASS_EXTERNAL)
        .dst_subpass(0)
        .src_stage_mask(after_stage | attachment_stages)
        .src_access_mask(attachment_writes)
        .dst_stage_mask(attachment_stages)
        .dst_access_mask(attachment_access);
    // After: colour writes (and the transition to the final layout) complete before the
    // copy reads the image, before presentation, before the host reads it, or before the
    // next part loads colour and depth.
    let after = vk::SubpassDependency::default()
        .src_subpass(0)
        .dst_subpass(vk::SUBPASS_EXTERNAL)
        .src_stage_mask(attachment_stages)
        .src_access_mask(attachment_writes)
        .dst_stage_mask(after_stage | attachment_stages)
        .dst_access_mask(after_access | attachment_access);
    [before, after]
}

/// A framebuffer, with what keeps its attachments alive while a frame draws into it.
pub struct Framebuffer {
    handles: Arc<FramebufferHandles>,
    extent: vk::Extent2D,
}

/// Field order is drop order: the framebuffer before its attachments.
struct FramebufferHandles {
    raw: Handle<vk::Framebuffer>,
    _attachments: Vec<InUse>,
}

impl Framebuffer {
    /// A framebuffer of `views` (colour, depth) for `render_pass` and every pass compatible
    /// with it, keeping `attachments` (the images behind the views) as long as it lives.
    pub(super) fn new(
        gpu: &Arc<Gpu>,
        render_pass: &RenderPass,
        views: &[vk::ImageView],
        attachments: Vec<InUse>,
        extent: vk::Extent2D,
    ) -> Result<Framebuffer, VkError> {
        let info = vk::FramebufferCreateInfo::default()
            .render_pass(render_pass.raw())
            .attachments(views)
            .width(extent.width)
            .height(extent.height)
            .layers(1);
        // SAFETY: the views are live and match the render pass's attachments in format and
        // extent.
        let raw = unsafe { gpu.device.create_framebuffer(&info, None) }
            .map_err(|r| VkError::call("vkCreateFramebuffer", r))?;
        Ok(Framebuffer {
            handles: Arc::new(FramebufferHandles {
                raw: Handle::new(gpu, raw),
                _attachments: attachments,
            }),
            extent,
        })
    }

    pub(super) fn raw(&self) -> vk::Framebuffer {
        self.handles.raw.raw
    }

    /// Keeps the framebuffer and its attachments alive for a command buffer that draws into
    /// it.
    pub(super) fn in_use(&self) -> InUse {
        self.handles.clone()
    }

    /// Its size in pixels.
    pub fn extent(&self) -> vk::Extent2D {
        self.extent
    }
}
