//! The viewer's Vulkan side: the device made for the window, each pane's scene on the GPU,
//! the UI renderer, and the frame ring (`gouraud::render::FrameRing`, two frames in flight)
//! drawing into the window's swapchain (`SwapchainSink`). Synchronisation is the ring's, the
//! sink's and the UI renderer's (their module docs); this file adds none of its own.
//!
//! A split view is one frame of several panes (`PaneJob`s, each its scene, uniform copy and
//! viewport). A difference pane is not drawn in that frame: its smooth and per-fragment
//! pictures are rendered offscreen at the pane's size (`render::Renderer`, the same ring with
//! the offscreen sink, the pixels `gouraud render` gives), subtracted on the CPU, and shown
//! texel for texel through the UI renderer in the frame's last render pass (`pictures`).

use std::sync::Arc;

use anyhow::Context as _;
use ash::vk::{Extent2D, Offset2D, Rect2D};
use gouraud::render::{
    Composite, FrameJob, FramePasses, FrameRing, FrameSink, Layer, OverlayGpu, OverlaySet, PaneJob,
    PassSplit, PreparedScene, RgbImage, SceneClusters, SceneGpu, SwapchainSink,
};
use gouraud::vk::{
    ColorFormat, ColorUse, Gpu, GpuOptions, Recorder, RenderPass, UiRenderer, VkError,
};
use raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use winit::dpi::PhysicalSize;
use winit::window::Window;

use crate::panes::{PaneMode, Panes};
use pictures::PaneRenderers;

mod pictures;

/// Frames recorded ahead of the presentation engine: the CPU records frame n+1 while the
/// device draws frame n.
pub const FRAMES_IN_FLIGHT: usize = 2;

/// What `draw` did.
pub enum Drawn {
    /// Presented; with the image's pixels when a capture was asked for.
    Presented(Option<RgbImage>),
    /// Nothing drawn: the window has no area (minimised) or the swapchain was out of date
    /// (it is recreated on the next call). Try again on the next event.
    Skipped,
}

/// The UI of one frame, tessellated (its texture changes go first, to
/// `Gfx::update_ui_textures`).
pub struct UiFrame {
    /// Different for each UI frame run (the panel's layer is drawn again when it changes).
    pub generation: u64,
    pub primitives: Vec<egui::ClippedPrimitive>,
    pub pixels_per_point: f32,
}

/// A pane on the device.
enum PaneGpu {
    /// The scene in the prepared order, every triangle drawn, with the overlays over it
    /// (made for it) where any are on.
    Scene(SceneGpu, Option<OverlayGpu>),
    /// The scene in cluster order and its clusters, culled each frame (`culls`).
    Culled(SceneGpu, SceneClusters),
    /// A pane the UI shows as a picture (`pictures`), with the offscreen renderers it needs,
    /// made for one size and preparation: a difference pane's smooth and fragment, the
    /// lecture's for the student's difference (the student's own picture is made elsewhere).
    Offscreen(Option<Box<PaneRenderers>>),
}

// Field order is drop order: the ring (each slot waiting for its frame, then the swapchain)
// before what its frames used (the UI renderer, the panes' scenes, the passes), and last the
// Gpu (device, surface, instance).
pub struct Gfx {
    ring: FrameRing<SwapchainSink>,
    ui: UiRenderer,
    panes: Vec<PaneGpu>,
    /// A frame in one render pass, or cut into parts on a CPU device (`PassSplit::Auto`).
    passes: FramePasses,
    /// A split view's panes, or a single view beside the panel: each drawn at the origin of
    /// a target of its own (the render pass and passes for those targets), then copied into
    /// place, so that each is exactly the headless picture (`render::Composite`).
    pane_passes: FramePasses,
    pane_pass: RenderPass,
    /// The last UI frame drawn, cut for the panel's layer (`ui_layer`).
    ui_split: Option<UiSplit>,
    /// Triangles the last frame submitted to the driver, after culling (padding included).
    pub drawn_triangles: usize,
    pub gpu: Arc<Gpu>,
}

