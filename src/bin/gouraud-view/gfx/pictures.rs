//! The pictures a pane shows that are not drawn in the frame: a difference pane's smooth and
//! per-fragment renders, and the student's picture with its difference from the lecture's,
//! each rendered offscreen at the pane's size (`render::Renderer`, the pixels `gouraud render`
//! gives), subtracted on the CPU and handed to the UI renderer as textures.

use std::sync::Arc;

use gouraud::figure::split::difference;
use gouraud::render::{PreparedScene, Renderer, RgbImage};
use gouraud::vk::{ColorFormat, Gpu, VkError};

use super::{Gfx, PaneGpu};
use crate::panes::{PaneMode, PaneRect, Panes};

/// A pane's offscreen renderers, one per scene it renders (a difference pane's smooth and
/// fragment, a student difference pane's lecture), made for one size and preparation.
pub(super) struct PaneRenderers {
    renderers: Vec<Renderer>,
    size: (u32, u32),
    generation: u64,
}

impl PaneRenderers {
    /// Each of `scenes` rendered by its renderer in `slot`: those made again for `scenes`
    /// where they were made for another size or preparation.
    fn render(
        slot: &mut Option<Box<PaneRenderers>>,
        gpu: &Arc<Gpu>,
        scenes: &[&PreparedScene],
        generation: u64,
    ) -> Result<Vec<RgbImage>, VkError> {
        let size = scenes.first().map_or((0, 0), |s| (s.width, s.height));
        let current = slot
            .as_ref()
            .is_some_and(|r| r.size == size && r.generation == generation);
        if !current {
            // Nothing in flight uses the old ones (each waits for its own frame).
            *slot = None;
            let renderers = scenes
                .iter()
                .map(|scene| Renderer::new(gpu, scene, ColorFormat::Unorm8))
                .collect::<Result<_, _>>()?;
            *slot = Some(Box::new(PaneRenderers {
                renderers,
                size,
                generation,
            }));
        }
        let renderers = &mut slot.as_mut().expect("made above").renderers;
        let mut pictures = Vec::with_capacity(scenes.len());
        for (renderer, scene) in renderers.iter_mut().zip(scenes) {
            renderer.render_frame(scene)?;
            pictures.push(renderer.read_rgb8()?);
        }
        Ok(pictures)
    }
}

impl Gfx {
    /// Renders each difference pane of `panes` (cameras set) offscreen, subtracts, and hands
    /// the result to the UI renderer: per difference pane, its rectangle and the texture the
    /// UI shows it with. With `student` (the student's picture at its pane's size), the same
    /// for the student's pane and for |lecture − student| × DIFF_SCALE in the difference pane
    /// (the lecture's picture rendered offscreen from the student pane's scene, so at the
    /// student picture's size and camera).
    pub fn difference_images(
        &mut self,
        panes: &Panes,
        student: Option<&RgbImage>,
    ) -> anyhow::Result<Vec<(PaneRect, egui::TextureId)>> {
        let lecture_scene = student.and_then(|picture| {
            let size = (picture.width(), picture.height());
            let pane = panes.panes.iter().find(|p| p.mode == PaneMode::Student)?;
            pane.scenes.first().filter(|s| (s.width, s.height) == size)
        });
        let mut shown = Vec::new();
        for (pane, gpu_pane) in panes.panes.iter().zip(&mut self.panes) {
            let PaneGpu::Offscreen(renderers) = gpu_pane else {
                continue;
            };
            let (width, height, pixels) = match (pane.mode, student) {
                (PaneMode::Diff, _) => {
                    let [smooth, fragment] = &pane.scenes[..] else {
                        anyhow::bail!("a difference pane without its two scenes");
                    };
                    let scenes = [smooth, fragment];
                    let pictures =
                        PaneRenderers::render(renderers, &self.gpu, &scenes, panes.generation)?;
                    let pixels = difference(&pictures[0], &pictures[1]).into_raw();
                    (smooth.width, smooth.height, pixels)
                }
                (PaneMode::Student, Some(picture)) => {
                    (picture.width(), picture.height(), picture.as_raw().clone())
                }
                (PaneMode::StudentDiff, Some(picture)) => {
                    let Some(scene) = lecture_scene else {
                        continue;
                    };
                    let lecture =
                        PaneRenderers::render(renderers, &self.gpu, &[scene], panes.generation)?;
                    let pixels = difference(&lecture[0], picture).into_raw();
                    (picture.width(), picture.height(), pixels)
                }
                _ => continue,
            };
            let slot = shown.len() as u32;
            let id = self.ui.set_exact_image(slot, width, height, &pixels)?;
            // (A difference pane's pictures are its own size: its scenes' cameras are set
            // for it.)
            let rect = PaneRect {
                width: width.min(pane.rect.width),
                ..pane.rect
            };
            shown.push((rect, id));
        }
        let keep: Vec<u32> = (0..shown.len() as u32).collect();
        self.ui.retain_exact_images(&keep);
        Ok(shown)
    }
}
