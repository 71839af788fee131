//! Descriptor and pipeline layouts, descriptor sets and graphics pipelines, described by the
//! caller: the backend takes SPIR-V words, a vertex layout and fixed-function state, and
//! knows nothing of which shader variant a scene needs (the render layer chooses that).

use std::sync::Arc;

use ash::vk;

use super::in_use::{Handle, InUse};
use super::memory::Buffer;
use super::portability::check_pipeline;
use super::render_pass::{DEPTH_COMPARE, RenderPass};
use super::{Gpu, VkError};

/// The vertex and fragment stages, the stages gouraud's uniforms and push constants reach.
pub const VERTEX_AND_FRAGMENT: vk::ShaderStageFlags = vk::ShaderStageFlags::from_raw(
    vk::ShaderStageFlags::VERTEX.as_raw() | vk::ShaderStageFlags::FRAGMENT.as_raw(),
);

/// One uniform-buffer binding of descriptor set 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct UniformBinding {
    /// The binding number in the shaders (`layout(binding = N)`).
    pub binding: u32,
    /// A dynamic uniform buffer: its offset is given when the set is bound (one region per
    /// draw).
    pub dynamic: bool,
    /// The shader stages that read it.
    pub stages: vk::ShaderStageFlags,
}

/// A push-constant range of a pipeline layout: `size` bytes from offset 0, seen by
/// `stages` (a multiple of 4, at most the device's maxPushConstantsSize; 128 is guaranteed).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PushConstants {
    /// Bytes, from offset 0.
    pub size: u32,
    /// The shader stages that read them.
    pub stages: vk::ShaderStageFlags,
}

/// Descriptor set 0 of uniform buffers, and the pipeline layout made of it (with a push-
/// constant range where asked for).
pub struct PipelineLayout {
    handles: Arc<LayoutHandles>,
    bindings: Vec<UniformBinding>,
    push: Option<PushConstants>,
}

// Field order is drop order: the pipeline layout before the set layout it is made of.
struct LayoutHandles {
    raw: Handle<vk::PipelineLayout>,
    set_layout: Handle<vk::DescriptorSetLayout>,
}

fn descriptor_type(b: &UniformBinding) -> vk::DescriptorType {
    if b.dynamic {
        vk::DescriptorType::UNIFORM_BUFFER_DYNAMIC
    } else {
        vk::DescriptorType::UNIFORM_BUFFER
    }
}

impl PipelineLayout {
    /// Set 0 of `bindings` (in order) and the pipeline layout of it alone.
    pub fn new(gpu: &Arc<Gpu>, bindings: &[UniformBinding]) -> Result<PipelineLayout, VkError> {
        Self::make(gpu, bindings, None)
    }

    /// As `new`, with a push-constant range. Its set 0 is defined as `new`'s with the same
    /// bindings, so a descriptor set allocated for one binds with the other (Vulkan accepts
    /// identically defined set layouts): an overlay reads a scene's uniform blocks this way.
    pub fn with_push_constants(
        gpu: &Arc<Gpu>,
        bindings: &[UniformBinding],
        push: PushConstants,
    ) -> Result<PipelineLayout, VkError> {
        let max = gpu.info().limits.max_push_constants_size;
        if push.size == 0 || !push.size.is_multiple_of(4) || push.size > max {
            return Err(VkError::Internal(format!(
                "a push-constant range of {} bytes (a multiple of 4, at most {max})",
                push.size
            )));
        }
        Self::make(gpu, bindings, Some(push))
    }

