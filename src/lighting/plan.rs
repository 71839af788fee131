//! What a scene needs: which terms of the model can change a pixel, which lights matter, and
//! so which shader variant, which vertex attributes and which buffers. Everything not chosen
//! here is neither computed, uploaded, allocated nor compiled. `gouraud render --explain`
//! prints the result.

use glam::DVec3;

use crate::mesh::NormalOptions;
use crate::scene::{Cull, Light, LightKind, Material, Scene, ShadingMode, SpecularModel, Terms};
use crate::shaders::{LightLoop, MAX_BAKED_LIGHTS, MAX_LIGHTS, MAX_LIGHTS_EXTENDED, VertexVariant};

/// What a scene needs of the renderer, decided once before anything is uploaded: the terms
/// that can change a pixel, the lights the shader loops over, the normals the meshes carry
/// and the shader variant.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// The terms the scene asked for.
    pub requested: Terms,
    /// The terms that can change a pixel, and so are evaluated.
    pub used: Terms,
    /// Some material emits (ke != 0): added with the ambient term's constant.
    pub emission: bool,
    /// The run-time options beyond the lecture that the scene uses (directional or spot
    /// lights, attenuation, Blinn, two-sided), by name; empty: the lecture's model only.
    pub extended: Vec<&'static str>,
    /// Indices (into `scene.lights`) of the lights the shader loops over.
    pub lights: Vec<usize>,
    /// The shader variant: per vertex (the fragment shader follows `variant.flat`) or per
    /// fragment (`variant.per_fragment`).
    pub variant: VertexVariant,
    /// The normals the meshes carry; None: none computed, none uploaded.
    pub normals: Option<NormalOptions>,
    /// Vertex colours are uploaded and stand for kd and/or ka (`variant.colors`).
    pub vertex_colors: bool,
    /// What was left out, and why, one line each.
    pub left_out: Vec<String>,
}

/// The plan cannot be made: more lights than a shader variant holds.
#[derive(Debug, thiserror::Error)]
#[error(
    "{count} lights contribute to the scene, more than the {max} one pipeline can hold \
     (its light block must fit the 16 KiB every Vulkan device guarantees)"
)]
pub struct TooManyLights {
    /// The lights that contribute.
    pub count: usize,
    /// The most one shader variant holds.
    pub max: u32,
}

/// Which of an object's constants its vertex colours stand for: kd and ka, each unless the
/// scene's `material` table gives it (as OpenGL's glColorMaterial(GL_AMBIENT_AND_DIFFUSE)
/// makes the current colour both).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ColorUse {
    /// The colours stand for kd.
    pub kd: bool,
    /// The colours stand for ka.
    pub ka: bool,
}

impl ColorUse {
    /// Whether they stand for anything (else they are not uploaded).
    pub fn any(self) -> bool {
        self.kd || self.ka
    }
}

/// The terms that can change a pixel and the lights that add to one (indices into
/// `scene.lights`, in order), with a line in `left_out` for each term or light left out.
fn used_terms(
    scene: &Scene,
    materials: &[Material],
    left_out: &mut Vec<String>,
) -> (Terms, Vec<usize>) {
    let requested = scene.shading.terms;
    let ambient = requested.ambient && {
        let any_ka = materials
            .iter()
            .any(|m| m.ka * scene.ambient != DVec3::ZERO);
        if !any_ka {
            left_out.push("term ambient: Ia*ka is zero for every material".to_string());
        }
        any_ka
    };

    // A light matters for a term if its colour times that term's coefficient is non-zero
    // for some material: a green light on a red-only material adds nothing.
    // The lights a term evaluated (`asked`) would add through `coef`.
    let lights_for = |asked: bool, coef: fn(&Material) -> DVec3| -> Vec<usize> {
        scene
            .lights
            .iter()
            .enumerate()
            .filter(|(_, l)| asked && materials.iter().any(|m| l.color * coef(m) != DVec3::ZERO))
            .map(|(i, _)| i)
            .collect()
    };
    let diffuse_lights = lights_for(requested.diffuse, |m| m.kd);
    let specular_lights = lights_for(requested.specular, |m| m.ks);
    let diffuse = !diffuse_lights.is_empty();
    let specular = !specular_lights.is_empty();
    for (on, name, coef) in [
        (requested.diffuse && !diffuse, "diffuse", "kd"),
        (requested.specular && !specular, "specular", "ks"),
    ] {
        if on {
            left_out.push(if scene.lights.is_empty() {
                format!("term {name}: the scene has no light")
            } else {
                format!("term {name}: If*{coef} is zero for every light and material")
            });
        }
    }
    for (asked, name) in [
        (requested.ambient, "ambient"),
        (requested.diffuse, "diffuse"),
        (requested.specular, "specular"),
    ] {
        if !asked {
            left_out.push(format!("term {name}: not in shading.terms"));
        }
    }

    let (lights, unused): (Vec<usize>, Vec<usize>) = (0..scene.lights.len())
        .partition(|i| diffuse_lights.contains(i) || specular_lights.contains(i));
    for i in unused {
        left_out.push(format!("light[{i}]: adds nothing to any evaluated term"));
    }
    (
        Terms {
            ambient,
            diffuse,
            specular,
        },
        lights,
    )
}

