//! Which pipeline a scene runs: the baked shader modules of its plan's variant, its vertex
//! layout (positions, and normals only when lit) and its uniform bindings. The backend
//! (`vk::Pipeline`) takes these as plain descriptions.

use std::sync::Arc;

use ash::vk::{Format, PrimitiveTopology, ShaderStageFlags};

use crate::shaders::{self, LightLoop, OverlayModule, VertexVariant};
use crate::vk::{
    DepthMode, Gpu, Pipeline, PipelineDesc, PipelineLayout, PushConstants, RenderPass,
    UniformBinding, VertexAttribute, VertexBufferLayout, VertexRate, VkError,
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
    let mut buffers = vec![vec3(0, VertexRate::Vertex)];
    if lit {
        buffers.push(vec3(1, VertexRate::Vertex));
    }
    buffers
}

/// A buffer of tightly packed [f32; 3] read at `location`.
fn vec3(location: u32, rate: VertexRate) -> VertexBufferLayout {
    VertexBufferLayout {
        stride: std::mem::size_of::<[f32; 3]>() as u32,
        rate,
        attributes: vec![VertexAttribute {
            location,
            format: Format::R32G32B32_SFLOAT,
            offset: 0,
        }],
    }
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

/// The push constants of every overlay stage (`shaders/overlay.glsl`): three vec4.
pub(super) const OVERLAY_PUSH: PushConstants = PushConstants {
    size: 48,
    stages: ShaderStageFlags::from_raw(
        ShaderStageFlags::VERTEX.as_raw() | ShaderStageFlags::FRAGMENT.as_raw(),
    ),
};

/// The pipeline of one overlay.
#[derive(Clone, Copy, Debug)]
pub(super) enum OverlayPipeline {
    /// Lines between the scene's positions (binding 0), by an edge index buffer.
    Wireframe,
    /// Per instance a segment of two vertices: base (binding 0) and normal (binding 1).
    Normals,
    /// Points at the scene's vertices (positions, and normals when lit), lit by the
    /// scene's own per-vertex model (`variant`).
    Vertices(VertexVariant),
    /// Points at positions of their own (binding 0).
    Provoking,
    /// Points at the lights of a frame block of this loop and layout; no vertex buffer.
    Lights(LightLoop, bool),
}

/// Overlays read the depth the scene wrote and never write it: lines and dots are tested
/// against the surface (their depth moved towards the eye by the bias in
/// `shaders/overlay.glsl`), lights are drawn over everything.
pub(super) fn overlay_pipeline(
    gpu: &Arc<Gpu>,
    layout: &PipelineLayout,
    render_pass: &RenderPass,
    which: OverlayPipeline,
) -> Result<Pipeline, VkError> {
    use OverlayModule::*;
    let missing = || VkError::Internal(format!("no baked overlay shader for {which:?}"));
    let per_vertex = VertexRate::Vertex;
    let (vertex, fragment, buffers, topology, depth) = match which {
        OverlayPipeline::Wireframe => (
            shaders::overlay_module(LinesVertex),
            LineFragment,
            vec![vec3(0, per_vertex)],
            PrimitiveTopology::LINE_LIST,
            DepthMode::TestOnly,
        ),
        OverlayPipeline::Normals => (
            shaders::overlay_module(NormalsVertex),
            LineFragment,
            vec![vec3(0, VertexRate::Instance), vec3(1, VertexRate::Instance)],
            PrimitiveTopology::LINE_LIST,
            DepthMode::TestOnly,
        ),
        OverlayPipeline::Vertices(variant) => (
            shaders::overlay_dot_module(&variant).ok_or_else(missing)?,
            DiscFragment,
            vertex_layout(variant.lit()),
            PrimitiveTopology::POINT_LIST,
            DepthMode::TestOnly,
        ),
        OverlayPipeline::Provoking => (
            shaders::overlay_module(MarksVertex),
            DiscFragment,
            vec![vec3(0, per_vertex)],
            PrimitiveTopology::POINT_LIST,
            DepthMode::TestOnly,
        ),
        OverlayPipeline::Lights(lights, extended) => (
            shaders::overlay_light_module(lights, extended).ok_or_else(missing)?,
            DiscFragment,
            Vec::new(),
            PrimitiveTopology::POINT_LIST,
            DepthMode::Off,
        ),
    };
    Pipeline::new(
        gpu,
        layout,
        render_pass,
        &PipelineDesc {
            vertex_shader: &vertex,
            fragment_shader: &shaders::overlay_module(fragment),
            vertex_buffers: buffers,
            topology,
            cull_back: false,
            provoking_last: false,
            depth,
        },
    )
}