/// A UI frame's primitives cut for a layer over `rect` (None: not cut, all drawn last).
struct UiSplit {
    generation: u64,
    /// The UI frame whose layer this one's equals (the layer kept drawn is still right when
    /// egui ran again for a change elsewhere: the camera of a turntable, a probe's marks).
    layer_generation: u64,
    rect: Rect2D,
    extent: Extent2D,
    parts: Option<(Vec<egui::ClippedPrimitive>, Vec<egui::ClippedPrimitive>)>,
}

impl UiSplit {
    /// `last`, where it is the cut of `ui` over `rect` in a frame of `extent`; else `ui` cut
    /// anew, its layer's generation kept where the layer draws what the last one drew.
    fn of<'a>(
        last: &'a mut Option<UiSplit>,
        ui: &UiFrame,
        rect: Rect2D,
        extent: Extent2D,
    ) -> &'a UiSplit {
        let current =
            |s: &UiSplit| s.generation == ui.generation && s.rect == rect && s.extent == extent;
        if !last.as_ref().is_some_and(current) {
            let screen = [extent.width, extent.height];
            let parts = crate::ui_layer::split(&ui.primitives, ui.pixels_per_point, screen, rect);
            let layer_generation = match (&*last, &parts) {
                (Some(old), Some((layer, _)))
                    if old.rect == rect
                        && old.extent == extent
                        && old
                            .parts
                            .as_ref()
                            .is_some_and(|(l, _)| crate::ui_layer::same(l, layer)) =>
                {
                    old.layer_generation
                }
                _ => ui.generation,
            };
            *last = Some(UiSplit {
                generation: ui.generation,
                layer_generation,
                rect,
                extent,
                parts,
            });
        }
        last.as_ref().expect("made above")
    }
}

impl Gfx {
    /// Makes the device for `window` (a queue that can present to it), the swapchain sink,
    /// the frame ring and the UI renderer, and uploads `panes`. The window outlives the Gfx
    /// (the viewer drops the Gfx first).
    pub fn new(
        window: &Window,
        panes: &Panes,
        overlays: OverlaySet,
        options: &GpuOptions,
    ) -> anyhow::Result<Gfx> {
        let display = window
            .display_handle()
            .context("the window has no display handle")?
            .as_raw();
        let handle = window
            .window_handle()
            .context("the window has no window handle")?
            .as_raw();
        let gpu = Gpu::for_window(display, handle, options)?;
        let PhysicalSize { width, height } = window.inner_size();
        let sink = SwapchainSink::new(&gpu, Extent2D { width, height })?;
        let ring = FrameRing::new(&gpu, sink, FRAMES_IN_FLIGHT, false)?;
        let ui = UiRenderer::new(&gpu, ring.sink().render_pass(), FRAMES_IN_FLIGHT)?;
        let (passes, pane_passes) = frame_passes(&ring, panes)?;
        let pane_pass = RenderPass::new(
            &gpu,
            ring.sink().format(),
            gpu.info().depth_format,
            ColorUse::Readback,
        )?;
        let mut gfx = Gfx {
            ring,
            ui,
            panes: Vec::new(),
            passes,
            pane_passes,
            pane_pass,
            ui_split: None,
            drawn_triangles: 0,
            gpu,
        };
        gfx.panes = gfx.upload(panes, overlays)?;
        Ok(gfx)
    }

    fn upload(&self, panes: &Panes, overlays: OverlaySet) -> Result<Vec<PaneGpu>, VkError> {
        panes
            .panes
            .iter()
            .map(|p| match p.mode {
                PaneMode::Shading(_) => self.scene_pane(&p.scenes[0], overlays),
                _ => Ok(PaneGpu::Offscreen(None)),
            })
            .collect()
    }