    fn make(
        gpu: &Arc<Gpu>,
        bindings: &[UniformBinding],
        push: Option<PushConstants>,
    ) -> Result<PipelineLayout, VkError> {
        let vk_bindings: Vec<vk::DescriptorSetLayoutBinding> = bindings
            .iter()
            .map(|b| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(b.binding)
                    .descriptor_type(descriptor_type(b))
                    .descriptor_count(1)
                    .stage_flags(b.stages)
            })
            .collect();
        let set_info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&vk_bindings);
        // SAFETY: valid create infos on a live device; each handle is owned as soon as it
        // exists, so an error below still destroys what was made.
        let set_layout = unsafe { gpu.device.create_descriptor_set_layout(&set_info, None) }
            .map_err(|r| VkError::call("vkCreateDescriptorSetLayout", r))?;
        let set_layout = Handle::new(gpu, set_layout);
        let set_layouts = [set_layout.raw];
        let ranges: Vec<vk::PushConstantRange> = push
            .iter()
            .map(|p| vk::PushConstantRange {
                stage_flags: p.stages,
                offset: 0,
                size: p.size,
            })
            .collect();
        let info = vk::PipelineLayoutCreateInfo::default()
            .set_layouts(&set_layouts)
            .push_constant_ranges(&ranges);
        // SAFETY: as above; the set layout is live.
        let raw = unsafe { gpu.device.create_pipeline_layout(&info, None) }
            .map_err(|r| VkError::call("vkCreatePipelineLayout", r))?;
        Ok(PipelineLayout {
            handles: Arc::new(LayoutHandles {
                raw: Handle::new(gpu, raw),
                set_layout,
            }),
            bindings: bindings.to_vec(),
            push,
        })
    }

    pub(super) fn raw(&self) -> vk::PipelineLayout {
        self.handles.raw.raw
    }

    /// Keeps the layout alive for a command buffer that uses it.
    pub(super) fn in_use(&self) -> InUse {
        self.handles.clone()
    }

    /// The push-constant range, if the layout has one.
    pub fn push_constants(&self) -> Option<PushConstants> {
        self.push
    }
}

/// One descriptor set of a layout, with its own pool. Holds the layout alive (a set must not
/// outlive the layout it was allocated with while it is bound) and the buffers it names (a
/// frame that binds the set reads them).
pub struct DescriptorSet {
    handles: Arc<SetHandles>,
}

/// Field order is drop order: the pool (and the set with it) before what the set names.
struct SetHandles {
    _pool: Handle<vk::DescriptorPool>,
    raw: vk::DescriptorSet,
    _layout: Arc<PipelineLayout>,
    _buffers: Vec<InUse>,
}

impl DescriptorSet {
    /// Points each binding of `layout` (in its order) at the first `range` bytes of its
    /// buffer; a dynamic binding's range is one region, moved by the offset at bind time.
    pub fn new(
        gpu: &Arc<Gpu>,
        layout: &Arc<PipelineLayout>,
        buffers: &[(&Buffer, vk::DeviceSize)],
    ) -> Result<DescriptorSet, VkError> {
        if buffers.len() != layout.bindings.len() {
            return Err(VkError::Internal(format!(
                "a descriptor set of {} bindings given {} buffers",
                layout.bindings.len(),
                buffers.len()
            )));
        }
        let sizes: Vec<vk::DescriptorPoolSize> = layout
            .bindings
            .iter()
            .map(|b| vk::DescriptorPoolSize {
                ty: descriptor_type(b),
                descriptor_count: 1,
            })
            .collect();
        let pool_info = vk::DescriptorPoolCreateInfo::default()
            .max_sets(1)
            .pool_sizes(&sizes);
        // SAFETY: valid create infos; the pool is owned by `pool` as soon as it exists.
        let pool = unsafe { gpu.device.create_descriptor_pool(&pool_info, None) }
            .map_err(|r| VkError::call("vkCreateDescriptorPool", r))?;
        let pool = Handle::new(gpu, pool);
        let set_layouts = [layout.handles.set_layout.raw];
        let alloc = vk::DescriptorSetAllocateInfo::default()
            .descriptor_pool(pool.raw)
            .set_layouts(&set_layouts);
        // SAFETY: the pool has room for exactly this set; it is freed with the pool.
        let raw = unsafe { gpu.device.allocate_descriptor_sets(&alloc) }
            .map_err(|r| VkError::call("vkAllocateDescriptorSets", r))?[0];
        let infos: Vec<[vk::DescriptorBufferInfo; 1]> = buffers
            .iter()
            .map(|(buffer, range)| {
                [vk::DescriptorBufferInfo::default()
                    .buffer(buffer.raw())
                    .range(*range)]
            })
            .collect();
        let writes: Vec<vk::WriteDescriptorSet> = layout
            .bindings
            .iter()
            .zip(&infos)
            .map(|(b, info)| {
                vk::WriteDescriptorSet::default()
                    .dst_set(raw)
                    .dst_binding(b.binding)
                    .descriptor_type(descriptor_type(b))
                    .buffer_info(info)
            })
            .collect();
        // SAFETY: the set is new (not in use); the buffers are live and kept with the set.
        unsafe { gpu.device.update_descriptor_sets(&writes, &[]) };
        Ok(DescriptorSet {
            handles: Arc::new(SetHandles {
                _pool: pool,
                raw,
                _layout: layout.clone(),
                _buffers: buffers.iter().map(|(b, _)| b.in_use()).collect(),
            }),
        })
    }

