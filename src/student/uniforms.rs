//! A scene's values in the student's own uniform block, packed by name at the offsets naga
//! laid the block out with (std140), and the material as the per-instance attribute values
//! where the shader declares it `in`.

use ash::vk::Format;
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

/// Each material role's byte offset in an instance's attributes (`material_attributes`), and
/// its vertex format.
pub const MATERIAL_LAYOUT: [(Role, u32, Format); 4] = [
    (Role::MatAmb, 0, Format::R32G32B32_SFLOAT),
    (Role::MatDiff, 12, Format::R32G32B32_SFLOAT),
    (Role::MatSpec, 24, Format::R32G32B32_SFLOAT),
    (Role::MatShin, 36, Format::R32_SFLOAT),
];

/// One instance's material attributes.
pub fn material_attributes(m: &Material) -> [f32; MATERIAL_FLOATS] {
    let [a, d, s] = [m.ka, m.kd, m.ks].map(vec3);
    let n = m.shininess as f32;
    [a[0], a[1], a[2], d[0], d[1], d[2], s[0], s[1], s[2], n]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::student::{ShaderSource, StudentShader};

    fn f32_at(bytes: &[u8], offset: usize) -> f32 {
        f32::from_le_bytes(bytes[offset..offset + 4].try_into().unwrap())
    }

    #[test]
    fn values_land_at_the_std140_offsets_worked_by_hand() {
        let text = "#version 330 core\nin vec3 vertex;\nuniform mat4 TG;\n\
                    uniform vec3 posFocus[2];\nuniform float matshin;\nuniform vec3 llumAmbient;\n\
                    uniform vec3 colorFocus[2];\nuniform float unknown;\nout vec3 fcolor;\n\
                    void main() {\n  fcolor = llumAmbient * matshin + posFocus[1] + colorFocus[0] + unknown;\n\
                    gl_Position = TG * vec4(vertex, 1.0);\n}\n";
        let shader = StudentShader::new(
            ShaderSource {
                name: "t.vert".into(),
                text: text.into(),
            },
            None,
        )
        .unwrap();
        assert_eq!(shader.interface().lights, 2);
        let block = shader.compile(false).unwrap().block.unwrap();
        // std140: mat4 at 0 (64 bytes); vec3[2] at 64, stride 16; float at 96; vec3 aligned
        // to 16 at 112; vec3[2] at 128; float at 160; the block rounded up to 176.
        let offsets: Vec<(&str, u32)> = block
            .members
            .iter()
            .map(|m| (m.name.as_str(), m.offset))
            .collect();
        assert_eq!(
            offsets,
            [
                ("TG", 0),
                ("posFocus", 64),
                ("matshin", 96),
                ("llumAmbient", 112),
                ("colorFocus", 128),
                ("unknown", 160)
            ]
        );
        assert_eq!(block.members[1].array, Some((2, 16)));
        let values = DrawValues {
            model: DMat4::from_translation(DVec3::new(5.0, 6.0, 7.0)),
            view: DMat4::IDENTITY,
            proj: DMat4::IDENTITY,
            ambient: DVec3::new(0.1, 0.2, 0.3),
            lights: vec![
                (DVec3::new(1.0, 2.0, 3.0), DVec3::new(0.5, 0.6, 0.7)),
                (DVec3::new(-1.0, -2.0, -3.0), DVec3::ONE),
            ],
            material: Material {
                shininess: 40.0,
                ..Material::default()
            },
        };
        let bytes = pack(&block, shader.interface(), &values);
        assert_eq!(bytes.len(), 176);
        // Column 3 of TG holds the translation.
        assert_eq!(
            [f32_at(&bytes, 48), f32_at(&bytes, 52), f32_at(&bytes, 56)],
            [5.0, 6.0, 7.0]
        );
        assert_eq!(f32_at(&bytes, 60), 1.0);
        assert_eq!(f32_at(&bytes, 64 + 16 + 8), -3.0);
        assert_eq!(f32_at(&bytes, 96), 40.0);
        assert_eq!(f32_at(&bytes, 112 + 4), 0.2);
        assert_eq!(f32_at(&bytes, 128 + 8), 0.7);
        assert_eq!(f32_at(&bytes, 160), 0.0);
        // Taken apart: no light-dependent term switches the lights off.
        let ambient = values.clone().for_terms(Terms {
            ambient: true,
            diffuse: false,
            specular: false,
        });
        assert!(ambient.lights.iter().all(|l| l.1 == DVec3::ZERO));
        assert_eq!(ambient.material.kd, DVec3::ZERO);
        assert_eq!(ambient.material.ks, DVec3::ZERO);
        assert_eq!(ambient.ambient, values.ambient);
    }
}
