//! The one frame loop every renderer runs: a ring of N frame slots (the headless renderer N =
//! 1, the batch renderer 3, the viewer 2), generic over where a frame goes (`FrameSink`: an
//! offscreen target read back by copy or in place, or a swapchain image).
//!
//! A slot owns everything one frame in flight uses besides the scene's static data: its
//! command buffer and fence, its copy of the uniform blocks, its timestamp queries, the
//! sink's per-slot state (its target, or its acquire semaphore and screenshot buffer), and the
//! resources retired while it was the last frame submitted. A frame, in order:
//!
//! 1. wait for the slot's fence: its previous frame, and (a fence signal covers every earlier
//!    submission to the queue) every frame before it, has finished; free what was retired
//!    into the slot;
//! 2. write the slot's uniform copy (host-coherent memory; vkQueueSubmit makes earlier host
//!    writes visible to the submission);
//! 3. ask the sink where to draw (`acquire`: a swapchain image, waited on at
//!    COLOR_ATTACHMENT_OUTPUT by the submission);
//! 4. record: timestamps, the frame's render passes (`FramePasses`; their dependencies are in
//!    `vk::RenderPass`), the sink's readback commands;
//! 5. submit, signalling the slot's fence (and the sink's semaphores);
//! 6. hand the frame to the sink (`after_submit`: present).
//!
//! Lifetimes are kept by ownership, not by comments: whatever a submitted frame's commands
//! use is kept by its slot's command context until its fence (`vk::Recorder` takes a
//! reference to every object it records, even when step 6 fails), so the caller may drop a
//! scene or passes right after `submit`; `retire` keeps a resource until the fence of the last
//! frame submitted before it was retired.

use std::any::Any;
use std::sync::Arc;

use ash::vk::{Offset2D, PipelineStageFlags, Rect2D};

use super::composite::{Composed, Composite, Layer, LayerTarget, layer_target, pane_targets};
use super::gpu_scene::{SceneGpu, UniformSet};
use super::overlay_gpu::OverlayGpu;
use super::passes::{FramePasses, PaneDraw, PassTarget};
use super::prepare::PreparedScene;
use crate::vk::{
    ColorUse, CommandContext, Framebuffer, Gpu, OffscreenTarget, Recorder, RenderPass, Semaphore,
    TimestampQueries, VkError,
};

/// Where a frame goes. The ring calls these in the order of the module docs.
pub trait FrameSink {
    /// What each slot owns for its frames.
    type Slot;

    /// The render pass a whole frame is drawn with (pipelines are made for it).
    fn render_pass(&self) -> &RenderPass;

    /// How the colour leaves the frame's last render pass.
    fn color_use(&self) -> ColorUse;

    /// The per-slot state of a new slot (its target, or its semaphores).
    fn new_slot(&mut self, gpu: &Arc<Gpu>) -> Result<Self::Slot, VkError>;

    /// Called once the slot's previous frame has finished: where this frame draws (an image
    /// index, 0 for a sink with one image per slot), or None when nothing can be drawn now
    /// (a swapchain out of date, a minimised window).
    fn acquire(&mut self, slot: &mut Self::Slot) -> Result<Option<u32>, VkError>;

    /// The framebuffer of `image` (from `acquire`) in `slot`.
    fn framebuffer<'a>(&'a self, slot: &'a Self::Slot, image: u32) -> &'a Framebuffer;

    /// Records what follows the render passes (a copy for the host).
    fn record_after_passes(&self, slot: &Self::Slot, image: u32, rec: &mut Recorder);

    /// The semaphores the submission waits on (each at its stage) and signals (none by
    /// default).
    #[allow(clippy::type_complexity)]
    fn semaphores<'a>(
        &'a self,
        _slot: &'a Self::Slot,
        _image: u32,
    ) -> (Vec<(&'a Semaphore, PipelineStageFlags)>, Vec<&'a Semaphore>) {
        (Vec::new(), Vec::new())
    }

    /// Called after the submission (presentation; nothing by default). An error here leaves
    /// the frame's resources with its slot until its fence has signalled.
    fn after_submit(&mut self, _slot: &mut Self::Slot, _image: u32) -> Result<(), VkError> {
        Ok(())
    }

    /// For a composed frame (`FrameJob::composite`): records the copies of `panes` (drawn
    /// offscreen: each target's region to its offset) into the frame's image, leaving it
    /// for `closing_pass`. Sinks that cannot compose refuse.
    fn record_composite(
        &self,
        _slot: &Self::Slot,
        _image: u32,
        _rec: &mut Recorder,
        _panes: &[(&OffscreenTarget, Rect2D, Offset2D)],
    ) -> Result<(), VkError> {
        Err(VkError::internal("this frame sink does not compose panes"))
    }

    /// The pass that finishes a composed frame: it loads the copied panes and hands the
    /// image on (compatible with `render_pass`, so the same pipelines draw in it).
    fn closing_pass(&self) -> Option<&RenderPass> {
        None
    }
}