    /// A scene pane on the device: culled (`culls`), or in the prepared order with its
    /// overlays.
    fn scene_pane(
        &self,
        prepared: &PreparedScene,
        overlays: OverlaySet,
    ) -> Result<PaneGpu, VkError> {
        let pass = self.ring.sink().render_pass();
        if culls(prepared, overlays) {
            // A copy in cluster order: the pane's own scene keeps the prepared order, the one
            // the probe reports (and `gouraud probe` finds).
            let mut ordered = prepared.clone();
            let clusters = SceneClusters::order(&mut ordered, &self.gpu);
            let scene = SceneGpu::new(&self.gpu, &ordered, pass)?;
            clusters.check(&scene)?;
            return Ok(PaneGpu::Culled(scene, clusters));
        }
        let scene = SceneGpu::new(&self.gpu, prepared, pass)?;
        let over = self.overlays_for(prepared, &scene, overlays)?;
        Ok(PaneGpu::Scene(scene, over))
    }

    /// `overlays` made for a pane's scene (None when none is on: nothing is built).
    fn overlays_for(
        &self,
        prepared: &PreparedScene,
        scene: &SceneGpu,
        overlays: OverlaySet,
    ) -> Result<Option<OverlayGpu>, VkError> {
        let pass = self.ring.sink().render_pass();
        (!overlays.is_empty())
            .then(|| OverlayGpu::new(&self.gpu, prepared, scene, pass, overlays))
            .transpose()
    }

    /// Replaces the overlays of every scene pane (the old ones are retired into the ring).
    /// A pane that turns from culled to overlaid or back is uploaded again in the other
    /// order (`culls`); the others keep their scene.
    pub fn set_overlays(&mut self, panes: &Panes, overlays: OverlaySet) -> Result<(), VkError> {
        for (pane, index) in panes.panes.iter().zip(0..self.panes.len()) {
            let prepared = &pane.scenes[0];
            let culled = culls(prepared, overlays);
            match &self.panes[index] {
                PaneGpu::Culled(..) if culled => {}
                PaneGpu::Scene(scene, _) if !culled => {
                    let new = self.overlays_for(prepared, scene, overlays)?;
                    if let PaneGpu::Scene(_, old) = &mut self.panes[index]
                        && let Some(old) = std::mem::replace(old, new)
                    {
                        self.ring.retire(old);
                    }
                }
                PaneGpu::Scene(..) | PaneGpu::Culled(..) => {
                    let new = self.scene_pane(prepared, overlays)?;
                    let old = std::mem::replace(&mut self.panes[index], new);
                    self.retire_pane(old);
                }
                PaneGpu::Offscreen(_) => {}
            }
        }
        Ok(())
    }

    /// Hands a pane's device objects to the ring, which frees them once the frames in flight
    /// that use them have finished.
    fn retire_pane(&mut self, pane: PaneGpu) {
        match pane {
            PaneGpu::Scene(scene, over) => {
                // The overlays first: they read the scene's buffers.
                if let Some(over) = over {
                    self.ring.retire(over);
                }
                self.ring.retire(scene);
            }
            PaneGpu::Culled(scene, _) => self.ring.retire(scene),
            // Renderers wait for their own (offscreen) frames when dropped.
            PaneGpu::Offscreen(_) => {}
        }
    }

    /// What each pane's overlays draw, or why not (one line per overlay asked for).
    pub fn overlay_notes(&self) -> Vec<String> {
        let mut notes = Vec::new();
        for pane in &self.panes {
            if let PaneGpu::Scene(_, Some(overlays)) = pane {
                for note in overlays.notes() {
                    if !notes.contains(note) {
                        notes.push(note.clone());
                    }
                }
            }
        }
        notes
    }

    /// Replaces the panes on the GPU (a new plan: mode, normals, terms, materials, a split
    /// turned on or off, or a reloaded file). The old scenes and passes are retired into the
    /// ring, which frees them once the frames in flight that use them have finished.
    pub fn rebuild(&mut self, panes: &Panes, overlays: OverlaySet) -> Result<(), VkError> {
        let new = self.upload(panes, overlays)?;
        let (passes, pane_passes) = frame_passes(&self.ring, panes)?;
        for old in std::mem::replace(&mut self.panes, new) {
            self.retire_pane(old);
        }
        self.ring
            .retire(std::mem::replace(&mut self.passes, passes));
        self.ring
            .retire(std::mem::replace(&mut self.pane_passes, pane_passes));
        Ok(())
    }

