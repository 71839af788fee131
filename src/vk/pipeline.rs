//! Render pass, framebuffer, descriptor and pipeline layouts, and the graphics pipeline of one
//! shader variant. A classic render pass (not dynamic rendering) so that the validation
//! layer's synchronization checks see the attachments (shared/notes/vulkan-here.md).

use std::sync::Arc;

use ash::vk;

use super::{Gpu, VkError};
use crate::shaders::{self, VertexVariant};

/// The depth convention, shared by every render loop that uses these pipelines: reverse-Z.
/// The projection (`lighting::transform::gl_to_vulkan_clip`) maps the near plane to depth 1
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

pub struct RenderPass {
    pub raw: vk::RenderPass,
    gpu: Arc<Gpu>,
}

impl RenderPass {
    /// The whole frame in one pass.
    pub fn new(
        gpu: &Arc<Gpu>,
        color_format: vk::Format,
        depth_format: vk::Format,
        color_use: ColorUse,
    ) -> Result<RenderPass, VkError> {
        Self::new_part(gpu, color_format, depth_format, color_use, PassPart::Whole)
    }

    /// One part of a frame (see `PassPart`). Every part is compatible with every other for the
    /// same formats (they differ only in load/store operations, layouts and dependencies), so
    /// one pipeline and one framebuffer serve all of them.
    pub fn new_part(
        gpu: &Arc<Gpu>,
        color_format: vk::Format,
        depth_format: vk::Format,
        color_use: ColorUse,
        part: PassPart,
    ) -> Result<RenderPass, VkError> {
        let (use_layout, after_stage, after_access) = match color_use {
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
        };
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
        let (final_color, depth_store) = if closes {
            (use_layout, vk::AttachmentStoreOp::DONT_CARE)
        } else {
            (
                vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
                vk::AttachmentStoreOp::STORE,
            )
        };
        let attachments = [
            vk::AttachmentDescription::default()
                .format(color_format)
                .samples(vk::SampleCountFlags::TYPE_1)
                .load_op(load)
                .store_op(vk::AttachmentStoreOp::STORE)
                .stencil_load_op(vk::AttachmentLoadOp::DONT_CARE)
                .stencil_store_op(vk::AttachmentStoreOp::DONT_CARE)
                .initial_layout(initial_color)
                .final_layout(final_color),
            vk::AttachmentDescription::default()
                .format(depth_format)
                .samples(vk::SampleCountFlags::TYPE_1)
                .load_op(load)
                .store_op(depth_store)
                .stencil_load_op(vk::AttachmentLoadOp::DONT_CARE)
                .stencil_store_op(vk::AttachmentStoreOp::DONT_CARE)
                .initial_layout(initial_depth)
                .final_layout(vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL),
        ];
        let color_ref = [vk::AttachmentReference {
            attachment: 0,
            layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
        }];
        let depth_ref = vk::AttachmentReference {
            attachment: 1,
            layout: vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
        };
        let subpasses = [vk::SubpassDescription::default()
            .pipeline_bind_point(vk::PipelineBindPoint::GRAPHICS)
            .color_attachments(&color_ref)
            .depth_stencil_attachment(&depth_ref)];
        let attachment_writes = vk::AccessFlags::COLOR_ATTACHMENT_WRITE
            | vk::AccessFlags::DEPTH_STENCIL_ATTACHMENT_WRITE;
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
        let dependencies = [before, after];
        let info = vk::RenderPassCreateInfo::default()
            .attachments(&attachments)
            .subpasses(&subpasses)
            .dependencies(&dependencies);
        // SAFETY: valid create info on a live device.
        let raw = unsafe { gpu.device.create_render_pass(&info, None) }
            .map_err(|r| VkError::call("vkCreateRenderPass", r))?;
        Ok(RenderPass {
            raw,
            gpu: gpu.clone(),
        })
    }
}

