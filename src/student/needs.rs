//! What a scene needs of a student's shader, so that a scene the shader cannot receive is
//! refused by name rather than drawn wrong in silence: the names its terms read, as many
//! lights as it lights with, and nothing beyond the course's model.

use glam::DMat4;

use super::interface::{Role, role_info};
use super::scenes::CheckScene;
use super::{StudentError, StudentShader};
use crate::render::PreparedScene;

/// Refuses `scene` (prepared as it is: `prepared`) for `shader` where the shader cannot
/// receive it: every reason, one per line.
pub fn check_scene(
    shader: &StudentShader,
    scene: &CheckScene,
    prepared: &PreparedScene,
) -> Result<(), StudentError> {
    let interface = shader.interface();
    let plan = &prepared.plan;
    let mut reasons = Vec::new();
    if plan.variant.per_fragment {
        reasons.push(
            "shading.mode = \"fragment\" lights every pixel, not every vertex: a vertex shader \
             is checked on flat or smooth scenes"
                .to_string(),
        );
    }
    for extra in &plan.extended {
        reasons.push(format!(
            "it uses {extra}, beyond the course's interface (point lights, Phong)"
        ));
    }
    if plan.emission {
        reasons.push("a material emits (ke), which the course's interface has no name for".into());
    }
    if plan.vertex_colors {
        reasons.push(
            "its mesh's vertex colours stand for kd or ka, which the course's interface has no \
             attribute for"
                .into(),
        );
    }
    let lights = prepared.lights.len();
    // No light at all is said by the missing posFocus and colorFocus below.
    if lights as u32 > interface.lights && interface.lights > 0 {
        reasons.push(format!(
            "{lights} lights light it, more than the {} {} declares (posFocus[N] and \
             colorFocus[N] take N)",
            interface.lights,
            shader.vertex_name()
        ));
    }
    for (role, why) in needed(scene, prepared) {
        if !interface.declares(role) {
            let info = role_info(role);
            let declare = match (info.attribute, info.uniform) {
                (true, true) => format!(
                    "`in {0} {1};` or `uniform {0} {1};`",
                    info.type_name, info.names[0]
                ),
                (true, false) => format!("`in {} {};`", info.type_name, info.names[0]),
                _ => format!("`uniform {} {};`", info.type_name, info.names[0]),
            };
            reasons.push(format!(
                "it needs `{}` ({}, {why}), which {} does not declare: {declare}",
                info.names[0],
                info.meaning,
                shader.vertex_name()
            ));
        }
    }
    if reasons.is_empty() {
        return Ok(());
    }
    Err(StudentError::Scene {
        scene: scene.name.clone(),
        message: format!(
            "cannot be checked with {}:\n  {}",
            shader.vertex_name(),
            reasons.join("\n  ")
        ),
    })
}

/// The roles the scene's pictures depend on, each with why.
fn needed(scene: &CheckScene, prepared: &PreparedScene) -> Vec<(Role, &'static str)> {
    let used = prepared.plan.used;
    let mut out = vec![
        (Role::Vertex, "every picture"),
        (Role::Proj, "every picture"),
    ];
    if crate::lighting::camera::view_matrix(&scene.scene.camera) != DMat4::IDENTITY {
        out.push((
            Role::View,
            "the camera is not at the origin looking down -z",
        ));
    }
    if prepared.objects.iter().any(|o| o.model != DMat4::IDENTITY) {
        out.push((Role::Model, "an object is moved, turned or scaled"));
    }
    if used.ambient {
        out.push((Role::Ambient, "the ambient term"));
        out.push((Role::MatAmb, "the ambient term"));
    }
    if used.diffuse || used.specular {
        out.push((Role::Normal, "the diffuse and specular terms"));
        out.push((Role::LightPosition, "the diffuse and specular terms"));
        out.push((Role::LightColor, "the diffuse and specular terms"));
    }
    if used.diffuse {
        out.push((Role::MatDiff, "the diffuse term"));
    }
    if used.specular {
        out.push((Role::MatSpec, "the specular term"));
        out.push((Role::MatShin, "the specular term"));
    }
    out
}
