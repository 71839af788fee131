//! Composed frames (`FrameJob::composite`): each pane drawn at the origin of a target of its
//! own, per frame slot, then copied into the frame's image by the sink, and a layer (the
//! viewer's panel) kept drawn in a target of the frame's size and drawn again only when it
//! changes. A rasteriser may round interpolated values by their framebuffer position
//! (lavapipe does), so only a pane drawn at a target's origin is exactly the headless picture.

use std::sync::Arc;

use ash::vk::{Extent2D, Offset2D, Rect2D};

use super::frame_ring::{FrameSink, PaneJob, background_of};
use super::passes::{FramePasses, PaneDraw, PassTarget};
use crate::vk::{ColorFormat, Gpu, OffscreenTarget, ReadPath, Recorder, RenderPass, VkError};

/// A part of a composed frame that seldom changes (the viewer's panel), kept drawn in a
/// target of the frame's size per frame slot and copied into each frame. Each slot draws it
/// again when `generation` differs from the one it last drew (or the frame's size changed):
/// the slot's target is used only by the slot's own frames, so the fence wait that begins
/// each of them covers every earlier use of it, and the closing-pass dependency of
/// `ColorUse::Readback` (colour writes before transfer reads) orders the drawing before the
/// copies of this frame and of every later one.
pub struct Layer<'a> {
    /// Changes whenever what `record` draws changes.
    pub generation: u64,
    /// The frame's size (the target's).
    pub extent: Extent2D,
    /// The region copied into the frame's image, at the same place: everything `record`
    /// draws lies inside it, and nothing of the frame drawn before the closing pass does.
    pub rect: Rect2D,
    /// Records the layer in `Composite::render_pass`, over the frame's background.
    pub record: &'a mut dyn FnMut(&mut Recorder),
}

/// A slot's copy of the frame's layer, and the generation it holds (None: none yet).
pub(super) struct LayerTarget {
    target: OffscreenTarget,
    generation: Option<u64>,
}

/// How a composed frame draws its panes (a split view whose panes must be exactly the
/// pixels a headless render of each gives: a rasteriser may round interpolated values by
/// their framebuffer position, lavapipe does, so a pane drawn at an offset can differ by a
/// level here and there). Each pane is drawn into a target of its viewport's size, its own
/// per frame slot, with `passes` (made for `render_pass`'s colour use, `ColorUse::Readback`,
/// and format, and compatible with the scenes' pipelines); the sink copies the targets into
/// the frame's image and the frame ends with the sink's closing pass (`last_pass` in it).
#[derive(Clone, Copy)]
pub struct Composite<'a> {
    /// The passes each pane is drawn with into its own target.
    pub passes: &'a FramePasses,
    /// The render pass of a pane's target.
    pub render_pass: &'a RenderPass,
    /// The pane targets' colour format.
    pub format: ColorFormat,
}

impl Composite<'_> {
    /// A pane's or the layer's own target, of `extent`.
    fn target(&self, gpu: &Arc<Gpu>, extent: Extent2D) -> Result<OffscreenTarget, VkError> {
        OffscreenTarget::new(
            gpu,
            self.render_pass,
            extent.width,
            extent.height,
            self.format,
            ReadPath::Transfer,
        )
    }

    /// Whether `target` is one of `extent` in this format (and so kept).
    fn fits(&self, target: &OffscreenTarget, extent: Extent2D) -> bool {
        target.extent() == extent && target.format() == self.format
    }
}

/// Makes `targets` one per pane of `panes`, each of its viewport's size in `c`'s format
/// (kept where they already are; the slot's previous frame has finished).
pub(super) fn pane_targets(
    gpu: &Arc<Gpu>,
    targets: &mut Vec<OffscreenTarget>,
    panes: &[PaneJob],
    c: &Composite,
) -> Result<(), VkError> {
    targets.truncate(panes.len());
    for (i, pane) in panes.iter().enumerate() {
        let Some(viewport) = pane.viewport else {
            return Err(VkError::Internal(format!(
                "pane {i} of a composed frame has no viewport"
            )));
        };
        match targets.get_mut(i) {
            Some(target) if c.fits(target, viewport.extent) => {}
            Some(target) => *target = c.target(gpu, viewport.extent)?,
            None => targets.push(c.target(gpu, viewport.extent)?),
        }
    }
    Ok(())
}