impl RenderPass {
    /// Records the start of this pass on `framebuffer`: colour cleared to `background`, depth
    /// to the far plane (`DEPTH_CLEAR`), and the viewport and scissor set to the whole
    /// framebuffer (they are dynamic state of every pipeline).
    pub fn record_begin(
        &self,
        device: &ash::Device,
        cmd: vk::CommandBuffer,
        framebuffer: &Framebuffer,
        background: [f32; 4],
    ) {
        let extent = framebuffer.extent;
        let clear = [
            vk::ClearValue {
                color: vk::ClearColorValue {
                    float32: background,
                },
            },
            vk::ClearValue {
                depth_stencil: vk::ClearDepthStencilValue {
                    depth: DEPTH_CLEAR,
                    stencil: 0,
                },
            },
        ];
        let area = vk::Rect2D {
            offset: vk::Offset2D::default(),
            extent,
        };
        let begin = vk::RenderPassBeginInfo::default()
            .render_pass(self.raw)
            .framebuffer(framebuffer.raw)
            .render_area(area)
            .clear_values(&clear);
        let viewport = vk::Viewport {
            x: 0.0,
            y: 0.0,
            width: extent.width as f32,
            height: extent.height as f32,
            min_depth: 0.0,
            max_depth: 1.0,
        };
        // SAFETY: the caller records into a command buffer in the recording state, outside
        // any render pass; the framebuffer was made for this pass.
        unsafe {
            device.cmd_begin_render_pass(cmd, &begin, vk::SubpassContents::INLINE);
            device.cmd_set_viewport(cmd, 0, &[viewport]);
            device.cmd_set_scissor(cmd, 0, &[area]);
        }
    }
}

impl Drop for RenderPass {
    fn drop(&mut self) {
        // SAFETY: framebuffers and pipelines made with it are owned by values dropped first.
        unsafe { self.gpu.device.destroy_render_pass(self.raw, None) };
    }
}

pub struct Framebuffer {
    pub raw: vk::Framebuffer,
    pub extent: vk::Extent2D,
    gpu: Arc<Gpu>,
}

impl Framebuffer {
    pub fn new(
        gpu: &Arc<Gpu>,
        render_pass: &RenderPass,
        views: &[vk::ImageView],
        extent: vk::Extent2D,
    ) -> Result<Framebuffer, VkError> {
        let info = vk::FramebufferCreateInfo::default()
            .render_pass(render_pass.raw)
            .attachments(views)
            .width(extent.width)
            .height(extent.height)
            .layers(1);
        // SAFETY: the views match the render pass's attachments.
        let raw = unsafe { gpu.device.create_framebuffer(&info, None) }
            .map_err(|r| VkError::call("vkCreateFramebuffer", r))?;
        Ok(Framebuffer {
            raw,
            extent,
            gpu: gpu.clone(),
        })
    }
}

impl Drop for Framebuffer {
    fn drop(&mut self) {
        // SAFETY: no command buffer using it is in flight (owners wait first).
        unsafe { self.gpu.device.destroy_framebuffer(self.raw, None) };
    }
}

/// Set 0: binding 0 the frame block (projection, lights), binding 1 the object block with a
/// dynamic offset (one region per draw). Both read by the vertex shader, and by the fragment
/// shader of per-fragment lighting.
pub struct PipelineLayout {
    pub raw: vk::PipelineLayout,
    pub set_layout: vk::DescriptorSetLayout,
    gpu: Arc<Gpu>,
}

impl PipelineLayout {
    pub fn new(gpu: &Arc<Gpu>) -> Result<PipelineLayout, VkError> {
        let bindings = [
            vk::DescriptorSetLayoutBinding::default()
                .binding(0)
                .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER)
                .descriptor_count(1)
                .stage_flags(vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT),
            vk::DescriptorSetLayoutBinding::default()
                .binding(1)
                .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC)
                .descriptor_count(1)
                .stage_flags(vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT),
        ];
        let set_info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
        // SAFETY: valid create infos; handles are owned by `layout` as soon as they exist.
        let set_layout = unsafe { gpu.device.create_descriptor_set_layout(&set_info, None) }
            .map_err(|r| VkError::call("vkCreateDescriptorSetLayout", r))?;
        let mut layout = PipelineLayout {
            raw: vk::PipelineLayout::null(),
            set_layout,
            gpu: gpu.clone(),
        };
        let set_layouts = [set_layout];
        let info = vk::PipelineLayoutCreateInfo::default().set_layouts(&set_layouts);
        layout.raw = unsafe { gpu.device.create_pipeline_layout(&info, None) }
            .map_err(|r| VkError::call("vkCreatePipelineLayout", r))?;
        Ok(layout)
    }
}

impl Drop for PipelineLayout {
    fn drop(&mut self) {
        // SAFETY: pipelines and descriptor sets using these layouts are dropped first.
        unsafe {
            self.gpu.device.destroy_pipeline_layout(self.raw, None);
            self.gpu
                .device
                .destroy_descriptor_set_layout(self.set_layout, None);
        }
    }
}

/// Fixed-function state that is not part of the shader variant.
#[derive(Clone, Copy, Debug)]
pub struct RasterState {
    pub cull_back: bool,
    /// Use VK_EXT_provoking_vertex LAST_VERTEX (flat shading on a device that has it).
    pub provoking_last: bool,
}

