//! A glTF metallic-roughness material as the lecture's constants (docs/scene-format.md,
//! "glTF files"):
//!
//! - kd = (1 - metallic) * baseColor: the glTF 2.0 spec's diffuse colour (Appendix B,
//!   c_diff = lerp(baseColor, black, metallic)); a metal has none.
//! - ka = kd: the ambient light lights the diffuse colour, as three.js's AmbientLight does
//!   for its glTF materials (and as OpenGL's glColorMaterial(GL_AMBIENT_AND_DIFFUSE) does).
//! - ks = lerp(0.04, baseColor, metallic): the spec's specular colour at normal incidence
//!   (F0: 4 % for a dielectric, the base colour for a metal).
//! - n = 1000 * (1 - roughness)^2: Blender's conversion of roughness to the MTL exponent Ns
//!   (its OBJ exporter, `store_bsdf_properties` in obj_export_mtl.cc; its importer inverts it).
//! - ke = emissiveFactor.
//!
//! Textures are not read; the factors are (a note says so).

use glam::DVec3;

use crate::appearance::{MAX_LIGHTING_VALUE, Material};

/// The constants of a glTF material; an error names what is out of range.
pub(super) fn lecture_material(m: &gltf::Material) -> Result<Material, String> {
    let pbr = m.pbr_metallic_roughness();
    let base = pbr.base_color_factor();
    let base = DVec3::new(base[0].into(), base[1].into(), base[2].into());
    let metallic = f64::from(pbr.metallic_factor());
    let roughness = f64::from(pbr.roughness_factor());
    let emissive = m.emissive_factor().map(f64::from);
    let name = match (m.index(), m.name()) {
        (Some(i), Some(n)) => format!("material {i} ({n:?})"),
        (Some(i), None) => format!("material {i}"),
        _ => "the default material".to_string(),
    };
    let in_range = |v: f64, hi: f64| v.is_finite() && (0.0..=hi).contains(&v);
    if !base
        .to_array()
        .iter()
        .all(|&c| in_range(c, MAX_LIGHTING_VALUE))
        || !in_range(metallic, 1.0)
        || !in_range(roughness, 1.0)
        || !emissive.iter().all(|&c| in_range(c, MAX_LIGHTING_VALUE))
    {
        return Err(format!(
            "{name}: baseColorFactor {base:?}, metallicFactor {metallic}, roughnessFactor \
             {roughness} or emissiveFactor {emissive:?} out of range"
        ));
    }
    Ok(from_factors(
        base,
        metallic,
        roughness,
        DVec3::from_array(emissive),
    ))
}

/// The mapping itself (see the module's description).
pub(super) fn from_factors(
    base: DVec3,
    metallic: f64,
    roughness: f64,
    emissive: DVec3,
) -> Material {
    let kd = base * (1.0 - metallic);
    Material {
        ka: kd,
        kd,
        ks: DVec3::splat(0.04).lerp(base, metallic),
        shininess: 1000.0 * (1.0 - roughness) * (1.0 - roughness),
        ke: emissive,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dielectrics_and_metals_map_as_documented() {
        let red = DVec3::new(0.8, 0.1, 0.1);
        let plastic = from_factors(red, 0.0, 0.5, DVec3::ZERO);
        assert_eq!(plastic.kd, red);
        assert_eq!(plastic.ka, red);
        assert_eq!(plastic.ks, DVec3::splat(0.04));
        assert_eq!(plastic.shininess, 250.0);
        let gold = DVec3::new(1.0, 0.766, 0.336);
        let metal = from_factors(gold, 1.0, 0.0, DVec3::new(0.0, 0.5, 0.0));
        assert_eq!(metal.kd, DVec3::ZERO);
        assert_eq!(metal.ks, gold);
        assert_eq!(metal.shininess, 1000.0);
        assert_eq!(metal.ke, DVec3::new(0.0, 0.5, 0.0));
        // glTF's defaults (metallic 1, roughness 1): a rough metal, n = 0.
        assert_eq!(
            from_factors(DVec3::ONE, 1.0, 1.0, DVec3::ZERO).shininess,
            0.0
        );
    }
}