/// Makes `target` a target of `extent` in `c`'s format for a slot's layer (kept where it
/// already is; the slot's previous frame has finished).
pub(super) fn layer_target(
    gpu: &Arc<Gpu>,
    target: &mut Option<LayerTarget>,
    extent: Extent2D,
    c: &Composite,
) -> Result<(), VkError> {
    if target.as_ref().is_some_and(|t| c.fits(&t.target, extent)) {
        return Ok(());
    }
    *target = Some(LayerTarget {
        target: c.target(gpu, extent)?,
        generation: None,
    });
    Ok(())
}

/// A composed frame being recorded (`FrameJob::composite`): the panes' own targets (one per
/// pane, made by `pane_targets`) and the frame's image.
pub(super) struct Composed<'a> {
    pub(super) composite: Composite<'a>,
    pub(super) targets: &'a [OffscreenTarget],
    pub(super) frame: PassTarget<'a>,
}

impl Composed<'_> {
    /// Records each pane at the origin of its target, the layer into its target where that
    /// holds another generation, the sink's copies of the targets into the frame's image,
    /// then the sink's closing pass with `last_pass` in it. Returns the triangles drawn and
    /// the render passes.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn record<S: FrameSink>(
        &self,
        sink: &S,
        slot: &S::Slot,
        image: u32,
        rec: &mut Recorder,
        panes: Vec<PaneDraw>,
        mut last_pass: Option<&mut dyn FnMut(&mut Recorder)>,
        layer: Option<(Layer, &mut LayerTarget)>,
    ) -> Result<(usize, usize), VkError> {
        let (mut triangles, mut count) = (0, 0);
        let mut regions = Vec::with_capacity(panes.len());
        for (PaneDraw { job, uniforms }, pane_target) in panes.into_iter().zip(self.targets) {
            // At the target's origin: the viewport is the whole target, the scissor moved by
            // the pane's offset.
            let offset = job.viewport.map_or(Offset2D::default(), |v| v.offset);
            let at = PassTarget {
                whole: self.composite.render_pass,
                framebuffer: pane_target.framebuffer(),
                background: background_of(job.prepared),
            };
            let job = PaneJob {
                viewport: None,
                scissor: job.scissor.map(|s| Rect2D {
                    offset: Offset2D {
                        x: s.offset.x - offset.x,
                        y: s.offset.y - offset.y,
                    },
                    extent: s.extent,
                }),
                ..job
            };
            let alone = PaneDraw { job, uniforms };
            let (t, n) = self.composite.passes.record(rec, at, &[alone], None);
            triangles += t;
            count += n;
            let whole = Rect2D {
                offset: Offset2D::default(),
                extent: pane_target.extent(),
            };
            regions.push((pane_target, whole, offset));
        }
        if let Some((layer, kept)) = layer {
            if kept.generation != Some(layer.generation) {
                rec.begin_render_pass(
                    self.composite.render_pass,
                    kept.target.framebuffer(),
                    self.frame.background,
                );
                (layer.record)(rec);
                rec.end_render_pass();
                kept.generation = Some(layer.generation);
                count += 1;
            }
            regions.push((&kept.target, layer.rect, layer.rect.offset));
        }
        sink.record_composite(slot, image, rec, &regions)?;
        let closing = sink
            .closing_pass()
            .ok_or_else(|| VkError::internal("this frame sink has no closing pass"))?;
        rec.begin_render_pass(closing, self.frame.framebuffer, self.frame.background);
        if let Some(record) = last_pass.as_mut() {
            record(rec);
        }
        rec.end_render_pass();
        Ok((triangles, count + 1))
    }
}