    pub(super) fn raw(&self) -> vk::DescriptorSet {
        self.handles.raw
    }

    /// Keeps the set, its layout and its buffers alive for a command buffer that binds it.
    pub(super) fn in_use(&self) -> InUse {
        self.handles.clone()
    }
}

/// One attribute of a vertex buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VertexAttribute {
    /// The shader input's `layout(location = N)`.
    pub location: u32,
    /// Its format (R32G32B32_SFLOAT for a vec3).
    pub format: vk::Format,
    /// Bytes from the start of the vertex.
    pub offset: u32,
}

/// One vertex buffer binding (binding = its index in `PipelineDesc::vertex_buffers`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct VertexBufferLayout {
    /// Bytes from one vertex (or instance) to the next.
    pub stride: u32,
    /// The attributes read from each vertex.
    pub attributes: Vec<VertexAttribute>,
    /// Read once per instance rather than per vertex (VK_VERTEX_INPUT_RATE_INSTANCE).
    pub per_instance: bool,
}

/// Depth testing of a pipeline (the convention is reverse-Z: `DEPTH_COMPARE`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DepthMode {
    /// Test and write: the shaded surfaces.
    TestWrite,
    /// Test, never write: marks drawn over the surfaces (overlays).
    TestOnly,
    /// Neither: drawn over everything.
    Off,
}

/// Everything a graphics pipeline is made of.
#[derive(Clone, Debug)]
pub struct PipelineDesc<'a> {
    /// SPIR-V words of the vertex stage (entry point `main`).
    pub vertex_shader: &'a [u32],
    /// SPIR-V words of the fragment stage (entry point `main`).
    pub fragment_shader: &'a [u32],
    /// One per binding, in binding order.
    pub vertex_buffers: Vec<VertexBufferLayout>,
    /// Triangle, line or point lists.
    pub topology: vk::PrimitiveTopology,
    /// Cull back faces (counter-clockwise is the front).
    pub cull_back: bool,
    /// VK_EXT_provoking_vertex LAST_VERTEX (only on a device created with it).
    pub provoking_last: bool,
    /// Depth test and write.
    pub depth: DepthMode,
}

/// A graphics pipeline (`PipelineDesc`), kept alive by the frames that bind it.
pub struct Pipeline {
    handle: Arc<Handle<vk::Pipeline>>,
}

struct ShaderModule<'a> {
    raw: vk::ShaderModule,
    gpu: &'a Gpu,
}

