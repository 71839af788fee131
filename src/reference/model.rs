//! The lecture's model (and gouraud's fixed-function extras) in f64, written from the spec
//! (docs/scene-format.md, "What a pixel must be") with the same guards as
//! `shaders/lighting.glsl`: a light at the point (within `AT_POINT` of the coordinates'
//! magnitude) lies "straight above" it, N.L up to `GRAZING` is grazing (no highlight), R.V
//! is clamped to [0, 1], and cos^0 = 1.

use glam::DVec3;

use crate::lighting::{EyeLight, EyeLightKind, FrameOptions};
use crate::render::PreparedScene;
use crate::scene::Material;

/// What is lit and how: the evaluated terms, the lights in eye space, the frame options.
#[derive(Clone, Debug)]
pub struct Lighting {
    /// The Lambert term is evaluated.
    pub diffuse: bool,
    /// The specular term is evaluated.
    pub specular: bool,
    /// The lights the shader loops over, in eye space.
    pub lights: Vec<EyeLight>,
    /// Blinn and two-sided lighting.
    pub options: FrameOptions,
}

/// A colour and, apart, how much of it the specular term gave (to find the highlight).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Shade {
    /// The whole colour, unclamped.
    pub color: DVec3,
    /// The specular term's part of it.
    pub specular: DVec3,
}

/// A light within this fraction (2^-21) of the larger coordinate magnitude of the point and
/// the light is at the point: float32 cannot give it a direction (lighting.glsl's AT_POINT).
pub const AT_POINT: f64 = 4.76837158203125e-7;
/// N.L at most this (2^-20) keeps the specular gate shut (lighting.glsl's GRAZING).
pub const GRAZING: f64 = 9.5367431640625e-7;

/// The unit vector from `p` towards a light at `light`; `n` when the light is at the point.
pub fn light_direction(p: DVec3, light: DVec3, n: DVec3) -> DVec3 {
    let d = light - p;
    let scale = light.abs().max_element().max(p.abs().max_element());
    if d.abs().max_element() <= scale * AT_POINT {
        n
    } else {
        safe_normalize(d, n)
    }
}

/// `d / |d|` without overflow or division by zero; `fallback` for a zero or NaN `d`.
pub fn safe_normalize(d: DVec3, fallback: DVec3) -> DVec3 {
    let m = d.abs().max_element();
    if m.is_nan() || m <= 0.0 || !m.is_finite() {
        return fallback;
    }
    let s = d / m;
    s / s.length()
}

/// cos^n with cos^0 = 1 and 0^n = 0 for n > 0.
pub fn phong_power(c: f64, n: f64) -> f64 {
    if n == 0.0 {
        1.0
    } else if c > 0.0 {
        c.powf(n)
    } else {
        0.0
    }
}

/// One light's part of the colour at a point, in the lecture's terms: the vectors and
/// cosines of the model and the two terms the light adds (zero for a term not evaluated).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LightTerms {
    /// L: the unit vector from the point towards the light (a directional light's reverse
    /// direction).
    pub l: DVec3,
    /// R = 2N(N·L) − L, the reflection of L about N (Phong); with Blinn's model, the half
    /// vector H = normalize(L + V) instead.
    pub r: DVec3,
    /// N·L, not clamped (negative where the light is behind the surface).
    pub n_dot_l: f64,
    /// R·V (Phong) or N·H (Blinn), not clamped: the specular term takes max(·, 0), clamped
    /// to 1, and only where N·L > `GRAZING`.
    pub r_dot_v: f64,
    /// Attenuation times the spot factor: 1 for the lecture's point lights.
    pub strength: f64,
    /// strength · If · kd · max(N·L, 0).
    pub diffuse: DVec3,
    /// strength · If · ks · max(R·V, 0)^n where N·L > `GRAZING`, else 0.
    pub specular: DVec3,
}

impl Lighting {
    /// The terms, eye-space lights and options `prepared` is drawn with.
    pub fn of(prepared: &PreparedScene) -> Lighting {
        Lighting {
            diffuse: prepared.plan.variant.diffuse,
            specular: prepared.plan.variant.specular,
            lights: prepared.lights.clone(),
            options: prepared.options,
        }
    }

    /// The light-dependent part of the colour at eye-space `p` with unit normal `n`, seen
    /// along `v` (unit, towards the eye).
    pub fn shade(&self, p: DVec3, n: DVec3, v: DVec3, material: &Material) -> Shade {
        let mut out = Shade::default();
        if !self.diffuse && !self.specular {
            return out;
        }
        for light in &self.lights {
            let t = self.light_terms(light, p, n, v, material);
            out.color += t.diffuse;
            out.color += t.specular;
            out.specular += t.specular;
        }
        out
    }