/// The run-time options beyond the lecture that the lights and shading use, by name (a
/// line in `left_out` for one that has no effect).
fn extended_options(
    scene: &Scene,
    lights: &[usize],
    terms: Terms,
    left_out: &mut Vec<String>,
) -> Vec<&'static str> {
    let lit = terms.diffuse || terms.specular;
    let mut extended = Vec::new();
    if lit {
        let used = |f: fn(&Light) -> bool| lights.iter().any(|&i| f(&scene.lights[i]));
        if used(|l| l.kind == LightKind::Directional) {
            extended.push("directional lights");
        }
        if used(|l| matches!(l.kind, LightKind::Spot { .. })) {
            extended.push("spot lights");
        }
        if used(|l| l.attenuation != DVec3::X) {
            extended.push("attenuation");
        }
        if terms.specular && scene.shading.specular == SpecularModel::Blinn {
            extended.push("Blinn half vector");
        }
        if scene.shading.two_sided {
            if scene.shading.cull == Cull::None {
                extended.push("two-sided lighting");
            } else {
                left_out.push(
                    "two-sided lighting: back faces are culled (cull = \"back\"), so it has no effect"
                        .to_string(),
                );
            }
        }
    } else if scene.shading.two_sided || scene.shading.specular == SpecularModel::Blinn {
        left_out.push("specular model and two-sided lighting: no lit term".to_string());
    }
    extended
}

/// Decides the plan from the scene and the materials of all its meshes (after overrides; where
/// vertex colours stand for kd or ka, a material whose kd or ka is nonzero in a channel where
/// some colour is), and what the objects' vertex colours stand for, over all objects.
pub fn make_plan(
    scene: &Scene,
    materials: &[Material],
    colors: ColorUse,
) -> Result<Plan, TooManyLights> {
    let mut left_out = Vec::new();
    let requested = scene.shading.terms;
    let (used, lights) = used_terms(scene, materials, &mut left_out);
    let lit = used.diffuse || used.specular;
    let emission = materials.iter().any(|m| m.ke != DVec3::ZERO);
    let extended = extended_options(scene, &lights, used, &mut left_out);
    let max = if extended.is_empty() {
        MAX_LIGHTS
    } else {
        MAX_LIGHTS_EXTENDED
    };
    if lights.len() > max as usize {
        return Err(TooManyLights {
            count: lights.len(),
            max,
        });
    }
    // Vertex colours matter where they stand for a coefficient an evaluated term uses.
    let vertex_colors = (colors.ka && used.ambient) || (colors.kd && used.diffuse);
    if colors.any() && !vertex_colors {
        left_out.push(
            "vertex colours: they stand for kd and ka, which no evaluated term uses".to_string(),
        );
    }
    let light_loop = if !lit {
        LightLoop::Baked(0)
    } else if lights.len() == 1 || (!vertex_colors && lights.len() as u32 <= MAX_BAKED_LIGHTS) {
        LightLoop::Baked(lights.len() as u32)
    } else {
        // With vertex colours, only one light is baked into a loop (build.rs bakes few
        // colour variants); more are read from the frame block.
        LightLoop::Many
    };
    let per_fragment = scene.shading.mode == ShadingMode::Fragment && lit;
    if scene.shading.mode == ShadingMode::Fragment && !lit {
        left_out.push(
            "per-fragment shading: no lit term, so the colour is constant per material and \
             smooth shading draws the same picture"
                .to_string(),
        );
    }
    let normals = if lit {
        Some(NormalOptions {
            source: scene.shading.normals,
            crease_angle_deg: scene.shading.crease_angle_deg,
        })
    } else {
        left_out.push(
            "normals: no lit term, so none are computed, uploaded or read (positions only)"
                .to_string(),
        );
        None
    };
    Ok(Plan {
        requested,
        used,
        emission,
        extended: extended.clone(),
        lights,
        variant: VertexVariant {
            // The per-material constant: Ia*ka and the emission.
            ambient: used.ambient || emission,
            diffuse: used.diffuse,
            specular: used.specular,
            lights: light_loop,
            flat: scene.shading.mode == ShadingMode::Flat,
            extended: !extended.is_empty(),
            per_fragment,
            colors: vertex_colors,
        },
        normals,
        vertex_colors,
        left_out,
    })
}

impl Plan {
    /// The build-time name of the chosen module (the vertex module, or with per-fragment
    /// lighting the fragment module).
    pub fn variant_name(&self) -> String {
        let v = &self.variant;
        format!(
            "lit_{}{}{}_{}_{}",
            if v.ambient { "a" } else { "-" },
            if v.diffuse { "d" } else { "-" },
            if v.specular { "s" } else { "-" },
            match v.lights {
                LightLoop::Baked(n) => n.to_string(),
                LightLoop::Many => "many".to_string(),
            },
            if v.per_fragment {
                "fragment"
            } else if v.flat {
                "flat"
            } else {
                "smooth"
            },
        ) + if v.extended { "_ext" } else { "" }
            + if v.colors { "_col" } else { "" }
    }
}