    /// The window's new size: the swapchain is recreated before the next frame (none while
    /// the size is zero).
    pub fn resized(&mut self, width: u32, height: u32) {
        self.ring.sink_mut().resized(Extent2D { width, height });
    }

    /// Blocks until every submitted frame has finished (for the frame time of the last one).
    pub fn wait_frames(&mut self) -> Result<(), VkError> {
        self.ring.wait_all()
    }

    /// The size frames are drawn at: the swapchain's extent, which the surface decides and
    /// which may differ from the window size asked for. None while nothing can be drawn.
    pub fn extent(&mut self) -> Result<Option<Extent2D>, VkError> {
        self.ring.sink_mut().extent()
    }

    /// Applies a UI frame's texture changes (before the frame that draws it; see
    /// `vk::UiRenderer::update_textures`).
    pub fn update_ui_textures(&mut self, delta: egui::TexturesDelta) -> Result<(), VkError> {
        // A layer drawn with the old textures is not reused, even where its meshes are alike.
        if !delta.is_empty() {
            self.ui_split = None;
        }
        self.ui.update_textures(delta)
    }

    /// Draws and presents one frame of `panes`, whose cameras the caller has set for
    /// `extent()`, with `ui` recorded last. The panes may end left of the frame's right
    /// edge (the panel is there). With `capture`, the presented image is copied out and returned (the frame is waited on).
    pub fn draw(
        &mut self,
        panes: &Panes,
        ui: Option<&UiFrame>,
        capture: bool,
    ) -> anyhow::Result<Drawn> {
        let Some(extent) = self.extent()? else {
            return Ok(Drawn::Skipped);
        };
        let covered = covered_columns(panes, extent)?;
        if capture {
            self.ring.sink_mut().capture_next_frame();
        }
        let beside_panel = covered < extent.width;
        // A split view, or a view beside the panel, is composed of panes drawn offscreen where
        // the window allows copies into its images (else drawn in place, each within a level
        // of the headless one): the panel is then a layer, drawn again only when it changes.
        let composed = panes.is_split() || beside_panel;
        let jobs = pane_jobs(panes, &self.panes, !composed);
        let composite = match (composed, ColorFormat::of_8bit(self.ring.sink().format())) {
            (true, Some(format)) if self.ring.sink().composable() => Some(Composite {
                passes: &self.pane_passes,
                render_pass: &self.pane_pass,
                format,
            }),
            _ => None,
        };
        // In a composed frame, the panel beside the panes is a layer drawn only when the UI
        // frame changes (rasterising it is most of the UI's cost on a CPU device).
        let panel = rect2d(covered, 0, extent.width - covered, extent.height);
        // The UI frame, and its cut for the panel's layer with the layer's generation.
        let cut = match ui {
            Some(ui) if composite.is_some() && beside_panel => {
                let split = UiSplit::of(&mut self.ui_split, ui, panel, extent);
                let generation = split.layer_generation;
                split.parts.as_ref().map(|parts| (ui, parts, generation))
            }
            _ => None,
        };
        // Both closures record with the UI renderer, one after the other.
        let ui_renderer = std::cell::RefCell::new(&mut self.ui);
        let mut record_ui = |rec: &mut Recorder| {
            if let Some(ui) = ui {
                let last_pass = cut.map_or(&ui.primitives[..], |(_, (_, rest), _)| &rest[..]);
                ui_renderer
                    .borrow_mut()
                    .record(rec, extent, ui.pixels_per_point, last_pass, false);
            }
        };
        let mut record_layer = |rec: &mut Recorder| {
            if let Some((ui, (layer, _), _)) = cut {
                ui_renderer
                    .borrow_mut()
                    .record(rec, extent, ui.pixels_per_point, layer, true);
            }
        };
        let layer = cut.map(|(_, _, generation)| Layer {
            generation,
            extent,
            rect: panel,
            record: &mut record_layer,
        });
        let submitted = self.ring.submit(FrameJob {
            panes: jobs,
            passes: &self.passes,
            composite,
            last_pass: ui.map(|_| &mut record_ui as &mut dyn FnMut(&mut Recorder)),
            layer,
        });
        if let Some(e) = self.ui.take_error() {
            return Err(e.into());
        }
        let Some(slot) = submitted? else {
            return Ok(Drawn::Skipped);
        };
        self.drawn_triangles = self.ring.stats(slot).drawn_triangles;
        if !capture {
            return Ok(Drawn::Presented(None));
        }
        let format = self.ring.sink().format();
        let image = self.ring.finish(slot)?.take_capture(format)?;
        Ok(Drawn::Presented(image))
    }
}