pub struct Pipeline {
    pub raw: vk::Pipeline,
    gpu: Arc<Gpu>,
}

struct ShaderModule<'a> {
    raw: vk::ShaderModule,
    gpu: &'a Gpu,
}

impl<'a> ShaderModule<'a> {
    fn new(gpu: &'a Gpu, words: &[u32]) -> Result<ShaderModule<'a>, VkError> {
        let info = vk::ShaderModuleCreateInfo::default().code(words);
        // SAFETY: the words are a module naga validated at build time.
        let raw = unsafe { gpu.device.create_shader_module(&info, None) }
            .map_err(|r| VkError::call("vkCreateShaderModule", r))?;
        Ok(ShaderModule { raw, gpu })
    }
}

impl Drop for ShaderModule<'_> {
    fn drop(&mut self) {
        // SAFETY: modules may be destroyed once the pipelines using them are created.
        unsafe { self.gpu.device.destroy_shader_module(self.raw, None) };
    }
}

impl Pipeline {
    pub fn new(
        gpu: &Arc<Gpu>,
        layout: &PipelineLayout,
        render_pass: &RenderPass,
        variant: &VertexVariant,
        raster: RasterState,
    ) -> Result<Pipeline, VkError> {
        let vertex_words = shaders::vertex_module(variant).ok_or_else(|| {
            VkError::Internal(format!("no baked vertex shader for variant {variant:?}"))
        })?;
        let fragment_words = shaders::fragment_module_for(variant).ok_or_else(|| {
            VkError::Internal(format!("no baked fragment shader for variant {variant:?}"))
        })?;
        let vertex = ShaderModule::new(gpu, &vertex_words)?;
        let fragment = ShaderModule::new(gpu, &fragment_words)?;
        let stages = [
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::VERTEX)
                .module(vertex.raw)
                .name(c"main"),
            vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::FRAGMENT)
                .module(fragment.raw)
                .name(c"main"),
        ];

        // Positions and normals in separate buffers, so an unlit variant binds no normals.
        let stride = std::mem::size_of::<[f32; 3]>() as u32;
        let mut bindings = vec![vk::VertexInputBindingDescription {
            binding: 0,
            stride,
            input_rate: vk::VertexInputRate::VERTEX,
        }];
        let mut attributes = vec![vk::VertexInputAttributeDescription {
            location: 0,
            binding: 0,
            format: vk::Format::R32G32B32_SFLOAT,
            offset: 0,
        }];
        if variant.lit() {
            bindings.push(vk::VertexInputBindingDescription {
                binding: 1,
                stride,
                input_rate: vk::VertexInputRate::VERTEX,
            });
            attributes.push(vk::VertexInputAttributeDescription {
                location: 1,
                binding: 1,
                format: vk::Format::R32G32B32_SFLOAT,
                offset: 0,
            });
        }
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(&bindings)
            .vertex_attribute_descriptions(&attributes);
        let input_assembly = vk::PipelineInputAssemblyStateCreateInfo::default()
            .topology(vk::PrimitiveTopology::TRIANGLE_LIST);
        let viewport = vk::PipelineViewportStateCreateInfo::default()
            .viewport_count(1)
            .scissor_count(1);
        let mut provoking = vk::PipelineRasterizationProvokingVertexStateCreateInfoEXT::default()
            .provoking_vertex_mode(vk::ProvokingVertexModeEXT::LAST_VERTEX);
        // The projection flips y so the image has OpenGL's orientation; Vulkan's facing rule
        // is stated in framebuffer coordinates (y down) with the sign that makes it the
        // visual winding, so OpenGL's counter-clockwise front faces stay counter-clockwise.
        let mut rasterization = vk::PipelineRasterizationStateCreateInfo::default()
            .polygon_mode(vk::PolygonMode::FILL)
            .cull_mode(if raster.cull_back {
                vk::CullModeFlags::BACK
            } else {
                vk::CullModeFlags::NONE
            })
            .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
            .line_width(1.0);
        if raster.provoking_last {
            rasterization = rasterization.push_next(&mut provoking);
        }
        let multisample = vk::PipelineMultisampleStateCreateInfo::default()
            .rasterization_samples(vk::SampleCountFlags::TYPE_1);
        let depth = vk::PipelineDepthStencilStateCreateInfo::default()
            .depth_test_enable(true)
            .depth_write_enable(true)
            .depth_compare_op(DEPTH_COMPARE);
        let blend_attachments = [vk::PipelineColorBlendAttachmentState::default()
            .blend_enable(false)
            .color_write_mask(vk::ColorComponentFlags::RGBA)];
        let blend =
            vk::PipelineColorBlendStateCreateInfo::default().attachments(&blend_attachments);
        let dynamic_states = [vk::DynamicState::VIEWPORT, vk::DynamicState::SCISSOR];
        let dynamic = vk::PipelineDynamicStateCreateInfo::default().dynamic_states(&dynamic_states);

        let info = vk::GraphicsPipelineCreateInfo::default()
            .stages(&stages)
            .vertex_input_state(&vertex_input)
            .input_assembly_state(&input_assembly)
            .viewport_state(&viewport)
            .rasterization_state(&rasterization)
            .multisample_state(&multisample)
            .depth_stencil_state(&depth)
            .color_blend_state(&blend)
            .dynamic_state(&dynamic)
            .layout(layout.raw)
            .render_pass(render_pass.raw)
            .subpass(0);
        // SAFETY: every state struct outlives the call; modules are destroyed after it.
        let raw = unsafe {
            gpu.device
                .create_graphics_pipelines(vk::PipelineCache::null(), &[info], None)
        }
        .map_err(|(_, r)| VkError::call("vkCreateGraphicsPipelines", r))?[0];
        Ok(Pipeline {
            raw,
            gpu: gpu.clone(),
        })
    }
}

