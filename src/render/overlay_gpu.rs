//! The overlays of one scene on the device (`OverlayGpu`): made once from the prepared scene
//! for the scene's `SceneGpu` and render pass, recorded after the scene's draws in the
//! frame's last render pass (`FramePasses::record`, for each pane whose `PaneJob` has them).
//!
//! They add no per-frame state: every overlay reads the scene's own uniform copy of the frame
//! (its descriptor set, bound with the overlay's layout, whose set 0 is defined identically:
//! the projection, the lights, each draw's model-view and normal matrix and material), the
//! scene's own vertex buffers where they serve, and push constants recorded with the draws
//! (colours, sizes in pixels and the viewport's height). What they need of their own is made
//! only for the overlays asked for: an edge index buffer (wireframe), each material group's
//! vertex list (vertices), the faces' centres (normals with face normals) and the marks
//! (provoking). Nothing is written to depth, so the shaded pixels stay as they are except
//! where an overlay draws.

use std::sync::Arc;

use ash::vk::Extent2D;

use super::gpu_scene::{SceneGpu, UniformSet};
use super::overlay::{Overlay, OverlaySet};
use super::overlay_plan::{self, Wanted};
use super::pipelines::{OVERLAY_PUSH, SCENE_BINDINGS, overlay_pipeline};
use super::prepare::PreparedScene;
use crate::vk::{Buffer, Gpu, Pipeline, PipelineLayout, Recorder, RenderPass, VkError};

/// One overlay's pipeline and what it draws. Field order is drop order: the pipeline first.
struct Part {
    pipeline: Pipeline,
    /// Vertex buffers of its own, bound from binding 0 on (none: the lights, read from the
    /// frame block).
    buffers: Vec<Buffer>,
    indices: Option<Buffer>,
    /// Its draws and push constants, as planned.
    plan: Wanted,
}

/// The overlays of one scene on the device. Made for the `SceneGpu` it is given (recording
/// it with another is refused by the frame ring). Frames that draw it keep what they use
/// until their fence, so it may be dropped at any time.
// Field order is drop order: the pipelines (in `parts`) before their layout.
pub struct OverlayGpu {
    parts: Vec<Part>,
    /// Only when some overlay has something to draw.
    layout: Option<Arc<PipelineLayout>>,
    /// The scene's own layout: which scene these overlays belong to.
    scene_layout: Arc<PipelineLayout>,
    requested: OverlaySet,
    notes: Vec<String>,
}

impl OverlayGpu {
    /// The overlays of `requested` that `prepared` has something for (provoking marks only
    /// in flat mode, normals only where the scene is lit, lights only where some light is in
    /// its light loop), for frames of `render_pass` (and every pass compatible with it);
    /// `scene` is the scene on the device made from `prepared`.
    pub fn new(
        gpu: &Arc<Gpu>,
        prepared: &PreparedScene,
        scene: &SceneGpu,
        render_pass: &RenderPass,
        requested: OverlaySet,
    ) -> Result<OverlayGpu, VkError> {
        let (notes, uploads, wanted) = overlay_plan::plan(gpu, prepared, scene, requested)?;
        let mut made = uploads.finish(gpu)?.into_iter();
        let layout = (!wanted.is_empty())
            .then(|| PipelineLayout::with_push_constants(gpu, &SCENE_BINDINGS, OVERLAY_PUSH))
            .transpose()?
            .map(Arc::new);
        let mut parts = Vec::with_capacity(wanted.len());
        for w in wanted {
            let layout = layout.as_ref().expect("made when something is wanted");
            let mut next = || {
                made.next()
                    .ok_or_else(|| VkError::internal("an overlay buffer was not made"))
            };
            let buffers = (0..w.own_buffers)
                .map(|_| next())
                .collect::<Result<_, _>>()?;
            let indices = w.index_buffer.then(&mut next).transpose()?;
            parts.push(Part {
                pipeline: overlay_pipeline(gpu, layout, render_pass, w.pipeline)?,
                buffers,
                indices,
                plan: w,
            });
        }
        Ok(OverlayGpu {
            parts,
            layout,
            scene_layout: scene.layout().clone(),
            requested,
            notes,
        })
    }

    /// The overlays asked for.
    pub fn requested(&self) -> OverlaySet {
        self.requested
    }

    /// The overlays that draw something (a pipeline each).
    pub fn drawn(&self) -> OverlaySet {
        let overlays: Vec<Overlay> = self.parts.iter().map(|p| p.plan.overlay).collect();
        OverlaySet::of(&overlays)
    }

    /// One line per overlay asked for: what it draws and what it made, or why it draws
    /// nothing (for `--explain` and the viewer's panel).
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// Whether these overlays were made for `scene` (and so read its buffers and blocks).
    pub fn is_for(&self, scene: &SceneGpu) -> bool {
        Arc::ptr_eq(&self.scene_layout, scene.layout())
    }

    /// Records the overlays inside a render pass, after `scene`'s draws, reading `uniforms`
    /// (the copy the scene's draws in this frame read) and the depth the scene wrote.
    /// `viewport` is the size of the viewport they are drawn in (a pane's), which their
    /// sizes in pixels are measured in.
    pub fn record(
        &self,
        rec: &mut Recorder,
        scene: &SceneGpu,
        uniforms: &UniformSet,
        viewport: Extent2D,
    ) {
        let Some(layout) = &self.layout else {
            return;
        };
        debug_assert!(self.is_for(scene) && scene.owns(uniforms));
        let height = viewport.height.max(1) as f32;
        for part in &self.parts {
            rec.bind_pipeline(&part.pipeline);
            let mut push = part.plan.push;
            push[11] = height;
            if !part.buffers.is_empty() {
                rec.bind_vertex_buffers(&part.buffers.iter().collect::<Vec<_>>());
            }
            if let Some(indices) = &part.indices {
                rec.bind_index_buffer(indices);
            }
            for d in &part.plan.ranges {
                push[3] = d.cull;
                if part.plan.overlay == Overlay::Normals {
                    push[10] = d.length;
                }
                rec.push_constants(layout, bytemuck::cast_slice(&push));
                rec.bind_descriptor_set(layout, uniforms.descriptors(), &[d.object_offset]);
                if part.indices.is_some() {
                    rec.draw_indexed(d.count, d.first, d.vertex_offset);
                } else {
                    rec.draw(d.count, d.first);
                }
            }
        }
    }
}