/// What to draw in one frame: one or more panes (a split view has several, side by side)
/// and the frame's render passes (made for the panes' triangles together). The first pane's
/// background clears the frame.
pub struct FrameJob<'a> {
    /// The scenes drawn, side by side; at least one.
    pub panes: Vec<PaneJob<'a>>,
    /// The frame's render passes (one, or the parts of a cut frame).
    pub passes: &'a FramePasses,
    /// Recorded in the frame's last render pass after every pane (the viewer's UI), with
    /// the viewport and scissor its own to set.
    pub last_pass: Option<&'a mut dyn FnMut(&mut Recorder)>,
    /// Draw each pane at the origin of a target of its own, then copy it to its viewport's
    /// offset (None: every pane straight into the frame's image).
    pub composite: Option<Composite<'a>>,
    /// With `composite`: a part of the frame drawn into a target of its own only when it
    /// changes, and copied into the frame's image with the panes (the viewer's panel).
    pub layer: Option<Layer<'a>>,
}

/// One scene in a frame: on the device, the prepared scene whose camera its uniform blocks
/// take, its runs of indices per draw, where it is drawn (None: the whole frame), and the
/// overlays drawn over it (made for `scene`; None: none).
pub struct PaneJob<'a> {
    /// The scene's buffers and pipeline.
    pub scene: &'a SceneGpu,
    /// The prepared scene, whose camera and lights fill the uniform blocks.
    pub prepared: &'a PreparedScene,
    /// Per draw, the runs of indices drawn (first index, count): all of them, or those
    /// culling keeps.
    pub runs: Vec<Vec<(u32, u32)>>,
    /// Where in the frame the pane is drawn (None: the whole frame).
    pub viewport: Option<Rect2D>,
    /// Where in the viewport anything is drawn, where less than all of it (the rest is
    /// covered by something opaque drawn later, the viewer's panel).
    pub scissor: Option<Rect2D>,
    /// The overlays drawn over the scene (None: none).
    pub overlays: Option<&'a OverlayGpu>,
}

impl<'a> FrameJob<'a> {
    /// One scene over the whole frame.
    pub fn single(
        scene: &'a SceneGpu,
        prepared: &'a PreparedScene,
        passes: &'a FramePasses,
        runs: Vec<Vec<(u32, u32)>>,
    ) -> FrameJob<'a> {
        FrameJob {
            panes: vec![PaneJob {
                scene,
                prepared,
                runs,
                viewport: None,
                scissor: None,
                overlays: None,
            }],
            passes,
            last_pass: None,
            composite: None,
            layer: None,
        }
    }
}

/// The state of a slot's last frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Frame {
    /// Nothing submitted since the slot was last read (or ever).
    None,
    /// Submitted; its results are readable once its fence has signalled.
    Submitted,
    /// Submitted, but handing it to the sink failed: nothing of it may be read.
    Failed,
}

/// A prepared scene's background as the clear colour of its frame.
pub(super) fn background_of(prepared: &PreparedScene) -> [f32; 4] {
    if prepared.transparent {
        return [0.0; 4];
    }
    let b = prepared.background;
    [b.x as f32, b.y as f32, b.z as f32, 1.0]
}

/// Timestamps written per frame: before the first render pass and after the last.
const TIMESTAMP_BEGIN: u32 = 0;
const TIMESTAMP_END: u32 = 1;

/// One frame in flight. Field order is drop order: the command context first (its Drop
/// waits for the fence), then what the frame's commands used.
struct FrameSlot<T> {
    commands: CommandContext,
    retired: Vec<Box<dyn Any>>,
    /// One uniform copy per pane of its last frame.
    uniforms: Vec<UniformSet>,
    /// One target per pane of its last composed frame (`FrameJob::composite`).
    pane_targets: Vec<OffscreenTarget>,
    /// The layer of its last composed frame that had one (`FrameJob::layer`).
    layer: Option<LayerTarget>,
    timestamps: Option<TimestampQueries>,
    state: T,
    frame: Frame,
    stats: FrameStats,
}

