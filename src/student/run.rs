//! The two sides of a check: the lecture's pictures of each pass (gouraud's own renderer,
//! the scene with only the pass's terms) and the student's (their shader, the same meshes,
//! the values of the terms a pass leaves out zeroed).

use std::sync::Arc;

use glam::DVec4;

use super::gpu::StudentRenderer;
use super::scenes::{CheckScene, TermPass, passes, with_terms};
use super::uniforms::DrawValues;
use super::{StudentError, StudentShader};
use crate::lighting::camera;
use crate::render::{self, PreparedScene, RgbImage};
use crate::scene::{LightSpace, Scene, Terms};
use crate::vk::Gpu;

/// One pass of the lecture's side: its terms, the scene prepared for them, its picture.
pub struct LecturePicture {
    /// Which pass.
    pub pass: TermPass,
    /// The scene prepared with only the pass's terms.
    pub prepared: PreparedScene,
    /// What gouraud's own shader draws of it.
    pub image: RgbImage,
}

/// The lecture's pictures of every pass of `scene`, on `gpu`.
pub fn lecture_pictures(
    gpu: &Arc<Gpu>,
    scene: &CheckScene,
) -> Result<Vec<LecturePicture>, StudentError> {
    let mut out = Vec::new();
    for pass in passes(&scene.scene) {
        let prepared = render::prepare(&with_terms(&scene.scene, pass.terms))?;
        let image = render::render_prepared(gpu, &prepared)?;
        out.push(LecturePicture {
            pass,
            prepared,
            image,
        });
    }
    Ok(out)
}

/// What `student_pictures` reports, frame by frame (numbered over all scenes' passes, in
/// order).
pub enum Frame<'a> {
    /// Frame `k` is about to be submitted.
    Started(usize),
    /// Frame `k` is drawn.
    Finished(usize, &'a RgbImage),
}

/// The student's pictures of every pass of every scene, on `gpu`, reported to `each`.
pub fn student_pictures(
    gpu: &Arc<Gpu>,
    shader: &StudentShader,
    scenes: &[CheckScene],
    mut each: impl FnMut(Frame) -> Result<(), StudentError>,
) -> Result<(), StudentError> {
    let mut k = 0;
    for scene in scenes {
        let as_is = render::prepare(&scene.scene)?;
        // Every term, so that the meshes carry normals wherever a light reaches a material
        // (the scene's own plan leaves them out where its terms need none).
        let all = (scene.scene.shading.terms != Terms::ALL)
            .then(|| render::prepare(&with_terms(&scene.scene, Terms::ALL)))
            .transpose()?;
        let meshes = all.as_ref().unwrap_or(&as_is);
        let compiled = shader.compile(as_is.plan.variant.flat)?;
        let mut renderer = StudentRenderer::new(gpu, &compiled, shader.interface(), meshes)?;
        let values = draw_values(&scene.scene, &as_is, meshes);
        for pass in passes(&scene.scene) {
            let pass_values: Vec<DrawValues> = values
                .iter()
                .map(|v| v.clone().for_terms(pass.terms))
                .collect();
            each(Frame::Started(k))?;
            let image = renderer.render(&pass_values)?;
            each(Frame::Finished(k, &image))?;
            k += 1;
        }
    }
    Ok(())
}

/// The course's values of every draw of `meshes` (per object, per material group): the
/// lights that `as_is` (`scene` as it is) lights with, in world space; the camera is
/// `scene`'s and the projection `meshes`'.
pub(super) fn draw_values(
    scene: &Scene,
    as_is: &PreparedScene,
    meshes: &PreparedScene,
) -> Vec<DrawValues> {
    let view = camera::view_matrix(&scene.camera);
    let to_world = view.inverse();
    let lights: Vec<_> = as_is
        .plan
        .lights
        .iter()
        .map(|&i| {
            let l = &scene.lights[i];
            let position = match l.space {
                LightSpace::World => l.position,
                LightSpace::Camera => (to_world * DVec4::from((l.position, 1.0))).truncate(),
            };
            (position, l.color)
        })
        .collect();
    let mut out = Vec::new();
    for object in &meshes.objects {
        for group in &object.mesh.groups {
            out.push(DrawValues {
                model: object.model,
                view,
                proj: meshes.projection,
                ambient: scene.ambient,
                lights: lights.clone(),
                material: group.material,
            });
        }
    }
    out
}

/// The number of frames `student_pictures` draws for `scenes`.
pub fn frame_count(scenes: &[CheckScene]) -> usize {
    scenes.iter().map(|s| passes(&s.scene).len()).sum()
}
