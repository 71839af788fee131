//! Which pipeline a scene runs: the baked shader modules of its plan's variant, its vertex
//! layout (positions, and normals only when lit) and its uniform bindings. The backend
//! (`vk::Pipeline`) takes these as plain descriptions.

use std::sync::Arc;

use ash::vk::{Format, PrimitiveTopology};

use crate::shaders::{self, LightLoop, OverlayModule, VertexVariant};
use crate::vk::{
    DepthMode, Gpu, Pipeline, PipelineDesc, PipelineLayout, PushConstants, RenderPass,
    UniformBinding, VERTEX_AND_FRAGMENT, VertexAttribute, VertexBufferLayout, VkError,
};

/// Binding 0: the frame block (projection, lights); binding 1: the object block, one region
/// per draw at a dynamic offset. Read by the vertex shader, and by the fragment shader of
/// per-fragment lighting.
pub(super) const SCENE_BINDINGS: [UniformBinding; 2] = [
    UniformBinding {
        binding: 0,
        dynamic: false,
        stages: VERTEX_AND_FRAGMENT,
    },
    UniformBinding {
        binding: 1,
        dynamic: true,
        stages: VERTEX_AND_FRAGMENT,
    },
];

/// Positions in binding 0, then normals (location 1) and vertex colours (location 2), each a
/// tightly packed [f32; 3] in a buffer of its own, so that a variant binds only what it reads.
fn vertex_layout(lit: bool, colors: bool) -> Vec<VertexBufferLayout> {
    [Some(vec3(0)), lit.then(|| vec3(1)), colors.then(|| vec3(2))]
        .into_iter()
        .flatten()
        .collect()
}

/// A buffer of tightly packed [f32; 3] read at `location`.
pub(crate) fn vec3(location: u32) -> VertexBufferLayout {
    VertexBufferLayout {
        stride: std::mem::size_of::<[f32; 3]>() as u32,
        attributes: vec![VertexAttribute {
            location,
            format: Format::R32G32B32_SFLOAT,
            offset: 0,
        }],
        per_instance: false,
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
            vertex_buffers: vertex_layout(variant.lit(), variant.colors),
            topology: PrimitiveTopology::TRIANGLE_LIST,
            cull_back,
            provoking_last,
            depth: DepthMode::TestWrite,
        },
    )
}

/// One buffer of tightly packed float attributes at locations 0, 1, ... in this order.
fn packed(formats: &[Format]) -> VertexBufferLayout {
    let floats = |f: &Format| match *f {
        Format::R32_SFLOAT => 1,
        Format::R32G32_SFLOAT => 2,
        Format::R32G32B32_SFLOAT => 3,
        Format::R32G32B32A32_SFLOAT => 4,
        other => unreachable!("packed takes 32-bit float formats, not {other:?}"),
    };
    let mut offset = 0;
    let mut attributes = Vec::new();
    for (location, format) in formats.iter().enumerate() {
        attributes.push(VertexAttribute {
            location: location as u32,
            format: *format,
            offset,
        });
        offset += 4 * floats(format);
    }
    VertexBufferLayout {
        stride: offset,
        attributes,
        per_instance: false,
    }
}

/// The push constants of every overlay stage (`shaders/overlay.glsl`): three vec4.
pub(super) const OVERLAY_PUSH: PushConstants = PushConstants {
    size: 48,
    stages: VERTEX_AND_FRAGMENT,
};

/// The pipeline of one overlay.
#[derive(Clone, Copy, Debug)]
pub(super) enum OverlayPipeline {
    /// Lines, two vertices per edge, each its end and the normals of the faces beside it
    /// (binding 0, `overlay_geometry::Edge`); `lit`: the object blocks hold the normal
    /// matrix, and back-facing edges can be dropped.
    Wireframe { lit: bool },
    /// Lines, two vertices per segment, each with its base and normal (binding 0).
    Normals,
    /// Points at the scene's vertices (positions, and normals when lit), lit by the
    /// scene's own per-vertex model (`variant`).
    Vertices(VertexVariant),
    /// Per triangle a point, from its three corners (binding 0); `lit` as for the wireframe.
    Provoking { lit: bool },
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
    let (vertex, buffers) = match which {
        OverlayPipeline::Wireframe { lit } => (
            shaders::overlay_module(if lit { LitLinesVertex } else { LinesVertex }),
            vec![packed(&[Format::R32G32B32_SFLOAT; 3])],
        ),
        OverlayPipeline::Normals => (
            shaders::overlay_module(NormalsVertex),
            vec![packed(&[Format::R32G32B32_SFLOAT; 2])],
        ),
        OverlayPipeline::Vertices(variant) => (
            shaders::overlay_dot_module(&variant).ok_or_else(missing)?,
            // Lit: the scene's positions and normals, then each vertex's cone (location 2);
            // with vertex colours, the colours (location 3).
            {
                let mut buffers = vertex_layout(variant.lit(), false);
                if variant.lit() {
                    buffers.push(packed(&[Format::R32_SFLOAT]));
                    buffers[2].attributes[0].location = 2;
                }
                if variant.colors {
                    buffers.push(vec3(3));
                }
                buffers
            },
        ),
        OverlayPipeline::Provoking { lit } => (
            shaders::overlay_module(if lit { LitMarksVertex } else { MarksVertex }),
            vec![packed(&[Format::R32G32B32_SFLOAT; 3])],
        ),
        OverlayPipeline::Lights(lights, extended) => (
            shaders::overlay_light_module(lights, extended).ok_or_else(missing)?,
            Vec::new(),
        ),
    };
    // The wireframe and the normals are lines; the other overlays draw discs at points, the
    // lights' markers over everything.
    let (topology, fragment) = match which {
        OverlayPipeline::Wireframe { .. } | OverlayPipeline::Normals => {
            (PrimitiveTopology::LINE_LIST, LineFragment)
        }
        _ => (PrimitiveTopology::POINT_LIST, DiscFragment),
    };
    let depth = match which {
        OverlayPipeline::Lights(..) => DepthMode::Off,
        _ => DepthMode::TestOnly,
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Each attribute takes as many bytes as its floats: the vertex dots' cone buffer is one
    /// `f32` a vertex (`overlay_plan` uploads a `Vec<f32>`), so its stride is 4, not 12.
    #[test]
    fn packed_attributes_take_their_own_size() {
        assert_eq!(packed(&[Format::R32_SFLOAT]).stride, 4);
        assert_eq!(packed(&[Format::R32G32B32_SFLOAT; 2]).stride, 24);
        let mixed = packed(&[
            Format::R32G32B32A32_SFLOAT,
            Format::R32_SFLOAT,
            Format::R32G32_SFLOAT,
        ]);
        let offsets: Vec<u32> = mixed.attributes.iter().map(|a| a.offset).collect();
        assert_eq!((offsets, mixed.stride), (vec![0, 16, 20], 28));
    }
}