impl Drop for Pipeline {
    fn drop(&mut self) {
        // SAFETY: no command buffer using it is in flight (owners wait first).
        unsafe { self.gpu.device.destroy_pipeline(self.raw, None) };
    }
}

/// The one descriptor set a scene needs, with its pool.
pub struct DescriptorSet {
    pool: vk::DescriptorPool,
    pub raw: vk::DescriptorSet,
    gpu: Arc<Gpu>,
}

impl DescriptorSet {
    /// Points binding 0 at `frame` (its whole range) and binding 1 at `object_block_size`
    /// bytes of `objects` (moved per draw by the dynamic offset).
    pub fn new(
        gpu: &Arc<Gpu>,
        layout: &PipelineLayout,
        frame: (vk::Buffer, vk::DeviceSize),
        objects: (vk::Buffer, vk::DeviceSize),
    ) -> Result<DescriptorSet, VkError> {
        let sizes = [
            vk::DescriptorPoolSize {
                ty: vk::DescriptorType::UNIFORM_BUFFER,
                descriptor_count: 1,
            },
            vk::DescriptorPoolSize {
                ty: vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC,
                descriptor_count: 1,
            },
        ];
        let pool_info = vk::DescriptorPoolCreateInfo::default()
            .max_sets(1)
            .pool_sizes(&sizes);
        // SAFETY: valid create infos; the pool is owned by `set` as soon as it exists.
        let pool = unsafe { gpu.device.create_descriptor_pool(&pool_info, None) }
            .map_err(|r| VkError::call("vkCreateDescriptorPool", r))?;
        let mut set = DescriptorSet {
            pool,
            raw: vk::DescriptorSet::null(),
            gpu: gpu.clone(),
        };
        let set_layouts = [layout.set_layout];
        let alloc = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(pool)
            .set_layouts(&set_layouts);
        set.raw = unsafe { gpu.device.allocate_descriptor_sets(&alloc) }
            .map_err(|r| VkError::call("vkAllocateDescriptorSets", r))?[0];
        let frame_info = [vk::DescriptorBufferInfo {
            buffer: frame.0,
            offset: 0,
            range: frame.1,
        }];
        let object_info = [vk::DescriptorBufferInfo {
            buffer: objects.0,
            offset: 0,
            range: objects.1,
        }];
        let writes = [
            vk::WriteDescriptorSet::default()
                .dst_set(set.raw)
                .dst_binding(0)
                .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER)
                .buffer_info(&frame_info),
            vk::WriteDescriptorSet::default()
                .dst_set(set.raw)
                .dst_binding(1)
                .descriptor_type(vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC)
                .buffer_info(&object_info),
        ];
        // SAFETY: the set is not in use; the buffers are live.
        unsafe { gpu.device.update_descriptor_sets(&writes, &[]) };
        Ok(set)
    }
}

impl Drop for DescriptorSet {
    fn drop(&mut self) {
        // SAFETY: no command buffer using the set is in flight; the set goes with its pool.
        unsafe { self.gpu.device.destroy_descriptor_pool(self.pool, None) };
    }
}
