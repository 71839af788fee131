//! Which pipeline a scene runs: the baked shader modules of its plan's variant, its vertex
//! layout (positions, and normals only when lit) and its uniform bindings. The backend
//! (`vk::Pipeline`) takes these as plain descriptions.

use std::sync::Arc;

use ash::vk::{Format, PrimitiveTopology, ShaderStageFlags};

use crate::shaders::{self, VertexVariant};
use crate::vk::{
    DepthMode, Gpu, Pipeline, PipelineDesc, PipelineLayout, RenderPass, UniformBinding,
    VertexAttribute, VertexBufferLayout, VkError,
};

/// Binding 0: the frame block (projection, lights); binding 1: the object block, one region
/// per draw at a dynamic offset. Read by the vertex shader, and by the fragment shader of
/// per-fragment lighting.
pub(super) const SCENE_BINDINGS: [UniformBinding; 2] = [
    UniformBinding {
        binding: 0,
        dynamic: false,
        stages: ShaderStageFlags::from_raw(
            ShaderStageFlags::VERTEX.as_raw() | ShaderStageFlags::FRAGMENT.as_raw(),
        ),
    },
    UniformBinding {
        binding: 1,
        dynamic: true,
        stages: ShaderStageFlags::from_raw(
            ShaderStageFlags::VERTEX.as_raw() | ShaderStageFlags::FRAGMENT.as_raw(),
        ),
    },
];

/// Positions in binding 0 and normals in binding 1, each a tightly packed [f32; 3], so that
/// an unlit variant binds no normals at all.
fn vertex_layout(lit: bool) -> Vec<VertexBufferLayout> {
    let vec3 = |location| VertexBufferLayout {
        stride: std::mem::size_of::<[f32; 3]>() as u32,
        attributes: vec![VertexAttribute {
            location,
            format: Format::R32G32B32_SFLOAT,
            offset: 0,
        }],
    };
    let mut buffers = vec![vec3(0)];
    if lit {
        buffers.push(vec3(1));
    }
    buffers
}

/// The pipeline of `variant` for frames of `render_pass`.
pub(super) fn scene_pipeline(
    gpu: &Arc<Gpu>,
    layout: &PipelineLayout,
    render_pass: &RenderPass,
    variant: &VertexVariant,
    cull_back: bool,
    provoking_last: bool,
) -> Result<Pipeline, VkError> {
    let vertex = shaders::vertex_module(variant).ok_or_else(|| {
        VkError::Internal(format!("no baked vertex shader for variant {variant:?}"))
    })?;
    let fragment = shaders::fragment_module_for(variant).ok_or_else(|| {
        VkError::Internal(format!("no baked fragment shader for variant {variant:?}"))
    })?;
    Pipeline::new(
        gpu,
        layout,
        render_pass,
        &PipelineDesc {
            vertex_shader: &vertex,
            fragment_shader: &fragment,
            vertex_buffers: vertex_layout(variant.lit()),
            topology: PrimitiveTopology::TRIANGLE_LIST,
            cull_back,
            provoking_last,
            depth: DepthMode::TestWrite,
        },
    )
}
