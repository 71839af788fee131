//! One scene drawn frame after frame with the student's shader while its camera and lights
//! move (the viewer's student pane, `gouraud-view --shader`): prepared, checked against the
//! shader's interface and compiled once, then redrawn for each camera and light positions.
//! The same preparation, refusals and draws as `gouraud check`'s last pass of a scene (the
//! scene's own terms).

use std::sync::Arc;

use super::gpu::StudentRenderer;
use super::needs::check_scene;
use super::run::draw_values;
use super::scenes::{CheckScene, with_terms};
use super::{StudentError, StudentShader};
use crate::render::{self, PreparedScene, RgbImage};
use crate::scene::{Scene, Terms};
use crate::vk::Gpu;

// Field order is drop order: the renderer (which waits for its frame) first.
/// One scene drawn with the student's shader frame after frame as the viewer's camera and
/// lights move.
pub struct LiveScene {
    renderer: StudentRenderer,
    /// The scene as it was prepared (its camera and light positions those of the last frame).
    scene: Scene,
    as_is: PreparedScene,
    /// The scene with every term, whose meshes carry normals wherever a light reaches a
    /// material (None: the scene has every term, `as_is` is it).
    all: Option<PreparedScene>,
}

impl LiveScene {
    /// `scene` prepared for `shader` on `gpu`, at the scene's output size. Refused, by name,
    /// where the shader cannot receive it (`check_scene`), as `gouraud check` refuses it.
    pub fn new(
        gpu: &Arc<Gpu>,
        shader: &StudentShader,
        scene: &Scene,
    ) -> Result<LiveScene, StudentError> {
        let as_is = render::prepare(scene)?;
        let named = CheckScene {
            name: scene.display_name(),
            scene: scene.clone(),
        };
        check_scene(shader, &named, &as_is)?;
        let all = (scene.shading.terms != Terms::ALL)
            .then(|| render::prepare(&with_terms(scene, Terms::ALL)))
            .transpose()?;
        let compiled = shader.compile(as_is.plan.variant.flat)?;
        let renderer = StudentRenderer::new(
            gpu,
            &compiled,
            shader.interface(),
            all.as_ref().unwrap_or(&as_is),
        )?;
        Ok(LiveScene {
            renderer,
            scene: scene.clone(),
            as_is,
            all,
        })
    }

    /// Whether `scene` is the prepared one but for its camera and its lights' positions and
    /// spaces (what a frame can change without a new preparation).
    pub fn takes(&self, scene: &Scene) -> bool {
        if scene.lights.len() != self.scene.lights.len() {
            return false;
        }
        let mut same = scene.clone();
        same.camera = self.scene.camera.clone();
        for (l, old) in same.lights.iter_mut().zip(&self.scene.lights) {
            l.position = old.position;
            l.space = old.space;
        }
        same == self.scene
    }

    /// The student's picture of `scene` (which `takes` must accept): its camera, its lights.
    pub fn render(&mut self, scene: &Scene) -> Result<RgbImage, StudentError> {
        if !self.takes(scene) {
            return Err(crate::vk::VkError::Internal(
                "a live scene drawn with another scene's objects".to_string(),
            )
            .into());
        }
        let meshes = self.all.as_mut().unwrap_or(&mut self.as_is);
        meshes.set_camera(&scene.camera, scene.output.width, scene.output.height)?;
        let meshes = self.all.as_ref().unwrap_or(&self.as_is);
        let values: Vec<_> = draw_values(scene, &self.as_is, meshes)
            .into_iter()
            .map(|v| v.for_terms(scene.shading.terms))
            .collect();
        let image = self.renderer.render(&values)?;
        self.scene = scene.clone();
        Ok(image)
    }
}