impl<T> FrameSlot<T> {
    /// Writes the uniform copies of `panes` (one per pane), each made anew when its scene is
    /// not the one it was made for; the slot's previous frame has finished.
    fn write_uniforms(&mut self, panes: &[PaneJob]) -> Result<(), VkError> {
        self.uniforms.truncate(panes.len());
        for (i, pane) in panes.iter().enumerate() {
            match self.uniforms.get_mut(i) {
                Some(set) if pane.scene.owns(set) => {}
                Some(set) => *set = pane.scene.new_uniform_set()?,
                None => self.uniforms.push(pane.scene.new_uniform_set()?),
            }
            pane.scene
                .write_uniforms(&mut self.uniforms[i], pane.prepared)?;
        }
        Ok(())
    }
}

/// Records `job` (one pane at least, the first's background the clear colour) into `slot`'s
/// command buffer, drawn into `image` of `sink` (composed from the slot's pane targets where
/// the job is composed), between the frame's timestamps.
fn record_frame<S: FrameSink>(
    sink: &S,
    slot: &mut FrameSlot<S::Slot>,
    image: u32,
    job: FrameJob,
) -> Result<(), VkError> {
    let mut rec = slot.commands.begin()?;
    if let Some(t) = &slot.timestamps {
        rec.reset_timestamps(t);
        rec.write_timestamp(t, PipelineStageFlags::TOP_OF_PIPE, TIMESTAMP_BEGIN);
    }
    let target = PassTarget {
        whole: sink.render_pass(),
        framebuffer: sink.framebuffer(&slot.state, image),
        background: background_of(job.panes[0].prepared),
    };
    let panes: Vec<PaneDraw> = job
        .panes
        .into_iter()
        .zip(&slot.uniforms)
        .map(|(job, uniforms)| PaneDraw { job, uniforms })
        .collect();
    let (drawn_triangles, render_passes) = match job.composite {
        None => job.passes.record(&mut rec, target, &panes, job.last_pass),
        Some(c) => {
            let composed = Composed {
                composite: c,
                targets: &slot.pane_targets,
                frame: target,
            };
            composed.record(
                sink,
                &slot.state,
                image,
                &mut rec,
                panes,
                job.last_pass,
                job.layer.zip(slot.layer.as_mut()),
            )?
        }
    };
    slot.stats = FrameStats {
        drawn_triangles,
        render_passes,
    };
    if let Some(t) = &slot.timestamps {
        rec.write_timestamp(t, PipelineStageFlags::BOTTOM_OF_PIPE, TIMESTAMP_END);
    }
    sink.record_after_passes(&slot.state, image, &mut rec);
    Ok(())
}

/// What the ring tells of a slot's last frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FrameStats {
    /// Triangles submitted to the driver (after culling, padding included).
    pub drawn_triangles: usize,
    /// Render passes the frame was cut into.
    pub render_passes: usize,
}

// Field order is drop order: every slot (each waiting for its fence) before the sink, whose
// render pass and images the slots' frames used.
/// The one frame loop (module docs): `slot_count` frames in flight into `S`.
pub struct FrameRing<S: FrameSink> {
    slots: Vec<FrameSlot<S::Slot>>,
    /// The slot the next frame uses.
    next: usize,
    /// The slot of the last frame submitted, which retired resources wait for.
    last_submitted: Option<usize>,
    sink: S,
    gpu: Arc<Gpu>,
}

impl<S: FrameSink> FrameRing<S> {
    /// `slot_count` (at least 1) slots for `sink`, each with two timestamp queries where
    /// `timestamps` asks for them and the device has them.
    pub fn new(
        gpu: &Arc<Gpu>,
        mut sink: S,
        slot_count: usize,
        timestamps: bool,
    ) -> Result<FrameRing<S>, VkError> {
        let mut slots = Vec::with_capacity(slot_count.max(1));
        for _ in 0..slot_count.max(1) {
            slots.push(FrameSlot {
                commands: CommandContext::new(gpu)?,
                retired: Vec::new(),
                uniforms: Vec::new(),
                pane_targets: Vec::new(),
                layer: None,
                timestamps: timestamps
                    .then(|| TimestampQueries::new(gpu, 2))
                    .transpose()?
                    .flatten(),
                state: sink.new_slot(gpu)?,
                frame: Frame::None,
                stats: FrameStats::default(),
            });
        }
        Ok(FrameRing {
            slots,
            next: 0,
            last_submitted: None,
            sink,
            gpu: gpu.clone(),
        })
    }

    /// How many frames can be in flight.
    pub fn slot_count(&self) -> usize {
        self.slots.len()
    }

    /// The slot the next `submit` uses.
    pub fn next_slot(&self) -> usize {
        self.next
    }

    /// The sink frames go to.
    pub fn sink(&self) -> &S {
        &self.sink
    }

    /// The sink, to change it between frames (a swapchain to recreate waits for the device
    /// itself; nothing else a sink changes is used by frames in flight).
    pub fn sink_mut(&mut self) -> &mut S {
        &mut self.sink
    }

