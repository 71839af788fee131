//! The std140 uniform blocks of `shaders/lit.vert`, laid out to match each variant's
//! declarations exactly (fields a variant leaves out are not written either).

use glam::{DMat3, DMat4, DVec3};

use super::plan::ColorUse;
use crate::scene::Material;
use crate::shaders::{LightLoop, MAX_LIGHTS, MAX_LIGHTS_EXTENDED, VertexVariant};

/// Appends std140 values: vec4 and mat4 are 16-byte aligned, which every field here is.
#[derive(Default)]
struct Std140 {
    bytes: Vec<u8>,
}

impl Std140 {
    fn vec4(&mut self, v: [f32; 4]) {
        self.bytes.extend_from_slice(bytemuck::bytes_of(&v));
    }
    fn uvec4(&mut self, v: [u32; 4]) {
        self.bytes.extend_from_slice(bytemuck::bytes_of(&v));
    }
    fn mat4(&mut self, m: &DMat4) {
        for col in m.to_cols_array_2d() {
            self.vec4(col.map(|x| x as f32));
        }
    }
    fn rgb(&mut self, v: DVec3, w: f64) {
        self.vec4([v.x as f32, v.y as f32, v.z as f32, w as f32]);
    }
}

/// What kind of light the extended shader evaluates (the `position.w` code).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum EyeLightKind {
    /// A point light at `EyeLight::position`.
    Point,
    /// `EyeLight::direction` points the way the light travels.
    Directional,
    /// A cone about `EyeLight::direction`.
    Spot {
        /// The cosine of the half-angle: outside the cone the light gives nothing.
        cos_cutoff: f64,
        /// The falloff cos(angle to the axis)^exponent inside it.
        exponent: f64,
    },
}

/// A light in eye space as the shader sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EyeLight {
    /// Point, directional or spot.
    pub kind: EyeLightKind,
    /// Eye space (point and spot lights).
    pub position: DVec3,
    /// Unit, eye space: the way the light travels (directional and spot lights).
    pub direction: DVec3,
    /// I_f, linear RGB.
    pub color: DVec3,
    /// Constant, linear and quadratic attenuation coefficients.
    pub attenuation: DVec3,
}

/// Options of the extended variant that apply to the whole frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameOptions {
    /// The specular term by Blinn's half vector instead of Phong's reflection vector.
    pub blinn: bool,
    /// Back faces lit with the opposite normal.
    pub two_sided: bool,
}

/// FrameBlock: projection, \[light count\], \[options\], lights.
pub fn frame_block(
    variant: &VertexVariant,
    projection: &DMat4,
    lights: &[EyeLight],
    options: FrameOptions,
) -> Vec<u8> {
    let mut w = Std140::default();
    w.mat4(projection);
    if variant.lights == LightLoop::Many {
        w.uvec4([lights.len() as u32, 0, 0, 0]);
    }
    if variant.extended {
        w.uvec4([options.blinn as u32, options.two_sided as u32, 0, 0]);
    }
    if variant.lit() {
        let slots = match variant.lights {
            LightLoop::Baked(n) => n as usize,
            LightLoop::Many if variant.extended => MAX_LIGHTS_EXTENDED as usize,
            LightLoop::Many => MAX_LIGHTS as usize,
        };
        for i in 0..slots {
            let Some(l) = lights.get(i) else {
                // Unused slots of the MANY variant: never read (the loop stops at the count).
                let words = if variant.extended { 4 } else { 2 };
                for _ in 0..words {
                    w.vec4([0.0; 4]);
                }
                continue;
            };
            if !variant.extended {
                w.rgb(l.position, 1.0);
                w.rgb(l.color, 0.0);
                continue;
            }
            let (position, code, cos_cutoff, exponent) = match l.kind {
                EyeLightKind::Point => (l.position, 0.0, -1.0, 0.0),
                // The shader's L for a directional light: towards the light.
                EyeLightKind::Directional => (-l.direction, 1.0, -1.0, 0.0),
                EyeLightKind::Spot {
                    cos_cutoff,
                    exponent,
                } => (l.position, 2.0, cos_cutoff, exponent),
            };
            w.rgb(position, code);
            w.rgb(l.color, 0.0);
            w.rgb(l.direction, cos_cutoff);
            w.rgb(l.attenuation, exponent);
        }
    }
    w.bytes
}

/// ObjectBlock for one draw: model-view, \[normal matrix, kd, ks + n\], \[Ia*ka\], \[vertex colour
/// use]. With vertex colours standing for ka, the constant holds the emission alone and the
/// shader adds Ia times the colour; standing for kd, the shader takes the colour as kd.
pub fn object_block(
    variant: &VertexVariant,
    model_view: &DMat4,
    normal_matrix: Option<&DMat3>,
    material: &Material,
    ambient_light: DVec3,
    colors: ColorUse,
) -> Vec<u8> {
    let mut w = Std140::default();
    w.mat4(model_view);
    if variant.lit() {
        let n = normal_matrix.copied().unwrap_or(DMat3::IDENTITY);
        w.mat4(&DMat4::from_mat3(n));
        w.rgb(material.kd, 0.0);
        w.rgb(material.ks, material.shininess);
    }
    if variant.ambient {
        // ambient_light is zero when the ambient term is off; the emission is always added.
        let ka_light = if variant.colors && colors.ka {
            DVec3::ZERO
        } else {
            ambient_light * material.ka
        };
        w.rgb(ka_light + material.ke, 0.0);
    }
    if variant.colors {
        let ia = if colors.ka {
            ambient_light
        } else {
            DVec3::ZERO
        };
        w.rgb(ia, if colors.kd { 1.0 } else { 0.0 });
    }
    w.bytes
}

/// The size of a variant's object block (the same for every draw).
pub fn object_block_size(variant: &VertexVariant) -> usize {
    64 + if variant.lit() { 64 + 32 } else { 0 }
        + if variant.ambient { 16 } else { 0 }
        + if variant.colors { 16 } else { 0 }
}
