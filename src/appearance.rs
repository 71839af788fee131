//! What a surface and the lights on it are made of: the lecture's material constants, a
//! scene object's overrides of them, the lights, and where vertex normals come from. A leaf
//! module: the scene file's parser (`scene`) and the model readers (`mesh`) both use these
//! types, and neither has to import the other for them.

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// The largest colour component (I_a, I_f, ka, kd, ks, background) and Phong exponent a scene
/// or MTL may give. The shader works in float32 (max ~3.4e38): with every factor at most 1e15,
/// I_f*kd summed over 500 lights and I_a*ka stay finite, where a light of 1e93 would become
/// infinity there and turn `inf * max(N.L, 0) = inf * 0` into a NaN colour.
pub const MAX_LIGHTING_VALUE: f64 = 1e15;

/// Where a mesh's vertex normals come from (`shading.normals`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum NormalSource {
    /// Every corner of a triangle gets the triangle's own normal.
    Face,
    /// Generated: angle-weighted average of the incident face normals, welded by position.
    Vertex,
    /// The mesh's own normals (OBJ `vn`, or a shape's exact normals); `Vertex` where absent.
    File,
}

/// The space a light's position and direction are given in (`space`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LightSpace {
    /// The position is in world coordinates.
    World,
    /// The position is in eye space: the light moves with the camera.
    Camera,
}

/// The kinds of light of OpenGL's fixed-function model. The lecture's is `Point`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightKind {
    /// At `position`, shining every way.
    Point,
    /// Infinitely far, shining along `direction` (L = -direction everywhere).
    Directional,
    /// At `position`, shining along `direction` within `cutoff_deg` of it, with intensity
    /// cos(angle to the axis)^exponent.
    Spot {
        /// The half-angle of the cone, in degrees: outside it the light gives nothing.
        cutoff_deg: f64,
        /// The falloff towards the cone's edge (0: even over the cone).
        exponent: f64,
    },
}

/// A light of the scene (`[[light]]`), its values checked.
#[derive(Clone, Debug, PartialEq)]
pub struct Light {
    /// Point (the lecture's), directional or spot.
    pub kind: LightKind,
    /// Point and spot lights (unused by directional ones).
    pub position: DVec3,
    /// Directional and spot lights: the way the light travels, unit length (unused by point
    /// lights).
    pub direction: DVec3,
    /// Whether position and direction are in world or eye space.
    pub space: LightSpace,
    /// I_f, linear RGB, each >= 0.
    pub color: DVec3,
    /// Constant, linear and quadratic attenuation: I_f / (kc + kl d + kq d^2). (1, 0, 0) is
    /// the lecture's (none).
    pub attenuation: DVec3,
}

impl Light {
    /// A plain point light: what the lecture's model has.
    pub fn point(position: DVec3, space: LightSpace, color: DVec3) -> Light {
        Light {
            kind: LightKind::Point,
            position,
            direction: DVec3::NEG_Z,
            space,
            color,
            attenuation: DVec3::X,
        }
    }
}

/// The lecture's material constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Ambient reflectance: the ambient term is I_a * ka.
    pub ka: DVec3,
    /// Diffuse (Lambert) reflectance: I_f * kd * cos(phi) per light.
    pub kd: DVec3,
    /// Specular (Phong) reflectance: I_f * ks * cos^n(alpha) per light.
    pub ks: DVec3,
    /// The Phong exponent n, >= 0 (n = 0 means cos^0 = 1).
    pub shininess: f64,
    /// Emission (MTL Ke): added to the colour whatever the lights and terms. Zero by default.
    pub ke: DVec3,
}

impl Default for Material {
    /// OpenGL's fixed-function defaults.
    fn default() -> Self {
        Material {
            ka: DVec3::splat(0.2),
            kd: DVec3::splat(0.8),
            ks: DVec3::ZERO,
            shininess: 0.0,
            ke: DVec3::ZERO,
        }
    }
}

/// A scene object's `material` table: each key given replaces that constant in every material
/// of the mesh (the MTL's, or the defaults); keys not given keep them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MaterialOverride {
    /// Replaces `Material::ka` where given.
    pub ka: Option<DVec3>,
    /// Replaces `Material::kd` where given.
    pub kd: Option<DVec3>,
    /// Replaces `Material::ks` where given.
    pub ks: Option<DVec3>,
    /// Replaces `Material::shininess` where given.
    pub shininess: Option<f64>,
    /// Replaces `Material::ke` where given.
    pub ke: Option<DVec3>,
}

/// Every constant of the material given: the override that replaces a material whole.
impl From<Material> for MaterialOverride {
    fn from(m: Material) -> Self {
        MaterialOverride {
            ka: Some(m.ka),
            kd: Some(m.kd),
            ks: Some(m.ks),
            shininess: Some(m.shininess),
            ke: Some(m.ke),
        }
    }
}

impl MaterialOverride {
    /// `base` with each constant this table gives replaced.
    pub fn apply(&self, base: Material) -> Material {
        Material {
            ka: self.ka.unwrap_or(base.ka),
            kd: self.kd.unwrap_or(base.kd),
            ks: self.ks.unwrap_or(base.ks),
            shininess: self.shininess.unwrap_or(base.shininess),
            ke: self.ke.unwrap_or(base.ke),
        }
    }
}
