//! The std140 uniform blocks of `shaders/lit.vert`, laid out to match each variant's
//! declarations exactly (fields a variant leaves out are not written either).

use glam::{DMat3, DMat4, DVec3};

use crate::scene::Material;
use crate::shaders::{LightLoop, MAX_LIGHTS, VertexVariant};

/// Appends std140 values: vec4 and mat4 are 16-byte aligned, which every field here is.
#[derive(Default)]
struct Std140 {
    bytes: Vec<u8>,
}

impl Std140 {
    fn vec4(&mut self, v: [f32; 4]) {
        for x in v {
            self.bytes.extend_from_slice(&x.to_le_bytes());
        }
    }
    fn uvec4(&mut self, v: [u32; 4]) {
        for x in v {
            self.bytes.extend_from_slice(&x.to_le_bytes());
        }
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

/// An eye-space point light as the shader sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EyeLight {
    pub position: DVec3,
    pub color: DVec3,
}

/// FrameBlock: projection, [light count], lights.
pub fn frame_block(variant: &VertexVariant, projection: &DMat4, lights: &[EyeLight]) -> Vec<u8> {
    let mut w = Std140::default();
    w.mat4(projection);
    if variant.lights == LightLoop::Many {
        w.uvec4([lights.len() as u32, 0, 0, 0]);
    }
    if variant.lit() {
        let slots = match variant.lights {
            LightLoop::Baked(n) => n as usize,
            LightLoop::Many => MAX_LIGHTS as usize,
        };
        for i in 0..slots {
            let l = lights.get(i).copied().unwrap_or(EyeLight {
                position: DVec3::ZERO,
                color: DVec3::ZERO,
            });
            w.rgb(l.position, 1.0);
            w.rgb(l.color, 0.0);
        }
    }
    w.bytes
}

/// ObjectBlock for one draw: model-view, [normal matrix, kd, ks + n], [Ia*ka].
pub fn object_block(
    variant: &VertexVariant,
    model_view: &DMat4,
    normal_matrix: Option<&DMat3>,
    material: &Material,
    ambient_light: DVec3,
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
        w.rgb(ambient_light * material.ka, 0.0);
    }
    w.bytes
}

/// The size of a variant's object block (the same for every draw).
pub fn object_block_size(variant: &VertexVariant) -> usize {
    64 + if variant.lit() { 64 + 32 } else { 0 } + if variant.ambient { 16 } else { 0 }
}