    /// What `light` adds at eye-space `p` with unit normal `n`, seen along `v`: the terms
    /// `shade` sums, with the vectors and cosines they come from.
    pub fn light_terms(
        &self,
        light: &EyeLight,
        p: DVec3,
        n: DVec3,
        v: DVec3,
        material: &Material,
    ) -> LightTerms {
        let mut strength = 1.0;
        let l = match light.kind {
            EyeLightKind::Directional => -light.direction,
            EyeLightKind::Point | EyeLightKind::Spot { .. } => {
                let d = light.position - p;
                let k = light.attenuation;
                let dist = d.length();
                strength = 1.0 / (k.x + k.y * dist + k.z * dist * dist).max(1e-30);
                let l = light_direction(p, light.position, n);
                if let EyeLightKind::Spot {
                    cos_cutoff,
                    exponent,
                } = light.kind
                {
                    let c = (-l).dot(light.direction);
                    strength *= if c >= cos_cutoff {
                        phong_power(c.max(0.0), exponent)
                    } else {
                        0.0
                    };
                }
                l
            }
        };
        let ndl = n.dot(l);
        let (r, r_dot_v) = if self.options.blinn {
            let h = safe_normalize(l + v, n);
            (h, n.dot(h))
        } else {
            let r = 2.0 * n * ndl - l;
            (r, r.dot(v))
        };
        let mut terms = LightTerms {
            l,
            r,
            n_dot_l: ndl,
            r_dot_v,
            strength,
            ..LightTerms::default()
        };
        if self.diffuse {
            terms.diffuse = strength * light.color * material.kd * ndl.max(0.0);
        }
        if self.specular && ndl > GRAZING {
            let cos_alpha = r_dot_v.clamp(0.0, 1.0);
            terms.specular =
                strength * light.color * material.ks * phong_power(cos_alpha, material.shininess);
        }
        terms
    }
}

/// The 8-bit value a linear colour is stored as in a UNORM target: clamp, then round to
/// nearest. NaN is stored as 0 (it never reaches a pixel from gouraud's shaders; here it
/// only keeps the function total).
pub fn unorm8(x: f64) -> u8 {
    if x.is_nan() {
        return 0;
    }
    (x.clamp(0.0, 1.0) * 255.0).round() as u8
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lighting::EyeLight;

    fn light(position: DVec3) -> EyeLight {
        EyeLight {
            kind: EyeLightKind::Point,
            position,
            direction: DVec3::NEG_Z,
            color: DVec3::ONE,
            attenuation: DVec3::X,
        }
    }

    #[test]
    fn lambert_and_phong_by_hand() {
        // Light straight above a point facing +z, eye along the reflection: N.L = 1,
        // R = N, R.V = 1 for V = N.
        let m = Material {
            ka: DVec3::ZERO,
            kd: DVec3::splat(0.5),
            ks: DVec3::splat(0.25),
            shininess: 7.0,
            ke: DVec3::ZERO,
        };
        let lit = Lighting {
            diffuse: true,
            specular: true,
            lights: vec![light(DVec3::new(0.0, 0.0, 5.0))],
            options: FrameOptions::default(),
        };
        let s = lit.shade(DVec3::ZERO, DVec3::Z, DVec3::Z, &m);
        assert!((s.color - DVec3::splat(0.75)).length() < 1e-15);
        // At 60 degrees: N.L = 0.5; R at -60 degrees from N; V along N: R.V = 0.5.
        let l = DVec3::new(3f64.sqrt() / 2.0, 0.0, 0.5) * 10.0;
        let lit = Lighting {
            lights: vec![light(l)],
            ..lit
        };
        let s = lit.shade(DVec3::ZERO, DVec3::Z, DVec3::Z, &m);
        let expect = 0.5 * 0.5 + 0.25 * 0.5f64.powi(7);
        assert!((s.color.x - expect).abs() < 1e-12, "{s:?}");
    }

    #[test]
    fn guards_match_the_shader() {
        assert_eq!(phong_power(0.0, 0.0), 1.0);
        assert_eq!(phong_power(0.0, 3.0), 0.0);
        assert_eq!(safe_normalize(DVec3::ZERO, DVec3::Y), DVec3::Y);
        assert_eq!(safe_normalize(DVec3::splat(f64::NAN), DVec3::Y), DVec3::Y);
        let big = safe_normalize(DVec3::new(1e300, 1e300, 0.0), DVec3::Y);
        assert!((big.length() - 1.0).abs() < 1e-15);
        // 1e-7 from a point 3 away: closer than float32 resolves, so at the point.
        let p = DVec3::new(3.0, 0.0, 0.0);
        assert_eq!(light_direction(p, p + DVec3::X * 1e-7, DVec3::Y), DVec3::Y);
        assert_eq!(light_direction(p, p + DVec3::X * 1e-5, DVec3::Y), DVec3::X);
        assert_eq!(unorm8(f64::NAN), 0);
        assert_eq!(unorm8(2.0), 255);
        assert_eq!(unorm8(0.5), 128);
    }
}
