//! Vertex colours (OBJ `v x y z r g b`, PLY red/green/blue, glTF COLOR_0) as the lecture's
//! material per vertex: each object's colours stand for kd and ka, each unless its scene
//! `material` table gives that constant (docs/scene-format.md, "Vertex colours"). Decided here,
//! before the plan, for every object.

use glam::DVec3;

use crate::lighting::ColorUse;
use crate::mesh::RawMesh;
use crate::render::PreparedScene;
use crate::scene::{Material, Object};

/// What `object`'s colours stand for. A mesh whose colours stand for nothing loses them; a
/// vertex the file gives no colour takes its material's kd (the colour it would have had),
/// and one no face uses black.
pub fn object_colors(object: &Object, raw: &mut RawMesh) -> ColorUse {
    let use_ = ColorUse {
        kd: object.material.kd.is_none(),
        ka: object.material.ka.is_none(),
    };
    if raw.vertex_colors.is_none() {
        return ColorUse::default();
    }
    if !use_.any() {
        raw.vertex_colors = None;
        return ColorUse::default();
    }
    crate::mesh::fill_missing_colors(raw);
    use_
}

/// The object's materials as the plan must see them: where the colours stand for kd or ka,
/// that constant is 1 in each channel some colour is nonzero in, else 0 (the plan asks only
/// whether a product can be nonzero).
pub(super) fn plan_materials(raw: &RawMesh, use_: ColorUse) -> Vec<Material> {
    let Some(colors) = raw.vertex_colors.as_ref().filter(|_| use_.any()) else {
        return raw.materials.clone();
    };
    let any = |k: usize| colors.iter().any(|c| c[k] != 0.0);
    let channels = DVec3::from_array([0, 1, 2].map(|k| if any(k) { 1.0 } else { 0.0 }));
    raw.materials
        .iter()
        .map(|m| vertex_material(m, use_, Some(channels)))
        .collect()
}

/// The material a vertex of colour `color` is lit with in a draw of `material` of `prepared`
/// (as `vertex_material`), and its constant colour: Ia·ka (where the ambient term is
/// evaluated) plus ke.
pub fn lit_material(
    prepared: &PreparedScene,
    material: &Material,
    use_: ColorUse,
    color: Option<DVec3>,
) -> (Material, DVec3) {
    let m = vertex_material(material, use_, color);
    let constant = if prepared.plan.variant.ambient {
        prepared.ambient * m.ka + m.ke
    } else {
        DVec3::ZERO
    };
    (m, constant)
}

/// The material a vertex of colour `color` is lit with, in a draw of `material`.
pub fn vertex_material(material: &Material, use_: ColorUse, color: Option<DVec3>) -> Material {
    let Some(c) = color else {
        return *material;
    };
    Material {
        kd: if use_.kd { c } else { material.kd },
        ka: if use_.ka { c } else { material.ka },
        ..*material
    }
}