/// The columns `panes` cover from the left of a frame of `extent`: an error unless they fit
/// in its width and fill its height.
fn covered_columns(panes: &Panes, extent: Extent2D) -> Result<u32, VkError> {
    let covered: u32 = panes.panes.iter().map(|p| p.rect.width).sum();
    let height = panes.panes.first().map_or(0, |p| p.rect.y + p.rect.height);
    if covered > extent.width || height != extent.height {
        return Err(VkError::Internal(format!(
            "the panes are laid out for {covered}x{height}, the swapchain is {}x{}",
            extent.width, extent.height
        )));
    }
    Ok(covered)
}

/// Whether a scene pane is drawn culled: uploaded in cluster order (a copy) and only the
/// clusters that can reach a pixel drawn each frame (`render::SceneClusters`). Not with
/// overlays (they index the scene's buffers as the prepared meshes do), nor where back faces
/// are drawn (`cull = "none"`: culling would save little there, and the file order decides
/// which of two coincident faces shows, as it does headless).
fn culls(prepared: &PreparedScene, overlays: OverlaySet) -> bool {
    overlays.is_empty() && prepared.cull_back
}

/// The scene panes' parts of the frame: each over the `whole` frame (a single view without
/// the panel: the headless picture exactly), else over its columns, and nothing drawn outside
/// them.
fn pane_jobs<'a>(panes: &'a Panes, gpu_panes: &'a [PaneGpu], whole: bool) -> Vec<PaneJob<'a>> {
    let mut jobs = Vec::with_capacity(panes.panes.len());
    for (pane, gpu_pane) in panes.panes.iter().zip(gpu_panes) {
        let prepared = &pane.scenes[0];
        let (scene, runs, overlays) = match gpu_pane {
            PaneGpu::Scene(scene, overlays) => (scene, scene.whole_draws(), overlays.as_ref()),
            PaneGpu::Culled(scene, clusters) => (scene, clusters.visible_runs(prepared), None),
            PaneGpu::Offscreen(_) => continue,
        };
        let r = pane.rect;
        let area = (!whole).then_some(rect2d(r.x, r.y, r.width, r.height));
        jobs.push(PaneJob {
            scene,
            prepared,
            runs,
            viewport: area,
            scissor: area,
            overlays,
        });
    }
    jobs
}

/// Columns `x .. x + width` and rows `y .. y + height` of a frame.
fn rect2d(x: u32, y: u32, width: u32, height: u32) -> Rect2D {
    let (x, y) = (x as i32, y as i32);
    Rect2D {
        offset: Offset2D { x, y },
        extent: Extent2D { width, height },
    }
}

/// The render passes for frames of `panes`: in the ring's swapchain images, and for a
/// composed frame's panes, each in a target of its own (the swapchain's format, copied out).
fn frame_passes(
    ring: &FrameRing<SwapchainSink>,
    panes: &Panes,
) -> Result<(FramePasses, FramePasses), VkError> {
    let sink = ring.sink();
    let passes = |triangles, usage| {
        FramePasses::new(ring.gpu(), PassSplit::Auto, triangles, sink.format(), usage)
    };
    Ok((
        passes(panes.frame_triangles(), sink.color_use())?,
        passes(panes.largest_pane_triangles(), ColorUse::Readback)?,
    ))
}