impl<'a> ShaderModule<'a> {
    fn new(gpu: &'a Gpu, words: &[u32]) -> Result<ShaderModule<'a>, VkError> {
        let info = vk::ShaderModuleCreateInfo::default().code(words);
        // SAFETY: the words are a SPIR-V module (the callers pass modules naga validated at
        // build time); the module is owned by the returned value.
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

/// Refuses, naming what is missing, a topology or vertex layout that a device of the
/// portability subset (VK_KHR_portability_subset) cannot draw.
fn check_inputs(gpu: &Gpu, desc: &PipelineDesc) -> Result<(), VkError> {
    check_pipeline(
        gpu.info().portability_subset.as_ref(),
        desc.topology,
        &desc.vertex_buffers,
    )
    .map_err(|missing| VkError::PortabilitySubset {
        device: gpu.info().name.clone(),
        missing,
    })
}

impl Pipeline {
    /// A pipeline for subpass 0 of `render_pass` (and every pass compatible with it), with
    /// the viewport and scissor as dynamic state.
    pub fn new(
        gpu: &Arc<Gpu>,
        layout: &PipelineLayout,
        render_pass: &RenderPass,
        desc: &PipelineDesc,
    ) -> Result<Pipeline, VkError> {
        if desc.provoking_last && !gpu.provoking_vertex_enabled() {
            return Err(VkError::internal(
                "LAST_VERTEX provoking mode on a device without VK_EXT_provoking_vertex",
            ));
        }
        check_inputs(gpu, desc)?;
        let vertex = ShaderModule::new(gpu, desc.vertex_shader)?;
        let fragment = ShaderModule::new(gpu, desc.fragment_shader)?;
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
        // One binding per buffer, in order.
        let bindings: Vec<vk::VertexInputBindingDescription> = desc
            .vertex_buffers
            .iter()
            .enumerate()
            .map(|(i, b)| vk::VertexInputBindingDescription {
                binding: i as u32,
                stride: b.stride,
                input_rate: if b.per_instance {
                    vk::VertexInputRate::INSTANCE
                } else {
                    vk::VertexInputRate::VERTEX
                },
            })
            .collect();
        let attributes: Vec<vk::VertexInputAttributeDescription> = desc
            .vertex_buffers
            .iter()
            .enumerate()
            .flat_map(|(i, b)| {
                b.attributes
                    .iter()
                    .map(move |a| vk::VertexInputAttributeDescription {
                        location: a.location,
                        binding: i as u32,
                        format: a.format,
                        offset: a.offset,
                    })
            })
            .collect();
        let vertex_input = vk::PipelineVertexInputStateCreateInfo::default()
            .vertex_binding_descriptions(&bindings)
            .vertex_attribute_descriptions(&attributes);
        let input_assembly =
            vk::PipelineInputAssemblyStateCreateInfo::default().topology(desc.topology);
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
            .cull_mode(if desc.cull_back {
                vk::CullModeFlags::BACK
            } else {
                vk::CullModeFlags::NONE
            })
            .front_face(vk::FrontFace::COUNTER_CLOCKWISE)
            .line_width(1.0);
        if desc.provoking_last {
            rasterization = rasterization.push_next(&mut provoking);
        }
        let multisample = vk::PipelineMultisampleStateCreateInfo::default()
            .rasterization_samples(render_pass.samples());
        let depth = vk::PipelineDepthStencilStateCreateInfo::default()
            .depth_test_enable(desc.depth != DepthMode::Off)
            .depth_write_enable(desc.depth == DepthMode::TestWrite)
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
            .layout(layout.raw())
            .render_pass(render_pass.raw())
            .subpass(0);
        // SAFETY: every state struct outlives the call; the modules are destroyed after it.
        let raw = unsafe {
            gpu.device
                .create_graphics_pipelines(vk::PipelineCache::null(), &[info], None)
        }
        .map_err(|(_, r)| VkError::call("vkCreateGraphicsPipelines", r))?[0];
        Ok(Pipeline {
            handle: Arc::new(Handle::new(gpu, raw)),
        })
    }

    pub(super) fn raw(&self) -> vk::Pipeline {
        self.handle.raw
    }

    /// Keeps the pipeline alive for a command buffer that binds it.
    pub(super) fn in_use(&self) -> InUse {
        self.handle.clone()
    }
}