    /// The device it draws on.
    pub fn gpu(&self) -> &Arc<Gpu> {
        &self.gpu
    }

    /// Draws `job` in the next slot and submits it: waits for the slot's previous frame
    /// (whose results are then lost: `finish` it first to keep them), then the steps of the
    /// module docs. Returns the slot, or None when the sink could draw nothing now.
    pub fn submit(&mut self, job: FrameJob) -> Result<Option<usize>, VkError> {
        if let Some(i) = job
            .panes
            .iter()
            .position(|p| p.overlays.is_some_and(|o| !o.is_for(p.scene)))
        {
            return Err(VkError::Internal(format!(
                "pane {i}: overlays made for another scene"
            )));
        }
        let index = self.next;
        let count = self.slots.len();
        let slot = &mut self.slots[index];
        // 1. The slot's previous frame (and every earlier one) has finished.
        slot.commands.wait()?;
        slot.retired.clear();
        slot.frame = Frame::None;
        // 2. Its uniform copies, one per pane, each made anew when its scene is not the one
        //    it was made for.
        slot.write_uniforms(&job.panes)?;
        // 3. Where to draw.
        let Some(image) = self.sink.acquire(&mut slot.state)? else {
            return Ok(None);
        };
        // 4. Record.
        if job.panes.is_empty() {
            return Err(VkError::internal("a frame without a pane"));
        }
        if let Some(c) = &job.composite {
            pane_targets(&self.gpu, &mut slot.pane_targets, &job.panes, c)?;
            if let Some(layer) = &job.layer {
                layer_target(&self.gpu, &mut slot.layer, layer.extent, c)?;
            }
        } else if job.layer.is_some() {
            return Err(VkError::internal("a frame layer without a composed frame"));
        }
        record_frame(&self.sink, slot, image, job)?;
        // 5. Submit.
        let (wait, signal) = self.sink.semaphores(&slot.state, image);
        slot.commands.submit(&wait, &signal)?;
        self.last_submitted = Some(index);
        self.next = (index + 1) % count;
        // 6. Hand it on; on failure the slot keeps what the frame uses until its fence.
        if let Err(e) = self.sink.after_submit(&mut slot.state, image) {
            slot.frame = Frame::Failed;
            return Err(e);
        }
        slot.frame = Frame::Submitted;
        Ok(Some(index))
    }

    /// Waits for `slot`'s frame and gives its sink state to read the results from. Fails
    /// when the slot has no frame to read (none submitted, or its hand-over failed).
    pub fn finish(&mut self, slot: usize) -> Result<&mut S::Slot, VkError> {
        let s = &mut self.slots[slot];
        s.commands.wait()?;
        match s.frame {
            Frame::Submitted => Ok(&mut s.state),
            Frame::None => Err(VkError::Internal(format!(
                "frame slot {slot} holds no frame to read"
            ))),
            Frame::Failed => Err(VkError::Internal(format!(
                "the frame of slot {slot} failed after its submission; it is not read"
            ))),
        }
    }

    /// Blocks until `slot`'s frame has finished.
    pub fn wait(&mut self, slot: usize) -> Result<(), VkError> {
        self.slots[slot].commands.wait()
    }

    /// Blocks until every frame in flight has finished, and frees everything retired.
    pub fn wait_all(&mut self) -> Result<(), VkError> {
        for s in &mut self.slots {
            s.commands.wait()?;
            s.retired.clear();
        }
        Ok(())
    }

    /// Whether `slot`'s frame is submitted and not yet waited for.
    pub fn is_pending(&self, slot: usize) -> bool {
        self.slots[slot].commands.is_pending()
    }

    /// Keeps `resource` (an old scene, old render passes) until every frame submitted so far
    /// has finished, then frees it: nothing submitted later may use it.
    pub fn retire<T: 'static>(&mut self, resource: T) {
        match self.last_submitted {
            Some(i) if self.slots[i].commands.is_pending() => {
                self.slots[i].retired.push(Box::new(resource))
            }
            // Nothing in flight: nothing can use it.
            _ => drop(resource),
        }
    }

    /// What `slot`'s last frame drew.
    pub fn stats(&self, slot: usize) -> FrameStats {
        self.slots[slot].stats
    }

    /// Device time of the slot's last frame's render passes, from its timestamps (None
    /// without them). Call after `wait` or `finish`.
    pub fn gpu_time_s(&self, slot: usize) -> Result<Option<f64>, VkError> {
        match &self.slots[slot].timestamps {
            Some(t) => Ok(Some(t.elapsed_s(TIMESTAMP_BEGIN, TIMESTAMP_END)?)),
            None => Ok(None),
        }
    }
}
