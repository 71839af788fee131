//! A scene's values in the student's own uniform block, packed by name at the offsets naga
//! laid the block out with (std140), and the material as the per-instance attribute values
//! where the shader declares it `in`.

use glam::{DMat4, DVec3};

use super::compile::{BlockLayout, MemberLayout};
use super::interface::{Interface, Role};
use crate::scene::{Material, Terms};

/// The course's values for one draw.
#[derive(Clone, Debug)]
pub struct DrawValues {
    pub model: DMat4,
    pub view: DMat4,
    /// OpenGL's projection mapped to Vulkan's clip space (what gouraud's own shader uses).
    pub proj: DMat4,
    /// I_a.
    pub ambient: DVec3,
    /// Per light: its position in world space and its colour I_f.
    pub lights: Vec<(DVec3, DVec3)>,
    pub material: Material,
}

impl DrawValues {
    /// The values with the terms `terms` leaves out zeroed, as the lecture takes them apart:
    /// no ambient term, Ia = ka = 0; no diffuse term, kd = 0; no specular term, ks = 0; and
    /// with neither light-dependent term, If = 0 as well (the light switched off).
    pub fn for_terms(mut self, terms: Terms) -> DrawValues {
        if !terms.ambient {
            self.ambient = DVec3::ZERO;
            self.material.ka = DVec3::ZERO;
        }
        if !terms.diffuse {
            self.material.kd = DVec3::ZERO;
        }
        if !terms.specular {
            self.material.ks = DVec3::ZERO;
        }
        if !terms.diffuse && !terms.specular {
            for l in &mut self.lights {
                l.1 = DVec3::ZERO;
            }
        }
        self
    }
}

fn put(bytes: &mut [u8], offset: usize, values: &[f32]) {
    for (i, v) in values.iter().enumerate() {
        let at = offset + 4 * i;
        if let Some(dst) = bytes.get_mut(at..at + 4) {
            dst.copy_from_slice(&v.to_le_bytes());
        }
    }
}

fn vec3(v: DVec3) -> [f32; 3] {
    v.as_vec3().to_array()
}

/// The block's bytes for `values` (`size` bytes; members the course does not name stay 0).
pub fn pack(block: &BlockLayout, interface: &Interface, values: &DrawValues) -> Vec<u8> {
    let mut bytes = vec![0u8; block.size as usize];
    for member in &block.members {
        let Some(role) = interface
            .uniforms
            .iter()
            .find(|u| u.name == member.name)
            .and_then(|u| u.role)
        else {
            continue;
        };
        let offset = member.offset as usize;
        let matrix = |m: &DMat4, bytes: &mut [u8]| {
            if let MemberLayout::Matrix { columns, rows } = member.layout {
                let cols = m.as_mat4().to_cols_array_2d();
                for (c, col) in cols.iter().enumerate().take(columns as usize) {
                    put(bytes, offset + 16 * c, &col[..rows as usize]);
                }
            }
        };
        let floats = |v: &[f32], at: usize, bytes: &mut [u8]| {
            if let MemberLayout::Floats { size } = member.layout {
                put(bytes, at, &v[..(size as usize).min(v.len())]);
            }
        };
        match role {
            Role::Model => matrix(&values.model, &mut bytes),
            Role::View => matrix(&values.view, &mut bytes),
            Role::Proj => matrix(&values.proj, &mut bytes),
            Role::Ambient => floats(&vec3(values.ambient), offset, &mut bytes),
            Role::MatAmb => floats(&vec3(values.material.ka), offset, &mut bytes),
            Role::MatDiff => floats(&vec3(values.material.kd), offset, &mut bytes),
            Role::MatSpec => floats(&vec3(values.material.ks), offset, &mut bytes),
            Role::MatShin => floats(&[values.material.shininess as f32], offset, &mut bytes),
            Role::LightPosition | Role::LightColor => {
                let (count, stride) = member.array.unwrap_or((1, 16));
                for (i, (position, color)) in values.lights.iter().take(count as usize).enumerate()
                {
                    let v = if role == Role::LightPosition {
                        position
                    } else {
                        color
                    };
                    floats(&vec3(*v), offset + i * stride as usize, &mut bytes);
                }
            }
            Role::Vertex | Role::Normal => {}
        }
    }
    bytes
}

/// Floats per instance of the material attributes: ka, kd, ks (vec3 each), n.
pub const MATERIAL_FLOATS: usize = 10;

/// Byte offset of each material role in an instance's attributes.
pub fn material_offset(role: Role) -> Option<u32> {
    match role {
        Role::MatAmb => Some(0),
        Role::MatDiff => Some(12),
        Role::MatSpec => Some(24),
        Role::MatShin => Some(36),
        _ => None,
    }
}

/// One instance's material attributes.
pub fn material_attributes(m: &Material) -> [f32; MATERIAL_FLOATS] {
    let (a, d, s) = (vec3(m.ka), vec3(m.kd), vec3(m.ks));
    [
        a[0],
        a[1],
        a[2],
        d[0],
        d[1],
        d[2],
        s[0],
        s[1],
        s[2],
        m.shininess as f32,
    ]
}
